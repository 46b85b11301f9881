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

struct EllipsoidNormal {
  Vec3 n;
  double width = 0.0;
  Vec3 support_a, support_b;  // world support points s_A(n), s_B(-n)
  int iterations = 0;
  bool converged = false;  // last Newton turn <= tolerance
};

// Newton from the unit start n; stops when a turn is <= tol (rad), fails
// (converged = false) on a non-positive-definite sphere Hessian or a turn
// >= 0.2 rad (the quadratic model is not trusted: not near a minimum).
KOKKOS_INLINE_FUNCTION EllipsoidNormal ellipsoid_common_normal(const Mat3& MA, const Mat3& MB, const Vec3& xa,
                                                               const Vec3& xb, Vec3 n, double tol,
                                                               int max_iter) {
  EllipsoidNormal out;
  const Vec3 d = xb - xa;
  for (int k = 0; k < max_iter; ++k) {
    const Vec3 pa = MA * n, pb = MB * n;
    const double ha = std::sqrt(dot(n, pa)), hb = std::sqrt(dot(n, pb));
    const double w = ha + hb - dot(n, d);
    const double iha = 1.0 / ha, ihb = 1.0 / hb;
    const Vec3 grad = iha * pa + ihb * pb - d;
    Vec3 t1, t2;
    tangent_frame(n, t1, t2);
    const Vec3 Ma1 = MA * t1, Ma2 = MA * t2, Mb1 = MB * t1, Mb2 = MB * t2;
    const double pa1 = dot(pa, t1) * iha, pa2 = dot(pa, t2) * iha;  // (M n . t) / h
    const double pb1 = dot(pb, t1) * ihb, pb2 = dot(pb, t2) * ihb;
    const double S11 = (dot(t1, Ma1) - pa1 * pa1) * iha + (dot(t1, Mb1) - pb1 * pb1) * ihb - w;
    const double S22 = (dot(t2, Ma2) - pa2 * pa2) * iha + (dot(t2, Mb2) - pb2 * pb2) * ihb - w;
    const double S12 = (dot(t1, Ma2) - pa1 * pa2) * iha + (dot(t1, Mb2) - pb1 * pb2) * ihb;
    const double det = S11 * S22 - S12 * S12;
    if (!(S11 > 0.0 && det > 0.0)) return out;  // not a minimum's basin
    const double r1 = dot(grad, t1), r2 = dot(grad, t2);
    const double y1 = -(S22 * r1 - S12 * r2) / det, y2 = -(S11 * r2 - S12 * r1) / det;
    const double len = std::sqrt(y1 * y1 + y2 * y2);
    if (!(len < 0.2)) return out;
    ++out.iterations;
    n = normalized(n + y1 * t1 + y2 * t2);
    if (len <= tol) {
      out.converged = true;
      break;
    }
  }
  if (!out.converged) return out;
  const Vec3 pa = MA * n, pb = MB * n;
  const double ha = std::sqrt(dot(n, pa)), hb = std::sqrt(dot(n, pb));
  out.n = n;
  out.width = ha + hb - dot(n, d);
  out.support_a = xa + pa / ha;
  out.support_b = xb - pb / hb;
  return out;
}

// Squared gauge of the ellipsoid at world point y: < 1 strictly inside.
KOKKOS_INLINE_FUNCTION double ellipsoid_gauge2(const PosedShape& b, const Vec3& y) {
  const Vec3 u = b.to_body(y);
  const double X = u.x / b.shape.a, Y = u.y / b.shape.b, Z = u.z / b.shape.c;
  return X * X + Y * Y + Z * Z;
}

}  // namespace sqdem::contact::detail
