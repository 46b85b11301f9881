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

namespace sqdem::dem {

struct Wall {
  Vec3 point;                // a point on the plane [m]
  Vec3 normal;               // unit, into the free side
  Vec3 u, v;                 // unit in-plane axes (u x v = normal)
  double half_u = INFINITY;  // rectangle half extents along u, v [m]; infinite plane by default
  double half_v = INFINITY;
  bool has_orifice = false;
  double orifice_u = 0.0, orifice_v = 0.0;            // orifice centre in (u, v) from `point` [m]
  double orifice_half_u = 0.0, orifice_half_v = 0.0;  // orifice half extents [m]
  double orifice_open_time = INFINITY;                // the orifice is a hole from this time on [s]
  int material = 0;

  // Is the in-plane location of `p` part of the wall's solid surface at `time`?
  KOKKOS_INLINE_FUNCTION bool covers(const Vec3& p, double time) const {
    const Vec3 d = p - point;
    const double s = dot(d, u), t = dot(d, v);
    if (std::fabs(s) > half_u || std::fabs(t) > half_v) return false;
    if (has_orifice && time >= orifice_open_time && std::fabs(s - orifice_u) < orifice_half_u &&
        std::fabs(t - orifice_v) < orifice_half_v)
      return false;
    return true;
  }
};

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
