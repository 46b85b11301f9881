#include "sqdem/sim/run.hpp"

#include <mpi.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>

#include "sqdem/io/checkpoint.hpp"
#include "sqdem/io/run_directory.hpp"
#include "sqdem/sim/deck_schema.hpp"
#include "sqdem/sim/dem_scene.hpp"
#include "sqdem/sim/drag_study.hpp"
#include "sqdem/version.hpp"

namespace sqdem::sim {

namespace {

namespace fs = std::filesystem;

// A directory --restart may continue: one that a run wrote (its log and
// resolved deck are there), so a restart never writes into a stranger's folder.
void check_restart_directory(const std::string& out_dir) {
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !fs::is_empty(out_dir, ec) &&
      !(fs::exists(fs::path(out_dir) / "deck.resolved.yaml", ec) &&
        fs::exists(fs::path(out_dir) / "log.txt", ec)))
    throw std::runtime_error(
        "--restart: " + out_dir +
        " holds files but is not an sqdem run directory (no deck.resolved.yaml and log.txt)");
}

// The newest checkpoint that every rank can read (one file for all ranks,
// written collectively); the damaged ones passed over are described in
// `skipped`.
std::string newest_readable_checkpoint(const fs::path& out_dir, int ranks, std::vector<std::string>& skipped) {
  // One file system: every rank tries the same names in the same order.
  const std::vector<fs::path> candidates = io::checkpoints_newest_first(out_dir);
  for (const fs::path& candidate : candidates) {
    int readable = 1;
    std::string problem;
    try {
      (void)io::read_checkpoint(candidate);
    } catch (const std::exception& e) {
      readable = 0;
      problem = e.what();
    }
    if (ranks > 1) MPI_Allreduce(MPI_IN_PLACE, &readable, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (readable) return candidate.string();
    skipped.push_back(problem.empty() ? candidate.filename().string() + " is unreadable on another rank" : problem);
  }
  throw std::runtime_error("--restart: no readable checkpoint in " + (out_dir / "checkpoints").string() +
                           (skipped.empty() ? std::string() : " (" + skipped.front() + ")"));
}

// The .rank-r folders older versions kept for ranks > 0 (their logs and gas
// slabs): a restart that finished no longer needs them (one that failed
// leaves them, for the build that wrote its checkpoint).
void remove_old_rank_folders(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> old;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().filename().string().rfind(".rank-", 0) == 0) old.push_back(entry.path());
  for (const fs::path& p : old) fs::remove_all(p, ec);
}

}  // namespace

void check_scene(const Params& root, const std::string& /*deck_file*/, Registry& registry) {
  if (root.has("drag_study")) check_drag_study(root.section("drag_study"), registry);
  if (has_dem_scene(root)) prepare_dem_scene(root, registry);
}

int run(const RunOptions& options, Registry& registry) {
  const auto start = std::chrono::steady_clock::now();
  // From here a SIGINT or SIGTERM asks for a checkpoint (the loops check);
  // a second one ends the process at once.
  io::install_checkpoint_signal_handlers();
  if (options.out_dir.empty())
    throw std::runtime_error(
        "--out: the output directory must not be empty ('' would write into the current one)");
  // Validation first: a bad deck throws here and no directory is touched.
  const Deck deck = Deck::load_file(options.deck_file, deck_schema(), registry, options.overrides);
  const Params& root = deck.root();
  // On several MPI ranks the gas and the particles are distributed
  // (docs/distributed-dem.md). Rank 0 writes the run directory, the log and
  // the summary; every rank its part of the checkpoints and snapshots (one
  // file each, collective).
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  // Ranks > 0 write what they must (a log, monitors) to a scratch folder of
  // their own, removed when the run ends; their warnings reach rank 0's log
  // (rank_warnings.hpp).
  struct Scratch {
    std::filesystem::path dir;
    ~Scratch() {
      std::error_code ec;
      if (!dir.empty()) std::filesystem::remove_all(dir, ec);
    }
  } scratch;
  if (rank > 0)
    scratch.dir = std::filesystem::temp_directory_path() /
                  ("sqdem-" + std::to_string(::getpid()) + "-rank-" + std::to_string(rank));
  if (root.has("drag_study")) check_drag_study(root.section("drag_study"), registry);
  // Scene construction checks what the schema cannot (regions, names) and
  // also fails before the output directory is created.
  std::string checkpoint;
  std::vector<std::string> skipped;  // damaged checkpoints a restart passed over
  if (!options.restart.empty()) {
    if (!has_dem_scene(root))
      throw std::runtime_error("--restart: " + options.deck_file + " has no DEM scene");
    check_restart_directory(options.out_dir);
    if (options.restart == "latest") {
      if (io::checkpoints_newest_first(options.out_dir).empty())
        throw std::runtime_error("--restart: no checkpoint in " + options.out_dir + "/checkpoints");
      checkpoint = newest_readable_checkpoint(options.out_dir, ranks, skipped);
    } else {
      checkpoint = options.restart;
    }
  }
  std::shared_ptr<PreparedDemScene> dem_scene;
  if (has_dem_scene(root)) {
    dem_scene = prepare_dem_scene(root, registry, checkpoint);
  }

  // Rank 0 prepares (and with --overwrite clears) the directory first.
  std::optional<io::RunDirectory> primary;
  if (rank == 0) primary.emplace(options.out_dir, options.overwrite, !checkpoint.empty());
  if (ranks > 1) MPI_Barrier(MPI_COMM_WORLD);
  std::optional<io::RunDirectory> replica;
  if (rank > 0) replica.emplace(scratch.dir, true, false, true);
  io::RunDirectory& out = rank == 0 ? *primary : *replica;
  out.write_file("deck.resolved.yaml",
                 "# " + options.deck_file + ", every default filled in\n" + deck.resolved_yaml());
  out.log().line("sqdem " SQDEM_VERSION_STRING ": case '" + root.string("name") + "' from " +
                 options.deck_file);
  for (const auto& s : skipped) out.log().line("WARNING: --restart passes over a damaged checkpoint: " + s);

  YAML::Node summary(YAML::NodeType::Map);
  summary["sqdem_version"] = SQDEM_VERSION_STRING;
  summary["case"] = root.string("name");
  summary["deck"] = options.deck_file;
  long steps = 0;
  double particle_steps = 0.0;
  if (root.has("drag_study"))
    summary["studies"]["drag_study"] = run_drag_study(root.section("drag_study"), registry, out);
  if (dem_scene) {
    YAML::Node dem;
    try {
      dem = run_dem_scene(*dem_scene, root, out);
    } catch (const RunComplete& e) {
      out.log().line("--restart: " + std::string(e.what()));
      return 0;
    }
    steps = dem["steps"].as<long>();
    particle_steps = dem["particle_steps"].as<double>();
    summary["dem"] = dem;
    if (dem["observers"]) summary["observers"] = dem["observers"];
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary["wall_time_s"] = wall;
  summary["steps"] = steps;
  summary["particle_steps_per_s"] = wall > 0.0 ? particle_steps / wall : 0.0;
  out.write_summary(summary);
  if (rank == 0 && !checkpoint.empty()) remove_old_rank_folders(out.path());
  out.log().line("done in " + io::CsvWriter::number(wall) + " s; results in " + out.path().string());
  // A signal after the last check: the results are complete, but the caller
  // asked to stop and learns that it came (never a silent exit 0).
  if (io::checkpoint_requested())
    throw RunInterrupted("signal " + std::to_string(io::checkpoint_signal()) +
                         " arrived after the last step; the run is complete and its results are written");
  return 0;
}

}  // namespace sqdem::sim
