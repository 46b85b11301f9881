// Bed height against time, measured from `bottom` (usually the distributor).
//  - method: percentile: the height below which the fraction `fraction` of
//    the particle centres lie (linear interpolation between order
//    statistics, position (n - 1) fraction in the sorted heights; over the
//    particles of every rank, exactly: analysis::kth_smallest). It is a
//    centre height: the surface layer's particles reach about one
//    semi-axis higher, which is deliberately not added (shape-dependent).
//  - method: voidage: the top face of the highest horizontal cell plane
//    whose plane-mean voidage (mean over the nx * ny cells of the plane) is
//    below voidage_threshold; 0 when no plane is. "Highest" makes a bubble
//    plane inside the bed (mean voidage above the threshold) not cut the bed
//    short. The result is resolved to one cell height.
// The summary reports the first (settled) value and the mean, min and max
// over the samples at t >= average_from.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqdem/analysis/order_statistic.hpp"
#include "sqdem/observer.hpp"
#include "sqdem/registry.hpp"

namespace {

using sqdem::Params;
using sqdem::Schema;

class BedHeight : public sqdem::Observer {
 public:
  static Schema schema() {
    Schema s("bed-height",
             "bed height above `bottom` against time: the `fraction` percentile of the particle-centre "
             "heights (method: percentile), or the top of the highest cell plane whose plane-mean voidage "
             "is below voidage_threshold (method: voidage, needs the gas phase)");
    s.string("name", std::string("bed_height"),
             "instance name: monitors/<name>.csv and summary observers.<name>");
    s.real("every", 0.01, "s", "simulated time between samples").greater_than(0.0);
    s.choice("method", "percentile", {"percentile", "voidage"},
             "percentile: from particle-centre heights; voidage: from the gas voidage field");
    s.real("fraction", 0.99, "-", "method percentile: fraction of particle centres below the bed height")
        .range(0.0, 1.0);
    s.real("voidage_threshold", 0.9, "-", "method voidage: planes with a mean voidage below it are bed")
        .range(0.0, 1.0);
    s.real("bottom", 0.0, "m", "heights are measured from z = bottom");
    s.real("average_from", 0.0, "s", "mean, min and max over the samples at t >= average_from").at_least(0.0);
    return s;
  }

  explicit BedHeight(const Params& p)
      : name_(p.string("name")),
        every_(p.real("every")),
        use_voidage_(p.string("method") == "voidage"),
        fraction_(p.real("fraction")),
        threshold_(p.real("voidage_threshold")),
        bottom_(p.real("bottom")),
        average_from_(p.real("average_from")) {}

  std::string name() const override { return name_; }
  double interval() const override { return every_; }
  bool needs_gas() const override { return use_voidage_; }

  void start(const sqdem::io::RunDirectory& run, const sqdem::ObserverComm& comm) override {
    comm_ = &comm;
    if (!comm.is_root()) return;
    csv_ = std::make_unique<sqdem::io::CsvWriter>(run.monitor_path(name_),
                                                  std::vector<std::string>{"time", "bed_height"},
                                                  std::vector<std::string>{"s", "m"});
  }

  void sample(const sqdem::ParticleFrame& frame) override {
    const double h = use_voidage_ ? voidage_height(frame) : percentile_height(frame);
    if (csv_) csv_->row({sqdem::io::CsvWriter::number(frame.time), sqdem::io::CsvWriter::number(h)});
    if (samples_ == 0) first_ = h;
    ++samples_;
    if (frame.time >= average_from_ && std::isfinite(h)) {
      sum_ += h;
      min_ = std::min(min_, h);
      max_ = std::max(max_, h);
      ++averaged_;
    }
  }

  YAML::Node finish() override {
    csv_.reset();
    YAML::Node out(YAML::NodeType::Map);
    const YAML::Node null(YAML::NodeType::Null);
    auto finite = [&](double v) { return std::isfinite(v) ? YAML::Node(v) : null; };
    out["method"] = use_voidage_ ? "voidage" : "percentile";
    out["samples"] = samples_;
    out["samples_averaged"] = averaged_;
    out["average_from_s"] = average_from_;
    out["first_m"] = samples_ > 0 ? finite(first_) : null;
    out["mean_m"] = averaged_ > 0 ? YAML::Node(sum_ / static_cast<double>(averaged_)) : null;
    out["min_m"] = averaged_ > 0 ? YAML::Node(min_) : null;
    out["max_m"] = averaged_ > 0 ? YAML::Node(max_) : null;
    return out;
  }

 private:
  // NaN for a frame without particles (no bed to measure). Collective.
  double percentile_height(const sqdem::ParticleFrame& frame) const {
    std::vector<double> z(frame.size());
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = frame.unwrapped(i).z;
    const long n = comm_->sum(static_cast<long>(z.size()));
    if (n == 0) return std::numeric_limits<double>::quiet_NaN();
    const double rank = fraction_ * static_cast<double>(n - 1);
    const long below = static_cast<long>(std::floor(rank));
    const double lower = sqdem::analysis::kth_smallest(*comm_, z, below);
    double value = lower;
    if (below + 1 < n) {
      const double upper = sqdem::analysis::kth_smallest(*comm_, z, below + 1);
      value = lower + (rank - static_cast<double>(below)) * (upper - lower);
    }
    return value - bottom_;
  }

  double voidage_height(const sqdem::ParticleFrame& frame) const {
    if (frame.gas == nullptr)
      throw std::runtime_error("bed-height observer '" + name_ + "': method voidage but the frame at t = " +
                               std::to_string(frame.time) + " s carries no gas fields (no gas section?)");
    const sqdem::GasFrame& gas = *frame.gas;
    const int nx = gas.cells[0], ny = gas.cells[1], nz = gas.cells[2];
    for (int k = nz - 1; k >= 0; --k) {
      double sum = 0.0;
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) sum += gas.voidage[gas.index(i, j, k)];
      if (sum / (static_cast<double>(nx) * ny) < threshold_)
        return gas.origin.z + (k + 1) * gas.spacing.z - bottom_;
    }
    return 0.0;
  }

  std::string name_;
  double every_;
  bool use_voidage_;
  double fraction_, threshold_, bottom_, average_from_;
  long samples_ = 0, averaged_ = 0;
  double first_ = 0.0, sum_ = 0.0;
  double min_ = std::numeric_limits<double>::infinity(), max_ = -std::numeric_limits<double>::infinity();
  std::unique_ptr<sqdem::io::CsvWriter> csv_;
  const sqdem::ObserverComm* comm_ = &sqdem::one_rank_comm();
};

}  // namespace

SQDEM_PLUGIN(observer, "bed-height", BedHeight)
