#pragma once
// Gas phase of the CFD-DEM method: the volume-averaged Navier-Stokes
// equations (paper eqs. 1-3) with constant density and viscosity,
//   d(eps rho)/dt + div(eps rho u) = 0,
//   d(eps rho u)/dt + div(eps rho u u) = -eps grad p + eps rho g + eps div tau - F_pg,
//   tau = mu (grad u + grad u^T),
// by finite volumes on a StructuredGrid (k-slab MPI decomposition), time
// stepped with PISO (Issa 1986). The discrete equations are written out in
// docs/gas.md.
//
// Why a staggered (MAC) grid: the normal velocity lives on each cell face and
// the pressure in the cell, so the face pressure gradient is a compact
// two-point difference. No Rhie-Chow interpolation is needed and the
// checkerboard pressure mode of collocated grids cannot appear; on these
// uniform boxes it is the simplest robust pressure-velocity coupling, and the
// pressure equation is exactly the 7-point operator PressureSolver assembles.
//
// Arrays passed in and out are over the OWNED cells in local order
// (StructuredGrid::local_index), num_owned_cells() long. Every method is
// collective over the grid's communicator.
#include <array>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <sqdem/gas/pressure_solver.hpp>
#include <sqdem/gas/structured_grid.hpp>
#include <sqdem/io/checkpoint.hpp>
#include <sqdem/math/vec3.hpp>

namespace sqdem::gas {

// Gas velocity on an inlet face as a piecewise-constant function of time:
// velocities[i] holds for times[i] <= t < times[i+1] (the last one forever;
// before times[0] the first one). times strictly increasing. A constant inlet
// is one entry at time 0. The value is the GAS (interstitial) velocity on
// the face; the superficial velocity is eps times it.
struct InletSchedule {
  std::vector<double> times{0.0};
  std::vector<Vec3> velocities{Vec3{0.0, 0.0, 0.0}};
  Vec3 at(double t) const;
  // First schedule time strictly after t (infinity if none): adaptive time
  // steps stop there, so a velocity step happens exactly at its time.
  double next_change_after(double t) const;
};

enum class GasBoundaryType {
  wall,      // no slip: u = 0 on the face; zero-flux pressure
  inlet,     // u = schedule(t) on the face (all three components); zero-flux pressure
  outlet,    // p = pressure on the face; zero normal gradient of velocity
  periodic,  // both faces of the direction
};
std::string to_string(GasBoundaryType t);

struct GasBoundary {
  GasBoundaryType type = GasBoundaryType::wall;
  InletSchedule schedule;  // inlet only
  double pressure = 0.0;   // outlet only [Pa]
  // Inlet only: the schedule's normal component is the SUPERFICIAL velocity
  // eps u (what fluidization experiments quote): the face velocity is the
  // schedule value divided by the voidage of the cell next to the face, so
  // the volume flux in is exactly the schedule's whatever the particles
  // there. Tangential components stay gas velocities.
  bool superficial = false;

  static GasBoundary wall() { return {}; }
  static GasBoundary periodic() { return {GasBoundaryType::periodic, {}, 0.0}; }
  static GasBoundary outlet(double p) { return {GasBoundaryType::outlet, {}, p}; }
  static GasBoundary velocity_inlet(const Vec3& u) {
    return {GasBoundaryType::inlet, InletSchedule{{0.0}, {u}}, 0.0};
  }
  static GasBoundary velocity_inlet(InletSchedule s) { return {GasBoundaryType::inlet, std::move(s), 0.0}; }
  static GasBoundary superficial_inlet(InletSchedule s) {
    return {GasBoundaryType::inlet, std::move(s), 0.0, true};
  }
};

// Convective interpolation of the transported velocity to the momentum
// control-volume faces. central: second order (the paper's choice, sec. 2.5);
// upwind: first order, bounded; van-leer / minmod: TVD limited (second order
// where smooth, bounded at steep gradients; for coarse grids).
enum class ConvectionScheme { central, upwind, van_leer, minmod };
// crank-nicolson: theta = 1/2 for convection and viscous stress (the paper's
// choice); implicit-euler: theta = 1 (first order, strongly damping).
enum class TimeScheme { crank_nicolson, implicit_euler };
std::string to_string(ConvectionScheme s);
std::string to_string(TimeScheme s);

struct GasOptions {
  double density = 1.2;                                // rho_g [kg/m^3]
  double viscosity = 1.8e-5;                           // mu_g [Pa s]
  Vec3 gravity{0.0, 0.0, -9.81};                       // [m/s^2]
  std::array<GasBoundary, kNumBoxFaces> boundaries{};  // indexed by BoxFace
  TimeScheme time_scheme = TimeScheme::crank_nicolson;
  ConvectionScheme convection = ConvectionScheme::central;
  int n_correctors = 2;  // PISO pressure corrections per step
  // Fixed step dt, or with adaptive_dt the largest step; the adaptive step is
  // cfl * min over faces of h_d / |u_d| (eq. 21), capped at dt.
  double dt = 1e-4;
  bool adaptive_dt = false;
  double cfl = 0.5;
  // Momentum predictor: Jacobi sweeps until the largest update is below
  // momentum_tolerance * (max |u| + velocity_scale) or max_momentum_sweeps.
  double momentum_tolerance = 1e-10;
  int max_momentum_sweeps = 200;
  PressureSolverOptions pressure{};

  std::vector<std::string> validate() const;  // empty when valid
};

// Where one PISO step's wall time goes [s]. The sections do not overlap:
// ghost filling (boundary conditions, periodic wrap, MPI plane exchange) is
// counted only in ghost_fill_s, wherever it happens.
struct GasStepTimes {
  double explicit_terms_s = 0.0;      // old-level mass fluxes and explicit right-hand side
  double momentum_predictor_s = 0.0;  // Jacobi sweeps with the old pressure
  double corrector_update_s = 0.0;    // u_hat, face coefficients, rhs, velocity correction
  double pressure_assembly_s = 0.0;   // matrix values from the face coefficients
  double pressure_setup_s = 0.0;      // multigrid (re)build or refresh
  double pressure_iterate_s = 0.0;    // Krylov iterations and the solve's copies and norms
  double ghost_fill_s = 0.0;
  double bookkeeping_s = 0.0;  // mass residual, CFL, field rotation
  double total_s = 0.0;        // the whole step
};

// One pressure solve of a step (corrector `corrector` of the step).
struct PressureSolveRecord {
  int iterations = 0;
  double setup_s = 0.0;    // multigrid (re)build or refresh
  double iterate_s = 0.0;  // Krylov iterations (with the solve's copies and norms)
  double relative_residual = 0.0;
  double rhs_norm2 = 0.0;  // ||rhs||_2 of the solve (the imbalance it removes)
  bool hierarchy_rebuilt = false;
};

// GasStepTimes summed over steps, and per corrector the pressure solves'
// iterations and times (index = corrector of the step).
struct GasTimers {
  long steps = 0;
  long momentum_sweeps = 0;
  GasStepTimes sum;
  struct Solves {
    long solves = 0, iterations = 0, rebuilds = 0;
    double setup_s = 0.0, iterate_s = 0.0;
  };
  std::vector<Solves> per_corrector;
  void add(const GasStepTimes& t, int sweeps, const std::vector<PressureSolveRecord>& solves);
};

struct GasStepStats {
  double dt = 0.0;    // the step just taken [s]
  double time = 0.0;  // time after the step [s]
  int momentum_sweeps = 0;
  bool momentum_converged = true;  // predictor reached its tolerance
  int pressure_solves = 0;
  int pressure_iterations = 0;         // summed over the correctors
  double max_pressure_residual = 0.0;  // largest relative residual of those solves
  bool hierarchy_rebuilt = false;      // any full MueLu setup in this step
  double pressure_seconds = 0.0;       // setup + Krylov time of the pressure solves
  // Mass balance after the last corrector, max over cells of
  // |div(eps u) + d eps/dt| [1/s], and the same for the assembled right-hand
  // side of the last pressure solve (its scale: the solver reduces the
  // imbalance by relative_tolerance in the 2-norm).
  double mass_residual = 0.0;
  double mass_rhs_norm2 = 0.0;       // ||rhs||_2 of the last pressure solve
  double mass_residual_norm2 = 0.0;  // ||div(eps u) + deps/dt||_2 after the step
  double cfl = 0.0;                  // dt * max |u_d| / h_d after the step
  double removed_rhs_mean = 0.0;     // singular pressure problems: imbalance removed
  GasStepTimes times;
  std::vector<PressureSolveRecord> solves;  // one per corrector, in order
};

// A face-centred velocity component with its position (for tests and output).
struct FaceSample {
  Vec3 position;
  double value;
};

class GasSolver {
 public:
  // Throws std::invalid_argument when options.validate() reports problems or
  // periodic flags disagree between the two faces of a direction.
  GasSolver(const StructuredGrid& grid, const GasOptions& options);
  ~GasSolver();
  GasSolver(const GasSolver&) = delete;
  GasSolver& operator=(const GasSolver&) = delete;

  const StructuredGrid& grid() const;
  const GasOptions& options() const;

  // ---- coupling inputs (set before step(); they persist until changed) ----
  // Voidage at the END of the coming step; the value at its start is the one
  // of the previous step, so d eps/dt = (eps_new - eps_old) / dt.
  void set_voidage(const std::vector<double>& eps);
  // Sets both old and new voidage (initial state, no d eps/dt).
  void reset_voidage(const std::vector<double>& eps);
  // F_pg of eq. 2 per cell [N/m^3] = explicit + beta * u_g: `explicit_part`
  // is used as given; the drag coefficient beta >= 0 [kg/(m^3 s)] multiplies
  // the NEW gas velocity (implicit, stable for stiff drag). The coupling sets
  // explicit_part = -beta u_s for F_pg = beta (u_g - u_s).
  void set_momentum_source(const std::vector<Vec3>& explicit_part);
  void set_drag_coefficient(const std::vector<double>& beta);

  // ---- state ----
  // Face velocities from a function of position (each component sampled at
  // its face centres); boundary conditions are applied afterwards.
  void set_velocity(const std::function<Vec3(const Vec3&)>& u);
  void set_pressure(const std::function<double(const Vec3&)>& p);
  void set_time(double t);

  // ---- restart ----
  // Everything the next step reads that is not set from outside (velocity,
  // pressure, both voidage levels, the previous mass flux of the
  // Crank-Nicolson extrapolation, the clock) as checkpoint arrays named
  // "gas_*", and back. The fields are this rank's planes of the global
  // arrays (ExtraArray::Spread::placed: a collective checkpoint holds them in
  // global cell order), so a checkpoint restores on any rank count; how the
  // pressure solver reuses its multigrid hierarchy is each rank's own and is
  // restored only on the rank count that wrote it (restore_state returns
  // false when it was dropped: the first solve sets a hierarchy up afresh, so
  // the run continues to round-off, not bit for bit). restore_state throws
  // std::runtime_error when an array is missing or its size does not match
  // this grid.
  std::vector<io::ExtraArray> checkpoint_state() const;
  bool restore_state(const io::CheckpointData& checkpoint);
  // The next pressure solve sets its multigrid hierarchy up afresh (a
  // checkpoint calls it, so that a restarted run, which starts with a fresh
  // hierarchy, continues bit for bit as the uninterrupted one).
  void request_hierarchy_rebuild();

  // One PISO step; dt fixed or adapted (see GasOptions). Throws SolverError
  // if a pressure solve fails.
  GasStepStats step();
  // The step the next step() will take.
  double next_dt() const;
  double time() const;
  long step_count() const;
  // Every step's GasStepTimes and pressure solves summed since construction
  // (or the last reset_timers()).
  const GasTimers& timers() const;
  void reset_timers();

  // ---- outputs (owned cells, local order) ----
  std::vector<Vec3> cell_velocity() const;  // face values averaged to centres
  std::vector<double> pressure() const;
  std::vector<double> voidage() const;
  std::vector<Vec3> pressure_gradient() const;  // central differences at centres [Pa/m]
  // div(eps u) + d eps/dt of the last step [1/s] (0 before the first step).
  std::vector<double> mass_residual() const;
  // Owned faces of component `axis` (including boundary faces this rank owns).
  std::vector<FaceSample> face_velocities(int axis) const;
  // Net volume flux eps u . n through one box face (outward normal) [m^3/s],
  // summed over ranks.
  double boundary_flux(BoxFace face) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sqdem::gas
