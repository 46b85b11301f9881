#pragma once
// One DEM time step (DESIGN.md "One coupled step", step 1):
//   half kick + drift (integrator), periodic wrap,
//   broad phase (rebuilt when a particle moved more than skin/2),
//   narrow phase per candidate pair, wall contacts,
//   contact law (plugin) -> forces and torques (eq. 9 lever arms), in one
//   fused kernel per kind when the law offers it (ContactLaw::compute_fused),
//   external forces (e.g. drag from the coupling), half kick.
// Contact history (tangential springs and the narrow phase's warm start)
// is keyed by particle-id pairs, so it survives rebuilds and deletions.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqdem/contact/contact_geometry.hpp"
#include "sqdem/contact/superquadric_contact.hpp"
#include "sqdem/contact_law.hpp"
#include "sqdem/dem/particle_state.hpp"
#include "sqdem/dem/shape_table.hpp"
#include "sqdem/dem/walls.hpp"
#include "sqdem/io/checkpoint.hpp"
#include "sqdem/observer.hpp"
#include "sqdem/plugin/candidate_pair.hpp"

namespace sqdem::dem {

struct DemOptions {
  double dt = 0.0;                    // [s]
  Vec3 gravity{0.0, 0.0, -9.81};      // [m/s^2]
  double skin = 0.0;                  // broad-phase skin [m]
  Box box;                            // periodic directions wrap; others only bound the cell list
  double delete_below_z = -INFINITY;  // particles whose centre falls below are removed [m]
  // Spatial sort (DemSolver::spatial_sort_due): particles are renumbered
  // along a Morton curve every sort_every_rebuilds-th neighbour rebuild
  // (0 = never) in scenes of at least sort_min_particles.
  long sort_every_rebuilds = 8;
  std::size_t sort_min_particles = 1024;
  contact::NewtonOptions newton;
};

// Wall-clock seconds spent in each part of the step (summed over steps).
// broad: rebuild checks and rebuilds (history carried over included);
// narrow: contact detection by the narrow phase and the wall contacts
// (other shapes), or for all-sphere scenes on the batched path the gather
// scan, which computes the sphere contacts and their kinematics in one
// pass; forces: the contact law's fused kernels (for all-sphere scenes they
// compute the sphere contacts too, so narrow stays 0), or on the batched
// path the gather from the narrow-phase results, compute() and the
// scatter; integration: both half kicks, the drift and the wrap.
struct DemTimers {
  double broad = 0.0, narrow = 0.0, forces = 0.0, integration = 0.0;
};

// A step produced a state no physics can: a centre went through the solid
// part of a wall, or a coordinate is not finite or absurdly far from the box
// (the kernel flags it, step() throws this with the first particle's id).
class BlowUpError : public std::runtime_error {
 public:
  BlowUpError(const std::string& what, std::vector<std::int64_t> ids, long step);
  const std::vector<std::int64_t>& particle_ids() const { return ids_; }
  long step() const { return step_; }

 private:
  std::vector<std::int64_t> ids_;
  long step_;
};

// Host copy of particles for observers and output (DemSolver::frame() of
// its own; a distributed run's gathered particles).
ParticleFrameData particle_frame(const ParticleState& state, const ShapeTable& shapes, const Box& box,
                                 double time, long step);

// A pair entry with something a new list should carry: a converged warm
// start, a separation certificate or a tangential spring.
bool carries_history(const contact::PairState& state, const Vec3& spring);

// The pair history is stored as raw words, so a checkpoint records the
// layout it was written with (DemSolver::history(), "dem_history_layout"):
// sizes and field offsets of the stored structs. A build whose layout
// differs refuses it instead of reading shifted fields.
std::vector<std::int64_t> history_layout();

class DemSolver {
 public:
  // Contact history by particle index (contact_history(),
  // replace_particles()): the pair entries with something to carry (a
  // converged warm start, a separation certificate or a tangential spring)
  // and the wall springs. A pair listed twice: its first entry counts.
  struct ContactHistory {
    std::vector<contact::CandidatePair> pairs;  // particle indices i < j
    std::vector<contact::PairState> state;      // per pair
    std::vector<Vec3> spring;                   // per pair: tangential spring of A relative to B
    std::vector<Vec3> wall_spring;              // per particle and wall, index i * walls + w; empty: none
  };

  // Builds the neighbour list and computes the forces of the state (the
  // first half kick uses them). The clock starts at `time`, `steps` (a
  // restart's or a migration's): those forces see the walls as they are
  // then (an orifice open).
  DemSolver(ParticleState state, ShapeTable shapes, std::vector<ContactMaterial> materials,
            std::shared_ptr<ContactLaw> law, std::vector<Wall> walls, const DemOptions& options,
            double time = 0.0, long steps = 0);
  ~DemSolver();

  void step();
  double time() const { return time_; }
  long steps() const { return steps_; }
  double dt() const { return options_.dt; }
  const DemOptions& options() const { return options_; }
  ParticleState& state() { return state_; }
  const ParticleState& state() const { return state_; }
  const ShapeTable& shapes() const { return shapes_; }
  std::vector<Wall>& walls() { return walls_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const std::vector<ContactMaterial>& materials() const { return materials_; }
  const std::shared_ptr<ContactLaw>& law() const { return law_; }
  // Added to the contact forces every step until changed (drag, pressure gradient) [N].
  Kokkos::View<Vec3*> external_force() const { return external_force_; }

  // Kinetic energies [J]: translational and rotational.
  double translational_energy() const;
  double rotational_energy() const;
  // Contacts of the last force computation: particle pairs and particle-wall.
  long contacts() const;
  long wall_contacts() const;
  const contact::ContactCounters& counters() const { return counters_; }
  long rebuilds() const { return rebuilds_; }
  // Rebuilds whose list was trimmed by shape, and the candidates it dropped
  // in all (candidate_filter.hpp; DemSolver::trim_candidates decides when).
  long trimmed_rebuilds() const { return trimmed_rebuilds_; }
  long trimmed_pairs() const { return trimmed_pairs_; }
  // Particles whose movement would have expired the list but that had
  // nobody near but their listed partners: given new reference positions
  // instead of a rebuild (CellListBroadPhase::reset_clear_movers).
  long mover_resets() const { return mover_resets_; }
  // Rebuilds that renumbered the particles along a Morton curve first
  // (DemOptions::sort_every_rebuilds): indices are not stable over a run;
  // state().id is.
  long spatial_sorts() const { return spatial_sorts_; }
  // Time integral over all steps so far of the force the particles exert on
  // the walls, summed over walls [N s]: its change over a window is the mean
  // wall load, which closes momentum balances (accumulated in the contact
  // scatter; read on demand).
  Vec3 wall_impulse() const;
  // The same per wall, and set (a distributed run gathers the ranks' sums).
  std::vector<Vec3> wall_impulses() const;
  void set_wall_impulses(const std::vector<Vec3>& per_wall);
  // Total linear momentum of the particles [kg m/s].
  Vec3 momentum() const;
  // The rows whose particle counts in the totals above (energies, momentum,
  // contacts: a pair by its lower row; wall contacts and the wall impulse
  // from now on): a rank's own particles, not its ghost copies of another
  // rank's (parallel/distributed_dem.hpp). One flag per row, kept through
  // deletions; an empty view (the default) counts every row.
  void set_counted(Kokkos::View<const bool*> counted);
  long deleted() const { return deleted_; }
  // The largest overlap of the current contacts as a fraction of the
  // smaller volume-equivalent diameter, with the particles' ids (id_b = -1
  // and `wall` set for a wall contact). A pass over the candidate pairs
  // and wall slots: for the blow-up guard, not for every step.
  struct Overlap {
    double fraction = 0.0;
    std::int64_t id_a = -1, id_b = -1;
    int wall = -1;
  };
  Overlap max_overlap() const;
  const DemTimers& timers() const { return timers_; }
  // Host copy for observers and output.
  ParticleFrameData frame() const;

  // Appends particles (host arrays of the new ones, same layout as the
  // state) and rebuilds the neighbour list. Their ids must be new.
  void add_particles(const ParticleState& more);

  // Contact history and neighbour list as checkpoint arrays, and back: with
  // the particle state (forces included) this is all a step reads, so a
  // restored solver continues bit for bit as an uninterrupted one.
  std::vector<io::ExtraArray> history() const;
  void restore_history(const io::CheckpointData& checkpoint);
  // The entries of the current list a rebuild would carry, and the wall
  // springs, into `into` (host copies; its vectors keep their capacity, so
  // a caller that asks often keeps one).
  void contact_history(ContactHistory& into) const;
  // Replaces every particle by `state`, whose forces and torques are the
  // ones the next step's first half kick uses (none are computed here), with
  // `history` by index into it: particles migrated between MPI ranks
  // (parallel/distributed_dem.cpp). Builds a new neighbour list as a rebuild
  // does (same buffers, same trim schedule, no spatial sort) and gives each
  // listed pair its entry of `history`; the others start cold and entries
  // of pairs not listed are dropped. A carried gap (PairState::gap_budget)
  // was measured against the travel of the particles as numbered before, so
  // it is cleared. External forces are zeroed. Clock, counters, timers and
  // the wall impulse go on; contacts() counts from the next step. `passive`:
  // the new particles' flags (set_passive), empty: none passive.
  void replace_particles(ParticleState state, const ContactHistory& history,
                         const std::vector<char>& passive = {});
  // One flag per particle (empty: none): pairs of two passive particles are
  // left out of the neighbour list, so their contacts are not computed and
  // the passive particles' forces lack them. For ghost copies of particles
  // owned on other MPI ranks, whose state the owners overwrite after every
  // step: only their pairs with the particles owned here matter. Rebuilds
  // the list (carrying its history). Flags follow renumbering; appended
  // particles are not passive.
  void set_passive(const std::vector<char>& passive);

  // Restores time and step (restart); the state is set through state().
  void set_clock(double time, long steps) {
    time_ = time;
    steps_ = steps;
  }

 private:
  struct Impl;
  void compute_forces();
  void upload_walls();  // the device copy of walls_ (an orifice may have opened)
  // may_sort: not at construction (restarts restore on its order). The
  // history carried into the new list is the old list's, or `carried`
  // (replace_particles()).
  void rebuild_neighbours(bool may_sort, const ContactHistory* carried = nullptr);
  std::vector<std::int64_t> gap_travel_words() const;
  void restore_gap_travel(const io::CheckpointData& checkpoint);
  void upload_passive(const std::vector<char>& passive);
  void drop_passive_pairs();           // after a build (set_passive)
  void trim_candidates();              // after a build, scenes with non-spheres (candidate_filter.hpp)
  void extend_pair_arrays(int added);  // after the broad phase appended `added` pairs
  void delete_fallen(std::vector<std::size_t>& kept);  // kept: new -> old index, empty if none deleted
  bool spatial_sort_due() const;
  std::vector<std::size_t> cell_order() const;  // new -> old index along a Morton curve of cells
  void reorder_particles(const std::vector<std::size_t>& source);
  std::pair<long, long> counted_contacts() const;  // pairs, wall slots (set_counted)
  ParticleState state_;
  ShapeTable shapes_;
  std::vector<ContactMaterial> materials_;
  std::shared_ptr<ContactLaw> law_;
  std::vector<Wall> walls_;
  DemOptions options_;
  Kokkos::View<Vec3*> external_force_;
  Kokkos::View<bool*> counted_;  // empty: every row counts (set_counted)
  std::unique_ptr<Impl> impl_;
  double time_ = 0.0;
  long steps_ = 0;
  bool all_spheres_ = false;  // every shape a sphere: the gather computes the contacts itself
  long last_contacts_ = 0, last_wall_contacts_ = 0, rebuilds_ = 0, deleted_ = 0;
  long trimmed_rebuilds_ = 0, trimmed_pairs_ = 0, mover_resets_ = 0, spatial_sorts_ = 0;
  contact::ContactCounters counters_;
  DemTimers timers_;
};

}  // namespace sqdem::dem
