// Gas step on the grids of fluidized beds (10^3-10^5 cells) with a frozen,
// realistic bed: packed voidage 0.4 below the bed height, a bubble of voidage
// 0.9 (3 cells in radius) rising 0.2 cells per step through it, freeboard 1;
// Ergun's drag coefficient beta(eps) for the bed's particles at the inlet's
// superficial velocity (beta = 150 (1-e)^2 mu / (e d^2) + 1.75 (1-e) rho U / (e d),
// ~1.7e3 kg/(m^3 s) in the packed paper bed: the coupling's order);
// superficial inlet at z-, outlet at z+. CN + central, 2 correctors, the
// defaults of GasOptions otherwise (the pressure preconditioner included).
// After a warm-up (20 steps, 5 on grids > 5e4 cells), W windows of S steps: per window us per cell per PISO
// step and its split; the table gives the median over the windows and [min, max]. Builds against the library
// before the split timers (without the split). Usage: bench_gas_beds [windows=5] [steps=20] [max_cells=2e5]
#include <mpi.h>
#include <time.h>

#include <Kokkos_Core.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include <sqdem/gas/gas_solver.hpp>

#if __has_include(<sqdem/gas/banded_cholesky.hpp>)
#define BENCH_HAS_SPLIT 1
#else
#define BENCH_HAS_SPLIT 0
#endif

using namespace sqdem;
using namespace sqdem::gas;

namespace {

struct Bed {
  const char* name;
  int nx, ny, nz;
  double lx, ly, lz;
  bool periodic_x, periodic_y;
  double bed_height, d, u_in, dt;
};

// CPU time of this thread: the machine is shared, and a descheduled rank's
// wall time says nothing about the solver.
double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void run_bed(const Bed& b, int windows, int steps, int warm, int rank) {
  StructuredGrid grid({0.0, 0.0, 0.0}, {b.lx, b.ly, b.lz}, b.nx, b.ny, b.nz, MPI_COMM_WORLD);
  GasOptions o;
  o.density = 1.205;
  o.viscosity = 1.8e-5;
  o.dt = b.dt;
  if (b.periodic_x) o.boundaries[0] = o.boundaries[1] = GasBoundary::periodic();
  if (b.periodic_y) o.boundaries[2] = o.boundaries[3] = GasBoundary::periodic();
  o.boundaries[4] = GasBoundary::superficial_inlet(InletSchedule{{0.0}, {Vec3{0.0, 0.0, b.u_in}}});
  o.boundaries[5] = GasBoundary::outlet(0.0);
  GasSolver s(grid, o);
  const std::size_t nc = static_cast<std::size_t>(grid.num_owned_cells());
  const double hz = grid.spacing(2), hx = grid.spacing(0);
  auto fields = [&](int step, std::vector<double>& eps, std::vector<double>& beta) {
    eps.resize(nc), beta.resize(nc);
    // Bubble centre: x mid-width, rising from 0.2 H at 0.2 cells per step, wrapping within the bed.
    const double span = 0.8 * b.bed_height;
    const double zc = 0.2 * b.bed_height + std::fmod(0.2 * hz * step, span);
    const double r = 3.0 * std::max(hx, hz);
    for (std::size_t l = 0; l < nc; ++l) {
      const Vec3 x = grid.cell_centre(grid.cell_of_local(static_cast<std::int64_t>(l)));
      double e = x.z < b.bed_height ? 0.4 : 1.0;
      const double dx = x.x - 0.5 * b.lx, dz = x.z - zc;
      if (dx * dx + dz * dz < r * r) e = 0.9;
      eps[l] = e;
      beta[l] = e < 1.0 ? 150.0 * (1 - e) * (1 - e) * o.viscosity / (e * b.d * b.d) +
                              1.75 * (1 - e) * o.density * b.u_in / (e * b.d)
                        : 0.0;
    }
  };
  std::vector<double> eps, beta;
  fields(0, eps, beta);
  s.reset_voidage(eps);
  s.set_drag_coefficient(beta);
  std::vector<double> us_step, us_cpu, its_solve, sweeps, mass_rhs, mass_flux;
#if BENCH_HAS_SPLIT
  std::vector<double> part[8];
#endif
  const double cells = static_cast<double>(grid.num_global_cells());
  const double flux_scale = b.u_in / hz;  // inlet volume flux per cell volume [1/s]
  int k = 0;
  for (int w = -1; w < windows; ++w) {
    const int n = w < 0 ? warm : steps;
    double wall = 0.0, cpu = 0.0, its = 0.0, solves = 0.0, sw = 0.0;
#if BENCH_HAS_SPLIT
    double p[8] = {};
#endif
    for (int q = 0; q < n; ++q, ++k) {
      fields(k + 1, eps, beta);
      s.set_voidage(eps);
      s.set_drag_coefficient(beta);
      MPI_Barrier(MPI_COMM_WORLD);
      const double t0 = MPI_Wtime(), c0 = cpu_seconds();
      GasStepStats st;
      try {
        st = s.step();
      } catch (const std::exception& e) {  // a failed pressure solve: on every rank (global residual)
        if (rank == 0) {
          std::printf("| %s | %d x %d x %d | %.0f | %d | failed at step %d: %s |\n", b.name, b.nx, b.ny, b.nz,
                      cells, grid.num_ranks(), k + 1, e.what());
          std::fflush(stdout);
        }
        return;
      }
      wall += MPI_Wtime() - t0;
      cpu += cpu_seconds() - c0;
      its += st.pressure_iterations, solves += st.pressure_solves, sw += st.momentum_sweeps;
      if (w >= 0) {
        mass_rhs.push_back(st.mass_rhs_norm2 > 0 ? st.mass_residual_norm2 / st.mass_rhs_norm2 : 0.0);
        mass_flux.push_back(st.mass_residual_norm2 / std::sqrt(cells) / flux_scale);
      }
#if BENCH_HAS_SPLIT
      const GasStepTimes& t = st.times;
      const double v[8] = {t.momentum_predictor_s,
                           st.solves.size() > 0 ? st.solves[0].setup_s + st.solves[0].iterate_s : 0.0,
                           st.solves.size() > 1 ? st.solves[1].setup_s + st.solves[1].iterate_s : 0.0,
                           t.pressure_assembly_s,
                           t.corrector_update_s,
                           t.explicit_terms_s,
                           t.ghost_fill_s,
                           t.bookkeeping_s};
      for (int i = 0; i < 8; ++i) p[i] += v[i];
#endif
    }
    if (w < 0) continue;
    MPI_Allreduce(MPI_IN_PLACE, &wall, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    MPI_Allreduce(MPI_IN_PLACE, &cpu, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    us_step.push_back(1e6 * wall / n / cells);
    us_cpu.push_back(1e6 * cpu / n / cells);
    its_solve.push_back(its / solves);
    sweeps.push_back(sw / n);
#if BENCH_HAS_SPLIT
    for (int i = 0; i < 8; ++i) part[i].push_back(1e6 * p[i] / n / cells);
#endif
  }
  if (rank != 0) return;
  const double mr = *std::max_element(mass_rhs.begin(), mass_rhs.end());
  const double mf = *std::max_element(mass_flux.begin(), mass_flux.end());
  std::printf("| %s | %d x %d x %d | %.0f | %d | %.2f [%.2f, %.2f] | %.2f | %.1f | %.1f | %.1e | %.1e |",
              b.name, b.nx, b.ny, b.nz, cells, grid.num_ranks(), median(us_cpu),
              *std::min_element(us_cpu.begin(), us_cpu.end()),
              *std::max_element(us_cpu.begin(), us_cpu.end()), median(us_step), median(its_solve),
              median(sweeps), mr, mf);
#if BENCH_HAS_SPLIT
  for (auto& v : part) std::printf(" %.3f |", median(v));
#else
  for (int i = 0; i < 8; ++i) std::printf(" - |");
#endif
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  Kokkos::initialize(argc, argv);
  {
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    const int windows = argc > 1 ? std::atoi(argv[1]) : 5;
    const int steps = argc > 2 ? std::atoi(argv[2]) : 20;
    const double max_cells = argc > 3 ? std::atof(argv[3]) : 2e5;
    // name, cells, box, periodic x/y, bed height, d, U, dt
    const Bed beds[] = {
        {"paper-bed slice", 4, 2, 84, 0.048, 0.024, 1.008, true, true, 0.1, 0.004, 1.95, 2e-4},
        {"quarter-width slice", 5, 2, 84, 0.060, 0.024, 1.008, false, true, 0.3, 0.004, 1.95, 2e-4},
        {"paper bed, full width", 21, 2, 84, 0.252, 0.024, 1.008, false, true, 0.3, 0.004, 1.95, 2e-4},
        {"pseudo-2D bed", 30, 2, 180, 0.09, 0.008, 0.54, false, false, 0.08, 0.001545, 0.9, 1e-4},
        {"3D square bed", 40, 40, 63, 0.48, 0.48, 0.756, false, false, 0.3, 0.004, 1.95, 2e-4},
    };
    for (const Bed& b : beds) {
      if (static_cast<double>(b.nx) * b.ny * b.nz > max_cells) continue;
      const bool big = static_cast<double>(b.nx) * b.ny * b.nz > 5e4;
      run_bed(b, windows, big ? std::max(2, steps / 5) : steps, big ? 5 : 20, rank);
    }
  }
  Kokkos::finalize();
  MPI_Finalize();
  return 0;
}
