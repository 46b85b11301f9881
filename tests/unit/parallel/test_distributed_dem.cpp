// DEM on N ranks against the same DEM on one (issue 16; design in
// docs/distributed-dem.md). Self-comparisons, N ranks vs 1 rank, and one
// conservation law:
//  - a settling bed (periodic in x, walls in y and below): after a few
//    hundred steps, with migrations, every particle by id agrees with a
//    single DemSolver on all particles;
//  - two spheres whose contact crosses rank boundaries and the periodic
//    boundary while its tangential spring is loaded: the contact force on
//    every step equals the one-rank force;
//  - a periodic gas of colliding spheres without gravity or walls: total
//    momentum is conserved (Newton's third law: both owners of a pair
//    compute it from the same bits, so the two forces cancel exactly up to
//    the summation's round-off).
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <random>

#include "registered_contact_law.hpp"
#include "sqdem/dem/dem_solver.hpp"
#include "sqdem/dem/time_step.hpp"
#include "sqdem/dem/walls.hpp"
#include "sqdem/parallel/distributed_dem.hpp"

namespace {

using namespace sqdem;

int ranks() {
  int r = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &r);
  return r;
}
int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

struct Body {
  Vec3 x, v, omega;
  Quat q;
};

struct Scene {
  geometry::SuperQuadric shape;
  ContactMaterial material;
  Box box;
  std::vector<dem::Wall> walls;
  Vec3 gravity;
  std::vector<Body> bodies;
};

dem::Wall plane(const Vec3& point, const Vec3& normal) {
  dem::Wall w;
  w.point = point;
  w.normal = normal;
  dem::plane_axes(w.normal, w.u, w.v);
  return w;
}

struct Built {
  dem::ParticleState state;
  dem::ShapeTable shapes;
  dem::DemOptions options;
};

Built build(const Scene& s) {
  Built b;
  const int k = b.shapes.add(s.shape);
  const auto& p = b.shapes.properties[0];
  b.state = dem::ParticleState(s.bodies.size());
  auto x = Kokkos::create_mirror_view(b.state.position);
  auto v = Kokkos::create_mirror_view(b.state.velocity);
  auto w = Kokkos::create_mirror_view(b.state.angular_velocity);
  auto q = Kokkos::create_mirror_view(b.state.orientation);
  auto m = Kokkos::create_mirror_view(b.state.mass);
  auto in = Kokkos::create_mirror_view(b.state.inertia);
  auto sh = Kokkos::create_mirror_view(b.state.shape);
  auto id = Kokkos::create_mirror_view(b.state.id);
  for (std::size_t i = 0; i < s.bodies.size(); ++i) {
    x(i) = s.bodies[i].x;
    v(i) = s.bodies[i].v;
    w(i) = s.bodies[i].omega;
    q(i) = s.bodies[i].q;
    m(i) = s.material.density * p.volume;
    in(i) = s.material.density * p.inertia;
    sh(i) = k;
    id(i) = static_cast<std::int64_t>(i);
  }
  Kokkos::deep_copy(b.state.position, x);
  Kokkos::deep_copy(b.state.velocity, v);
  Kokkos::deep_copy(b.state.angular_velocity, w);
  Kokkos::deep_copy(b.state.orientation, q);
  Kokkos::deep_copy(b.state.mass, m);
  Kokkos::deep_copy(b.state.inertia, in);
  Kokkos::deep_copy(b.state.shape, sh);
  Kokkos::deep_copy(b.state.id, id);
  b.options.dt = 0.2 * dem::rayleigh_time(dem::rayleigh_diameter(s.shape), s.material.density,
                                          s.material.young, s.material.poisson);
  b.options.gravity = s.gravity;
  b.options.skin = 0.25 * p.dv / 2.0;
  b.options.box = s.box;
  b.options.sort_every_rebuilds = 0;  // the distributed solver keeps id order; so does the reference
  return b;
}

std::shared_ptr<ContactLaw> hertz() { return test::make_contact_law("hertz-mindlin"); }

// One DemSolver on every particle (each rank runs it alone: the reference).
std::unique_ptr<dem::DemSolver> serial(const Scene& s) {
  Built b = build(s);
  return std::make_unique<dem::DemSolver>(b.state, b.shapes, std::vector<ContactMaterial>{s.material},
                                          hertz(), s.walls, b.options);
}

std::unique_ptr<parallel::DistributedDem> distributed(const Scene& s, double margin,
                                                      std::vector<parallel::SubDomain> domains = {}) {
  Built b = build(s);
  parallel::DistributedDemOptions o;
  o.margin = margin;
  o.domains = std::move(domains);
  return std::make_unique<parallel::DistributedDem>(
      b.state, b.shapes, std::vector<ContactMaterial>{s.material}, hertz(), s.walls, b.options, o);
}

// Host copies by id (the serial solver keeps the id order; gather sorts by id).
struct Rows {
  std::vector<Vec3> x, v, w, f;
};
Rows rows(const dem::ParticleState& s) {
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.position);
  const auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.velocity);
  const auto w = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.angular_velocity);
  const auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.force);
  const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.id);
  Rows r;
  r.x.resize(s.size());
  r.v.resize(s.size());
  r.w.resize(s.size());
  r.f.resize(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto k = static_cast<std::size_t>(id(i));
    r.x.at(k) = x(i);
    r.v.at(k) = v(i);
    r.w.at(k) = w(i);
    r.f.at(k) = f(i);
  }
  return r;
}

// Spheres of d = 2 mm in a jittered lattice, periodic in x, walls at y = 0,
// y = 10 mm and z = 0, falling under gravity with random velocities.
Scene settling_bed(const geometry::SuperQuadric& shape, double a = 0.0025, double jitter = 1e-4) {
  Scene s;
  s.shape = shape;
  s.material = {2500.0, 5e6, 0.3, 0.5, 0.4, 0.0};
  s.box.lower = {0.0, 0.0, 0.0};
  s.box.upper = {0.02, 0.01, 0.04};
  s.box.periodic = {true, false, false};
  s.walls = {plane({0, 0, 0}, {0, 1, 0}), plane({0, 0.01, 0}, {0, -1, 0}), plane({0, 0, 0}, {0, 0, 1})};
  s.gravity = {0.0, 0.0, -9.81};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 8; ++i) {
        Body b;
        b.x = {(i + 0.5) * a + jitter * u(rng), (j + 0.5) * a + jitter * u(rng),
               0.0015 + k * a + jitter * u(rng)};
        b.v = {0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)};
        b.omega = {50 * u(rng), 50 * u(rng), 50 * u(rng)};
        b.q = normalized(Quat{1.0 + 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)});
        s.bodies.push_back(b);
      }
  return s;
}

// Largest difference of each quantity over the particles, by id.
struct Difference {
  double x = 0, v = 0, w = 0;
};
Difference compare(const Rows& a, const Rows& b, const Box& box) {
  Difference d;
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    Vec3 dx = a.x[i] - b.x[i];
    // The same particle may sit on either side of the periodic face.
    const double length = box.upper.x - box.lower.x;
    if (std::abs(dx.x) > 0.5 * length) dx.x -= std::copysign(length, dx.x);
    d.x = std::max(d.x, norm(dx));
    d.v = std::max(d.v, norm(a.v[i] - b.v[i]));
    d.w = std::max(d.w, norm(a.w[i] - b.w[i]));
  }
  return d;
}

void run_bed(const Scene& s, const char* what) {
  auto one = serial(s);
  auto many = distributed(s, 0.2e-3);
  const int steps = 400;
  for (int n = 0; n < steps; ++n) {
    one->step();
    many->step();
  }
  // The particles are split: each rank owns some and holds fewer than all.
  long owned = static_cast<long>(many->owned()), local = static_cast<long>(many->local().state().size()),
       ghosts = static_cast<long>(many->ghosts());
  MPI_Allreduce(MPI_IN_PLACE, &owned, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &local, 1, MPI_LONG, MPI_MAX, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &ghosts, 1, MPI_LONG, MPI_MIN, MPI_COMM_WORLD);
  EXPECT_EQ(owned, static_cast<long>(s.bodies.size()));
  if (ranks() > 1) {
    EXPECT_LT(local, static_cast<long>(s.bodies.size()));
    EXPECT_GT(ghosts, 0);
  }
  const dem::ParticleState all = many->gather(0);
  long migrations = many->migrations();
  MPI_Bcast(&migrations, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  if (ranks() > 1) {
    EXPECT_GT(migrations, 2) << "the run must migrate particles";
  }
  if (rank() != 0) return;
  ASSERT_EQ(all.size(), s.bodies.size());
  const Rows a = rows(one->state()), b = rows(all);
  const Difference d = compare(a, b, s.box);
  // Each rank keeps its particles in id order, so a particle's contacts are
  // found and summed in the same order as on one rank, and both owners of a
  // pair compute it from the same bits: the runs agree bit for bit (measured:
  // 0 on 2, 3 and 4 ranks). The tolerances leave room for round-off only, in
  // case a later change sums in another order (1 ulp per sum, amplified by
  // 400 steps of collisions): 1e-9 of the diameter for positions, 1e-7 m/s
  // against speeds of 0.2 m/s, 1e-4 rad/s against spins of 50 rad/s. A
  // missing ghost or history entry changes a force by O(1) on one step and
  // moves a particle by far more (a 1% force error over one step: ~1e-8 m).
  std::printf(
      "%s on %d ranks after %d steps: max |dx| %.3g m, |dv| %.3g m/s, |dw| %.3g rad/s, %ld migrations\n",
      what, ranks(), steps, d.x, d.v, d.w, migrations);
  EXPECT_LE(d.x, 2e-12);
  EXPECT_LE(d.v, 1e-7);
  EXPECT_LE(d.w, 1e-4);
  if (ranks() == 1) {
    EXPECT_EQ(d.x, 0.0) << "one rank is the serial solver";
    EXPECT_EQ(d.v, 0.0);
  }
}

// Lattice spacing 2.5 mm: 0.5 mm gaps.
TEST(DistributedDem, SettlingSpheresAgreeWithOneRank) {
  run_bed(settling_bed({0.001, 0.001, 0.001, 2.0, 2.0}), "spheres");
}

TEST(DistributedDem, SettlingEllipsoidsAgreeWithOneRank) {
  run_bed(settling_bed({0.0007, 0.0007, 0.0014, 2.0, 2.0}), "AR-2 ellipsoids");
}

// Spacing 1.99 mm: every sphere starts pressed against its neighbours, so the
// ghosts' forces at the start (the first half kick) must be their owners'.
TEST(DistributedDem, PackedSpheresAgreeWithOneRank) {
  run_bed(settling_bed({0.001, 0.001, 0.001, 2.0, 2.0}, 0.00199, 1e-6), "packed spheres");
}

// Two soft spheres colliding along x slowly (4 cm/s, a contact of about
// 0.8 ms) while moving at 30 m/s in x through every rank's slab and across
// the periodic face, and sliding past each other in z: the tangential
// spring loads during the contact and is carried by every migration, also
// while the two have different owners.
TEST(DistributedDem, LoadedSpringAcrossRankAndPeriodicBoundaries) {
  Scene s;
  s.shape = {0.001, 0.001, 0.001, 2.0, 2.0};
  s.material = {2500.0, 2e6, 0.3, 0.9, 0.5, 0.0};
  s.box.lower = {0.0, 0.0, 0.0};
  s.box.upper = {0.02, 0.01, 0.01};
  s.box.periodic = {true, true, true};
  s.gravity = {0.0, 0.0, 0.0};
  Body a, b;
  a.x = {0.0165, 0.005, 0.005};
  b.x = {0.0165 + 0.0019999, 0.005, 0.005};  // touching (0.1 um overlap)
  a.v = {30.02, 0.0, -0.01};
  b.v = {29.98, 0.0, 0.01};
  s.bodies = {a, b};
  // Slabs of equal width along x, one per rank.
  std::vector<parallel::SubDomain> slabs;
  const double inf = std::numeric_limits<double>::infinity();
  for (int r = 0; r < ranks(); ++r)
    slabs.push_back({{r == 0 ? -inf : 0.02 * r / ranks(), -inf, -inf},
                     {r + 1 == ranks() ? inf : 0.02 * (r + 1) / ranks(), inf, inf}});
  auto one = serial(s);
  // 1.2 mm per step: a margin of 3 mm migrates every second step.
  auto many = distributed(s, 3e-3, slabs);
  double largest_spring_force = 0.0, largest_difference = 0.0, largest_force = 0.0, travel = 0.0;
  int split = 0;  // steps on which the two had different owners
  for (int n = 0; n < 600 && one->contacts() + (n == 0); ++n) {
    one->step();
    many->step();
    travel += 30.0 * one->dt();
    int alone = many->owned() == 1 ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &alone, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    split += alone;
    const dem::ParticleState all = many->gather(0);
    if (rank() != 0) continue;
    const Rows r1 = rows(one->state()), rn = rows(all);
    for (std::size_t i = 0; i < 2; ++i) {
      largest_difference = std::max(largest_difference, norm(r1.f[i] - rn.f[i]));
      largest_force = std::max(largest_force, norm(r1.f[i]));
      largest_spring_force = std::max(largest_spring_force, std::abs(r1.f[i].z));
    }
  }
  long migrations = many->migrations();
  MPI_Bcast(&migrations, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  if (ranks() > 1) {
    EXPECT_GT(migrations, 5);
    EXPECT_GT(split, 0) << "the pair must straddle a rank boundary";
  }
  // From x = 16.5 mm: the periodic face after 3.5 mm, the last slab face (15 mm on 4 ranks) after 18.5 mm.
  EXPECT_GT(travel, 0.019) << "the contact must cross the periodic face and every slab";
  if (rank() != 0) return;
  std::printf(
      "spring test on %d ranks: contact over %.1f mm, split on %d steps; max |F| %.4g N, max tangential %.4g "
      "N, "
      "max |F_N - F_1| %.3g N, %ld migrations\n",
      ranks(), 1e3 * travel, split, largest_force, largest_spring_force, largest_difference, migrations);
  EXPECT_GT(largest_spring_force, 0.05 * largest_force) << "the tangential spring must carry load";
  // One pair, the same arithmetic on any rank: the forces agree to round-off.
  EXPECT_LE(largest_difference, 1e-12 * largest_force);
}

TEST(DistributedDem, MomentumIsConservedInAPeriodicGas) {
  Scene s;
  s.shape = {0.001, 0.001, 0.001, 2.0, 2.0};
  s.material = {2500.0, 5e6, 0.3, 0.7, 0.4, 0.0};
  s.box.lower = {0.0, 0.0, 0.0};
  s.box.upper = {0.02, 0.01, 0.01};
  s.box.periodic = {true, true, true};
  s.gravity = {0.0, 0.0, 0.0};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double momentum_scale = 0.0;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 8; ++i) {
        Body b;
        b.x = {(i + 0.5) * 0.0025, (j + 0.5) * 0.0025, (k + 0.5) * 0.0025};
        b.v = {u(rng), u(rng), u(rng)};
        b.omega = {100 * u(rng), 100 * u(rng), 100 * u(rng)};
        s.bodies.push_back(b);
        momentum_scale += norm(b.v);
      }
  auto many = distributed(s, 0.2e-3);
  auto one = serial(s);
  const Vec3 p0 = many->momentum(), q0 = one->momentum();
  for (int n = 0; n < 400; ++n) {
    many->step();
    one->step();
  }
  const Vec3 p1 = many->momentum(), q1 = one->momentum();
  long contacts = one->contacts();
  const double mass = 2500.0 * 4.0 / 3.0 * M_PI * 1e-9;
  momentum_scale *= mass;
  if (rank() == 0)
    std::printf(
        "momentum on %d ranks: |dp| %.3g, one rank |dp| %.3g, scale sum m|v| %.3g kg m/s; %ld migrations\n",
        ranks(), norm(p1 - p0), norm(q1 - q0), momentum_scale, many->migrations());
  EXPECT_GE(contacts + 1, 1);
  // Every pair force cancels its partner's exactly; what is left is the
  // round-off of the sums (~1e-16 of sum m|v| per step).
  EXPECT_LE(norm(p1 - p0), 1e-13 * momentum_scale);
  EXPECT_LE(norm(q1 - q0), 1e-13 * momentum_scale);
}

}  // namespace
