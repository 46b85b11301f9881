// pressure-probes: trilinear interpolation reproduces any linear pressure
// field exactly (a linear function is its own trilinear interpolant), a
// hydrostatic column gives drop = rho g dz, and the summary statistics
// follow their definitions (mean and divisor-n standard deviation over
// t >= average_from).
#include <gtest/gtest.h>

#include <cmath>

#include "gas_frames.hpp"

namespace {

using gas_test::Vec3;

// p = p0 + G . x with an arbitrary gradient.
constexpr double kP0 = 101325.0;
const Vec3 kGradient{120.0, -35.0, -9810.0};  // [Pa/m]
double linear(const Vec3& x) { return kP0 + kGradient.x * x.x + kGradient.y * x.y + kGradient.z * x.z; }

const char* kProbes =
    "  model: pressure-probes\n"
    "  name: taps\n"
    "  every: 0.002\n"
    "  probes:\n"
    "    - {name: a, point: [0.0131, -0.0171, 0.0023]}\n"
    "    - {name: b, point: [0.0247, -0.0031, 0.0271]}\n"
    "    - {name: wall, point: [0.0105, 0.0, 0.0]}\n"  // in the half cell next to the x, z walls
    "  drops:\n"
    "    - {name: ab, lower: a, upper: b}\n";

TEST(PressureProbes, LinearFieldIsInterpolatedExactly) {
  auto gas = gas_test::grid({0.01, -0.02, 0.0}, {0.004, 0.005, 0.003}, {5, 4, 10});
  gas_test::fill(gas, gas.pressure, linear);
  auto probes = gas_test::make_observer(kProbes);
  EXPECT_TRUE(probes->needs_gas());
  EXPECT_DOUBLE_EQ(probes->interval(), 0.002);
  auto run = gas_test::temporary_run("pressure_linear");
  probes->start(*run, sqdem::one_rank_comm());
  gas_test::OwnedFrame particles(0);
  probes->sample(gas_test::with_gas(particles, gas, 0.0));
  const YAML::Node summary = probes->finish();

  // Points a and b lie inside the hull of the cell centres: exact up to
  // rounding (8 weights of O(1) times values of 1e5 Pa: ~1e-10 Pa).
  const Vec3 a{0.0131, -0.0171, 0.0023}, b{0.0247, -0.0031, 0.0271};
  EXPECT_NEAR(summary["probes"]["a"]["mean_pa"].as<double>(), linear(a), 1e-8);
  EXPECT_NEAR(summary["probes"]["b"]["mean_pa"].as<double>(), linear(b), 1e-8);
  // The wall probe (on the x-min, y-max and z-min faces) is clamped onto the
  // outermost centres x = 0.012, y = -0.0025, z = 0.0015.
  EXPECT_NEAR(summary["probes"]["wall"]["mean_pa"].as<double>(), linear({0.012, -0.0025, 0.0015}), 1e-8);
  const double drop = linear(a) - linear(b);
  EXPECT_NEAR(summary["drops"]["ab"]["mean_pa"].as<double>(), drop, 1e-8);
  EXPECT_NEAR(summary["drops"]["ab"]["std_pa"].as<double>(), 0.0, 1e-8);

  // The CSV carries 10 significant digits: 1e5 Pa to within 1e-5 Pa.
  const auto csv = gas_test::read_csv(run->path() / "monitors" / "taps.csv");
  ASSERT_EQ(csv.at("a").size(), 1u);
  EXPECT_NEAR(csv.at("a")[0], linear(a), 1e-4);
  EXPECT_NEAR(csv.at("ab")[0], drop, 1e-4);
}

// A column of liquid-like fluid, rho = 1000 kg/m^3 at rest: p = p_top + rho g (H - z),
// and the drop between taps dz apart is rho g dz. The pressure level also
// oscillates uniformly in time (a pressure wave), which the drop must not see,
// and the samples before average_from come from a column of a different density.
TEST(PressureProbes, HydrostaticDropAndWindowedStatistics) {
  const double rho = 1000.0, g = 9.81, top = 0.2;
  auto gas = gas_test::grid({0.0, 0.0, 0.0}, {0.01, 0.01, 0.01}, {3, 1, 20});
  auto probes = gas_test::make_observer(
      "  model: pressure-probes\n"
      "  probes: [{name: low, point: [0.015, 0.005, 0.023]}, {name: high, point: [0.015, 0.005, 0.161]}]\n"
      "  drops: [{name: bed, lower: low, upper: high}]\n"
      "  average_from: 1.0\n");
  EXPECT_EQ(probes->name(), "pressure");
  auto run = gas_test::temporary_run("pressure_hydrostatic");
  probes->start(*run, sqdem::one_rank_comm());
  gas_test::OwnedFrame particles(0);
  const double amplitude = 250.0, period = 0.1;
  const int per_period = 20, periods = 3;
  // Before the window: half the density (the bed still settling).
  for (int s = 0; s < 10; ++s) {
    gas_test::fill(gas, gas.pressure, [&](const Vec3& x) { return kP0 + 0.5 * rho * g * (top - x.z); });
    probes->sample(gas_test::with_gas(particles, gas, 0.05 * s));
  }
  for (int s = 0; s < per_period * periods; ++s) {
    const double t = 1.0 + s * period / per_period;
    const double wave = amplitude * std::sin(2.0 * M_PI * (t - 1.0) / period);
    gas_test::fill(gas, gas.pressure, [&](const Vec3& x) { return kP0 + wave + rho * g * (top - x.z); });
    probes->sample(gas_test::with_gas(particles, gas, t));
  }
  const YAML::Node summary = probes->finish();
  EXPECT_EQ(summary["samples"].as<long>(), 10 + per_period * periods);
  EXPECT_EQ(summary["samples_averaged"].as<long>(), per_period * periods);
  // Whole periods sampled uniformly: the sine averages to 0 (to rounding).
  EXPECT_NEAR(summary["probes"]["low"]["mean_pa"].as<double>(), kP0 + rho * g * (top - 0.023), 1e-7);
  EXPECT_NEAR(summary["drops"]["bed"]["mean_pa"].as<double>(), rho * g * (0.161 - 0.023), 1e-7);
  EXPECT_NEAR(summary["drops"]["bed"]["std_pa"].as<double>(), 0.0, 1e-7);
}

// std over the window with divisor n: a drop alternating D +- d has std d.
TEST(PressureProbes, StandardDeviationOfAnAlternatingDrop) {
  auto gas = gas_test::grid({0.0, 0.0, 0.0}, {0.01, 0.01, 0.01}, {1, 1, 4});
  auto probes = gas_test::make_observer(
      "  model: pressure-probes\n"
      "  probes: [{name: low, point: [0.005, 0.005, 0.005]}, {name: high, point: [0.005, 0.005, 0.035]}]\n"
      "  drops: [{name: bed, lower: low, upper: high}]\n");
  gas_test::OwnedFrame particles(0);
  const double D = 1500.0, d = 37.0;
  for (int s = 0; s < 10; ++s) {
    const double drop = D + (s % 2 ? d : -d);
    gas_test::fill(gas, gas.pressure, [&](const Vec3& x) { return kP0 + drop * (0.035 - x.z) / 0.03; });
    probes->sample(gas_test::with_gas(particles, gas, 0.01 * s));
  }
  const YAML::Node summary = probes->finish();
  EXPECT_NEAR(summary["drops"]["bed"]["mean_pa"].as<double>(), D, 1e-8);
  EXPECT_NEAR(summary["drops"]["bed"]["std_pa"].as<double>(), d, 1e-8);
}

TEST(PressureProbes, BadInputIsLocated) {
  // Line 1 is "observer:", so the drops entry is line 4; `lower: botom` starts at column 30.
  const std::string unknown = gas_test::param_error(
      "  model: pressure-probes\n"
      "  probes: [{name: bottom, point: [0, 0, 0.01]}, {name: top, point: [0, 0, 0.1]}]\n"
      "  drops: [{name: bed, lower: botom, upper: top}]\n");
  EXPECT_NE(unknown.find("test.yaml:4:30: observer.drops.0.lower"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("observer.drops.0.lower"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("did you mean 'bottom'"), std::string::npos) << unknown;
  EXPECT_NE(
      gas_test::param_error("  model: pressure-probes\n"
                            "  probes: [{name: p, point: [0, 0, 0.01]}, {name: p, point: [0, 0, 0.1]}]\n")
          .find("used twice"),
      std::string::npos);
  EXPECT_NE(gas_test::param_error("  model: pressure-probes\n").find("at least one probe"),
            std::string::npos);
  // A probe outside the grid is reported at its `point` when the grid is known (first sample).
  const std::string outside = gas_test::param_error(
      "  model: pressure-probes\n  probes: [{name: p, point: [0.5, 0, 0.01]}]\n", [](sqdem::Observer& o) {
        auto gas = gas_test::grid({0.0, 0.0, 0.0}, {0.01, 0.01, 0.01}, {2, 2, 2});
        gas_test::OwnedFrame particles(0);
        o.sample(gas_test::with_gas(particles, gas, 0.0));
      });
  EXPECT_NE(outside.find("test.yaml:3:29: observer.probes.0.point"), std::string::npos) << outside;
  EXPECT_NE(outside.find("outside the gas grid"), std::string::npos) << outside;
}

TEST(PressureProbes, NoSampleGivesNulls) {
  auto probes = gas_test::make_observer(kProbes);
  auto run = gas_test::temporary_run("pressure_empty");
  probes->start(*run, sqdem::one_rank_comm());
  const YAML::Node summary = probes->finish();
  EXPECT_EQ(summary["samples"].as<long>(), 0);
  EXPECT_TRUE(summary["probes"]["a"]["mean_pa"].IsNull());
  EXPECT_TRUE(summary["drops"]["ab"]["mean_pa"].IsNull());
  EXPECT_TRUE(summary["drops"]["ab"]["std_pa"].IsNull());
  EXPECT_TRUE(std::filesystem::exists(run->path() / "monitors" / "taps.csv"));
}

}  // namespace
