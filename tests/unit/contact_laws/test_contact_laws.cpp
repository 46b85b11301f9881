// Contact-law plugins (linear-spring-dashpot, hertz-mindlin) pair by pair,
// against closed forms:
//  Hertz force-overlap F = (4/3) Y* sqrt(R*) delta^(3/2) and stiffness ratio
//  k_t/k_n = 2(1-nu)/(2-nu) (Johnson 1985, Contact Mechanics, eqs. 4.22-4.23, 7.8; Mindlin 1949);
//  the linear spring F = k_n delta; the Coulomb limit |F_t| = mu |F_n| while sliding (paper eq. 8);
//  the rolling torque of Ai et al. (2011) model A; and the batch kernel against the per-pair function.
// Tolerances: 1e-12 relative where the law evaluates the same closed form
// (only rounding differs); finite differences as stated where used.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "contact_law_harness.hpp"
#include "sqdem/contact_laws/hertz_mindlin.hpp"
#include "sqdem/contact_laws/linear_spring_dashpot.hpp"

namespace {

using sqdem::ContactKinematics;
using sqdem::ContactMaterial;
using sqdem::Vec3;
using sqdem::contact_laws::ContactLawError;
using sqdem::test::BatchRunner;
using sqdem::test::make_contact_law;
using sqdem::test::material;

// Glass, as in Chung & Ooi (2011) test 1 (Y = 48 GPa, nu = 0.2).
ContactMaterial glass(double e = 1.0, double mu = 0.5, double mu_r = 0.0) {
  return material(2500.0, 4.8e10, 0.2, e, mu, mu_r);
}

ContactKinematics resting_contact(double overlap, double radius = 5e-3, double mass = 1e-2) {
  ContactKinematics c;
  c.overlap = overlap;
  c.normal = {0.0, 0.0, 1.0};
  c.effective_radius = radius;
  c.effective_mass = mass;
  return c;
}

Vec3 one_force(const sqdem::ContactLaw& law, const ContactKinematics& c, Vec3 spring = {}, double dt = 1e-7,
               Vec3* spring_out = nullptr, Vec3* torque_out = nullptr) {
  BatchRunner run(1);
  run.set(0, c);
  run.set_spring(0, spring);
  run.run(law, dt);
  if (spring_out) *spring_out = run.spring(0);
  if (torque_out) *torque_out = run.torque(0);
  return run.force(0);
}

TEST(ContactLaws, HertzForceOverlap) {
  auto law = make_contact_law("hertz-mindlin");
  const ContactMaterial g = glass();
  law->set_materials({g});
  const double y_eff = g.young / (2.0 * (1.0 - g.poisson * g.poisson));  // two equal spheres
  const double r = 5e-3;
  for (double delta : {1e-7, 1e-6, 1e-5, 1e-4}) {
    const Vec3 f = one_force(*law, resting_contact(delta, r));
    const double hertz = 4.0 / 3.0 * y_eff * std::sqrt(r) * std::pow(delta, 1.5);
    EXPECT_NEAR(f.z, hertz, 1e-12 * hertz) << delta;
    EXPECT_EQ(f.x, 0.0);
    EXPECT_EQ(f.y, 0.0);
    // Tangent stiffness against a central difference of the force itself:
    // truncation (h/delta)^2 ~ 1e-8, rounding eps F/h ~ 1e-12.
    const double h = 1e-4 * delta;
    const double fd = (one_force(*law, resting_contact(delta + h, r)).z -
                       one_force(*law, resting_contact(delta - h, r)).z) /
                      (2.0 * h);
    EXPECT_NEAR(law->normal_stiffness(0, 0, r, delta), fd, 1e-7 * fd);
  }
}

TEST(ContactLaws, LinearForceOverlap) {
  const ContactMaterial g = glass();
  const double y_eff = g.young / (2.0 * (1.0 - g.poisson * g.poisson));
  const double r = 5e-3;
  {
    // k_n = (4/3) Y* sqrt(R* delta_ref), delta_ref = 0.02 R*: the Hertz force at delta_ref.
    auto law = make_contact_law("linear-spring-dashpot", ", reference_overlap: 0.02");
    law->set_materials({g});
    const double kn = 4.0 / 3.0 * y_eff * std::sqrt(r * 0.02 * r);
    for (double delta : {1e-7, 1e-5, 1e-4}) {
      EXPECT_NEAR(one_force(*law, resting_contact(delta, r)).z, kn * delta, 1e-12 * kn * delta);
      EXPECT_NEAR(law->normal_stiffness(0, 0, r, delta), kn, 1e-12 * kn);
    }
    const double delta_ref = 0.02 * r;
    const double hertz = 4.0 / 3.0 * y_eff * std::sqrt(r) * std::pow(delta_ref, 1.5);
    EXPECT_NEAR(one_force(*law, resting_contact(delta_ref, r)).z, hertz, 1e-12 * hertz);
  }
  {
    auto law = make_contact_law("linear-spring-dashpot", ", normal_stiffness: 2.5e5");
    law->set_materials({g});
    EXPECT_NEAR(one_force(*law, resting_contact(3e-6, r)).z, 2.5e5 * 3e-6, 1e-12 * 0.75);
    EXPECT_DOUBLE_EQ(law->normal_stiffness(0, 0, r, 0.0), 2.5e5);
  }
}

TEST(ContactLaws, EffectiveModuliOfMaterialPairs) {
  using namespace sqdem::contact_laws;
  const ContactMaterial g = glass();
  const ContactMaterial steel = material(7800.0, 2.1e11, 0.3, 0.9, 0.4);
  ContactMaterial rigid_wall = steel;
  rigid_wall.young = 1e30;
  // Two equal bodies: Y* = Y / (2 (1 - nu^2)); against a rigid body: Y / (1 - nu^2).
  EXPECT_NEAR(effective_young(g, g), g.young / (2.0 * (1.0 - 0.04)), 1e-12 * g.young);
  EXPECT_NEAR(effective_young(g, rigid_wall), g.young / (1.0 - 0.04), 1e-12 * g.young);
  // Johnson eq. 4.22 written out for glass on steel.
  EXPECT_NEAR(effective_young(g, steel), 1.0 / (0.96 / 4.8e10 + 0.91 / 2.1e11), 1e-3);
  EXPECT_DOUBLE_EQ(effective_young(g, steel), effective_young(steel, g));
  // Mindlin: G* = G / (2 (2 - nu)) for two equal bodies, G = Y / (2 (1 + nu)).
  EXPECT_NEAR(effective_shear(g, g), g.young / (2.0 * 1.2) / (2.0 * 1.8), 1e-12 * g.young);

  // Through the plugin: the tangential stiffness of a stuck contact (no
  // damping, huge mu) over the normal tangent stiffness is Mindlin's
  // 2 (1 - nu) / (2 - nu) for equal materials.
  auto law = make_contact_law("hertz-mindlin");
  law->set_materials({glass(1.0, 100.0)});
  ContactKinematics c = resting_contact(1e-5);
  c.relative_velocity = {1e-3, 0.0, 0.0};
  const double dt = 1e-7;
  const Vec3 f = one_force(*law, c, {}, dt);
  const double kt = -f.x / (c.relative_velocity.x * dt);
  const double kn = law->normal_stiffness(0, 0, c.effective_radius, c.overlap);
  EXPECT_NEAR(kt / kn, 2.0 * (1.0 - 0.2) / (2.0 - 0.2), 1e-12);
}

TEST(ContactLaws, PairMixingRulesOfFriction) {
  // A contact forced to slide carries |F_t| = mu_pair |F_n|, which reads the
  // mixed friction back: geometric sqrt(0.2 * 0.8) = 0.4, mean 0.5, min 0.2.
  for (const auto& [rule, expected] :
       {std::pair<const char*, double>{"geometric", 0.4}, {"mean", 0.5}, {"min", 0.2}}) {
    auto law = make_contact_law("linear-spring-dashpot", std::string(", pair_mixing: ") + rule);
    law->set_materials({glass(1.0, 0.2), glass(1.0, 0.8)});
    for (int swap = 0; swap < 2; ++swap) {
      ContactKinematics c = resting_contact(1e-5);
      c.material_a = swap;
      c.material_b = 1 - swap;
      c.relative_velocity = {0.0, 2.0, 0.0};
      const Vec3 f = one_force(*law, c, {}, 1e-3);
      EXPECT_NEAR(std::hypot(f.x, f.y) / f.z, expected, 1e-12) << rule;
    }
    // Equal materials keep their own value under every rule.
    ContactKinematics c = resting_contact(1e-5);
    c.material_a = c.material_b = 1;
    c.relative_velocity = {0.0, 2.0, 0.0};
    const Vec3 f = one_force(*law, c, {}, 1e-3);
    EXPECT_NEAR(std::hypot(f.x, f.y) / f.z, 0.8, 1e-12) << rule;
  }
}

TEST(ContactLaws, SpringRotationKeepsTangentPlaneAndLength) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    const Vec3 spring{1e-5 * u(rng), 1e-5 * u(rng), 1e-5 * u(rng)};
    const Vec3 n = sqdem::normalized(Vec3{u(rng), u(rng), u(rng)});
    const Vec3 turned = sqdem::contact_laws::rotate_onto_tangent_plane(spring, n);
    EXPECT_LE(std::abs(sqdem::dot(turned, n)), 1e-14 * sqdem::norm(spring));
    EXPECT_NEAR(sqdem::norm(turned), sqdem::norm(spring), 1e-14 * sqdem::norm(spring));
  }
  // Through the plugin: a stored spring (1, 0, 2) um with normal z and no
  // motion becomes (sqrt 5, 0, 0) um and pulls back with -k_t xi.
  auto law = make_contact_law("linear-spring-dashpot");
  law->set_materials({glass(1.0, 100.0)});
  const ContactKinematics c = resting_contact(1e-5);
  Vec3 out;
  const Vec3 f = one_force(*law, c, {1e-6, 0.0, 2e-6}, 1e-7, &out);
  EXPECT_NEAR(out.x, std::sqrt(5.0) * 1e-6, 1e-20);
  EXPECT_EQ(out.y, 0.0);
  EXPECT_EQ(out.z, 0.0);
  const double kt = 2.0 / 7.0 * law->normal_stiffness(0, 0, c.effective_radius, c.overlap);
  EXPECT_NEAR(f.x, -kt * out.x, 1e-12 * kt * out.x);
}

TEST(ContactLaws, CoulombLimitIsExactWhileSliding) {
  for (const char* name : {"linear-spring-dashpot", "hertz-mindlin"}) {
    for (double e : {1.0, 0.5}) {
      auto law = make_contact_law(name, ", tangential_damping: false");
      const double mu = 0.3;
      law->set_materials({glass(e, mu)});
      ContactKinematics c = resting_contact(1e-5);
      c.relative_velocity = {1.0, 0.0, 0.0};  // k_t v dt >> mu F_n: gross sliding
      Vec3 spring;
      const Vec3 f = one_force(*law, c, {}, 1e-3, &spring);
      EXPECT_NEAR(-f.x, mu * f.z, 1e-12 * f.z) << name;
      EXPECT_EQ(f.y, 0.0);
      // Sliding convention: the spring is shortened to k_t |xi| = mu |F_n|.
      const double kn = law->normal_stiffness(0, 0, c.effective_radius, c.overlap);
      const double kt = std::string(name) == "hertz-mindlin" ? kn * 2.0 * 0.8 / 1.8 : kn * 2.0 / 7.0;
      EXPECT_NEAR(kt * spring.x, mu * f.z, 1e-12 * f.z) << name;
      // The pair then stops: the stored spring holds the force exactly at the limit, without sliding.
      c.relative_velocity = {};
      Vec3 held;
      const Vec3 f2 = one_force(*law, c, spring, 1e-3, &held);
      EXPECT_NEAR(-f2.x, mu * f2.z, 1e-12 * f2.z) << name;
      EXPECT_DOUBLE_EQ(held.x, spring.x);
    }
  }
}

TEST(ContactLaws, NormalForceIsNeverAttractive) {
  for (const char* name : {"linear-spring-dashpot", "hertz-mindlin"}) {
    auto law = make_contact_law(name);
    law->set_materials({glass(0.3, 0.5)});
    ContactKinematics c = resting_contact(1e-6);
    const double elastic = one_force(*law, c).z;
    c.relative_velocity = {0.5, 0.0, -5.0};  // approaching
    const double approaching = one_force(*law, c).z;
    // Precondition: the dashpot share eta |v_n| exceeds the spring force, so
    // the unclipped force of the separating pair below would be attractive.
    ASSERT_GT(approaching - elastic, elastic) << name;
    c.relative_velocity = {0.5, 0.0, 5.0};  // separating
    Vec3 spring;
    const Vec3 f = one_force(*law, c, {1e-7, 0.0, 0.0}, 1e-7, &spring);
    EXPECT_EQ(f.z, 0.0) << name;
    // Zero normal force leaves no friction either, and no stored spring.
    EXPECT_EQ(f.x, 0.0) << name;
    EXPECT_EQ(sqdem::norm(spring), 0.0) << name;
  }
}

TEST(ContactLaws, RollingTorqueOpposesRelativeRotation) {
  auto law = make_contact_law("hertz-mindlin");
  law->set_materials({glass(0.9, 0.5, 0.1), glass(0.9, 0.5, 0.0)});
  ContactKinematics c = resting_contact(1e-5);
  c.relative_angular_velocity = {0.0, 3.0, 1.0};
  Vec3 torque;
  const Vec3 f = one_force(*law, c, {}, 1e-7, nullptr, &torque);
  // Ai et al. (2011) model A: |M_r| = mu_r R* |F_n|, along -omega_rel.
  const double w = sqdem::norm(c.relative_angular_velocity);
  EXPECT_NEAR(sqdem::norm(torque), 0.1 * c.effective_radius * f.z, 1e-12 * 0.1 * c.effective_radius * f.z);
  EXPECT_NEAR(sqdem::dot(torque, c.relative_angular_velocity) / (sqdem::norm(torque) * w), -1.0, 1e-12);
  // mu_r = 0 on either side (geometric mixing) switches it off.
  for (int b : {0, 1}) {
    c.material_a = 1;
    c.material_b = b;
    one_force(*law, c, {}, 1e-7, nullptr, &torque);
    EXPECT_EQ(sqdem::norm(torque), 0.0);
  }
}

// The batch kernel of each plugin against evaluate_pair() with the same
// normal model and the mixed pair constants, over random pairs.
template <class NormalModel>
void expect_batch_equals_pairs(const std::string& name, const NormalModel& model) {
  using namespace sqdem::contact_laws;
  const std::vector<ContactMaterial> materials = {glass(0.7, 0.4, 0.05),
                                                  material(7800.0, 2.1e11, 0.3, 0.9, 0.2),
                                                  material(7800.0, 1e20, 0.3, 0.5, 0.6, 0.02)};
  auto law = make_contact_law(name);
  law->set_materials(materials);
  const int n = 200;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  BatchRunner run(n);
  std::vector<ContactKinematics> pairs(n);
  std::vector<Vec3> springs(n);
  for (int i = 0; i < n; ++i) {
    ContactKinematics& c = pairs[i];
    c.overlap = i % 10 == 0 ? 0.0 : 1e-4 * pos(rng);
    c.normal = sqdem::normalized(Vec3{u(rng), u(rng), u(rng)});
    c.relative_velocity = {u(rng), u(rng), u(rng)};
    c.relative_angular_velocity = {10 * u(rng), 10 * u(rng), 10 * u(rng)};
    c.effective_radius = 1e-3 + 5e-3 * pos(rng);
    c.effective_mass = 1e-4 + 1e-2 * pos(rng);
    c.material_a = static_cast<int>(rng() % 3);
    c.material_b = static_cast<int>(rng() % 3);
    springs[i] = {1e-6 * u(rng), 1e-6 * u(rng), 1e-6 * u(rng)};
    run.set(i, c);
    run.set_spring(i, springs[i]);
  }
  const double dt = 1e-6;
  run.run(*law, dt);
  const PairMixing mixing = PairMixing::Geometric;  // the schema default
  for (int i = 0; i < n; ++i) {
    const ContactKinematics& c = pairs[i];
    PairMaterial pm = mix_pair(materials[c.material_a], materials[c.material_b], mixing);
    pm.damping = model.damping_constant(pm.restitution);
    const PairContactResult r = evaluate_pair(model, pm, c, springs[i], dt);
    const double scale_f = 1e-300 + sqdem::norm(r.force_on_b),
                 scale_t = 1e-300 + sqdem::norm(r.rolling_torque_on_b);
    const double scale_s = 1e-300 + sqdem::norm(r.spring);
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(run.force(i)[d], r.force_on_b[d], 1e-13 * scale_f) << name << " pair " << i;
      EXPECT_NEAR(run.torque(i)[d], r.rolling_torque_on_b[d], 1e-13 * scale_t) << name << " pair " << i;
      EXPECT_NEAR(run.spring(i)[d], r.spring[d], 1e-13 * scale_s) << name << " pair " << i;
    }
  }
}

TEST(ContactLaws, BatchKernelEqualsPerPairFunction) {
  expect_batch_equals_pairs("linear-spring-dashpot", sqdem::contact_laws::LinearSpringDashpotNormal{});
  expect_batch_equals_pairs("hertz-mindlin", sqdem::contact_laws::HertzMindlinNormal{});
}

TEST(ContactLaws, BadInputIsATypedError) {
  auto law = make_contact_law("hertz-mindlin");
  ContactMaterial bad = glass();
  bad.poisson = 0.6;
  EXPECT_THROW(law->set_materials({bad}), ContactLawError);
  law->set_materials({glass(), glass()});
  ContactKinematics c = resting_contact(1e-6);
  c.material_b = 2;  // outside the table of two
  EXPECT_THROW(one_force(*law, c), ContactLawError);
  EXPECT_THROW(law->normal_stiffness(0, 5, 1e-3, 1e-6), ContactLawError);
}

TEST(ContactLaws, ClippedDashpotDampingRoundTrip) {
  using namespace sqdem::contact_laws;
  for (double e : {0.01, 0.1, 0.3, 0.6, 0.9, 0.99}) {
    const double zeta = damping_ratio_for_restitution(e);
    EXPECT_NEAR(clipped_dashpot_restitution(zeta), e, 1e-12) << e;
  }
  // Nearly elastic, clipping hardly matters: the textbook ratio
  // -ln e / sqrt(pi^2 + ln^2 e) is recovered to O(zeta^2).
  const double e = 0.999, l = std::log(e);
  EXPECT_NEAR(damping_ratio_for_restitution(e), -l / std::sqrt(M_PI * M_PI + l * l), 1e-6);
  EXPECT_DOUBLE_EQ(damping_ratio_for_restitution(1.0), 0.0);
}

}  // namespace
