#pragma once
// Fast kernels for super-quadrics with n1 = n2 = n (the common blocky shapes:
// n = 4, 8, ...). Then eq. 4 is a single p-norm, G(x) = ||(x/a, y/b, z/c)||_n,
// and its dual, the support function, is h(n) = ||(a nx, b ny, c nz)||_m,
// m = n/(n-1). With A_i = a_i |n_i|, t_i = A_i^(1/(n-1)), S = sum A_i t_i:
//   h = S^(1/m) = S / sigma,  sigma = S^(1/n),  support point x_i = sgn(n_i) a_i t_i / sigma,
// so one (n-1)-th root per component and one n-th root, which are square or
// cube roots for n = 2, 3, 4, 5, 7, 9, repeated square roots for n = 8, 16
// and a fitted 7-th root for n = 8 (no libm pow or cbrt call for n = 4 and
// n = 8; the cube and 7-th roots are inline, root3/root7 below: glibc cbrt
// was the largest single cost of an n = 4 contact). Integer powers are
// multiplications by squaring. Same values as support.hpp / inside_outside.hpp
// up to round-off (tests/verification/contact compares both).
#include <sqdem/geometry/superquadric.hpp>

#include <cstdint>
#include <cstring>

namespace sqdem::geometry {

namespace detail {

KOKKOS_INLINE_FUNCTION bool is_small_integer(double e) { return e >= 0.0 && e <= 24.0 && e == std::floor(e); }

// v^e for v >= 0 and e >= 0; multiplications when e is a small integer.
KOKKOS_INLINE_FUNCTION double int_pow(double v, double e) {
  if (!is_small_integer(e)) return std::pow(v, e);
  double r = 1.0, b = v;  // by squaring: v^6 in 3 multiplications, not 6 in a chain
  for (int k = static_cast<int>(e); k > 0; k >>= 1) {
    if (k & 1) r *= b;
    b *= b;
  }
  return r;
}

// v^(1/k), k = 3 or 7 (support points of n = 4 and n = 8 shapes, three per
// point), without a libm call: v = m 2^(k q + r), m in [0.5, 1), r in 0..k-1;
// a degree-5 fit c of m^(1/k) about 0.75 (interpolation at Chebyshev nodes,
// relative error <= 1.8e-6) times 2^(r/k), one Halley step for y^k = m 2^r
// (cubic: leaves ~ (1.8e-6)^3, below round-off; measured <= 2.4 ulp against
// a long-double reference), then 2^q into the exponent bits (forced inline:
// as calls, the three roots of a support point did not overlap). Zero,
// subnormal, infinite and NaN inputs go to pow.
KOKKOS_FORCEINLINE_FUNCTION double fitted_root(double v, int k, const double* c, const double* two_pow) {
  if (!(v > 0.0)) return v == 0.0 ? 0.0 : std::pow(v, 1.0 / k);
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  if (biased == 0 || biased == 0x7ff) return std::pow(v, 1.0 / k);
  const int e = biased - 1022;  // v = m 2^e, m in [0.5, 1)
  const std::uint64_t mbits = (bits & 0x000fffffffffffffULL) | (std::uint64_t{1022} << 52);
  double m;
  std::memcpy(&m, &mbits, sizeof m);
  const int q = e >= 0 ? e / k : -((k - 1 - e) / k);  // floor(e / k)
  const int r = e - k * q;
  const double u = m - 0.75, u2 = u * u;
  // Estrin form: a dependent chain of 3 multiply-adds instead of Horner's 5
  // (these roots sit on the critical path of every support point).
  const double p = (c[0] + u * c[1]) + u2 * ((c[2] + u * c[3]) + u2 * (c[4] + u * c[5]));
  const double w = m * static_cast<double>(std::uint64_t{1} << r);  // m 2^r
  double y = p * two_pow[r];
  const double y2 = y * y;
  const double yk = k == 7 ? (y2 * y2) * (y2 * y) : y2 * y;  // y^7 in 3 dependent products, y^3
  y *= ((k - 1) * yk + (k + 1) * w) / ((k + 1) * yk + (k - 1) * w);
  std::uint64_t ybits;
  std::memcpy(&ybits, &y, sizeof ybits);
  ybits += static_cast<std::uint64_t>(static_cast<std::int64_t>(q)) << 52;
  std::memcpy(&y, &ybits, sizeof y);
  return y;
}

// Coefficients at namespace scope: read-only data, not an array rebuilt on
// the stack at every call (function-local constexpr arrays whose address is
// taken are).
inline constexpr double kRoot3Fit[6] = {0.9085592690577596,  0.40380569186578763,  -0.17917406709709918,
                                        0.13261988277201828, -0.13043573792734756, 0.12884498312171738};
inline constexpr double kRoot3TwoPow[3] = {1.0, 1.2599210498948732, 1.5874010519681994};  // 2^(r/3)
KOKKOS_FORCEINLINE_FUNCTION double root3(double v) { return fitted_root(v, 3, kRoot3Fit, kRoot3TwoPow); }

inline constexpr double kRoot7Fit[6] = {0.959734822264122,  0.182807666156467,    -0.10423522558252782,
                                        0.0859685758762425, -0.09150249267553594, 0.09497720985838719};
inline constexpr double kRoot7TwoPow[7] = {1.0,
                                           1.1040895136738123,
                                           1.2190136542044754,
                                           1.3459001926323562,
                                           1.4859942891369484,
                                           1.640670712015276,
                                           1.8114473285278132};  // 2^(r/7)
KOKKOS_FORCEINLINE_FUNCTION double root7(double v) { return fitted_root(v, 7, kRoot7Fit, kRoot7TwoPow); }

// v^(1/k) for v >= 0 and k >= 1 without pow where square/cube roots do it.
KOKKOS_INLINE_FUNCTION double root(double v, double k) {
  if (k == 1.0) return v;
  if (k == 2.0) return std::sqrt(v);
  if (k == 3.0) return root3(v);
  if (k == 4.0) return std::sqrt(std::sqrt(v));
  if (k == 6.0) return std::sqrt(root3(v));
  if (k == 7.0) return root7(v);
  if (k == 8.0) return std::sqrt(std::sqrt(std::sqrt(v)));
  if (k == 9.0) return root3(root3(v));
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

namespace detail {

// The exponent-dependent steps of the n1 = n2 kernels. N = 4 and N = 8 (the
// common blocky shapes) are resolved at compile time: roots and powers
// inline, no dispatch on the exponent (root() and int_pow() were out-of-line
// calls with up to 7 comparisons each, ~10% of a warm n = 8 contact). Every
// operation is the one root() / int_pow() performs for that exponent, in the
// same order, so the results are bit-identical to the runtime path.
template <int N>
struct FixedExponent {
  static_assert(N == 2 || N == 3 || N == 4 || N == 8, "exponents with square / cube / 7-th roots only");
  KOKKOS_FORCEINLINE_FUNCTION static double root_nm1(double v) {  // v^(1/(N-1))
    if constexpr (N == 2) return v;
    if constexpr (N == 3) return std::sqrt(v);
    if constexpr (N == 4) return root3(v);
    if constexpr (N == 8) return root7(v);
  }
  KOKKOS_FORCEINLINE_FUNCTION static double root_n(double v) {  // v^(1/N)
    if constexpr (N == 2) return std::sqrt(v);
    if constexpr (N == 3) return root3(v);
    const double r = std::sqrt(std::sqrt(v));
    if constexpr (N == 8) return std::sqrt(r);
    return r;
  }
  KOKKOS_FORCEINLINE_FUNCTION static double pow_nm2(double v) {  // int_pow(v, N - 2) by squaring
    if constexpr (N == 2) return 1.0;
    if constexpr (N == 3) return v;
    const double v2 = v * v;
    if constexpr (N == 8) return v2 * (v2 * v2);
    return v2;
  }
};

struct RuntimeExponent {
  double e;
  KOKKOS_INLINE_FUNCTION double root_nm1(double v) const { return root(v, e - 1.0); }
  KOKKOS_INLINE_FUNCTION double root_n(double v) const { return root(v, e); }
  KOKKOS_INLINE_FUNCTION double pow_nm2(double v) const { return int_pow(v, e - 2.0); }
};

template <class Ex>
KOKKOS_INLINE_FUNCTION EqualExponentSupport equal_exponent_support_with(const Ex& ex, const SuperQuadric& q,
                                                                        const Vec3& n, bool want_curvature) {
  EqualExponentSupport r;
  const double A[3] = {q.a * std::fabs(n.x), q.b * std::fabs(n.y), q.c * std::fabs(n.z)};
  const double ax[3] = {q.a, q.b, q.c};
  double t[3];
  double S = 0.0;
  for (int i = 0; i < 3; ++i) t[i] = ex.root_nm1(A[i]);  // three independent roots the CPU can overlap
  for (int i = 0; i < 3; ++i) S += A[i] * t[i];
  if (!(S > 0.0)) return r;
  const double inv_sigma = 1.0 / ex.root_n(S);
  r.h = S * inv_sigma;
  const double s[3] = {n.x < 0.0 ? -1.0 : 1.0, n.y < 0.0 ? -1.0 : 1.0, n.z < 0.0 ? -1.0 : 1.0};
  for (int i = 0; i < 3; ++i) {
    const double u = t[i] * inv_sigma;  // |x_i / a_i|
    r.x[i] = s[i] * ax[i] * u;
    if (want_curvature) r.D[i] = ex.pow_nm2(u) / (ax[i] * ax[i]);
  }
  return r;
}

// Two support points of n1 = n2 shapes with the same exponent, their chains
// (three roots, then the n-th root of S) interleaved: the stages of
// equal_exponent_support_with with the same operations in the same order
// (S summed from 0 as there), so the results are bit-identical to two
// single calls.
template <class Ex>
KOKKOS_INLINE_FUNCTION void equal_exponent_support_pair_with(const Ex& ex, const SuperQuadric& qa,
                                                             const Vec3& na, const SuperQuadric& qb,
                                                             const Vec3& nb, bool want_curvature,
                                                             EqualExponentSupport& ra,
                                                             EqualExponentSupport& rb) {
  const double Aa0 = qa.a * std::fabs(na.x), Aa1 = qa.b * std::fabs(na.y), Aa2 = qa.c * std::fabs(na.z);
  const double Ab0 = qb.a * std::fabs(nb.x), Ab1 = qb.b * std::fabs(nb.y), Ab2 = qb.c * std::fabs(nb.z);
  const double ta0 = ex.root_nm1(Aa0), ta1 = ex.root_nm1(Aa1), ta2 = ex.root_nm1(Aa2);
  const double tb0 = ex.root_nm1(Ab0), tb1 = ex.root_nm1(Ab1), tb2 = ex.root_nm1(Ab2);
  const double Sa = ((0.0 + Aa0 * ta0) + Aa1 * ta1) + Aa2 * ta2;
  const double Sb = ((0.0 + Ab0 * tb0) + Ab1 * tb1) + Ab2 * tb2;
  if (!(Sa > 0.0) || !(Sb > 0.0)) {  // a zero direction: one at a time
    ra = equal_exponent_support_with(ex, qa, na, want_curvature);
    rb = equal_exponent_support_with(ex, qb, nb, want_curvature);
    return;
  }
  const double inv_sigma_a = 1.0 / ex.root_n(Sa), inv_sigma_b = 1.0 / ex.root_n(Sb);
  const auto finish = [&](const SuperQuadric& q, const Vec3& n, double t0, double t1, double t2, double S,
                          double inv_sigma, EqualExponentSupport& r) {
    r = EqualExponentSupport{};
    r.h = S * inv_sigma;
    const double ax[3] = {q.a, q.b, q.c}, t[3] = {t0, t1, t2};
    const double s[3] = {n.x < 0.0 ? -1.0 : 1.0, n.y < 0.0 ? -1.0 : 1.0, n.z < 0.0 ? -1.0 : 1.0};
    for (int i = 0; i < 3; ++i) {
      const double u = t[i] * inv_sigma;  // |x_i / a_i|
      r.x[i] = s[i] * ax[i] * u;
      if (want_curvature) r.D[i] = ex.pow_nm2(u) / (ax[i] * ax[i]);
    }
  };
  finish(qa, na, ta0, ta1, ta2, Sa, inv_sigma_a, ra);
  finish(qb, nb, tb0, tb1, tb2, Sb, inv_sigma_b, rb);
}

}  // namespace detail

KOKKOS_INLINE_FUNCTION EqualExponentSupport equal_exponent_support(const SuperQuadric& q, const Vec3& n,
                                                                   bool want_curvature) {
  if (q.n1 == 8.0)
    return detail::equal_exponent_support_with(detail::FixedExponent<8>{}, q, n, want_curvature);
  if (q.n1 == 4.0)
    return detail::equal_exponent_support_with(detail::FixedExponent<4>{}, q, n, want_curvature);
  return detail::equal_exponent_support_with(detail::RuntimeExponent{q.n1}, q, n, want_curvature);
}

// equal_exponent_support of two shapes at once (ra: qa along na, rb: qb
// along nb), bit-identical to two single calls; interleaved when both have
// n = 4 or both n = 8 (the compile-time kernels), else one after the other.
KOKKOS_INLINE_FUNCTION void equal_exponent_support_pair(const SuperQuadric& qa, const Vec3& na,
                                                        const SuperQuadric& qb, const Vec3& nb,
                                                        bool want_curvature, EqualExponentSupport& ra,
                                                        EqualExponentSupport& rb) {
  if (qa.n1 == 8.0 && qb.n1 == 8.0)
    return detail::equal_exponent_support_pair_with(detail::FixedExponent<8>{}, qa, na, qb, nb,
                                                    want_curvature, ra, rb);
  if (qa.n1 == 4.0 && qb.n1 == 4.0)
    return detail::equal_exponent_support_pair_with(detail::FixedExponent<4>{}, qa, na, qb, nb,
                                                    want_curvature, ra, rb);
  ra = equal_exponent_support(qa, na, want_curvature);
  rb = equal_exponent_support(qb, nb, want_curvature);
}

// Gauge G(x) = ||(x/a, y/b, z/c)||_n, its gradient and Hessian (body frame):
//   grad G_i = sgn(x_i) (rho/phi) X_i^(n-1) / a_i,
//   Hess G = (n-1) [ rho/(phi s) diag(X_i^(n-2)/a_i^2) - grad G grad G^T / G ]
// with s = max |x_i|/a_i, X_i = |x_i|/(a_i s), phi = sum X_i^n in [1, 3],
// rho = phi^(1/n), G = s rho (normalised against overflow like inside_outside.hpp).
// The Hessian is kept as its two parts, Hess G = diag(D) - c grad G grad G^T,
// so a caller can rotate it as R diag(D) R^T - c (R grad)(R grad)^T (half the
// work of rotating a full matrix).
struct EqualExponentGauge {
  double G = 0.0;
  Vec3 gradient;
  Vec3 D;                 // diagonal part of Hess G
  double rank_one = 0.0;  // c of the rank-one part
};

namespace detail {
template <class Ex>
KOKKOS_INLINE_FUNCTION EqualExponentGauge equal_exponent_gauge_with(const Ex& ex, const SuperQuadric& q,
                                                                    const Vec3& x) {
  EqualExponentGauge out;
  const double ia[3] = {1.0 / q.a, 1.0 / q.b, 1.0 / q.c};  // 3 divisions instead of 9
  double v[3];
  double s = 0.0;
  for (int i = 0; i < 3; ++i) {
    v[i] = std::fabs(x[i]) * ia[i];
    s = v[i] > s ? v[i] : s;
  }
  if (!(s > 0.0)) return out;
  const double e = q.n1, inv_s = 1.0 / s;
  double X[3], Xm2[3], phi = 0.0;
  for (int i = 0; i < 3; ++i) {
    X[i] = v[i] * inv_s;
    Xm2[i] = ex.pow_nm2(X[i]);
    phi += Xm2[i] * X[i] * X[i];
  }
  const double rho = ex.root_n(phi);
  out.G = s * rho;
  const double c = rho / phi;
  for (int i = 0; i < 3; ++i) {
    const double gi = c * Xm2[i] * X[i] * ia[i];
    out.gradient[i] = x[i] < 0.0 ? -gi : gi;
  }
  const double cd = (e - 1.0) * c * inv_s;
  for (int i = 0; i < 3; ++i) out.D[i] = cd * Xm2[i] * (ia[i] * ia[i]);
  out.rank_one = (e - 1.0) / out.G;
  return out;
}
}  // namespace detail

KOKKOS_INLINE_FUNCTION EqualExponentGauge equal_exponent_gauge_parts(const SuperQuadric& q, const Vec3& x) {
  if (q.n1 == 8.0) return detail::equal_exponent_gauge_with(detail::FixedExponent<8>{}, q, x);
  if (q.n1 == 4.0) return detail::equal_exponent_gauge_with(detail::FixedExponent<4>{}, q, x);
  return detail::equal_exponent_gauge_with(detail::RuntimeExponent{q.n1}, q, x);
}

KOKKOS_INLINE_FUNCTION ShapeFunction equal_exponent_gauge(const SuperQuadric& q, const Vec3& x) {
  ShapeFunction out;
  const EqualExponentGauge p = equal_exponent_gauge_parts(q, x);
  out.value = p.G - 1.0;
  if (!(p.G > 0.0)) return out;
  out.gradient = p.gradient;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      out.hessian.m[i][j] = (i == j ? p.D[i] : 0.0) - p.rank_one * p.gradient[i] * p.gradient[j];
  return out;
}

}  // namespace sqdem::geometry
