#pragma once
// A posed body as the narrow phase sees it: shape, centroid and rotation.
#include <sqdem/geometry/equal_exponent.hpp>
#include <sqdem/geometry/superquadric.hpp>
#include <sqdem/math/vec3.hpp>

namespace sqdem::contact {

struct PosedShape {
  geometry::SuperQuadric shape;
  Vec3 x;                        // centroid, world
  Mat3 R;                        // body -> world, M(q) of eq. 10
  double bounding_radius = 0.0;  // geometry::bounding_radius(shape), precomputed per shape
  // Ellipsoids and spheres: M = R diag(a^2, b^2, c^2) R^T when the batch
  // narrow phase formed it once per particle and step (points into its
  // workspace, read only by the ellipsoid kernels); null: the kernels form
  // it from R (ellipsoid_width.hpp, the same bits either way).
  const Mat3* moment = nullptr;

  KOKKOS_INLINE_FUNCTION Vec3 to_body(const Vec3& w) const { return transpose_times(R, w - x); }
  KOKKOS_INLINE_FUNCTION Vec3 to_world(const Vec3& b) const { return x + R * b; }
  // Support function about the centroid, world direction n.
  // n1 = n2 blocky shapes take the pow-light kernels of equal_exponent.hpp.
  KOKKOS_INLINE_FUNCTION bool fast_kernels() const { return shape.n1 == shape.n2 && shape.n1 != 2.0; }
  KOKKOS_INLINE_FUNCTION double support(const Vec3& n) const {
    if (fast_kernels()) return geometry::equal_exponent_support(shape, transpose_times(R, n), false).h;
    return geometry::support_function(shape, transpose_times(R, n));
  }
  // Support point (world) along world direction n.
  KOKKOS_INLINE_FUNCTION Vec3 support_point(const Vec3& n) const {
    if (fast_kernels())
      return x + R * geometry::equal_exponent_support(shape, transpose_times(R, n), false).x;
    return x + R * geometry::support_point(shape, transpose_times(R, n));
  }
};

KOKKOS_INLINE_FUNCTION PosedShape make_posed(const geometry::SuperQuadric& q, const Vec3& x, const Mat3& R) {
  PosedShape b;
  b.shape = q;
  b.x = x;
  b.R = R;
  b.bounding_radius = geometry::bounding_radius(q);
  return b;
}

}  // namespace sqdem::contact
