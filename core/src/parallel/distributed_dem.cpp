#include "sqdem/parallel/distributed_dem.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "sqdem/contact/contact_geometry.hpp"
#include "sqdem/parallel/particle_exchange.hpp"
#include "sqdem/plugin/candidate_pair.hpp"

namespace sqdem::parallel {

namespace {

using IdPair = std::pair<std::int64_t, std::int64_t>;

// DemSolver::history() stores each element of a view as its raw bytes in
// ceil(sizeof / 8) int64 words; these read and write that format.
template <class T>
std::vector<T> from_words(const std::vector<std::int64_t>& words) {
  const std::size_t per = (sizeof(T) + 7) / 8;
  std::vector<T> out(words.size() / per);
  for (std::size_t i = 0; i < out.size(); ++i)
    std::memcpy(static_cast<void*>(&out[i]), &words[i * per], sizeof(T));
  return out;
}

template <class T>
std::vector<std::int64_t> to_words(const std::vector<T>& values) {
  const std::size_t per = (sizeof(T) + 7) / 8;
  std::vector<std::int64_t> out(values.size() * per, 0);
  for (std::size_t i = 0; i < values.size(); ++i) std::memcpy(&out[i * per], &values[i], sizeof(T));
  return out;
}

io::ExtraArray& extra(std::vector<io::ExtraArray>& arrays, const char* name) {
  for (auto& a : arrays)
    if (a.name == name) return a;
  throw std::runtime_error(std::string("DEM history lacks '") + name + "'");
}

template <class T>
void put(std::vector<char>& out, const T& value) {
  const std::size_t at = out.size();
  out.resize(at + sizeof(T));
  std::memcpy(out.data() + at, &value, sizeof(T));
}

template <class T>
T take(const std::vector<char>& in, std::size_t& at) {
  T value;
  if (at + sizeof(T) > in.size()) throw std::runtime_error("a migration message ends early");
  std::memcpy(static_cast<void*>(&value), in.data() + at, sizeof(T));
  at += sizeof(T);
  return value;
}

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

// Contact history of the particles arriving at this rank, keyed by ids.
struct DistributedDem::History {
  std::map<IdPair, std::pair<contact::PairState, Vec3>> pairs;  // (id A < id B) -> state, spring
  std::map<std::int64_t, std::vector<Vec3>> wall_springs;       // id -> one spring per wall
};

DistributedDem::DistributedDem(const dem::ParticleState& particles, dem::ShapeTable shapes,
                               std::vector<ContactMaterial> materials, std::shared_ptr<ContactLaw> law,
                               std::vector<dem::Wall> walls, dem::DemOptions options,
                               DistributedDemOptions parallel)
    : shapes_(std::move(shapes)),
      materials_(std::move(materials)),
      law_(std::move(law)),
      walls_(std::move(walls)),
      options_(options),
      parallel_(parallel) {
  MPI_Comm_rank(parallel_.comm, &rank_);
  MPI_Comm_size(parallel_.comm, &ranks_);
  if (std::isfinite(options_.delete_below_z))
    throw std::invalid_argument("distributed DEM: deleting particles below a height is not supported yet");
  if (!(parallel_.margin > 0.0))
    throw std::invalid_argument("distributed DEM: the migration margin must be > 0");
  // Local rows stay in id order: the roles of a pair are then the same on any rank count.
  options_.sort_every_rebuilds = 0;
  ghost_range_ = bounding_diameter(shapes_) + options_.skin + parallel_.margin;
  const dem::ParticleState all = sorted_by_id(particles);
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), all.position);
  std::vector<Vec3> share;  // this rank's share of the points Zoltan2 balances
  for (std::size_t i = static_cast<std::size_t>(rank_); i < all.size(); i += static_cast<std::size_t>(ranks_))
    share.push_back(x(i));
  partition_ = parallel_.domains.empty()
                   ? std::make_unique<ParticlePartition>(
                         ParticlePartition::from_centres(share, options_.box, parallel_.comm))
                   : std::make_unique<ParticlePartition>(parallel_.domains, options_.box);
  if (partition_->parts() != ranks_)
    throw std::invalid_argument("distributed DEM: " + std::to_string(partition_->parts()) +
                                " sub-domains for " + std::to_string(ranks_) + " ranks");
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (partition_->owner(x(i)) == rank_ || partition_->distance(x(i), rank_) <= ghost_range_)
      rows.push_back(i);
  build_solver(unpack_particles(pack_particles(all, rows), rows.size()), nullptr);
  // The constructor computed every local force, the ghosts' without their
  // partners beyond the ghost layer; the first half kick needs the owners'.
  if (ranks_ > 1) refresh_ghosts();
}

DistributedDem::~DistributedDem() = default;

void DistributedDem::build_solver(const dem::ParticleState& local, const History* history) {
  const double time = solver_ ? solver_->time() : 0.0;
  const long steps = solver_ ? solver_->steps() : 0;
  // The solver shares `local`'s views and its constructor computes forces
  // into them: the migrated forces are kept aside first.
  Kokkos::View<Vec3*> force("force", local.size()), torque("torque", local.size());
  Kokkos::deep_copy(force, local.force);
  Kokkos::deep_copy(torque, local.torque);
  solver_ = std::make_unique<dem::DemSolver>(local, shapes_, materials_, law_, walls_, options_);
  if (history) {
    // The constructor built the list and computed forces without history:
    // the carried entries go back by id pair, the forces are the owners'.
    io::CheckpointData c;
    c.extras = solver_->history();
    const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), local.id);
    const auto pairs = from_words<contact::CandidatePair>(extra(c.extras, "dem_pairs").as_integers());
    std::vector<contact::PairState> state(pairs.size());
    std::vector<Vec3> spring(pairs.size());
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      const auto found = history->pairs.find(
          {id(static_cast<std::size_t>(pairs[p].i)), id(static_cast<std::size_t>(pairs[p].j))});
      if (found == history->pairs.end()) continue;
      state[p] = found->second.first;
      // Its carried gap was measured against the travel of the rank it came
      // from; here travel starts again, so it is solved afresh.
      state[p].gap_budget = -1.0;
      spring[p] = found->second.second;
    }
    extra(c.extras, "dem_pair_state").values = to_words(state);
    extra(c.extras, "dem_pair_spring").values = to_words(spring);
    auto& wall_array = extra(c.extras, "dem_wall_spring");
    std::vector<Vec3> wall = from_words<Vec3>(wall_array.as_integers());
    for (std::size_t i = 0; i < local.size() && !walls_.empty(); ++i) {
      const auto found = history->wall_springs.find(id(i));
      if (found == history->wall_springs.end()) continue;
      std::copy(found->second.begin(), found->second.end(),
                wall.begin() + static_cast<std::ptrdiff_t>(i * walls_.size()));
    }
    wall_array.values = to_words(wall);
    for (auto* a : {&extra(c.extras, "dem_pair_state"), &extra(c.extras, "dem_pair_spring"), &wall_array})
      a->shape = {a->as_integers().size()};
    solver_->restore_history(c);
    Kokkos::deep_copy(solver_->state().force, force);
    Kokkos::deep_copy(solver_->state().torque, torque);
    solver_->set_clock(time, steps);
  }
  // Ownership and ghost maps from the centres as they are now (the same bits
  // on every rank that holds a particle, so both sides agree).
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), solver_->state().position);
  owned_rows_.clear();
  ghost_send_.assign(static_cast<std::size_t>(ranks_), {});
  ghost_recv_.assign(static_cast<std::size_t>(ranks_), {});
  for (std::size_t i = 0; i < x.extent(0); ++i) {
    const int owner = partition_->owner(x(i));
    if (owner != rank_) {
      ghost_recv_[static_cast<std::size_t>(owner)].push_back(i);
      continue;
    }
    owned_rows_.push_back(i);
    for (int r = 0; r < ranks_; ++r)
      if (r != rank_ && partition_->distance(x(i), r) <= ghost_range_)
        ghost_send_[static_cast<std::size_t>(r)].push_back(i);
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
  record_reference();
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
  solver_->step();
  const auto t1 = Clock::now();
  timers_.dem += std::chrono::duration<double>(t1 - t0).count();
  if (ranks_ == 1) return;
  refresh_ghosts();
  const bool due = max_displacement() > 0.5 * parallel_.margin;
  const auto t2 = Clock::now();
  timers_.ghosts += std::chrono::duration<double>(t2 - t1).count();
  if (!due) return;
  migrate();
  timers_.migration += std::chrono::duration<double>(Clock::now() - t2).count();
}

// Point to point with the ranks that share ghosts only: the sizes are known
// from the ghost lists (fixed between migrations), so no counts travel.
void DistributedDem::refresh_ghosts() {
  static const std::size_t per = pack_particles(dem::ParticleState(1), {0}).size();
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
    out[k] = pack_particles(solver_->state(), ghost_send_[k]);
    timers_.bytes_sent += static_cast<double>(out[k].size());
    requests.emplace_back();
    MPI_Isend(out[k].data(), static_cast<int>(out[k].size()), MPI_CHAR, r, 16, parallel_.comm,
              &requests.back());
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  for (int r = 0; r < ranks_; ++r)
    if (!ghost_recv_[static_cast<std::size_t>(r)].empty())
      unpack_particles_into(in[static_cast<std::size_t>(r)], solver_->state(),
                            ghost_recv_[static_cast<std::size_t>(r)]);
}

void DistributedDem::migrate() {
  ++migrations_;
  const dem::ParticleState& s = solver_->state();
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.position);
  const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.id);
  // A partition that lets one rank hold too many is redone first.
  {
    long long mine = static_cast<long long>(owned_rows_.size()), most = mine, total = mine;
    MPI_Allreduce(MPI_IN_PLACE, &most, 1, MPI_LONG_LONG, MPI_MAX, parallel_.comm);
    MPI_Allreduce(MPI_IN_PLACE, &total, 1, MPI_LONG_LONG, MPI_SUM, parallel_.comm);
    const double mean = static_cast<double>(total) / ranks_;
    if (parallel_.domains.empty() && mean > 0.0 &&
        static_cast<double>(most) / mean > parallel_.imbalance_threshold) {
      std::vector<Vec3> centres;
      for (std::size_t i : owned_rows_) centres.push_back(x(i));
      partition_ = std::make_unique<ParticlePartition>(
          ParticlePartition::from_centres(centres, options_.box, parallel_.comm));
      ++repartitions_;
    }
  }
  // Where each owned particle goes: its new owner and every rank whose
  // sub-domain it is a ghost of.
  std::vector<std::vector<std::size_t>> send(static_cast<std::size_t>(ranks_));
  std::map<std::size_t, std::vector<int>> destinations;  // owned row -> ranks
  for (std::size_t i : owned_rows_) {
    auto& to = destinations[i];
    const int owner = partition_->owner(x(i));
    for (int r = 0; r < ranks_; ++r)
      if (r == owner || partition_->distance(x(i), r) <= ghost_range_) to.push_back(r);
    for (int r : to) send[static_cast<std::size_t>(r)].push_back(i);
  }
  const dem::ParticleState arrived = exchange_particles(s, send, parallel_.comm);
  {
    const std::size_t per = pack_particles(dem::ParticleState(1), {0}).size();
    for (int r = 0; r < ranks_; ++r)
      if (r != rank_)
        timers_.bytes_sent += static_cast<double>(per * send[static_cast<std::size_t>(r)].size());
  }
  // History: each owned particle's wall springs, and every pair entry with an
  // owned particle, go where that particle goes.
  io::CheckpointData h;
  h.extras = solver_->history();
  const auto pairs = from_words<contact::CandidatePair>(extra(h.extras, "dem_pairs").as_integers());
  const auto state = from_words<contact::PairState>(extra(h.extras, "dem_pair_state").as_integers());
  const auto spring = from_words<Vec3>(extra(h.extras, "dem_pair_spring").as_integers());
  const auto wall = from_words<Vec3>(extra(h.extras, "dem_wall_spring").as_integers());
  std::vector<std::vector<char>> out(static_cast<std::size_t>(ranks_));
  for (const auto& [i, to] : destinations)
    for (int r : to) {
      auto& b = out[static_cast<std::size_t>(r)];
      put(b, char{'w'});
      put(b, id(i));
      for (std::size_t w = 0; w < walls_.size(); ++w) put(b, wall[i * walls_.size() + w]);
    }
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    std::vector<int> to;
    for (int k : {pairs[p].i, pairs[p].j}) {
      const auto d = destinations.find(static_cast<std::size_t>(k));
      if (d != destinations.end()) to.insert(to.end(), d->second.begin(), d->second.end());
    }
    std::sort(to.begin(), to.end());
    to.erase(std::unique(to.begin(), to.end()), to.end());
    for (int r : to) {
      auto& b = out[static_cast<std::size_t>(r)];
      put(b, char{'p'});
      put(b, id(static_cast<std::size_t>(pairs[p].i)));
      put(b, id(static_cast<std::size_t>(pairs[p].j)));
      put(b, state[p]);
      put(b, spring[p]);
    }
  }
  for (int r = 0; r < ranks_; ++r)
    if (r != rank_) timers_.bytes_sent += static_cast<double>(out[static_cast<std::size_t>(r)].size());
  const auto in = exchange_bytes(out, parallel_.comm);
  History history;
  for (const auto& b : in) {  // in rank order: the first copy of an entry is kept
    std::size_t at = 0;
    while (at < b.size()) {
      const char kind = take<char>(b, at);
      if (kind == 'w') {
        const auto who = take<std::int64_t>(b, at);
        std::vector<Vec3> rows(walls_.size());
        for (auto& v : rows) v = take<Vec3>(b, at);
        history.wall_springs.emplace(who, std::move(rows));
      } else if (kind == 'p') {
        const auto a = take<std::int64_t>(b, at);
        const auto c = take<std::int64_t>(b, at);
        const auto st = take<contact::PairState>(b, at);
        const auto sp = take<Vec3>(b, at);
        history.pairs.emplace(IdPair{a, c}, std::make_pair(st, sp));
      } else {
        throw std::runtime_error("a migration message is corrupt");
      }
    }
  }
  build_solver(sorted_by_id(arrived), &history);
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
