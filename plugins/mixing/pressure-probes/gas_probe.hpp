#pragma once
// Point probes into the cell-centred gas fields of a GasFrame, shared by the
// pressure-probes and umf-ramp observers (header-only: each observer is its
// own plugin library). A field value at a point is the trilinear
// interpolation of the eight surrounding cell-centre values; between the
// outermost cell centres and the walls (the half cell next to a boundary)
// the point is clamped onto the outermost centres, i.e. the field is taken
// constant across that half cell, as a wall-adjacent pressure tap would read.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sqdem/observer.hpp"

namespace sqdem::gas_probe {

// True when x lies inside the grid's cells (closed box).
inline bool inside(const GasFrame& gas, const Vec3& x) {
  for (int a = 0; a < 3; ++a) {
    const double lo = gas.origin[a], hi = gas.origin[a] + gas.cells[a] * gas.spacing[a];
    if (!(x[a] >= lo && x[a] <= hi)) return false;
  }
  return true;
}

// Trilinear interpolation of the cell-centred `field` (gas.index order) at x.
inline double interpolate(const GasFrame& gas, const std::vector<double>& field, const Vec3& x) {
  int lower[3];
  double weight[3];  // weight of the upper neighbour along each axis
  for (int a = 0; a < 3; ++a) {
    const int n = gas.cells[a];
    // Position in units of cells, measured from the first cell centre.
    const double s = std::clamp((x[a] - gas.origin[a]) / gas.spacing[a] - 0.5, 0.0, n - 1.0);
    lower[a] = std::min(static_cast<int>(std::floor(s)), std::max(n - 2, 0));
    weight[a] = n > 1 ? s - lower[a] : 0.0;
  }
  double value = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const int di = corner & 1, dj = (corner >> 1) & 1, dk = (corner >> 2) & 1;
    const double w = (di ? weight[0] : 1.0 - weight[0]) * (dj ? weight[1] : 1.0 - weight[1]) *
                     (dk ? weight[2] : 1.0 - weight[2]);
    if (w == 0.0) continue;  // also keeps a one-cell axis from indexing past its end
    value += w * field[gas.index(lower[0] + di, lower[1] + dj, lower[2] + dk)];
  }
  return value;
}

// Running mean and standard deviation (Welford): pressures of ~1e5 Pa
// fluctuating by a few Pa would lose every digit in sum-of-squares form.
struct RunningStats {
  long count = 0;
  double mean = 0.0, m2 = 0.0;
  void add(double v) {
    ++count;
    const double delta = v - mean;
    mean += delta / static_cast<double>(count);
    m2 += delta * (v - mean);
  }
  // Standard deviation of the samples themselves (divisor n): the
  // fluctuation level of the signal, not the error of its mean.
  double stddev() const { return count > 0 ? std::sqrt(m2 / static_cast<double>(count)) : 0.0; }
};

}  // namespace sqdem::gas_probe
