// Lacey mixing index (Lacey, J. Appl. Chem. 4 (1954) 257; paper eqs. 23-24
// with sigma_f = sigma_r) against closed forms and binomial statistics.
//
// Statistics of a random bed (labels iid Bernoulli(p), N counted cells of
// exactly n particles): c_i ~ Binomial(n, p)/n, so with S^2 over N and
// c_mean estimated, E[S^2] = (N-1)/N p(1-p)/n and
//   E[MI] = 1 + 1/(N (n - 1)).
// S^2 is a sample variance with relative standard error sqrt(2/(N-1)) for
// normal c_i; binomial c_i at p = 1/2 have excess kurtosis -2/n < 0, which
// makes the true spread smaller, so the bound is conservative. Since
// MI = (1 - S^2/sigma0^2)/(1 - 1/n),
//   sd(MI) = sqrt(2/(N-1)) / (n - 1).
// Assertions use 4 sd (two-sided probability 6e-5 per assertion, fixed seeds).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "sqdem/analysis/lacey.hpp"
#include "synthetic_frames.hpp"

namespace {

using mixing_test::OwnedFrame;
using sqdem::Vec3;
using sqdem::analysis::CellTiling;
using sqdem::analysis::lacey_index;
using sqdem::analysis::LaceyOptions;
using sqdem::analysis::VarianceDenominator;

// m^3 lattice of spacing h at (i + 1/2) h in the box [0, m h]^3: cells whose
// edges are multiples of h never cut through a lattice point.
OwnedFrame lattice(int m, double h) {
  OwnedFrame f(static_cast<std::size_t>(m) * m * m);
  std::size_t p = 0;
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) f.set(p++, {(i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h});
  f.box.lower = {0, 0, 0};
  f.box.upper = {m * h, m * h, m * h};
  return f;
}

void random_colours(OwnedFrame& f, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution coin(0.5);
  for (std::size_t i = 0; i < f.size(); ++i) f.colour(i) = coin(rng) ? 1 : 0;
}

Kokkos::View<double*, Kokkos::HostSpace> ones(std::size_t n) {
  Kokkos::View<double*, Kokkos::HostSpace> w("w", n);
  Kokkos::deep_copy(w, 1.0);
  return w;
}

double expected_random_mi(double cells, double n) { return 1.0 + 1.0 / (cells * (n - 1.0)); }
double sd_random_mi(double cells, double n) { return std::sqrt(2.0 / (cells - 1.0)) / (n - 1.0); }

TEST(LaceyIndex, TilingCoversTheRegionWithTheNearestWholeCount) {
  // 0.252 m / 0.02 m = 12.6 -> 13 cells of 0.252/13; 0.024 / 0.02 -> 1 cell.
  const auto t = CellTiling::fit({0, 0, 0}, {0.252, 0.024, 1.008}, {0.02, 0.02, 0.0168});
  EXPECT_EQ(t.count[0], 13);
  EXPECT_EQ(t.count[1], 1);
  EXPECT_EQ(t.count[2], 60);
  EXPECT_NEAR(t.edge[0], 0.252 / 13, 1e-15);
  EXPECT_EQ(t.cell_of(0.252, 0.024, 1.008), static_cast<long>(t.cells()) - 1);  // upper faces included
  EXPECT_EQ(t.cell_of(-1e-9, 0.01, 0.5), -1);
  EXPECT_EQ(t.cell_of(0.1, 0.01, 1.0081), -1);
}

TEST(LaceyIndex, SegregatedBedIsZero) {
  // Every counted cell pure -> S^2 = c_mean (1 - c_mean) = sigma0^2 exactly.
  const double h = 1e-3;
  OwnedFrame f = lattice(20, h);
  Kokkos::View<int*, Kokkos::HostSpace> label("label", f.size());
  for (std::size_t i = 0; i < f.size(); ++i) label(i) = f.position(i, 2) > 10 * h ? 1 : 0;
  const auto w = ones(f.size());
  LaceyOptions options;
  for (const Vec3 edge :
       {Vec3{4 * h, 5 * h, 2 * h}, Vec3{2 * h, 2 * h, 5 * h}, Vec3{20 * h, 20 * h, 10 * h}}) {
    const auto tiling = CellTiling::fit(f.box.lower, f.box.upper, edge);
    const auto r = lacey_index(f.position, label, w, tiling, options);
    EXPECT_EQ(r.cells_used, tiling.cells());
    EXPECT_NEAR(r.mixing_index, 0.0, 1e-12);
    EXPECT_NEAR(r.c_mean, 0.5, 1e-15);
    // Eq. 24 as printed (N - 1): MI = -sigma0^2 / ((N-1)(sigma0^2 - sigma_r^2)).
    LaceyOptions printed;
    printed.denominator = VarianceDenominator::CellsMinusOne;
    const auto q = lacey_index(f.position, label, w, tiling, printed);
    const double cells = static_cast<double>(tiling.cells());
    EXPECT_NEAR(q.mixing_index, -q.sigma0_2 / ((cells - 1.0) * (q.sigma0_2 - q.sigmar_2)), 1e-12);
  }
  // Uneven occupancy (random centres) and an uneven split: still exactly 0,
  // because c_mean is the mean over cells.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 20 * h);
  for (std::size_t i = 0; i < f.size(); ++i) {
    f.set(i, {u(rng), u(rng), u(rng)});
    label(i) = f.position(i, 2) > 6 * h ? 1 : 0;
  }
  const auto r = lacey_index(f.position, label, w,
                             CellTiling::fit(f.box.lower, f.box.upper, {4 * h, 4 * h, 2 * h}), options);
  EXPECT_NEAR(r.mixing_index, 0.0, 1e-12);
  EXPECT_GT(std::abs(r.c_mean - 0.5), 0.1);
}

TEST(LaceyIndex, RandomLabellingIsOneWithinBinomialSpread) {
  // 30^3 particles, cells of 3^3 -> N = 1000 cells of n = 27: sd(MI) = 1.7e-3.
  const double h = 1e-3;
  OwnedFrame f = lattice(30, h);
  random_colours(f, 2024);
  const auto w = ones(f.size());
  const auto tiling = CellTiling::fit(f.box.lower, f.box.upper, {3 * h, 3 * h, 3 * h});
  const auto r = lacey_index(f.position, f.colour, w, tiling, LaceyOptions{});
  ASSERT_EQ(r.cells_used, 1000u);
  EXPECT_DOUBLE_EQ(r.n_mean, 27.0);
  EXPECT_NEAR(r.mixing_index, expected_random_mi(1000, 27), 4 * sd_random_mi(1000, 27));
  std::printf("[measured] random bed N=1000 n=27: MI = %.5f (expected %.5f, sd %.5f)\n", r.mixing_index,
              expected_random_mi(1000, 27), sd_random_mi(1000, 27));
  // sigma_r^2 is the variance of c_i for binomial cells: S^2 / sigma_r^2 ~ 1.
  EXPECT_NEAR(r.s2 / r.sigmar_2, 999.0 / 1000.0, 4 * std::sqrt(2.0 / 999.0));
}

TEST(LaceyIndex, CellsBelowTheThresholdAreLeftOut) {
  // Segregated bed (z < 10h, split at 5h on a cell face) plus two particles,
  // one of each colour, in each of the 16 cells of the next layer.
  const double h = 1e-3;
  OwnedFrame bed = lattice(20, h);
  std::vector<Vec3> x;
  std::vector<int> c;
  for (std::size_t i = 0; i < bed.size(); ++i)
    if (bed.position(i, 2) < 10 * h) {
      x.push_back({bed.position(i, 0), bed.position(i, 1), bed.position(i, 2)});
      c.push_back(bed.position(i, 2) > 5 * h ? 1 : 0);
    }
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      for (int colour = 0; colour < 2; ++colour) {
        x.push_back({(5 * i + 1 + 2 * colour) * h, (5 * j + 2) * h, 12 * h});
        c.push_back(colour);
      }
  Kokkos::View<double* [3], Kokkos::HostSpace> pos("x", x.size());
  Kokkos::View<int*, Kokkos::HostSpace> label("label", x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (int k = 0; k < 3; ++k) pos(i, k) = x[i][k];
    label(i) = c[i];
  }
  const auto w = ones(x.size());
  const auto tiling = CellTiling::fit({0, 0, 0}, {20 * h, 20 * h, 20 * h}, {5 * h, 5 * h, 5 * h});
  LaceyOptions options;
  options.min_particles = 3;
  const auto left_out = lacey_index(pos, label, w, tiling, options);
  EXPECT_EQ(left_out.cells_used, 32u);  // 4 x 4 x 2 bed cells of 125
  EXPECT_EQ(left_out.particles_used, 4000u);
  EXPECT_NEAR(left_out.mixing_index, 0.0, 1e-12);
  // Counted, the 16 half-and-half cells give by hand: c_mean = 1/2,
  // S^2 = 32 (1/4) / 48 = 1/6, n_mean = (4000 + 32)/48 = 84,
  // MI = (1/4 - 1/6) / (1/4 - 1/336) = 28/83.
  options.min_particles = 2;
  const auto counted = lacey_index(pos, label, w, tiling, options);
  EXPECT_EQ(counted.cells_used, 48u);
  EXPECT_NEAR(counted.n_mean, 84.0, 1e-12);
  EXPECT_NEAR(counted.mixing_index, 28.0 / 83.0, 1e-12);
}

TEST(LaceyObserver, SweepOfCellSizesStaysFlatOnARandomBed) {
  // 24^3 particles; cells of 2, 3, 4, 6 spacings: (N, n) = (1728, 8),
  // (512, 27), (216, 64), (64, 216); sd(MI) = 4.9e-3, 2.4e-3, 1.5e-3, 8.3e-4.
  const double h = 1e-3;
  OwnedFrame f = lattice(24, h);
  random_colours(f, 99);
  auto lacey = mixing_test::make_observer(
      "  model: lacey\n  name: sweep\n  by: colour\n  min_particles: 1\n"
      "  cell_sizes: [{size: [0.002, 0.002, 0.002]}, {size: [0.003, 0.003, 0.003]},\n"
      "               {size: [0.004, 0.004, 0.004]}, {size: [0.006, 0.006, 0.006], label: coarse}]\n");
  auto run = mixing_test::temporary_run("sweep");
  lacey->start(*run, sqdem::one_rank_comm());
  lacey->sample(f.frame(0.0));
  const YAML::Node summary = lacey->finish();
  const auto csv = mixing_test::read_csv(run->monitor_path("sweep"));
  const std::vector<std::pair<std::string, int>> sizes{
      {"2x2x2mm", 2}, {"3x3x3mm", 3}, {"4x4x4mm", 4}, {"coarse", 6}};
  for (const auto& [label, k] : sizes) {
    const double cells = std::pow(24.0 / k, 3), n = std::pow(k, 3.0);
    ASSERT_EQ(csv.count("MI_" + label), 1u) << label;
    EXPECT_DOUBLE_EQ(csv.at("cells_" + label)[0], cells);
    const double mi = csv.at("MI_" + label)[0];
    EXPECT_NEAR(mi, expected_random_mi(cells, n), 4 * sd_random_mi(cells, n)) << label;
    std::printf("[measured] sweep %s: N=%g n=%g MI = %.5f (expected %.5f, sd %.5f)\n", label.c_str(), cells,
                n, mi, expected_random_mi(cells, n), sd_random_mi(cells, n));
    EXPECT_NEAR(summary["mean_mixing_index_by_cell_size"][label].as<double>(), mi, 1e-9 * mi) << label;
    EXPECT_NEAR(summary["cell_edges_m"][label][0].as<double>(), k * h, 1e-15);
  }
  EXPECT_NEAR(summary["mean_mixing_index"].as<double>(), csv.at("MI_2x2x2mm")[0], 1e-9);
}

TEST(LaceyObserver, IndependentOfParticleOrder) {
  // Labels by the median height at the first sample, keyed by id; the same
  // configuration in a shuffled order must give the same MI, both when the
  // labels came from the first order and when they came from the shuffled one.
  const double h = 1e-3;
  OwnedFrame f = lattice(16, h);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> jitter(0.0, 3 * h);
  std::vector<std::size_t> identity(f.size());
  std::iota(identity.begin(), identity.end(), std::size_t{0});
  OwnedFrame moved = f.permuted(identity);        // deep copy
  for (std::size_t i = 0; i < moved.size(); ++i)  // a partly mixed later state
    for (int k = 0; k < 3; ++k)
      moved.position(i, k) = std::clamp(moved.position(i, k) + jitter(rng), 0.0, 16 * h);
  std::vector<std::size_t> order(f.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::shuffle(order.begin(), order.end(), rng);
  const OwnedFrame f_shuffled = f.permuted(order), moved_shuffled = moved.permuted(order);

  auto run_pair = [&](const OwnedFrame& first, const OwnedFrame& second, const std::string& tag) {
    auto lacey = mixing_test::make_observer(
        "  model: lacey\n  name: order\n  cell_sizes: [{size: [0.004, 0.004, 0.004]}]\n");
    auto run = mixing_test::temporary_run(tag);
    lacey->start(*run, sqdem::one_rank_comm());
    lacey->sample(first.frame(0.0));
    lacey->sample(second.frame(1.0));
    lacey->finish();
    return mixing_test::read_csv(run->monitor_path("order")).at("MI_4x4x4mm");
  };
  const auto a = run_pair(f, moved, "order_a");
  const auto b = run_pair(f_shuffled, moved, "order_b");
  const auto c = run_pair(f, moved_shuffled, "order_c");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_NEAR(a[0], 0.0, 1e-12);  // median split of a lattice falls on a cell face
  EXPECT_GT(a[1], 0.2);           // the jitter has mixed the layers
  std::printf("[measured] jittered lattice MI = %.6f, shuffled %.6f / %.6f\n", a[1], b[1], c[1]);
  for (std::size_t s = 0; s < 2; ++s) {
    EXPECT_NEAR(b[s], a[s], 1e-9);  // CSV carries 10 significant digits
    EXPECT_NEAR(c[s], a[s], 1e-9);
  }
}

TEST(LaceyObserver, VolumeFractionWeighsByShapeVolume) {
  // Two cells: (tracked V=2, other V=1) and (tracked V=1, other V=1, other V=1).
  // Volume fractions c = 2/3 and 1/3 -> c_mean = 1/2, S^2 = 1/36,
  // n_mean = 5/2, MI = (1/4 - 1/36)/(1/4 - 1/10) = 40/27. Number fractions
  // c = 1/2 and 1/3 -> c_mean = 5/12, S^2 = 1/144, MI = (35/144 - 1/144)/(35/144 (1 - 2/5)) = 34/21.
  OwnedFrame f(5);
  f.box.lower = {0, 0, 0};
  f.box.upper = {2, 1, 1};
  f.shape_volume = {1.0, 2.0};
  const double xs[5] = {0.2, 0.7, 1.2, 1.5, 1.8};
  const int colour[5] = {1, 0, 1, 0, 0}, shape[5] = {1, 0, 0, 0, 0};
  for (std::size_t i = 0; i < 5; ++i) {
    f.set(i, {xs[i], 0.5, 0.5});
    f.colour(i) = colour[i];
    f.shape(i) = shape[i];
  }
  for (const auto& [concentration, expected] :
       {std::pair{"volume", 40.0 / 27.0}, std::pair{"number", 34.0 / 21.0}}) {
    auto lacey = mixing_test::make_observer(
        std::string("  model: lacey\n  name: vf\n  by: colour\n  min_particles: 1\n") +
        "  concentration: " + concentration + "\n  cell_sizes: [{size: [1, 1, 1]}]\n");
    auto run = mixing_test::temporary_run(std::string("vf_") + concentration);
    lacey->start(*run, sqdem::one_rank_comm());
    lacey->sample(f.frame(0.0));
    lacey->finish();
    EXPECT_NEAR(mixing_test::read_csv(run->monitor_path("vf")).at("MI_1000x1000x1000mm")[0], expected, 1e-9)
        << concentration;
  }
}

}  // namespace
