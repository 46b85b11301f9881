// time-average: the mean of a + b sin(w t) sampled uniformly over whole
// periods is a (the discrete sum of sin over a full period vanishes); the
// solid velocity is the time average of per-sample cell sums,
// sum V_p v_p / sum V_p (not the mean of per-sample means); profiles and
// the mid-plane are y averages of the cell means; bad windows are located.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include "gas_frames.hpp"

namespace {

using gas_test::Vec3;

// Cell data of a legacy-VTK STRUCTURED_POINTS file: name -> values
// (vectors flattened, 3 per cell), plus the header numbers.
struct Vtk {
  std::array<int, 3> dimensions{};
  std::map<std::string, std::vector<double>> data;
};
Vtk read_vtk(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  for (int k = 0; k < 4; ++k) std::getline(in, line);  // version, title, ASCII, DATASET
  EXPECT_EQ(line, "DATASET STRUCTURED_POINTS");
  Vtk out;
  std::size_t cells = 0;
  std::string word;
  while (in >> word) {
    if (word == "DIMENSIONS") {
      in >> out.dimensions[0] >> out.dimensions[1] >> out.dimensions[2];
    } else if (word == "CELL_DATA") {
      in >> cells;
    } else if (word == "SCALARS" || word == "VECTORS") {
      std::string name, type;
      in >> name >> type;
      std::size_t count = cells;
      if (word == "SCALARS") {
        std::string components, table, table_name;
        in >> components >> table >> table_name;
      } else {
        count *= 3;
      }
      auto& values = out.data[name];
      values.resize(count);
      for (auto& v : values) in >> v;
    }
  }
  return out;
}

// Voidage a_c + b sin(w t) and gas velocity u_c + B sin(w t + phase) per
// cell, sampled 16 times per period over 3 whole periods inside the window
// [0.2, 0.318] (the 48 samples end at 0.3175); samples before the window carry voidage 0 and would
// drag the mean down if they were counted.
TEST(TimeAverage, PeriodicSignalAveragesToItsMean) {
  auto gas = gas_test::grid({0.0, 0.0, 0.0}, {0.01, 0.01, 0.02}, {4, 3, 5});
  const std::size_t cells = gas.size();
  auto mean_voidage = [](std::size_t c) { return 0.4 + 0.01 * static_cast<double>(c); };
  auto mean_gas = [](std::size_t c) { return Vec3{0.1, -0.02 * static_cast<double>(c), 0.6}; };
  const double T = 0.04, w = 2.0 * M_PI / T, start = 0.2;
  const int per_period = 16, periods = 3;
  auto average = gas_test::make_observer("  model: time-average\n  name: tavg\n  start: 0.2\n  end: 0.318\n");
  EXPECT_TRUE(average->needs_gas());
  auto run = gas_test::temporary_run("tavg_periodic");
  average->start(*run, sqdem::one_rank_comm());
  gas_test::OwnedFrame particles(0);
  for (int s = 0; s < 5; ++s) {
    std::fill(gas.voidage.begin(), gas.voidage.end(), 0.0);
    average->sample(gas_test::with_gas(particles, gas, 0.01 * s));  // t < start: ignored
  }
  for (int s = 0; s < per_period * periods; ++s) {
    const double t = start + s * T / per_period;  // last sample 0.3175, first of the next period 0.32
    for (std::size_t c = 0; c < cells; ++c) {
      gas.voidage[c] = mean_voidage(c) + 0.05 * std::sin(w * (t - start));
      gas.velocity[c] = mean_gas(c) + 0.3 * std::sin(w * (t - start) + 0.7) * Vec3{1.0, 0.5, -2.0};
    }
    average->sample(gas_test::with_gas(particles, gas, t));
  }
  average->sample(gas_test::with_gas(particles, gas, 0.32));  // t > end: ignored
  const YAML::Node summary = average->finish();
  EXPECT_EQ(summary["samples"].as<long>(), per_period * periods);
  EXPECT_NEAR(summary["first_sample_s"].as<double>(), start, 1e-15);
  EXPECT_NEAR(summary["last_sample_s"].as<double>(), 0.3175, 1e-12);

  const Vtk vtk = read_vtk(run->path() / "time_average_tavg.vtk");
  EXPECT_EQ(vtk.dimensions, (std::array<int, 3>{5, 4, 6}));  // points = cells + 1
  ASSERT_EQ(vtk.data.at("voidage").size(), cells);
  ASSERT_EQ(vtk.data.at("gas_velocity").size(), 3 * cells);
  // Rounding of 48 summed sines is ~1e-15; the file holds 10 significant digits.
  for (std::size_t c = 0; c < cells; ++c) {
    EXPECT_NEAR(vtk.data.at("voidage")[c], mean_voidage(c), 1e-9) << "cell " << c;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(vtk.data.at("gas_velocity")[3 * c + a], mean_gas(c)[a], 1e-9);
    // No particle anywhere: solid velocity written as 0 and flagged by solid_samples = 0.
    EXPECT_EQ(vtk.data.at("solid_samples")[c], 0.0);
    EXPECT_EQ(vtk.data.at("solid_velocity")[3 * c + 2], 0.0);
  }
}

// Two particles, V1 = 1e-9 m^3 moving up at 1 m/s and V2 = 3e-9 m^3 moving
// down at 1 m/s. Sample 1 holds only particle 1 in the cell, sample 2 both.
// Time average of cell sums: (V1 + V1 - V2) / (V1 + V1 + V2) = -1/5, where
// the mean of per-sample means would give (1 + (-1/2)) / 2 = +1/4.
TEST(TimeAverage, SolidVelocityIsTheVolumeWeightedTimeAverage) {
  auto gas = gas_test::grid({0.0, 0.0, 0.0}, {0.01, 0.01, 0.01}, {2, 1, 2});
  const double V1 = 1e-9, V2 = 3e-9;
  auto average = gas_test::make_observer("  model: time-average\n  profile_heights: [0.005]\n");
  auto run = gas_test::temporary_run("tavg_weights");
  average->start(*run, sqdem::one_rank_comm());
  gas_test::OwnedFrame particles(2);
  particles.shape_volume = {V1, V2};
  particles.shape(0) = 0;
  particles.shape(1) = 1;
  particles.velocity(0, 2) = 1.0;
  particles.velocity(1, 2) = -1.0;
  particles.velocity(1, 0) = 0.4;
  particles.set(0, {0.003, 0.005, 0.004});  // cell (0, 0, 0)
  particles.set(1, {0.5, 0.5, 0.5});        // outside the grid in sample 1
  average->sample(gas_test::with_gas(particles, gas, 0.0));
  particles.set(1, {0.007, 0.002, 0.009});  // cell (0, 0, 0)
  average->sample(gas_test::with_gas(particles, gas, 0.01));
  const YAML::Node summary = average->finish();
  EXPECT_EQ(summary["particle_samples_outside_grid"].as<long>(), 1);
  const double expected_z = (V1 + V1 - V2) / (V1 + V1 + V2);
  const double expected_x = 0.4 * V2 / (V1 + V1 + V2);
  EXPECT_NEAR(expected_z, -0.2, 1e-15);
  ASSERT_EQ(summary["profiles"].size(), 1u);
  // Plane k = 0 holds all the solid: its mean equals the cell's.
  EXPECT_NEAR(summary["profiles"][0]["mean_solid_velocity_z_m_s"].as<double>(), expected_z, 1e-14);

  const Vtk vtk = read_vtk(run->path() / "time_average_time_average.vtk");
  EXPECT_NEAR(vtk.data.at("solid_velocity")[2], expected_z, 1e-10);
  EXPECT_NEAR(vtk.data.at("solid_velocity")[0], expected_x, 1e-10);
  EXPECT_EQ(vtk.data.at("solid_samples")[0], 2.0);
  EXPECT_EQ(vtk.data.at("solid_samples")[1], 0.0);
  // Solid fraction: (V1 + V1 + V2) / (2 samples * 1e-6 m^3).
  EXPECT_NEAR(vtk.data.at("solid_fraction")[0], (V1 + V1 + V2) / (2 * 1e-6), 1e-12);

  // The empty cell (1, 0, 0) reports nan in the profile CSV.
  const auto profile = gas_test::read_csv(run->path() / "monitors" / "time_average_profile_z5.csv");
  ASSERT_EQ(profile.at("x").size(), 2u);
  EXPECT_NEAR(profile.at("solid_velocity_z")[0], expected_z, 1e-10);
  EXPECT_TRUE(std::isnan(profile.at("solid_velocity_z")[1]));
}

// voidage(i, j, k) = 0.4 + 0.1 i + 0.02 j + 0.01 k and u_g,z = 0.5 + 0.1 k,
// constant in time; the y average over j = 0, 1 adds 0.01. The profile at
// z = 16.4 mm lies in plane k = 1 (10 to 20 mm); the mid-plane of an even
// ny = 2 grid is the mean of rows j = 0 and 1.
TEST(TimeAverage, ProfilesAndMidplaneAreDepthAverages) {
  auto gas = gas_test::grid({-0.015, 0.0, 0.0}, {0.01, 0.005, 0.01}, {3, 2, 4});
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) {
        gas.voidage[gas.index(i, j, k)] = 0.4 + 0.1 * i + 0.02 * j + 0.01 * k;
        gas.velocity[gas.index(i, j, k)] = {0.01 * i, 0.0, 0.5 + 0.1 * k};
      }
  auto average =
      gas_test::make_observer("  model: time-average\n  name: bed\n  profile_heights: [0.0164, 0.04]\n");
  auto run = gas_test::temporary_run("tavg_profiles");
  average->start(*run, sqdem::one_rank_comm());
  gas_test::OwnedFrame particles(0);
  for (int s = 0; s < 3; ++s) average->sample(gas_test::with_gas(particles, gas, 0.1 * s));
  const YAML::Node summary = average->finish();

  const auto profile = gas_test::read_csv(run->path() / "monitors" / "bed_profile_z16.4.csv");
  ASSERT_EQ(profile.at("x").size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(profile.at("x")[static_cast<std::size_t>(i)], -0.01 + 0.01 * i, 1e-12);
    EXPECT_NEAR(profile.at("voidage")[static_cast<std::size_t>(i)], 0.4 + 0.1 * i + 0.01 + 0.01, 1e-10);
    EXPECT_NEAR(profile.at("gas_velocity_z")[static_cast<std::size_t>(i)], 0.6, 1e-10);
  }
  EXPECT_EQ(summary["profiles"][0]["plane"].as<int>(), 1);
  EXPECT_NEAR(summary["profiles"][0]["mean_voidage"].as<double>(), 0.4 + 0.1 + 0.01 + 0.01, 1e-14);
  EXPECT_TRUE(summary["profiles"][0]["mean_solid_velocity_z_m_s"].IsNull());  // no particles
  // The top face z = 40 mm belongs to the top plane k = 3.
  EXPECT_EQ(summary["profiles"][1]["plane"].as<int>(), 3);
  EXPECT_TRUE(std::filesystem::exists(run->path() / "monitors" / "bed_profile_z40.csv"));

  const auto mid = gas_test::read_csv(run->path() / "monitors" / "bed_midplane.csv");
  ASSERT_EQ(mid.at("x").size(), 12u);  // nx * nz rows, x fastest
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 3; ++i) {
      const std::size_t row = static_cast<std::size_t>(i + 3 * k);
      EXPECT_NEAR(mid.at("z")[row], 0.005 + 0.01 * k, 1e-12);
      EXPECT_NEAR(mid.at("voidage")[row], 0.4 + 0.1 * i + 0.01 + 0.01 * k, 1e-10);
      EXPECT_NEAR(mid.at("gas_velocity_x")[row], 0.01 * i, 1e-12);
      EXPECT_TRUE(std::isnan(mid.at("solid_velocity_z")[row]));
    }
}

TEST(TimeAverage, BadWindowAndHeightsAreLocated) {
  const std::string window = gas_test::param_error("  model: time-average\n  start: 2.0\n  end: 1.5\n");
  EXPECT_NE(window.find("test.yaml:4:8: observer.end"), std::string::npos) << window;
  EXPECT_NE(window.find("must come after its start"), std::string::npos) << window;
  EXPECT_NE(gas_test::param_error("  model: time-average\n  start: 1.0\n  end: 1.0\n").find("observer.end"),
            std::string::npos);
  EXPECT_NE(gas_test::param_error("  model: time-average\n  profile_heights: [0.0164, 0.01640000001]\n")
                .find("would both write monitors/time_average_profile_z16.4.csv"),
            std::string::npos);
  const std::string height = gas_test::param_error(
      "  model: time-average\n  profile_heights: [0.01, 0.5]\n", [](sqdem::Observer& o) {
        auto gas = gas_test::grid({0.0, 0.0, 0.0}, {0.01, 0.01, 0.01}, {2, 2, 4});
        gas_test::OwnedFrame particles(0);
        o.sample(gas_test::with_gas(particles, gas, 0.0));
      });
  EXPECT_NE(height.find("test.yaml:3:20: observer.profile_heights"), std::string::npos) << height;
  EXPECT_NE(height.find("outside the gas grid"), std::string::npos) << height;
}

TEST(TimeAverage, NoSampleGivesNullsAndNoFiles) {
  auto average = gas_test::make_observer("  model: time-average\n  profile_heights: [0.01]\n  start: 5\n");
  auto run = gas_test::temporary_run("tavg_empty");
  average->start(*run, sqdem::one_rank_comm());
  const YAML::Node summary = average->finish();
  EXPECT_EQ(summary["samples"].as<long>(), 0);
  EXPECT_TRUE(summary["first_sample_s"].IsNull());
  EXPECT_TRUE(summary["end_s"].IsNull());  // open-ended window
  EXPECT_TRUE(summary["profiles"][0]["mean_voidage"].IsNull());
  EXPECT_FALSE(std::filesystem::exists(run->path() / "time_average_time_average.vtk"));
}

}  // namespace
