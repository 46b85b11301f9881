// The carried gap of the batch narrow phase (narrow_phase.hpp): a separated
// pair of ellipsoids is decided apart without any evaluation while both
// bodies' travel since its last certificate stays below the certified gap.
// Checked against independent truths:
//  - the constructed width of pair_generator.hpp (B is placed so that u is
//    exactly a common normal with that width; width < 0: a plane normal to
//    u separates the bodies): a pair decided by the carried gap must have a
//    negative width, and a cold solve (fresh state, no certificate, no
//    warm start) must find it apart too;
//  - the batch's contact decisions equal the cold solve's and the
//    constructed width's for every pair and step (nothing stale, whatever
//    path decided the pair).
// Pairs approach from a gap g0 to an overlap g0 and back (60 steps of
// g0 / 15, g0 = 1e-5..1e-1 d_v, so the first touching step follows a
// separated one with an overlap below one step), both bodies turning by
// 1e-6..3e-3 rad per step, A drifting too: budgets are spent on the way
// in, the hardest case for a stale gap (budgets from certificates and,
// for a third of the pairs starting 0.3 d_v further out, from OBB axes). The carried gap must decide a good
// share of the separated calls, or this test would not test it. Also: every
// budget is forgotten when the particle count or the states view changes.
#include <gtest/gtest.h>
#include <sqdem/contact/narrow_phase.hpp>

#include <cstdio>
#include <vector>

#include "pair_generator.hpp"

namespace sqdem::contact {
namespace {

geometry::SuperQuadric ellipsoid(double b, double c) {
  geometry::SuperQuadric q;
  q.b = b;
  q.c = c;
  return testing::scaled_to_unit_dv(q);
}

struct PairSetup {
  int pairs = 0;
  Kokkos::View<Vec3*> x;
  Kokkos::View<Quat*> q;
  Kokkos::View<int*> sid;
  Kokkos::View<geometry::SuperQuadric*> shapes;
  Kokkos::View<double*> rad;
  Kokkos::View<CandidatePair*> list;
  Kokkos::View<PairState*> states;
  Kokkos::View<ContactGeometry*> results;
  NarrowPhaseParticles particles() const { return {x, q, sid, shapes, rad}; }
};

// Pair p is particles (2p, 2p + 1), its A near (10 p, 0, 0): pairs never meet.
PairSetup make_setup(int pairs, std::mt19937_64& rng) {
  PairSetup s;
  s.pairs = pairs;
  const geometry::SuperQuadric kinds[4] = {ellipsoid(1.0, 2.0), ellipsoid(1.0, 0.5), ellipsoid(1.7, 2.6),
                                           ellipsoid(1.0, 1.0)};
  s.shapes = Kokkos::View<geometry::SuperQuadric*>("shapes", 4);
  s.rad = Kokkos::View<double*>("rad", 4);
  for (int k = 0; k < 4; ++k) {
    s.shapes(k) = kinds[k];
    s.rad(k) = geometry::bounding_radius(kinds[k]);
  }
  s.x = Kokkos::View<Vec3*>("x", 2 * pairs);
  s.q = Kokkos::View<Quat*>("q", 2 * pairs);
  s.sid = Kokkos::View<int*>("sid", 2 * pairs);
  s.list = Kokkos::View<CandidatePair*>("pairs", pairs);
  for (int p = 0; p < pairs; ++p) {
    s.x(2 * p) = Vec3{10.0 * p, 0.0, 0.0};
    s.q(2 * p) = testing::random_rotation(rng);
    s.q(2 * p + 1) = testing::random_rotation(rng);
    s.sid(2 * p) = static_cast<int>(rng() % 3);  // A an ellipsoid, B any (the sphere too)
    s.sid(2 * p + 1) = static_cast<int>(rng() % 4);
    s.list(p) = {2 * p, 2 * p + 1};
  }
  s.states = Kokkos::View<PairState*>("states", pairs);
  s.results = Kokkos::View<ContactGeometry*>("results", pairs);
  return s;
}

PosedShape posed(const PairSetup& s, int i) {
  return make_posed(s.shapes(s.sid(i)), s.x(i), rotation_matrix(s.q(i)));
}

void turn(Quat& q, double angle, std::mt19937_64& rng) {
  q = normalized(Quat::from_axis_angle(testing::random_unit(rng), angle) * q);
}

TEST(CarriedGap, NeverDecidesATouchingPairApart) {
  std::mt19937_64 rng(8080);
  const int pairs = 400;
  PairSetup s = make_setup(pairs, rng);
  std::vector<Vec3> u(pairs);
  std::vector<double> g0(pairs), angle(pairs);
  for (std::size_t p = 0; p < u.size(); ++p) {
    u[p] = testing::random_unit(rng);
    g0[p] = testing::log_uniform(rng, 1e-5, 1e-1);
    angle[p] = testing::log_uniform(rng, 1e-6, 3e-3);
  }
  NarrowPhaseWorkspace workspace;
  workspace.carry_gaps = true;
  const NewtonOptions opt;
  long separated = 0, by_gap = 0, by_gap_obb = 0, by_certificate = 0, touching = 0;
  for (int step = 0; step <= 60; ++step) {
    const int k = step <= 30 ? step : 60 - step;
    std::vector<double> width(u.size());
    for (int p = 0; p < pairs; ++p) {
      const std::size_t P = static_cast<std::size_t>(p);
      width[P] = g0[P] * (k - 14.5) / 15.0;               // never 0: |w| >= g0 / 30
      if (p % 3 == 0) width[P] -= 0.3 * (30 - k) / 30.0;  // from 0.3 d_v further, past the OBB tests
      turn(s.q(2 * p), angle[P], rng);
      turn(s.q(2 * p + 1), angle[P], rng);
      s.x(2 * p) += 0.02 * g0[P] * testing::random_unit(rng);
      PosedShape A = posed(s, 2 * p);
      PosedShape B = posed(s, 2 * p + 1);
      testing::place_pair(A, B, u[P], width[P]);
      s.x(2 * p + 1) = B.x;
    }
    const ContactCounters c =
        run_narrow_phase(s.list, pairs, s.particles(), PeriodicBox{}, s.states, s.results, opt, workspace);
    ASSERT_EQ(c.failures, 0);
    for (int p = 0; p < pairs; ++p) {
      const std::size_t P = static_cast<std::size_t>(p);
      const ContactGeometry& g = s.results(p);
      PairState fresh;
      const ContactGeometry cold = superquadric_contact(posed(s, 2 * p), posed(s, 2 * p + 1), fresh, opt);
      ASSERT_EQ(g.in_contact, cold.in_contact) << "pair " << p << " step " << step;
      ASSERT_EQ(g.in_contact, width[P] > 0.0) << "pair " << p << " step " << step;
      if (g.status & kCarriedGap) {
        ASSERT_TRUE(g.status & (kSeparationCertificate | kRejectedByObb));
        ASSERT_LT(width[P], 0.0) << "pair " << p << " step " << step;
        ++by_gap;
        by_gap_obb += (g.status & kRejectedByObb) ? 1 : 0;
      } else if (g.status & kSeparationCertificate) {
        ++by_certificate;
      }
      if (width[P] < 0.0) {
        ++separated;
      } else {
        ++touching;
      }
    }
  }
  std::printf(
      "separated calls %ld: carried gap %ld (from an OBB axis %ld), certificate evaluated %ld; touching "
      "calls %ld "
      "(never by the gap)\n",
      separated, by_gap, by_gap_obb, by_certificate, touching);
  EXPECT_GT(by_gap, separated / 10);
  EXPECT_GT(by_gap_obb, by_gap / 100);
  EXPECT_GT(touching, 0);
}

// The OBB axis gap (obb.hpp) bounds the bodies' gap along that axis from
// below. Truth: the exact support functions of the ellipsoids along the
// unit axis (world), gap = L.(x_B - x_A) - h_A(L) - h_B(-L), L oriented
// from A to B. Random ellipsoid pairs at centre distances up to 4 d_v.
TEST(CarriedGap, ObbAxisGapBoundsTheBodiesGap) {
  std::mt19937_64 rng(31337);
  const geometry::SuperQuadric kinds[3] = {ellipsoid(1.0, 2.0), ellipsoid(1.0, 0.5), ellipsoid(1.7, 2.6)};
  long found = 0, positive = 0, edge = 0;
  double worst_ratio = 1.0;
  for (int p = 0; p < 20000; ++p) {
    const PosedShape A = make_posed(kinds[rng() % 3], Vec3{}, rotation_matrix(testing::random_rotation(rng)));
    const PosedShape B =
        make_posed(kinds[rng() % 3], testing::log_uniform(rng, 0.5, 4.0) * testing::random_unit(rng),
                   rotation_matrix(testing::random_rotation(rng)));
    const Obb oa{A.x, A.R, geometry::obb_half_extents(A.shape)};
    const Obb ob{B.x, B.R, geometry::obb_half_extents(B.shape)};
    double gap = -1.0;
    const int k = obb_separating_axis(oa, ob, static_cast<int>(rng() % 16) - 1, &gap);
    if (k < 0) continue;
    ++found;
    Vec3 L;
    if (k < 3) {
      L = Vec3{A.R(0, k), A.R(1, k), A.R(2, k)};
    } else if (k < 6) {
      L = Vec3{B.R(0, k - 3), B.R(1, k - 3), B.R(2, k - 3)};
    } else {
      const int i = (k - 6) / 3, j = (k - 6) % 3;
      L = cross(Vec3{A.R(0, i), A.R(1, i), A.R(2, i)}, Vec3{B.R(0, j), B.R(1, j), B.R(2, j)});
      ++edge;
    }
    L = normalized(L);
    if (dot(L, B.x - A.x) < 0.0) L = -L;
    const double body_gap = dot(L, B.x - A.x) - A.support(L) - B.support(-L);
    ASSERT_GE(gap, 0.0);
    EXPECT_LE(gap, body_gap) << "pair " << p << " axis " << k;
    if (gap > 0.0) {
      ++positive;
      worst_ratio = std::min(worst_ratio, gap / body_gap);
    }
  }
  std::printf("OBB separated %ld of 20000 (edge axes %ld); gap > 0 for %ld; smallest gap / body gap %.2f\n",
              found, edge, positive, worst_ratio);
  EXPECT_GT(positive, found / 2);
}

// Budgets belong to the workspace's travel and to the pair list: a changed
// particle count (renumbering possible) and a new states view (a rebuild)
// both forget every budget, so that call evaluates every certificate and
// OBB test (budgets from both kinds are here); and
// a particle that moves by more than its pair's gap spends the budget.
TEST(CarriedGap, ForgottenWhenParticlesOrPairsChange) {
  std::mt19937_64 rng(99);
  const int pairs = 200;
  PairSetup s = make_setup(pairs, rng);
  std::vector<Vec3> u(pairs);
  for (int p = 0; p < pairs; ++p) {  // all apart, at rest: half by 1e-5..1e-3 d_v, half by 0.2..0.6
    PosedShape A = posed(s, 2 * p);
    PosedShape B = posed(s, 2 * p + 1);
    u[static_cast<std::size_t>(p)] = testing::random_unit(rng);
    testing::place_pair(
        A, B, u[static_cast<std::size_t>(p)],
        p % 2 ? -testing::log_uniform(rng, 1e-5, 1e-3) : -testing::log_uniform(rng, 0.2, 0.6));
    s.x(2 * p + 1) = B.x;
  }
  NarrowPhaseWorkspace workspace;
  workspace.carry_gaps = true;
  const NewtonOptions opt;
  auto run = [&](PairSetup& setup) {
    return run_narrow_phase(setup.list, pairs, setup.particles(), PeriodicBox{}, setup.states, setup.results,
                            opt, workspace);
  };
  run(s);  // separation directions stored (pairs the OBB test rejects store none)
  run(s);  // certificates evaluated (OBB axes found again): budgets stored
  long budgeted = 0, from_obb = 0;
  for (int p = 0; p < pairs; ++p)
    if (s.states(p).gap_budget > 0.0) {
      ++budgeted;
      from_obb += s.states(p).has_separation ? 0 : 1;
    }
  EXPECT_GT(budgeted, pairs / 2);             // the wide ones beyond their bounding spheres are not
  EXPECT_GT(from_obb, pairs / 20);            // from OBB axes
  EXPECT_GT(budgeted - from_obb, pairs / 4);  // from certificates
  const long certified = budgeted;
  EXPECT_EQ(run(s).carried_gaps, certified);  // at rest: every budgeted pair by its budget
  // One particle more (appended, at rest, far away): the count changed.
  PairSetup grown = s;
  grown.x = Kokkos::View<Vec3*>("x", 2 * pairs + 1);
  grown.q = Kokkos::View<Quat*>("q", 2 * pairs + 1);
  grown.sid = Kokkos::View<int*>("sid", 2 * pairs + 1);
  for (int i = 0; i < 2 * pairs; ++i) {
    grown.x(i) = s.x(i);
    grown.q(i) = s.q(i);
    grown.sid(i) = s.sid(i);
  }
  grown.x(2 * pairs) = Vec3{-100.0, 0.0, 0.0};
  grown.q(2 * pairs) = Quat{1.0, 0.0, 0.0, 0.0};
  grown.sid(2 * pairs) = 0;
  EXPECT_EQ(run(grown).carried_gaps, 0);
  EXPECT_EQ(run(grown).carried_gaps, certified);
  // The same states copied into a new view (as a rebuild carries them over).
  Kokkos::View<PairState*> copy("states", pairs);
  Kokkos::deep_copy(copy, grown.states);
  grown.states = copy;
  EXPECT_EQ(run(grown).carried_gaps, 0);
  EXPECT_EQ(run(grown).carried_gaps, certified);
  // forget_motion(), for a caller that renumbers particles otherwise.
  workspace.forget_motion();
  EXPECT_EQ(run(grown).carried_gaps, 0);
  EXPECT_EQ(run(grown).carried_gaps, certified);
  // Pair 0's A moves away by 0.5 (more than any gap here): its budget is spent.
  const long pair0 = grown.states(0).gap_budget > 0.0 ? 1 : 0;
  grown.x(0) -= 0.5 * u[0];
  EXPECT_EQ(run(grown).carried_gaps, certified - pair0);
}

}  // namespace
}  // namespace sqdem::contact
