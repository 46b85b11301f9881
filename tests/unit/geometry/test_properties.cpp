// Integral shape properties (shape_properties.hpp, elliptic_integrals.hpp)
// against closed forms, published values and independent numerical
// integration of the inside-outside function.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <sqdem/geometry/elliptic_integrals.hpp>
#include <sqdem/geometry/shape_properties.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using sqdem::Vec3;
using sqdem::geometry::SuperQuadric;
namespace g = sqdem::geometry;

constexpr double kPi = 3.14159265358979323846;

// Gauss-Legendre nodes/weights on [-1, 1] by Newton on P_n (Golub-Welsch-free).
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0.0);
  w.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double t = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = t;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (t * p1 - p0) / (t * t - 1.0);
      const double dt = p1 / dp;
      t -= dt;
      if (std::fabs(dt) < 1e-16) break;
    }
    x[i] = t;
    w[i] = 2.0 / ((1.0 - t * t) * dp * dp);
  }
}

// Reference moments by nested quadrature of eq. 4 solved for the upper
// surface z_top(x, y) = c (1 - u^(n1/n2))^(1/n1), u = (x/a)^n2 + (y/b)^n2,
// over the first-octant footprint 0 <= y <= b (1 - (x/a)^n2)^(1/n2).
// Gauss-Legendre in s with the graded map t = s^4 / (s^4 + (1-s)^4) in both
// x and y: it turns the root singularities at the footprint boundary and the
// non-analytic corner at the origin into s^(4 beta + 3) terms, which
// Gauss-Legendre integrates to high order. Returns (V, int x^2, int y^2, int z^2).
std::array<double, 4> reference_moments(const SuperQuadric& q, int n) {
  std::vector<double> x, w;
  gauss_legendre(n, x, w);
  auto graded = [](double s, double& dt) {
    const double p = std::pow(s, 4.0), r = std::pow(1.0 - s, 4.0);
    dt = 4.0 * std::pow(s * (1.0 - s), 3.0) / ((p + r) * (p + r));
    return p / (p + r);
  };
  std::array<double, 4> m{};
  for (int i = 0; i < n; ++i) {
    double dtx = 0.0;
    const double X = q.a * graded(0.5 * (x[i] + 1.0), dtx), wx = 0.5 * w[i] * q.a * dtx;
    const double ymax = q.b * std::pow(std::fmax(0.0, 1.0 - std::pow(X / q.a, q.n2)), 1.0 / q.n2);
    for (int j = 0; j < n; ++j) {
      double dty = 0.0;
      const double Y = ymax * graded(0.5 * (x[j] + 1.0), dty), wy = 0.5 * w[j] * ymax * dty;
      const double u = std::pow(X / q.a, q.n2) + std::pow(Y / q.b, q.n2);
      const double zt = q.c * std::pow(std::fmax(0.0, 1.0 - std::pow(u, q.n1 / q.n2)), 1.0 / q.n1);
      m[0] += wx * wy * zt;
      m[1] += wx * wy * X * X * zt;
      m[2] += wx * wy * Y * Y * zt;
      m[3] += wx * wy * zt * zt * zt / 3.0;
    }
  }
  for (double& v : m) v *= 8.0;
  return m;
}

TEST(ShapeProperties, SphereClosedForms) {
  const double r = 0.002, rho = 1450.0;
  const auto p = g::compute_shape_properties({r, r, r, 2.0, 2.0}, rho);
  const double V = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(p.volume, V, 1e-14 * V);
  EXPECT_NEAR(p.mass, rho * V, 1e-14 * rho * V);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.inertia[i], 0.4 * rho * V * r * r, 1e-13 * rho * V * r * r);
  EXPECT_NEAR(p.surface_area, 4.0 * kPi * r * r, 1e-14 * r * r);
  EXPECT_NEAR(p.dv, 2.0 * r, 1e-14 * r);
  EXPECT_NEAR(p.sphericity, 1.0, 1e-13);
  EXPECT_DOUBLE_EQ(p.bounding_radius, r);
}

TEST(ShapeProperties, EllipsoidVolumeAndInertiaClosedForms) {
  // V = 4/3 pi abc, I_xx = m (b^2 + c^2)/5 (rigid-body tables).
  const double a = 1.0, b = 2.0, c = 4.0, rho = 3.0;
  const auto p = g::compute_shape_properties({a, b, c, 2.0, 2.0}, rho);
  const double V = 4.0 / 3.0 * kPi * a * b * c, m = rho * V;
  EXPECT_NEAR(p.volume, V, 1e-14 * V);
  EXPECT_NEAR(p.inertia.x, m * (b * b + c * c) / 5.0, 1e-13 * m * c * c);
  EXPECT_NEAR(p.inertia.y, m * (a * a + c * c) / 5.0, 1e-13 * m * c * c);
  EXPECT_NEAR(p.inertia.z, m * (a * a + b * b) / 5.0, 1e-13 * m * c * c);
  EXPECT_NEAR(p.dv, 2.0 * std::cbrt(a * b * c), 1e-14);
  EXPECT_DOUBLE_EQ(p.bounding_radius, c);
}

TEST(ShapeProperties, CarlsonIntegralsMatchPublishedValues) {
  // Carlson (1995), Numer. Algorithms 10, test values; R_G(0,y,y) = pi sqrt(y)/4 (DLMF 19.20.3).
  EXPECT_NEAR(g::carlson_rf(1.0, 2.0, 0.0), 1.3110287771461, 1e-13);
  EXPECT_NEAR(g::carlson_rf(2.0, 3.0, 4.0), 0.58408284167715, 1e-13);
  EXPECT_NEAR(g::carlson_rd(0.0, 2.0, 1.0), 1.7972103521034, 1e-13);
  EXPECT_NEAR(g::carlson_rd(2.0, 3.0, 4.0), 0.16510527294261, 1e-13);
  EXPECT_NEAR(g::carlson_rg(2.0, 3.0, 4.0), 1.7255030280692, 1e-13);
  EXPECT_NEAR(g::carlson_rg(0.0, 16.0, 16.0), kPi, 1e-14);
}

// Surface of revolution about z: A = 2 pi int_0^pi r sin t sqrt(r^2 cos^2 t + p^2 sin^2 t) dt,
// smooth integrand, 200-point Gauss-Legendre is exact to round-off.
double spheroid_area_by_quadrature(double r, double p) {
  std::vector<double> x, w;
  gauss_legendre(200, x, w);
  double s = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = 0.5 * kPi * (x[i] + 1.0);
    s += w[i] * r * std::sin(t) * std::hypot(r * std::cos(t), p * std::sin(t));
  }
  return 2.0 * kPi * 0.5 * kPi * s;
}

TEST(ShapeProperties, SpheroidAndTriaxialAreasMatchQuadrature) {
  for (double p : {0.25, 0.5, 2.0, 4.0}) {  // oblate and prolate, AR up to 4
    const double ref = spheroid_area_by_quadrature(1.0, p);
    EXPECT_NEAR(g::ellipsoid_surface_area(1.0, 1.0, p), ref, 1e-12 * ref) << "p=" << p;
    // Same spheroid with the symmetry axis along x and along y.
    EXPECT_NEAR(g::ellipsoid_surface_area(p, 1.0, 1.0), ref, 1e-12 * ref);
    EXPECT_NEAR(g::ellipsoid_surface_area(1.0, p, 1.0), ref, 1e-12 * ref);
    // The Carlson branch, entered by a 1e-9 perturbation, meets the spheroid
    // closed form to O(1e-9).
    EXPECT_NEAR(g::ellipsoid_surface_area(1.0, 1.0 + 1e-9, p), ref, 1e-8 * ref);
  }
  // Triaxial ellipsoids against 2D Gauss-Legendre over (theta, phi):
  // |r_theta x r_phi| = sin t sqrt(b^2c^2 sin^2 t cos^2 f + a^2c^2 sin^2 t sin^2 f + a^2b^2 cos^2 t).
  std::vector<double> x, w;
  gauss_legendre(160, x, w);
  for (const Vec3 abc : {Vec3{1.0, 2.0, 3.0}, Vec3{4.0, 1.0, 2.0}, Vec3{0.5, 0.7, 2.0}}) {
    double s = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double t = 0.5 * kPi * (x[i] + 1.0);  // theta in [0, pi]
      for (std::size_t j = 0; j < x.size(); ++j) {
        const double f = 0.25 * kPi * (x[j] + 1.0);  // phi in [0, pi/2], times 4
        const double st = std::sin(t), ct = std::cos(t), sf = std::sin(f), cf = std::cos(f);
        s += w[i] * w[j] * st *
             std::sqrt(abc.y * abc.y * abc.z * abc.z * st * st * cf * cf +
                       abc.x * abc.x * abc.z * abc.z * st * st * sf * sf +
                       abc.x * abc.x * abc.y * abc.y * ct * ct);
      }
    }
    const double ref = 4.0 * (0.5 * kPi) * (0.25 * kPi) * s;
    EXPECT_NEAR(g::ellipsoid_surface_area(abc.x, abc.y, abc.z), ref, 1e-11 * ref);
  }
}

TEST(ShapeProperties, SuperQuadricVolumeAndInertiaMatchNestedQuadrature) {
  // n up to 8, AR up to 4, n1 != n2 both ways. The reference's own error is
  // bounded by comparing two resolutions (asserted below 1e-9); the
  // tolerance 1e-8 is ten times that.
  for (const SuperQuadric& q :
       {SuperQuadric{1.0, 1.0, 1.0, 4.0, 4.0}, SuperQuadric{1.0, 2.0, 4.0, 8.0, 3.0},
        SuperQuadric{2.0, 1.0, 0.5, 3.0, 8.0}, SuperQuadric{1.0, 4.0, 1.0, 2.0, 6.0},
        SuperQuadric{1.0, 1.0, 4.0, 6.0, 2.0}, SuperQuadric{0.5, 1.0, 2.0, 8.0, 8.0}}) {
    const auto ref = reference_moments(q, 160), coarse = reference_moments(q, 100);
    for (int k = 0; k < 4; ++k) ASSERT_NEAR(ref[k], coarse[k], 1e-9 * ref[k]) << "reference not converged";
    const double V = g::superquadric_volume(q);
    const Vec3 m2 = g::superquadric_second_moments(q);
    EXPECT_NEAR(V, ref[0], 1e-8 * ref[0]) << "n1=" << q.n1 << " n2=" << q.n2;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(m2[i], ref[i + 1], 1e-8 * ref[i + 1]) << "moment " << i;
    const auto p = g::compute_shape_properties(q, 2.0);
    EXPECT_NEAR(p.inertia.x, 2.0 * (ref[2] + ref[3]), 1e-8 * p.inertia.x);
    EXPECT_NEAR(p.inertia.z, 2.0 * (ref[1] + ref[2]), 1e-8 * p.inertia.z);
  }
}

TEST(ShapeProperties, CubeLimitOfVolume) {
  // As n1, n2 -> inf the shape fills the box: V -> 8abc (from below), and
  // V increases with n. Deviation 1 - V/8abc = O(1/n).
  const double box = 8.0 * 1.0 * 2.0 * 3.0;
  double previous = 0.0;
  for (double n : {2.0, 4.0, 8.0, 20.0, 1e3, 1e5}) {
    const double V = g::superquadric_volume({1.0, 2.0, 3.0, n, n});
    EXPECT_GT(V, previous);
    EXPECT_LT(V, box);
    previous = V;
  }
  EXPECT_NEAR(previous / box, 1.0, 1e-4);
  // Second moments tend to the box's: int x^2 dV = 8abc a^2/3.
  const Vec3 m2 = g::superquadric_second_moments({1.0, 2.0, 3.0, 1e5, 1e5});
  EXPECT_NEAR(m2.z, box * 9.0 / 3.0, 1e-3 * box * 3.0);
}

TEST(ShapeProperties, SuperQuadricAreaIsContinuousAtTheEllipsoid) {
  // n -> 2 takes the quadrature branch to the Carlson closed form; dA/dn is
  // O(A), so a 1e-7 step in n moves A by ~1e-7 relative.
  const SuperQuadric e{1.0, 2.0, 3.0, 2.0, 2.0}, near{1.0, 2.0, 3.0, 2.0 + 1e-7, 2.0 + 1e-7};
  const double exact = g::superquadric_surface_area(e);
  EXPECT_NEAR(g::superquadric_surface_area(near), exact, 1e-6 * exact);
  EXPECT_GT(g::superquadric_surface_area(near), exact);  // area grows with blockiness
  // Sphericity is at most 1 (isoperimetric inequality) and falls with n.
  EXPECT_LT(g::compute_shape_properties({1.0, 1.0, 1.0, 8.0, 8.0}).sphericity,
            g::compute_shape_properties({1.0, 1.0, 1.0, 4.0, 4.0}).sphericity);
  EXPECT_LT(g::compute_shape_properties({1.0, 1.0, 1.0, 4.0, 4.0}).sphericity, 1.0);
}

TEST(ShapeProperties, InvalidInputNamesTheQuantity) {
  auto message = [](const SuperQuadric& q, double rho) {
    try {
      g::compute_shape_properties(q, rho);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message({0.0, 1.0, 1.0, 2.0, 2.0}, 1.0).find("semi-axis a = 0"), std::string::npos);
  EXPECT_NE(message({1.0, -2.0, 1.0, 2.0, 2.0}, 1.0).find("semi-axis b = -2"), std::string::npos);
  EXPECT_NE(message({1.0, 1.0, std::nan(""), 2.0, 2.0}, 1.0).find("semi-axis c = nan"), std::string::npos);
  EXPECT_NE(message({1.0, 1.0, 1.0, 1.5, 2.0}, 1.0).find("blockiness n1 = 1.5"), std::string::npos);
  EXPECT_NE(message({1.0, 1.0, 1.0, 2.0, 25.0}, 1.0).find("blockiness n2 = 25"), std::string::npos);
  EXPECT_NE(message({1.0, 1.0, 1.0, 2.0, 2.0}, 0.0).find("density = 0"), std::string::npos);
  EXPECT_EQ(message({1.0, 1.0, 1.0, 20.0, 2.0}, 1.0), "no exception");
}

}  // namespace
