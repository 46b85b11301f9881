#pragma once
// Structured kernels for super-quadrics with any exponents n1, n2 >= 2 (the
// narrow phase uses them for n1 != n2; equal exponents take
// equal_exponent.hpp). Same closed forms as support.hpp and
// inside_outside.hpp, organised so that the narrow phase never forms or
// rotates a full 3x3 Hessian and needs no Hessian evaluation at a support
// point.
//
// The gauge is the nested norm G = N_n1(P, Z), P = N_n2(X, Y), X = |x|/a,
// Y = |y|/b, Z = |z|/c. With dN_p/du_i = (u_i/N)^(p-1) and
// d2N_p/du_i du_j = (p-1)/N [delta_ij (u_i/N)^(p-2) - (u_i/N)^(p-1) (u_j/N)^(p-1)],
// the chain rule gives, in the scaled coordinates (X, Y, Z),
//   Hess G = diag(D) + alpha q q^T - ((n1-1)/G) grad G grad G^T,
//   D_X = (n2-1)/G (P/G)^(n1-2) (X/P)^(n2-2),  D_Z = (n1-1)/G (Z/G)^(n1-2),
//   q = ((X/P)^(n2-1), (Y/P)^(n2-1), 0) = dP/d(X,Y,Z),
//   alpha = (n1-n2)/G (P/G)^(n1-2).
// (n1 = n2: alpha = 0, the equal-exponent form.) On the tangent plane of a
// support point the grad G part vanishes, so the inverse curvature of the
// normal polish needs only D, alpha and q, and those are ratios of the
// powers the support point computes anyway (no further pow, see
// nested_support). A world Hessian is R diag(D) R^T + alpha (Rq)(Rq)^T -
// c (R grad)(R grad)^T: three rank-one updates instead of R H R^T.
#include <sqdem/geometry/equal_exponent.hpp>
#include <sqdem/geometry/exp2_log2.hpp>
#include <sqdem/geometry/exp2_log2_pair.hpp>
#include <sqdem/geometry/power.hpp>
#include <sqdem/geometry/superquadric.hpp>

namespace sqdem::geometry {

// Support value h(n), point x(n) (body frame, n need not be unit) and, with
// want_curvature, the tangent-plane Hessian of G at x: diag(D) + alpha q q^T
// (body coordinates, signs included; the grad G grad G^T part omitted).
struct NestedSupport {
  double h = 0.0;
  Vec3 x;
  Vec3 D;
  Vec3 q;
  double alpha = 0.0;
};

namespace detail {
// v^e for v >= 0 as exp2(e log2 v) with the inline approximations of
// exp2_log2.hpp (split form for |e| <= 1): a caller can share a logarithm
// between powers of the same base. The rounding of e log2 v (|e log2 v| ulp
// of its size) and the approximations add <= (1 + |e log2 v|) 6e-16 relative
// to the result (test_exp2_log2.cpp):
// ~1e-14 for the O(1e-10) components of a nearly axis-aligned normal, whose
// absolute contribution is negligible (tests/unit/geometry/test_nested_exponent.cpp
// bounds the kernels against long-double pow). 0^e = 0 for e > 0, 0^0 = 1.
KOKKOS_FORCEINLINE_FUNCTION double pow_log(double v, double e) {  // inline: independent powers overlap
  if (v > 0.0) {
    if (std::fabs(e) <= 1.0) {  // fused: the exponential's reduction overlaps the logarithm's polynomial
      const Log2Split l = fast_log2_split(v);
      return fast_exp2_split(e * l.hi, e * l.lo);
    }
    return fast_exp2(e * fast_log2(v));
  }
  return e == 0.0 ? 1.0 : 0.0;
}

// r^(k-2) from r^(k-1) = num / den and r = t / den2, i.e. (num den2) / (den t),
// with the limit at t = 0 (r = 0): 1 for k = 2, else 0.
KOKKOS_INLINE_FUNCTION double power_ratio(double num_den2, double den_t, double t, double k) {
  if (t > 0.0) return num_den2 / den_t;
  return k == 2.0 ? 1.0 : 0.0;
}
}  // namespace detail

// The powers of the two kernels, by exponent policy. RuntimePowers: any
// n1, n2, as exp2(e log2 v) with the inline fast_exp2 / fast_log2 and the
// logarithms shared (5 logarithms and 8 exponentials per support point,
// 5 + 5 per gauge). FixedPowers<N1, N2>: exponents in {2, 3, 4, 8} (the
// FixedExponent roots of equal_exponent.hpp: square, cube and fitted 7-th
// roots, integer powers), no libm call: u^(n1/n2 - 1) = P^n1 / u with
// P = u^(1/n2), and phi^(1/n1 - 1) = phi^(1/n1) / phi.
namespace detail {
struct SupportPowers {
  double tA = 0.0, tB = 0.0, S2 = 0.0, sigma2 = 0.0, P = 0.0, tP = 0.0, tC = 0.0, S = 0.0;
  double inv_sigma = 0.0, outer = 0.0;  // 1 / sigma and tP / (sigma2 sigma) (0 when S2 = 0)
  // Carried from one stage of the chain to the next (see RuntimePowers /
  // FixedPowers::support): exponents formed beside the first powers, the
  // shared logarithm of S2, 1 / sigma2.
  double e1 = 0.0, i1 = 0.0, i2 = 0.0, cP = 0.0, cO = 0.0, inv_sigma2 = 0.0;
  Log2Split lS2;
};
// The power ratios of the tangent curvature at the support point (see
// nested_support_with): (P_x)^(n1-2), (X/P_x)^(n2-2), (Y/P_x)^(n2-2), Z^(n1-2)
// and q = ((X/P_x)^(n2-1), (Y/P_x)^(n2-1)) = (A, B) / P.
struct CurvaturePowers {
  double rP = 0.0, xiA = 0.0, xiB = 0.0, zC = 0.0, qA = 0.0, qB = 0.0;
};
struct GaugePowers {
  double pX = 0.0, pY = 0.0, QX = 0.0, QY = 0.0, u = 0.0, w = 0.0, pZ = 0.0, QZ = 0.0, phi = 0.0, k = 0.0;
  double inv_u = 0.0, inv_G_scaled = 0.0;  // 1 / u (0 at u = 0) and 1 / (k phi) = s / G
};

// The policies split each kernel's powers into the levels of its dependency
// chain (support: components -> S2 -> S; gauge: components -> u -> phi),
// each a static function of the state so far, and support() / gauge() run
// them in order. A pair kernel (nested_support_pair, nested_gauge_pair) runs
// the same stages for two bodies alternately: the two chains are then close
// in program order and the out-of-order core overlaps them (one support
// point alone is longer than its window). Same operations per body, so the
// pair results are bit-identical to two single calls. Two runtime-exponent
// bodies go further (RuntimePairPowers, below): their powers are
// throughput-bound, so they run in the two lanes of SSE2 vectors, again
// with the scalar bits.

struct RuntimePowers {
  // A support point is a chain of three logarithm -> exponential levels
  // (components, S2, S); everything else is taken off that chain: the
  // reciprocal exponents are formed while the first logarithms run, and P,
  // tP, sigma2, 1 / sigma and tP / (sigma2 sigma) are exponentials of sums
  // of the shared logarithms, evaluated side by side instead of by divisions
  // after each other (5 logarithms, 8 exponentials: a warm contact waits on
  // the latency of these chains more than on their count).
  KOKKOS_FORCEINLINE_FUNCTION static void support_components(SupportPowers& p, double n1, double n2, double A,
                                                             double B, double C) {
    const double e2 = 1.0 / (n2 - 1.0), e1 = 1.0 / (n1 - 1.0), i2 = 1.0 / n2, i1 = 1.0 / n1;
    p.tA = pow_log(A, e2);
    p.tB = pow_log(B, e2);
    p.tC = pow_log(C, e1);
    p.S2 = A * p.tA + B * p.tB;
    p.e1 = e1;
    p.i1 = i1;
    p.i2 = i2;
    p.cP = 1.0 - i2;        // log2 P = cP log2 S2
    p.cO = e1 * p.cP - i2;  // outer = S2^cO / sigma
  }
  KOKKOS_FORCEINLINE_FUNCTION static void support_inner(SupportPowers& p, double C) {
    if (p.S2 > 0.0) {  // one logarithm for sigma2, P and tP
      p.lS2 = fast_log2_split(p.S2);
      const Log2Split& lS2 = p.lS2;
      p.sigma2 = fast_exp2_split(p.i2 * lS2.hi, p.i2 * lS2.lo);
      p.P = fast_exp2_split(p.cP * lS2.hi, p.cP * lS2.lo);
      p.tP = fast_exp2_split(p.e1 * p.cP * lS2.hi, p.e1 * p.cP * lS2.lo);
    }
    p.S = p.P * p.tP + C * p.tC;
  }
  KOKKOS_FORCEINLINE_FUNCTION static void support_outer(SupportPowers& p) {
    if (p.S > 0.0) {
      const Log2Split lS = fast_log2_split(p.S);
      const double i1 = p.i1;
      p.inv_sigma = fast_exp2_split(-i1 * lS.hi, -i1 * lS.lo);
      if (p.S2 > 0.0) p.outer = fast_exp2_split(p.cO * p.lS2.hi - i1 * lS.hi, p.cO * p.lS2.lo - i1 * lS.lo);
    }
  }
  KOKKOS_FORCEINLINE_FUNCTION static SupportPowers support(double n1, double n2, double A, double B,
                                                           double C) {
    SupportPowers p;
    support_components(p, n1, n2, A, B, C);
    support_inner(p, C);
    support_outer(p);
    return p;
  }
  // Ratios of the powers above (four divisions and 1 / P; no further power).
  KOKKOS_FORCEINLINE_FUNCTION static CurvaturePowers curvature(double n1, double n2, double A, double B,
                                                               double C, const SupportPowers& w, double h) {
    CurvaturePowers c;
    const double h_over_sigma = h * w.inv_sigma;
    c.rP = power_ratio(w.P, h_over_sigma * w.tP, w.tP, n1);
    if (w.P > 0.0) {
      const double iP = 1.0 / w.P;
      c.xiA = power_ratio(A * w.sigma2, w.P * w.tA, w.tA, n2);
      c.xiB = power_ratio(B * w.sigma2, w.P * w.tB, w.tB, n2);
      c.qA = A * iP;
      c.qB = B * iP;
    }
    c.zC = power_ratio(C, h_over_sigma * w.tC, w.tC, n1);
    return c;
  }
  KOKKOS_FORCEINLINE_FUNCTION static void gauge_components(GaugePowers& p, double n1, double n2, double Xp,
                                                           double Yp, double Zp) {
    p.pX = pow_log(Xp, n2 - 2.0);
    p.pY = pow_log(Yp, n2 - 2.0);
    p.QX = p.pX * Xp;  // Xp^(n2-1)
    p.QY = p.pY * Yp;
    p.u = p.QX * Xp + p.QY * Yp;
    p.pZ = pow_log(Zp, n1 - 2.0);
    p.QZ = p.pZ * Zp;
  }
  KOKKOS_FORCEINLINE_FUNCTION static void gauge_inner(GaugePowers& p, double n1, double n2, double Zp) {
    if (p.u > 0.0) {
      p.inv_u = 1.0 / p.u;  // beside the power, not after it
      p.w = pow_log(p.u, n1 / n2 - 1.0);
    }
    p.phi = p.w * p.u + p.QZ * Zp;
  }
  KOKKOS_FORCEINLINE_FUNCTION static void gauge_outer(GaugePowers& p, double n1, double) {
    p.k = pow_log(p.phi, 1.0 / n1 - 1.0);
    p.inv_G_scaled = 1.0 / (p.k * p.phi);
  }
  KOKKOS_FORCEINLINE_FUNCTION static GaugePowers gauge(double n1, double n2, double Xp, double Yp,
                                                       double Zp) {
    GaugePowers p;
    gauge_components(p, n1, n2, Xp, Yp, Zp);
    gauge_inner(p, n1, n2, Zp);
    gauge_outer(p, n1, n2);
    return p;
  }
};

#if SQDEM_PAIR_SIMD
// pow_log on two lanes (two bodies), each lane with pow_log's bits: the
// exponent's branch (split for |e| <= 1, else exp2(e log2 v)) taken per lane
// by selects (exp2_poly2), v <= 0 (or NaN) -> e == 0 ? 1 : 0. A lane of
// the mask `ok` is cleared when it leaves the fast paths (the caller then
// recomputes both bodies with the scalar stages).
KOKKOS_FORCEINLINE_FUNCTION __m128d pow_log2(__m128d v, __m128d e, __m128d& ok) {
  const __m128d one = _mm_set1_pd(1.0);
  const __m128d pos = _mm_cmpgt_pd(v, _mm_setzero_pd());
  const __m128d vs = select2(pos, v, one);
  const __m128d wide = _mm_cmple_pd(_mm_andnot_pd(_mm_set1_pd(-0.0), e), one);
  ok = _mm_and_pd(ok, log2_args_normal2(vs));
  const Log2Split2 l = fast_log2_split2(vs);
  const __m128d hi = select2(wide, _mm_mul_pd(e, l.hi), _mm_mul_pd(e, _mm_add_pd(l.hi, l.lo)));
  const __m128d lo = _mm_and_pd(wide, _mm_mul_pd(e, l.lo));
  ok = _mm_and_pd(ok, exp2_args_in_range2(hi));
  const __m128d p = fast_exp2_split2(hi, lo, exp2_poly2(wide));
  return select2(pos, p, _mm_and_pd(_mm_cmpeq_pd(e, _mm_setzero_pd()), one));
}
// The same for exponents in [-1, 1] (checked: `ok` cleared otherwise): the
// split form only.
KOKKOS_FORCEINLINE_FUNCTION __m128d pow_log_split2(__m128d v, __m128d e, __m128d& ok) {
  const __m128d one = _mm_set1_pd(1.0);
  const __m128d pos = _mm_cmpgt_pd(v, _mm_setzero_pd());
  const __m128d vs = select2(pos, v, one);
  ok = _mm_and_pd(ok, _mm_cmple_pd(_mm_andnot_pd(_mm_set1_pd(-0.0), e), one));
  ok = _mm_and_pd(ok, log2_args_normal2(vs));
  const Log2Split2 l = fast_log2_split2(vs);
  const __m128d hi = _mm_mul_pd(e, l.hi);
  ok = _mm_and_pd(ok, exp2_args_in_range2(hi));
  const __m128d p = fast_exp2_split2(hi, _mm_mul_pd(e, l.lo), exp2_wide_poly2());
  return select2(pos, p, _mm_and_pd(_mm_cmpeq_pd(e, _mm_setzero_pd()), one));
}
// fast_exp2_split(hi, lo) on two lanes (ok cleared when |hi| >= 1000).
KOKKOS_FORCEINLINE_FUNCTION __m128d exp2_split2(__m128d hi, __m128d lo, __m128d& ok) {
  ok = _mm_and_pd(ok, exp2_args_in_range2(hi));
  return fast_exp2_split2(hi, lo, exp2_wide_poly2());
}

// RuntimePowers' stages for two bodies at once, the bodies as the lanes of
// SSE2 vectors: the same operations per lane in the same order, so the same
// bits as RuntimePowers::support / gauge of each body (the kernels are
// throughput-bound, and this halves the arithmetic instructions of their
// 5 log2 + 8 exp2 per support point and 5 + 5 per gauge). Returns false,
// with the outputs unspecified, when a lane leaves the fast paths of the
// inline log2 / exp2 (arguments outside the normal range, exponentials of
// |x| >= 1000): the caller then takes RuntimePowers for both bodies.
// Everything is computed before the one test (no out-of-range index: the
// table indices come from masked bits).
// The powers of SupportPowers that the support point and its curvature
// use, one body per lane.
struct SupportPowers2 {
  __m128d tA, tB, tC, sigma2, P, tP, S, inv_sigma, outer;
};

// GaugePowers, one body per lane.
struct GaugePowers2 {
  __m128d pX, pY, QX, QY, u, w, pZ, QZ, phi, k, inv_u, inv_G_scaled;
};

struct RuntimePairPowers {
  // Lanes = bodies: n1, n2 the exponents, A, B, C = (a|n_x|, b|n_y|, c|n_z|).
  KOKKOS_FORCEINLINE_FUNCTION static bool support(__m128d n1, __m128d n2, __m128d A, __m128d B, __m128d C,
                                                  SupportPowers2& p) {
    __m128d ok = _mm_castsi128_pd(_mm_set1_epi32(-1));  // lanes in the fast paths so far
    const __m128d one = _mm_set1_pd(1.0), zero = _mm_setzero_pd();
    // components (RuntimePowers::support_components)
    const __m128d e2 = _mm_div_pd(one, _mm_sub_pd(n2, one)), e1 = _mm_div_pd(one, _mm_sub_pd(n1, one));
    const __m128d i2 = _mm_div_pd(one, n2), i1 = _mm_div_pd(one, n1);
    const __m128d tA = pow_log_split2(A, e2, ok), tB = pow_log_split2(B, e2, ok);
    const __m128d tC = pow_log_split2(C, e1, ok);
    const __m128d S2 = _mm_add_pd(_mm_mul_pd(A, tA), _mm_mul_pd(B, tB));
    const __m128d cP = _mm_sub_pd(one, i2);
    const __m128d cO = _mm_sub_pd(_mm_mul_pd(e1, cP), i2);
    // inner: sigma2, P, tP from one logarithm of S2 (0 where S2 = 0)
    const __m128d has2 = _mm_cmpgt_pd(S2, zero);
    const __m128d S2s = select2(has2, S2, one);
    ok = _mm_and_pd(ok, log2_args_normal2(S2s));
    const Log2Split2 lS2 = fast_log2_split2(S2s);
    const __m128d e1cP = _mm_mul_pd(e1, cP);
    const __m128d sigma2 = _mm_and_pd(has2, exp2_split2(_mm_mul_pd(i2, lS2.hi), _mm_mul_pd(i2, lS2.lo), ok));
    const __m128d P = _mm_and_pd(has2, exp2_split2(_mm_mul_pd(cP, lS2.hi), _mm_mul_pd(cP, lS2.lo), ok));
    const __m128d tP = _mm_and_pd(has2, exp2_split2(_mm_mul_pd(e1cP, lS2.hi), _mm_mul_pd(e1cP, lS2.lo), ok));
    const __m128d S = _mm_add_pd(_mm_mul_pd(P, tP), _mm_mul_pd(C, tC));
    // outer: 1 / sigma and tP / (sigma2 sigma) (0 where S = 0, resp. S2 = 0)
    const __m128d has = _mm_cmpgt_pd(S, zero);
    const __m128d Ss = select2(has, S, one);
    ok = _mm_and_pd(ok, log2_args_normal2(Ss));
    const Log2Split2 lS = fast_log2_split2(Ss);
    const __m128d mi1 = _mm_xor_pd(i1, _mm_set1_pd(-0.0));  // -i1
    const __m128d inv_sigma =
        _mm_and_pd(has, exp2_split2(_mm_mul_pd(mi1, lS.hi), _mm_mul_pd(mi1, lS.lo), ok));
    const __m128d outer = _mm_and_pd(
        _mm_and_pd(has, has2), exp2_split2(_mm_sub_pd(_mm_mul_pd(cO, lS2.hi), _mm_mul_pd(i1, lS.hi)),
                                           _mm_sub_pd(_mm_mul_pd(cO, lS2.lo), _mm_mul_pd(i1, lS.lo)), ok));
    p = {tA, tB, tC, sigma2, P, tP, S, inv_sigma, outer};
    return all_lanes(ok);
  }
  // Lanes = bodies: the point's normalised scaled coordinates (Xp, Yp, Zp).
  KOKKOS_FORCEINLINE_FUNCTION static bool gauge(__m128d n1, __m128d n2, __m128d Xp, __m128d Yp, __m128d Zp,
                                                GaugePowers2& p) {
    __m128d ok = _mm_castsi128_pd(_mm_set1_epi32(-1));  // lanes in the fast paths so far
    const __m128d one = _mm_set1_pd(1.0), two = _mm_set1_pd(2.0), zero = _mm_setzero_pd();
    // components (RuntimePowers::gauge_components)
    const __m128d en2 = _mm_sub_pd(n2, two);
    const __m128d pX = pow_log2(Xp, en2, ok), pY = pow_log2(Yp, en2, ok);
    const __m128d QX = _mm_mul_pd(pX, Xp), QY = _mm_mul_pd(pY, Yp);
    const __m128d u = _mm_add_pd(_mm_mul_pd(QX, Xp), _mm_mul_pd(QY, Yp));
    const __m128d pZ = pow_log2(Zp, _mm_sub_pd(n1, two), ok);
    const __m128d QZ = _mm_mul_pd(pZ, Zp);
    // inner: 1 / u and u^(n1/n2 - 1) (0 where u = 0)
    const __m128d has_u = _mm_cmpgt_pd(u, zero);
    const __m128d inv_u = _mm_and_pd(has_u, _mm_div_pd(one, u));
    const __m128d w = _mm_and_pd(has_u, pow_log2(u, _mm_sub_pd(_mm_div_pd(n1, n2), one), ok));
    const __m128d phi = _mm_add_pd(_mm_mul_pd(w, u), _mm_mul_pd(QZ, Zp));
    // outer
    const __m128d k = pow_log2(phi, _mm_sub_pd(_mm_div_pd(one, n1), one), ok);
    const __m128d inv_G_scaled = _mm_div_pd(one, _mm_mul_pd(k, phi));
    p = {pX, pY, QX, QY, u, w, pZ, QZ, phi, k, inv_u, inv_G_scaled};
    return all_lanes(ok);
  }
};
#endif

// v^K for a compile-time K >= 1 by squaring (K <= 7 here).
template <int K>
KOKKOS_FORCEINLINE_FUNCTION double int_power(double v) {
  static_assert(K >= 1 && K <= 7, "exponents n - 1 of the fixed powers");
  if constexpr (K == 1) return v;
  if constexpr (K == 2) return v * v;
  if constexpr (K == 3) return (v * v) * v;
  if constexpr (K == 7) {
    const double v2 = v * v;
    return (v2 * v2) * (v2 * v);
  }
}

template <int N1, int N2>
struct FixedPowers {
  using E1 = FixedExponent<N1>;
  using E2 = FixedExponent<N2>;
  KOKKOS_FORCEINLINE_FUNCTION static void support_components(SupportPowers& p, double, double, double A,
                                                             double B, double C) {
    p.tA = E2::root_nm1(A);
    p.tB = E2::root_nm1(B);
    p.tC = E1::root_nm1(C);
    p.S2 = A * p.tA + B * p.tB;
  }
  KOKKOS_FORCEINLINE_FUNCTION static void support_inner(SupportPowers& p, double C) {
    if (p.S2 > 0.0) {
      // P = S2^(1-1/N2) = sigma2^(N2-1) and tP = P^(1/(N1-1)) = (sigma2^(1/(N1-1)))^(N2-1):
      // the root of tP starts from sigma2 instead of waiting for S2 / sigma2.
      p.sigma2 = E2::root_n(p.S2);
      p.inv_sigma2 = 1.0 / p.sigma2;
      p.P = int_power<N2 - 1>(p.sigma2);
      p.tP = int_power<N2 - 1>(E1::root_nm1(p.sigma2));
    }
    p.S = p.P * p.tP + C * p.tC;
  }
  KOKKOS_FORCEINLINE_FUNCTION static void support_outer(SupportPowers& p) {
    if (p.S > 0.0) {
      p.inv_sigma = 1.0 / E1::root_n(p.S);
      p.outer = p.tP * p.inv_sigma * p.inv_sigma2;
    }
  }
  KOKKOS_FORCEINLINE_FUNCTION static SupportPowers support(double n1, double n2, double A, double B,
                                                           double C) {
    SupportPowers p;
    support_components(p, n1, n2, A, B, C);
    support_inner(p, C);
    support_outer(p);
    return p;
  }
  // Integer exponents: the ratios are integer powers of the support point's
  // own scaled coordinates P_x = tP / sigma, X/P_x = tA / sigma2, Z = tC / sigma
  // (multiplications; the limits at a zero coordinate come out of pow_nm2:
  // 1 for exponent 2, else 0). No division besides 1 / sigma2.
  KOKKOS_FORCEINLINE_FUNCTION static CurvaturePowers curvature(double, double, double, double, double,
                                                               const SupportPowers& w, double) {
    CurvaturePowers c;
    c.rP = E1::pow_nm2(w.tP * w.inv_sigma);
    if (w.S2 > 0.0) {
      const double uA = w.tA * w.inv_sigma2, uB = w.tB * w.inv_sigma2;
      c.xiA = E2::pow_nm2(uA);
      c.xiB = E2::pow_nm2(uB);
      c.qA = c.xiA * uA;
      c.qB = c.xiB * uB;
    }
    c.zC = E1::pow_nm2(w.tC * w.inv_sigma);
    return c;
  }
  KOKKOS_FORCEINLINE_FUNCTION static void gauge_components(GaugePowers& p, double, double, double Xp,
                                                           double Yp, double Zp) {
    p.pX = E2::pow_nm2(Xp);
    p.pY = E2::pow_nm2(Yp);
    p.QX = p.pX * Xp;
    p.QY = p.pY * Yp;
    p.u = p.QX * Xp + p.QY * Yp;
    p.pZ = E1::pow_nm2(Zp);
    p.QZ = p.pZ * Zp;
  }
  KOKKOS_FORCEINLINE_FUNCTION static void gauge_inner(GaugePowers& p, double, double, double Zp) {
    if (p.u > 0.0) {  // 1 / u while the root runs (the same for 1 / phi below)
      p.inv_u = 1.0 / p.u;
      const double P = E2::root_n(p.u);
      p.w = E1::pow_nm2(P) * P * P * p.inv_u;
    }
    p.phi = p.w * p.u + p.QZ * Zp;
  }
  KOKKOS_FORCEINLINE_FUNCTION static void gauge_outer(GaugePowers& p, double, double) {
    const double inv_phi = 1.0 / p.phi;
    const double root = E1::root_n(p.phi);  // phi^(1/N1), k phi = root
    p.k = root * inv_phi;
    p.inv_G_scaled = int_power<N1 - 1>(root) * inv_phi;  // 1 / root = root^(N1-1) / phi: no division
  }
  KOKKOS_FORCEINLINE_FUNCTION static GaugePowers gauge(double n1, double n2, double Xp, double Yp,
                                                       double Zp) {
    GaugePowers p;
    gauge_components(p, n1, n2, Xp, Yp, Zp);
    gauge_inner(p, n1, n2, Zp);
    gauge_outer(p, n1, n2);
    return p;
  }
};

// Index of an exponent with fixed powers (2, 3, 4, 8), or -1.
KOKKOS_INLINE_FUNCTION int fixed_exponent_index(double n) {
  return n == 2.0 ? 0 : n == 3.0 ? 1 : n == 4.0 ? 2 : n == 8.0 ? 3 : -1;
}
// The case of the kernels' policy switch: 4 i1 + i2 with both exponents
// fixed, else -1 (RuntimePowers; so are the unlisted equal-exponent cases).
KOKKOS_INLINE_FUNCTION int nested_policy_index(const SuperQuadric& q) {
  const int i1 = fixed_exponent_index(q.n1), i2 = fixed_exponent_index(q.n2);
  return i1 >= 0 && i2 >= 0 ? 4 * i1 + i2 : -1;
}
}  // namespace detail

// The fixed (n1, n2) pairs of the policy switches as X(case, n1, n2), case =
// nested_policy_index; every dispatch below expands it once (#undef at the end).
#define SQDEM_FIXED_EXPONENT_PAIRS(X)                                                                  \
  X(1, 2, 3)                                                                                           \
  X(2, 2, 4) X(3, 2, 8) X(4, 3, 2) X(6, 3, 4) X(7, 3, 8) X(8, 4, 2) X(9, 4, 3) X(11, 4, 8) X(12, 8, 2) \
      X(13, 8, 3) X(14, 8, 4)

// Dual nested norm with conjugate exponents m = n/(n-1) (support.hpp):
//   A = a|nx|, B = b|ny|, C = c|nz|,
//   tA = A^(1/(n2-1)), tB = B^(1/(n2-1)), S2 = A tA + B tB (= A^m2 + B^m2),
//   sigma2 = S2^(1/n2), P = S2 / sigma2 (= ||(A,B)||_m2),
//   tP = P^(1/(n1-1)), tC = C^(1/(n1-1)), S = P tP + C tC, sigma = S^(1/n1),
//   h = S / sigma,
//   x = (a tA tP / (sigma2 sigma), b tB tP / (sigma2 sigma), c tC / sigma) (signed):
// 6 powers from 5 logarithms (support.hpp's nested p-norms take 8 pow). At x (G = 1):
//   P_x = tP / sigma with P_x^(n1-1) = P / h, so (P_x)^(n1-2) = P sigma / (h tP);
//   X/P_x = tA / sigma2 with (X/P_x)^(n2-1) = A / P, (X/P_x)^(n2-2) = A sigma2 / (P tA);
//   Z = tC / sigma with Z^(n1-2) = C sigma / (h tC).
namespace detail {
// The support point from its powers: value, point and, with want_curvature,
// the tangent curvature parts.
template <class Powers>
KOKKOS_FORCEINLINE_FUNCTION NestedSupport nested_support_from(const SuperQuadric& q, const Vec3& n, double A,
                                                              double B, double C, const SupportPowers& w,
                                                              bool want_curvature) {
  NestedSupport r;
  const double n1 = q.n1, n2 = q.n2;
  if (!(w.S > 0.0)) return r;
  r.h = w.S * w.inv_sigma;
  const double sx = n.x < 0.0 ? -1.0 : 1.0, sy = n.y < 0.0 ? -1.0 : 1.0, sz = n.z < 0.0 ? -1.0 : 1.0;
  r.x = {sx * q.a * w.tA * w.outer, sy * q.b * w.tB * w.outer, sz * q.c * w.tC * w.inv_sigma};
  if (!want_curvature) return r;
  const CurvaturePowers c = Powers::curvature(n1, n2, A, B, C, w, r.h);
  const double iabc = 1.0 / (q.a * q.b * q.c);  // one division for the three reciprocal semi-axes
  const double ia = q.b * q.c * iabc, ib = q.a * q.c * iabc, ic = q.a * q.b * iabc;
  if (w.P > 0.0) {
    r.D.x = (n2 - 1.0) * c.rP * c.xiA * ia * ia;
    r.D.y = (n2 - 1.0) * c.rP * c.xiB * ib * ib;
    r.q = {sx * c.qA * ia, sy * c.qB * ib, 0.0};
    r.alpha = (n1 - n2) * c.rP;
  } else if (n1 == 2.0) {  // z axis of an n1 = 2 shape: the x-axis limit (inside_outside.hpp)
    r.D.x = ia * ia;
    r.D.y = ib * ib;
  }
  r.D.z = (n1 - 1.0) * c.zC * ic * ic;
  return r;
}

template <class Powers>
KOKKOS_INLINE_FUNCTION NestedSupport nested_support_with(const SuperQuadric& q, const Vec3& n,
                                                         bool want_curvature) {
  const double A = q.a * std::fabs(n.x), B = q.b * std::fabs(n.y), C = q.c * std::fabs(n.z);
  const SupportPowers w = Powers::support(q.n1, q.n2, A, B, C);
  return nested_support_from<Powers>(q, n, A, B, C, w, want_curvature);
}

// Two support points (two bodies, or one body along two directions) with
// the same exponent policy, their chains interleaved stage by stage.
template <class Powers>
KOKKOS_INLINE_FUNCTION void nested_support_pair_with(const SuperQuadric& qa, const Vec3& na,
                                                     const SuperQuadric& qb, const Vec3& nb,
                                                     bool want_curvature, NestedSupport& ra,
                                                     NestedSupport& rb) {
  const double Aa = qa.a * std::fabs(na.x), Ba = qa.b * std::fabs(na.y), Ca = qa.c * std::fabs(na.z);
  const double Ab = qb.a * std::fabs(nb.x), Bb = qb.b * std::fabs(nb.y), Cb = qb.c * std::fabs(nb.z);
  SupportPowers wa, wb;
  Powers::support_components(wa, qa.n1, qa.n2, Aa, Ba, Ca);
  Powers::support_components(wb, qb.n1, qb.n2, Ab, Bb, Cb);
  Powers::support_inner(wa, Ca);
  Powers::support_inner(wb, Cb);
  Powers::support_outer(wa);
  Powers::support_outer(wb);
  ra = nested_support_from<Powers>(qa, na, Aa, Ba, Ca, wa, want_curvature);
  rb = nested_support_from<Powers>(qb, nb, Ab, Bb, Cb, wb, want_curvature);
}

#if SQDEM_PAIR_SIMD
// nested_support_from for two runtime-exponent bodies, one per lane: the
// same operations (the scalar branches as selects: S = 0 -> all 0, zero
// components -> the power_ratio limits, P = 0 -> the z-axis limit), so each
// lane has the scalar result's bits; 6 two-lane divisions instead of 12.
KOKKOS_FORCEINLINE_FUNCTION void nested_support_from2(const SuperQuadric& qa, const Vec3& na,
                                                      const SuperQuadric& qb, const Vec3& nb, __m128d A,
                                                      __m128d B, __m128d C, const SupportPowers2& w,
                                                      bool want_curvature, NestedSupport& ra,
                                                      NestedSupport& rb) {
  const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0), two = _mm_set1_pd(2.0);
  const __m128d has = _mm_cmpgt_pd(w.S, zero);
  const __m128d h = _mm_and_pd(has, _mm_mul_pd(w.S, w.inv_sigma));
  const auto sign = [&](double u, double v) {
    return select2(_mm_cmplt_pd(lanes(u, v), zero), _mm_set1_pd(-1.0), one);
  };
  const __m128d sx = sign(na.x, nb.x), sy = sign(na.y, nb.y), sz = sign(na.z, nb.z);
  const __m128d a = lanes(qa.a, qb.a), b = lanes(qa.b, qb.b), c = lanes(qa.c, qb.c);
  const __m128d x = _mm_and_pd(has, _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(sx, a), w.tA), w.outer));
  const __m128d y = _mm_and_pd(has, _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(sy, b), w.tB), w.outer));
  const __m128d z = _mm_and_pd(has, _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(sz, c), w.tC), w.inv_sigma));
  ra = NestedSupport{};
  rb = NestedSupport{};
  ra.h = lane0(h), rb.h = lane1(h);
  ra.x = {lane0(x), lane0(y), lane0(z)};
  rb.x = {lane1(x), lane1(y), lane1(z)};
  if (!want_curvature) return;
  // RuntimePowers::curvature
  const __m128d n1 = lanes(qa.n1, qb.n1), n2 = lanes(qa.n2, qb.n2);
  const __m128d n1_is2 = _mm_cmpeq_pd(n1, two);
  const __m128d lim1 = _mm_and_pd(n1_is2, one), lim2 = _mm_and_pd(_mm_cmpeq_pd(n2, two), one);
  const __m128d hos = _mm_mul_pd(h, w.inv_sigma);
  const __m128d rP = select2(_mm_cmpgt_pd(w.tP, zero), _mm_div_pd(w.P, _mm_mul_pd(hos, w.tP)), lim1);
  const __m128d hasP = _mm_cmpgt_pd(w.P, zero);
  const __m128d iP = _mm_div_pd(one, w.P);
  const __m128d xiA =
      select2(_mm_cmpgt_pd(w.tA, zero), _mm_div_pd(_mm_mul_pd(A, w.sigma2), _mm_mul_pd(w.P, w.tA)), lim2);
  const __m128d xiB =
      select2(_mm_cmpgt_pd(w.tB, zero), _mm_div_pd(_mm_mul_pd(B, w.sigma2), _mm_mul_pd(w.P, w.tB)), lim2);
  const __m128d qA = _mm_mul_pd(A, iP), qB = _mm_mul_pd(B, iP);
  const __m128d zC = select2(_mm_cmpgt_pd(w.tC, zero), _mm_div_pd(C, _mm_mul_pd(hos, w.tC)), lim1);
  // nested_support_from: one division for the three reciprocal semi-axes
  const __m128d iabc = _mm_div_pd(one, _mm_mul_pd(_mm_mul_pd(a, b), c));
  const __m128d ia = _mm_mul_pd(_mm_mul_pd(b, c), iabc), ib = _mm_mul_pd(_mm_mul_pd(a, c), iabc);
  const __m128d ic = _mm_mul_pd(_mm_mul_pd(a, b), iabc);
  const __m128d n2m1rP = _mm_mul_pd(_mm_sub_pd(n2, one), rP);
  const __m128d Dx = select2(hasP, _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(n2m1rP, xiA), ia), ia),
                             _mm_and_pd(n1_is2, _mm_mul_pd(ia, ia)));
  const __m128d Dy = select2(hasP, _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(n2m1rP, xiB), ib), ib),
                             _mm_and_pd(n1_is2, _mm_mul_pd(ib, ib)));
  const __m128d Dz = _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(_mm_sub_pd(n1, one), zC), ic), ic);
  const __m128d qx = _mm_and_pd(hasP, _mm_mul_pd(_mm_mul_pd(sx, qA), ia));
  const __m128d qy = _mm_and_pd(hasP, _mm_mul_pd(_mm_mul_pd(sy, qB), ib));
  const __m128d alpha = _mm_and_pd(hasP, _mm_mul_pd(_mm_sub_pd(n1, n2), rP));
  const __m128d Dxm = _mm_and_pd(has, Dx), Dym = _mm_and_pd(has, Dy), Dzm = _mm_and_pd(has, Dz);
  const __m128d qxm = _mm_and_pd(has, qx), qym = _mm_and_pd(has, qy), am = _mm_and_pd(has, alpha);
  ra.D = {lane0(Dxm), lane0(Dym), lane0(Dzm)};
  rb.D = {lane1(Dxm), lane1(Dym), lane1(Dzm)};
  ra.q = {lane0(qxm), lane0(qym), 0.0};
  rb.q = {lane1(qxm), lane1(qym), 0.0};
  ra.alpha = lane0(am), rb.alpha = lane1(am);
}
#endif

// Two runtime-exponent support points: both bodies in the lanes of
// RuntimePairPowers and nested_support_from2 (SSE2), else (or when a lane
// leaves the fast paths) the interleaved scalar stages; the same bits
// either way.
KOKKOS_INLINE_FUNCTION void nested_support_pair_runtime(const SuperQuadric& qa, const Vec3& na,
                                                        const SuperQuadric& qb, const Vec3& nb,
                                                        bool want_curvature, NestedSupport& ra,
                                                        NestedSupport& rb) {
#if SQDEM_PAIR_SIMD
  const __m128d A = _mm_mul_pd(lanes(qa.a, qb.a), lanes(std::fabs(na.x), std::fabs(nb.x)));
  const __m128d B = _mm_mul_pd(lanes(qa.b, qb.b), lanes(std::fabs(na.y), std::fabs(nb.y)));
  const __m128d C = _mm_mul_pd(lanes(qa.c, qb.c), lanes(std::fabs(na.z), std::fabs(nb.z)));
  SupportPowers2 w;
  if (RuntimePairPowers::support(lanes(qa.n1, qb.n1), lanes(qa.n2, qb.n2), A, B, C, w)) {
    nested_support_from2(qa, na, qb, nb, A, B, C, w, want_curvature, ra, rb);
    return;
  }
#endif
  nested_support_pair_with<RuntimePowers>(qa, na, qb, nb, want_curvature, ra, rb);
}
}  // namespace detail

// Both exponents in {2, 3, 4, 8} (n1 != n2): FixedPowers, else RuntimePowers.
KOKKOS_INLINE_FUNCTION NestedSupport nested_support(const SuperQuadric& q, const Vec3& n,
                                                    bool want_curvature) {
  switch (detail::nested_policy_index(q)) {
#define SQDEM_CASE(K, N1, N2) \
  case K:                     \
    return detail::nested_support_with<detail::FixedPowers<N1, N2>>(q, n, want_curvature);
    SQDEM_FIXED_EXPONENT_PAIRS(SQDEM_CASE)
#undef SQDEM_CASE
    default:
      return detail::nested_support_with<detail::RuntimePowers>(q, n, want_curvature);
  }
}

// nested_support for two shapes (n1 != n2 each) at once: ra = support of qa
// along na, rb = of qb along nb, bit-identical to two nested_support calls.
// Interleaved when both take the same exponent policy (the shapes of one
// particle type, or two runtime-exponent shapes), else one after the other.
KOKKOS_INLINE_FUNCTION void nested_support_pair(const SuperQuadric& qa, const Vec3& na,
                                                const SuperQuadric& qb, const Vec3& nb, bool want_curvature,
                                                NestedSupport& ra, NestedSupport& rb) {
  const int ka = detail::nested_policy_index(qa), kb = detail::nested_policy_index(qb);
  if (ka != kb) {
    ra = nested_support(qa, na, want_curvature);
    rb = nested_support(qb, nb, want_curvature);
    return;
  }
  switch (ka) {
#define SQDEM_NESTED_SUPPORT_PAIR(K, N1, N2)                                                                 \
  case K:                                                                                                    \
    return detail::nested_support_pair_with<detail::FixedPowers<N1, N2>>(qa, na, qb, nb, want_curvature, ra, \
                                                                         rb);
    SQDEM_FIXED_EXPONENT_PAIRS(SQDEM_NESTED_SUPPORT_PAIR)
#undef SQDEM_NESTED_SUPPORT_PAIR
    default:
      return detail::nested_support_pair_runtime(qa, na, qb, nb, want_curvature, ra, rb);
  }
}

// Gauge G, grad G and the parts of Hess G = diag(D) + alpha q q^T - rank_one grad G grad G^T
// at a body-frame point x (all body coordinates). Normalised by
// s = max(X, Y, Z) like inside_outside.hpp (5 powers, as there, via pow_log):
//   pX = Xp^(n2-2), pY = Yp^(n2-2), u = Xp^n2 + Yp^n2, w = u^(n1/n2-1),
//   pZ = Zp^(n1-2), phi = u w + Zp^n1 in [1, 2], k = phi^(1/n1-1), G = s k phi;
//   grad_X = k w pX Xp, grad_Z = k pZ Zp;  s D_X = (n2-1) k w pX,  s D_Z = (n1-1) k pZ;
//   s alpha q_X q_Y = (n1-n2) k w Xp^(n2-1) Yp^(n2-1) / u  (each factor bounded).
// At x = 0 (a cone point of G) everything is 0.
struct NestedGauge {
  double G = 0.0;
  Vec3 gradient;
  Vec3 D;
  Vec3 q;
  double alpha = 0.0;
  double rank_one = 0.0;
};

namespace detail {
// The point in scaled coordinates: 1 / semi-axes, s = max(X, Y, Z) and the
// normalised (Xp, Yp, Zp) = (X, Y, Z) / s (scalars: no array in memory).
struct GaugeScaled {
  double ia = 0.0, ib = 0.0, ic = 0.0, s = 0.0, inv_s = 0.0, Xp = 0.0, Yp = 0.0, Zp = 0.0;
};

KOKKOS_FORCEINLINE_FUNCTION GaugeScaled gauge_scaled(const SuperQuadric& q, const Vec3& x) {
  GaugeScaled c;
  c.ia = 1.0 / q.a;
  c.ib = 1.0 / q.b;
  c.ic = 1.0 / q.c;
  const double vx = std::fabs(x.x) * c.ia, vy = std::fabs(x.y) * c.ib, vz = std::fabs(x.z) * c.ic;
  double s = 0.0;
  s = vx > s ? vx : s;
  s = vy > s ? vy : s;
  s = vz > s ? vz : s;
  c.s = s;
  if (!(s > 0.0)) return c;
  c.inv_s = 1.0 / s;
  c.Xp = vx * c.inv_s;
  c.Yp = vy * c.inv_s;
  c.Zp = vz * c.inv_s;
  return c;
}

// G, grad G and the Hessian parts from the powers (c.s > 0).
KOKKOS_FORCEINLINE_FUNCTION NestedGauge nested_gauge_from(const SuperQuadric& q, const Vec3& x,
                                                          const GaugeScaled& c, const GaugePowers& gp) {
  NestedGauge out;
  const double n1 = q.n1, n2 = q.n2;
  const double ia[3] = {c.ia, c.ib, c.ic};
  const double s = c.s, inv_s = c.inv_s;
  const double pX = gp.pX, pY = gp.pY, QX = gp.QX, QY = gp.QY, u = gp.u, w = gp.w, pZ = gp.pZ, QZ = gp.QZ;
  const double phi = gp.phi, k = gp.k;
  out.G = s * k * phi;
  const double gx = k * w * QX, gy = k * w * QY, gz = k * QZ;
  out.gradient = {(x.x < 0.0 ? -gx : gx) * ia[0], (x.y < 0.0 ? -gy : gy) * ia[1],
                  (x.z < 0.0 ? -gz : gz) * ia[2]};
  const double kd = k * inv_s;
  out.D = {(n2 - 1.0) * kd * w * pX * ia[0] * ia[0], (n2 - 1.0) * kd * w * pY * ia[1] * ia[1],
           (n1 - 1.0) * kd * pZ * ia[2] * ia[2]};
  if (u > 0.0) {
    out.alpha = (n1 - n2) * kd * w * gp.inv_u;
    out.q = {(x.x < 0.0 ? -QX : QX) * ia[0], (x.y < 0.0 ? -QY : QY) * ia[1], 0.0};
  } else if (n1 == 2.0) {  // z axis of an n1 = 2 shape: the x-axis limit (inside_outside.hpp)
    out.D.x = kd * ia[0] * ia[0];
    out.D.y = kd * ia[1] * ia[1];
  }
  out.rank_one = (n1 - 1.0) * inv_s * gp.inv_G_scaled;  // (n1 - 1) / G
  return out;
}

template <class Powers>
KOKKOS_INLINE_FUNCTION NestedGauge nested_gauge_parts_with(const SuperQuadric& q, const Vec3& x) {
  const GaugeScaled c = gauge_scaled(q, x);
  if (!(c.s > 0.0)) return NestedGauge{};
  return nested_gauge_from(q, x, c, Powers::gauge(q.n1, q.n2, c.Xp, c.Yp, c.Zp));
}

// Two gauges with the same exponent policy, their chains interleaved stage
// by stage (see nested_support_pair_with).
template <class Powers>
KOKKOS_INLINE_FUNCTION void nested_gauge_pair_with(const SuperQuadric& qa, const Vec3& xa,
                                                   const SuperQuadric& qb, const Vec3& xb, NestedGauge& ga,
                                                   NestedGauge& gb) {
  const GaugeScaled ca = gauge_scaled(qa, xa), cb = gauge_scaled(qb, xb);
  if (!(ca.s > 0.0) || !(cb.s > 0.0)) {  // a point at a centroid (a cone point of G): one at a time
    ga = nested_gauge_parts_with<Powers>(qa, xa);
    gb = nested_gauge_parts_with<Powers>(qb, xb);
    return;
  }
  GaugePowers pa, pb;
  Powers::gauge_components(pa, qa.n1, qa.n2, ca.Xp, ca.Yp, ca.Zp);
  Powers::gauge_components(pb, qb.n1, qb.n2, cb.Xp, cb.Yp, cb.Zp);
  Powers::gauge_inner(pa, qa.n1, qa.n2, ca.Zp);
  Powers::gauge_inner(pb, qb.n1, qb.n2, cb.Zp);
  Powers::gauge_outer(pa, qa.n1, qa.n2);
  Powers::gauge_outer(pb, qb.n1, qb.n2);
  ga = nested_gauge_from(qa, xa, ca, pa);
  gb = nested_gauge_from(qb, xb, cb, pb);
}

#if SQDEM_PAIR_SIMD
// gauge_scaled and nested_gauge_from for two runtime-exponent bodies, one
// per lane (as nested_support_from2: the same operations, branches as
// selects, so each lane has the scalar bits).
struct GaugeScaled2 {
  __m128d ia, ib, ic, s, inv_s, Xp, Yp, Zp;
};
// False when a point is at its body's centroid (s = 0: the scalar path).
KOKKOS_FORCEINLINE_FUNCTION bool gauge_scaled2(const SuperQuadric& qa, const Vec3& xa, const SuperQuadric& qb,
                                               const Vec3& xb, GaugeScaled2& c) {
  const __m128d one = _mm_set1_pd(1.0), abs_mask = _mm_set1_pd(-0.0);
  c.ia = _mm_div_pd(one, lanes(qa.a, qb.a));
  c.ib = _mm_div_pd(one, lanes(qa.b, qb.b));
  c.ic = _mm_div_pd(one, lanes(qa.c, qb.c));
  const __m128d vx = _mm_mul_pd(_mm_andnot_pd(abs_mask, lanes(xa.x, xb.x)), c.ia);
  const __m128d vy = _mm_mul_pd(_mm_andnot_pd(abs_mask, lanes(xa.y, xb.y)), c.ib);
  const __m128d vz = _mm_mul_pd(_mm_andnot_pd(abs_mask, lanes(xa.z, xb.z)), c.ic);
  // s = v > s ? v : s in turn, from 0 (maxpd(v, s) is exactly that select)
  c.s = _mm_max_pd(vz, _mm_max_pd(vy, _mm_max_pd(vx, _mm_setzero_pd())));
  c.inv_s = _mm_div_pd(one, c.s);
  c.Xp = _mm_mul_pd(vx, c.inv_s);
  c.Yp = _mm_mul_pd(vy, c.inv_s);
  c.Zp = _mm_mul_pd(vz, c.inv_s);
  return all_lanes(_mm_cmpgt_pd(c.s, _mm_setzero_pd()));
}

KOKKOS_FORCEINLINE_FUNCTION void nested_gauge_from2(const SuperQuadric& qa, const Vec3& xa,
                                                    const SuperQuadric& qb, const Vec3& xb,
                                                    const GaugeScaled2& c, const GaugePowers2& gp,
                                                    NestedGauge& ga, NestedGauge& gb) {
  const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0), sign_bit = _mm_set1_pd(-0.0);
  const __m128d n1 = lanes(qa.n1, qb.n1), n2 = lanes(qa.n2, qb.n2);
  // (x_i < 0 ? -v : v)
  const auto signed_by = [&](double ua, double ub, __m128d v) {
    return select2(_mm_cmplt_pd(lanes(ua, ub), zero), _mm_xor_pd(v, sign_bit), v);
  };
  const __m128d G = _mm_mul_pd(_mm_mul_pd(c.s, gp.k), gp.phi);
  const __m128d kw = _mm_mul_pd(gp.k, gp.w);
  const __m128d gx = _mm_mul_pd(signed_by(xa.x, xb.x, _mm_mul_pd(kw, gp.QX)), c.ia);
  const __m128d gy = _mm_mul_pd(signed_by(xa.y, xb.y, _mm_mul_pd(kw, gp.QY)), c.ib);
  const __m128d gz = _mm_mul_pd(signed_by(xa.z, xb.z, _mm_mul_pd(gp.k, gp.QZ)), c.ic);
  const __m128d kd = _mm_mul_pd(gp.k, c.inv_s);
  const __m128d n2m1kdw = _mm_mul_pd(_mm_mul_pd(_mm_sub_pd(n2, one), kd), gp.w);
  __m128d Dx = _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(n2m1kdw, gp.pX), c.ia), c.ia);
  __m128d Dy = _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(n2m1kdw, gp.pY), c.ib), c.ib);
  const __m128d Dz =
      _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(_mm_mul_pd(_mm_sub_pd(n1, one), kd), gp.pZ), c.ic), c.ic);
  const __m128d has_u = _mm_cmpgt_pd(gp.u, zero);
  const __m128d alpha =
      _mm_and_pd(has_u, _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(_mm_sub_pd(n1, n2), kd), gp.w), gp.inv_u));
  const __m128d qx = _mm_and_pd(has_u, _mm_mul_pd(signed_by(xa.x, xb.x, gp.QX), c.ia));
  const __m128d qy = _mm_and_pd(has_u, _mm_mul_pd(signed_by(xa.y, xb.y, gp.QY), c.ib));
  // z axis of an n1 = 2 shape (u = 0): the x-axis limit
  const __m128d axis_limit = _mm_andnot_pd(has_u, _mm_cmpeq_pd(n1, _mm_set1_pd(2.0)));
  Dx = select2(axis_limit, _mm_mul_pd(_mm_mul_pd(kd, c.ia), c.ia), Dx);
  Dy = select2(axis_limit, _mm_mul_pd(_mm_mul_pd(kd, c.ib), c.ib), Dy);
  const __m128d rank_one = _mm_mul_pd(_mm_mul_pd(_mm_sub_pd(n1, one), c.inv_s), gp.inv_G_scaled);
  ga = NestedGauge{};
  gb = NestedGauge{};
  ga.G = lane0(G), gb.G = lane1(G);
  ga.gradient = {lane0(gx), lane0(gy), lane0(gz)};
  gb.gradient = {lane1(gx), lane1(gy), lane1(gz)};
  ga.D = {lane0(Dx), lane0(Dy), lane0(Dz)};
  gb.D = {lane1(Dx), lane1(Dy), lane1(Dz)};
  ga.q = {lane0(qx), lane0(qy), 0.0};
  gb.q = {lane1(qx), lane1(qy), 0.0};
  ga.alpha = lane0(alpha), gb.alpha = lane1(alpha);
  ga.rank_one = lane0(rank_one), gb.rank_one = lane1(rank_one);
}
#endif

// Two runtime-exponent gauges: gauge_scaled2, RuntimePairPowers and
// nested_gauge_from2 (SSE2 lanes) when they can, else the interleaved scalar
// stages; the same bits either way.
KOKKOS_INLINE_FUNCTION void nested_gauge_pair_runtime(const SuperQuadric& qa, const Vec3& xa,
                                                      const SuperQuadric& qb, const Vec3& xb, NestedGauge& ga,
                                                      NestedGauge& gb) {
#if SQDEM_PAIR_SIMD
  GaugeScaled2 c;
  GaugePowers2 p;
  if (gauge_scaled2(qa, xa, qb, xb, c) &&
      RuntimePairPowers::gauge(lanes(qa.n1, qb.n1), lanes(qa.n2, qb.n2), c.Xp, c.Yp, c.Zp, p)) {
    nested_gauge_from2(qa, xa, qb, xb, c, p, ga, gb);
    return;
  }
#endif
  nested_gauge_pair_with<RuntimePowers>(qa, xa, qb, xb, ga, gb);
}
}  // namespace detail

KOKKOS_INLINE_FUNCTION NestedGauge nested_gauge_parts(const SuperQuadric& q, const Vec3& x) {
  switch (detail::nested_policy_index(q)) {
#define SQDEM_CASE(K, N1, N2) \
  case K:                     \
    return detail::nested_gauge_parts_with<detail::FixedPowers<N1, N2>>(q, x);
    SQDEM_FIXED_EXPONENT_PAIRS(SQDEM_CASE)
#undef SQDEM_CASE
    default:
      return detail::nested_gauge_parts_with<detail::RuntimePowers>(q, x);
  }
}

// nested_gauge_parts of two shapes (n1 != n2 each) at body-frame points xa,
// xb, bit-identical to two single calls; interleaved when both take the same
// exponent policy (as nested_support_pair).
KOKKOS_INLINE_FUNCTION void nested_gauge_pair(const SuperQuadric& qa, const Vec3& xa, const SuperQuadric& qb,
                                              const Vec3& xb, NestedGauge& ga, NestedGauge& gb) {
  const int ka = detail::nested_policy_index(qa), kb = detail::nested_policy_index(qb);
  if (ka != kb) {
    ga = nested_gauge_parts(qa, xa);
    gb = nested_gauge_parts(qb, xb);
    return;
  }
  switch (ka) {
#define SQDEM_NESTED_GAUGE_PAIR(K, N1, N2) \
  case K:                                  \
    return detail::nested_gauge_pair_with<detail::FixedPowers<N1, N2>>(qa, xa, qb, xb, ga, gb);
    SQDEM_FIXED_EXPONENT_PAIRS(SQDEM_NESTED_GAUGE_PAIR)
#undef SQDEM_NESTED_GAUGE_PAIR
    default:
      return detail::nested_gauge_pair_runtime(qa, xa, qb, xb, ga, gb);
  }
}

// The same as a ShapeFunction (value G - 1, full Hessian): for tests and
// callers that want the assembled matrix.
KOKKOS_INLINE_FUNCTION ShapeFunction nested_gauge(const SuperQuadric& q, const Vec3& x) {
  ShapeFunction out;
  const NestedGauge p = nested_gauge_parts(q, x);
  out.value = p.G - 1.0;
  if (!(p.G > 0.0)) return out;
  out.gradient = p.gradient;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      out.hessian.m[i][j] =
          (i == j ? p.D[i] : 0.0) + p.alpha * p.q[i] * p.q[j] - p.rank_one * p.gradient[i] * p.gradient[j];
  return out;
}

#undef SQDEM_FIXED_EXPONENT_PAIRS

}  // namespace sqdem::geometry
