#pragma once
// The gas cells a rank's particles need, moved between the gas's
// decomposition and the particles' (issue 16, docs/coupling.md "Multi-rank
// runs"). The gas owns its cells by slabs of z-planes, rank r the planes
// [k_begin_of(r), k_begin_of(r + 1)); the particles of a rank touch a
// window of planes [k0, k1) that need not match its slab (the bed fills
// the lower part of the column, the gas all of it). A CellHalo holds every
// rank's window and moves per-cell fields between slabs and windows with
// one MPI_Alltoallv of the overlaps: the gas fields into each window (for
// the voidage and the interpolation to particles) and the particles'
// per-cell sums back to the slabs' owners (solid volume, drag coefficient,
// momentum source), each cell summed over the windows that hold it, in rank
// order. No rank holds an array of the whole grid.
//
// With particles replicated on every rank (CfdDemCoupler on one
// DemSolver), every window is the whole grid and a sum is not one over
// ranks: each slab takes its own part of the window.
#include <mpi.h>

#include <cstdint>
#include <vector>

#include "sqdem/gas/structured_grid.hpp"

namespace sqdem::coupling {

class CellHalo {
 public:
  CellHalo(const gas::StructuredGrid& grid, bool replicated_particles);
  // This rank's window of planes [k0, k1), 0 <= k0 <= k1 <= nz (collective:
  // every rank learns every window). Replicated particles: ignored.
  void set_window(int k0, int k1);
  int window_begin() const { return window_[2 * rank_]; }
  int window_end() const { return window_[2 * rank_ + 1]; }
  std::int64_t window_first_cell() const { return plane_ * window_begin(); }
  std::int64_t window_cells() const { return plane_ * (window_end() - window_begin()); }
  // `per` doubles per cell. Owned slab -> this rank's window (every window
  // cell gets its owner's value).
  void owned_to_window(const double* owned, int per, double* window) const;
  // Window -> owned slab: each owned cell the sum over the windows that hold it.
  void sum_window_to_owned(const double* window, int per, double* owned) const;
  // Bytes this rank sent in both directions so far (the cost of the seam).
  double bytes_sent() const { return bytes_sent_; }

 private:
  // Planes [begin, end) of rank r's slab and window, and their overlap.
  int slab_begin(int r) const { return slab_[static_cast<std::size_t>(r)]; }
  int slab_end(int r) const { return slab_[static_cast<std::size_t>(r) + 1]; }

  MPI_Comm comm_;
  int rank_ = 0, ranks_ = 1;
  std::int64_t plane_ = 1;
  int nz_ = 1;
  bool replicated_ = false;
  std::vector<int> slab_;    // ranks + 1 plane boundaries
  std::vector<int> window_;  // per rank: k0, k1
  mutable double bytes_sent_ = 0.0;
};

}  // namespace sqdem::coupling
