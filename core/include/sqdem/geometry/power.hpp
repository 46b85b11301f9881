#pragma once
// Power helpers shared by the super-quadric kernels. The exponent-2 and
// exponent-1 cases are exact multiplications (ellipsoids never call pow),
// and the nested norms are evaluated max-normalised so that exponents up to
// ~20 neither overflow nor underflow.
#include <Kokkos_Core.hpp>
#include <cmath>

namespace sqdem::geometry::detail {

// v^e for v >= 0, exact and pow-free for e in {0, 1, 2}; 0^0 = 1.
KOKKOS_INLINE_FUNCTION double pow_nonneg(double v, double e) {
  if (e == 2.0) return v * v;
  if (e == 1.0) return v;
  if (e == 0.0) return 1.0;
  return std::pow(v, e);
}

// sign(v) |v|^e (the "signed power" of super-quadric parametrisations).
KOKKOS_INLINE_FUNCTION double signed_pow(double v, double e) {
  const double m = pow_nonneg(std::fabs(v), e);
  return v < 0.0 ? -m : m;
}

// (u^p + v^p)^(1/p) for u, v >= 0 and p >= 1; p = +inf gives max(u, v).
KOKKOS_INLINE_FUNCTION double pnorm2(double u, double v, double p) {
  const double hi = u > v ? u : v;
  const double lo = u > v ? v : u;
  if (hi == 0.0) return 0.0;
  if (std::isinf(p)) return hi;
  if (p == 2.0) return hi * std::sqrt(1.0 + (lo / hi) * (lo / hi));
  if (p == 1.0) return hi + lo;
  return hi * std::pow(1.0 + std::pow(lo / hi, p), 1.0 / p);
}

// Hoelder conjugate n/(n-1) of an exponent n > 1.
KOKKOS_INLINE_FUNCTION double conjugate_exponent(double n) { return n == 2.0 ? 2.0 : n / (n - 1.0); }

}  // namespace sqdem::geometry::detail
