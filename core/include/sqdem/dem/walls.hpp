#pragma once
// Plane walls: infinite planes and finite rectangles, optionally with a
// rectangular orifice that opens at a given time (the hopper's flat bottom).
// A wall is the half-space behind a plane through `point` with unit normal
// `normal` pointing into the free side. A finite rectangle (and an orifice)
// is resolved by where the contact point falls: a contact whose point lies
// outside the rectangle is no contact (the rectangle's outer edges are not
// modelled: they meet other walls in the cases here); one inside an open
// orifice is a contact with the orifice's rim (superquadric_rim).
#include <cmath>

#include "sqdem/contact/body.hpp"
#include "sqdem/contact/contact_geometry.hpp"
#include "sqdem/contact/sphere_contact.hpp"
#include "sqdem/contact/superquadric_contact.hpp"
#include "sqdem/plugin/contact_kinematics.hpp"
#include "sqdem/plugin/wall.hpp"

namespace sqdem::dem {

// A super-quadric whose plane contact point `at` lies in or near an open
// orifice, against the rim nearest that point. The wall beyond the rim is
// the convex wedge behind the plane (normal m) and beyond the side face
// (normal -t, t in-plane towards the side); a convex body overlaps it by
// the least depth over the wedge's normals n(th) = cos th m - sin th t, th
// in [0, pi/2] (its separating axes), found by golden section: 40 steps
// narrow th to 1e-8 rad. th = 0 is the plate's own plane contact, so the
// overlap never exceeds it and is continuous as the point crosses the rim.
// For a sphere this is sphere_rim_frame's exact contact.
KOKKOS_INLINE_FUNCTION contact::ContactGeometry superquadric_rim(const contact::PosedShape& body,
                                                                 const Wall& wall, const Vec3& at) {
  Vec3 towards;
  double lateral = 0.0;
  if (!wall.nearest_rim(at, towards, lateral)) return contact::ContactGeometry{};
  const Vec3 edge = at - dot(at - wall.point, wall.normal) * wall.normal + lateral * towards;
  const auto normal_at = [&](double th) { return std::cos(th) * wall.normal - std::sin(th) * towards; };
  const auto depth = [&](double th) {
    const Vec3 n = normal_at(th);
    return body.support(-1.0 * n) - dot(body.x - edge, n);
  };
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = 0.0, hi = 0.5 * M_PI;
  double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo), fa = depth(a), fb = depth(b);
  for (int k = 0; k < 40; ++k) {
    if (fa < fb) {
      hi = b, b = a, fb = fa, a = hi - golden * (hi - lo), fa = depth(a);
    } else {
      lo = a, a = b, fa = fb, b = lo + golden * (hi - lo), fb = depth(b);
    }
  }
  // A face (an end of the interval) may be the least.
  double th = fa < fb ? a : b, best = fa < fb ? fa : fb;
  if (depth(0.0) <= best) th = 0.0, best = depth(0.0);
  if (depth(0.5 * M_PI) < best) th = 0.5 * M_PI, best = depth(0.5 * M_PI);
  if (!(best > 0.0)) return contact::ContactGeometry{};
  return contact::superquadric_plane(body, edge, normal_at(th));
}

// Contact of a posed particle with a wall; spheres take the short path.
// A contact point in an open orifice (or, for other shapes, within reach
// of its rim) is a contact with the rim.
KOKKOS_INLINE_FUNCTION contact::ContactGeometry wall_contact(const contact::PosedShape& body, bool is_sphere,
                                                             const Wall& wall, double time) {
  contact::ContactGeometry g = is_sphere
                                   ? contact::sphere_plane(body.x, body.shape.a, wall.point, wall.normal)
                                   : contact::superquadric_plane(body, wall.point, wall.normal);
  if (!g.in_contact) return g;
  const bool covered = wall.covers(g.point, time), in_orifice = !covered && wall.in_open_orifice(g.point, time);
  if (!covered && !in_orifice) return contact::ContactGeometry{};  // off the rectangle
  if (is_sphere) {
    // Over the plate the plane contact is exact for a sphere.
    contact::ContactFrame f;
    if (covered) return g;
    return contact_laws::sphere_rim_frame(body.x, body.shape.a, wall, f) ? contact::to_geometry(f)
                                                                          : contact::ContactGeometry{};
  }
  if (covered) {
    if (!wall.has_orifice || time < wall.orifice_open_time) return g;
    Vec3 towards;
    double lateral = 0.0;
    if (!wall.nearest_rim(g.point, towards, lateral) || std::fabs(lateral) >= body.bounding_radius) return g;
  }
  return superquadric_rim(body, wall, g.point);
}

// In-plane axes for a normal: any orthonormal pair with u x v = n.
KOKKOS_INLINE_FUNCTION void plane_axes(const Vec3& n, Vec3& u, Vec3& v) {
  const Vec3 helper = std::fabs(n.x) < 0.9 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 1.0, 0.0};
  u = normalized(cross(helper, n));
  v = cross(n, u);
}

}  // namespace sqdem::dem
