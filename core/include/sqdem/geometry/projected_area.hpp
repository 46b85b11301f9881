#pragma once
// Area of a super-quadric's shadow on the plane normal to a body-frame
// direction n, and the crosswise sphericity phi_perp(n) = (pi dv^2/4) / A(n)
// of the Hoelzer-Sommerfeld drag law (paper eqs. 16-17).
//
// Ellipsoids: eq. 17, A = pi sqrt(l^2 b^2 c^2 + m^2 c^2 a^2 + n^2 a^2 b^2),
// (l, m, n) = n/|n|; inline, usable per particle per coupling step.
// General super-quadrics: the shadow is the convex set {y in plane:
// G_proj(y) <= 1}, G_proj(y) = min_t G(y + t n) (G the gauge of
// inside_outside.hpp, minimised by safeguarded Newton); its area is
// A = 1/2 int_0^2pi dphi / G_proj(e(phi))^2, integrated by the periodic
// trapezoidal rule, doubled until converged. For the kernels, a
// ProjectedAreaTable interpolates precomputed values over directions.
#include <sqdem/geometry/superquadric.hpp>

namespace sqdem::geometry {

// Eq. 17; n need not be unit (n != 0).
KOKKOS_INLINE_FUNCTION double ellipsoid_projected_area(const SuperQuadric& q, const Vec3& n) {
  const Vec3 u = normalized(n);
  const double l = u.x * q.b * q.c, m = u.y * q.c * q.a, k = u.z * q.a * q.b;
  return 3.14159265358979323846 * std::sqrt(l * l + m * m + k * k);
}

// Numerical shadow area for any valid shape (ellipsoids included, for
// checking eq. 17); rel_tol is the trapezoidal convergence target.
double projected_area_numeric(const SuperQuadric& shape, const Vec3& n, double rel_tol = 1e-10);
// Eq. 17 for n1 = n2 = 2, projected_area_numeric otherwise.
double projected_area(const SuperQuadric& shape, const Vec3& n);
// (pi dv^2 / 4) / projected_area(shape, n).
double crosswise_sphericity(const SuperQuadric& shape, const Vec3& n);

// Projected area over body directions for use inside kernels. By the
// reflection symmetries of eq. 4, A depends on (|nx|, |ny|, |nz|) only, so the
// table covers one octant in polar angle theta (from +z) and azimuth phi.
// For n > 2 the faces are flat to high order, so A(n) has |t|^beta-type
// (1 < beta < 2) ridges across every octant face t = 0 (the cube limit is
// linear in |nx|, |ny|, |nz|). The nodes are therefore uniform in s with
// angle = pi/4 (1 - cos(pi s)), s in [0, 1], which squares the distance to
// the faces (|t|^beta -> |s|^(2 beta)) and keeps A even in s at both ends, so
// 4-point Lagrange cubics with mirrored ghost nodes apply. Ellipsoids need no
// table: operator() then evaluates eq. 17.
struct ProjectedAreaTable {
  SuperQuadric shape;
  bool closed_form = true;
  int n_theta = 0, n_phi = 0;
  double d_theta = 0.0, d_phi = 0.0;                 // node spacing in s
  Kokkos::View<double**, Kokkos::HostSpace> values;  // [n_theta][n_phi]
  // Largest relative interpolation error measured at all cell centres when
  // the table was built (0 for the closed form).
  double max_relative_error = 0.0;

  KOKKOS_INLINE_FUNCTION double operator()(const Vec3& n) const {
    if (closed_form) return ellipsoid_projected_area(shape, n);
    const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
    const double theta = std::atan2(std::sqrt(ax * ax + ay * ay), az), phi = std::atan2(ay, ax);
    return interpolate(angle_to_s(theta) / d_theta, angle_to_s(phi) / d_phi);
  }

  // Node mapping: angle = pi/4 (1 - cos(pi s)) for angle, s in [0, pi/2] x [0, 1].
  KOKKOS_INLINE_FUNCTION static double s_to_angle(double s) {
    return 0.78539816339744831 * (1.0 - std::cos(3.14159265358979323846 * s));
  }
  KOKKOS_INLINE_FUNCTION static double angle_to_s(double angle) {
    double c = 1.0 - 1.27323954473516268 * angle;  // 1 - 4 angle / pi
    c = c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c);
    return 0.31830988618379067 * std::acos(c);
  }

  // Lagrange cubic through nodes i0-1 .. i0+2 at fractional offset t.
  KOKKOS_INLINE_FUNCTION static void cubic_weights(double t, double w[4]) {
    w[0] = -t * (t - 1.0) * (t - 2.0) / 6.0;
    w[1] = (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0;
    w[2] = -(t + 1.0) * t * (t - 2.0) / 2.0;
    w[3] = (t + 1.0) * t * (t - 1.0) / 6.0;
  }
  // Node index with mirror ghosts: -1 -> 1, N -> N-2.
  KOKKOS_INLINE_FUNCTION static int mirror(int i, int count) {
    if (i < 0) return -i;
    if (i > count - 1) return 2 * (count - 1) - i;
    return i;
  }
  KOKKOS_INLINE_FUNCTION double interpolate(double s_theta, double s_phi) const {
    int i0 = static_cast<int>(s_theta), j0 = static_cast<int>(s_phi);
    i0 = i0 > n_theta - 2 ? n_theta - 2 : i0;
    j0 = j0 > n_phi - 2 ? n_phi - 2 : j0;
    double wt[4], wp[4];
    cubic_weights(s_theta - i0, wt);
    cubic_weights(s_phi - j0, wp);
    double sum = 0.0;
    for (int di = 0; di < 4; ++di) {
      const int i = mirror(i0 - 1 + di, n_theta);
      double row = 0.0;
      for (int dj = 0; dj < 4; ++dj) row += wp[dj] * values(i, mirror(j0 - 1 + dj, n_phi));
      sum += wt[di] * row;
    }
    return sum;
  }
};

// Host: validates the shape, fills the table (closed form for ellipsoids)
// and measures its interpolation error. n_theta, n_phi >= 3.
ProjectedAreaTable make_projected_area_table(const SuperQuadric& shape, int n_theta = 33, int n_phi = 33);

}  // namespace sqdem::geometry
