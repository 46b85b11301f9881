// The warm polish path (superquadric_contact.hpp: warm_polish_contact) against
// the full method run cold on the same configuration, and against the
// independent reference (mtd_reference.hpp), after many small rigid motions
// of a pair in contact; plus the two ways a stored contact goes stale: the
// pair separates, or the contact jumps to another place.
#include <gtest/gtest.h>
#include <sqdem/contact/superquadric_contact.hpp>
#include <sqdem/geometry/support.hpp>

#include <cstdio>
#include <vector>

#include "mtd_reference.hpp"
#include "pair_generator.hpp"

namespace sqdem::contact {
namespace {

using testing::Family;

const std::vector<Family>& families() { return testing::warm_path_families(); }

double angle_between(const Vec3& u, const Vec3& v) { return std::atan2(norm(cross(u, v)), dot(u, v)); }

// Rigid motion of one step: turn about a random axis through the centroid,
// and shift.
void move(PosedShape& b, double angle, double shift, std::mt19937_64& rng) {
  b.R = rotation_matrix(Quat::from_axis_angle(testing::random_unit(rng), angle)) * b.R;
  b.x += shift * testing::random_unit(rng);
}

// 40 steps of DEM-like motion (both bodies turn by 1e-4..3e-3 rad, B shifts
// by up to 1e-4 d_v per step, d_v = 1), the pair state carried. Each warm
// result must equal a cold solve of the same configuration: both are the
// local minimum of the width near the same normal, converged to the same
// polish tolerance, so they differ by round-off of w = h_A + h_B - n.d
// (~1e-16 d_v per term) and by the width error left by a 1e-6 rad stop
// (~R 1e-12): asserted 1e-9 relative + 1e-12 d_v, the bound of the
// reference test (test_superquadric_contact.cpp); normals 1e-6 rad.
// A random pair of the family placed in contact (overlap 1e-4..1e-2 of the
// size along a random direction u, returned) and solved, so that `state`
// holds a contact; then pulled apart along u to a gap of 1e-6..max_gap.
// False if the first solve found no contact.
bool touch_then_separate(const Family& fam, double max_gap, std::mt19937_64& rng, PosedShape& A,
                         PosedShape& B, PairState& state, Vec3& u) {
  u = testing::random_unit(rng);
  testing::draw_pair(fam, 0.0, rng, A, B);
  testing::place_pair(A, B, u, testing::log_uniform(rng, 1e-4, 1e-2));
  if (!superquadric_contact(A, B, state).in_contact) return false;
  testing::place_pair(A, B, u, -testing::log_uniform(rng, 1e-6, max_gap));
  return true;
}

TEST(WarmPolish, AgreesWithColdSolveAfterManySmallMotions) {
  std::mt19937_64 rng(314159);
  for (const Family& fam : families()) {
    long calls = 0, polished = 0, compared = 0;
    double worst_rel = 0.0, worst_angle = 0.0;
    for (int p = 0; p < 150; ++p) {
      PosedShape A, B;
      testing::draw_pair(fam, testing::log_uniform(rng, 2e-3, 5e-2), rng, A, B);
      PairState state;
      superquadric_contact(A, B, state);
      const double angle = testing::log_uniform(rng, 1e-4, 3e-3);
      for (int step = 0; step < 40; ++step) {
        move(A, angle, 0.0, rng);
        move(B, angle, 1e-4 * std::uniform_real_distribution<double>(0.0, 1.0)(rng), rng);
        const ContactGeometry warm = superquadric_contact(A, B, state);
        PairState fresh;
        const ContactGeometry cold = superquadric_contact(A, B, fresh);
        ++calls;
        polished += (warm.status & kWarmPolish) ? 1 : 0;
        ASSERT_FALSE(warm.status & kUnresolved);
        ASSERT_EQ(warm.in_contact, cold.in_contact) << fam.name << " pair " << p << " step " << step;
        if (!cold.in_contact) continue;
        ++compared;
        EXPECT_NEAR(warm.overlap, cold.overlap, 1e-9 * cold.overlap + 1e-12) << fam.name;
        EXPECT_LT(angle_between(warm.normal, cold.normal), 1e-6) << fam.name;
        // The contact point lies in the middle of the overlap along n.
        EXPECT_LT(std::fabs(dot(warm.point - A.support_point(warm.normal), warm.normal) + 0.5 * warm.overlap),
                  1e-9);
        worst_rel = std::max(worst_rel, std::fabs(warm.overlap - cold.overlap) / cold.overlap);
        worst_angle = std::max(worst_angle, angle_between(warm.normal, cold.normal));
      }
    }
    // Most calls must take the new path, or this test would not test it.
    EXPECT_GT(polished, calls / 2) << fam.name;
    std::printf(
        "%-26s warm polish %ld of %ld calls; max |warm - cold|/cold = %.1e, max angle %.1e rad (%ld)\n",
        fam.name.c_str(), polished, calls, worst_rel, worst_angle, compared);
  }
}

// Warm results after motion against the independent reference MTD (same
// bound as the cold solve in test_superquadric_contact.cpp).
TEST(WarmPolish, MatchesIndependentReferenceAfterMotion) {
  std::mt19937_64 rng(2718);
  for (const Family& fam : families()) {
    double worst = 0.0;
    for (int p = 0; p < 25; ++p) {
      PosedShape A, B;
      testing::draw_pair(fam, testing::log_uniform(rng, 2e-3, 5e-2), rng, A, B);
      PairState state;
      superquadric_contact(A, B, state);
      ContactGeometry g;
      for (int step = 0; step < 20; ++step) {
        move(A, 1e-3, 0.0, rng);
        move(B, 1e-3, 5e-5, rng);
        g = superquadric_contact(A, B, state);
      }
      if (!g.in_contact) continue;
      const reference::MtdResult ref =
          reference::local_mtd({A.shape, A.x, A.R}, {B.shape, B.x, B.R}, g.normal);
      EXPECT_NEAR(g.overlap, ref.depth, 1e-9 * ref.depth + 1e-12) << fam.name;
      EXPECT_LT(angle_between(g.normal, ref.normal), 1e-6) << fam.name;
      worst = std::max(worst, std::fabs(g.overlap - ref.depth) / ref.depth);
    }
    std::printf("%-26s after 20 warm steps: max |delta - MTD|/MTD = %.1e\n", fam.name.c_str(), worst);
  }
}

// A pair in contact is pulled apart along a separating direction by a gap
// of 1e-6..1e-2 d_v in one step: the warm call must report no contact
// (certified by the placement: u separates, pair_generator.hpp). When the
// warm polish itself decides the separation (a negative width along the
// polished normal), the direction it stores must show a gap when checked
// with the general support function of support.hpp (nested p-norms, not the
// n1 = n2 kernels the polish uses), and most such calls must be decided
// there, or the test would not test that path.
TEST(WarmPolish, SeparatedPairIsNotReportedFromStaleState) {
  std::mt19937_64 rng(99);
  for (const Family& fam : families()) {
    int decided_by_polish = 0;
    for (int p = 0; p < 400; ++p) {
      PosedShape A, B;
      PairState state;
      Vec3 u;
      ASSERT_TRUE(touch_then_separate(fam, 1e-2, rng, A, B, state, u));
      const ContactGeometry g = superquadric_contact(A, B, state);
      EXPECT_FALSE(g.in_contact) << fam.name;
      EXPECT_FALSE(g.status & kUnresolved);
      EXPECT_FALSE(state.valid);
      if (!(g.status & kWarmPolish)) continue;
      ++decided_by_polish;
      ASSERT_TRUE(state.has_separation) << fam.name;
      const Vec3 n = A.R * state.separation_in_a();
      const double gap = dot(n, B.x - A.x) - geometry::support_function(A.shape, transpose_times(A.R, n)) -
                         geometry::support_function(B.shape, transpose_times(B.R, -n));
      EXPECT_GT(gap, 0.0) << fam.name << " pair " << p;
    }
    std::printf("%-26s pulled-apart pairs decided by the warm polish: %d of 400\n", fam.name.c_str(),
                decided_by_polish);
    EXPECT_GT(decided_by_polish, 200) << fam.name;
  }
}

// Touching again after separation: a pair in contact is pulled apart (the
// warm polish certifies the gap), then, after a small turn of B, pushed back
// into contact along the same direction. The state still holds the last
// midway point and normal, and the call restarts the warm polish from them.
// Its result must equal a cold solve of the same configuration (bounds of
// AgreesWithColdSolveAfterManySmallMotions: 1e-9 relative + 1e-12 d_v,
// 1e-6 rad), and most such calls must be decided by the restart, or the
// test would not test that path. Super-quadric families only (ellipsoid
// pairs keep their own path, no restart).
TEST(WarmPolish, RestartAfterSeparationEqualsColdSolve) {
  std::mt19937_64 rng(2718);
  for (const Family& fam : families()) {
    if (!fam.superquadric && fam.exponent == 2.0) continue;
    int tried = 0, restarted = 0;
    double worst_rel = 0.0, worst_angle = 0.0;
    for (int p = 0; p < 300; ++p) {
      PosedShape A, B;
      PairState state;
      Vec3 u;
      ASSERT_TRUE(touch_then_separate(fam, 1e-3, rng, A, B, state, u));
      const ContactGeometry apart = superquadric_contact(A, B, state);
      ASSERT_FALSE(apart.in_contact);
      if (!(apart.status & kWarmPolish)) continue;  // separated by the full method: no normal kept
      ++tried;
      B.R = rotation_matrix(Quat::from_axis_angle(testing::random_unit(rng), 1e-3)) * B.R;
      testing::place_pair(A, B, u, testing::log_uniform(rng, 1e-4, 1e-2));
      const ContactGeometry warm = superquadric_contact(A, B, state);
      PairState fresh;
      const ContactGeometry cold = superquadric_contact(A, B, fresh);
      ASSERT_TRUE(cold.in_contact);
      ASSERT_TRUE(warm.in_contact) << fam.name << " pair " << p;
      ASSERT_FALSE(warm.status & kUnresolved);
      EXPECT_NEAR(warm.overlap, cold.overlap, 1e-9 * cold.overlap + 1e-12) << fam.name << " pair " << p;
      EXPECT_LT(angle_between(warm.normal, cold.normal), 1e-6) << fam.name << " pair " << p;
      EXPECT_TRUE(state.valid);
      restarted += (warm.status & kWarmPolish) ? 1 : 0;
      worst_rel = std::max(worst_rel, std::fabs(warm.overlap - cold.overlap) / cold.overlap);
      worst_angle = std::max(worst_angle, angle_between(warm.normal, cold.normal));
    }
    std::printf("%-26s touching again: %d of %d decided by the restarted polish, max rel %.1e, angle %.1e\n",
                fam.name.c_str(), restarted, tried, worst_rel, worst_angle);
    EXPECT_GT(tried, 150) << fam.name;
    EXPECT_GT(restarted, tried / 2) << fam.name;
  }
}

// The contact jumps: B is re-oriented at random and placed in contact along
// another random direction. The warm call must find the new contact, equal
// to a cold solve (bounds as above), whether the polish converges there
// from the stale normal or gives up to the full method.
TEST(WarmPolish, JumpedContactEqualsColdSolve) {
  std::mt19937_64 rng(4242);
  for (const Family& fam : families()) {
    int misses = 0;
    for (int p = 0; p < 300; ++p) {
      PosedShape A, B;
      testing::draw_pair(fam, testing::log_uniform(rng, 1e-4, 5e-2), rng, A, B);
      PairState state;
      ASSERT_TRUE(superquadric_contact(A, B, state).in_contact);
      B.R = rotation_matrix(testing::random_rotation(rng));
      testing::place_pair(A, B, testing::random_unit(rng), testing::log_uniform(rng, 1e-4, 5e-2));
      const ContactGeometry warm = superquadric_contact(A, B, state);
      PairState fresh;
      const ContactGeometry cold = superquadric_contact(A, B, fresh);
      ASSERT_TRUE(cold.in_contact);
      ASSERT_TRUE(warm.in_contact) << fam.name;
      EXPECT_NEAR(warm.overlap, cold.overlap, 1e-9 * cold.overlap + 1e-12) << fam.name;
      EXPECT_LT(angle_between(warm.normal, cold.normal), 1e-6) << fam.name;
      misses += (warm.status & kWarmMiss) ? 1 : 0;
    }
    std::printf("%-26s jumped contacts: %d of 300 sent on to the full method\n", fam.name.c_str(), misses);
  }
}

}  // namespace
}  // namespace sqdem::contact
