#pragma once
// Exact short paths for spheres: no iteration, no support function.
#include "sqdem/plugin/contact_geometry.hpp"

namespace sqdem::contact {

// What the forces need of a touching pair: overlap, normal (A to B), contact
// point and levers. Kernels that keep it in registers avoid a whole
// ContactGeometry record (its zero fill and copies stall store forwarding).
struct ContactFrame {
  double overlap = 0.0;
  Vec3 normal, point, lever_a, lever_b;
};

// Sphere A (centre xa, radius ra) against sphere B. Overlap delta = ra + rb - |xb - xa|,
// normal (xb - xa)/|xb - xa|, point in the middle of the overlap lens along n.
// Fills f and returns true if they overlap.
KOKKOS_FORCEINLINE_FUNCTION bool sphere_sphere_frame(const Vec3& xa, double ra, const Vec3& xb, double rb,
                                                     ContactFrame& f) {
  const Vec3 d = xb - xa;
  const double dist2 = norm2(d);
  const double reach = ra + rb;
  if (dist2 >= reach * reach) return false;
  const double dist = std::sqrt(dist2);
  // Coincident centres: any direction is a common normal; pick +z so the
  // result stays finite and deterministic. One division, not three.
  f.normal = dist > 0.0 ? d * (1.0 / dist) : Vec3{0.0, 0.0, 1.0};
  f.overlap = reach - dist;
  // Surface points xa + ra n and xb - rb n; the contact point is their middle.
  f.point = xa + (ra - 0.5 * f.overlap) * f.normal;
  f.lever_a = f.point - xa;
  f.lever_b = f.point - xb;
  return true;
}

// Sphere A against the half-space {y : (y - p0) . m <= 0}, m the unit outward
// plane normal pointing into the free side. B is the wall (lever_b is measured
// from p0). Normal from A to the wall is -m. Fills f and returns true on contact.
KOKKOS_FORCEINLINE_FUNCTION bool sphere_plane_frame(const Vec3& xa, double ra, const Vec3& p0, const Vec3& m,
                                                    ContactFrame& f) {
  const double height = dot(xa - p0, m);
  if (height >= ra) return false;
  f.overlap = ra - height;
  f.normal = -m;
  f.point = xa - (ra - 0.5 * f.overlap) * m;
  f.lever_a = f.point - xa;
  f.lever_b = f.point - p0;
  return true;
}

KOKKOS_INLINE_FUNCTION ContactGeometry to_geometry(const ContactFrame& f) {
  ContactGeometry g;
  g.in_contact = true;
  g.overlap = f.overlap;
  g.normal = f.normal;
  g.point = f.point;
  g.lever_a = f.lever_a;
  g.lever_b = f.lever_b;
  return g;
}

// The same as a ContactGeometry record (in_contact false: no contact).
KOKKOS_INLINE_FUNCTION ContactGeometry sphere_sphere(const Vec3& xa, double ra, const Vec3& xb, double rb) {
  ContactFrame f;
  if (!sphere_sphere_frame(xa, ra, xb, rb, f)) return ContactGeometry{};
  return to_geometry(f);
}

KOKKOS_INLINE_FUNCTION ContactGeometry sphere_plane(const Vec3& xa, double ra, const Vec3& p0,
                                                    const Vec3& m) {
  ContactFrame f;
  if (!sphere_plane_frame(xa, ra, p0, m, f)) return ContactGeometry{};
  return to_geometry(f);
}

}  // namespace sqdem::contact
