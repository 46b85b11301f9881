#pragma once
// Support function, support point and the parametric surface of a
// super-quadric, body frame.
//
// The shape is the unit ball of the nested norm
//   G(x) = || ( ||(x/a, y/b)||_n2 , z/c ) ||_n1
// so its support function h(n) = max_{x in shape} n.x is the dual norm, the
// same nesting with the Hoelder-conjugate exponents m = n/(n-1):
//   h(n) = || ( ||(a nx, b ny)||_m2 , c nz ) ||_m1
// and the support point is grad h(n) (the maximiser, unique for n1, n2 > 1):
//   x* = ( a sgn(nx) (A/P)^(m2-1) (P/h)^(m1-1),
//          b sgn(ny) (B/P)^(m2-1) (P/h)^(m1-1),
//          c sgn(nz) (C/h)^(m1-1) ),   A = a|nx|, B = b|ny|, C = c|nz|, P = ||(A,B)||_m2.
// n need not be unit: h is homogeneous of degree 1, x* of degree 0.
// Ellipsoid: h = sqrt(a^2 nx^2 + b^2 ny^2 + c^2 nz^2), x* = (a^2 nx, b^2 ny, c^2 nz)/h.
//
// Parametric surface (Barr 1981), eta in [-pi/2, pi/2] (latitude, z),
// omega in [-pi, pi] (longitude, xy), signed powers e1 = 2/n1, e2 = 2/n2:
//   x = a cos^e1(eta) cos^e2(omega), y = b cos^e1(eta) sin^e2(omega), z = c sin^e1(eta)
// with outward normal proportional to
//   ( cos^(2-e1)(eta) cos^(2-e2)(omega) / a, cos^(2-e1)(eta) sin^(2-e2)(omega) / b, sin^(2-e1)(eta) / c ).
#include <sqdem/geometry/power.hpp>
#include <sqdem/geometry/superquadric.hpp>

namespace sqdem::geometry {

KOKKOS_INLINE_FUNCTION double support_function(const SuperQuadric& q, const Vec3& n) {
  const double A = q.a * std::fabs(n.x), B = q.b * std::fabs(n.y), C = q.c * std::fabs(n.z);
  if (q.n1 == 2.0 && q.n2 == 2.0) return std::sqrt(A * A + B * B + C * C);
  const double m1 = detail::conjugate_exponent(q.n1), m2 = detail::conjugate_exponent(q.n2);
  return detail::pnorm2(detail::pnorm2(A, B, m2), C, m1);
}

KOKKOS_INLINE_FUNCTION Vec3 support_point(const SuperQuadric& q, const Vec3& n) {
  if (q.n1 == 2.0 && q.n2 == 2.0) {
    const Vec3 an{q.a * q.a * n.x, q.b * q.b * n.y, q.c * q.c * n.z};
    const double h = std::sqrt(q.a * q.a * n.x * n.x + q.b * q.b * n.y * n.y + q.c * q.c * n.z * n.z);
    return h > 0.0 ? an / h : Vec3{0.0, 0.0, 0.0};
  }
  const double A = q.a * std::fabs(n.x), B = q.b * std::fabs(n.y), C = q.c * std::fabs(n.z);
  const double m1 = detail::conjugate_exponent(q.n1), m2 = detail::conjugate_exponent(q.n2);
  const double P = detail::pnorm2(A, B, m2);
  const double h = detail::pnorm2(P, C, m1);
  if (h == 0.0) return {0.0, 0.0, 0.0};
  Vec3 x;
  if (P > 0.0) {
    const double outer = detail::pow_nonneg(P / h, m1 - 1.0);
    x.x = q.a * detail::pow_nonneg(A / P, m2 - 1.0) * outer;
    x.y = q.b * detail::pow_nonneg(B / P, m2 - 1.0) * outer;
  }
  x.z = q.c * detail::pow_nonneg(C / h, m1 - 1.0);
  if (n.x < 0.0) x.x = -x.x;
  if (n.y < 0.0) x.y = -x.y;
  if (n.z < 0.0) x.z = -x.z;
  return x;
}

KOKKOS_INLINE_FUNCTION Vec3 surface_point(const SuperQuadric& q, double eta, double omega) {
  const double e1 = 2.0 / q.n1, e2 = 2.0 / q.n2;
  const double ce = detail::signed_pow(std::cos(eta), e1);
  return {q.a * ce * detail::signed_pow(std::cos(omega), e2),
          q.b * ce * detail::signed_pow(std::sin(omega), e2), q.c * detail::signed_pow(std::sin(eta), e1)};
}

// Unit outward normal at the parametric angles; at the poles (cos eta = 0)
// it is +-z.
KOKKOS_INLINE_FUNCTION Vec3 surface_normal(const SuperQuadric& q, double eta, double omega) {
  const double e1 = 2.0 / q.n1, e2 = 2.0 / q.n2;
  const double ce = detail::signed_pow(std::cos(eta), 2.0 - e1);
  const Vec3 g{ce * detail::signed_pow(std::cos(omega), 2.0 - e2) / q.a,
               ce * detail::signed_pow(std::sin(omega), 2.0 - e2) / q.b,
               detail::signed_pow(std::sin(eta), 2.0 - e1) / q.c};
  return normalized(g);
}

}  // namespace sqdem::geometry
