// Batch kick-drift-kick over the particle state (see integrator.hpp). Each
// launch is one parallel_reduce: the particle update plus a reduction of the
// first invalid particle, which the host turns into an IntegratorError.
#include <sqdem/dem/integrator.hpp>

#include <Kokkos_Core.hpp>
#include <sstream>

namespace sqdem::dem {
namespace {

using Reason = IntegratorError::Reason;

// First offender (lowest index) and how many there were.
struct BadParticles {
  std::int64_t first = -1;
  std::int64_t count = 0;
  int reason = 0;
};

KOKKOS_INLINE_FUNCTION bool finite(double a) { return a - a == 0.0; }  // false for inf and NaN
KOKKOS_INLINE_FUNCTION bool finite(const Vec3& a) { return finite(a.x) && finite(a.y) && finite(a.z); }
KOKKOS_INLINE_FUNCTION bool finite(const Quat& q) {
  return finite(q.w) && finite(q.x) && finite(q.y) && finite(q.z);
}

// Sums of finite numbers stay finite (short of overflow near 1e308), and an
// inf or NaN anywhere makes the sum non-finite: one test for many values.
KOKKOS_INLINE_FUNCTION double sum(const Vec3& a) { return a.x + a.y + a.z; }
KOKKOS_INLINE_FUNCTION double sum(const Quat& q) { return q.w + q.x + q.y + q.z; }

KOKKOS_INLINE_FUNCTION Reason check_inputs(double mass, const Vec3& inertia) {
  if (!(mass > 0.0) || !finite(mass)) return Reason::kBadMass;
  if (!(inertia.x > 0.0 && inertia.y > 0.0 && inertia.z > 0.0) || !finite(sum(inertia)))
    return Reason::kBadInertia;
  return Reason::kNone;
}

KOKKOS_INLINE_FUNCTION void flag(BadParticles& b, std::int64_t i, Reason r) {
  if (b.first < 0 || i < b.first) b.first = i, b.reason = static_cast<int>(r);
  ++b.count;
}

// One functor for both halves of the step (they share the validation and
// the reduction of the first invalid particle).
struct StepKernel {
  using value_type = BadParticles;
  ParticleState s;
  RigidBodyStepper stepper;
  bool first_half = true;  // first_half_kick_and_drift, else second_half_kick

  KOKKOS_INLINE_FUNCTION void operator()(const int i, BadParticles& bad) const {
    const Reason r = check_inputs(s.mass(i), s.inertia(i));
    if (r != Reason::kNone) return flag(bad, i, r);
    Vec3 v = s.velocity(i), w = s.angular_velocity(i);
    bool ok = true;
    if (first_half) {
      Vec3 x = s.position(i);
      Quat q = s.orientation(i);
      stepper.first_half_kick_and_drift(x, v, w, q, s.force(i), s.torque(i), s.mass(i), s.inertia(i));
      s.position(i) = x, s.orientation(i) = q;
      ok = finite(sum(x) + sum(q));
    } else {
      stepper.second_half_kick(v, w, s.orientation(i), s.force(i), s.torque(i), s.mass(i), s.inertia(i));
    }
    s.velocity(i) = v, s.angular_velocity(i) = w;
    if (!(ok && finite(sum(v) + sum(w)))) flag(bad, i, Reason::kNonFiniteState);
  }
  KOKKOS_INLINE_FUNCTION void init(BadParticles& b) const { b = BadParticles{}; }
  KOKKOS_INLINE_FUNCTION void join(volatile BadParticles& dst, const volatile BadParticles& src) const {
    if (src.first >= 0 && (dst.first < 0 || src.first < dst.first))
      dst.first = src.first, dst.reason = src.reason;
    dst.count += src.count;
  }
};

RigidBodyStepper make_stepper(const char* where, double dt, const Vec3& gravity, const IntegratorOptions& o) {
  if (!(dt > 0.0) || !finite(dt)) {
    std::ostringstream msg;
    msg << where << ": time step must be positive and finite, got " << dt;
    throw std::invalid_argument(msg.str());
  }
  if (!finite(gravity)) throw std::invalid_argument(std::string(where) + ": gravity is not finite");
  return RigidBodyStepper{dt, gravity, o.symmetric_shortcuts, o.symmetry_tolerance};
}

void raise_if_bad(const char* where, const ParticleState& s, const BadParticles& bad) {
  if (bad.count == 0) return;
  const auto index = static_cast<std::size_t>(bad.first);
  std::int64_t id = -1;
  if (s.id.extent(0) > index) Kokkos::deep_copy(id, Kokkos::subview(s.id, index));
  const auto reason = static_cast<Reason>(bad.reason);
  std::ostringstream msg;
  msg << where << ": " << bad.count << " particle(s) could not be integrated; first: local index " << index
      << ", global id " << id << ": ";
  switch (reason) {
    case Reason::kBadMass:
      msg << "mass must be positive and finite";
      break;
    case Reason::kBadInertia:
      msg << "principal moments of inertia must be positive and finite";
      break;
    default:
      msg << "state became non-finite (check the force and torque of this particle)";
      break;
  }
  throw IntegratorError(msg.str(), reason, index, id, static_cast<std::size_t>(bad.count));
}

void run_step(const char* where, bool first_half, const ParticleState& state, double dt, const Vec3& gravity,
              const IntegratorOptions& options) {
  const StepKernel kernel{state, make_stepper(where, dt, gravity, options), first_half};
  BadParticles bad;
  Kokkos::parallel_reduce(where, Kokkos::RangePolicy<>(0, static_cast<int>(state.size())), kernel, bad);
  raise_if_bad(where, state, bad);
}

}  // namespace

void first_half_kick_and_drift(const ParticleState& state, double dt, const Vec3& gravity,
                               const IntegratorOptions& options) {
  run_step("sqdem::dem::first_half_kick_and_drift", true, state, dt, gravity, options);
}

void second_half_kick(const ParticleState& state, double dt, const Vec3& gravity,
                      const IntegratorOptions& options) {
  run_step("sqdem::dem::second_half_kick", false, state, dt, gravity, options);
}

}  // namespace sqdem::dem
