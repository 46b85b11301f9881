#pragma once
// Super-quadric / super-quadric narrow phase: the midway-point (common
// normal) formulation with the gauge G = (f+1)^(1/n1) of eq. 4.
//
// Unknowns X (3) and lambda > 0 solve
//   grad G_A(X) + lambda grad G_B(X) = 0,   G_A(X) - G_B(X) = 0,
// the optimality conditions of the convex problem  s* = min_X max(G_A, G_B):
// X is where copies of A and B scaled by s* about their centroids touch
// (Perram-Wertheim-like contact function). The solution is unique for
// convex shapes, symmetric in A and B (lambda -> 1/lambda), and decides
// contact exactly: s* < 1 iff the bodies share interior points. Gauges are
// homogeneous of degree 1, so Newton sees near-linear functions whatever the
// blockiness (f itself grows like |x|^n1). The Jacobian is 4x4 and solved
// directly.
//
// Contact normal n = normalise(grad G_A / |grad G_A| - grad G_B / |grad G_B|),
// overlap delta = h_A(n) + h_B(-n) - n . (x_B - x_A) (contact_geometry.hpp),
// contact point: tangentially at X, along n halfway between the support
// points s_A(n) and s_B(-n). Using X tangentially keeps the point stable on
// nearly parallel flat faces, where the support points slide fast.
//
// Separation certificate: a solve that proves a pair separated stores a
// separating direction in both body frames (PairState::separation_in_a/b).
// The next call first evaluates the gap n.(x_B - x_A) - h_A(n) - h_B(-n)
// along that direction, carried by the rotations, with the exact support
// functions: a positive gap along any direction proves separation, so the
// pair is reported apart (kSeparationCertificate) without OBB or Newton.
// In a settled DEM bed about a third of the skin-list candidates are such
// pairs (bench/contact/RESULTS.md).
//
// Warm polish (warm_polish_contact): a pair in contact last call skips the
// midway solve; its stored normal is polished directly and contact is
// certified by a point inside both bodies. Anything undecided goes on to the
// full method below.
//
// Globalisation: backtracking line search on the scaled residual and a step
// cap of half a particle size. Fallback chain when an attempt fails:
// warm start -> cold start (exact crossing of the centroid line) ->
// continuation from spheres (shapes morphed from radius (abc)^(1/3) and
// exponents 2 to the real ones) -> small-step damped Newton -> flagged
// kUnresolved (never reported as contact or miss).
#include <sqdem/contact/body.hpp>
#include <sqdem/contact/contact_geometry.hpp>
#include <sqdem/contact/ellipsoid_width.hpp>
#include <sqdem/contact/obb.hpp>
#include <sqdem/contact/sphere_contact.hpp>
#include <sqdem/geometry/nested_exponent.hpp>
#include <sqdem/geometry/superquadric.hpp>

namespace sqdem::contact {

struct NewtonOptions {
  double tolerance = 1e-10;  // on |grad G_A + lambda grad G_B| / |grad G_A| and |G_A - G_B|
  // Per attempt. 50, not 30: cold random mixed-exponent pairs that need 31-50
  // iterations then converge without the continuation (bench_contact
  // --fallbacks 100000: 1.3e-4 -> 9e-5 of them fall back; more does not help).
  int max_iterations = 50;
  int morph_steps = 6;       // continuation stages
  int robust_iterations = 300;
  bool use_obb = true;  // OBB separating-axis reject before Newton
  bool use_warm_start = true;
  // Normal polish: stop when the Newton turn (rad) is below this; the width
  // error left is ~ R turn^2 / 2, i.e. ~1e-13 d_v at 1e-6.
  double polish_tolerance = 1e-6;
  // Ellipsoid common normal (ellipsoid_width.hpp): a normal is also accepted
  // without a further full Newton turn when the turn it still needs is
  // provably (or, after a chord turn, estimated) below this (rad), an error
  // that leaves the width exact to round-off. 0: only the turn <= tol rule.
  double polish_accept = 1e-9;
  // Warm polish: a pair in contact last call first polishes its stored
  // normal (no midway solve); more than this many iterations -> full method.
  bool use_warm_polish = true;
  int warm_polish_iterations = 4;
  bool sphere_short_path = true;  // false forces spheres through Newton (tests)
  // Separated pairs: re-check the stored separating direction before any
  // solve (false: every separated candidate goes through OBB and Newton).
  bool use_separation_certificate = true;
};

namespace detail {

struct GaugeEval {
  double G = 0.0;
  Vec3 g;  // world gradient
  Mat3 H;  // world Hessian
};

// Mixed exponents: world Hessian R diag(D) R^T + alpha (Rq)(Rq)^T - c g g^T.
KOKKOS_INLINE_FUNCTION GaugeEval gauge_eval_nested(const PosedShape& b, const geometry::NestedGauge& f) {
  GaugeEval e;
  e.G = f.G;
  e.g = b.R * f.gradient;
  const Vec3 rq = b.R * f.q;
  const Mat3& R = b.R;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      const double v = R.m[i][0] * f.D.x * R.m[j][0] + R.m[i][1] * f.D.y * R.m[j][1] +
                       R.m[i][2] * f.D.z * R.m[j][2] + f.alpha * rq[i] * rq[j] - f.rank_one * e.g[i] * e.g[j];
      e.H.m[i][j] = v;
      e.H.m[j][i] = v;
    }
  return e;
}

KOKKOS_INLINE_FUNCTION GaugeEval eval_gauge(const geometry::SuperQuadric& q, const PosedShape& b,
                                            const Vec3& X) {
  GaugeEval e;
  if (q.n1 == q.n2 && q.n1 != 2.0) {  // world Hessian R diag(D) R^T - c g g^T
    const geometry::EqualExponentGauge f = geometry::equal_exponent_gauge_parts(q, b.to_body(X));
    e.G = f.G;
    e.g = b.R * f.gradient;
    const Mat3& R = b.R;
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) {
        const double v = R.m[i][0] * f.D.x * R.m[j][0] + R.m[i][1] * f.D.y * R.m[j][1] +
                         R.m[i][2] * f.D.z * R.m[j][2] - f.rank_one * e.g[i] * e.g[j];
        e.H.m[i][j] = v;
        e.H.m[j][i] = v;
      }
    return e;
  }
  if (q.n1 != q.n2) return gauge_eval_nested(b, geometry::nested_gauge_parts(q, b.to_body(X)));
  const geometry::ShapeFunction f = geometry::scaled_inside_outside_full(q, b.to_body(X));
  e.G = f.value + 1.0;
  e.g = b.R * f.gradient;
  e.H = b.R * f.hessian * transpose(b.R);
  return e;
}

// Both gauges at the same world point X (the midway system needs them
// together): for two mixed-exponent shapes one kernel call with the two
// chains interleaved (geometry::nested_gauge_pair), the same bits as two
// eval_gauge calls.
KOKKOS_FORCEINLINE_FUNCTION void eval_gauge_pair(const geometry::SuperQuadric& qa, const PosedShape& A,
                                                 const geometry::SuperQuadric& qb, const PosedShape& B,
                                                 const Vec3& X, GaugeEval& ea, GaugeEval& eb) {
  if (qa.n1 != qa.n2 && qb.n1 != qb.n2) {
    geometry::NestedGauge fa, fb;
    geometry::nested_gauge_pair(qa, A.to_body(X), qb, B.to_body(X), fa, fb);
    ea = gauge_eval_nested(A, fa);
    eb = gauge_eval_nested(B, fb);
    return;
  }
  ea = eval_gauge(qa, A, X);
  eb = eval_gauge(qb, B, X);
}

// G alone (no derivatives) at world point X.
KOKKOS_INLINE_FUNCTION double gauge_value(const PosedShape& b, const Vec3& X) {
  if (b.fast_kernels()) return geometry::equal_exponent_gauge_parts(b.shape, b.to_body(X)).G;
  return geometry::gauge(b.shape, b.to_body(X));
}

// Solve the 4x4 system M y = r in place (Gaussian elimination, partial
// pivoting). False if M is numerically singular (a pivot <= 1e-300).
// Latency matters here (it sits on the warm polish's dependent chain): one
// division per pivot, its reciprocal reused by the elimination and the back
// substitution (4 divisions, was 10), and the pivot row brought up by
// compare-and-swap with each row below (selects, no data-dependent branch
// or indexing, so M stays in registers). The pivot is the same as the
// classic search's (the largest |M[i][c]|, the first of equals), so the
// results differ only by the rounding of x * (1/p) against x / p.
KOKKOS_INLINE_FUNCTION void swap_rows_if(bool s, double (&a)[4], double& ra, double (&b)[4], double& rb,
                                         int from) {
  for (int j = from; j < 4; ++j) {
    const double t = a[j];
    a[j] = s ? b[j] : t;
    b[j] = s ? t : b[j];
  }
  const double t = ra;
  ra = s ? rb : t;
  rb = s ? t : rb;
}

KOKKOS_INLINE_FUNCTION bool solve4(double M[4][4], double r[4]) {
  double inv[4];
  bool regular = true;
  for (int c = 0; c < 4; ++c) {
    for (int i = c + 1; i < 4; ++i)
      swap_rows_if(std::fabs(M[i][c]) > std::fabs(M[c][c]), M[c], r[c], M[i], r[i], c);
    regular = regular && std::fabs(M[c][c]) > 1e-300;
    inv[c] = 1.0 / M[c][c];
    for (int i = c + 1; i < 4; ++i) {
      const double f = M[i][c] * inv[c];
      for (int j = c + 1; j < 4; ++j) M[i][j] -= f * M[c][j];
      r[i] -= f * r[c];
    }
  }
  if (!regular) return false;
  for (int c = 3; c >= 0; --c) {
    double s = r[c];
    for (int j = c + 1; j < 4; ++j) s -= M[c][j] * r[j];
    r[c] = s * inv[c];
  }
  return true;
}

struct MidwayIterate {
  Vec3 X;
  double lambda = 1.0;
};

// Scaled residual: the gradient part times the length scale L, so both parts
// are dimensionless.
KOKKOS_INLINE_FUNCTION double midway_merit(const GaugeEval& A, const GaugeEval& B, double lambda, double L) {
  const Vec3 r = L * (A.g + lambda * B.g);
  const double r4 = A.G - B.G;
  return norm2(r) + r4 * r4;
}
// Converged when the residual is below tol, or below a tenth of the
// distance of s = G from 1 (capped at 1e-4): the midway point only decides
// contact (s < 1), starts the normal polish and places the contact point
// tangentially, so a warm-started pair far from touching needs no
// iteration, while pairs near touching converge fully. Only for smooth
// shapes (`loose`): on blocky faces the polish stalls (singular inverse
// curvature) and relies on an accurate midway normal.
KOKKOS_INLINE_FUNCTION bool midway_converged(const GaugeEval& A, const GaugeEval& B, double lambda,
                                             double tol, bool loose) {
  const double ga = norm(A.g);
  double t = loose ? 0.1 * std::fabs(1.0 - 0.5 * (A.G + B.G)) : 0.0;
  t = t > 1e-4 ? 1e-4 : t;
  t = t > tol ? t : tol;
  return norm(A.g + lambda * B.g) <= t * ga && std::fabs(A.G - B.G) <= t * (A.G > 1.0 ? A.G : 1.0);
}

// One Newton attempt from `it`. Returns true on convergence; `it` holds the
// last iterate either way; iterations are added to `iters`.
KOKKOS_INLINE_FUNCTION bool midway_newton(const geometry::SuperQuadric& qa, const PosedShape& A,
                                          const geometry::SuperQuadric& qb, const PosedShape& B,
                                          MidwayIterate& it, double L, double tol, int max_iter,
                                          double max_step, int& iters) {
  const bool loose = qa.n1 == 2.0 && qa.n2 == 2.0 && qb.n1 == 2.0 && qb.n2 == 2.0;
  GaugeEval ea, eb;
  eval_gauge_pair(qa, A, qb, B, it.X, ea, eb);
  double merit = midway_merit(ea, eb, it.lambda, L);
  for (int k = 0; k <= max_iter; ++k) {
    if (midway_converged(ea, eb, it.lambda, tol, loose)) return true;
    if (k == max_iter) break;
    ++iters;
    double M[4][4];
    double r[4];
    const Vec3 rg = L * (ea.g + it.lambda * eb.g);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) M[i][j] = L * (ea.H(i, j) + it.lambda * eb.H(i, j));
      M[i][3] = L * eb.g[i];
      M[3][i] = ea.g[i] - eb.g[i];
      r[i] = -rg[i];
    }
    M[3][3] = 0.0;
    r[3] = -(ea.G - eb.G);
    if (!solve4(M, r)) return false;
    Vec3 dX{r[0], r[1], r[2]};
    double dl = r[3];
    // Step cap (trust radius) and positivity of the multiplier.
    double scale = 1.0;
    const double step = norm(dX);
    if (step > max_step) scale = max_step / step;
    if (it.lambda + scale * dl < 0.1 * it.lambda) scale = 0.9 * it.lambda / -dl;
    double alpha = scale;
    bool accepted = false;
    for (int ls = 0; ls < 30; ++ls) {
      MidwayIterate trial{it.X + alpha * dX, it.lambda + alpha * dl};
      GaugeEval ta, tb;
      eval_gauge_pair(qa, A, qb, B, trial.X, ta, tb);
      const double m = midway_merit(ta, tb, trial.lambda, L);
      if (m <= (1.0 - 1e-4 * alpha) * merit) {
        it = trial;
        ea = ta;
        eb = tb;
        merit = m;
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) return false;
    // A multiplier collapsing to 0 (each step may divide it by 10) heads for
    // a spurious minimum of the merit with grad G_A + lambda grad G_B ~ grad G_A
    // (seen on mixed-exponent AR 4 pairs from the cold start): restart it at
    // the value the solution has, lambda = |grad G_A| / |grad G_B|.
    const double lambda_ref = norm(ea.g) / norm(eb.g);
    if (it.lambda < 1e-3 * lambda_ref) {
      it.lambda = lambda_ref;
      merit = midway_merit(ea, eb, it.lambda, L);
    }
  }
  return false;
}

// Cold start: the point of the centroid line where G_A = G_B, exact because
// the gauges are homogeneous: G_A(x_A + t d) = t G_A(d), G_B = (1 - t) G_B(-d).
KOKKOS_INLINE_FUNCTION MidwayIterate midway_cold_start(const geometry::SuperQuadric& qa, const PosedShape& A,
                                                       const geometry::SuperQuadric& qb,
                                                       const PosedShape& B) {
  const Vec3 d = B.x - A.x;
  const double ga = geometry::gauge(qa, transpose_times(A.R, d));
  const double gb = geometry::gauge(qb, transpose_times(B.R, -d));
  const double t = ga + gb > 0.0 ? gb / (ga + gb) : 0.5;
  MidwayIterate it;
  it.X = A.x + t * d;
  const GaugeEval ea = eval_gauge(qa, A, it.X), eb = eval_gauge(qb, B, it.X);
  const double gb2 = norm2(eb.g);
  const double proj = -dot(ea.g, eb.g);
  it.lambda = gb2 > 0.0 && proj > 0.0 ? proj / gb2 : (gb2 > 0.0 ? norm(ea.g) / std::sqrt(gb2) : 1.0);
  return it;
}

KOKKOS_INLINE_FUNCTION geometry::SuperQuadric morph(const geometry::SuperQuadric& q, double t) {
  const double r0 = std::cbrt(q.a * q.b * q.c);
  geometry::SuperQuadric m;
  m.a = r0 + t * (q.a - r0);
  m.b = r0 + t * (q.b - r0);
  m.c = r0 + t * (q.c - r0);
  m.n1 = 2.0 + t * (q.n1 - 2.0);
  m.n2 = 2.0 + t * (q.n2 - 2.0);
  return m;
}

// Polish the midway normal to the exact common normal: Newton on the sphere
// for the width w(n) = h_A(n) + h_B(-n) - n.(x_B - x_A). Its gradient is
// s_A(n) - s_B(-n) (support points), its tangent-plane Hessian
// K_A + K_B - w I with K = (T^T Hess G T)^-1 / h at the support point
// (inverse curvature, from differentiating grad G(x*(n)) = n / h(n)).
// Written as M^-1 = W_B (W_A + W_B - w W_A W_B)^-1 W_A with W = h T^T Hess G T,
// no inverse of a flat face's vanishing curvature is formed. A step is kept
// only if it lowers w, so the result never gets worse than the midway normal.

// One body's support point along a world direction, with what the polish
// needs of it: the value h and the point in the body frame and, for the
// n1 = n2 kernels, the diagonal D of the tangent Hessian (free with the point).
// The world point is never formed: tangential components come from the
// body-frame tangents, and n . s = n . x + h.
struct SupportEval {
  double h = 0.0;
  Vec3 body;  // support point, body frame (about the centroid)
  Vec3 D;     // fast and mixed-exponent kernels only
  Vec3 q;     // mixed-exponent kernels: tangent Hessian diag(D) + alpha q q^T
  double alpha = 0.0;
};

KOKKOS_INLINE_FUNCTION SupportEval support_eval_nested(const geometry::NestedSupport& s) {
  SupportEval e;
  e.h = s.h;
  e.body = s.x;
  e.D = s.D;
  e.q = s.q;
  e.alpha = s.alpha;
  return e;
}

KOKKOS_INLINE_FUNCTION SupportEval eval_support(const PosedShape& b, const Vec3& n) {
  SupportEval e;
  const Vec3 nb = transpose_times(b.R, n);
  if (b.fast_kernels()) {
    const geometry::EqualExponentSupport s = geometry::equal_exponent_support(b.shape, nb, true);
    e.h = s.h;
    e.body = s.x;
    e.D = s.D;
  } else if (b.shape.n1 != b.shape.n2) {  // curvature from the support point's own powers
    e = support_eval_nested(geometry::nested_support(b.shape, nb, true));
  } else {
    e.body = geometry::support_point(b.shape, nb);
    e.h = dot(nb, e.body);
  }
  return e;
}

// Both support points of the width w(n) = h_A(n) + h_B(-n) - n.(x_B - x_A).
struct WidthEval {
  SupportEval a, b;  // s_A(n), s_B(-n)
  double w = 0.0;
};

KOKKOS_INLINE_FUNCTION WidthEval eval_width(const PosedShape& A, const PosedShape& B, const Vec3& n) {
  WidthEval e;
  if (A.shape.n1 != A.shape.n2 && B.shape.n1 != B.shape.n2) {
    // Two mixed-exponent shapes: one kernel call, the two support points'
    // chains interleaved (same bits as two eval_support calls).
    geometry::NestedSupport sa, sb;
    geometry::nested_support_pair(A.shape, transpose_times(A.R, n), B.shape, transpose_times(B.R, -n), true,
                                  sa, sb);
    e.a = support_eval_nested(sa);
    e.b = support_eval_nested(sb);
  } else if (A.fast_kernels() && B.fast_kernels()) {  // n1 = n2 shapes: the same, equal_exponent.hpp
    geometry::EqualExponentSupport sa, sb;
    geometry::equal_exponent_support_pair(A.shape, transpose_times(A.R, n), B.shape, transpose_times(B.R, -n),
                                          true, sa, sb);
    e.a.h = sa.h;
    e.a.body = sa.x;
    e.a.D = sa.D;
    e.b.h = sb.h;
    e.b.body = sb.x;
    e.b.D = sb.D;
  } else {
    e.a = eval_support(A, n);
    e.b = eval_support(B, -n);
  }
  e.w = e.a.h + e.b.h - dot(n, B.x - A.x);
  return e;
}

// W = h U^T Hess G(x*) U at the support point e of body b (2x2, symmetric),
// u1, u2 the tangents in b's frame.
KOKKOS_INLINE_FUNCTION void curvature_2x2(const PosedShape& b, const SupportEval& e, const Vec3& u1,
                                          const Vec3& u2, double W[2][2]) {
  if (b.fast_kernels()) {  // W = h (n-1) U^T diag(D) U: no Hessian evaluation
    const double c = e.h * (b.shape.n1 - 1.0);
    W[0][0] = c * (e.D.x * u1.x * u1.x + e.D.y * u1.y * u1.y + e.D.z * u1.z * u1.z);
    W[0][1] = W[1][0] = c * (e.D.x * u1.x * u2.x + e.D.y * u1.y * u2.y + e.D.z * u1.z * u2.z);
    W[1][1] = c * (e.D.x * u2.x * u2.x + e.D.y * u2.y * u2.y + e.D.z * u2.z * u2.z);
    return;
  }
  if (b.shape.n1 != b.shape.n2) {  // W = h U^T (diag(D) + alpha q q^T) U
    const double q1 = dot(e.q, u1), q2 = dot(e.q, u2);
    W[0][0] = e.h * (e.D.x * u1.x * u1.x + e.D.y * u1.y * u1.y + e.D.z * u1.z * u1.z + e.alpha * q1 * q1);
    W[0][1] = W[1][0] =
        e.h * (e.D.x * u1.x * u2.x + e.D.y * u1.y * u2.y + e.D.z * u1.z * u2.z + e.alpha * q1 * q2);
    W[1][1] = e.h * (e.D.x * u2.x * u2.x + e.D.y * u2.y * u2.y + e.D.z * u2.z * u2.z + e.alpha * q2 * q2);
    return;
  }
  const geometry::ShapeFunction f = geometry::scaled_inside_outside_full(b.shape, e.body);
  const Vec3 Hu1 = f.hessian * u1, Hu2 = f.hessian * u2;
  W[0][0] = e.h * dot(u1, Hu1);
  W[0][1] = W[1][0] = e.h * 0.5 * (dot(u1, Hu2) + dot(u2, Hu1));
  W[1][1] = e.h * dot(u2, Hu2);
}

KOKKOS_INLINE_FUNCTION double width_along(const PosedShape& A, const PosedShape& B, const Vec3& n) {
  return A.support(n) + B.support(-n) - dot(n, B.x - A.x);
}

// The support values of the final normal come back with it, so the contact
// point needs no further support evaluation; each trial normal is evaluated
// once and, when accepted, its support points start the next step.
struct PolishedNormal {
  Vec3 n;
  double width = 0.0;
  double h_a = 0.0, h_b = 0.0;  // h_A(n), h_B(-n)
  int iterations = 0;
  bool converged = false;  // stopped on a turn <= tol (not on max_iter or a rejected step)
};

KOKKOS_INLINE_FUNCTION PolishedNormal polish_normal(const PosedShape& A, const PosedShape& B, Vec3 n,
                                                    double tol, int max_iter) {
  PolishedNormal out;
  const Vec3 d = B.x - A.x;
  WidthEval cur = eval_width(A, B, n);
  double ha = cur.a.h, hb = cur.b.h, w = cur.w;
  for (int k = 0; k < max_iter; ++k) {
    Vec3 t1, t2;
    tangent_frame(n, t1, t2);
    const Vec3 ua1 = transpose_times(A.R, t1), ua2 = transpose_times(A.R, t2);
    const Vec3 ub1 = transpose_times(B.R, t1), ub2 = transpose_times(B.R, t2);
    double WA[2][2], WB[2][2];
    curvature_2x2(A, cur.a, ua1, ua2, WA);
    curvature_2x2(B, cur.b, ub1, ub2, WB);
    // Tangential gradient of w: s_A(n) - s_B(-n) along t1, t2.
    const double r[2] = {dot(ua1, cur.a.body) - dot(ub1, cur.b.body) - dot(t1, d),
                         dot(ua2, cur.a.body) - dot(ub2, cur.b.body) - dot(t2, d)};
    // S = W_A + W_B - w W_A W_B; step = -W_B S^-1 W_A r.
    double S[2][2];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        S[i][j] = WA[i][j] + WB[i][j] - w * (WA[i][0] * WB[0][j] + WA[i][1] * WB[1][j]);
    const double det = S[0][0] * S[1][1] - S[0][1] * S[1][0];
    if (!(std::fabs(det) > 0.0)) break;
    const double v[2] = {WA[0][0] * r[0] + WA[0][1] * r[1], WA[1][0] * r[0] + WA[1][1] * r[1]};
    // One reciprocal of det, and the turn's length compared squared (no
    // root): both on the dependent chain of every polish step.
    const double inv_det = 1.0 / det;
    const double y[2] = {(S[1][1] * v[0] - S[0][1] * v[1]) * inv_det,
                         (S[0][0] * v[1] - S[1][0] * v[0]) * inv_det};
    const double step[2] = {-(WB[0][0] * y[0] + WB[0][1] * y[1]), -(WB[1][0] * y[0] + WB[1][1] * y[1])};
    const double len2 = step[0] * step[0] + step[1] * step[1];
    if (!(len2 < 0.04)) break;  // a turn >= 0.2 rad: the quadratic model is not trusted here
    ++out.iterations;
    const Vec3 trial = normalized(n + step[0] * t1 + step[1] * t2);
    if (len2 <= tol * tol) {  // converged: the last Newton step is below tolerance, take it unchecked
      // Skip the support points at n' = trial when a second-order update is
      // exact to round-off: h(n') = h(n) + s.(n' - n) + (1/2) y^T K y, with
      // K_A + K_B = Hess w + w I on the tangent plane and Hess w step = -r,
      // so the second-order terms of the width sum to
      // c = (-r.step + w |step|^2) / 2, computed, not neglected (third-order
      // terms ~ |step| c). Split evenly between h_A and h_B, each is off by
      // at most c / 2: below kSkip (h_A + h_B), the contact point moves by
      // < 1e-13 d_v along n. Otherwise the support points at n' are evaluated.
      constexpr double kSkip = 1e-13;
      const double c = 0.5 * (w * len2 - (r[0] * step[0] + r[1] * step[1]));
      if (c >= 0.0 && c <= kSkip * (ha + hb)) {
        const Vec3 dn = trial - n;
        ha += dot(cur.a.body, transpose_times(A.R, dn)) + 0.5 * c;
        hb -= dot(cur.b.body, transpose_times(B.R, dn)) - 0.5 * c;
        w = ha + hb - dot(trial, d);
      } else {
        cur = eval_width(A, B, trial);
        ha = cur.a.h;
        hb = cur.b.h;
        w = cur.w;
      }
      n = trial;
      out.converged = true;
      break;
    }
    // Backtracking: on flat faces the inverse curvature is singular and the
    // full Newton turn overshoots (by up to n-1 for exponent n).
    bool accepted = false;
    for (double alpha = 1.0; alpha > 1e-3 && !accepted; alpha *= 0.5) {
      const Vec3 t = alpha == 1.0 ? trial : normalized(n + alpha * (step[0] * t1 + step[1] * t2));
      const WidthEval e = eval_width(A, B, t);
      if (e.w < w) {
        n = t;
        cur = e;
        ha = e.a.h;
        hb = e.b.h;
        w = e.w;
        accepted = true;
      }
    }
    if (!accepted) break;
  }
  out.n = n;
  out.width = w;
  out.h_a = ha;
  out.h_b = hb;
  return out;
}

// Contact point: along n in the middle of the overlap, between the support
// planes n.y = n.x_A + h_A(n) and n.y = n.x_B - h_B(-n); tangentially at X.
KOKKOS_INLINE_FUNCTION Vec3 contact_point(const PolishedNormal& p, const PosedShape& A, const PosedShape& B,
                                          const Vec3& X) {
  const double mid = 0.5 * (dot(p.n, A.x) + p.h_a + dot(p.n, B.x) - p.h_b);
  return X + (mid - dot(p.n, X)) * p.n;
}

// Turn a converged midway point into the contact geometry.
// `start` (unit, or zero) is the previous contact normal carried with the
// bodies: the polish starts there when it is closer to optimal (lower width)
// than the midway normal.
// A separated pair (s >= 1) gets the midway normal in `separating`: the
// common normal of the scaled copies touching at X, a separating direction
// up to the midway tolerance (the certificate re-checks it exactly).
KOKKOS_INLINE_FUNCTION void midway_to_contact(const PosedShape& A, const PosedShape& B,
                                              const MidwayIterate& it, const Vec3& start, double tol,
                                              double accept, ContactGeometry& g, Vec3& separating) {
  const GaugeEval ea = eval_gauge(A.shape, A, it.X), eb = eval_gauge(B.shape, B, it.X);
  const double s = 0.5 * (ea.G + eb.G);
  Vec3 n0 = normalized(ea.g / norm(ea.g) - eb.g / norm(eb.g));
  if (!(s < 1.0)) {  // scaled copies touch at s >= 1: no common interior point
    separating = n0;
    return;
  }
  if (A.shape.kind() != geometry::ShapeKind::SuperQuadric &&
      B.shape.kind() != geometry::ShapeKind::SuperQuadric) {
    // Ellipsoids: closed-form Newton; the contact point is the middle of the
    // common-normal segment s_B(-n) -> s_A(n) (on the normal line exactly).
    const EllipsoidNormal e =
        ellipsoid_common_normal(ellipsoid_moment(A), ellipsoid_moment(B), ellipsoid_min_axis2(A.shape),
                                ellipsoid_min_axis2(B.shape), A.x, B.x, n0, tol, accept, 12);
    g.iterations += e.iterations;
    if (e.converged) {
      g.in_contact = true;
      g.overlap = e.width > 0.0 ? e.width : 0.0;
      g.normal = e.n;
      set_contact_point(g, 0.5 * (e.support_a + e.support_b), A.x, B.x);
      return;
    }
  }
  if (norm2(start) > 0.5 && width_along(A, B, start) < width_along(A, B, n0)) n0 = start;
  const PolishedNormal p = polish_normal(A, B, n0, tol, 8);
  g.iterations += p.iterations;
  g.in_contact = true;
  g.overlap = p.width > 0.0 ? p.width : 0.0;
  g.normal = p.n;
  set_contact_point(g, contact_point(p, A, B, it.X), A.x, B.x);
}

// Store the pair state after a resolved contact: X the midway estimate.
KOKKOS_INLINE_FUNCTION void store_state(const PosedShape& A, const PosedShape& B, const Vec3& X,
                                        double lambda, const ContactGeometry& g, PairState& state) {
  state.separating_axis = -1;
  state.midway_in_a = A.to_body(X);
  state.midway_in_b = B.to_body(X);
  // g.normal is only written for a pair in contact (superquadric_contact_into()).
  state.normal_in_a = g.in_contact ? transpose_times(A.R, g.normal) : Vec3{};
  state.normal_in_b = g.in_contact ? transpose_times(B.R, g.normal) : Vec3{};
  state.lambda = lambda;
  state.valid = g.in_contact;
  state.has_separation = false;    // the caller stores a separating direction for a separated pair
  state.has_turn_hessian = false;  // the ellipsoid warm polish stores its own after this
}

// Remember n (world, any length > 0) as the pair's separating direction.
KOKKOS_INLINE_FUNCTION void store_separation(const PosedShape& A, const PosedShape& B, const Vec3& n,
                                             PairState& state) {
  state.set_separation(transpose_times(A.R, n), transpose_times(B.R, n));
}

// True when the stored direction, carried by both rotations, still shows a
// gap. Exact up to round-off of the support functions (closed form, ~1e-16
// relative), hence the 1e-12 relative margin; the gap is positively
// homogeneous in n, so the direction needs no exact normalisation.
// `gap`, if given: a lower bound of the gap along the unit direction n / |n|
// (the gap past the margin, > 0 when certified).
KOKKOS_INLINE_FUNCTION bool separation_certified(const PosedShape& A, const PosedShape& B,
                                                 const PairState& state, double* gap = nullptr) {
  const Vec3 n = A.R * state.separation_in_a() + B.R * state.separation_in_b();
  const double ha = A.support(n), hb = B.support(-n);
  const double past_margin = dot(n, B.x - A.x) - ha - hb - 1e-12 * (ha + hb);
  if (gap) *gap = past_margin / norm(n);
  return dot(n, B.x - A.x) - ha - hb > 1e-12 * (ha + hb);
}

// Start of an ellipsoid pair's warm polish: the mean of the two carried unit
// normals, unit up to the square of their angle, normalised by series (same
// direction as normalized()).
KOKKOS_INLINE_FUNCTION Vec3 ellipsoid_warm_start(const Mat3& RA, const Mat3& RB, const PairState& state) {
  return unit_near_sphere(0.5 * (RA * state.normal_in_a + RB * state.normal_in_b));
}
KOKKOS_INLINE_FUNCTION Vec3 ellipsoid_warm_start(const PosedShape& A, const PosedShape& B,
                                                 const PairState& state) {
  return ellipsoid_warm_start(A.R, B.R, state);
}

// The rest of an ellipsoid pair's warm polish once its common normal e
// converged (warm_polish_contact, or the batched warm solve of
// ellipsoid_warm_lanes.hpp, which give the same e): decides the pair and
// stores its state, or returns false with neither state nor g touched (the
// caller runs the full method). `had_hessian`: the state held a TurnHessian
// before the solve.
KOKKOS_INLINE_FUNCTION bool ellipsoid_warm_finish(const PosedShape& A, const PosedShape& B,
                                                  const EllipsoidNormal& e, bool had_hessian,
                                                  PairState& state, ContactGeometry& g) {
  if (!(e.width > 0.0)) {  // n separates the bodies: exact no-contact certificate
    state.valid = false;
    state.separating_axis = -1;
    store_separation(A, B, e.n, state);
    return true;
  }
  const Vec3 m = 0.5 * (e.support_a + e.support_b);
  // Inside both: from the common-normal geometry (no body-frame transform),
  // else, for the rare pairs that does not prove, from the gauges.
  if (!ellipsoid_midpoint_inside(e, ellipsoid_rolling_radius(A.shape), ellipsoid_rolling_radius(B.shape)) &&
      !(ellipsoid_gauge2(A, m) < 1.0 && ellipsoid_gauge2(B, m) < 1.0))
    return false;
  g.in_contact = true;
  g.overlap = e.width;
  g.normal = e.n;
  if (e.rule == 4) g.status |= kCarriedChord;
  set_contact_point(g, m, A.x, B.x);
  store_state(A, B, m, state.lambda, g, state);
  if (e.has_turn_hessian) {
    state.set_turn_hessian(e.turn_hessian);  // refreshed by a full turn
  } else {
    state.has_turn_hessian = had_hessian;  // no full turn: its words still hold the last one's
  }
  return true;
}

// Warm polish: for a pair in contact last call, polish the stored normal
// (carried by both bodies' rotations) directly to the common normal, with
// no midway solve. Returns true when the pair is decided:
//  - contact, certified by a point strictly inside both bodies (for
//    ellipsoids the middle of the common-normal segment, for super-quadrics
//    the carried midway point);
//  - or separation, certified by a negative width w(n) at the polished
//    normal (a separating direction; for super-quadrics with the margin of
//    the separation certificate).
// False (the caller runs the full method) when the polish does not converge
// within opt.warm_polish_iterations or a certificate fails: a pair that
// separated or whose contact jumped never gets a stale answer.
KOKKOS_INLINE_FUNCTION bool warm_polish_contact(const PosedShape& A, const PosedShape& B, PairState& state,
                                                const NewtonOptions& opt, ContactGeometry& g) {
  if (A.shape.kind() != geometry::ShapeKind::SuperQuadric &&
      B.shape.kind() != geometry::ShapeKind::SuperQuadric) {
    const bool had_hessian = state.has_turn_hessian;
    // The last full turn's inverse Hessian, if kept: the first turn is its chord turn.
    const TurnHessian carried = state.turn_hessian();
    const EllipsoidNormal e = ellipsoid_common_normal(
        ellipsoid_moment(A), ellipsoid_moment(B), ellipsoid_min_axis2(A.shape), ellipsoid_min_axis2(B.shape),
        A.x, B.x, ellipsoid_warm_start(A, B, state), opt.polish_tolerance, opt.polish_accept,
        opt.warm_polish_iterations, had_hessian ? &carried : nullptr, true);
    g.iterations += e.iterations;
    if (!e.converged) return false;
    return ellipsoid_warm_finish(A, B, e, had_hessian, state, g);
  }
  const Vec3 n0 = normalized(A.R * state.normal_in_a + B.R * state.normal_in_b);
  // Super-quadrics: the carried midway point certifies contact when it lies
  // inside both bodies; one Newton step of the midway system keeps it
  // tracking (it places the contact point tangentially, stable on flat faces).
  // A carried point that left a body (small overlaps move out of it within
  // a step or two) gets a second chance: the tracked point, re-checked.
  Vec3 X = 0.5 * (A.to_world(state.midway_in_a) + B.to_world(state.midway_in_b));
  double lambda = state.lambda;
  GaugeEval ea, eb;
  eval_gauge_pair(A.shape, A, B.shape, B, X, ea, eb);
  const bool carried_inside = ea.G < 1.0 && eb.G < 1.0;
  bool tracked = false;
  {
    double M[4][4];
    double r[4];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) M[i][j] = ea.H(i, j) + lambda * eb.H(i, j);
      M[i][3] = eb.g[i];
      M[3][i] = ea.g[i] - eb.g[i];
      r[i] = -(ea.g[i] + lambda * eb.g[i]);
    }
    M[3][3] = 0.0;
    r[3] = -(ea.G - eb.G);
    const double cap = 0.125 * (A.bounding_radius + B.bounding_radius);
    if (solve4(M, r)) {
      const Vec3 dX{r[0], r[1], r[2]};
      const double step = norm(dX);
      if (step < cap && lambda + r[3] > 0.1 * lambda) {
        X += dX;
        lambda += r[3];
        tracked = true;
      }
    }
  }
  const bool inside = carried_inside || (tracked && gauge_value(A, X) < 1.0 && gauge_value(B, X) < 1.0);
  const PolishedNormal p = polish_normal(A, B, n0, opt.polish_tolerance, opt.warm_polish_iterations);
  g.iterations += p.iterations;
  // A gap along the polished normal (converged or not) proves separation,
  // exactly as the separation certificate does: re-checked with the support
  // functions (the polish may have updated its last width to second order)
  // and the same round-off margin.
  if (p.width < 0.0 && width_along(A, B, p.n) < -1e-12 * (p.h_a + p.h_b)) {
    state.valid = false;
    state.separating_axis = -1;
    store_separation(A, B, p.n, state);
    return true;
  }
  if (!inside || !p.converged || !(p.width > 0.0)) return false;
  g.in_contact = true;
  g.overlap = p.width;
  g.normal = p.n;
  set_contact_point(g, contact_point(p, A, B, X), A.x, B.x);
  store_state(A, B, X, lambda, g, state);
  return true;
}

}  // namespace detail

// Full narrow phase for one pair: bounding spheres, OBB (starting from the
// cached axis), sphere short path, Newton with the fallback chain. `state`
// is read for the warm start and updated.
// Writes into g in place: in_contact, status and iterations always, the
// other fields only for a pair in contact (read none of them otherwise), so
// the batch narrow phase neither zero-fills nor copies a whole record.
KOKKOS_INLINE_FUNCTION void superquadric_contact_into(const PosedShape& A, const PosedShape& B,
                                                      PairState& state, const NewtonOptions& opt,
                                                      ContactGeometry& g) {
  g.in_contact = false;
  g.status = kConverged;
  g.iterations = 0;
  const Vec3 d = B.x - A.x;
  const double reach = A.bounding_radius + B.bounding_radius;
  if (norm2(d) >= reach * reach) {
    state.valid = false;
    return;
  }
  if (opt.sphere_short_path && A.shape.kind() == geometry::ShapeKind::Sphere &&
      B.shape.kind() == geometry::ShapeKind::Sphere) {
    g = sphere_sphere(A.x, A.shape.a, B.x, B.shape.a);
    return;
  }
  if (opt.use_separation_certificate && state.has_separation && !state.valid) {
    if (detail::separation_certified(A, B, state)) {
      g.status = kSeparationCertificate;
      return;
    }
    state.has_separation = false;  // the full method below finds a new one if still apart
  }
  // As in LIGGGHTS: a pair in contact last time skips the OBB test.
  if (opt.use_obb && !state.valid) {
    const Obb oa{A.x, A.R, geometry::obb_half_extents(A.shape)};
    const Obb ob{B.x, B.R, geometry::obb_half_extents(B.shape)};
    const int axis = obb_separating_axis(oa, ob, state.separating_axis);
    if (axis >= 0) {
      state.separating_axis = axis;
      state.valid = false;
      g.status = kRejectedByObb;
      return;
    }
  }
  // Touching again after the warm polish certified separation (and the
  // certificate failed, or OBB did not reject): the state still holds that
  // pair's last midway point and contact normal (a cold solve that ends
  // separated stores a zero normal), so restart the warm polish from them,
  // with its certificates (contact only from a point inside both bodies and
  // a converged polish, separation only from a gap), before paying a cold
  // solve. Here, after the quick decisions, so that the batch driver (which
  // makes them itself) takes the same path. Super-quadric pairs only: the
  // ellipsoid branch keeps its own path.
  const bool super_quadric_pair = A.shape.kind() == geometry::ShapeKind::SuperQuadric ||
                                  B.shape.kind() == geometry::ShapeKind::SuperQuadric;
  if (opt.use_warm_start && opt.use_warm_polish && !state.valid && super_quadric_pair &&
      norm2(state.normal_in_a) > 0.0) {
    g.status |= kWarmStarted;
    if (detail::warm_polish_contact(A, B, state, opt, g)) {
      g.status |= kWarmPolish;
      return;
    }
    g.status |= kWarmMiss;
  }
  const double L = 0.5 * reach;      // length scale of the residual
  const double max_step = 0.25 * L;  // trust radius (0.5 L left 1% of cold n = 8 solves to fallbacks)
  detail::MidwayIterate it;
  bool ok = false;
  Vec3 start_normal;
  if (opt.use_warm_start && opt.use_warm_polish && state.valid) {
    g.status |= kWarmStarted;
    if (detail::warm_polish_contact(A, B, state, opt, g)) {
      g.status |= kWarmPolish;
      return;
    }
    g.status |= kWarmMiss;
  }
  if (opt.use_warm_start && state.valid) {
    start_normal = normalized(A.R * state.normal_in_a + B.R * state.normal_in_b);
    it.X = 0.5 * (A.to_world(state.midway_in_a) + B.to_world(state.midway_in_b));
    it.lambda = state.lambda;
    g.status |= kWarmStarted;
    ok = detail::midway_newton(A.shape, A, B.shape, B, it, L, opt.tolerance, opt.max_iterations, max_step,
                               g.iterations);
    if (!ok) g.status |= kFallbackCold;
  }
  if (!ok) {
    it = detail::midway_cold_start(A.shape, A, B.shape, B);
    ok = detail::midway_newton(A.shape, A, B.shape, B, it, L, opt.tolerance, opt.max_iterations, max_step,
                               g.iterations);
  }
  if (!ok) {
    // Continuation: from spheres (where the cold start is exact) to the shapes.
    g.status |= kFallbackMorph;
    const geometry::SuperQuadric sa = detail::morph(A.shape, 0.0), sb = detail::morph(B.shape, 0.0);
    it = detail::midway_cold_start(sa, A, sb, B);
    ok = true;
    for (int k = 1; k <= opt.morph_steps && ok; ++k) {
      const double t = static_cast<double>(k) / opt.morph_steps;
      ok = detail::midway_newton(detail::morph(A.shape, t), A, detail::morph(B.shape, t), B, it, L,
                                 opt.tolerance, opt.max_iterations, max_step, g.iterations);
    }
  }
  if (!ok) {
    g.status |= kFallbackRobust;
    it = detail::midway_cold_start(A.shape, A, B.shape, B);
    ok = detail::midway_newton(A.shape, A, B.shape, B, it, L, opt.tolerance, opt.robust_iterations, 0.02 * L,
                               g.iterations);
  }
  if (!ok) {
    g.status |= kUnresolved;
    state.valid = false;
    return;
  }
  Vec3 separating;
  detail::midway_to_contact(A, B, it, start_normal, opt.polish_tolerance, opt.polish_accept, g, separating);
  // Keep the warm start only for pairs in contact: a separated pair keeps
  // its separating direction for the certificate instead.
  detail::store_state(A, B, it.X, it.lambda, g, state);
  if (!g.in_contact) detail::store_separation(A, B, separating, state);
}

// As above, into a fresh record (every field of a pair out of contact zero).
KOKKOS_INLINE_FUNCTION ContactGeometry superquadric_contact(const PosedShape& A, const PosedShape& B,
                                                            PairState& state, const NewtonOptions& opt = {}) {
  ContactGeometry g;
  superquadric_contact_into(A, B, state, opt, g);
  return g;
}

// Super-quadric A against the wall half-space {y : (y - p0) . m <= 0}, m the
// unit normal into the free side. Exact: the deepest point of A is its
// support point along -m. Normal from A to the wall is -m.
KOKKOS_INLINE_FUNCTION ContactGeometry superquadric_plane(const PosedShape& A, const Vec3& p0,
                                                          const Vec3& m) {
  ContactGeometry g;
  const double height = dot(A.x - p0, m);
  if (height >= A.bounding_radius) return g;
  const double delta = A.support(-m) - height;
  if (!(delta > 0.0)) return g;
  g.in_contact = true;
  g.overlap = delta;
  g.normal = -m;
  const Vec3 deepest = A.support_point(-m);
  set_contact_point(g, deepest + (0.5 * delta) * m, A.x, p0);
  return g;
}

}  // namespace sqdem::contact
