#pragma once
// An orthonormal tangent frame (t1, t2) of a unit normal n, right-handed
// (t1 x t2 = n): the 2 coordinates of the normal Newton polishes.
#include <sqdem/math/vec3.hpp>

namespace sqdem::contact::detail {

KOKKOS_INLINE_FUNCTION void tangent_frame(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 helper = std::fabs(n.x) < 0.6 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 1.0, 0.0};
  t1 = normalized(cross(n, helper));
  t2 = cross(n, t1);
}

}  // namespace sqdem::contact::detail
