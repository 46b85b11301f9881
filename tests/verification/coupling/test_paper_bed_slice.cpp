// The paper's bed, reduced (cases/paper-bed with slice.set): a 48 mm periodic
// slice of the column with 2000 AR-2 ellipsoids (d_v = 4 mm, 1450 kg/m^3,
// Table 3), run from the shipped decks with overrides, so that the decks a
// user runs are the decks tested. Three runs, chained as
// scripts/run-cases paper chains them: Rhodes' ramp (umf.yaml, which pours
// and settles the bed), then the bubbling bed at 2 U_mf (bubbling.yaml) from
// the same settled bed (dem.initial_state). The ramp's steps (0.05 s) and the
// bubbling time (0.8 s) are shorter than the decks'.
//
// Physical relations checked, each against an independent reference:
//  - U_mf within 15% of Ergun (1952) at incipient fluidization with the
//    settled bed's voidage and the spheroid's closed-form sphericity (the
//    issue's tolerance: the ramp's step is 0.1 m/s, ~10% of U_mf, and a
//    0.01 error in the voidage moves Ergun's U_mf by ~5%);
//  - the bubbling bed's mean pressure drop equals the buoyant weight per area
//    of the particles above the lower probe (momentum balance of a fluidized
//    bed without side walls), within 3 standard errors of block means;
// Not checked here: the Lacey index rising and D_z > D_x > D_y. The slice
// (4 x 2 gas cells across) slugs instead of bubbling: over 1.6 s at 2 U_mf
// its Lacey index stayed at 0.02-0.14 and D_x was 4e-6 m^2/s (window 0.05 s)
// against D_z = 6e-3; test_paper_bed_wide_slice checks them on a slice
// twice as wide, which bubbles (cases/paper-bed/README.md, "The slice").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "coupling_cases.hpp"
#include "sqdem/io/particle_snapshots.hpp"

namespace {

using namespace coupling_cases;

constexpr double kA = 0.00158, kC = 0.00316;  // Table 3, AR = 2.0 (prolate: c along body z)
constexpr double kRhoP = 1450.0, kRhoG = 1.205, kMu = 1.8e-5, kG = 9.81;
constexpr double kLx = 0.048, kLy = 0.024;  // slice.set
constexpr double kLowerProbe = 0.006;       // the decks' lower probe: the first cell centre

const fs::path kCases = fs::path(SQDEM_SOURCE_DIR) / "cases" / "paper-bed";


DeckRun run_case(const std::string& name, const std::string& deck, std::vector<std::string> overrides) {
  const fs::path base = case_dir(name);
  sqdem::sim::RunOptions o;
  o.deck_file = (kCases / deck).string();
  o.out_dir = (base / "run").string();
  o.overwrite = true;
  o.overrides = std::move(overrides);
  const int rc = sqdem::sim::run(o, sqdem::Registry::global());
  EXPECT_EQ(rc, 0) << "sqdem run of " << o.deck_file;
  DeckRun r;
  r.dir = base / "run";
  std::ifstream in(r.dir / "summary.json");
  r.summary = nlohmann::json::parse(in);
  return r;
}

double ergun_umf(double eps, double dv, double phi) {
  const double weight = (1.0 - eps) * (kRhoP - kRhoG) * kG;  // dp/L at incipient fluidization
  double lo = 1e-4, hi = 10.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ergun_gradient(mid, eps, dv, phi, kRhoG, kMu) < weight ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Fraction of a sphere of radius r (centre at z) that lies above the plane z0.
double volume_above(double z, double r, double z0) {
  const double h = std::clamp(z + r - z0, 0.0, 2.0 * r);  // cap height above the plane
  return h * h * (3.0 * r - h) / (4.0 * r * r * r);
}

class PaperBedSlice : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::vector<std::string> ramp = read_set_file(kCases / "slice.set");
    // Steps of 0.05 s from 0.5 to 1.5 m/s (the deck's 0.1 s from 0.3 m/s):
    // five packed steps below the paper's 0.975 m/s, five fluidized above.
    std::string schedule = "[";
    for (int k = 0; k <= 10; ++k) {
      char b[80];
      std::snprintf(b, sizeof b, "%s{time: %.2f, velocity: [0, 0, %.1f]}", k ? ", " : "", 0.05 * k,
                    0.5 + 0.1 * k);
      schedule += b;
    }
    ramp.push_back("gas.boundaries.z_min.schedule=" + schedule + "]");
    ramp.push_back("dem.end_time=0.55");
    ramp.push_back("observers.0.lower=[0.024, 0.012, 0.006]");
    ramp.push_back("observers.0.upper=[0.024, 0.012, 0.5]");
    umf_ = new DeckRun(run_case("paper_bed_umf", "umf.yaml", ramp));

    const auto& u = umf_->summary["observers"]["umf"]["umf_m_s"];
    ASSERT_FALSE(u.is_null()) << umf_->summary["observers"]["umf"].dump();
    std::vector<std::string> bubbling = read_set_file(kCases / "slice.set");
    bubbling.push_back("dem.initial_state=" + umf_->dir.string());
    bubbling.push_back("dem.end_time=0.8");
    bubbling.push_back("gas.boundaries.z_min.velocity=[0, 0, " + std::to_string(2.0 * u.get<double>()) + "]");
    bubbling.push_back(
        "observers.7.probes=[{name: bottom, point: [0.024, 0.012, 0.006]}, {name: top, point: [0.024, 0.012, "
        "1.002]}]");
    // Statistics from t = 0.3 s: the gas switched on lifts the bed as a plug,
    // which falls back and breaks into bubbles within ~0.2 s.
    bubbling.push_back("observers.0.start=0.3");  // time-average; the others take average_from
    for (int k = 1; k <= 8; ++k) bubbling.push_back("observers." + std::to_string(k) + ".average_from=0.3");
    bubbling.push_back("output.snapshot_interval=0.02");
    bubbling_ = new DeckRun(run_case("paper_bed_bubbling", "bubbling.yaml", bubbling));
  }
  static void TearDownTestSuite() {
    delete umf_;
    delete bubbling_;
  }
  static inline DeckRun* umf_ = nullptr;
  static inline DeckRun* bubbling_ = nullptr;
};

TEST_F(PaperBedSlice, UmfMatchesErgun) {
  ASSERT_NE(umf_, nullptr);
  const double measured = umf_->summary["observers"]["umf"]["umf_m_s"].get<double>();
  // The settled bed: the first snapshot of the ramp (main-phase t = 0). For a
  // uniformly packed layer the centres fill [r, H - r] evenly, so H = 2 <z>.
  const auto snaps = sqdem::io::list_snapshots(umf_->dir);
  ASSERT_FALSE(snaps.empty());
  const sqdem::io::Snapshot s = sqdem::io::read_snapshot(snaps.front().file);
  double mean_z = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) mean_z += s.position(i, 2) / static_cast<double>(s.size());
  const double volume = 4.0 / 3.0 * M_PI * kA * kA * kC;
  const double eps = 1.0 - static_cast<double>(s.size()) * volume / (kLx * kLy * 2.0 * mean_z);
  const double phi = spheroid_sphericity(kC, kA), dv = spheroid_dv(kC, kA);
  const double reference = ergun_umf(eps, dv, phi);
  std::printf("settled voidage %.3f, sphericity %.3f: U_mf ramp %.3f m/s, Ergun %.3f m/s (%+.1f%%)\n", eps,
              phi, measured, reference, 100.0 * (measured / reference - 1.0));
  // Random packings of AR-2 spheroids: 0.32-0.40 (Donev et al. 2004 give
  // 0.29 for the jammed limit; poured, frictional beds are looser).
  EXPECT_GT(eps, 0.30);
  EXPECT_LT(eps, 0.45);
  EXPECT_NEAR(measured / reference, 1.0, 0.15);
}

TEST_F(PaperBedSlice, BubblingPressureDropCarriesTheBed) {
  ASSERT_NE(bubbling_, nullptr);
  const auto p = read_csv(bubbling_->dir / "monitors" / "pressure.csv");
  const auto& t = p.at("time");
  const auto& dp = p.at("bed");
  // Block means of 0.1 s (longer than the bubble period, ~0.05-0.1 s here).
  std::vector<double> blocks;
  for (double t0 = 0.3; t0 + 0.1 <= 0.8 + 1e-9; t0 += 0.1) blocks.push_back(window_mean(t, dp, t0, t0 + 0.1));
  double mean = 0.0, var = 0.0;
  for (double b : blocks) mean += b / static_cast<double>(blocks.size());
  for (double b : blocks) var += (b - mean) * (b - mean) / static_cast<double>(blocks.size() - 1);
  const double stderr_dp = std::sqrt(var / static_cast<double>(blocks.size()));

  // Buoyant weight above the lower probe, averaged over the snapshots of the
  // same window (each particle counted by the volume of its equivalent
  // sphere above the plane), plus the gas column between the probes.
  const double volume = 4.0 / 3.0 * M_PI * kA * kA * kC, r = std::cbrt(kA * kA * kC);
  double above = 0.0;
  int frames = 0;
  for (const auto& e : sqdem::io::list_snapshots(bubbling_->dir)) {
    if (e.time < 0.3 - 1e-9) continue;
    const sqdem::io::Snapshot s = sqdem::io::read_snapshot(e.file);
    for (std::size_t i = 0; i < s.size(); ++i) above += volume_above(s.position(i, 2), r, kLowerProbe);
    ++frames;
  }
  ASSERT_GT(frames, 10);
  const double weight =
      above / frames * volume * (kRhoP - kRhoG) * kG / (kLx * kLy) + kRhoG * kG * (1.002 - kLowerProbe);
  std::printf("bubbling dp %.1f +- %.1f Pa (%zu blocks), buoyant weight above the probe %.1f Pa\n", mean,
              stderr_dp, blocks.size(), weight);
  EXPECT_NEAR(mean, weight, 3.0 * stderr_dp);
}

}  // namespace
