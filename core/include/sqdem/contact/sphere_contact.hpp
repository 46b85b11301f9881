#pragma once
// Exact short paths for spheres: no iteration, no support function.
#include <sqdem/contact/contact_geometry.hpp>

namespace sqdem::contact {

// Sphere A (centre xa, radius ra) against sphere B. Overlap delta = ra + rb - |xb - xa|,
// normal (xb - xa)/|xb - xa|, point in the middle of the overlap lens along n.
KOKKOS_INLINE_FUNCTION ContactGeometry sphere_sphere(const Vec3& xa, double ra, const Vec3& xb, double rb) {
  ContactGeometry g;
  const Vec3 d = xb - xa;
  const double dist2 = norm2(d);
  const double reach = ra + rb;
  if (dist2 >= reach * reach) return g;
  const double dist = std::sqrt(dist2);
  // Coincident centres: any direction is a common normal; pick +z so the
  // result stays finite and deterministic.
  g.normal = dist > 0.0 ? d / dist : Vec3{0.0, 0.0, 1.0};
  g.overlap = reach - dist;
  g.in_contact = true;
  // Surface points xa + ra n and xb - rb n; the contact point is their middle.
  set_contact_point(g, xa + (ra - 0.5 * g.overlap) * g.normal, xa, xb);
  return g;
}

// Sphere A against the half-space {y : (y - p0) . m <= 0}, m the unit outward
// plane normal pointing into the free side. B is the wall (lever_b is measured
// from p0). Normal from A to the wall is -m.
KOKKOS_INLINE_FUNCTION ContactGeometry sphere_plane(const Vec3& xa, double ra, const Vec3& p0,
                                                    const Vec3& m) {
  ContactGeometry g;
  const double height = dot(xa - p0, m);
  if (height >= ra) return g;
  g.in_contact = true;
  g.overlap = ra - height;
  g.normal = -m;
  set_contact_point(g, xa - (ra - 0.5 * g.overlap) * m, xa, p0);
  return g;
}

}  // namespace sqdem::contact
