#pragma once
// Pressure equation of the gas phase: the 7-point finite-volume discretisation
// of
//        -div(k grad p) = f     on the box of a StructuredGrid,
// assembled into a distributed sparse matrix whose graph is built ONCE; later
// coefficient updates only refresh the values in place. Solved by a Krylov
// method (CG or GMRES) with an algebraic-multigrid preconditioner whose
// hierarchy is reused while the coefficients change slowly.
//
// Discretisation (rows divided by the cell volume, so the matrix is symmetric
// and f is a source density):
//   interior face between cells P and N along axis d:  k_f (p_P - p_N) / h_d^2,
//     k_f = harmonic mean 2 k_P k_N / (k_P + k_N) of the cell values (or a
//     face value given directly);
//   Dirichlet face (p = g on the face, half a cell from the centre):
//     2 k_b (p_P - g) / h_d^2, k_b = k_P (or the given face value);
//   Neumann face with prescribed q = k dp/dn (n the OUTWARD normal, q = 0 is
//     "no flux"): moves -q / h_d to the left, i.e. adds q / h_d to f.
// Second order in the max norm for smooth k and p.
//
// Singular problems (no Dirichlet face: all faces Neumann or periodic). The
// constant is the null space. The solver removes the mean of the assembled
// right-hand side (the part no solution can satisfy; reported in
// SolveStats::removed_rhs_mean) and returns the solution with ZERO MEAN over
// the cells: the additive constant is fixed by mean(p) = 0.
//
// Arrays are std::vector<double> or Kokkos host views over the OWNED cells in
// local-index order (StructuredGrid::local_index), num_owned_cells() long.
//
// Thread/rank safety: every method is collective over the grid's communicator.
#include <Kokkos_Core.hpp>

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <sqdem/gas/structured_grid.hpp>

namespace sqdem::gas {

enum class BoundaryType { dirichlet, neumann, periodic };

struct BoundaryCondition {
  BoundaryType type = BoundaryType::neumann;
  // Dirichlet: the pressure on the face [Pa]. Neumann: q = k dp/dn with n the
  // outward normal (zero = no flux). Unused for periodic.
  double value = 0.0;

  static BoundaryCondition dirichlet(double p) { return {BoundaryType::dirichlet, p}; }
  static BoundaryCondition neumann(double q = 0.0) { return {BoundaryType::neumann, q}; }
  static BoundaryCondition periodic() { return {BoundaryType::periodic, 0.0}; }
};

// One condition per box face, indexed by static_cast<int>(BoxFace). Periodic
// must be set on both faces of a direction. Default: zero-flux Neumann.
using BoundaryConditions = std::array<BoundaryCondition, kNumBoxFaces>;

enum class KrylovMethod { cg, gmres };
enum class PreconditionerType {
  muelu,
  none,
  // The whole matrix factored by a band Cholesky (bandwidth nx ny in the
  // i-fastest cell order), gathered and factored on every rank, inside a CG
  // of this class's own (no Belos/Tpetra objects per solve): the exact
  // inverse of the matrix at the last factorisation, on any rank count. Why:
  // on the small grids of beds (10^3-10^4 cells, a few cells across) MueLu
  // had one or two levels (coarse_max_size) and CG needed 30-75 iterations,
  // and the fixed costs of Belos/Tpetra/MueLu (~1 ms per solve, ~0.1 ms per
  // iteration on 672 cells) exceeded the arithmetic. The factor follows the
  // hierarchy reuse rules below. Needs method cg and a Dirichlet face; the
  // solve is not parallel (every rank solves the whole grid), so it is for
  // small grids.
  banded_cholesky,
  // banded-cholesky where it applies and is cheap (cg, a Dirichlet face,
  // nx ny <= kAutomaticMaxBandwidth and cells x nx ny <= kAutomaticMaxBand),
  // else muelu.
  automatic,
};
// Limits of `automatic`: the band solve costs ~4 nx ny flops per cell (at
// 128 about a MueLu V-cycle's order), the factor cells x nx ny doubles.
constexpr int kAutomaticMaxBandwidth = 128;
constexpr double kAutomaticMaxBand = 4e6;
enum class HierarchyReuse {
  // Rebuild the multigrid hierarchy before every solve that follows a
  // coefficient change (robust, costs a full setup per solve).
  rebuild_on_change,
  // Keep the whole hierarchy (aggregates, transfer operators, coarse
  // matrices, smoothers) while the coefficients change; only the fine-level
  // matrix used by the Krylov method (and read by the Gauss-Seidel smoother)
  // is current. No setup cost per step; the default, because with the SGS
  // smoother its iteration count stayed within 1 of a fresh hierarchy for a
  // slowly drifting voidage (bench/pressure/RESULTS.md), and a large jump is
  // caught by the rebuild rules below.
  reuse_adaptive,
  // Keep the aggregates and transfer operators; after a coefficient change
  // recompute only the coarse matrices and smoothers (MueLu "reuse: type" =
  // "RP", a fraction of a full setup).
  refresh_adaptive,
};
// For both adaptive policies the hierarchy is rebuilt from scratch when a
// solve needs more than max(rebuild_iteration_factor * n0, n0 + 2)
// iterations, n0 being the count of the first solve after the last rebuild
// (the rebuild happens at the NEXT solve), after request_rebuild(), and
// immediately (with a fresh start of the same solve) when a solve with a
// reused hierarchy fails to converge.

struct PressureSolverOptions {
  // Krylov method. CG needs the symmetric operator this class assembles; GMRES
  // is the fallback if a caller ever modifies it to something non-symmetric.
  KrylovMethod method = KrylovMethod::cg;
  // Stop when ||b - A x||_2 <= relative_tolerance * ||b||_2 (true residual).
  double relative_tolerance = 1e-8;
  // Iteration cap; reaching it without convergence throws SolverError.
  int max_iterations = 500;
  // GMRES restart length (Krylov vectors kept); unused by CG.
  int gmres_restart = 50;
  PreconditionerType preconditioner = PreconditionerType::automatic;
  // Coarsest-level solver (MueLu "coarse: type"): "relaxation" (4 symmetric
  // Gauss-Seidel sweeps; default), "chebyshev" (degree 4) or "klu2" (direct).
  // Why relaxation: MueLu's out-of-the-box direct coarse solve stalled CG
  // (500 iterations) on 2 ranks on this machine's Trilinos 13.2, relaxation
  // converges on 1 and 2 ranks (tests/verification/pressure), and it stays
  // well defined on the singular coarse matrix of all-Neumann/periodic cases.
  std::string coarse_solver = "relaxation";
  // Smoother on every level but the coarsest: "symmetric-gauss-seidel" (one
  // forward + backward sweep, Gauss-Seidel inside a rank and Jacobi between
  // ranks; default), "chebyshev" (degree 2, independent of the rank count)
  // or "jacobi" (2 damped sweeps). Why SGS: with a reused hierarchy it keeps
  // its iteration count (it reads the current matrix), whereas Chebyshev's
  // stale eigenvalue bound drove CG from 12 to 76 iterations at 1e6 cells
  // (bench/pressure/RESULTS.md).
  std::string smoother = "symmetric-gauss-seidel";
  // Stop coarsening below this many rows (MueLu "coarse: max size").
  int coarse_max_size = 1000;
  HierarchyReuse reuse = HierarchyReuse::reuse_adaptive;
  // See HierarchyReuse; must be >= 1.
  double rebuild_iteration_factor = 1.5;
  // 0: silent; 1: one line per solve on rank 0; 2: also MueLu/Belos summaries.
  int verbosity = 0;

  // Problems with these options, one sentence each; empty when valid.
  std::vector<std::string> validate() const;
};

std::string to_string(KrylovMethod m);
std::string to_string(PreconditionerType p);
std::string to_string(HierarchyReuse r);

struct SolveStats {
  int iterations = 0;              // Krylov iterations of this solve
  double relative_residual = 0.0;  // true ||b - A x|| / ||b|| after the solve
  bool converged = false;
  double setup_seconds = 0.0;        // preconditioner (re)build in this call
  double solve_seconds = 0.0;        // Krylov iterations
  bool hierarchy_rebuilt = false;    // full MueLu setup in this call
  bool hierarchy_refreshed = false;  // numeric refresh only (refresh_adaptive)
  double removed_rhs_mean = 0.0;     // singular problems only: mean of b removed
};

// A solve that did not reach the tolerance. Carries the numbers.
class SolverError : public std::runtime_error {
 public:
  SolverError(const std::string& what, int iterations, double relative_residual)
      : std::runtime_error(what), iterations_(iterations), relative_residual_(relative_residual) {}
  int iterations() const { return iterations_; }
  double relative_residual() const { return relative_residual_; }

 private:
  int iterations_;
  double relative_residual_;
};

// Face coefficients given directly, for OWNED cells in local order.
// lower[d][l] is k on the low-side face (normal to axis d) of cell l. The
// value on an interior face is always read from the cell on its HIGH side;
// upper[d][l] is read only where cell l touches the box's upper face in a
// non-periodic direction d (elsewhere it may hold anything).
struct FaceCoefficients {
  std::array<std::vector<double>, 3> lower;
  std::array<std::vector<double>, 3> upper;
};

class PressureSolver {
 public:
  using HostView = Kokkos::View<double*, Kokkos::HostSpace>;
  using ConstHostView = Kokkos::View<const double*, Kokkos::HostSpace>;

  // Builds the graph and a matrix with k = 1. Throws std::invalid_argument
  // for invalid options or inconsistent boundary conditions.
  PressureSolver(const StructuredGrid& grid, const BoundaryConditions& bcs,
                 const PressureSolverOptions& options = {});
  ~PressureSolver();
  PressureSolver(const PressureSolver&) = delete;
  PressureSolver& operator=(const PressureSolver&) = delete;

  // Cell coefficient k > 0 of the owned cells; face values are harmonic
  // means (off-rank neighbours fetched by an import). Refreshes the matrix
  // values only. Throws std::invalid_argument for k <= 0 or non-finite.
  void set_cell_coefficients(ConstHostView k);
  void set_cell_coefficients(const std::vector<double>& k);
  // Face coefficients directly (see FaceCoefficients); same checks.
  void set_face_coefficients(const FaceCoefficients& faces);

  // Changes the value (not the type) of one face's condition; affects the
  // right-hand side only.
  void set_boundary_value(BoxFace face, double value);

  // Rebuild the multigrid hierarchy at the next solve.
  void request_rebuild();

  // What decides how later solves reuse the multigrid hierarchy: whether
  // one exists, a pending rebuild, the baseline iteration count and the
  // face coefficients it was built (and last refreshed) from. A checkpoint
  // keeps it; restore_reuse_state() sets up the same hierarchy again, so a
  // restarted run solves with the same preconditioner and continues bit for
  // bit (the setup is deterministic for the same matrix). Throws
  // std::runtime_error when the sizes do not fit this grid.
  std::vector<double> reuse_state() const;
  void restore_reuse_state(const std::vector<double>& state);

  // Solves for the owned cells. `solution` is read as the initial guess and
  // overwritten with the result. Throws SolverError when the tolerance is not
  // reached within max_iterations. The std::vector overload resizes
  // `solution` to num_owned_cells() (new entries start from 0).
  SolveStats solve(ConstHostView rhs, HostView solution);
  SolveStats solve(const std::vector<double>& rhs, std::vector<double>& solution);

  // y = A x for owned cells with the current coefficients, homogeneous
  // boundary data (for checks and the gas solver's residuals).
  void apply(ConstHostView x, HostView y) const;

  bool is_singular() const;
  const StructuredGrid& grid() const;
  const PressureSolverOptions& options() const;
  const BoundaryConditions& boundary_conditions() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sqdem::gas
