// The mixed-exponent kernels of geometry/nested_exponent.hpp (used by the
// narrow phase for n1 != n2; a third of the shapes drawn are the
// fixed-power pairs with both exponents in {2, 3, 4, 8}, the rest general
// exponents through exp2/log2) against two independent references:
//  - support value and point against the nested p-norm dual of support.hpp
//    evaluated in long double (64-bit mantissa, std::pow): bound 1e-13
//    relative, i.e. ~500 ulp for the ~20 roundings of the double kernel,
//    each amplified by at most the exponent (<= 1/(n-1) < 1 here) or by the
//    ratio of the largest to the smallest component of x (support points
//    on a nearly flat face, x_i small): kept generous but far below the
//    1e-9 relative the contact verification asserts;
//  - the tangent-plane Hessian and the gauge, gradient and Hessian against
//    the general inside-outside kernels of inside_outside.hpp (Hessian of
//    f, then the gauge chain rule: a different formula for the same
//    quantity). Bounds as the equal-exponent test: 1e-12 relative for
//    values and gradients, 1e-10 for tangent curvatures (relative to their
//    size plus 1e-6 for the near-zero curvature of flat faces), 1e-11 of
//    the largest part for the Hessian, whose parts cancel.
#include <gtest/gtest.h>
#include <sqdem/geometry/nested_exponent.hpp>

#include <cmath>
#include <cstdio>
#include <random>

namespace sqdem::geometry {
namespace {

struct LongSupport {
  long double h, x[3];
};

// support.hpp's closed form, literally, in long double.
LongSupport long_double_support(const SuperQuadric& q, const Vec3& n) {
  using L = long double;
  const L m1 = L(q.n1) / (L(q.n1) - 1), m2 = L(q.n2) / (L(q.n2) - 1);
  const L A = L(q.a) * std::fabs(L(n.x)), B = L(q.b) * std::fabs(L(n.y)), C = L(q.c) * std::fabs(L(n.z));
  const L P = std::pow(std::pow(A, m2) + std::pow(B, m2), 1 / m2);
  const L h = std::pow(std::pow(P, m1) + std::pow(C, m1), 1 / m1);
  LongSupport r;
  r.h = h;
  const L outer = P > 0 ? std::pow(P / h, m1 - 1) : 0;
  r.x[0] = P > 0 ? L(q.a) * std::pow(A / P, m2 - 1) * outer : 0;
  r.x[1] = P > 0 ? L(q.b) * std::pow(B / P, m2 - 1) * outer : 0;
  r.x[2] = L(q.c) * std::pow(C / h, m1 - 1);
  if (n.x < 0) r.x[0] = -r.x[0];
  if (n.y < 0) r.x[1] = -r.x[1];
  if (n.z < 0) r.x[2] = -r.x[2];
  return r;
}

SuperQuadric random_shape(std::mt19937_64& rng, int k) {
  std::uniform_real_distribution<double> N(2.0, 8.0), Ax(0.3, 2.0);
  SuperQuadric q;
  q.a = Ax(rng);
  q.b = Ax(rng);
  q.c = Ax(rng);
  q.n1 = N(rng);
  q.n2 = N(rng);
  if (k % 7 == 0) q.n1 = 2.0;  // exponent-2 limits (exact powers in the kernels)
  if (k % 11 == 0) q.n2 = 2.0;
  if (k % 13 == 0) q.n2 = 14.0;  // beyond the random range, up to kMaxBlockiness
  if (k % 3 == 0) {              // the fixed-power pairs (both exponents in {2, 3, 4, 8}, n1 != n2)
    constexpr double fixed[4] = {2.0, 3.0, 4.0, 8.0};
    const int i = static_cast<int>(rng() % 4), j = (i + 1 + static_cast<int>(rng() % 3)) % 4;
    q.n1 = fixed[i];
    q.n2 = fixed[j];
  }
  return q;
}

Vec3 random_direction(std::mt19937_64& rng, int k) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Vec3 d{U(rng), U(rng), U(rng)};
  if (k % 5 == 0) d.y = 0.0;  // coordinate planes and axes: zero components
  if (k % 9 == 0) d.x = 0.0;
  if (k % 17 == 0) d = {0.0, 0.0, U(rng)};
  return d;
}

TEST(NestedExponentKernels, SupportMatchesLongDoubleNestedNorm) {
  std::mt19937_64 rng(31);
  double worst_h = 0.0, worst_x = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const SuperQuadric q = random_shape(rng, k);
    const Vec3 n = random_direction(rng, k);
    const NestedSupport s = nested_support(q, n, false);
    const LongSupport ref = long_double_support(q, n);
    const double h = static_cast<double>(ref.h);
    worst_h = std::max(worst_h, std::fabs(s.h - h) / h);
    const Vec3 x{static_cast<double>(ref.x[0]), static_cast<double>(ref.x[1]), static_cast<double>(ref.x[2])};
    worst_x = std::max(worst_x, norm(s.x - x) / norm(x));
    // h = n . x (the support point attains the support value).
    EXPECT_NEAR(dot(n, s.x), s.h, 1e-13 * s.h);
  }
  std::printf("nested support vs long double: h %.2e, x %.2e relative\n", worst_h, worst_x);
  EXPECT_LT(worst_h, 1e-13);
  EXPECT_LT(worst_x, 1e-13);
}

TEST(NestedExponentKernels, TangentCurvatureMatchesGeneralHessian) {
  std::mt19937_64 rng(37);
  for (int k = 0; k < 20000; ++k) {
    const SuperQuadric q = random_shape(rng, k);
    const Vec3 n = random_direction(rng, k);
    if (n.x == 0.0 && n.y == 0.0 && q.n1 == 2.0)
      continue;  // the direction-dependent limit (inside_outside.hpp)
    const NestedSupport s = nested_support(q, n, true);
    const ShapeFunction g = scaled_inside_outside_full(q, s.x);
    const Vec3 nn = normalized(n);
    const Vec3 t1 = normalized(cross(nn, Vec3{0.3, 0.5, 0.7})), t2 = cross(nn, t1);
    for (const Vec3& t : {t1, t2}) {
      const double general = dot(t, g.hessian * t);
      const double qt = dot(s.q, t);
      const double fast = s.D.x * t.x * t.x + s.D.y * t.y * t.y + s.D.z * t.z * t.z + s.alpha * qt * qt;
      EXPECT_NEAR(fast, general, 1e-10 * (std::fabs(general) + 1e-6)) << "n1 " << q.n1 << " n2 " << q.n2;
    }
  }
}

TEST(NestedExponentKernels, GaugeMatchesGeneralInsideOutside) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  for (int k = 0; k < 20000; ++k) {
    const SuperQuadric q = random_shape(rng, k);
    Vec3 p{U(rng), U(rng), U(rng)};
    if (k % 5 == 0) p.y = 0.0;
    if (k % 9 == 0) p.z = 0.0;
    const ShapeFunction fa = nested_gauge(q, p), fb = scaled_inside_outside_full(q, p);
    EXPECT_NEAR(fa.value, fb.value, 1e-12 * (1.0 + std::fabs(fb.value)));
    EXPECT_LE(norm(fa.gradient - fb.gradient), 1e-12 * norm(fb.gradient));
    EXPECT_NEAR(fa.value + 1.0, gauge(q, p), 1e-12 * (1.0 + std::fabs(fb.value)));
    double scale = (q.n1 - 1.0) * norm2(fb.gradient) / (fb.value + 1.0);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) scale = std::max(scale, std::fabs(fb.hessian(i, j)));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(fa.hessian(i, j), fb.hessian(i, j), 1e-11 * scale) << "n1 " << q.n1 << " n2 " << q.n2;
  }
  EXPECT_EQ(nested_gauge_parts(SuperQuadric{1.0, 2.0, 3.0, 3.5, 5.5}, Vec3{}).G, 0.0);
}

// The pair kernels (nested_support_pair, nested_gauge_pair: the two chains
// interleaved) against two single calls: bit-identical by construction (the
// same stages per body), so compared with ==, for pairs of the same policy
// (interleaved: same fixed exponents, or both runtime) and of different
// policies (one after the other); and the pair's support against the long
// double reference with the single kernel's bound (1e-13).
bool same_bits(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

TEST(NestedExponentKernels, PairKernelsEqualSingleCalls) {
  std::mt19937_64 rng(53);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  int interleaved = 0;
  for (int k = 0; k < 20000; ++k) {
    const SuperQuadric qa = random_shape(rng, k);
    SuperQuadric qb = random_shape(rng, k + 1);
    if (k % 4 == 0) qb.n1 = qa.n1, qb.n2 = qa.n2;  // one particle type: the same policy
    interleaved += detail::nested_policy_index(qa) == detail::nested_policy_index(qb);
    const Vec3 na = random_direction(rng, k), nb = random_direction(rng, k + 2);
    const bool curv = k % 2 == 0;
    NestedSupport sa, sb;
    nested_support_pair(qa, na, qb, nb, curv, sa, sb);
    const NestedSupport ra = nested_support(qa, na, curv), rb = nested_support(qb, nb, curv);
    ASSERT_TRUE(sa.h == ra.h && same_bits(sa.x, ra.x) && same_bits(sa.D, ra.D) && same_bits(sa.q, ra.q) &&
                sa.alpha == ra.alpha)
        << "n1 " << qa.n1 << " n2 " << qa.n2;
    ASSERT_TRUE(sb.h == rb.h && same_bits(sb.x, rb.x) && same_bits(sb.D, rb.D) && same_bits(sb.q, rb.q) &&
                sb.alpha == rb.alpha)
        << "n1 " << qb.n1 << " n2 " << qb.n2;
    const LongSupport la = long_double_support(qa, na);
    EXPECT_NEAR(sa.h, static_cast<double>(la.h), 1e-13 * static_cast<double>(la.h));
    Vec3 pa{U(rng), U(rng), U(rng)}, pb{U(rng), U(rng), U(rng)};
    if (k % 5 == 0) pa.y = 0.0;
    if (k % 97 == 0) pb = Vec3{};  // a centroid: the cone point, taken one at a time
    NestedGauge ga, gb;
    nested_gauge_pair(qa, pa, qb, pb, ga, gb);
    const NestedGauge fa = nested_gauge_parts(qa, pa), fb = nested_gauge_parts(qb, pb);
    ASSERT_TRUE(ga.G == fa.G && same_bits(ga.gradient, fa.gradient) && same_bits(ga.D, fa.D) &&
                same_bits(ga.q, fa.q) && ga.alpha == fa.alpha && ga.rank_one == fa.rank_one);
    ASSERT_TRUE(gb.G == fb.G && same_bits(gb.gradient, fb.gradient) && same_bits(gb.D, fb.D) &&
                same_bits(gb.q, fb.q) && gb.alpha == fb.alpha && gb.rank_one == fb.rank_one);
  }
  EXPECT_GT(interleaved, 5000);  // the interleaved path is exercised, not only the sequential one
}

}  // namespace
}  // namespace sqdem::geometry
