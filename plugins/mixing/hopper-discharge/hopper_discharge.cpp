// Hopper discharge (paper sec. 2.6, Fig. 4): the fraction of particles (by
// number and by mass) still above the outlet level against time, and the
// steady mass discharge rate, a least-squares slope of discharged mass
// against time over the window where the discharged mass fraction lies in
// [fit_from, fit_to] (the steady Beverloo regime, away from the start-up
// transient and the final emptying). On N ranks the mass and count above
// the outlet are summed over the ranks' own particles.
#include <cmath>
#include <memory>
#include <vector>

#include "sqdem/observer.hpp"
#include "sqdem/registry.hpp"

namespace {

class HopperDischarge : public sqdem::Observer {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s("hopper-discharge",
                    "fraction of particles remaining above an outlet level against time, and the steady mass "
                    "discharge rate (observers.<name>.discharge_rate_kg_s)");
    s.string("name", std::string("hopper"), "name of this observer (CSV file and summary key)");
    s.real("every", 0.01, "s", "sampling interval").greater_than(0.0);
    s.real("outlet_z", std::nullopt, "m", "particles with their centre below this height have left");
    s.real("fit_from", 0.2, "-", "discharged mass fraction where the rate fit starts").range(0.0, 1.0);
    s.real("fit_to", 0.8, "-", "discharged mass fraction where the rate fit ends").range(0.0, 1.0);
    return s;
  }

  explicit HopperDischarge(const sqdem::Params& p)
      : name_(p.string("name")),
        every_(p.real("every")),
        outlet_z_(p.real("outlet_z")),
        fit_from_(p.real("fit_from")),
        fit_to_(p.real("fit_to")) {
    if (fit_to_ <= fit_from_) throw sqdem::ParamError(p.where("fit_to") + ": must exceed fit_from");
  }

  std::string name() const override { return name_; }
  double interval() const override { return every_; }

  void start(const sqdem::io::RunDirectory& run, const sqdem::ObserverComm& comm) override {
    comm_ = &comm;
    if (!comm.is_root()) return;
    csv_ = std::make_unique<sqdem::io::CsvWriter>(
        run.monitor_path(name_),
        std::vector<std::string>{"time", "remaining_number_fraction", "remaining_mass_fraction",
                                 "discharged_mass"},
        std::vector<std::string>{"s", "-", "-", "kg"});
  }

  void sample(const sqdem::ParticleFrame& f) override {
    double mass = 0.0;
    long above = 0;
    for (std::size_t i = 0; i < f.size(); ++i)
      if (f.position(i, 2) >= outlet_z_) {
        mass += f.mass(i);
        ++above;
      }
    mass = comm_->sum(mass);
    const std::size_t count = static_cast<std::size_t>(comm_->sum(above));
    if (times_.empty()) {
      initial_mass_ = mass;
      initial_count_ = count;
    }
    const double discharged = initial_mass_ - mass;
    times_.push_back(f.time);
    discharged_.push_back(discharged);
    const double number_fraction =
        initial_count_ ? static_cast<double>(count) / static_cast<double>(initial_count_) : 0.0;
    const double mass_fraction = initial_mass_ > 0.0 ? mass / initial_mass_ : 0.0;
    if (csv_)
      csv_->row({sqdem::io::CsvWriter::number(f.time), sqdem::io::CsvWriter::number(number_fraction),
                 sqdem::io::CsvWriter::number(mass_fraction), sqdem::io::CsvWriter::number(discharged)});
  }

  YAML::Node finish() override {
    csv_.reset();
    YAML::Node out(YAML::NodeType::Map);
    out["initial_particles"] = static_cast<long>(initial_count_);
    out["initial_mass_kg"] = initial_mass_;
    // Least squares of discharged mass on time inside the fit window.
    double n = 0, st = 0, sm = 0, stt = 0, stm = 0;
    for (std::size_t k = 0; k < times_.size(); ++k) {
      const double fraction = initial_mass_ > 0.0 ? discharged_[k] / initial_mass_ : 0.0;
      if (fraction < fit_from_ || fraction > fit_to_) continue;
      n += 1;
      st += times_[k];
      sm += discharged_[k];
      stt += times_[k] * times_[k];
      stm += times_[k] * discharged_[k];
    }
    const double denominator = n * stt - st * st;
    if (n >= 3 && denominator > 0.0) {
      out["discharge_rate_kg_s"] = (n * stm - st * sm) / denominator;
      out["fit_samples"] = static_cast<long>(n);
    } else {
      // Not enough of the discharge was observed: say so rather than invent a rate.
      out["discharge_rate_kg_s"] = "not reached";
      out["fit_samples"] = static_cast<long>(n);
    }
    out["final_remaining_mass_fraction"] =
        initial_mass_ > 0.0 && !discharged_.empty() ? 1.0 - discharged_.back() / initial_mass_ : 0.0;
    return out;
  }

 private:
  std::string name_;
  double every_, outlet_z_, fit_from_, fit_to_;
  std::unique_ptr<sqdem::io::CsvWriter> csv_;
  std::vector<double> times_, discharged_;
  double initial_mass_ = 0.0;
  std::size_t initial_count_ = 0;
  const sqdem::ObserverComm* comm_ = &sqdem::one_rank_comm();
};

}  // namespace

SQDEM_PLUGIN(observer, "hopper-discharge", HopperDischarge)
