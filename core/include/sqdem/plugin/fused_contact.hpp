#pragma once
// The fused contact path (ContactLaw::compute_fused): what the core hands a
// law that evaluates geometry -> kinematics -> force in one kernel and adds
// the result to the particles itself, and the pieces such a kernel needs.
//
// Order and expressions are those of the batched path (gather, compute(),
// scatter), so both give the same bits: candidate pairs in order, then
// wall slots (i * num_walls + w) in order; per contact in pair order
//   force(j) += F, force(i) += -F,
//   torque(j) += lever_b x F + M_r, torque(i) += lever_a x (-F) - M_r,
// and per wall contact force(i) += -F, wall_impulse(w) += dt F,
// torque(i) += lever_a x (-F) - M_r; F and M_r are the force and rolling
// torque on B. A slot out of contact has its spring reset to zero.
#include <Kokkos_Core.hpp>
#include <type_traits>

#include "sqdem/plugin/candidate_pair.hpp"
#include "sqdem/plugin/contact_kinematics.hpp"
#include "sqdem/plugin/contact_law.hpp"

namespace sqdem {

struct FusedContactBatch {
  // Candidate pairs [0, num_pairs) of the broad phase (i < j), in order.
  Kokkos::View<const contact::CandidatePair*> pairs;
  int num_pairs = 0;
  contact_laws::ContactBodies bodies;
  contact::PeriodicBox box;  // minimum image of x_j - x_i (sphere pairs)
  // Walls; slot i * num_walls + w is particle i against wall w.
  Kokkos::View<const dem::Wall*> walls;
  int num_walls = 0;
  double time = 0.0;  // [s], decides open orifices (sphere walls)
  // true: every shape is a sphere and the kernel computes the geometry
  // (sphere_pair_geometry, sphere_wall_geometry); false: it reads the narrow
  // phase's results below (entries out of contact: only in_contact is valid).
  bool spheres = false;
  Kokkos::View<const contact::ContactGeometry*> pair_geometry;  // per candidate pair
  Kokkos::View<const contact::ContactGeometry*> wall_geometry;  // per wall slot
  // Tangential spring history [m], read and updated.
  Kokkos::View<Vec3*> pair_spring;  // per candidate pair
  Kokkos::View<Vec3*> wall_spring;  // per wall slot
  // Accumulated (added to what they hold).
  Kokkos::View<Vec3*> force;         // per particle [N]
  Kokkos::View<Vec3*> torque;        // per particle [N m]
  Kokkos::View<Vec3*> wall_impulse;  // per wall: dt times the force the particles exert on it [N s]
  // Per particle: whether its wall contacts add to wall_impulse (a rank's
  // own particles, not its ghost copies); empty: every particle's do.
  Kokkos::View<const bool*> counted;
  double dt = 0.0;  // DEM step [s]
};

namespace contact_laws {

// Adds v to a per-particle (or per-wall) sum from a kernel over contacts.
// Other contacts of the same particle may run concurrently on a threaded or
// GPU backend, so the add is atomic there. Kokkos 3.4 with GNU atomics
// implements a double atomic_add as a compare-and-swap loop on a volatile
// (a locked instruction per component, ~12 per pair contact); the Serial
// backend runs one work item at a time on one thread, so a plain add is
// correct there and gives the same sum (the same IEEE addition).
template <class ExecutionSpace>
KOKKOS_FORCEINLINE_FUNCTION void accumulate(Vec3& target, const Vec3& v) {
#ifdef KOKKOS_ENABLE_SERIAL
  constexpr bool one_thread = std::is_same_v<ExecutionSpace, Kokkos::Serial>;
#else
  constexpr bool one_thread = false;
#endif
  if constexpr (one_thread) {
    target.x += v.x;
    target.y += v.y;
    target.z += v.z;
  } else {
    Kokkos::atomic_add(&target.x, v.x);
    Kokkos::atomic_add(&target.y, v.y);
    Kokkos::atomic_add(&target.z, v.z);
  }
}

// Reduction value of a fused kernel: contacts found and the first slot
// whose contact is invalid (INT_MAX if none).
struct FusedTally {
  int contacts = 0;
  int first_bad = 2147483647;
};

}  // namespace contact_laws
}  // namespace sqdem
