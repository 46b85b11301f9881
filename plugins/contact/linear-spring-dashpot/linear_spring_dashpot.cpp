// Linear spring-dashpot contact (Cundall & Strack 1979), paper eqs. 7-9.
// Formulas and references: sqdem/contact_laws/linear_spring_dashpot.hpp.
#include "sqdem/contact_laws/linear_spring_dashpot.hpp"

#include "sqdem/registry.hpp"

namespace {

using sqdem::contact_laws::LinearSpringDashpotNormal;

class LinearSpringDashpot : public sqdem::contact_laws::PairContactLaw<LinearSpringDashpotNormal> {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s(
        "linear-spring-dashpot",
        "Linear spring-dashpot with a Coulomb-limited tangential spring (paper eqs. 7-9); damping "
        "from e so that a free collision rebounds with exactly e; normal force never attractive; "
        "constant-torque rolling resistance (Ai et al. 2011, model A) when mu_r > 0");
    s.real("normal_stiffness", 0.0, "N/m",
           "k_n; 0 derives it from Young's modulus as the Hertz secant stiffness at reference_overlap")
        .at_least(0.0);
    s.real("reference_overlap", 0.01, "-",
           "delta_ref / R* at which k_n = (4/3) Y* sqrt(R* delta_ref) matches the Hertz force")
        .greater_than(0.0)
        .at_most(0.5);
    s.real("tangential_stiffness_ratio", 2.0 / 7.0, "-",
           "k_t / k_n (2/7 makes normal and tangential periods of a solid sphere equal)")
        .greater_than(0.0)
        .at_most(2.0);
    s.boolean("tangential_damping", true, "tangential dashpot eta_t = 2 zeta sqrt(m* k_t) (false: none)");
    s.choice("damping", "exact", {"exact", "textbook"},
             "zeta from e: exact (Schwager-Poeschel 2007, rebound e with the clipped force) or textbook "
             "-ln e / sqrt(pi^2 + ln^2 e) (rebound faster than e)");
    s.choice("pair_mixing", "geometric", {"geometric", "mean", "min"},
             "rule combining e, mu, mu_r of two materials (geometric: sqrt(a b), as LAMMPS granular)");
    return s;
  }

  explicit LinearSpringDashpot(const sqdem::Params& p)
      : PairContactLaw(
            LinearSpringDashpotNormal{p.real("normal_stiffness"), p.real("reference_overlap"),
                                      p.real("tangential_stiffness_ratio"), p.boolean("tangential_damping"),
                                      p.string("damping") == "textbook"},
            sqdem::contact_laws::pair_mixing_from_string(p.string("pair_mixing"))) {}
};

}  // namespace

SQDEM_PLUGIN(contact, "linear-spring-dashpot", LinearSpringDashpot)
