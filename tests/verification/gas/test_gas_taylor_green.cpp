// Taylor-Green vortex decay (Taylor & Green 1937; the exact decaying
// solution in gas_cases.hpp) in a periodic x-z box: the MAC/central/Crank-
// Nicolson discretisation is second order in space and in time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gas_cases.hpp"

namespace {

using namespace gas_cases;

// Space: dt = 0.01 keeps the time error (~1e-6 relative, from the time test
// below) far under the spatial error (~1e-3 at n = 16), so the observed
// order is the spatial one. Second-order central differences on a uniform
// MAC grid: the order must approach 2; 1.8 allows the pre-asymptotic drift
// at n = 16.
TEST(GasTaylorGreen, SecondOrderInSpace) {
  const TaylorGreenResult c = run_taylor_green(16, 0.01, 1.0), f = run_taylor_green(32, 0.01, 1.0);
  const double order = std::log2(c.error / f.error);
  if (root())
    std::printf("Taylor-Green space: n=16 error %.3e, n=32 error %.3e, order %.2f\n", c.error, f.error,
                order);
  EXPECT_GT(order, 1.8);
  EXPECT_LT(order, 2.3);
  EXPECT_LT(f.error, 1e-3);  // (h^2 / 12) scale: (2 pi / 32)^2 / 12 = 3e-3 bounds the leading term
  // The projection leaves div u at the pressure-solver tolerance.
  EXPECT_LT(f.max_mass_residual, 1e-8);
}

// Time: on the n = 32 grid the error against the exact solution is the sum
// of the spatial error (6.4e-4, dt-independent) and the temporal one. The
// temporal error is isolated against a run with dt/16 on the same grid
// (whose time error is 256x smaller) and must fall by ~4 per halving of dt
// (Crank-Nicolson with the extrapolated convecting flux and PISO with 2
// correctors: second order). The exact-solution error must fall towards the
// spatial floor.
TEST(GasTaylorGreen, SecondOrderInTime) {
  const int n = 32;
  const double t_end = 1.0;
  const TaylorGreen tg;
  const double L = 2.0 * M_PI;
  auto run = [&](double dt) {
    StructuredGrid grid({0.0, 0.0, 0.0}, {L, L / n, L}, n, 1, n, MPI_COMM_WORLD);
    GasSolver s(grid, taylor_green_options(tg, dt, ConvectionScheme::central));
    s.set_velocity([&](const Vec3& x) { return tg.u(x, 0.0); });
    s.set_pressure([&](const Vec3& x) { return tg.p(x, 0.0); });
    const int steps = static_cast<int>(std::lround(t_end / dt));
    for (int k = 0; k < steps; ++k) s.step();
    std::vector<double> w;
    double e = 0.0;
    for (const FaceSample& f : s.face_velocities(2)) {
      w.push_back(f.value);
      e = std::max(e, std::abs(f.value - tg.u(f.position, s.time()).z));
    }
    return std::make_pair(w, global_max(e) / tg.F(t_end));
  };
  const auto ref = run(0.2 / 16);
  const double dts[3] = {0.2, 0.1, 0.05};
  double temporal[3], exact[3];
  for (int q = 0; q < 3; ++q) {
    const auto r = run(dts[q]);
    double e = 0.0;
    for (std::size_t i = 0; i < r.first.size(); ++i) e = std::max(e, std::abs(r.first[i] - ref.first[i]));
    temporal[q] = global_max(e) / tg.F(t_end);
    exact[q] = r.second;
    if (root())
      std::printf("Taylor-Green time: dt=%.3f temporal error %.3e, error vs exact %.3e\n", dts[q],
                  temporal[q], exact[q]);
  }
  for (int q = 0; q < 2; ++q) {
    const double order = std::log2(temporal[q] / temporal[q + 1]);
    if (root()) std::printf("  order %.2f\n", order);
    // At least second order; the observed 2.2-2.5 exceeds 2 because the
    // PISO splitting error (third order per step) still adds at dt = 0.2.
    EXPECT_GT(order, 1.8);
    EXPECT_LT(order, 3.2);
    EXPECT_LT(exact[q + 1], exact[q]);
  }
  EXPECT_LT(exact[2], ref.second * 1.5);  // dt = 0.05 is already near the spatial floor
}

// The bounded schemes converge too: upwind at first order (0.84 observed,
// pre-asymptotic), van Leer at second order on this smooth field.
TEST(GasTaylorGreen, BoundedSchemesConverge) {
  for (auto scheme : {ConvectionScheme::upwind, ConvectionScheme::van_leer}) {
    const TaylorGreenResult c = run_taylor_green(16, 0.02, 0.5, scheme),
                            f = run_taylor_green(32, 0.02, 0.5, scheme);
    const double order = std::log2(c.error / f.error);
    if (root())
      std::printf("Taylor-Green %s: n=16 %.3e, n=32 %.3e, order %.2f\n", to_string(scheme).c_str(), c.error,
                  f.error, order);
    EXPECT_GT(order, scheme == ConvectionScheme::upwind ? 0.7 : 1.6);
  }
}

}  // namespace
