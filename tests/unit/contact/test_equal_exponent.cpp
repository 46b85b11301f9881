// The pow-light n1 = n2 kernels (geometry/equal_exponent.hpp, used by the
// narrow phase for blocky shapes) against the general nested-norm kernels
// of support.hpp and inside_outside.hpp, which compute the same closed forms
// another way (nested p-norms, normalised powers via pow). Bound 1e-12
// relative: both are a few dozen floating-point operations on O(1) values.
#include <gtest/gtest.h>
#include <sqdem/geometry/equal_exponent.hpp>

#include <cmath>
#include <cstdio>
#include <random>

namespace sqdem::geometry {
namespace {

TEST(EqualExponentKernels, MatchGeneralSupportAndGauge) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> U(-1.0, 1.0), Ax(0.3, 2.0);
  for (double n : {2.5, 3.0, 4.0, 5.0, 6.0, 7.3, 8.0, 9.0, 12.0, 16.0}) {
    for (int k = 0; k < 500; ++k) {
      SuperQuadric q;
      q.a = Ax(rng);
      q.b = Ax(rng);
      q.c = Ax(rng);
      q.n1 = q.n2 = n;
      Vec3 dir{U(rng), U(rng), U(rng)};
      if (k % 5 == 0) dir.y = 0.0;  // on a coordinate plane: zero components
      const EqualExponentSupport s = equal_exponent_support(q, dir, true);
      const double h = support_function(q, dir);
      const Vec3 x = support_point(q, dir);
      EXPECT_NEAR(s.h, h, 1e-12 * h) << "n " << n;
      EXPECT_LT(norm(s.x - x), 1e-12 * norm(x)) << "n " << n;
      // Tangent-plane Hessian (n-1) diag(D) against the general Hessian of G
      // at the support point, on two tangent directions.
      const ShapeFunction g = scaled_inside_outside_full(q, x);
      const Vec3 nn = normalized(dir);
      const Vec3 t1 = normalized(cross(nn, Vec3{0.3, 0.5, 0.7})), t2 = cross(nn, t1);
      for (const Vec3& t : {t1, t2}) {
        const double general = dot(t, g.hessian * t);
        const double fast = (n - 1.0) * (s.D.x * t.x * t.x + s.D.y * t.y * t.y + s.D.z * t.z * t.z);
        EXPECT_NEAR(fast, general, 1e-10 * (std::fabs(general) + 1e-6)) << "n " << n;
      }
      // Gauge, gradient and Hessian at an arbitrary point.
      const Vec3 p{U(rng) * 3.0, U(rng) * 3.0, U(rng) * 3.0};
      const ShapeFunction fa = equal_exponent_gauge(q, p), fb = scaled_inside_outside_full(q, p);
      EXPECT_NEAR(fa.value, fb.value, 1e-12 * (1.0 + std::fabs(fb.value)));
      EXPECT_LT(norm(fa.gradient - fb.gradient), 1e-12 * norm(fb.gradient));
      // Hess G = (n-1) [diag(...) - grad G grad G^T / G]: the two parts
      // cancel to the result, so round-off is relative to the size of the
      // rank-one part (n-1)|grad G|^2 / G (or of the largest entry).
      double scale = (n - 1.0) * norm2(fb.gradient) / (fb.value + 1.0);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) scale = std::max(scale, std::fabs(fb.hessian(i, j)));
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(fa.hessian(i, j), fb.hessian(i, j), 1e-11 * scale);
    }
  }
}

// The pow-free roots of the n = 4 and n = 8 support points (v^(1/3) and
// v^(1/7), equal_exponent.hpp) against a long-double pow (64-bit mantissa,
// an independent implementation), over 600 binary orders of magnitude, exact
// powers of two and the edge inputs. Bound 4 ulp (8.9e-16): the fit plus one
// Halley step leaves ~(1.8e-6)^3 relative, so only the few roundings of the
// Halley step remain.
TEST(EqualExponentKernels, FittedRootsMatchLongDoublePow) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> E(-300.0, 300.0);
  double worst3 = 0.0, worst7 = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double v = k % 10 == 0 ? std::ldexp(1.0, static_cast<int>(E(rng))) : std::exp2(E(rng));
    const double r3 = static_cast<double>(std::pow(static_cast<long double>(v), 1.0L / 3.0L));
    const double r7 = static_cast<double>(std::pow(static_cast<long double>(v), 1.0L / 7.0L));
    worst3 = std::max(worst3, std::fabs(detail::root3(v) - r3) / r3);
    worst7 = std::max(worst7, std::fabs(detail::root7(v) - r7) / r7);
  }
  EXPECT_LT(worst3, 8.9e-16);
  EXPECT_LT(worst7, 8.9e-16);
  EXPECT_EQ(detail::root3(0.0), 0.0);
  EXPECT_EQ(detail::root7(0.0), 0.0);
  EXPECT_DOUBLE_EQ(detail::root3(27.0), 3.0);
  EXPECT_DOUBLE_EQ(detail::root7(128.0), 2.0);
  // Subnormal and infinite inputs take the pow path.
  EXPECT_NEAR(detail::root7(1e-310), std::pow(1e-310, 1.0 / 7.0), 1e-15 * std::pow(1e-310, 1.0 / 7.0));
  EXPECT_TRUE(std::isinf(detail::root3(HUGE_VAL)));
  std::printf("fitted roots: max relative error vs long-double pow: 1/3 %.1e, 1/7 %.1e\n", worst3, worst7);
}

}  // namespace
}  // namespace sqdem::geometry
