#pragma once
// Tanh-sinh (double-exponential) quadrature on [0, L], private to geometry.
// The super-quadric surface integrands carry algebraic endpoint
// singularities (cos^(2/n - 1) and the like); tanh-sinh converges
// exponentially for those. The integrand receives the distances to both
// ends, (dl, dr), so that cos/sin near an end are evaluated without the
// cancellation of L - x: sin(dr) instead of cos(x) near x = pi/2.
#include <cmath>

namespace sqdem::geometry::detail {

struct TanhSinhResult {
  double value = 0.0;
  double error_estimate = 0.0;  // |I_level - I_(level-1)|, conservative
  int level = 0;
};

// Nodes x(t) = L/2 (1 + tanh(pi/2 sinh t)), |t| <= t_max. t_max = 5.3 keeps
// the nodes' distance to an end above ~1e-136, so that d^(-0.9) stays
// finite even in products of two such factors, while the integral of
// x^(-0.9) over [0, 1e-136] (~1e-13) is negligible.
template <class F>
TanhSinhResult tanh_sinh(F&& f, double L, double rel_tol, int max_level = 9) {
  constexpr double kHalfPi = 1.57079632679489661923;
  constexpr double kTMax = 5.3;
  auto node_sum = [&](double t) {
    // Contribution of the node pair +-t (t > 0) or the centre (t = 0).
    const double u = kHalfPi * std::sinh(t);
    const double e = std::exp(-2.0 * u);
    const double d_near = L * e / (1.0 + e);  // distance to the nearer end
    const double w = L * kHalfPi * std::cosh(t) * 2.0 * e / ((1.0 + e) * (1.0 + e));  // dx/dt
    if (t == 0.0) return w * f(0.5 * L, 0.5 * L);
    if (d_near <= 0.0 || w == 0.0) return 0.0;
    return w * (f(L - d_near, d_near) + f(d_near, L - d_near));
  };
  TanhSinhResult r;
  double h = 1.0;
  double sum = node_sum(0.0);
  for (int k = 1; h * k <= kTMax; ++k) sum += node_sum(h * k);
  double estimate = h * sum;
  for (int level = 1; level <= max_level; ++level) {
    h *= 0.5;
    for (int k = 1; h * k <= kTMax; k += 2) sum += node_sum(h * k);  // new odd nodes only
    const double next = h * sum;
    r.value = next;
    r.error_estimate = std::fabs(next - estimate);
    r.level = level;
    if (level >= 3 && r.error_estimate <= rel_tol * std::fabs(next)) return r;
    estimate = next;
  }
  return r;
}

}  // namespace sqdem::geometry::detail
