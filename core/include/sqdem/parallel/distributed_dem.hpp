#pragma once
// DEM on many MPI ranks (issue 16; the design is docs/distributed-dem.md).
// Each rank owns the particles whose centres its sub-domain
// (ParticlePartition, Zoltan2) held at the last migration and keeps ghost
// copies of every particle within the ghost range of its sub-domain
// (largest bounding diameter + skin + margin, periodic images included). A
// rank's DemSolver advances owned and ghost particles together, so a pair
// across a boundary is computed by both owners with the same inputs (no
// reverse communication of forces; pairs of two ghosts are not computed);
// after each step the owners' states overwrite the ghosts (forward
// communication). When any particle has moved more than margin / 2 since
// the last migration, particles migrate to their new owners with their
// whole state and every contact-history entry (keyed by the id pair,
// id_history.hpp), and each rank's solver takes its new particles
// (DemSolver::replace_particles).
//
// Local particles are kept in id order and the solver never renumbers them
// (sort_every_rebuilds = 0), so the roles of a pair (A = the smaller id) are
// the same on every rank count and a migrated warm start is used as it was.
// Particles below DemOptions::delete_below_z are deleted on every rank that
// holds them (the same bits decide), then the particles migrate. Pours:
// add_particles(). A scene gives every rank all its particles alike (from
// the one seed, or a checkpoint) and each keeps its share; a checkpoint's
// contact history is asked for only the particles a rank holds.
#include <mpi.h>

#include <functional>
#include <memory>
#include <vector>

#include "sqdem/dem/dem_solver.hpp"
#include "sqdem/parallel/id_history.hpp"
#include "sqdem/parallel/particle_partition.hpp"

namespace sqdem::parallel {

struct DistributedDemOptions {
  // Extra ghost range [m]: particles migrate when one moved margin / 2.
  double margin = 0.0;
  // With a positive value, the margin is redrawn at each migration so that
  // the fastest particle needs about this many steps to move margin / 2
  // (within [margin, 8 margin]): fast fills and discharges migrate less.
  int steps_per_migration = 0;
  // Repartition at a migration when max / mean owned particles exceeds this.
  double imbalance_threshold = 1.25;
  // Sub-domains given (tests), one per rank, kept; empty: Zoltan2 from the centres.
  std::vector<SubDomain> domains;
  // The first sub-domains only (a restart's, so it continues as the run it
  // came from), redrawn at migrations as Zoltan2's; empty: Zoltan2.
  std::vector<SubDomain> start_domains;
  MPI_Comm comm = MPI_COMM_WORLD;
};

// Wall-clock seconds of this rank in each part of step() (summed), and the
// bytes it sent to other ranks.
struct DistributedDemTimers {
  double dem = 0.0;        // the local DemSolver's step
  double ghosts = 0.0;     // the ghost refresh, with the displacement check
  double migration = 0.0;  // migrations, repartitions and the solver rebuilds
  double bytes_sent = 0.0;
};

// Sums over the owned particles of all ranks (collective; the same on every rank).
struct DistributedTotals {
  std::size_t particles = 0;
  double translational_energy = 0.0, rotational_energy = 0.0;  // [J]
  double rms_speed = 0.0;                                      // [m/s]
  Vec3 momentum, wall_impulse;                                 // [kg m/s], [N s]
  long contacts = 0, wall_contacts = 0;
};

// Every particle in id order with its contact history by id, on every rank:
// what checkpoints, snapshots and observers read.
struct GatheredParticles {
  dem::ParticleState particles{0};
  IdHistory history;
};

class DistributedDem {
 public:
  // The contact history of the particles with the given ids (sorted), e.g.
  // read from a checkpoint: asked once the ranks know which they hold, so
  // no rank builds every particle's.
  using HistorySource = std::function<IdHistory(const std::vector<std::int64_t>& ids)>;
  // `particles`: every particle, the same on every rank (as the insertion of
  // a deck makes them from the global seed). `history` (optional) is theirs
  // by id; the clock starts at `time`, `steps`, and with a history the forces
  // in `particles` are kept.
  DistributedDem(const dem::ParticleState& particles, dem::ShapeTable shapes,
                 std::vector<ContactMaterial> materials, std::shared_ptr<ContactLaw> law,
                 std::vector<dem::Wall> walls, dem::DemOptions options, DistributedDemOptions parallel,
                 const HistorySource& history = {}, double time = 0.0, long steps = 0);
  ~DistributedDem();

  void step();  // collective
  // New particles, the same on every rank (a pour decided from the global
  // seed; ids new and above every id present): each rank takes the ones it
  // owns, and they migrate to where they are ghosts (collective).
  void add_particles(const dem::ParticleState& more);
  // An orifice of wall `wall` opens at `time` (every solver from now on).
  void set_orifice_open_time(std::size_t wall, double time);
  // Migrates now (collective): a checkpoint is written right after one, so
  // that a restart, which builds its solvers as a migration does, continues
  // bit for bit on the same rank count.
  // The wall impulse, a running sum per rank, is gathered on rank 0, as a
  // restart starts it.
  void migrate_now();
  double time() const { return solver_->time(); }
  long steps() const { return solver_->steps(); }
  double dt() const { return solver_->dt(); }
  // This rank's solver: owned and ghost particles (state().size() of them).
  // It is replaced at every migration: do not keep the reference.
  const dem::DemSolver& local() const { return *solver_; }
  dem::DemSolver& local() { return *solver_; }
  // Per local row: owned here (the coupling maps only these to the gas).
  Kokkos::View<const bool*> owned_flags() const { return owned_flag_; }
  MPI_Comm comm() const { return parallel_.comm; }
  std::size_t owned() const { return owned_rows_.size(); }
  std::size_t particles() const { return particles_; }  // over all ranks
  std::size_t ghosts() const { return solver_->state().size() - owned_rows_.size(); }
  const ParticlePartition& partition() const { return *partition_; }
  long migrations() const { return migrations_; }
  long repartitions() const { return repartitions_; }
  // Every repartition: when, and the most particles a rank owned over the
  // mean before and after it.
  struct Repartition {
    double time, imbalance_before, imbalance_after;
  };
  const std::vector<Repartition>& repartition_log() const { return repartition_log_; }
  double ghost_range() const { return ghost_range_; }
  double margin() const { return margin_; }  // the present one
  const DistributedDemTimers& timers() const { return timers_; }

  // Every owned particle of every rank on `root`, in id order (collective;
  // empty elsewhere).
  dem::ParticleState gather(int root = 0) const;
  // Every particle, and with `with_history` its contact history, on every
  // rank (collective).
  GatheredParticles gather_all(bool with_history = true) const;
  // This rank's owned particles (id order) and the history they own: their
  // wall springs and held forces, each pair once over the ranks (on the rank
  // that owns its lower id), the wall impulse summed over the ranks
  // (collective): a rank's part of a collective checkpoint.
  GatheredParticles owned_part() const;
  dem::ParticleState owned_particles() const;  // this rank's owned rows, id order
  // Sum over the owned particles of all ranks [kg m/s] (collective).
  Vec3 momentum() const;
  DistributedTotals totals() const;  // collective
  // Over all ranks and every solver of the run so far (collective).
  contact::ContactCounters counters() const;
  dem::DemTimers dem_timers() const;  // summed over ranks
  long rebuilds() const;
  long deleted() const;  // particles deleted below delete_below_z

 private:
  // fresh: a new solver, as a restart builds it (at checkpoints), instead of
  // the present one taking the particles.
  void migrate(bool fresh = false);
  void refresh_ghosts();
  void build_solver(const dem::ParticleState& arrived, const IdHistory* history, double time, long steps,
                    bool fresh = false);
  void count_particles();     // particles_ from the owned counts (collective)
  double imbalance() const;  // most owned particles over the mean (collective)
  // margin_ and ghost_range_ from the fastest of `rows` of `state` (collective).
  void choose_margin(const dem::ParticleState& state, const std::vector<std::size_t>& rows);
  void rows_after_deletion();
  void set_owned_flags();
  void record_reference();
  double max_displacement() const;

  dem::ShapeTable shapes_;
  std::vector<ContactMaterial> materials_;
  std::shared_ptr<ContactLaw> law_;
  std::vector<dem::Wall> walls_;
  dem::DemOptions options_;
  DistributedDemOptions parallel_;
  int rank_ = 0, ranks_ = 1;
  double ghost_range_ = 0.0, margin_ = 0.0;
  std::unique_ptr<ParticlePartition> partition_;
  std::unique_ptr<dem::DemSolver> solver_;
  std::vector<std::size_t> owned_rows_;               // local rows owned here, in id order
  std::vector<std::int64_t> owned_ids_;               // their ids
  Kokkos::View<bool*> owned_flag_;                    // per local row
  std::vector<std::vector<std::size_t>> ghost_send_;  // per rank: owned rows it holds as ghosts
  std::vector<std::vector<std::size_t>> ghost_recv_;  // per rank: local ghost rows it owns
  std::vector<Vec3> reference_;                       // unwrapped owned centres at the last migration
  long migrations_ = 0, repartitions_ = 0;
  std::vector<Repartition> repartition_log_;
  // A rebuilt solver knows no contacts until it steps: the counts of the
  // one it replaced (the same particles, the same contacts) until then.
  bool counts_carried_ = false;
  long carried_contacts_ = 0, carried_wall_contacts_ = 0;
  long deleted_ = 0;         // owned particles deleted on this rank
  std::size_t particles_ = 0;  // over all ranks
  // Of the solvers this rank replaced (at checkpoints).
  contact::ContactCounters retired_counters_;
  dem::DemTimers retired_timers_;
  long retired_rebuilds_ = 0;
  DistributedDemTimers timers_;
};

}  // namespace sqdem::parallel
