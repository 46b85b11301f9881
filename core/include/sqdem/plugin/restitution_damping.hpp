#pragma once
// Damping constants from the coefficient of restitution e.
//
// Linear spring-dashpot whose normal force is never attractive
// (F = max(0, k delta + eta d(delta)/dt)). The textbook ratio
//   zeta = -ln e / sqrt(pi^2 + ln^2 e)
// gives e only if the dashpot may pull the particles together at the end of
// the contact; with the force clipped at zero the contact ends earlier, when
// k delta + eta d(delta)/dt = 0, and the rebound is faster (e = 0.5 gives
// 0.55, e = 0.1 gives 0.25). Schwager & Poeschel (2007), "Coefficient of
// restitution and linear-dashpot model revisited", Granular Matter 9:465,
// derived e(zeta) of the clipped model; with w0 = sqrt(k/m*) and time in
// units of 1/w0 the force vanishes at t*, and e = exp(-zeta t*):
//   zeta < 1: t* = (pi - atan2(2 zeta w, w^2 - zeta^2)) / w,  w = sqrt(1 - zeta^2)
//   zeta = 1: t* = 2
//   zeta > 1: t* = ln((zeta + W)/(zeta - W)) / W,             W = sqrt(zeta^2 - 1)
// We invert that relation, so a free collision reproduces e exactly and the
// force stays repulsive. The force contact lasts t*/w0.
//
// Hertz with the Tsuji et al. (1992, Powder Technol. 71:239) dashpot in the
// LIGGGHTS/EDEM form, eta = -2 sqrt(5/6) beta sqrt(S m*) with S = dF/d(delta),
// behaves like the linear dashpot with zeta = -beta: with
// beta = ln e / sqrt(ln^2 e + pi^2) (LIGGGHTS) an unclipped collision rebounds
// with e, and with the force clipped at zero it rebounds with
// clipped_dashpot_restitution(-beta), as for the linear law. We found this
// numerically (RK4 of the scaled equation, agreement 1e-6 for beta in
// [-2.5, 0]) and tests/verification/contact_laws asserts it; so the same
// inversion gives the Hertz law an exact e too: beta = -zeta(e).
//
// Both laws offer the textbook ratio zeta = -beta = -ln e / sqrt(pi^2 + ln^2 e)
// (schema `damping: textbook`) to reproduce LIGGGHTS/EDEM coefficients.
#include <cmath>

namespace sqdem::contact_laws {

// Force-contact duration t* w0 of the clipped linear dashpot (Schwager & Poeschel 2007).
inline double clipped_dashpot_contact_time(double zeta) {
  if (zeta <= 0.0) return M_PI;
  if (std::abs(zeta - 1.0) < 1e-9) return 2.0;
  if (zeta < 1.0) {
    const double w = std::sqrt(1.0 - zeta * zeta);
    return (M_PI - std::atan2(2.0 * zeta * w, w * w - zeta * zeta)) / w;
  }
  const double big_w = std::sqrt(zeta * zeta - 1.0);
  // zeta - W = 1/(zeta + W) without cancellation.
  return 2.0 * std::log(zeta + big_w) / big_w;
}

inline double clipped_dashpot_restitution(double zeta) {
  return std::exp(-zeta * clipped_dashpot_contact_time(zeta));
}

// Damping ratio zeta with clipped_dashpot_restitution(zeta) = e. e(zeta) falls
// monotonically from 1 (zeta = 0) towards 0 (e ~ 1/(4 zeta^2) for large zeta),
// so bisection is safe; e below 1e-8 is taken as 1e-8 (zeta ~ 5e3).
inline double damping_ratio_for_restitution(double e) {
  if (e >= 1.0) return 0.0;
  const double target = e > 1e-8 ? e : 1e-8;
  double lo = 0.0, hi = 1e5;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (clipped_dashpot_restitution(mid) > target)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

// Textbook ratio -ln e / sqrt(ln^2 e + pi^2) in [0, 1] (= -beta of LIGGGHTS/EDEM):
// exact only if the dashpot may pull at the end of the contact.
inline double textbook_damping_ratio(double e) {
  if (e >= 1.0) return 0.0;
  if (e <= 0.0) return 1.0;
  const double l = std::log(e);
  return -l / std::sqrt(l * l + M_PI * M_PI);
}

}  // namespace sqdem::contact_laws
