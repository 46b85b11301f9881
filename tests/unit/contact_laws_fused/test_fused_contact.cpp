// The fused contact path (ContactLaw::compute_fused: geometry -> force ->
// per-particle sums in one kernel) against the batched path (the core's
// gather -> compute() -> scatter), which the physics tests validate
// (tests/verification/contact_laws: restitution, Chung & Ooi 2011 impacts;
// tests/verification/dem: Hertz wall impact, ellipsoid restitution).
//
// The fused path promises the same floating-point expressions accumulated
// in the same order, so the reference is exact: bit-identical particle
// states, forces, torques, springs, pair states, contact counts and wall
// impulse after every step of randomized, colliding scenes (contacts made
// and broken, walls, two materials with rolling resistance, both laws):
// polydisperse spheres on the sphere short path, the same spheres through
// the narrow phase, and AR-2 ellipsoids mixed with spheres. The batched
// path is driven by a third-party-style law that implements only compute(),
// which also shows that such a law still runs. Invalid contacts must raise
// the same error from both paths, and the fused path must conserve momentum
// (Newton's third law in its accumulation).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "registered_contact_law.hpp"
#include "sqdem/contact_laws/fused_contact.hpp"
#include "sqdem/contact_laws/material_pair.hpp"
#include "sqdem/deck.hpp"
#include "sqdem/dem/dem_solver.hpp"
#include "sqdem/registry.hpp"

namespace {

using namespace sqdem;

std::shared_ptr<ContactLaw> registered_law(const std::string& name) { return test::make_contact_law(name); }

// A law written against the plugin interface as a third party would: it
// implements compute() only (here by forwarding to a registered law), so
// ContactLaw's default compute_fused() declines and the core gathers.
class ComputeOnlyLaw : public ContactLaw {
 public:
  explicit ComputeOnlyLaw(std::shared_ptr<ContactLaw> inner) : inner_(std::move(inner)) {}
  void set_materials(const std::vector<ContactMaterial>& materials) override {
    inner_->set_materials(materials);
  }
  void compute(const ContactBatch& batch) const override {
    ++compute_calls;
    inner_->compute(batch);
  }
  double normal_stiffness(int a, int b, double radius, double overlap) const override {
    return inner_->normal_stiffness(a, b, radius, overlap);
  }
  mutable long compute_calls = 0;

 protected:
  std::shared_ptr<ContactLaw> inner_;
};

// The registered law's fused path, with its calls counted.
class CountingFusedLaw : public ComputeOnlyLaw {
 public:
  using ComputeOnlyLaw::ComputeOnlyLaw;
  bool compute_fused(const FusedContactBatch& batch, FusedContactCounts& counts) const override {
    ++fused_calls;
    return inner_->compute_fused(batch, counts);
  }
  mutable long fused_calls = 0;
};

enum class SceneKind { Spheres, SpheresThroughNewton, EllipsoidsAndSpheres };

struct SceneOptions {
  SceneKind kind = SceneKind::Spheres;
  bool walls = true;
  bool gravity = true;
  int bad_particle_material = -1;  // >= 0: the upper half of the particles gets this material index
  int bad_wall_material = -1;      // >= 0: the floor gets this material index
};

ContactMaterial material(double restitution, double friction, double rolling) {
  ContactMaterial m;
  m.density = 2500.0;
  m.young = 1.0e7;
  m.poisson = 0.3;
  m.restitution = restitution;
  m.friction = friction;
  m.rolling_friction = rolling;
  return m;
}

// A fresh solver (own views) for the same deterministic random scene: a
// jittered lattice of particles whose neighbours and floor overlap at the
// start, random velocities and spins, so contacts are made and broken.
std::unique_ptr<dem::DemSolver> make_scene(const SceneOptions& o, std::shared_ptr<ContactLaw> law) {
  std::mt19937_64 rng(20261212);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double r_max = 2.4e-3;
  const double spacing = 1.94 * r_max;  // closer than the largest diameter: initial overlaps
  const int nx = 6, ny = 6, nz = 5;
  const bool ellipsoids = o.kind == SceneKind::EllipsoidsAndSpheres;
  dem::ShapeTable shapes;
  std::vector<int> kinds;
  if (ellipsoids) {
    kinds.push_back(shapes.add(geometry::SuperQuadric{1.6e-3, 1.6e-3, 3.2e-3, 2.0, 2.0}));  // AR 2
    kinds.push_back(shapes.add(geometry::SuperQuadric{1.5e-3, 1.5e-3, 1.5e-3, 2.0, 2.0}));
  } else {
    for (double r : {1.5e-3, 2.0e-3, r_max})
      kinds.push_back(shapes.add(geometry::SuperQuadric{r, r, r, 2.0, 2.0}));
  }
  const std::vector<ContactMaterial> materials{material(0.5, 0.3, 0.05), material(0.8, 0.5, 0.1)};
  const std::size_t n = static_cast<std::size_t>(nx * ny * nz);
  dem::ParticleState state(n);
  auto pos = Kokkos::create_mirror_view(state.position);
  auto vel = Kokkos::create_mirror_view(state.velocity);
  auto omega = Kokkos::create_mirror_view(state.angular_velocity);
  auto q = Kokkos::create_mirror_view(state.orientation);
  auto mass = Kokkos::create_mirror_view(state.mass);
  auto inertia = Kokkos::create_mirror_view(state.inertia);
  auto shape = Kokkos::create_mirror_view(state.shape);
  auto mat = Kokkos::create_mirror_view(state.material);
  auto id = Kokkos::create_mirror_view(state.id);
  std::size_t p = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i, ++p) {
        shape(p) = kinds[p % kinds.size()];
        mat(p) = static_cast<int>(p % 2);
        const auto& props = shapes.properties[static_cast<std::size_t>(shape(p))];
        pos(p) = Vec3{(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.45) * spacing} +
                 0.05 * r_max * Vec3{unit(rng), unit(rng), unit(rng)};
        vel(p) = 0.4 * Vec3{unit(rng), unit(rng), unit(rng)};
        omega(p) = 150.0 * Vec3{unit(rng), unit(rng), unit(rng)};
        q(p) = Quat::from_axis_angle(Vec3{unit(rng), unit(rng), unit(rng)}, M_PI * unit(rng));
        mass(p) = materials[static_cast<std::size_t>(mat(p))].density * props.volume;
        inertia(p) = materials[static_cast<std::size_t>(mat(p))].density * props.inertia;
        id(p) = static_cast<std::int64_t>(p);
      }
  if (o.bad_particle_material >= 0)
    for (std::size_t k = n / 2; k < n; ++k) mat(k) = o.bad_particle_material;
  Kokkos::deep_copy(state.position, pos);
  Kokkos::deep_copy(state.velocity, vel);
  Kokkos::deep_copy(state.angular_velocity, omega);
  Kokkos::deep_copy(state.orientation, q);
  Kokkos::deep_copy(state.mass, mass);
  Kokkos::deep_copy(state.inertia, inertia);
  Kokkos::deep_copy(state.shape, shape);
  Kokkos::deep_copy(state.material, mat);
  Kokkos::deep_copy(state.id, id);

  std::vector<dem::Wall> walls;
  if (o.walls) {
    dem::Wall floor;
    floor.point = {0, 0, 0};
    floor.normal = {0, 0, 1};
    dem::plane_axes(floor.normal, floor.u, floor.v);
    floor.material = o.bad_wall_material >= 0 ? o.bad_wall_material : 1;
    dem::Wall lid = floor;  // a ceiling just above the top layer
    lid.point = {0, 0, nz * spacing};
    lid.normal = {0, 0, -1};
    dem::plane_axes(lid.normal, lid.u, lid.v);
    lid.material = 0;
    walls = {floor, lid};
  }
  dem::DemOptions options;
  options.dt = 1.0e-5;  // ~1/13 of the Rayleigh time of the smallest sphere
  options.gravity = o.gravity ? Vec3{0.0, 0.0, -9.81} : Vec3{};
  options.skin = 0.3 * r_max;
  const double lx = nx * spacing, ly = ny * spacing;
  options.box = o.walls ? Box{{0, 0, -0.01}, {lx, ly, 0.05}, {true, true, false}}
                        : Box{{0, 0, 0}, {lx, ly, nz * spacing}, {true, true, true}};
  options.newton.sphere_short_path = o.kind != SceneKind::SpheresThroughNewton;
  return std::make_unique<dem::DemSolver>(state, shapes, materials, std::move(law), walls, options);
}

// Index of the first element whose bytes differ, or -1.
template <class ViewType>
long first_difference(const ViewType& a, const ViewType& b) {
  const auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), a);
  const auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b);
  if (ha.span() != hb.span()) return 0;
  using T = typename ViewType::non_const_value_type;
  for (std::size_t k = 0; k < ha.span(); ++k)
    if (std::memcmp(ha.data() + k, hb.data() + k, sizeof(T)) != 0)
      return static_cast<long>(k / (ha.span() / ha.extent(0)));
  return -1;
}

bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

struct RunStats {
  long contact_steps = 0, wall_contact_steps = 0, breaks = 0;
};

// Steps the fused and the batched solver side by side and requires the same bits after every step.
RunStats expect_identical_runs(const SceneOptions& o, const std::string& law_name, int steps) {
  auto fused_law = std::make_shared<CountingFusedLaw>(registered_law(law_name));
  auto batched_law = std::make_shared<ComputeOnlyLaw>(registered_law(law_name));
  auto fused = make_scene(o, fused_law);
  auto batched = make_scene(o, batched_law);
  RunStats stats;
  long previous = -1;
  const bool failed_before = ::testing::Test::HasFailure();
  for (int step = 0; step <= steps; ++step) {
    if (step > 0) {
      fused->step();
      batched->step();
    }
    const auto& a = fused->state();
    const auto& b = batched->state();
    EXPECT_EQ(first_difference(a.force, b.force), -1) << "force, step " << step;
    EXPECT_EQ(first_difference(a.torque, b.torque), -1) << "torque, step " << step;
    EXPECT_EQ(first_difference(a.position, b.position), -1) << "position, step " << step;
    EXPECT_EQ(first_difference(a.velocity, b.velocity), -1) << "velocity, step " << step;
    EXPECT_EQ(first_difference(a.angular_velocity, b.angular_velocity), -1) << "omega, step " << step;
    EXPECT_EQ(first_difference(a.orientation, b.orientation), -1) << "orientation, step " << step;
    EXPECT_EQ(fused->contacts(), batched->contacts()) << "step " << step;
    EXPECT_EQ(fused->wall_contacts(), batched->wall_contacts()) << "step " << step;
    EXPECT_TRUE(same_bits(fused->wall_impulse(), batched->wall_impulse())) << "step " << step;
    if (::testing::Test::HasFailure() && !failed_before) return stats;  // one report, not one per step
    stats.contact_steps += fused->contacts() > 0;
    stats.wall_contact_steps += fused->wall_contacts() > 0;
    if (previous >= 0 && fused->contacts() < previous) ++stats.breaks;
    previous = fused->contacts();
  }
  // Springs (pair and wall), pair states, neighbour list: the whole history.
  const auto ha = fused->history(), hb = batched->history();
  EXPECT_EQ(ha.size(), hb.size());
  for (std::size_t k = 0; k < ha.size() && k < hb.size(); ++k) {
    EXPECT_EQ(ha[k].name, hb[k].name);
    EXPECT_TRUE(ha[k].values == hb[k].values) << ha[k].name;
  }
  const auto c1 = fused->counters(), c2 = batched->counters();
  EXPECT_EQ(c1.contacts, c2.contacts);
  EXPECT_EQ(c1.pairs, c2.pairs);
  // Each path ran as intended: the fused law never gathered, the other never fused.
  EXPECT_EQ(fused_law->compute_calls, 0);
  EXPECT_EQ(fused_law->fused_calls, steps + 1);
  EXPECT_EQ(batched_law->compute_calls, steps + 1);
  return stats;
}

// The scenes are not trivial: contacts at every step, wall contacts at most, and contacts that break.
void expect_busy(const RunStats& s, int steps, bool walls) {
  EXPECT_EQ(s.contact_steps, steps + 1);
  if (walls) {
    EXPECT_GT(s.wall_contact_steps, steps / 2);
  }
  EXPECT_GT(s.breaks, 0);
}

TEST(FusedContact, SphereShortPathEqualsBatchedPathBitForBit) {
  for (const std::string law : {"hertz-mindlin", "linear-spring-dashpot"}) {
    SCOPED_TRACE(law);
    expect_busy(expect_identical_runs(SceneOptions{}, law, 1000), 1000, true);
  }
}

TEST(FusedContact, SpheresThroughNarrowPhaseEqualBatchedPathBitForBit) {
  SceneOptions o;
  o.kind = SceneKind::SpheresThroughNewton;
  for (const std::string law : {"hertz-mindlin", "linear-spring-dashpot"}) {
    SCOPED_TRACE(law);
    expect_busy(expect_identical_runs(o, law, 400), 400, true);
  }
}

TEST(FusedContact, EllipsoidsAndSpheresEqualBatchedPathBitForBit) {
  SceneOptions o;
  o.kind = SceneKind::EllipsoidsAndSpheres;
  for (const std::string law : {"hertz-mindlin", "linear-spring-dashpot"}) {
    SCOPED_TRACE(law);
    expect_busy(expect_identical_runs(o, law, 400), 400, true);
  }
}

// Newton's third law: every pair contact adds F to one particle and -F to
// the other, so in a fully periodic box without walls or gravity the total
// momentum stays at its initial value up to rounding. Rounding: each of the
// ~1e3 contact forces per step enters two sums with relative error ~1e-16,
// so after 300 steps the drift is far below 1e-11 of sum m |v|.
TEST(FusedContact, FusedPathConservesMomentum) {
  SceneOptions o;
  o.walls = false;
  o.gravity = false;
  auto law = std::make_shared<CountingFusedLaw>(registered_law("hertz-mindlin"));
  auto solver = make_scene(o, law);
  const Vec3 p0 = solver->momentum();
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), solver->state().velocity);
  auto m = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), solver->state().mass);
  double scale = 0.0;
  for (std::size_t i = 0; i < v.extent(0); ++i) scale += m(i) * norm(v(i));
  long contacts = 0;
  for (int step = 0; step < 300; ++step) {
    solver->step();
    contacts += solver->contacts();
  }
  EXPECT_GT(contacts, 300);
  EXPECT_EQ(law->compute_calls, 0);
  EXPECT_LT(norm(solver->momentum() - p0), 1e-11 * scale);
}

std::string construction_error(const SceneOptions& o, std::shared_ptr<ContactLaw> law) {
  try {
    make_scene(o, std::move(law));  // the constructor computes the forces at t = 0
  } catch (const contact_laws::ContactLawError& e) {
    return e.what();
  }
  return "";
}

// An invalid contact (unknown material) is a typed error from either path,
// with the same message: the same batch index (pair contacts first, then
// wall contacts) and the same values.
TEST(FusedContact, InvalidContactsRaiseTheBatchedPathsError) {
  for (const SceneKind kind : {SceneKind::Spheres, SceneKind::EllipsoidsAndSpheres}) {
    for (const bool wall : {false, true}) {
      SceneOptions o;
      o.kind = kind;
      (wall ? o.bad_wall_material : o.bad_particle_material) = 7;
      const std::string fused = construction_error(o, registered_law("hertz-mindlin"));
      const std::string batched =
          construction_error(o, std::make_shared<ComputeOnlyLaw>(registered_law("hertz-mindlin")));
      EXPECT_NE(fused.find("is invalid (materials"), std::string::npos) << fused;
      EXPECT_NE(fused.find(" of 2;"), std::string::npos) << fused;
      EXPECT_NE(fused.find("7"), std::string::npos) << fused;
      EXPECT_EQ(fused, batched);
      // Not the first contact of the batch: the index counts the valid contacts before it.
      const std::size_t at = fused.find("pair ");
      ASSERT_NE(at, std::string::npos) << fused;
      EXPECT_GT(std::stoi(fused.substr(at + 5)), 0) << fused;
    }
  }
}

}  // namespace
