#pragma once
// Normal model of the linear spring-dashpot (Cundall & Strack 1979; paper eqs. 7-8).
//
//   F_n = max(0, k_n delta - eta_n v_n),   eta_n = 2 zeta sqrt(m* k_n)
//   k_t = ratio k_n,                        eta_t = 2 zeta sqrt(m* k_t) (or 0)
// zeta from e by the clipped-dashpot relation of Schwager & Poeschel (2007),
// so a free collision rebounds with exactly e (restitution_damping.hpp), or
// (`damping: textbook`) zeta = -ln e / sqrt(pi^2 + ln^2 e), exact only without the clip.
//
// k_n: a direct value, or the secant stiffness of the Hertz curve
// F = (4/3) Y* sqrt(R*) delta^(3/2) at the reference overlap
// delta_ref = reference_overlap * R*:
//   k_n = (4/3) Y* sqrt(R* delta_ref) = (4/3) Y* R* sqrt(reference_overlap),
// i.e. the linear spring gives the Hertz force at delta_ref (Johnson 1985,
// eq. 4.23). Scaling delta_ref with R* keeps the relative overlap the same
// for small and large particles.
#include <cmath>

#include "sqdem/contact_laws/pair_contact_law.hpp"
#include "sqdem/contact_laws/restitution_damping.hpp"

namespace sqdem::contact_laws {

struct LinearSpringDashpotNormal {
  double direct_stiffness = 0.0;    // k_n [N/m]; 0 = from Y* and reference_overlap
  double reference_overlap = 0.01;  // delta_ref / R* [-]
  double tangential_ratio = 2.0 / 7.0;
  bool tangential_damping = true;
  bool textbook_damping = false;

  KOKKOS_INLINE_FUNCTION double stiffness(const PairMaterial& p, double effective_radius) const {
    if (direct_stiffness > 0.0) return direct_stiffness;
    return (4.0 / 3.0) * p.young_eff * effective_radius * std::sqrt(reference_overlap);
  }

  KOKKOS_INLINE_FUNCTION NormalResponse respond(const PairMaterial& p, double overlap,
                                                double effective_radius, double effective_mass) const {
    NormalResponse r;
    const double kn = stiffness(p, effective_radius);
    const double zeta = p.damping;
    r.elastic_force = kn * overlap;
    r.normal_damping = 2.0 * zeta * std::sqrt(effective_mass * kn);
    r.tangential_stiffness = tangential_ratio * kn;
    r.tangential_damping =
        tangential_damping ? 2.0 * zeta * std::sqrt(effective_mass * r.tangential_stiffness) : 0.0;
    return r;
  }

  // PairMaterial::damping holds the damping ratio zeta.
  double damping_constant(double restitution) const {
    return textbook_damping ? textbook_damping_ratio(restitution)
                            : damping_ratio_for_restitution(restitution);
  }

  double tangent_stiffness(const PairMaterial& p, double effective_radius, double /*overlap*/) const {
    return stiffness(p, effective_radius);
  }
};

}  // namespace sqdem::contact_laws
