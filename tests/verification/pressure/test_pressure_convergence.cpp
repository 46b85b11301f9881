// Order of accuracy of the pressure discretisation against manufactured
// solutions (manufactured.hpp), with voidage-like coefficients k in [0.4, 1].
//
// The 7-point finite-volume scheme with harmonic face means and half-cell
// Dirichlet closure is second order in the max norm for smooth k and p
// (local truncation error O(h) only in the boundary layer of cells, which the
// discrete Green's function damps by O(h), so the global error is O(h^2)).
// Grids are refined by 2 three times; each observed order
// log2(e_h / e_{h/2}) must lie in [1.8, 2.2]: the asymptotic value 2 up to the
// O(h) pre-asymptotic drift seen at 8-cell resolutions. The algebraic error
// is made negligible by solving to a relative residual of 1e-11.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "manufactured.hpp"

namespace sqdem::test {
namespace {

using gas::BoundaryCondition;
using gas::BoxFace;

const Vec3 kOrigin{0.1, -0.2, 0.0};
const Vec3 kLengths{1.0, 0.75, 1.25};  // unequal spacings per direction

gas::BoundaryConditions all(BoundaryCondition bc) {
  gas::BoundaryConditions b;
  b.fill(bc);
  return b;
}

Field field(std::vector<Term> terms) { return Field{std::move(terms), kOrigin, kLengths}; }

enum class CoefficientInput { cells, exact_faces };

struct Errors {
  double max_error = 0.0;
  double mean = 0.0;  // mean of the discrete solution (singular cases)
  double removed_rhs_mean = 0.0;
  int iterations = 0;
};

// Solves the case on an n-refinement of a (n, n/2, 5n/4)-cell grid and
// returns the max-norm error at cell centres. For singular problems the
// solution is compared after removing the mean of the exact samples (the
// solver fixes mean(p_h) = 0). `rhs_shift` adds a constant to f.
Errors run(const ManufacturedCase& mc, int n, CoefficientInput input = CoefficientInput::cells,
           double rhs_shift = 0.0) {
  gas::StructuredGrid grid(kOrigin, kLengths, n, n / 2, 5 * n / 4, MPI_COMM_WORLD);
  gas::PressureSolverOptions opt;
  opt.relative_tolerance = 1e-11;
  gas::PressureSolver solver(grid, mc.bcs, opt);
  if (input == CoefficientInput::cells) {
    solver.set_cell_coefficients(sample(grid, [&](const Vec3& x) { return mc.k.value(x); }));
  } else {
    gas::FaceCoefficients faces;
    for (int d = 0; d < 3; ++d) {
      Vec3 half{};
      half[d] = 0.5 * grid.spacing(d);
      faces.lower[d] = sample(grid, [&](const Vec3& x) { return mc.k.value(x - half); });
      faces.upper[d] = sample(grid, [&](const Vec3& x) { return mc.k.value(x + half); });
    }
    solver.set_face_coefficients(faces);
  }
  const std::vector<double> f = sample(grid, [&](const Vec3& x) { return mc.source(x) + rhs_shift; });
  std::vector<double> p(f.size(), 0.0);
  const gas::SolveStats stats = solver.solve(f, p);
  std::vector<double> exact = sample(grid, [&](const Vec3& x) { return mc.p.value(x); });
  const double cells = static_cast<double>(grid.num_global_cells());
  double exact_mean = 0.0, mean = 0.0;
  if (solver.is_singular()) {
    double s = 0.0, sp = 0.0;
    for (std::size_t l = 0; l < p.size(); ++l) s += exact[l], sp += p[l];
    exact_mean = global_sum(s, grid.comm()) / cells;
    mean = global_sum(sp, grid.comm()) / cells;
  }
  double e = 0.0;
  for (std::size_t l = 0; l < p.size(); ++l) e = std::max(e, std::abs(p[l] - (exact[l] - exact_mean)));
  return {global_max(e, grid.comm()), mean, stats.removed_rhs_mean, stats.iterations};
}

void expect_second_order(const char* name, const ManufacturedCase& mc,
                         CoefficientInput input = CoefficientInput::cells) {
  const int sizes[] = {8, 16, 32};
  double previous = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Errors e = run(mc, sizes[i], input);
    ASSERT_TRUE(std::isfinite(e.max_error));
    if (i > 0) {
      const double order = std::log2(previous / e.max_error);
      if (is_root())
        std::printf("%-28s n=%2d  max error %.3e  order %.3f  (%d iterations)\n", name, sizes[i], e.max_error,
                    order, e.iterations);
      EXPECT_GE(order, 1.8) << name << " at n=" << sizes[i];
      EXPECT_LE(order, 2.2) << name << " at n=" << sizes[i];
    } else {
      if (is_root())
        std::printf("%-28s n=%2d  max error %.3e  (%d iterations)\n", name, sizes[i], e.max_error,
                    e.iterations);
    }
    previous = e.max_error;
  }
}

// k varies in all three directions; p = 2 on every face.
ManufacturedCase dirichlet_case() {
  ManufacturedCase mc;
  mc.k = field({{0.7, Factor::one(), Factor::one(), Factor::one()},
                {0.3, Factor::sin(2 * kPi, 0.3), Factor::cos(kPi, 0.2), Factor::cos(2 * kPi)}});
  mc.p = field({{2.0, Factor::one(), Factor::one(), Factor::one()},
                {1.0, Factor::sin(kPi), Factor::sin(kPi), Factor::sin(kPi)},
                {0.5, Factor::sin(2 * kPi), Factor::sin(kPi), Factor::sin(3 * kPi)}});
  mc.bcs = all(BoundaryCondition::dirichlet(2.0));
  return mc;
}

// A bed: voidage-like k = 0.7 + 0.3 cos(pi z/Lz) (1 at the bottom, 0.4 at the
// top), prescribed inflow flux at the bottom, fixed outlet pressure at the
// top, walls without flux.
ManufacturedCase mixed_case() {
  ManufacturedCase mc;
  mc.k = field({{0.7, Factor::one(), Factor::one(), Factor::one()},
                {0.3, Factor::one(), Factor::one(), Factor::cos(kPi)}});
  // p = 1 + 0.5 (1 - z/Lz) + cos(pi x) cos(pi y) cos(pi z / 2) in scaled coordinates.
  mc.p = field({{1.0, Factor::one(), Factor::one(), Factor::lin(1.5, -0.5)},
                {1.0, Factor::cos(kPi), Factor::cos(kPi), Factor::cos(kPi / 2)}});
  mc.bcs = all(BoundaryCondition::neumann(0.0));
  mc.bcs[static_cast<int>(BoxFace::z_plus)] = BoundaryCondition::dirichlet(1.0);
  // q = k dp/dn with n = -z at z = 0: k(0) = 1, dp/dz = -0.5 / Lz.
  mc.bcs[static_cast<int>(BoxFace::z_minus)] = BoundaryCondition::neumann(0.5 / kLengths.z);
  return mc;
}

// Periodic in x and y, pressure drop 1 -> 0 from bottom to top.
ManufacturedCase periodic_dirichlet_case() {
  ManufacturedCase mc;
  mc.k = field({{0.7, Factor::one(), Factor::one(), Factor::one()},
                {0.3, Factor::cos(2 * kPi), Factor::sin(2 * kPi, 0.4), Factor::cos(kPi)}});
  mc.p = field({{1.0, Factor::one(), Factor::one(), Factor::lin(1.0, -1.0)},
                {1.0, Factor::cos(2 * kPi), Factor::sin(2 * kPi, 0.5), Factor::sin(kPi)}});
  mc.bcs = all(BoundaryCondition::periodic());
  mc.bcs[static_cast<int>(BoxFace::z_minus)] = BoundaryCondition::dirichlet(1.0);
  mc.bcs[static_cast<int>(BoxFace::z_plus)] = BoundaryCondition::dirichlet(0.0);
  return mc;
}

// Closed box, no flux anywhere: singular.
ManufacturedCase neumann_case() {
  ManufacturedCase mc;
  mc.k = field({{0.7, Factor::one(), Factor::one(), Factor::one()},
                {0.3, Factor::cos(kPi), Factor::cos(kPi), Factor::cos(kPi)}});
  mc.p = field({{1.0, Factor::cos(kPi), Factor::cos(kPi), Factor::cos(kPi)},
                {0.5, Factor::cos(2 * kPi), Factor::one(), Factor::cos(kPi)}});
  mc.bcs = all(BoundaryCondition::neumann(0.0));
  return mc;
}

// Triply periodic: singular.
ManufacturedCase periodic_case() {
  ManufacturedCase mc;
  mc.k = field({{0.7, Factor::one(), Factor::one(), Factor::one()},
                {0.3, Factor::sin(2 * kPi), Factor::cos(2 * kPi), Factor::sin(2 * kPi, 0.7)}});
  mc.p = field({{1.0, Factor::cos(2 * kPi), Factor::sin(2 * kPi, 0.3), Factor::cos(2 * kPi)},
                {0.3, Factor::one(), Factor::one(), Factor::sin(2 * kPi)}});
  mc.bcs = all(BoundaryCondition::periodic());
  return mc;
}

TEST(PressureConvergence, DirichletSecondOrder) { expect_second_order("dirichlet", dirichlet_case()); }

TEST(PressureConvergence, MixedDirichletNeumannSecondOrder) { expect_second_order("mixed", mixed_case()); }

TEST(PressureConvergence, PeriodicDirichletSecondOrder) {
  expect_second_order("periodic+dirichlet", periodic_dirichlet_case());
}

TEST(PressureConvergence, FaceCoefficientsSecondOrder) {
  // Exact face values instead of harmonic means of cell values: same order.
  expect_second_order("periodic+dirichlet faces", periodic_dirichlet_case(), CoefficientInput::exact_faces);
  expect_second_order("dirichlet faces", dirichlet_case(), CoefficientInput::exact_faces);
}

TEST(PressureConvergence, PureNeumannNullSpace) {
  expect_second_order("pure neumann", neumann_case());
  // The solver pins mean(p) = 0; the sum of cell values is zero to rounding
  // (relative to the O(1) solution, 1e-12 allows the 1e-11 solve tolerance).
  EXPECT_NEAR(run(neumann_case(), 16).mean, 0.0, 1e-12);
}

TEST(PressureConvergence, FullyPeriodicNullSpace) {
  expect_second_order("fully periodic", periodic_case());
  // Incompatible data: a constant added to f has no solution on a closed
  // domain (integral of f must vanish); the solver must remove exactly that
  // constant and return the same zero-mean solution.
  const Errors base = run(periodic_case(), 16);
  const Errors shifted = run(periodic_case(), 16, CoefficientInput::cells, 3.5);
  EXPECT_NEAR(shifted.removed_rhs_mean - base.removed_rhs_mean, 3.5, 1e-12);
  EXPECT_NEAR(shifted.max_error, base.max_error, 1e-9);  // 1e-11 solves of an O(1) solution, kappa ~ 1e2
  EXPECT_NEAR(shifted.mean, 0.0, 1e-12);
}

}  // namespace
}  // namespace sqdem::test
