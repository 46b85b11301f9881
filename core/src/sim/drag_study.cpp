#include "sqdem/sim/drag_study.hpp"

#include <cmath>

#include "sqdem/drag/drag_law.hpp"
#include "sqdem/geometry/projected_area.hpp"
#include "sqdem/geometry/shape_properties.hpp"
#include "sqdem/geometry/shape_validation.hpp"

namespace sqdem::sim {

Schema drag_study_schema() {
  Schema s("drag_study", "C_D against Re_p for drag laws, shapes and body-frame flow directions");
  s.model_list("models", "drag", "drag laws to evaluate").default_value =
      "[holzer-sommerfeld, ganser, di-felice, gidaspow]";

  Schema shape("shape", "a super-quadric particle shape (paper eq. 4)");
  shape.string("label", std::nullopt, "name used in the output");
  shape.reals("semi_axes", 3, std::nullopt, "m", "semi-axes a, b, c along body x, y, z").greater_than(0.0);
  shape.reals("blockiness", 2, std::vector<double>{2.0, 2.0}, "-", "exponents n1 (z) and n2 (xy), >= 2")
      .at_least(2.0);
  s.section_list("shapes", shape, "particle shapes").default_value =
      "[{label: sphere, semi_axes: [0.002, 0.002, 0.002]}]";

  Schema direction("direction", "a flow direction in the particle's body frame");
  direction.string("label", std::nullopt, "name used in the output");
  direction.reals("vector", 3, std::nullopt, "-",
                  "direction of u_g - v_p in the body frame (need not be unit)");
  s.section_list("directions", direction, "flow directions; each gives its own crosswise sphericity")
      .default_value = "[{label: along-z, vector: [0, 0, 1]}, {label: along-x, vector: [1, 0, 0]}]";

  s.real("re_min", 1e-2, "-", "smallest Re_p").greater_than(0.0);
  s.real("re_max", 1e4, "-", "largest Re_p").greater_than(0.0);
  s.integer("points", 60, "number of log-spaced Re_p values").range(2, 100000);
  s.real("voidage", 1.0, "-", "gas voidage eps_g at which C_D is evaluated").range(1e-3, 1.0);
  return s;
}

void check_drag_study(const Params& study, Registry& registry) {
  if (study.real("re_max") <= study.real("re_min"))
    throw ParamError(study.where("re_max") + ": must exceed re_min");
  for (const Params& model : study.list("models")) registry.create<DragLaw>("drag", model);
  for (const Params& shape_params : study.list("shapes")) {
    const auto axes = shape_params.reals("semi_axes");
    const auto n = shape_params.reals("blockiness");
    try {
      geometry::validate_shape(geometry::SuperQuadric{axes[0], axes[1], axes[2], n[0], n[1]});
    } catch (const std::invalid_argument& e) {
      throw ParamError(shape_params.where("semi_axes") + ": " + e.what());
    }
  }
  for (const Params& dir : study.list("directions")) {
    const auto v = dir.reals("vector");
    if (norm(Vec3{v[0], v[1], v[2]}) == 0.0)
      throw ParamError(dir.where("vector") + ": the flow direction must not be zero");
  }
}

YAML::Node run_drag_study(const Params& study, Registry& registry, io::RunDirectory& run) {
  const double re_min = study.real("re_min"), re_max = study.real("re_max");
  if (re_max <= re_min) throw ParamError(study.where("re_max") + ": must exceed re_min");
  const long points = study.integer("points");
  const double voidage = study.real("voidage");

  io::CsvWriter csv(
      run.monitor_path("drag_study"),
      {"model", "shape", "direction", "sphericity", "crosswise_sphericity", "re", "cd0", "chi", "cd"},
      {"-", "-", "-", "-", "-", "-", "-", "-", "-"});
  YAML::Node summary(YAML::NodeType::Map);
  long rows = 0;
  for (const Params& model : study.list("models")) {
    auto law = registry.create<DragLaw>("drag", model);
    summary["models"].push_back(model.string("model"));
    for (const Params& shape_params : study.list("shapes")) {
      const auto axes = shape_params.reals("semi_axes");
      const auto n = shape_params.reals("blockiness");
      const geometry::SuperQuadric shape{axes[0], axes[1], axes[2], n[0], n[1]};
      try {
        geometry::validate_shape(shape);
      } catch (const std::invalid_argument& e) {
        throw ParamError(shape_params.where("semi_axes") + ": " + e.what());
      }
      const geometry::ShapeProperties props = geometry::compute_shape_properties(shape);
      for (const Params& dir : study.list("directions")) {
        const auto v = dir.reals("vector");
        const Vec3 flow{v[0], v[1], v[2]};
        if (norm(flow) == 0.0)
          throw ParamError(dir.where("vector") + ": the flow direction must not be zero");
        const double phi_perp = geometry::crosswise_sphericity(shape, normalized(flow));
        for (long k = 0; k < points; ++k) {
          const double re =
              re_min * std::pow(re_max / re_min, static_cast<double>(k) / static_cast<double>(points - 1));
          const DragPoint p = law->evaluate(re, props.sphericity, phi_perp, voidage);
          csv.row({model.string("model"), shape_params.string("label"), dir.string("label"),
                   io::CsvWriter::number(props.sphericity), io::CsvWriter::number(phi_perp),
                   io::CsvWriter::number(re), io::CsvWriter::number(p.cd0),
                   p.chi ? io::CsvWriter::number(*p.chi) : std::string(), io::CsvWriter::number(p.cd)});
          ++rows;
        }
      }
    }
    run.log().line("drag study: " + model.string("model") + " done");
  }
  summary["rows"] = rows;
  summary["csv"] = "monitors/drag_study.csv";
  return summary;
}

}  // namespace sqdem::sim
