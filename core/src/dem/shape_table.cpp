#include "sqdem/dem/shape_table.hpp"

#include "sqdem/geometry/bounds.hpp"
#include "sqdem/geometry/shape_validation.hpp"

namespace sqdem::dem {

int ShapeTable::add(const geometry::SuperQuadric& shape) {
  geometry::validate_shape(shape);
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    const auto& q = shapes[s];
    if (q.a == shape.a && q.b == shape.b && q.c == shape.c && q.n1 == shape.n1 && q.n2 == shape.n2)
      return static_cast<int>(s);
  }
  shapes.push_back(shape);
  properties.push_back(geometry::compute_shape_properties(shape, 1.0));
  return static_cast<int>(shapes.size() - 1);
}

void ShapeTable::upload() {
  const std::size_t n = shapes.size();
  device_shapes = Kokkos::View<geometry::SuperQuadric*>("shapes", n);
  bounding_radius = Kokkos::View<double*>("bounding_radius", n);
  contact_radius = Kokkos::View<double*>("contact_radius", n);
  is_sphere = Kokkos::View<bool*>("is_sphere", n);
  auto h_shapes = Kokkos::create_mirror_view(device_shapes);
  auto h_bound = Kokkos::create_mirror_view(bounding_radius);
  auto h_contact = Kokkos::create_mirror_view(contact_radius);
  auto h_sphere = Kokkos::create_mirror_view(is_sphere);
  for (std::size_t s = 0; s < n; ++s) {
    h_shapes(s) = shapes[s];
    h_bound(s) = properties[s].bounding_radius;
    h_contact(s) = 0.5 * properties[s].dv;
    h_sphere(s) = shapes[s].kind() == geometry::ShapeKind::Sphere;
  }
  Kokkos::deep_copy(device_shapes, h_shapes);
  Kokkos::deep_copy(bounding_radius, h_bound);
  Kokkos::deep_copy(contact_radius, h_contact);
  Kokkos::deep_copy(is_sphere, h_sphere);
  effective_radius = Kokkos::View<double**>("effective_radius", n, n);
  auto h_effective = Kokkos::create_mirror_view(effective_radius);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      const double ra = h_contact(a), rb = h_contact(b);
      h_effective(a, b) = ra * rb / (ra + rb);
    }
  Kokkos::deep_copy(effective_radius, h_effective);
}

}  // namespace sqdem::dem
