// Channel flows with closed-form steady solutions: plane Poiseuille flow
// between no-slip walls and Darcy flow through a uniform porous block
// (eq. 2 with F_pg = beta u_g).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gas_cases.hpp"

namespace {

using namespace gas_cases;

// Plane Poiseuille flow (e.g. White, Viscous Fluid Flow, sec. 3-2): walls at
// x = 0 and x = H, periodic in y and z, driven by a body force density G
// along z (F_pg = -G). Exact: w(x) = G x (H - x) / (2 mu). On the MAC grid
// with mirrored wall ghosts the discrete steady solution is the exact
// parabola shifted by the constant G h^2 / (8 mu) (the wall ghost of the
// mirror rule differs from the parabola by G h^2 / (4 mu)), so the test
// asserts both: within 1% of the parabola, and equal to the shifted parabola
// to the iteration tolerance.
TEST(GasChannel, PoiseuilleProfile) {
  const double H = 1.0, mu = 1.0, rho = 1.0, G = 8.0;  // u_max = G H^2 / (8 mu) = 1
  const int nx = 16;
  StructuredGrid grid({0.0, 0.0, 0.0}, {H, H / nx, 4 * H / nx}, nx, 1, 4, MPI_COMM_WORLD);
  GasOptions o;
  o.density = rho, o.viscosity = mu, o.gravity = {0.0, 0.0, 0.0};
  for (auto& b : o.boundaries) b = GasBoundary::periodic();
  o.boundaries[0] = o.boundaries[1] = GasBoundary::wall();
  // Crank-Nicolson at diffusion number mu dt / (rho h^2) = 1: the grid-scale
  // modes are damped by 1/3 per step, the slowest one by
  // (1 - a) / (1 + a) = 0.961 (a = nu pi^2 dt / (2 H^2)); 650 steps: < 1e-11.
  o.dt = 1.0 / (nx * nx);
  o.pressure.relative_tolerance = 1e-10;
  GasSolver s(grid, o);
  s.set_momentum_source(
      std::vector<Vec3>(static_cast<std::size_t>(grid.num_owned_cells()), Vec3{0.0, 0.0, -G}));
  for (int k = 0; k < 650; ++k) s.step();
  const double h = H / nx;
  double err_parabola = 0.0, err_discrete = 0.0;
  for (const FaceSample& f : s.face_velocities(2)) {
    const double x = f.position.x, exact = G * x * (H - x) / (2.0 * mu);
    err_parabola = std::max(err_parabola, std::abs(f.value - exact));
    err_discrete = std::max(err_discrete, std::abs(f.value - exact - G * h * h / (8.0 * mu)));
  }
  double ux = 0.0;
  for (const FaceSample& f : s.face_velocities(0)) ux = std::max(ux, std::abs(f.value));
  err_parabola = global_max(err_parabola), err_discrete = global_max(err_discrete);
  if (root())
    std::printf("Poiseuille nx=%d: max |w - parabola| / w_max = %.3e, vs discrete solution %.3e\n", nx,
                err_parabola, err_discrete);
  EXPECT_LT(err_parabola, 0.01);  // (h/H)^2 = 3.9e-3 expected
  EXPECT_LT(err_discrete, 1e-8);
  EXPECT_LT(global_max(ux), 1e-10);  // no cross flow
}

// Darcy flow through a uniform block of voidage eps with the linear sink
// F_pg = beta u_g (u_s = 0) and gravity: steady, the gas velocity is
// u = U/eps (superficial U, mass conservation) and eq. 2 reduces to
// 0 = -eps dp/dz - eps rho g - beta u, so
//   p(z) = p_out + (rho g + beta U / eps^2) (L - z).
// The discretisation is exact for this linear pressure (two-point face
// gradients, half-cell gradient at the outlet face), so the cell pressures
// must match to the solver tolerance.
TEST(GasChannel, DarcyPressureDrop) {
  const double eps = 0.45, beta = 2.0e4, U = 0.3, rho = 1.2, g = 9.81, L = 0.2, p_out = 1.0e5;
  const int nz = 16;
  StructuredGrid grid({0.0, 0.0, 0.0}, {0.05, 0.05, L}, 2, 2, nz, MPI_COMM_WORLD);
  GasOptions o;
  o.density = rho, o.viscosity = 1.8e-5, o.gravity = {0.0, 0.0, -g};
  for (auto& b : o.boundaries) b = GasBoundary::periodic();
  o.boundaries[4] = GasBoundary::velocity_inlet(Vec3{0.0, 0.0, U / eps});
  o.boundaries[5] = GasBoundary::outlet(p_out);
  o.dt = 1e-3;
  o.pressure.relative_tolerance = 1e-12;
  GasSolver s(grid, o);
  const std::size_t n = static_cast<std::size_t>(grid.num_owned_cells());
  s.reset_voidage(std::vector<double>(n, eps));
  s.set_drag_coefficient(std::vector<double>(n, beta));
  for (int k = 0; k < 5; ++k) s.step();
  const std::vector<double> p = s.pressure();
  const double slope = rho * g + beta * U / (eps * eps);
  double err = 0.0;
  for (std::size_t l = 0; l < n; ++l) {
    const double z = grid.cell_centre(grid.cell_of_local(static_cast<std::int64_t>(l))).z;
    err = std::max(err, std::abs(p[l] - p_out - slope * (L - z)));
  }
  err = global_max(err) / (slope * L);
  double werr = 0.0;
  for (const FaceSample& f : s.face_velocities(2)) werr = std::max(werr, std::abs(f.value - U / eps));
  werr = global_max(werr);  // collective: outside the rank-0 report
  if (root())
    std::printf("Darcy: pressure drop %.1f Pa over the block, max relative error %.2e, velocity error %.2e\n",
                slope * L, err, werr);
  EXPECT_LT(err, 1e-9);  // solver tolerance 1e-12 on a 16-cell problem with condition ~ nz^2
  EXPECT_LT(werr, 1e-9 * U / eps);
}

}  // namespace
