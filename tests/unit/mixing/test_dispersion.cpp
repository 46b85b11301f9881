// Solid dispersion coefficients (paper eq. 26, r_i0 at the window start,
// unwrapped positions) against a Gaussian random walk of known diffusivity,
// exact drift algebra and periodic crossings.
//
// Error bound of the overlapping-window estimator: with iid steps
// xi ~ N(0, s^2) per sample (s^2 = 2 D dt_sample), the window displacement
// X_j = sum of the m steps before sample j has Var = m s^2 and
// Cov(X_j^2, X_k^2) = 2 Cov(X_j, X_k)^2 = 2 s^4 (m - |j-k|)_+^2 (Isserlis).
// The time average of M window estimates over N independent particles
// then has relative variance
//   var = 2 / (N M^2 m^2) * sum_{j,k} (m - |j-k|)_+^2,
// which for one window (M = 1) is the chi-square(1) mean result 2/N.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "sqdem/analysis/dispersion.hpp"
#include "synthetic_frames.hpp"

namespace {

using mixing_test::OwnedFrame;
using sqdem::Vec3;

double relative_sd_overlapping(double particles, int windows, int m) {
  double sum = 0.0;
  for (int j = 0; j < windows; ++j)
    for (int k = 0; k < windows; ++k) {
      const int overlap = m - std::abs(j - k);
      if (overlap > 0) sum += static_cast<double>(overlap) * overlap;
    }
  return std::sqrt(2.0 * sum / (particles * windows * windows * static_cast<double>(m) * m));
}

// Periodic in x and y: stores the wrapped position and the image counter.
void place(OwnedFrame& f, std::size_t i, const Vec3& unwrapped) {
  const Vec3 lo = f.box.lower, length = f.box.length();
  for (int k = 0; k < 3; ++k) {
    int image = 0;
    double x = unwrapped[k];
    if (f.box.periodic[static_cast<std::size_t>(k)]) {
      image = static_cast<int>(std::floor((x - lo[k]) / length[k]));
      x -= image * length[k];
    }
    f.position(i, k) = x;
    f.image(i, k) = image;
  }
}

TEST(Dispersion, GaussianRandomWalkGivesItsDiffusivityBack) {
  // Paper-like magnitudes: D = (1e-3, 1e-5, 1e-2) m^2/s (Table 4).
  const Vec3 diffusivity{1e-3, 1e-5, 1e-2};
  const std::size_t particles = 4000;
  const int samples = 201;
  const double dt = 0.01;
  OwnedFrame f(particles);
  f.box.lower = {0, 0, -10};
  f.box.upper = {0.05, 0.02, 10};
  f.box.periodic = {true, true, false};
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Vec3> r(particles);
  for (auto& x : r) x = {0.05 * uniform(rng), 0.02 * uniform(rng), 0.0};

  auto one = mixing_test::make_observer("  model: dispersion\n  name: d1\n  every: 0.01\n");
  auto four = mixing_test::make_observer("  model: dispersion\n  name: d4\n  every: 0.01\n  window: 0.04\n");
  auto run = mixing_test::temporary_run("walk");
  one->start(*run, sqdem::one_rank_comm());
  four->start(*run, sqdem::one_rank_comm());
  long crossings = 0;
  for (int j = 0; j < samples; ++j) {
    if (j > 0)
      for (std::size_t i = 0; i < particles; ++i)
        for (int k = 0; k < 3; ++k) r[i][k] += std::sqrt(2.0 * diffusivity[k] * dt) * normal(rng);
    for (std::size_t i = 0; i < particles; ++i) {
      const int before = f.image(i, 0);
      place(f, i, r[i]);
      crossings += f.image(i, 0) != before;
    }
    one->sample(f.frame(j * dt, j));
    four->sample(f.frame(j * dt, j));
  }
  EXPECT_GT(crossings, 10000);  // the walk crosses the periodic x faces often
  for (const auto& [observer, m] : {std::pair{one.get(), 1}, std::pair{four.get(), 4}}) {
    const YAML::Node summary = observer->finish();
    const int windows = samples - m;
    ASSERT_EQ(summary["samples_averaged"].as<int>(), windows);
    const double sd = relative_sd_overlapping(static_cast<double>(particles), windows, m);
    const auto csv = mixing_test::read_csv(run->monitor_path(observer->name()));
    for (int k = 0; k < 3; ++k) {
      const std::string axis(1, "xyz"[k]);
      const double mean = summary["dispersion_m2_s"][axis].as<double>();
      EXPECT_NEAR(mean / diffusivity[k], 1.0, 4 * sd) << "m = " << m << ", axis " << axis << ", sd " << sd;
      std::printf("[measured] walk m=%d axis %s: D/D_true = %.5f (relative sd of the estimator %.5f)\n", m,
                  axis.c_str(), mean / diffusivity[k], sd);
      // Every single window: chi-square(1) mean over N, sd sqrt(2/N) = 2.2%; 5 sd.
      for (double d : csv.at("D_" + axis))
        ASSERT_NEAR(d / diffusivity[k], 1.0, 5 * std::sqrt(2.0 / static_cast<double>(particles))) << axis;
    }
    for (double w : csv.at("window")) EXPECT_NEAR(w, m * dt, 1e-12);
  }
}

TEST(Dispersion, UniformDriftAddsHalfUSquaredDtUnlessSubtracted) {
  const Vec3 u{0.3, -0.2, 0.1};
  const double t0 = 0.2, t1 = 0.25;
  const std::size_t n = 500;
  OwnedFrame a(n), b(n), a_walk(n), b_walk(n);
  for (auto* f : {&a, &b, &a_walk, &b_walk}) f->box.upper = {1, 1, 1};
  std::mt19937_64 rng(5);
  std::normal_distribution<double> step(0.0, 1e-3);
  std::uniform_real_distribution<double> uniform(0.2, 0.8);
  Vec3 walk_mean{0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x0{uniform(rng), uniform(rng), uniform(rng)};
    const Vec3 jump{step(rng), step(rng), step(rng)};
    a.set(i, x0 + u * t0);
    b.set(i, x0 + u * t1);
    a_walk.set(i, x0 + u * t0);
    b_walk.set(i, x0 + jump + u * t1);
    walk_mean += jump / static_cast<double>(n);
  }
  using sqdem::analysis::dispersion_coefficients;
  using sqdem::analysis::unwrapped_snapshot;
  const auto sa = unwrapped_snapshot(a.frame(t0)), sb = unwrapped_snapshot(b.frame(t1));
  const auto drift = dispersion_coefficients(sa, sb, false);
  const auto removed = dispersion_coefficients(sa, sb, true);
  const double dt = t1 - t0;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(drift.coefficient[k], u[k] * u[k] * dt / 2, 1e-12 * u[k] * u[k] * dt);
    EXPECT_LT(removed.coefficient[k], 1e-25);
  }
  // With a random jump on top: <(d + U dt)^2>/(2 dt) = D_walk + U <d> + U^2 dt/2
  // (d = jump); subtracting the drift removes both extra terms.
  OwnedFrame a_still(n), b_jump(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      a_still.position(i, k) = a_walk.position(i, k) - u[k] * t0;
      b_jump.position(i, k) = b_walk.position(i, k) - u[k] * t1;
    }
  }
  const auto s_still = unwrapped_snapshot(a_still.frame(t0)), s_jump = unwrapped_snapshot(b_jump.frame(t1));
  const auto s_walk0 = unwrapped_snapshot(a_walk.frame(t0)), s_walk1 = unwrapped_snapshot(b_walk.frame(t1));
  const auto plain = dispersion_coefficients(s_still, s_jump, false);
  const auto plain_removed = dispersion_coefficients(s_still, s_jump, true);
  const auto both = dispersion_coefficients(s_walk0, s_walk1, false);
  const auto both_removed = dispersion_coefficients(s_walk0, s_walk1, true);
  for (int k = 0; k < 3; ++k) {
    const double expected = plain.coefficient[k] + u[k] * walk_mean[k] + u[k] * u[k] * dt / 2;
    EXPECT_NEAR(both.coefficient[k], expected, 1e-9 * expected);
    EXPECT_NEAR(both_removed.coefficient[k], plain_removed.coefficient[k],
                1e-9 * plain_removed.coefficient[k]);
    // Subtracting the particles' own mean jump lowers D by <d>^2 / (2 dt).
    EXPECT_NEAR(plain.coefficient[k] - plain_removed.coefficient[k], walk_mean[k] * walk_mean[k] / (2 * dt),
                1e-9 * plain.coefficient[k]);
  }
}

TEST(Dispersion, PeriodicCrossingMakesNoJump) {
  OwnedFrame f(2);
  f.box.lower = {0, 0, 0};
  f.box.upper = {0.1, 0.1, 0.1};
  f.box.periodic = {true, false, false};
  f.set(0, {0.0999, 0.05, 0.05});
  f.set(1, {0.0001, 0.05, 0.05});
  auto d = mixing_test::make_observer("  model: dispersion\n  name: wrap\n  every: 0.01\n");
  auto run = mixing_test::temporary_run("wrap");
  d->start(*run, sqdem::one_rank_comm());
  d->sample(f.frame(0.0));
  // Particle 0 leaves through x = L (+2e-4), particle 1 through x = 0 (-3e-4).
  f.set(0, {0.0001, 0.05, 0.05});
  f.image(0, 0) = 1;
  f.set(1, {0.0998, 0.05, 0.05});
  f.image(1, 0) = -1;
  d->sample(f.frame(0.01));
  const YAML::Node summary = d->finish();
  const double expected = (2e-4 * 2e-4 + 3e-4 * 3e-4) / 2 / (2 * 0.01);
  EXPECT_NEAR(summary["dispersion_m2_s"]["x"].as<double>(), expected, 1e-9 * expected);
  EXPECT_EQ(summary["dispersion_m2_s"]["y"].as<double>(), 0.0);
  EXPECT_NEAR(mixing_test::read_csv(run->monitor_path("wrap")).at("D_x")[0], expected, 1e-9 * expected);
}

TEST(Dispersion, OnlyParticlesPresentAtBothEndsCount) {
  // Ids {1, 2, 3} then {2, 3, 4} in another order: particles 2 and 3 moved by 1 mm and 3 mm in z.
  OwnedFrame a(3), b(3);
  const std::int64_t ids_a[3] = {1, 2, 3}, ids_b[3] = {4, 3, 2};
  const double z_a[3] = {0.5, 0.2, 0.3}, z_b[3] = {0.9, 0.303, 0.201};
  for (std::size_t i = 0; i < 3; ++i) {
    a.id(i) = ids_a[i];
    b.id(i) = ids_b[i];
    a.set(i, {0.1, 0.1, z_a[i]});
    b.set(i, {0.1, 0.1, z_b[i]});
  }
  using sqdem::analysis::unwrapped_snapshot;
  const auto r = sqdem::analysis::dispersion_coefficients(unwrapped_snapshot(a.frame(1.0)),
                                                          unwrapped_snapshot(b.frame(1.5)), false);
  EXPECT_EQ(r.particles, 2u);
  const double expected = (1e-3 * 1e-3 + 3e-3 * 3e-3) / 2 / (2 * 0.5);
  EXPECT_NEAR(r.coefficient.z, expected, 1e-9 * expected);
  // A duplicated id is a typed error, not a silent mismatch.
  b.id(1) = 4;
  EXPECT_THROW(unwrapped_snapshot(b.frame(1.5)), std::invalid_argument);
}

}  // namespace
