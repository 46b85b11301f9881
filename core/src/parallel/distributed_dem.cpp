#include "sqdem/parallel/distributed_dem.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iterator>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "sqdem/contact/contact_geometry.hpp"
#include "sqdem/parallel/particle_exchange.hpp"
#include "sqdem/plugin/candidate_pair.hpp"

namespace sqdem::parallel {

namespace {

// The rows of `state` in id order, as a new state.
dem::ParticleState sorted_by_id(const dem::ParticleState& state) {
  const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.id);
  std::vector<std::size_t> order(state.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return id(a) < id(b); });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (id(order[k]) == id(order[k - 1]))
      throw std::runtime_error("particle id " + std::to_string(id(order[k])) + " arrived twice on one rank");
  return unpack_particles(pack_particles(state, order), order.size());
}

double bounding_diameter(const dem::ShapeTable& shapes) {
  double r = 0.0;
  for (const auto& p : shapes.properties) r = std::max(r, p.bounding_radius);
  return 2.0 * r;
}

}  // namespace

DistributedDem::DistributedDem(const dem::ParticleState& particles, dem::ShapeTable shapes,
                               std::vector<ContactMaterial> materials, std::shared_ptr<ContactLaw> law,
                               std::vector<dem::Wall> walls, dem::DemOptions options,
                               DistributedDemOptions parallel, const HistorySource& history, double time,
                               long steps)
    : shapes_(std::move(shapes)),
      materials_(std::move(materials)),
      law_(std::move(law)),
      walls_(std::move(walls)),
      options_(options),
      parallel_(parallel) {
  MPI_Comm_rank(parallel_.comm, &rank_);
  MPI_Comm_size(parallel_.comm, &ranks_);
  if (!(parallel_.margin > 0.0))
    throw std::invalid_argument("distributed DEM: the migration margin must be > 0");
  // Local rows stay in id order: the roles of a pair are then the same on any rank count.
  options_.sort_every_rebuilds = 0;
  const dem::ParticleState all = sorted_by_id(particles);
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.position);
  {
    std::vector<std::size_t> every(all.size());
    std::iota(every.begin(), every.end(), std::size_t{0});
    choose_margin(all, every);
  }
  std::vector<Vec3> share;  // this rank's share of the points Zoltan2 balances
  for (std::size_t i = static_cast<std::size_t>(rank_); i < all.size(); i += static_cast<std::size_t>(ranks_))
    share.push_back(x(i));
  const auto& given = parallel_.domains.empty() ? parallel_.start_domains : parallel_.domains;
  partition_ = given.empty() ? std::make_unique<ParticlePartition>(
                                   ParticlePartition::from_centres(share, options_.box, parallel_.comm))
                             : std::make_unique<ParticlePartition>(given, options_.box);
  if (partition_->parts() != ranks_)
    throw std::invalid_argument("distributed DEM: " + std::to_string(partition_->parts()) +
                                " sub-domains for " + std::to_string(ranks_) + " ranks");
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (partition_->owner(x(i)) == rank_ || partition_->distance(x(i), rank_) <= ghost_range_)
      rows.push_back(i);
  // Only the history of the particles this rank holds (it may be given the
  // whole scene's). The wall impulse is a running sum over ranks: the one
  // given is rank 0's start.
  IdHistory mine;
  if (history) {
    const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.id);  // in id order
    std::vector<std::int64_t> held;
    held.reserve(rows.size());
    for (std::size_t i : rows) held.push_back(id(i));
    mine = history(held);
    if (rank_ != 0) mine.wall_impulse.assign(walls_.size(), Vec3{});
  }
  build_solver(unpack_particles(pack_particles(all, rows), rows.size()), history ? &mine : nullptr, time, steps);
  count_particles();
  // Without a history the solver computed every local force, the ghosts'
  // without their partners beyond the ghost layer; the first half kick needs
  // the owners'. With one, every particle came with its owner's force.
  if (ranks_ > 1 && !history) refresh_ghosts();
}

DistributedDem::~DistributedDem() = default;

void DistributedDem::build_solver(const dem::ParticleState& arrived, const IdHistory* history, double time,
                                  long steps, bool fresh) {
  // A new solver deletes the fallen particles as it builds its list (DemSolver):
  // here first, by the same bits on every rank that holds them, counted by their owner.
  dem::ParticleState local = arrived;
  if (std::isfinite(options_.delete_below_z)) {
    const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), arrived.position);
    std::vector<std::size_t> kept;
    for (std::size_t i = 0; i < x.extent(0); ++i) {
      if (x(i).z >= options_.delete_below_z)
        kept.push_back(i);
      else if (partition_->owner(x(i)) == rank_)
        ++deleted_;
    }
    if (kept.size() != x.extent(0)) local = unpack_particles(pack_particles(arrived, kept), kept.size());
  }
  // Ownership and ghost maps from the centres as they are now (the same bits
  // on every rank that holds a particle, so both sides agree).
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), local.position);
  const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), local.id);
  owned_rows_.clear();
  owned_ids_.clear();
  ghost_send_.assign(static_cast<std::size_t>(ranks_), {});
  ghost_recv_.assign(static_cast<std::size_t>(ranks_), {});
  for (std::size_t i = 0; i < x.extent(0); ++i) {
    const int owner = partition_->owner(x(i));
    if (owner != rank_) {
      ghost_recv_[static_cast<std::size_t>(owner)].push_back(i);
      continue;
    }
    owned_rows_.push_back(i);
    owned_ids_.push_back(id(i));
    for (int r = 0; r < ranks_; ++r)
      if (r != rank_ && partition_->distance(x(i), r) <= ghost_range_)
        ghost_send_[static_cast<std::size_t>(r)].push_back(i);
  }
  // Pairs of two ghosts are not computed here: their owners' states
  // overwrite both after every step, and their history here is never sent.
  std::vector<char> passive(ranks_ > 1 ? local.size() : 0, 1);
  for (std::size_t i : owned_rows_)
    if (!passive.empty()) passive[i] = 0;
  if (solver_ && history && !fresh) {
    // A migration: the solver takes the new particles, whose forces and
    // torques are the owners' (the next first half kick uses them), with the
    // carried history by row, and the external forces held over the gas
    // step's DEM sub-steps (CFD-DEM).
    solver_->replace_particles(local, contact_history_by_row(local, *history, walls_.size()), passive);
    set_external_forces(*solver_, *history);
  } else {
    if (solver_) {
      retired_counters_ += solver_->counters();
      retired_timers_.broad += solver_->timers().broad;
      retired_timers_.narrow += solver_->timers().narrow;
      retired_timers_.forces += solver_->timers().forces;
      retired_timers_.integration += solver_->timers().integration;
      retired_rebuilds_ += solver_->rebuilds();
    }
    // A new solver, built as a restart builds it. It shares `local`'s views
    // and its constructor computes forces into them: migrated forces are kept aside.
    Kokkos::View<Vec3*> force("force", local.size()), torque("torque", local.size());
    Kokkos::deep_copy(force, local.force);
    Kokkos::deep_copy(torque, local.torque);
    solver_ = std::make_unique<dem::DemSolver>(local, shapes_, materials_, law_, walls_, options_, time, steps);
    if (history) {
      apply_history(*solver_, *history);
      Kokkos::deep_copy(solver_->state().force, force);
      Kokkos::deep_copy(solver_->state().torque, torque);
    }
    if (!passive.empty()) solver_->set_passive(passive);
  }
  // Every ghost list must match its owner's send list.
  std::vector<long long> send(static_cast<std::size_t>(ranks_)), expect(static_cast<std::size_t>(ranks_));
  for (int r = 0; r < ranks_; ++r)
    send[static_cast<std::size_t>(r)] =
        static_cast<long long>(ghost_send_[static_cast<std::size_t>(r)].size());
  MPI_Alltoall(send.data(), 1, MPI_LONG_LONG, expect.data(), 1, MPI_LONG_LONG, parallel_.comm);
  for (int r = 0; r < ranks_; ++r)
    if (expect[static_cast<std::size_t>(r)] !=
        static_cast<long long>(ghost_recv_[static_cast<std::size_t>(r)].size()))
      throw std::logic_error("distributed DEM: rank " + std::to_string(rank_) + " holds " +
                             std::to_string(ghost_recv_[static_cast<std::size_t>(r)].size()) +
                             " ghosts of rank " + std::to_string(r) + ", which sends " +
                             std::to_string(expect[static_cast<std::size_t>(r)]));
  set_owned_flags();
  record_reference();
}

void DistributedDem::set_owned_flags() {
  owned_flag_ = Kokkos::View<bool*>("owned", solver_->state().size());
  auto h = Kokkos::create_mirror_view(owned_flag_);
  for (std::size_t i : owned_rows_) h(i) = true;
  Kokkos::deep_copy(owned_flag_, h);
  solver_->set_counted(owned_flag_);
}

// Deletion below a height keeps the survivors' order (DemSolver): the owned
// rows are found again by id, with their reference centres.
void DistributedDem::rows_after_deletion() {
  const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), solver_->state().id);
  std::vector<std::size_t> rows;
  std::vector<std::int64_t> ids;
  std::vector<Vec3> reference;
  std::size_t k = 0;
  for (std::size_t i = 0; i < id.extent(0); ++i) {
    while (k < owned_ids_.size() && owned_ids_[k] < id(i)) ++k;
    if (k == owned_ids_.size() || owned_ids_[k] != id(i)) continue;
    rows.push_back(i);
    ids.push_back(id(i));
    reference.push_back(reference_[k]);
  }
  deleted_ += static_cast<long>(owned_ids_.size() - ids.size());
  owned_rows_ = std::move(rows);
  owned_ids_ = std::move(ids);
  reference_ = std::move(reference);
  set_owned_flags();
}

void DistributedDem::record_reference() {
  const auto& s = solver_->state();
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.position);
  const auto image = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.image);
  reference_.resize(owned_rows_.size());
  for (std::size_t k = 0; k < owned_rows_.size(); ++k) {
    const std::size_t i = owned_rows_[k];
    Vec3 u = x(i);
    for (int d = 0; d < 3; ++d) u[d] += image(i, d) * (options_.box.upper[d] - options_.box.lower[d]);
    reference_[k] = u;
  }
}

double DistributedDem::max_displacement() const {
  const auto& s = solver_->state();
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.position);
  const auto image = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.image);
  double largest = 0.0;
  for (std::size_t k = 0; k < owned_rows_.size(); ++k) {
    const std::size_t i = owned_rows_[k];
    Vec3 u = x(i);
    for (int d = 0; d < 3; ++d) u[d] += image(i, d) * (options_.box.upper[d] - options_.box.lower[d]);
    largest = std::max(largest, norm(u - reference_[k]));
  }
  MPI_Allreduce(MPI_IN_PLACE, &largest, 1, MPI_DOUBLE, MPI_MAX, parallel_.comm);
  return largest;
}

void DistributedDem::step() {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const std::size_t before = solver_->state().size();
  solver_->step();
  counts_carried_ = false;
  const auto t1 = Clock::now();
  timers_.dem += std::chrono::duration<double>(t1 - t0).count();
  // Deletions: the owned rows are found again, and after one on any rank
  // the ghost lists are stale, so the particles migrate at once (which sends
  // the owners' whole state, as a refresh would).
  const bool shrunk_here = solver_->state().size() != before;
  if (shrunk_here) rows_after_deletion();
  if (ranks_ == 1) {
    particles_ = owned_rows_.size();
    return;
  }
  int shrunk = shrunk_here ? 1 : 0;
  if (std::isfinite(options_.delete_below_z))
    MPI_Allreduce(MPI_IN_PLACE, &shrunk, 1, MPI_INT, MPI_MAX, parallel_.comm);
  bool due = shrunk != 0;
  if (!due) {
    refresh_ghosts();
    due = max_displacement() > 0.5 * margin_;
  }
  const auto t2 = Clock::now();
  timers_.ghosts += std::chrono::duration<double>(t2 - t1).count();
  if (!due) return;
  migrate();
  timers_.migration += std::chrono::duration<double>(Clock::now() - t2).count();
}

// Point to point with the ranks that share ghosts only: the sizes are known
// from the ghost lists (fixed between migrations), so no counts travel.
void DistributedDem::refresh_ghosts() {
  const std::size_t per = packed_size(PackedFields::stepped);
  std::vector<std::vector<char>> out(static_cast<std::size_t>(ranks_)), in(static_cast<std::size_t>(ranks_));
  std::vector<MPI_Request> requests;
  for (int r = 0; r < ranks_; ++r) {
    const auto k = static_cast<std::size_t>(r);
    if (ghost_recv_[k].empty()) continue;
    in[k].resize(per * ghost_recv_[k].size());
    requests.emplace_back();
    MPI_Irecv(in[k].data(), static_cast<int>(in[k].size()), MPI_CHAR, r, 16, parallel_.comm,
              &requests.back());
  }
  for (int r = 0; r < ranks_; ++r) {
    const auto k = static_cast<std::size_t>(r);
    if (ghost_send_[k].empty()) continue;
    out[k] = pack_particles(solver_->state(), ghost_send_[k], PackedFields::stepped);
    timers_.bytes_sent += static_cast<double>(out[k].size());
    requests.emplace_back();
    MPI_Isend(out[k].data(), static_cast<int>(out[k].size()), MPI_CHAR, r, 16, parallel_.comm,
              &requests.back());
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  for (int r = 0; r < ranks_; ++r)
    if (!ghost_recv_[static_cast<std::size_t>(r)].empty())
      unpack_particles_into(in[static_cast<std::size_t>(r)], solver_->state(),
                            ghost_recv_[static_cast<std::size_t>(r)], PackedFields::stepped);
}

void DistributedDem::migrate(bool fresh) {
  ++migrations_;
  if (!counts_carried_) {
    carried_contacts_ = solver_->contacts();
    carried_wall_contacts_ = solver_->wall_contacts();
    counts_carried_ = true;
  }
  const dem::ParticleState& s = solver_->state();
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.position);
  choose_margin(s, owned_rows_);
  // A partition that lets one rank hold too many is redone first.
  double before = imbalance();
  bool redrawn = false;
  if (parallel_.domains.empty() && before > parallel_.imbalance_threshold) {
    std::vector<Vec3> centres;
    for (std::size_t i : owned_rows_) centres.push_back(x(i));
    partition_ = std::make_unique<ParticlePartition>(
        ParticlePartition::from_centres(centres, options_.box, parallel_.comm));
    ++repartitions_;
    redrawn = true;
  }
  // Where each owned particle goes: its new owner and every rank whose
  // sub-domain it is a ghost of.
  std::vector<std::vector<std::size_t>> send(static_cast<std::size_t>(ranks_));
  for (std::size_t i : owned_rows_) {
    const int owner = partition_->owner(x(i));
    for (int r = 0; r < ranks_; ++r)
      if (r == owner || partition_->distance(x(i), r) <= ghost_range_) send[static_cast<std::size_t>(r)].push_back(i);
  }
  const dem::ParticleState arrived = exchange_particles(s, send, parallel_.comm);
  {
    const std::size_t per = pack_particles(dem::ParticleState(1), {0}).size();
    for (int r = 0; r < ranks_; ++r)
      if (r != rank_)
        timers_.bytes_sent += static_cast<double>(per * send[static_cast<std::size_t>(r)].size());
  }
  // History: each owned particle's wall springs and external force, and
  // every pair entry with an owned particle, go where that particle goes.
  // The wall impulse is this rank's running sum and stays.
  std::vector<IdHistory> leaving = take_histories(*solver_, send);
  std::vector<Vec3> impulse = leaving.at(static_cast<std::size_t>(rank_)).wall_impulse;
  std::vector<std::vector<char>> out(static_cast<std::size_t>(ranks_));
  for (int r = 0; r < ranks_; ++r) {
    auto& h = leaving[static_cast<std::size_t>(r)];
    h.wall_impulse.clear();
    if (r == rank_) continue;  // what stays here is not sent to itself
    out[static_cast<std::size_t>(r)] = pack_history(h);
    timers_.bytes_sent += static_cast<double>(out[static_cast<std::size_t>(r)].size());
  }
  const auto in = exchange_bytes(out, parallel_.comm);
  IdHistory history;
  for (int r = 0; r < ranks_; ++r)  // in rank order: the first copy of an entry is kept
    history.merge(r == rank_ ? std::move(leaving[static_cast<std::size_t>(r)])
                             : unpack_history(in[static_cast<std::size_t>(r)]));
  history.wall_impulse = std::move(impulse);
  build_solver(sorted_by_id(arrived), &history, solver_->time(), solver_->steps(), fresh);
  count_particles();
  if (redrawn) repartition_log_.push_back({solver_->time(), before, imbalance()});
}

void DistributedDem::choose_margin(const dem::ParticleState& state, const std::vector<std::size_t>& rows) {
  margin_ = parallel_.margin;
  if (parallel_.steps_per_migration > 0) {
    const auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.velocity);
    double fastest = 0.0;
    for (std::size_t i : rows) fastest = std::max(fastest, norm(v(i)));
    MPI_Allreduce(MPI_IN_PLACE, &fastest, 1, MPI_DOUBLE, MPI_MAX, parallel_.comm);
    // margin / 2 = fastest x dt x steps (a bound only while speeds hold; the
    // displacement check stays the rule that forces a migration).
    margin_ = std::clamp(2.0 * fastest * options_.dt * parallel_.steps_per_migration, parallel_.margin,
                         8.0 * parallel_.margin);
  }
  ghost_range_ = bounding_diameter(shapes_) + options_.skin + margin_;
}

double DistributedDem::imbalance() const {
  long long counts[2] = {static_cast<long long>(owned_rows_.size()), static_cast<long long>(owned_rows_.size())};
  MPI_Allreduce(MPI_IN_PLACE, &counts[0], 1, MPI_LONG_LONG, MPI_MAX, parallel_.comm);
  MPI_Allreduce(MPI_IN_PLACE, &counts[1], 1, MPI_LONG_LONG, MPI_SUM, parallel_.comm);
  const double mean = static_cast<double>(counts[1]) / ranks_;
  return mean > 0.0 ? static_cast<double>(counts[0]) / mean : 1.0;
}

void DistributedDem::count_particles() {
  long long n = static_cast<long long>(owned_rows_.size());
  MPI_Allreduce(MPI_IN_PLACE, &n, 1, MPI_LONG_LONG, MPI_SUM, parallel_.comm);
  particles_ = static_cast<std::size_t>(n);
}

void DistributedDem::add_particles(const dem::ParticleState& more) {
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), more.position);
  const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), more.id);
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < x.extent(0); ++i)
    if (partition_->owner(x(i)) == rank_) mine.push_back(i);
  if (!mine.empty()) {
    // Appended rows keep the id order (the new ids are the largest); the
    // solver rebuilds its list and forces with them.
    const std::size_t first = solver_->state().size();
    solver_->add_particles(unpack_particles(pack_particles(more, mine), mine.size()));
    for (std::size_t k = 0; k < mine.size(); ++k) {
      owned_rows_.push_back(first + k);
      owned_ids_.push_back(id(mine[k]));
      reference_.push_back(x(mine[k]));
    }
    set_owned_flags();
  }
  // The new particles reach the ranks they are ghosts on, the ghost lists
  // are rebuilt; with one rank the maps above are all there is.
  if (ranks_ > 1)
    migrate();
  else
    particles_ = owned_rows_.size();
}

void DistributedDem::migrate_now() {
  if (ranks_ == 1) return;
  migrate(true);
  const std::vector<Vec3> mine = solver_->wall_impulses();
  std::vector<double> sum(3 * mine.size());
  for (std::size_t w = 0; w < mine.size(); ++w)
    for (int d = 0; d < 3; ++d) sum[3 * w + static_cast<std::size_t>(d)] = mine[w][d];
  MPI_Allreduce(MPI_IN_PLACE, sum.data(), static_cast<int>(sum.size()), MPI_DOUBLE, MPI_SUM, parallel_.comm);
  std::vector<Vec3> gathered(mine.size());
  if (rank_ == 0)
    for (std::size_t w = 0; w < mine.size(); ++w) gathered[w] = {sum[3 * w], sum[3 * w + 1], sum[3 * w + 2]};
  solver_->set_wall_impulses(gathered);
}

void DistributedDem::set_orifice_open_time(std::size_t wall, double time) {
  walls_.at(wall).orifice_open_time = time;
  solver_->walls().at(wall).orifice_open_time = time;
}

dem::ParticleState DistributedDem::gather(int root) const {
  std::vector<std::vector<char>> out(static_cast<std::size_t>(ranks_));
  out[static_cast<std::size_t>(root)] = pack_particles(solver_->state(), owned_rows_);
  const auto in = exchange_bytes(out, parallel_.comm);
  if (rank_ != root) return dem::ParticleState(0);
  const std::size_t per = pack_particles(dem::ParticleState(1), {0}).size();
  std::vector<dem::ParticleState> parts;
  for (const auto& b : in) parts.push_back(unpack_particles(b, b.size() / per));
  return sorted_by_id(concatenate(parts));
}

GatheredParticles DistributedDem::gather_all(bool with_history) const {
  IdHistory mine = with_history ? take_history(*solver_, owned_rows_) : IdHistory{};
  std::vector<double> impulse(3 * mine.wall_impulse.size());
  for (std::size_t w = 0; w < mine.wall_impulse.size(); ++w)
    for (int d = 0; d < 3; ++d) impulse[3 * w + static_cast<std::size_t>(d)] = mine.wall_impulse[w][d];
  MPI_Allreduce(MPI_IN_PLACE, impulse.data(), static_cast<int>(impulse.size()), MPI_DOUBLE, MPI_SUM,
                parallel_.comm);
  mine.wall_impulse.clear();
  const std::vector<char> particles = pack_particles(solver_->state(), owned_rows_), history = pack_history(mine);
  const auto got_particles = exchange_bytes(std::vector<std::vector<char>>(static_cast<std::size_t>(ranks_), particles),
                                            parallel_.comm);
  const auto got_history =
      exchange_bytes(std::vector<std::vector<char>>(static_cast<std::size_t>(ranks_), history), parallel_.comm);
  const std::size_t per = pack_particles(dem::ParticleState(1), {0}).size();
  std::vector<dem::ParticleState> parts;
  for (const auto& b : got_particles) parts.push_back(unpack_particles(b, b.size() / per));
  GatheredParticles g;
  g.particles = sorted_by_id(concatenate(parts));
  for (const auto& b : got_history) g.history.merge(unpack_history(b));
  g.history.wall_impulse.resize(impulse.size() / 3);
  for (std::size_t w = 0; w < g.history.wall_impulse.size(); ++w)
    g.history.wall_impulse[w] = {impulse[3 * w], impulse[3 * w + 1], impulse[3 * w + 2]};
  return g;
}

GatheredParticles DistributedDem::owned_part() const {
  GatheredParticles g;
  g.history = take_history(*solver_, owned_rows_);
  // owned_ids_ is in id order; a pair's first id is its lower one.
  for (auto it = g.history.pairs.begin(); it != g.history.pairs.end();)
    it = std::binary_search(owned_ids_.begin(), owned_ids_.end(), it->first.first) ? std::next(it)
                                                                                     : g.history.pairs.erase(it);
  std::vector<double> impulse(3 * g.history.wall_impulse.size());
  for (std::size_t w = 0; w < g.history.wall_impulse.size(); ++w)
    for (int d = 0; d < 3; ++d) impulse[3 * w + static_cast<std::size_t>(d)] = g.history.wall_impulse[w][d];
  MPI_Allreduce(MPI_IN_PLACE, impulse.data(), static_cast<int>(impulse.size()), MPI_DOUBLE, MPI_SUM,
                parallel_.comm);
  for (std::size_t w = 0; w < g.history.wall_impulse.size(); ++w)
    g.history.wall_impulse[w] = {impulse[3 * w], impulse[3 * w + 1], impulse[3 * w + 2]};
  g.particles = owned_particles();
  return g;
}

dem::ParticleState DistributedDem::owned_particles() const {
  return unpack_particles(pack_particles(solver_->state(), owned_rows_), owned_rows_.size());
}

DistributedTotals DistributedDem::totals() const {
  const dem::DemSolver& s = *solver_;
  const auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.state().velocity);
  double speed2 = 0.0;
  for (std::size_t i : owned_rows_) speed2 += norm2(v(i));
  const Vec3 p = s.momentum(), w = s.wall_impulse();
  double d[9] = {s.translational_energy(), s.rotational_energy(), p.x, p.y, p.z, w.x, w.y, w.z, speed2};
  long long n[3] = {static_cast<long long>(owned_rows_.size()), counts_carried_ ? carried_contacts_ : s.contacts(),
                    counts_carried_ ? carried_wall_contacts_ : s.wall_contacts()};
  MPI_Allreduce(MPI_IN_PLACE, d, 9, MPI_DOUBLE, MPI_SUM, parallel_.comm);
  MPI_Allreduce(MPI_IN_PLACE, n, 3, MPI_LONG_LONG, MPI_SUM, parallel_.comm);
  DistributedTotals t;
  t.particles = static_cast<std::size_t>(n[0]);
  t.translational_energy = d[0];
  t.rotational_energy = d[1];
  t.momentum = {d[2], d[3], d[4]};
  t.wall_impulse = {d[5], d[6], d[7]};
  t.rms_speed = n[0] > 0 ? std::sqrt(d[8] / static_cast<double>(n[0])) : 0.0;
  t.contacts = static_cast<long>(n[1]);
  t.wall_contacts = static_cast<long>(n[2]);
  return t;
}

contact::ContactCounters DistributedDem::counters() const {
  static_assert(sizeof(contact::ContactCounters) % sizeof(long) == 0, "ContactCounters holds longs only");
  contact::ContactCounters c = retired_counters_;
  c += solver_->counters();
  MPI_Allreduce(MPI_IN_PLACE, &c, static_cast<int>(sizeof c / sizeof(long)), MPI_LONG, MPI_SUM, parallel_.comm);
  return c;
}

dem::DemTimers DistributedDem::dem_timers() const {
  const dem::DemTimers& now = solver_->timers();
  double t[4] = {retired_timers_.broad + now.broad, retired_timers_.narrow + now.narrow,
                 retired_timers_.forces + now.forces, retired_timers_.integration + now.integration};
  MPI_Allreduce(MPI_IN_PLACE, t, 4, MPI_DOUBLE, MPI_SUM, parallel_.comm);
  return {t[0], t[1], t[2], t[3]};
}

long DistributedDem::rebuilds() const {
  long n = retired_rebuilds_ + solver_->rebuilds();
  MPI_Allreduce(MPI_IN_PLACE, &n, 1, MPI_LONG, MPI_SUM, parallel_.comm);
  return n;
}

long DistributedDem::deleted() const {
  long n = deleted_;
  MPI_Allreduce(MPI_IN_PLACE, &n, 1, MPI_LONG, MPI_SUM, parallel_.comm);
  return n;
}

Vec3 DistributedDem::momentum() const {
  const auto& s = solver_->state();
  const auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.velocity);
  const auto m = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.mass);
  double p[3] = {0.0, 0.0, 0.0};
  for (std::size_t i : owned_rows_)
    for (int d = 0; d < 3; ++d) p[d] += m(i) * v(i)[d];
  MPI_Allreduce(MPI_IN_PLACE, p, 3, MPI_DOUBLE, MPI_SUM, parallel_.comm);
  return {p[0], p[1], p[2]};
}

}  // namespace sqdem::parallel
