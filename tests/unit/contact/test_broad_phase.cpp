// Broad phase and OBB reject against brute force.
#include <gtest/gtest.h>
#include <sqdem/contact/broad_phase.hpp>
#include <sqdem/contact/narrow_phase.hpp>
#include <sqdem/contact/obb.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>

namespace sqdem::contact {
namespace {

using PairSet = std::set<std::pair<int, int>>;

struct Cloud {
  Kokkos::View<Vec3*> x;
  Kokkos::View<double*> r;
};

Cloud random_cloud(int n, double box, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> P(0.0, box), R(0.02, 0.1);
  Cloud c{Kokkos::View<Vec3*>("x", n), Kokkos::View<double*>("r", n)};
  for (int i = 0; i < n; ++i) {
    c.x(i) = {P(rng), P(rng), P(rng)};
    c.r(i) = R(rng);
  }
  return c;
}

// O(N^2) reference with the same criterion |x_j - x_i| < r_i + r_j + skin
// (minimum image written out separately).
PairSet brute_force(const Cloud& c, double skin, const bool periodic[3], double box) {
  PairSet s;
  const int n = static_cast<int>(c.x.extent(0));
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      Vec3 d = c.x(j) - c.x(i);
      for (int k = 0; k < 3; ++k) {
        if (!periodic[k]) continue;
        while (d[k] > 0.5 * box) d[k] -= box;
        while (d[k] < -0.5 * box) d[k] += box;
      }
      const double reach = c.r(i) + c.r(j) + skin;
      if (norm2(d) < reach * reach) s.insert({i, j});
    }
  return s;
}

PairSet listed(const CellListBroadPhase& bp) {
  PairSet s;
  const auto p = bp.pairs();
  for (int k = 0; k < bp.num_pairs(); ++k) {
    EXPECT_LT(p(k).i, p(k).j);
    EXPECT_TRUE(s.insert({p(k).i, p(k).j}).second) << "duplicate pair";
  }
  return s;
}

TEST(BroadPhase, CandidateListEqualsBruteForce) {
  std::mt19937_64 rng(1);
  const double box = 2.0;
  const bool configs[3][3] = {{false, false, false}, {true, true, true}, {true, false, true}};
  for (const auto& per : configs) {
    const Cloud c = random_cloud(1500, box, rng);
    BroadPhaseOptions o;
    o.skin = 0.03;
    o.periodic = {per[0], per[1], per[2]};
    o.lo = {0, 0, 0};
    o.hi = {box, box, box};
    CellListBroadPhase bp(o);
    bp.build(c.x, c.r);
    const PairSet ref = brute_force(c, o.skin, per, box);
    EXPECT_GT(ref.size(), 100u);  // the comparison is not vacuous
    EXPECT_EQ(listed(bp), ref);
  }
}

// With fewer than three cells per periodic direction the 27 neighbour cells
// repeat; every pair must still appear exactly once.
TEST(BroadPhase, SmallPeriodicBoxListsEachPairOnce) {
  std::mt19937_64 rng(2);
  const double box = 0.5;
  const Cloud c = random_cloud(150, box, rng);
  BroadPhaseOptions o;
  o.skin = 0.01;
  o.periodic = {true, true, true};
  o.hi = {box, box, box};
  CellListBroadPhase bp(o);
  bp.build(c.x, c.r);
  const bool per[3] = {true, true, true};
  EXPECT_EQ(listed(bp), brute_force(c, o.skin, per, box));
}

// Rebuild criterion: largest displacement > skin / 2.
TEST(BroadPhase, RebuildWhenDisplacementExceedsHalfSkin) {
  std::mt19937_64 rng(3);
  const Cloud c = random_cloud(200, 1.0, rng);
  BroadPhaseOptions o;
  o.skin = 0.02;
  CellListBroadPhase bp(o);
  EXPECT_TRUE(bp.needs_rebuild(c.x));
  bp.build(c.x, c.r);
  EXPECT_FALSE(bp.needs_rebuild(c.x));
  Kokkos::View<Vec3*> moved("moved", 200);
  Kokkos::deep_copy(moved, c.x);
  moved(17).y += 0.49 * o.skin;
  EXPECT_FALSE(bp.needs_rebuild(moved));
  moved(17).y += 0.02 * o.skin;
  EXPECT_TRUE(bp.needs_rebuild(moved));
}

// OBB: the closed-form projected radii vs projecting all 8 corners.
std::pair<double, double> corner_interval(const Obb& b, const Vec3& axis) {
  double lo = 1e300, hi = -1e300;
  for (int s = 0; s < 8; ++s) {
    const Vec3 local{(s & 1 ? 1 : -1) * b.half.x, (s & 2 ? 1 : -1) * b.half.y, (s & 4 ? 1 : -1) * b.half.z};
    const double v = dot(axis, b.centre + b.R * local);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi};
}

Vec3 axis_of(const Obb& A, const Obb& B, int k) {
  if (k < 3) return A.R.col(k);
  if (k < 6) return B.R.col(k - 3);
  return cross(A.R.col((k - 6) / 3), B.R.col((k - 6) % 3));
}

TEST(Obb, SeparatingAxisAgreesWithCornerProjection) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> P(-1.5, 1.5), E(0.1, 1.0), U(-1, 1);
  int separated = 0, overlapping = 0;
  for (int t = 0; t < 20000; ++t) {
    Obb A{{0, 0, 0},
          rotation_matrix(normalized(Quat{U(rng), U(rng), U(rng), U(rng)})),
          {E(rng), E(rng), E(rng)}};
    Obb B{{P(rng), P(rng), P(rng)},
          rotation_matrix(normalized(Quat{U(rng), U(rng), U(rng), U(rng)})),
          {E(rng), E(rng), E(rng)}};
    const int k = obb_separating_axis(A, B, t % 16 - 1);
    bool any = false;
    for (int a = 0; a < 15; ++a) {
      const Vec3 ax = axis_of(A, B, a);
      if (norm(ax) < 1e-6) continue;
      const auto ia = corner_interval(A, ax), ib = corner_interval(B, ax);
      any = any || ia.second < ib.first || ib.second < ia.first;
    }
    if (k >= 0) {
      ++separated;
      const Vec3 ax = axis_of(A, B, k);
      const auto ia = corner_interval(A, ax), ib = corner_interval(B, ax);
      EXPECT_TRUE(ia.second < ib.first || ib.second < ia.first) << "axis " << k << " does not separate";
    } else {
      ++overlapping;
      EXPECT_FALSE(any) << "missed separating axis";
    }
  }
  EXPECT_GT(separated, 1000);
  EXPECT_GT(overlapping, 1000);
}

// Batch driver: a periodic pair across the boundary is found through the
// minimum image and equals the sphere closed form; counters add up.
TEST(NarrowPhaseBatch, PeriodicSpheresMatchClosedForm) {
  const int n = 2;
  Kokkos::View<Vec3*> x("x", n);
  Kokkos::View<Quat*> q("q", n);
  Kokkos::View<int*> sid("sid", n);
  Kokkos::View<geometry::SuperQuadric*> shapes("shapes", 1);
  Kokkos::View<double*> rad("rad", 1);
  shapes(0).a = shapes(0).b = shapes(0).c = 0.1;
  rad(0) = 0.1;
  x(0) = {0.05, 0.5, 0.5};
  x(1) = {0.97, 0.5, 0.5};  // 0.08 apart through x = 0 in a box of length 1
  Kokkos::View<double*> r("r", n);
  Kokkos::deep_copy(r, 0.1);
  BroadPhaseOptions o;
  o.skin = 0.01;
  o.periodic = {true, false, false};
  o.hi = {1, 1, 1};
  CellListBroadPhase bp(o);
  bp.build(x, r);
  ASSERT_EQ(bp.num_pairs(), 1);
  Kokkos::View<PairState*> st("st", 1);
  Kokkos::View<ContactGeometry*> res("res", 1);
  PeriodicBox box{{1, 1, 1}, {true, false, false}};
  const ContactCounters c = run_narrow_phase(bp.pairs(), 1, {x, q, sid, shapes, rad}, box, st, res);
  EXPECT_EQ(c.pairs, 1);
  EXPECT_EQ(c.contacts, 1);
  EXPECT_EQ(c.failures, 0);
  EXPECT_NEAR(res(0).overlap, 0.2 - 0.08, 1e-14);
  EXPECT_NEAR(res(0).normal.x, -1.0, 1e-14);  // from particle 0 towards the image of 1 at x = -0.03
}

}  // namespace
}  // namespace sqdem::contact

namespace sqdem::contact {
namespace {

// Movers that expire the list get new references and their near unlisted
// pairs appended (CellListBroadPhase::reset_clear_movers); the list must
// then hold every pair that can touch while needs_rebuild() says it is
// valid. Checked by brute force after random further moves of every
// particle up to the allowance (skin/2 from its reference).
TEST(BroadPhase, MoverResetKeepsEveryPairThatCanTouch) {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> N(0.0, 1.0);
  auto unit = [&]() {
    const Vec3 v{N(rng), N(rng), N(rng)};
    return (1.0 / norm(v)) * v;
  };
  const double box = 0.6, skin = 0.02;
  const bool per[3] = {true, false, true};
  int appended = 0, checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Cloud c = random_cloud(800, box, rng);
    BroadPhaseOptions o;
    o.skin = skin;
    o.periodic = {true, false, true};
    o.hi = {box, box, box};
    CellListBroadPhase bp(o);
    bp.build(c.x, c.r);
    // Three movers go 0.9 skin (past the allowance), everyone else up to 0.49 skin.
    std::uniform_int_distribution<int> pick(0, 799);
    std::set<int> movers;
    while (movers.size() < 3) movers.insert(pick(rng));
    for (int i = 0; i < 800; ++i) c.x(i) += (movers.count(i) ? 0.9 : 0.49) * skin * unit();
    ASSERT_TRUE(bp.needs_rebuild(c.x));
    const int before = bp.num_pairs();
    const auto reset = bp.reset_clear_movers(c.x, c.r, {}, {}, -1e30, 8, 1000);
    ASSERT_EQ(reset.movers, 3);
    EXPECT_EQ(bp.num_pairs(), before + reset.added);
    appended += reset.added;
    for (int k = before; k < bp.num_pairs(); ++k) {
      EXPECT_LT(bp.pairs()(k).i, bp.pairs()(k).j);
      EXPECT_TRUE(movers.count(bp.pairs()(k).i) || movers.count(bp.pairs()(k).j))
          << "appended pair of no mover";
    }
    ASSERT_FALSE(bp.needs_rebuild(c.x)) << "the movers' references were not reset";
    const PairSet list = listed(bp);
    const auto ref = bp.reference_positions();
    for (int again = 0; again < 5; ++again) {
      Kokkos::View<Vec3*> moved("moved", 800);
      for (int i = 0; i < 800; ++i) moved(i) = ref(i) + 0.4999 * skin * unit();
      ASSERT_FALSE(bp.needs_rebuild(moved));
      const Cloud m{moved, c.r};
      for (const auto& p : brute_force(m, 0.0, per, box)) {
        ++checked;
        EXPECT_TRUE(list.count(p)) << "touching pair " << p.first << "-" << p.second << " is not listed";
      }
    }
  }
  EXPECT_GT(appended, 0);  // near unlisted particles were found and appended
  EXPECT_GT(checked, 1000);
}

// The broad phase of a cloud in the unit box (not periodic), skin 0.02, built.
CellListBroadPhase built_unit_box(const Cloud& c) {
  BroadPhaseOptions o;
  o.skin = 0.02;
  o.hi = {1, 1, 1};
  CellListBroadPhase bp(o);
  bp.build(c.x, c.r);
  return bp;
}

TEST(BroadPhase, MoverResetDeclinesBelowTheFloorAndForManyMovers) {
  std::mt19937_64 rng(22);
  Cloud c = random_cloud(300, 1.0, rng);
  CellListBroadPhase bp = built_unit_box(c);
  Kokkos::View<Vec3*> moved("moved", 300);
  Kokkos::deep_copy(moved, c.x);
  moved(5).z -= 0.011;  // one mover: reset unless it is below the floor
  EXPECT_EQ(bp.reset_clear_movers(moved, c.r, {}, {}, moved(5).z + 1e-9, 8, 1000).movers, -1);
  for (int i = 0; i < 9; ++i) moved(10 + i).x += 0.011;  // nine more movers than the limit allows
  EXPECT_EQ(bp.reset_clear_movers(moved, c.r, {}, {}, -1e30, 8, 1000).movers, -1);
  EXPECT_TRUE(bp.needs_rebuild(moved));  // nothing was reset
}

// A particle that keeps expiring the list gets resets only while they cost
// less than a rebuild (about 128 passes over the particles since the build).
TEST(BroadPhase, MoverResetsStopWhenARebuildIsCheaper) {
  std::mt19937_64 rng(23);
  Cloud c = random_cloud(300, 1.0, rng);
  CellListBroadPhase bp = built_unit_box(c);
  int resets = 0;
  for (int k = 0; k < 200; ++k) {
    c.x(7).z += 0.011;  // past skin/2 from its last reference every time
    const auto r = bp.reset_clear_movers(c.x, c.r, {}, {}, -1e30, 8, 1000);
    if (r.movers < 0) break;
    ++resets;
  }
  EXPECT_GT(resets, 10);   // a mover alone is cheap to reset ...
  EXPECT_LT(resets, 200);  // ... but not forever
  bp.build(c.x, c.r);      // a rebuild restores the allowance
  EXPECT_EQ(bp.reset_work(), 0);
}

}  // namespace
}  // namespace sqdem::contact
