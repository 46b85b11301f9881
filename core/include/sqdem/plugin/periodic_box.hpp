#pragma once
// The periodic box and the minimum-image separation, shared by the broad
// and narrow phases and the fused contact kernels (sphere pairs).
#include <Kokkos_Core.hpp>
#include <cmath>

#include "sqdem/plugin/vec3.hpp"

namespace sqdem::contact {

// Periodic box for the minimum image of x_B - x_A (directions not periodic
// are left alone).
struct PeriodicBox {
  Vec3 length;
  Kokkos::Array<bool, 3> periodic{false, false, false};
};

// Separation vector x_j - x_i under the minimum-image convention,
// d - L round(d / L). Within half a box round() is 0 and d - L * 0 == d
// exactly, so the division and the libm call (not inlined) are skipped for
// |d| < 0.4999 L, where d / L < 0.5 for certain: the same bits, at a
// comparison instead of ~2 divisions per pair (most pairs are close).
KOKKOS_INLINE_FUNCTION Vec3 minimum_image(Vec3 d, const Vec3& length,
                                          const Kokkos::Array<bool, 3>& periodic) {
  for (int k = 0; k < 3; ++k)
    if (periodic[k] && !(std::fabs(d[k]) < 0.4999 * length[k])) {
      const double r = d[k] / length[k];
      if (!(r < 0.5 && r > -0.5)) d[k] -= length[k] * std::round(r);
    }
  return d;
}

}  // namespace sqdem::contact
