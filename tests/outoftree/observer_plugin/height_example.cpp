// Mean and lowest centre height of the particles, optionally only of those
// below a height z_max: monitors/<name>.csv per sample and, in
// summary.json, observers.<name>.{samples, mean_height_m, lowest_height_m}
// of the last sample. On N MPI ranks each rank's frame holds the particles
// it owns: the count, sum and lowest height are reduced over the ranks
// (ObserverComm, no MPI here), and rank 0 writes the CSV.
#include <sqdem/plugin/observer.hpp>
#include <sqdem/plugin/registration.hpp>

#include <algorithm>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace {

class HeightExample : public sqdem::Observer {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s("height-example", "mean and lowest particle centre height");
    // Every observer declares its own `name` and `every`.
    s.string("name", std::string("height"), "name of this observer (CSV file and summary key)");
    s.real("every", 0.01, "s", "sampling interval").greater_than(0.0);
    // Optional without a default: absent means "all particles".
    s.real("z_max", std::nullopt, "m", "count only particles whose centre is below (absent: all)").required =
        false;
    return s;
  }

  explicit HeightExample(const sqdem::Params& p)
      : name_(p.string("name")),
        every_(p.real("every")),
        z_max_(p.has("z_max") ? p.real("z_max") : std::numeric_limits<double>::infinity()) {}

  std::string name() const override { return name_; }
  double interval() const override { return every_; }

  void start(const sqdem::io::RunDirectory& run, const sqdem::ObserverComm& comm) override {
    comm_ = &comm;
    if (!comm.is_root()) return;
    csv_ = std::make_unique<sqdem::io::CsvWriter>(
        run.monitor_path(name_), std::vector<std::string>{"time", "count", "mean_z", "lowest_z"},
        std::vector<std::string>{"s", "-", "m", "m"});
  }

  void sample(const sqdem::ParticleFrame& f) override {
    double sum = 0.0;
    double lowest = std::numeric_limits<double>::infinity();
    long count = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const double z = f.position(i, 2);
      if (!(z < z_max_)) continue;
      sum += z;
      lowest = std::min(lowest, z);
      ++count;
    }
    sum = comm_->sum(sum);  // every rank makes the same calls
    lowest_ = comm_->min(lowest);
    count_ = static_cast<std::size_t>(comm_->sum(count));
    mean_ = count_ > 0 ? sum / static_cast<double>(count_) : 0.0;
    ++samples_;
    if (csv_)
      csv_->row({sqdem::io::CsvWriter::number(f.time), std::to_string(count_),
                 sqdem::io::CsvWriter::number(mean_), sqdem::io::CsvWriter::number(lowest_)});
  }

  YAML::Node finish() override {
    csv_.reset();  // closes monitors/<name>.csv (renamed into place)
    YAML::Node out(YAML::NodeType::Map);
    out["samples"] = samples_;
    out["particles"] = static_cast<long>(count_);
    out["mean_height_m"] = mean_;
    out["lowest_height_m"] = lowest_;
    return out;
  }

 private:
  std::string name_;
  double every_, z_max_;
  std::unique_ptr<sqdem::io::CsvWriter> csv_;
  const sqdem::ObserverComm* comm_ = &sqdem::one_rank_comm();
  long samples_ = 0;
  std::size_t count_ = 0;
  double mean_ = 0.0, lowest_ = 0.0;
};

}  // namespace

SQDEM_PLUGIN(observer, "height-example", HeightExample)
