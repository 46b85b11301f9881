// Behaviour of the pressure solver beyond the discretisation order:
// decomposition, exact solutions the scheme must reproduce, rank invariance,
// failure reporting, hierarchy reuse and option validation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "manufactured.hpp"

namespace sqdem::test {
namespace {

using gas::BoundaryCondition;
using gas::BoxFace;
using gas::PressureSolver;
using gas::PressureSolverOptions;
using gas::StructuredGrid;

const Vec3 kOrigin{0.0, 0.0, -0.5};
const Vec3 kLengths{1.0, 0.5, 2.0};

gas::BoundaryConditions all(BoundaryCondition bc) {
  gas::BoundaryConditions b;
  b.fill(bc);
  return b;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b, MPI_Comm comm) {
  double e = 0.0;
  for (std::size_t l = 0; l < a.size(); ++l) e = std::max(e, std::abs(a[l] - b[l]));
  return global_max(e, comm);
}

// Smooth voidage-like field in [0.4, 1] varying in all directions.
double voidage(const Vec3& x) {
  return 0.7 + 0.3 * std::sin(2 * kPi * x.x + 0.3) * std::cos(kPi * x.y / kLengths.y) * std::cos(kPi * x.z);
}

TEST(StructuredGrid, SlabDecompositionAndIndexMaps) {
  StructuredGrid grid(kOrigin, kLengths, 5, 3, 7, MPI_COMM_WORLD);
  const int P = grid.num_ranks();
  // Balanced contiguous slabs: sizes differ by at most one plane, none empty, all planes covered.
  int owned_planes_sum = 0;
  for (int r = 0; r < P; ++r) {
    const int size = grid.k_begin_of(r + 1) - grid.k_begin_of(r);
    EXPECT_GE(size, 1);
    EXPECT_LE(size, 7 / P + 1);
    EXPECT_GE(size, 7 / P);
    owned_planes_sum += size;
    for (int k = grid.k_begin_of(r); k < grid.k_begin_of(r + 1); ++k) EXPECT_EQ(grid.owner_of_plane(k), r);
  }
  EXPECT_EQ(owned_planes_sum, 7);
  EXPECT_EQ(grid.k_begin_of(0), 0);
  EXPECT_EQ(grid.k_begin_of(P), 7);
  const double owned = global_sum(static_cast<double>(grid.num_owned_cells()), grid.comm());
  EXPECT_EQ(owned, 5.0 * 3.0 * 7.0);
  // Lexicographic index, i fastest; local <-> global round trip.
  EXPECT_EQ(grid.global_index({1, 2, 3}), 1 + 5 * (2 + 3 * 3));
  for (std::int64_t l = 0; l < grid.num_owned_cells(); ++l) {
    const gas::CellIndex c = grid.cell_of_local(l);
    EXPECT_TRUE(grid.is_owned(c));
    EXPECT_EQ(grid.local_index(c), l);
    EXPECT_EQ(grid.cell_of_global(grid.global_index(c)), c);
  }
  // Geometry: spacing per direction, cell centres half a cell in.
  EXPECT_DOUBLE_EQ(grid.spacing(2), 2.0 / 7.0);
  EXPECT_DOUBLE_EQ(grid.cell_centre({0, 0, 0}).z, -0.5 + 1.0 / 7.0);
  // Neighbours: interior, wall (none), periodic wrap.
  EXPECT_EQ(*grid.neighbour({2, 1, 3}, BoxFace::y_plus, false), (gas::CellIndex{2, 2, 3}));
  EXPECT_FALSE(grid.neighbour({4, 1, 3}, BoxFace::x_plus, false).has_value());
  EXPECT_EQ(*grid.neighbour({4, 1, 3}, BoxFace::x_plus, true), (gas::CellIndex{0, 1, 3}));
  EXPECT_EQ(*grid.neighbour({4, 1, 0}, BoxFace::z_minus, true), (gas::CellIndex{4, 1, 6}));
  EXPECT_TRUE(grid.on_boundary({4, 1, 0}, BoxFace::z_minus));
  // A rank without a k-plane is an error.
  if (P > 1) {
    EXPECT_THROW(StructuredGrid(kOrigin, kLengths, 4, 4, P - 1, MPI_COMM_WORLD), std::invalid_argument);
  }
  EXPECT_THROW(StructuredGrid(kOrigin, kLengths, 0, 4, 4, MPI_COMM_SELF), std::invalid_argument);
}

// Layered bed: piecewise-constant k per z-plane, p = 1 at the bottom, 0 at the
// top, no flux through the walls, f = 0. Resistances in series (Darcy's law
// in 1D) give the exact cell-centre pressures: the flux q = 1 / R_total with
// R_total = sum_k h / k_k, and p at centre k is 1 - q (h / (2 k_0) + sum over
// the faces below of h / k_f). The harmonic face mean is exactly the series
// resistance, so the scheme must match to solver tolerance -- across ranks,
// which exercises the import of off-rank neighbour coefficients.
void check_layered_bed(gas::PreconditionerType pc) {
  const int nz = 12;
  StructuredGrid grid(kOrigin, kLengths, 3, 2, nz, MPI_COMM_WORLD);
  auto k_of_plane = [](int k) { return 0.4 + 0.6 * ((k * 7) % 5) / 4.0; };  // in [0.4, 1], rough profile
  gas::BoundaryConditions bcs = all(BoundaryCondition::neumann());
  bcs[static_cast<int>(BoxFace::z_minus)] = BoundaryCondition::dirichlet(1.0);
  bcs[static_cast<int>(BoxFace::z_plus)] = BoundaryCondition::dirichlet(0.0);
  PressureSolverOptions opt;
  opt.relative_tolerance = 1e-12;
  opt.preconditioner = pc;
  PressureSolver solver(grid, bcs, opt);
  std::vector<double> k(static_cast<std::size_t>(grid.num_owned_cells()));
  for (std::size_t l = 0; l < k.size(); ++l)
    k[l] = k_of_plane(grid.cell_of_local(static_cast<std::int64_t>(l)).k);
  solver.set_cell_coefficients(k);
  std::vector<double> f(k.size(), 0.0), p(k.size(), 0.0);
  solver.solve(f, p);

  const double h = grid.spacing(2);
  double r_total = 0.0;
  for (int kk = 0; kk < nz; ++kk) r_total += h / k_of_plane(kk);
  std::vector<double> exact(nz);
  double r = h / (2 * k_of_plane(0));
  for (int kk = 0; kk < nz; ++kk) {
    exact[kk] = 1.0 - r / r_total;
    if (kk + 1 < nz) r += h / (2 * k_of_plane(kk)) + h / (2 * k_of_plane(kk + 1));
  }
  double e = 0.0;
  for (std::size_t l = 0; l < p.size(); ++l)
    e = std::max(e, std::abs(p[l] - exact[grid.cell_of_local(static_cast<std::int64_t>(l)).k]));
  // kappa ~ 1e2 for 12 planes, times the 1e-12 residual tolerance.
  EXPECT_LT(global_max(e, grid.comm()), 1e-9);

  // Changing only the Dirichlet values: p -> 2 p + 3 (linearity), no new matrix.
  solver.set_boundary_value(BoxFace::z_minus, 5.0);
  solver.set_boundary_value(BoxFace::z_plus, 3.0);
  solver.solve(f, p);
  e = 0.0;
  for (std::size_t l = 0; l < p.size(); ++l)
    e = std::max(e, std::abs(p[l] - (2.0 * exact[grid.cell_of_local(static_cast<std::int64_t>(l)).k] + 3.0)));
  EXPECT_LT(global_max(e, grid.comm()), 1e-9);
}
TEST(PressureSolver, LayeredBedMatchesSeriesResistance) {
  check_layered_bed(gas::PreconditionerType::muelu);
  check_layered_bed(gas::PreconditionerType::banded_cholesky);  // block Jacobi across the ranks
}

// Same problem solved on all ranks (MPI_COMM_WORLD) and by every rank alone
// (MPI_COMM_SELF): the discrete problem is identical, so the solutions agree
// to the algebraic error, bounded by kappa * tol * |p| ~ 1e3 * 1e-12.
TEST(PressureSolver, RankCountDoesNotChangeTheSolution) {
  const int n[3] = {16, 8, 24};
  const StructuredGrid world(kOrigin, kLengths, n[0], n[1], n[2], MPI_COMM_WORLD);
  const StructuredGrid self(kOrigin, kLengths, n[0], n[1], n[2], MPI_COMM_SELF);
  auto solve_on = [&](const StructuredGrid& grid, gas::SolveStats& stats) {
    gas::BoundaryConditions bcs = all(BoundaryCondition::periodic());
    bcs[static_cast<int>(BoxFace::z_minus)] = BoundaryCondition::dirichlet(1.0);
    bcs[static_cast<int>(BoxFace::z_plus)] = BoundaryCondition::neumann(-0.3);
    PressureSolverOptions opt;
    opt.relative_tolerance = 1e-12;
    PressureSolver solver(grid, bcs, opt);
    solver.set_cell_coefficients(sample(grid, voidage));
    std::vector<double> f = sample(grid, [](const Vec3& x) { return std::sin(3 * x.x) + x.z * x.z; });
    std::vector<double> p(f.size(), 0.0);
    stats = solver.solve(f, p);
    return p;
  };
  gas::SolveStats world_stats, self_stats;
  const std::vector<double> pw = solve_on(world, world_stats);
  const std::vector<double> ps = solve_on(self, self_stats);
  double e = 0.0, scale = 0.0;
  for (std::size_t l = 0; l < pw.size(); ++l) {
    const double ref =
        ps[static_cast<std::size_t>(self.local_index(world.cell_of_local(static_cast<std::int64_t>(l))))];
    e = std::max(e, std::abs(pw[l] - ref));
    scale = std::max(scale, std::abs(ref));
  }
  e = global_max(e, MPI_COMM_WORLD);
  if (is_root())
    std::printf("ranks %d: %d iterations; 1 rank: %d iterations; max |p_P - p_1| = %.2e (|p| <= %.2f)\n",
                world.num_ranks(), world_stats.iterations, self_stats.iterations, e, scale);
  EXPECT_LT(e, 1e-9 * scale);
  // Iteration counts must stay comparable (the measured trap was 9 vs 500).
  EXPECT_LE(world_stats.iterations, 1.5 * self_stats.iterations + 3);
}

// Default options on the constant-coefficient 3D Poisson problem that stalled
// CG with MueLu's default coarse solver on 2 ranks, on the unit cube with
// homogeneous Dirichlet faces and a closed-form solution (below). Smoothed-
// aggregation AMG needs a mesh-independent O(10) iterations here; 40 leaves
// room for rank-boundary aggregates but catches any stall.
TEST(PressureSolver, DefaultsConvergeOnPoisson) {
  StructuredGrid grid({0, 0, 0}, {1, 1, 1}, 32, 32, 32, MPI_COMM_WORLD);
  // p = S + 16 q with S = sin(pi x) sin(pi y) sin(pi z) and the bubble q = x(1-x) y(1-y) z(1-z): S alone
  // is an eigenvector of the discrete operator (CG would finish in one step), q is not.
  auto bubble = [](double s) { return s * (1 - s); };
  auto exact = [&](const Vec3& x) {
    return std::sin(kPi * x.x) * std::sin(kPi * x.y) * std::sin(kPi * x.z) +
           16 * bubble(x.x) * bubble(x.y) * bubble(x.z);
  };
  auto source = [&](const Vec3& x) {  // -lap p
    const double S = std::sin(kPi * x.x) * std::sin(kPi * x.y) * std::sin(kPi * x.z);
    return 3 * kPi * kPi * S +
           32 * (bubble(x.y) * bubble(x.z) + bubble(x.x) * bubble(x.z) + bubble(x.x) * bubble(x.y));
  };
  const std::vector<double> f = sample(grid, source);
  const std::vector<double> ref = sample(grid, exact);
  struct Variant {
    std::string name;
    PressureSolverOptions opt;
    int max_iterations;
  };
  std::vector<Variant> variants;
  variants.push_back({"cg+muelu (defaults)", PressureSolverOptions{}, 40});
  PressureSolverOptions gmres;
  gmres.preconditioner = gas::PreconditionerType::muelu;
  gmres.method = gas::KrylovMethod::gmres;
  variants.push_back({"gmres+muelu", gmres, 40});
  PressureSolverOptions cheb_coarse;
  cheb_coarse.preconditioner = gas::PreconditionerType::muelu;
  cheb_coarse.coarse_solver = "chebyshev";
  variants.push_back({"cg+muelu coarse chebyshev", cheb_coarse, 40});
  PressureSolverOptions cheb;
  cheb.preconditioner = gas::PreconditionerType::muelu;
  cheb.smoother = "chebyshev";
  variants.push_back({"cg+muelu smoother chebyshev", cheb, 40});
  PressureSolverOptions jacobi;
  jacobi.preconditioner = gas::PreconditionerType::muelu;
  jacobi.smoother = "jacobi";
  variants.push_back({"cg+muelu smoother jacobi", jacobi, 40});
  PressureSolverOptions muelu;
  muelu.preconditioner = gas::PreconditionerType::muelu;
  variants.push_back({"cg+muelu", muelu, 40});
  PressureSolverOptions none;
  none.preconditioner = gas::PreconditionerType::none;
  none.max_iterations = 2000;
  variants.push_back({"cg, no preconditioner", none, 2000});
  for (const Variant& v : variants) {
    PressureSolver solver(grid, all(BoundaryCondition::dirichlet(0.0)), v.opt);
    std::vector<double> p(f.size(), 0.0);
    const gas::SolveStats s = solver.solve(f, p);
    // Discretisation error of this 32^3 grid is ~ (pi h)^2 / 8 ~ 1.2e-3 (max); 2e-3 allows for the bubble
    // term (exact for the scheme in the interior) and sits far above the 1e-8 algebraic error.
    const double err = max_abs_diff(p, ref, grid.comm());
    if (is_root())
      std::printf("%-28s ranks %d: %3d iterations, residual %.2e, error %.2e\n", v.name.c_str(),
                  grid.num_ranks(), s.iterations, s.relative_residual, err);
    EXPECT_TRUE(s.converged);
    EXPECT_LE(s.relative_residual, v.opt.relative_tolerance);
    EXPECT_LE(s.iterations, v.max_iterations) << v.name;
    EXPECT_LT(err, 2e-3) << v.name;
  }
  // Informational only: the direct coarse solver that failed on 2 ranks.
  PressureSolverOptions klu;
  klu.preconditioner = gas::PreconditionerType::muelu;
  klu.coarse_solver = "klu2";
  klu.max_iterations = 100;
  PressureSolver solver(grid, all(BoundaryCondition::dirichlet(0.0)), klu);
  std::vector<double> p(f.size(), 0.0);
  try {
    const gas::SolveStats s = solver.solve(f, p);
    if (is_root())
      std::printf("(info) coarse klu2 ranks %d: %d iterations\n", grid.num_ranks(), s.iterations);
  } catch (const gas::SolverError& e) {
    if (is_root()) std::printf("(info) coarse klu2 ranks %d: %s\n", grid.num_ranks(), e.what());
  }
}

TEST(PressureSolver, UnreachableToleranceThrowsSolverError) {
  StructuredGrid grid(kOrigin, kLengths, 12, 6, 16, MPI_COMM_WORLD);
  for (auto pc : {gas::PreconditionerType::muelu, gas::PreconditionerType::none}) {
    PressureSolverOptions opt;
    opt.preconditioner = pc;
    opt.max_iterations = 2;
    opt.relative_tolerance = 1e-12;
    PressureSolver solver(grid, all(BoundaryCondition::dirichlet(1.0)), opt);
    solver.set_cell_coefficients(sample(grid, voidage));
    std::vector<double> f(static_cast<std::size_t>(grid.num_owned_cells()), 1.0), p(f.size(), 0.0);
    try {
      solver.solve(f, p);
      ADD_FAILURE() << "a 2-iteration solve at 1e-12 returned instead of throwing";
    } catch (const gas::SolverError& e) {
      EXPECT_EQ(e.iterations(), 2);
      EXPECT_GT(e.relative_residual(), 1e-12);
      EXPECT_NE(std::string(e.what()).find("did not reach"), std::string::npos);
    }
  }
}

// A sequence of solves with slowly changing coefficients (a bed whose voidage
// drifts), reusing or refreshing the hierarchy: every answer must equal a
// fresh solve with a newly built hierarchy to the algebraic error
// (kappa * tol ~ 1e3 * 1e-10, so 1e-7 relative).
// With the band Cholesky preconditioner the "hierarchy" is the factor of the
// rank's block: the same rules decide when it is refactored.
void check_reuse(gas::HierarchyReuse policy, gas::PreconditionerType pc = gas::PreconditionerType::muelu) {
  StructuredGrid grid(kOrigin, kLengths, 16, 8, 24, MPI_COMM_WORLD);
  gas::BoundaryConditions bcs = all(BoundaryCondition::neumann());
  bcs[static_cast<int>(BoxFace::z_plus)] = BoundaryCondition::dirichlet(0.0);
  bcs[static_cast<int>(BoxFace::z_minus)] = BoundaryCondition::neumann(1.0);
  PressureSolverOptions reuse_opt, fresh_opt;
  reuse_opt.relative_tolerance = fresh_opt.relative_tolerance = 1e-10;
  reuse_opt.reuse = policy;
  fresh_opt.reuse = gas::HierarchyReuse::rebuild_on_change;
  reuse_opt.preconditioner = fresh_opt.preconditioner = pc;
  PressureSolver reused(grid, bcs, reuse_opt), fresh(grid, bcs, fresh_opt);
  const std::vector<double> f = sample(grid, [](const Vec3& x) { return 1.0 + x.x * x.z; });
  std::vector<double> p_reused(f.size(), 0.0), p_fresh(f.size(), 0.0);
  auto expect_same = [&] {
    double scale = 0.0;
    for (double v : p_fresh) scale = std::max(scale, std::abs(v));
    EXPECT_LT(max_abs_diff(p_reused, p_fresh, grid.comm()), 1e-7 * global_max(scale, grid.comm()));
  };
  int kept = 0;
  for (int step = 0; step < 8; ++step) {
    const double t = 0.01 * step;  // 1% of a period per step: a slow drift
    const std::vector<double> k = sample(grid, [&](const Vec3& x) {
      return 0.7 + 0.3 * std::sin(2 * kPi * (x.x - t)) * std::cos(kPi * (x.z + t));
    });
    reused.set_cell_coefficients(k);
    fresh.set_cell_coefficients(k);
    const gas::SolveStats sr = reused.solve(f, p_reused);  // warm start from the previous step
    std::fill(p_fresh.begin(), p_fresh.end(), 0.0);
    const gas::SolveStats sf = fresh.solve(f, p_fresh);
    EXPECT_TRUE(sf.hierarchy_rebuilt);
    if (step == 0) {
      EXPECT_TRUE(sr.hierarchy_rebuilt);
    }
    if (!sr.hierarchy_rebuilt) ++kept;
    EXPECT_EQ(sr.hierarchy_refreshed, policy == gas::HierarchyReuse::refresh_adaptive &&
                                          !sr.hierarchy_rebuilt && pc == gas::PreconditionerType::muelu);
    expect_same();
    if (is_root())
      std::printf("%s step %d: %2d its (rebuilt %d), fresh %2d its\n", gas::to_string(policy).c_str(), step,
                  sr.iterations, static_cast<int>(sr.hierarchy_rebuilt), sf.iterations);
  }
  EXPECT_GE(kept, 4);  // slow drift: the hierarchy was kept for most steps

  // A large jump (k x 50 in the upper half) with the old hierarchy: still the right answer.
  std::vector<double> k = sample(grid, [](const Vec3& x) { return x.z > 0.5 ? 50.0 : 1.0; });
  reused.set_cell_coefficients(k);
  fresh.set_cell_coefficients(k);
  const gas::SolveStats jump = reused.solve(f, p_reused);
  std::fill(p_fresh.begin(), p_fresh.end(), 0.0);
  fresh.solve(f, p_fresh);
  expect_same();
  if (is_root())
    std::printf("%s after k x 50 jump: %d its (rebuilt %d)\n", gas::to_string(policy).c_str(),
                jump.iterations, static_cast<int>(jump.hierarchy_rebuilt));

  // request_rebuild() forces a rebuild; an unchanged matrix with rebuild_on_change does not.
  reused.request_rebuild();
  EXPECT_TRUE(reused.solve(f, p_reused).hierarchy_rebuilt);
  EXPECT_FALSE(fresh.solve(f, p_fresh).hierarchy_rebuilt);
}

TEST(PressureSolver, HierarchyReuseKeepsTheAnswer) { check_reuse(gas::HierarchyReuse::reuse_adaptive); }
TEST(PressureSolver, HierarchyRefreshKeepsTheAnswer) { check_reuse(gas::HierarchyReuse::refresh_adaptive); }
TEST(PressureSolver, BandFactorReuseKeepsTheAnswer) {
  check_reuse(gas::HierarchyReuse::reuse_adaptive, gas::PreconditionerType::banded_cholesky);
}

TEST(PressureSolver, OptionsAndSetupAreValidated) {
  EXPECT_TRUE(PressureSolverOptions{}.validate().empty());
  PressureSolverOptions bad;
  bad.relative_tolerance = 0.0;
  bad.max_iterations = 0;
  bad.smoother = "chebychev";
  bad.coarse_solver = "KLU";
  bad.rebuild_iteration_factor = 0.5;
  const std::vector<std::string> problems = bad.validate();
  EXPECT_EQ(problems.size(), 5u);
  bool suggested = false;
  for (const auto& p : problems) suggested |= p.find("did you mean 'chebyshev'") != std::string::npos;
  EXPECT_TRUE(suggested);

  StructuredGrid grid(kOrigin, kLengths, 4, 4, 4, MPI_COMM_WORLD);
  EXPECT_THROW(PressureSolver(grid, all(BoundaryCondition::dirichlet(0.0)), bad), std::invalid_argument);
  gas::BoundaryConditions one_sided = all(BoundaryCondition::dirichlet(0.0));
  one_sided[static_cast<int>(BoxFace::x_minus)] = BoundaryCondition::periodic();
  EXPECT_THROW(PressureSolver(grid, one_sided), std::invalid_argument);
  PressureSolver solver(grid, all(BoundaryCondition::dirichlet(0.0)));
  std::vector<double> k(static_cast<std::size_t>(grid.num_owned_cells()), 1.0);
  k.back() = -1.0;
  EXPECT_THROW(solver.set_cell_coefficients(k), std::invalid_argument);
  k.pop_back();
  EXPECT_THROW(solver.set_cell_coefficients(k), std::invalid_argument);
}

// The assembled operator annihilates constants when no face is Dirichlet
// (the null space the solver projects out) and is symmetric: x.(A y) = y.(A x).
TEST(PressureSolver, OperatorNullSpaceAndSymmetry) {
  StructuredGrid grid(kOrigin, kLengths, 6, 5, 8, MPI_COMM_WORLD);
  gas::BoundaryConditions bcs = all(BoundaryCondition::neumann());
  bcs[0] = bcs[1] = BoundaryCondition::periodic();
  PressureSolver solver(grid, bcs);
  EXPECT_TRUE(solver.is_singular());
  solver.set_cell_coefficients(sample(grid, voidage));
  const std::size_t n = static_cast<std::size_t>(grid.num_owned_cells());
  std::vector<double> one(n, 1.0), y(n);
  solver.apply(PressureSolver::ConstHostView(one.data(), n), PressureSolver::HostView(y.data(), n));
  double e = 0.0;
  for (double v : y) e = std::max(e, std::abs(v));
  // Row entries are O(k / h^2) ~ 1e2; their cancellation leaves rounding only.
  EXPECT_LT(global_max(e, grid.comm()), 1e-12);

  const std::vector<double> a = sample(grid, [](const Vec3& x) { return std::sin(5 * x.x + x.y) * x.z; });
  const std::vector<double> b = sample(grid, [](const Vec3& x) { return std::cos(3 * x.z) + x.x; });
  std::vector<double> Aa(n), Ab(n);
  solver.apply(PressureSolver::ConstHostView(a.data(), n), PressureSolver::HostView(Aa.data(), n));
  solver.apply(PressureSolver::ConstHostView(b.data(), n), PressureSolver::HostView(Ab.data(), n));
  double bAa = 0.0, aAb = 0.0;
  for (std::size_t l = 0; l < n; ++l) bAa += b[l] * Aa[l], aAb += a[l] * Ab[l];
  bAa = global_sum(bAa, grid.comm());
  aAb = global_sum(aAb, grid.comm());
  EXPECT_NEAR(bAa, aAb, 1e-10 * std::abs(aAb));
}

}  // namespace
}  // namespace sqdem::test
