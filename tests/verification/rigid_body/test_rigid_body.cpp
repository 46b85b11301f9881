// Verification of the rotation integrator against rigid-body theory:
// - the torque-free asymmetric top (Euler's equations, Landau & Lifshitz,
//   Mechanics, sec. 37: body angular velocity in Jacobi elliptic functions),
// - the torque-free symmetric top (L&L sec. 33: body-frame precession of
//   omega about the symmetry axis, space-frame precession of the axis about L),
// - conservation of angular momentum (exact for the splitting) and bounded
//   energy error (a symplectic method conserves a modified energy),
// - orientation against an independent RK4 integration of the quaternion
//   and Euler equations with a much smaller step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "rigid_body_driver.hpp"

namespace sqdem {
namespace {

using test::Body;
using test::max_abs;
using test::quat_distance;

// Jacobi elliptic functions sn, cn, dn(u | m = k^2) by the arithmetic-
// geometric mean (Abramowitz & Stegun 16.4.3), independent of the code under
// test. Converges quadratically; 1e-16 after ~6 iterations for m < 0.9.
struct Jacobi {
  double sn, cn, dn;
};
Jacobi jacobi_elliptic(double u, double m) {
  double a[16], c[16];
  a[0] = 1.0;
  double b = std::sqrt(1.0 - m);
  c[0] = std::sqrt(m);
  int n = 0;
  while (std::fabs(c[n]) > 1e-17 && n < 15) {
    a[n + 1] = 0.5 * (a[n] + b);
    c[n + 1] = 0.5 * (a[n] - b);
    b = std::sqrt(a[n] * b);
    ++n;
  }
  double phi = std::ldexp(a[n] * u, n);
  double phi_prev = phi;
  for (int j = n; j > 0; --j) {
    phi_prev = phi;
    phi = 0.5 * (phi + std::asin(c[j] / a[j] * std::sin(phi)));
  }
  // phi is phi_0, phi_prev is phi_1 (A&S 16.4.4: dn = cos phi0 / cos(phi1 - phi0)).
  return {std::sin(phi), std::cos(phi), n > 0 ? std::cos(phi) / std::cos(phi_prev - phi) : 1.0};
}

// The reference itself: sn(K) = 1 at the quarter period K(k) (std::comp_ellint_1,
// a different algorithm), the Pythagorean identities, and d sn/du = cn dn by a
// central difference (truncation ~ h^2 = 1e-10).
TEST(RigidBody, JacobiEllipticReference) {
  for (double m : {0.0, 1.0 / 3.0, 0.8}) {
    const double K = std::comp_ellint_1(std::sqrt(m));
    EXPECT_NEAR(jacobi_elliptic(K, m).sn, 1.0, 1e-14) << m;
    EXPECT_NEAR(jacobi_elliptic(K, m).cn, 0.0, 1e-7) << m;  // cn ~ (K - u): 1e-14 in sn^2 means 1e-7 in cn
    for (double u : {0.1, 0.7, 1.9, 4.3}) {
      const Jacobi j = jacobi_elliptic(u, m);
      EXPECT_NEAR(j.sn * j.sn + j.cn * j.cn, 1.0, 1e-14);
      EXPECT_NEAR(j.dn * j.dn + m * j.sn * j.sn, 1.0, 1e-14);
      const double h = 1e-5;
      const double dsn = (jacobi_elliptic(u + h, m).sn - jacobi_elliptic(u - h, m).sn) / (2 * h);
      EXPECT_NEAR(dsn, j.cn * j.dn, 1e-9);
    }
  }
}

// Asymmetric top I = (1, 2, 3) started at Omega_body = (1, 0, 1): E, L with
// L^2 = 10 > 2 E I2 = 8, so it rotates about the major axis without a flip.
// L&L (37.10) then gives Omega = (cn tau, sn tau, dn tau) with tau = t and
// k^2 = (I2 - I1)(2 E I3 - L^2) / ((I3 - I2)(L^2 - 2 E I1)) = 1/3 (every
// prefactor is 1 for these numbers).
const Vec3 kTopInertia{1.0, 2.0, 3.0};
Vec3 top_omega_exact(double t) {
  const Jacobi j = jacobi_elliptic(t, 1.0 / 3.0);
  return {j.cn, j.sn, j.dn};
}

// Max over the run of |Omega_body - exact| for a step dt up to t_end.
double top_omega_error(double dt, double t_end, const dem::IntegratorOptions& options = {}) {
  auto state = test::make_state(
      {test::spinning_body(kTopInertia, {1.0, 0.0, 1.0}, Quat::from_axis_angle({0.3, -1.0, 0.5}, 0.7))});
  double err = 0.0;
  const int steps = static_cast<int>(std::lround(t_end / dt));
  test::run_steps(
      state, steps, dt, {}, nullptr,
      [&](int n) {
        const Body b = test::read_state(state)[0];
        err = std::fmax(err, max_abs(test::body_omega(b) - top_omega_exact(n * dt)));
      },
      options);
  return err;
}

// Second order: the error at fixed time falls as dt^2. Steps with
// |omega| dt = 0.057, 0.028, 0.014 rad over t = 10 (1.4 periods 4K); the
// observed order must lie in [1.8, 2.2], and the finest error must be small
// in absolute terms (~C (|omega| dt)^2 with C of order one).
TEST(RigidBody, AsymmetricTopMatchesJacobiSolutionAtSecondOrder) {
  const double t_end = 10.0;
  const double dts[3] = {0.04, 0.02, 0.01};
  double err[3];
  for (int i = 0; i < 3; ++i) err[i] = top_omega_error(dts[i], t_end);
  for (int i = 0; i < 2; ++i) {
    const double order = std::log2(err[i] / err[i + 1]);
    std::printf("asymmetric top: dt %.3f -> %.3f  error %.3e -> %.3e  order %.3f\n", dts[i], dts[i + 1],
                err[i], err[i + 1], order);
    EXPECT_GE(order, 1.8);
    EXPECT_LE(order, 2.2);
  }
  EXPECT_LT(err[2], 1e-3);
}

struct LongRun {
  double momentum_drift;    // max |L_world(t) - L_world(0)| / |L|
  double energy_deviation;  // max |E(t) - E0| / E0
  double energy_drift;      // |mean E over the last 10% - mean over the first 10%| / E0
  double omega_dt;          // |omega| dt at the start
  int sign_changes;         // of Omega_2: flips of the intermediate axis for the Dzhanibekov case
};

LongRun long_run(const Vec3& omega_body, double dt, int steps) {
  Body b0 = test::spinning_body(kTopInertia, omega_body, Quat::from_axis_angle({1.0, 2.0, 0.5}, 1.1));
  auto state = test::make_state({b0});
  const Vec3 L0 = test::world_momentum(b0);
  const double E0 = test::rotational_energy(b0);
  LongRun r{0.0, 0.0, 0.0, norm(b0.omega) * dt, 0};
  double first = 0.0, last = 0.0;
  const int window = steps / 10;
  double prev_sign = test::body_omega(b0).y;
  test::run_steps(state, steps, dt, {}, nullptr, [&](int n) {
    const Body b = test::read_state(state)[0];
    r.momentum_drift = std::fmax(r.momentum_drift, max_abs(test::world_momentum(b) - L0) / norm(L0));
    const double E = test::rotational_energy(b);
    r.energy_deviation = std::fmax(r.energy_deviation, std::fabs(E - E0) / E0);
    if (n <= window) first += E;
    if (n > steps - window) last += E;
    const double w2 = test::body_omega(b).y;
    if (w2 * prev_sign < 0.0) ++r.sign_changes;
    prev_sign = w2;
  });
  r.energy_drift = std::fabs(last - first) / window / E0;
  return r;
}

// 1e5 steps of the torque-free top. L_world is conserved exactly by every
// sub-rotation, so only round-off remains (1e5 steps x ~1e-16 per step, a
// random walk: ~1e-13; assert 1e-12). The energy error of a symplectic
// second-order method stays bounded at O((|omega| dt)^2) times a factor of
// the inertia anisotropy (the modified-Hamiltonian error of the Strang
// splitting, (dt^2/12) x nested brackets of the axis flows, each ~|omega|^2
// x (I3 - I1)/I2); with |omega| dt <= 0.03 that is below 1e-3 x 0.1 = 1e-4.
// No secular drift: the mean energy over the last 10% of the run equals
// the first 10% to 1e-6 (a drifting method would accumulate ~n times the
// per-step error instead).
TEST(RigidBody, AsymmetricTopLongRunConservation) {
  struct Case {
    const char* name;
    Vec3 omega_body;
    double dt;
  };
  const Case cases[] = {{"near the major axis", {1.0, 0.0, 1.0}, 0.02},
                        {"Dzhanibekov flip (intermediate axis)", {0.02, 1.0, 0.02}, 0.03},
                        {"near the minor axis", {1.0, 0.2, 0.1}, 0.03}};
  for (const Case& c : cases) {
    const LongRun r = long_run(c.omega_body, c.dt, 100000);
    std::printf("%-38s |omega|dt %.3f  Omega_2 sign changes %5d  |dL|/|L| %.2e  max|dE|/E %.2e  drift %.2e\n",
                c.name, r.omega_dt, r.sign_changes, r.momentum_drift, r.energy_deviation, r.energy_drift);
    EXPECT_LE(r.momentum_drift, 1e-12) << c.name;
    EXPECT_LE(r.energy_deviation, 1e-4) << c.name;
    EXPECT_LE(r.energy_drift, 1e-6) << c.name;
  }
}

// Torque-free symmetric top (moments I_p, I_p, I_a about the symmetry axis
// a), L&L sec. 33: in the body frame Omega_a is constant and the transverse
// part turns about the axis at Omega_p = Omega_a (I_a - I_p) / I_p; in space
// the symmetry axis precesses about L at |L| / I_p. Closed form at any t.
struct SymmetricTop {
  int axis;
  Vec3 inertia;
  Vec3 omega0;  // body frame, (Omega_j, Omega_k) = (A, 0) at t = 0
  Quat q0;
  Vec3 omega_body(double t) const {
    const int j = (axis + 1) % 3, k = (axis + 2) % 3;
    const double Ip = inertia[j], rate = omega0[axis] * (inertia[axis] - Ip) / Ip;
    Vec3 w;
    w[axis] = omega0[axis];
    w[j] = omega0[j] * std::cos(rate * t);
    w[k] = omega0[j] * std::sin(rate * t);
    return w;
  }
  Vec3 symmetry_axis(double t) const {
    const Mat3 M0 = rotation_matrix(q0);
    const Vec3 L = M0 * hadamard(inertia, omega0);
    Vec3 e;
    e[axis] = 1.0;
    return rotation_matrix(Quat::from_axis_angle(L, norm(L) * t / inertia[(axis + 1) % 3])) * (M0 * e);
  }
  static Vec3 hadamard(const Vec3& a, const Vec3& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
};

SymmetricTop symmetric_top(int axis) {
  SymmetricTop top{axis, {1.0, 1.0, 1.0}, {}, Quat::from_axis_angle({0.2, 1.0, -0.4}, 0.9)};
  top.inertia[axis] = 2.5;  // oblate: a flat ellipsoid spinning about its short axis
  top.omega0[axis] = 1.2;
  top.omega0[(axis + 1) % 3] = 0.6;
  return top;
}

// Max error of body omega and space-frame symmetry axis over a run.
std::pair<double, double> symmetric_top_error(const SymmetricTop& top, double dt, int steps,
                                              const dem::IntegratorOptions& options) {
  Body b = test::spinning_body(top.inertia, top.omega0, top.q0);
  auto state = test::make_state({b});
  double err_omega = 0.0, err_axis = 0.0;
  test::run_steps(
      state, steps, dt, {}, nullptr,
      [&](int n) {
        const Body now = test::read_state(state)[0];
        err_omega = std::fmax(err_omega, max_abs(test::body_omega(now) - top.omega_body(n * dt)));
        Vec3 e;
        e[top.axis] = 1.0;
        err_axis = std::fmax(err_axis, max_abs(rotation_matrix(now.q) * e - top.symmetry_axis(n * dt)));
      },
      options);
  return {err_omega, err_axis};
}

// The closed-form axisymmetric path is exact: after 2e4 steps (t = 400,
// ~100 precession periods) only round-off remains. The conserved L_a and
// |L| walk by ~2e-17 per step (measured: 1e-13 after 2e4 steps); they set
// the precession rates, so the phase error grows as n^2 x 2e-17 x (angle
// per step ~0.04) ~ 3e-10 at most, measured 3e-11; assert 1e-10.
TEST(RigidBody, SymmetricTopExactPathMatchesLandauLifshitz) {
  for (int axis = 0; axis < 3; ++axis) {
    const auto [err_omega, err_axis] = symmetric_top_error(symmetric_top(axis), 0.02, 20000, {});
    std::printf("symmetric top (axis %d), exact path, 2e4 steps: |dOmega| %.2e  |d axis| %.2e\n", axis,
                err_omega, err_axis);
    EXPECT_LE(err_omega, 1e-10) << axis;
    EXPECT_LE(err_axis, 1e-10) << axis;
  }
}

// The general splitting (shortcuts off) on the same symmetric top converges
// to the closed form at second order (t = 10, three steps halving).
TEST(RigidBody, SymmetricTopSplittingPathIsSecondOrder) {
  dem::IntegratorOptions splitting;
  splitting.symmetric_shortcuts = false;
  const SymmetricTop top = symmetric_top(2);
  const double dts[3] = {0.04, 0.02, 0.01};
  double err[3];
  for (int i = 0; i < 3; ++i) {
    const auto e = symmetric_top_error(top, dts[i], static_cast<int>(std::lround(10.0 / dts[i])), splitting);
    err[i] = std::fmax(e.first, e.second);
  }
  for (int i = 0; i < 2; ++i) {
    const double order = std::log2(err[i] / err[i + 1]);
    std::printf("symmetric top, splitting path: dt %.3f -> %.3f  error %.3e -> %.3e  order %.3f\n", dts[i],
                dts[i + 1], err[i], err[i + 1], order);
    EXPECT_GE(order, 1.8);
    EXPECT_LE(order, 2.2);
  }
}

// Independent reference for the orientation of the asymmetric top: classical
// RK4 on dq/dt = q (x) (0, Omega) / 2 and I dOmega/dt = (I Omega) x Omega
// (body frame), step 1e-3 (RK4 error ~1e-12 here, far below the errors
// compared). The integrator's orientation error at t = 10 must fall as dt^2.
struct TopState {
  Quat q;
  Vec3 w;
};
TopState top_rate(const TopState& s) {
  const Vec3 I = kTopInertia;
  const Vec3 Iw{I.x * s.w.x, I.y * s.w.y, I.z * s.w.z};
  const Vec3 c = cross(Iw, s.w);
  const Quat dq = s.q * Quat{0.0, s.w.x, s.w.y, s.w.z};
  return {{0.5 * dq.w, 0.5 * dq.x, 0.5 * dq.y, 0.5 * dq.z}, {c.x / I.x, c.y / I.y, c.z / I.z}};
}
TopState axpy(const TopState& s, double h, const TopState& d) {
  return {{s.q.w + h * d.q.w, s.q.x + h * d.q.x, s.q.y + h * d.q.y, s.q.z + h * d.q.z}, s.w + d.w * h};
}
TopState rk4_top(TopState s, double dt, int steps) {
  for (int n = 0; n < steps; ++n) {
    const TopState k1 = top_rate(s), k2 = top_rate(axpy(s, 0.5 * dt, k1)),
                   k3 = top_rate(axpy(s, 0.5 * dt, k2)), k4 = top_rate(axpy(s, dt, k3));
    s.q.w += dt / 6 * (k1.q.w + 2 * k2.q.w + 2 * k3.q.w + k4.q.w);
    s.q.x += dt / 6 * (k1.q.x + 2 * k2.q.x + 2 * k3.q.x + k4.q.x);
    s.q.y += dt / 6 * (k1.q.y + 2 * k2.q.y + 2 * k3.q.y + k4.q.y);
    s.q.z += dt / 6 * (k1.q.z + 2 * k2.q.z + 2 * k3.q.z + k4.q.z);
    s.w += (k1.w + k2.w * 2.0 + k3.w * 2.0 + k4.w) * (dt / 6);
  }
  return s;
}

TEST(RigidBody, AsymmetricTopOrientationMatchesRungeKutta) {
  const double t_end = 10.0;
  const Quat q0 = Quat::from_axis_angle({0.3, -1.0, 0.5}, 0.7);
  const Vec3 w0{0.2, 1.0, 0.3};  // tumbling near the intermediate axis
  const TopState ref = rk4_top({q0, w0}, 1e-3, 10000);
  // Its own check: the RK4 body rate conserves |L| and E to 1e-10.
  const Body end_ref = test::spinning_body(kTopInertia, ref.w, ref.q);
  const Body start = test::spinning_body(kTopInertia, w0, q0);
  EXPECT_NEAR(test::rotational_energy(end_ref), test::rotational_energy(start), 1e-10);
  EXPECT_LE(max_abs(test::world_momentum(end_ref) - test::world_momentum(start)), 1e-9);
  const double dts[3] = {0.04, 0.02, 0.01};
  double err[3];
  for (int i = 0; i < 3; ++i) {
    auto state = test::make_state({start});
    test::run_steps(state, static_cast<int>(std::lround(t_end / dts[i])), dts[i], {});
    const Body b = test::read_state(state)[0];
    err[i] = std::fmax(quat_distance(b.q, normalized(ref.q)), max_abs(test::body_omega(b) - ref.w));
  }
  for (int i = 0; i < 2; ++i) {
    const double order = std::log2(err[i] / err[i + 1]);
    std::printf("asymmetric top orientation vs RK4: dt %.3f -> %.3f  error %.3e -> %.3e  order %.3f\n",
                dts[i], dts[i + 1], err[i], err[i + 1], order);
    EXPECT_GE(order, 1.8);
    EXPECT_LE(order, 2.2);
  }
}

}  // namespace
}  // namespace sqdem
