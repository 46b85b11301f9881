#include "sqdem/dem/dem_solver.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <unordered_map>

#include "sqdem/contact/broad_phase.hpp"
#include "sqdem/contact/narrow_phase.hpp"
#include "sqdem/dem/integrator.hpp"

namespace sqdem::dem {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

KOKKOS_INLINE_FUNCTION void atomic_add_vec(Vec3& target, const Vec3& v) {
  Kokkos::atomic_add(&target.x, v.x);
  Kokkos::atomic_add(&target.y, v.y);
  Kokkos::atomic_add(&target.z, v.z);
}

std::uint64_t pair_key(std::int64_t a, std::int64_t b) {
  return (static_cast<std::uint64_t>(a) << 32) ^ static_cast<std::uint64_t>(b);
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

struct DemSolver::Impl {
  explicit Impl(const DemOptions& o) : broad(broad_options(o)) {}
  contact::CellListBroadPhase broad;
  Kokkos::View<double*> radius;  // bounding radius per particle (broad phase)
  // Per candidate pair, aligned with broad.pairs().
  Kokkos::View<contact::PairState*> pair_state;
  Kokkos::View<Vec3*> pair_spring;
  Kokkos::View<contact::ContactGeometry*> pair_geometry;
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
                     std::shared_ptr<ContactLaw> law, std::vector<Wall> walls, const DemOptions& options)
    : state_(std::move(state)),
      shapes_(std::move(shapes)),
      materials_(std::move(materials)),
      law_(std::move(law)),
      walls_(std::move(walls)),
      options_(options),
      impl_(std::make_unique<Impl>(options)) {
  if (!(options_.dt > 0.0)) throw std::invalid_argument("DEM time step must be positive");
  if (!law_) throw std::invalid_argument("a DEM scene needs a contact law");
  shapes_.upload();
  law_->set_materials(materials_);
  external_force_ = Kokkos::View<Vec3*>("external_force", state_.size());
  impl_->wall_spring = Kokkos::View<Vec3*>("wall_spring", state_.size() * walls_.size());
  // Forces at t = 0 so that the first half kick uses them.
  rebuild_neighbours();
  compute_forces();
}

DemSolver::~DemSolver() = default;

void DemSolver::rebuild_neighbours() {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  // Old history on the host, keyed by particle ids (deletion happens only
  // here, so the current ids are those the old pair list refers to).
  const auto old_pairs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.broad.pairs());
  const int old_count = m.broad.num_pairs();
  const auto ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.id);
  std::unordered_map<std::uint64_t, int> old_index;
  Kokkos::View<contact::PairState*, Kokkos::HostSpace> old_state;
  Kokkos::View<Vec3*, Kokkos::HostSpace> old_spring;
  if (old_count > 0) {
    old_state = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.pair_state);
    old_spring = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.pair_spring);
    old_index.reserve(static_cast<std::size_t>(old_count));
    for (int p = 0; p < old_count; ++p)
      if (old_state(p).valid || old_state(p).has_separation || norm2(old_spring(p)) > 0.0)
        old_index.emplace(pair_key(ids(old_pairs(p).i), ids(old_pairs(p).j)), p);
  }

  delete_fallen();

  // Bounding radii per particle, then the cell list.
  const std::size_t n = state_.size();
  if (m.radius.extent(0) != n) m.radius = Kokkos::View<double*>("bounding_radius", n);
  const auto radius = m.radius;
  const auto shape = state_.shape;
  const auto bounding = shapes_.bounding_radius;
  Kokkos::parallel_for(
      "sqdem::dem::radii", n, KOKKOS_LAMBDA(const int i) { radius(i) = bounding(shape(i)); });
  m.broad.build(state_.position, m.radius);
  ++rebuilds_;

  const int count = m.broad.num_pairs();
  m.pair_state = Kokkos::View<contact::PairState*>("pair_state", count);
  m.pair_spring = Kokkos::View<Vec3*>("pair_spring", count);
  m.pair_geometry = Kokkos::View<contact::ContactGeometry*>("pair_geometry", count);
  if (!old_index.empty()) {
    const auto new_pairs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.broad.pairs());
    const auto new_ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.id);
    auto h_state = Kokkos::create_mirror_view(m.pair_state);
    auto h_spring = Kokkos::create_mirror_view(m.pair_spring);
    for (int p = 0; p < count; ++p) {
      const std::int64_t a = new_ids(new_pairs(p).i), b = new_ids(new_pairs(p).j);
      if (auto it = old_index.find(pair_key(a, b)); it != old_index.end()) {
        h_state(p) = old_state(it->second);
        h_spring(p) = old_spring(it->second);
      } else if (auto rev = old_index.find(pair_key(b, a)); rev != old_index.end()) {
        // Roles of A and B swapped: the spring (B relative to A) flips; the
        // warm start is frame-specific, so start cold.
        h_spring(p) = -old_spring(rev->second);
      }
    }
    Kokkos::deep_copy(m.pair_state, h_state);
    Kokkos::deep_copy(m.pair_spring, h_spring);
  }
  timers_.broad += seconds_since(t0);
}

void DemSolver::delete_fallen() {
  if (!std::isfinite(options_.delete_below_z)) return;
  const std::size_t n = state_.size();
  auto pos = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.position);
  std::vector<std::size_t> keep;
  keep.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (pos(i).z >= options_.delete_below_z) keep.push_back(i);
  if (keep.size() == n) return;
  // Compact every view in order (order is preserved, so pair roles stay).
  auto compact = [&](auto& view) {
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
    for (std::size_t k = 0; k < keep.size(); ++k)
      if (keep[k] != k) {
        if constexpr (std::decay_t<decltype(view)>::rank == 2) {
          for (std::size_t c = 0; c < h.extent(1); ++c) h(k, c) = h(keep[k], c);
        } else {
          h(k) = h(keep[k]);
        }
      }
    Kokkos::resize(h, keep.size());
    Kokkos::resize(view, keep.size());
    Kokkos::deep_copy(view, h);
  };
  compact(state_.position);
  compact(state_.velocity);
  compact(state_.angular_velocity);
  compact(state_.orientation);
  compact(state_.force);
  compact(state_.torque);
  compact(state_.image);
  compact(state_.mass);
  compact(state_.inertia);
  compact(state_.shape);
  compact(state_.material);
  compact(state_.colour);
  compact(state_.id);
  compact(external_force_);
  // Wall history rows follow their particle.
  const std::size_t walls = walls_.size();
  if (walls > 0) {
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), impl_->wall_spring);
    for (std::size_t k = 0; k < keep.size(); ++k)
      for (std::size_t w = 0; w < walls; ++w) h(k * walls + w) = h(keep[k] * walls + w);
    Kokkos::resize(h, keep.size() * walls);
    Kokkos::resize(impl_->wall_spring, keep.size() * walls);
    Kokkos::deep_copy(impl_->wall_spring, h);
  }
  deleted_ += static_cast<long>(n - keep.size());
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
  Kokkos::resize(impl_->wall_spring, (n + k) * walls_.size());  // new rows are zero: no history
  rebuild_neighbours();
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

  // Narrow phase over the candidate pairs.
  auto t0 = Clock::now();
  const int num_pairs = m.broad.num_pairs();
  contact::NarrowPhaseParticles particles{state_.position, state_.orientation, state_.shape,
                                          shapes_.device_shapes, shapes_.bounding_radius};
  contact::PeriodicBox periodic_box;
  periodic_box.length = options_.box.length();
  for (int k = 0; k < 3; ++k) periodic_box.periodic[k] = options_.box.periodic[k];
  const contact::ContactCounters narrow_counts = contact::run_narrow_phase(
      m.broad.pairs(), num_pairs, particles, periodic_box, m.pair_state, m.pair_geometry, options_.newton);
  counters_ += narrow_counts;
  if (narrow_counts.failures > 0) {
    // Report the first unresolved pair by particle ids; never drop it silently.
    auto h_geo = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.pair_geometry);
    auto h_pairs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.broad.pairs());
    auto h_ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.id);
    for (int p = 0; p < num_pairs; ++p)
      if (h_geo(p).status & contact::kUnresolved)
        throw std::runtime_error("contact detection failed for particles " +
                                 std::to_string(h_ids(h_pairs(p).i)) + " and " +
                                 std::to_string(h_ids(h_pairs(p).j)) + " at step " + std::to_string(steps_) +
                                 " (t = " + std::to_string(time_) + " s): no method resolved the pair");
  }

  // Wall contacts.
  if (m.wall_geometry.extent(0) != n * static_cast<std::size_t>(num_walls))
    m.wall_geometry = Kokkos::View<contact::ContactGeometry*>("wall_geometry", n * num_walls);
  if (num_walls > 0) {
    // walls() may have changed them (an orifice opening): refresh, but never reallocate in the step.
    if (static_cast<int>(m.walls.extent(0)) != num_walls) m.walls = Kokkos::View<Wall*>("walls", num_walls);
    auto h_walls = Kokkos::create_mirror_view(m.walls);
    for (int w = 0; w < num_walls; ++w) h_walls(w) = walls_[static_cast<std::size_t>(w)];
    Kokkos::deep_copy(m.walls, h_walls);
    const auto walls = m.walls;
    const auto pos = state_.position;
    const auto q = state_.orientation;
    const auto shape = state_.shape;
    const auto shapes = shapes_.device_shapes;
    const auto bounding = shapes_.bounding_radius;
    const auto sphere = shapes_.is_sphere;
    const auto geo = m.wall_geometry;
    const double time = time_;
    Kokkos::parallel_for(
        "sqdem::dem::wall_contacts", n, KOKKOS_LAMBDA(const int i) {
          contact::PosedShape body;
          body.shape = shapes(shape(i));
          body.x = pos(i);
          body.R = rotation_matrix(q(i));
          body.bounding_radius = bounding(shape(i));
          for (int w = 0; w < num_walls; ++w)
            geo(i * num_walls + w) = wall_contact(body, sphere(shape(i)), walls(w), time);
        });
  }
  timers_.narrow += seconds_since(t0);

  // Gather the contacts into one batch.
  t0 = Clock::now();
  const auto pair_geo = m.pair_geometry;
  const auto wall_geo = m.wall_geometry;
  const int num_wall_slots = static_cast<int>(n) * num_walls;
  const int slots = num_pairs + num_wall_slots;
  if (static_cast<int>(m.batch_source.extent(0)) < slots)
    m.batch_source = Kokkos::View<int*>("batch_source", slots);
  const auto source = m.batch_source;
  const auto pair_spring = m.pair_spring;
  const auto wall_spring = m.wall_spring;
  int num_contacts = 0;
  Kokkos::parallel_scan(
      "sqdem::dem::gather_contacts", slots,
      KOKKOS_LAMBDA(const int s, int& offset, const bool final) {
        const bool is_pair = s < num_pairs;
        const bool touching = is_pair ? pair_geo(s).in_contact : wall_geo(s - num_pairs).in_contact;
        if (touching) {
          if (final) source(offset) = is_pair ? s : -(s - num_pairs) - 1;
          ++offset;
        } else if (final) {
          // The contact is broken: its tangential spring is forgotten.
          if (is_pair)
            pair_spring(s) = Vec3{};
          else
            wall_spring(s - num_pairs) = Vec3{};
        }
      },
      num_contacts);
  if (static_cast<int>(m.kinematics.extent(0)) < num_contacts) {
    const int capacity = num_contacts + num_contacts / 4 + 16;
    m.kinematics = Kokkos::View<ContactKinematics*>("kinematics", capacity);
    m.spring = Kokkos::View<double* [3]>("spring", capacity);
    m.force = Kokkos::View<double* [3]>("force", capacity);
    m.rolling = Kokkos::View<double* [3]>("rolling", capacity);
  }
  const auto kin = m.kinematics;
  const auto spring = m.spring;
  const auto pairs = m.broad.pairs();
  const auto vel = state_.velocity;
  const auto omega = state_.angular_velocity;
  const auto mass = state_.mass;
  const auto material = state_.material;
  const auto shape = state_.shape;
  const auto contact_radius = shapes_.contact_radius;
  const auto walls = m.walls;
  Kokkos::parallel_for(
      "sqdem::dem::kinematics", num_contacts, KOKKOS_LAMBDA(const int k) {
        const int s = source(k);
        ContactKinematics c;
        Vec3 xi;
        if (s >= 0) {
          const int i = pairs(s).i, j = pairs(s).j;
          const contact::ContactGeometry& g = pair_geo(s);
          c.overlap = g.overlap;
          c.normal = g.normal;
          c.lever_a = g.lever_a;
          c.lever_b = g.lever_b;
          c.relative_velocity = (vel(j) + cross(omega(j), g.lever_b)) - (vel(i) + cross(omega(i), g.lever_a));
          c.relative_angular_velocity = omega(j) - omega(i);
          c.effective_mass = mass(i) * mass(j) / (mass(i) + mass(j));
          const double ri = contact_radius(shape(i)), rj = contact_radius(shape(j));
          c.effective_radius = ri * rj / (ri + rj);
          c.material_a = material(i);
          c.material_b = material(j);
          xi = pair_spring(s);
        } else {
          const int slot = -s - 1, i = slot / num_walls, w = slot % num_walls;
          const contact::ContactGeometry& g = wall_geo(slot);
          c.overlap = g.overlap;
          c.normal = g.normal;
          c.lever_a = g.lever_a;
          c.lever_b = g.lever_b;
          c.relative_velocity = -(vel(i) + cross(omega(i), g.lever_a));  // walls are at rest
          c.relative_angular_velocity = -omega(i);
          c.effective_mass = mass(i);
          c.effective_radius = contact_radius(shape(i));
          c.material_a = material(i);
          c.material_b = walls(w).material;
          xi = wall_spring(slot);
        }
        kin(k) = c;
        spring(k, 0) = xi.x;
        spring(k, 1) = xi.y;
        spring(k, 2) = xi.z;
      });

  ContactBatch batch;
  batch.kinematics = Kokkos::subview(m.kinematics, std::make_pair(0, num_contacts));
  batch.tangential_spring = Kokkos::subview(m.spring, std::make_pair(0, num_contacts), Kokkos::ALL);
  batch.force_on_b = Kokkos::subview(m.force, std::make_pair(0, num_contacts), Kokkos::ALL);
  batch.rolling_torque_on_b = Kokkos::subview(m.rolling, std::make_pair(0, num_contacts), Kokkos::ALL);
  batch.dt = options_.dt;
  law_->compute(batch);

  // Scatter forces and torques (eq. 9) and store the springs back.
  if (static_cast<int>(m.wall_impulse.extent(0)) != num_walls)
    Kokkos::resize(m.wall_impulse, static_cast<std::size_t>(num_walls));
  const auto wall_impulse = m.wall_impulse;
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
          atomic_add_vec(force(j), F);
          atomic_add_vec(force(i), -F);
          atomic_add_vec(torque(j), cross(c.lever_b, F) + Mr);
          atomic_add_vec(torque(i), cross(c.lever_a, -F) - Mr);
          pair_spring(s) = xi;
        } else {
          const int slot = -s - 1, i = slot / num_walls;
          atomic_add_vec(force(i), -F);
          atomic_add_vec(wall_impulse(slot % num_walls), dt * F);
          atomic_add_vec(torque(i), cross(c.lever_a, -F) - Mr);
          wall_spring(slot) = xi;
        }
      });
  int wall_count = 0;
  Kokkos::parallel_reduce(
      "sqdem::dem::count_wall_contacts", num_contacts,
      KOKKOS_LAMBDA(const int k, int& sum) { sum += source(k) < 0 ? 1 : 0; }, wall_count);
  last_wall_contacts_ = wall_count;
  last_contacts_ = num_contacts - wall_count;
  timers_.forces += seconds_since(t0);
}

void DemSolver::step() {
  auto t0 = Clock::now();
  first_half_kick_and_drift(state_, options_.dt, options_.gravity);
  // Periodic wrap with image counters, so displacements can be unwrapped.
  const Box box = options_.box;
  const Vec3 L = box.length();
  if (box.periodic[0] || box.periodic[1] || box.periodic[2]) {
    const auto pos = state_.position;
    const auto image = state_.image;
    Kokkos::parallel_for(
        "sqdem::dem::wrap", state_.size(), KOKKOS_LAMBDA(const int i) {
          for (int d = 0; d < 3; ++d) {
            if (!box.periodic[d]) continue;
            while (pos(i)[d] < box.lower[d]) {
              pos(i)[d] += L[d];
              image(i, d) -= 1;
            }
            while (pos(i)[d] >= box.upper[d]) {
              pos(i)[d] -= L[d];
              image(i, d) += 1;
            }
          }
        });
  }
  time_ += options_.dt;
  ++steps_;
  timers_.integration += seconds_since(t0);

  t0 = Clock::now();
  const bool rebuild = impl_->broad.needs_rebuild(state_.position);
  timers_.broad += seconds_since(t0);
  if (rebuild) rebuild_neighbours();
  compute_forces();

  t0 = Clock::now();
  second_half_kick(state_, options_.dt, options_.gravity);
  timers_.integration += seconds_since(t0);
}

namespace {

// Trivially copyable records as raw 64-bit words.
template <class T>
std::vector<std::int64_t> to_words(const Kokkos::View<T*>& view) {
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

std::vector<io::ExtraArray> DemSolver::history() const {
  const Impl& m = *impl_;
  const int n = m.broad.num_pairs();
  Kokkos::View<contact::CandidatePair*> pairs("pairs", static_cast<std::size_t>(n));
  if (n > 0) Kokkos::deep_copy(pairs, Kokkos::subview(m.broad.pairs(), std::make_pair(0, n)));
  Kokkos::View<Vec3*> ref("ref", m.broad.reference_positions().extent(0));
  Kokkos::deep_copy(ref, m.broad.reference_positions());
  return {words_array("dem_pairs", to_words(pairs)),
          words_array("dem_reference_positions", to_words(ref)),
          words_array("dem_pair_state", to_words(m.pair_state)),
          words_array("dem_pair_spring", to_words(m.pair_spring)),
          words_array("dem_wall_spring", to_words(m.wall_spring)),
          words_array("dem_external_force", to_words(external_force_)),
          words_array("dem_rebuilds", {rebuilds_, deleted_})};
}

void DemSolver::restore_history(const io::CheckpointData& c) {
  Impl& m = *impl_;
  Kokkos::View<contact::CandidatePair*> pairs;
  Kokkos::View<Vec3*> ref;
  from_words(need(c, "dem_pairs").as_integers(), pairs, "dem_pairs");
  from_words(need(c, "dem_reference_positions").as_integers(), ref, "dem_reference_positions");
  m.broad.restore(ref, pairs, static_cast<int>(pairs.extent(0)));
  from_words(need(c, "dem_pair_state").as_integers(), m.pair_state, "pair_state");
  from_words(need(c, "dem_pair_spring").as_integers(), m.pair_spring, "pair_spring");
  from_words(need(c, "dem_wall_spring").as_integers(), m.wall_spring, "wall_spring");
  from_words(need(c, "dem_external_force").as_integers(), external_force_, "external_force");
  m.pair_geometry = Kokkos::View<contact::ContactGeometry*>("pair_geometry", pairs.extent(0));
  m.radius = Kokkos::View<double*>("bounding_radius", state_.size());
  const auto radius = m.radius;
  const auto shape = state_.shape;
  const auto bounding = shapes_.bounding_radius;
  Kokkos::parallel_for(
      "sqdem::dem::radii", state_.size(), KOKKOS_LAMBDA(const int i) { radius(i) = bounding(shape(i)); });
  const auto& counts = need(c, "dem_rebuilds").as_integers();
  rebuilds_ = counts.at(0);
  deleted_ = counts.at(1);
  if (pairs.extent(0) != m.pair_state.extent(0) || m.wall_spring.extent(0) != state_.size() * walls_.size())
    throw std::runtime_error("checkpoint DEM history does not match its particles");
}

double DemSolver::translational_energy() const {
  double e = 0.0;
  const auto v = state_.velocity;
  const auto m = state_.mass;
  Kokkos::parallel_reduce(
      "sqdem::dem::kinetic", state_.size(),
      KOKKOS_LAMBDA(const int i, double& sum) { sum += 0.5 * m(i) * norm2(v(i)); }, e);
  return e;
}

Vec3 DemSolver::wall_impulse() const {
  Vec3 total{0.0, 0.0, 0.0};
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), impl_->wall_impulse);
  for (std::size_t w = 0; w < h.extent(0); ++w) total += h(w);
  return total;
}

Vec3 DemSolver::momentum() const {
  Vec3 total{0.0, 0.0, 0.0};
  const auto v = state_.velocity;
  const auto m = state_.mass;
  for (int d = 0; d < 3; ++d) {
    double sum = 0.0;
    Kokkos::parallel_reduce(
        "sqdem::dem::momentum", state_.size(),
        KOKKOS_LAMBDA(const int i, double& acc) { acc += m(i) * v(i)[d]; }, sum);
    total[d] = sum;
  }
  return total;
}

double DemSolver::rotational_energy() const {
  double e = 0.0;
  const auto w = state_.angular_velocity;
  const auto q = state_.orientation;
  const auto inertia = state_.inertia;
  Kokkos::parallel_reduce(
      "sqdem::dem::rotational", state_.size(),
      KOKKOS_LAMBDA(const int i, double& sum) {
        const Vec3 wb = transpose_times(rotation_matrix(q(i)), w(i));
        sum += 0.5 * (inertia(i).x * wb.x * wb.x + inertia(i).y * wb.y * wb.y + inertia(i).z * wb.z * wb.z);
      },
      e);
  return e;
}

ParticleFrameData DemSolver::frame() const {
  const std::size_t n = state_.size();
  ParticleFrameData f(n);
  f.time = time_;
  f.step = steps_;
  f.box = options_.box;
  auto pos = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.position);
  auto vel = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.velocity);
  auto omega = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.angular_velocity);
  auto q = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.orientation);
  Kokkos::deep_copy(f.image, Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.image));
  Kokkos::deep_copy(f.shape, Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.shape));
  Kokkos::deep_copy(f.colour, Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.colour));
  Kokkos::deep_copy(f.id, Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.id));
  Kokkos::deep_copy(f.mass, Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.mass));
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
  for (const auto& p : shapes_.properties) f.shape_volume.push_back(p.volume);
  return f;
}

}  // namespace sqdem::dem
