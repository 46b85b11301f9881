#pragma once
// Particle state as structure-of-arrays Kokkos views (DESIGN.md "Kernels and
// data"). Positions, velocities and angular velocities are in the world
// frame; orientation is a unit quaternion [q0, q1, q2, q3] mapping body to
// world (eq. 10). Particles [0, size()) are owned by this rank.
#include <Kokkos_Core.hpp>
#include <cstdint>

#include "sqdem/math/vec3.hpp"

namespace sqdem::dem {

struct ParticleFieldInfo {
  const char* name;           // checkpoint dataset /particles/<name>; migration key
  const char* snapshot_name;  // snapshot dataset name, or nullptr: not in snapshots
  // Written by a DEM step (DemSolver::step); the others change only where
  // particles are made, deleted or renumbered. The ghost refresh between MPI
  // ranks sends these alone.
  bool stepped;
};

// Calls f(info, view_of_state...) for every field, with that field's view
// of each state given (const or not; two states: copies between them), in
// the order checkpoints write them. The one list of the per-particle fields
// (issue 16): resize(), checkpoints (io/checkpoint.cpp), snapshots
// (io/particle_snapshots.cpp) and the exchange of particles between MPI
// ranks (parallel/particle_exchange.cpp) iterate it, so a field added to
// ParticleState and here is carried by all of them. Row access:
// particle_fields.hpp.
template <class F, class... States>
void for_each_particle_field(F&& f, States&... state) {
  f(ParticleFieldInfo{"position", "position", true}, state.position...);
  f(ParticleFieldInfo{"velocity", "velocity", true}, state.velocity...);
  f(ParticleFieldInfo{"angular_velocity", "angular_velocity", true}, state.angular_velocity...);
  f(ParticleFieldInfo{"force", nullptr, true}, state.force...);
  f(ParticleFieldInfo{"torque", nullptr, true}, state.torque...);
  f(ParticleFieldInfo{"inertia", nullptr, false}, state.inertia...);
  f(ParticleFieldInfo{"orientation", "quaternion", true}, state.orientation...);
  f(ParticleFieldInfo{"image", "image", true}, state.image...);
  f(ParticleFieldInfo{"mass", nullptr, false}, state.mass...);
  f(ParticleFieldInfo{"shape", "shape", false}, state.shape...);
  f(ParticleFieldInfo{"material", nullptr, false}, state.material...);
  f(ParticleFieldInfo{"colour", "colour", false}, state.colour...);
  f(ParticleFieldInfo{"id", "id", false}, state.id...);
}

struct ParticleState {
  Kokkos::View<Vec3*> position;          // centroid [m]
  Kokkos::View<Vec3*> velocity;          // [m/s]
  Kokkos::View<Vec3*> angular_velocity;  // world frame [rad/s]
  Kokkos::View<Quat*> orientation;       // unit quaternion, body -> world
  Kokkos::View<Vec3*> force;             // accumulated this step [N]
  Kokkos::View<Vec3*> torque;            // world frame [N m]
  Kokkos::View<int* [3]> image;          // periodic images crossed (unwrapped x = x + image * L)
  Kokkos::View<double*> mass;            // [kg]
  Kokkos::View<Vec3*> inertia;           // principal moments about body x, y, z [kg m^2]
  Kokkos::View<int*> shape;              // index into the shape table
  Kokkos::View<int*> material;           // index into the material table
  Kokkos::View<int*> colour;             // label for mixing analysis (0, 1, ...)
  Kokkos::View<std::int64_t*> id;        // global id, unique over ranks and time

  ParticleState() = default;
  explicit ParticleState(std::size_t n) { resize(n); }
  std::size_t size() const { return id.extent(0); }
  // Keeps the first min(n, size()) particles; new entries are zero.
  void resize(std::size_t n) {
    for_each_particle_field([n](const ParticleFieldInfo&, auto& view) { Kokkos::resize(view, n); }, *this);
  }
};

}  // namespace sqdem::dem
