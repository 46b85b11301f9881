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
// whole state and the contact-history entries the receiver lacks (keyed by
// the id pair), and each rank's solver takes its new particles
// (DemSolver::replace_particles).
//
// Local particles are kept in id order and the solver never renumbers them
// (sort_every_rebuilds = 0), so the roles of a pair (A = the smaller id) are
// the same on every rank count and a migrated warm start is used as it was.
// Not yet: deletion below a height, insertion after the start, restart from
// a checkpoint, coupling to the gas (see the design note).
#include <mpi.h>

#include <memory>
#include <vector>

#include "sqdem/dem/dem_solver.hpp"
#include "sqdem/parallel/particle_partition.hpp"

namespace sqdem::parallel {

struct DistributedDemOptions {
  // Extra ghost range [m]: particles migrate when one moved margin / 2.
  double margin = 0.0;
  // Repartition at a migration when max / mean owned particles exceeds this.
  double imbalance_threshold = 1.25;
  // Sub-domains given (tests), one per rank; empty: Zoltan2 from the centres.
  std::vector<SubDomain> domains;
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

class DistributedDem {
 public:
  // `particles`: every particle, the same on every rank (as the insertion of
  // a deck makes them from the global seed).
  DistributedDem(const dem::ParticleState& particles, dem::ShapeTable shapes,
                 std::vector<ContactMaterial> materials, std::shared_ptr<ContactLaw> law,
                 std::vector<dem::Wall> walls, dem::DemOptions options, DistributedDemOptions parallel);
  ~DistributedDem();

  void step();  // collective
  double time() const { return solver_->time(); }
  long steps() const { return solver_->steps(); }
  // This rank's solver: owned and ghost particles (state().size() of them).
  const dem::DemSolver& local() const { return *solver_; }
  std::size_t owned() const { return owned_rows_.size(); }
  std::size_t ghosts() const { return solver_->state().size() - owned_rows_.size(); }
  const ParticlePartition& partition() const { return *partition_; }
  long migrations() const { return migrations_; }
  long repartitions() const { return repartitions_; }
  double ghost_range() const { return ghost_range_; }
  const DistributedDemTimers& timers() const { return timers_; }

  // Every owned particle of every rank on `root`, in id order (collective;
  // empty elsewhere): what snapshots and checkpoints write for now.
  dem::ParticleState gather(int root = 0) const;
  // Sum over the owned particles of all ranks [kg m/s] (collective).
  Vec3 momentum() const;

 private:
  void migrate();
  void refresh_ghosts();
  // history: the migrated contact history, forces and torques in `local`
  // (nullptr: computed, at the start).
  void build_solver(const dem::ParticleState& local, const dem::DemSolver::ContactHistory* history);
  void record_reference();
  double max_displacement() const;

  dem::ShapeTable shapes_;
  std::vector<ContactMaterial> materials_;
  std::shared_ptr<ContactLaw> law_;
  std::vector<dem::Wall> walls_;
  dem::DemOptions options_;
  DistributedDemOptions parallel_;
  int rank_ = 0, ranks_ = 1;
  double ghost_range_ = 0.0;
  std::unique_ptr<ParticlePartition> partition_;
  std::unique_ptr<dem::DemSolver> solver_;
  std::vector<std::size_t> owned_rows_;               // local rows owned here, in id order
  std::vector<std::vector<std::size_t>> ghost_send_;  // per rank: owned rows it holds as ghosts
  std::vector<std::vector<std::size_t>> ghost_recv_;  // per rank: local ghost rows it owns
  std::vector<Vec3> reference_;                       // unwrapped owned centres at the last migration
  // A migration's outgoing and incoming history, kept for their vectors' capacity.
  dem::DemSolver::ContactHistory leaving_, arriving_;
  long migrations_ = 0, repartitions_ = 0;
  DistributedDemTimers timers_;
};

}  // namespace sqdem::parallel
