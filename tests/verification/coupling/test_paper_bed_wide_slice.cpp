// The paper's bubbling bed, reduced to the narrowest slice that bubbles
// (cases/paper-bed/wide-slice.set: 96 mm periodic in x, 8 x 2 gas cells
// across, 4000 AR-2 ellipsoids, Table 3), run from the shipped bubbling.yaml
// with overrides: the bed is poured and settled, then fluidized at
// U = 1.94 m/s = 2 U_mf for 1.2 s, U_mf = 0.97 m/s being this bed's
// (reports/paper-bed-slice: the ramp gives 0.968 m/s, Ergun 0.978 m/s).
// The 48 mm slice of test_paper_bed_slice slugs and barely mixes; this one
// slugs for ~0.8 s and then bubbles (cases/paper-bed/README.md).
//
// Physical relations checked, each against an independent reference:
//  - the Lacey index (Lacey 1954: 0 segregated, 1 random) of the two colour
//    layers rises: the least-squares slope of MI(t) from t = 0.4 s (after
//    the start-up, when the gas lifts the settled bed as a plug that falls
//    back, as in test_paper_bed_slice) to the end is positive by more than
//    2 standard errors, the standard error
//    corrected for the residuals' lag-1 autocorrelation (a bubble mixes for
//    longer than the 0.02 s sample interval, so neighbouring samples are not
//    independent: effective N = N (1 - r1) / (1 + r1));
//  - D_z > D_x > D_y for the dispersion coefficients (eq. 26, 0.2 s window,
//    mean over the last 0.2 s), the order the paper finds (Table 4) and
//    pseudo-2D beds show: bubbles carry solids vertically, spread them
//    sideways in x, and the 24 mm periodic depth y holds only 2 gas cells.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "coupling_cases.hpp"

namespace {

using namespace coupling_cases;

const fs::path kCases = fs::path(SQDEM_SOURCE_DIR) / "cases" / "paper-bed";
constexpr double kEnd = 1.2;  // s of bubbling


class PaperBedWideSlice : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::vector<std::string> o = read_set_file(kCases / "wide-slice.set");
    o.push_back("dem.end_time=" + std::to_string(kEnd));
    o.push_back("gas.boundaries.z_min.velocity=[0, 0, 1.94]");
    o.push_back(
        "observers.7.probes=[{name: bottom, point: [0.048, 0.012, 0.006]}, {name: top, point: [0.048, 0.012, "
        "1.002]}]");
    o.push_back("observers.0.start=0.4");  // time-average (not checked here)
    o.push_back("output.snapshot_interval=0");
    o.push_back("output.checkpoint_interval=0");
    const fs::path base = case_dir("paper_bed_wide_slice");
    sqdem::sim::RunOptions r;
    r.deck_file = (kCases / "bubbling.yaml").string();
    r.out_dir = (base / "run").string();
    r.overwrite = true;
    r.overrides = std::move(o);
    ASSERT_EQ(sqdem::sim::run(r, sqdem::Registry::global()), 0) << "sqdem run of " << r.deck_file;
    dir_ = new fs::path(base / "run");
  }
  static void TearDownTestSuite() { delete dir_; }
  static inline fs::path* dir_ = nullptr;
};

TEST_F(PaperBedWideSlice, MixingIndexRises) {
  ASSERT_NE(dir_, nullptr);
  const auto lacey = read_csv(*dir_ / "monitors" / "lacey.csv");
  constexpr double kFrom = 0.4;  // s: after the start-up plug
  std::vector<std::size_t> rows;
  for (std::size_t k = 0; k < lacey.at("time").size(); ++k)
    if (lacey.at("time")[k] >= kFrom - 1e-9) rows.push_back(k);
  for (const std::string size : {"fine", "medium", "coarse"}) {
    std::vector<double> t, mi;
    for (const std::size_t k : rows) {
      t.push_back(lacey.at("time")[k]);
      mi.push_back(lacey.at("MI_" + size)[k]);
    }
    const std::size_t n = t.size();
    ASSERT_GT(n, 30u);
    double mt = 0.0, mm = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      mt += t[k] / n;
      mm += mi[k] / n;
      EXPECT_GE(mi[k], -0.05) << size << " at t = " << t[k];  // Lacey's index: 0 (plus sampling noise) to 1
      EXPECT_LE(mi[k], 1.05) << size << " at t = " << t[k];
    }
    double sxx = 0.0, sxy = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      sxx += (t[k] - mt) * (t[k] - mt);
      sxy += (t[k] - mt) * (mi[k] - mm);
    }
    const double slope = sxy / sxx, intercept = mm - slope * mt;
    std::vector<double> r(n);
    double rr = 0.0, r01 = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      r[k] = mi[k] - intercept - slope * t[k];
      rr += r[k] * r[k];
      if (k) r01 += r[k] * r[k - 1];
    }
    const double r1 = std::clamp(r01 / rr, 0.0, 0.95);
    const double n_eff = n * (1.0 - r1) / (1.0 + r1);
    const double se = std::sqrt(rr / (n - 2) / sxx * n / n_eff);
    std::printf("MI %s: %.3f at t = %.1f s to %.3f at %.2f s; slope %.3f /s +- %.3f (lag-1 autocorrelation %.2f, "
                "effective N %.1f of %zu)\n",
                size.c_str(), mi.front(), kFrom, mi.back(), t.back(), slope, se, r1, n_eff, n);
    EXPECT_GT(slope, 2.0 * se) << size << " cells: the mixing index does not rise";
  }
}

TEST_F(PaperBedWideSlice, VerticalDispersionExceedsLateral) {
  ASSERT_NE(dir_, nullptr);
  std::ifstream in(*dir_ / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  const auto& d = summary["observers"]["dispersion_dt0.2"]["dispersion_m2_s"];
  const double dx = d["x"].get<double>(), dy = d["y"].get<double>(), dz = d["z"].get<double>();
  std::printf("D (0.2 s window, mean over %.1f-%.1f s): x %.2e, y %.2e, z %.2e m^2/s (paper, Table 4: ~7e-4, "
              "~8e-6, ~1e-2)\n",
              kEnd - 0.2, kEnd, dx, dy, dz);
  EXPECT_GT(dz, dx);
  EXPECT_GT(dx, dy);
}

}  // namespace
