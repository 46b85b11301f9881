#pragma once
// Fast kernels for super-quadrics with n1 = n2 = n (the common blocky shapes:
// n = 4, 8, ...). Then eq. 4 is a single p-norm, G(x) = ||(x/a, y/b, z/c)||_n,
// and its dual, the support function, is h(n) = ||(a nx, b ny, c nz)||_m,
// m = n/(n-1). With A_i = a_i |n_i|, t_i = A_i^(1/(n-1)), S = sum A_i t_i:
//   h = S^(1/m) = S / sigma,  sigma = S^(1/n),  support point x_i = sgn(n_i) a_i t_i / sigma,
// so one (n-1)-th root per component and one n-th root, which are square or
// cube roots for n = 2, 3, 4, 5, 7, 9 and repeated square roots for n = 8, 16
// (no pow at all for n = 4 and for the gauge of n = 8). Integer powers are
// repeated multiplications. Same values as support.hpp / inside_outside.hpp
// up to round-off (tests/verification/contact compares both).
#include <sqdem/geometry/superquadric.hpp>

namespace sqdem::geometry {

namespace detail {

KOKKOS_INLINE_FUNCTION bool is_small_integer(double e) { return e >= 0.0 && e <= 24.0 && e == std::floor(e); }

// v^e for v >= 0 and e >= 0; multiplications when e is a small integer.
KOKKOS_INLINE_FUNCTION double int_pow(double v, double e) {
  if (!is_small_integer(e)) return std::pow(v, e);
  double r = 1.0;
  for (int k = static_cast<int>(e); k > 0; --k) r *= v;
  return r;
}

// v^(1/k) for v >= 0 and k >= 1 without pow where square/cube roots do it.
KOKKOS_INLINE_FUNCTION double root(double v, double k) {
  if (k == 1.0) return v;
  if (k == 2.0) return std::sqrt(v);
  if (k == 3.0) return std::cbrt(v);
  if (k == 4.0) return std::sqrt(std::sqrt(v));
  if (k == 6.0) return std::sqrt(std::cbrt(v));
  if (k == 8.0) return std::sqrt(std::sqrt(std::sqrt(v)));
  if (k == 9.0) return std::cbrt(std::cbrt(v));
  if (k == 16.0) return std::sqrt(std::sqrt(std::sqrt(std::sqrt(v))));
  return std::pow(v, 1.0 / k);
}

}  // namespace detail

KOKKOS_INLINE_FUNCTION bool has_equal_exponents(const SuperQuadric& q) { return q.n1 == q.n2; }

// Support value and point of an n1 = n2 shape (body frame) and the
// normalised diagonal D_i = |x_i/a_i|^(n-2) / a_i^2 of Hess G at that point:
// on the tangent plane of the support point, Hess G = (n-1) diag(D)
// (the rank-one part -(n-1) grad G grad G^T / G vanishes there).
struct EqualExponentSupport {
  double h = 0.0;
  Vec3 x;
  Vec3 D;
};

KOKKOS_INLINE_FUNCTION EqualExponentSupport equal_exponent_support(const SuperQuadric& q, const Vec3& n,
                                                                   bool want_curvature) {
  EqualExponentSupport r;
  const double A[3] = {q.a * std::fabs(n.x), q.b * std::fabs(n.y), q.c * std::fabs(n.z)};
  const double ax[3] = {q.a, q.b, q.c};
  const double e = q.n1;
  double t[3];
  double S = 0.0;
  for (int i = 0; i < 3; ++i) {
    t[i] = detail::root(A[i], e - 1.0);
    S += A[i] * t[i];
  }
  if (!(S > 0.0)) return r;
  const double sigma = detail::root(S, e);
  r.h = S / sigma;
  const double inv_sigma = 1.0 / sigma;
  const double s[3] = {n.x < 0.0 ? -1.0 : 1.0, n.y < 0.0 ? -1.0 : 1.0, n.z < 0.0 ? -1.0 : 1.0};
  for (int i = 0; i < 3; ++i) {
    const double u = t[i] * inv_sigma;  // |x_i / a_i|
    r.x[i] = s[i] * ax[i] * u;
    if (want_curvature) r.D[i] = detail::int_pow(u, e - 2.0) / (ax[i] * ax[i]);
  }
  return r;
}

// Gauge G(x) = ||(x/a, y/b, z/c)||_n, its gradient and Hessian (body frame):
//   grad G_i = sgn(x_i) (rho/phi) X_i^(n-1) / a_i,
//   Hess G = (n-1) [ rho/(phi s) diag(X_i^(n-2)/a_i^2) - grad G grad G^T / G ]
// with s = max |x_i|/a_i, X_i = |x_i|/(a_i s), phi = sum X_i^n in [1, 3],
// rho = phi^(1/n), G = s rho (normalised against overflow like inside_outside.hpp).
KOKKOS_INLINE_FUNCTION ShapeFunction equal_exponent_gauge(const SuperQuadric& q, const Vec3& x) {
  ShapeFunction out;
  const double ax[3] = {q.a, q.b, q.c};
  double v[3];
  double s = 0.0;
  for (int i = 0; i < 3; ++i) {
    v[i] = std::fabs(x[i]) / ax[i];
    s = v[i] > s ? v[i] : s;
  }
  if (!(s > 0.0)) {
    out.value = -1.0;
    return out;
  }
  const double e = q.n1, inv_s = 1.0 / s;
  double X[3], Xm2[3], phi = 0.0;
  for (int i = 0; i < 3; ++i) {
    X[i] = v[i] * inv_s;
    Xm2[i] = detail::int_pow(X[i], e - 2.0);
    phi += Xm2[i] * X[i] * X[i];
  }
  const double rho = detail::root(phi, e);
  const double G = s * rho;
  out.value = G - 1.0;
  const double c = rho / phi;
  for (int i = 0; i < 3; ++i) {
    const double gi = c * Xm2[i] * X[i] / ax[i];
    out.gradient[i] = x[i] < 0.0 ? -gi : gi;
  }
  const double cd = (e - 1.0) * c * inv_s, cg = (e - 1.0) / G;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      out.hessian.m[i][j] =
          (i == j ? cd * Xm2[i] / (ax[i] * ax[i]) : 0.0) - cg * out.gradient[i] * out.gradient[j];
  return out;
}

}  // namespace sqdem::geometry
