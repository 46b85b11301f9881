#pragma once
// A drag study: C_D against Re_p for several drag laws, particle shapes and
// flow directions in the body frame (the crosswise sphericity follows from
// the projected area normal to the flow, paper eq. 17). Useful on its own
// for choosing a drag law, and the quick-start case of the foundation.
#include "sqdem/io/run_directory.hpp"
#include "sqdem/params.hpp"
#include "sqdem/registry.hpp"
#include "sqdem/schema.hpp"

namespace sqdem::sim {

Schema drag_study_schema();

// Everything run_drag_study() refuses, without writing: the Re_p range,
// each drag law built from its parameters, each shape, each direction.
// Throws located ParamErrors; `sqdem check` and `sqdem run` call it first.
void check_drag_study(const Params& study, Registry& registry);

// Writes monitors/drag_study.csv; returns the summary entries.
YAML::Node run_drag_study(const Params& study, Registry& registry, io::RunDirectory& run);

}  // namespace sqdem::sim
