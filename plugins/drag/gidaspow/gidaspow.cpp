// Gidaspow (1994), "Multiphase Flow and Fluidization": Ergun (1952) in dense
// regions, Wen & Yu (1966) in dilute ones, switching at eps_g = 0.8.
//   eps_g <  0.8: beta = 150 (1-eps)^2 mu / (eps d^2) + 1.75 (1-eps) rho w / d
//   eps_g >= 0.8: beta = 3/4 C_D eps (1-eps) rho w / d * eps^-2.65,
//                 C_D = 24/Re (1 + 0.15 Re^0.687) for Re < 1000, else 0.44
// with Re = eps rho d w / mu and beta the two-fluid coefficient per unit
// volume, so the force on one particle is f = beta V_p / (1 - eps) (u_g - v_p).
// The published switch is a step (discontinuous); `switching: huilin` uses
// the smooth arctan blend of Huilin & Gidaspow (2003) instead.
#include <cmath>

#include "sqdem/drag/drag_law.hpp"
#include "sqdem/registry.hpp"

namespace {

struct GidaspowK {
  double switch_voidage;
  bool smooth;
  bool surface_volume_diameter;

  // K = beta V / (1-eps), written without dividing by (1-eps) so that the
  // dilute limit eps -> 1 stays finite.
  KOKKOS_INLINE_FUNCTION double operator()(double eps, double rho, double mu, double dv, double phi,
                                           double w) const {
    const double volume = M_PI * dv * dv * dv / 6.0;
    const double d = surface_volume_diameter ? phi * dv : dv;
    const double ergun = volume * (150.0 * (1.0 - eps) * mu / (eps * d * d) + 1.75 * rho * w / d);
    const double re = eps * rho * d * w / mu;
    // C_D * Re, finite at Re = 0.
    const double cd_re = re < 1000.0 ? 24.0 * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44 * re;
    // 3/4 C_D eps rho w / d eps^-2.65 * V, with C_D w = (C_D Re) mu / (eps rho d).
    const double wen_yu = volume * 0.75 * cd_re * mu / (d * d) * std::pow(eps, -2.65);
    if (!smooth) return eps < switch_voidage ? ergun : wen_yu;
    const double solids = 1.0 - eps, switch_solids = 1.0 - switch_voidage;
    const double blend = std::atan(150.0 * 1.75 * (solids - switch_solids)) / M_PI + 0.5;  // 1 when dense
    return blend * ergun + (1.0 - blend) * wen_yu;
  }
};

class GidaspowDrag : public sqdem::DragLaw {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s("gidaspow",
                    "Gidaspow (1994): Ergun below the switch voidage, Wen-Yu above; shape enters only "
                    "through the diameter option");
    s.real("switch_voidage", 0.8, "-", "gas voidage at which Ergun hands over to Wen-Yu").range(0.3, 0.99);
    s.choice(
        "switching", "step", {"step", "huilin"},
        "step: the published discontinuous switch; huilin: the arctan blend of Huilin & Gidaspow (2003)");
    s.choice("diameter", "volume-equivalent", {"volume-equivalent", "surface-volume"},
             "diameter in the correlation: volume-equivalent d_v (shape ignored), or surface-volume phi d_v "
             "(Ergun with sphericity in the dense branch)");
    return s;
  }
  explicit GidaspowDrag(const sqdem::Params& p)
      : law_{p.real("switch_voidage"), p.string("switching") == "huilin",
             p.string("diameter") == "surface-volume"} {}

  void compute(const sqdem::DragInput& in, const sqdem::DragOutput& out) const override {
    const GidaspowK law = law_;
    const double rho = in.gas_density, mu = in.gas_viscosity;
    const auto rel = in.relative_velocity;
    const auto eps = in.voidage;
    const auto dv = in.dv;
    const auto phi = in.sphericity;
    const sqdem::DragOutput result = out;
    const bool write_force = out.force.extent(0) == out.coefficient.extent(0);
    Kokkos::parallel_for(
        "sqdem::GidaspowDrag", Kokkos::RangePolicy<>(0, out.coefficient.extent(0)),
        KOKKOS_LAMBDA(const int i) {
          sqdem::store_drag(result, write_force, rel, i,
                            law(eps(i), rho, mu, dv(i), phi(i), sqdem::relative_speed(rel, i)));
        });
  }

 private:
  GidaspowK law_;
};

}  // namespace

SQDEM_PLUGIN(drag, "gidaspow", GidaspowDrag)
