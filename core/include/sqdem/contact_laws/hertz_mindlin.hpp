#pragma once
// Normal model of Hertz-Mindlin (no-slip) with the Tsuji et al. (1992)
// dashpot in the LIGGGHTS/EDEM form (restitution_damping.hpp):
//   a = sqrt(R* delta)
//   F_n = max(0, (4/3) Y* a delta - eta_n v_n),  S_n = 2 Y* a = dF/d(delta)
//   k_t = S_t = 8 G* a                              (Mindlin 1949)
//   eta_n = -2 sqrt(5/6) beta sqrt(S_n m*),  eta_t = -2 sqrt(5/6) beta sqrt(S_t m*) (or 0)
//   beta = -zeta(e), zeta the damping ratio of the clipped linear dashpot
//          (default): the Tsuji form rebounds like that dashpot, so a free
//          collision gives exactly e (restitution_damping.hpp), or
//   beta = ln e / sqrt(ln^2 e + pi^2) (`damping: textbook`, LIGGGHTS/EDEM): exact
//          only if the force may turn attractive; clipped, 0.5 rebounds at 0.55.
#include <cmath>

#include "sqdem/contact_laws/pair_contact_law.hpp"
#include "sqdem/contact_laws/restitution_damping.hpp"

namespace sqdem::contact_laws {

struct HertzMindlinNormal {
  bool tangential_damping = true;
  bool textbook_damping = false;

  KOKKOS_INLINE_FUNCTION NormalResponse respond(const PairMaterial& p, double overlap,
                                                double effective_radius, double effective_mass) const {
    NormalResponse r;
    const double a = std::sqrt(effective_radius * overlap);
    const double sn = 2.0 * p.young_eff * a;
    const double st = 8.0 * p.shear_eff * a;
    const double beta = p.damping;
    const double factor = -2.0 * std::sqrt(5.0 / 6.0) * beta;
    r.elastic_force = (4.0 / 3.0) * p.young_eff * a * overlap;
    r.normal_damping = factor * std::sqrt(sn * effective_mass);
    r.tangential_stiffness = st;
    r.tangential_damping = tangential_damping ? factor * std::sqrt(st * effective_mass) : 0.0;
    return r;
  }

  // PairMaterial::damping holds beta (<= 0).
  double damping_constant(double restitution) const {
    return textbook_damping ? -textbook_damping_ratio(restitution)
                            : -damping_ratio_for_restitution(restitution);
  }

  // dF_n/d(delta) = 2 Y* sqrt(R* delta).
  double tangent_stiffness(const PairMaterial& p, double effective_radius, double overlap) const {
    return 2.0 * p.young_eff * std::sqrt(effective_radius * (overlap > 0.0 ? overlap : 0.0));
  }
};

}  // namespace sqdem::contact_laws
