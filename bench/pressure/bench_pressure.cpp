// Pressure-solver benchmark: a sequence of solves with slowly changing
// coefficients (a fluidised bed whose voidage drifts by 1% of a wavelength
// per step), warm-started from the previous solution as the PISO loop does.
// Prints one row per (cells, hierarchy policy). Never passes or fails on time.
//
// Usage: bench_pressure [--cells 1000,10000,100000,1000000] [--solves 10]
//                       [--tol 1e-8] [--smoother symmetric-gauss-seidel]
#include <mpi.h>

#include <Kokkos_Core.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <sstream>
#include <string>
#include <vector>

#include <sqdem/gas/pressure_solver.hpp>
#include <sqdem/gas/structured_grid.hpp>

namespace {

using namespace sqdem;
using namespace sqdem::gas;

constexpr double kPi = 3.14159265358979323846;

struct Row {
  long long cells = 0;
  int ranks = 0;
  std::string policy;
  double update = 0.0;       // mean set_cell_coefficients (import + in-place value refresh), solves 2..S
  double first_setup = 0.0;  // setup of the first solve (hierarchy built from nothing)
  double setup = 0.0;        // mean setup per solve over solves 2..S
  double solve = 0.0;        // mean Krylov time per solve over solves 2..S
  double iterations = 0.0;   // mean over solves 2..S
  int max_iterations = 0;
  int rebuilds = 0;  // full setups after the first
  double worst_residual = 0.0;
  double us_per_cell = 0.0;      // (setup + solve) wall time per solve per cell, solves 2..S
  double cpu_us_per_cell = 0.0;  // the same in rank-0 CPU time (less sensitive to a loaded machine)
};

Row run(long long target_cells, int solves, double tol, const std::string& smoother, HierarchyReuse policy) {
  const int n = static_cast<int>(std::lround(std::cbrt(static_cast<double>(target_cells))));
  StructuredGrid grid({0, 0, 0}, {0.25, 0.25, 0.25}, n, n, n, MPI_COMM_WORLD);
  BoundaryConditions bcs;
  bcs.fill(BoundaryCondition::neumann());
  bcs[static_cast<int>(BoxFace::z_minus)] = BoundaryCondition::neumann(0.2);   // inflow
  bcs[static_cast<int>(BoxFace::z_plus)] = BoundaryCondition::dirichlet(0.0);  // outlet
  PressureSolverOptions opt;
  opt.relative_tolerance = tol;
  opt.smoother = smoother;
  opt.reuse = policy;
  PressureSolver solver(grid, bcs, opt);

  const std::size_t nloc = static_cast<std::size_t>(grid.num_owned_cells());
  std::vector<double> k(nloc), f(nloc), p(nloc, 0.0);
  for (std::size_t l = 0; l < nloc; ++l) {
    const Vec3 x = grid.cell_centre(grid.cell_of_local(static_cast<std::int64_t>(l)));
    f[l] = std::sin(8 * kPi * x.x) * std::cos(4 * kPi * x.z);  // momentum-divergence-like source
  }
  Row row;
  row.cells = grid.num_global_cells();
  row.ranks = grid.num_ranks();
  row.policy = to_string(policy);
  for (int s = 0; s < solves; ++s) {
    const double t = 0.01 * s;
    for (std::size_t l = 0; l < nloc; ++l) {
      const Vec3 x = grid.cell_centre(grid.cell_of_local(static_cast<std::int64_t>(l))) / 0.25;
      k[l] = 0.7 + 0.3 * std::sin(2 * kPi * (x.x - t)) * std::cos(kPi * (x.z + t)) * std::cos(2 * kPi * x.y);
    }
    const auto u0 = std::chrono::steady_clock::now();
    solver.set_cell_coefficients(k);
    const double update = std::chrono::duration<double>(std::chrono::steady_clock::now() - u0).count();
    const std::clock_t c0 = std::clock();
    const SolveStats st = solver.solve(f, p);
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    row.worst_residual = std::max(row.worst_residual, st.relative_residual);
    if (s == 0) {
      row.first_setup = st.setup_seconds;
      continue;
    }
    row.cpu_us_per_cell += cpu;
    row.update += update;
    row.setup += st.setup_seconds;
    row.solve += st.solve_seconds;
    row.iterations += st.iterations;
    row.max_iterations = std::max(row.max_iterations, st.iterations);
    row.rebuilds += st.hierarchy_rebuilt ? 1 : 0;
  }
  const int m = std::max(1, solves - 1);
  row.setup /= m;
  row.update /= m;
  row.solve /= m;
  row.iterations /= m;
  row.us_per_cell = 1e6 * (row.setup + row.solve) / static_cast<double>(row.cells);
  row.cpu_us_per_cell = 1e6 * row.cpu_us_per_cell / m / static_cast<double>(row.cells);
  return row;
}

std::vector<long long> parse_list(const std::string& s) {
  std::vector<long long> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::atoll(item.c_str()));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  Kokkos::initialize(argc, argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  {
    std::vector<long long> sizes = {1000, 10000, 100000, 1000000};
    int solves = 10;
    double tol = 1e-8;
    std::string smoother = PressureSolverOptions{}.smoother;
    for (int a = 1; a < argc; ++a) {
      const std::string arg = argv[a];
      const bool has_value = a + 1 < argc;
      if (arg == "--cells" && has_value)
        sizes = parse_list(argv[++a]);
      else if (arg == "--solves" && has_value)
        solves = std::atoi(argv[++a]);
      else if (arg == "--tol" && has_value)
        tol = std::atof(argv[++a]);
      else if (arg == "--smoother" && has_value)
        smoother = argv[++a];
    }
    // Markdown table: readable in a terminal and pasted as is into RESULTS.md.
    if (rank == 0) {
      std::printf(
          "CG + MueLu SA (smoother %s, coarse relaxation), relative tolerance %.0e, %d solves per row; "
          "columns after 'first setup' are means over solves 2..%d\n\n",
          smoother.c_str(), tol, solves, solves);
      std::printf(
          "| cells | ranks | hierarchy | first setup s | setup s | solve s | its (max) | rebuilds | "
          "max resid | us/cell/solve | cpu us/cell/solve | k update s "
          "|\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    }
    for (long long cells : sizes) {
      for (HierarchyReuse policy : {HierarchyReuse::rebuild_on_change, HierarchyReuse::reuse_adaptive,
                                    HierarchyReuse::refresh_adaptive}) {
        const Row r = run(cells, solves, tol, smoother, policy);
        if (rank == 0) {
          std::printf(
              "| %lld | %d | %s | %.4f | %.4f | %.4f | %.1f (%d) | %d | %.1e | %.3f | %.3f | %.4f |\n",
              r.cells, r.ranks, r.policy.c_str(), r.first_setup, r.setup, r.solve, r.iterations,
              r.max_iterations, r.rebuilds, r.worst_residual, r.us_per_cell, r.cpu_us_per_cell, r.update);
          std::fflush(stdout);
        }
      }
    }
  }
  Kokkos::finalize();
  MPI_Finalize();
  return 0;
}
