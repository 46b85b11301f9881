// Solid dispersion coefficients observer (paper sec. 4.3, eqs. 25-26; the
// estimator is defined in sqdem/analysis/dispersion.hpp). Windows overlap:
// every sample closes the window that opened `window` earlier, so a run of
// J samples gives J - m estimates (m = window / every) instead of J / m
// disjoint ones. The past m snapshots (unwrapped positions keyed by id) are
// kept in a ring. On N ranks each particle's positions are routed to its
// home rank (ObserverComm::home_of: id % ranks, which does not move with
// the particle), whose ring holds them; the sums over the matched ids are
// added over the ranks.
#include <cmath>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "sqdem/analysis/dispersion.hpp"
#include "sqdem/observer.hpp"
#include "sqdem/registry.hpp"

namespace {

using sqdem::ParamError;
using sqdem::Params;
using sqdem::Schema;

class DispersionObserver : public sqdem::Observer {
 public:
  static Schema schema() {
    Schema s(
        "dispersion",
        "solid dispersion coefficients D_k = <(r_k(t) - r_k(t - window))^2> / (2 window), k = x, y, z, over "
        "the particles present at both times, positions unwrapped across periodic boundaries (paper eq. 26)");
    s.string("name", std::string("dispersion"),
             "instance name: monitors/<name>.csv and summary observers.<name>");
    s.real("every", 0.01, "s", "simulated time between samples").greater_than(0.0);
    s.real("window", std::nullopt, "s",
           "displacement time dt of eq. 26, a whole multiple of `every`; default one sampling interval. "
           "Windows "
           "overlap: one estimate per sample")
        .greater_than(0.0)
        .required = false;
    s.boolean(
        "subtract_mean_drift", false,
        "false: eq. 26 as printed (a bulk velocity U adds U^2 dt/2); true: subtract the mean displacement "
        "over the particles before squaring");
    s.real("average_from", 0.0, "s", "dispersion_m2_s averages the estimates at t >= average_from")
        .at_least(0.0);
    return s;
  }

  explicit DispersionObserver(const Params& p)
      : name_(p.string("name")),
        every_(p.real("every")),
        window_(p.has("window") ? p.real("window") : every_),
        subtract_drift_(p.boolean("subtract_mean_drift")),
        average_from_(p.real("average_from")),
        window_where_(p.has("window") ? p.where("window") : p.where("every")) {
    const double intervals = window_ / every_;
    const double whole = std::round(intervals);
    if (intervals < 1.0 - 1e-9)
      throw ParamError(p.where("window") + ": window " + std::to_string(window_) +
                       " s is shorter than the sampling interval every = " + std::to_string(every_) + " s");
    if (std::abs(intervals - whole) > 1e-9 * whole)
      throw ParamError(p.where("window") + ": window " + std::to_string(window_) +
                       " s is not a whole multiple of every = " + std::to_string(every_) + " s (" +
                       std::to_string(intervals) + " intervals)");
    intervals_ = static_cast<std::size_t>(whole);
  }

  std::string name() const override { return name_; }
  double interval() const override { return every_; }

  // Positions are sampled after whole main steps: a window shorter than one
  // cannot be measured (eq. 26 would divide a one-step displacement by it).
  void check_scene(const sqdem::ObserverScene& scene) const override {
    if (window_ < scene.sample_step * (1.0 - 1e-9))
      throw ParamError(window_where_ + ": window " + sqdem::io::CsvWriter::number(window_) +
                       " s is shorter than the step " + sqdem::io::CsvWriter::number(scene.sample_step) +
                       " s after which observers are sampled (the gas step of a CFD-DEM scene, else the DEM "
                       "step)");
  }

  void start(const sqdem::io::RunDirectory& run, const sqdem::ObserverComm& comm) override {
    comm_ = &comm;
    if (!comm.is_root()) return;
    csv_ = std::make_unique<sqdem::io::CsvWriter>(
        run.monitor_path(name_), std::vector<std::string>{"time", "D_x", "D_y", "D_z", "window", "particles"},
        std::vector<std::string>{"s", "m^2/s", "m^2/s", "m^2/s", "s", "-"});
  }

  void sample(const sqdem::ParticleFrame& frame) override {
    ring_.push_back(homed_snapshot(frame));
    if (ring_.size() > intervals_ + 1) ring_.pop_front();
    if (ring_.size() < intervals_ + 1) return;  // first window not closed yet (alike on every rank)
    const auto r =
        sqdem::analysis::dispersion_coefficients(ring_.front(), ring_.back(), subtract_drift_, *comm_);
    if (csv_) {
      using W = sqdem::io::CsvWriter;
      csv_->row({W::number(frame.time), W::number(r.coefficient.x), W::number(r.coefficient.y),
                 W::number(r.coefficient.z), W::number(r.dt), std::to_string(r.particles)});
    }
    if (frame.time >= average_from_ && r.particles > 0) {
      sum_ += r.coefficient;
      ++averaged_;
    }
  }

  YAML::Node finish() override {
    csv_.reset();  // renames the CSV into place
    YAML::Node out;
    if (averaged_ > 0) {
      const sqdem::Vec3 mean = sum_ / static_cast<double>(averaged_);
      out["dispersion_m2_s"]["x"] = mean.x;
      out["dispersion_m2_s"]["y"] = mean.y;
      out["dispersion_m2_s"]["z"] = mean.z;
    } else {
      out["dispersion_m2_s"] = YAML::Node();
    }
    out["samples_averaged"] = averaged_;
    out["window_s"] = window_;
    out["average_from_s"] = average_from_;
    out["subtract_mean_drift"] = subtract_drift_;
    return out;
  }

 private:
  // The unwrapped positions of the ids this rank is home to (collective).
  sqdem::analysis::PositionSnapshot homed_snapshot(const sqdem::ParticleFrame& frame) const {
    if (comm_->ranks() == 1) return sqdem::analysis::unwrapped_snapshot(frame);
    struct Record {
      std::int64_t id;
      double x[3];
    };
    std::vector<std::vector<Record>> to(static_cast<std::size_t>(comm_->ranks()));
    for (std::size_t i = 0; i < frame.size(); ++i) {
      const sqdem::Vec3 x = frame.unwrapped(i);
      to[static_cast<std::size_t>(comm_->home_of(frame.id(i)))].push_back({frame.id(i), {x.x, x.y, x.z}});
    }
    const std::vector<Record> mine = comm_->route(to);
    sqdem::ParticleFrameData data(mine.size());
    data.time = frame.time;
    data.step = frame.step;
    data.box = frame.box;
    for (std::size_t i = 0; i < mine.size(); ++i) {
      data.id(i) = mine[i].id;
      for (int k = 0; k < 3; ++k) data.position(i, k) = mine[i].x[k];  // unwrapped already: image 0
    }
    return sqdem::analysis::unwrapped_snapshot(data.frame());
  }

  std::string name_;
  double every_, window_;
  bool subtract_drift_;
  double average_from_;
  std::string window_where_;  // the window key, or `every` when the window defaults to it
  std::size_t intervals_ = 1;
  std::deque<sqdem::analysis::PositionSnapshot> ring_;
  sqdem::Vec3 sum_{0, 0, 0};
  long averaged_ = 0;
  std::unique_ptr<sqdem::io::CsvWriter> csv_;
  const sqdem::ObserverComm* comm_ = &sqdem::one_rank_comm();
};

}  // namespace

SQDEM_PLUGIN(observer, "dispersion", DispersionObserver)
