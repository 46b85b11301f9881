// The seam between the gas's z-slabs and the particles' cell windows
// (coupling/cell_halo.hpp) on 1-4 ranks (3 and 4 oversubscribed), against
// references computed here from the cell indices alone:
//  - every window cell receives its owner's value of a field that is a
//    known function of the global cell index (exact: values are moved, not
//    computed);
//  - each owned cell's sum over the windows is the sum of what every rank
//    put there, here each rank r adding (r + 1) to every cell of its window,
//    so a cell held by the windows of the ranks R gets sum_{r in R} (r + 1)
//    (exact in doubles: small integers), and nothing is lost or added
//    (the total over all owned cells equals the total over all windows);
//  - an empty window (a rank without particles) and a window over the
//    whole grid work;
//  - with replicated particles a "sum" takes the own slab of the window.
#include <gtest/gtest.h>
#include <mpi.h>

#include <vector>

#include "sqdem/coupling/cell_halo.hpp"

namespace {

using namespace sqdem;

int rank_of() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
int size_of() {
  int r = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &r);
  return r;
}

gas::StructuredGrid grid() { return gas::StructuredGrid({0, 0, 0}, {0.3, 0.2, 1.3}, 3, 2, 13, MPI_COMM_WORLD); }

// Rank r's window of planes for the tests: staggered, overlapping each
// other and the slabs differently; the last rank's is empty on 3+ ranks.
std::pair<int, int> window_of(int r, int ranks, int nz) {
  if (ranks >= 3 && r == ranks - 1) return {0, 0};
  const int k0 = (r * nz) / (ranks + 1);
  return {k0, std::min(nz, k0 + nz / 2 + 1)};
}

TEST(CellHalo, OwnedValuesReachEveryWindowCell) {
  const gas::StructuredGrid g = grid();
  coupling::CellHalo halo(g, false);
  const auto [k0, k1] = window_of(rank_of(), size_of(), g.nz());
  halo.set_window(k0, k1);
  const int per = 3;
  std::vector<double> owned(static_cast<std::size_t>(g.num_owned_cells() * per));
  for (std::int64_t l = 0; l < g.num_owned_cells(); ++l)
    for (int c = 0; c < per; ++c)
      owned[static_cast<std::size_t>(l * per + c)] = 10.0 * static_cast<double>(g.global_of_local(l)) + c;
  std::vector<double> window(static_cast<std::size_t>(halo.window_cells() * per), -1.0);
  halo.owned_to_window(owned.data(), per, window.data());
  for (std::int64_t w = 0; w < halo.window_cells(); ++w)
    for (int c = 0; c < per; ++c)
      ASSERT_EQ(window[static_cast<std::size_t>(w * per + c)],
                10.0 * static_cast<double>(halo.window_first_cell() + w) + c)
          << "window cell " << w << " on rank " << rank_of();
}

TEST(CellHalo, WindowSumsReachTheOwners) {
  const gas::StructuredGrid g = grid();
  coupling::CellHalo halo(g, false);
  const int me = rank_of(), ranks = size_of();
  const auto [k0, k1] = window_of(me, ranks, g.nz());
  halo.set_window(k0, k1);
  std::vector<double> window(static_cast<std::size_t>(halo.window_cells()), me + 1.0);
  std::vector<double> owned(static_cast<std::size_t>(g.num_owned_cells()), -7.0);
  halo.sum_window_to_owned(window.data(), 1, owned.data());
  const int plane = g.nx() * g.ny();
  for (std::int64_t l = 0; l < g.num_owned_cells(); ++l) {
    const int k = static_cast<int>(g.global_of_local(l) / plane);
    double expected = 0.0;
    for (int r = 0; r < ranks; ++r) {
      const auto [a, b] = window_of(r, ranks, g.nz());
      if (a <= k && k < b) expected += r + 1.0;
    }
    ASSERT_EQ(owned[static_cast<std::size_t>(l)], expected) << "plane " << k << " on rank " << me;
  }
  double sums[2] = {0.0, 0.0};
  for (double v : owned) sums[0] += v;
  for (double v : window) sums[1] += v;
  MPI_Allreduce(MPI_IN_PLACE, sums, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_EQ(sums[0], sums[1]);
}

TEST(CellHalo, ReplicatedParticlesTakeTheOwnSlab) {
  const gas::StructuredGrid g = grid();
  coupling::CellHalo halo(g, true);
  ASSERT_EQ(halo.window_cells(), g.num_global_cells());
  std::vector<double> window(static_cast<std::size_t>(g.num_global_cells()));
  for (std::size_t i = 0; i < window.size(); ++i) window[i] = static_cast<double>(i);
  std::vector<double> owned(static_cast<std::size_t>(g.num_owned_cells()));
  halo.sum_window_to_owned(window.data(), 1, owned.data());
  for (std::int64_t l = 0; l < g.num_owned_cells(); ++l)
    ASSERT_EQ(owned[static_cast<std::size_t>(l)], static_cast<double>(g.global_of_local(l)));
  std::vector<double> back(window.size(), -1.0);
  halo.owned_to_window(owned.data(), 1, back.data());
  EXPECT_EQ(back, window);
}

}  // namespace
