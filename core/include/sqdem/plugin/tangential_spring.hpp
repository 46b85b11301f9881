#pragma once
// Tangential spring history and the Coulomb limit (paper eq. 8).
//
// The spring xi [m] is the accumulated tangential displacement of B relative
// to A at the contact, kept per pair by the core. Each step it is first
// turned onto the current tangent plane (the pair may have rotated): its
// normal component is removed and it is rescaled to its old length, so
// turning a contact never creates or destroys stored elastic energy. Then
// xi += v_t dt and the trial force is F_t = -k_t xi - eta_t v_t.
//
// Coulomb limit |F_t| <= mu |F_n|. When the trial force exceeds it the pair
// slides: F_t = mu |F_n| F_trial/|F_trial|, and the spring is shortened (never
// lengthened), keeping its direction, to k_t |xi| = mu |F_n|. With
// tangential damping the dashpot share is not stored, so the spring length is
// the one a purely elastic contact would keep at the limit.
#include <cmath>

#include "sqdem/plugin/vec3.hpp"

namespace sqdem::contact_laws {

KOKKOS_FORCEINLINE_FUNCTION Vec3 rotate_onto_tangent_plane(const Vec3& spring, const Vec3& normal) {
  const double length2 = norm2(spring);
  if (length2 == 0.0) return spring;
  const Vec3 projected = spring - dot(spring, normal) * normal;
  const double projected2 = norm2(projected);
  // A spring along the normal has no tangential meaning left: drop it.
  if (projected2 <= 1e-24 * length2) return Vec3{0.0, 0.0, 0.0};
  return std::sqrt(length2 / projected2) * projected;
}

struct TangentialForce {
  Vec3 force;   // on B [N]
  Vec3 spring;  // updated history [m]
  bool sliding = false;
};

// `spring` already on the tangent plane and incremented by v_t dt. Results
// through scalar references (evaluate_pair() keeps them in registers; a
// struct result merged from two branches is kept on the stack by GCC, and a
// Vec3 stored as two doubles and reloaded as one 16-byte pair stalls store
// forwarding).
KOKKOS_FORCEINLINE_FUNCTION void coulomb_limit(const Vec3& spring, const Vec3& tangential_velocity,
                                               double stiffness, double damping, double limit, Vec3& force,
                                               Vec3& new_spring, bool& sliding) {
  force = -stiffness * spring - damping * tangential_velocity;
  new_spring = spring;
  sliding = false;
  // Sticking contacts skip the root: |F|^2 below limit^2 (1 - 1e-15), which
  // covers the rounding of both squares, implies norm(force) <= limit, so
  // the decision and the bits are those of the root's comparison.
  const double magnitude2 = norm2(force);
  if (magnitude2 <= (limit * limit) * (1.0 - 1e-15)) return;
  const double magnitude = std::sqrt(magnitude2);
  if (magnitude <= limit) return;
  sliding = true;
  force *= limit / magnitude;
  const double elastic = stiffness * norm(spring);
  if (elastic > limit) new_spring *= limit / elastic;
}

KOKKOS_INLINE_FUNCTION TangentialForce coulomb_limited_force(const Vec3& spring,
                                                             const Vec3& tangential_velocity,
                                                             double stiffness, double damping, double limit) {
  TangentialForce out;
  coulomb_limit(spring, tangential_velocity, stiffness, damping, limit, out.force, out.spring, out.sliding);
  return out;
}

}  // namespace sqdem::contact_laws
