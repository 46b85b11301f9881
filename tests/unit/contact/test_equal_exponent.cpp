// The pow-light n1 = n2 kernels (geometry/equal_exponent.hpp, used by the
// narrow phase for blocky shapes) against the general nested-norm kernels
// of support.hpp and inside_outside.hpp, which compute the same closed forms
// another way (nested p-norms, normalised powers via pow). Bound 1e-12
// relative: both are a few dozen floating-point operations on O(1) values.
#include <gtest/gtest.h>
#include <sqdem/geometry/equal_exponent.hpp>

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

}  // namespace
}  // namespace sqdem::geometry
