// bed-height: the centre-height percentile against the order statistics
// of uniformly placed particles (binomial standard error), the exact
// interpolation rule on evenly spaced heights, the windowed summary, and
// the voidage rule on a layered voidage field with a bubble plane.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gas_frames.hpp"

namespace {

using gas_test::Vec3;

// n centres uniform in [bottom, bottom + H]: the sample 0.99-quantile is
// 0.99 H above bottom with standard error sqrt(p (1 - p) / n) H (the
// asymptotic variance p (1 - p) / (n f^2) of a sample quantile, density f = 1/H).
TEST(BedHeight, PercentileOfUniformCentres) {
  const std::size_t n = 20000;
  const double H = 0.2, bottom = 0.013, p = 0.99;
  gas_test::OwnedFrame particles(n);
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> z(bottom, bottom + H), xy(0.0, 0.044);
  for (std::size_t i = 0; i < n; ++i) particles.set(i, {xy(rng), 0.3 * xy(rng), z(rng)});
  auto bed = gas_test::make_observer("  model: bed-height\n  bottom: 0.013\n");
  EXPECT_FALSE(bed->needs_gas());
  bed->sample(particles.frame(0.0));
  const YAML::Node summary = bed->finish();
  const double standard_error = std::sqrt(p * (1.0 - p) / static_cast<double>(n)) * H;  // 1.4e-4 m
  EXPECT_NEAR(summary["first_m"].as<double>(), p * H, 4.0 * standard_error);
  EXPECT_EQ(summary["method"].as<std::string>(), "percentile");
}

// Heights z_k = k h / (n - 1), k = 0..n-1: the documented rule (position
// (n - 1) f in the sorted list, linear between neighbours) gives exactly f h.
// A bed expanding as h(t) = h0 (1 + 0.1 t) then has mean f h0 (1 + 0.1 tbar)
// over the averaged samples, min and max at the window's ends.
TEST(BedHeight, InterpolationRuleAndWindowedSummary) {
  const std::size_t n = 101;
  const double h0 = 0.1, f = 0.9;
  auto bed =
      gas_test::make_observer("  model: bed-height\n  fraction: 0.9\n  average_from: 0.3\n  every: 0.1\n");
  auto run = gas_test::temporary_run("bed_window");
  bed->start(*run, sqdem::one_rank_comm());
  std::vector<double> times;
  for (int s = 0; s <= 10; ++s) {
    const double t = 0.1 * s, h = h0 * (1.0 + 0.1 * t);
    gas_test::OwnedFrame particles(n);
    for (std::size_t k = 0; k < n; ++k)  // stored in a shuffled order
      particles.set((k * 37) % n, {0.0, 0.0, h * static_cast<double>(k) / static_cast<double>(n - 1)});
    bed->sample(particles.frame(t));
    if (t >= 0.3) times.push_back(t);
  }
  const YAML::Node summary = bed->finish();
  double tbar = 0.0;
  for (double t : times) tbar += t / static_cast<double>(times.size());
  EXPECT_NEAR(summary["first_m"].as<double>(), f * h0, 1e-14);
  EXPECT_EQ(summary["samples_averaged"].as<long>(), static_cast<long>(times.size()));
  EXPECT_NEAR(summary["mean_m"].as<double>(), f * h0 * (1.0 + 0.1 * tbar), 1e-14);
  EXPECT_NEAR(summary["min_m"].as<double>(), f * h0 * (1.0 + 0.1 * times.front()), 1e-14);
  EXPECT_NEAR(summary["max_m"].as<double>(), f * h0 * 1.1, 1e-14);
  const auto csv = gas_test::read_csv(run->path() / "monitors" / "bed_height.csv");
  ASSERT_EQ(csv.at("bed_height").size(), 11u);
  EXPECT_NEAR(csv.at("bed_height")[5], f * h0 * 1.05, 1e-11);  // 10 digits in the CSV
}

// Voidage 0.42 on average in planes k < 8 (a +-0.05 checkerboard inside each
// plane), one bubble plane k = 3 at mean 0.95, freeboard 1.0 above: the bed
// top is the top face of plane 7, z = 8 dz, whatever the bubble does.
TEST(BedHeight, VoidageRuleTakesTheHighestDensePlane) {
  const double dz = 0.01, bottom = 0.002;
  auto gas = gas_test::grid({0.0, 0.0, 0.0}, {0.004, 0.01, dz}, {6, 2, 20});
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 6; ++i) {
        const double checker = (i + j) % 2 ? 0.05 : -0.05;
        gas.voidage[gas.index(i, j, k)] = k == 3 ? 0.95 + checker : k < 8 ? 0.42 + checker : 1.0;
      }
  auto bed = gas_test::make_observer("  model: bed-height\n  method: voidage\n  bottom: 0.002\n");
  EXPECT_TRUE(bed->needs_gas());
  gas_test::OwnedFrame particles(0);
  bed->sample(gas_test::with_gas(particles, gas, 0.0));
  EXPECT_NEAR(bed->finish()["first_m"].as<double>(), 8 * dz - bottom, 1e-15);

  // Without a gas phase the voidage method cannot run.
  auto blind = gas_test::make_observer("  model: bed-height\n  method: voidage\n");
  EXPECT_THROW(blind->sample(particles.frame(0.0)), std::runtime_error);
}

TEST(BedHeight, NoSampleOrNoParticlesGivesNulls) {
  auto bed = gas_test::make_observer("  model: bed-height\n");
  YAML::Node summary = bed->finish();
  EXPECT_TRUE(summary["first_m"].IsNull());
  EXPECT_TRUE(summary["mean_m"].IsNull());
  EXPECT_TRUE(summary["max_m"].IsNull());
  // An empty frame has no bed: NaN in the CSV, left out of the statistics.
  auto empty = gas_test::make_observer("  model: bed-height\n");
  gas_test::OwnedFrame none(0);
  empty->sample(none.frame(0.0));
  summary = empty->finish();
  EXPECT_TRUE(summary["first_m"].IsNull());
  EXPECT_EQ(summary["samples"].as<long>(), 1);
  EXPECT_EQ(summary["samples_averaged"].as<long>(), 0);
}

}  // namespace
