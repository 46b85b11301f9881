// equal_exponent_support_pair (two n1 = n2 support points with their chains
// interleaved, geometry/equal_exponent.hpp) against two single
// equal_exponent_support calls: the same operations per body by
// construction, so compared bit for bit (==), for n = 4 and n = 8 pairs
// (interleaved), mixed n = 4 / n = 8 and other exponents (one after the
// other), directions with zero components (coordinate planes, axes) and the
// zero direction; and each pair result against the nested p-norm dual of
// support.hpp (support_function / support_point, std::pow) within 1e-13
// relative, the bound of the single kernel's test (test_equal_exponent.cpp).
#include <gtest/gtest.h>
#include <sqdem/geometry/equal_exponent.hpp>
#include <sqdem/geometry/support.hpp>

#include <cmath>
#include <random>

namespace sqdem::geometry {
namespace {

bool same_bits(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

SuperQuadric shape(std::mt19937_64& rng, int k) {
  std::uniform_real_distribution<double> Ax(0.3, 2.0);
  constexpr double exponents[5] = {4.0, 8.0, 4.0, 8.0, 6.0};  // mostly the compile-time kernels
  SuperQuadric q;
  q.a = Ax(rng);
  q.b = Ax(rng);
  q.c = Ax(rng);
  q.n1 = q.n2 = exponents[(k + static_cast<int>(rng() % 2)) % 5];
  return q;
}

Vec3 direction(std::mt19937_64& rng, int k) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Vec3 d{U(rng), U(rng), U(rng)};
  if (k % 5 == 0) d.y = 0.0;
  if (k % 9 == 0) d.x = 0.0;
  if (k % 17 == 0) d = {0.0, 0.0, U(rng)};
  if (k % 101 == 0) d = Vec3{};  // zero direction: h = 0, point 0 (single kernel's convention)
  return d;
}

TEST(EqualExponentSupportPair, EqualsTwoSingleCallsBitForBit) {
  std::mt19937_64 rng(61);
  int interleaved = 0;
  for (int k = 0; k < 40000; ++k) {
    const SuperQuadric qa = shape(rng, k), qb = shape(rng, k + 1);
    interleaved += qa.n1 == qb.n1 && (qa.n1 == 4.0 || qa.n1 == 8.0);
    const Vec3 na = direction(rng, k), nb = direction(rng, k + 3);
    const bool curv = k % 3 != 0;
    EqualExponentSupport pa, pb;
    equal_exponent_support_pair(qa, na, qb, nb, curv, pa, pb);
    const EqualExponentSupport sa = equal_exponent_support(qa, na, curv),
                               sb = equal_exponent_support(qb, nb, curv);
    ASSERT_TRUE(pa.h == sa.h && same_bits(pa.x, sa.x) && same_bits(pa.D, sa.D))
        << "k " << k << " n " << qa.n1;
    ASSERT_TRUE(pb.h == sb.h && same_bits(pb.x, sb.x) && same_bits(pb.D, sb.D))
        << "k " << k << " n " << qb.n1;
    const double ref_h = support_function(qa, na);
    EXPECT_NEAR(pa.h, ref_h, 1e-13 * ref_h) << "k " << k;
    const Vec3 ref_x = support_point(qa, na);
    EXPECT_LE(norm(pa.x - ref_x), 1e-13 * (norm(ref_x) + 1e-300)) << "k " << k;
  }
  EXPECT_GT(interleaved, 10000);  // the interleaved kernels are exercised, not only the fallback
}

}  // namespace
}  // namespace sqdem::geometry
