#pragma once
// Lacey mixing index of a two-component bed (Lacey 1954; paper eqs. 23-24
// with the DESIGN.md erratum: eq. 23's sigma_f is eq. 24's sigma_r).
//
// Definitions used here (the paper leaves them open):
//  - Cells tile a box region exactly (CellTiling::fit); a particle belongs to
//    the cell holding its centre. Cells holding fewer than `min_particles`
//    labelled particles are left out; the N cells left are "counted".
//  - c_i: concentration of the tracked component in counted cell i, as a
//    number fraction (every weight 1) or a volume fraction (weight = particle
//    volume): c_i = sum_{p in i} w_p [p tracked] / sum_{p in i} w_p.
//  - c_mean: arithmetic mean of c_i over the counted cells. With it,
//    S^2 = (1/N) sum (c_i - c_mean)^2 <= c_mean (1 - c_mean) for any c_i in
//    [0, 1], with equality exactly when every counted cell is pure, so MI = 0
//    for a segregated bed and MI >= 0 always.
//  - n_mean: mean number of labelled particles per counted cell.
//  - sigma0^2 = c_mean (1 - c_mean), sigma_r^2 = sigma0^2 / n_mean,
//    MI = (sigma0^2 - S^2) / (sigma0^2 - sigma_r^2).
//  - S^2 denominator: N (default, above) or N - 1 as eq. 24 prints it; with
//    N - 1 a segregated bed reads MI = -sigma0^2 / ((N - 1)(sigma0^2 - sigma_r^2)).
// A random mixture with equal cell occupancy n has E[S^2] = (N-1)/N sigma0^2/n,
// i.e. E[MI] = 1 + 1/(N (n - 1)). With unequal occupancy E[S^2] follows the
// mean of 1/n_i, which exceeds 1/n_mean (Jensen), so MI reads slightly below 1.
#include <Kokkos_Core.hpp>
#include <cstddef>
#include <limits>

#include "sqdem/math/vec3.hpp"

namespace sqdem::analysis {

// count_k = max(1, round(L_k / requested_k)) equal cells per axis with edge
// L_k / count_k: the region is covered exactly, with edges as close as
// possible to the requested ones (the actual edges are reported).
struct CellTiling {
  double lower[3] = {0, 0, 0};
  double upper[3] = {1, 1, 1};
  double edge[3] = {1, 1, 1};
  int count[3] = {1, 1, 1};

  // Throws std::invalid_argument for an empty region or a non-positive edge.
  static CellTiling fit(const Vec3& region_lower, const Vec3& region_upper, const Vec3& requested_edge);
  std::size_t cells() const {
    return static_cast<std::size_t>(count[0]) * static_cast<std::size_t>(count[1]) *
           static_cast<std::size_t>(count[2]);
  }
  Vec3 edges() const { return {edge[0], edge[1], edge[2]}; }

  // Cell of a point, -1 outside the region (the upper faces belong to the last cells).
  KOKKOS_INLINE_FUNCTION long cell_of(double x, double y, double z) const {
    const double p[3] = {x, y, z};
    long index[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      if (!(p[k] >= lower[k] && p[k] <= upper[k])) return -1;  // also rejects NaN
      const long i = static_cast<long>((p[k] - lower[k]) / edge[k]);
      index[k] = i < count[k] ? i : count[k] - 1;
    }
    return (index[2] * count[1] + index[1]) * count[0] + index[0];
  }
};

enum class VarianceDenominator { Cells, CellsMinusOne };

struct LaceyOptions {
  long min_particles = 1;  // cells with fewer labelled particles are left out
  VarianceDenominator denominator = VarianceDenominator::Cells;
};

struct LaceyResult {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  // NaN when undefined: no counted cell, a single-component bed
  // (sigma0^2 = 0) or n_mean <= 1 (sigma0^2 = sigma_r^2).
  double mixing_index = nan;
  double s2 = nan, sigma0_2 = nan, sigmar_2 = nan, c_mean = nan, n_mean = nan;
  std::size_t cells_used = 0;
  std::size_t particles_used = 0;  // labelled particles in counted cells
};

using HostPositions = Kokkos::View<const double* [3], Kokkos::HostSpace>;
// component(p): 1 = tracked component, 0 = the other, < 0 = unlabelled (ignored).
using HostLabels = Kokkos::View<const int*, Kokkos::HostSpace>;
using HostWeights = Kokkos::View<const double*, Kokkos::HostSpace>;

// MI of one configuration. `weight` holds 1 for number fractions or the
// particle volumes for volume fractions.
LaceyResult lacey_index(const HostPositions& position, const HostLabels& component, const HostWeights& weight,
                        const CellTiling& tiling, const LaceyOptions& options);

// The same in two parts, so that the per-cell sums of several sets of
// particles (the ranks of a run) can be added before MI is formed:
// per cell, the labelled particles, their weight and the tracked weight.
struct LaceyCells {
  Kokkos::View<long*, Kokkos::HostSpace> count;
  Kokkos::View<double*, Kokkos::HostSpace> w_all, w_tracked;
};
LaceyCells lacey_cells(const HostPositions& position, const HostLabels& component, const HostWeights& weight,
                       const CellTiling& tiling);
LaceyResult lacey_from_cells(const LaceyCells& cells, const LaceyOptions& options);

}  // namespace sqdem::analysis
