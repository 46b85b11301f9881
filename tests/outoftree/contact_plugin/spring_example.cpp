// A linear spring with a constant stiffness k_n (a deck parameter, not
// derived from the materials) and a dashpot that gives a free collision the
// materials' restitution e. Everything else (tangential spring with the
// Coulomb limit, rolling resistance, the fused kernels) comes from
// PairContactLaw. At rest under gravity a particle of mass m on a floor
// sinks by delta = m g / k_n: the reference the out-of-tree test checks.
#include <sqdem/plugin/pair_contact_law.hpp>
#include <sqdem/plugin/registration.hpp>
#include <sqdem/plugin/restitution_damping.hpp>

#include <cmath>

namespace {

using sqdem::contact_laws::NormalResponse;
using sqdem::contact_laws::PairMaterial;

// The normal model: a small copyable struct evaluated inside the kernels.
struct ConstantSpring {
  double stiffness = 0.0;       // k_n [N/m]
  double tangential_ratio = 0;  // k_t / k_n [-]

  KOKKOS_INLINE_FUNCTION NormalResponse respond(const PairMaterial& p, double overlap, double /*radius*/,
                                                double effective_mass) const {
    NormalResponse r;
    r.elastic_force = stiffness * overlap;
    r.normal_damping = 2.0 * p.damping * std::sqrt(effective_mass * stiffness);
    r.tangential_stiffness = tangential_ratio * stiffness;
    r.tangential_damping = 2.0 * p.damping * std::sqrt(effective_mass * r.tangential_stiffness);
    return r;
  }
  // Host: the damping ratio zeta for a restitution e, stored in PairMaterial::damping.
  double damping_constant(double restitution) const {
    return sqdem::contact_laws::damping_ratio_for_restitution(restitution);
  }
  // Host: the stiffness the time-step check uses [N/m].
  double tangent_stiffness(const PairMaterial&, double /*radius*/, double /*overlap*/) const {
    return stiffness;
  }
};

class SpringExample : public sqdem::contact_laws::PairContactLaw<ConstantSpring> {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s("spring-example", "linear spring of constant stiffness with a restitution dashpot");
    s.real("stiffness", std::nullopt, "N/m", "normal stiffness k_n").greater_than(0.0);  // required
    s.real("tangential_ratio", 2.0 / 7.0, "-", "k_t / k_n").greater_than(0.0).at_most(2.0);
    s.choice("pair_mixing", "geometric", {"geometric", "mean", "min"},
             "how e, mu, mu_r of two materials combine");
    return s;
  }
  explicit SpringExample(const sqdem::Params& p)
      : PairContactLaw(ConstantSpring{p.real("stiffness"), p.real("tangential_ratio")},
                       sqdem::contact_laws::pair_mixing_from_string(p.string("pair_mixing"))) {}
};

}  // namespace

SQDEM_PLUGIN(contact, "spring-example", SpringExample)
