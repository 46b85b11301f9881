#pragma once
// Closed-form common normal of two ellipsoids: Newton on the unit sphere for
// the width  w(n) = h_A(n) + h_B(-n) - n . d,  d = x_B - x_A,  with the
// ellipsoid support function h(n) = sqrt(n^T M n), M = R diag(a^2, b^2, c^2) R^T
// (world frame, formed once per pair and call). Then
//   grad w = M_A n / h_A + M_B n / h_B - d = s_A(n) - s_B(-n)   (support points)
//   Hess h = M / h - (M n)(M n)^T / h^3
// and, w being homogeneous of degree 1 (grad w . n = w), the Hessian on the
// sphere in a tangent frame T is T^T (Hess h_A + Hess h_B) T - w I.
// No pow, no body-frame transform inside the loop: ~2 mat-vecs per body and
// iteration. Same minimiser as the general polish (superquadric_contact.hpp),
// which forms the same Hessian from the curvature at the support points.
#include <sqdem/contact/body.hpp>
#include <sqdem/contact/contact_geometry.hpp>
#include <sqdem/contact/tangent_frame.hpp>

namespace sqdem::contact::detail {

// M = R diag(a^2, b^2, c^2) R^T: n^T M n = h(n)^2 in world coordinates.
KOKKOS_INLINE_FUNCTION Mat3 ellipsoid_moment(const geometry::SuperQuadric& q, const Mat3& R) {
  const double D[3] = {q.a * q.a, q.b * q.b, q.c * q.c};
  Mat3 M;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      const double v =
          R.m[i][0] * D[0] * R.m[j][0] + R.m[i][1] * D[1] * R.m[j][1] + R.m[i][2] * D[2] * R.m[j][2];
      M.m[i][j] = v;
      M.m[j][i] = v;
    }
  return M;
}

// The body's M: precomputed per particle by the batch narrow phase, else formed here.
KOKKOS_INLINE_FUNCTION Mat3 ellipsoid_moment(const PosedShape& b) {
  return b.moment ? *b.moment : ellipsoid_moment(b.shape, b.R);
}

// v / |v| for |v| near 1 (a unit normal turned by a small Newton step, or
// the mean of two carried unit normals): inverse_root_series (vec3.hpp);
// otherwise exact.
KOKKOS_INLINE_FUNCTION Vec3 unit_near_sphere(const Vec3& v) {
  const double e = norm2(v) - 1.0;
  if (std::fabs(e) <= kInverseRootSeriesRange) return inverse_root_series(e) * v;
  return normalized(v);
}

// Smallest squared semi-axis: 1 / the largest eigenvalue of M^-1, which
// bounds the body's tangent curvature (see ellipsoid_common_normal).
KOKKOS_INLINE_FUNCTION double ellipsoid_min_axis2(const geometry::SuperQuadric& q) {
  const double m = q.a < q.b ? (q.a < q.c ? q.a : q.c) : (q.b < q.c ? q.b : q.c);
  return m * m;
}

// Smallest principal radius of curvature of the surface, a_min^2 / a_max:
// by Blaschke's rolling theorem the ball of this radius tangent from inside
// at any surface point lies in the ellipsoid.
KOKKOS_INLINE_FUNCTION double ellipsoid_rolling_radius(const geometry::SuperQuadric& q) {
  const double M = q.a > q.b ? (q.a > q.c ? q.a : q.c) : (q.b > q.c ? q.b : q.c);
  return ellipsoid_min_axis2(q) / M;
}

struct EllipsoidNormal {
  Vec3 n;
  double width = 0.0;
  double h_a = 0.0, h_b = 0.0;  // h_A(n), h_B(-n)
  Vec3 support_a, support_b;    // world support points s_A(n), s_B(-n)
  // Tangential part of grad w at n (= s_A - s_B - w n): what the normal is
  // still off by, times the width's curvature.
  Vec3 residual;
  int iterations = 0;      // Newton turns taken (full and chord)
  bool converged = false;  // accepted by one of the three rules below
  int rule = 0;            // which one (1, 2, 3; 4: rule 1 after the carried chord turn; 0: not converged)
  // P = T S^-1 T^T of the last full turn taken (when one was and it was asked for).
  bool has_turn_hessian = false;
  TurnHessian turn_hessian;
};

// One evaluation of the width and its tangential gradient at the unit
// normal n (d = x_B - x_A): the link of ellipsoid_common_normal's chain that
// every turn repeats, shared with the batched warm solve
// (ellipsoid_warm_lanes.hpp) so both run the same operations (same bits).
struct EllipsoidWidthEval {
  Vec3 pa, pb;           // M_A n, M_B n
  double ha, hb;         // h_A(n), h_B(-n)
  double iha, ihb;       // 1 / h
  double w;              // width
  Vec3 grad, r;          // grad w, its tangential part
  double lambda_lb, r2;  // rule 1's curvature bound, |r|^2
  // Rule 1 of ellipsoid_common_normal: the turn still needed is provably <= accept.
  KOKKOS_INLINE_FUNCTION bool accepted(double accept2) const {
    return lambda_lb > 0.0 && r2 <= accept2 * lambda_lb * lambda_lb;
  }
  // The accepted normal's fields of `out` (all but iterations, rule and the turn Hessian).
  KOKKOS_INLINE_FUNCTION void store(const Vec3& xa, const Vec3& xb, const Vec3& n,
                                    EllipsoidNormal& out) const {
    out.n = n;
    out.width = w;
    out.h_a = ha;
    out.h_b = hb;
    out.support_a = xa + iha * pa;
    out.support_b = xb - ihb * pb;
    out.residual = r;
    out.converged = true;
  }
};

KOKKOS_INLINE_FUNCTION EllipsoidWidthEval ellipsoid_width_eval(const Mat3& MA, const Mat3& MB, double kA,
                                                               double kB, const Vec3& d, const Vec3& n) {
  EllipsoidWidthEval v;
  v.pa = MA * n;
  v.pb = MB * n;
  const double qa = dot(n, v.pa), qb = dot(n, v.pb);  // h^2
  v.ha = std::sqrt(qa);
  v.hb = std::sqrt(qb);
  const double iqa = 1.0 / qa, iqb = 1.0 / qb;  // beside the roots, not after them
  v.iha = v.ha * iqa;
  v.ihb = v.hb * iqb;
  v.w = v.ha + v.hb - dot(n, d);
  v.grad = v.iha * v.pa + v.ihb * v.pb - d;
  v.r = v.grad - dot(v.grad, n) * n;
  v.lambda_lb = kA * v.iha + kB * v.ihb - v.w;
  v.r2 = norm2(v.r);
  return v;
}

// The carried chord turn's end (rule 4's candidate): n + y, y = -P r, when
// |y| <= 0.01 rad (a larger one is not the small correction P is kept for);
// false otherwise, n unchanged.
KOKKOS_INLINE_FUNCTION bool carried_chord_turn(const TurnHessian& P, const Vec3& r, Vec3& n) {
  const Vec3 y = -P.times(r);
  if (!(norm2(y) <= 1e-4)) return false;
  n = unit_near_sphere(n + y);
  return true;
}

// Newton on the sphere from the unit start n. A normal is accepted, after
// evaluating it (the support points and width returned are always those of
// the accepted normal, so no extra evaluation follows), by the first of:
//  1. no turn needed: the Newton turn from n is provably <= `accept` (rad).
//     Its length is |S^-1 r| <= |r| / lambda_min(S) with r the tangential
//     gradient and S = K_A + K_B - w I the sphere Hessian; the tangent
//     Hessian of h is K = (T^T M^-1 T)^-1 / h, so lambda_min(K) >= a_min^2 / h
//     (a_min the smallest semi-axis) and lambda_min(S) >= lambda_lb =
//     a_minA^2 / h_A + a_minB^2 / h_B - w. The width left is
//     r^T S^-1 r / 2 <= |r| accept / 2 (round-off at accept = 1e-9 rad).
//  2. a chord turn: after a Newton turn of length s the next turn y is
//     computed with the previous Hessian (only the residual is new, no
//     tangent frame or curvature) and taken unchecked when s |y| <= accept:
//     a stale Hessian off by O(s) leaves an error O(s |y|) (times the ratio
//     of third to second derivatives of w, O(1) for moderate aspect ratios;
//     tests/verification/contact/test_ellipsoid_acceptance.cpp measures it
//     against a tightly converged solve), i.e. <= ~1e-9 rad, width error
//     ~1e-18 of the size; then the normal is evaluated.
//  3. the last Newton turn was <= tol (error ~ C tol^2, as before): evaluated.
// Fails (converged = false) on a non-positive-definite sphere Hessian or a
// turn >= 0.2 rad (the quadratic model is not trusted: not near a minimum).
// `kA`, `kB`: ellipsoid_min_axis2 of each body; `accept` is capped at `tol`.
// `carried` (a warm pair's TurnHessian from an earlier call, or null): when
// the start is not accepted, the first turn is the chord turn y = -P r and
// its end is accepted by rule 1 only (the provable bound, evaluated there),
// else the full turns go on from it (rule 4 when it is accepted). A stale P
// only costs that evaluation, never accuracy. `want_hessian`: return the P
// of the last full turn taken (has_turn_hessian) for the next call.
KOKKOS_INLINE_FUNCTION EllipsoidNormal ellipsoid_common_normal(
    const Mat3& MA, const Mat3& MB, double kA, double kB, const Vec3& xa, const Vec3& xb, Vec3 n, double tol,
    double accept, int max_iter, const TurnHessian* carried = nullptr, bool want_hessian = false) {
  // Written for latency (one pair's solve is a chain of dependent square
  // roots and divisions): lengths compared squared, a reciprocal computed
  // beside its square root, normalisations near 1 by series.
  EllipsoidNormal out;
  const Vec3 d = xb - xa;
  if (accept > tol) accept = tol;  // a caller asking for a tighter tolerance gets it
  const double tol2 = tol * tol, accept2 = accept * accept;
  // The last full Newton step's frame and sphere Hessian (for the chord turn).
  Vec3 t1, t2;
  double S11 = 0.0, S12 = 0.0, S22 = 0.0, inv_det = 0.0, last_turn2 = 0.0, frame_q = 1.0;
  bool chord_tried = true;     // no previous Hessian yet
  bool full_turn = false;      // t1, t2, S, inv_det hold a full turn's (for want_hessian)
  bool after_carried = false;  // n is the end of the carried chord turn (rule 1 accepts it as rule 4)
  int final_eval = 0;          // n is the end of an accepted turn (its rule, 2 or 3): evaluate and stop
  for (int k = 0;; ++k) {
    const EllipsoidWidthEval v = ellipsoid_width_eval(MA, MB, kA, kB, d, n);
    const Vec3 &pa = v.pa, &pb = v.pb, &grad = v.grad, &r = v.r;
    const double iha = v.iha, ihb = v.ihb, w = v.w;
    if (final_eval || v.accepted(accept2)) {
      v.store(xa, xb, n, out);
      out.rule = final_eval ? final_eval : (after_carried ? 4 : 1);
      if (want_hessian && full_turn) {
        // P = T S^-1 T^T = (S22 t1 t1^T - S12 (t1 t2^T + t2 t1^T) + S11 t2 t2^T) / det.
        const double a = S22 * inv_det, b = -S12 * inv_det, c = S11 * inv_det;
        auto entry = [&](double u1, double u2, double v1, double v2) {
          return static_cast<float>(a * u1 * v1 + b * (u1 * v2 + u2 * v1) + c * u2 * v2);
        };
        out.turn_hessian.xx = entry(t1.x, t2.x, t1.x, t2.x);
        out.turn_hessian.yy = entry(t1.y, t2.y, t1.y, t2.y);
        out.turn_hessian.zz = entry(t1.z, t2.z, t1.z, t2.z);
        out.turn_hessian.xy = entry(t1.x, t2.x, t1.y, t2.y);
        out.turn_hessian.xz = entry(t1.x, t2.x, t1.z, t2.z);
        out.turn_hessian.yz = entry(t1.y, t2.y, t1.z, t2.z);
        out.has_turn_hessian = true;
      }
      return out;
    }
    after_carried = false;
    if (carried) {  // the carried chord turn, once, from the start
      const TurnHessian* P = carried;
      carried = nullptr;
      if (carried_chord_turn(*P, r, n)) {
        ++out.iterations;
        after_carried = true;
        continue;
      }
    }
    if (!chord_tried) {  // rule 2: the next turn with the last Hessian
      chord_tried = true;
      const double r1 = dot(r, t1), rr2 = dot(r, t2);
      const double y1 = -(S22 * r1 - S12 * rr2) * inv_det, y2 = -(S11 * rr2 - S12 * r1) * inv_det;
      const double len2 = frame_q * (y1 * y1 + y2 * y2);
      if (last_turn2 * len2 <= accept2 && len2 <= tol2) {
        ++out.iterations;
        n = unit_near_sphere(n + y1 * t1 + y2 * t2);
        final_eval = 2;
        continue;
      }
    }
    if (k >= max_iter) return out;
    // Tangent basis t1 = n x e, t2 = n x t1 (e the axis least aligned with
    // n), orthogonal with |t1|^2 = |t2|^2 = q >= 0.36, left unnormalised: the
    // Newton step y1 t1 + y2 t2 is the same in any basis, and its length is
    // sqrt(q (y1^2 + y2^2)); no root or division before the curvature.
    double q;
    if (std::fabs(n.x) < 0.6) {
      t1 = Vec3{0.0, n.z, -n.y};
      q = n.y * n.y + n.z * n.z;
    } else {
      t1 = Vec3{-n.z, 0.0, n.x};
      q = n.x * n.x + n.z * n.z;
    }
    t2 = cross(n, t1);
    const Vec3 Ma1 = MA * t1, Ma2 = MA * t2, Mb1 = MB * t1, Mb2 = MB * t2;
    const double pa1 = dot(pa, t1) * iha, pa2 = dot(pa, t2) * iha;  // (M n . t) / h
    const double pb1 = dot(pb, t1) * ihb, pb2 = dot(pb, t2) * ihb;
    S11 = (dot(t1, Ma1) - pa1 * pa1) * iha + (dot(t1, Mb1) - pb1 * pb1) * ihb - w * q;  // -w t.t
    S22 = (dot(t2, Ma2) - pa2 * pa2) * iha + (dot(t2, Mb2) - pb2 * pb2) * ihb - w * q;
    S12 = (dot(t1, Ma2) - pa1 * pa2) * iha + (dot(t1, Mb2) - pb1 * pb2) * ihb;
    const double det = S11 * S22 - S12 * S12;
    if (!(S11 > 0.0 && det > 0.0)) return out;  // not a minimum's basin
    inv_det = 1.0 / det;
    const double r1 = dot(grad, t1), rr2 = dot(grad, t2);
    const double y1 = -(S22 * r1 - S12 * rr2) * inv_det, y2 = -(S11 * rr2 - S12 * r1) * inv_det;
    const double len2 = q * (y1 * y1 + y2 * y2);
    if (!(len2 < 0.04)) return out;  // turn >= 0.2 rad
    ++out.iterations;
    n = unit_near_sphere(n + y1 * t1 + y2 * t2);
    last_turn2 = len2;
    frame_q = q;
    chord_tried = false;
    full_turn = true;
    final_eval = len2 <= tol2 ? 3 : 0;
  }
}

// Contact certificate for two ellipsoids at an accepted common normal e:
// the middle m of the segment s_B(-n) -> s_A(n) is strictly inside both.
// m = s_A - (w/2) n - r/2 (r = e.residual), and the ball of radius rho_A
// (ellipsoid_rolling_radius) tangent inside A at s_A, centre s_A - rho_A n,
// lies in A: m is in it, with a margin eps for the round-off of m, when
// 4 rho_A (w - 2 eps) - w^2 > |r|^2; the same for B at s_B = m - (w/2) n + r/2.
// A sufficient condition: false means "not proven" (the caller falls back
// to the gauges), never "outside". No transform to either body frame.
KOKKOS_INLINE_FUNCTION bool ellipsoid_midpoint_inside(const EllipsoidNormal& e, double rho_a, double rho_b) {
  const Vec3 m = 0.5 * (e.support_a + e.support_b);
  const double scale = e.h_a + e.h_b + std::fabs(m.x) + std::fabs(m.y) + std::fabs(m.z);
  const double w = e.width - 2e-14 * scale;  // w - 2 eps, eps = 1e-14 of the coordinates' size
  if (!(w > 0.0)) return false;
  const double r2 = norm2(e.residual) + e.width * e.width;
  const double rho = rho_a < rho_b ? rho_a : rho_b;
  return 4.0 * rho * w > r2;
}

// Squared gauge of the ellipsoid at world point y: < 1 strictly inside.
KOKKOS_INLINE_FUNCTION double ellipsoid_gauge2(const PosedShape& b, const Vec3& y) {
  const Vec3 u = b.to_body(y);
  const double X = u.x / b.shape.a, Y = u.y / b.shape.b, Z = u.z / b.shape.c;
  return X * X + Y * Y + Z * Z;
}

}  // namespace sqdem::contact::detail
