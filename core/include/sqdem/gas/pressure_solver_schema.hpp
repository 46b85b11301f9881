#pragma once
// Deck section of the pressure solver's options: the schema (for
// validation and docs) and its mapping onto PressureSolverOptions. The gas
// section of a deck mounts it as `gas.pressure_solver`.
#include <sqdem/gas/pressure_solver.hpp>
#include <sqdem/params.hpp>
#include <sqdem/schema.hpp>

namespace sqdem::gas {

Schema pressure_solver_schema();

// Maps a validated section onto the options; cross-field problems found by
// PressureSolverOptions::validate() throw ParamError located at the section.
PressureSolverOptions pressure_solver_options(const Params& section);

}  // namespace sqdem::gas
