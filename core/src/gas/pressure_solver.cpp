// Tpetra/Belos/MueLu implementation of the pressure solver (see the header for
// the discretisation). Trilinos types stay in this file.
#include <sqdem/gas/pressure_solver.hpp>

#include <mpi.h>

#include <sqdem/gas/banded_cholesky.hpp>

#include <BelosLinearProblem.hpp>
#include <BelosPseudoBlockCGSolMgr.hpp>
#include <BelosPseudoBlockGmresSolMgr.hpp>
#include <BelosTpetraAdapter.hpp>
#include <MueLu_CreateTpetraPreconditioner.hpp>
#include <Teuchos_DefaultMpiComm.hpp>
#include <Teuchos_ParameterList.hpp>
#include <Tpetra_CrsGraph.hpp>
#include <Tpetra_CrsMatrix.hpp>
#include <Tpetra_Import.hpp>
#include <Tpetra_Map.hpp>
#include <Tpetra_MultiVector.hpp>
#include <Tpetra_Vector.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace sqdem::gas {

namespace {

using Map = Tpetra::Map<>;
using LO = Map::local_ordinal_type;
using GO = Map::global_ordinal_type;
using NO = Map::node_type;
using SC = double;
using Graph = Tpetra::CrsGraph<LO, GO, NO>;
using Matrix = Tpetra::CrsMatrix<SC, LO, GO, NO>;
using MV = Tpetra::MultiVector<SC, LO, GO, NO>;
using Vector = Tpetra::Vector<SC, LO, GO, NO>;
using OP = Tpetra::Operator<SC, LO, GO, NO>;
using Import = Tpetra::Import<LO, GO, NO>;
using Problem = Belos::LinearProblem<SC, MV, OP>;
using KrylovSolver = Belos::SolverManager<SC, MV, OP>;
using MueLuOp = MueLu::TpetraOperator<SC, LO, GO, NO>;
using Teuchos::RCP;
using Teuchos::rcp;

const char* const kCoarseSolvers[] = {"relaxation", "chebyshev", "klu2"};
const char* const kSmoothers[] = {"chebyshev", "symmetric-gauss-seidel", "jacobi"};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Levenshtein distance, for "did you mean" in validate().
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

template <std::size_t N>
void check_choice(const std::string& field, const std::string& value, const char* const (&choices)[N],
                  std::vector<std::string>& problems) {
  std::string list, nearest;
  std::size_t best = std::string::npos;
  for (const char* c : choices) {
    if (value == c) return;
    list += (list.empty() ? "" : ", ") + std::string(c);
    const std::size_t d = edit_distance(value, c);
    if (d < best) best = d, nearest = c;
  }
  problems.push_back(field + " '" + value + "' is not one of {" + list + "}; did you mean '" + nearest +
                     "'?");
}

Teuchos::ParameterList muelu_parameters(const PressureSolverOptions& o) {
  Teuchos::ParameterList p;
  p.set("verbosity", o.verbosity >= 2 ? "low" : "none");
  p.set("problem: symmetric", true);
  p.set("multigrid algorithm", "sa");
  p.set("coarse: max size", o.coarse_max_size);
  // Keep smoothed P and R so that a coefficient change only recomputes R A P and the smoothers.
  if (o.reuse == HierarchyReuse::refresh_adaptive) p.set("reuse: type", "RP");
  if (o.smoother == "chebyshev") {
    p.set("smoother: type", "CHEBYSHEV");
    p.sublist("smoother: params").set("chebyshev: degree", 2);
  } else {
    p.set("smoother: type", "RELAXATION");
    Teuchos::ParameterList& s = p.sublist("smoother: params");
    if (o.smoother == "jacobi") {
      s.set("relaxation: type", "Jacobi");
      s.set("relaxation: sweeps", 2);
      s.set("relaxation: damping factor", 0.7);  // smoothing factor of damped Jacobi on the 7-point stencil
    } else {
      s.set("relaxation: type", "Symmetric Gauss-Seidel");
      s.set("relaxation: sweeps", 1);
    }
  }
  if (o.coarse_solver == "relaxation") {
    p.set("coarse: type", "RELAXATION");
    Teuchos::ParameterList& c = p.sublist("coarse: params");
    c.set("relaxation: type", "Symmetric Gauss-Seidel");
    c.set("relaxation: sweeps", 4);
  } else if (o.coarse_solver == "chebyshev") {
    p.set("coarse: type", "CHEBYSHEV");
    p.sublist("coarse: params").set("chebyshev: degree", 4);
  } else {
    p.set("coarse: type", "KLU2");
  }
  return p;
}

}  // namespace

std::string to_string(KrylovMethod m) { return m == KrylovMethod::cg ? "cg" : "gmres"; }
std::string to_string(PreconditionerType p) {
  switch (p) {
    case PreconditionerType::muelu:
      return "muelu";
    case PreconditionerType::banded_cholesky:
      return "banded-cholesky";
    case PreconditionerType::automatic:
      return "auto";
    default:
      return "none";
  }
}
std::string to_string(HierarchyReuse r) {
  switch (r) {
    case HierarchyReuse::reuse_adaptive:
      return "reuse-adaptive";
    case HierarchyReuse::refresh_adaptive:
      return "refresh-adaptive";
    default:
      return "rebuild-on-change";
  }
}

std::vector<std::string> PressureSolverOptions::validate() const {
  std::vector<std::string> problems;
  auto num = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  if (!(relative_tolerance > 0.0 && relative_tolerance < 1.0))
    problems.push_back("relative_tolerance must be in (0, 1), got " + num(relative_tolerance));
  if (max_iterations < 1) problems.push_back("max_iterations must be >= 1, got " + num(max_iterations));
  if (gmres_restart < 1) problems.push_back("gmres_restart must be >= 1, got " + num(gmres_restart));
  if (coarse_max_size < 1) problems.push_back("coarse_max_size must be >= 1, got " + num(coarse_max_size));
  if (!(rebuild_iteration_factor >= 1.0))
    problems.push_back("rebuild_iteration_factor must be >= 1, got " + num(rebuild_iteration_factor));
  if (verbosity < 0 || verbosity > 2)
    problems.push_back("verbosity must be 0, 1 or 2, got " + num(verbosity));
  if (preconditioner == PreconditionerType::banded_cholesky && method != KrylovMethod::cg)
    problems.push_back("preconditioner banded-cholesky runs its own CG: it needs method cg");
  check_choice("coarse_solver", coarse_solver, kCoarseSolvers, problems);
  check_choice("smoother", smoother, kSmoothers, problems);
  return problems;
}

struct PressureSolver::Impl {
  StructuredGrid grid;
  BoundaryConditions bcs;
  PressureSolverOptions options;
  bool singular = true;
  std::array<bool, 3> periodic{};

  RCP<const Teuchos::Comm<int>> comm;
  RCP<const Map> row_map, col_map;
  RCP<Graph> graph;
  RCP<Matrix> matrix;
  RCP<Import> importer;  // owned cells -> owned + neighbour cells (column map)

  // Per owned cell l and face f (index 6 l + f):
  std::vector<LO> neighbour_col;  // column-map index of the neighbour, -1 at a non-periodic boundary
  std::vector<int> face_slot;     // position of that neighbour's entry in the matrix row
  std::vector<double> face_k;     // coefficient on the face
  std::vector<int> diag_slot;     // position of the diagonal in row l
  std::vector<std::size_t> row_begin;
  std::vector<LO> row_cols;    // local column indices, row by row (graph order)
  std::vector<double> bc_rhs;  // boundary data moved to the right-hand side

  RCP<Vector> x, b, r;
  RCP<Problem> problem;
  RCP<MueLuOp> hierarchy;

  // banded-cholesky: this class's own CG with a band factor of the rank's
  // block (PreconditionerType::banded_cholesky).
  bool native = false;
  bool band_ready = false;
  BandedCholesky band;
  std::vector<double> row_vals;  // matrix values, layout of row_cols
  std::vector<LO> row_ext;       // per entry: owned row index, or n + slot of a remote column
  std::vector<LO> remote_cols;   // column-map index of remote slot s
  RCP<Vector> owned_tmp, col_tmp;
  std::vector<double> ext, cg_r, cg_z, cg_p, cg_q, cg_x, cg_b;
  std::vector<int> rank_counts, rank_offsets;  // owned rows of every rank (contiguous in rank order)
  std::vector<double> full_r;                  // the whole residual (more than one rank)

  bool uses_muelu() const {
    return options.preconditioner == PreconditionerType::muelu ||
           (options.preconditioner == PreconditionerType::automatic && !native);
  }
  bool has_preconditioner() const { return native ? band_ready : static_cast<bool>(hierarchy); }
  void build_band();
  void native_apply(const std::vector<double>& in, std::vector<double>& out);
  void precondition(const std::vector<double>& res, std::vector<double>& z);
  std::pair<int, double> native_cg(double norm_b);
  double global_sum(double v) const;
  void global_sum2(double& s0, double& s1) const;
  bool coefficients_changed_since_build = true;
  bool rebuild_requested = true;
  int baseline_iterations = -1;
  // The face coefficients the hierarchy was built from and last refreshed
  // with (empty: no refresh since the build): with the flags above they
  // decide every later solve, so a checkpoint keeps them (reuse_state()).
  std::vector<double> face_k_at_build, face_k_at_refresh;

  Impl(const StructuredGrid& g, const BoundaryConditions& bc, const PressureSolverOptions& o)
      : grid(g), bcs(bc), options(o) {}

  std::size_t n_local() const { return static_cast<std::size_t>(grid.num_owned_cells()); }

  void build_graph();
  void refresh_values();
  void refresh_bc_rhs();
  void build_hierarchy();
  void refresh_hierarchy();
  // Runs the Krylov method from the current x; returns iterations and the true relative residual.
  std::pair<int, double> krylov(double norm_b);
  void remove_mean(Vector& v) const;
};

void PressureSolver::Impl::remove_mean(Vector& v) const {
  const double mean = v.meanValue();
  auto view = v.getLocalViewHost(Tpetra::Access::ReadWrite);
  for (std::size_t l = 0; l < view.extent(0); ++l) view(l, 0) -= mean;
}

void PressureSolver::Impl::build_graph() {
  const std::size_t n = n_local();
  comm = rcp(new Teuchos::MpiComm<int>(Teuchos::opaqueWrapper(grid.comm())));
  // Contiguous map in rank order: exactly the slab decomposition of the grid.
  row_map = rcp(new Map(static_cast<Tpetra::global_size_t>(grid.num_global_cells()), n, GO(0), comm));
  graph = rcp(new Graph(row_map, std::size_t(7)));
  std::vector<GO> cols;
  for (std::size_t l = 0; l < n; ++l) {
    const CellIndex c = grid.cell_of_local(static_cast<std::int64_t>(l));
    cols.assign(1, static_cast<GO>(grid.global_index(c)));
    for (int f = 0; f < kNumBoxFaces; ++f) {
      const BoxFace face = static_cast<BoxFace>(f);
      if (auto nb = grid.neighbour(c, face, periodic[axis_of(face)])) cols.push_back(grid.global_index(*nb));
    }
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());  // periodic n <= 2 repeats a neighbour
    graph->insertGlobalIndices(static_cast<GO>(grid.global_of_local(static_cast<std::int64_t>(l))),
                               static_cast<LO>(cols.size()), cols.data());
  }
  graph->fillComplete();
  col_map = graph->getColMap();
  importer = rcp(new Import(row_map, col_map));

  neighbour_col.assign(6 * n, -1);
  face_slot.assign(6 * n, -1);
  face_k.assign(6 * n, 1.0);
  diag_slot.assign(n, -1);
  row_begin.assign(n + 1, 0);
  row_cols.clear();
  for (std::size_t l = 0; l < n; ++l) {
    Graph::local_inds_host_view_type inds;
    graph->getLocalRowView(static_cast<LO>(l), inds);
    row_begin[l] = row_cols.size();
    for (std::size_t s = 0; s < inds.extent(0); ++s) row_cols.push_back(inds(s));
    row_begin[l + 1] = row_cols.size();
    auto slot_of = [&](GO g) {
      const LO lc = col_map->getLocalElement(g);
      for (std::size_t s = 0; s < inds.extent(0); ++s)
        if (inds(s) == lc) return std::make_pair(lc, static_cast<int>(s));
      return std::make_pair(LO(-1), -1);
    };
    const CellIndex c = grid.cell_of_local(static_cast<std::int64_t>(l));
    diag_slot[l] = slot_of(static_cast<GO>(grid.global_index(c))).second;
    for (int f = 0; f < kNumBoxFaces; ++f) {
      const BoxFace face = static_cast<BoxFace>(f);
      if (auto nb = grid.neighbour(c, face, periodic[axis_of(face)])) {
        const auto [lc, s] = slot_of(static_cast<GO>(grid.global_index(*nb)));
        neighbour_col[6 * l + f] = lc;
        face_slot[6 * l + f] = s;
      }
    }
  }
  // Native CG: each entry's column as an owned row, or a slot among the
  // remote columns (filled by an import before each product).
  row_ext.assign(row_cols.size(), 0);
  remote_cols.clear();
  {
    std::vector<LO> slot_of_col(col_map->getNodeNumElements(), -1);
    for (std::size_t e = 0; e < row_cols.size(); ++e) {
      const LO c = row_cols[e];
      const LO row = row_map->getLocalElement(col_map->getGlobalElement(c));
      if (row != Teuchos::OrdinalTraits<LO>::invalid()) {
        row_ext[e] = row;
        continue;
      }
      if (slot_of_col[static_cast<std::size_t>(c)] < 0) {
        slot_of_col[static_cast<std::size_t>(c)] = static_cast<LO>(remote_cols.size());
        remote_cols.push_back(c);
      }
      row_ext[e] = static_cast<LO>(n) + slot_of_col[static_cast<std::size_t>(c)];
    }
  }
  owned_tmp = rcp(new Vector(row_map));
  col_tmp = rcp(new Vector(col_map));
  matrix = rcp(new Matrix(graph));
  x = rcp(new Vector(row_map));
  b = rcp(new Vector(row_map));
  r = rcp(new Vector(row_map));
}

void PressureSolver::Impl::refresh_values() {
  const std::size_t n = n_local();
  const double inv_h2[3] = {1.0 / (grid.spacing(0) * grid.spacing(0)),
                            1.0 / (grid.spacing(1) * grid.spacing(1)),
                            1.0 / (grid.spacing(2) * grid.spacing(2))};
  std::vector<double> vals;
  row_vals.resize(row_cols.size());
  matrix->resumeFill();
  for (std::size_t l = 0; l < n; ++l) {
    const std::size_t nent = row_begin[l + 1] - row_begin[l];
    vals.assign(nent, 0.0);
    double diag = 0.0;
    for (int f = 0; f < kNumBoxFaces; ++f) {
      const BoxFace face = static_cast<BoxFace>(f);
      const double w = face_k[6 * l + f] * inv_h2[axis_of(face)];
      if (neighbour_col[6 * l + f] >= 0) {
        diag += w;
        vals[static_cast<std::size_t>(face_slot[6 * l + f])] -= w;
      } else if (bcs[f].type == BoundaryType::dirichlet) {
        diag += 2.0 * w;  // boundary value half a cell away
      }
    }
    vals[static_cast<std::size_t>(diag_slot[l])] += diag;
    std::copy(vals.begin(), vals.end(), row_vals.begin() + static_cast<std::ptrdiff_t>(row_begin[l]));
    matrix->replaceLocalValues(static_cast<LO>(l), static_cast<LO>(nent), vals.data(),
                               row_cols.data() + row_begin[l]);
  }
  matrix->fillComplete();
  coefficients_changed_since_build = true;
  refresh_bc_rhs();
}

void PressureSolver::Impl::refresh_bc_rhs() {
  const std::size_t n = n_local();
  bc_rhs.assign(n, 0.0);
  for (std::size_t l = 0; l < n; ++l) {
    for (int f = 0; f < kNumBoxFaces; ++f) {
      if (neighbour_col[6 * l + f] >= 0) continue;
      const double h = grid.spacing(axis_of(static_cast<BoxFace>(f)));
      if (bcs[f].type == BoundaryType::dirichlet)
        bc_rhs[l] += 2.0 * face_k[6 * l + f] * bcs[f].value / (h * h);
      else if (bcs[f].type == BoundaryType::neumann)
        bc_rhs[l] += bcs[f].value / h;  // integral of the flux over the face, per cell volume
    }
  }
}

double PressureSolver::Impl::global_sum(double v) const {
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, grid.comm());
  return v;
}
void PressureSolver::Impl::global_sum2(double& s0, double& s1) const {
  double v[2] = {s0, s1};
  MPI_Allreduce(MPI_IN_PLACE, v, 2, MPI_DOUBLE, MPI_SUM, grid.comm());
  s0 = v[0], s1 = v[1];
}

// The WHOLE matrix in band form on every rank (gathered), factored
// redundantly: the preconditioner is the exact inverse of the matrix at the
// last factorisation on any rank count, so the iterations do not depend on
// it. (A block-Jacobi factor of each rank's slab alone took CG from 1 to 19
// iterations on two ranks.) Left out: a periodic z's wrap couplings, which
// lie outside the band (CG then needs a few more iterations).
void PressureSolver::Impl::build_band() {
  const std::size_t n = n_local();
  const int ranks = grid.num_ranks();
  rank_counts.assign(static_cast<std::size_t>(ranks), 0);
  rank_offsets.assign(static_cast<std::size_t>(ranks), 0);
  int mine = static_cast<int>(n);
  MPI_Allgather(&mine, 1, MPI_INT, rank_counts.data(), 1, MPI_INT, grid.comm());
  for (int q = 1; q < ranks; ++q)
    rank_offsets[static_cast<std::size_t>(q)] =
        rank_offsets[static_cast<std::size_t>(q) - 1] + rank_counts[static_cast<std::size_t>(q) - 1];
  // Lower-triangle entries as (global row, global column, value) triples.
  std::vector<double> local;
  for (std::size_t l = 0; l < n; ++l) {
    const double row = static_cast<double>(row_map->getGlobalElement(static_cast<LO>(l)));
    for (std::size_t e = row_begin[l]; e < row_begin[l + 1]; ++e) {
      const double col = static_cast<double>(col_map->getGlobalElement(row_cols[e]));
      if (col <= row) local.insert(local.end(), {row, col, row_vals[e]});
    }
  }
  std::vector<double> all = local;
  if (ranks > 1) {
    int count = static_cast<int>(local.size());
    std::vector<int> counts(static_cast<std::size_t>(ranks)), displs(static_cast<std::size_t>(ranks), 0);
    MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, grid.comm());
    for (int q = 1; q < ranks; ++q)
      displs[static_cast<std::size_t>(q)] =
          displs[static_cast<std::size_t>(q) - 1] + counts[static_cast<std::size_t>(q) - 1];
    all.resize(static_cast<std::size_t>(displs.back() + counts.back()));
    MPI_Allgatherv(local.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE,
                   grid.comm());
  }
  band.reset(static_cast<std::size_t>(grid.num_global_cells()),
             static_cast<std::size_t>(grid.nx()) * static_cast<std::size_t>(grid.ny()));
  for (std::size_t q = 0; q + 2 < all.size(); q += 3)
    band.set_lower(static_cast<std::size_t>(all[q]), static_cast<std::size_t>(all[q + 1]), all[q + 2]);
  if (!band.factor())
    throw SolverError(
        "PressureSolver: the band Cholesky factor of the pressure matrix hit a non-positive pivot "
        "(the matrix is not positive definite)",
        0, std::numeric_limits<double>::quiet_NaN());
  band_ready = true;
}

// z = M^{-1} r with the whole-matrix factor (the residual gathered first).
void PressureSolver::Impl::precondition(const std::vector<double>& res, std::vector<double>& z) {
  const std::size_t n = n_local();
  if (grid.num_ranks() == 1) {
    z = res;
    band.solve(z.data());
    return;
  }
  full_r.resize(band.size());
  MPI_Allgatherv(res.data(), static_cast<int>(n), MPI_DOUBLE, full_r.data(), rank_counts.data(),
                 rank_offsets.data(), MPI_DOUBLE, grid.comm());
  band.solve(full_r.data());
  const auto first = full_r.begin() + rank_offsets[static_cast<std::size_t>(grid.rank())];
  z.assign(first, first + static_cast<std::ptrdiff_t>(n));
}

// out = A in over the owned rows; remote columns by an import (more than one rank).
void PressureSolver::Impl::native_apply(const std::vector<double>& in, std::vector<double>& out) {
  const std::size_t n = n_local();
  ext.resize(n + remote_cols.size());
  std::copy(in.begin(), in.end(), ext.begin());
  if (!remote_cols.empty()) {
    {
      auto v = owned_tmp->getLocalViewHost(Tpetra::Access::OverwriteAll);
      for (std::size_t l = 0; l < n; ++l) v(l, 0) = in[l];
    }
    col_tmp->doImport(*owned_tmp, *importer, Tpetra::INSERT);
    auto c = col_tmp->getLocalViewHost(Tpetra::Access::ReadOnly);
    for (std::size_t s = 0; s < remote_cols.size(); ++s)
      ext[n + s] = c(static_cast<std::size_t>(remote_cols[s]), 0);
  }
  out.resize(n);
  for (std::size_t l = 0; l < n; ++l) {
    double y = 0.0;
    for (std::size_t e = row_begin[l]; e < row_begin[l + 1]; ++e)
      y += row_vals[e] * ext[static_cast<std::size_t>(row_ext[e])];
    out[l] = y;
  }
}

// Preconditioned CG from x until the TRUE relative residual is below the
// tolerance: when the recursive residual gets there, the true one is
// computed and, if it is not, CG restarts from it.
std::pair<int, double> PressureSolver::Impl::native_cg(double norm_b) {
  const std::size_t n = n_local();
  {
    auto xv = x->getLocalViewHost(Tpetra::Access::ReadOnly);
    auto bv = b->getLocalViewHost(Tpetra::Access::ReadOnly);
    cg_x.resize(n), cg_b.resize(n);
    for (std::size_t l = 0; l < n; ++l) cg_x[l] = xv(l, 0), cg_b[l] = bv(l, 0);
  }
  const double tol = options.relative_tolerance * norm_b;
  cg_z.resize(n), cg_p.resize(n);
  int it = 0;
  double rr = 0.0;
  for (int restart = 0;; ++restart) {
    native_apply(cg_x, cg_r);
    rr = 0.0;
    for (std::size_t l = 0; l < n; ++l) cg_r[l] = cg_b[l] - cg_r[l], rr += cg_r[l] * cg_r[l];
    rr = global_sum(rr);
    if (std::sqrt(rr) <= tol || it >= options.max_iterations || restart == 4) break;
    precondition(cg_r, cg_z);
    double rz = 0.0;
    for (std::size_t l = 0; l < n; ++l) rz += cg_r[l] * cg_z[l];
    rz = global_sum(rz);
    cg_p = cg_z;
    while (it < options.max_iterations) {
      native_apply(cg_p, cg_q);
      double pq = 0.0;
      for (std::size_t l = 0; l < n; ++l) pq += cg_p[l] * cg_q[l];
      pq = global_sum(pq);
      if (!(pq > 0.0)) break;  // breakdown: the true residual decides below
      const double alpha = rz / pq;
      for (std::size_t l = 0; l < n; ++l) cg_x[l] += alpha * cg_p[l], cg_r[l] -= alpha * cg_q[l];
      ++it;
      precondition(cg_r, cg_z);
      double rz_new = 0.0;
      rr = 0.0;
      for (std::size_t l = 0; l < n; ++l) rz_new += cg_r[l] * cg_z[l], rr += cg_r[l] * cg_r[l];
      global_sum2(rz_new, rr);
      if (std::sqrt(rr) <= tol) break;
      const double beta = rz_new / rz;
      rz = rz_new;
      for (std::size_t l = 0; l < n; ++l) cg_p[l] = cg_z[l] + beta * cg_p[l];
    }
  }
  {
    auto xv = x->getLocalViewHost(Tpetra::Access::OverwriteAll);
    for (std::size_t l = 0; l < n; ++l) xv(l, 0) = cg_x[l];
  }
  return {it, std::sqrt(rr) / norm_b};
}

void PressureSolver::Impl::build_hierarchy() {
  if (native) {
    build_band();
    coefficients_changed_since_build = false;
    rebuild_requested = false;
    baseline_iterations = -1;
    face_k_at_build = face_k;
    face_k_at_refresh.clear();
    return;
  }
  Teuchos::ParameterList params = muelu_parameters(options);
  RCP<OP> op = matrix;
  hierarchy = MueLu::CreateTpetraPreconditioner<SC, LO, GO, NO>(op, params);
  coefficients_changed_since_build = false;
  rebuild_requested = false;
  baseline_iterations = -1;
  face_k_at_build = face_k;
  face_k_at_refresh.clear();
}

void PressureSolver::Impl::refresh_hierarchy() {
  MueLu::ReuseTpetraPreconditioner<SC, LO, GO, NO>(matrix, *hierarchy);
  coefficients_changed_since_build = false;
  face_k_at_refresh = face_k;
}

// [has hierarchy, rebuild requested, baseline iterations, refreshed since
// the build, face coefficients at the build..., at the refresh...]
std::vector<double> PressureSolver::reuse_state() const {
  const Impl& m = *impl_;
  const bool has = m.has_preconditioner();
  std::vector<double> out{has ? 1.0 : 0.0, m.rebuild_requested ? 1.0 : 0.0,
                          static_cast<double>(m.baseline_iterations),
                          m.face_k_at_refresh.empty() ? 0.0 : 1.0};
  if (!has) return out;
  out.insert(out.end(), m.face_k_at_build.begin(), m.face_k_at_build.end());
  out.insert(out.end(), m.face_k_at_refresh.begin(), m.face_k_at_refresh.end());
  return out;
}

void PressureSolver::restore_reuse_state(const std::vector<double>& state) {
  Impl& m = *impl_;
  const std::size_t faces = m.face_k.size();
  const bool has = !state.empty() && state[0] != 0.0;
  const bool refreshed = state.size() >= 4 && state[3] != 0.0;
  const std::size_t expected = has ? 4 + faces * (refreshed ? 2 : 1) : 4;
  if (state.size() != expected)
    throw std::runtime_error("checkpoint pressure-solver state has " + std::to_string(state.size()) +
                             " values; this grid and rank count need " + std::to_string(expected));
  if (has && (m.uses_muelu() || m.native)) {
    // The same hierarchy as the checkpointed run's: built from the same
    // matrix (and refreshed with the same one), by the same deterministic setup.
    const std::vector<double> current = m.face_k;
    m.face_k.assign(state.begin() + 4, state.begin() + 4 + static_cast<std::ptrdiff_t>(faces));
    m.refresh_values();
    m.build_hierarchy();
    if (refreshed && !m.native) {
      m.face_k.assign(state.begin() + 4 + static_cast<std::ptrdiff_t>(faces), state.end());
      m.refresh_values();
      m.refresh_hierarchy();
    }
    m.face_k = current;
    m.refresh_values();
  } else {
    m.hierarchy = Teuchos::null;
    m.band_ready = false;
  }
  m.rebuild_requested = state[1] != 0.0;
  m.baseline_iterations = static_cast<int>(state[2]);
}

std::pair<int, double> PressureSolver::Impl::krylov(double norm_b) {
  int total = 0;
  double rel = 0.0;
  // Belos stops on its recursively updated residual, which can drift from the
  // true one; a second short run from the current iterate closes that gap.
  for (int attempt = 0; attempt < 3; ++attempt) {
    const int remaining = options.max_iterations - total;
    if (remaining <= 0) break;
    auto params = rcp(new Teuchos::ParameterList);
    params->set("Convergence Tolerance", options.relative_tolerance);
    params->set("Maximum Iterations", remaining);
    params->set("Implicit Residual Scaling", "Norm of RHS");
    int verbosity = Belos::Errors;
    if (options.verbosity >= 2) verbosity += Belos::Warnings + Belos::FinalSummary;
    params->set("Verbosity", verbosity);
    RCP<KrylovSolver> solver;
    problem = rcp(new Problem(matrix, x, b));
    if (options.method == KrylovMethod::cg) {
      if (hierarchy) problem->setLeftPrec(hierarchy);
      params->set("Assert Positive Definiteness", false);  // singular (semi-definite) problems are allowed
      solver = rcp(new Belos::PseudoBlockCGSolMgr<SC, MV, OP>(problem, params));
    } else {
      if (hierarchy) problem->setRightPrec(hierarchy);
      params->set("Num Blocks", options.gmres_restart);
      params->set("Explicit Residual Scaling", "Norm of RHS");
      solver = rcp(new Belos::PseudoBlockGmresSolMgr<SC, MV, OP>(problem, params));
    }
    problem->setProblem();
    Belos::ReturnType result = Belos::Unconverged;
    try {
      result = solver->solve();
    } catch (const std::exception&) {
      // Belos throws on breakdown (e.g. NaN from a stale, no longer positive
      // definite preconditioner); report it as a failed attempt.
      return {total + solver->getNumIters(), std::numeric_limits<double>::quiet_NaN()};
    }
    total += solver->getNumIters();
    if (singular) remove_mean(*x);
    matrix->apply(*x, *r);
    r->update(1.0, *b, -1.0);
    rel = r->norm2() / norm_b;
    if (rel <= options.relative_tolerance || result != Belos::Converged || !std::isfinite(rel)) break;
  }
  return {total, rel};
}

PressureSolver::PressureSolver(const StructuredGrid& grid, const BoundaryConditions& bcs,
                               const PressureSolverOptions& options)
    : impl_(std::make_unique<Impl>(grid, bcs, options)) {
  std::vector<std::string> problems = options.validate();
  for (int d = 0; d < 3; ++d) {
    const bool lo = bcs[2 * d].type == BoundaryType::periodic,
               hi = bcs[2 * d + 1].type == BoundaryType::periodic;
    if (lo != hi)
      problems.push_back("periodic boundary on face " +
                         to_string(static_cast<BoxFace>(lo ? 2 * d : 2 * d + 1)) +
                         " needs the opposite face " +
                         to_string(static_cast<BoxFace>(lo ? 2 * d + 1 : 2 * d)) + " periodic too");
    impl_->periodic[d] = lo && hi;
  }
  for (int f = 0; f < kNumBoxFaces; ++f) {
    if (!std::isfinite(bcs[f].value))
      problems.push_back("boundary value on face " + to_string(static_cast<BoxFace>(f)) + " is not finite");
    if (bcs[f].type == BoundaryType::dirichlet) impl_->singular = false;
  }
  const PreconditionerType pc = options.preconditioner;
  if (pc == PreconditionerType::banded_cholesky && impl_->singular)
    problems.push_back(
        "preconditioner banded-cholesky needs a Dirichlet face (the all-Neumann/periodic matrix is "
        "singular)");
  impl_->native = pc == PreconditionerType::banded_cholesky ||
                  (pc == PreconditionerType::automatic && options.method == KrylovMethod::cg &&
                   !impl_->singular && grid.nx() * grid.ny() <= kAutomaticMaxBandwidth &&
                   static_cast<double>(grid.num_global_cells()) * grid.nx() * grid.ny() <= kAutomaticMaxBand);
  if (!problems.empty()) {
    std::string msg = "PressureSolver: invalid setup:";
    for (const auto& p : problems) msg += "\n  - " + p;
    throw std::invalid_argument(msg);
  }
  impl_->build_graph();
  impl_->refresh_values();
}

PressureSolver::~PressureSolver() = default;

void PressureSolver::set_cell_coefficients(const std::vector<double>& k) {
  set_cell_coefficients(ConstHostView(k.data(), k.size()));
}

void PressureSolver::set_cell_coefficients(ConstHostView k) {
  Impl& m = *impl_;
  const std::size_t n = m.n_local();
  if (k.extent(0) != n)
    throw std::invalid_argument("PressureSolver::set_cell_coefficients: " + std::to_string(k.extent(0)) +
                                " values for " + std::to_string(n) + " owned cells");
  Vector owned(m.row_map);
  std::size_t bad = n;
  {
    auto v = owned.getLocalViewHost(Tpetra::Access::OverwriteAll);
    for (std::size_t l = 0; l < n; ++l) {
      v(l, 0) = k(l);
      if (!(k(l) > 0.0 && std::isfinite(k(l))) && bad == n) bad = l;
    }
  }
  if (bad != n) {
    const CellIndex c = m.grid.cell_of_local(static_cast<std::int64_t>(bad));
    throw std::invalid_argument("PressureSolver::set_cell_coefficients: k must be finite and > 0, got " +
                                std::to_string(k(bad)) + " in cell (" + std::to_string(c.i) + "," +
                                std::to_string(c.j) + "," + std::to_string(c.k) + ")");
  }
  Vector with_neighbours(m.col_map);
  with_neighbours.doImport(owned, *m.importer, Tpetra::INSERT);
  auto kc = with_neighbours.getLocalViewHost(Tpetra::Access::ReadOnly);
  for (std::size_t l = 0; l < n; ++l) {
    for (int f = 0; f < kNumBoxFaces; ++f) {
      const LO nb = m.neighbour_col[6 * l + f];
      const double kn = nb >= 0 ? kc(static_cast<std::size_t>(nb), 0) : k(l);
      m.face_k[6 * l + f] = 2.0 * k(l) * kn / (k(l) + kn);  // harmonic mean: series resistances
    }
  }
  m.refresh_values();
}

void PressureSolver::set_face_coefficients(const FaceCoefficients& faces) {
  Impl& m = *impl_;
  const std::size_t n = m.n_local();
  for (int d = 0; d < 3; ++d)
    if (faces.lower[d].size() != n || faces.upper[d].size() != n)
      throw std::invalid_argument("PressureSolver::set_face_coefficients: arrays for axis " +
                                  std::to_string(d) + " must have " + std::to_string(n) + " entries");
  MV lower(m.row_map, 3);
  {
    auto v = lower.getLocalViewHost(Tpetra::Access::OverwriteAll);
    for (int d = 0; d < 3; ++d)
      for (std::size_t l = 0; l < n; ++l) v(l, static_cast<std::size_t>(d)) = faces.lower[d][l];
  }
  MV lower_col(m.col_map, 3);
  lower_col.doImport(lower, *m.importer, Tpetra::INSERT);
  auto lc = lower_col.getLocalViewHost(Tpetra::Access::ReadOnly);
  std::size_t bad = 0;
  for (std::size_t l = 0; l < n; ++l) {
    for (int d = 0; d < 3; ++d) {
      const std::size_t lo = 6 * l + 2 * static_cast<std::size_t>(d), hi = lo + 1;
      // Low face: the cell's own value (interior faces are read from their high-side cell).
      m.face_k[lo] = faces.lower[d][l];
      const LO nb = m.neighbour_col[hi];
      m.face_k[hi] =
          nb >= 0 ? lc(static_cast<std::size_t>(nb), static_cast<std::size_t>(d)) : faces.upper[d][l];
      for (std::size_t s : {lo, hi})
        if (!(m.face_k[s] > 0.0 && std::isfinite(m.face_k[s]))) ++bad;
    }
  }
  if (bad > 0)
    throw std::invalid_argument("PressureSolver::set_face_coefficients: " + std::to_string(bad) +
                                " face coefficients are not finite and > 0");
  m.refresh_values();
}

void PressureSolver::set_boundary_value(BoxFace face, double value) {
  if (!std::isfinite(value))
    throw std::invalid_argument("PressureSolver::set_boundary_value: value on face " + to_string(face) +
                                " is not finite");
  impl_->bcs[static_cast<std::size_t>(face)].value = value;
  impl_->refresh_bc_rhs();
}

void PressureSolver::request_rebuild() { impl_->rebuild_requested = true; }

SolveStats PressureSolver::solve(const std::vector<double>& rhs, std::vector<double>& solution) {
  solution.resize(impl_->n_local(), 0.0);
  return solve(ConstHostView(rhs.data(), rhs.size()), HostView(solution.data(), solution.size()));
}

SolveStats PressureSolver::solve(ConstHostView rhs, HostView solution) {
  Impl& m = *impl_;
  const std::size_t n = m.n_local();
  if (rhs.extent(0) != n || solution.extent(0) != n)
    throw std::invalid_argument("PressureSolver::solve: arrays must have " + std::to_string(n) +
                                " entries (owned cells)");
  SolveStats stats;
  {
    auto bv = m.b->getLocalViewHost(Tpetra::Access::OverwriteAll);
    auto xv = m.x->getLocalViewHost(Tpetra::Access::OverwriteAll);
    for (std::size_t l = 0; l < n; ++l) {
      bv(l, 0) = rhs(l) + m.bc_rhs[l];
      xv(l, 0) = solution(l);
    }
  }
  if (m.singular) {
    // Only the part of b orthogonal to the constants can be matched (A is symmetric).
    stats.removed_rhs_mean = m.b->meanValue();
    m.remove_mean(*m.b);
  }
  const double norm_b = m.b->norm2();
  if (norm_b == 0.0) {
    Kokkos::deep_copy(solution, 0.0);  // the unique (zero-mean) solution
    stats.converged = true;
    return stats;
  }

  // Both preconditioners with a setup follow the same reuse rules.
  const bool use_muelu = m.uses_muelu() || m.native;
  auto rebuild = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    m.build_hierarchy();
    stats.setup_seconds += seconds_since(t0);
    stats.hierarchy_rebuilt = true;
  };
  if (use_muelu) {
    const bool stale =
        m.options.reuse == HierarchyReuse::rebuild_on_change && m.coefficients_changed_since_build;
    if (!m.has_preconditioner() || m.rebuild_requested || stale) {
      rebuild();
    } else if (m.options.reuse == HierarchyReuse::refresh_adaptive && m.coefficients_changed_since_build &&
               !m.native) {
      const auto t0 = std::chrono::steady_clock::now();
      m.refresh_hierarchy();
      stats.setup_seconds += seconds_since(t0);
      stats.hierarchy_refreshed = true;
    }
  }

  auto t0 = std::chrono::steady_clock::now();
  auto [iterations, rel] = m.native ? m.native_cg(norm_b) : m.krylov(norm_b);
  if (!(rel <= m.options.relative_tolerance) && use_muelu && !stats.hierarchy_rebuilt) {
    // A reused hierarchy may have gone stale: rebuild once and start again from the caller's guess.
    rebuild();
    auto xv = m.x->getLocalViewHost(Tpetra::Access::OverwriteAll);
    for (std::size_t l = 0; l < n; ++l) xv(l, 0) = solution(l);
    t0 = std::chrono::steady_clock::now();
    const auto [it2, rel2] = m.native ? m.native_cg(norm_b) : m.krylov(norm_b);
    iterations += it2;
    rel = rel2;
  }
  stats.solve_seconds = seconds_since(t0);
  stats.iterations = iterations;
  stats.relative_residual = rel;
  stats.converged = rel <= m.options.relative_tolerance;
  if (m.options.verbosity >= 1 && m.grid.rank() == 0)
    std::printf("[pressure] %s+%s: %d iterations, relative residual %.3e, setup %.3f s, solve %.3f s%s\n",
                to_string(m.options.method).c_str(), to_string(m.options.preconditioner).c_str(),
                stats.iterations, rel, stats.setup_seconds, stats.solve_seconds,
                stats.hierarchy_rebuilt ? " (hierarchy rebuilt)"
                                        : (stats.hierarchy_refreshed ? " (hierarchy refreshed)" : ""));
  if (!stats.converged) {
    std::ostringstream msg;
    msg << "PressureSolver: " << to_string(m.options.method) << "+" << to_string(m.options.preconditioner)
        << " did not reach relative residual " << m.options.relative_tolerance << " in " << iterations
        << " iterations (achieved " << rel << ", " << m.grid.num_global_cells() << " cells, "
        << m.grid.num_ranks() << " ranks)";
    throw SolverError(msg.str(), iterations, rel);
  }
  if (use_muelu) {
    if (stats.hierarchy_rebuilt) {
      m.baseline_iterations = iterations;
    } else if (m.options.reuse != HierarchyReuse::rebuild_on_change) {
      const double limit =
          std::max(m.options.rebuild_iteration_factor * m.baseline_iterations, m.baseline_iterations + 2.0);
      if (iterations > limit) m.rebuild_requested = true;  // takes effect at the next solve
    }
  }
  auto xv = m.x->getLocalViewHost(Tpetra::Access::ReadOnly);
  for (std::size_t l = 0; l < n; ++l) solution(l) = xv(l, 0);
  return stats;
}

void PressureSolver::apply(ConstHostView xin, HostView y) const {
  const Impl& m = *impl_;
  const std::size_t n = m.n_local();
  if (xin.extent(0) != n || y.extent(0) != n)
    throw std::invalid_argument("PressureSolver::apply: arrays must have " + std::to_string(n) + " entries");
  Vector xv(m.row_map), yv(m.row_map);
  {
    auto v = xv.getLocalViewHost(Tpetra::Access::OverwriteAll);
    for (std::size_t l = 0; l < n; ++l) v(l, 0) = xin(l);
  }
  m.matrix->apply(xv, yv);
  auto v = yv.getLocalViewHost(Tpetra::Access::ReadOnly);
  for (std::size_t l = 0; l < n; ++l) y(l) = v(l, 0);
}

bool PressureSolver::is_singular() const { return impl_->singular; }
const StructuredGrid& PressureSolver::grid() const { return impl_->grid; }
const PressureSolverOptions& PressureSolver::options() const { return impl_->options; }
const BoundaryConditions& PressureSolver::boundary_conditions() const { return impl_->bcs; }

}  // namespace sqdem::gas
