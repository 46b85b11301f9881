// umf-ramp (Rhodes' method, paper sec. 4.1): on a synthetic ramp with
// dp = k U below U_mf = 0.3 m/s and a plateau W above (an interlocking
// overshoot at the first fluidized step, a first-order lag after every
// velocity change, Gaussian noise), the observer recovers U_mf = W / k
// within the error propagated from the noise; degenerate ramps give a
// null U_mf with a reason.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gas_frames.hpp"

namespace {

using gas_test::Vec3;

// A 1 x 1 x 10 column: the probes sit on the centres of cells 0 and 9, where
// interpolation returns the cell values, so the sampled drop is `dp` exactly.
struct Column {
  sqdem::GasFrame gas = gas_test::grid({0.0, 0.0, 0.0}, {0.02, 0.02, 0.01}, {1, 1, 10});
  void set(double u, double dp) {
    gas.inlet_superficial_velocity = {0.0, 0.0, u};
    for (int k = 0; k < 10; ++k) gas.pressure[gas.index(0, 0, k)] = 101325.0 + dp * (9 - k) / 9.0;
  }
};

const char* kUmf =
    "  model: umf-ramp\n"
    "  lower: [0.01, 0.01, 0.005]\n"
    "  upper: [0.01, 0.01, 0.095]\n";

TEST(UmfRamp, RecoversTheIntersectionOnANoisyRamp) {
  const double umf = 0.3, W = 1500.0, k = W / umf, sigma = 30.0;
  const int steps = 15, per_step = 40;
  const double du = 0.04, step_time = 0.2, lag = 0.05 * step_time;
  auto observer = gas_test::make_observer(kUmf);
  EXPECT_TRUE(observer->needs_gas());
  auto run = gas_test::temporary_run("umf_ramp");
  observer->start(*run, sqdem::one_rank_comm());
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, sigma);
  gas_test::OwnedFrame particles(0);
  Column column;
  double previous = 0.0;
  for (int s = 1; s <= steps; ++s) {
    const double u = du * s;
    // Settled value: packed branch, overshoot 1.2 W at the first step past U_mf, then W.
    const double settled = u < umf ? k * u : (u - du < umf ? 1.2 * W : W);
    for (int m = 0; m < per_step; ++m) {
      const double t = (s - 1) * step_time + m * step_time / per_step;
      const double since = t - (s - 1) * step_time;
      const double dp = settled + (previous - settled) * std::exp(-since / lag) + noise(rng);
      column.set(u, dp);
      observer->sample(gas_test::with_gas(particles, column.gas, t));
    }
    previous = settled;
  }
  const YAML::Node summary = observer->finish();
  ASSERT_FALSE(summary["umf_m_s"].IsNull()) << summary["reason"];
  ASSERT_EQ(summary["steps"].size(), static_cast<std::size_t>(steps));
  EXPECT_EQ(summary["steps"][0]["samples_kept"].as<long>(), per_step / 2);  // discard_fraction 0.5
  EXPECT_EQ(summary["peak_step"].as<long>(), 7);                            // U = 0.32
  EXPECT_EQ(summary["plateau_steps"].as<long>(), 8);                        // U = 0.32 .. 0.60
  EXPECT_EQ(summary["packed_steps"].as<long>(), 7);                         // U = 0.04 .. 0.28

  // Error budget. Each step mean carries noise s_m = sigma / sqrt(20); the lag
  // has decayed to exp(-10) = 5e-5 of a step change (< 0.02 Pa) by the kept half.
  // U_mf = (P - a) / b, so s_U^2 = [s_P^2 + s_line(U_mf)^2] / b^2 with
  // s_P^2 = (pi/2) s_m^2 / 7 (the median of the 7 plateau steps; the overshoot
  // step is the eighth, above it) and s_line^2 = s_m^2 (1/N + (U_mf - Ubar)^2 / Sxx)
  // (least squares over the 7 packed steps).
  const double s_m = sigma / std::sqrt(per_step / 2.0);
  double ubar = 0.0, sxx = 0.0;
  for (int s = 1; s <= 7; ++s) ubar += du * s / 7.0;
  for (int s = 1; s <= 7; ++s) sxx += (du * s - ubar) * (du * s - ubar);
  const double s_u =
      std::sqrt(1.5708 * s_m * s_m / 7.0 + s_m * s_m * (1.0 / 7.0 + (umf - ubar) * (umf - ubar) / sxx)) /
      k;  // 1.6e-3 m/s
  EXPECT_NEAR(summary["umf_m_s"].as<double>(), umf, 4.0 * s_u);
  // The median of 8 values with one high outlier: within the spread of the 7 noisy plateau steps.
  EXPECT_NEAR(summary["plateau_pa"].as<double>(), W, 4.0 * s_m);
  EXPECT_NEAR(summary["fit_slope_pa_s_m"].as<double>(), k, 4.0 * s_m / std::sqrt(sxx));

  const auto samples = gas_test::read_csv(run->path() / "monitors" / "umf.csv");
  EXPECT_EQ(samples.at("dp").size(), static_cast<std::size_t>(steps * per_step));
  const auto table = gas_test::read_csv(run->path() / "monitors" / "umf_steps.csv");
  ASSERT_EQ(table.at("U").size(), static_cast<std::size_t>(steps));
  EXPECT_NEAR(table.at("U")[14], 0.6, 1e-12);
  EXPECT_NEAR(table.at("mean_dp")[14], W, 4.0 * s_m);
}

// A drop that was sampled on a constant inlet velocity is one step: no ramp.
TEST(UmfRamp, DegenerateRampsGiveANullWithAReason) {
  gas_test::OwnedFrame particles(0);
  Column column;
  auto flat = gas_test::make_observer(kUmf);
  for (int m = 0; m < 10; ++m) {
    column.set(0.2, 900.0);
    flat->sample(gas_test::with_gas(particles, column.gas, 0.01 * m));
  }
  YAML::Node summary = flat->finish();
  EXPECT_TRUE(summary["umf_m_s"].IsNull());
  EXPECT_NE(summary["reason"].as<std::string>().find("only 1 inlet-velocity step"), std::string::npos);
  ASSERT_EQ(summary["steps"].size(), 1u);
  EXPECT_NEAR(summary["steps"][0]["mean_dp_pa"].as<double>(), 900.0, 1e-9);

  // A ramp that stops while dp still rises has no plateau to meet.
  auto rising = gas_test::make_observer(kUmf);
  for (int s = 1; s <= 5; ++s)
    for (int m = 0; m < 4; ++m) {
      column.set(0.05 * s, 1000.0 * s);
      rising->sample(gas_test::with_gas(particles, column.gas, 0.1 * s + 0.01 * m));
    }
  summary = rising->finish();
  EXPECT_TRUE(summary["umf_m_s"].IsNull());
  EXPECT_NE(summary["reason"].as<std::string>().find("no split"), std::string::npos);
  EXPECT_EQ(summary["steps"].size(), 5u);

  // Velocity jitter below 1e-9 relative does not start a new step.
  auto jitter = gas_test::make_observer(kUmf);
  for (int m = 0; m < 6; ++m) {
    column.set(0.3 * (1.0 + 1e-12 * m), 800.0);
    jitter->sample(gas_test::with_gas(particles, column.gas, 0.01 * m));
  }
  EXPECT_EQ(jitter->finish()["steps"].size(), 1u);

  // No sample at all.
  auto none = gas_test::make_observer(kUmf);
  summary = none->finish();
  EXPECT_TRUE(summary["umf_m_s"].IsNull());
  EXPECT_TRUE(summary["plateau_pa"].IsNull());
  EXPECT_EQ(summary["steps"].size(), 0u);
}

TEST(UmfRamp, ProbesAreChecked) {
  const std::string order = gas_test::param_error(
      "  model: umf-ramp\n  lower: [0.01, 0.01, 0.095]\n  upper: [0.01, 0.01, 0.005]\n");
  EXPECT_NE(order.find("test.yaml:4:10: observer.upper"), std::string::npos) << order;
  const std::string outside =
      gas_test::param_error("  model: umf-ramp\n  lower: [0.01, 0.01, 0.005]\n  upper: [0.01, 0.01, 0.5]\n",
                            [](sqdem::Observer& o) {
                              Column column;
                              gas_test::OwnedFrame particles(0);
                              o.sample(gas_test::with_gas(particles, column.gas, 0.0));
                            });
  EXPECT_NE(outside.find("test.yaml:4:10: observer.upper"), std::string::npos) << outside;
  EXPECT_NE(outside.find("outside the gas grid"), std::string::npos) << outside;
}

}  // namespace
