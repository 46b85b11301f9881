#pragma once
// Warnings of every MPI rank in rank 0's log (private to core/src/sim).
// Rank 0 writes the run directory's log; every other rank keeps its log in a
// scratch folder of its own (sim/run.cpp). At the run loop's poll points the
// WARNING and ERROR lines another rank wrote since the last one reach rank 0,
// which logs each ("rank r: ...") unless it logged the same text itself:
// most warnings are decided from values summed over the ranks and are
// written by every rank alike. The lines are read back from each rank's log
// file, so warnings of plugins (observers) are forwarded as well.
#include <mpi.h>

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "sqdem/io/run_directory.hpp"

namespace sqdem::sim {

class RankWarnings {
 public:
  RankWarnings(io::RunDirectory& run, MPI_Comm comm);
  // Whether this rank has warning lines rank 0 has not seen (cheap when the
  // log has not grown: a file size).
  bool pending();
  // Sends them to rank 0, which logs them (collective).
  void forward();
  // `text` of every rank in rank 0's log, "rank r: text" for r > 0
  // (collective): a rank's own share of the work, say.
  void log_every_rank(const std::string& text);

 private:
  void read_new_lines();
  io::RunDirectory& run_;
  MPI_Comm comm_;
  int rank_ = 0, ranks_ = 1;
  std::uintmax_t read_ = 0;              // bytes of this rank's log read so far
  std::vector<std::string> waiting_;    // this rank's warnings not yet sent
  std::set<std::string> seen_;          // rank 0: warning texts already in its log
};

}  // namespace sqdem::sim
