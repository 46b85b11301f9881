#include <sqdem/geometry/elliptic_integrals.hpp>

#include <algorithm>
#include <cmath>

namespace sqdem::geometry {

// Duplication: replace (x,y,z) by ((x+l)/4, ...), l = sqrt(xy)+sqrt(yz)+sqrt(zx),
// which leaves R_F invariant and drives the arguments together; stop when
// the relative spread is below 1e-3, where the fifth-order Taylor series
// about the mean is exact to ~(1e-3)^6.
double carlson_rf(double x, double y, double z) {
  for (int it = 0; it < 100; ++it) {
    const double mean = (x + y + z) / 3.0;
    const double dx = 1.0 - x / mean, dy = 1.0 - y / mean, dz = 1.0 - z / mean;
    if (std::max({std::fabs(dx), std::fabs(dy), std::fabs(dz)}) < 1e-3) {
      const double e2 = dx * dy - dz * dz, e3 = dx * dy * dz;
      return (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / std::sqrt(mean);
    }
    const double sx = std::sqrt(x), sy = std::sqrt(y), sz = std::sqrt(z);
    const double lambda = sx * sy + sy * sz + sz * sx;
    x = 0.25 * (x + lambda);
    y = 0.25 * (y + lambda);
    z = 0.25 * (z + lambda);
  }
  return std::nan("");
}

// Same duplication; R_D picks up 3 * 4^-m / (sqrt(z_m) (z_m + l_m)) per step
// and the series is about the weighted mean (x + y + 3z)/5.
double carlson_rd(double x, double y, double z) {
  double sum = 0.0, scale = 1.0;
  for (int it = 0; it < 100; ++it) {
    const double mean = (x + y + 3.0 * z) / 5.0;
    const double dx = 1.0 - x / mean, dy = 1.0 - y / mean, dz = 1.0 - z / mean;
    if (std::max({std::fabs(dx), std::fabs(dy), std::fabs(dz)}) < 1e-3) {
      const double xy = dx * dy, z2 = dz * dz;
      const double e2 = xy - 6.0 * z2, e3 = (3.0 * xy - 8.0 * z2) * dz, e4 = 3.0 * (xy - z2) * z2,
                   e5 = xy * z2 * dz;
      const double series = 1.0 - 3.0 * e2 / 14.0 + e3 / 6.0 + 9.0 * e2 * e2 / 88.0 - 3.0 * e4 / 22.0 -
                            9.0 * e2 * e3 / 52.0 + 3.0 * e5 / 26.0;
      return 3.0 * sum + scale * series / (mean * std::sqrt(mean));
    }
    const double sx = std::sqrt(x), sy = std::sqrt(y), sz = std::sqrt(z);
    const double lambda = sx * sy + sy * sz + sz * sx;
    sum += scale / (sz * (z + lambda));
    scale *= 0.25;
    x = 0.25 * (x + lambda);
    y = 0.25 * (y + lambda);
    z = 0.25 * (z + lambda);
  }
  return std::nan("");
}

// DLMF 19.21.10: 2 R_G = z R_F - (x-z)(y-z) R_D / 3 + sqrt(xy/z), symmetric
// in x, y, z; taking z as the middle value makes (x-z)(y-z) <= 0 so the
// terms add without cancellation.
double carlson_rg(double x, double y, double z) {
  double v[3] = {x, y, z};
  std::sort(v, v + 3);
  const double lo = v[0], mid = v[1], hi = v[2];
  if (mid == 0.0) return 0.5 * std::sqrt(hi);  // two zero arguments: R_G(0,0,z) = sqrt(z)/2
  return 0.5 * (mid * carlson_rf(lo, hi, mid) - (lo - mid) * (hi - mid) * carlson_rd(lo, hi, mid) / 3.0 +
                std::sqrt(lo * hi / mid));
}

}  // namespace sqdem::geometry
