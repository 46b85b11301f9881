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
};

// Loads, validates and runs; throws DeckError before anything is written if
// the deck is bad. Returns the process exit code.
int run(const RunOptions& options, Registry& registry);

}  // namespace sqdem::sim
