#include "sqdem/coupling/dpvm.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqdem/geometry/inside_outside.hpp"

namespace sqdem::coupling {

DpvmMap::DpvmMap(const GridGeometry& grid, const dem::ShapeTable& shapes, std::array<int, 3> sub_boxes)
    : grid_(grid) {
  for (int d = 0; d < 3; ++d)
    if (sub_boxes[static_cast<std::size_t>(d)] < 1)
      throw std::invalid_argument("DPVM: sub-box counts must be at least 1");
  std::vector<Vec3> points;
  std::vector<int> offset{0};
  std::vector<double> volume, reach;
  std::vector<char> sphere, inside_reach;
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    const geometry::SuperQuadric& q = shapes.shapes[s];
    const double half[3] = {q.a, q.b, q.c};
    const int n[3] = {sub_boxes[0], sub_boxes[1], sub_boxes[2]};
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i) {
          const Vec3 x{half[0] * (2.0 * (i + 0.5) / n[0] - 1.0), half[1] * (2.0 * (j + 0.5) / n[1] - 1.0),
                       half[2] * (2.0 * (k + 0.5) / n[2] - 1.0)};
          if (geometry::inside_outside(q, x) <= 0.0) points.push_back(x);  // f of eq. 4 is < 0 inside
        }
    if (static_cast<int>(points.size()) == offset.back())
      throw std::invalid_argument("DPVM: shape " + std::to_string(s) + " keeps no sub-box centre with " +
                                  std::to_string(n[0]) + "x" + std::to_string(n[1]) + "x" +
                                  std::to_string(n[2]) + " sub-boxes; use more");
    offset.push_back(static_cast<int>(points.size()));
    volume.push_back(shapes.properties[s].volume);
    reach.push_back(shapes.properties[s].bounding_radius);
    double farthest = 0.0;
    for (int p = offset[offset.size() - 2]; p < offset.back(); ++p)
      farthest = std::max(farthest, norm(points[static_cast<std::size_t>(p)]));
    // A margin far above the round-off of a rotated point's coordinates.
    inside_reach.push_back(farthest <= (1.0 - 1e-9) * reach.back());
    sphere.push_back(q.a == q.b && q.b == q.c && q.n1 == 2.0 && q.n2 == 2.0);
  }
  body_points_ = Kokkos::View<Vec3*>("dpvm_body_points", points.size());
  shape_offset_ = Kokkos::View<int*>("dpvm_shape_offset", offset.size());
  volume_ = Kokkos::View<double*>("dpvm_volume", volume.size());
  auto hp = Kokkos::create_mirror_view(body_points_);
  auto ho = Kokkos::create_mirror_view(shape_offset_);
  auto hv = Kokkos::create_mirror_view(volume_);
  for (std::size_t i = 0; i < points.size(); ++i) hp(i) = points[i];
  for (std::size_t i = 0; i < offset.size(); ++i) ho(i) = offset[i];
  for (std::size_t i = 0; i < volume.size(); ++i) hv(i) = volume[i];
  Kokkos::deep_copy(body_points_, hp);
  Kokkos::deep_copy(shape_offset_, ho);
  Kokkos::deep_copy(volume_, hv);
  reach_ = Kokkos::View<double*>("dpvm_reach", reach.size());
  sphere_ = Kokkos::View<bool*>("dpvm_sphere", sphere.size());
  inside_reach_ = Kokkos::View<bool*>("dpvm_inside_reach", sphere.size());
  auto hr = Kokkos::create_mirror_view(reach_);
  auto hs = Kokkos::create_mirror_view(sphere_);
  auto hi = Kokkos::create_mirror_view(inside_reach_);
  for (std::size_t i = 0; i < reach.size(); ++i) {
    hr(i) = reach[i];
    hs(i) = sphere[i] != 0;
    hi(i) = inside_reach[i] != 0;
  }
  Kokkos::deep_copy(reach_, hr);
  Kokkos::deep_copy(sphere_, hs);
  Kokkos::deep_copy(inside_reach_, hi);
}

int DpvmMap::points_of_shape(int s) const {
  auto ho = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), shape_offset_);
  return ho(s + 1) - ho(s);
}

void DpvmMap::update(const dem::ParticleState& state, Kokkos::View<const bool*> mapped) {
  const std::size_t n = state.size();
  if (mapped.extent(0) != 0 && mapped.extent(0) != n)
    throw std::invalid_argument("DPVM: " + std::to_string(mapped.extent(0)) + " flags for " +
                                std::to_string(n) + " particles");
  const bool all = mapped.extent(0) == 0;
  const auto shape = state.shape;
  const auto shape_offset = shape_offset_;
  if (particle_offset_.extent(0) != n + 1) {
    particle_offset_ = Kokkos::View<std::int64_t*>("dpvm_particle_offset", n + 1);
    entries_ = Kokkos::View<int*>("dpvm_entries", n);
    particle_volume_ = Kokkos::View<double*>("dpvm_particle_volume", n);
  }
  const auto particle_offset = particle_offset_;
  // Slots: exclusive scan of the per-particle point counts (the most entries
  // a particle can need).
  Kokkos::parallel_scan(
      "sqdem::dpvm::offsets", n + 1, KOKKOS_LAMBDA(const int i, std::int64_t& sum, const bool final) {
        if (final) particle_offset(i) = sum;
        if (i < static_cast<int>(n) && (all || mapped(i))) sum += shape_offset(shape(i) + 1) - shape_offset(shape(i));
      });
  std::int64_t total = 0;
  Kokkos::deep_copy(total, Kokkos::subview(particle_offset_, n));
  if (entry_cell_.extent(0) != static_cast<std::size_t>(total)) {
    entry_cell_ = Kokkos::View<int*>("dpvm_entry_cell", static_cast<std::size_t>(total));
    entry_weight_ = Kokkos::View<double*>("dpvm_entry_weight", static_cast<std::size_t>(total));
  }
  const auto entry_cell = entry_cell_;
  const auto entry_weight = entry_weight_;
  const auto entries = entries_;
  const auto pvol = particle_volume_;
  const auto body = body_points_;
  const auto volume = volume_;
  const auto reach = reach_;
  const auto sphere = sphere_;
  const auto inside_reach = inside_reach_;
  const auto position = state.position;
  const auto orientation = state.orientation;
  const GridGeometry g = grid_;
  long outside = 0;
  Kokkos::parallel_reduce(
      "sqdem::dpvm::update", n,
      KOKKOS_LAMBDA(const int i, long& out) {
        if (!(all || mapped(i))) {
          entries(i) = 0;
          pvol(i) = 0.0;
          return;
        }
        const int s = shape(i);
        const std::int64_t base = particle_offset(i);
        pvol(i) = volume(s);
        const Vec3 x = position(i);
        // Bounding box in one cell, inside the grid: one entry of weight 1.
        // Per direction: does the bounding interval lie in one cell?
        bool one = true, within[3];
        for (int d = 0; d < 3; ++d) {
          const double lo = (x[d] - reach(s) - g.origin[d]) / g.spacing[d];
          const double hi = (x[d] + reach(s) - g.origin[d]) / g.spacing[d];
          within[d] = std::floor(lo) == std::floor(hi);
          one = one && lo >= 0.0 && hi < g.cells[d] && within[d];
        }
        if (one) {
          bool off = false;
          entry_cell(base) = g.cell_of(x, off);
          entry_weight(base) = 1.0;
          entries(i) = 1;
          return;
        }
        const Mat3 M = sphere(s) ? Mat3::identity() : rotation_matrix(orientation(i));
        const int first = shape_offset(s), count = shape_offset(s + 1) - first;
        // Distinct cells in a small local list; past kLocal distinct cells
        // the remaining points are stored one entry each (still exact).
        constexpr int kLocal = 16;
        int cells[kLocal], counts[kLocal], distinct = 0, spilled = 0;
        // Along a direction whose bounding interval lies in one cell every
        // point has that cell's index: a point's coordinate lies within the
        // bounding radius of the centre, and rounded sums, quotients and
        // floor are monotonic, so it is the index cell_of() would give.
        // Only the other directions are computed per point.
        int fixed[3] = {-1, -1, -1};
        bool fixed_off = false;
        if (inside_reach(s))
          for (int d = 0; d < 3; ++d)
            if (within[d]) fixed[d] = g.axis_index(d, x[d], fixed_off);
        for (int p = 0; p < count; ++p) {
          const Vec3 w = x + M * body(first + p);
          bool off = fixed_off;
          int idx[3];
          for (int d = 0; d < 3; ++d) idx[d] = fixed[d] >= 0 ? fixed[d] : g.axis_index(d, w[d], off);
          const int c = g.cell_index(idx[0], idx[1], idx[2]);
          if (off) ++out;
          int k = 0;
          while (k < distinct && cells[k] != c) ++k;
          if (k < distinct) {
            ++counts[k];
          } else if (distinct < kLocal) {
            cells[distinct] = c;
            counts[distinct++] = 1;
          } else {
            entry_cell(base + kLocal + spilled) = c;
            entry_weight(base + kLocal + spilled) = 1.0 / count;
            ++spilled;
          }
        }
        for (int k = 0; k < distinct; ++k) {
          entry_cell(base + k) = cells[k];
          entry_weight(base + k) = static_cast<double>(counts[k]) / count;
        }
        entries(i) = spilled > 0 ? kLocal + spilled : distinct;
      },
      outside);
  outside_ = outside;
}

std::pair<int, int> DpvmMap::cell_range() const {
  const auto offset = particle_offset_;
  const auto entries = entries_;
  const auto cell = entry_cell_;
  int lo = std::numeric_limits<int>::max(), hi = -1;
  Kokkos::parallel_reduce(
      "sqdem::dpvm::cell_range", entries.extent(0),
      KOKKOS_LAMBDA(const int i, int& mn, int& mx) {
        const std::int64_t b = offset(i), e = b + entries(i);
        for (std::int64_t p = b; p < e; ++p) {
          mn = cell(p) < mn ? cell(p) : mn;
          mx = cell(p) > mx ? cell(p) : mx;
        }
      },
      Kokkos::Min<int>(lo), Kokkos::Max<int>(hi));
  return hi < 0 ? std::make_pair(0, 0) : std::make_pair(lo, hi + 1);
}

void DpvmMap::solid_volume(Kokkos::View<double*> per_cell) const {
  spread(Kokkos::View<const double*>(particle_volume_), per_cell);
}

namespace {

KOKKOS_INLINE_FUNCTION void atomic_accumulate(double& target, double v) { Kokkos::atomic_add(&target, v); }
KOKKOS_INLINE_FUNCTION void atomic_accumulate(Vec3& target, const Vec3& v) {
  Kokkos::atomic_add(&target.x, v.x);
  Kokkos::atomic_add(&target.y, v.y);
  Kokkos::atomic_add(&target.z, v.z);
}

// per_cell(j) = sum_i w_ij per_particle(i) (eq. 19 before dividing by V_j).
template <class T>
void spread_entries(const Kokkos::View<std::int64_t*>& offset, const Kokkos::View<int*>& entries,
                    const Kokkos::View<int*>& cell, const Kokkos::View<double*>& weight,
                    const Kokkos::View<const T*>& per_particle, const Kokkos::View<T*>& per_cell, const int first) {
  Kokkos::deep_copy(per_cell, T{});
  Kokkos::parallel_for(
      "sqdem::dpvm::spread", entries.extent(0), KOKKOS_LAMBDA(const int i) {
        const std::int64_t b = offset(i), e = b + entries(i);
        for (std::int64_t p = b; p < e; ++p)
          atomic_accumulate(per_cell(cell(p) - first), weight(p) * per_particle(i));
      });
}

// per_particle(i) = sum_j w_ij per_cell(j).
template <class T>
void gather_entries(const Kokkos::View<std::int64_t*>& offset, const Kokkos::View<int*>& entries,
                    const Kokkos::View<int*>& cell, const Kokkos::View<double*>& weight,
                    const Kokkos::View<const T*>& per_cell, const Kokkos::View<T*>& per_particle, const int first) {
  Kokkos::parallel_for(
      "sqdem::dpvm::gather", entries.extent(0), KOKKOS_LAMBDA(const int i) {
        const std::int64_t b = offset(i), e = b + entries(i);
        T sum{};
        for (std::int64_t p = b; p < e; ++p) sum += weight(p) * per_cell(cell(p) - first);
        per_particle(i) = sum;
      });
}

}  // namespace

void DpvmMap::spread(Kokkos::View<const double*> per_particle, Kokkos::View<double*> per_cell) const {
  spread_entries(particle_offset_, entries_, entry_cell_, entry_weight_, per_particle, per_cell, window_first_);
}
void DpvmMap::spread(Kokkos::View<const Vec3*> per_particle, Kokkos::View<Vec3*> per_cell) const {
  spread_entries(particle_offset_, entries_, entry_cell_, entry_weight_, per_particle, per_cell, window_first_);
}
void DpvmMap::gather(Kokkos::View<const double*> per_cell, Kokkos::View<double*> per_particle) const {
  gather_entries(particle_offset_, entries_, entry_cell_, entry_weight_, per_cell, per_particle, window_first_);
}
void DpvmMap::gather(Kokkos::View<const Vec3*> per_cell, Kokkos::View<Vec3*> per_particle) const {
  gather_entries(particle_offset_, entries_, entry_cell_, entry_weight_, per_cell, per_particle, window_first_);
}

}  // namespace sqdem::coupling
