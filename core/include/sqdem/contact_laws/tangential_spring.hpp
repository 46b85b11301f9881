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
#include "sqdem/math/vec3.hpp"

namespace sqdem::contact_laws {

KOKKOS_INLINE_FUNCTION Vec3 rotate_onto_tangent_plane(const Vec3& spring, const Vec3& normal) {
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

// `spring` already on the tangent plane and incremented by v_t dt.
KOKKOS_INLINE_FUNCTION TangentialForce coulomb_limited_force(const Vec3& spring,
                                                             const Vec3& tangential_velocity,
                                                             double stiffness, double damping, double limit) {
  TangentialForce out;
  out.spring = spring;
  out.force = -stiffness * spring - damping * tangential_velocity;
  const double magnitude = norm(out.force);
  if (magnitude <= limit) return out;
  out.sliding = true;
  out.force *= limit / magnitude;
  const double elastic = stiffness * norm(spring);
  if (elastic > limit) out.spring *= limit / elastic;
  return out;
}

}  // namespace sqdem::contact_laws
