#pragma once
// Geometry and kinematics of one contact from the particle arrays, shared by
// the core's batched gather (core/src/dem/contact_gather.hpp, for laws that
// only implement compute()) and the fused contact-law kernels
// (fused_contact.hpp): every expression is defined once here, so both paths
// produce the same bits.
//
// Signs follow ContactKinematics: A is the pair's first particle i (or the
// particle of a wall slot), B the second particle j (or the wall); the normal
// points from A to B.
#include <Kokkos_Core.hpp>

#include "sqdem/plugin/contact_geometry.hpp"
#include "sqdem/plugin/contact_law.hpp"
#include "sqdem/plugin/periodic_box.hpp"
#include "sqdem/plugin/sphere_contact.hpp"
#include "sqdem/plugin/superquadric_shape.hpp"
#include "sqdem/plugin/wall.hpp"

namespace sqdem::contact_laws {

// Per-particle and per-shape data the contacts read.
struct ContactBodies {
  Kokkos::View<const Vec3*> position, velocity, angular_velocity;
  Kokkos::View<const double*> mass;
  Kokkos::View<const int*> material, shape;
  Kokkos::View<const double*> contact_radius;     // per shape: d_v / 2 [m]
  Kokkos::View<const double**> effective_radius;  // per shape pair: r_a r_b / (r_a + r_b) [m]
  Kokkos::View<const double*> bounding_radius;    // per shape [m]
  Kokkos::View<const geometry::SuperQuadric*> shapes;
};

// Sphere-sphere contact of candidate pair (i, j) as superquadric_contact()
// computes it: B's nearest periodic image, the bounding-sphere test, then
// sphere_sphere() (spheres never touch PairState). Fills f and returns true
// on contact.
KOKKOS_FORCEINLINE_FUNCTION bool sphere_pair_frame(const ContactBodies& b, const contact::PeriodicBox& box,
                                                   int i, int j, contact::ContactFrame& f) {
  const int si = b.shape(i), sj = b.shape(j);
  const Vec3 xa = b.position(i);
  const Vec3 xb = xa + contact::minimum_image(b.position(j) - xa, box.length, box.periodic);
  const double reach = b.bounding_radius(si) + b.bounding_radius(sj);
  if (norm2(xb - xa) >= reach * reach) return false;
  return contact::sphere_sphere_frame(xa, b.shapes(si).a, xb, b.shapes(sj).a, f);
}

// The same as a ContactGeometry record.
KOKKOS_FORCEINLINE_FUNCTION contact::ContactGeometry sphere_pair_geometry(const ContactBodies& b,
                                                                          const contact::PeriodicBox& box,
                                                                          int i, int j) {
  contact::ContactFrame f;
  if (!sphere_pair_frame(b, box, i, j, f)) return contact::ContactGeometry{};
  return contact::to_geometry(f);
}

// A sphere whose plane contact point lies in an open orifice, against the
// orifice's rim: the wall is the half-space behind the plane less the
// orifice's prism, so the nearest solid point is on the rim edge (centre
// above the plane) or on the side face (centre below it, in the hole).
// Exact for a sphere. Fills f and returns true on contact.
KOKKOS_INLINE_FUNCTION bool sphere_rim_frame(const Vec3& x, double r, const dem::Wall& wall,
                                             contact::ContactFrame& f) {
  Vec3 towards;
  double lateral = 0.0;
  if (!wall.nearest_rim(x, towards, lateral)) return false;
  const double height = dot(x - wall.point, wall.normal);
  const Vec3 to_solid = lateral * towards - (height > 0.0 ? height : 0.0) * wall.normal;
  const double distance = norm(to_solid);
  if (!(distance < r) || !(distance > 0.0)) return false;
  f.overlap = r - distance;
  f.normal = (1.0 / distance) * to_solid;
  f.point = x + (r - 0.5 * f.overlap) * f.normal;
  f.lever_a = f.point - x;
  f.lever_b = f.point - wall.point;
  return true;
}

// Sphere-wall contact of particle i: wall_contact() of a sphere (the same
// sphere_plane(), covers() and rim test) without its super-quadric branch,
// so that it inlines into the kernels. Fills f and returns true on contact.
KOKKOS_FORCEINLINE_FUNCTION bool sphere_wall_frame(const ContactBodies& b, const dem::Wall& wall, double time,
                                                   int i, contact::ContactFrame& f) {
  const Vec3 x = b.position(i);
  const double r = b.shapes(b.shape(i)).a;
  if (!contact::sphere_plane_frame(x, r, wall.point, wall.normal, f)) return false;
  if (wall.covers(f.point, time)) return true;
  return wall.in_open_orifice(f.point, time) && sphere_rim_frame(x, r, wall, f);
}

// The same as a ContactGeometry record.
KOKKOS_FORCEINLINE_FUNCTION contact::ContactGeometry sphere_wall_geometry(const ContactBodies& b,
                                                                          const dem::Wall& wall, double time,
                                                                          int i) {
  contact::ContactFrame f;
  if (!sphere_wall_frame(b, wall, time, i, f)) return contact::ContactGeometry{};
  return contact::to_geometry(f);
}

// The geometric part of a contact record, written field by field into `c`
// (the core writes records in place in its batch array: a record built on
// the stack and copied costs store-forwarding stalls). Geometry: a
// contact::ContactGeometry or a contact::ContactFrame.
template <class Geometry>
KOKKOS_FORCEINLINE_FUNCTION void write_geometry(ContactKinematics& c, const Geometry& g) {
  c.overlap = g.overlap;
  c.normal = g.normal;
  c.lever_a = g.lever_a;
  c.lever_b = g.lever_b;
}

// Contact record of particles i (A) and j (B) with geometry g.
template <class Geometry>
KOKKOS_FORCEINLINE_FUNCTION void write_pair_kinematics(ContactKinematics& c, const ContactBodies& b, int i,
                                                       int j, const Geometry& g) {
  write_geometry(c, g);
  c.relative_velocity = (b.velocity(j) + cross(b.angular_velocity(j), g.lever_b)) -
                        (b.velocity(i) + cross(b.angular_velocity(i), g.lever_a));
  c.relative_angular_velocity = b.angular_velocity(j) - b.angular_velocity(i);
  c.effective_mass = b.mass(i) * b.mass(j) / (b.mass(i) + b.mass(j));
  c.effective_radius = b.effective_radius(b.shape(i), b.shape(j));
  c.material_a = b.material(i);
  c.material_b = b.material(j);
}

// Contact record of particle i (A) against a wall (B, at rest) of material wall_material.
template <class Geometry>
KOKKOS_FORCEINLINE_FUNCTION void write_wall_kinematics(ContactKinematics& c, const ContactBodies& b, int i,
                                                       int wall_material, const Geometry& g) {
  write_geometry(c, g);
  c.relative_velocity = -(b.velocity(i) + cross(b.angular_velocity(i), g.lever_a));
  c.relative_angular_velocity = -b.angular_velocity(i);
  c.effective_mass = b.mass(i);
  c.effective_radius = b.contact_radius(b.shape(i));
  c.material_a = b.material(i);
  c.material_b = wall_material;
}

}  // namespace sqdem::contact_laws
