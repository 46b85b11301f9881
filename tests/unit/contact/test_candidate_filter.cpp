// Shape-aware trim of the candidate list (candidate_filter.hpp) and the
// rotation-aware rebuild test (CellListBroadPhase::needs_rebuild).
//
// The property that matters: a pair dropped at the build cannot touch while
// needs_rebuild() says the list is still valid. It is checked against two
// references that do not use the trim: the exact support functions (the
// build-time separating axis must still show a gap after the motion) and
// the narrow phase (no contact), after random rigid motions that use the
// whole allowance of skin/2.
#include <gtest/gtest.h>
#include <sqdem/contact/candidate_filter.hpp>
#include <sqdem/contact/obb.hpp>
#include <sqdem/contact/superquadric_contact.hpp>
#include <sqdem/geometry/bounds.hpp>

#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace sqdem::contact {
namespace {

constexpr double kBox = 0.06;  // periodic in x and y
constexpr double kSkin = 0.6e-3;

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  return normalized(Vec3{N(rng), N(rng), N(rng)});
}

Quat random_orientation(std::mt19937_64& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  return normalized(Quat{N(rng), N(rng), N(rng), N(rng)});
}

// Semi-axes of the ellipsoid the rebuild test uses for a shape (as
// DemSolver::trim_candidates sets them).
Vec3 turn_extent_of(const geometry::SuperQuadric& q) {
  const double r = geometry::bounding_radius(q);
  if (q.kind() == geometry::ShapeKind::Sphere) return {};
  if (q.kind() == geometry::ShapeKind::Ellipsoid) return {q.a, q.b, q.c};
  return {r, r, r};
}

struct Scene {
  std::vector<geometry::SuperQuadric> shape_list;
  Kokkos::View<Vec3*> x;
  Kokkos::View<Quat*> q;
  Kokkos::View<int*> sid;
  Kokkos::View<geometry::SuperQuadric*> shapes;
  Kokkos::View<double*> shape_radius, radius;
  Kokkos::View<Vec3*> extent;
  Kokkos::View<int*> may_drop;
  PeriodicBox box;

  NarrowPhaseParticles particles() const { return {x, q, sid, shapes, shape_radius}; }
};

// A random dense cloud of d_v ~ 4 mm bodies: AR-2 prolate and oblate
// spheroids, a triaxial ellipsoid, a blocky super-quadric and spheres.
Scene random_scene(int n, std::mt19937_64& rng) {
  Scene s;
  s.shape_list = {{1.5874e-3, 1.5874e-3, 3.1748e-3, 2, 2},
                  {2.5198e-3, 2.5198e-3, 1.2599e-3, 2, 2},
                  {2.6e-3, 1.8e-3, 1.4e-3, 2, 2},
                  {1.405e-3, 1.405e-3, 2.81e-3, 4, 4},
                  {2e-3, 2e-3, 2e-3, 2, 2}};
  const int m = static_cast<int>(s.shape_list.size());
  s.shapes = Kokkos::View<geometry::SuperQuadric*>("shapes", m);
  s.shape_radius = Kokkos::View<double*>("shape_radius", m);
  for (int k = 0; k < m; ++k) {
    s.shapes(k) = s.shape_list[static_cast<std::size_t>(k)];
    s.shape_radius(k) = geometry::bounding_radius(s.shapes(k));
  }
  s.x = Kokkos::View<Vec3*>("x", n);
  s.q = Kokkos::View<Quat*>("q", n);
  s.sid = Kokkos::View<int*>("sid", n);
  s.radius = Kokkos::View<double*>("radius", n);
  s.extent = Kokkos::View<Vec3*>("extent", n);
  s.may_drop = Kokkos::View<int*>("may_drop", n);
  std::uniform_real_distribution<double> P(0.0, kBox), Z(0.0, 0.02);
  std::uniform_int_distribution<int> S(0, m - 1);
  for (int i = 0; i < n; ++i) {
    s.x(i) = {P(rng), P(rng), Z(rng)};
    s.q(i) = random_orientation(rng);
    s.sid(i) = S(rng);
    s.radius(i) = s.shape_radius(s.sid(i));
    s.extent(i) = turn_extent_of(s.shapes(s.sid(i)));
    s.may_drop(i) = 1;
  }
  s.box.length = {kBox, kBox, 1.0};
  s.box.periodic = {true, true, false};
  return s;
}

CellListBroadPhase make_broad_phase() {
  BroadPhaseOptions o;
  o.skin = kSkin;
  o.periodic = {true, true, false};
  o.lo = {0, 0, 0};
  o.hi = {kBox, kBox, 1.0};
  return CellListBroadPhase(o);
}

std::set<std::pair<int, int>> listed(const CellListBroadPhase& bp) {
  std::set<std::pair<int, int>> s;
  for (int k = 0; k < bp.num_pairs(); ++k) s.insert({bp.pairs()(k).i, bp.pairs()(k).j});
  return s;
}

PosedShape posed(const Scene& s, int i, const Vec3& x) {
  return make_posed(s.shapes(s.sid(i)), x, rotation_matrix(s.q(i)));
}

Vec3 image_of(const Scene& s, int i, int j) {
  return s.x(i) + CellListBroadPhase::minimum_image(s.x(j) - s.x(i), s.box.length, s.box.periodic);
}

// World axis k (0..14) of obb_separating_axis for boxes A, B.
Vec3 obb_axis(const Mat3& RA, const Mat3& RB, int k) {
  if (k < 3) return RA.col(k);
  if (k < 6) return RB.col(k - 3);
  return cross(RA.col((k - 6) / 3), RB.col((k - 6) % 3));
}

// Moves every particle by a random rigid motion whose surface displacement
// bound |dx| + 2 max_surface_turn(e, v) is `use` times skin/2, split at
// random between translation and rotation (spheres only translate).
void move_all(Scene& s, double use, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> F(0.0, 1.0);
  const double budget = use * 0.5 * kSkin;
  for (std::size_t i = 0; i < s.x.extent(0); ++i) {
    const Vec3 e = s.extent(i);
    const bool turns = norm2(e) > 0.0;
    const double f = turns ? F(rng) : 1.0;  // share of the budget for translation
    s.x(i) += (f * budget) * random_unit(rng);
    if (!turns) continue;
    const Vec3 u = random_unit(rng);  // body-frame axis
    const double half_sin = (1.0 - f) * budget / (2.0 * CellListBroadPhase::max_surface_turn(e, u));
    if (!(half_sin < 1.0)) continue;
    const double c = std::sqrt(1.0 - half_sin * half_sin);
    s.q(i) =
        s.q(i) * Quat{c, half_sin * u.x, half_sin * u.y, half_sin * u.z};  // q = q0 * r, r in the body frame
  }
}

// max |b x v| over the ellipsoid of semi-axes e, by dense sampling of its
// surface (the maximum of a convex function over a convex body is on its
// boundary).
double sampled_surface_turn(const Vec3& e, const Vec3& v, std::mt19937_64& rng) {
  double best = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 w = random_unit(rng);
    const Vec3 b{e.x * w.x, e.y * w.y, e.z * w.z};
    best = std::fmax(best, norm(cross(b, v)));
  }
  return best;
}

TEST(CandidateFilter, SurfaceTurnBoundHoldsAndIsExactForPrincipalSpin) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> E(0.5, 3.0), S(1e-6, 0.3);
  for (int t = 0; t < 300; ++t) {
    const Vec3 e{E(rng), E(rng), E(rng)};
    const Vec3 v = S(rng) * random_unit(rng);
    const double bound = CellListBroadPhase::max_surface_turn(e, v);
    const double emax = std::fmax(e.x, std::fmax(e.y, e.z));
    // Sampling only approaches the maximum from below: the bound must be
    // above it (1e-12 relative for round-off) and never above the
    // bounding-sphere bound emax |v| it is capped by.
    EXPECT_GE(bound * (1.0 + 1e-12), sampled_surface_turn(e, v, rng));
    EXPECT_LE(bound, emax * norm(v) * (1.0 + 1e-15));
  }
  // Spin about a principal axis: the farthest surface points from the axis
  // are the larger of the two other semi-axes away, exactly.
  const Vec3 e{1.0, 2.0, 4.0};
  const double s = 0.01;
  EXPECT_NEAR(CellListBroadPhase::max_surface_turn(e, {0, 0, s}), 2.0 * s, 1e-15);
  EXPECT_NEAR(CellListBroadPhase::max_surface_turn(e, {s, 0, 0}), 4.0 * s, 1e-15);
  EXPECT_NEAR(CellListBroadPhase::max_surface_turn(e, {0, s, 0}), 4.0 * s, 1e-15);
}

TEST(CandidateFilter, DroppedPairsStaySeparatedWhileTheListIsValid) {
  std::mt19937_64 rng(12);
  int dropped_total = 0, examined_total = 0, checked_close = 0;
  for (int trial = 0; trial < 3; ++trial) {
    Scene s = random_scene(2500, rng);
    CellListBroadPhase bp = make_broad_phase();
    bp.build(s.x, s.radius);
    const auto before = listed(bp);
    const CandidateFilterCounts counts =
        drop_separated_candidates(bp, s.particles(), s.box, s.may_drop, 0.5 * kSkin);
    bp.record_orientations(s.q);
    const auto after = listed(bp);
    EXPECT_EQ(counts.examined, static_cast<int>(before.size()));
    EXPECT_EQ(counts.dropped, static_cast<int>(before.size() - after.size()));
    dropped_total += counts.dropped;
    examined_total += counts.examined;
    // The build-time separating axis of every dropped pair (grown boxes).
    struct Dropped {
      int i, j;
      Vec3 axis;
    };
    std::vector<Dropped> dropped;
    const Vec3 grow{0.5 * kSkin, 0.5 * kSkin, 0.5 * kSkin};
    for (const auto& [i, j] : before) {
      if (after.count({i, j})) {
        continue;
      }
      const Mat3 RA = rotation_matrix(s.q(i)), RB = rotation_matrix(s.q(j));
      const Obb oa{s.x(i), RA, geometry::obb_half_extents(s.shapes(s.sid(i))) + grow};
      const Obb ob{image_of(s, i, j), RB, geometry::obb_half_extents(s.shapes(s.sid(j))) + grow};
      const int k = obb_separating_axis(oa, ob);
      ASSERT_GE(k, 0) << "dropped pair " << i << "-" << j << " whose grown boxes overlap";
      dropped.push_back({i, j, obb_axis(RA, RB, k)});
    }
    move_all(s, 0.999, rng);
    ASSERT_FALSE(bp.needs_rebuild(s.x, s.q, s.extent)) << "motions within the allowance expired the list";
    NewtonOptions opt;
    for (const Dropped& d : dropped) {
      const PosedShape A = posed(s, d.i, s.x(d.i)), B = posed(s, d.j, image_of(s, d.i, d.j));
      // Along the build-time axis the moved bodies must still show a gap
      // (exact support functions; 1e-12 relative for their round-off).
      const Vec3 n = dot(d.axis, B.x - A.x) >= 0.0 ? d.axis : -d.axis;
      const double ha = A.support(n), hb = B.support(-n);
      EXPECT_GT(dot(n, B.x - A.x) - ha - hb, -1e-12 * (ha + hb)) << "pair " << d.i << "-" << d.j;
      if (norm(B.x - A.x) < A.bounding_radius + B.bounding_radius) {
        ++checked_close;
        PairState state;
        EXPECT_FALSE(superquadric_contact(A, B, state, opt).in_contact) << "pair " << d.i << "-" << d.j;
      }
    }
  }
  // Not vacuous: elongated and flat shapes lose a good share of their
  // bounding-sphere candidates, some of them within bounding reach.
  EXPECT_GT(dropped_total, examined_total / 20);
  EXPECT_GT(checked_close, 100);
}

TEST(CandidateFilter, OnlyPairsOfTwoDroppableParticlesAreDropped) {
  std::mt19937_64 rng(13);
  Scene s = random_scene(1500, rng);
  for (std::size_t i = 0; i < s.x.extent(0); i += 3) s.may_drop(i) = 0;
  CellListBroadPhase bp = make_broad_phase();
  bp.build(s.x, s.radius);
  const auto before = listed(bp);
  drop_separated_candidates(bp, s.particles(), s.box, s.may_drop, 0.5 * kSkin);
  const auto after = listed(bp);
  int kept_fixed = 0;
  for (const auto& [i, j] : before)
    if (!s.may_drop(i) || !s.may_drop(j)) {
      EXPECT_TRUE(after.count({i, j})) << "pair " << i << "-" << j << " of a fixed particle was dropped";
      ++kept_fixed;
    }
  EXPECT_GT(kept_fixed, 100);
  EXPECT_LT(after.size(), before.size());
}

TEST(CandidateFilter, RotationAloneExpiresTheList) {
  std::mt19937_64 rng(14);
  Scene s = random_scene(400, rng);
  CellListBroadPhase bp = make_broad_phase();
  EXPECT_TRUE(bp.needs_rebuild(s.x, s.q, s.extent));  // never built
  bp.build(s.x, s.radius);
  EXPECT_TRUE(bp.needs_rebuild(s.x, s.q, s.extent));  // orientations not recorded
  bp.record_orientations(s.q);
  EXPECT_FALSE(bp.needs_rebuild(s.x, s.q, s.extent));
  int k = 0;
  while (s.sid(k) != 0) ++k;  // the AR-2 prolate spheroid, semi-axes (a, a, 2a)
  const Quat q0 = s.q(k);
  const double c = s.shapes(0).c;
  // Turning about a body axis normal to the long axis moves the tips by
  // 2 sin(theta/2) c: just inside and just outside skin/2.
  for (const double use : {0.99, 1.01}) {
    const double half_sin = use * 0.5 * kSkin / (2.0 * c);
    s.q(k) = q0 * Quat{std::sqrt(1.0 - half_sin * half_sin), half_sin, 0.0, 0.0};
    EXPECT_EQ(bp.needs_rebuild(s.x, s.q, s.extent), use > 1.0) << "use " << use;
  }
  // Spin about the long axis moves the surface by the short semi-axis only.
  const double half_sin = 0.99 * 0.5 * kSkin / (2.0 * s.shapes(0).a);
  s.q(k) = q0 * Quat{std::sqrt(1.0 - half_sin * half_sin), 0.0, 0.0, half_sin};
  EXPECT_FALSE(bp.needs_rebuild(s.x, s.q, s.extent));
  // A particle whose rotation is not counted (zero extent: its pairs were
  // kept) may turn freely.
  s.extent(k) = Vec3{};
  s.q(k) = q0 * Quat{0.0, 1.0, 0.0, 0.0};
  EXPECT_FALSE(bp.needs_rebuild(s.x, s.q, s.extent));
}

}  // namespace
}  // namespace sqdem::contact
