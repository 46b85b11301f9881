#pragma once
// A particle scene as the deck describes it (private to core/src/sim):
// what scene_assembly.cpp builds from the deck (the DEM solver with its
// walls, shapes and first particles, the pours still to come, and for a
// CFD-DEM deck the gas solver, drag law and coupling options) and what the
// run loop of scene_run_dem_and_cfd_dem.cpp advances. The deck's schema of
// these sections is scene_schema.cpp; the public entry points are
// sqdem/sim/dem_scene.hpp.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "sqdem/coupling/cfd_dem_coupler.hpp"
#include "sqdem/dem/dem_solver.hpp"
#include "sqdem/dem/insertion.hpp"
#include "sqdem/io/checkpoint.hpp"
#include "sqdem/observer.hpp"
#include "sqdem/params.hpp"
#include "sqdem/sim/dem_scene.hpp"

namespace sqdem::sim {

struct Scene {
  std::unique_ptr<dem::DemSolver> solver;
  std::vector<std::string> material_names;
  struct Pour {
    Params group;
    dem::InsertionRequest request;
    int shape = 0, material = 0, colour = 0;
    double mass = 0.0;
    Vec3 inertia;
    std::size_t remaining = 0;
    double interval = 0.0, next = 0.0;
    int idle_rounds = 0;  // pours in a row that placed nothing
  };
  std::vector<Pour> pours;
  std::vector<std::pair<std::size_t, double>> orifices;  // wall index, open_at
  double rayleigh_time = 0.0;
  std::int64_t next_id = 0;
  std::mt19937_64 rng;
  // CFD-DEM (a `gas:` section): built before the run, coupled from the
  // start of the main phase (the bed fills and settles without gas).
  std::unique_ptr<gas::GasSolver> gas;
  std::shared_ptr<DragLaw> drag;
  coupling::CouplingOptions coupling;
};

struct PreparedDemScene {
  Scene scene;
  std::vector<std::unique_ptr<Observer>> observers;
  std::optional<io::CheckpointData> restart;
  std::string restart_file;                   // the file `restart` was read from
  std::optional<io::CheckpointData> initial;  // dem.initial_state: a bed settled by another run
};

// Inserts the pours due at `time`; returns how many particles are still to
// come (scene_assembly.cpp, beside the first insertion). The particles the
// new ones must miss come from `occupied_particles` (asked only when a pour
// is due: on several ranks it gathers them), the new ones go to `add`; the
// same on every rank (the insertion draws from the scene's one seed).
std::size_t pour_due(Scene& scene, double time, const dem::ShapeTable& shapes, const Box& box,
                     const std::function<dem::ParticleState()>& occupied_particles,
                     const std::function<void(const dem::ParticleState&)>& add);

}  // namespace sqdem::sim
