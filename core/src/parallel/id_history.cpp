#include "sqdem/parallel/id_history.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "sqdem/contact/contact_geometry.hpp"
#include "sqdem/plugin/candidate_pair.hpp"

namespace sqdem::parallel {

namespace {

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

const io::ExtraArray& need(const io::CheckpointData& c, const char* name) {
  const io::ExtraArray* a = c.find_extra(name);
  if (!a) throw std::runtime_error(std::string("checkpoint lacks '") + name + "'");
  return *a;
}

void set_words(io::ExtraArray& a, std::vector<std::int64_t> words) {
  a.shape = {words.size()};
  a.values = std::move(words);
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
  if (at + sizeof(T) > in.size()) throw std::runtime_error("a contact-history message ends early");
  std::memcpy(static_cast<void*>(&value), in.data() + at, sizeof(T));
  at += sizeof(T);
  return value;
}

// IdHistory keys a pair by its lower id first, with the spring of the
// higher-id particle relative to the lower (the roles of a solver whose rows
// are in id order, as a distributed rank's are). A solver that renumbered
// its rows along a Morton curve (one rank, DemOptions::sort_every_rebuilds)
// may list the pair the other way round. Then, as in its own spatial sort
// (DemSolver::rebuild_neighbours), the spring changes sign exactly and the
// narrow phase's state, kept in A's and B's body frames, starts cold.
std::pair<IdPair, std::pair<contact::PairState, Vec3>> keyed_by_ids(std::int64_t id_i, std::int64_t id_j,
                                                                    const contact::PairState& state,
                                                                    const Vec3& spring) {
  if (id_i < id_j) return {IdPair{id_i, id_j}, {state, spring}};
  return {IdPair{id_j, id_i}, {contact::PairState{}, -spring}};
}

std::vector<std::int64_t> ids_of(const dem::DemSolver& solver) {
  const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), solver.state().id);
  return std::vector<std::int64_t>(id.data(), id.data() + id.extent(0));
}

}  // namespace

void IdHistory::merge(IdHistory&& other) {
  pairs.merge(other.pairs);
  wall_springs.merge(other.wall_springs);
  external_force.merge(other.external_force);
  if (wall_impulse.empty()) wall_impulse = std::move(other.wall_impulse);
}

std::vector<IdHistory> take_histories(const dem::DemSolver& solver,
                                      const std::vector<std::vector<std::size_t>>& row_sets) {
  dem::DemSolver::ContactHistory h;
  solver.contact_history(h);  // the entries with something to carry
  const auto id = ids_of(solver);
  const std::size_t walls = solver.walls().size();
  const auto external = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), solver.external_force());
  const std::vector<Vec3> impulse = solver.wall_impulses();
  std::vector<IdHistory> out(row_sets.size());
  std::vector<char> wanted(id.size(), 0);
  for (std::size_t k = 0; k < row_sets.size(); ++k) {
    IdHistory& o = out[k];
    for (std::size_t i : row_sets[k]) wanted.at(i) = 1;
    for (std::size_t p = 0; p < h.pairs.size(); ++p) {
      const auto i = static_cast<std::size_t>(h.pairs[p].i), j = static_cast<std::size_t>(h.pairs[p].j);
      if (wanted[i] || wanted[j]) o.pairs.insert(keyed_by_ids(id[i], id[j], h.state[p], h.spring[p]));
    }
    for (std::size_t i : row_sets[k]) {
      wanted[i] = 0;
      o.external_force.emplace(id[i], external(i));
      if (walls > 0 && h.wall_spring.size() >= (i + 1) * walls)
        o.wall_springs.emplace(id[i],
                               std::vector<Vec3>(h.wall_spring.begin() + static_cast<std::ptrdiff_t>(i * walls),
                                                 h.wall_spring.begin() + static_cast<std::ptrdiff_t>((i + 1) * walls)));
    }
    o.wall_impulse = impulse;
  }
  return out;
}

dem::DemSolver::ContactHistory contact_history_by_row(const dem::ParticleState& particles, const IdHistory& history,
                                                      std::size_t walls) {
  const auto id_view = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), particles.id);
  const std::int64_t* first = id_view.data();
  const std::int64_t* last = first + id_view.extent(0);
  auto row_of = [&](std::int64_t who) -> long {
    const std::int64_t* at = std::lower_bound(first, last, who);
    return at != last && *at == who ? static_cast<long>(at - first) : -1;
  };
  dem::DemSolver::ContactHistory out;
  for (const auto& [key, value] : history.pairs) {
    const long i = row_of(key.first), j = row_of(key.second);
    if (i < 0 || j < 0) continue;
    out.pairs.push_back({static_cast<int>(std::min(i, j)), static_cast<int>(std::max(i, j))});
    out.state.push_back(value.first);
    out.spring.push_back(value.second);
  }
  if (walls > 0) {
    out.wall_spring.assign(id_view.extent(0) * walls, Vec3{});
    for (std::size_t i = 0; i < id_view.extent(0); ++i) {
      const auto w = history.wall_springs.find(first[i]);
      if (w != history.wall_springs.end())
        std::copy(w->second.begin(), w->second.end(), out.wall_spring.begin() + static_cast<std::ptrdiff_t>(i * walls));
    }
  }
  return out;
}

void set_external_forces(dem::DemSolver& solver, const IdHistory& history) {
  const auto id = ids_of(solver);
  auto external = Kokkos::create_mirror_view(solver.external_force());
  for (std::size_t i = 0; i < id.size(); ++i) {
    const auto f = history.external_force.find(id[i]);
    external(i) = f != history.external_force.end() ? f->second : Vec3{};
  }
  Kokkos::deep_copy(solver.external_force(), external);
}

IdHistory take_history(const dem::DemSolver& solver, const std::vector<std::size_t>& rows) {
  return std::move(take_histories(solver, {rows}).front());
}

void apply_history(dem::DemSolver& solver, const IdHistory& history) {
  io::CheckpointData c;
  c.extras = solver.history();
  const auto id = ids_of(solver);
  const std::size_t walls = solver.walls().size();
  const auto pairs = from_words<contact::CandidatePair>(extra(c.extras, "dem_pairs").as_integers());
  std::vector<contact::PairState> state(pairs.size());
  std::vector<Vec3> spring(pairs.size());
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const std::int64_t id_i = id[static_cast<std::size_t>(pairs[p].i)], id_j = id[static_cast<std::size_t>(pairs[p].j)];
    const auto found = history.pairs.find(id_i < id_j ? IdPair{id_i, id_j} : IdPair{id_j, id_i});
    if (found == history.pairs.end()) continue;
    // In this solver's roles (keyed_by_ids read backwards).
    const auto entry = keyed_by_ids(id_i, id_j, found->second.first, found->second.second).second;
    state[p] = entry.first;
    state[p].gap_budget = -1.0;
    spring[p] = entry.second;
  }
  set_words(extra(c.extras, "dem_pair_state"), to_words(state));
  set_words(extra(c.extras, "dem_pair_spring"), to_words(spring));
  auto& wall_array = extra(c.extras, "dem_wall_spring");
  std::vector<Vec3> wall = from_words<Vec3>(wall_array.as_integers());
  auto& external_array = extra(c.extras, "dem_external_force");
  std::vector<Vec3> external = from_words<Vec3>(external_array.as_integers());
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (const auto f = history.external_force.find(id[i]); f != history.external_force.end()) external[i] = f->second;
    const auto w = history.wall_springs.find(id[i]);
    if (walls == 0 || w == history.wall_springs.end()) continue;
    std::copy(w->second.begin(), w->second.end(), wall.begin() + static_cast<std::ptrdiff_t>(i * walls));
  }
  set_words(wall_array, to_words(wall));
  set_words(external_array, to_words(external));
  if (!history.wall_impulse.empty()) {
    if (history.wall_impulse.size() != walls)
      throw std::runtime_error("contact history: a wall impulse for " + std::to_string(history.wall_impulse.size()) +
                               " walls, the scene has " + std::to_string(walls));
    set_words(extra(c.extras, "dem_wall_impulse"), to_words(history.wall_impulse));
  }
  solver.restore_history(c);
}

std::vector<char> pack_history(const IdHistory& history) {
  std::vector<char> out;
  put(out, static_cast<std::uint64_t>(history.pairs.size()));
  for (const auto& [key, value] : history.pairs) {
    put(out, key);
    put(out, value.first);
    put(out, value.second);
  }
  put(out, static_cast<std::uint64_t>(history.wall_springs.size()));
  for (const auto& [who, rows] : history.wall_springs) {
    put(out, who);
    put(out, static_cast<std::uint64_t>(rows.size()));
    for (const Vec3& v : rows) put(out, v);
  }
  put(out, static_cast<std::uint64_t>(history.external_force.size()));
  for (const auto& [who, f] : history.external_force) {
    put(out, who);
    put(out, f);
  }
  put(out, static_cast<std::uint64_t>(history.wall_impulse.size()));
  for (const Vec3& v : history.wall_impulse) put(out, v);
  return out;
}

IdHistory unpack_history(const std::vector<char>& bytes) {
  IdHistory h;
  std::size_t at = 0;
  for (auto n = take<std::uint64_t>(bytes, at); n > 0; --n) {
    const auto key = take<IdPair>(bytes, at);
    const auto st = take<contact::PairState>(bytes, at);
    h.pairs.emplace_hint(h.pairs.end(), key, std::make_pair(st, take<Vec3>(bytes, at)));
  }
  for (auto n = take<std::uint64_t>(bytes, at); n > 0; --n) {
    const auto who = take<std::int64_t>(bytes, at);
    std::vector<Vec3> rows(take<std::uint64_t>(bytes, at));
    for (Vec3& v : rows) v = take<Vec3>(bytes, at);
    h.wall_springs.emplace_hint(h.wall_springs.end(), who, std::move(rows));
  }
  for (auto n = take<std::uint64_t>(bytes, at); n > 0; --n) {
    const auto who = take<std::int64_t>(bytes, at);
    h.external_force.emplace_hint(h.external_force.end(), who, take<Vec3>(bytes, at));
  }
  h.wall_impulse.resize(take<std::uint64_t>(bytes, at));
  for (Vec3& v : h.wall_impulse) v = take<Vec3>(bytes, at);
  if (at != bytes.size()) throw std::runtime_error("a contact-history message is longer than its contents");
  return h;
}

std::vector<io::ExtraArray> history_arrays(const IdHistory& history) {
  std::vector<std::int64_t> ids;
  std::vector<contact::PairState> state;
  std::vector<Vec3> spring;
  for (const auto& [key, value] : history.pairs) {
    ids.insert(ids.end(), {key.first, key.second});
    state.push_back(value.first);
    spring.push_back(value.second);
  }
  std::vector<std::int64_t> wall_ids, force_ids;
  std::vector<Vec3> wall, force;
  std::size_t walls = 0;
  for (const auto& [who, rows] : history.wall_springs) {
    walls = rows.size();
    wall_ids.push_back(who);
    wall.insert(wall.end(), rows.begin(), rows.end());
  }
  for (const auto& [who, f] : history.external_force) {
    force_ids.push_back(who);
    force.push_back(f);
  }
  auto words = [](const char* name, std::vector<std::int64_t> w) {
    const std::size_t n = w.size();
    return io::ExtraArray::integers(name, {n}, std::move(w));
  };
  return {words("id_history_pair_ids", std::move(ids)),
          words("id_history_pair_state", to_words(state)),
          words("id_history_pair_spring", to_words(spring)),
          words("id_history_wall_ids", std::move(wall_ids)),
          io::ExtraArray::integers("id_history_walls", {1}, {static_cast<std::int64_t>(walls)}),
          words("id_history_wall_spring", to_words(wall)),
          words("id_history_force_ids", std::move(force_ids)),
          words("id_history_external_force", to_words(force)),
          words("id_history_wall_impulse", to_words(history.wall_impulse))};
}

bool has_id_history(const io::CheckpointData& checkpoint) {
  return checkpoint.find_extra("id_history_pair_ids") != nullptr;
}

IdHistory history_from_arrays(const io::CheckpointData& c, const std::vector<std::int64_t>* only) {
  const auto held = [&](std::int64_t who) { return !only || std::binary_search(only->begin(), only->end(), who); };
  IdHistory h;
  const auto& ids = need(c, "id_history_pair_ids").as_integers();
  const auto state = from_words<contact::PairState>(need(c, "id_history_pair_state").as_integers());
  const auto spring = from_words<Vec3>(need(c, "id_history_pair_spring").as_integers());
  if (ids.size() != 2 * state.size() || spring.size() != state.size())
    throw std::runtime_error("checkpoint: the id-keyed pair history has mismatched arrays");
  for (std::size_t p = 0; p < state.size(); ++p)
    if (held(ids[2 * p]) && held(ids[2 * p + 1]))
      h.pairs.emplace(IdPair{ids[2 * p], ids[2 * p + 1]}, std::make_pair(state[p], spring[p]));
  const auto& wall_ids = need(c, "id_history_wall_ids").as_integers();
  const auto walls = static_cast<std::size_t>(need(c, "id_history_walls").as_integers().at(0));
  const auto wall = from_words<Vec3>(need(c, "id_history_wall_spring").as_integers());
  if (wall.size() != wall_ids.size() * walls)
    throw std::runtime_error("checkpoint: the id-keyed wall springs have mismatched arrays");
  for (std::size_t k = 0; k < wall_ids.size(); ++k)
    if (held(wall_ids[k]))
      h.wall_springs.emplace(wall_ids[k], std::vector<Vec3>(wall.begin() + static_cast<std::ptrdiff_t>(k * walls),
                                                          wall.begin() + static_cast<std::ptrdiff_t>((k + 1) * walls)));
  const auto& force_ids = need(c, "id_history_force_ids").as_integers();
  const auto force = from_words<Vec3>(need(c, "id_history_external_force").as_integers());
  if (force.size() != force_ids.size())
    throw std::runtime_error("checkpoint: the id-keyed external forces have mismatched arrays");
  for (std::size_t k = 0; k < force.size(); ++k)
    if (held(force_ids[k])) h.external_force.emplace(force_ids[k], force[k]);
  h.wall_impulse = from_words<Vec3>(need(c, "id_history_wall_impulse").as_integers());
  return h;
}

void check_history_layout(const io::CheckpointData& checkpoint) {
  const io::ExtraArray* stored = checkpoint.find_extra("dem_history_layout");
  if (!stored) return;  // written before the layout record: today's layout
  if (stored->as_integers() != dem::history_layout())
    throw std::runtime_error(
        "checkpoint contact history was written by a build with another PairState/CandidatePair layout; "
        "restart it with the sqdem build that wrote it");
}

IdHistory history_from_rows(const io::CheckpointData& c, const std::vector<std::int64_t>* only) {
  check_history_layout(c);
  const auto held = [&](std::int64_t who) { return !only || std::binary_search(only->begin(), only->end(), who); };
  const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.particles.id);
  const std::size_t n = id.extent(0);
  const auto pairs = from_words<contact::CandidatePair>(need(c, "dem_pairs").as_integers());
  const auto state = from_words<contact::PairState>(need(c, "dem_pair_state").as_integers());
  const auto spring = from_words<Vec3>(need(c, "dem_pair_spring").as_integers());
  const auto wall = from_words<Vec3>(need(c, "dem_wall_spring").as_integers());
  const auto external = from_words<Vec3>(need(c, "dem_external_force").as_integers());
  if (state.size() != pairs.size() || spring.size() != pairs.size() || external.size() != n ||
      (n > 0 && wall.size() % n != 0))
    throw std::runtime_error("checkpoint: the DEM contact history does not match its " + std::to_string(n) +
                             " particles");
  IdHistory h;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const auto i = static_cast<std::size_t>(pairs[p].i), j = static_cast<std::size_t>(pairs[p].j);
    if (i >= n || j >= n) throw std::runtime_error("checkpoint: a DEM pair names a particle it does not hold");
    if (held(id(i)) && held(id(j)) && dem::carries_history(state[p], spring[p]))
      h.pairs.insert(keyed_by_ids(id(i), id(j), state[p], spring[p]));
  }
  const std::size_t walls = n > 0 ? wall.size() / n : 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!held(id(i))) continue;
    h.external_force.emplace(id(i), external[i]);
    if (walls > 0)
      h.wall_springs.emplace(id(i), std::vector<Vec3>(wall.begin() + static_cast<std::ptrdiff_t>(i * walls),
                                                      wall.begin() + static_cast<std::ptrdiff_t>((i + 1) * walls)));
  }
  if (const io::ExtraArray* w = c.find_extra("dem_wall_impulse")) h.wall_impulse = from_words<Vec3>(w->as_integers());
  return h;
}

}  // namespace sqdem::parallel
