#include "sqdem/sim/analyze.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "sqdem/deck.hpp"
#include "sqdem/io/particle_snapshots.hpp"
#include "sqdem/io/run_directory.hpp"
#include "sqdem/observer.hpp"
#include "sqdem/sim/deck_schema.hpp"
#include "sqdem/version.hpp"

namespace sqdem::sim {

namespace {

constexpr double kEps = 1e-9;  // of an observer's interval: round-off in due times

// The schedule of a run: an observer samples the first snapshot at or after
// each of its due times k * every (main-phase time starts at 0).
std::vector<double> sample_times(const std::vector<io::SnapshotEntry>& snapshots, double every) {
  std::vector<double> taken;
  double next = 0.0;
  for (const auto& entry : snapshots)
    if (entry.time >= next - kEps * every) {
      taken.push_back(entry.time);
      while (next <= entry.time + kEps * every) next += every;
    }
  return taken;
}

std::string time_list(const std::vector<double>& times) {
  std::string out;
  for (std::size_t k = 0; k < times.size() && k < 6; ++k)
    out += (k ? ", " : "") + io::CsvWriter::number(times[k]);
  return "t = " + out + (times.size() > 6 ? ", ..." : "") + " s";
}

// Spacing of the stored snapshots: the deck's output.snapshot_interval, or,
// if the analysis deck has none, the median gap between snapshot times.
double snapshot_spacing(const Params& root, const std::vector<io::SnapshotEntry>& snapshots) {
  if (root.has("output") && root.section("output").real("snapshot_interval") > 0.0)
    return root.section("output").real("snapshot_interval");
  std::vector<double> gaps;
  for (std::size_t k = 1; k < snapshots.size(); ++k)
    gaps.push_back(snapshots[k].time - snapshots[k - 1].time);
  if (gaps.empty()) return 0.0;
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<long>(gaps.size() / 2), gaps.end());
  return gaps[gaps.size() / 2];
}

}  // namespace

int analyze(const AnalyzeOptions& options, Registry& registry) {
  const auto start = std::chrono::steady_clock::now();
  const Deck deck = Deck::load_file(options.deck_file, deck_schema(), registry, options.overrides);
  const Params& root = deck.root();
  std::vector<std::unique_ptr<Observer>> observers;
  std::vector<Params> observer_params;  // of the observers kept, for located messages
  std::vector<std::string> skipped;     // gas-phase observers: snapshots hold particles only
  for (const Params& o : root.list("observers")) {
    auto observer = registry.create<Observer>("observer", o);
    if (observer->needs_gas())
      skipped.push_back(o.where("model") + ": '" + observer->name() + "' samples the gas phase");
    else {
      observers.push_back(std::move(observer));
      observer_params.push_back(o);
    }
  }
  if (observers.empty())
    throw ParamError(root.where() + (skipped.empty()
                                         ? ": the deck names no observers to run"
                                         : ": every observer of the deck samples the gas phase, and "
                                           "`sqdem analyze` reads particle snapshots only"));
  if (!root.has("domain")) throw ParamError(root.where() + ": analysis needs the deck's 'domain' (the box)");
  const auto snapshots = io::list_snapshots(options.from);
  if (snapshots.empty())
    throw std::runtime_error(options.from +
                             " holds no particle snapshots (particles/snapshot_*.h5); run with "
                             "output.snapshot_interval > 0");

  // An observer whose interval is not a multiple of the snapshots' would
  // sample other times than in a run, and fewer: its statistics would change.
  std::vector<std::string> resampled;
  const double spacing = snapshot_spacing(root, snapshots);
  for (std::size_t k = 0; k < observers.size(); ++k) {
    const double every = observers[k]->interval();
    const double ratio = spacing > 0.0 ? every / spacing : 1.0;
    if (std::fabs(ratio - std::round(ratio)) <= 1e-6 * ratio && std::round(ratio) >= 1.0) continue;
    const double last = snapshots.back().time;
    std::vector<double> due;
    for (long n = 0; static_cast<double>(n) * every <= last + kEps * every; ++n)
      due.push_back(static_cast<double>(n) * every);
    const std::vector<double> taken = sample_times(snapshots, every);
    const std::string what =
        "observer '" + observers[k]->name() + "' samples every " + io::CsvWriter::number(every) +
        " s, which is not a multiple of the snapshot interval " + io::CsvWriter::number(spacing) + " s of " +
        options.from + ": due " + std::to_string(due.size()) + " times (" + time_list(due) +
        "), it would take the first snapshot at or after each, " + std::to_string(taken.size()) +
        " samples at " + time_list(taken);
    if (!options.resample)
      throw ParamError(observer_params[k].where("every") + ": " + what +
                       "; set its every to a multiple of the snapshot interval, or pass --resample to accept "
                       "these sample times");
    resampled.push_back("warning: " + observer_params[k].where("every") + ": " + what + " (--resample)");
  }
  for (const auto& w : resampled) std::cerr << "sqdem: " << w << "\n";

  const Params domain = root.section("domain");
  Box box;
  const auto lo = domain.reals("lower"), hi = domain.reals("upper");
  box.lower = {lo[0], lo[1], lo[2]};
  box.upper = {hi[0], hi[1], hi[2]};
  for (const auto& d : domain.strings("periodic")) box.periodic[static_cast<std::size_t>(d[0] - 'x')] = true;

  const std::string out_dir = options.out_dir.empty() ? options.from + "/analysis" : options.out_dir;
  {
    std::error_code ec;
    if (std::filesystem::equivalent(out_dir, options.from, ec))
      throw std::runtime_error("--out " + out_dir +
                               " is the run being analysed; write the analysis elsewhere (default: " +
                               options.from + "/analysis)");
  }
  io::RunDirectory out(out_dir, options.overwrite);
  out.write_file("deck.resolved.yaml",
                 "# " + options.deck_file + ", every default filled in\n" + deck.resolved_yaml());
  out.log().line("sqdem " SQDEM_VERSION_STRING ": analysing " + std::to_string(snapshots.size()) +
                 " snapshots of " + options.from);
  for (const auto& s : skipped) out.log().line("skipped " + s + " (particle snapshots hold no gas fields)");
  for (const auto& w : resampled) out.log().line(w);
  // One process: the snapshots hold every particle.
  for (auto& o : observers) o->start(out, one_rank_comm());
  // The same schedule as in a run: an observer samples the first snapshot
  // at or after each of its due times (main-phase time starts at 0).
  std::vector<double> next(observers.size(), 0.0);
  const double eps = kEps;
  for (const auto& entry : snapshots) {
    bool due = false;
    for (std::size_t k = 0; k < observers.size(); ++k)
      due = due || entry.time >= next[k] - eps * observers[k]->interval();
    if (!due) continue;
    const io::Snapshot snapshot = io::read_snapshot(entry.file);
    const ParticleFrame frame = snapshot.frame(box);
    for (std::size_t k = 0; k < observers.size(); ++k)
      if (entry.time >= next[k] - eps * observers[k]->interval()) {
        observers[k]->sample(frame);
        while (next[k] <= entry.time + eps * observers[k]->interval()) next[k] += observers[k]->interval();
      }
  }
  YAML::Node summary(YAML::NodeType::Map);
  summary["sqdem_version"] = SQDEM_VERSION_STRING;
  summary["case"] = root.string("name");
  summary["analysed_run"] = options.from;
  summary["snapshots"] = static_cast<long>(snapshots.size());
  for (auto& o : observers) summary["observers"][o->name()] = o->finish();
  summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.write_summary(summary);
  out.log().line("analysis written to " + out.path().string());
  return 0;
}

}  // namespace sqdem::sim
