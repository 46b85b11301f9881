// The separation certificate (superquadric_contact.hpp): a pair found apart
// stores a separating direction; the next call reports it apart without a
// solve while the gap n.(x_B - x_A) - h_A(n) - h_B(-n) along the carried
// direction stays positive. Checked here: it never fires for touching pairs
// (independent truth: a point strictly inside both bodies by the
// inside-outside function f of eq. 4), it fires for most separated ones
// (or the test would not test it), and it is invariant under a rigid motion
// of the whole pair (support functions rotate with the body).
#include <gtest/gtest.h>
#include <sqdem/contact/superquadric_contact.hpp>

#include <cstdio>
#include <vector>

#include "pair_generator.hpp"

namespace sqdem::contact {
namespace {

using testing::Family;

const std::vector<Family>& families() { return testing::warm_path_families(); }

void turn(PosedShape& b, double angle, std::mt19937_64& rng) {
  b.R = rotation_matrix(Quat::from_axis_angle(testing::random_unit(rng), angle)) * b.R;
}

// Each pair approaches along a fixed direction u from a gap ~g0 to an
// overlap ~g0 and back (60 steps of g0 / 15, g0 = 1e-5..1e-2 d_v; the width
// is never 0, where touching would be decided by round-off), both bodies
// turning by 1e-4..3e-3 rad per step, the
// state carried: the first touching step follows a separated one with an
// overlap below one step, the hardest case for a stale direction.
// Truth for width w > 0: m = s_A(u) - (w/2) u lies on the segment between
// the support points s_A(u) and s_B(-u) = s_A(u) - w u (pair_generator.hpp),
// so strictly inside both convex bodies; asserted with f_A(m), f_B(m) < 0
// (eq. 4, not the support functions the certificate uses). For w < 0 the
// plane normal to u separates the bodies: no contact may be reported.
TEST(SeparationCertificate, NeverFiresForTouchingPairsDuringApproach) {
  std::mt19937_64 rng(2718);
  for (const Family& fam : families()) {
    long separated_calls = 0, certified = 0, touching_calls = 0;
    for (int p = 0; p < 150; ++p) {
      PosedShape A, B;
      const Vec3 u = testing::random_unit(rng);
      testing::draw_pair(fam, 0.0, rng, A, B);
      const double g0 = testing::log_uniform(rng, 1e-5, 1e-2);
      const double angle = testing::log_uniform(rng, 1e-4, 3e-3);
      PairState state;
      for (int step = 0; step <= 60; ++step) {
        const int k = step <= 30 ? step : 60 - step;
        const double width = g0 * (k - 14.5) / 15.0;  // never 0: |w| >= g0 / 30
        turn(A, angle, rng);
        turn(B, angle, rng);
        testing::place_pair(A, B, u, width);
        const ContactGeometry g = superquadric_contact(A, B, state);
        ASSERT_FALSE(g.status & kUnresolved) << fam.name;
        if (width < 0.0) {
          ++separated_calls;
          certified += (g.status & kSeparationCertificate) ? 1 : 0;
          EXPECT_FALSE(g.in_contact) << fam.name << " pair " << p << " step " << step;
          continue;
        }
        const Vec3 m = A.support_point(u) - (0.5 * width) * u;
        const bool inside_both = geometry::inside_outside(A.shape, A.to_body(m)) < 0.0 &&
                                 geometry::inside_outside(B.shape, B.to_body(m)) < 0.0;
        if (!inside_both) continue;  // round-off at the smallest widths: no independent truth
        ++touching_calls;
        EXPECT_FALSE(g.status & kSeparationCertificate) << fam.name << " pair " << p << " step " << step;
        EXPECT_TRUE(g.in_contact) << fam.name << " pair " << p << " step " << step;
      }
    }
    std::printf("%-26s touching calls %5ld, separated calls %5ld, certified %5.1f%%\n", fam.name.c_str(),
                touching_calls, separated_calls, 100.0 * certified / separated_calls);
    // Most touching steps must have an independent truth, and most separated
    // steps after the first must be decided by the certificate (the first
    // call of each pair has none; pairs whose gap closes below the midway
    // normal's error fall back to the full method, which is exact anyway).
    EXPECT_GT(touching_calls, 150 * 25) << fam.name;
    EXPECT_GT(certified, separated_calls / 2) << fam.name;
  }
}

// A rigid motion of the whole pair (rotation Q about the origin and a
// translation) leaves every gap unchanged: h_{QA}(Q n) = h_A(n). The
// direction is carried in the body frames, so a certified pair stays
// certified, here after a large rotation, where a direction kept in the
// world frame would be wrong.
TEST(SeparationCertificate, InvariantUnderRigidMotionOfThePair) {
  std::mt19937_64 rng(1618);
  for (const Family& fam : families()) {
    int certified = 0;
    for (int p = 0; p < 200; ++p) {
      PosedShape A, B;
      testing::draw_pair(fam, -testing::log_uniform(rng, 1e-2, 1e-1), rng, A, B);
      PairState state;
      ASSERT_FALSE(superquadric_contact(A, B, state).in_contact);
      if (!state.has_separation) continue;  // OBB or bounding-sphere reject: no direction stored
      // Was the stored direction a certificate in the first place?
      PairState probe = state;
      if (!(superquadric_contact(A, B, probe).status & kSeparationCertificate)) continue;
      const Mat3 Q = rotation_matrix(testing::random_rotation(rng));
      const Vec3 shift = testing::random_unit(rng);
      A.R = Q * A.R;
      B.R = Q * B.R;
      A.x = Q * A.x + shift;
      B.x = Q * B.x + shift;
      const ContactGeometry g = superquadric_contact(A, B, state);
      EXPECT_TRUE(g.status & kSeparationCertificate) << fam.name << " pair " << p;
      EXPECT_FALSE(g.in_contact);
      ++certified;
    }
    EXPECT_GT(certified, 100) << fam.name;
  }
}

}  // namespace
}  // namespace sqdem::contact
