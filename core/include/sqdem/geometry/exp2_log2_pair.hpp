#pragma once
// Two-lane (SSE2, baseline x86-64) forms of exp2_log2.hpp's fast_log2_split /
// fast_exp2_split / fast_exp2 and of the power v^e the mixed-exponent pair
// kernels take (nested_exponent.hpp: RuntimePairPowers). The two bodies of a
// pair are the two lanes. The runtime-exponent kernels are throughput-bound
// (bench/contact/RESULTS.md, ninth pass), and a lane does exactly the scalar
// function's operations in the same order (SSE2 arithmetic is IEEE double,
// no FMA in the baseline, no reassociation without -ffast-math), so a lane's
// result has the scalar call's bits: asserted bit for bit in
// tests/unit/geometry/test_exp2_log2_pair.cpp. The table lookups stay scalar
// (two loads per table, no gather in SSE2).
//
// Preconditions are the scalar functions' fast paths (a normal positive
// argument of the logarithm, |x| < 1000 for the exponential); the callers
// test them for both lanes (log2_args_normal2, exp2_args_in_range2) and take
// the scalar functions for both lanes otherwise (results near the double
// range: rare), so every lane keeps the scalar bits.
//
// Without SSE2 (another architecture, a device compilation pass, or
// SQDEM_NO_PAIR_SIMD defined) SQDEM_PAIR_SIMD is 0 and the kernels keep
// their scalar pair stages (the same results).
#include <sqdem/geometry/exp2_log2.hpp>

#if defined(__SSE2__) && !defined(SQDEM_NO_PAIR_SIMD) && !defined(__CUDA_ARCH__) && \
    !defined(__HIP_DEVICE_COMPILE__)
#define SQDEM_PAIR_SIMD 1
#include <emmintrin.h>

#include <cfloat>
#include <cstdint>

namespace sqdem::geometry::detail {

// (a, b) as lanes 0 and 1, and back.
KOKKOS_FORCEINLINE_FUNCTION __m128d lanes(double a, double b) { return _mm_set_pd(b, a); }
KOKKOS_FORCEINLINE_FUNCTION double lane0(__m128d v) { return _mm_cvtsd_f64(v); }
KOKKOS_FORCEINLINE_FUNCTION double lane1(__m128d v) { return _mm_cvtsd_f64(_mm_unpackhi_pd(v, v)); }
// m ? a : b per lane (m all ones or all zeros per lane).
KOKKOS_FORCEINLINE_FUNCTION __m128d select2(__m128d m, __m128d a, __m128d b) {
  return _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b));
}
KOKKOS_FORCEINLINE_FUNCTION __m128i splat64(std::uint64_t v) {
  return _mm_set1_epi64x(static_cast<long long>(v));
}

// Lanes (all-ones mask) in the fast path of fast_log2_split: v normal and
// positive (fast_log2_split sends 0, subnormals, negatives, infinities and
// NaN, i.e. biased exponent 0 or >= 0x7ff with the sign bit, to std::log2).
// Callers combine these masks (_mm_and_pd) and test them once (all_lanes).
KOKKOS_FORCEINLINE_FUNCTION __m128d log2_args_normal2(__m128d v) {
  return _mm_and_pd(_mm_cmpge_pd(v, _mm_set1_pd(DBL_MIN)), _mm_cmple_pd(v, _mm_set1_pd(DBL_MAX)));
}
// Lanes in the fast path of fast_exp2 / fast_exp2_split: |x| < 1000.
KOKKOS_FORCEINLINE_FUNCTION __m128d exp2_args_in_range2(__m128d x) {
  return _mm_cmplt_pd(_mm_andnot_pd(_mm_set1_pd(-0.0), x), _mm_set1_pd(1000.0));
}
KOKKOS_FORCEINLINE_FUNCTION bool all_lanes(__m128d mask) { return _mm_movemask_pd(mask) == 3; }

struct Log2Split2 {
  __m128d hi, lo;
};

// fast_log2_split on both lanes (exact where log2_args_normal2(v)).
KOKKOS_FORCEINLINE_FUNCTION Log2Split2 fast_log2_split2(__m128d v) {
  const __m128i bits = _mm_castpd_si128(v);
  const __m128i i =
      _mm_srli_epi64(_mm_add_epi64(_mm_and_si128(_mm_srli_epi64(bits, 44), splat64(255)), splat64(1)), 1);
  const __m128i mbits =
      _mm_or_si128(_mm_and_si128(bits, splat64(0x000fffffffffffffULL)), splat64(1023ULL << 52));
  const __m128i cbits = _mm_add_epi64(splat64(1023ULL << 52), _mm_slli_epi64(i, 45));
  const int i0 = _mm_cvtsi128_si32(i), i1 = _mm_cvtsi128_si32(_mm_unpackhi_epi64(i, i));
  const __m128d t0 = _mm_loadu_pd(kLog2Table[i0]), t1 = _mm_loadu_pd(kLog2Table[i1]);
  const __m128d inv_c = _mm_unpacklo_pd(t0, t1), log2c = _mm_unpackhi_pd(t0, t1);
  const __m128d r = _mm_mul_pd(_mm_sub_pd(_mm_castsi128_pd(mbits), _mm_castsi128_pd(cbits)), inv_c);
  const __m128d r2 = _mm_mul_pd(r, r);
  const __m128d q = _mm_add_pd(
      _mm_add_pd(_mm_set1_pd(kLog2Poly[0]), _mm_mul_pd(r, _mm_set1_pd(kLog2Poly[1]))),
      _mm_mul_pd(r2,
                 _mm_add_pd(_mm_add_pd(_mm_set1_pd(kLog2Poly[2]), _mm_mul_pd(r, _mm_set1_pd(kLog2Poly[3]))),
                            _mm_mul_pd(r2, _mm_set1_pd(kLog2Poly[4])))));
  // The exponent k = biased - 1023 as a double, exactly (as the scalar
  // conversion): (2^52 + biased) - (2^52 + 1023), the sign bit being 0.
  const __m128i biased = _mm_srli_epi64(bits, 52);
  const __m128d k = _mm_sub_pd(_mm_castsi128_pd(_mm_or_si128(biased, splat64(0x4330000000000000ULL))),
                               _mm_set1_pd(0x1p52 + 1023.0));
  return {_mm_add_pd(k, log2c), _mm_mul_pd(r, q)};
}

// The polynomial of an exponential lane: fast_exp2_split's degree-5 fit, or
// fast_exp2's degree-3 one with c4 = 0 ((c2 + f c3) + f^2 0 = c2 + f c3
// exactly, so the lane has fast_exp2's bits).
struct Exp2Poly2 {
  __m128d c0, c1, c2, c3, c4;
};
KOKKOS_FORCEINLINE_FUNCTION Exp2Poly2 exp2_wide_poly2() {
  return {_mm_set1_pd(kExp2WidePoly[0]), _mm_set1_pd(kExp2WidePoly[1]), _mm_set1_pd(kExp2WidePoly[2]),
          _mm_set1_pd(kExp2WidePoly[3]), _mm_set1_pd(kExp2WidePoly[4])};
}
// Per lane: the wide fit where `wide`, else fast_exp2's.
KOKKOS_FORCEINLINE_FUNCTION Exp2Poly2 exp2_poly2(__m128d wide) {
  return {select2(wide, _mm_set1_pd(kExp2WidePoly[0]), _mm_set1_pd(kExp2Poly[0])),
          select2(wide, _mm_set1_pd(kExp2WidePoly[1]), _mm_set1_pd(kExp2Poly[1])),
          select2(wide, _mm_set1_pd(kExp2WidePoly[2]), _mm_set1_pd(kExp2Poly[2])),
          select2(wide, _mm_set1_pd(kExp2WidePoly[3]), _mm_set1_pd(kExp2Poly[3])),
          _mm_and_pd(wide, _mm_set1_pd(kExp2WidePoly[4]))};
}

// 2^(hi + lo) on both lanes (exact where exp2_args_in_range2(hi)): fast_exp2_split
// with the wide polynomial, fast_exp2(hi) with lo = 0 and fast_exp2's (the
// added +0 changes at most the sign of a zero f, which the result does not
// see: scale + scale f q = scale either way).
KOKKOS_FORCEINLINE_FUNCTION __m128d fast_exp2_split2(__m128d hi, __m128d lo, const Exp2Poly2& c) {
  const __m128d shift = _mm_set1_pd(6755399441055744.0);  // 1.5 * 2^52
  const __m128d kd = _mm_add_pd(_mm_mul_pd(hi, _mm_set1_pd(128.0)), shift);
  const __m128d f =
      _mm_add_pd(_mm_sub_pd(hi, _mm_mul_pd(_mm_sub_pd(kd, shift), _mm_set1_pd(1.0 / 128.0))), lo);
  const __m128i ki = _mm_sub_epi64(_mm_castpd_si128(kd), splat64(0x4338000000000000ULL));
  const int j0 = _mm_cvtsi128_si32(ki) & 127, j1 = _mm_cvtsi128_si32(_mm_unpackhi_epi64(ki, ki)) & 127;
  const __m128d table = _mm_loadh_pd(_mm_load_sd(&kExp2Table[j0]), &kExp2Table[j1]);
  const __m128d scale =
      _mm_castsi128_pd(_mm_add_epi64(_mm_castpd_si128(table), _mm_slli_epi64(_mm_srli_epi64(ki, 7), 52)));
  const __m128d f2 = _mm_mul_pd(f, f);
  const __m128d p = _mm_mul_pd(
      f, _mm_add_pd(_mm_add_pd(c.c0, _mm_mul_pd(f, c.c1)),
                    _mm_mul_pd(f2, _mm_add_pd(_mm_add_pd(c.c2, _mm_mul_pd(f, c.c3)), _mm_mul_pd(f2, c.c4)))));
  return _mm_add_pd(scale, _mm_mul_pd(scale, p));
}

}  // namespace sqdem::geometry::detail

#else
#define SQDEM_PAIR_SIMD 0
#endif
