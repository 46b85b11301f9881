// Unit tests of the kick-drift-kick integrator (core/include/sqdem/dem/
// integrator.hpp) against closed forms the scheme must reproduce exactly:
// constant force (a parabola), constant torque on a sphere, a single body-
// axis rotation; plus unit quaternions, orthonormal M(q), time reversibility
// and the error reporting of the batch API.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "rigid_body_driver.hpp"

namespace sqdem {
namespace {

using test::Body;
using test::max_abs;
using test::quat_distance;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Kick-drift-kick is exact for a constant acceleration: v_{n+1/2} = v0 + g
// (n + 1/2) dt, so x_n = x0 + v0 t + g t^2 / 2 with t = n dt exactly (the
// trapezoidal sum of a linear velocity). Only round-off remains: each of the
// n steps adds at most a few ulps of the largest magnitude involved.
TEST(Integrator, UniformGravityIsExactParabola) {
  const Vec3 g{0.3, -0.2, -9.81};
  const double dt = 1e-3;
  const int n = 2000;
  std::vector<Body> bodies(3);
  bodies[0].x = {0.1, 0.2, 0.6}, bodies[0].v = {1.0, -0.5, 2.0};
  bodies[1].x = {-1.0, 0.0, 3.0}, bodies[1].v = {0.0, 0.0, 0.0}, bodies[1].mass = 1e-6;  // a 0.1 mm grain
  bodies[2].x = {0.0, 5.0, 0.0}, bodies[2].v = {-3.0, 1.0, 0.0}, bodies[2].mass = 7.0;
  bodies[2].inertia = {1.0, 2.0, 3.0}, bodies[2].omega = {0.5, 0.1, -0.2};  // spinning must not matter
  auto state = test::make_state(bodies);
  test::run_steps(state, n, dt, g);
  const auto out = test::read_state(state);
  const double t = n * dt;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Vec3 x_exact = bodies[i].x + bodies[i].v * t + g * (0.5 * t * t);
    const Vec3 v_exact = bodies[i].v + g * t;
    const double scale = max_abs(bodies[i].x) + max_abs(bodies[i].v) * t + max_abs(g) * t * t;
    EXPECT_LE(max_abs(out[i].x - x_exact), 4.0 * n * kEps * scale) << "body " << i;
    EXPECT_LE(max_abs(out[i].v - v_exact), 4.0 * n * kEps * (max_abs(bodies[i].v) + max_abs(g) * t)) << i;
  }
}

// A contact-like force in the force view adds to gravity: a = F/m + g.
TEST(Integrator, ForceViewAddsToGravity) {
  const Vec3 g{0.0, 0.0, -9.81};
  Body b;
  b.mass = 2.0, b.force = {0.0, 0.0, 2.0 * 9.81};  // a support force balancing the weight
  b.v = {0.25, 0.0, 0.0};
  auto state = test::make_state({b});
  test::run_steps(state, 1000, 1e-3, g);
  const auto out = test::read_state(state);
  EXPECT_NEAR(out[0].x.x, 0.25, 1e-14);  // x = v t
  EXPECT_LE(max_abs(out[0].v - b.v), 1e-15);
}

// Constant torque T about a principal axis of a sphere, from rest:
// omega(t) = T t / I exactly (Euler's equation with omega x I omega = 0) and
// the rotation angle theta = T t^2 / (2 I) (trapezoidal sum of a linear rate,
// exact). Both the closed-form sphere path and the general splitting
// (shortcuts off) must reproduce it; an asymmetric body spun about one of
// its principal axes must too (a fixed point of the torque-free flow).
TEST(Integrator, ConstantTorqueOnPrincipalAxis) {
  const double dt = 1e-3, torque = 0.05;
  const int n = 4000;
  const double t = n * dt;
  for (bool shortcuts : {true, false}) {
    std::vector<Body> bodies;
    for (int axis = 0; axis < 3; ++axis) {
      Body sphere;
      sphere.inertia = {0.4, 0.4, 0.4};
      sphere.torque[axis] = torque;
      bodies.push_back(sphere);
      Body top;
      top.inertia = {1.0, 2.0, 3.0};
      top.torque[axis] = torque;
      bodies.push_back(top);
    }
    auto state = test::make_state(bodies);
    dem::IntegratorOptions options;
    options.symmetric_shortcuts = shortcuts;
    test::run_steps(state, n, dt, {}, nullptr, nullptr, options);
    const auto out = test::read_state(state);
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const int axis = static_cast<int>(i / 2);
      const double I = bodies[i].inertia[axis];
      Vec3 omega_exact;
      omega_exact[axis] = torque * t / I;
      // n steps, each adding T dt/(2I) twice: n ulps of the final rate.
      EXPECT_LE(max_abs(out[i].omega - omega_exact), 4.0 * n * kEps * (torque * t / I))
          << "body " << i << " shortcuts " << shortcuts;
      const double theta = torque * t * t / (2.0 * I);
      Vec3 e;
      e[axis] = 1.0;
      // theta ~ 1-2 rad accumulated over n steps.
      EXPECT_LE(quat_distance(out[i].q, Quat::from_axis_angle(e, theta)), 8.0 * n * kEps * theta) << i;
    }
  }
}

// One exact body-axis rotation: L_world = M(q) L_body is unchanged,
// M(q') = M(q) R_k(theta) (a body-frame rotation composes on the right),
// and L_body turns by -theta about the axis.
TEST(Integrator, BodyAxisRotationComposesOnTheRight) {
  const Quat q0 = normalized(Quat{0.9, 0.1, -0.3, 0.2});
  const Vec3 L0{0.3, -1.1, 0.7};
  for (int axis = 0; axis < 3; ++axis) {
    const double theta = 0.37;
    Quat q = q0;
    Vec3 L = L0;
    dem::rotate_about_body_axis(axis, theta, L, q);
    Vec3 e;
    e[axis] = 1.0;
    const Mat3 R = rotation_matrix(Quat::from_axis_angle(e, theta));  // Rodrigues, independent of the code
    const Mat3 expected = rotation_matrix(q0) * R;
    const Mat3 got = rotation_matrix(q);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(got(r, c), expected(r, c), 1e-15) << axis;
    EXPECT_LE(max_abs(L - transpose_times(R, L0)), 1e-15) << axis;
    EXPECT_LE(max_abs(rotation_matrix(q) * L - rotation_matrix(q0) * L0), 2e-15) << axis;
  }
}

TEST(Integrator, InertiaClassification) {
  using dem::RotationPath;
  EXPECT_EQ(dem::classify_inertia({2.0, 2.0, 2.0}, 1e-12).path, RotationPath::kSphere);
  EXPECT_EQ(dem::classify_inertia({2.0, 2.0 * (1 + 1e-14), 2.0}, 1e-12).path, RotationPath::kSphere);
  const auto prolate_x = dem::classify_inertia({1.0, 3.0, 3.0}, 1e-12);
  EXPECT_EQ(prolate_x.path, RotationPath::kAxisymmetric);
  EXPECT_EQ(prolate_x.axis, 0);
  EXPECT_EQ(dem::classify_inertia({3.0, 1.0, 3.0}, 1e-12).axis, 1);
  EXPECT_EQ(dem::classify_inertia({3.0, 3.0, 1.0}, 1e-12).axis, 2);
  EXPECT_EQ(dem::classify_inertia({1.0, 2.0, 3.0}, 1e-12).path, RotationPath::kSplitting);
  EXPECT_EQ(dem::classify_inertia({1.0, 1.0 + 1e-9, 3.0}, 1e-12).path, RotationPath::kSplitting);
}

// The half-turn series of half_turn() against long-double sin/cos over the
// whole series range (phi < 0.02) and across the switch to std::sin/cos: the
// omitted Taylor terms are < 7e-19, so what remains is the rounding of a few
// operations, hence 4 ulps.
TEST(Integrator, HalfTurnSeriesMatchesSinCos) {
  double worst_cos = 0.0, worst_sinc = 0.0;
  for (int k = 0; k <= 20000; ++k) {
    const double phi = 0.03 * k / 20000.0;  // beyond the switch at 0.02 too
    const dem::HalfTurn t = dem::half_turn(phi * phi);
    const long double p = phi;
    const long double c = std::cos(p), sinc = phi > 0.0 ? std::sin(p) / p : 1.0L;
    worst_cos = std::max(worst_cos, static_cast<double>(std::fabs(t.cos_half - c) / c));
    worst_sinc = std::max(worst_sinc, static_cast<double>(std::fabs(t.sinc_half - sinc) / sinc));
  }
  EXPECT_LE(worst_cos, 4 * kEps);
  EXPECT_LE(worst_sinc, 4 * kEps);
  // turn_quaternion(v, h) is the turn by |v| h about v: unit, and equal to
  // Quat::from_axis_angle (the sin/cos route) to a few ulps.
  const Vec3 v{0.3, -1.2, 0.7};
  for (const double h : {0.0, 1e-6, 1e-3, 1e-2, 0.5}) {
    const Quat q = dem::turn_quaternion(v, h);
    const Quat ref = h > 0.0 ? Quat::from_axis_angle(v, norm(v) * h) : Quat{1.0, 0.0, 0.0, 0.0};
    EXPECT_LE(quat_distance(q, ref), 8 * kEps) << h;
    EXPECT_NEAR(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 4 * kEps) << h;
  }
  // renormalized(): the inverse-root series near unit length and the
  // exact division far from it both give |q| = 1 to an ulp or two.
  for (const double scale : {1.0 + 3e-16, 1.0 - 5e-16, 1.0 + 1e-11, 1.3}) {
    const Quat q = dem::renormalized(Quat{0.5 * scale, -0.5 * scale, 0.5 * scale, 0.5 * scale});
    EXPECT_NEAR(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 4 * kEps) << scale;
  }
}

// Asymmetric torque-free top (1 : 2 : 3) tumbling near the intermediate
// axis for 1e5 steps: q is renormalised every drift, so |q| - 1 stays at a
// few ulps, and M(q) of a unit q is orthonormal to the same level.
TEST(Integrator, QuaternionStaysUnitAndRotationOrthonormal) {
  std::vector<Body> bodies = {test::spinning_body({1.0, 2.0, 3.0}, {0.02, 1.0, 0.02}),
                              test::spinning_body({1.0, 1.0, 2.5}, {0.6, 0.1, 1.2}),
                              test::spinning_body({0.4, 0.4, 0.4}, {0.3, -0.9, 0.2})};
  auto state = test::make_state(bodies);
  test::run_steps(state, 100000, 0.03, {});
  for (const Body& b : test::read_state(state)) {
    const Quat& q = b.q;
    EXPECT_LE(std::fabs(std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z) - 1.0), 1e-14);
    const Mat3 M = rotation_matrix(q);
    const Mat3 MtM = transpose(M) * M;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(MtM(r, c), r == c ? 1.0 : 0.0, 1e-14);
  }
}

// Time reversibility (the scheme is a symmetric composition of exact or
// reversible flows): forward n steps under a spring force and an
// orientation-dependent restoring torque T = kappa (M e_z) x z_hat (a heavy-
// top-like potential U = -kappa (M e_z) . z_hat), flip v and omega, n steps
// again: back to the start. Round-off grows with the system's sensitivity;
// over t = 10 it stays near 1e-13, so 1e-10 leaves room.
TEST(Integrator, TimeReversible) {
  const double k = 4.0, kappa = 0.8, dt = 0.01;
  const int n = 1000;
  const test::ForceLaw law = [&](Body& b) {
    b.force = b.x * (-k);
    const Vec3 axis = rotation_matrix(b.q) * Vec3{0.0, 0.0, 1.0};
    b.torque = cross(axis, Vec3{0.0, 0.0, 1.0}) * kappa;
  };
  const Quat tilted = Quat::from_axis_angle({1.0, 1.0, 0.0}, 0.8);
  std::vector<Body> bodies = {test::spinning_body({1.0, 2.0, 3.0}, {0.4, 1.0, -0.3}, tilted),
                              test::spinning_body({1.0, 1.0, 2.5}, {0.6, 0.1, 1.2}, tilted),
                              test::spinning_body({0.4, 0.4, 0.4}, {0.3, -0.9, 0.2}, tilted)};
  for (Body& b : bodies) b.x = {0.1, -0.2, 0.3}, b.v = {0.5, 0.2, -0.1};
  auto state = test::make_state(bodies);
  const Vec3 g{0.0, 0.0, -9.81};
  test::run_steps(state, n, dt, g, law);
  std::vector<Body> mid = test::read_state(state);
  for (std::size_t i = 0; i < mid.size(); ++i) {
    EXPECT_GT(max_abs(mid[i].x - bodies[i].x), 0.1);  // it really moved
    EXPECT_GT(quat_distance(mid[i].q, bodies[i].q), 0.1);
    mid[i].v = -mid[i].v, mid[i].omega = -mid[i].omega;
  }
  state = test::make_state(mid);
  test::run_steps(state, n, dt, g, law);
  const auto back = test::read_state(state);
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    EXPECT_LE(max_abs(back[i].x - bodies[i].x), 1e-10) << i;
    EXPECT_LE(max_abs(back[i].v + bodies[i].v), 1e-10) << i;
    EXPECT_LE(max_abs(back[i].omega + bodies[i].omega), 1e-10) << i;
    EXPECT_LE(quat_distance(back[i].q, bodies[i].q), 1e-10) << i;
  }
}

TEST(Integrator, InvalidParticlesAreReportedWithTheirId) {
  std::vector<Body> bodies(4);
  bodies[2].mass = 0.0;
  auto state = test::make_state(bodies);
  try {
    dem::first_half_kick_and_drift(state, 1e-3, {0.0, 0.0, -9.81});
    FAIL() << "zero mass accepted";
  } catch (const dem::IntegratorError& e) {
    EXPECT_EQ(e.reason(), dem::IntegratorError::Reason::kBadMass);
    EXPECT_EQ(e.index(), 2u);
    EXPECT_EQ(e.id(), 1002);
    EXPECT_EQ(e.count(), 1u);
  }
  bodies[2].mass = 1.0;
  bodies[1].inertia = {1.0, -1.0, 1.0};
  bodies[3].force = {std::nan(""), 0.0, 0.0};
  state = test::make_state(bodies);
  try {
    dem::second_half_kick(state, 1e-3, {});
    FAIL() << "negative inertia and NaN force accepted";
  } catch (const dem::IntegratorError& e) {
    EXPECT_EQ(e.reason(), dem::IntegratorError::Reason::kBadInertia);
    EXPECT_EQ(e.index(), 1u);
    EXPECT_EQ(e.count(), 2u);
  }
  EXPECT_THROW(dem::first_half_kick_and_drift(state, 0.0, {}), std::invalid_argument);
  EXPECT_THROW(dem::second_half_kick(state, -1e-3, {}), std::invalid_argument);
}

}  // namespace
}  // namespace sqdem
