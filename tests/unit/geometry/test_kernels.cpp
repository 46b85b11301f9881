// Kernel functions of superquadric.hpp against independent references:
// finite differences for derivatives, brute-force maximisation over dense
// parametric surface samples for the support function and bounding radius,
// the closed forms of the ellipsoid and the cube limit.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sqdem/geometry/superquadric.hpp>
#include <vector>

namespace {

using sqdem::Mat3;
using sqdem::Vec3;
using sqdem::geometry::SuperQuadric;
namespace g = sqdem::geometry;

constexpr double kPi = 3.14159265358979323846;

// Shapes spanning the supported range: spheres, ellipsoids (AR up to 4), and
// blocky shapes up to n = 8 and the n1 != n2 mixtures with both orderings.
std::vector<SuperQuadric> test_shapes() {
  return {{1.0, 1.0, 1.0, 2.0, 2.0}, {1.0, 2.0, 0.5, 2.0, 2.0}, {0.5, 0.5, 2.0, 2.0, 2.0},
          {1.0, 0.7, 1.3, 4.0, 4.0}, {1.0, 2.0, 4.0, 8.0, 3.0}, {2.0, 1.0, 0.5, 3.0, 8.0},
          {1.0, 1.0, 1.0, 2.0, 6.0}, {1.0, 1.5, 0.8, 6.0, 2.0}, {0.3, 0.4, 0.5, 2.5, 2.5}};
}

// Random points in the box [-2a, 2a] x ... avoiding exact axes; a share of
// them placed near coordinate planes, where derivatives are most delicate.
std::vector<Vec3> sample_points(const SuperQuadric& q, int count) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < count; ++i) {
    Vec3 p{u(rng) * q.a, u(rng) * q.b, u(rng) * q.c};
    if (i % 4 == 1) p.x *= 1e-2;
    if (i % 4 == 2) p.z *= 1e-2;
    pts.push_back(p);
  }
  return pts;
}

double scale_of(const SuperQuadric& q) { return std::fmax(q.a, std::fmax(q.b, q.c)); }

TEST(GeometryKernels, GradientMatchesCentralDifferences) {
  for (const auto& q : test_shapes()) {
    for (const Vec3& x : sample_points(q, 60)) {
      const Vec3 grad = g::inside_outside_gradient(q, x);
      const auto full = g::inside_outside_full(q, x);
      for (int i = 0; i < 3; ++i) {
        // Central differences: truncation h^2 f'''/6 with h = 1e-5 L plus
        // round-off eps f / h: both below 1e-7 relative to |grad| + |f|/L.
        const double h = 1e-5 * scale_of(q);
        Vec3 xp = x, xm = x;
        xp[i] += h;
        xm[i] -= h;
        const double fd = (g::inside_outside(q, xp) - g::inside_outside(q, xm)) / (2.0 * h);
        const double ref = norm(grad) + std::fabs(full.value + 1.0) / scale_of(q);
        EXPECT_NEAR(grad[i], fd, 1e-6 * ref) << "n1=" << q.n1 << " n2=" << q.n2 << " i=" << i;
        EXPECT_DOUBLE_EQ(grad[i], full.gradient[i]);
      }
      EXPECT_NEAR(full.value, g::inside_outside(q, x), 1e-13 * (std::fabs(full.value) + 1.0));
    }
  }
}

TEST(GeometryKernels, HessianMatchesDifferencesOfGradient) {
  for (const auto& q : test_shapes()) {
    for (const Vec3& x : sample_points(q, 60)) {
      const Mat3 H = g::inside_outside_hessian(q, x);
      double hnorm = 0.0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) hnorm = std::fmax(hnorm, std::fabs(H(i, j)));
      const double L = scale_of(q);
      for (int j = 0; j < 3; ++j) {
        const double h = 1e-6 * L;
        Vec3 xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        const Vec3 gp = g::inside_outside_gradient(q, xp), gm = g::inside_outside_gradient(q, xm);
        for (int i = 0; i < 3; ++i) {
          const double fd = (gp[i] - gm[i]) / (2.0 * h);
          // Same error budget as above, one derivative higher; near the
          // coordinate planes exponents n-2 < 1 make f''' large, hence 1e-4.
          EXPECT_NEAR(H(i, j), fd, 1e-4 * (hnorm + norm(g::inside_outside_gradient(q, x)) / L))
              << "n1=" << q.n1 << " n2=" << q.n2 << " (" << i << "," << j << ")";
        }
      }
    }
  }
}

TEST(GeometryKernels, HessianIsFiniteOnAxesAndAtCentre) {
  // On the axes the exponents n-2 of the Hessian meet 0^0 and 0 * inf; the
  // limits are: n = 2 -> 2/a^2 etc., n > 2 -> 0.
  const SuperQuadric blocky{1.0, 2.0, 3.0, 4.0, 6.0};
  const Mat3 H0 = g::inside_outside_hessian(blocky, {0.0, 0.0, 0.0});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(H0(i, j), 0.0);
  const SuperQuadric mixed{1.0, 2.0, 3.0, 2.0, 6.0};
  const Mat3 Hz = g::inside_outside_hessian(mixed, {0.0, 0.0, 1.5});
  EXPECT_DOUBLE_EQ(Hz(2, 2), 2.0 / 9.0);
  EXPECT_DOUBLE_EQ(Hz(0, 0), 2.0);  // x-axis limit for n1 = 2
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_TRUE(std::isfinite(Hz(i, j)));
}

TEST(GeometryKernels, GaugeIsHomogeneousAndItsDerivativesMatchDifferences) {
  for (const auto& q : test_shapes()) {
    for (const Vec3& x : sample_points(q, 30)) {
      const double G = g::gauge(q, x);
      // Definition: G = (f + 1)^(1/n1); homogeneity G(t x) = t G(x).
      EXPECT_NEAR(G, std::pow(g::inside_outside(q, x) + 1.0, 1.0 / q.n1), 1e-12 * G);
      EXPECT_NEAR(g::gauge(q, 3.7 * x), 3.7 * G, 1e-12 * G);
      EXPECT_NEAR(g::inside_outside(q, g::radial_projection(q, x)), 0.0, 1e-12);
      const auto F = g::scaled_inside_outside_full(q, x);
      EXPECT_NEAR(F.value, G - 1.0, 1e-12 * G);
      const double L = scale_of(q), h = 1e-6 * L;
      for (int j = 0; j < 3; ++j) {
        Vec3 xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        EXPECT_NEAR(F.gradient[j], (g::gauge(q, xp) - g::gauge(q, xm)) / (2.0 * h), 1e-6 * norm(F.gradient));
        const auto Fp = g::scaled_inside_outside_full(q, xp), Fm = g::scaled_inside_outside_full(q, xm);
        for (int i = 0; i < 3; ++i)
          EXPECT_NEAR(F.hessian(i, j), (Fp.gradient[i] - Fm.gradient[i]) / (2.0 * h),
                      1e-4 * norm(F.gradient) / norm(x));
      }
    }
  }
}

TEST(GeometryKernels, ParametricSurfaceLiesOnTheSurfaceWithGradientNormal) {
  for (const auto& q : test_shapes()) {
    for (int i = 0; i <= 20; ++i) {
      for (int j = 0; j < 40; ++j) {
        const double eta = -0.5 * kPi + kPi * i / 20.0, omega = -kPi + 2.0 * kPi * (j + 0.3) / 40.0;
        const Vec3 x = g::surface_point(q, eta, omega);
        EXPECT_NEAR(g::inside_outside(q, x), 0.0, 1e-12);
        const Vec3 nrm = g::surface_normal(q, eta, omega);
        const Vec3 grad = normalized(g::inside_outside_gradient(q, x));
        EXPECT_NEAR(norm(nrm), 1.0, 1e-14);
        EXPECT_NEAR(dot(nrm, grad), 1.0, 1e-10) << "eta=" << eta << " omega=" << omega;
      }
    }
  }
}

// Brute force: max of n.x over a fine (eta, omega) grid, refined twice by
// zooming on the best cell. Independent of the dual-norm closed form.
double brute_force_max(const SuperQuadric& q, double (*objective)(const Vec3&, const Vec3&), const Vec3& n) {
  double best = -1e300, be = 0.0, bo = 0.0;
  double e0 = -0.5 * kPi, e1 = 0.5 * kPi, o0 = -kPi, o1 = kPi;
  for (int level = 0; level < 4; ++level) {
    const int N = 400;
    for (int i = 0; i <= N; ++i) {
      for (int j = 0; j <= N; ++j) {
        const double eta = e0 + (e1 - e0) * i / N, omega = o0 + (o1 - o0) * j / N;
        const double v = objective(g::surface_point(q, eta, omega), n);
        if (v > best) best = v, be = eta, bo = omega;
      }
    }
    const double de = 4.0 * (e1 - e0) / N, dom = 4.0 * (o1 - o0) / N;
    e0 = std::fmax(-0.5 * kPi, be - de), e1 = std::fmin(0.5 * kPi, be + de);
    o0 = bo - dom, o1 = bo + dom;
  }
  return best;
}

TEST(GeometryKernels, SupportFunctionMatchesBruteForceMaximum) {
  std::mt19937 rng(7);
  std::normal_distribution<double> nd;
  for (const auto& q : test_shapes()) {
    for (int k = 0; k < 6; ++k) {
      const Vec3 n = normalized(Vec3{nd(rng), nd(rng), nd(rng)});
      const double h = g::support_function(q, n);
      const Vec3 xs = g::support_point(q, n);
      // The maximiser is on the surface and attains h.
      EXPECT_NEAR(g::inside_outside(q, xs), 0.0, 1e-12);
      EXPECT_NEAR(dot(n, xs), h, 1e-13 * h);
      // No surface sample exceeds h; the refined grid reaches it to
      // O(grid^2) ~ 1e-9 relative after four zoom levels.
      const double brute = brute_force_max(
          q, [](const Vec3& x, const Vec3& d) { return dot(x, d); }, n);
      EXPECT_LE(brute, h * (1.0 + 1e-13));
      EXPECT_NEAR(brute, h, 1e-8 * h) << "n1=" << q.n1 << " n2=" << q.n2;
      // Homogeneity of degree 1 for non-unit directions.
      EXPECT_NEAR(g::support_function(q, 2.5 * n), 2.5 * h, 1e-13 * h);
    }
  }
  // Ellipsoid closed form and axis directions (h(e_x) = a etc.).
  const SuperQuadric e{1.0, 2.0, 3.0, 2.0, 2.0};
  const Vec3 n = normalized(Vec3{1.0, -2.0, 0.5});
  EXPECT_NEAR(g::support_function(e, n), std::sqrt(n.x * n.x + 4.0 * n.y * n.y + 9.0 * n.z * n.z), 1e-15);
  const SuperQuadric b{1.0, 2.0, 3.0, 5.0, 7.0};
  EXPECT_DOUBLE_EQ(g::support_function(b, {1.0, 0.0, 0.0}), 1.0);
  EXPECT_DOUBLE_EQ(g::support_function(b, {0.0, -1.0, 0.0}), 2.0);
  EXPECT_DOUBLE_EQ(g::support_function(b, {0.0, 0.0, 1.0}), 3.0);
}

TEST(GeometryKernels, BoundingRadiusMatchesBruteForceAndLimits) {
  for (const auto& q : test_shapes()) {
    const double R = g::bounding_radius(q);
    const double brute = std::sqrt(brute_force_max(
        q, [](const Vec3& x, const Vec3&) { return dot(x, x); }, Vec3{}));
    EXPECT_LE(brute, R * (1.0 + 1e-13));
    EXPECT_NEAR(brute, R, 1e-8 * R) << "n1=" << q.n1 << " n2=" << q.n2;
  }
  // Ellipsoid: max semi-axis; near-cube (n = 20): tends to the box corner
  // sqrt(a^2+b^2+c^2) from below.
  EXPECT_DOUBLE_EQ(g::bounding_radius({1.0, 3.0, 2.0, 2.0, 2.0}), 3.0);
  const double corner = std::sqrt(1.0 + 4.0 + 9.0);
  const double R20 = g::bounding_radius({1.0, 2.0, 3.0, 20.0, 20.0});
  EXPECT_LT(R20, corner);
  EXPECT_GT(R20, 0.9 * corner);
  const Vec3 obb = g::obb_half_extents({1.0, 2.0, 3.0, 5.0, 4.0});
  EXPECT_EQ(obb.x, 1.0);
  EXPECT_EQ(obb.y, 2.0);
  EXPECT_EQ(obb.z, 3.0);
}

}  // namespace
