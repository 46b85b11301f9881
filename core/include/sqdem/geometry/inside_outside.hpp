#pragma once
// Inside-outside function of eq. 4 and its derivatives, body frame:
//   f(x) = (|x/a|^n2 + |y/b|^n2)^(n1/n2) + |z/c|^n1 - 1
// f < 0 inside, 0 on the surface, > 0 outside. f + 1 is positively
// homogeneous of degree n1, so every quantity is evaluated at the point
// scaled by s = max(|x|/a, |y|/b, |z|/c) and scaled back: no overflow or
// underflow for exponents up to kMaxBlockiness.
//
// Axes (x = y = 0 or z = 0 with exponents > 2): the derivatives are the
// continuous limits. The one discontinuous case is the xy block of the
// Hessian on the z axis when n1 = 2 < n2 (its limit depends on the approach
// direction); there the x-axis limit diag(2/a^2, 2/b^2) is returned.
//
// For Newton iterations prefer the gauge G = (f+1)^(1/n1) (Minkowski
// functional of the shape): homogeneous of degree 1, so F = G - 1 behaves
// like a relative radial distance (G(x) = |x| / |surface point along x|)
// whatever n1 is, while f grows like |x|^n1.
#include <sqdem/geometry/power.hpp>
#include <sqdem/geometry/superquadric.hpp>

namespace sqdem::geometry {

// Value, gradient and Hessian of a scalar shape function at one point.
struct ShapeFunction {
  double value = 0.0;
  Vec3 gradient;
  Mat3 hessian;
};

namespace detail {

// f + 1 = s^n1 * phi, grad f = s^(n1-1) * grad, Hess f = s^(n1-2) * hess,
// with phi, grad, hess evaluated at the normalised point x/s.
struct NormalisedShapeFunction {
  double s = 0.0;
  double phi = 0.0;
  Vec3 grad;
  Mat3 hess;
};

KOKKOS_INLINE_FUNCTION NormalisedShapeFunction normalised_inside_outside(const SuperQuadric& q, const Vec3& x,
                                                                         bool want_hessian) {
  NormalisedShapeFunction r;
  const double X = std::fabs(x.x) / q.a, Y = std::fabs(x.y) / q.b, Z = std::fabs(x.z) / q.c;
  double s = X > Y ? X : Y;
  s = s > Z ? s : Z;
  r.s = s;
  const double inv_s = s > 0.0 ? 1.0 / s : 0.0;
  const double Xp = X * inv_s, Yp = Y * inv_s, Zp = Z * inv_s;
  const double sx = x.x < 0.0 ? -1.0 : 1.0, sy = x.y < 0.0 ? -1.0 : 1.0, sz = x.z < 0.0 ? -1.0 : 1.0;
  const double n1 = q.n1, n2 = q.n2;

  // xy part: g = u^(n1/n2), u = Xp^n2 + Yp^n2.
  const double Xm2 = pow_nonneg(Xp, n2 - 2.0), Ym2 = pow_nonneg(Yp, n2 - 2.0);
  const double Xm1 = Xp * Xm2, Ym1 = Yp * Ym2;  // Xp^(n2-1), Yp^(n2-1)
  const double u = Xp * Xm1 + Yp * Ym1;
  double g = 0.0;
  if (u > 0.0) {
    const double up1 = pow_nonneg(u, n1 / n2 - 1.0);  // bounded: u^(p-1) X^(n2-1) <= u^((n1-1)/n2)
    g = up1 * u;
    const double dx = up1 * Xm1, dy = up1 * Ym1;
    r.grad.x = n1 * dx * sx / q.a;
    r.grad.y = n1 * dy * sy / q.b;
    if (want_hessian) {
      // u^(p-2) X^(2n2-2) written as (u^(p-1) X^(n2-1)) (X^(n2-1)/u): each factor finite.
      const double tx = Xm1 / u, ty = Ym1 / u;
      r.hess.m[0][0] = n1 * ((n1 - n2) * dx * tx + (n2 - 1.0) * up1 * Xm2) / (q.a * q.a);
      r.hess.m[1][1] = n1 * ((n1 - n2) * dy * ty + (n2 - 1.0) * up1 * Ym2) / (q.b * q.b);
      r.hess.m[0][1] = r.hess.m[1][0] = n1 * (n1 - n2) * dx * ty * sx * sy / (q.a * q.b);
    }
  } else if (want_hessian && n1 == 2.0) {
    r.hess.m[0][0] = 2.0 / (q.a * q.a);
    r.hess.m[1][1] = 2.0 / (q.b * q.b);
  }

  // z part: |Zp|^n1.
  const double Zm2 = pow_nonneg(Zp, n1 - 2.0), Zm1 = Zp * Zm2;
  r.phi = g + Zp * Zm1;
  r.grad.z = n1 * Zm1 * sz / q.c;
  if (want_hessian) r.hess.m[2][2] = n1 * (n1 - 1.0) * Zm2 / (q.c * q.c);
  return r;
}

}  // namespace detail

// f(x) of eq. 4.
KOKKOS_INLINE_FUNCTION double inside_outside(const SuperQuadric& q, const Vec3& x) {
  if (q.n1 == 2.0 && q.n2 == 2.0) {
    const double X = x.x / q.a, Y = x.y / q.b, Z = x.z / q.c;
    return X * X + Y * Y + Z * Z - 1.0;
  }
  const auto r = detail::normalised_inside_outside(q, x, false);
  return detail::pow_nonneg(r.s, q.n1) * r.phi - 1.0;
}

// f, grad f and Hess f in one pass (the Hessian is the expensive part).
KOKKOS_INLINE_FUNCTION ShapeFunction inside_outside_full(const SuperQuadric& q, const Vec3& x) {
  ShapeFunction out;
  if (q.n1 == 2.0 && q.n2 == 2.0) {
    const double ia2 = 1.0 / (q.a * q.a), ib2 = 1.0 / (q.b * q.b), ic2 = 1.0 / (q.c * q.c);
    out.value = x.x * x.x * ia2 + x.y * x.y * ib2 + x.z * x.z * ic2 - 1.0;
    out.gradient = {2.0 * x.x * ia2, 2.0 * x.y * ib2, 2.0 * x.z * ic2};
    out.hessian.m[0][0] = 2.0 * ia2;
    out.hessian.m[1][1] = 2.0 * ib2;
    out.hessian.m[2][2] = 2.0 * ic2;
    return out;
  }
  const auto r = detail::normalised_inside_outside(q, x, true);
  const double s_n1m2 = detail::pow_nonneg(r.s, q.n1 - 2.0);
  out.value = s_n1m2 * r.s * r.s * r.phi - 1.0;
  out.gradient = (s_n1m2 * r.s) * r.grad;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.hessian.m[i][j] = s_n1m2 * r.hess.m[i][j];
  return out;
}

KOKKOS_INLINE_FUNCTION Vec3 inside_outside_gradient(const SuperQuadric& q, const Vec3& x) {
  if (q.n1 == 2.0 && q.n2 == 2.0)
    return {2.0 * x.x / (q.a * q.a), 2.0 * x.y / (q.b * q.b), 2.0 * x.z / (q.c * q.c)};
  const auto r = detail::normalised_inside_outside(q, x, false);
  return detail::pow_nonneg(r.s, q.n1 - 1.0) * r.grad;
}

KOKKOS_INLINE_FUNCTION Mat3 inside_outside_hessian(const SuperQuadric& q, const Vec3& x) {
  return inside_outside_full(q, x).hessian;
}

// Gauge G(x) = (f(x)+1)^(1/n1): the shape is {G <= 1}, G(t x) = t G(x).
KOKKOS_INLINE_FUNCTION double gauge(const SuperQuadric& q, const Vec3& x) {
  if (q.n1 == 2.0 && q.n2 == 2.0) {
    const double X = x.x / q.a, Y = x.y / q.b, Z = x.z / q.c;
    return std::sqrt(X * X + Y * Y + Z * Z);
  }
  const auto r = detail::normalised_inside_outside(q, x, false);
  return r.s * detail::pow_nonneg(r.phi, 1.0 / q.n1);
}

// F = G - 1 with grad G and Hess G: the well-scaled Newton variant of f.
// At x = 0 (G is a cone point there) gradient and Hessian are returned as 0.
KOKKOS_INLINE_FUNCTION ShapeFunction scaled_inside_outside_full(const SuperQuadric& q, const Vec3& x) {
  ShapeFunction out;
  if (q.n1 == 2.0 && q.n2 == 2.0) {
    const double ia2 = 1.0 / (q.a * q.a), ib2 = 1.0 / (q.b * q.b), ic2 = 1.0 / (q.c * q.c);
    const double G = std::sqrt(x.x * x.x * ia2 + x.y * x.y * ib2 + x.z * x.z * ic2);
    out.value = G - 1.0;
    if (G == 0.0) return out;
    const double iG = 1.0 / G;
    out.gradient = {x.x * ia2 * iG, x.y * ib2 * iG, x.z * ic2 * iG};
    const double d[3] = {ia2, ib2, ic2};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        out.hessian.m[i][j] = ((i == j ? d[i] : 0.0) - out.gradient[i] * out.gradient[j]) * iG;
    return out;
  }
  const auto r = detail::normalised_inside_outside(q, x, true);
  if (r.s == 0.0) {
    out.value = -1.0;
    return out;
  }
  const double in1 = 1.0 / q.n1;
  const double phi_a = detail::pow_nonneg(r.phi, in1 - 1.0);  // phi >= 1: safe
  out.value = r.s * phi_a * r.phi - 1.0;
  out.gradient = (in1 * phi_a) * r.grad;
  const double c1 = in1 * phi_a / r.s;
  const double c2 = in1 * (in1 - 1.0) * phi_a / (r.phi * r.s);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.hessian.m[i][j] = c1 * r.hess.m[i][j] + c2 * r.grad[i] * r.grad[j];
  return out;
}

// The surface point on the ray from the centroid through x (x != 0).
KOKKOS_INLINE_FUNCTION Vec3 radial_projection(const SuperQuadric& q, const Vec3& x) {
  const double G = gauge(q, x);
  return G > 0.0 ? x / G : Vec3{0.0, 0.0, 0.0};
}

}  // namespace sqdem::geometry
