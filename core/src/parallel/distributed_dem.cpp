#include "sqdem/parallel/distributed_dem.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "sqdem/contact/contact_geometry.hpp"
#include "sqdem/parallel/particle_exchange.hpp"
#include "sqdem/plugin/candidate_pair.hpp"

namespace sqdem::parallel {

namespace {

// A pair entry of the contact history in a migration message, by the
// particles' ids (a < b: a pair's roles follow the id order on every rank).
struct PairRecord {
  std::int64_t a = 0, b = 0;
  contact::PairState state;
  Vec3 spring;
};
static_assert(std::is_trivially_copyable_v<PairRecord>);

template <class T>
void put(std::vector<char>& out, const T* values, std::size_t count) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::size_t at = out.size();
  out.resize(at + count * sizeof(T));
  if (count) std::memcpy(out.data() + at, values, count * sizeof(T));
}

template <class T>
std::vector<T> take(const std::vector<char>& in, std::size_t& at, std::size_t count) {
  static_assert(std::is_trivially_copyable_v<T>);
  if (count > (in.size() - at) / sizeof(T)) throw std::runtime_error("a migration message ends early");
  std::vector<T> values(count);
  if (count) std::memcpy(static_cast<void*>(values.data()), in.data() + at, count * sizeof(T));
  at += count * sizeof(T);
  return values;
}

// The rows of `state` in id order (ids must be unique).
std::vector<std::size_t> id_order(const dem::ParticleState& state) {
  const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.id);
  std::vector<std::size_t> order(state.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return id(a) < id(b); });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (id(order[k]) == id(order[k - 1]))
      throw std::runtime_error("particle id " + std::to_string(id(order[k])) + " arrived twice on one rank");
  return order;
}

// The rows of `state` in id order, as a new state.
dem::ParticleState sorted_by_id(const dem::ParticleState& state) {
  const std::vector<std::size_t> order = id_order(state);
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

void DistributedDem::build_solver(const dem::ParticleState& local,
                                  const dem::DemSolver::ContactHistory* history) {
  // Ownership and ghost maps from the centres as they are now (the same bits
  // on every rank that holds a particle, so both sides agree).
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), local.position);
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
  // Pairs of two ghosts are not computed here: their owners' states
  // overwrite both after every step, and their history here is never sent.
  std::vector<char> passive(ranks_ > 1 ? local.size() : 0, 1);
  for (std::size_t i : owned_rows_)
    if (!passive.empty()) passive[i] = 0;
  if (history) {
    // Forces and torques are the owners' (the first half kick of the next
    // step uses them), and the history goes to the pairs of the new list.
    solver_->replace_particles(local, *history, passive);
  } else {
    solver_ = std::make_unique<dem::DemSolver>(local, shapes_, materials_, law_, walls_, options_);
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
// from the ghost lists (fixed between migrations), so no counts travel. Only
// the fields a step writes: a ghost keeps the others from its migration.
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

void DistributedDem::migrate() {
  ++migrations_;
  const dem::ParticleState& s = solver_->state();
  const std::size_t n = s.size();
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.position);
  const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.id);
  // A partition that lets one rank hold too many is redone first.
  {
    long long mine = static_cast<long long>(owned_rows_.size());
    std::vector<long long> counts(static_cast<std::size_t>(ranks_));
    MPI_Allgather(&mine, 1, MPI_LONG_LONG, counts.data(), 1, MPI_LONG_LONG, parallel_.comm);
    const long long most = *std::max_element(counts.begin(), counts.end());
    const double mean = static_cast<double>(std::accumulate(counts.begin(), counts.end(), 0LL)) / ranks_;
    if (parallel_.domains.empty() && mean > 0.0 &&
        static_cast<double>(most) / mean > parallel_.imbalance_threshold) {
      std::vector<Vec3> centres;
      for (std::size_t i : owned_rows_) centres.push_back(x(i));
      partition_ = std::make_unique<ParticlePartition>(
          ParticlePartition::from_centres(centres, options_.box, parallel_.comm));
      ++repartitions_;
    }
  }
  // Who holds each local row until now: its owner, and for an owned row the
  // ranks that hold it as a ghost (ascending).
  std::vector<int> owner_of(n, rank_);
  std::vector<std::vector<int>> ghost_on(n);
  for (int r = 0; r < ranks_; ++r) {
    for (std::size_t i : ghost_recv_[static_cast<std::size_t>(r)]) owner_of[i] = r;
    for (std::size_t i : ghost_send_[static_cast<std::size_t>(r)]) ghost_on[i].push_back(r);
  }
  // Where each owned particle goes: its new owner and every rank whose
  // sub-domain it is a ghost of (ascending).
  std::vector<std::vector<int>> to(n);
  std::vector<std::vector<std::size_t>> send(static_cast<std::size_t>(ranks_));
  for (std::size_t i : owned_rows_) {
    const int owner = partition_->owner(x(i));
    for (int r = 0; r < ranks_; ++r)
      if (r == owner || partition_->distance(x(i), r) <= ghost_range_) {
        to[i].push_back(r);
        send[static_cast<std::size_t>(r)].push_back(i);
      }
  }
  // History: each owned particle's wall springs go with it, and every
  // carried pair entry with an owned particle goes where that particle goes,
  // except to a rank that owns the other particle and holds this one as a
  // ghost: that rank computed the pair itself, from the same bits.
  solver_->contact_history(leaving_);
  const dem::DemSolver::ContactHistory& h = leaving_;
  const std::size_t walls = walls_.size();
  std::vector<std::vector<PairRecord>> records(static_cast<std::size_t>(ranks_));
  std::vector<std::size_t> kept_here;  // entries of h this rank keeps
  std::vector<int> targets;
  for (std::size_t p = 0; p < h.pairs.size(); ++p) {
    const auto i = static_cast<std::size_t>(h.pairs[p].i), j = static_cast<std::size_t>(h.pairs[p].j);
    targets.clear();
    for (const auto& [k, other] : {std::make_pair(i, j), std::make_pair(j, i)}) {
      if (owner_of[k] != rank_) continue;
      for (int r : to[k])
        if (r == rank_ || owner_of[other] != r ||
            !std::binary_search(ghost_on[k].begin(), ghost_on[k].end(), r))
          targets.push_back(r);
    }
    std::sort(targets.begin(), targets.end());
    targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
    for (int r : targets) {
      if (r == rank_)
        kept_here.push_back(p);
      else
        records[static_cast<std::size_t>(r)].push_back({id(i), id(j), h.state[p], h.spring[p]});
    }
  }
  // One message per other rank: the counts, its particles (every field),
  // their wall springs, the pair entries. What stays here is not sent.
  const auto wall_springs_of = [&](const std::vector<std::size_t>& rows) {
    std::vector<Vec3> out;
    out.reserve(rows.size() * walls);
    for (std::size_t i : rows)
      out.insert(out.end(), h.wall_spring.begin() + static_cast<std::ptrdiff_t>(i * walls),
                 h.wall_spring.begin() + static_cast<std::ptrdiff_t>((i + 1) * walls));
    return out;
  };
  std::vector<std::vector<char>> out(static_cast<std::size_t>(ranks_));
  for (int r = 0; r < ranks_; ++r) {
    const auto k = static_cast<std::size_t>(r);
    if (r == rank_ || (send[k].empty() && records[k].empty())) continue;
    const std::uint64_t counts[2] = {send[k].size(), records[k].size()};
    put(out[k], counts, 2);
    const std::vector<char> particles = pack_particles(s, send[k]);
    put(out[k], particles.data(), particles.size());
    const std::vector<Vec3> wall = wall_springs_of(send[k]);
    put(out[k], wall.data(), wall.size());
    put(out[k], records[k].data(), records[k].size());
    timers_.bytes_sent += static_cast<double>(out[k].size());
  }
  const auto in = exchange_bytes(out, parallel_.comm);
  // What this rank holds next: its own first, then what arrived, in rank order.
  const auto self = static_cast<std::size_t>(rank_);
  std::vector<dem::ParticleState> parts{unpack_particles(pack_particles(s, send[self]), send[self].size())};
  std::vector<Vec3> wall = wall_springs_of(send[self]);
  std::vector<PairRecord> pairs;
  const std::size_t per = packed_size();
  for (int r = 0; r < ranks_; ++r) {
    const auto& b = in[static_cast<std::size_t>(r)];
    if (r == rank_ || b.empty()) continue;
    std::size_t at = 0;
    const auto counts = take<std::uint64_t>(b, at, 2);
    const auto bytes = take<char>(b, at, counts[0] * per);
    parts.push_back(unpack_particles(bytes, counts[0]));
    const auto w = take<Vec3>(b, at, counts[0] * walls);
    wall.insert(wall.end(), w.begin(), w.end());
    const auto p = take<PairRecord>(b, at, counts[1]);
    pairs.insert(pairs.end(), p.begin(), p.end());
    if (at != b.size()) throw std::runtime_error("a migration message is corrupt");
  }
  // In id order, the wall springs with their particles.
  const dem::ParticleState arrived = concatenate(parts);
  const std::vector<std::size_t> order = id_order(arrived);
  const dem::ParticleState local = unpack_particles(pack_particles(arrived, order), order.size());
  dem::DemSolver::ContactHistory& carried = arriving_;
  carried.wall_spring.resize(order.size() * walls);
  for (std::size_t k = 0; k < order.size(); ++k)
    std::copy_n(wall.begin() + static_cast<std::ptrdiff_t>(order[k] * walls), walls,
                carried.wall_spring.begin() + static_cast<std::ptrdiff_t>(k * walls));
  // Pair entries by the new rows (ids ascend with the rows, old and new);
  // the first copy of an entry counts (DemSolver::ContactHistory), this
  // rank's own first.
  const auto new_id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), local.id);
  const std::size_t m = new_id.extent(0);
  std::vector<int> new_row(n, -1);  // old row -> new row, -1: gone
  for (std::size_t i = 0, k = 0; i < n; ++i) {
    while (k < m && new_id(k) < id(i)) ++k;
    if (k < m && new_id(k) == id(i)) new_row[i] = static_cast<int>(k);
  }
  const auto row_of = [&](std::int64_t who) {
    const std::int64_t* first = new_id.data();
    const std::int64_t* at = std::lower_bound(first, first + m, who);
    return at != first + m && *at == who ? static_cast<int>(at - first) : -1;
  };
  carried.pairs.clear();
  carried.state.clear();
  carried.spring.clear();
  const auto carry = [&](int a, int b, const contact::PairState& st, const Vec3& sp) {
    if (a < 0 || b < 0) return;
    carried.pairs.push_back({a, b});
    carried.state.push_back(st);
    carried.spring.push_back(sp);
  };
  for (std::size_t p : kept_here)
    carry(new_row[static_cast<std::size_t>(h.pairs[p].i)], new_row[static_cast<std::size_t>(h.pairs[p].j)],
          h.state[p], h.spring[p]);
  for (const PairRecord& rec : pairs) carry(row_of(rec.a), row_of(rec.b), rec.state, rec.spring);
  build_solver(local, &arriving_);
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
