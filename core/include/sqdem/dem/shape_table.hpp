#pragma once
// The distinct particle shapes of a scene, on the host with their
// properties and on the device as the kernels need them.
#include <Kokkos_Core.hpp>
#include <vector>

#include "sqdem/geometry/shape_properties.hpp"
#include "sqdem/geometry/superquadric.hpp"

namespace sqdem::dem {

struct ShapeTable {
  std::vector<geometry::SuperQuadric> shapes;
  std::vector<geometry::ShapeProperties> properties;  // at unit density
  Kokkos::View<geometry::SuperQuadric*> device_shapes;
  Kokkos::View<double*> bounding_radius;  // per shape [m]
  Kokkos::View<double*> contact_radius;   // radius used by contact laws: d_v / 2 [m]
  Kokkos::View<bool*> is_sphere;
  // Per shape pair: r_a r_b / (r_a + r_b) of the contact radii, as the contact
  // kinematics compute it (a lookup instead of a division per contact).
  Kokkos::View<double**> effective_radius;

  int add(const geometry::SuperQuadric& shape);  // validates; returns the shape id
  void upload();                                 // refresh the device views after add()
  std::size_t size() const { return shapes.size(); }
};

}  // namespace sqdem::dem
