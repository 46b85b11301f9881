// Gas solver benchmark. Part 1: time per PISO step, momentum sweeps and
// pressure iterations per step, microseconds per cell per step and per
// pressure solve, for a bed-like case (inlet at z-, outlet at z+, walls,
// a voidage field drifting every step) from 1e3 to 1e6 cells, with the
// pressure hierarchy reused or rebuilt. Part 2: run time against error for
// the Taylor-Green vortex over grid sizes and time steps.
// Usage: bench_gas [max_cells] [steps] (defaults 1e6, 4; 1e6 runs 2 steps).
#include <mpi.h>

#include <Kokkos_Core.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <sqdem/gas/gas_solver.hpp>

using namespace sqdem;
using namespace sqdem::gas;

namespace {

double eps_at(const Vec3& x, double t) {
  return 0.6 + 0.3 * std::sin(6.0 * x.x + t) * std::cos(4.0 * x.z - t) * std::cos(3.0 * x.y);
}

void bed_row(int n, int steps, HierarchyReuse reuse, int rank) {
  StructuredGrid grid({0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, n, n, n, MPI_COMM_WORLD);
  GasOptions o;
  o.boundaries[4] = GasBoundary::velocity_inlet(Vec3{0.0, 0.0, 0.5});
  o.boundaries[5] = GasBoundary::outlet(0.0);
  o.dt = 0.5 * (1.0 / n) / 1.0;  // CFL ~0.5 for the ~1 m/s interstitial flow
  o.pressure.reuse = reuse;
  GasSolver s(grid, o);
  const std::size_t nc = static_cast<std::size_t>(grid.num_owned_cells());
  auto voidage = [&](double t) {
    std::vector<double> e(nc);
    for (std::size_t l = 0; l < nc; ++l)
      e[l] = eps_at(grid.cell_centre(grid.cell_of_local(static_cast<std::int64_t>(l))), t);
    return e;
  };
  s.reset_voidage(voidage(0.0));
  s.set_drag_coefficient(std::vector<double>(nc, 50.0));
  double step_s = 0.0, p_s = 0.0, its = 0.0, sweeps = 0.0, mass = 0.0;
  int solves = 0, rebuilds = 0;
  for (int k = 0; k <= steps; ++k) {
    s.set_voidage(voidage(0.02 * (k + 1)));
    MPI_Barrier(MPI_COMM_WORLD);
    const double t0 = MPI_Wtime();
    const GasStepStats st = s.step();
    const double dt = MPI_Wtime() - t0;
    if (k == 0) continue;  // first step: hierarchy setup, reported by the pressure bench
    step_s += dt, p_s += st.pressure_seconds, its += st.pressure_iterations, sweeps += st.momentum_sweeps;
    solves += st.pressure_solves, rebuilds += st.hierarchy_rebuilt ? 1 : 0;
    mass = std::max(mass, st.mass_residual_norm2 / st.mass_rhs_norm2);
  }
  const double cells = static_cast<double>(grid.num_global_cells());
  if (rank == 0)
    std::printf("| %.0f | %d | %s | %d | %.4f | %.1f | %.1f | %d | %.3f | %.3f | %.1e |\n", cells,
                grid.num_ranks(), to_string(reuse).c_str(), steps, step_s / steps, sweeps / steps,
                its / solves, rebuilds, 1e6 * step_s / steps / cells, 1e6 * p_s / solves / cells, mass);
}

void taylor_green_row(int n, double dt, int rank) {
  const double rho = 1.0, mu = 0.1, L = 2.0 * M_PI, t_end = 1.0;
  auto F = [&](double t) { return std::exp(-2.0 * mu / rho * t); };
  StructuredGrid grid({0.0, 0.0, 0.0}, {L, L / n, L}, n, 1, n, MPI_COMM_WORLD);
  GasOptions o;
  o.density = rho, o.viscosity = mu, o.gravity = {0.0, 0.0, 0.0};
  for (auto& b : o.boundaries) b = GasBoundary::periodic();
  o.dt = dt;
  GasSolver s(grid, o);
  s.set_velocity([&](const Vec3& x) {
    return Vec3{-std::cos(x.x) * std::sin(x.z), 0.0, std::sin(x.x) * std::cos(x.z)};
  });
  s.set_pressure([&](const Vec3& x) { return -rho / 4.0 * (std::cos(2.0 * x.x) + std::cos(2.0 * x.z)); });
  const int steps = static_cast<int>(std::lround(t_end / dt));
  const double t0 = MPI_Wtime();
  for (int k = 0; k < steps; ++k) s.step();
  const double wall = MPI_Wtime() - t0;
  double e = 0.0;
  for (const FaceSample& f : s.face_velocities(2))
    e = std::max(e, std::abs(f.value - std::sin(f.position.x) * std::cos(f.position.z) * F(s.time())));
  MPI_Allreduce(MPI_IN_PLACE, &e, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  if (rank == 0)
    std::printf("| %d | %.4f | %d | %.2f | %.3e | %.1f |\n", n, dt, steps, wall, e / F(s.time()),
                1e6 * wall / steps / (n * n));
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  Kokkos::initialize(argc, argv);
  {
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    const double max_cells = argc > 1 ? std::atof(argv[1]) : 1e6;
    const int steps = argc > 2 ? std::atoi(argv[2]) : 4;
    if (rank == 0) {
      std::printf(
          "## Bed-like case on %d rank(s): inlet 0.5 m/s at z-, outlet at z+, walls, beta = 50 kg/(m^3 s),\n"
          "voidage 0.6 +- 0.3 drifting every step; CN + central, 2 correctors; means over steps 2..S+1\n\n",
          size);
      std::printf(
          "| cells | ranks | hierarchy | steps | s/step | momentum sweeps | its/solve | rebuilds | "
          "us/cell/step |"
          " us/cell/pressure solve | max mass resid/rhs |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    }
    for (int n : {10, 22, 46, 100}) {
      if (static_cast<double>(n) * n * n > max_cells * 1.001) break;
      const int st = n >= 100 ? 2 : steps;
      for (auto reuse : {HierarchyReuse::reuse_adaptive, HierarchyReuse::rebuild_on_change})
        bed_row(n, st, reuse, rank);
    }
    if (rank == 0)
      std::printf(
          "\n## Taylor-Green vortex (2D x-z, nu = 0.1, t = 1): run time against error\n\n"
          "| n | dt | steps | wall s | max error / F | us/cell/step |\n|---|---|---|---|---|---|\n");
    for (int n : {16, 32, 64})
      for (double dt : {0.2, 0.1, 0.05, 0.025}) taylor_green_row(n, dt, rank);
  }
  Kokkos::finalize();
  MPI_Finalize();
  return 0;
}
