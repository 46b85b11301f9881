// Lacey mixing index: binning by atomics, then reductions over cells (two
// functions, so a run on N ranks adds the ranks' cells in between)
// (definitions in sqdem/analysis/lacey.hpp).
#include "sqdem/analysis/lacey.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <stdexcept>
#include <string>
#include "sqdem/io/memory_budget.hpp"

namespace sqdem::analysis {

namespace {
std::string count_text(double n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", n);
  return buf;
}
}  // namespace

CellTiling CellTiling::fit(const Vec3& region_lower, const Vec3& region_upper, const Vec3& requested_edge) {
  CellTiling t;
  // Before the per-cell arrays (3 of 8 bytes) are allocated, or a count overflows an int.
  double total = 1.0;
  for (int k = 0; k < 3; ++k)
    total *= std::max(1.0, std::round((region_upper[k] - region_lower[k]) / requested_edge[k]));
  if (total > 0.0) io::check_memory("a sampling grid of " + count_text(total) + " cells", 24.0 * total);
  for (int k = 0; k < 3; ++k) {
    const double length = region_upper[k] - region_lower[k];
    if (!(length > 0.0))
      throw std::invalid_argument("sampling region is empty along axis " + std::to_string(k));
    if (!(requested_edge[k] > 0.0))
      throw std::invalid_argument("sampling-cell edge must be positive along axis " + std::to_string(k));
    const double cells = std::round(length / requested_edge[k]);
    t.count[k] = cells < 1.0 ? 1 : static_cast<int>(cells);
    t.lower[k] = region_lower[k];
    t.upper[k] = region_upper[k];
    t.edge[k] = length / t.count[k];
  }
  return t;
}

LaceyResult lacey_index(const HostPositions& position, const HostLabels& component, const HostWeights& weight,
                        const CellTiling& tiling, const LaceyOptions& options) {
  return lacey_from_cells(lacey_cells(position, component, weight, tiling), options);
}

LaceyCells lacey_cells(const HostPositions& position, const HostLabels& component, const HostWeights& weight,
                       const CellTiling& tiling) {
  using Exec = Kokkos::DefaultHostExecutionSpace;
  const std::size_t n_particles = position.extent(0);
  if (component.extent(0) != n_particles || weight.extent(0) != n_particles)
    throw std::invalid_argument("lacey_index: positions, labels and weights differ in length");
  const std::size_t n_cells = tiling.cells();

  LaceyCells out{Kokkos::View<long*, Kokkos::HostSpace>("lacey_count", n_cells),
                 Kokkos::View<double*, Kokkos::HostSpace>("lacey_w_all", n_cells),
                 Kokkos::View<double*, Kokkos::HostSpace>("lacey_w_tracked", n_cells)};
  const auto count = out.count;
  const auto w_all = out.w_all, w_tracked = out.w_tracked;
  Kokkos::parallel_for(
      "lacey_bin", Kokkos::RangePolicy<Exec>(0, n_particles), KOKKOS_LAMBDA(const std::size_t p) {
        const int label = component(p);
        if (label < 0) return;
        const long cell = tiling.cell_of(position(p, 0), position(p, 1), position(p, 2));
        if (cell < 0) return;
        Kokkos::atomic_add(&count(cell), 1L);
        Kokkos::atomic_add(&w_all(cell), weight(p));
        if (label > 0) Kokkos::atomic_add(&w_tracked(cell), weight(p));
      });
  return out;
}

LaceyResult lacey_from_cells(const LaceyCells& binned, const LaceyOptions& options) {
  using Exec = Kokkos::DefaultHostExecutionSpace;
  const std::size_t n_cells = binned.count.extent(0);
  const auto count = binned.count;
  const auto w_all = binned.w_all, w_tracked = binned.w_tracked;
  // Cells with fewer particles than the threshold, or no weight, are left out.
  const long min_particles = options.min_particles < 1 ? 1 : options.min_particles;
  long cells_used = 0, particles_used = 0;
  double sum_c = 0.0;
  Kokkos::parallel_reduce(
      "lacey_mean", Kokkos::RangePolicy<Exec>(0, n_cells),
      KOKKOS_LAMBDA(const std::size_t c, long& cells, long& particles, double& sum) {
        if (count(c) < min_particles || !(w_all(c) > 0.0)) return;
        cells += 1;
        particles += count(c);
        sum += w_tracked(c) / w_all(c);
      },
      cells_used, particles_used, sum_c);

  LaceyResult r;
  r.cells_used = static_cast<std::size_t>(cells_used);
  r.particles_used = static_cast<std::size_t>(particles_used);
  if (cells_used == 0) return r;
  const double c_mean = sum_c / static_cast<double>(cells_used);
  double sum_sq = 0.0;  // second pass about the mean: no cancellation
  Kokkos::parallel_reduce(
      "lacey_variance", Kokkos::RangePolicy<Exec>(0, n_cells),
      KOKKOS_LAMBDA(const std::size_t c, double& sum) {
        if (count(c) < min_particles || !(w_all(c) > 0.0)) return;
        const double d = w_tracked(c) / w_all(c) - c_mean;
        sum += d * d;
      },
      sum_sq);

  r.c_mean = c_mean;
  r.n_mean = static_cast<double>(particles_used) / static_cast<double>(cells_used);
  r.sigma0_2 = c_mean * (1.0 - c_mean);
  r.sigmar_2 = r.sigma0_2 / r.n_mean;
  const double dof = options.denominator == VarianceDenominator::Cells ? static_cast<double>(cells_used)
                                                                       : static_cast<double>(cells_used - 1);
  r.s2 = dof > 0.0 ? sum_sq / dof : LaceyResult::nan;
  const double range = r.sigma0_2 - r.sigmar_2;
  r.mixing_index = range > 0.0 && std::isfinite(r.s2) ? (r.sigma0_2 - r.s2) / range : LaceyResult::nan;
  return r;
}

}  // namespace sqdem::analysis
