#pragma once
// Bounding volumes of a super-quadric, body frame, centred on the centroid.
//
// Bounding radius R = max |x| over the surface, in closed form. With the
// parametrisation of support.hpp, |x|^2 = C1^e1 rho^2(omega) + c^2 S1^e1
// (C1 = cos^2 eta, S1 = 1 - C1) and rho^2 = a^2 C2^e2 + b^2 S2^e2. For
// e = 2/n <= 1 each maximisation over C in [0, 1] of alpha C^e + beta (1-C)^e
// is a Hoelder dual-norm problem, max = ||(alpha, beta)||_r, r = n/(n-2)
// (r = inf, i.e. max, for n = 2). Hence
//   R^2 = || ( ||(a^2, b^2)||_(n2/(n2-2)) , c^2 ) ||_(n1/(n1-2))
// Ellipsoid: max(a, b, c); cube limit n -> inf: sqrt(a^2 + b^2 + c^2).
#include <sqdem/geometry/power.hpp>
#include <sqdem/geometry/superquadric.hpp>

namespace sqdem::geometry {

KOKKOS_INLINE_FUNCTION double bounding_radius(const SuperQuadric& q) {
  const double inf = HUGE_VAL;
  const double r2 = q.n2 == 2.0 ? inf : q.n2 / (q.n2 - 2.0);
  const double r1 = q.n1 == 2.0 ? inf : q.n1 / (q.n1 - 2.0);
  return std::sqrt(detail::pnorm2(detail::pnorm2(q.a * q.a, q.b * q.b, r2), q.c * q.c, r1));
}

// The tightest body-aligned box: the shape touches x = +-a, y = +-b, z = +-c.
KOKKOS_INLINE_FUNCTION Vec3 obb_half_extents(const SuperQuadric& q) { return {q.a, q.b, q.c}; }

}  // namespace sqdem::geometry
