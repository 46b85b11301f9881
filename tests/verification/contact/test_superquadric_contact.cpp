// Narrow phase vs an independent reference (mtd_reference.hpp: parametric
// surface + pattern searches, no shared code with the Newton solver), plus
// the symmetries every correct contact detection has: A/B swap, rigid
// motion, separated pairs, the analytic sphere answer.
#include <gtest/gtest.h>
#include <sqdem/contact/superquadric_contact.hpp>

#include <cstdio>
#include <vector>

#include "mtd_reference.hpp"
#include "pair_generator.hpp"

namespace sqdem::contact {
namespace {

using testing::Family;

const std::vector<Family>& families() {
  static const std::vector<Family> f = {
      {"ellipsoid AR 0.5", 0.5, false}, {"ellipsoid AR 0.75", 0.75, false},
      {"ellipsoid AR 1.5", 1.5, false}, {"ellipsoid AR 2", 2.0, false},
      {"ellipsoid AR 3", 3.0, false},   {"super-quadric n<=8 AR<=4", 0.0, true}};
  return f;
}

reference::Pose pose_of(const PosedShape& b) { return {b.shape, b.x, b.R}; }

double angle_between(const Vec3& u, const Vec3& v) { return std::atan2(norm(cross(u, v)), dot(u, v)); }

// Overlap and normal vs the reference minimum translation distance. d_v = 1.
// Bounds: after the normal polish the overlap is the local MTD, so it agrees
// with the reference to the reference's search accuracy (angles to 1e-10
// rad, so values to ~1e-15 d_v) plus round-off: measured max relative
// difference 1.4e-12, asserted 1e-9 relative + 1e-12. Normal: measured max
// 5e-8 rad (the reference's pattern search resolves the flat minimum of w
// only to ~sqrt(1e-15)), asserted 1e-6 rad.
TEST(SuperquadricContact, OverlapAndNormalMatchIndependentReference) {
  std::mt19937_64 rng(20261212);
  for (const Family& fam : families()) {
    double worst_rel = 0.0, worst_angle = 0.0, worst_value = 0.0;
    const int pairs = 60;
    for (int p = 0; p < pairs; ++p) {
      PosedShape A, B;
      const double target = testing::log_uniform(rng, 1e-4, 5e-2);
      testing::draw_pair(fam, target, rng, A, B);
      PairState state;
      const ContactGeometry g = superquadric_contact(A, B, state);
      ASSERT_TRUE(g.in_contact) << fam.name << " pair " << p;
      ASSERT_FALSE(g.status & kUnresolved);
      const reference::MtdResult ref = reference::local_mtd(pose_of(A), pose_of(B), g.normal);
      reference::SupportSearch sa, sb;
      const double w_at_normal = reference::width(pose_of(A), pose_of(B), g.normal, sa, sb);
      // The overlap is the width along the reported normal (its definition).
      EXPECT_NEAR(g.overlap, w_at_normal, 1e-9) << fam.name;
      EXPECT_NEAR(g.overlap, ref.depth, 1e-9 * ref.depth + 1e-12) << fam.name << " target " << target;
      EXPECT_LT(angle_between(g.normal, ref.normal), 1e-6) << fam.name;
      worst_rel = std::max(worst_rel, (g.overlap - ref.depth) / ref.depth);
      worst_value = std::max(worst_value, std::fabs(g.overlap - w_at_normal));
      worst_angle = std::max(worst_angle, angle_between(g.normal, ref.normal));
      // The contact point lies between the two surfaces along n.
      EXPECT_LT(std::fabs(dot(g.point - A.support_point(g.normal), g.normal) + 0.5 * g.overlap), 1e-9);
    }
    std::printf(
        "%-26s max (delta - MTD)/MTD = %.2e, max |delta - w_ref(n)| = %.1e, max normal angle to MTD = %.2e "
        "rad\n",
        fam.name.c_str(), worst_rel, worst_value, worst_angle);
  }
}

TEST(SuperquadricContact, SwapAndRigidMotionInvariance) {
  std::mt19937_64 rng(7);
  for (const Family& fam : families()) {
    double worst_point = 0.0;
    for (int p = 0; p < 2000; ++p) {
      PosedShape A, B;
      testing::draw_pair(fam, testing::log_uniform(rng, 1e-4, 5e-2), rng, A, B);
      PairState s1, s2, s3;
      const ContactGeometry ab = superquadric_contact(A, B, s1);
      const ContactGeometry ba = superquadric_contact(B, A, s2);
      ASSERT_TRUE(ab.in_contact && ba.in_contact) << fam.name;
      // Swap: the problem is symmetric (lambda -> 1/lambda), so only round-off differs.
      EXPECT_NEAR(ab.overlap, ba.overlap, 1e-10 + 1e-7 * ab.overlap) << fam.name;
      EXPECT_LT(norm(ab.normal + ba.normal), 1e-7) << fam.name;
      // The contact point takes its tangential position from the midway point,
      // which is converged only to 1e-4 relative once contact is certain
      // (midway_converged), and the A-B and B-A iterations stop at different
      // iterates: bound 1e-4 d_v (measured max printed below).
      EXPECT_LT(norm(ab.point - ba.point), 1e-4) << fam.name;
      worst_point = std::max(worst_point, norm(ab.point - ba.point));
      // Rigid motion of both bodies: y = Q x + t.
      const Mat3 Q = rotation_matrix(testing::random_rotation(rng));
      const Vec3 t = testing::random_unit(rng) * 3.0;
      PosedShape A2 = A, B2 = B;
      A2.x = Q * A.x + t;
      A2.R = Q * A.R;
      B2.x = Q * B.x + t;
      B2.R = Q * B.R;
      const ContactGeometry moved = superquadric_contact(A2, B2, s3);
      ASSERT_TRUE(moved.in_contact);
      EXPECT_NEAR(moved.overlap, ab.overlap, 1e-10 + 1e-7 * ab.overlap) << fam.name;
      EXPECT_LT(norm(moved.normal - Q * ab.normal), 1e-7) << fam.name;
      EXPECT_LT(norm(moved.point - (Q * ab.point + t)), 1e-4) << fam.name;
      worst_point = std::max(worst_point, norm(moved.point - (Q * ab.point + t)));
    }
    std::printf("%-26s max contact-point change under swap / rigid motion = %.1e d_v\n", fam.name.c_str(),
                worst_point);
  }
}

TEST(SuperquadricContact, SeparatedPairsReportNoContact) {
  std::mt19937_64 rng(11);
  for (const Family& fam : families()) {
    for (int p = 0; p < 2000; ++p) {
      PosedShape A, B;
      const Vec3 u = testing::random_unit(rng);
      testing::draw_pair(fam, 0.0, rng, A, B);
      const double gap = testing::log_uniform(rng, 1e-4, 5e-2);
      testing::place_pair(A, B, u, -gap);
      PairState state;
      const ContactGeometry g = superquadric_contact(A, B, state);
      EXPECT_FALSE(g.in_contact) << fam.name << " gap " << gap;
      EXPECT_FALSE(g.status & kUnresolved);
      if (p < 50) {  // certificate from the independent reference: u separates
        reference::SupportSearch sa, sb;
        EXPECT_LT(reference::width(pose_of(A), pose_of(B), u, sa, sb), 0.0);
      }
    }
  }
}

// Spheres through Newton (short path disabled) equal the closed form
// delta = r_A + r_B - |d|, n = d/|d|.
TEST(SuperquadricContact, SphereThroughNewtonEqualsAnalytic) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> R(0.2, 1.0);
  NewtonOptions opt;
  opt.sphere_short_path = false;
  for (int p = 0; p < 2000; ++p) {
    geometry::SuperQuadric qa, qb;
    qa.a = qa.b = qa.c = R(rng);
    qb.a = qb.b = qb.c = R(rng);
    const Vec3 u = testing::random_unit(rng);
    const double delta = testing::log_uniform(rng, 1e-4, 5e-2) * 2.0 * qa.a;
    const PosedShape A = make_posed(qa, Vec3{0.1, 0.2, 0.3}, rotation_matrix(testing::random_rotation(rng)));
    const PosedShape B =
        make_posed(qb, A.x + (qa.a + qb.a - delta) * u, rotation_matrix(testing::random_rotation(rng)));
    PairState state;
    const ContactGeometry g = superquadric_contact(A, B, state, opt);
    const ContactGeometry exact = sphere_sphere(A.x, qa.a, B.x, qb.a);
    ASSERT_TRUE(g.in_contact);
    EXPECT_NEAR(g.overlap, delta, 1e-12);
    EXPECT_NEAR(exact.overlap, delta, 1e-12);
    EXPECT_LT(norm(g.normal - u), 1e-9);
    EXPECT_LT(norm(g.point - exact.point), 1e-9);
  }
}

// Blocky shapes (n = 8) face to face, tilted by 1e-8..1e-2 rad: the flat
// faces make the contact point ill-determined, yet the solve must converge
// (possibly via a fallback) and the overlap match the reference.
TEST(SuperquadricContact, NearlyParallelFlatFacesConverge) {
  std::mt19937_64 rng(5);
  geometry::SuperQuadric cube;
  cube.n1 = cube.n2 = 8.0;
  cube = testing::scaled_to_unit_dv(cube);
  std::uniform_real_distribution<double> P(-0.3, 0.3);
  double worst = 0.0;
  int fallbacks = 0;
  for (int p = 0; p < 25; ++p) {
    const double tilt = testing::log_uniform(rng, 1e-8, 1e-2);
    const Mat3 Rb = rotation_matrix(Quat::from_axis_angle(testing::random_unit(rng), tilt));
    PosedShape A = make_posed(cube, Vec3{}, Mat3::identity());
    PosedShape B = make_posed(cube, Vec3{P(rng) * cube.a, P(rng) * cube.b, 0.0}, Rb);
    const double target = testing::log_uniform(rng, 1e-4, 5e-2);
    testing::place_pair(A, B, Vec3{0, 0, 1}, target);
    PairState state;
    const ContactGeometry g = superquadric_contact(A, B, state);
    ASSERT_FALSE(g.status & kUnresolved) << "tilt " << tilt;
    ASSERT_TRUE(g.in_contact);
    const reference::MtdResult ref = reference::local_mtd(pose_of(A), pose_of(B), g.normal);
    // By construction z is a common normal with width `target` (exact up to
    // round-off): measured |delta - target| <= 4e-13, asserted 1e-11. The
    // reference maximises n.x over a nearly flat face, so its support values
    // and width err low by up to 3.5e-9 (measured): asserted one-sided 1e-8.
    EXPECT_NEAR(g.overlap, target, 1e-11) << "tilt " << tilt;
    EXPECT_LE(ref.depth, g.overlap + 1e-12) << "tilt " << tilt;
    EXPECT_LE(g.overlap - ref.depth, 1e-8) << "tilt " << tilt;
    worst = std::max(worst, std::fabs(g.overlap - target) / target);
    fallbacks += (g.status & (kFallbackCold | kFallbackMorph | kFallbackRobust)) ? 1 : 0;
  }
  std::printf("flat faces: max |delta - exact|/exact = %.2e, fallbacks %d of 25\n", worst, fallbacks);
}

// Super-quadric on a plane: the overlap is the depth of the support point
// along -m, checked against the reference's parametric maximisation.
TEST(SuperquadricContact, PlaneContactIsDeepestSupportPoint) {
  std::mt19937_64 rng(9);
  for (const Family& fam : families()) {
    for (int p = 0; p < 100; ++p) {
      const PosedShape A = make_posed(testing::draw_shape(fam, rng), Vec3{0, 0, 0.3},
                                      rotation_matrix(testing::random_rotation(rng)));
      const Vec3 m = testing::random_unit(rng);
      reference::SupportSearch s;
      const double reach = reference::support_value(A.shape, transpose_times(A.R, -m), s);
      const double delta = testing::log_uniform(rng, 1e-4, 5e-2);
      const Vec3 p0 = A.x - (reach - delta) * m;
      const ContactGeometry g = superquadric_plane(A, p0, m);
      ASSERT_TRUE(g.in_contact);
      EXPECT_NEAR(g.overlap, delta, 1e-9) << fam.name;
      EXPECT_LT(norm(g.normal + m), 1e-15);
      const ContactGeometry miss = superquadric_plane(A, A.x - (reach + delta) * m, m);
      EXPECT_FALSE(miss.in_contact);
    }
  }
}

}  // namespace
}  // namespace sqdem::contact
