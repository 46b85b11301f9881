#include "sqdem/coupling/dpvm.hpp"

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
  std::vector<double> volume;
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
}

int DpvmMap::points_of_shape(int s) const {
  auto ho = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), shape_offset_);
  return ho(s + 1) - ho(s);
}

void DpvmMap::update(const dem::ParticleState& state) {
  const std::size_t n = state.size();
  const auto shape = state.shape;
  const auto shape_offset = shape_offset_;
  if (particle_offset_.extent(0) != n + 1)
    particle_offset_ = Kokkos::View<std::int64_t*>("dpvm_particle_offset", n + 1);
  const auto particle_offset = particle_offset_;
  // Offsets: exclusive scan of the per-particle point counts.
  Kokkos::parallel_scan(
      "sqdem::dpvm::offsets", n + 1, KOKKOS_LAMBDA(const int i, std::int64_t& sum, const bool final) {
        if (final) particle_offset(i) = sum;
        if (i < static_cast<int>(n)) sum += shape_offset(shape(i) + 1) - shape_offset(shape(i));
      });
  std::int64_t total = 0;
  Kokkos::deep_copy(total, Kokkos::subview(particle_offset_, n));
  if (point_cell_.extent(0) != static_cast<std::size_t>(total))
    point_cell_ = Kokkos::View<int*>("dpvm_point_cell", static_cast<std::size_t>(total));
  if (particle_shape_.extent(0) != n) particle_shape_ = Kokkos::View<int*>("dpvm_particle_shape", n);
  Kokkos::deep_copy(particle_shape_, shape);
  const auto point_cell = point_cell_;
  const auto body = body_points_;
  const auto position = state.position;
  const auto orientation = state.orientation;
  const GridGeometry g = grid_;
  long outside = 0;
  Kokkos::parallel_reduce(
      "sqdem::dpvm::update", n,
      KOKKOS_LAMBDA(const int i, long& out) {
        const Mat3 M = rotation_matrix(orientation(i));
        const int s = shape(i);
        std::int64_t slot = particle_offset(i);
        for (int p = shape_offset(s); p < shape_offset(s + 1); ++p, ++slot) {
          bool off = false;
          point_cell(slot) = g.cell_of(position(i) + M * body(p), off);
          if (off) ++out;
        }
      },
      outside);
  outside_ = outside;
}

void DpvmMap::solid_volume(Kokkos::View<double*> per_cell) const {
  Kokkos::deep_copy(per_cell, 0.0);
  const auto offset = particle_offset_;
  const auto cell = point_cell_;
  const auto shape = particle_shape_;
  const auto volume = volume_;
  Kokkos::parallel_for(
      "sqdem::dpvm::solid_volume", particles(), KOKKOS_LAMBDA(const int i) {
        const std::int64_t b = offset(i), e = offset(i + 1);
        const double v = volume(shape(i)) / static_cast<double>(e - b);
        for (std::int64_t p = b; p < e; ++p) Kokkos::atomic_add(&per_cell(cell(p)), v);
      });
}

void DpvmMap::spread(Kokkos::View<const double*> per_particle, Kokkos::View<double*> per_cell) const {
  Kokkos::deep_copy(per_cell, 0.0);
  const auto offset = particle_offset_;
  const auto cell = point_cell_;
  Kokkos::parallel_for(
      "sqdem::dpvm::spread_scalar", particles(), KOKKOS_LAMBDA(const int i) {
        const std::int64_t b = offset(i), e = offset(i + 1);
        const double v = per_particle(i) / static_cast<double>(e - b);
        for (std::int64_t p = b; p < e; ++p) Kokkos::atomic_add(&per_cell(cell(p)), v);
      });
}

void DpvmMap::spread(Kokkos::View<const Vec3*> per_particle, Kokkos::View<Vec3*> per_cell) const {
  Kokkos::deep_copy(per_cell, Vec3{0.0, 0.0, 0.0});
  const auto offset = particle_offset_;
  const auto cell = point_cell_;
  Kokkos::parallel_for(
      "sqdem::dpvm::spread_vector", particles(), KOKKOS_LAMBDA(const int i) {
        const std::int64_t b = offset(i), e = offset(i + 1);
        const Vec3 v = per_particle(i) / static_cast<double>(e - b);
        for (std::int64_t p = b; p < e; ++p) {
          Vec3& c = per_cell(cell(p));
          Kokkos::atomic_add(&c.x, v.x);
          Kokkos::atomic_add(&c.y, v.y);
          Kokkos::atomic_add(&c.z, v.z);
        }
      });
}

void DpvmMap::gather(Kokkos::View<const double*> per_cell, Kokkos::View<double*> per_particle) const {
  const auto offset = particle_offset_;
  const auto cell = point_cell_;
  Kokkos::parallel_for(
      "sqdem::dpvm::gather_scalar", particles(), KOKKOS_LAMBDA(const int i) {
        const std::int64_t b = offset(i), e = offset(i + 1);
        double sum = 0.0;
        for (std::int64_t p = b; p < e; ++p) sum += per_cell(cell(p));
        per_particle(i) = sum / static_cast<double>(e - b);
      });
}

void DpvmMap::gather(Kokkos::View<const Vec3*> per_cell, Kokkos::View<Vec3*> per_particle) const {
  const auto offset = particle_offset_;
  const auto cell = point_cell_;
  Kokkos::parallel_for(
      "sqdem::dpvm::gather_vector", particles(), KOKKOS_LAMBDA(const int i) {
        const std::int64_t b = offset(i), e = offset(i + 1);
        Vec3 sum{0.0, 0.0, 0.0};
        for (std::int64_t p = b; p < e; ++p) sum += per_cell(cell(p));
        per_particle(i) = sum / static_cast<double>(e - b);
      });
}

}  // namespace sqdem::coupling
