#pragma once
// Particle state as structure-of-arrays Kokkos views (DESIGN.md "Kernels and
// data"). Positions, velocities and angular velocities are in the world
// frame; orientation is a unit quaternion [q0, q1, q2, q3] mapping body to
// world (eq. 10). Particles [0, size()) are owned by this rank.
#include <Kokkos_Core.hpp>
#include <cstdint>

#include "sqdem/math/vec3.hpp"

namespace sqdem::dem {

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
    Kokkos::resize(position, n);
    Kokkos::resize(velocity, n);
    Kokkos::resize(angular_velocity, n);
    Kokkos::resize(orientation, n);
    Kokkos::resize(force, n);
    Kokkos::resize(torque, n);
    Kokkos::resize(image, n);
    Kokkos::resize(mass, n);
    Kokkos::resize(inertia, n);
    Kokkos::resize(shape, n);
    Kokkos::resize(material, n);
    Kokkos::resize(colour, n);
    Kokkos::resize(id, n);
  }
};

}  // namespace sqdem::dem
