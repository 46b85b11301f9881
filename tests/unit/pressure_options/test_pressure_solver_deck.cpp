// The pressure solver's options come from a validated deck section: the
// defaults equal the options struct's, every key maps, bad values are
// located, and a solve configured from a deck honours the choice and
// converges on 1 and 2 ranks.
#include <gtest/gtest.h>

#include <cmath>

#include "sqdem/deck.hpp"
#include "sqdem/gas/pressure_solver_schema.hpp"
#include "sqdem/registry.hpp"

namespace {

using namespace sqdem;

Schema wrapper() {
  Schema s("test", "test deck");
  s.section("pressure_solver", gas::pressure_solver_schema(), "solver").default_value = "{}";
  return s;
}

gas::PressureSolverOptions from(const std::string& text) {
  const Deck deck = Deck::load_string(text, "case.yaml", wrapper(), Registry::global());
  return gas::pressure_solver_options(deck.root().section("pressure_solver"));
}

TEST(PressureSolverDeck, DefaultsAreTheOptionsStructDefaults) {
  const gas::PressureSolverOptions d, o = from("{}");
  EXPECT_EQ(o.method, d.method);
  EXPECT_EQ(o.relative_tolerance, d.relative_tolerance);
  EXPECT_EQ(o.max_iterations, d.max_iterations);
  EXPECT_EQ(o.coarse_solver, d.coarse_solver);
  EXPECT_EQ(o.smoother, d.smoother);
  EXPECT_EQ(o.reuse, d.reuse);
  EXPECT_EQ(o.rebuild_iteration_factor, d.rebuild_iteration_factor);
}

TEST(PressureSolverDeck, EveryKeyMaps) {
  const auto o = from(
      "pressure_solver: {method: gmres, relative_tolerance: 1e-10, max_iterations: 77, gmres_restart: 20,\n"
      "  preconditioner: none, coarse_solver: klu2, smoother: jacobi, coarse_max_size: 50,\n"
      "  reuse: refresh-adaptive, rebuild_iteration_factor: 2.5, verbosity: 1}\n");
  EXPECT_EQ(o.method, gas::KrylovMethod::gmres);
  EXPECT_EQ(o.relative_tolerance, 1e-10);
  EXPECT_EQ(o.max_iterations, 77);
  EXPECT_EQ(o.gmres_restart, 20);
  EXPECT_EQ(o.preconditioner, gas::PreconditionerType::none);
  EXPECT_EQ(o.coarse_solver, "klu2");
  EXPECT_EQ(o.smoother, "jacobi");
  EXPECT_EQ(o.coarse_max_size, 50);
  EXPECT_EQ(o.reuse, gas::HierarchyReuse::refresh_adaptive);
  EXPECT_EQ(o.rebuild_iteration_factor, 2.5);
  EXPECT_EQ(o.verbosity, 1);
}

TEST(PressureSolverDeck, BadValuesAreLocated) {
  try {
    from("pressure_solver:\n  method: bicgstab\n  relative_tolerance: 0\n  smother: jacobi\n");
    FAIL() << "accepted";
  } catch (const DeckError& e) {
    ASSERT_EQ(e.issues().size(), 3u);
    EXPECT_EQ(e.issues()[0].key_path, "pressure_solver.smother");
    EXPECT_NE(e.issues()[0].message.find("did you mean 'smoother'"), std::string::npos);
    EXPECT_EQ(e.issues()[1].key_path, "pressure_solver.method");
    EXPECT_EQ(e.issues()[1].line, 2);
    EXPECT_EQ(e.issues()[2].key_path, "pressure_solver.relative_tolerance");
    EXPECT_EQ(e.issues()[2].line, 3);
  }
}

TEST(PressureSolverDeck, DeckConfiguredSolveConverges) {
  // -lap p = 3 pi^2 sin(pi x) sin(pi y) sin(pi z) on the unit cube, p = 0 on
  // the boundary: exact p = sin sin sin. GMRES from the deck, 16^3 cells:
  // the second-order error bound is ~ (pi h)^2 / 8 ~ 5e-3 (DESIGN: tolerance
  // from the discretisation); the solver tolerance is far below it.
  const auto options = from("pressure_solver: {method: gmres, relative_tolerance: 1e-10}\n");
  const int n = 16;
  gas::StructuredGrid grid({0, 0, 0}, {1, 1, 1}, n, n, n, MPI_COMM_WORLD);
  gas::BoundaryConditions bcs;
  bcs.fill(gas::BoundaryCondition::dirichlet(0.0));
  gas::PressureSolver solver(grid, bcs, options);
  EXPECT_EQ(solver.options().method, gas::KrylovMethod::gmres);
  const auto owned = static_cast<int>(grid.num_owned_cells());
  std::vector<double> rhs(owned), p(owned, 0.0);
  double max_error = 0.0;
  for (int l = 0; l < owned; ++l) {
    const Vec3 x = grid.cell_centre(grid.cell_of_local(l));
    rhs[l] = 3 * M_PI * M_PI * std::sin(M_PI * x.x) * std::sin(M_PI * x.y) * std::sin(M_PI * x.z);
  }
  const auto stats = solver.solve(rhs, p);
  EXPECT_TRUE(stats.converged);
  EXPECT_LE(stats.relative_residual, 1e-10);
  for (int l = 0; l < owned; ++l) {
    const Vec3 x = grid.cell_centre(grid.cell_of_local(l));
    max_error = std::max(max_error,
                         std::abs(p[l] - std::sin(M_PI * x.x) * std::sin(M_PI * x.y) * std::sin(M_PI * x.z)));
  }
  EXPECT_LT(max_error, 5e-3);
}

}  // namespace
