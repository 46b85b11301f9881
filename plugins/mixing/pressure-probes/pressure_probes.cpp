// Gas pressure at named points and pressure drops between pairs of them
// (the differential pressure taps of a fluidized-bed rig, paper sec. 4.1).
// p at a point is the trilinear interpolation of the cell-centred pressure
// (gas_probe.hpp); a drop is p(lower) - p(upper), positive for gas flowing
// upwards through a bed. The summary holds the time means (and for drops
// the standard deviation) over the samples at t >= average_from.
#include <memory>
#include <optional>
#include <set>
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
using sqdem::gas_probe::RunningStats;

// Params::where(key) of a key that was not written (defaulted) throws
// YAML::InvalidNode in this core version; fall back to the section's place.
std::string located(const Params& p, const std::string& key) {
  try {
    return p.where(key);
  } catch (const YAML::Exception&) {
    return p.where() + "." + key;
  }
}

class PressureProbes : public sqdem::Observer {
 public:
  static Schema schema() {
    Schema s("pressure-probes",
             "gas pressure at named points (trilinear interpolation of the cell-centred pressure, clamped to "
             "the outermost cell centres) and pressure drops p(lower) - p(upper) between them; summary: "
             "time means, and the standard deviation of each drop, over t >= average_from");
    s.string("name", std::string("pressure"),
             "instance name: monitors/<name>.csv and summary observers.<name>");
    s.real("every", 0.001, "s", "simulated time between samples").greater_than(0.0);
    Schema probe("probe", "one pressure probe");
    probe.string("name", std::nullopt, "probe name, also its CSV column").is_required();
    probe.reals("point", 3, std::nullopt, "m", "probe position (x, y, z), inside the gas grid");
    s.section_list("probes", probe, "pressure probes; at least one");
    Schema drop("drop", "one pressure drop between two probes");
    drop.string("name", std::nullopt, "drop name (CSV column)").is_required();
    drop.string("lower", std::nullopt, "name of the probe below (upstream)").is_required();
    drop.string("upper", std::nullopt, "name of the probe above (downstream)").is_required();
    s.section_list("drops", drop, "pressure drops p(lower) - p(upper)");
    s.real("average_from", 0.0, "s", "the summary averages the samples at t >= average_from").at_least(0.0);
    return s;
  }

  explicit PressureProbes(const Params& p)
      : name_(p.string("name")), every_(p.real("every")), average_from_(p.real("average_from")) {
    std::set<std::string> columns{"time"};
    std::vector<std::string> probe_names;
    for (const auto& item : p.list("probes")) {
      Probe probe;
      probe.name = item.string("name");
      const auto x = item.reals("point");
      probe.point = Vec3{x[0], x[1], x[2]};
      probe.where = item.where("point");
      if (!columns.insert(probe.name).second)
        throw ParamError(item.where("name") + ": the column name '" + probe.name + "' is used twice");
      probe_names.push_back(probe.name);
      probes_.push_back(probe);
    }
    if (probes_.empty()) throw ParamError(located(p, "probes") + ": give at least one probe {name, point}");
    for (const auto& item : p.list("drops")) {
      Drop drop;
      drop.name = item.string("name");
      if (!columns.insert(drop.name).second)
        throw ParamError(item.where("name") + ": the column name '" + drop.name +
                         "' is used twice (probe and drop names share the CSV header)");
      drop.lower = find_probe(item, "lower", probe_names);
      drop.upper = find_probe(item, "upper", probe_names);
      drops_.push_back(drop);
    }
  }

  std::string name() const override { return name_; }
  double interval() const override { return every_; }
  bool needs_gas() const override { return true; }

  // The gas frame is over all cells on every rank: nothing to reduce; rank 0 writes.
  void start(const sqdem::io::RunDirectory& run, const sqdem::ObserverComm& comm) override {
    if (!comm.is_root()) return;
    std::vector<std::string> columns{"time"}, units{"s"};
    for (const auto& probe : probes_) {
      columns.push_back(probe.name);
      units.push_back("Pa");
    }
    for (const auto& drop : drops_) {
      columns.push_back(drop.name);
      units.push_back("Pa");
    }
    csv_ = std::make_unique<sqdem::io::CsvWriter>(run.monitor_path(name_), columns, units);
  }

  void sample(const sqdem::ParticleFrame& frame) override {
    if (frame.gas == nullptr)
      throw std::runtime_error("pressure-probes observer '" + name_ + "': the frame at t = " +
                               std::to_string(frame.time) + " s carries no gas fields (no gas section?)");
    const sqdem::GasFrame& gas = *frame.gas;
    std::vector<double> p(probes_.size());
    for (std::size_t k = 0; k < probes_.size(); ++k) {
      if (!sqdem::gas_probe::inside(gas, probes_[k].point))
        throw ParamError(probes_[k].where + ": probe '" + probes_[k].name + "' lies outside the gas grid " +
                         grid_text(gas));
      p[k] = sqdem::gas_probe::interpolate(gas, gas.pressure, probes_[k].point);
    }
    const bool averaged = frame.time >= average_from_;
    std::vector<std::string> row{sqdem::io::CsvWriter::number(frame.time)};
    for (std::size_t k = 0; k < probes_.size(); ++k) {
      row.push_back(sqdem::io::CsvWriter::number(p[k]));
      if (averaged) probes_[k].stats.add(p[k]);
    }
    for (auto& drop : drops_) {
      const double dp = p[drop.lower] - p[drop.upper];
      row.push_back(sqdem::io::CsvWriter::number(dp));
      if (averaged) drop.stats.add(dp);
    }
    if (csv_) csv_->row(row);
    ++samples_;
  }

  YAML::Node finish() override {
    csv_.reset();  // renames the CSV into place
    YAML::Node out(YAML::NodeType::Map);
    out["samples"] = samples_;
    out["samples_averaged"] = probes_.front().stats.count;
    out["average_from_s"] = average_from_;
    for (const auto& probe : probes_)
      out["probes"][probe.name]["mean_pa"] =
          probe.stats.count > 0 ? YAML::Node(probe.stats.mean) : YAML::Node(YAML::NodeType::Null);
    for (const auto& drop : drops_) {
      const bool any = drop.stats.count > 0;
      out["drops"][drop.name]["mean_pa"] =
          any ? YAML::Node(drop.stats.mean) : YAML::Node(YAML::NodeType::Null);
      out["drops"][drop.name]["std_pa"] =
          any ? YAML::Node(drop.stats.stddev()) : YAML::Node(YAML::NodeType::Null);
    }
    return out;
  }

 private:
  struct Probe {
    std::string name, where;
    Vec3 point;
    RunningStats stats;
  };
  struct Drop {
    std::string name;
    std::size_t lower = 0, upper = 0;
    RunningStats stats;
  };

  static std::size_t find_probe(const Params& item, const std::string& key,
                                const std::vector<std::string>& names) {
    const std::string wanted = item.string(key);
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == wanted) return k;
    std::string message = item.where(key) + ": no probe is named '" + wanted + "'";
    const std::string near = sqdem::nearest_match(wanted, names);
    if (!near.empty()) {
      message += "; did you mean '" + near + "'?";
    } else {
      message += " (probes:";
      for (const auto& n : names) message += " " + n;
      message += ")";
    }
    throw ParamError(message);
  }

  static std::string grid_text(const sqdem::GasFrame& gas) {
    std::string text = "[";
    for (int a = 0; a < 3; ++a)
      text += (a ? ", " : "") + std::to_string(gas.origin[a]) + ".." +
              std::to_string(gas.origin[a] + gas.cells[a] * gas.spacing[a]);
    return text + "] m";
  }

  std::string name_;
  double every_, average_from_;
  std::vector<Probe> probes_;
  std::vector<Drop> drops_;
  long samples_ = 0;
  std::unique_ptr<sqdem::io::CsvWriter> csv_;
};

}  // namespace

SQDEM_PLUGIN(observer, "pressure-probes", PressureProbes)
