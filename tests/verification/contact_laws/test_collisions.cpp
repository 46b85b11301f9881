// Collisions integrated in the test itself (symplectic Euler, dt a small
// fraction of the contact time), calling only the law's batch compute(),
// against independent references:
//  - linear spring-dashpot: restitution = the input e; force-contact time of
//    the clipped dashpot, Schwager & Poeschel (2007), Granular Matter 9:465;
//  - Hertz, elastic: maximum overlap, peak force and contact time of Hertz
//    theory (Johnson 1985, Contact Mechanics, sec. 11.1), the style of
//    Chung & Ooi (2011), Granular Matter 13:643, tests 1 and 2;
//  - Hertz with Tsuji damping: measured against the input restitution, and
//    with the textbook beta against the Schwager & Poeschel clipped-dashpot e;
//  - oblique impact on a wall in gross sliding (Chung & Ooi test 4 style):
//    rigid-body impulse theory (Maw, Barber & Fawcett 1976):
//      v_t' = v_t - mu (1 + e) v_n,  omega' = 5 mu (1 + e) v_n / (2 R).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "contact_law_harness.hpp"

namespace {

using sqdem::ContactKinematics;
using sqdem::ContactLaw;
using sqdem::ContactMaterial;
using sqdem::Vec3;
using sqdem::test::BatchRunner;
using sqdem::test::make_contact_law;
using sqdem::test::material;

double sphere_mass(double radius, double density) {
  return 4.0 / 3.0 * M_PI * radius * radius * radius * density;
}

struct HeadOn {
  double restitution = 0.0;
  double force_time = 0.0;    // time with F_n > 0 [s]
  double overlap_time = 0.0;  // time with delta > 0 [s]
  double max_overlap = 0.0;
  double peak_force = 0.0;
};

// Spheres A and B on the x axis, touching at t = 0, approaching at v; B may be
// a wall (mass_b = inf: it never moves, m* = m_A).
HeadOn head_on(const ContactLaw& law, double ra, double rb, double ma, double mb, double v, double dt,
               int material_b = 0) {
  BatchRunner run(1);
  const bool wall = std::isinf(mb);
  // For a wall, xb is the position of its surface.
  double xa = 0.0, xb = wall ? ra : ra + rb, va = v, vb = 0.0;
  const double m_eff = wall ? ma : ma * mb / (ma + mb);
  const double r_eff = wall ? ra : ra * rb / (ra + rb);
  HeadOn out;
  for (long step = 0; step < 100000000; ++step) {
    ContactKinematics c;
    c.overlap = (wall ? ra : ra + rb) - (xb - xa);
    if (step > 0 && c.overlap <= 0.0) break;
    c.normal = {1.0, 0.0, 0.0};
    c.relative_velocity = {vb - va, 0.0, 0.0};
    c.effective_mass = m_eff;
    c.effective_radius = r_eff;
    c.material_b = material_b;
    run.set(0, c);
    run.run(law, dt);
    const double f = run.force(0).x;
    if (f > 0.0) out.force_time += dt;
    if (c.overlap > 0.0) out.overlap_time += dt;
    out.max_overlap = std::max(out.max_overlap, c.overlap);
    out.peak_force = std::max(out.peak_force, f);
    if (!wall) vb += f / mb * dt;
    va -= f / ma * dt;
    xa += va * dt;
    xb += vb * dt;
  }
  out.restitution = (vb - va) / v;
  return out;
}

// Force-contact time t* sqrt(k/m*) of the linear dashpot whose force is
// clipped at zero, Schwager & Poeschel (2007) eqs. 16-18 (written in their
// arctan branches, independently of the law's atan2 form).
double schwager_poeschel_time(double zeta) {
  if (zeta < 1.0 / std::sqrt(2.0)) {
    const double w = std::sqrt(1.0 - zeta * zeta);
    return (M_PI - std::atan(2.0 * zeta * w / (1.0 - 2.0 * zeta * zeta))) / w;
  }
  if (zeta < 1.0) {
    const double w = std::sqrt(1.0 - zeta * zeta);
    return std::atan(2.0 * zeta * w / (2.0 * zeta * zeta - 1.0)) / w;
  }
  const double big_w = std::sqrt(zeta * zeta - 1.0);
  return std::log((zeta + big_w) / (zeta - big_w)) / big_w;
}

ContactMaterial glass(double e, double mu = 0.5) { return material(2500.0, 4.8e10, 0.2, e, mu); }

TEST(ContactLawCollisions, LinearRestitutionAndContactTime) {
  auto law = make_contact_law("linear-spring-dashpot");
  const double ra = 2e-3, rb = 3e-3, v = 1.0;
  const double ma = sphere_mass(ra, 2500.0), mb = sphere_mass(rb, 2500.0);
  const double m_eff = ma * mb / (ma + mb), r_eff = ra * rb / (ra + rb);
  std::printf("  linear spring-dashpot, glass spheres R = 2, 3 mm, v = 1 m/s, dt = t_c/20000\n");
  std::printf("  %6s %12s %10s %12s %12s %10s %14s\n", "e", "e measured", "error", "t_F [s]", "t_SP [s]",
              "error", "pi/w_d textbook");
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9, 0.97}) {
    law->set_materials({glass(e)});
    const double kn = law->normal_stiffness(0, 0, r_eff, 0.0);
    const double w0 = std::sqrt(kn / m_eff);
    // The law's damping ratio, read from its force: eta = (F(v_n = -1) - F(0)) / 1.
    ContactKinematics c;
    c.overlap = 1e-7;
    c.normal = {1.0, 0.0, 0.0};
    c.effective_mass = m_eff;
    c.effective_radius = r_eff;
    BatchRunner probe(1);
    probe.set(0, c);
    probe.run(*law, 0.0);
    const double f0 = probe.force(0).x;
    c.relative_velocity = {-1.0, 0.0, 0.0};
    probe.set(0, c);
    probe.run(*law, 0.0);
    const double zeta = (probe.force(0).x - f0) / (2.0 * std::sqrt(m_eff * kn));
    const double t_ref = schwager_poeschel_time(zeta) / w0;
    const double dt = t_ref / 20000.0;
    const HeadOn h = head_on(*law, ra, rb, ma, mb, v, dt);
    const double l = std::log(e), zeta_textbook = -l / std::sqrt(M_PI * M_PI + l * l);
    std::printf("  %6.2f %12.6f %10.2e %12.5e %12.5e %10.2e %14.5e\n", e, h.restitution, h.restitution - e,
                h.force_time, t_ref, h.force_time / t_ref - 1.0,
                M_PI / (w0 * std::sqrt(1.0 - zeta_textbook * zeta_textbook)));
    // First-order integration with dt = t_c/20000: errors O(dt/t_c) = 5e-5,
    // well inside the 1e-3 required of the damping model.
    EXPECT_NEAR(h.restitution, e, 1e-3) << e;
    // Contact ends within one step of t*: 1% leaves room for the O(dt) drift.
    EXPECT_NEAR(h.force_time / t_ref, 1.0, 1e-2) << e;
    // After the force has vanished the pair coasts apart; delta reaches zero
    // 2 zeta / w0 later (delta* / |d delta/dt| = eta / k at the force zero).
    EXPECT_NEAR(h.overlap_time, t_ref + 2.0 * zeta / w0, 1e-2 * h.overlap_time) << e;
  }
  // The textbook ratio with the clipped force rebounds with the Schwager &
  // Poeschel e of that ratio, not with e (0.5 -> 0.5503).
  auto textbook = make_contact_law("linear-spring-dashpot", ", damping: textbook");
  textbook->set_materials({glass(0.5)});
  const double l = std::log(0.5), zeta = -l / std::sqrt(M_PI * M_PI + l * l);
  const double w0 = std::sqrt(textbook->normal_stiffness(0, 0, r_eff, 0.0) / m_eff);
  const HeadOn h = head_on(*textbook, ra, rb, ma, mb, v, schwager_poeschel_time(zeta) / w0 / 20000.0);
  EXPECT_NEAR(h.restitution, std::exp(-zeta * schwager_poeschel_time(zeta)), 1e-3);
  EXPECT_GT(h.restitution, 0.54);
}

struct HertzTheory {
  double max_overlap, peak_force, contact_time;
};

// Johnson (1985) sec. 11.1: delta_max = (15 m* v^2 / (16 Y* sqrt R*))^(2/5),
// F_max = (4/3) Y* sqrt(R*) delta_max^(3/2), t_c = 2 (delta_max / v) I with
// I = int_0^1 (1 - x^(5/2))^(-1/2) dx = (2/5) B(2/5, 1/2) = 1.4716 (so
// t_c = 2.94 delta_max / v = 2.87 (m*^2 / (R* Y*^2 v))^(1/5)).
HertzTheory hertz_theory(double m_eff, double r_eff, double y_eff, double v) {
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  HertzTheory t;
  t.max_overlap = std::pow(15.0 * m_eff * v * v / (16.0 * y_eff * std::sqrt(r_eff)), 0.4);
  t.peak_force = 4.0 / 3.0 * y_eff * std::sqrt(r_eff) * std::pow(t.max_overlap, 1.5);
  t.contact_time = 2.0 * t.max_overlap / v * integral;
  return t;
}

TEST(ContactLawCollisions, ElasticHertzAgainstHertzTheory) {
  // Chung & Ooi (2011) test 1 (two equal glass spheres) and test 2 (sphere
  // on a rigid plane) with the glass of test 1: R = 0.01 m, Y = 48 GPa,
  // nu = 0.2, rho = 2500 kg/m^3, approach speed 10 m/s; e = 1 (no damping).
  auto law = make_contact_law("hertz-mindlin");
  ContactMaterial wall = glass(1.0);
  wall.young = 1e25;  // rigid
  law->set_materials({glass(1.0), wall});
  const double r = 0.01, v = 10.0, m = sphere_mass(r, 2500.0);
  const double y = 4.8e10, nu = 0.2;
  struct Case {
    const char* name;
    double rb, mb, r_eff, m_eff, y_eff;
    int material_b;
  };
  const Case cases[] = {{"sphere-sphere", r, m, 0.5 * r, 0.5 * m, y / (2.0 * (1.0 - nu * nu)), 0},
                        {"sphere-wall", INFINITY, INFINITY, r, m, y / (1.0 - nu * nu), 1}};
  for (const Case& k : cases) {
    const HertzTheory t = hertz_theory(k.m_eff, k.r_eff, k.y_eff, v);
    const HeadOn h = head_on(*law, r, k.rb, m, k.mb, v, t.contact_time / 20000.0, k.material_b);
    std::printf(
        "  %s: delta_max %.6e (theory %.6e, %+.1e), F_max %.6e N (%.6e, %+.1e), t_c %.6e s (%.6e, %+.1e), e "
        "%.6f\n",
        k.name, h.max_overlap, t.max_overlap, h.max_overlap / t.max_overlap - 1.0, h.peak_force, t.peak_force,
        h.peak_force / t.peak_force - 1.0, h.overlap_time, t.contact_time,
        h.overlap_time / t.contact_time - 1.0, h.restitution);
    // dt = t_c/20000 with a first-order scheme: errors of order 1e-4; the
    // 1% of the brief would hide a wrong constant, so 1e-3.
    EXPECT_NEAR(h.max_overlap / t.max_overlap, 1.0, 1e-3) << k.name;
    EXPECT_NEAR(h.peak_force / t.peak_force, 1.0, 1e-3) << k.name;
    EXPECT_NEAR(h.overlap_time / t.contact_time, 1.0, 1e-3) << k.name;
    EXPECT_NEAR(h.restitution, 1.0, 1e-3) << k.name;  // energy conserved
  }
}

TEST(ContactLawCollisions, DampedHertzRestitution) {
  // Default damping: beta inverted so that the clipped collision rebounds
  // with e. Textbook (LIGGGHTS) beta = ln e / sqrt(ln^2 e + pi^2): it rebounds
  // like the clipped linear dashpot with zeta = -beta, i.e. with
  // exp(-zeta t*(zeta)) of Schwager & Poeschel (2007). dt = t_c/20000 keeps
  // the integration error near 1e-5 (table below); 1e-3 is the linear law's
  // requirement.
  auto exact = make_contact_law("hertz-mindlin");
  auto textbook = make_contact_law("hertz-mindlin", ", damping: textbook");
  const double r = 0.01, v = 10.0, m = sphere_mass(r, 2500.0);
  const double y_eff = 4.8e10 / (2.0 * (1.0 - 0.04));
  const HertzTheory t = hertz_theory(0.5 * m, 0.5 * r, y_eff, v);
  std::printf("  Hertz + Tsuji damping, glass spheres R = 10 mm, v = 10 m/s, dt = t_c/20000\n");
  std::printf("  %6s %12s %10s | %16s %16s %10s\n", "e", "e (exact)", "error", "e (textbook)",
              "S&P prediction", "error");
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9, 0.95}) {
    exact->set_materials({glass(e)});
    textbook->set_materials({glass(e)});
    const double dt = t.contact_time / 20000.0;
    const HeadOn h = head_on(*exact, r, r, m, m, v, dt);
    const HeadOn h_textbook = head_on(*textbook, r, r, m, m, v, dt);
    const double l = std::log(e), zeta = -l / std::sqrt(M_PI * M_PI + l * l);
    const double predicted = std::exp(-zeta * schwager_poeschel_time(zeta));
    std::printf("  %6.2f %12.6f %10.2e | %16.6f %16.6f %10.2e\n", e, h.restitution, h.restitution - e,
                h_textbook.restitution, predicted, h_textbook.restitution - predicted);
    EXPECT_NEAR(h.restitution, e, 1e-3) << e;
    EXPECT_NEAR(h_textbook.restitution, predicted, 1e-3) << e;
  }
  // e of the Tsuji form does not depend on the impact speed (its damping
  // scales with delta^(1/4), so the scaled equation has no speed in it).
  exact->set_materials({glass(0.5)});
  for (double speed : {0.1, 1.0}) {
    const HertzTheory ts = hertz_theory(0.5 * m, 0.5 * r, y_eff, speed);
    EXPECT_NEAR(head_on(*exact, r, r, m, m, speed, ts.contact_time / 20000.0).restitution, 0.5, 1e-3)
        << speed;
  }
}

struct Oblique {
  double normal_restitution, tangential_velocity, spin;
};

// A sphere (radius R, mass m, I = 2/5 m R^2) hits the plane z = 0 with speed
// v at angle theta from the normal; no gravity. A is the sphere, B the wall,
// n = -z, the contact point in the middle of the overlap.
Oblique oblique_impact(const ContactLaw& law, double r, double m, double v, double theta, double dt) {
  BatchRunner run(1);
  const double inertia = 0.4 * m * r * r;
  Vec3 x{0.0, 0.0, r}, vel{v * std::sin(theta), 0.0, -v * std::cos(theta)}, omega;
  const Vec3 n{0.0, 0.0, -1.0};
  for (long step = 0; step < 100000000; ++step) {
    ContactKinematics c;
    c.overlap = r - x.z;
    if (step > 0 && c.overlap <= 0.0) break;
    c.normal = n;
    c.lever_a = (r - 0.5 * c.overlap) * n;
    c.relative_velocity = -(vel + sqdem::cross(omega, c.lever_a));
    c.relative_angular_velocity = -omega;
    c.effective_mass = m;
    c.effective_radius = r;
    c.material_b = 1;
    run.set(0, c);
    run.run(law, dt);
    const Vec3 f = -run.force(0);
    const Vec3 torque = sqdem::cross(c.lever_a, f) - run.torque(0);
    vel += (dt / m) * f;
    omega += (dt / inertia) * torque;
    x += dt * vel;
  }
  return {vel.z / (v * std::cos(theta)), vel.x, omega.y};
}

TEST(ContactLawCollisions, ObliqueImpactInGrossSliding) {
  // Chung & Ooi (2011) test 4 (after Kharaz, Gorham & Salman 2001): alumina
  // sphere R = 2.5 mm, rho = 4000 kg/m^3, Y = 380 GPa, nu = 0.23, mu = 0.092,
  // e = 0.98, speed 3.9 m/s, on a rigid plane. Gross sliding holds over the
  // whole contact when tan(theta) > 7/2 mu (1 + e) = 0.64 (theta > 32.5 deg).
  const double r = 2.5e-3, rho = 4000.0, v = 3.9, mu = 0.092, e = 0.98;
  const double m = sphere_mass(r, rho);
  const ContactMaterial alumina = material(rho, 3.8e11, 0.23, e, mu);
  ContactMaterial wall = alumina;
  wall.young = 1e25;
  for (const char* name : {"linear-spring-dashpot", "hertz-mindlin"}) {
    auto law = make_contact_law(name);
    law->set_materials({alumina, wall});
    const double y_eff = 3.8e11 / (1.0 - 0.23 * 0.23);
    const double t_c = hertz_theory(m, r, y_eff, v).contact_time;  // a scale for dt only
    for (double degrees : {45.0, 60.0, 80.0}) {
      const double theta = degrees * M_PI / 180.0;
      const Oblique o = oblique_impact(*law, r, m, v, theta, t_c / 20000.0);
      const double vn = v * std::cos(theta), vt = v * std::sin(theta);
      // The impulse result with the normal restitution the contact actually produced.
      const double impulse = mu * (1.0 + o.normal_restitution) * vn;
      const double vt_ref = vt - impulse, spin_ref = 5.0 * impulse / (2.0 * r);
      std::printf(
          "  %s theta %4.1f: e_n %.5f, v_t' %.6f (rigid body %.6f, %+.1e), omega' %.3f (%.3f, %+.1e)\n", name,
          degrees, o.normal_restitution, o.tangential_velocity, vt_ref, o.tangential_velocity / vt_ref - 1.0,
          o.spin, spin_ref, o.spin / spin_ref - 1.0);
      // The Coulomb limit is exact while sliding, so only the lever arm
      // (R - delta/2 instead of R, delta/R ~ 1e-3) and dt separate the two: 2%.
      EXPECT_NEAR(o.tangential_velocity / vt_ref, 1.0, 0.02) << name << " " << degrees;
      EXPECT_NEAR(o.spin / spin_ref, 1.0, 0.02) << name << " " << degrees;
      EXPECT_NEAR(o.normal_restitution, e, 0.02) << name << " " << degrees;
    }
  }
}

}  // namespace
