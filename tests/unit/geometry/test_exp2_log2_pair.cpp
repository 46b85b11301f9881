// The two-lane (SSE2) log2 / exp2 / pow of geometry/exp2_log2_pair.hpp and
// the mixed-exponent pair stages built on them (RuntimePairPowers in
// nested_exponent.hpp). The claim is bit equality with the scalar functions
// lane by lane (the same IEEE operations in the same order, baseline x86-64
// has no FMA to contract them), so the reference is the scalar code, and
// the comparisons are of bit patterns (memcmp: +0 and -0 differ, NaN equals
// itself); the scalar functions are bounded against long double in
// test_exp2_log2.cpp / test_nested_exponent.cpp. As a second, independent
// check the lane powers are also bounded directly against long double powl
// with the scalar bound 6e-16 (1 + |e log2 v|) (test_exp2_log2.cpp).
// Lanes that leave the fast paths (zero, subnormal, infinite or NaN
// arguments, exponentials of |x| >= 1000) must be flagged, never returned
// wrong: a flagged call is recomputed by the scalar code, so every input
// class is drawn and the flagged fraction is required to be small but
// nonzero where such inputs exist.
#include <gtest/gtest.h>
#include <sqdem/geometry/nested_exponent.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#if SQDEM_PAIR_SIMD
namespace sqdem::geometry::detail {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
__m128d all_ones() { return _mm_castsi128_pd(_mm_set1_epi32(-1)); }
bool lane_ok(__m128d mask, int lane) { return (_mm_movemask_pd(mask) >> lane) & 1; }

// A base for the lanes: mostly normal numbers over the whole range and near
// the table boundaries (mantissas i/256), plus the special classes.
double draw_base(std::mt19937_64& rng, int k) {
  std::uniform_real_distribution<double> E(-1021.0, 1023.0), M(0.5, 2.0);
  switch (k % 23) {
    case 0:
      return 0.0;
    case 1:
      return 3e-320;  // subnormal
    case 2:
      return -M(rng);
    case 3:
      return std::numeric_limits<double>::infinity();
    case 4:
      return std::numeric_limits<double>::quiet_NaN();
    case 5:
      return std::nextafter(1.0 + (k / 23 % 256) / 256.0, k % 2 ? 0.0 : 2.0);
    default:
      return k % 3 == 0 ? std::exp2(E(rng)) : M(rng);
  }
}

TEST(PairExp2Log2, LanesHaveTheScalarBits) {
  std::mt19937_64 rng(71);
  std::uniform_real_distribution<double> X(-999.0, 999.0), S(-60.0, 3.0), F(-0.0086, 0.0086);
  long fast = 0;
  for (int k = 0; k < 1000000; ++k) {
    const double v0 = draw_base(rng, k), v1 = draw_base(rng, k + 7);
    const __m128d v = lanes(v0, v1);
    const __m128d normal = log2_args_normal2(v);
    const Log2Split2 l = fast_log2_split2(v);
    for (int lane = 0; lane < 2; ++lane) {
      const double x = lane ? v1 : v0;
      const bool expect_normal = x >= DBL_MIN && x <= DBL_MAX;
      ASSERT_EQ(lane_ok(normal, lane), expect_normal) << "v = " << x;
      if (!expect_normal) continue;
      const Log2Split s = fast_log2_split(x);
      ASSERT_TRUE(same_bits(lane ? lane1(l.hi) : lane0(l.hi), s.hi) &&
                  same_bits(lane ? lane1(l.lo) : lane0(l.lo), s.lo))
          << "v = " << x;
      ++fast;
    }
    // Exponentials: the split form (hi, lo) and fast_exp2 (lo = 0, its own fit), mixed per lane,
    // over the fast range and past it (|x| >= 1000 must be flagged).
    const double h0 = k % 2 ? X(rng) : S(rng), h1 = k % 5 == 0 ? 1000.0 + S(rng) * S(rng) : S(rng);
    const double lo0 = F(rng), lo1 = F(rng);
    const bool wide0 = k % 3 != 0, wide1 = k % 4 != 0;
    const __m128d wide = _mm_castsi128_pd(_mm_set_epi64x(wide1 ? -1 : 0, wide0 ? -1 : 0));
    const __m128d hi = lanes(h0, h1);
    const __m128d lo = _mm_and_pd(wide, lanes(lo0, lo1));
    const __m128d in_range = exp2_args_in_range2(hi);
    const __m128d e = fast_exp2_split2(hi, lo, exp2_poly2(wide));
    for (int lane = 0; lane < 2; ++lane) {
      const double h = lane ? h1 : h0, lw = lane ? lo1 : lo0;
      const bool w = lane ? wide1 : wide0;
      ASSERT_EQ(lane_ok(in_range, lane), std::fabs(h) < 1000.0) << "x = " << h;
      if (!(std::fabs(h) < 1000.0)) continue;
      const double ref = w ? fast_exp2_split(h, lw) : fast_exp2(h);
      ASSERT_TRUE(same_bits(lane ? lane1(e) : lane0(e), ref))
          << "hi = " << h << " lo = " << lw << " wide " << w;
    }
    // The wide polynomial alone, as the support stages take it.
    const __m128d ew = fast_exp2_split2(lanes(h0, S(rng)), lanes(lo0, lo1), exp2_wide_poly2());
    ASSERT_TRUE(same_bits(lane0(ew), fast_exp2_split(h0, lo0)));
  }
  EXPECT_GT(fast, 1500000);  // most lanes take the fast path
  std::printf("fast lanes: %ld of 2000000\n", fast);
}

TEST(PairExp2Log2, PowersHaveTheScalarBitsAndBound) {
  std::mt19937_64 rng(73);
  std::uniform_real_distribution<double> L(std::log2(1e-30), 3.0), N(2.0, 20.0);
  long flagged = 0, lanes_total = 0;
  double worst = 0.0;
  for (int k = 0; k < 1000000; ++k) {
    double v[2], e[2];
    for (int lane = 0; lane < 2; ++lane) {
      const double n1 = N(rng), n2 = N(rng);
      // The kernels' exponents (both sides of |e| = 1 from one lane to the other), 0 and exactly +-1.
      const double exponents[8] = {1.0 / (n1 - 1.0), 1.0 / n1, n2 - 2.0, n1 / n2 - 1.0,
                                   1.0 / n1 - 1.0,   0.0,      1.0,      -1.0};
      e[lane] = exponents[(k + 3 * lane) % 8];
      v[lane] = (k + lane) % 29 < 4 ? draw_base(rng, (k + lane) % 29) : std::exp2(L(rng));
      if ((k + lane) % 31 == 0) v[lane] = 1e-300;  // e log2 v beyond -1000 for e >= 3.4: flagged
    }
    __m128d ok = all_ones(), ok_split = all_ones();
    const __m128d p = pow_log2(lanes(v[0], v[1]), lanes(e[0], e[1]), ok);
    const __m128d ps = pow_log_split2(lanes(v[0], v[1]), lanes(e[0], e[1]), ok_split);
    for (int lane = 0; lane < 2; ++lane) {
      ++lanes_total;
      const double ref = pow_log(v[lane], e[lane]);
      const double got = lane ? lane1(p) : lane0(p);
      if (!lane_ok(ok, lane)) {
        ++flagged;
        // Flagged only outside the fast paths: a special base, or an exponential past +-1000.
        const bool special = v[lane] > 0.0 && !(v[lane] >= DBL_MIN && v[lane] <= DBL_MAX);
        ASSERT_TRUE(special || !(std::fabs(e[lane] * fast_log2(v[lane])) < 999.0))
            << "v = " << v[lane] << " e = " << e[lane];
        continue;
      }
      ASSERT_TRUE(same_bits(got, ref)) << "v = " << v[lane] << " e = " << e[lane];
      if (std::fabs(e[lane]) <= 1.0 && lane_ok(ok_split, lane)) {
        ASSERT_TRUE(same_bits(lane ? lane1(ps) : lane0(ps), ref)) << "v = " << v[lane] << " e = " << e[lane];
      }
      if (std::fabs(e[lane]) > 1.0) {
        ASSERT_FALSE(lane_ok(ok_split, lane));  // the split form refuses
      }
      // Independent reference: long double powl, the scalar bound.
      if (!(v[lane] > 0.0) || !std::isfinite(v[lane])) {
        ASSERT_TRUE(same_bits(got, e[lane] == 0.0 ? 1.0 : 0.0));
        continue;
      }
      const long double pl = powl(static_cast<long double>(v[lane]), static_cast<long double>(e[lane]));
      if (pl < 0x1p-1000L || pl > 0x1p1000L) continue;  // no relative precision near the range ends
      const double rel = static_cast<double>(fabsl(static_cast<long double>(got) - pl) / pl);
      const double bound = 6e-16 * (1.0 + std::fabs(e[lane] * fast_log2(v[lane])));
      ASSERT_LE(rel, bound) << "v = " << v[lane] << " e = " << e[lane];
      worst = std::max(worst, rel / bound);
    }
  }
  std::printf("pow_log2: %ld of %ld lanes flagged, worst error %.2f of the bound\n", flagged, lanes_total,
              worst);
  EXPECT_GT(flagged, 0);                 // the special classes are drawn and flagged
  EXPECT_LT(flagged, lanes_total / 10);  // and only they
}

}  // namespace
}  // namespace sqdem::geometry::detail

namespace sqdem::geometry {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}

// Runtime exponents only (the pair stages' domain), the exponent-2 limits
// and n up to kMaxBlockiness, directions with zero and subnormal components.
SuperQuadric runtime_shape(std::mt19937_64& rng, int k) {
  std::uniform_real_distribution<double> N(2.0, 8.0), Ax(0.3, 2.0);
  SuperQuadric q{Ax(rng), Ax(rng), Ax(rng), N(rng), N(rng)};
  if (k % 7 == 0) q.n1 = 2.0;
  if (k % 11 == 0) q.n2 = 2.0;
  if (k % 13 == 0) q.n2 = 14.0;
  if (q.n1 == q.n2) q.n1 = 2.5;  // mixed exponents
  return q;
}
Vec3 direction(std::mt19937_64& rng, int k) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Vec3 d{U(rng), U(rng), U(rng)};
  if (k % 5 == 0) d.y = 0.0;
  if (k % 9 == 0) d.x = 0.0;
  if (k % 17 == 0) d = {0.0, 0.0, U(rng)};
  if (k % 19 == 0) d.z = 1e-310;   // a subnormal component: the scalar fallback
  if (k % 23 == 0) d.x = -1e-200;  // a power far below 1: tiny but normal
  return d;
}

TEST(RuntimePairPowers, EqualTheScalarStagesBitForBit) {
  std::mt19937_64 rng(79);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  int simd_support = 0, simd_gauge = 0;
  const int n = 40000;
  for (int k = 0; k < n; ++k) {
    const SuperQuadric qa = runtime_shape(rng, k), qb = runtime_shape(rng, k + 1);
    ASSERT_EQ(detail::nested_policy_index(qa), -1);
    const Vec3 na = direction(rng, k), nb = direction(rng, k + 3);
    const double Aa = qa.a * std::fabs(na.x), Ba = qa.b * std::fabs(na.y), Ca = qa.c * std::fabs(na.z);
    const double Ab = qb.a * std::fabs(nb.x), Bb = qb.b * std::fabs(nb.y), Cb = qb.c * std::fabs(nb.z);
    detail::SupportPowers2 w;
    if (detail::RuntimePairPowers::support(detail::lanes(qa.n1, qb.n1), detail::lanes(qa.n2, qb.n2),
                                           detail::lanes(Aa, Ab), detail::lanes(Ba, Bb),
                                           detail::lanes(Ca, Cb), w)) {
      ++simd_support;
      const detail::SupportPowers sa = detail::RuntimePowers::support(qa.n1, qa.n2, Aa, Ba, Ca);
      const detail::SupportPowers sb = detail::RuntimePowers::support(qb.n1, qb.n2, Ab, Bb, Cb);
      for (int lane = 0; lane < 2; ++lane) {
        const detail::SupportPowers& r = lane ? sb : sa;
        const auto at = [lane](__m128d v) { return lane ? detail::lane1(v) : detail::lane0(v); };
        ASSERT_TRUE(same_bits(at(w.tA), r.tA) && same_bits(at(w.tB), r.tB) && same_bits(at(w.tC), r.tC) &&
                    same_bits(at(w.sigma2), r.sigma2) && same_bits(at(w.P), r.P) &&
                    same_bits(at(w.tP), r.tP) && same_bits(at(w.S), r.S) &&
                    same_bits(at(w.inv_sigma), r.inv_sigma) && same_bits(at(w.outer), r.outer))
            << "k " << k << " lane " << lane;
      }
    }
    // End to end: the pair kernel (lanes or fallback) against two single calls.
    const bool curv = k % 2 == 0;
    NestedSupport pa, pb;
    nested_support_pair(qa, na, qb, nb, curv, pa, pb);
    const NestedSupport ra = nested_support(qa, na, curv), rb = nested_support(qb, nb, curv);
    ASSERT_TRUE(same_bits(pa.h, ra.h) && same_bits(pa.x, ra.x) && same_bits(pa.D, ra.D) &&
                same_bits(pa.q, ra.q) && same_bits(pa.alpha, ra.alpha))
        << "k " << k;
    ASSERT_TRUE(same_bits(pb.h, rb.h) && same_bits(pb.x, rb.x) && same_bits(pb.D, rb.D) &&
                same_bits(pb.q, rb.q) && same_bits(pb.alpha, rb.alpha))
        << "k " << k;

    // Gauges at points with zero coordinates, points on an axis, and subnormal coordinates.
    Vec3 xa{U(rng), U(rng), U(rng)}, xb{U(rng), U(rng), U(rng)};
    if (k % 5 == 0) xa.y = 0.0;
    if (k % 7 == 0) xb = {0.0, 0.0, U(rng)};
    if (k % 19 == 0) xa.x = 1e-310;
    if (k % 29 == 0) xb.z = 1e-200;
    if (k % 31 == 0) xa = Vec3{};  // a centroid (the cone point): the scalar path
    const detail::GaugeScaled ca = detail::gauge_scaled(qa, xa), cb = detail::gauge_scaled(qb, xb);
    detail::GaugeScaled2 c2;
    detail::GaugePowers2 g;
    if (detail::gauge_scaled2(qa, xa, qb, xb, c2) &&
        detail::RuntimePairPowers::gauge(detail::lanes(qa.n1, qb.n1), detail::lanes(qa.n2, qb.n2), c2.Xp,
                                         c2.Yp, c2.Zp, g)) {
      ++simd_gauge;
      const detail::GaugePowers sa = detail::RuntimePowers::gauge(qa.n1, qa.n2, ca.Xp, ca.Yp, ca.Zp);
      const detail::GaugePowers sb = detail::RuntimePowers::gauge(qb.n1, qb.n2, cb.Xp, cb.Yp, cb.Zp);
      for (int lane = 0; lane < 2; ++lane) {
        const detail::GaugeScaled& cs = lane ? cb : ca;
        const detail::GaugePowers& r = lane ? sb : sa;
        const auto at = [lane](__m128d v) { return lane ? detail::lane1(v) : detail::lane0(v); };
        ASSERT_TRUE(same_bits(at(c2.ia), cs.ia) && same_bits(at(c2.ib), cs.ib) &&
                    same_bits(at(c2.ic), cs.ic) && same_bits(at(c2.s), cs.s) &&
                    same_bits(at(c2.inv_s), cs.inv_s) && same_bits(at(c2.Xp), cs.Xp) &&
                    same_bits(at(c2.Yp), cs.Yp) && same_bits(at(c2.Zp), cs.Zp))
            << "k " << k << " lane " << lane;
        ASSERT_TRUE(same_bits(at(g.pX), r.pX) && same_bits(at(g.pY), r.pY) && same_bits(at(g.QX), r.QX) &&
                    same_bits(at(g.QY), r.QY) && same_bits(at(g.u), r.u) && same_bits(at(g.w), r.w) &&
                    same_bits(at(g.pZ), r.pZ) && same_bits(at(g.QZ), r.QZ) && same_bits(at(g.phi), r.phi) &&
                    same_bits(at(g.k), r.k) && same_bits(at(g.inv_u), r.inv_u) &&
                    same_bits(at(g.inv_G_scaled), r.inv_G_scaled))
            << "k " << k << " lane " << lane;
      }
    }
    NestedGauge fa, fb;
    nested_gauge_pair(qa, xa, qb, xb, fa, fb);
    const NestedGauge sa = nested_gauge_parts(qa, xa), sb = nested_gauge_parts(qb, xb);
    for (const auto& [f, s] : {std::pair{&fa, &sa}, std::pair{&fb, &sb}})
      ASSERT_TRUE(same_bits(f->G, s->G) && same_bits(f->gradient, s->gradient) && same_bits(f->D, s->D) &&
                  same_bits(f->q, s->q) && same_bits(f->alpha, s->alpha) &&
                  same_bits(f->rank_one, s->rank_one))
          << "k " << k;
  }
  std::printf("lanes taken: support %d, gauge %d of %d pairs\n", simd_support, simd_gauge, n);
  // The lanes carry most pairs; subnormal components (k % 19) and centroids (k % 31) take the fallback.
  EXPECT_GT(simd_support, n * 8 / 10);
  EXPECT_LT(simd_support, n);
  EXPECT_GT(simd_gauge, n * 8 / 10);
  EXPECT_LT(simd_gauge, n);
}

}  // namespace
}  // namespace sqdem::geometry
#else
TEST(PairExp2Log2, NotBuilt) { GTEST_SKIP() << "no SSE2: the pair kernels keep their scalar stages"; }
#endif
