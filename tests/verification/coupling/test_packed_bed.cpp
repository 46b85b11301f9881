// Packed bed against Ergun (1952): a settled bed held fixed
// (coupling.particles: fixed), air through it at three superficial
// velocities below U_mf; the pressure gradient inside the bed against
//   dp/L = 150 mu U (1-eps)^2 / (eps^3 (phi d_v)^2) + 1.75 rho U^2 (1-eps) / (eps^3 phi d_v)
// with eps measured from the particles (exact plane cuts of the snapshot's
// ellipsoids) over the slab between the probes, and phi the shape's
// sphericity (closed form for a prolate spheroid).
//
// Two drag laws: Gidaspow with d = phi d_v, whose dense branch is Ergun with
// sphericity applied cell by cell (asserted against Ergun: a validation of
// DPVM voidage + sphericity + gas solver + probes, since nothing in the
// run sees the slab voidage), and Hoelzer-Sommerfeld x Di Felice (the
// paper's law), asserted against its own uniform-bed closed form. Tolerance 10%: the issue's, and about the
// scatter of packed-bed data around Ergun's correlation itself (Ergun 1952; Macdonald et al. 1979 report
// +-50% for the constants, the fit is good to ~10-20% for uniform spheres).
//
// Size (run time): 1 mm particles, a 6 x 6 mm periodic cross-section
// (periodic x, y: no wall channelling, so the slab voidage is the bed's),
// ~12 mm deep bed of 500 particles; gas cells 3 x 3 x 1.5 mm (>= 1.5 d_v per
// cell, ~15 particles per cell). The fill/settle is the cost (tens of
// seconds); the gas part is 300 steps on 2 x 2 x N cells.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "coupling_cases.hpp"
#include "sqdem/io/particle_snapshots.hpp"
#include "sqdem/math/vec3.hpp"

namespace {

using namespace coupling_cases;

constexpr double kRhoGas = 1.2, kMuGas = 1.8e-5, kRhoP = 2500.0;
constexpr double kSide = 0.006;                  // periodic cross-section [m]
constexpr double kDz = 0.0015;                   // gas cell height [m]
constexpr double kWindow = 0.02;                 // each inlet velocity is held this long [s]
const double kVelocities[3] = {0.1, 0.2, 0.35};  // superficial [m/s]; U_mf ~ 0.5 m/s (Wen-Yu, 1 mm glass)

struct BedCase {
  std::string name;
  double a, b;  // semi-axes a (body x), b = c [m]
  int count;
  double height;  // domain height (the fill region) [m]
  double z1, z2;  // probe heights (gas cell centres) [m]
};

// `label` names the run; `drag` is the body of the deck's drag map.
std::string deck(const BedCase& c, const std::string& label, const std::string& drag) {
  const int nz = static_cast<int>(std::lround(c.height / kDz));
  char buf[4096];
  std::snprintf(
      buf, sizeof buf,
      "name: ergun-%s-%s\n"
      "materials:\n"
      "  - {name: glass, density: %g, young: 1.0e5, poisson: 0.33, restitution: 0.3, friction: 0.3}\n"
      "domain: {lower: [0, 0, 0], upper: [%g, %g, %g], periodic: [x, y]}\n"
      "walls:\n"
      "  - {type: box, material: glass, lower: [0, 0, 0], upper: [%g, %g, %g], open_faces: [x-, x+, y-, "
      "y+]}\n"
      "particles:\n"
      "  - {count: %d, semi_axes: [%g, %g, %g], material: glass,\n"
      "     region: {lower: [0, 0, 0], upper: [%g, %g, %g]}}\n"
      "dem:\n"
      "  end_time: %g\n"
      "  settle: {speed_threshold: 0.002, max_time: 1.5}\n"
      "gas:\n"
      "  density: %g\n"
      "  viscosity: %g\n"
      "  cells: [2, 2, %d]\n"
      "  boundaries:\n"
      "    x_min: {type: periodic}\n"
      "    x_max: {type: periodic}\n"
      "    y_min: {type: periodic}\n"
      "    y_max: {type: periodic}\n"
      "    z_min: {type: inlet, schedule: [{time: 0, velocity: [0, 0, %g]}, {time: %g, velocity: [0, 0, "
      "%g]},\n"
      "                                   {time: %g, velocity: [0, 0, %g]}]}\n"
      "    z_max: {type: outlet, pressure: 0}\n"
      "  time: {dt: 2e-4}\n"
      "coupling:\n"
      "  drag: {model: %s}\n"
      "  particles: fixed\n"
      "observers:\n"
      "  - model: pressure-probes\n"
      "    every: 0.0005\n"
      "    probes:\n"
      "      - {name: a1, point: [0.0015, 0.0015, %g]}\n"
      "      - {name: a2, point: [0.0015, 0.0015, %g]}\n"
      "      - {name: b1, point: [0.0045, 0.0015, %g]}\n"
      "      - {name: b2, point: [0.0045, 0.0015, %g]}\n"
      "      - {name: c1, point: [0.0015, 0.0045, %g]}\n"
      "      - {name: c2, point: [0.0015, 0.0045, %g]}\n"
      "      - {name: d1, point: [0.0045, 0.0045, %g]}\n"
      "      - {name: d2, point: [0.0045, 0.0045, %g]}\n"
      "    drops:\n"
      "      - {name: da, lower: a1, upper: a2}\n"
      "      - {name: db, lower: b1, upper: b2}\n"
      "      - {name: dc, lower: c1, upper: c2}\n"
      "      - {name: dd, lower: d1, upper: d2}\n"
      "output: {monitor_interval: 0.01, progress_interval: 60, snapshot_interval: 10}\n",
      c.name.c_str(), label.c_str(), kRhoP, kSide, kSide, c.height, kSide, kSide, c.height, c.count, c.a, c.b,
      c.b, kSide, kSide, c.height, 3.0 * kWindow, kRhoGas, kMuGas, nz, kVelocities[0], kWindow,
      kVelocities[1], 2.0 * kWindow, kVelocities[2], drag.c_str(), c.z1, c.z2, c.z1, c.z2, c.z1, c.z2, c.z1,
      c.z2);
  return buf;
}

// Fraction of the unit ball below the plane at signed distance t from its centre.
double cap_fraction(double t) {
  t = std::clamp(t, -1.0, 1.0);
  return (t + 1.0) * (t + 1.0) * (2.0 - t) / 4.0;
}

struct Packing {
  double slab_voidage = 0.0;  // between z1 and z2
  double bed_height = 0.0;    // total solid / (A (1 - slab voidage))
  double order_p2 = 0.0;      // <P2(cos)> of the body-x axis with z (0: isotropic, -0.5: all flat)
  // Per particle centred in the slab: (pi d_v^2 / 4) / A_perp for vertical
  // flow (eq. 17), A_perp = pi sqrt(b^2 c^2 n_x^2 + a^2 c^2 n_y^2 + a^2 b^2 n_z^2)
  // for the body-frame flow direction n (projection of an ellipsoid).
  std::vector<double> phi_perp;
};

// An ellipsoid x = x0 + R diag(a, b, c) u, |u| <= 1, cut by z = h: the part
// below is the cap of the unit ball below (h - z0) / |diag(a,b,c) R^T e_z|.
Packing measure(const fs::path& run_dir, double z1, double z2) {
  const auto snaps = sqdem::io::list_snapshots(run_dir);
  EXPECT_FALSE(snaps.empty());
  const sqdem::io::Snapshot s = sqdem::io::read_snapshot(snaps.front().file);
  EXPECT_EQ(s.time, 0.0);  // the settled bed, as the gas sees it for the whole main phase
  double slab = 0.0, total = 0.0, p2 = 0.0;
  std::vector<double> phi_perp_list;
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s.exponents(i, 0), 2.0);
    EXPECT_EQ(s.exponents(i, 1), 2.0);
    const double ax[3] = {s.semi_axes(i, 0), s.semi_axes(i, 1), s.semi_axes(i, 2)};
    const sqdem::Quat q = normalized(
        sqdem::Quat{s.quaternion(i, 0), s.quaternion(i, 1), s.quaternion(i, 2), s.quaternion(i, 3)});
    const sqdem::Mat3 R = sqdem::rotation_matrix(q);
    double hz2 = 0.0;
    for (int k = 0; k < 3; ++k) hz2 += R(2, k) * R(2, k) * ax[k] * ax[k];
    const double hz = std::sqrt(hz2);
    const double volume = 4.0 / 3.0 * M_PI * ax[0] * ax[1] * ax[2];
    const double z0 = s.position(i, 2);
    slab += volume * (cap_fraction((z2 - z0) / hz) - cap_fraction((z1 - z0) / hz));
    total += volume;
    p2 += 1.5 * R(2, 0) * R(2, 0) - 0.5;
    if (z0 >= z1 && z0 < z2) {
      const double n[3] = {R(2, 0), R(2, 1), R(2, 2)};  // world z in the body frame
      const double area = M_PI * std::sqrt(ax[1] * ax[1] * ax[2] * ax[2] * n[0] * n[0] +
                                           ax[0] * ax[0] * ax[2] * ax[2] * n[1] * n[1] +
                                           ax[0] * ax[0] * ax[1] * ax[1] * n[2] * n[2]);
      phi_perp_list.push_back(M_PI * std::pow(ax[0] * ax[1] * ax[2], 2.0 / 3.0) / area);
    }
  }
  Packing p;
  p.slab_voidage = 1.0 - slab / (kSide * kSide * (z2 - z1));
  p.bed_height = total / (kSide * kSide * (1.0 - p.slab_voidage));
  p.order_p2 = p2 / static_cast<double>(s.size());
  p.phi_perp = phi_perp_list;
  return p;
}

// The Hoelzer-Sommerfeld x Di Felice law of the coupling (paper eqs. 13-16,
// coded here independently) for a uniform bed of voidage eps at superficial
// U: per particle f = 1/2 rho A_V C_D0(Re, phi, phi_perp) eps^(1-chi) w^2,
// w = U / eps, Re = eps rho d_v w / mu; in the gas -eps dp/dz = n f with
// n = (1 - eps) / V_p, averaged over the particles' orientations.
double holzer_sommerfeld_gradient(double U, double eps, double dv, double phi,
                                  const std::vector<double>& phi_perp) {
  const double w = U / eps, re = eps * kRhoGas * dv * w / kMuGas;
  const double d = 1.5 - std::log10(re), chi = 3.7 - 0.65 * std::exp(-0.5 * d * d);
  double f = 0.0;
  for (double pp : phi_perp)
    f += 0.5 * kRhoGas * 0.25 * M_PI * dv * dv * holzer_sommerfeld_cd0(re, phi, pp) *
         std::pow(eps, 1.0 - chi) * w * w;
  f /= static_cast<double>(phi_perp.size());
  const double n = (1.0 - eps) / (M_PI * dv * dv * dv / 6.0);
  return n * f / eps;
}

struct Measured {
  double gradient[3];  // dynamic dp/L per velocity [Pa/m]
  Packing pack;
};

Measured run_case(const BedCase& c, const std::string& drag, const std::string& drag_yaml, double phi,
                  double dv) {
  const DeckRun run = run_deck(c.name + "_" + drag, deck(c, drag, drag_yaml));
  Measured m;
  m.pack = measure(run.dir, c.z1, c.z2);
  const Packing& pack = m.pack;
  // Preconditions: the slab is inside the bed, away from the floor's
  // ordered first layers and the loose top.
  EXPECT_GT(c.z1, 2.0 * dv);
  EXPECT_LT(c.z2, pack.bed_height - 2.0 * dv) << "probe slab reaches the bed surface";
  EXPECT_EQ(run.summary["dem"]["coupling"]["floored_cell_steps"].get<long>(), 0);
  // The coupling's per-step audit, sum_i f_d,i against sum_j V_j F_pg,j:
  // the DPVM weights make the two mappings adjoint, so only round-off.
  const double imbalance = run.summary["dem"]["coupling"]["max_relative_momentum_imbalance"].get<double>();
  EXPECT_LT(imbalance, 1e-12);
  std::printf("[%s, %s] max relative momentum imbalance %.2e\n", c.name.c_str(), drag.c_str(), imbalance);
  const auto csv = read_csv(run.dir / "monitors" / "pressure.csv");
  const auto& t = csv.at("time");
  std::printf(
      "[%s, %s] %ld particles, slab voidage %.4f over z = [%.2f, %.2f] mm, bed height %.2f mm, "
      "phi %.4f, d_v %.3f mm, <P2(cos theta_axis,z)> = %.3f\n",
      c.name.c_str(), drag.c_str(), run.summary["dem"]["particles_final"].get<long>(), pack.slab_voidage,
      1e3 * c.z1, 1e3 * c.z2, 1e3 * pack.bed_height, phi, 1e3 * dv, pack.order_p2);
  for (int k = 0; k < 3; ++k) {
    // Second half of each window: the gas is incompressible and its drag
    // relaxation time eps rho / beta is ~1e-4 s, so the field is steady there.
    const double t0 = (k + 0.5) * kWindow, t1 = (k + 1.0) * kWindow;
    double drop = 0.0;
    for (const char* col : {"da", "db", "dc", "dd"}) drop += 0.25 * window_mean(t, csv.at(col), t0, t1);
    // The gas hydrostatic head rho_g g dz is part of the probe difference; Ergun is the dynamic drop.
    m.gradient[k] = drop / (c.z2 - c.z1) - kRhoGas * 9.81;
    const double ergun = ergun_gradient(kVelocities[k], pack.slab_voidage, dv, phi, kRhoGas, kMuGas);
    std::printf("[%s, %s] U = %.3f m/s (Re_p = %.1f): dp/L = %.1f Pa/m, Ergun %.1f Pa/m, deviation %+.2f%%",
                c.name.c_str(), drag.c_str(), kVelocities[k], kRhoGas * dv * kVelocities[k] / kMuGas,
                m.gradient[k], ergun, 100.0 * (m.gradient[k] - ergun) / ergun);
    if (drag == "holzer-sommerfeld") {
      const double own =
          holzer_sommerfeld_gradient(kVelocities[k], pack.slab_voidage, dv, phi, pack.phi_perp);
      std::printf("; the law's own uniform-bed value %.1f Pa/m (%+.2f%%)", own,
                  100.0 * (m.gradient[k] - own) / own);
    }
    std::printf("\n");
  }
  return m;
}

void check_case(const BedCase& c, double phi, double dv) {
  // Gidaspow with d = phi d_v (`diameter: surface-volume`): its dense branch
  // is Ergun's correlation with sphericity, evaluated per cell at the DPVM
  // voidage, so the comparison tests the coupling -- each particle's volume
  // mapped to the right cells, the sphericity of the shape table, the gas
  // solve. The 10% covers what the coupling adds: DPVM cell voidages that
  // scatter around the slab mean (Ergun is convex in eps) and cell-centre
  // probes. (With the default d = d_v the AR-2 bed gives -13..-14% of Ergun
  // with phi: the 1/phi^2 of the viscous term; see docs/coupling.md.)
  const Measured g = run_case(c, "gidaspow", "gidaspow, diameter: surface-volume", phi, dv);
  for (int k = 0; k < 3; ++k) {
    const double ergun = ergun_gradient(kVelocities[k], g.pack.slab_voidage, dv, phi, kRhoGas, kMuGas);
    EXPECT_NEAR(g.gradient[k], ergun, 0.10 * ergun) << c.name << ", gidaspow at U = " << kVelocities[k];
  }
  // Hoelzer-Sommerfeld x Di Felice (the paper's law): its measured drop
  // against its own closed form for a uniform bed at the measured voidage
  // (within 10%, as above). Against Ergun it is printed, not asserted: at
  // these dense voidages the paper's eps^(1-chi) form gives ~2.3x Ergun
  // (see the report; Di Felice 1994 writes f = f0 eps^(2-chi) on w^2).
  const Measured h = run_case(c, "holzer-sommerfeld", "holzer-sommerfeld", phi, dv);
  for (int k = 0; k < 3; ++k) {
    const double own =
        holzer_sommerfeld_gradient(kVelocities[k], h.pack.slab_voidage, dv, phi, h.pack.phi_perp);
    EXPECT_NEAR(h.gradient[k], own, 0.10 * own) << c.name << ", holzer-sommerfeld at U = " << kVelocities[k];
  }
}

TEST(PackedBed, SettledSpheresMatchErgun) {
  const double r = 0.0005;
  // 500 spheres settle to ~12.5 mm; slab 3.75..8.25 mm (cell centres).
  check_case({"spheres", r, r, 500, 0.045, 3.75e-3, 8.25e-3}, 1.0, 2.0 * r);
}

TEST(PackedBed, SettledProlateEllipsoidsMatchErgun) {
  // Aspect ratio 2 at d_v = 1 mm: b = 0.5 mm / 2^(1/3), a = 2 b. Inserted at
  // random orientations; they settle with a bias to lying flat (reported).
  const double b = 0.0005 / std::cbrt(2.0), a = 2.0 * b;
  // The fill region needs room for 500 bounding spheres of radius a (~25%).
  check_case({"prolate", a, b, 500, 0.12, 3.75e-3, 8.25e-3}, spheroid_sphericity(a, b), spheroid_dv(a, b));
}

}  // namespace
