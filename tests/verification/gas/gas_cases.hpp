#pragma once
// Shared set-ups of the gas-solver verification tests.
#include <mpi.h>

#include <cmath>
#include <vector>

#include <sqdem/gas/gas_solver.hpp>

namespace gas_cases {

using sqdem::Vec3;
using namespace sqdem::gas;

// Reports are printed by rank 0 only.
inline bool root() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r == 0;
}
inline double global_max(double v) {
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return v;
}
inline double global_sum(double v) {
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return v;
}

// Taylor-Green vortex in the x-z plane of the periodic box [0, 2 pi]^2 (one
// periodic cell in y): u = -cos x sin z F, w = sin x cos z F,
// p = -rho/4 (cos 2x + cos 2z) F^2, F = exp(-2 nu t) -- an exact solution of
// the incompressible Navier-Stokes equations (eps = 1, no body force).
struct TaylorGreen {
  double rho = 1.0, mu = 0.1;
  double F(double t) const { return std::exp(-2.0 * mu / rho * t); }
  Vec3 u(const Vec3& x, double t) const {
    return {-std::cos(x.x) * std::sin(x.z) * F(t), 0.0, std::sin(x.x) * std::cos(x.z) * F(t)};
  }
  double p(const Vec3& x, double t) const {
    return -rho / 4.0 * (std::cos(2.0 * x.x) + std::cos(2.0 * x.z)) * F(t) * F(t);
  }
};

struct TaylorGreenResult {
  double error = 0.0;  // max over faces of |u - u_exact| / F(t_end)
  int steps = 0;
  double seconds = 0.0;
  double max_mass_residual = 0.0;
};

inline GasOptions taylor_green_options(const TaylorGreen& tg, double dt, ConvectionScheme scheme) {
  GasOptions o;
  o.density = tg.rho;
  o.viscosity = tg.mu;
  o.gravity = {0.0, 0.0, 0.0};
  for (auto& b : o.boundaries) b = GasBoundary::periodic();
  o.dt = dt;
  o.convection = scheme;
  o.momentum_tolerance = 1e-12;
  o.pressure.relative_tolerance = 1e-10;
  return o;
}

inline TaylorGreenResult run_taylor_green(int n, double dt, double t_end,
                                          ConvectionScheme scheme = ConvectionScheme::central,
                                          int correctors = 2) {
  const TaylorGreen tg;
  const double L = 2.0 * M_PI;
  StructuredGrid grid({0.0, 0.0, 0.0}, {L, L / n, L}, n, 1, n, MPI_COMM_WORLD);
  GasOptions o = taylor_green_options(tg, dt, scheme);
  o.n_correctors = correctors;
  GasSolver s(grid, o);
  s.set_velocity([&](const Vec3& x) { return tg.u(x, 0.0); });
  s.set_pressure([&](const Vec3& x) { return tg.p(x, 0.0); });
  TaylorGreenResult r;
  const double t0 = MPI_Wtime();
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < steps; ++k) {
    const GasStepStats st = s.step();
    r.max_mass_residual = std::max(r.max_mass_residual, st.mass_residual);
  }
  r.seconds = MPI_Wtime() - t0;
  r.steps = steps;
  double e = 0.0;
  for (int d : {0, 2})
    for (const FaceSample& f : s.face_velocities(d))
      e = std::max(e, std::abs(f.value - tg.u(f.position, s.time())[d]));
  r.error = global_max(e) / tg.F(s.time());
  return r;
}

}  // namespace gas_cases
