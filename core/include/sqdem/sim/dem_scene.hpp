#pragma once
// A DEM or CFD-DEM scene from a deck: materials, domain, walls, particle
// groups, contact law and time step (and gas and coupling), assembled into
// a DemSolver (core/src/sim/scene_assembly.cpp, schema scene_schema.cpp);
// and the run of it: fill and settle, then the main phase with monitors,
// observers, snapshots and checkpoints (scene_run_dem_and_cfd_dem.cpp).
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "sqdem/dem/dem_solver.hpp"
#include "sqdem/io/run_directory.hpp"
#include "sqdem/params.hpp"
#include "sqdem/registry.hpp"
#include "sqdem/schema.hpp"

namespace sqdem::sim {

// Adds the DEM sections (materials, domain, walls, particles, contact, dem,
// output, observers) to the deck schema.
void add_dem_schema(Schema& deck);

// True when the deck describes a DEM scene (it has particles).
bool has_dem_scene(const Params& root);

// Everything built from the deck before a run directory is touched:
// materials, walls, shapes, the first insertion, the contact law and the
// observers. Problems found here (a region too small, an unknown material)
// are ParamErrors located in the deck.
// With `restart_from` (a checkpoint file) the scene is rebuilt from it
// instead of inserting particles, and the run continues its main phase.
struct PreparedDemScene;
std::shared_ptr<PreparedDemScene> prepare_dem_scene(const Params& root, Registry& registry,
                                                    const std::string& restart_from = "");

// Thrown when SIGINT/SIGTERM stopped a run after writing a checkpoint.
struct RunInterrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Thrown when the blow-up guard stopped a run (sim/blow_up_guard.hpp): the
// message has the step, the particles and the likely cause.
struct RunBlewUp : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Thrown by a restart from the checkpoint at the end of the main phase:
// nothing is left to run and nothing was changed.
struct RunComplete : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Runs a prepared scene; returns its summary entries. Progress goes to the log.
YAML::Node run_dem_scene(PreparedDemScene& scene, const Params& root, io::RunDirectory& run);

}  // namespace sqdem::sim
