#pragma once
// Deck section `gas` of the gas phase: the schema (validation and docs) and
// the construction of a GasSolver from the validated section. The deck's
// scene assembly mounts gas_schema() as the optional `gas:` section and calls
// make_gas_solver() when it is present.
//
//   gas:
//     density: 1.2            # kg/m^3
//     viscosity: 1.8e-5       # Pa s
//     gravity: [0, 0, -9.81]  # m/s^2
//     cells: [21, 2, 84]      # grid cells along x, y, z
//     boundaries:
//       z_min: {type: inlet, schedule: [{time: 0, velocity: [0, 0, 0.5]}, {time: 1, velocity: [0, 0, 1.0]}]}
//       z_max: {type: outlet, pressure: 101325}
//       x_min: {type: wall}   # x_max, y_min, y_max likewise (default: wall)
//     time: {scheme: crank-nicolson, dt: 1e-4, adaptive: true, cfl: 0.5}
//     convection: central     # upwind, van-leer, minmod
//     n_correctors: 2
//     pressure_solver: {...}  # pressure_solver_schema()
#include <memory>

#include <mpi.h>

#include <sqdem/gas/gas_solver.hpp>
#include <sqdem/observer.hpp>
#include <sqdem/params.hpp>
#include <sqdem/schema.hpp>

namespace sqdem::gas {

Schema gas_schema();

// Options from a validated `gas` section; semantic problems (non-integer
// cell counts, unordered schedules, periodic on one face only, an inlet
// without an outlet) throw ParamError located at the offending key.
GasOptions gas_options(const Params& section);

// The grid over `domain` with gas.cells, and the solver. The domain's
// periodic flags must agree with the periodic boundaries (ParamError).
// fixed_dt > 0 replaces gas.time.dt with a fixed step (a CFD-DEM scene
// makes the gas step a whole number of DEM steps).
std::unique_ptr<GasSolver> make_gas_solver(const Params& section, const Box& domain, MPI_Comm comm,
                                           double fixed_dt = 0.0);

}  // namespace sqdem::gas
