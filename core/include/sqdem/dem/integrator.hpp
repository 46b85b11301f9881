#pragma once
// Time integration of particle translation and rotation (paper eqs. 5-6 and
// 10-12): a symplectic, time-reversible, second-order kick-drift-kick scheme,
// so the DEM loop evaluates forces and torques once per step:
//
//   first_half_kick_and_drift:  v += (F/m + g) dt/2;   L_world += T dt/2
//                               x += v dt;             free rigid-body rotation over dt
//   (forces and torques at the new positions and orientations)
//   second_half_kick:           v += (F/m + g) dt/2;   L_world += T dt/2
//
// The free rotation (angular momentum fixed in the world frame) is the
// DLM / NO_SQUISH splitting (Dullweber, Leimkuhler & McLachlan, J. Chem.
// Phys. 107, 5840 (1997); Miller et al., J. Chem. Phys. 116, 8649 (2002)):
// exact rotations about the body axes in the Strang order
// x(dt/2) y(dt/2) z(dt) y(dt/2) x(dt/2). Each preserves |L| and L_world
// exactly and is reversible, so the composition is symplectic and symmetric.
// Spheres (I1 = I2 = I3) and axisymmetric bodies (two equal moments) take
// exact closed-form rotations instead (see free_rotation_axisymmetric).
//
// The state stores the angular velocity in the world frame; the body-frame
// angular momentum is L_body = I M^-1 omega (eqs. 11-12, M = M(q) of eq. 10),
// converted at each drift with the M of the current orientation.
// docs/integrator.md describes the scheme and its measured accuracy.
#include <Kokkos_Core.hpp>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "sqdem/dem/particle_state.hpp"
#include "sqdem/math/vec3.hpp"

namespace sqdem::dem {

// Which free-rotation path a body takes.
enum class RotationPath : int { kSphere = 0, kAxisymmetric = 1, kSplitting = 2 };

struct InertiaClass {
  RotationPath path = RotationPath::kSplitting;
  int axis = 2;         // symmetry axis (kAxisymmetric)
  double i_iso = 0.0;   // common moment of a sphere
  double i_perp = 0.0;  // the two equal moments of an axisymmetric body
};

// Spheres of the shape table have three equal moments: they take the
// sphere path without the tolerance test, with classify_inertia's i_iso
// (the same bits).
KOKKOS_INLINE_FUNCTION bool exactly_isotropic(const Vec3& I) { return I.x == I.y && I.y == I.z; }
KOKKOS_INLINE_FUNCTION double isotropic_moment(const Vec3& I) { return (I.x + I.y + I.z) / 3.0; }

// Principal moments within rel_tol of each other count as equal: the
// closed-form paths then use their mean, a perturbation of relative size
// rel_tol of the Hamiltonian, far below the O(dt^2) splitting error.
KOKKOS_INLINE_FUNCTION InertiaClass classify_inertia(const Vec3& I, double rel_tol) {
  const double scale = rel_tol * (I.x > I.y ? (I.x > I.z ? I.x : I.z) : (I.y > I.z ? I.y : I.z));
  const bool xy = std::fabs(I.x - I.y) <= scale, yz = std::fabs(I.y - I.z) <= scale,
             xz = std::fabs(I.x - I.z) <= scale;
  InertiaClass c;
  if (xy && yz && xz) {
    c.path = RotationPath::kSphere;
    c.i_iso = isotropic_moment(I);
  } else if (xy) {
    c.path = RotationPath::kAxisymmetric, c.axis = 2, c.i_perp = 0.5 * (I.x + I.y);
  } else if (yz) {
    c.path = RotationPath::kAxisymmetric, c.axis = 0, c.i_perp = 0.5 * (I.y + I.z);
  } else if (xz) {
    c.path = RotationPath::kAxisymmetric, c.axis = 1, c.i_perp = 0.5 * (I.x + I.z);
  }
  return c;
}

KOKKOS_INLINE_FUNCTION Vec3 hadamard(const Vec3& a, const Vec3& b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
KOKKOS_INLINE_FUNCTION Vec3 elementwise_divide(const Vec3& a, const Vec3& b) {
  return {a.x / b.x, a.y / b.y, a.z / b.z};
}

// L_body = I M^-1 omega_world (eqs. 11-12). M(q) of a renormalised q is
// orthonormal only to |q|^2 - 1 ~ 1e-16, and that error has a sign bias,
// so M^T alone would make |L| drift linearly (~1e-16 per step, 1e-11 over
// 1e5 steps) through the omega -> L -> omega round trip of every step. One
// step of iterative refinement with M^T as approximate inverse makes the
// round trip exact to rounding, leaving an unbiased ~1e-13 random walk.
KOKKOS_INLINE_FUNCTION Vec3 body_angular_momentum(const Mat3& M, const Vec3& inertia,
                                                  const Vec3& omega_world) {
  Vec3 u = transpose_times(M, omega_world);
  u += transpose_times(M, omega_world - M * u);
  return hadamard(inertia, u);
}
// omega_world = M I^-1 L_body.
KOKKOS_INLINE_FUNCTION Vec3 world_angular_velocity(const Mat3& M, const Vec3& inertia, const Vec3& L_body) {
  return M * elementwise_divide(L_body, inertia);
}
// Rotational kinetic energy L_body . I^-1 L_body / 2.
KOKKOS_INLINE_FUNCTION double rotational_energy(const Vec3& inertia, const Vec3& L_body) {
  return 0.5 * dot(L_body, elementwise_divide(L_body, inertia));
}

// cos(phi) and sin(phi)/phi from phi^2, phi the half angle of a turn: the
// rotation quaternion of a turn by theta about the unit axis u is
// [cos(phi), sin(phi) u], phi = theta/2, and with u = v/|v| the vector part
// sin(phi)/phi (phi/|v|) v needs neither the root of |v|^2 nor sin/cos.
// A DEM step turns a particle by ~1e-4 rad, so below phi = 0.02 (phi^2 <
// 4e-4) both come from their Taylor series to phi^6; the first omitted
// terms, phi^8/8! and phi^8/9!, are < 7e-19, below half an ulp of 1.
// Larger turns take std::sin / std::cos.
struct HalfTurn {
  double cos_half = 1.0;   // cos(phi)
  double sinc_half = 1.0;  // sin(phi)/phi
};

KOKKOS_INLINE_FUNCTION HalfTurn half_turn(double phi2) {
  HalfTurn t;
  if (phi2 < 4e-4) {
    t.cos_half = 1.0 - phi2 * (1.0 / 2.0 - phi2 * (1.0 / 24.0 - phi2 * (1.0 / 720.0)));
    t.sinc_half = 1.0 - phi2 * (1.0 / 6.0 - phi2 * (1.0 / 120.0 - phi2 * (1.0 / 5040.0)));
  } else {
    const double phi = std::sqrt(phi2);
    t.cos_half = std::cos(phi);
    t.sinc_half = std::sin(phi) / phi;
  }
  return t;
}

// Rotation quaternion of a turn by |v| h about v (v any vector, h >= 0).
KOKKOS_INLINE_FUNCTION Quat turn_quaternion(const Vec3& v, double h) {
  const double half = 0.5 * h;
  const HalfTurn t = half_turn(norm2(v) * half * half);
  const double k = t.sinc_half * half;
  return {t.cos_half, k * v.x, k * v.y, k * v.z};
}

// q / |q|. A product of unit quaternions is off unit length by a few
// ulps, |q|^2 = 1 + e with |e| ~ 1e-16: inverse_root_series (vec3.hpp, the
// same series the ellipsoid normals use) replaces the sqrt and the division
// that ended every particle's dependency chain (~15% of the integration
// time). Anything further off is divided exactly.
KOKKOS_INLINE_FUNCTION Quat renormalized(const Quat& q) {
  const double n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
  const double e = n2 - 1.0;
  const double inv = std::fabs(e) <= kInverseRootSeriesRange ? inverse_root_series(e) : 1.0 / std::sqrt(n2);
  return {q.w * inv, q.x * inv, q.y * inv, q.z * inv};
}

// Exact flow of H_k = L_k^2 / (2 I_k) over a body-axis rotation by theta
// (theta = L_k h / I_k): the body angular momentum turns by -theta about
// body axis k (dL/dt = L x Omega) and the orientation by +theta
// (q <- q (x) [cos theta/2, sin theta/2 e_k]). L_world = M(q) L_body is
// unchanged. The caller renormalises q.
KOKKOS_INLINE_FUNCTION void rotate_about_body_axis(int axis, double theta, Vec3& L_body, Quat& q) {
  const double half = 0.5 * theta;
  const HalfTurn t = half_turn(half * half);
  const double c = t.cos_half, s = t.sinc_half * half;
  const double cos_t = c * c - s * s, sin_t = 2.0 * s * c;
  const int j = (axis + 1) % 3, k = (axis + 2) % 3;  // cyclic: (x,y,z), (y,z,x), (z,x,y)
  const double Lj = L_body[j], Lk = L_body[k];
  L_body[j] = cos_t * Lj + sin_t * Lk;
  L_body[k] = -sin_t * Lj + cos_t * Lk;
  Quat r{c, 0.0, 0.0, 0.0};
  if (axis == 0) r.x = s;
  if (axis == 1) r.y = s;
  if (axis == 2) r.z = s;
  q = q * r;
}

// Free rotation over dt of an asymmetric body by the symmetric splitting
// x(dt/2) y(dt/2) z(dt) y(dt/2) x(dt/2); second order, time-reversible,
// |L| and L_world conserved up to round-off.
KOKKOS_INLINE_FUNCTION void free_rotation_splitting(const Vec3& inertia, double dt, Vec3& L_body, Quat& q) {
  const double h = 0.5 * dt;
  rotate_about_body_axis(0, L_body.x * h / inertia.x, L_body, q);
  rotate_about_body_axis(1, L_body.y * h / inertia.y, L_body, q);
  rotate_about_body_axis(2, L_body.z * dt / inertia.z, L_body, q);
  rotate_about_body_axis(1, L_body.y * h / inertia.y, L_body, q);
  rotate_about_body_axis(0, L_body.x * h / inertia.x, L_body, q);
  q = renormalized(q);
}

// Exact free rotation of an axisymmetric body (moments i_perp, i_perp, i_axis
// with the symmetry axis `axis`). H = |L|^2/(2 i_perp) + L_a^2 (1/i_axis -
// 1/i_perp)/2; the two terms commute, so the flow is the product of a world
// rotation about L_world by |L| dt / i_perp (precession, Landau & Lifshitz
// sec. 33) and a body rotation about the symmetry axis by
// L_a (1/i_axis - 1/i_perp) dt.
KOKKOS_INLINE_FUNCTION void free_rotation_axisymmetric(int axis, double i_perp, double i_axis, double dt,
                                                       Vec3& L_body, Quat& q) {
  const Vec3 L_world = rotation_matrix(q) * L_body;
  q = turn_quaternion(L_world, dt / i_perp) * q;
  rotate_about_body_axis(axis, L_body[axis] * (1.0 / i_axis - 1.0 / i_perp) * dt, L_body, q);
  q = renormalized(q);
}

// Exact free rotation of a sphere: a fixed world axis at the constant rate omega.
KOKKOS_INLINE_FUNCTION void free_rotation_sphere(const Vec3& omega_world, double dt, Quat& q) {
  q = renormalized(turn_quaternion(omega_world, dt) * q);
}

// Per-particle kick-drift-kick with precomputed constants (trivially
// copyable; one instance per batch launch).
struct RigidBodyStepper {
  double dt = 0.0;
  Vec3 gravity;
  bool symmetric_shortcuts = true;  // exact paths for spheres and axisymmetric bodies
  double symmetry_tolerance = 1e-12;

  KOKKOS_FORCEINLINE_FUNCTION void first_half_kick_and_drift(Vec3& x, Vec3& v, Vec3& omega, Quat& q,
                                                             const Vec3& force, const Vec3& torque,
                                                             double mass, const Vec3& inertia) const {
    const double h = 0.5 * dt;
    v += (force * (1.0 / mass) + gravity) * h;
    x += v * dt;
    if (symmetric_shortcuts && exactly_isotropic(inertia)) {  // classify_inertia's sphere, sooner
      omega += torque * (h / isotropic_moment(inertia));
      free_rotation_sphere(omega, dt, q);
      return;
    }
    const InertiaClass c =
        symmetric_shortcuts ? classify_inertia(inertia, symmetry_tolerance) : InertiaClass{};
    if (c.path == RotationPath::kSphere) {
      omega += torque * (h / c.i_iso);
      free_rotation_sphere(omega, dt, q);
      return;
    }
    const Mat3 M = rotation_matrix(q);
    Vec3 L_body = body_angular_momentum(M, inertia, omega) + transpose_times(M, torque) * h;
    if (c.path == RotationPath::kAxisymmetric)
      free_rotation_axisymmetric(c.axis, c.i_perp, inertia[c.axis], dt, L_body, q);
    else
      free_rotation_splitting(inertia, dt, L_body, q);
    omega = world_angular_velocity(rotation_matrix(q), inertia, L_body);
  }

  // omega += M I^-1 M^T T dt/2, i.e. L_world += T dt/2 at fixed orientation.
  KOKKOS_FORCEINLINE_FUNCTION void second_half_kick(Vec3& v, Vec3& omega, const Quat& q, const Vec3& force,
                                                    const Vec3& torque, double mass,
                                                    const Vec3& inertia) const {
    const double h = 0.5 * dt;
    v += (force * (1.0 / mass) + gravity) * h;
    if (symmetric_shortcuts && exactly_isotropic(inertia)) {
      omega += torque * (h / isotropic_moment(inertia));
      return;
    }
    const InertiaClass c =
        symmetric_shortcuts ? classify_inertia(inertia, symmetry_tolerance) : InertiaClass{};
    if (c.path == RotationPath::kSphere) {
      omega += torque * (h / c.i_iso);
      return;
    }
    const Mat3 M = rotation_matrix(q);
    omega += M * elementwise_divide(transpose_times(M, torque), inertia) * h;
  }
};

// ---- host batch API ------------------------------------------------------

struct IntegratorOptions {
  bool symmetric_shortcuts = true;    // exact paths for spheres / axisymmetric bodies
  double symmetry_tolerance = 1e-12;  // relative; moments closer than this count as equal
};

// Raised by the batch functions when a particle has a non-positive or
// non-finite mass or inertia (it is left untouched) or its updated state is
// not finite (e.g. a NaN force). Carries the first offender.
class IntegratorError : public std::runtime_error {
 public:
  enum class Reason : int { kNone = 0, kBadMass = 1, kBadInertia = 2, kNonFiniteState = 3 };
  IntegratorError(const std::string& what, Reason reason, std::size_t index, std::int64_t id,
                  std::size_t count)
      : std::runtime_error(what), reason_(reason), index_(index), id_(id), count_(count) {}
  Reason reason() const { return reason_; }
  std::size_t index() const { return index_; }  // local index of the first offending particle
  std::int64_t id() const { return id_; }       // its global id
  std::size_t count() const { return count_; }  // number of offending particles in the batch

 private:
  Reason reason_;
  std::size_t index_;
  std::int64_t id_;
  std::size_t count_;
};

// Step 1 of a DEM step, for all particles of `state`: half kick with the
// force and torque views (contact + other forces at the current
// configuration) plus gravity as a body force, then the drift of positions
// and orientations over dt. Throws std::invalid_argument for a non-positive
// dt and IntegratorError for invalid particles.
void first_half_kick_and_drift(const ParticleState& state, double dt, const Vec3& gravity,
                               const IntegratorOptions& options = {});

// Step 3 of a DEM step, after the forces and torques were recomputed at the
// drifted configuration: the second half kick.
void second_half_kick(const ParticleState& state, double dt, const Vec3& gravity,
                      const IntegratorOptions& options = {});

}  // namespace sqdem::dem
