// `sqdem shape`: every geometric property of one super-quadric (eq. 4), and
// with --direction its projected area and crosswise sphericity (eq. 17).
#include <array>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "commands.hpp"
#include "sqdem/geometry/projected_area.hpp"
#include "sqdem/geometry/shape_properties.hpp"

namespace sqdem::app {

namespace {

struct ShapeOptions {
  std::vector<double> semi_axes;
  std::vector<double> blockiness{2.0, 2.0};
  std::vector<double> direction;
  double density = 1.0;
  bool json = false;
};

nlohmann::json to_json(const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

int run_shape(const ShapeOptions& o) {
  const geometry::SuperQuadric shape{o.semi_axes[0], o.semi_axes[1], o.semi_axes[2], o.blockiness[0],
                                     o.blockiness[1]};
  geometry::ShapeProperties p;
  try {
    p = geometry::compute_shape_properties(shape, o.density);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const char* option = what.find("semi-axis") != std::string::npos    ? "--semi-axes"
                         : what.find("blockiness") != std::string::npos ? "--blockiness"
                                                                        : "--density";
    std::cerr << "sqdem shape: " << option << ": " << what << "\n";
    return 1;
  }
  const bool has_direction = !o.direction.empty();
  Vec3 n;
  double area = 0.0, phi_perp = 0.0;
  Vec3 support;
  if (has_direction) {
    n = {o.direction[0], o.direction[1], o.direction[2]};
    try {
      area = geometry::projected_area(shape, n);
    } catch (const std::invalid_argument& e) {
      std::cerr << "sqdem shape: --direction: " << e.what() << "\n";
      return 1;
    }
    phi_perp = 0.25 * 3.14159265358979323846 * p.dv * p.dv / area;
    support = geometry::support_point(shape, normalized(n));
  }
  if (o.json) {
    nlohmann::json j;
    j["semi_axes"] = to_json({shape.a, shape.b, shape.c});
    j["blockiness"] = {shape.n1, shape.n2};
    j["density"] = p.density;
    j["volume"] = p.volume;
    j["mass"] = p.mass;
    j["surface_area"] = p.surface_area;
    j["dv"] = p.dv;
    j["sphericity"] = p.sphericity;
    j["bounding_radius"] = p.bounding_radius;
    j["obb_half_extents"] = to_json(p.obb_half_extents);
    j["inertia"] = to_json(p.inertia);
    if (has_direction) {
      j["direction"] = to_json(normalized(n));
      j["projected_area"] = area;
      j["crosswise_sphericity"] = phi_perp;
      j["support"] = to_json(support);
      j["support_function"] = geometry::support_function(shape, normalized(n));
    }
    std::cout << std::setprecision(17) << j.dump(2) << "\n";
    return 0;
  }
  auto vec = [](const Vec3& v) {
    std::ostringstream s;
    s << std::setprecision(10) << v.x << "  " << v.y << "  " << v.z;
    return s.str();
  };
  std::cout << std::setprecision(10) << std::left;
  auto row = [](const char* name, const std::string& value, const char* unit) {
    std::cout << "  " << std::setw(28) << name << std::setw(40) << value << unit << "\n";
  };
  auto num = [](double v) {
    std::ostringstream s;
    s << std::setprecision(10) << v;
    return s.str();
  };
  std::cout << "super-quadric  a b c = " << vec({shape.a, shape.b, shape.c}) << " m,  n1 n2 = " << shape.n1
            << " " << shape.n2 << "\n";
  row("volume", num(p.volume), "m^3");
  row("mass", num(p.mass), "kg");
  row("surface area", num(p.surface_area), "m^2");
  row("volume-equivalent diameter", num(p.dv), "m");
  row("sphericity", num(p.sphericity), "-");
  row("bounding radius", num(p.bounding_radius), "m");
  row("OBB half extents", vec(p.obb_half_extents), "m");
  row("inertia Ixx Iyy Izz", vec(p.inertia), "kg m^2");
  row("density", num(p.density), "kg/m^3");
  if (has_direction) {
    row("direction (body, unit)", vec(normalized(n)), "-");
    row("projected area", num(area), "m^2");
    row("crosswise sphericity", num(phi_perp), "-");
    row("support point", vec(support), "m");
    row("support function h(n)", num(geometry::support_function(shape, normalized(n))), "m");
  }
  return 0;
}

}  // namespace

Action add_shape_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("shape", "Geometric properties of a super-quadric particle (paper eq. 4, 17)");
  auto o = std::make_shared<ShapeOptions>();
  cmd->add_option("--semi-axes", o->semi_axes, "semi-axes a b c along body x, y, z [m]")
      ->expected(3)
      ->required();
  cmd->add_option("--blockiness", o->blockiness, "exponents n1 (z) n2 (xy) of eq. 4, in [2, 20] [-]")
      ->expected(2);
  cmd->add_option("--direction", o->direction, "body-frame direction for the projected area [-]")
      ->expected(3);
  cmd->add_option("--density", o->density, "density for mass and inertia [kg/m^3]");
  cmd->add_flag("--json", o->json, "print JSON instead of a table");
  return [o]() { return run_shape(*o); };
}

}  // namespace sqdem::app
