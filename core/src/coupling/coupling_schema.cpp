#include "sqdem/coupling/coupling_schema.hpp"

#include <cmath>

namespace sqdem::coupling {

Schema coupling_schema() {
  const CouplingOptions d;
  Schema s("coupling", "gas-particle coupling of a CFD-DEM scene (paper sec. 2.3-2.5, Fig. 2)");
  s.model("drag", "drag", std::string("holzer-sommerfeld"),
          "drag law; phi_perp from the projected area normal to the slip velocity (eq. 17)");
  s.choice("voidage_scheme", "dpvm", {"dpvm"}, "divided particle volume method (eqs. 18-20)");
  s.reals("sub_boxes", 3,
          std::vector<double>{static_cast<double>(d.sub_boxes[0]), static_cast<double>(d.sub_boxes[1]),
                              static_cast<double>(d.sub_boxes[2])},
          "-", "DPVM sub-boxes of each particle's bounding box along body x, y, z (integers)")
      .range(1.0, 64.0);
  s.integer("dem_steps_per_gas_step", 0,
            "DEM sub-steps per gas step; 0: round(gas.time.dt / dem dt). The gas step is then exactly this "
            "many DEM steps")
      .at_least(0);
  s.real("voidage_floor", d.voidage_floor, "-",
         "cell voidage is clamped from below here (counted in the log)")
      .range(0.01, 0.9);
  s.choice("particles", "moving", {"moving", "fixed"},
           "moving: DEM sub-steps; fixed: particles held in place (packed beds)");
  s.boolean("pressure_gradient_force", d.pressure_gradient_force,
            "apply -V_p grad p to the particles (eq. 5; buoyancy included)");
  return s;
}

CouplingOptions coupling_options(const Params& p) {
  CouplingOptions o;
  const auto sub = p.reals("sub_boxes");
  for (std::size_t d = 0; d < 3; ++d) {
    if (sub[d] != std::floor(sub[d]))
      throw ParamError(p.where("sub_boxes") + ": sub-box counts must be integers");
    o.sub_boxes[d] = static_cast<int>(sub[d]);
  }
  o.dem_steps_per_gas_step = static_cast<int>(p.integer("dem_steps_per_gas_step"));
  o.voidage_floor = p.real("voidage_floor");
  o.move_particles = p.string("particles") == "moving";
  o.pressure_gradient_force = p.boolean("pressure_gradient_force");
  return o;
}

}  // namespace sqdem::coupling
