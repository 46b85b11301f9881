#include "sqdem/gas/pressure_solver_schema.hpp"

namespace sqdem::gas {

Schema pressure_solver_schema() {
  const PressureSolverOptions d;  // the defaults live in one place: the options struct
  Schema s("pressure_solver",
           "Krylov solver of the gas pressure equation: Belos CG/GMRES with a MueLu multigrid "
           "preconditioner, or on small grids its own CG with a band Cholesky factor (preconditioner)");
  s.choice("method", to_string(d.method), {"cg", "gmres"}, "Krylov method (the operator is symmetric: cg)");
  s.real("relative_tolerance", d.relative_tolerance, "-", "stop when ||b - A x|| <= tol ||b||")
      .greater_than(0.0)
      .less_than(1.0);
  s.integer("max_iterations", d.max_iterations, "iteration cap; reaching it without convergence is an error")
      .at_least(1);
  s.integer("gmres_restart", d.gmres_restart, "GMRES restart length").at_least(1);
  s.choice("preconditioner", to_string(d.preconditioner), {"muelu", "banded-cholesky", "auto", "none"},
           "preconditioner: muelu (multigrid), banded-cholesky (the whole matrix factored exactly on every "
           "rank, own CG; small grids a few cells across, needs a Dirichlet face), auto (banded-cholesky "
           "where it applies, nx ny <= 128 and cells x nx ny <= 4e6, else muelu)");
  s.choice("coarse_solver", d.coarse_solver, {"relaxation", "chebyshev", "klu2"},
           "coarsest-level solver (relaxation converges on 1 and 2 ranks here)");
  s.choice("smoother", d.smoother, {"symmetric-gauss-seidel", "chebyshev", "jacobi"}, "multigrid smoother");
  s.integer("coarse_max_size", d.coarse_max_size, "stop coarsening below this many rows").at_least(1);
  s.choice("reuse", to_string(d.reuse), {"rebuild-on-change", "reuse-adaptive", "refresh-adaptive"},
           "how the multigrid hierarchy follows changing coefficients");
  s.real("rebuild_iteration_factor", d.rebuild_iteration_factor, "-",
         "rebuild the hierarchy when iterations exceed this factor times those after the last rebuild")
      .at_least(1.0);
  s.integer("verbosity", d.verbosity, "0 silent, 1 a line per solve, 2 solver summaries").range(0, 2);
  return s;
}

PressureSolverOptions pressure_solver_options(const Params& p) {
  PressureSolverOptions o;
  o.method = p.string("method") == "gmres" ? KrylovMethod::gmres : KrylovMethod::cg;
  o.relative_tolerance = p.real("relative_tolerance");
  o.max_iterations = static_cast<int>(p.integer("max_iterations"));
  o.gmres_restart = static_cast<int>(p.integer("gmres_restart"));
  const std::string pc = p.string("preconditioner");
  o.preconditioner = pc == "none"              ? PreconditionerType::none
                     : pc == "banded-cholesky" ? PreconditionerType::banded_cholesky
                     : pc == "auto"            ? PreconditionerType::automatic
                                               : PreconditionerType::muelu;
  o.coarse_solver = p.string("coarse_solver");
  o.smoother = p.string("smoother");
  o.coarse_max_size = static_cast<int>(p.integer("coarse_max_size"));
  const std::string reuse = p.string("reuse");
  o.reuse = reuse == "rebuild-on-change"  ? HierarchyReuse::rebuild_on_change
            : reuse == "refresh-adaptive" ? HierarchyReuse::refresh_adaptive
                                          : HierarchyReuse::reuse_adaptive;
  o.rebuild_iteration_factor = p.real("rebuild_iteration_factor");
  o.verbosity = static_cast<int>(p.integer("verbosity"));
  const auto problems = o.validate();
  if (!problems.empty()) {
    std::string message = p.where() + ":";
    for (const auto& problem : problems) message += " " + problem;
    throw ParamError(message);
  }
  return o;
}

}  // namespace sqdem::gas
