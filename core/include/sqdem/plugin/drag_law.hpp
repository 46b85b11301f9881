#pragma once
// Drag-law plugin interface (category "drag").
//
// Convention (paper eq. 13, DESIGN.md errata): the drag on particle i is
//   f_d = K (u_g - v_p),   K = 1/2 rho_g A_V C_D |u_g - v_p|   [kg/s]
// with A_V = pi d_v^2 / 4 the cross-section of the volume-equivalent sphere
// and C_D the voidage-corrected coefficient. The paper's momentum-exchange
// coefficient is beta = K eps_g (1 - eps_g) / V_p (eq. 13). The particle
// Reynolds number is Re_p = eps_g rho_g d_v |u_g - v_p| / mu_g.
//
// Host-virtual, device-static: compute() is one Kokkos kernel over all
// particles that calls an inline per-particle function; there is no
// virtual call inside the kernel.
#include <Kokkos_Core.hpp>
#include <cmath>
#include <optional>

#include "sqdem/plugin/model.hpp"

namespace sqdem {

struct DragInput {
  Kokkos::View<const double* [3]> relative_velocity;  // u_g - v_p at the particle [m/s]
  Kokkos::View<const double*> voidage;                // eps_g at the particle [-]
  Kokkos::View<const double*> dv;                     // volume-equivalent diameter [m]
  Kokkos::View<const double*> sphericity;             // phi [-]
  Kokkos::View<const double*> crosswise_sphericity;   // phi_perp for the current relative velocity [-]
  double gas_density = 0.0;                           // rho_g [kg/m^3]
  double gas_viscosity = 0.0;                         // mu_g [Pa s]
};

struct DragOutput {
  Kokkos::View<double*> coefficient;  // K [kg/s]
  Kokkos::View<double* [3]> force;    // f_d [N]; left untouched if not allocated
};

// One point of the correlation, dimensionless.
struct DragPoint {
  double cd0 = 0.0;           // single-particle C_D0 (eps_g -> 1), referred to pi d_v^2/4
  std::optional<double> chi;  // Di Felice exponent, if the law has one
  double cd = 0.0;            // voidage-corrected C_D at the given eps_g
};

class DragLaw : public Model {
 public:
  ~DragLaw() override;
  virtual void compute(const DragInput& in, const DragOutput& out) const = 0;
  // The Di Felice exponent chi(Re_p) of eq. 15 for laws that use it.
  virtual std::optional<double> voidage_exponent(double reynolds) const;
  // Evaluates C_D0, chi and C_D at one (Re_p, phi, phi_perp, eps_g) through
  // compute(), so the CLI and tests exercise the same kernel as a run.
  DragPoint evaluate(double reynolds, double sphericity, double crosswise_sphericity, double voidage) const;
};

// |u_g - v_p| of particle i.
KOKKOS_INLINE_FUNCTION double relative_speed(const Kokkos::View<const double* [3]>& rel, int i) {
  return std::sqrt(rel(i, 0) * rel(i, 0) + rel(i, 1) * rel(i, 1) + rel(i, 2) * rel(i, 2));
}

// Stores K of particle i and, if `write_force`, f = K (u_g - v_p).
KOKKOS_INLINE_FUNCTION void store_drag(const DragOutput& out, bool write_force,
                                       const Kokkos::View<const double* [3]>& rel, int i, double k) {
  out.coefficient(i) = k;
  if (write_force)
    for (int c = 0; c < 3; ++c) out.force(i, c) = k * rel(i, c);
}

// beta of the paper's eq. 13-14 from K.
KOKKOS_INLINE_FUNCTION double momentum_exchange_beta(double K, double voidage, double volume) {
  return K * voidage * (1.0 - voidage) / volume;
}

}  // namespace sqdem
