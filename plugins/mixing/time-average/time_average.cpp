// Time-averaged Eulerian fields on the gas grid over the window
// [start, end] (paper sec. 2.6, Fig. 5: time-averaged voidage and solid
// vertical velocity across the Mueller bed at several heights).
//  - voidage and gas velocity: plain means of the cell values over the samples;
//  - solid velocity: per cell, sum over samples of sum_p V_p v_p divided by
//    the sum over samples of sum_p V_p, over the particles whose centre lies
//    in the cell (V_p = frame.shape_volume[shape]). This is the time average
//    of the cell's particle momentum per solid volume, so a sample with many
//    particles in the cell weighs more than one with few, as in a measurement
//    that averages the velocities of the particles passing a window.
//  - solid_fraction: sum over samples of sum_p V_p / (samples V_cell), the
//    centre-binned solid fraction (the coupling's voidage uses DPVM instead,
//    so it differs from 1 - voidage near steep gradients).
// Cells that no particle centre visited during the window have no solid
// velocity: the CSVs write `nan`, the VTK file writes 0 there and the cell
// field solid_samples (samples in which the cell held a particle centre) is
// 0, so ParaView can threshold them away.
// Outputs, written by finish(): time_average_<name>.vtk (legacy VTK
// STRUCTURED_POINTS, CELL_DATA), monitors/<name>_profile_z<height in mm>.csv
// (y-averaged on the cell plane holding each profile height) and
// monitors/<name>_midplane.csv (the y mid-plane). Without any sample in the
// window nothing is written and the summary's means are null.
// On N ranks each rank sums its own particles per cell; the cells a
// particle visited are combined over the ranks at every sample, the sums at
// finish(), and rank 0 writes the files.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqdem/observer.hpp"
#include "sqdem/registry.hpp"

namespace {

using sqdem::ParamError;
using sqdem::Params;
using sqdem::Schema;
using sqdem::Vec3;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string format_mm(double metres) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", metres * 1e3);
  return buffer;
}

class TimeAverage : public sqdem::Observer {
 public:
  static Schema schema() {
    Schema s("time-average",
             "time-averaged voidage, gas velocity and solid velocity (particle-volume weighted) on the gas "
             "grid over [start, end]; writes time_average_<name>.vtk, y-averaged horizontal profiles "
             "monitors/<name>_profile_z<mm>.csv and the y mid-plane monitors/<name>_midplane.csv");
    s.string("name", std::string("time_average"),
             "instance name: output file names and summary observers.<name>");
    s.real("every", 0.01, "s", "simulated time between samples").greater_than(0.0);
    s.real("start", 0.0, "s", "samples at t >= start are averaged").at_least(0.0);
    s.real("end", std::nullopt, "s", "samples at t <= end are averaged; default: to the end of the run")
        .required = false;
    s.reals("profile_heights", -1, std::vector<double>{}, "m",
            "heights z of the horizontal profiles (each on the cell plane that contains it)");
    return s;
  }

  explicit TimeAverage(const Params& p)
      : name_(p.string("name")),
        every_(p.real("every")),
        start_(p.real("start")),
        end_(p.has("end") ? p.real("end") : std::numeric_limits<double>::infinity()),
        heights_(p.reals("profile_heights")),
        // Only a written key has a location (Params::where throws on a defaulted one).
        heights_where_(heights_.empty() ? p.where() : p.where("profile_heights")) {
    if (!(end_ > start_))
      throw ParamError(p.where("end") + ": the window end (" + std::to_string(end_) +
                       " s) must come after its start (" + std::to_string(start_) + " s)");
    // File names carry the height in mm to 6 digits: two heights must not share one.
    for (std::size_t a = 0; a < heights_.size(); ++a)
      for (std::size_t b = 0; b < a; ++b)
        if (profile_name(heights_[a]) == profile_name(heights_[b]))
          throw ParamError(heights_where_ + ": profile heights " + std::to_string(heights_[b]) + " and " +
                           std::to_string(heights_[a]) + " m would both write monitors/" +
                           profile_name(heights_[a]) + ".csv");
  }

  std::string name() const override { return name_; }
  double interval() const override { return every_; }
  bool needs_gas() const override { return true; }

  void start(const sqdem::io::RunDirectory& run, const sqdem::ObserverComm& comm) override {
    comm_ = &comm;
    if (comm.is_root()) run_ = &run;
  }

  void sample(const sqdem::ParticleFrame& frame) override {
    if (frame.time < start_ || frame.time > end_) return;
    if (frame.gas == nullptr)
      throw std::runtime_error("time-average observer '" + name_ + "': the frame at t = " +
                               std::to_string(frame.time) + " s carries no gas fields (no gas section?)");
    const sqdem::GasFrame& gas = *frame.gas;
    if (samples_ == 0) adopt_grid(gas);
    check_grid(gas, frame.time);

    const std::size_t cells = grid_.size();
    for (std::size_t c = 0; c < cells; ++c) {
      voidage_[c] += gas.voidage[c];
      gas_velocity_[c] += gas.velocity[c];
    }
    std::vector<long> occupied(cells, 0);
    for (std::size_t i = 0; i < frame.size(); ++i) {
      const Vec3 x{frame.position(i, 0), frame.position(i, 1), frame.position(i, 2)};
      const auto c = cell_of(x);
      if (!c) {
        ++particles_outside_;
        continue;
      }
      const double v = particle_volume(frame, i);
      solid_volume_[*c] += v;
      solid_momentum_[*c] += v * Vec3{frame.velocity(i, 0), frame.velocity(i, 1), frame.velocity(i, 2)};
      occupied[*c] = 1;
    }
    comm_->max(occupied.data(), cells);  // a cell any rank's particle visited
    for (std::size_t c = 0; c < cells; ++c) solid_samples_[c] += occupied[c];
    if (samples_ == 0) first_time_ = frame.time;
    last_time_ = frame.time;
    ++samples_;
  }

  YAML::Node finish() override {
    add_over_ranks();
    const YAML::Node null(YAML::NodeType::Null);
    YAML::Node out(YAML::NodeType::Map);
    out["samples"] = samples_;
    out["start_s"] = start_;
    out["end_s"] = std::isfinite(end_) ? YAML::Node(end_) : null;
    out["first_sample_s"] = samples_ > 0 ? YAML::Node(first_time_) : null;
    out["last_sample_s"] = samples_ > 0 ? YAML::Node(last_time_) : null;
    out["particle_samples_outside_grid"] = particles_outside_;
    YAML::Node profiles(YAML::NodeType::Sequence);
    for (double h : heights_) {
      YAML::Node entry(YAML::NodeType::Map);
      entry["height_m"] = h;
      if (samples_ > 0) {
        const int k = plane_of(h);
        const Plane plane = plane_mean(k);
        entry["plane"] = k;
        entry["mean_voidage"] = plane.voidage;
        entry["mean_solid_velocity_z_m_s"] =
            std::isfinite(plane.solid_velocity_z) ? YAML::Node(plane.solid_velocity_z) : null;
        entry["file"] = "monitors/" + profile_name(h) + ".csv";
      } else {
        entry["mean_voidage"] = null;
        entry["mean_solid_velocity_z_m_s"] = null;
      }
      profiles.push_back(entry);
    }
    out["profiles"] = profiles;
    if (samples_ > 0 && run_ != nullptr) {
      run_->write_file("time_average_" + name_ + ".vtk", vtk());
      for (double h : heights_) write_profile(h);
      write_midplane();
      out["vtk"] = "time_average_" + name_ + ".vtk";
    }
    return out;
  }

 private:
  // The solid sums of every rank's particles on every rank (collective).
  void add_over_ranks() {
    if (comm_->ranks() == 1) return;
    const std::size_t cells = solid_volume_.size();
    std::vector<double> sums(4 * cells);
    for (std::size_t c = 0; c < cells; ++c) {
      sums[4 * c] = solid_volume_[c];
      for (int a = 0; a < 3; ++a) sums[4 * c + 1 + static_cast<std::size_t>(a)] = solid_momentum_[c][a];
    }
    comm_->sum(sums);
    for (std::size_t c = 0; c < cells; ++c) {
      solid_volume_[c] = sums[4 * c];
      solid_momentum_[c] = {sums[4 * c + 1], sums[4 * c + 2], sums[4 * c + 3]};
    }
    particles_outside_ = comm_->sum(particles_outside_);
  }

  struct Plane {
    double voidage, solid_velocity_z;
  };

  void adopt_grid(const sqdem::GasFrame& gas) {
    grid_ = sqdem::GasFrame{};
    grid_.origin = gas.origin;
    grid_.spacing = gas.spacing;
    grid_.cells = gas.cells;
    const std::size_t cells = static_cast<std::size_t>(gas.cells[0]) * gas.cells[1] * gas.cells[2];
    grid_.voidage.assign(cells, 0.0);  // only for grid_.size()
    voidage_.assign(cells, 0.0);
    gas_velocity_.assign(cells, Vec3{});
    solid_volume_.assign(cells, 0.0);
    solid_momentum_.assign(cells, Vec3{});
    solid_samples_.assign(cells, 0);
    const double bottom = gas.origin.z, top = gas.origin.z + gas.cells[2] * gas.spacing.z;
    for (double h : heights_)
      if (!(h >= bottom && h <= top))
        throw ParamError(heights_where_ + ": profile height " + std::to_string(h) +
                         " m lies outside the gas grid (z from " + std::to_string(bottom) + " to " +
                         std::to_string(top) + " m)");
  }

  void check_grid(const sqdem::GasFrame& gas, double time) const {
    bool same =
        gas.cells == grid_.cells && gas.voidage.size() == grid_.size() && gas.velocity.size() == grid_.size();
    for (int a = 0; a < 3; ++a)
      same = same && gas.origin[a] == grid_.origin[a] && gas.spacing[a] == grid_.spacing[a];
    if (!same)
      throw std::runtime_error("time-average observer '" + name_ +
                               "': the gas grid (or its field sizes) at t = " + std::to_string(time) +
                               " s differs from the grid of the first sample");
  }

  std::optional<std::size_t> cell_of(const Vec3& x) const {
    int ijk[3];
    for (int a = 0; a < 3; ++a) {
      const double s = std::floor((x[a] - grid_.origin[a]) / grid_.spacing[a]);
      if (!(s >= 0.0 && s < grid_.cells[a])) return std::nullopt;
      ijk[a] = static_cast<int>(s);
    }
    return grid_.index(ijk[0], ijk[1], ijk[2]);
  }

  // Cell plane holding height h (the top face belongs to the top plane).
  int plane_of(double h) const {
    const int k = static_cast<int>(std::floor((h - grid_.origin.z) / grid_.spacing.z));
    return std::clamp(k, 0, grid_.cells[2] - 1);
  }

  double particle_volume(const sqdem::ParticleFrame& frame, std::size_t i) const {
    const int shape = frame.shape.extent(0) == frame.size() ? frame.shape(i) : -1;
    if (shape < 0 || static_cast<std::size_t>(shape) >= frame.shape_volume.size())
      throw std::runtime_error("time-average observer '" + name_ + "': no volume for shape " +
                               std::to_string(shape) + " of particle " + std::to_string(frame.id(i)) +
                               " at t = " + std::to_string(frame.time) + " s (the frame lists " +
                               std::to_string(frame.shape_volume.size()) + " shape volumes)");
    return frame.shape_volume[static_cast<std::size_t>(shape)];
  }

  double n() const { return static_cast<double>(samples_); }
  double mean_voidage(std::size_t c) const { return voidage_[c] / n(); }
  Vec3 mean_gas_velocity(std::size_t c) const { return gas_velocity_[c] / n(); }
  Vec3 solid_velocity(std::size_t c) const {
    return solid_volume_[c] > 0.0 ? solid_momentum_[c] / solid_volume_[c] : Vec3{kNaN, kNaN, kNaN};
  }

  // Mean voidage over the plane's cells and the plane's volume-weighted solid velocity.
  Plane plane_mean(int k) const {
    double voidage = 0.0, volume = 0.0, momentum = 0.0;
    for (int j = 0; j < grid_.cells[1]; ++j)
      for (int i = 0; i < grid_.cells[0]; ++i) {
        const std::size_t c = grid_.index(i, j, k);
        voidage += mean_voidage(c);
        volume += solid_volume_[c];
        momentum += solid_momentum_[c].z;
      }
    return {voidage / (static_cast<double>(grid_.cells[0]) * grid_.cells[1]),
            volume > 0.0 ? momentum / volume : kNaN};
  }

  std::string profile_name(double h) const { return name_ + "_profile_z" + format_mm(h); }

  // Rows of one x column averaged over the cells (i, j, k) for j in `js`:
  // voidage and gas velocity as plain means, the solid velocity from the
  // summed solid volume and momentum (the same weighting as per cell).
  struct Column {
    double voidage;
    Vec3 gas, solid;
  };
  Column column(int i, int k, const std::vector<int>& js) const {
    Column out{0.0, Vec3{}, Vec3{}};
    double volume = 0.0;
    Vec3 momentum{};
    for (int j : js) {
      const std::size_t c = grid_.index(i, j, k);
      out.voidage += mean_voidage(c);
      out.gas += mean_gas_velocity(c);
      volume += solid_volume_[c];
      momentum += solid_momentum_[c];
    }
    const double m = static_cast<double>(js.size());
    out.voidage /= m;
    out.gas = out.gas / m;
    out.solid = volume > 0.0 ? momentum / volume : Vec3{kNaN, kNaN, kNaN};
    return out;
  }

  void write_profile(double h) const {
    using W = sqdem::io::CsvWriter;
    const int k = plane_of(h);
    std::vector<int> all_j(static_cast<std::size_t>(grid_.cells[1]));
    for (int j = 0; j < grid_.cells[1]; ++j) all_j[static_cast<std::size_t>(j)] = j;
    W csv(run_->monitor_path(profile_name(h)), {"x", "voidage", "solid_velocity_z", "gas_velocity_z"},
          {"m", "-", "m/s", "m/s"});
    for (int i = 0; i < grid_.cells[0]; ++i) {
      const Column col = column(i, k, all_j);
      csv.row({W::number(grid_.centre(i, 0, k).x), W::number(col.voidage), W::number(col.solid.z),
               W::number(col.gas.z)});
    }
  }

  // y = middle of the grid: the middle cell row for odd ny, the mean of the
  // two rows either side of the middle for even ny.
  void write_midplane() const {
    using W = sqdem::io::CsvWriter;
    const int ny = grid_.cells[1];
    const std::vector<int> js = ny % 2 ? std::vector<int>{ny / 2} : std::vector<int>{ny / 2 - 1, ny / 2};
    W csv(run_->monitor_path(name_ + "_midplane"),
          {"x", "z", "voidage", "solid_velocity_x", "solid_velocity_z", "gas_velocity_x", "gas_velocity_z"},
          {"m", "m", "-", "m/s", "m/s", "m/s", "m/s"});
    for (int k = 0; k < grid_.cells[2]; ++k)
      for (int i = 0; i < grid_.cells[0]; ++i) {
        const Column col = column(i, k, js);
        const Vec3 x = grid_.centre(i, 0, k);
        csv.row({W::number(x.x), W::number(x.z), W::number(col.voidage), W::number(col.solid.x),
                 W::number(col.solid.z), W::number(col.gas.x), W::number(col.gas.z)});
      }
  }

  std::string vtk() const {
    const std::size_t cells = grid_.size();
    std::ostringstream s;
    s.precision(10);
    s << "# vtk DataFile Version 3.0\n"
      << "sqdem time-average " << name_ << ": " << samples_ << " samples, t = " << first_time_ << " to "
      << last_time_ << " s\nASCII\nDATASET STRUCTURED_POINTS\n"
      << "DIMENSIONS " << grid_.cells[0] + 1 << " " << grid_.cells[1] + 1 << " " << grid_.cells[2] + 1 << "\n"
      << "ORIGIN " << grid_.origin.x << " " << grid_.origin.y << " " << grid_.origin.z << "\n"
      << "SPACING " << grid_.spacing.x << " " << grid_.spacing.y << " " << grid_.spacing.z << "\n"
      << "CELL_DATA " << cells << "\n";
    s << "SCALARS voidage double 1\nLOOKUP_TABLE default\n";
    for (std::size_t c = 0; c < cells; ++c) s << mean_voidage(c) << "\n";
    s << "VECTORS gas_velocity double\n";
    for (std::size_t c = 0; c < cells; ++c) {
      const Vec3 u = mean_gas_velocity(c);
      s << u.x << " " << u.y << " " << u.z << "\n";
    }
    s << "VECTORS solid_velocity double\n";
    for (std::size_t c = 0; c < cells; ++c) {
      const Vec3 v = solid_volume_[c] > 0.0 ? solid_velocity(c) : Vec3{};  // 0 where solid_samples = 0
      s << v.x << " " << v.y << " " << v.z << "\n";
    }
    s << "SCALARS solid_fraction double 1\nLOOKUP_TABLE default\n";
    const double cell_volume = grid_.spacing.x * grid_.spacing.y * grid_.spacing.z;
    for (std::size_t c = 0; c < cells; ++c) s << solid_volume_[c] / (n() * cell_volume) << "\n";
    s << "SCALARS solid_samples int 1\nLOOKUP_TABLE default\n";
    for (std::size_t c = 0; c < cells; ++c) s << solid_samples_[c] << "\n";
    return s.str();
  }

  std::string name_;
  double every_, start_, end_;
  std::vector<double> heights_;
  std::string heights_where_;
  const sqdem::io::RunDirectory* run_ = nullptr;  // rank 0 only: it writes the files
  const sqdem::ObserverComm* comm_ = &sqdem::one_rank_comm();

  sqdem::GasFrame grid_;  // geometry of the first sample (fields unused)
  std::vector<double> voidage_, solid_volume_;
  std::vector<Vec3> gas_velocity_, solid_momentum_;
  std::vector<long> solid_samples_;
  long samples_ = 0, particles_outside_ = 0;
  double first_time_ = 0.0, last_time_ = 0.0;
};

}  // namespace

SQDEM_PLUGIN(observer, "time-average", TimeAverage)
