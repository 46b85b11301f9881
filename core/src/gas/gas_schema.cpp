#include "sqdem/gas/gas_schema.hpp"

#include <cmath>

#include "sqdem/gas/pressure_solver_schema.hpp"
#include "sqdem/io/memory_budget.hpp"
#include "sqdem/io/run_directory.hpp"

namespace sqdem::gas {

namespace {

const char* const kFaceKeys[kNumBoxFaces] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};

Schema boundary_schema() {
  Schema s("gas_boundary", "condition on one face of the box");
  s.choice("type", "wall", {"wall", "inlet", "outlet", "periodic"},
           "wall: no slip; inlet: prescribed gas velocity; outlet: fixed pressure, zero-gradient velocity; "
           "periodic: set on both faces of the direction");
  s.reals("velocity", 3, std::vector<double>{0.0, 0.0, 0.0}, "m/s",
          "inlet: constant gas (interstitial) velocity, used when no schedule is given");
  Schema entry("inlet_step", "one step of a piecewise-constant inlet schedule");
  entry.real("time", std::nullopt, "s", "the velocity applies from this time on").is_required();
  entry.reals("velocity", 3, std::nullopt, "m/s", "gas velocity on the face").is_required();
  s.section_list("schedule", entry, "inlet: piecewise-constant velocity in time (overrides velocity)");
  s.boolean("superficial", true,
            "inlet: the normal velocity is superficial (eps u, as fluidization experiments quote it); false: "
            "the gas velocity itself");
  s.real("pressure", 0.0, "Pa", "outlet: pressure on the face");
  return s;
}

Schema time_schema() {
  const GasOptions d;
  Schema s("gas_time", "time stepping of the gas phase");
  s.choice("scheme", to_string(d.time_scheme), {"crank-nicolson", "implicit-euler"},
           "time discretisation (the paper: Crank-Nicolson)");
  s.real("dt", d.dt, "s", "fixed time step, or the largest step when adaptive").greater_than(0.0);
  s.boolean("adaptive", d.adaptive_dt, "adapt the step to the CFL limit of eq. 21");
  s.real("cfl", d.cfl, "-", "target CFL number dt max(|u_d| / h_d) when adaptive").greater_than(0.0);
  return s;
}

}  // namespace

Schema gas_schema() {
  const GasOptions d;
  Schema s("gas",
           "volume-averaged Navier-Stokes equations (eqs. 1-3), finite volumes on a MAC grid with PISO");
  s.real("density", d.density, "kg/m^3", "gas density rho_g (constant)").greater_than(0.0);
  s.real("viscosity", d.viscosity, "Pa s", "gas dynamic viscosity mu_g (constant)").at_least(0.0);
  s.reals("gravity", 3, std::vector<double>{d.gravity.x, d.gravity.y, d.gravity.z}, "m/s^2", "gravity g");
  s.reals("cells", 3, std::nullopt, "-", "grid cells along x, y, z (integers)").is_required();
  Schema faces("gas_boundaries", "one condition per box face");
  for (const char* k : kFaceKeys)
    faces.section(k, boundary_schema(), std::string("condition on the ") + k + " face").default_value = "{}";
  s.section("boundaries", faces, "boundary conditions of the six faces").default_value = "{}";
  s.section("time", time_schema(), "time stepping").default_value = "{}";
  s.choice("convection", to_string(d.convection), {"central", "upwind", "van-leer", "minmod"},
           "convection scheme (the paper: central; bounded choices for coarse grids)");
  s.integer("n_correctors", d.n_correctors, "PISO pressure corrections per step").at_least(1);
  s.real("momentum_tolerance", d.momentum_tolerance, "-", "relative stop of the momentum predictor's sweeps")
      .greater_than(0.0);
  s.integer("max_momentum_sweeps", d.max_momentum_sweeps, "sweep cap of the momentum predictor").at_least(1);
  s.section("pressure_solver", pressure_solver_schema(), "pressure-equation solver").default_value = "{}";
  return s;
}

GasOptions gas_options(const Params& p) {
  GasOptions o;
  o.density = p.real("density");
  o.viscosity = p.real("viscosity");
  const auto g = p.reals("gravity");
  o.gravity = {g[0], g[1], g[2]};
  const Params faces = p.section("boundaries");
  for (int f = 0; f < kNumBoxFaces; ++f) {
    const Params b = faces.section(kFaceKeys[f]);
    const std::string type = b.string("type");
    GasBoundary& gb = o.boundaries[static_cast<std::size_t>(f)];
    if (type == "wall") gb = GasBoundary::wall();
    if (type == "periodic") gb = GasBoundary::periodic();
    if (type == "outlet") gb = GasBoundary::outlet(b.real("pressure"));
    if (type == "inlet") {
      InletSchedule s;
      const auto steps = b.list("schedule");
      if (steps.empty()) {
        const auto v = b.reals("velocity");
        s.velocities = {Vec3{v[0], v[1], v[2]}};
      } else {
        s.times.clear(), s.velocities.clear();
        for (const Params& e : steps) {
          const auto v = e.reals("velocity");
          if (!s.times.empty() && !(e.real("time") > s.times.back()))
            throw ParamError(e.where("time") + ": schedule times must increase");
          s.times.push_back(e.real("time"));
          s.velocities.push_back({v[0], v[1], v[2]});
        }
      }
      gb = b.boolean("superficial") ? GasBoundary::superficial_inlet(std::move(s))
                                    : GasBoundary::velocity_inlet(std::move(s));
    }
  }
  const Params t = p.section("time");
  o.time_scheme =
      t.string("scheme") == "implicit-euler" ? TimeScheme::implicit_euler : TimeScheme::crank_nicolson;
  o.dt = t.real("dt");
  o.adaptive_dt = t.boolean("adaptive");
  o.cfl = t.real("cfl");
  const std::string c = p.string("convection");
  o.convection = c == "upwind"     ? ConvectionScheme::upwind
                 : c == "van-leer" ? ConvectionScheme::van_leer
                 : c == "minmod"   ? ConvectionScheme::minmod
                                   : ConvectionScheme::central;
  o.n_correctors = static_cast<int>(p.integer("n_correctors"));
  o.momentum_tolerance = p.real("momentum_tolerance");
  o.max_momentum_sweeps = static_cast<int>(p.integer("max_momentum_sweeps"));
  o.pressure = pressure_solver_options(p.section("pressure_solver"));
  const auto problems = o.validate();
  if (!problems.empty()) {
    std::string m = p.where("boundaries") + ":";
    for (const auto& s : problems) m += " " + s + ";";
    throw ParamError(m);
  }
  return o;
}

std::unique_ptr<GasSolver> make_gas_solver(const Params& p, const Box& domain, MPI_Comm comm,
                                           double fixed_dt) {
  GasOptions o = gas_options(p);
  if (fixed_dt > 0.0) {
    o.dt = fixed_dt;
    o.adaptive_dt = false;
  }
  const auto cells = p.reals("cells");
  int n[3];
  for (int d = 0; d < 3; ++d) {
    if (!(cells[d] >= 1.0) || cells[d] != std::floor(cells[d]) || cells[d] > 1e7)
      throw ParamError(p.where("cells") + ": cell counts must be positive integers");
    n[d] = static_cast<int>(cells[d]);
    const bool periodic = o.boundaries[2 * d].type == GasBoundaryType::periodic;
    if (periodic != domain.periodic[static_cast<std::size_t>(d)])
      throw ParamError(p.where("boundaries") + ": direction " + std::string(1, "xyz"[d]) +
                       (periodic ? " is periodic for the gas but not for the domain"
                                 : " is periodic for the domain but not for the gas"));
  }
  // Before the grid allocates: about 60 doubles per cell in the fields, the
  // PISO work arrays, the 7-point matrix and its multigrid hierarchy.
  constexpr double kBytesPerCell = 500.0;
  const double total_cells = cells[0] * cells[1] * cells[2];
  try {
    io::check_memory("a gas grid of " + io::CsvWriter::number(total_cells) + " cells",
                     kBytesPerCell * total_cells);
  } catch (const std::invalid_argument& e) {
    throw ParamError(p.where("cells") + ": " + e.what());
  }
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  if (n[2] < 2 * ranks)
    throw ParamError(p.where("cells") + ": the gas grid needs at least 2 z-cells per MPI rank (" +
                     std::to_string(ranks) + " ranks)");
  const StructuredGrid grid(domain.lower, domain.length(), n[0], n[1], n[2], comm);
  return std::make_unique<GasSolver>(grid, o);
}

}  // namespace sqdem::gas
