// The observers' reductions over ranks (issue 16), on 1-3 ranks:
//  - MpiObserverComm sums, minima and maxima of arrays, and routes records
//    to the ranks they are addressed to (reference: the values each rank
//    contributed, known to every rank);
//  - kth_smallest over ranks is the k-th of the whole sorted set, for every
//    k, with duplicates, negatives and both zeros (reference: std::sort of
//    the whole set);
//  - dispersion coefficients and Lacey cell sums of a set split over the
//    ranks equal those of the whole set on one rank (to round-off: sums in
//    another order).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "sqdem/analysis/dispersion.hpp"
#include "sqdem/analysis/lacey.hpp"
#include "sqdem/analysis/order_statistic.hpp"
#include "sqdem/sim/mpi_observer_comm.hpp"

namespace {

using namespace sqdem;

TEST(ObserverComm, ReducesArraysOverRanks) {
  const sim::MpiObserverComm comm(MPI_COMM_WORLD);
  const int r = comm.rank(), p = comm.ranks();
  std::vector<double> d{1.0 + r, -2.0 * r};
  std::vector<long> l{r + 1L, 7L};
  comm.sum(d);
  comm.sum(l);
  EXPECT_EQ(d[0], p + 0.5 * p * (p - 1));
  EXPECT_EQ(d[1], -1.0 * p * (p - 1));
  EXPECT_EQ(l[0], p * (p + 1L) / 2);
  EXPECT_EQ(l[1], 7L * p);
  EXPECT_EQ(comm.min(static_cast<double>(r) - 0.5), -0.5);
  EXPECT_EQ(comm.max(static_cast<long>(r)), p - 1L);
  EXPECT_EQ(comm.is_root(), r == 0);
}

TEST(ObserverComm, RoutesRecordsToTheirRanks) {
  const sim::MpiObserverComm comm(MPI_COMM_WORLD);
  const int r = comm.rank(), p = comm.ranks();
  struct Record {
    int from, to;
    double value;
  };
  std::vector<std::vector<Record>> to(static_cast<std::size_t>(p));
  for (int t = 0; t < p; ++t)
    for (int k = 0; k <= t; ++k) to[static_cast<std::size_t>(t)].push_back({r, t, 10.0 * r + k});
  const std::vector<Record> got = comm.route(to);
  ASSERT_EQ(got.size(), static_cast<std::size_t>(p) * static_cast<std::size_t>(r + 1));
  std::size_t i = 0;
  for (int from = 0; from < p; ++from)  // in the order of the source ranks
    for (int k = 0; k <= r; ++k, ++i) {
      EXPECT_EQ(got[i].from, from);
      EXPECT_EQ(got[i].to, r);
      EXPECT_EQ(got[i].value, 10.0 * from + k);
    }
}

std::vector<double> whole_set() {
  std::vector<double> v;
  for (int i = 0; i < 97; ++i) v.push_back(std::sin(1.7 * i) * 3.0 + (i % 5 == 0 ? 1e-300 : 0.0));
  for (double x : {0.0, -0.0, 2.5, 2.5, 2.5, -1e308, 1e308, -4.9e-324}) v.push_back(x);
  return v;
}

TEST(ObserverComm, KthSmallestOverRanksIsTheWholeSetsOrderStatistic) {
  const sim::MpiObserverComm comm(MPI_COMM_WORLD);
  const std::vector<double> all = whole_set();
  std::vector<double> mine;  // every p-th value, rank 0 none of the first few
  for (std::size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>((i * 7) % static_cast<std::size_t>(comm.ranks())) == comm.rank())
      mine.push_back(all[i]);
  std::vector<double> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  for (long k = 0; k < static_cast<long>(all.size()); ++k) {
    const double got = analysis::kth_smallest(comm, mine, k);
    // -0 and +0 are ordered, -0 first; both compare equal to the sorted value.
    EXPECT_EQ(got, sorted[static_cast<std::size_t>(k)]) << "k = " << k;
  }
  EXPECT_THROW(analysis::kth_smallest(comm, mine, static_cast<long>(all.size())), std::invalid_argument);
}

analysis::PositionSnapshot snapshot(double time, double shift, int every, int rank) {
  std::vector<std::int64_t> ids;
  for (std::int64_t id = 0; id < 200; ++id)
    if (static_cast<int>(id % every) == rank) ids.push_back(id);
  analysis::PositionSnapshot s;
  s.time = time;
  s.id = Kokkos::View<std::int64_t*, Kokkos::HostSpace>("id", ids.size());
  s.position = Kokkos::View<double* [3], Kokkos::HostSpace>("x", ids.size());
  for (std::size_t j = 0; j < ids.size(); ++j) {
    s.id(j) = ids[j];
    const double a = static_cast<double>(ids[j]);
    for (int k = 0; k < 3; ++k)
      s.position(j, k) = std::cos(a * (k + 1)) * 1e-3 + shift * std::sin(a + k) + shift;
  }
  return s;
}

TEST(ObserverComm, DispersionOverRanksEqualsOneRank) {
  const sim::MpiObserverComm comm(MPI_COMM_WORLD);
  for (bool drift : {false, true}) {
    const auto whole =
        analysis::dispersion_coefficients(snapshot(0.0, 0.0, 1, 0), snapshot(0.1, 2e-3, 1, 0), drift);
    const auto split =
        analysis::dispersion_coefficients(snapshot(0.0, 0.0, comm.ranks(), comm.rank()),
                                          snapshot(0.1, 2e-3, comm.ranks(), comm.rank()), drift, comm);
    EXPECT_EQ(split.particles, 200u);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(split.coefficient[k], whole.coefficient[k], 1e-14 * std::abs(whole.coefficient[k]));
      EXPECT_NEAR(split.mean_displacement[k], whole.mean_displacement[k], 1e-14 * 2e-3);
    }
  }
}

TEST(ObserverComm, LaceyCellsSummedOverRanksEqualOneRank) {
  const sim::MpiObserverComm comm(MPI_COMM_WORLD);
  const std::size_t n = 300;
  Kokkos::View<double* [3], Kokkos::HostSpace> x("x", n);
  Kokkos::View<int*, Kokkos::HostSpace> label("label", n), mine("mine", n);
  Kokkos::View<double*, Kokkos::HostSpace> w("w", n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) x(i, k) = 0.5 + 0.49 * std::sin(1.3 * static_cast<double>(i) * (k + 1));
    label(i) = x(i, 2) > 0.5 ? 1 : 0;
    mine(i) = static_cast<int>(i % static_cast<std::size_t>(comm.ranks())) == comm.rank() ? label(i) : -1;
    w(i) = 1.0 + 0.1 * static_cast<double>(i % 3);
  }
  const auto tiling = analysis::CellTiling::fit({0, 0, 0}, {1, 1, 1}, {0.25, 0.5, 0.25});
  const analysis::LaceyOptions options;
  const auto whole = analysis::lacey_index(x, label, w, tiling, options);
  const auto cells = analysis::lacey_cells(x, mine, w, tiling);  // unlabelled rows: another rank's
  comm.sum(cells.count.data(), cells.count.extent(0));
  comm.sum(cells.w_all.data(), cells.w_all.extent(0));
  comm.sum(cells.w_tracked.data(), cells.w_tracked.extent(0));
  const auto split = analysis::lacey_from_cells(cells, options);
  EXPECT_EQ(split.cells_used, whole.cells_used);
  EXPECT_EQ(split.particles_used, whole.particles_used);
  EXPECT_NEAR(split.mixing_index, whole.mixing_index, 1e-13);
  EXPECT_NEAR(split.s2, whole.s2, 1e-15);
}

}  // namespace
