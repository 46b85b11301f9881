// Minimum fluidization velocity by Rhodes' method (paper sec. 4.1, Fig. 7a):
// the inlet superficial velocity is raised in steps (the gas deck's inlet
// schedule) and the pressure drop p(lower) - p(upper) between a probe above
// the distributor and one above the bed is averaged per step. U_mf is where
// the packed-bed branch (dp rising with U) meets the fluidized plateau.
// Rule, on the per-step means:
//  - a step is the run of consecutive samples with the same
//    gas->inlet_superficial_velocity.z (a new step when it changes by more
//    than 1e-9 relative); the first `discard_fraction` of each step's samples
//    (rounded down, at least one sample kept) is the transient and is left out;
//  - the steps are split at the break b that fits best a line dp = a + b U
//    through steps [0, b) (the packed bed) and a constant through [b, N)
//    (the fluidized plateau), at least 2 steps on each side, slope > 0:
//    least squares on the line, absolute deviations about the median on the
//    plateau, so an interlocking overshoot (Fig. 7a) or a noisy last step
//    does not move it; plateau = that median; U_mf must fall between the
//    last packed and the first fluidized step (half a step of slack);
//  - peak_step (informative) is the step with the largest mean dp;
//  - U_mf = (plateau - a) / b. Otherwise umf_m_s is null and `reason` says why.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "gas_probe.hpp"
#include "sqdem/observer.hpp"
#include "sqdem/registry.hpp"

namespace {

using sqdem::ParamError;
using sqdem::Params;
using sqdem::Schema;
using sqdem::Vec3;

class UmfRamp : public sqdem::Observer {
 public:
  static Schema schema() {
    Schema s("umf-ramp",
             "minimum fluidization velocity by Rhodes' method: pressure drop p(lower) - p(upper) averaged "
             "per inlet-velocity step, U_mf where the packed-bed line meets the plateau of the best two-segment fit "
             "(observers.<name>.umf_m_s)");
    s.string("name", std::string("umf"),
             "instance name: monitors/<name>.csv, monitors/<name>_steps.csv, summary observers.<name>");
    s.real("every", 0.001, "s", "simulated time between samples").greater_than(0.0);
    s.reals("lower", 3, std::nullopt, "m", "pressure probe just above the distributor (x, y, z)");
    s.reals("upper", 3, std::nullopt, "m", "pressure probe above the bed surface (x, y, z)");
    s.real("discard_fraction", 0.5, "-",
           "leading fraction of each velocity step's samples left out as the transient")
        .range(0.0, 1.0)
        .max_exclusive = true;
    return s;
  }

  explicit UmfRamp(const Params& p)
      : name_(p.string("name")),
        every_(p.real("every")),
        lower_(to_vec3(p.reals("lower"))),
        upper_(to_vec3(p.reals("upper"))),
        lower_where_(p.where("lower")),
        upper_where_(p.where("upper")),
        discard_fraction_(p.real("discard_fraction")) {
    if (!(upper_.z > lower_.z))
      throw ParamError(p.where("upper") + ": the upper probe (z = " + std::to_string(upper_.z) +
                       " m) must lie above the lower probe (z = " + std::to_string(lower_.z) + " m)");
  }

  std::string name() const override { return name_; }
  double interval() const override { return every_; }
  bool needs_gas() const override { return true; }

  // The gas frame is over all cells on every rank: nothing to reduce; rank 0 writes.
  void start(const sqdem::io::RunDirectory& run, const sqdem::ObserverComm& comm) override {
    if (!comm.is_root()) return;
    run_ = &run;  // also the steps CSV of finish()
    csv_ = std::make_unique<sqdem::io::CsvWriter>(run.monitor_path(name_),
                                                  std::vector<std::string>{"time", "U", "dp"},
                                                  std::vector<std::string>{"s", "m/s", "Pa"});
  }

  void sample(const sqdem::ParticleFrame& frame) override {
    if (frame.gas == nullptr)
      throw std::runtime_error("umf-ramp observer '" + name_ + "': the frame at t = " +
                               std::to_string(frame.time) + " s carries no gas fields (no gas section?)");
    const sqdem::GasFrame& gas = *frame.gas;
    for (const auto& [point, where] : {std::pair{lower_, lower_where_}, std::pair{upper_, upper_where_}})
      if (!sqdem::gas_probe::inside(gas, point))
        throw ParamError(where + ": the probe lies outside the gas grid");
    const double dp = sqdem::gas_probe::interpolate(gas, gas.pressure, lower_) -
                      sqdem::gas_probe::interpolate(gas, gas.pressure, upper_);
    const double u = gas.inlet_superficial_velocity.z;
    add(frame.time, u, dp);
    if (csv_)
      csv_->row({sqdem::io::CsvWriter::number(frame.time), sqdem::io::CsvWriter::number(u),
                 sqdem::io::CsvWriter::number(dp)});
  }

  // The state is the sequence of (time, U, dp) samples, which the monitor
  // rows hold to 10 digits: a restarted ramp fits every step of the phase.
  bool resume(const std::vector<std::filesystem::path>& earlier) override {
    for (const auto& file : earlier)
      for (const auto& row : sqdem::io::read_monitor_rows(file)) {
        if (row.size() != 3)
          throw std::runtime_error(file.string() + ": a umf-ramp monitor row has 3 columns (time, U, dp)");
        add(row[0], row[1], row[2]);
      }
    return true;
  }

  YAML::Node finish() override {
    csv_.reset();
    const YAML::Node null(YAML::NodeType::Null);
    YAML::Node out(YAML::NodeType::Map);
    out["discard_fraction"] = discard_fraction_;

    // Per-step statistics over the kept samples.
    std::vector<StepMean> means;
    for (const auto& step : steps_) {
      const std::size_t n = step.dp.size();
      const std::size_t dropped =
          std::min(n - 1, static_cast<std::size_t>(std::floor(discard_fraction_ * static_cast<double>(n))));
      sqdem::gas_probe::RunningStats stats;
      for (std::size_t k = dropped; k < n; ++k) stats.add(step.dp[k]);
      means.push_back({step.u, stats.mean, stats.stddev(), static_cast<long>(n), stats.count, step.start});
    }
    if (run_ != nullptr) {
      using W = sqdem::io::CsvWriter;
      W csv(run_->monitor_path(name_ + "_steps"), {"U", "mean_dp", "std_dp", "samples_kept"},
            {"m/s", "Pa", "Pa", "-"});
      for (const auto& m : means)
        csv.row({W::number(m.u), W::number(m.mean), W::number(m.std), std::to_string(m.kept)});
    }
    YAML::Node steps(YAML::NodeType::Sequence);
    for (const auto& m : means) {
      YAML::Node s(YAML::NodeType::Map);
      s["u_m_s"] = m.u;
      s["start_s"] = m.start;
      s["mean_dp_pa"] = m.mean;
      s["std_dp_pa"] = m.std;
      s["samples"] = m.samples;
      s["samples_kept"] = m.kept;
      steps.push_back(s);
    }
    out["steps"] = steps;

    const Fit fit = find_umf(means);
    out["umf_m_s"] = fit.umf ? YAML::Node(*fit.umf) : null;
    out["plateau_pa"] = fit.plateau ? YAML::Node(*fit.plateau) : null;
    out["peak_step"] = fit.peak ? YAML::Node(*fit.peak) : null;
    out["plateau_steps"] = fit.plateau_steps;
    out["packed_steps"] = fit.packed_steps;
    out["fit_intercept_pa"] = fit.intercept ? YAML::Node(*fit.intercept) : null;
    out["fit_slope_pa_s_m"] = fit.slope ? YAML::Node(*fit.slope) : null;
    if (!fit.umf) out["reason"] = fit.reason;
    return out;
  }

 private:
  struct Step {
    double u, start;
    std::vector<double> dp;
  };
  struct StepMean {
    double u, mean, std;
    long samples, kept;
    double start;
  };
  struct Fit {
    std::optional<double> umf, plateau, intercept, slope;
    std::optional<long> peak;
    long plateau_steps = 0, packed_steps = 0;
    std::string reason;
  };

  void add(double time, double u, double dp) {
    if (steps_.empty() ||
        std::abs(u - steps_.back().u) > 1e-9 * std::max(std::abs(u), std::abs(steps_.back().u)))
      steps_.push_back(Step{u, time, {}});
    steps_.back().dp.push_back(dp);
  }

  static Vec3 to_vec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

  static Fit find_umf(const std::vector<StepMean>& steps) {
    Fit fit;
    const std::size_t n = steps.size();
    if (n < 4) {
      fit.reason = "only " + std::to_string(n) +
                   " inlet-velocity step(s) sampled; Rhodes' method needs a ramp of at least 4 (2 packed, 2 "
                   "fluidized)";
      return fit;
    }
    std::size_t peak = 0;
    for (std::size_t k = 1; k < n; ++k)
      if (steps[k].mean > steps[peak].mean) peak = k;
    fit.peak = static_cast<long>(peak);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t b = 2; b + 2 <= n; ++b) {
      double m = 0, su = 0, sp = 0, suu = 0, sup = 0;
      for (std::size_t k = 0; k < b; ++k) {
        m += 1;
        su += steps[k].u;
        sp += steps[k].mean;
        suu += steps[k].u * steps[k].u;
        sup += steps[k].u * steps[k].mean;
      }
      const double sxx = suu - su * su / m;
      if (!(sxx > 0.0)) continue;
      const double slope = (sup - su * sp / m) / sxx, intercept = (sp - slope * su) / m;
      if (!(slope > 0.0)) continue;
      std::vector<double> rest;
      for (std::size_t k = b; k < n; ++k) rest.push_back(steps[k].mean);
      std::sort(rest.begin(), rest.end());
      const std::size_t h = rest.size() / 2;
      const double median = rest.size() % 2 ? rest[h] : 0.5 * (rest[h - 1] + rest[h]);
      // The break must be where the line meets the plateau: U_mf between the
      // last packed and the first fluidized step (half a step of slack). A
      // ramp still rising at its end has no such split.
      const double u_mf = (median - intercept) / slope, du = steps[b].u - steps[b - 1].u;
      if (u_mf < steps[b - 1].u - 0.5 * du || u_mf > steps[b].u + 0.5 * du) continue;
      // Cost: squared line residuals plus squared plateau deviations, each
      // capped at 3 median absolute deviations (one outlier step, e.g. the
      // interlocking overshoot, does not pull the break).
      double cost = 0.0;
      for (std::size_t k = 0; k < b; ++k) {
        const double r = steps[k].mean - (intercept + slope * steps[k].u);
        cost += r * r;
      }
      std::vector<double> dev;
      for (double v : rest) dev.push_back(std::abs(v - median));
      std::sort(dev.begin(), dev.end());
      const double mad = dev[dev.size() / 2];
      for (double d : dev) cost += std::min(d, 3.0 * mad + 1e-12) * std::min(d, 3.0 * mad + 1e-12);
      if (cost < best) {
        best = cost;
        fit.plateau = median;
        fit.slope = slope;
        fit.intercept = intercept;
        fit.packed_steps = static_cast<long>(b);
        fit.plateau_steps = static_cast<long>(n - b);
      }
    }
    if (!fit.plateau) {
      fit.reason =
          "no split of the " + std::to_string(n) +
          " steps into a rising packed-bed line (at least 2 steps at distinct velocities) and a plateau "
          "(at least 2): start the ramp lower or extend it";
      return fit;
    }
    fit.umf = (*fit.plateau - *fit.intercept) / *fit.slope;
    return fit;
  }

  std::string name_;
  double every_;
  Vec3 lower_, upper_;
  std::string lower_where_, upper_where_;
  double discard_fraction_;
  const sqdem::io::RunDirectory* run_ = nullptr;
  std::vector<Step> steps_;
  std::unique_ptr<sqdem::io::CsvWriter> csv_;
};

}  // namespace

SQDEM_PLUGIN(observer, "umf-ramp", UmfRamp)
