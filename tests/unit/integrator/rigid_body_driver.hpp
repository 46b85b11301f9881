#pragma once
// Test driver for the integrator: a ParticleState filled from plain host
// structs and a DEM-like loop that recomputes forces and torques between the
// two half steps (the order the DEM loop uses). Shared by the unit tests,
// tests/verification/rigid_body and bench/integrator.
#include <sqdem/dem/integrator.hpp>

#include <Kokkos_Core.hpp>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

namespace sqdem::test {

struct Body {
  Vec3 x, v, omega;  // world frame
  Quat q;
  double mass = 1.0;
  Vec3 inertia{1.0, 1.0, 1.0};
  Vec3 force, torque;  // world frame, excluding gravity
};

inline dem::ParticleState make_state(const std::vector<Body>& bodies) {
  dem::ParticleState s(bodies.size());
  auto x = Kokkos::create_mirror_view(s.position);
  auto v = Kokkos::create_mirror_view(s.velocity);
  auto w = Kokkos::create_mirror_view(s.angular_velocity);
  auto q = Kokkos::create_mirror_view(s.orientation);
  auto f = Kokkos::create_mirror_view(s.force);
  auto t = Kokkos::create_mirror_view(s.torque);
  auto m = Kokkos::create_mirror_view(s.mass);
  auto I = Kokkos::create_mirror_view(s.inertia);
  auto id = Kokkos::create_mirror_view(s.id);
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    x(i) = bodies[i].x, v(i) = bodies[i].v, w(i) = bodies[i].omega, q(i) = bodies[i].q;
    f(i) = bodies[i].force, t(i) = bodies[i].torque, m(i) = bodies[i].mass, I(i) = bodies[i].inertia;
    id(i) = 1000 + static_cast<std::int64_t>(i);
  }
  Kokkos::deep_copy(s.position, x), Kokkos::deep_copy(s.velocity, v),
      Kokkos::deep_copy(s.angular_velocity, w);
  Kokkos::deep_copy(s.orientation, q), Kokkos::deep_copy(s.force, f), Kokkos::deep_copy(s.torque, t);
  Kokkos::deep_copy(s.mass, m), Kokkos::deep_copy(s.inertia, I), Kokkos::deep_copy(s.id, id);
  return s;
}

inline std::vector<Body> read_state(const dem::ParticleState& s) {
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.position);
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.velocity);
  auto w = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.angular_velocity);
  auto q = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.orientation);
  auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.force);
  auto t = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.torque);
  auto m = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.mass);
  auto I = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.inertia);
  std::vector<Body> out(s.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Body{x(i), v(i), w(i), q(i), m(i), I(i), f(i), t(i)};
  return out;
}

// Force and torque (world frame) of a body from its position and orientation.
using ForceLaw = std::function<void(Body&)>;

// Writes force_law(body) into the force and torque views.
inline void update_forces(const dem::ParticleState& s, const ForceLaw& force_law) {
  std::vector<Body> b = read_state(s);
  auto f = Kokkos::create_mirror_view(s.force);
  auto t = Kokkos::create_mirror_view(s.torque);
  for (std::size_t i = 0; i < b.size(); ++i) {
    force_law(b[i]);
    f(i) = b[i].force, t(i) = b[i].torque;
  }
  Kokkos::deep_copy(s.force, f), Kokkos::deep_copy(s.torque, t);
}

// `steps` DEM steps with forces from force_law (none: the force and torque
// views keep their values). observe(step) runs after every step.
inline void run_steps(const dem::ParticleState& s, int steps, double dt, const Vec3& gravity,
                      const ForceLaw& force_law = nullptr, const std::function<void(int)>& observe = nullptr,
                      const dem::IntegratorOptions& options = {}) {
  if (force_law) update_forces(s, force_law);
  for (int n = 1; n <= steps; ++n) {
    dem::first_half_kick_and_drift(s, dt, gravity, options);
    if (force_law) update_forces(s, force_law);
    dem::second_half_kick(s, dt, gravity, options);
    if (observe) observe(n);
  }
}

inline double max_abs(const Vec3& a) {
  return std::fmax(std::fabs(a.x), std::fmax(std::fabs(a.y), std::fabs(a.z)));
}
// Distance between two orientations (q and -q are the same rotation).
inline double quat_distance(const Quat& a, const Quat& b) {
  const double d = std::fabs(a.w - b.w) + std::fabs(a.x - b.x) + std::fabs(a.y - b.y) + std::fabs(a.z - b.z);
  const double s = std::fabs(a.w + b.w) + std::fabs(a.x + b.x) + std::fabs(a.y + b.y) + std::fabs(a.z + b.z);
  return std::fmin(d, s);
}

// Body-frame angular momentum and angular velocity of a body.
inline Vec3 body_momentum(const Body& b) {
  return dem::body_angular_momentum(rotation_matrix(b.q), b.inertia, b.omega);
}
inline Vec3 world_momentum(const Body& b) { return rotation_matrix(b.q) * body_momentum(b); }
inline Vec3 body_omega(const Body& b) { return transpose_times(rotation_matrix(b.q), b.omega); }
inline double rotational_energy(const Body& b) { return dem::rotational_energy(b.inertia, body_momentum(b)); }

// Body with world-frame angular velocity from a body-frame one.
inline Body spinning_body(const Vec3& inertia, const Vec3& omega_body, const Quat& q = {}) {
  Body b;
  b.inertia = inertia;
  b.q = normalized(q);
  b.omega = rotation_matrix(b.q) * omega_body;
  return b;
}

}  // namespace sqdem::test
