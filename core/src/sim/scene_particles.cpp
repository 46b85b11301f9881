#include "scene_particles.hpp"

#include <mpi.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>

#include "sqdem/parallel/particle_exchange.hpp"

namespace sqdem::sim {

void SceneParticles::distribute(const parallel::DistributedDemOptions& options) {
  if (!start_) throw std::logic_error("SceneParticles::distribute: the scene was assembled for one rank");
  SolverStart& s = *start_;
  distributed_ = std::make_unique<parallel::DistributedDem>(s.particles, s.shapes, s.materials, s.law, s.walls,
                                                            s.options, options, s.history, s.time, s.steps);
  start_.reset();
}

void SceneParticles::step() {
  if (distributed_)
    distributed_->step();
  else
    replicated_->step();
}

parallel::DistributedTotals SceneParticles::totals() const {
  if (distributed_) return distributed_->totals();
  const dem::DemSolver& s = *replicated_;
  parallel::DistributedTotals t;
  t.particles = s.state().size();
  t.translational_energy = s.translational_energy();
  t.rotational_energy = s.rotational_energy();
  t.momentum = s.momentum();
  t.wall_impulse = s.wall_impulse();
  t.contacts = s.contacts();
  t.wall_contacts = s.wall_contacts();
  const auto v = s.state().velocity;
  double sum = 0.0;
  Kokkos::parallel_reduce(
      "sqdem::sim::speed2", v.extent(0), KOKKOS_LAMBDA(const int i, double& acc) { acc += norm2(v(i)); }, sum);
  t.rms_speed = t.particles > 0 ? std::sqrt(sum / static_cast<double>(t.particles)) : 0.0;
  return t;
}

dem::ParticleState SceneParticles::all_particles() const {
  return distributed_ ? distributed_->gather_all(false).particles : replicated_->state();
}

dem::ParticleState SceneParticles::owned_particles() const {
  return distributed_ ? distributed_->owned_particles() : replicated_->state();
}

void SceneParticles::fill_checkpoint(io::CheckpointData& c) {
  c.time = time();
  c.step = steps();
  if (!distributed_) {
    c.particles = replicated_->state();
    c.extras = replicated_->history();
    return;
  }
  distributed_->migrate_now();
  // Each rank its own rows (a collective write places them rank after rank).
  parallel::GatheredParticles g = distributed_->owned_part();
  c.particles = std::move(g.particles);
  c.particles_by_rank = true;
  c.extras = parallel::history_arrays(g.history);
  for (auto& a : c.extras) {
    if (a.name == "id_history_walls") {
      // The wall count of the rows' springs: a rank that owns none says 0.
      std::int64_t walls = a.as_integers().at(0);
      MPI_Allreduce(MPI_IN_PLACE, &walls, 1, MPI_INT64_T, MPI_MAX, distributed_->comm());
      a.values = std::vector<std::int64_t>{walls};
    } else if (a.name != "id_history_wall_impulse") {  // summed over the ranks: the same on every rank
      a.spread = io::ExtraArray::Spread::rows;
    }
  }
  // The byte layout of the stored PairState: a build with another refuses the file.
  for (auto& a : distributed_->local().history())
    if (a.name == "dem_history_layout") c.extras.push_back(std::move(a));
  const parallel::ParticlePartition& p = distributed_->partition();
  std::vector<double> boxes;
  for (int r = 0; r < p.parts(); ++r)
    for (const Vec3& corner : {p.domain(r).lower, p.domain(r).upper}) boxes.insert(boxes.end(), {corner.x, corner.y, corner.z});
  c.extras.push_back(io::ExtraArray::doubles("distributed_domains", {static_cast<std::size_t>(p.parts()), 6},
                                             std::move(boxes)));
}

std::vector<parallel::SubDomain> SceneParticles::checkpoint_domains(const io::CheckpointData& c, int ranks) {
  const io::ExtraArray* a = c.find_extra("distributed_domains");
  if (!a || a->shape.size() != 2 || a->shape[0] != static_cast<std::size_t>(ranks) || a->shape[1] != 6) return {};
  const auto& v = a->as_doubles();
  std::vector<parallel::SubDomain> out(static_cast<std::size_t>(ranks));
  for (std::size_t r = 0; r < out.size(); ++r) {
    out[r].lower = {v[6 * r], v[6 * r + 1], v[6 * r + 2]};
    out[r].upper = {v[6 * r + 3], v[6 * r + 4], v[6 * r + 5]};
  }
  return out;
}

std::unique_ptr<coupling::CfdDemCoupler> SceneParticles::make_coupler(gas::GasSolver& gas,
                                                                      std::shared_ptr<const DragLaw> drag,
                                                                      const coupling::CouplingOptions& options) {
  if (!distributed_) return std::make_unique<coupling::CfdDemCoupler>(gas, *replicated_, std::move(drag), options);
  parallel::DistributedDem* d = distributed_.get();
  coupling::DistributedParticles p{[d]() -> dem::DemSolver& { return d->local(); }, [d] { d->step(); },
                                   [d] { return d->owned_flags(); }, d->comm()};
  return std::make_unique<coupling::CfdDemCoupler>(gas, std::move(p), std::move(drag), options);
}

void SceneParticles::add_particles(const dem::ParticleState& more) {
  if (distributed_)
    distributed_->add_particles(more);
  else
    replicated_->add_particles(more);
}

void SceneParticles::set_orifice_open_time(std::size_t wall, double time) {
  if (distributed_)
    distributed_->set_orifice_open_time(wall, time);
  else
    replicated_->walls().at(wall).orifice_open_time = time;
}

std::vector<parallel::DistributedDem::Repartition> SceneParticles::new_repartitions() {
  if (!distributed_) return {};
  const auto& all = distributed_->repartition_log();
  std::vector<parallel::DistributedDem::Repartition> fresh(all.begin() + static_cast<std::ptrdiff_t>(repartitions_logged_),
                                                           all.end());
  repartitions_logged_ = all.size();
  return fresh;
}

long SceneParticles::deleted() const { return distributed_ ? distributed_->deleted() : replicated_->deleted(); }

contact::ContactCounters SceneParticles::counters() const {
  return distributed_ ? distributed_->counters() : replicated_->counters();
}

dem::DemTimers SceneParticles::timers() const {
  return distributed_ ? distributed_->dem_timers() : replicated_->timers();
}

long SceneParticles::rebuilds() const { return distributed_ ? distributed_->rebuilds() : replicated_->rebuilds(); }

double SceneParticles::max_overlap_fraction() const {
  double f = local().max_overlap().fraction;
  if (distributed_) MPI_Allreduce(MPI_IN_PLACE, &f, 1, MPI_DOUBLE, MPI_MAX, distributed_->comm());
  return f;
}

}  // namespace sqdem::sim
