// Hertz-Mindlin (no-slip) contact with the Tsuji et al. (1992) dashpot,
// paper eqs. 7-9. Formulas and references: sqdem/contact_laws/hertz_mindlin.hpp.
#include "sqdem/contact_laws/hertz_mindlin.hpp"

#include "sqdem/registry.hpp"

namespace {

using sqdem::contact_laws::HertzMindlinNormal;

class HertzMindlin : public sqdem::contact_laws::PairContactLaw<HertzMindlinNormal> {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s("hertz-mindlin",
                    "Hertz normal force (4/3) Y* sqrt(R*) delta^1.5 and Mindlin tangential stiffness "
                    "8 G* sqrt(R* delta) with a Coulomb limit (paper eqs. 7-9); Tsuji (1992) damping in the "
                    "LIGGGHTS/EDEM form with beta giving exactly e; normal force never attractive; "
                    "constant-torque rolling resistance (Ai et al. 2011, model A) when mu_r > 0");
    s.boolean("tangential_damping", true,
              "tangential dashpot eta_t = -2 sqrt(5/6) beta sqrt(8 G* sqrt(R* delta) m*) (false: none)");
    s.choice("damping", "exact", {"exact", "textbook"},
             "beta from e: exact (clipped-dashpot inversion, rebound e) or textbook LIGGGHTS "
             "ln e / sqrt(ln^2 e + pi^2) (with the clipped force the rebound is faster than e)");
    s.choice("pair_mixing", "geometric", {"geometric", "mean", "min"},
             "rule combining e, mu, mu_r of two materials (geometric: sqrt(a b), as LAMMPS granular)");
    return s;
  }

  explicit HertzMindlin(const sqdem::Params& p)
      : PairContactLaw(HertzMindlinNormal{p.boolean("tangential_damping"), p.string("damping") == "textbook"},
                       sqdem::contact_laws::pair_mixing_from_string(p.string("pair_mixing"))) {}
};

}  // namespace

SQDEM_PLUGIN(contact, "hertz-mindlin", HertzMindlin)
