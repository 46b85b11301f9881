#pragma once
// Plane walls: infinite planes and finite rectangles, optionally with a
// rectangular orifice that opens at a given time (the hopper's flat bottom).
// A wall is the half-space behind a plane through `point` with unit normal
// `normal` pointing into the free side. A finite rectangle (and an orifice)
// is resolved by where the contact point falls: a contact whose point lies
// outside the rectangle, or inside an open orifice, is no contact. Particle
// contacts with the rectangle's rim edges are not modelled (a documented
// simplification: rims are sharp and seldom hit head-on in the cases here).
#include <cmath>

#include "sqdem/contact/body.hpp"
#include "sqdem/contact/contact_geometry.hpp"
#include "sqdem/contact/sphere_contact.hpp"
#include "sqdem/contact/superquadric_contact.hpp"
#include "sqdem/plugin/wall.hpp"

namespace sqdem::dem {

// Contact of a posed particle with a wall; spheres take the short path.
KOKKOS_INLINE_FUNCTION contact::ContactGeometry wall_contact(const contact::PosedShape& body, bool is_sphere,
                                                             const Wall& wall, double time) {
  contact::ContactGeometry g = is_sphere
                                   ? contact::sphere_plane(body.x, body.shape.a, wall.point, wall.normal)
                                   : contact::superquadric_plane(body, wall.point, wall.normal);
  if (g.in_contact && !wall.covers(g.point, time)) g = contact::ContactGeometry{};
  return g;
}

// In-plane axes for a normal: any orthonormal pair with u x v = n.
KOKKOS_INLINE_FUNCTION void plane_axes(const Vec3& n, Vec3& u, Vec3& v) {
  const Vec3 helper = std::fabs(n.x) < 0.9 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 1.0, 0.0};
  u = normalized(cross(helper, n));
  v = cross(n, u);
}

}  // namespace sqdem::dem
