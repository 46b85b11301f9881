#pragma once
// Constant directional torque rolling resistance, model A of Ai, Chen, Rotter
// & Ooi (2011), "Assessment of rolling resistance models in discrete element
// simulations", Powder Technol. 206:269, eq. 2:
//   M_r = -mu_r R* |F_n| omega_rel / |omega_rel|,   omega_rel = omega_B - omega_A,
// the torque on B (A receives -M_r). Zero when mu_r = 0 or omega_rel = 0.
// Known limit of the model (Ai et al. sec. 3.1): it does not bring a rolling
// sphere exactly to rest but makes omega_rel oscillate about zero with an
// amplitude of order |M_r| dt / I.
#include "sqdem/plugin/vec3.hpp"

namespace sqdem::contact_laws {

KOKKOS_INLINE_FUNCTION Vec3 constant_rolling_torque(const Vec3& relative_angular_velocity,
                                                    double rolling_friction, double effective_radius,
                                                    double normal_force) {
  if (rolling_friction <= 0.0) return Vec3{0.0, 0.0, 0.0};  // no root for the usual case
  const double w = norm(relative_angular_velocity);
  if (w == 0.0) return Vec3{0.0, 0.0, 0.0};
  return (-rolling_friction * effective_radius * normal_force / w) * relative_angular_velocity;
}

}  // namespace sqdem::contact_laws
