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
#include "sqdem/parallel/id_history.hpp"
#include "sqdem/observer.hpp"
#include "sqdem/params.hpp"
#include "sqdem/sim/dem_scene.hpp"

namespace sqdem::sim {

// What a DEM solver is built from: the scene's particles, models and
// clock, and a restart's contact history by particle id.
struct SolverStart {
  dem::ParticleState particles;  // with their forces and torques when `history` is set
  dem::ShapeTable shapes;
  std::vector<ContactMaterial> materials;
  std::shared_ptr<ContactLaw> law;
  std::vector<dem::Wall> walls;
  dem::DemOptions options;
  // A restart's contact history of the given particles (read from its
  // checkpoint when asked); empty without one.
  std::function<parallel::IdHistory(const std::vector<std::int64_t>& ids)> history;
  double time = 0.0;
  long steps = 0;
};

struct Scene {
  // On one rank the solver. On several, no solver is built for the whole
  // scene (it would cost every rank the memory of all particles):
  // `start` is what SceneParticles::distribute() builds each rank's from.
  std::unique_ptr<dem::DemSolver> solver;
  std::optional<SolverStart> start;
  dem::DemOptions options;  // the DEM step, box and list settings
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
