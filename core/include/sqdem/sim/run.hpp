#pragma once
// `sqdem run`: execute a validated deck into a run directory.
#include <string>
#include <vector>

#include "sqdem/deck.hpp"
#include "sqdem/registry.hpp"

namespace sqdem::sim {

struct RunOptions {
  std::string deck_file;
  std::string out_dir;
  std::vector<std::string> overrides;  // --set key.path=value
  bool overwrite = false;
  // Continue a run from a checkpoint: "latest" takes the newest one in
  // out_dir/checkpoints; the run directory is reused and its files kept.
  std::string restart;
};

// Everything `run` refuses before it writes anything, without running:
// the rank count, the drag study, and the DEM scene built in full (walls,
// shapes, insertion, every plugin constructed). What `sqdem check` does
// after validating the deck. Throws located ParamErrors.
void check_scene(const Params& root, const std::string& deck_file, Registry& registry);

// Loads, validates and runs; throws DeckError before anything is written if
// the deck is bad. Returns the process exit code.
int run(const RunOptions& options, Registry& registry);

}  // namespace sqdem::sim
