#pragma once
// Deck section `coupling` of a CFD-DEM scene (a deck with `gas:` and
// `particles:`):
//
//   coupling:
//     drag: {model: holzer-sommerfeld}   # any drag plugin
//     voidage_scheme: dpvm
//     sub_boxes: [5, 5, 5]               # DPVM sub-boxes per particle (eq. 20)
//     dem_steps_per_gas_step: 0          # 0: round(gas.time.dt / dem dt)
//     voidage_floor: 0.25
//     particles: moving                  # or fixed (packed beds)
//     pressure_gradient_force: true
#include "sqdem/coupling/cfd_dem_coupler.hpp"
#include "sqdem/params.hpp"
#include "sqdem/schema.hpp"

namespace sqdem::coupling {

Schema coupling_schema();

// Options from a validated section; dem_steps_per_gas_step is 0 when the
// deck asks for the automatic choice (the scene resolves it).
CouplingOptions coupling_options(const Params& section);

}  // namespace sqdem::coupling
