#pragma once
// `sqdem analyze DECK --from RUN_DIR`: runs the deck's observers on the
// particle snapshots a run stored, so a user can try another sampling cell
// size or window without rerunning the simulation. Each observer sees the
// snapshots at its own interval, exactly as it would have in the run.
#include <string>
#include <vector>

#include "sqdem/registry.hpp"

namespace sqdem::sim {

struct AnalyzeOptions {
  std::string deck_file;
  std::string from;                    // run directory with particles/snapshot_*.h5
  std::string out_dir;                 // default: <from>/analysis
  std::vector<std::string> overrides;  // --set key.path=value
  bool overwrite = false;
};

int analyze(const AnalyzeOptions& options, Registry& registry);

}  // namespace sqdem::sim
