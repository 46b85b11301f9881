// Mass conservation with a voidage field that changes in time, the inlet
// schedule, and rank invariance of the distributed solver.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gas_cases.hpp"

namespace {

using namespace gas_cases;

// A smooth voidage blob (eps down to 0.6) rising through a bed fed by an
// inlet at z- with an outlet at z+, walls in x, periodic in y.
struct BlobCase {
  double tol = 1e-10;
  Vec3 lengths{0.1, 0.05, 0.2};
  double eps_at(const Vec3& x, double t) const {
    const Vec3 c{0.05, 0.025, 0.05 + 0.5 * t};
    const Vec3 r = x - c;
    return 1.0 - 0.4 * std::exp(-(r.x * r.x + r.y * r.y + r.z * r.z) / (0.02 * 0.02));
  }
  GasOptions options() const {
    GasOptions o;
    o.boundaries[0] = o.boundaries[1] = GasBoundary::wall();
    o.boundaries[2] = o.boundaries[3] = GasBoundary::periodic();
    o.boundaries[4] = GasBoundary::velocity_inlet(Vec3{0.0, 0.0, 0.2});
    o.boundaries[5] = GasBoundary::outlet(0.0);
    o.dt = 2e-3;
    o.pressure.relative_tolerance = tol;
    return o;
  }
  std::vector<double> voidage(const StructuredGrid& g, double t) const {
    std::vector<double> e(static_cast<std::size_t>(g.num_owned_cells()));
    for (std::size_t l = 0; l < e.size(); ++l)
      e[l] = eps_at(g.cell_centre(g.cell_of_local(static_cast<std::int64_t>(l))), t);
    return e;
  }
};

// Continuity with a moving voidage, div(eps u) = -d eps/dt per cell: after
// the last PISO corrector the imbalance is the residual of the pressure
// solve, ||r||_2 <= tol ||b||_2 (the solver's stopping test), every step.
// Integral check: inflow - outflow = d/dt of the gas volume (sum eps V).
TEST(GasConservation, MovingVoidageBlob) {
  const BlobCase bc;
  StructuredGrid grid({0.0, 0.0, 0.0}, bc.lengths, 10, 4, 20, MPI_COMM_WORLD);
  GasSolver s(grid, bc.options());
  s.reset_voidage(bc.voidage(grid, 0.0));
  double worst = 0.0;
  for (int k = 0; k < 40; ++k) {
    const double t_new = s.time() + s.next_dt();
    const std::vector<double> e_old = s.voidage();
    s.set_voidage(bc.voidage(grid, t_new));
    const GasStepStats st = s.step();
    EXPECT_LE(st.mass_residual_norm2, 2.0 * bc.tol * st.mass_rhs_norm2 + 1e-13) << "step " << k;
    worst = std::max(worst, st.mass_residual_norm2 / st.mass_rhs_norm2);
    const std::vector<double> e_new = s.voidage();
    double dvol = 0.0;
    for (std::size_t l = 0; l < e_new.size(); ++l) dvol += (e_new[l] - e_old[l]) * grid.cell_volume();
    dvol = global_sum(dvol) / st.dt;
    const double in = -s.boundary_flux(BoxFace::z_minus), out = s.boundary_flux(BoxFace::z_plus);
    EXPECT_NEAR(in - out, dvol, 1e-8 * std::abs(in)) << "step " << k;
    EXPECT_NEAR(s.boundary_flux(BoxFace::x_minus), 0.0, 1e-15);
  }
  if (root())
    std::printf("moving blob: worst ||div(eps u) + deps/dt|| / ||rhs|| = %.2e (tolerance %.0e)\n", worst,
                bc.tol);
}

// The inlet schedule: the inflow (superficial velocity times area, eps = 1
// at the inlet) after each step equals the scheduled velocity at the step's
// END time (the inlet is applied implicitly), adaptive steps land exactly on
// the schedule times, and the outflow follows (incompressible, eps fixed).
TEST(GasConservation, InletScheduleStepsAtTheRightTimes) {
  const BlobCase bc;
  StructuredGrid grid({0.0, 0.0, 0.0}, bc.lengths, 5, 2, 10, MPI_COMM_WORLD);
  GasOptions o = bc.options();
  InletSchedule sched;
  sched.times = {0.0, 0.013, 0.031};
  sched.velocities = {Vec3{0, 0, 0.1}, Vec3{0, 0, 0.4}, Vec3{0, 0, 0.25}};
  o.boundaries[4] = GasBoundary::velocity_inlet(sched);
  o.adaptive_dt = true;
  o.dt = 4e-3;
  o.cfl = 0.5;
  GasSolver s(grid, o);
  const double area = bc.lengths.x * bc.lengths.y;
  bool hit1 = false, hit2 = false;
  while (s.time() < 0.05) {
    s.step();
    const double t = s.time();
    hit1 |= std::abs(t - 0.013) < 1e-14;
    hit2 |= std::abs(t - 0.031) < 1e-14;
    const double expected = (t < 0.013 - 1e-14 ? 0.1 : t < 0.031 - 1e-14 ? 0.4 : 0.25) * area;
    EXPECT_NEAR(-s.boundary_flux(BoxFace::z_minus), expected, 1e-12) << "t = " << t;
    EXPECT_NEAR(s.boundary_flux(BoxFace::z_plus), expected, 1e-8 * expected) << "t = " << t;
  }
  EXPECT_TRUE(hit1);
  EXPECT_TRUE(hit2);
}

// 2 ranks give the fields of 1 rank: every rank also solves the whole
// problem alone (MPI_COMM_SELF) and compares its owned cells. The solvers
// differ only in the pressure-solve round-off and the smoother's rank split,
// so the difference must stay at the scale tol * (condition ~ n^2) of the
// solve, far below the flow's own scales.
TEST(GasConservation, RankCountInvariance) {
  const BlobCase bc;
  const int nx = 10, ny = 4, nz = 20;
  StructuredGrid world({0.0, 0.0, 0.0}, bc.lengths, nx, ny, nz, MPI_COMM_WORLD);
  StructuredGrid self({0.0, 0.0, 0.0}, bc.lengths, nx, ny, nz, MPI_COMM_SELF);
  GasSolver a(world, bc.options()), b(self, bc.options());
  a.reset_voidage(bc.voidage(world, 0.0));
  b.reset_voidage(bc.voidage(self, 0.0));
  for (int k = 0; k < 20; ++k) {
    a.set_voidage(bc.voidage(world, a.time() + a.next_dt()));
    b.set_voidage(bc.voidage(self, b.time() + b.next_dt()));
    a.step();
    b.step();
  }
  const auto ua = a.cell_velocity(), ub = b.cell_velocity();
  const auto pa = a.pressure(), pb = b.pressure();
  double du = 0.0, dp = 0.0, umax = 0.0, pmax = 0.0;
  for (std::size_t l = 0; l < ua.size(); ++l) {
    const auto g = static_cast<std::size_t>(world.global_of_local(static_cast<std::int64_t>(l)));
    for (int d = 0; d < 3; ++d)
      du = std::max(du, std::abs(ua[l][d] - ub[g][d])), umax = std::max(umax, std::abs(ub[g][d]));
    dp = std::max(dp, std::abs(pa[l] - pb[g]));
    pmax = std::max(pmax, std::abs(pb[g]));
  }
  du = global_max(du) / global_max(umax);
  dp = global_max(dp) / global_max(pmax);
  if (root()) std::printf("rank invariance: relative velocity difference %.2e, pressure %.2e\n", du, dp);
  EXPECT_LT(du, 1e-7);
  EXPECT_LT(dp, 1e-7);
}

}  // namespace

namespace {

// Gas at rest in a closed column (walls on five faces, outlet on top), so
// the exact state is hydrostatic: grad p = rho g everywhere. The cell
// gradient the particles are given (pressure_gradient(), their -V grad p of
// eq. 5) must be that in the interior, zero across the walls -- the walls'
// zero normal gradient, not (p_cell - 0) / (h/2) -- and half of it in the
// bottom cell, whose lower face is a wall (the gas's own force balance
// there is carried by the wall: the particles' share is what the solved
// faces carry). Tolerance: the pressure solve's 1e-12 relative residual.
TEST(GasConservation, PressureGradientAtWallsIsTheNormalGradient) {
  GasOptions o;
  for (int f = 0; f < 5; ++f) o.boundaries[static_cast<std::size_t>(f)] = GasBoundary::wall();
  o.boundaries[5] = GasBoundary::outlet(100.0);
  o.density = 1.2;
  o.gravity = {0.0, 0.0, -9.81};
  o.dt = 1e-3;
  o.pressure.relative_tolerance = 1e-12;
  const StructuredGrid grid({0, 0, 0}, {0.03, 0.02, 0.06}, 3, 2, 6, MPI_COMM_WORLD);
  GasSolver s(grid, o);
  s.reset_voidage(std::vector<double>(static_cast<std::size_t>(grid.num_owned_cells()), 0.6));
  for (int k = 0; k < 3; ++k) s.step();
  const auto g = s.pressure_gradient();
  const double rho_g = 1.2 * 9.81;
  double err = 0.0;
  for (std::size_t l = 0; l < g.size(); ++l) {
    const CellIndex c = grid.cell_of_local(static_cast<std::int64_t>(l));
    const double expected_z = c.k == 0 ? -0.5 * rho_g : -rho_g;
    err = std::max({err, std::abs(g[l].x), std::abs(g[l].y), std::abs(g[l].z - expected_z)});
  }
  EXPECT_LT(global_max(err), 1e-8 * rho_g);
}

// Darcy flow up a column (periodic sides, inlet below, outlet above, uniform
// eps and beta): dp/dz = -(rho g + beta u / eps) in every cell, the first
// one above the inlet included -- the inlet face's gradient is extrapolated
// from the interior (a zero gradient there would halve it, and the particles
// of a bed's bottom cell would lose half of their pressure support).
TEST(GasConservation, PressureGradientIsUniformUpToTheInlet) {
  GasOptions o;
  for (int f = 0; f < 4; ++f) o.boundaries[static_cast<std::size_t>(f)] = GasBoundary::periodic();
  o.boundaries[4] = GasBoundary::superficial_inlet(InletSchedule{{0.0}, {Vec3{0.0, 0.0, 0.25}}});
  o.boundaries[5] = GasBoundary::outlet(0.0);
  o.dt = 1e-3;
  o.pressure.relative_tolerance = 1e-12;
  const StructuredGrid grid({0, 0, 0}, {0.02, 0.02, 0.08}, 2, 2, 8, MPI_COMM_WORLD);
  GasSolver s(grid, o);
  const std::size_t n = static_cast<std::size_t>(grid.num_owned_cells());
  const double eps = 0.5, beta = 1e4;
  s.reset_voidage(std::vector<double>(n, eps));
  s.set_drag_coefficient(std::vector<double>(n, beta));
  for (int k = 0; k < 3; ++k) s.step();
  const double slope = o.density * 9.81 + beta * (0.25 / eps) / eps;  // u = U / eps
  double err = 0.0;
  for (const Vec3& g : s.pressure_gradient()) err = std::max(err, std::abs(g.z + slope));
  EXPECT_LT(global_max(err), 1e-8 * slope);
}

}  // namespace
