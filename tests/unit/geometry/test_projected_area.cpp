// Projected (shadow) area and crosswise sphericity, paper eq. 17, against
// the numerical shadow method, the sphere, Cauchy's surface-area formula and
// the reflection/axis-swap symmetries of eq. 4.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sqdem/geometry/projected_area.hpp>
#include <sqdem/geometry/shape_properties.hpp>
#include <vector>

namespace {

using sqdem::Vec3;
using sqdem::geometry::SuperQuadric;
namespace g = sqdem::geometry;

constexpr double kPi = 3.14159265358979323846;

std::vector<Vec3> random_directions(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd;
  std::vector<Vec3> d;
  for (int i = 0; i < count; ++i) d.push_back(normalized(Vec3{nd(rng), nd(rng), nd(rng)}));
  d.push_back({1.0, 0.0, 0.0});
  d.push_back({0.0, 0.0, -1.0});
  return d;
}

TEST(ProjectedArea, Eq17MatchesNumericalShadowForEllipsoids) {
  // The shadow method converges exponentially for ellipsoids (analytic
  // radial function); 1e-9 is its doubling target with margin.
  for (const SuperQuadric& q : {SuperQuadric{1.0, 2.0, 3.0, 2.0, 2.0}, SuperQuadric{1.0, 1.0, 4.0, 2.0, 2.0},
                                SuperQuadric{2.0, 0.5, 0.5, 2.0, 2.0}}) {
    for (const Vec3& n : random_directions(20, 3)) {
      const double closed = g::ellipsoid_projected_area(q, n);
      EXPECT_NEAR(g::projected_area_numeric(q, n), closed, 1e-9 * closed);
    }
  }
  // Eq. 17 along the axes: pi b c, pi c a, pi a b.
  const SuperQuadric q{1.0, 2.0, 3.0, 2.0, 2.0};
  EXPECT_NEAR(g::ellipsoid_projected_area(q, {1, 0, 0}), kPi * 6.0, 1e-14);
  EXPECT_NEAR(g::ellipsoid_projected_area(q, {0, 1, 0}), kPi * 3.0, 1e-14);
  EXPECT_NEAR(g::ellipsoid_projected_area(q, {0, 0, 2}), kPi * 2.0, 1e-14);
}

TEST(ProjectedArea, SphereShadowIsPiR2AndCrosswiseSphericityIsOne) {
  const double r = 0.002;
  const SuperQuadric s{r, r, r, 2.0, 2.0};
  for (const Vec3& n : random_directions(10, 5)) {
    EXPECT_NEAR(g::projected_area(s, n), kPi * r * r, 1e-15 * kPi * r * r);
    EXPECT_NEAR(g::projected_area_numeric(s, n), kPi * r * r, 1e-12 * kPi * r * r);
    EXPECT_NEAR(g::crosswise_sphericity(s, n), 1.0, 1e-13);
  }
}

TEST(ProjectedArea, BlockyShadowAlongAnAxisIsTheSuperEllipseArea) {
  // Looking down z the shadow is the cross-section z = 0, the super-ellipse
  // |x/a|^n2 + |y/b|^n2 <= 1 of area 4ab Gamma(1+1/n2)^2 / Gamma(1+2/n2).
  for (double n2 : {3.0, 4.0, 8.0, 20.0}) {
    const SuperQuadric q{1.0, 2.0, 0.5, 5.0, n2};
    const double exact = 4.0 * 2.0 * std::pow(std::tgamma(1.0 + 1.0 / n2), 2) / std::tgamma(1.0 + 2.0 / n2);
    EXPECT_NEAR(g::projected_area(q, {0, 0, 1}), exact, 1e-8 * exact) << "n2=" << n2;
  }
}

TEST(ProjectedArea, MeanShadowIsAQuarterOfTheSurfaceArea) {
  // Cauchy's formula for convex bodies: S = 4 <A_proj> over all directions.
  // Two independent algorithms (surface quadrature vs shadow gauge) must
  // agree. The octant integral uses Gauss-Legendre in the graded angles of
  // ProjectedAreaTable (A is even and |t|^beta-ridged at the octant faces).
  std::vector<double> x, w;
  const int N = 24;
  {
    x.assign(N, 0.0);
    w.assign(N, 0.0);
    for (int i = 0; i < N; ++i) {
      double t = std::cos(kPi * (i + 0.75) / (N + 0.5)), dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = t;
        for (int k = 2; k <= N; ++k) {
          const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = N * (t * p1 - p0) / (t * t - 1.0);
        t -= p1 / dp;
      }
      x[i] = t;
      w[i] = 2.0 / ((1.0 - t * t) * dp * dp);
    }
  }
  for (const SuperQuadric& q :
       {SuperQuadric{1.0, 2.0, 3.0, 2.0, 2.0}, SuperQuadric{1.0, 1.5, 0.8, 4.0, 3.0}}) {
    double mean = 0.0;
    for (int i = 0; i < N; ++i) {
      const double st = 0.5 * (x[i] + 1.0), theta = g::ProjectedAreaTable::s_to_angle(st);
      const double dtheta = 0.25 * kPi * kPi * std::sin(kPi * st) * 0.5 * w[i];
      for (int j = 0; j < N; ++j) {
        const double sp = 0.5 * (x[j] + 1.0), phi = g::ProjectedAreaTable::s_to_angle(sp);
        const double dphi = 0.25 * kPi * kPi * std::sin(kPi * sp) * 0.5 * w[j];
        const Vec3 n{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
        mean += g::projected_area_numeric(q, n, 1e-10) * std::sin(theta) * dtheta * dphi;
      }
    }
    mean /= 0.5 * kPi;  // octant solid angle
    const double area = g::superquadric_surface_area(q);
    EXPECT_NEAR(4.0 * mean, area, 1e-6 * area) << "n1=" << q.n1;
  }
}

TEST(ProjectedArea, InvariantUnderReflectionsAndConsistentAxisSwaps) {
  // Eq. 4 is even in x, y, z: A(n) depends on |n_i| only. Swapping a <-> b
  // (x <-> y) is a symmetry for any n1, n2; a <-> c (x <-> z) when n1 = n2.
  const SuperQuadric q{1.0, 2.0, 3.0, 4.0, 3.0}, qxy{2.0, 1.0, 3.0, 4.0, 3.0};
  const SuperQuadric r{1.0, 2.0, 3.0, 5.0, 5.0}, rxz{3.0, 2.0, 1.0, 5.0, 5.0};
  for (const Vec3& n : random_directions(6, 11)) {
    const double A = g::projected_area(q, n);
    EXPECT_NEAR(g::projected_area(q, {-n.x, n.y, -n.z}), A, 1e-9 * A);
    EXPECT_NEAR(g::projected_area(qxy, {n.y, n.x, n.z}), A, 1e-9 * A);
    const double B = g::projected_area(r, n);
    EXPECT_NEAR(g::projected_area(rxz, {n.z, n.y, n.x}), B, 1e-9 * B);
  }
  const auto p = g::compute_shape_properties(q), pxy = g::compute_shape_properties(qxy);
  EXPECT_NEAR(p.volume, pxy.volume, 1e-14 * p.volume);
  EXPECT_NEAR(p.surface_area, pxy.surface_area, 1e-9 * p.surface_area);
  EXPECT_NEAR(p.inertia.x, pxy.inertia.y, 1e-13 * p.inertia.x);
  EXPECT_NEAR(p.inertia.z, pxy.inertia.z, 1e-13 * p.inertia.z);
  const auto pr = g::compute_shape_properties(r), prxz = g::compute_shape_properties(rxz);
  EXPECT_NEAR(pr.inertia.x, prxz.inertia.z, 1e-13 * pr.inertia.x);
  EXPECT_NEAR(pr.surface_area, prxz.surface_area, 1e-9 * pr.surface_area);
  EXPECT_NEAR(pr.bounding_radius, prxz.bounding_radius, 1e-14);
}

TEST(ProjectedArea, TableInterpolatesWithinItsMeasuredError) {
  // Ellipsoids: the table is eq. 17 itself.
  const SuperQuadric e{1.0, 2.0, 3.0, 2.0, 2.0};
  const auto te = g::make_projected_area_table(e);
  const Vec3 n0 = normalized(Vec3{0.2, 0.3, -0.9});
  EXPECT_EQ(te(n0), g::ellipsoid_projected_area(e, n0));
  // Blocky shape: graded 33 x 33 table; the error measured at the cell
  // centres (where cubic interpolation errors peak) bounds random directions
  // up to a factor 2, and is ~1e-4 (convergence order ~2.5-3 in the spacing).
  const SuperQuadric q{1.0, 1.5, 0.8, 4.0, 3.0};
  const auto t = g::make_projected_area_table(q);
  EXPECT_GT(t.max_relative_error, 0.0);
  EXPECT_LT(t.max_relative_error, 3e-4);
  for (const Vec3& n : random_directions(40, 17)) {
    const double exact = g::projected_area_numeric(q, n, 1e-10);
    EXPECT_NEAR(t(n), exact, 2.0 * t.max_relative_error * exact);
  }
  EXPECT_NEAR(t({0, 0, 1}), g::projected_area_numeric(q, {0, 0, 1}), 1e-8 * t({0, 0, 1}));  // a node
}

}  // namespace
