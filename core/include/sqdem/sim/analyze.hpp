#pragma once
// `sqdem analyze DECK --from RUN_DIR`: runs the deck's observers on the
// particle snapshots a run stored, so a user can try another sampling cell
// size or window without rerunning the simulation. Each observer sees the
// snapshots at its own interval, exactly as it would have in the run; an
// interval the snapshots cannot give is refused (or, with resample, warned).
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
  // Accept observers whose interval is not a multiple of the snapshot
  // interval (they then sample fewer, later times than in a run; a warning
  // lists them). Without it such an observer is a located error.
  bool resample = false;
};

int analyze(const AnalyzeOptions& options, Registry& registry);

}  // namespace sqdem::sim
