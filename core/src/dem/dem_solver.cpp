#include "sqdem/dem/dem_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include "contact_gather.hpp"
#include "sqdem/contact/broad_phase.hpp"
#include "sqdem/contact/candidate_filter.hpp"
#include "sqdem/contact/narrow_phase.hpp"
#include "sqdem/contact_laws/fused_contact.hpp"
#include "sqdem/plugin/pair_contact_law.hpp"
#include "sqdem/dem/integrator.hpp"

namespace sqdem::dem {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Per-particle sums of the scatter: atomic on threaded backends, plain on Serial (fused_contact.hpp).
KOKKOS_INLINE_FUNCTION void add_to(Vec3& target, const Vec3& v) {
  contact_laws::accumulate<Kokkos::DefaultExecutionSpace>(target, v);
}

contact::PeriodicBox periodic_box_of(const DemOptions& o) {
  contact::PeriodicBox box;
  box.length = o.box.length();
  for (int k = 0; k < 3; ++k) box.periodic[k] = o.box.periodic[k];
  return box;
}

contact::BroadPhaseOptions broad_options(const DemOptions& o) {
  contact::BroadPhaseOptions b;
  b.skin = o.skin;
  b.periodic = o.box.periodic;
  b.lo = o.box.lower;
  b.hi = o.box.upper;
  return b;
}

}  // namespace

bool carries_history(const contact::PairState& state, const Vec3& spring) {
  return state.valid || state.has_separation || norm2(spring) > 0.0;
}

struct DemSolver::Impl {
  explicit Impl(const DemOptions& o) : broad(broad_options(o)) {}
  contact::CellListBroadPhase broad;
  Kokkos::View<double*> radius;  // bounding radius per particle (broad phase)
  // Scenes with non-spheres trim the candidates by shape at each rebuild
  // (candidate_filter.hpp). Per particle, whether its pairs may be dropped,
  // and for those the semi-axes of an ellipsoid containing it, which the
  // rotation-aware rebuild test needs (zero: rotation not counted).
  Kokkos::View<int*> may_drop;
  Kokkos::View<Vec3*> turn_extent;
  // Per particle, 1: no pairs with other passive ones (set_passive); empty:
  // none. keep_pair: drop_passive_pairs()'s flags per candidate.
  Kokkos::View<int*> passive, keep_pair;
  // The trim pays when lists live long: it costs one OBB test per candidate
  // at the build and saves the dropped candidates' narrow-phase rejects and
  // force-kernel visits at every step the list lives (trim_candidates()).
  long last_build_step = -1;   // step of the last build
  long list_lifetime = 0;      // steps the list before it lived
  double drop_fraction = 1.0;  // dropped / examined at the last trim (1 until measured)
  // Per candidate pair, aligned with broad.pairs().
  // Entries [0, broad.num_pairs()) are live; the spares are the previous
  // rebuild's buffers, reused by the next one.
  Kokkos::View<contact::PairState*> pair_state, spare_state;
  Kokkos::View<Vec3*> pair_spring, spare_spring;
  Kokkos::View<contact::ContactGeometry*> pair_geometry;
  // Per-particle rotation matrices (and ellipsoid moments) of this step,
  // filled by the narrow phase and read again by the wall contacts.
  contact::NarrowPhaseWorkspace narrow;
  // Per (particle, wall): index i * walls + w.
  Kokkos::View<Vec3*> wall_spring;
  Kokkos::View<contact::ContactGeometry*> wall_geometry;
  // Batch handed to the contact law: pair contacts first, then wall contacts.
  Kokkos::View<int*> batch_source;  // pair index p >= 0, or -(i * walls + w) - 1
  Kokkos::View<ContactKinematics*> kinematics;
  Kokkos::View<Wall*> walls;         // device copy of walls_, refreshed each step without reallocating
  Kokkos::View<Vec3*> wall_impulse;  // per wall: time integral of the force the particles exert on it
  Kokkos::View<double*[3]> spring, force, rolling;
};

DemSolver::DemSolver(ParticleState state, ShapeTable shapes, std::vector<ContactMaterial> materials,
                     std::shared_ptr<ContactLaw> law, std::vector<Wall> walls, const DemOptions& options,
                     double time, long steps)
    : state_(std::move(state)),
      shapes_(std::move(shapes)),
      materials_(std::move(materials)),
      law_(std::move(law)),
      walls_(std::move(walls)),
      options_(options),
      impl_(std::make_unique<Impl>(options)),
      time_(time),
      steps_(steps) {
  if (!(options_.dt > 0.0)) throw std::invalid_argument("DEM time step must be positive");
  if (!law_) throw std::invalid_argument("a DEM scene needs a contact law");
  shapes_.upload();
  all_spheres_ = !shapes_.shapes.empty();
  for (const auto& shape : shapes_.shapes)
    all_spheres_ = all_spheres_ && shape.kind() == geometry::ShapeKind::Sphere;
  law_->set_materials(materials_);
  // Separated ellipsoid pairs skip their certificate while both bodies'
  // travel stays below the gap it showed (narrow_phase.hpp); the travel is
  // checkpointed (history()), so restarts keep the same bits.
  impl_->narrow.carry_gaps = true;
  external_force_ = Kokkos::View<Vec3*>("external_force", state_.size());
  impl_->wall_spring = Kokkos::View<Vec3*>("wall_spring", state_.size() * walls_.size());
  // Forces at t = 0 so that the first half kick uses them.
  rebuild_neighbours(false);  // a restart restores the list on this order
  compute_forces();
}

void DemSolver::replace_particles(ParticleState state, const ContactHistory& history,
                                  const std::vector<char>& passive) {
  if (history.state.size() != history.pairs.size() || history.spring.size() != history.pairs.size())
    throw std::invalid_argument("DEM contact history: one state and one spring per pair");
  const std::size_t rows = state.size() * walls_.size();
  if (!history.wall_spring.empty() && history.wall_spring.size() != rows)
    throw std::invalid_argument("DEM contact history: one wall spring per particle and wall");
  Impl& m = *impl_;
  state_ = std::move(state);
  external_force_ = Kokkos::View<Vec3*>("external_force", state_.size());
  counted_ = Kokkos::View<bool*>();  // the flags were the old particles' (set_counted)
  m.wall_spring = Kokkos::View<Vec3*>("wall_spring", rows);
  if (!history.wall_spring.empty()) {
    const Kokkos::View<const Vec3*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> given(
        history.wall_spring.data(), rows);
    Kokkos::deep_copy(m.wall_spring, given);
  }
  upload_passive(passive);
  // The narrow phase's travel is by the old numbering (the old list is not
  // read: the rebuild carries `history` instead).
  m.narrow.forget_motion();
  rebuild_neighbours(false, &history);
}

void DemSolver::set_passive(const std::vector<char>& passive) {
  upload_passive(passive);
  rebuild_neighbours(false);
}

void DemSolver::upload_passive(const std::vector<char>& passive) {
  Impl& m = *impl_;
  if (passive.empty()) {
    m.passive = Kokkos::View<int*>();
    return;
  }
  if (passive.size() != state_.size())
    throw std::invalid_argument("DEM passive flags: one per particle (" + std::to_string(passive.size()) +
                                " for " + std::to_string(state_.size()) + ")");
  m.passive = Kokkos::View<int*>("passive", passive.size());
  auto h = Kokkos::create_mirror_view(m.passive);
  for (std::size_t i = 0; i < passive.size(); ++i) h(i) = passive[i] ? 1 : 0;
  Kokkos::deep_copy(m.passive, h);
}

void DemSolver::drop_passive_pairs() {
  Impl& m = *impl_;
  const int count = m.broad.num_pairs();
  if (m.passive.extent(0) == 0 || count == 0) return;
  if (static_cast<int>(m.keep_pair.extent(0)) < count)
    m.keep_pair = Kokkos::View<int*>("keep_pair", static_cast<std::size_t>(count + count / 4 + 16));
  const auto pairs = m.broad.pairs();
  const auto passive = m.passive;
  const auto keep = m.keep_pair;
  int dropped = 0;
  Kokkos::parallel_reduce(
      "sqdem::dem::drop_passive_pairs", count,
      KOKKOS_LAMBDA(const int p, int& d) {
        keep(p) = passive(pairs(p).i) && passive(pairs(p).j) ? 0 : 1;
        d += 1 - keep(p);
      },
      dropped);
  if (dropped > 0) m.broad.retain(keep);
}

DemSolver::~DemSolver() = default;

void DemSolver::rebuild_neighbours(const bool may_sort, const ContactHistory* carried) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  // History with something to carry, as rows per old particle index: the
  // old list's entries, or `carried`'s (replace_particles()). The broad phase
  // lists each pair once as (i, j), i < j by index, and deletion and
  // appending keep the order of the survivors, so a pair keeps its roles
  // and is found again by its (old i, old j). This matches by particle
  // identity, as an id-keyed map would, without hashing.
  const std::size_t old_n = state_.size();
  std::vector<int> row_start, row_j, row_pair;
  Kokkos::View<contact::PairState*, Kokkos::HostSpace> old_state;
  Kokkos::View<Vec3*, Kokkos::HostSpace> old_spring;
  const contact::PairState* from_state = nullptr;  // entry row_pair[k] of row_j[k]
  const Vec3* from_spring = nullptr;
  // Rows of the entries p < count with carry(p), pair(p) their (i, j).
  const auto index_rows = [&](int count, const auto& pair, const auto& carry) {
    row_start.assign(old_n + 1, 0);
    for (int p = 0; p < count; ++p)
      if (carry(p)) ++row_start[static_cast<std::size_t>(pair(p).i) + 1];
    for (std::size_t i = 0; i < old_n; ++i) row_start[i + 1] += row_start[i];
    std::vector<int> fill(row_start.begin(), row_start.end() - 1);
    row_j.assign(static_cast<std::size_t>(row_start[old_n]), 0);
    row_pair.assign(row_j.size(), 0);
    for (int p = 0; p < count; ++p)
      if (carry(p)) {
        const auto k = static_cast<std::size_t>(fill[static_cast<std::size_t>(pair(p).i)]++);
        row_j[k] = pair(p).j;
        row_pair[k] = p;
      }
  };
  if (carried) {
    for (const auto& pair : carried->pairs)
      if (pair.i < 0 || pair.i >= pair.j || static_cast<std::size_t>(pair.j) >= old_n)
        throw std::invalid_argument("DEM contact history: a pair (" + std::to_string(pair.i) + ", " +
                                    std::to_string(pair.j) + ") is not i < j < " + std::to_string(old_n));
    index_rows(
        static_cast<int>(carried->pairs.size()),
        [&](int p) { return carried->pairs[static_cast<std::size_t>(p)]; }, [](int) { return true; });
    from_state = carried->state.data();
    from_spring = carried->spring.data();
  } else if (const int old_count = m.broad.num_pairs(); old_count > 0) {
    const auto old_pairs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.broad.pairs());
    old_state = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.pair_state);
    old_spring = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.pair_spring);
    index_rows(
        old_count, [&](int p) { return old_pairs(p); },
        [&](int p) { return carries_history(old_state(p), old_spring(p)); });
    from_state = old_state.data();
    from_spring = old_spring.data();
  }

  std::vector<std::size_t> kept;  // new index -> old index, when particles were deleted or sorted
  delete_fallen(kept);
  if (may_sort && spatial_sort_due()) {
    const std::vector<std::size_t> order = cell_order();
    reorder_particles(order);
    if (kept.empty()) {
      kept = order;
    } else {
      std::vector<std::size_t> composed(order.size());
      for (std::size_t k = 0; k < order.size(); ++k) composed[k] = kept[order[k]];
      kept.swap(composed);
    }
    ++spatial_sorts_;
  }

  // Bounding radii per particle, then the cell list.
  const std::size_t n = state_.size();
  if (m.radius.extent(0) != n) m.radius = Kokkos::View<double*>("bounding_radius", n);
  const auto radius = m.radius;
  const auto shape = state_.shape;
  const auto bounding = shapes_.bounding_radius;
  Kokkos::parallel_for(
      "sqdem::dem::radii", n, KOKKOS_LAMBDA(const int i) { radius(i) = bounding(shape(i)); });
  m.broad.build(state_.position, m.radius);
  drop_passive_pairs();
  if (m.last_build_step >= 0) m.list_lifetime = steps_ - m.last_build_step;
  m.last_build_step = steps_;
  if (!all_spheres_) trim_candidates();
  ++rebuilds_;

  // New history in the spare buffers (reused: no allocation, no page faults
  // per rebuild): carried entries copied, the others reset.
  const int count = m.broad.num_pairs();
  if (static_cast<int>(m.spare_state.extent(0)) < count) {
    const std::size_t capacity = static_cast<std::size_t>(count + count / 4 + 16);
    m.spare_state = Kokkos::View<contact::PairState*>("pair_state", capacity);
    m.spare_spring = Kokkos::View<Vec3*>("pair_spring", capacity);
  }
  std::swap(m.pair_state, m.spare_state);
  std::swap(m.pair_spring, m.spare_spring);
  // The narrow phase writes every entry before the gather reads it; spheres never use it.
  if (!all_spheres_ || !options_.newton.sphere_short_path)
    if (static_cast<int>(m.pair_geometry.extent(0)) < count)
      m.pair_geometry = Kokkos::View<contact::ContactGeometry*>("pair_geometry", m.pair_state.extent(0));
  {
    const auto new_pairs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.broad.pairs());
    auto h_state = Kokkos::create_mirror_view(m.pair_state);
    auto h_spring = Kokkos::create_mirror_view(m.pair_spring);
    for (int p = 0; p < count; ++p) {
      contact::PairState state;
      Vec3 spring;
      if (!row_j.empty()) {
        std::size_t i = kept.empty() ? static_cast<std::size_t>(new_pairs(p).i) : kept[new_pairs(p).i];
        std::size_t j = kept.empty() ? static_cast<std::size_t>(new_pairs(p).j) : kept[new_pairs(p).j];
        // A spatial sort can swap a pair's roles (its old i after its old j).
        const bool swapped = i > j;
        if (swapped) std::swap(i, j);
        if (i < old_n)
          for (int k = row_start[i]; k < row_start[i + 1]; ++k)
            if (row_j[static_cast<std::size_t>(k)] == static_cast<int>(j)) {
              const auto old = static_cast<std::size_t>(row_pair[static_cast<std::size_t>(k)]);
              // Swapped roles: the spring is the tangential displacement of
              // A relative to B, so it changes sign exactly; the narrow
              // phase's state is in A's and B's frames, so it starts cold.
              if (swapped) {
                spring = -from_spring[old];
              } else {
                state = from_state[old];
                spring = from_spring[old];
              }
              // A carried gap is measured against the travel its solver tracked.
              if (carried) state.gap_budget = -1.0;
              break;
            }
      }
      h_state(p) = state;
      h_spring(p) = spring;
    }
    Kokkos::deep_copy(m.pair_state, h_state);
    Kokkos::deep_copy(m.pair_spring, h_spring);
  }
  timers_.broad += seconds_since(t0);
}

// After pairs were appended to the list (CellListBroadPhase::
// reset_clear_movers): fresh history for them, the arrays grown if needed
// (their contents kept).
void DemSolver::extend_pair_arrays(const int added) {
  Impl& m = *impl_;
  const int count = m.broad.num_pairs();
  const auto grow = [&](auto& view) {
    if (static_cast<int>(view.extent(0)) < count) Kokkos::resize(view, count + count / 4 + 16);
  };
  const int first = count - added;
  grow(m.pair_state);
  grow(m.pair_spring);
  if (m.pair_geometry.extent(0) > 0 || !all_spheres_ || !options_.newton.sphere_short_path)
    grow(m.pair_geometry);
  const auto state = m.pair_state;
  const auto spring = m.pair_spring;
  Kokkos::parallel_for(
      "sqdem::dem::fresh_pairs", Kokkos::RangePolicy<>(first, count), KOKKOS_LAMBDA(const int p) {
        state(p) = contact::PairState{};
        spring(p) = Vec3{};
      });
  // The narrow phase forgets its gap budgets whenever the states view is
  // replaced, which a resize may or may not do depending on the capacity a
  // run happens to have (a restarted one has none to spare): forget them
  // on every append, so restarts keep the same bits.
  m.narrow.last_states = nullptr;
}

// Drops the candidates that cannot touch before the next rebuild
// (candidate_filter.hpp). A particle whose surface turns faster than a
// quarter of the fastest centre moves keeps all its pairs and its rotation
// is not counted: otherwise one spinning rattler would expire the list for
// everyone. With that choice the rotation terms add at most a quarter to
// the fastest translation, so lists last about as long as untrimmed ones.
//
// Only when it pays: the test of a candidate costs about three times what
// a dropped one costs per step (bench/dem/RESULTS.md), so the list is
// trimmed when the last one lived at least kTrimPayback / drop_fraction
// steps. Settled beds live 50-100 steps and drop a quarter; a discharging
// hopper rebuilds every few steps and drops a few percent, so it is not
// trimmed (and its rotation is not counted).
void DemSolver::trim_candidates() {
  constexpr double kTrimPayback = 4.0;
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  if (m.turn_extent.extent(0) != n) {
    m.turn_extent = Kokkos::View<Vec3*>("turn_extent", n);
    m.may_drop = Kokkos::View<int*>("may_drop", n);
  }
  m.broad.record_orientations(state_.orientation);
  if (static_cast<double>(m.list_lifetime) * m.drop_fraction < kTrimPayback) {
    Kokkos::deep_copy(m.turn_extent, Vec3{});  // an untrimmed list: translation alone expires it
    return;
  }
  const auto velocity = state_.velocity;
  double fastest = 0.0;
  Kokkos::parallel_reduce(
      "sqdem::dem::fastest_centre", n,
      KOKKOS_LAMBDA(const int i, double& v) { v = norm2(velocity(i)) > v ? norm2(velocity(i)) : v; },
      Kokkos::Max<double>(fastest));
  const double spin_limit = 0.25 * std::sqrt(fastest);
  const auto extent = m.turn_extent;
  const auto may_drop = m.may_drop;
  const auto omega = state_.angular_velocity;
  const auto shape = state_.shape;
  const auto shapes = shapes_.device_shapes;
  const auto bounding = shapes_.bounding_radius;
  Kokkos::parallel_for(
      "sqdem::dem::turn_extent", n, KOKKOS_LAMBDA(const int i) {
        const geometry::SuperQuadric& q = shapes(shape(i));
        const double r = bounding(shape(i));
        if (q.kind() == geometry::ShapeKind::Sphere) {  // turning moves no surface
          extent(i) = Vec3{};
          may_drop(i) = 1;
          return;
        }
        may_drop(i) = norm(omega(i)) * r <= spin_limit ? 1 : 0;
        // Blocky shapes lie in their bounding sphere, not in the ellipsoid of their semi-axes.
        const Vec3 e = q.kind() == geometry::ShapeKind::Ellipsoid ? Vec3{q.a, q.b, q.c} : Vec3{r, r, r};
        extent(i) = may_drop(i) ? e : Vec3{};
      });
  const contact::NarrowPhaseParticles particles{state_.position, state_.orientation, state_.shape,
                                                shapes_.device_shapes, shapes_.bounding_radius};
  const contact::CandidateFilterCounts counts = contact::drop_separated_candidates(
      m.broad, particles, periodic_box_of(options_), m.may_drop, 0.5 * options_.skin);
  if (counts.examined > 0) m.drop_fraction = static_cast<double>(counts.dropped) / counts.examined;
  ++trimmed_rebuilds_;
  trimmed_pairs_ += counts.dropped;
}

void DemSolver::delete_fallen(std::vector<std::size_t>& keep) {
  keep.clear();
  if (!std::isfinite(options_.delete_below_z)) return;
  const std::size_t n = state_.size();
  auto pos = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.position);
  keep.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (pos(i).z >= options_.delete_below_z) keep.push_back(i);
  if (keep.size() == n) {
    keep.clear();  // nothing deleted: indices are unchanged
    return;
  }
  reorder_particles(keep);  // in order, so pair roles stay
  deleted_ += static_cast<long>(n - keep.size());
}

// Spatial sort: particles renumbered along a Morton curve of the broad
// phase's cells, so that neighbours are near in memory and a pair's loads
// of particle j mostly hit the L1 cache (a poured bed is in insertion order,
// random within each pour; sorting cut the sphere bed's L1 data misses by a
// third under cachegrind). Every sort_every_rebuilds-th rebuild, counted by
// rebuilds_ (checkpointed), so restarts sort at the same steps. Scenes
// smaller than sort_min_particles fit in the cache and keep their numbering.
bool DemSolver::spatial_sort_due() const {
  // Two particles at least: cell_order() reads the first, and one has no order to improve.
  return options_.sort_every_rebuilds > 0 &&
         state_.size() >= std::max<std::size_t>(options_.sort_min_particles, 2) &&
         rebuilds_ % options_.sort_every_rebuilds == 0;
}

std::vector<std::size_t> DemSolver::cell_order() const {
  const std::size_t n = state_.size();
  auto pos = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.position);
  auto shape = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.shape);
  auto bounding = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), shapes_.bounding_radius);
  Vec3 lo = pos(0);
  double largest = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], pos(i)[d]);
    largest = std::max(largest, bounding(shape(i)));
  }
  const double cell = 2.0 * largest + options_.skin;
  // 21 bits per axis, interleaved: z, y, x from the top.
  const auto spread = [](std::uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t c[3];
    for (int d = 0; d < 3; ++d)
      c[d] = static_cast<std::uint64_t>(std::min(std::floor((pos(i)[d] - lo[d]) / cell), 2097151.0));
    keyed[i] = {spread(c[0]) | spread(c[1]) << 1 | spread(c[2]) << 2, i};
  }
  std::sort(keyed.begin(), keyed.end());  // ties by index: deterministic
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = keyed[k].second;
  return order;
}

// Renumbers the particles: new index k is old particle source[k] (a
// permutation, or an increasing subset for deletions). Every per-particle
// array follows; a permutation keeps each view's allocation, so views held
// elsewhere see the new order.
void DemSolver::reorder_particles(const std::vector<std::size_t>& source) {
  const std::size_t m = source.size();
  auto take = [&](auto& view, const std::size_t rows_per_particle = 1) {
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
    using Host = decltype(h);
    Host out(Kokkos::view_alloc(Kokkos::WithoutInitializing, "reordered"), m * rows_per_particle);
    for (std::size_t k = 0; k < m; ++k)
      for (std::size_t r = 0; r < rows_per_particle; ++r) {
        const std::size_t to = k * rows_per_particle + r, from = source[k] * rows_per_particle + r;
        if constexpr (Host::rank == 2) {
          for (std::size_t c = 0; c < h.extent(1); ++c) out(to, c) = h(from, c);
        } else {
          out(to) = h(from);
        }
      }
    if (view.extent(0) != m * rows_per_particle) Kokkos::resize(view, m * rows_per_particle);
    Kokkos::deep_copy(view, out);
  };
  take(state_.position);
  take(state_.velocity);
  take(state_.angular_velocity);
  take(state_.orientation);
  take(state_.force);
  take(state_.torque);
  take(state_.image);
  take(state_.mass);
  take(state_.inertia);
  take(state_.shape);
  take(state_.material);
  take(state_.colour);
  take(state_.id);
  take(external_force_);
  if (counted_.extent(0) != 0) take(counted_);
  // Wall history rows follow their particle.
  if (!walls_.empty()) take(impl_->wall_spring, walls_.size());
  if (impl_->passive.extent(0) > 0) take(impl_->passive);
  // The narrow phase's travel is keyed by index.
  impl_->narrow.forget_motion();
}

void DemSolver::add_particles(const ParticleState& more) {
  const std::size_t n = state_.size(), k = more.size();
  if (k == 0) return;
  auto append = [&](auto& view, const auto& extra) {
    Kokkos::resize(view, n + k);
    if constexpr (std::decay_t<decltype(view)>::rank == 2) {
      Kokkos::deep_copy(Kokkos::subview(view, std::make_pair(n, n + k), Kokkos::ALL), extra);
    } else {
      Kokkos::deep_copy(Kokkos::subview(view, std::make_pair(n, n + k)), extra);
    }
  };
  append(state_.position, more.position);
  append(state_.velocity, more.velocity);
  append(state_.angular_velocity, more.angular_velocity);
  append(state_.orientation, more.orientation);
  append(state_.force, more.force);
  append(state_.torque, more.torque);
  append(state_.image, more.image);
  append(state_.mass, more.mass);
  append(state_.inertia, more.inertia);
  append(state_.shape, more.shape);
  append(state_.material, more.material);
  append(state_.colour, more.colour);
  append(state_.id, more.id);
  Kokkos::resize(external_force_, n + k);
  if (counted_.extent(0) != 0) {  // new rows count
    Kokkos::resize(counted_, n + k);
    Kokkos::deep_copy(Kokkos::subview(counted_, std::make_pair(n, n + k)), true);
  }
  Kokkos::resize(impl_->wall_spring, (n + k) * walls_.size());  // new rows are zero: no history
  // New flags are zero: not passive.
  if (impl_->passive.extent(0) > 0) Kokkos::resize(impl_->passive, n + k);
  rebuild_neighbours(true);
  compute_forces();
}

void DemSolver::compute_forces() {
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  const int num_walls = static_cast<int>(walls_.size());
  const auto force = state_.force;
  const auto torque = state_.torque;
  const auto external = external_force_;
  Kokkos::parallel_for(
      "sqdem::dem::reset_forces", n, KOKKOS_LAMBDA(const int i) {
        force(i) = external(i);
        torque(i) = Vec3{};
      });

  // Narrow phase over the candidate pairs (spheres: inside the gather below).
  auto t0 = Clock::now();
  const int num_pairs = m.broad.num_pairs();
  const contact::PeriodicBox periodic_box = periodic_box_of(options_);
  const bool spheres = all_spheres_ && options_.newton.sphere_short_path;
  if (!spheres) {
    contact::NarrowPhaseParticles particles{state_.position, state_.orientation, state_.shape,
                                            shapes_.device_shapes, shapes_.bounding_radius};
    const contact::ContactCounters narrow_counts =
        contact::run_narrow_phase(m.broad.pairs(), num_pairs, particles, periodic_box, m.pair_state,
                                  m.pair_geometry, options_.newton, m.narrow);
    counters_ += narrow_counts;
    if (narrow_counts.failures > 0) {
      // Report the first unresolved pair by particle ids; never drop it silently.
      auto h_geo = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.pair_geometry);
      auto h_pairs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.broad.pairs());
      auto h_ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.id);
      for (int p = 0; p < num_pairs; ++p)
        if (h_geo(p).status & contact::kUnresolved)
          throw std::runtime_error(
              "contact detection failed for particles " + std::to_string(h_ids(h_pairs(p).i)) + " and " +
              std::to_string(h_ids(h_pairs(p).j)) + " at step " + std::to_string(steps_) +
              " (t = " + std::to_string(time_) + " s): no method resolved the pair");
    }
  }

  // Wall contacts (spheres: inside the gather below).
  upload_walls();
  if (!spheres && num_walls > 0) {
    if (m.wall_geometry.extent(0) != n * static_cast<std::size_t>(num_walls))
      m.wall_geometry = Kokkos::View<contact::ContactGeometry*>("wall_geometry", n * num_walls);
    const auto walls = m.walls;
    const auto pos = state_.position;
    const auto rotation = m.narrow.rotation;  // this step's, from the narrow phase above
    const auto shape = state_.shape;
    const auto shapes = shapes_.device_shapes;
    const auto bounding = shapes_.bounding_radius;
    const auto sphere = shapes_.is_sphere;
    const auto geo = m.wall_geometry;
    const double time = time_;
    Kokkos::parallel_for(
        "sqdem::dem::wall_contacts", n, KOKKOS_LAMBDA(const int i) {
          const Vec3 x = pos(i);
          const double reach = bounding(shape(i));
          for (int w = 0; w < num_walls; ++w) {
            contact::ContactGeometry& g = geo(i * num_walls + w);
            // Most slots are beyond the bounding sphere: only the flag is
            // written (the contact kernels read nothing else of a slot out
            // of contact), not a whole zeroed record.
            if (dot(x - walls(w).point, walls(w).normal) >= reach) {
              g.in_contact = false;
              continue;
            }
            contact::PosedShape body;
            body.shape = shapes(shape(i));
            body.x = x;
            body.R = rotation(i);
            body.bounding_radius = reach;
            g = wall_contact(body, sphere(shape(i)), walls(w), time);
          }
        });
  }
  if (!spheres) timers_.narrow += seconds_since(t0);

  const int num_wall_slots = static_cast<int>(n) * num_walls;
  const detail::GatherBodies bodies{
      state_.position,         state_.velocity,      state_.angular_velocity, state_.mass,
      state_.material,         state_.shape,         shapes_.contact_radius,  shapes_.effective_radius,
      shapes_.bounding_radius, shapes_.device_shapes};
  if (static_cast<int>(m.wall_impulse.extent(0)) != num_walls)
    Kokkos::resize(m.wall_impulse, static_cast<std::size_t>(num_walls));
  if (!spheres) t0 = Clock::now();
  auto count_sphere_pairs = [&](int contacts) {
    contact::ContactCounters sphere_counts;  // what the narrow phase counts for the sphere short path
    sphere_counts.pairs = sphere_counts.newton_solves = num_pairs;
    sphere_counts.contacts = contacts;
    counters_ += sphere_counts;
  };

  // Fused path: the law goes from the contacts to the particle forces in
  // one kernel per kind (for spheres geometry included), no batch arrays.
  FusedContactBatch fused;
  fused.pairs = m.broad.pairs();
  fused.num_pairs = num_pairs;
  fused.bodies = bodies;
  fused.box = periodic_box;
  fused.walls = m.walls;
  fused.num_walls = num_walls;
  fused.time = time_;
  fused.spheres = spheres;
  fused.pair_geometry = m.pair_geometry;
  fused.wall_geometry = m.wall_geometry;
  fused.pair_spring = m.pair_spring;
  fused.wall_spring = m.wall_spring;
  fused.force = force;
  fused.torque = torque;
  fused.wall_impulse = m.wall_impulse;
  fused.counted = counted_;
  fused.dt = options_.dt;
  FusedContactCounts fused_counts;
  if (law_->compute_fused(fused, fused_counts)) {
    if (spheres) count_sphere_pairs(fused_counts.pair_contacts);
    last_wall_contacts_ = fused_counts.wall_contacts;
    last_contacts_ = fused_counts.pair_contacts;
    timers_.forces += seconds_since(t0);
    return;
  }

  // Batched path (laws with compute() only): gather the contacts into one
  // batch, with their kinematics: pairs first, then walls. The batch views
  // hold every slot, so the scan writes directly.
  const int slots = num_pairs + num_wall_slots;
  if (static_cast<int>(m.batch_source.extent(0)) < slots) {
    const int capacity = slots + slots / 4 + 16;
    m.batch_source = Kokkos::View<int*>("batch_source", capacity);
    m.kinematics = Kokkos::View<ContactKinematics*>("kinematics", capacity);
    m.spring = Kokkos::View<double* [3]>("spring", capacity);
    m.force = Kokkos::View<double* [3]>("force", capacity);
    m.rolling = Kokkos::View<double* [3]>("rolling", capacity);
  }
  const detail::GatherBatch gathered{m.batch_source, m.kinematics, m.spring};
  int num_pair_contacts = 0, num_wall_contacts = 0;
  // The same two scans; all-sphere scenes compute the contacts in them (kSpheres).
  auto gather = [&](auto all_spheres) {
    constexpr bool kSpheres = decltype(all_spheres)::value;
    Kokkos::parallel_scan(kSpheres ? "sqdem::dem::sphere_pairs" : "sqdem::dem::gather_pairs", num_pairs,
                          detail::GatherPairs<kSpheres>{m.broad.pairs(), bodies, periodic_box,
                                                        m.pair_geometry, m.pair_spring, gathered},
                          num_pair_contacts);
    if (num_walls > 0)
      Kokkos::parallel_scan(
          kSpheres ? "sqdem::dem::sphere_walls" : "sqdem::dem::gather_walls", num_wall_slots,
          detail::GatherWalls<kSpheres>{bodies, m.walls, num_walls, time_, num_pair_contacts, m.wall_geometry,
                                        m.wall_spring, gathered},
          num_wall_contacts);
  };
  if (spheres) {
    gather(std::true_type{});
    count_sphere_pairs(num_pair_contacts);
    timers_.narrow += seconds_since(t0);
    t0 = Clock::now();
  } else {
    gather(std::false_type{});
  }
  const int num_contacts = num_pair_contacts + num_wall_contacts;
  const auto source = m.batch_source;
  const auto kin = m.kinematics;
  const auto spring = m.spring;
  const auto pairs = m.broad.pairs();
  const auto pair_spring = m.pair_spring;
  const auto wall_spring = m.wall_spring;

  ContactBatch batch;
  batch.kinematics = Kokkos::subview(m.kinematics, std::make_pair(0, num_contacts));
  batch.tangential_spring = Kokkos::subview(m.spring, std::make_pair(0, num_contacts), Kokkos::ALL);
  batch.force_on_b = Kokkos::subview(m.force, std::make_pair(0, num_contacts), Kokkos::ALL);
  batch.rolling_torque_on_b = Kokkos::subview(m.rolling, std::make_pair(0, num_contacts), Kokkos::ALL);
  batch.dt = options_.dt;
  law_->compute(batch);

  // Scatter forces and torques (eq. 9) and store the springs back.
  const auto wall_impulse = m.wall_impulse;
  const auto counted = counted_;
  const bool all_counted = counted.extent(0) == 0;
  const double dt = options_.dt;
  const auto f_b = m.force;
  const auto m_b = m.rolling;
  Kokkos::parallel_for(
      "sqdem::dem::scatter", num_contacts, KOKKOS_LAMBDA(const int k) {
        const int s = source(k);
        const Vec3 F{f_b(k, 0), f_b(k, 1), f_b(k, 2)};
        const Vec3 Mr{m_b(k, 0), m_b(k, 1), m_b(k, 2)};
        const Vec3 xi{spring(k, 0), spring(k, 1), spring(k, 2)};
        const ContactKinematics& c = kin(k);
        if (s >= 0) {
          const int i = pairs(s).i, j = pairs(s).j;
          add_to(force(j), F);
          add_to(force(i), -F);
          add_to(torque(j), cross(c.lever_b, F) + Mr);
          add_to(torque(i), cross(c.lever_a, -F) - Mr);
          pair_spring(s) = xi;
        } else {
          const int slot = -s - 1, i = slot / num_walls;
          add_to(force(i), -F);
          if (all_counted || counted(i)) add_to(wall_impulse(slot % num_walls), dt * F);
          add_to(torque(i), cross(c.lever_a, -F) - Mr);
          wall_spring(slot) = xi;
        }
      });
  last_wall_contacts_ = num_wall_contacts;
  last_contacts_ = num_pair_contacts;
  timers_.forces += seconds_since(t0);
}

namespace {

// What the step kernel below found wrong with a particle (the first by index).
struct StepFlags {
  int count = 0, first = -1, kind = 0, wall = -1;  // kind: 1 through a wall, 2 absurd coordinate
  KOKKOS_INLINE_FUNCTION void flag(int i, int k, int w) {
    if (first < 0 || i < first) first = i, kind = k, wall = w;
    ++count;
  }
};

// After the drift: a centre that went through the solid part of a wall in
// this step (contacts should have stopped it long before), and the periodic
// wrap. The wrap takes floor((x - lower) / L) periods at once: a loop of
// single periods never ends once x is so large that x - L == x. A
// coordinate farther than kAbsurdPeriods box lengths from the box, or not
// finite, is left as it is and flagged; the host reports it.
struct GuardAndWrap {
  using value_type = StepFlags;
  static constexpr double kAbsurdPeriods = 1e6;
  Kokkos::View<Vec3*> pos, vel;
  Kokkos::View<int* [3]> image;
  Kokkos::View<Wall*> walls;
  int num_walls = 0;
  Box box;
  Vec3 length;
  double dt = 0.0, time = 0.0;

  KOKKOS_INLINE_FUNCTION void operator()(const int i, StepFlags& f) const {
    Vec3 x = pos(i);
    const Vec3 before = x - dt * vel(i);  // the drift was x += dt v
    for (int w = 0; w < num_walls; ++w) {
      const Wall& wall = walls(w);
      const double d0 = dot(before - wall.point, wall.normal), d1 = dot(x - wall.point, wall.normal);
      if (d0 >= 0.0 && d1 < 0.0 && wall.covers(before + (d0 / (d0 - d1)) * (x - before), time)) {
        f.flag(i, 1, w);
        return;  // one flag per particle
      }
    }
    for (int d = 0; d < 3; ++d) {
      const double c = x[d];
      if (!(c - c == 0.0) || std::fabs(c - box.lower[d]) > kAbsurdPeriods * length[d]) {
        f.flag(i, 2, d);
        return;
      }
      if (!box.periodic[d] || (c >= box.lower[d] && c < box.upper[d])) continue;
      const double periods = std::floor((c - box.lower[d]) / length[d]);
      double wrapped = c - periods * length[d];
      int shift = static_cast<int>(periods);
      // Round-off may leave it a hair outside: one more period settles it.
      if (wrapped >= box.upper[d]) wrapped -= length[d], ++shift;
      if (wrapped < box.lower[d]) wrapped += length[d], --shift;
      x[d] = wrapped;
      image(i, d) += shift;
    }
    pos(i) = x;
  }
  KOKKOS_INLINE_FUNCTION void init(StepFlags& f) const { f = StepFlags{}; }
  KOKKOS_INLINE_FUNCTION void join(volatile StepFlags& dst, const volatile StepFlags& src) const {
    if (src.first >= 0 && (dst.first < 0 || src.first < dst.first))
      dst.first = src.first, dst.kind = src.kind, dst.wall = src.wall;
    dst.count += src.count;
  }
};

}  // namespace

BlowUpError::BlowUpError(const std::string& what, std::vector<std::int64_t> ids, long step)
    : std::runtime_error(what), ids_(std::move(ids)), step_(step) {}

DemSolver::Overlap DemSolver::max_overlap() const {
  const Impl& m = *impl_;
  Overlap out;
  const std::size_t n = state_.size();
  if (n == 0) return out;
  // Volume-equivalent diameter per particle (the size an overlap is measured against).
  Kokkos::View<double*> shape_dv("shape_dv", shapes_.properties.size());
  {
    auto h = Kokkos::create_mirror_view(shape_dv);
    for (std::size_t k = 0; k < shapes_.properties.size(); ++k) h(k) = shapes_.properties[k].dv;
    Kokkos::deep_copy(shape_dv, h);
  }
  const auto shape = state_.shape;
  const auto pos = state_.position;
  const auto radius = m.radius;
  const auto pairs = m.broad.pairs();
  const auto geo = m.pair_geometry;
  const bool spheres = all_spheres_;
  const contact::PeriodicBox box = periodic_box_of(options_);
  using MaxLoc = Kokkos::MaxLoc<double, int>;
  MaxLoc::value_type pair_max;
  const int num_pairs = m.broad.num_pairs();
  // Sphere scenes compute their contacts inside the force kernel: the overlap
  // is recomputed here from the centres; otherwise the narrow phase's result.
  Kokkos::parallel_reduce(
      "sqdem::dem::max_pair_overlap", num_pairs,
      KOKKOS_LAMBDA(const int p, MaxLoc::value_type& best) {
        const int i = pairs(p).i, j = pairs(p).j;
        double delta = 0.0;
        if (spheres) {
          const Vec3 d =
              contact::CellListBroadPhase::minimum_image(pos(j) - pos(i), box.length, box.periodic);
          delta = radius(i) + radius(j) - norm(d);
        } else if (geo(p).in_contact) {
          delta = geo(p).overlap;
        }
        const double f = delta / std::fmin(shape_dv(shape(i)), shape_dv(shape(j)));
        if (f > best.val) best.val = f, best.loc = p;
      },
      MaxLoc(pair_max));
  auto ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.id);
  if (num_pairs > 0 && pair_max.val > 0.0) {
    auto h_pairs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), pairs);
    out.fraction = pair_max.val;
    out.id_a = ids(h_pairs(pair_max.loc).i);
    out.id_b = ids(h_pairs(pair_max.loc).j);
  }
  // Walls: spheres from the plane distance where the wall is solid.
  const int num_walls = static_cast<int>(walls_.size());
  if (num_walls > 0) {
    const auto walls = m.walls;
    const auto wall_geo = m.wall_geometry;
    const double time = time_;
    MaxLoc::value_type wall_max;
    Kokkos::parallel_reduce(
        "sqdem::dem::max_wall_overlap", static_cast<int>(n) * num_walls,
        KOKKOS_LAMBDA(const int slot, MaxLoc::value_type& best) {
          const int i = slot / num_walls, w = slot % num_walls;
          // Only particles whose centre is on the free side: one behind the
          // plane came through an opening (a centre through the solid part
          // is flagged by the step itself), and the half-space wall model
          // gives it an overlap that is no sign of a blow-up.
          double delta = 0.0;
          const double gap = dot(pos(i) - walls(w).point, walls(w).normal);
          if (gap <= 0.0) {
          } else if (spheres) {
            const Vec3 foot = pos(i) - gap * walls(w).normal;
            contact::ContactFrame rim;
            if (walls(w).covers(foot, time))
              delta = radius(i) - gap;
            else if (walls(w).in_open_orifice(foot, time) &&
                     contact_laws::sphere_rim_frame(pos(i), radius(i), walls(w), rim))
              delta = rim.overlap;
          } else if (wall_geo.extent(0) > static_cast<std::size_t>(slot) && wall_geo(slot).in_contact) {
            delta = wall_geo(slot).overlap;
          }
          const double f = delta / shape_dv(shape(i));
          if (f > best.val) best.val = f, best.loc = slot;
        },
        MaxLoc(wall_max));
    if (wall_max.val > out.fraction) {
      out.fraction = wall_max.val;
      out.id_a = ids(wall_max.loc / num_walls);
      out.id_b = -1;
      out.wall = wall_max.loc % num_walls;
    }
  }
  return out;
}

void DemSolver::upload_walls() {
  Impl& m = *impl_;
  const int num_walls = static_cast<int>(walls_.size());
  if (num_walls == 0) return;
  // walls() may have changed them (an orifice opening): refresh, but never reallocate in the step.
  if (static_cast<int>(m.walls.extent(0)) != num_walls) m.walls = Kokkos::View<Wall*>("walls", num_walls);
  auto h_walls = Kokkos::create_mirror_view(m.walls);
  for (int w = 0; w < num_walls; ++w) h_walls(w) = walls_[static_cast<std::size_t>(w)];
  Kokkos::deep_copy(m.walls, h_walls);
}

void DemSolver::step() {
  auto t0 = Clock::now();
  first_half_kick_and_drift(state_, options_.dt, options_.gravity);
  upload_walls();
  GuardAndWrap guard;
  guard.pos = state_.position;
  guard.vel = state_.velocity;
  guard.image = state_.image;
  guard.walls = impl_->walls;
  guard.num_walls = static_cast<int>(walls_.size());
  guard.box = options_.box;
  guard.length = options_.box.length();
  guard.dt = options_.dt;
  guard.time = time_ + options_.dt;
  StepFlags flags;
  Kokkos::parallel_reduce("sqdem::dem::guard_and_wrap",
                          Kokkos::RangePolicy<>(0, static_cast<int>(state_.size())), guard, flags);
  if (flags.count > 0) {
    // Reported before time and step advance: a checkpoint of this state is
    // not written (it is not one a run could continue from).
    std::int64_t id = -1;
    Kokkos::deep_copy(id, Kokkos::subview(state_.id, static_cast<std::size_t>(flags.first)));
    auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(),
                                                 Kokkos::subview(state_.position, flags.first));
    std::ostringstream msg;
    msg << flags.count << " particle(s) at t = " << time_ + options_.dt << " s; first: id " << id
        << ", centre (" << x().x << ", " << x().y << ", " << x().z << ") m: ";
    if (flags.kind == 1)
      msg << "its centre went through wall " << flags.wall << " in one step";
    else
      msg << "its "
          << "xyz"[flags.wall] << " coordinate is not finite or more than " << GuardAndWrap::kAbsurdPeriods
          << " box lengths from the box";
    throw BlowUpError(msg.str(), {id}, steps_ + 1);
  }
  time_ += options_.dt;
  ++steps_;
  timers_.integration += seconds_since(t0);

  t0 = Clock::now();
  // A trimmed list (non-spheres) also expires when a rotation has moved a surface too far.
  Impl& m = *impl_;
  bool rebuild = all_spheres_ ? m.broad.needs_rebuild(state_.position)
                              : m.broad.needs_rebuild(state_.position, state_.orientation, m.turn_extent);
  // Expired by a few particles (a stream poured into or falling out of a
  // hopper): they get new reference positions and their near unlisted pairs
  // instead of a rebuild (up to 32, each a pass over all particles, ~30 us
  // for 5000, against ~4 ms for a rebuild; below the deletion height the
  // rebuild runs, as it deletes them).
  if (rebuild) {
    constexpr int kMaxMoverResets = 32, kMaxAddedPairs = 512;
    const contact::CellListBroadPhase::MoverReset reset =
        all_spheres_
            ? m.broad.reset_clear_movers(state_.position, m.radius, {}, {}, options_.delete_below_z,
                                         kMaxMoverResets, kMaxAddedPairs)
            : m.broad.reset_clear_movers(state_.position, m.radius, state_.orientation, m.turn_extent,
                                         options_.delete_below_z, kMaxMoverResets, kMaxAddedPairs);
    if (reset.movers > 0) {
      rebuild = false;
      mover_resets_ += reset.movers;
      if (reset.added > 0) extend_pair_arrays(reset.added);
    }
  }
  timers_.broad += seconds_since(t0);
  if (rebuild) rebuild_neighbours(true);
  compute_forces();

  t0 = Clock::now();
  second_half_kick(state_, options_.dt, options_.gravity);
  timers_.integration += seconds_since(t0);
}

namespace {

// Trivially copyable records as raw 64-bit words.
template <class ViewType>
std::vector<std::int64_t> to_words(const ViewType& view) {
  using T = typename ViewType::non_const_value_type;
  static_assert(std::is_trivially_copyable_v<T>);
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
  const std::size_t words = (sizeof(T) + 7) / 8;
  std::vector<std::int64_t> out(words * h.extent(0), 0);
  for (std::size_t i = 0; i < h.extent(0); ++i) std::memcpy(&out[i * words], &h(i), sizeof(T));
  return out;
}

template <class T>
void from_words(const std::vector<std::int64_t>& words_in, Kokkos::View<T*>& view, const std::string& name) {
  const std::size_t words = (sizeof(T) + 7) / 8;
  if (words_in.size() % words != 0)
    throw std::runtime_error("checkpoint array " + name + " has a wrong size");
  const std::size_t n = words_in.size() / words;
  view = Kokkos::View<T*>(name, n);
  auto h = Kokkos::create_mirror_view(view);
  for (std::size_t i = 0; i < n; ++i) std::memcpy(static_cast<void*>(&h(i)), &words_in[i * words], sizeof(T));
  Kokkos::deep_copy(view, h);
}

io::ExtraArray words_array(const std::string& name, std::vector<std::int64_t> words) {
  const std::size_t n = words.size();
  return io::ExtraArray::integers(name, {n}, std::move(words));
}

const io::ExtraArray& need(const io::CheckpointData& c, const std::string& name) {
  const io::ExtraArray* a = c.find_extra(name);
  if (!a) throw std::runtime_error("checkpoint lacks the DEM array '" + name + "'");
  return *a;
}

}  // namespace

std::vector<std::int64_t> history_layout() {
  using contact::PairState;
  // The carried words' meaning changed with has_turn_hessian (it is in the
  // record), so a checkpoint of the 168-byte layout is refused by size too.
  return {static_cast<std::int64_t>(sizeof(PairState)),
          static_cast<std::int64_t>(offsetof(PairState, normal_in_a)),
          static_cast<std::int64_t>(offsetof(PairState, lambda)),
          static_cast<std::int64_t>(offsetof(PairState, separating_axis)),
          static_cast<std::int64_t>(offsetof(PairState, valid)),
          static_cast<std::int64_t>(offsetof(PairState, carried)),
          static_cast<std::int64_t>(offsetof(PairState, has_separation)),
          static_cast<std::int64_t>(offsetof(PairState, has_turn_hessian)),
          static_cast<std::int64_t>(offsetof(PairState, gap_budget)),
          static_cast<std::int64_t>(offsetof(PairState, midway_in_a)),
          static_cast<std::int64_t>(sizeof(contact::CandidatePair))};
}

// The narrow phase's carried-gap travel (narrow_phase.hpp), empty when it
// is not tracking (sphere scenes, or before the first step).
std::vector<std::int64_t> DemSolver::gap_travel_words() const {
  const contact::NarrowPhaseWorkspace& ws = impl_->narrow;
  if (!ws.carry_gaps || ws.tracked != state_.size() || ws.travel.extent(0) < state_.size()) return {};
  return to_words(Kokkos::subview(ws.travel, std::make_pair(std::size_t{0}, state_.size())));
}

// Resumes the narrow phase's tracking where the checkpointed run was: its
// last call saw the checkpoint's positions and orientations (the state
// after a step), so they are the workspace's "last" ones, and the travel
// and the pair states' budgets come from the checkpoint. Without a saved
// travel the workspace starts tracking anew (every budget cleared).
void DemSolver::restore_gap_travel(const io::CheckpointData& c) {
  contact::NarrowPhaseWorkspace& ws = impl_->narrow;
  ws.forget_motion();
  const io::ExtraArray* a = c.find_extra("dem_gap_travel");
  if (!ws.carry_gaps || !a) return;
  Kokkos::View<double*> travel;
  from_words(a->as_integers(), travel, "dem_gap_travel");
  const std::size_t n = state_.size();
  if (travel.extent(0) != n) return;
  ws.travel = travel;
  ws.last_position = Kokkos::View<Vec3*>("last_position", n);
  Kokkos::deep_copy(ws.last_position, state_.position);
  if (ws.rotation.extent(0) < n) {
    ws.rotation = Kokkos::View<Mat3*>("rotation", n);
    ws.moment = Kokkos::View<Mat3*>("moment", n);
  }
  const auto rotation = ws.rotation;
  const auto orientation = state_.orientation;
  Kokkos::parallel_for(
      "sqdem::dem::restore_rotations", n,
      KOKKOS_LAMBDA(const int i) { rotation(i) = rotation_matrix(orientation(i)); });
  ws.tracked = n;
  ws.last_states = impl_->pair_state.data();
}

std::vector<io::ExtraArray> DemSolver::history() const {
  const Impl& m = *impl_;
  const int n = m.broad.num_pairs();
  Kokkos::View<contact::CandidatePair*> pairs("pairs", static_cast<std::size_t>(n));
  if (n > 0) Kokkos::deep_copy(pairs, Kokkos::subview(m.broad.pairs(), std::make_pair(0, n)));
  Kokkos::View<Vec3*> ref("ref", m.broad.reference_positions().extent(0));
  Kokkos::deep_copy(ref, m.broad.reference_positions());
  // Both empty in sphere scenes (their list is not trimmed by shape).
  Kokkos::View<Quat*> ref_q("ref_q", m.broad.reference_orientations().extent(0));
  Kokkos::deep_copy(ref_q, m.broad.reference_orientations());
  return {words_array("dem_pairs", to_words(pairs)),
          words_array("dem_reference_positions", to_words(ref)),
          words_array("dem_reference_orientations", to_words(ref_q)),
          words_array("dem_turn_extent", to_words(m.turn_extent)),
          words_array("dem_gap_travel", gap_travel_words()),
          io::ExtraArray::doubles("dem_trim_schedule", {3},
                                  {static_cast<double>(m.last_build_step),
                                   static_cast<double>(m.list_lifetime), m.drop_fraction}),
          words_array("dem_list_reset_work", {m.broad.reset_work()}),
          words_array("dem_pair_state", to_words(Kokkos::subview(m.pair_state, std::make_pair(0, n)))),
          words_array("dem_pair_spring", to_words(Kokkos::subview(m.pair_spring, std::make_pair(0, n)))),
          words_array("dem_wall_spring", to_words(m.wall_spring)),
          words_array("dem_external_force", to_words(external_force_)),
          words_array("dem_wall_impulse", to_words(m.wall_impulse)),
          words_array("dem_rebuilds", {rebuilds_, deleted_, trimmed_rebuilds_, trimmed_pairs_, mover_resets_,
                                       spatial_sorts_}),
          words_array("dem_history_layout", history_layout())};
}

void DemSolver::contact_history(ContactHistory& h) const {
  const Impl& m = *impl_;
  h.pairs.clear();
  h.state.clear();
  h.spring.clear();
  const int count = m.broad.num_pairs();
  if (count > 0) {
    const auto pairs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.broad.pairs());
    const auto state = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.pair_state);
    const auto spring = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.pair_spring);
    for (int p = 0; p < count; ++p)
      if (carries_history(state(p), spring(p))) {
        h.pairs.push_back(pairs(p));
        h.state.push_back(state(p));
        h.spring.push_back(spring(p));
      }
  }
  const auto wall = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.wall_spring);
  h.wall_spring.assign(wall.data(), wall.data() + wall.extent(0));
}

void DemSolver::restore_history(const io::CheckpointData& c) {
  Impl& m = *impl_;
  // Checkpoints written before the layout record have today's layout.
  if (const io::ExtraArray* layout = c.find_extra("dem_history_layout"))
    if (layout->as_integers() != history_layout())
      throw std::runtime_error(
          "checkpoint contact history was written by a build with another PairState/CandidatePair layout; "
          "restart it with the sqdem build that wrote it");
  Kokkos::View<contact::CandidatePair*> pairs;
  Kokkos::View<Vec3*> ref;
  from_words(need(c, "dem_pairs").as_integers(), pairs, "dem_pairs");
  from_words(need(c, "dem_reference_positions").as_integers(), ref, "dem_reference_positions");
  m.broad.restore(ref, pairs, static_cast<int>(pairs.extent(0)));
  from_words(need(c, "dem_pair_state").as_integers(), m.pair_state, "pair_state");
  from_words(need(c, "dem_pair_spring").as_integers(), m.pair_spring, "pair_spring");
  from_words(need(c, "dem_wall_spring").as_integers(), m.wall_spring, "wall_spring");
  from_words(need(c, "dem_external_force").as_integers(), external_force_, "external_force");
  // The monitors' wall impulse is a running integral (checkpoints before it was saved start it at 0).
  if (const io::ExtraArray* w = c.find_extra("dem_wall_impulse"))
    from_words(w->as_integers(), m.wall_impulse, "wall_impulse");
  m.pair_geometry = Kokkos::View<contact::ContactGeometry*>("pair_geometry", pairs.extent(0));
  m.radius = Kokkos::View<double*>("bounding_radius", state_.size());
  const auto radius = m.radius;
  const auto shape = state_.shape;
  const auto bounding = shapes_.bounding_radius;
  Kokkos::parallel_for(
      "sqdem::dem::radii", state_.size(), KOKKOS_LAMBDA(const int i) { radius(i) = bounding(shape(i)); });
  if (!all_spheres_) {
    // A checkpoint from before the shape trim holds an untrimmed list, which
    // only needs the translation criterion: zero turn extents and today's
    // orientations.
    Kokkos::View<Quat*> ref_q;
    if (const io::ExtraArray* q = c.find_extra("dem_reference_orientations"))
      from_words(q->as_integers(), ref_q, "dem_reference_orientations");
    if (const io::ExtraArray* e = c.find_extra("dem_turn_extent"))
      from_words(e->as_integers(), m.turn_extent, "dem_turn_extent");
    if (ref_q.extent(0) != state_.size() || m.turn_extent.extent(0) != state_.size()) {
      ref_q = Kokkos::View<Quat*>("ref_q", state_.size());
      Kokkos::deep_copy(ref_q, state_.orientation);
      m.turn_extent = Kokkos::View<Vec3*>("turn_extent", state_.size());
    }
    m.broad.record_orientations(ref_q);
  }
  // Restored in sphere scenes too (they never trim, but the next checkpoint
  // carries it, and must be the uninterrupted run's).
  if (const io::ExtraArray* t = c.find_extra("dem_trim_schedule")) {
    const auto& v = t->as_doubles();
    m.last_build_step = static_cast<long>(v.at(0));
    m.list_lifetime = static_cast<long>(v.at(1));
    m.drop_fraction = v.at(2);
  }
  const auto& counts = need(c, "dem_rebuilds").as_integers();
  rebuilds_ = counts.at(0);
  deleted_ = counts.at(1);
  trimmed_rebuilds_ = counts.size() > 3 ? counts[2] : 0;  // earlier checkpoints: no trims
  trimmed_pairs_ = counts.size() > 3 ? counts[3] : 0;
  mover_resets_ = counts.size() > 4 ? counts[4] : 0;
  spatial_sorts_ = counts.size() > 5 ? counts[5] : 0;
  if (pairs.extent(0) != m.pair_state.extent(0) || m.wall_spring.extent(0) != state_.size() * walls_.size())
    throw std::runtime_error("checkpoint DEM history does not match its particles");
  restore_gap_travel(c);
  if (const io::ExtraArray* w = c.find_extra("dem_list_reset_work"))
    m.broad.restore_reset_work(w->as_integers().at(0));
}

void DemSolver::set_counted(Kokkos::View<const bool*> counted) {
  if (counted.extent(0) != 0 && counted.extent(0) != state_.size())
    throw std::invalid_argument("DemSolver::set_counted: " + std::to_string(counted.extent(0)) +
                                " flags for " + std::to_string(state_.size()) + " particles");
  counted_ = Kokkos::View<bool*>("counted", counted.extent(0));
  Kokkos::deep_copy(counted_, counted);
}

namespace {

// Contacts of the pairs whose row i and of the wall slots whose particle is
// counted, as the last force computation found them (the positions have
// not moved since: it ends the step).
template <bool kSpheres>
std::pair<long, long> counted_contacts(const FusedContactBatch& b, Kokkos::View<const bool*> counted) {
  const contact_laws::FusedGeometry<kSpheres> geometry{b};
  int pairs = 0, walls = 0;
  Kokkos::parallel_reduce(
      "sqdem::dem::counted_pair_contacts", b.num_pairs,
      KOKKOS_LAMBDA(const int s, int& n) {
        if (counted(geometry.batch.pairs(s).i) && geometry.pair(s).in_contact) ++n;
      },
      pairs);
  const int slots = static_cast<int>(counted.extent(0)) * b.num_walls;
  Kokkos::parallel_reduce(
      "sqdem::dem::counted_wall_contacts", slots,
      KOKKOS_LAMBDA(const int slot, int& n) {
        if (counted(slot / geometry.batch.num_walls) && geometry.wall(slot).in_contact) ++n;
      },
      walls);
  return {pairs, walls};
}

}  // namespace

std::pair<long, long> DemSolver::counted_contacts() const {
  const Impl& m = *impl_;
  FusedContactBatch b;
  b.pairs = m.broad.pairs();
  b.num_pairs = m.broad.num_pairs();
  b.bodies = detail::GatherBodies{state_.position,         state_.velocity,      state_.angular_velocity,
                                  state_.mass,             state_.material,      state_.shape,
                                  shapes_.contact_radius,  shapes_.effective_radius,
                                  shapes_.bounding_radius, shapes_.device_shapes};
  b.box = periodic_box_of(options_);
  b.walls = m.walls;
  b.num_walls = static_cast<int>(walls_.size());
  b.time = time_;
  b.spheres = all_spheres_ && options_.newton.sphere_short_path;
  b.pair_geometry = m.pair_geometry;
  b.wall_geometry = m.wall_geometry;
  return b.spheres ? dem::counted_contacts<true>(b, counted_) : dem::counted_contacts<false>(b, counted_);
}

long DemSolver::contacts() const { return counted_.extent(0) == 0 ? last_contacts_ : counted_contacts().first; }

long DemSolver::wall_contacts() const {
  return counted_.extent(0) == 0 ? last_wall_contacts_ : counted_contacts().second;
}

double DemSolver::translational_energy() const {
  double e = 0.0;
  const auto v = state_.velocity;
  const auto m = state_.mass;
  const auto counted = counted_;
  const bool all = counted.extent(0) == 0;
  Kokkos::parallel_reduce(
      "sqdem::dem::kinetic", state_.size(),
      KOKKOS_LAMBDA(const int i, double& sum) {
        if (all || counted(i)) sum += 0.5 * m(i) * norm2(v(i));
      },
      e);
  return e;
}

Vec3 DemSolver::wall_impulse() const {
  Vec3 total{0.0, 0.0, 0.0};
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), impl_->wall_impulse);
  for (std::size_t w = 0; w < h.extent(0); ++w) total += h(w);
  return total;
}

std::vector<Vec3> DemSolver::wall_impulses() const {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), impl_->wall_impulse);
  std::vector<Vec3> out(walls_.size());
  for (std::size_t w = 0; w < h.extent(0) && w < out.size(); ++w) out[w] = h(w);
  return out;
}

void DemSolver::set_wall_impulses(const std::vector<Vec3>& per_wall) {
  if (per_wall.size() != walls_.size())
    throw std::invalid_argument("DemSolver::set_wall_impulses: " + std::to_string(per_wall.size()) +
                                " values for " + std::to_string(walls_.size()) + " walls");
  Impl& m = *impl_;
  if (m.wall_impulse.extent(0) != walls_.size()) m.wall_impulse = Kokkos::View<Vec3*>("wall_impulse", walls_.size());
  auto h = Kokkos::create_mirror_view(m.wall_impulse);
  for (std::size_t w = 0; w < per_wall.size(); ++w) h(w) = per_wall[w];
  Kokkos::deep_copy(m.wall_impulse, h);
}

Vec3 DemSolver::momentum() const {
  Vec3 total{0.0, 0.0, 0.0};
  const auto v = state_.velocity;
  const auto m = state_.mass;
  const auto counted = counted_;
  const bool all = counted.extent(0) == 0;
  for (int d = 0; d < 3; ++d) {
    double sum = 0.0;
    Kokkos::parallel_reduce(
        "sqdem::dem::momentum", state_.size(),
        KOKKOS_LAMBDA(const int i, double& acc) {
          if (all || counted(i)) acc += m(i) * v(i)[d];
        },
        sum);
    total[d] = sum;
  }
  return total;
}

double DemSolver::rotational_energy() const {
  double e = 0.0;
  const auto w = state_.angular_velocity;
  const auto q = state_.orientation;
  const auto inertia = state_.inertia;
  const auto counted = counted_;
  const bool all = counted.extent(0) == 0;
  Kokkos::parallel_reduce(
      "sqdem::dem::rotational", state_.size(),
      KOKKOS_LAMBDA(const int i, double& sum) {
        if (!(all || counted(i))) return;
        const Vec3 wb = transpose_times(rotation_matrix(q(i)), w(i));
        sum += 0.5 * (inertia(i).x * wb.x * wb.x + inertia(i).y * wb.y * wb.y + inertia(i).z * wb.z * wb.z);
      },
      e);
  return e;
}

ParticleFrameData particle_frame(const ParticleState& state, const ShapeTable& shapes, const Box& box,
                                 double time, long step) {
  const std::size_t n = state.size();
  ParticleFrameData f(n);
  f.time = time;
  f.step = step;
  f.box = box;
  auto pos = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.position);
  auto vel = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.velocity);
  auto omega = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.angular_velocity);
  auto q = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.orientation);
  Kokkos::deep_copy(f.image, Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.image));
  Kokkos::deep_copy(f.shape, Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.shape));
  Kokkos::deep_copy(f.colour, Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.colour));
  Kokkos::deep_copy(f.id, Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.id));
  Kokkos::deep_copy(f.mass, Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.mass));
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      f.position(i, d) = pos(i)[d];
      f.velocity(i, d) = vel(i)[d];
      f.angular_velocity(i, d) = omega(i)[d];
    }
    f.orientation(i, 0) = q(i).w;
    f.orientation(i, 1) = q(i).x;
    f.orientation(i, 2) = q(i).y;
    f.orientation(i, 3) = q(i).z;
  }
  for (const auto& p : shapes.properties) f.shape_volume.push_back(p.volume);
  return f;
}

ParticleFrameData DemSolver::frame() const { return particle_frame(state_, shapes_, options_.box, time_, steps_); }

}  // namespace sqdem::dem
