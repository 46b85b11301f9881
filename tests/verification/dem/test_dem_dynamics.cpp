// DEM dynamics through the whole DemSolver step (detection, contact law,
// scatter, integration), against independent references:
//  - Hertz sphere-wall impact (Chung & Ooi 2011, test 2): contact time and
//    peak overlap from Hertz theory (Johnson 1985);
//  - ellipsoid wall impacts along each principal axis (central impacts):
//    restitution equals the linear law's e, no spin is created;
//  - a dropped ellipsoid comes to rest on its flattest side (least potential energy);
//  - a super-quadric sphere through Newton equals the sphere short path;
//  - a settled packing is static;
//  - renumbering the particles (spatial sort) leaves every particle's
//    trajectory as it was, contact history included;
//  - passive particles (set_passive) do not touch each other, and the
//    forces on the others are those of the full scene, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "registered_contact_law.hpp"
#include "sqdem/deck.hpp"
#include "sqdem/dem/dem_solver.hpp"
#include "sqdem/dem/insertion.hpp"
#include "sqdem/dem/time_step.hpp"
#include "sqdem/registry.hpp"

namespace {

using namespace sqdem;

std::shared_ptr<ContactLaw> law(const std::string& name) { return test::make_contact_law(name); }

struct Body {
  geometry::SuperQuadric shape;
  Vec3 x, v, omega;
  Quat q;
};

// A solver for the given bodies of one material, with the given walls.
std::unique_ptr<dem::DemSolver> make_solver(const std::vector<Body>& bodies, const ContactMaterial& material,
                                            const std::string& law_name, std::vector<dem::Wall> walls,
                                            double dt, const Vec3& gravity, const Box& box,
                                            bool sphere_short_path = true,
                                            const std::function<void(dem::DemOptions&)>& tune = {}) {
  dem::ShapeTable shapes;
  dem::ParticleState state(bodies.size());
  auto pos = Kokkos::create_mirror_view(state.position);
  auto vel = Kokkos::create_mirror_view(state.velocity);
  auto omega = Kokkos::create_mirror_view(state.angular_velocity);
  auto q = Kokkos::create_mirror_view(state.orientation);
  auto mass = Kokkos::create_mirror_view(state.mass);
  auto inertia = Kokkos::create_mirror_view(state.inertia);
  auto shape = Kokkos::create_mirror_view(state.shape);
  auto id = Kokkos::create_mirror_view(state.id);
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    shape(i) = shapes.add(bodies[i].shape);
    const auto& p = shapes.properties[static_cast<std::size_t>(shape(i))];
    pos(i) = bodies[i].x;
    vel(i) = bodies[i].v;
    omega(i) = bodies[i].omega;
    q(i) = bodies[i].q;
    mass(i) = material.density * p.volume;
    inertia(i) = material.density * p.inertia;
    id(i) = static_cast<std::int64_t>(i);
  }
  Kokkos::deep_copy(state.position, pos);
  Kokkos::deep_copy(state.velocity, vel);
  Kokkos::deep_copy(state.angular_velocity, omega);
  Kokkos::deep_copy(state.orientation, q);
  Kokkos::deep_copy(state.mass, mass);
  Kokkos::deep_copy(state.inertia, inertia);
  Kokkos::deep_copy(state.shape, shape);
  Kokkos::deep_copy(state.id, id);
  dem::DemOptions o;
  o.dt = dt;
  o.gravity = gravity;
  o.skin = 0.2 * shapes.properties[0].bounding_radius;
  o.box = box;
  o.newton.sphere_short_path = sphere_short_path;
  o.sort_every_rebuilds = 0;  // indices stay the bodies' (the spatial-sort test turns it on)
  if (tune) tune(o);
  return std::make_unique<dem::DemSolver>(state, shapes, std::vector<ContactMaterial>{material},
                                          law(law_name), walls, o);
}

dem::Wall floor_wall() {
  dem::Wall w;
  w.point = {0, 0, 0};
  w.normal = {0, 0, 1};
  dem::plane_axes(w.normal, w.u, w.v);
  return w;
}

Box big_box() { return Box{{-1, -1, -1}, {1, 1, 1}, {false, false, false}}; }

Vec3 host_velocity(const dem::DemSolver& s, int i) {
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.state().velocity);
  return v(i);
}
Vec3 host_position(const dem::DemSolver& s, int i) {
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.state().position);
  return v(i);
}
Vec3 host_omega(const dem::DemSolver& s, int i) {
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.state().angular_velocity);
  return v(i);
}

TEST(DemDynamics, HertzSphereWallImpactMatchesHertzTheory) {
  // Chung & Ooi (2011) test 2 material (Al alloy sphere R = 0.1 m on a rigid
  // wall, approximated by an identical wall material), no damping (e = 1):
  // t_c = 2.868 (m^2 / (R Y*^2 v))^(1/5), delta_max = (15 m v^2 / (16 Y* sqrt(R)))^(2/5).
  const ContactMaterial al{2699.0, 7.0e10, 0.3, 1.0, 0.0, 0.0};
  const double R = 0.1, v0 = 0.2;
  Body b{{R, R, R, 2, 2}, {0, 0, R + 1e-6}, {0, 0, -v0}, {}, Quat{}};
  const double Ystar = 1.0 / (2.0 * (1.0 - 0.09) / 7.0e10);
  const double m = 2699.0 * 4.0 / 3.0 * M_PI * R * R * R;
  const double tc = 2.868 * std::pow(m * m / (R * Ystar * Ystar * v0), 0.2);
  const double dmax = std::pow(15.0 * m * v0 * v0 / (16.0 * Ystar * std::sqrt(R)), 0.4);
  const double dt = tc / 2000.0;  // resolves the contact: the discrete error is ~ (dt/t_c)^2
  auto s = make_solver({b}, al, "hertz-mindlin", {floor_wall()}, dt, {0, 0, 0}, big_box());
  double first = -1, last = -1, deepest = 0;
  for (int k = 0; k < 6000; ++k) {
    s->step();
    const double overlap = R - host_position(*s, 0).z;
    if (overlap > 0) {
      if (first < 0) first = s->time();
      last = s->time();
      deepest = std::max(deepest, overlap);
    }
  }
  EXPECT_NEAR(last - first, tc, 0.01 * tc);  // 1%: Chung & Ooi's own agreement band
  EXPECT_NEAR(deepest, dmax, 0.01 * dmax);
  EXPECT_NEAR(host_velocity(*s, 0).z, v0, 1e-3 * v0);  // elastic: the speed comes back
}

TEST(DemDynamics, EllipsoidCentralWallImpactsRestoreE) {
  // Along a principal axis the wall normal passes through the centroid: the
  // linear law then gives exactly e (its damping is derived from e) and no spin.
  const ContactMaterial m{1338.0, 1.0e7, 0.29, 0.5, 0.5, 0.0};
  const geometry::SuperQuadric shape{0.00678, 0.00678 * 0.75, 0.003595, 2, 2};
  const Quat axis_up[] = {Quat{}, Quat::from_axis_angle({1, 0, 0}, M_PI / 2),
                          Quat::from_axis_angle({0, 1, 0}, M_PI / 2)};
  for (const Quat& q : axis_up) {
    const double half_height =
        geometry::support_function(shape, transpose_times(rotation_matrix(q), {0, 0, -1}));
    Body b{shape, {0, 0, half_height + 1e-5}, {0, 0, -0.5}, {}, q};
    const double t_ray = dem::rayleigh_time(dem::rayleigh_diameter(shape), m.density, m.young, m.poisson);
    auto s = make_solver({b}, m, "linear-spring-dashpot", {floor_wall()}, 0.02 * t_ray, {0, 0, 0}, big_box());
    for (int k = 0; k < 4000; ++k) s->step();
    // Tolerance 1e-3: the velocity-Verlet error of a damped oscillator at
    // dt = 0.02 t_Rayleigh, well below the 1% the issue asks for.
    EXPECT_NEAR(host_velocity(*s, 0).z / 0.5, 0.5, 1e-3);
    EXPECT_LT(norm(host_omega(*s, 0)), 1e-9);
  }
}

TEST(DemDynamics, DroppedEllipsoidRestsOnItsFlattestSide) {
  // A triaxial ellipsoid (c > a > b) dropped tilted comes to rest on its
  // flattest side: the shortest (body y) axis vertical and the centre at
  // height b, the state of least potential energy. (A spheroid would not:
  // lying down it can roll about its circular section for ever.) Rolling
  // resistance mu_r = 0.1 stands for the losses that stop a real body
  // rocking; without it only the normal dashpot acts and rest takes long.
  // On the way the total energy never increases (no spurious work).
  const ContactMaterial m{1000.0, 1.0e6, 0.3, 0.3, 0.5, 0.1};
  const geometry::SuperQuadric shape{0.002, 0.0014, 0.004, 2, 2};
  Body b{shape, {0, 0, 0.012}, {}, {0.3, 0.0, 0.0}, Quat::from_axis_angle({1, 1, 0}, 0.6)};
  const double t_ray = dem::rayleigh_time(dem::rayleigh_diameter(shape), m.density, m.young, m.poisson);
  auto s = make_solver({b}, m, "hertz-mindlin", {floor_wall()}, 0.2 * t_ray, {0, 0, -9.81}, big_box());
  const double mass = 1000.0 * 4.0 / 3.0 * M_PI * 0.002 * 0.0014 * 0.004;
  double previous = INFINITY, next = 0.0;
  while (s->time() < 3.0) {
    s->step();
    if (s->time() < next) continue;
    next += 0.05;
    const double energy =
        s->translational_energy() + s->rotational_energy() + mass * 9.81 * host_position(*s, 0).z;
    // Elastic energy stored in the contact is below 1% of m g b here.
    EXPECT_LT(energy, previous + 0.01 * mass * 9.81 * 0.0014) << "t = " << s->time();
    previous = energy;
  }
  auto q = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s->state().orientation);
  const Vec3 short_axis = rotation_matrix(q(0)) * Vec3{0, 1, 0};
  EXPECT_GT(std::abs(short_axis.z), 0.999);  // within ~2.5 degrees of vertical
  // Centre height b less the static Hertz overlap (mg / k ~ 1e-6 m here).
  EXPECT_NEAR(host_position(*s, 0).z, 0.0014, 0.0014 * 0.01);
  EXPECT_LT(norm(host_velocity(*s, 0)), 1e-4);
}

TEST(DemDynamics, SuperquadricSphereThroughNewtonEqualsSpherePath) {
  // Two spheres collide obliquely with friction, once through the sphere
  // short path and once forced through the super-quadric Newton solver:
  // the trajectories agree to the narrow phase's tolerance.
  const ContactMaterial m{2500.0, 1.0e7, 0.25, 0.7, 0.4, 0.0};
  const double R = 0.002;
  std::vector<Body> bodies = {{{R, R, R, 2, 2}, {0, 0, 0}, {0.2, 0, 0}, {0, 0, 0}, Quat{}},
                              {{R, R, R, 2, 2}, {0.0045, 0.0, 0.0012}, {-0.2, 0, 0}, {0, 3.0, 0}, Quat{}}};
  const double t_ray = dem::rayleigh_time(2 * R, m.density, m.young, m.poisson);
  auto fast = make_solver(bodies, m, "hertz-mindlin", {}, 0.1 * t_ray, {0, 0, 0}, big_box(), true);
  auto newton = make_solver(bodies, m, "hertz-mindlin", {}, 0.1 * t_ray, {0, 0, 0}, big_box(), false);
  for (int k = 0; k < 3000; ++k) {
    fast->step();
    newton->step();
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(norm(host_velocity(*fast, i) - host_velocity(*newton, i)), 1e-6 * 0.2);
    EXPECT_LT(norm(host_omega(*fast, i) - host_omega(*newton, i)), 1e-6 * 3.0);
    EXPECT_LT(norm(host_position(*fast, i) - host_position(*newton, i)), 1e-9);
  }
  EXPECT_GT(norm(host_omega(*fast, 0)), 1e-3);  // the collision did transfer spin
}

TEST(DemDynamics, SettledPackingIsStatic) {
  // 60 ellipsoids settle in a box; afterwards the bed is static: rms speed
  // far below sqrt(g d) and every centre moving less than 1e-4 d_v over a
  // further 0.1 s. With rolling resistance: a spheroid lying on the floor
  // has a circular cross-section and, without it, rolls on at constant
  // speed (rolling without slip dissipates nothing). Without it this seed
  // left one rolling at 0.9 mm/s, and round-off changes decided whether
  // the rms stayed under the limit; with mu_r = 0.02, 16 seeds give rms
  // 1e-11 to 2e-6 m/s, 100x below it.
  const ContactMaterial m{1500.0, 1.0e6, 0.3, 0.4, 0.5, 0.02};
  const geometry::SuperQuadric shape{0.0015, 0.0015, 0.003, 2, 2};
  std::mt19937_64 rng(7);
  dem::InsertionRequest request{
      {-0.01, -0.01, 0.0}, {0.01, 0.01, 0.1}, 60, geometry::bounding_radius(shape), true, {}, {}};
  const auto placed = dem::insert_random(request, {}, {}, rng, true);
  std::vector<Body> bodies;
  for (const auto& p : placed) bodies.push_back({shape, p.position, {}, {}, p.orientation});
  std::vector<dem::Wall> walls = {floor_wall()};
  for (const Vec3 n : {Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, -1, 0}}) {
    dem::Wall w;
    w.point = -0.01 * n;
    w.normal = n;
    dem::plane_axes(n, w.u, w.v);
    walls.push_back(w);
  }
  const double t_ray = dem::rayleigh_time(dem::rayleigh_diameter(shape), m.density, m.young, m.poisson);
  auto s = make_solver(bodies, m, "hertz-mindlin", walls, 0.2 * t_ray, {0, 0, -9.81}, big_box());
  while (s->time() < 1.0) s->step();
  std::vector<Vec3> before;
  const int count = static_cast<int>(bodies.size());
  for (int i = 0; i < count; ++i) before.push_back(host_position(*s, i));
  const double t_settled = s->time();
  while (s->time() < t_settled + 0.1) s->step();
  // Static relative to the free-fall speed over one particle size, sqrt(g d):
  // rms speed below 1e-3 of it (Hertz contacts keep micro-vibrating at ~1e-5 m/s).
  const double mass = 1500.0 * 4.0 / 3.0 * M_PI * 0.0015 * 0.0015 * 0.003;
  const double rms = std::sqrt(2.0 * s->translational_energy() / (60 * mass));
  EXPECT_LT(rms, 1e-3 * std::sqrt(9.81 * 0.0038));
  double largest_move = 0.0;
  for (int i = 0; i < count; ++i)
    largest_move = std::max(largest_move, norm(host_position(*s, i) - before[static_cast<std::size_t>(i)]));
  EXPECT_LT(largest_move, 1e-4 * 0.0038);
  EXPECT_EQ(s->counters().failures, 0);
  EXPECT_GT(s->contacts(), 30);  // a packed bed: particles touch each other
}

// Per-id copies of a solver's state (the spatial sort renumbers particles).
struct ById {
  std::vector<Vec3> x, v, omega;
  std::vector<std::size_t> index;  // id -> index
};
ById by_id(const dem::DemSolver& s, std::size_t ids) {
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.state().position);
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.state().velocity);
  auto w = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.state().angular_velocity);
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.state().id);
  ById out{std::vector<Vec3>(ids), std::vector<Vec3>(ids), std::vector<Vec3>(ids),
           std::vector<std::size_t>(ids, ids)};
  for (std::size_t i = 0; i < id.extent(0); ++i) {
    const auto k = static_cast<std::size_t>(id(i));
    out.x[k] = x(i);
    out.v[k] = v(i);
    out.omega[k] = w(i);
    out.index[k] = i;
  }
  return out;
}

// Twelve groups of two bodies, far apart, each in an oblique frictional
// collision while the group drifts fast enough to expire the neighbour list
// every few steps; the first members are numbered against the Morton order
// (last body first), so sorts swap the roles of pairs in contact. Groups 0
// and 1 drift down through the deletion height mid-run. A sorted run
// (every rebuild) and an unsorted one must give each id the same
// trajectory: a pair's tangential spring is carried with its sign flipped
// when its roles swap (kept unflipped or reset, the rebound spin of the
// sliding groups differs by O(1): tried), and its narrow-phase state starts
// cold and converges to the warm solution.
struct Agreement {
  double v, omega, x;  // bounds on |v|, |omega|, |x| differences [m/s, rad/s, m]
};
void expect_sort_keeps_trajectories(const geometry::SuperQuadric& first, const geometry::SuperQuadric& second,
                                    const Agreement& tol) {
  const ContactMaterial m{2500.0, 1.0e7, 0.25, 0.7, 0.4, 0.0};
  const double r = std::max(geometry::bounding_radius(first), geometry::bounding_radius(second));
  constexpr int kGroups = 12;
  std::vector<Body> bodies(2 * kGroups);
  for (int g = 0; g < kGroups; ++g) {
    const Vec3 centre{0.02 * (g % 4), 0.02 * ((g / 4) % 3), 0.0};
    const Vec3 drift = g < 2 ? Vec3{0.0, 0.0, -8.0} : Vec3{1.5 * std::cos(g), 1.5 * std::sin(g), 0.5};
    // Touching at the start (0.5% overlap along x), sliding along z.
    const Vec3 offset{0.995 * (first.a + second.a), 0.0, 0.0};
    // Index kGroups - 1 - g holds the group's first body, at the larger
    // Morton key; index kGroups + g its second: a sort swaps their order.
    bodies[static_cast<std::size_t>(kGroups - 1 - g)] = {
        first, centre + offset, drift - Vec3{0.0, 0, -0.002 * (g + 1)}, {0, 0, 0.5 * g}, Quat{}};
    bodies[static_cast<std::size_t>(kGroups + g)] = {
        second, centre, drift + Vec3{0.0, 0, -0.002 * (g + 1)}, {0, 2.0, 0}, Quat{}};
  }
  const double t_ray = dem::rayleigh_time(2 * r, m.density, m.young, m.poisson);
  const Box box{{-1, -1, -1}, {1, 1, 1}, {false, false, false}};
  const auto configure = [&](long every) {
    return [every](dem::DemOptions& o) {
      o.sort_every_rebuilds = every;
      o.sort_min_particles = 0;
      o.delete_below_z = -0.01;
    };
  };
  auto sorted = make_solver(bodies, m, "hertz-mindlin", {}, 0.1 * t_ray, {0, 0, 0}, box, true, configure(1));
  auto plain = make_solver(bodies, m, "hertz-mindlin", {}, 0.1 * t_ray, {0, 0, 0}, box, true, configure(0));
  // Each group is pressed together by opposite external forces (about a 1%
  // Hertz overlap), so its contact lasts the whole run, first sliding, then
  // sticking: its spring is loaded when a sort swaps its roles.
  for (auto* s : {sorted.get(), plain.get()}) {
    auto f = Kokkos::create_mirror_view(s->external_force());
    for (int g = 0; g < kGroups; ++g) {
      f(static_cast<std::size_t>(kGroups - 1 - g)) = {-5e-3, 0.0, 0.0};
      f(static_cast<std::size_t>(kGroups + g)) = {5e-3, 0.0, 0.0};
    }
    Kokkos::deep_copy(s->external_force(), f);
  }
  bool swapped = false;  // some group's second body ahead of its first in the sorted numbering
  long contacts = 0;
  for (int k = 0; k < 400; ++k) {
    sorted->step();
    plain->step();
    contacts += sorted->contacts();
    const ById now = by_id(*sorted, bodies.size());
    for (int g = 2; g < kGroups; ++g)
      swapped = swapped || now.index[static_cast<std::size_t>(kGroups + g)] <
                               now.index[static_cast<std::size_t>(kGroups - 1 - g)];
  }
  EXPECT_GE(sorted->spatial_sorts(), 5);
  EXPECT_EQ(plain->spatial_sorts(), 0);
  EXPECT_TRUE(swapped);
  EXPECT_GT(contacts, 100);  // the collisions happened while the list was rebuilt
  EXPECT_EQ(sorted->deleted(), 4);
  EXPECT_EQ(plain->deleted(), 4);
  EXPECT_EQ(sorted->state().size(), plain->state().size());
  const ById a = by_id(*sorted, bodies.size()), b = by_id(*plain, bodies.size());
  double spin = 0.0;
  for (std::size_t id = 0; id < bodies.size(); ++id) {
    const bool fell = id == kGroups - 1 || id == kGroups - 2 || id == kGroups || id == kGroups + 1;
    if (fell) {  // groups 0 and 1: deleted in both runs
      EXPECT_EQ(a.index[id], bodies.size());
      EXPECT_EQ(b.index[id], bodies.size());
      continue;
    }
    ASSERT_LT(a.index[id], bodies.size()) << "id " << id << " lost by the sort";
    EXPECT_LT(norm(a.v[id] - b.v[id]), tol.v) << "id " << id;
    EXPECT_LT(norm(a.omega[id] - b.omega[id]), tol.omega) << "id " << id;
    EXPECT_LT(norm(a.x[id] - b.x[id]), tol.x) << "id " << id;
    spin = std::max(spin, norm(b.omega[id] - bodies[id].omega));
  }
  EXPECT_GT(spin, 1.0);  // the collisions changed spins through friction [rad/s]
}

TEST(DemDynamics, SpatialSortKeepsTrajectoriesOfSpheres) {
  // Both runs add the same forces in another order: measured 1.1e-15 m/s
  // and 1.4e-12 rad/s after 400 steps (|v| ~ 1.5 m/s, |omega| ~ 1-5 rad/s);
  // bounds about 100x that.
  const geometry::SuperQuadric sphere{0.001, 0.001, 0.001, 2, 2};
  expect_sort_keeps_trajectories(sphere, sphere, {1e-13, 1e-10, 1e-14});
}

TEST(DemDynamics, SpatialSortKeepsTrajectoriesOfEllipsoids) {
  const geometry::SuperQuadric ellipsoid{0.0008, 0.0008, 0.0016, 2, 2};
  // Through Newton a swapped pair's solve starts cold: its normal agrees
  // with the warm one to the polish acceptance (1e-9 rad), which the
  // sticking contacts carry into the spins: measured 2.7e-12 m/s and
  // 2.0e-8 rad/s after 400 steps; bounds about 40x that.
  const geometry::SuperQuadric sphere{0.001, 0.001, 0.001, 2, 2};
  expect_sort_keeps_trajectories(ellipsoid, sphere, {1e-10, 1e-6, 1e-12});
}

// A row of 8 bodies, each pressed 0.5% into the next, the last 4 passive:
// after a step the active bodies' forces equal the full scene's bit for bit
// (their pairs, passive partners included, are all computed, in the same
// order), and the passive ones miss only their pairs with each other.
void expect_passive_pairs_left_out(const geometry::SuperQuadric& q) {
  const ContactMaterial m{2500.0, 1.0e7, 0.25, 0.7, 0.4, 0.0};
  std::vector<Body> bodies;
  for (int k = 0; k < 8; ++k)
    bodies.push_back(
        {q, {0.995 * 2 * q.a * k, 0.0, 0.0}, {0.0, 0.01 * k, -0.02 * (k % 3)}, {0, 0, 1.0 * k}, Quat{}});
  const double t_ray = dem::rayleigh_time(2 * q.a, m.density, m.young, m.poisson);
  auto full = make_solver(bodies, m, "hertz-mindlin", {}, 0.1 * t_ray, {0, 0, -9.81}, big_box());
  auto part = make_solver(bodies, m, "hertz-mindlin", {}, 0.1 * t_ray, {0, 0, -9.81}, big_box());
  part->set_passive({0, 0, 0, 0, 1, 1, 1, 1});
  EXPECT_THROW(part->set_passive({0, 1}), std::invalid_argument);
  full->step();
  part->step();
  EXPECT_EQ(full->contacts(), 7);
  EXPECT_EQ(part->contacts(), 4);  // 0-1, 1-2, 2-3, 3-4
  const auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), full->state().force);
  const auto g = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), part->state().force);
  const auto t = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), full->state().torque);
  const auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), part->state().torque);
  for (int i = 0; i < 4; ++i)
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(f(i)[d], g(i)[d]) << "body " << i;
      EXPECT_EQ(t(i)[d], u(i)[d]) << "body " << i;
    }
  // Body 5 lost both its partners (4 and 6): no contact force is left
  // (gravity is applied by the kicks, not summed into the force).
  EXPECT_GT(norm(f(5)), 0.0);
  EXPECT_EQ(norm(g(5)), 0.0);
}

TEST(DemDynamics, PassiveSpheresDoNotTouchEachOther) {
  expect_passive_pairs_left_out({0.001, 0.001, 0.001, 2, 2});
}

TEST(DemDynamics, PassiveEllipsoidsDoNotTouchEachOther) {
  expect_passive_pairs_left_out({0.0016, 0.0008, 0.0008, 2, 2});
}

}  // namespace
