#pragma once
// The particles of a running scene as the run loop sees them (private to
// core/src/sim). On one rank the scene's own DemSolver. On several MPI
// ranks, from distribute() at the start of the run on, a DistributedDem
// built from the scene's start (assembled alike on every rank): each
// rank advances its own particles and ghost copies, and what the loop reads
// (monitor sums, particles for output and observers, checkpoints) is summed
// or gathered over the ranks, so it is the same as on one rank.
#include <memory>
#include <optional>
#include <vector>

#include "sqdem/coupling/cfd_dem_coupler.hpp"
#include "sqdem/dem/dem_solver.hpp"
#include "sqdem/io/checkpoint.hpp"
#include "sqdem/parallel/distributed_dem.hpp"
#include "scene.hpp"

namespace sqdem::sim {

class SceneParticles {
 public:
  explicit SceneParticles(Scene& scene) : replicated_(scene.solver), start_(scene.start) {}

  // Hands the particles to a DistributedDem over all ranks (collective; only
  // on more than one rank, where the scene has a SolverStart and no solver),
  // before anything else of the run: each rank builds only its own share.
  void distribute(const parallel::DistributedDemOptions& options);
  bool distributed() const { return distributed_ != nullptr; }
  const parallel::DistributedDem* distributed_dem() const { return distributed_.get(); }

  // This rank's solver (all particles until distribute()). Replaced at
  // migrations: ask again after every step.
  dem::DemSolver& local() { return distributed_ ? distributed_->local() : *replicated_; }
  const dem::DemSolver& local() const { return distributed_ ? distributed_->local() : *replicated_; }

  void step();  // collective once distributed
  std::size_t count() const {  // particles over all ranks
    return distributed_ ? distributed_->particles() : replicated_->state().size();
  }
  double time() const { return local().time(); }
  long steps() const { return local().steps(); }
  double dt() const { return local().dt(); }
  const dem::ShapeTable& shapes() const { return local().shapes(); }

  // Sums over every particle of every rank (collective once distributed).
  parallel::DistributedTotals totals() const;
  // Every particle, in id order once distributed (collective then).
  dem::ParticleState all_particles() const;
  // This rank's own particles (no ghosts; all of them on one rank): what it
  // writes of a collective snapshot, and what observers sample (they reduce
  // over the ranks themselves).
  dem::ParticleState owned_particles() const;
  // Particles and contact history for a checkpoint (collective once
  // distributed: then this rank's owned rows and the history by id they
  // own, after a migration, with the sub-domains, for a collective write;
  // the file restarts on any rank count, on the same one bit for bit).
  void fill_checkpoint(io::CheckpointData& c);
  // The sub-domains a distributed checkpoint was written with, if it was
  // written on `ranks` ranks (a restart starts from them).
  static std::vector<parallel::SubDomain> checkpoint_domains(const io::CheckpointData& c, int ranks);
  // What the coupler maps (collective steps once distributed).
  std::unique_ptr<coupling::CfdDemCoupler> make_coupler(gas::GasSolver& gas, std::shared_ptr<const DragLaw> drag,
                                                        const coupling::CouplingOptions& options);

  // New particles, the same on every rank (collective once distributed).
  void add_particles(const dem::ParticleState& more);
  void set_orifice_open_time(std::size_t wall, double time);

  // The repartitions since the last call (the same on every rank).
  std::vector<parallel::DistributedDem::Repartition> new_repartitions();

  // Run statistics over every rank (collective once distributed).
  long deleted() const;
  contact::ContactCounters counters() const;
  dem::DemTimers timers() const;
  long rebuilds() const;
  double max_overlap_fraction() const;

 private:
  std::unique_ptr<dem::DemSolver>& replicated_;
  std::optional<SolverStart>& start_;
  std::unique_ptr<parallel::DistributedDem> distributed_;
  std::size_t repartitions_logged_ = 0;
};

}  // namespace sqdem::sim
