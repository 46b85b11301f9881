#pragma once
// The blow-up guard of a DEM run (deck `dem.guard`): a particle faster than
// the scene can make it, or an overlap deeper than a fraction of the
// particle size, stops the run instead of letting it go on with garbage.
// (Centres through walls and absurd coordinates are flagged by the DEM step
// itself, dem::BlowUpError.) The speed bound is derived from the deck:
//   v_supply = sqrt(2 |g| D) + v_initial + 3 v_inlet
// D the domain diagonal (a free fall over the whole box), v_initial the
// largest initial (insertion) speed, v_inlet the largest gas inlet speed
// (times 3: the interstitial speed of a bed at voidage ~0.35, and jets);
// the bound is speed_factor * max(v_supply, 0.1 m/s), or max_speed when
// given. Rotation counts as the surface speed |w| r of the bounding sphere.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sqdem/dem/dem_solver.hpp"
#include "sqdem/params.hpp"
#include "sqdem/schema.hpp"

namespace sqdem::sim {

Schema blow_up_guard_schema();

struct BlowUpGuardLimits {
  bool enabled = true;
  double max_speed = 0.0;    // [m/s]
  double max_overlap = 0.0;  // fraction of the smaller volume-equivalent diameter
  long check_every = 1;      // DEM steps between checks
  std::string speed_origin;  // how max_speed was found (for the report)
};

// The limits of the deck `root` (its dem.guard section and what supplies speed).
BlowUpGuardLimits blow_up_guard_limits(const Params& root);

// What a failed check found: the message and the particles concerned.
struct BlowUpFinding {
  std::string what;
  std::vector<std::int64_t> ids;
};

// One check of the current state; nothing when it is within the limits.
std::optional<BlowUpFinding> check_blow_up(const dem::DemSolver& solver, const BlowUpGuardLimits& limits);

}  // namespace sqdem::sim
