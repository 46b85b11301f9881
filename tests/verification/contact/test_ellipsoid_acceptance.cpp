// The early acceptance of the ellipsoid common normal and the contact
// certificate of the warm polish (ellipsoid_width.hpp), against independent
// truths:
//  - the constructed common normal u and width of pair_generator.hpp (B is
//    placed so that u is exactly a common normal with that width), for
//    starts off u by 1e-13..3e-3 rad: every acceptance rule (no turn, chord
//    turn, turn <= tol) must leave the normal and the width as close to the
//    truth as the turn <= tol rule alone (polish_accept = 0, the method
//    before the early acceptance);
//  - the same truth after small motions, for the chord turn with a carried
//    inverse Hessian (rule 4, accepted only by rule 1's provable bound);
//  - the inside-outside function of eq. 4 evaluated in long double: the
//    rolling-ball certificate may only call the midpoint inside when it is
//    strictly inside both bodies, for any normal (not just the optimum).
#include <gtest/gtest.h>
#include <sqdem/contact/superquadric_contact.hpp>

#include <cstdio>
#include <vector>

#include "pair_generator.hpp"

namespace sqdem::contact {
namespace {

using testing::Family;

double angle_between(const Vec3& u, const Vec3& v) { return std::atan2(norm(cross(u, v)), dot(u, v)); }

// Ellipsoid families: the warm-path aspect ratios and random triaxial ones
// (axis ratios up to 3, drawn here).
struct EllipsoidFamily {
  const char* name;
  double aspect;  // c / a with a = b; 0: random triaxial
};
const EllipsoidFamily kFamilies[] = {
    {"ellipsoid AR 0.5", 0.5}, {"ellipsoid AR 2", 2.0}, {"ellipsoid AR 3", 3.0}, {"triaxial AR<=3", 0.0}};

geometry::SuperQuadric draw_ellipsoid(const EllipsoidFamily& f, std::mt19937_64& rng) {
  geometry::SuperQuadric q;
  if (f.aspect > 0.0) {
    q.c = f.aspect;
  } else {
    std::uniform_real_distribution<double> A(1.0, 3.0);
    q.b = A(rng);
    q.c = A(rng);
  }
  return testing::scaled_to_unit_dv(q);
}

void draw_pair(const EllipsoidFamily& f, const Vec3& u, double width, std::mt19937_64& rng, PosedShape& A,
               PosedShape& B) {
  std::uniform_real_distribution<double> P(-1.0, 1.0);
  A = make_posed(draw_ellipsoid(f, rng), Vec3{P(rng), P(rng), P(rng)},
                 rotation_matrix(testing::random_rotation(rng)));
  B = make_posed(draw_ellipsoid(f, rng), Vec3{}, rotation_matrix(testing::random_rotation(rng)));
  testing::place_pair(A, B, u, width);
}

// u turned by `angle` about a random axis normal to it.
Vec3 tilted(const Vec3& u, double angle, std::mt19937_64& rng) {
  const Vec3 axis = normalized(cross(u, testing::random_unit(rng)));
  return rotation_matrix(Quat::from_axis_angle(axis, angle)) * u;
}

detail::EllipsoidNormal solve(const PosedShape& A, const PosedShape& B, const Vec3& n0, double accept) {
  const NewtonOptions o;
  return detail::ellipsoid_common_normal(
      detail::ellipsoid_moment(A), detail::ellipsoid_moment(B), detail::ellipsoid_min_axis2(A.shape),
      detail::ellipsoid_min_axis2(B.shape), A.x, B.x, n0, o.polish_tolerance, accept, 12);
}

// d_v = 1, centroids within ~2 of the origin. Errors against the
// constructed truth, per rule, beside the turn <= tol rule alone from the
// same start. Bounds: width 4e-15 absolute, a few ulps of the terms
// h_A + h_B - n.d (each ~1, ulp 2.2e-16) plus the placement's round-off;
// the second-order width error of a normal off by e is S e^2 / 2 with S
// below ~5 here, i.e. < 1e-17 for e <= 1e-9. Normal: 1e-8 rad, ten times
// the acceptance level polish_accept = 1e-9 (rule 1 bounds the remaining
// turn rigorously to first order; rule 2's error is s |y| times a ratio of
// derivatives of the width, measured below 3 for these shapes, printed).
TEST(EllipsoidAcceptance, AcceptedNormalAndWidthMatchConstructedTruth) {
  std::mt19937_64 rng(1212);
  const double accept = NewtonOptions{}.polish_accept;
  for (const EllipsoidFamily& fam : kFamilies) {
    long by_rule[4] = {0, 0, 0, 0};
    double worst_w[4] = {0, 0, 0, 0}, worst_n[4] = {0, 0, 0, 0};
    double worst_w_old = 0.0, worst_n_old = 0.0;
    long turns = 0, turns_old = 0;
    const int n = 4000;
    for (int p = 0; p < n; ++p) {
      const Vec3 u = testing::random_unit(rng);
      const double width = testing::log_uniform(rng, 1e-6, 5e-2);
      PosedShape A, B;
      draw_pair(fam, u, width, rng, A, B);
      const Vec3 n0 = tilted(u, testing::log_uniform(rng, 1e-13, 3e-3), rng);
      const detail::EllipsoidNormal e = solve(A, B, n0, accept);
      const detail::EllipsoidNormal old = solve(A, B, n0, 0.0);
      ASSERT_TRUE(e.converged) << fam.name << " pair " << p;
      ASSERT_TRUE(old.converged) << fam.name << " pair " << p;
      ASSERT_GE(e.rule, 1);
      ASSERT_LE(e.rule, 3);  // 4 needs a carried Hessian
      const double dw = std::fabs(e.width - width), dn = angle_between(e.n, u);
      EXPECT_LT(dw, 4e-15) << fam.name << " pair " << p << " rule " << e.rule;
      EXPECT_LT(dn, 1e-8) << fam.name << " pair " << p << " rule " << e.rule;
      ++by_rule[e.rule];
      worst_w[e.rule] = std::max(worst_w[e.rule], dw);
      worst_n[e.rule] = std::max(worst_n[e.rule], dn);
      worst_w_old = std::max(worst_w_old, std::fabs(old.width - width));
      worst_n_old = std::max(worst_n_old, angle_between(old.n, u));
      turns += e.iterations;
      turns_old += old.iterations;
      // The support points and the residual returned are those of the
      // returned normal: the midpoint certificate relies on it.
      EXPECT_LT(norm(e.support_a - e.support_b - e.width * e.n - e.residual), 1e-14);
    }
    // Each early rule must be taken often, or this test would not test it.
    EXPECT_GT(by_rule[1], n / 10) << fam.name;
    EXPECT_GT(by_rule[2], n / 10) << fam.name;
    std::printf(
        "%-18s rule 1 (no turn) %4ld: |dw| %.1e, angle %.1e | rule 2 (chord) %4ld: %.1e, %.1e | rule 3 %4ld: "
        "%.1e, %.1e | turn<=tol only: %.1e, %.1e | turns %.2f vs %.2f\n",
        fam.name, by_rule[1], worst_w[1], worst_n[1], by_rule[2], worst_w[2], worst_n[2], by_rule[3],
        worst_w[3], worst_n[3], worst_w_old, worst_n_old, static_cast<double>(turns) / n,
        static_cast<double>(turns_old) / n);
  }
}

// The carried chord turn (rule 4): a warm pair's first turn uses the
// inverse Hessian P kept from the last call's full turn, and its end is
// accepted only by rule 1's provable bound. Pairs are solved once (a full
// turn from a start off by 1e-5..3e-3 rad, giving P), then both bodies
// turn by 1e-9..1e-2 rad and B is re-placed so that a new constructed
// normal u' (off the old one by up to the same angle) and width are exact;
// the warm solve starts from the old normal carried by both rotations, as
// warm_polish_contact does. A quarter of the pairs get another pair's P
// (stale or wrong: it may only cost speed). Against the constructed truth,
// with the bounds of the test above (width 4e-15, normal 1e-8 rad = ten
// times the acceptance level, rule 1 being rigorous to first order), for
// every rule, and beside the same start solved without P. Rule 4 must be
// taken for most pairs that moved <= 1e-5 rad (the settled bed's motions),
// or this test would not test it.
TEST(EllipsoidAcceptance, CarriedChordTurnMatchesConstructedTruth) {
  std::mt19937_64 rng(4404);
  const NewtonOptions o;
  for (const EllipsoidFamily& fam : kFamilies) {
    long by_rule[5] = {0, 0, 0, 0, 0}, small = 0, small_rule4 = 0, small_no_full = 0, wrong_p = 0;
    double worst_w = 0.0, worst_n = 0.0, worst_w_plain = 0.0, worst_n_plain = 0.0;
    long turns = 0, turns_plain = 0;
    const int n = 4000;
    TurnHessian other;  // the previous pair's P
    for (int p = 0; p < n; ++p) {
      const Vec3 u = testing::random_unit(rng);
      PosedShape A, B;
      const double width0 = testing::log_uniform(rng, 1e-6, 5e-2);
      draw_pair(fam, u, width0, rng, A, B);
      const Mat3 MA0 = detail::ellipsoid_moment(A), MB0 = detail::ellipsoid_moment(B);
      const double kA = detail::ellipsoid_min_axis2(A.shape), kB = detail::ellipsoid_min_axis2(B.shape);
      const detail::EllipsoidNormal first = detail::ellipsoid_common_normal(
          MA0, MB0, kA, kB, A.x, B.x, tilted(u, testing::log_uniform(rng, 1e-5, 3e-3), rng),
          o.polish_tolerance, o.polish_accept, 12, nullptr, true);
      ASSERT_TRUE(first.converged && first.has_turn_hessian) << fam.name << " pair " << p;
      // The motion: both bodies turn, B moves so that u' is the new common normal.
      const double angle = testing::log_uniform(rng, 1e-9, 1e-2);
      const Mat3 dA = rotation_matrix(Quat::from_axis_angle(testing::random_unit(rng), angle));
      const Mat3 dB = rotation_matrix(Quat::from_axis_angle(testing::random_unit(rng), angle));
      A.R = dA * A.R;
      B.R = dB * B.R;
      const Vec3 u1 = tilted(first.n, angle * testing::log_uniform(rng, 0.1, 1.0), rng);
      // The overlap changes by up to the angle times d_v (a DEM step's relative motion).
      const double width =
          std::max(1e-7, width0 + angle * std::uniform_real_distribution<double>(-1.0, 1.0)(rng));
      testing::place_pair(A, B, u1, width);
      const Vec3 n0 = detail::unit_near_sphere(0.5 * (dA * first.n + dB * first.n));
      const bool stale = p % 4 == 3 && p > 0;
      const TurnHessian P = stale ? other : first.turn_hessian;
      other = first.turn_hessian;
      const Mat3 MA = detail::ellipsoid_moment(A), MB = detail::ellipsoid_moment(B);
      const detail::EllipsoidNormal e = detail::ellipsoid_common_normal(
          MA, MB, kA, kB, A.x, B.x, n0, o.polish_tolerance, o.polish_accept, 12, &P, true);
      const detail::EllipsoidNormal plain = detail::ellipsoid_common_normal(
          MA, MB, kA, kB, A.x, B.x, n0, o.polish_tolerance, o.polish_accept, 12);
      ASSERT_TRUE(e.converged) << fam.name << " pair " << p;
      ASSERT_TRUE(plain.converged) << fam.name << " pair " << p;
      const double dw = std::fabs(e.width - width), dn = angle_between(e.n, u1);
      EXPECT_LT(dw, 4e-15) << fam.name << " pair " << p << " rule " << e.rule << " angle " << angle;
      EXPECT_LT(dn, 1e-8) << fam.name << " pair " << p << " rule " << e.rule << " angle " << angle;
      EXPECT_LT(norm(e.support_a - e.support_b - e.width * e.n - e.residual), 1e-14);
      ++by_rule[e.rule];
      worst_w = std::max(worst_w, dw);
      worst_n = std::max(worst_n, dn);
      worst_w_plain = std::max(worst_w_plain, std::fabs(plain.width - width));
      worst_n_plain = std::max(worst_n_plain, angle_between(plain.n, u1));
      turns += e.iterations;
      turns_plain += plain.iterations;
      if (stale) {
        wrong_p += e.rule == 4 ? 1 : 0;
      } else if (angle <= 1e-5) {
        ++small;
        small_rule4 += e.rule == 4 ? 1 : 0;
        small_no_full += e.rule == 4 || e.rule == 1 ? 1 : 0;
      }
    }
    // Without a full turn (rules 1 and 4; rule 1 alone at the tiniest motions).
    EXPECT_GT(small_no_full, 0.9 * static_cast<double>(small)) << fam.name;
    EXPECT_GT(small_rule4, small / 4) << fam.name;
    std::printf(
        "%-18s rules 1/2/3/4: %ld/%ld/%ld/%ld; moved <= 1e-5 rad: no full turn for %ld of %ld (rule 4: %ld); "
        "another pair's P "
        "accepted %ld; worst |dw| %.1e, angle %.1e (without P %.1e, %.1e); turns %.2f vs %.2f\n",
        fam.name, by_rule[1], by_rule[2], by_rule[3], by_rule[4], small_no_full, small, small_rule4, wrong_p,
        worst_w, worst_n, worst_w_plain, worst_n_plain, static_cast<double>(turns) / n,
        static_cast<double>(turns_plain) / n);
  }
}

// Squared gauge of eq. 4 (n1 = n2 = 2) in long double: < 1 strictly inside.
long double gauge2_ld(const PosedShape& b, const Vec3& y) {
  long double u[3] = {0, 0, 0};
  const long double r[3] = {static_cast<long double>(y.x) - b.x.x, static_cast<long double>(y.y) - b.x.y,
                            static_cast<long double>(y.z) - b.x.z};
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) u[k] += static_cast<long double>(b.R(i, k)) * r[i];
  const long double X = u[0] / b.shape.a, Y = u[1] / b.shape.b, Z = u[2] / b.shape.c;
  return X * X + Y * Y + Z * Z;
}

// The midpoint certificate at arbitrary normals (the constructed common
// normal, or off it by up to 0.5 rad) and widths of both signs down to
// 1e-14: whenever it fires, the midpoint of the two support points is
// strictly inside both bodies by eq. 4 in long double. It must fire for
// most pairs at the common normal with an overlap >= 1e-10 d_v, or the warm
// polish would fall back to the gauges and this test would test nothing.
TEST(EllipsoidAcceptance, MidpointCertificateNeverClaimsAPointOutside) {
  std::mt19937_64 rng(777);
  for (const EllipsoidFamily& fam : kFamilies) {
    long fired = 0, eligible = 0, fired_eligible = 0, outside_gauge = 0;
    for (int p = 0; p < 20000; ++p) {
      const Vec3 u = testing::random_unit(rng);
      const double mag = testing::log_uniform(rng, 1e-14, 1e-1);
      const double width = (p % 4 == 0) ? -mag : mag;
      PosedShape A, B;
      draw_pair(fam, u, width, rng, A, B);
      const bool at_optimum = p % 2 == 1;
      const Vec3 n = at_optimum ? u : tilted(u, testing::log_uniform(rng, 1e-8, 0.5), rng);
      // Evaluate at n itself: accept every normal (no turn), tolerance unbounded.
      const detail::EllipsoidNormal e = detail::ellipsoid_common_normal(
          detail::ellipsoid_moment(A), detail::ellipsoid_moment(B), detail::ellipsoid_min_axis2(A.shape),
          detail::ellipsoid_min_axis2(B.shape), A.x, B.x, n, 1e150, 1e150, 0);
      ASSERT_TRUE(e.converged);
      ASSERT_EQ(e.rule, 1);
      const bool ok = detail::ellipsoid_midpoint_inside(e, detail::ellipsoid_rolling_radius(A.shape),
                                                        detail::ellipsoid_rolling_radius(B.shape));
      const Vec3 m = 0.5 * (e.support_a + e.support_b);
      const bool inside = gauge2_ld(A, m) < 1.0L && gauge2_ld(B, m) < 1.0L;
      if (ok) {
        ++fired;
        EXPECT_TRUE(inside) << fam.name << " pair " << p << " width " << width;
      }
      if (!inside) ++outside_gauge;
      if (at_optimum && width >= 1e-10) {
        ++eligible;
        fired_eligible += ok ? 1 : 0;
      }
    }
    EXPECT_GT(fired_eligible, 0.99 * static_cast<double>(eligible)) << fam.name;
    std::printf(
        "%-18s certificate fired %ld of 20000 (midpoint outside a body: %ld); at the optimum with "
        "overlap >= 1e-10: %ld of %ld\n",
        fam.name, fired, outside_gauge, fired_eligible, eligible);
  }
}

}  // namespace
}  // namespace sqdem::contact
