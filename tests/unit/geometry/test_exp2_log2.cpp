// The inline fast_log2 / fast_exp2 of geometry/exp2_log2.hpp (the general
// powers of the mixed-exponent kernels) against long-double log2l / exp2l /
// powl (64-bit mantissa, ~2e-19 relative: an independent reference 1000x
// finer than the bounds). Bounds from the construction (exp2_log2.hpp):
//  - fast_log2: table entry log2 c (0.5 ulp of <= 1, 5.6e-17), polynomial
//    fit (5.4e-17), r's rounding (2 ulp of <= 1/256) and the two final
//    additions (<= 1 ulp of the result): |error| <= 3e-16 + 2.3e-16 |log2 v|;
//  - fast_exp2: table entry (1.1e-16), fit (1.5e-16), the last multiply-add
//    (1.1e-16): relative error <= 4e-16;
//  - v^e = pow_log(v, e) (fused fast_log2_split -> fast_exp2_split for
//    |e| <= 1, else fast_exp2(e fast_log2(v))) over the bases and exponents
//    the kernels use (bases 1e-30..8, exponents 1/(n-1), 1/n, n-2, n1/n2-1,
//    1/n1-1 for n in [2, 20]): the log2 error times |e|, the rounding of
//    y = e log2 v and the exp2 error give relative error <= 6e-16 (1 + |y|);
//  - products of powers v1^c1 v2^c2 (|c1| + |c2| <= 1.5, as the support
//    point's 1/sigma and outer factor) through fast_exp2_split: the same
//    bound with |y| replaced by |c1 log2 v1| + |c2 log2 v2| (the terms'
//    roundings, which a cancelling sum keeps).
// These are ~3x glibc's errors; test_nested_exponent.cpp bounds the kernels
// built on them (1e-13, unchanged).
#include <gtest/gtest.h>
#include <sqdem/geometry/exp2_log2.hpp>
#include <sqdem/geometry/nested_exponent.hpp>  // pow_log

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

namespace sqdem::geometry::detail {
namespace {

TEST(FastExp2Log2, Log2MatchesLongDouble) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> E(-1021.0, 1023.0), M(0.5, 2.0);
  double worst = 0.0;
  for (int k = 0; k < 2000000; ++k) {
    // Whole double range, the neighbourhood of 1 (cancellation of k and
    // log2 c) and every table boundary (mantissas i/128 and just below).
    double v = k % 3 == 0 ? std::exp2(E(rng)) : M(rng);
    if (k % 7 == 0) v = std::nextafter(1.0 + (k / 7 % 256) / 256.0, k % 2 ? 0.0 : 2.0);
    const long double ref = log2l(static_cast<long double>(v));
    const double err = static_cast<double>(fabsl(static_cast<long double>(fast_log2(v)) - ref));
    const double bound = 3e-16 + 2.3e-16 * static_cast<double>(fabsl(ref));
    ASSERT_LE(err, bound) << "v = " << v;
    worst = std::max(worst, err / bound);
  }
  std::printf("fast_log2: worst error %.2f of its bound\n", worst);
  EXPECT_EQ(fast_log2(1.0), 0.0);  // powers of two exactly (1^e = 1 in the kernels)
  EXPECT_EQ(fast_log2(0.25), -2.0);
  EXPECT_EQ(fast_log2(0x1p-1000), -1000.0);
  // Outside the normal range: std::log2's values.
  EXPECT_EQ(fast_log2(0.0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(fast_log2(4e-320), std::log2(4e-320));
  EXPECT_TRUE(std::isnan(fast_log2(-1.0)));
  EXPECT_EQ(fast_log2(std::numeric_limits<double>::infinity()), std::numeric_limits<double>::infinity());
}

TEST(FastExp2Log2, Exp2MatchesLongDouble) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> X(-1021.0, 1023.0), S(-60.0, 3.0);
  double worst = 0.0;
  for (int k = 0; k < 2000000; ++k) {
    double x = k % 2 ? X(rng) : S(rng);
    if (k % 5 == 0) x = std::round(x * 128.0) / 128.0 + (k % 3 - 1) * 1.0 / 256.0;  // reduction edges
    const long double ref = exp2l(static_cast<long double>(x));
    const double rel = static_cast<double>(fabsl(static_cast<long double>(fast_exp2(x)) - ref) / ref);
    ASSERT_LE(rel, 4e-16) << "x = " << x;
    worst = std::max(worst, rel);
  }
  std::printf("fast_exp2: worst relative error %.2e (bound 4e-16)\n", worst);
  EXPECT_EQ(fast_exp2(0.0), 1.0);
  EXPECT_EQ(fast_exp2(-3.0), 0.125);
  EXPECT_EQ(fast_exp2(10.0), 1024.0);
  // |x| >= 1000: std::exp2 (subnormal results, overflow).
  EXPECT_EQ(fast_exp2(-1070.5), std::exp2(-1070.5));
  EXPECT_EQ(fast_exp2(1100.0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(fast_exp2(-std::numeric_limits<double>::infinity()), 0.0);
}

TEST(FastExp2Log2, PowersOfTheKernelsMatchLongDoublePow) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> L(std::log2(1e-30), 3.0), N(2.0, 20.0);
  double worst = 0.0;
  for (int k = 0; k < 1000000; ++k) {
    const double v = std::exp2(L(rng)), n1 = N(rng), n2 = N(rng);
    const double exponents[5] = {1.0 / (n1 - 1.0), 1.0 / n1, n2 - 2.0, n1 / n2 - 1.0, 1.0 / n1 - 1.0};
    const double e = exponents[k % 5];
    const double y = e * fast_log2(v);
    const long double ref = powl(static_cast<long double>(v), static_cast<long double>(e));
    if (ref < 0x1p-1000L) continue;  // near the subnormal range: no relative precision in any double pow
    const double rel = static_cast<double>(fabsl(static_cast<long double>(pow_log(v, e)) - ref) / ref);
    const double bound = 6e-16 * (1.0 + std::fabs(y));
    ASSERT_LE(rel, bound) << "v = " << v << " e = " << e;
    worst = std::max(worst, rel / bound);
  }
  std::printf("pow_log(v, e): worst error %.2f of its bound\n", worst);
}

TEST(FastExp2Log2, ProductsOfPowersThroughTheSplitExponential) {
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> L(std::log2(1e-30), 3.0), C(-1.0, 1.0);
  double worst = 0.0;
  for (int k = 0; k < 1000000; ++k) {
    const double v1 = std::exp2(L(rng)), v2 = std::exp2(L(rng));
    const double c1 = C(rng), c2 = 0.5 * C(rng);  // |c1| + |c2| <= 1.5
    const Log2Split l1 = fast_log2_split(v1), l2 = fast_log2_split(v2);
    const double hi = c1 * l1.hi + c2 * l2.hi, lo = c1 * l1.lo + c2 * l2.lo;
    const long double ref = powl(static_cast<long double>(v1), static_cast<long double>(c1)) *
                            powl(static_cast<long double>(v2), static_cast<long double>(c2));
    const double rel =
        static_cast<double>(fabsl(static_cast<long double>(fast_exp2_split(hi, lo)) - ref) / ref);
    // Each term's rounding counts (the terms may cancel in y): |c1 log2 v1| + |c2 log2 v2|.
    const double bound = 6e-16 * (1.0 + std::fabs(c1 * (l1.hi + l1.lo)) + std::fabs(c2 * (l2.hi + l2.lo)));
    ASSERT_LE(rel, bound) << "v1 = " << v1 << " c1 = " << c1 << " v2 = " << v2 << " c2 = " << c2;
    worst = std::max(worst, rel / bound);
  }
  std::printf("fast_exp2_split products: worst error %.2f of its bound\n", worst);
  EXPECT_EQ(fast_exp2_split(3.0, 0.0), 8.0);
  EXPECT_EQ(fast_exp2_split(-1100.0, 0.0), std::exp2(-1100.0));
}

}  // namespace
}  // namespace sqdem::geometry::detail
