// Batch narrow phase (run_narrow_phase) against the per-pair kernel
// superquadric_contact() called pair by pair, as the driver did before it
// took the quick decisions itself and read per-particle rotations and
// ellipsoid moments. The driver promises the same arithmetic in the same
// order, so results, pair states and counters must agree bit for bit (a
// tolerance would hide a changed code path) over several steps of moving,
// rotating spheres, AR-2 ellipsoids and n = 4 super-quadrics, warm starts,
// separation certificates and OBB rejects included.
#include <gtest/gtest.h>
#include <sqdem/contact/narrow_phase.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace sqdem::contact {
namespace {

bool same(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

// A jittered lattice of spacing 0.9 in a periodic box: many touching and
// nearly touching pairs, through the periodic boundary too. Shapes drawn
// from `shapes_h`; every step each particle moves by up to `shift` per axis
// and turns by up to `turn` rad (uniform), times `fast` for particles i % 8
// == 0. Runs `steps` steps and checks run_narrow_phase against the per-pair
// kernel at every step (void: gtest's ASSERTs return); returns the batch's
// counters in `total` and, in `long_warm`, how many warm-started pair calls
// took two or more turns or missed (the ones the batched links of
// ellipsoid_warm_lanes.hpp cannot decide).
void compare_with_per_pair_kernel(ContactCounters& total, long& long_warm,
                                  const std::vector<geometry::SuperQuadric>& shapes_h, double shift,
                                  double turn, double fast, int steps, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  const int num_shapes = static_cast<int>(shapes_h.size());
  const int side = 5, n = side * side * side;
  const double spacing = 0.9, L = side * spacing;
  Kokkos::View<Vec3*> x("x", n);
  Kokkos::View<Quat*> q("q", n);
  Kokkos::View<int*> sid("sid", n);
  Kokkos::View<geometry::SuperQuadric*> shapes("shapes", num_shapes);
  Kokkos::View<double*> rad("rad", num_shapes);
  for (int s = 0; s < num_shapes; ++s) {
    shapes(s) = shapes_h[static_cast<std::size_t>(s)];
    rad(s) = geometry::bounding_radius(shapes(s));
  }
  for (int i = 0; i < n; ++i) {
    const int a = i % side, b = (i / side) % side, c = i / (side * side);
    x(i) = {(a + 0.5) * spacing + 0.1 * U(rng), (b + 0.5) * spacing + 0.1 * U(rng),
            (c + 0.5) * spacing + 0.1 * U(rng)};
    q(i) = normalized(Quat{N(rng), N(rng), N(rng), N(rng)});
    sid(i) = static_cast<int>(rng() % static_cast<std::uint64_t>(num_shapes));
  }
  PeriodicBox box{{L, L, L}, {true, true, true}};
  // Candidates: every pair within the bounding spheres plus 0.4 (some fail
  // the bounding-sphere test as the particles move).
  std::vector<CandidatePair> list;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const Vec3 d = CellListBroadPhase::minimum_image(x(j) - x(i), box.length, box.periodic);
      const double reach = rad(sid(i)) + rad(sid(j)) + 0.4;
      if (norm2(d) < reach * reach) list.push_back({i, j});
    }
  const int np = static_cast<int>(list.size());
  Kokkos::View<CandidatePair*> pairs("pairs", np);
  for (int k = 0; k < np; ++k) pairs(k) = list[static_cast<std::size_t>(k)];
  Kokkos::View<PairState*> states("states", np);
  Kokkos::View<ContactGeometry*> results("results", np);
  std::vector<PairState> ref_states(static_cast<std::size_t>(np));
  NarrowPhaseWorkspace workspace;
  // The carried gap (off by default) decides some separated pairs without
  // the certificate that the per-pair kernel evaluates (and whose failure
  // changes the state): tested against cold solves in test_carried_gap.cpp.
  workspace.carry_gaps = false;
  const NewtonOptions opt;
  ContactCounters ref_total;
  for (int step = 0; step < steps; ++step) {
    total += run_narrow_phase(pairs, np, {x, q, sid, shapes, rad}, box, states, results, opt, workspace);
    for (int k = 0; k < np; ++k) {
      const int i = pairs(k).i, j = pairs(k).j;
      const PosedShape A = make_posed(shapes(sid(i)), x(i), rotation_matrix(q(i)));
      const PosedShape B = make_posed(
          shapes(sid(j)), x(i) + CellListBroadPhase::minimum_image(x(j) - x(i), box.length, box.periodic),
          rotation_matrix(q(j)));
      PairState& rs = ref_states[static_cast<std::size_t>(k)];
      const ContactGeometry g = superquadric_contact(A, B, rs, opt);
      ref_total.add(g);
      const ContactGeometry& r = results(k);
      if ((r.status & kWarmStarted) && (r.iterations >= 2 || (r.status & kWarmMiss))) ++long_warm;
      ASSERT_EQ(r.in_contact, g.in_contact) << "step " << step << " pair " << k;
      ASSERT_EQ(r.status, g.status) << "step " << step << " pair " << k;
      ASSERT_EQ(r.iterations, g.iterations);
      if (g.in_contact) {
        EXPECT_EQ(r.overlap, g.overlap);
        EXPECT_TRUE(same(r.normal, g.normal) && same(r.point, g.point) && same(r.lever_a, g.lever_a) &&
                    same(r.lever_b, g.lever_b));
      }
      const PairState& s = states(k);
      ASSERT_EQ(s.valid, rs.valid);
      ASSERT_EQ(s.has_separation, rs.has_separation);
      ASSERT_EQ(s.has_turn_hessian, rs.has_turn_hessian);
      for (int w = 0; w < 6; ++w) ASSERT_EQ(s.carried[w], rs.carried[w]);
      ASSERT_EQ(s.separating_axis, rs.separating_axis);
      EXPECT_EQ(s.lambda, rs.lambda);
      EXPECT_TRUE(same(s.midway_in_a, rs.midway_in_a) && same(s.midway_in_b, rs.midway_in_b) &&
                  same(s.normal_in_a, rs.normal_in_a) && same(s.normal_in_b, rs.normal_in_b) &&
                  same(s.separation_in_a(), rs.separation_in_a()) &&
                  same(s.separation_in_b(), rs.separation_in_b()));
    }
    for (int i = 0; i < n; ++i) {
      const double f = i % 8 == 0 ? fast : 1.0;
      x(i) += Vec3{f * shift * U(rng), f * shift * U(rng), f * shift * U(rng)};
      q(i) = normalized(q(i) * Quat::from_axis_angle(Vec3{N(rng), N(rng), N(rng)}, f * turn * U(rng)));
    }
  }
  EXPECT_EQ(total.pairs, ref_total.pairs);
  EXPECT_EQ(total.obb_rejects, ref_total.obb_rejects);
  EXPECT_EQ(total.newton_solves, ref_total.newton_solves);
  EXPECT_EQ(total.iterations, ref_total.iterations);
  EXPECT_EQ(total.warm_starts, ref_total.warm_starts);
  EXPECT_EQ(total.contacts, ref_total.contacts);
  EXPECT_EQ(total.warm_polish, ref_total.warm_polish);
  EXPECT_EQ(total.separation_certificates, ref_total.separation_certificates);
  EXPECT_EQ(total.carried_chords, ref_total.carried_chords);
  EXPECT_EQ(total.failures, 0);
}

// Shapes of volume-equivalent diameter ~1 (exactly for the first two).
const double kE = 0.5 / std::cbrt(2.0);
const geometry::SuperQuadric kSphere{0.5, 0.5, 0.5, 2.0, 2.0}, kEllipsoid{kE, kE, 2.0 * kE, 2.0, 2.0};

TEST(NarrowPhaseBatch, MatchesPerPairKernelBitForBit) {
  // Small moves and turns (a few per cent of a diameter / a few degrees per step).
  long long_warm = 0;
  ContactCounters total;
  compare_with_per_pair_kernel(total, long_warm, {kSphere, kEllipsoid, {0.36, 0.36, 0.72, 4.0, 4.0}}, 0.02,
                               0.05, 1.0, 12, 20261212);
  // Every path the driver takes itself was exercised.
  EXPECT_GT(total.obb_rejects, 0);
  EXPECT_GT(total.separation_certificates, 0);
  EXPECT_GT(total.warm_polish, 0);
  EXPECT_GT(total.contacts, 0);
  EXPECT_LT(total.contacts + total.obb_rejects + total.separation_certificates,
            total.pairs);  // sphere rejects
}

// The warm ellipsoid contacts of a block of pairs are solved side by side
// (ellipsoid_warm_lanes.hpp) with the one-pair solve's operations: the bits
// of the per-pair kernel again, in the settled-bed regime where that path
// decides most contacts (bodies turning ~1e-6 rad and moving ~1e-6 d_v per
// step, as in the bed of issue #4) and with every eighth body 3000x faster,
// so that some lanes leave the batched links undecided and take the
// one-pair path from the start.
TEST(NarrowPhaseBatch, BatchedWarmEllipsoidsMatchPerPairKernelBitForBit) {
  ContactCounters total;
  long long_warm = 0;
  compare_with_per_pair_kernel(total, long_warm, {kEllipsoid, kSphere, kEllipsoid}, 1e-6, 1e-6, 3000.0, 16,
                               4242);
  EXPECT_GT(total.contacts, 1000);
  // Most contacts were decided by the batched links (rule 1 at the start or
  // the carried chord, rule 4): warm polish with at most one iteration.
  EXPECT_GT(total.carried_chords, 2 * total.contacts / 5);  // measured 53%
  // ... and some not (the fast bodies' pairs): full turns, or the full method.
  EXPECT_GT(long_warm, 100);  // measured 1380 of 5103 contacts
}

}  // namespace
}  // namespace sqdem::contact
