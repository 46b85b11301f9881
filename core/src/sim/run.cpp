#include "sqdem/sim/run.hpp"

#include <mpi.h>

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

// On several ranks the particles are replicated and only the gas is
// distributed, so a particle scene without gas runs on one rank.
void check_rank_count(const Params& root, const std::string& deck_file) {
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (has_dem_scene(root) && ranks > 1 && !root.has("gas"))
    throw std::runtime_error(deck_file + ": a particle scene without a gas section runs on one MPI rank (" +
                             std::to_string(ranks) +
                             " started): the particles are replicated on every rank, only the gas phase is "
                             "distributed; run sqdem without mpirun");
}

}  // namespace

void check_scene(const Params& root, const std::string& deck_file, Registry& registry) {
  check_rank_count(root, deck_file);
  if (root.has("drag_study")) check_drag_study(root.section("drag_study"), registry);
  if (has_dem_scene(root)) prepare_dem_scene(root, registry);
}

int run(const RunOptions& options, Registry& registry) {
  const auto start = std::chrono::steady_clock::now();
  // Validation first: a bad deck throws here and no directory is touched.
  const Deck deck = Deck::load_file(options.deck_file, deck_schema(), registry, options.overrides);
  const Params& root = deck.root();
  // Scene construction checks what the schema cannot (regions, names) and
  // also fails before the output directory is created.
  std::string checkpoint;
  if (!options.restart.empty()) {
    if (!has_dem_scene(root))
      throw std::runtime_error("--restart: " + options.deck_file + " has no DEM scene");
    if (options.restart == "latest") {
      const auto latest = io::latest_checkpoint(options.out_dir);
      if (!latest)
        throw std::runtime_error("--restart: no checkpoint in " + options.out_dir + "/checkpoints");
      checkpoint = latest->string();
    } else {
      checkpoint = options.restart;
    }
  }
  // On several MPI ranks the gas is distributed and the particles are
  // replicated: every rank holds and advances all of them with the same
  // arithmetic (see docs/coupling.md). Rank 0 writes the run directory; each
  // other rank r writes its log and its part of the checkpoints (its gas
  // slab) to <out>/.rank-r, where a restart on the same rank count finds them.
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  const std::filesystem::path replica_dir =
      std::filesystem::path(options.out_dir) / (".rank-" + std::to_string(rank));
  check_rank_count(root, options.deck_file);
  if (root.has("drag_study")) check_drag_study(root.section("drag_study"), registry);
  std::shared_ptr<PreparedDemScene> dem_scene;
  if (has_dem_scene(root)) {
    if (rank > 0 && !checkpoint.empty()) {
      // The same checkpoint's slab of this rank.
      const std::filesystem::path own = std::filesystem::path(checkpoint).parent_path().parent_path() /
                                        replica_dir.filename() / "checkpoints" /
                                        std::filesystem::path(checkpoint).filename();
      if (!std::filesystem::exists(own))
        throw std::runtime_error("--restart on " + std::to_string(ranks) + " ranks: rank " +
                                 std::to_string(rank) + " has no " + own.string() +
                                 " (a checkpoint restarts on the rank count that wrote it)");
      checkpoint = own.string();
    }
    dem_scene = prepare_dem_scene(root, registry, checkpoint);
  }

  // Rank 0 prepares (and with --overwrite clears) the directory first.
  std::optional<io::RunDirectory> primary;
  if (rank == 0) primary.emplace(options.out_dir, options.overwrite, !checkpoint.empty());
  if (ranks > 1) MPI_Barrier(MPI_COMM_WORLD);
  std::optional<io::RunDirectory> replica;
  if (rank > 0) replica.emplace(replica_dir, true, !checkpoint.empty(), true);
  io::RunDirectory& out = rank == 0 ? *primary : *replica;
  out.write_file("deck.resolved.yaml",
                 "# " + options.deck_file + ", every default filled in\n" + deck.resolved_yaml());
  out.log().line("sqdem " SQDEM_VERSION_STRING ": case '" + root.string("name") + "' from " +
                 options.deck_file);

  YAML::Node summary(YAML::NodeType::Map);
  summary["sqdem_version"] = SQDEM_VERSION_STRING;
  summary["case"] = root.string("name");
  summary["deck"] = options.deck_file;
  long steps = 0;
  double particle_steps = 0.0;
  if (root.has("drag_study"))
    summary["studies"]["drag_study"] = run_drag_study(root.section("drag_study"), registry, out);
  if (dem_scene) {
    YAML::Node dem = run_dem_scene(*dem_scene, root, out);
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
  out.log().line("done in " + io::CsvWriter::number(wall) + " s; results in " + out.path().string());
  return 0;
}

}  // namespace sqdem::sim
