// Lacey mixing index observer (paper sec. 4.2, eqs. 23-24 with the DESIGN.md
// erratum). Particles get one of two labels at the first sample, keyed by
// global id and kept for the run; every sample then bins the labelled
// particles into sampling cells of each requested size and writes
// MI, S^2, sigma0^2, sigma_r^2 and the number of cells used. The
// definitions of c_i, c_mean and n_mean are in sqdem/analysis/lacey.hpp.
// On N ranks a particle's label is kept on its home rank
// (ObserverComm::home_of, which does not move with the particle): each
// sample routes the particles' positions and weights there, the home ranks
// bin them, and the per-cell sums are added over the ranks before MI.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "sqdem/analysis/lacey.hpp"
#include "sqdem/analysis/order_statistic.hpp"
#include "sqdem/observer.hpp"
#include "sqdem/registry.hpp"

namespace {

using sqdem::ParamError;
using sqdem::Params;
using sqdem::Schema;
using sqdem::Vec3;

sqdem::Schema box_schema(const std::string& what) {
  Schema s("box", what);
  s.reals("lower", 3, std::nullopt, "m", "lower corner (x, y, z)");
  s.reals("upper", 3, std::nullopt, "m", "upper corner (x, y, z)");
  return s;
}

Vec3 to_vec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

// Reads a {lower, upper} section and checks lower < upper on every axis.
std::pair<Vec3, Vec3> read_box(const Params& section) {
  const Vec3 lo = to_vec3(section.reals("lower")), hi = to_vec3(section.reals("upper"));
  for (int k = 0; k < 3; ++k)
    if (!(lo[k] < hi[k]))
      throw ParamError(section.where("upper") +
                       ": upper corner must exceed the lower corner on every axis (axis " + "xyz"[k] +
                       ": lower " + std::to_string(lo[k]) + " m, upper " + std::to_string(hi[k]) + " m)");
  return {lo, hi};
}

std::string format_mm(double metres) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", metres * 1e3);
  return buffer;
}

class LaceyObserver : public sqdem::Observer {
 public:
  enum class Rule { Height, Side, Region, Colour };

  static Schema schema() {
    Schema s(
        "lacey",
        "Lacey mixing index MI = (sigma0^2 - S^2)/(sigma0^2 - sigma_r^2) of two particle labels in sampling "
        "cells (paper eqs. 23-24, sigma_f = sigma_r); c_i per cell, c_mean = mean of c_i over the counted "
        "cells, n_mean = mean particles per counted cell");
    s.string("name", std::string("lacey"), "instance name: monitors/<name>.csv and summary observers.<name>");
    s.real("every", 0.01, "s", "simulated time between samples").greater_than(0.0);
    s.choice(
        "by", "height", {"height", "side", "region", "colour"},
        "labelling rule, applied once at the first sample and kept by particle id: height = tracked above "
        "z = split, side = tracked at x > split, region = tracked inside label_region, colour = tracked "
        "where the particle colour equals tracked_colour");
    s.real("split", std::nullopt, "m",
           "interface height (by: height) or x position (by: side); default: the median at the first sample")
        .required = false;
    s.section("label_region", box_schema("box whose particles are tracked"),
              "box of the tracked particles (by: region only)");
    s.integer("tracked_colour", std::nullopt,
              "colour value of the tracked particles (by: colour only; default 1)")
        .required = false;
    Schema cell("cell_size", "one sampling-cell size");
    cell.reals(
            "size", 3, std::nullopt, "m",
            "edge lengths (x, y, z); the region is tiled by round(L/size) equal cells per axis, so the edges "
            "used are L/round(L/size) (reported in the summary)")
        .greater_than(0.0);
    cell.string("label", std::nullopt, "CSV column suffix; default the edges in mm, e.g. 20x20x20mm")
        .required = false;
    // Empty list = one 20 mm cube (the paper's medium size). The default is
    // applied in the constructor rather than in the schema so the list
    // is read back the same way whether it was written or not.
    s.section_list("cell_sizes", cell,
                   "sampling-cell sizes evaluated side by side (a sweep in one run); empty: one size "
                   "[0.02, 0.02, 0.02]");
    s.section("region", box_schema("box tiled by the sampling cells"),
              "box tiled by the sampling cells; default the simulation box");
    s.integer("min_particles", 10L, "cells holding fewer labelled particles are left out").at_least(1);
    s.choice("concentration", "number", {"number", "volume"},
             "c_i as the number fraction or the solid-volume fraction of tracked particles in cell i");
    s.choice("s2_denominator", "cells", {"cells", "cells-minus-one"},
             "S^2 = sum (c_i - c_mean)^2 / N (cells: a segregated bed gives MI = 0 exactly) or / (N - 1) as "
             "eq. 24 "
             "prints it");
    s.real("average_from", 0.0, "s", "mean_mixing_index averages the samples at t >= average_from")
        .at_least(0.0);
    return s;
  }

  explicit LaceyObserver(const Params& p)
      : name_(p.string("name")), every_(p.real("every")), average_from_(p.real("average_from")) {
    const std::string by = p.string("by");
    rule_ = by == "height"   ? Rule::Height
            : by == "side"   ? Rule::Side
            : by == "region" ? Rule::Region
                             : Rule::Colour;
    const bool uses_split = rule_ == Rule::Height || rule_ == Rule::Side;
    if (p.has("split")) {
      if (!uses_split)
        throw ParamError(p.where("split") + ": split is only used with by: height or side (by is '" + by +
                         "')");
      split_ = p.real("split");
    }
    if (p.has("label_region") != (rule_ == Rule::Region))
      throw ParamError(rule_ == Rule::Region
                           ? p.where("by") + ": by: region needs label_region {lower, upper}"
                           : p.where("label_region") +
                                 ": label_region is only used with by: region (by is '" + by + "')");
    if (rule_ == Rule::Region) label_box_ = read_box(p.section("label_region"));
    if (p.has("tracked_colour")) {
      if (rule_ != Rule::Colour)
        throw ParamError(p.where("tracked_colour") +
                         ": tracked_colour is only used with by: colour (by is '" + by + "')");
      tracked_colour_ = static_cast<int>(p.integer("tracked_colour"));
    }
    if (p.has("region")) region_ = read_box(p.section("region"));

    const auto cells = p.list("cell_sizes");
    std::set<std::string> labels;
    for (const auto& c : cells) {
      CellSize size;
      size.requested = to_vec3(c.reals("size"));
      size.where = c.where("size");
      size.label = c.has("label") ? c.string("label")
                                  : format_mm(size.requested.x) + "x" + format_mm(size.requested.y) + "x" +
                                        format_mm(size.requested.z) + "mm";
      if (!labels.insert(size.label).second)
        throw ParamError(c.where("size") + ": two sampling-cell sizes share the label '" + size.label +
                         "'; give each a distinct `label`");
      sizes_.push_back(size);
    }
    if (sizes_.empty()) sizes_.push_back(CellSize{"20x20x20mm", Vec3{0.02, 0.02, 0.02}, {}, 0.0, 0, {}});
    options_.min_particles = p.integer("min_particles");
    options_.denominator = p.string("s2_denominator") == "cells"
                               ? sqdem::analysis::VarianceDenominator::Cells
                               : sqdem::analysis::VarianceDenominator::CellsMinusOne;
    volume_fraction_ = p.string("concentration") == "volume";
  }

  std::string name() const override { return name_; }
  double interval() const override { return every_; }

  // A cell longer than the region along an axis would be cut to the
  // region's length (one cell): the index would not be of the size asked.
  void check_scene(const sqdem::ObserverScene& scene) const override {
    const auto region = region_ ? *region_ : std::make_pair(scene.box.lower, scene.box.upper);
    for (const auto& s : sizes_) {
      if (s.where.empty()) continue;  // the default 20 mm cube
      for (int k = 0; k < 3; ++k) {
        const double length = region.second[k] - region.first[k];
        if (s.requested[k] > length * (1.0 + 1e-9))
          throw ParamError(s.where + ": sampling cell " + std::to_string(s.requested[k]) + " m along " +
                           "xyz"[k] + " is longer than the sampled region (" + std::to_string(length) + " m" +
                           (region_ ? ", `region`" : ", the simulation box") + ")");
      }
    }
  }

  void start(const sqdem::io::RunDirectory& run, const sqdem::ObserverComm& comm) override {
    comm_ = &comm;
    if (!comm.is_root()) return;
    std::vector<std::string> columns{"time"}, units{"s"};
    for (const auto& s : sizes_)
      for (const char* quantity : {"MI", "S2", "sigma0_2", "sigmar_2", "cells"}) {
        columns.push_back(std::string(quantity) + "_" + s.label);
        units.push_back("-");
      }
    columns.push_back("unlabelled");
    units.push_back("-");
    csv_ = std::make_unique<sqdem::io::CsvWriter>(run.monitor_path(name_), columns, units);
  }

  void sample(const sqdem::ParticleFrame& frame) override {
    if (!labelled_) label_particles(frame);
    std::vector<Visit> visits = route_to_home(frame);  // the ids this rank keeps
    const std::size_t n = visits.size();
    Kokkos::View<double* [3], Kokkos::HostSpace> position("lacey_position", n);
    Kokkos::View<int*, Kokkos::HostSpace> component("lacey_component", n);
    Kokkos::View<double*, Kokkos::HostSpace> weight("lacey_weight", n);
    long unlabelled = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto it = labels_.find(visits[i].id);
      component(i) = it == labels_.end() ? -1 : it->second;
      if (it == labels_.end()) ++unlabelled;
      weight(i) = visits[i].weight;
      for (int k = 0; k < 3; ++k) position(i, k) = visits[i].x[k];
    }
    std::vector<Visit>().swap(visits);  // in the views now: not held while binning
    unlabelled = comm_->sum(unlabelled);

    std::vector<std::string> row{sqdem::io::CsvWriter::number(frame.time)};
    for (auto& s : sizes_) {
      const auto cells = sqdem::analysis::lacey_cells(position, component, weight, s.tiling);
      comm_->sum(cells.count.data(), cells.count.extent(0));
      comm_->sum(cells.w_all.data(), cells.w_all.extent(0));
      comm_->sum(cells.w_tracked.data(), cells.w_tracked.extent(0));
      const auto r = sqdem::analysis::lacey_from_cells(cells, options_);
      for (double v : {r.mixing_index, r.s2, r.sigma0_2, r.sigmar_2, static_cast<double>(r.cells_used)})
        row.push_back(sqdem::io::CsvWriter::number(v));
      if (frame.time >= average_from_ && std::isfinite(r.mixing_index)) {
        s.sum_mi += r.mixing_index;
        ++s.averaged;
      }
    }
    row.push_back(std::to_string(unlabelled));
    if (csv_) csv_->row(row);
    ++samples_;
  }

  YAML::Node finish() override {
    csv_.reset();  // renames the CSV into place
    YAML::Node out;
    auto mean = [](const CellSize& s) {
      return s.averaged > 0 ? YAML::Node(s.sum_mi / static_cast<double>(s.averaged)) : YAML::Node();
    };
    out["mean_mixing_index"] = mean(sizes_.front());
    for (const auto& s : sizes_) {
      out["mean_mixing_index_by_cell_size"][s.label] = mean(s);
      out["samples_averaged_by_cell_size"][s.label] = s.averaged;
      if (labelled_) {
        YAML::Node edges(YAML::NodeType::Sequence);
        for (int k = 0; k < 3; ++k) edges.push_back(s.tiling.edge[k]);
        out["cell_edges_m"][s.label] = edges;
      }
    }
    out["samples"] = samples_;
    out["average_from_s"] = average_from_;
    if (split_used_) out["label_split_m"] = *split_used_;
    out["tracked_particles"] = tracked_;
    out["labelled_particles"] = labelled_;
    return out;
  }

 private:
  // A particle at a sample, as sent to its home rank.
  struct Visit {
    std::int64_t id;
    double x[3];
    double weight;
  };

  // Collective: the particles of the frames of every rank whose home is
  // this rank (in the order of the source ranks).
  std::vector<Visit> route_to_home(const sqdem::ParticleFrame& frame) const {
    std::vector<std::vector<Visit>> to(static_cast<std::size_t>(comm_->ranks()));
    for (std::size_t i = 0; i < frame.size(); ++i)
      to[static_cast<std::size_t>(comm_->home_of(frame.id(i)))].push_back(
          {frame.id(i),
           {frame.position(i, 0), frame.position(i, 1), frame.position(i, 2)},
           volume_fraction_ ? particle_volume(frame, i) : 1.0});
    if (comm_->ranks() == 1) return std::move(to[0]);  // no copy through the exchange
    return comm_->route(to);
  }

  struct CellSize {
    std::string label;
    Vec3 requested;
    sqdem::analysis::CellTiling tiling;  // fixed at the first sample
    double sum_mi = 0.0;
    long averaged = 0;
    std::string where;  // deck location of its `size` (empty: the default size)
  };

  double particle_volume(const sqdem::ParticleFrame& frame, std::size_t i) const {
    const int shape = frame.shape.extent(0) == frame.size() ? frame.shape(i) : -1;
    if (shape < 0 || static_cast<std::size_t>(shape) >= frame.shape_volume.size())
      throw std::runtime_error("lacey observer '" + name_ +
                               "': concentration: volume needs the volume of shape " + std::to_string(shape) +
                               " of particle " + std::to_string(frame.id(i)) +
                               " at t = " + std::to_string(frame.time) + " s, but the frame lists " +
                               std::to_string(frame.shape_volume.size()) + " shape volumes");
    return frame.shape_volume[static_cast<std::size_t>(shape)];
  }

  // Median of one coordinate over every rank's particles: half of them lie
  // strictly above it (for an even count of distinct values). Collective.
  double median(const sqdem::ParticleFrame& frame, int axis, long n_all) const {
    std::vector<double> v(frame.size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = frame.position(i, axis);
    const long m = n_all / 2;
    const double upper = sqdem::analysis::kth_smallest(*comm_, v, m);
    return n_all % 2 ? upper : 0.5 * (sqdem::analysis::kth_smallest(*comm_, v, m - 1) + upper);
  }

  // Collective: each rank labels its own particles and sends the labels to
  // their home ranks.
  void label_particles(const sqdem::ParticleFrame& frame) {
    const std::size_t n = frame.size();
    const long n_all = comm_->sum(static_cast<long>(n));
    if (n_all == 0)
      throw std::runtime_error("lacey observer '" + name_ + "': the first sample (t = " +
                               std::to_string(frame.time) + " s) has no particles to label");
    const int axis = rule_ == Rule::Height ? 2 : 0;
    if (rule_ == Rule::Height || rule_ == Rule::Side)
      split_used_ = split_ ? *split_ : median(frame, axis, n_all);
    struct Label {
      std::int64_t id;
      int label;
    };
    std::vector<std::vector<Label>> to(static_cast<std::size_t>(comm_->ranks()));
    long tracked_here = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 x{frame.position(i, 0), frame.position(i, 1), frame.position(i, 2)};
      bool tracked = false;
      switch (rule_) {
        case Rule::Height:
        case Rule::Side:
          tracked = x[axis] > *split_used_;
          break;
        case Rule::Region:
          tracked = true;
          for (int k = 0; k < 3; ++k)
            tracked = tracked && x[k] >= label_box_.first[k] && x[k] <= label_box_.second[k];
          break;
        case Rule::Colour:
          if (frame.colour.extent(0) != n)
            throw std::runtime_error("lacey observer '" + name_ +
                                     "': by: colour but the frame carries no colours");
          tracked = frame.colour(i) == tracked_colour_;
          break;
      }
      to[static_cast<std::size_t>(comm_->home_of(frame.id(i)))].push_back({frame.id(i), tracked ? 1 : 0});
      if (tracked) ++tracked_here;
    }
    for (const Label& l : comm_->route(to))
      if (!labels_.emplace(l.id, l.label).second)
        throw std::runtime_error("lacey observer '" + name_ + "': particle id " + std::to_string(l.id) +
                                 " appears twice in the frame at t = " + std::to_string(frame.time) + " s");
    tracked_ = comm_->sum(tracked_here);
    const auto region = region_ ? *region_ : std::make_pair(frame.box.lower, frame.box.upper);
    for (auto& s : sizes_) {
      try {
        s.tiling = sqdem::analysis::CellTiling::fit(region.first, region.second, s.requested);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error("lacey observer '" + name_ + "', cell size " + s.label + ": " + e.what());
      }
    }
    labelled_ = n_all;
  }

  std::string name_;
  double every_, average_from_;
  Rule rule_ = Rule::Height;
  std::optional<double> split_, split_used_;
  std::pair<Vec3, Vec3> label_box_;
  int tracked_colour_ = 1;
  std::optional<std::pair<Vec3, Vec3>> region_;
  std::vector<CellSize> sizes_;
  sqdem::analysis::LaceyOptions options_;
  bool volume_fraction_ = false;

  long labelled_ = 0;  // particles labelled, over every rank (0: not yet)
  std::unordered_map<std::int64_t, int> labels_;
  long tracked_ = 0, samples_ = 0;
  std::unique_ptr<sqdem::io::CsvWriter> csv_;
  const sqdem::ObserverComm* comm_ = &sqdem::one_rank_comm();
};

}  // namespace

SQDEM_PLUGIN(observer, "lacey", LaceyObserver)
