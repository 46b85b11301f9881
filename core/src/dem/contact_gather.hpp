#pragma once
// Gather of the DEM step's contacts into the contact law's batch (private to
// dem_solver.cpp). One parallel_scan over the candidate pairs and one over
// the (particle, wall) slots: a slot in contact gets the next batch index
// and its ContactKinematics and tangential spring are written there in the
// same pass; a slot out of contact forgets its spring.
//
// Spheres (every shape of the scene a sphere, sphere short path on) compute
// their geometry inside the scan, exactly as superquadric_contact() and
// wall_contact() do it for spheres, so no ContactGeometry array is written
// and read back and no rotation matrix is built per pair. The same bits come
// out either way.
#include "sqdem/contact/broad_phase.hpp"
#include "sqdem/contact/contact_geometry.hpp"
#include "sqdem/contact/narrow_phase.hpp"
#include "sqdem/contact/sphere_contact.hpp"
#include "sqdem/contact_law.hpp"
#include "sqdem/dem/walls.hpp"
#include "sqdem/geometry/superquadric.hpp"

namespace sqdem::dem::detail {

// The geometric part of a contact record, written field by field in place:
// a ContactKinematics built on the stack and copied costs store-forwarding
// stalls (~15% of the gather kernel).
KOKKOS_INLINE_FUNCTION void write_geometry(ContactKinematics& c, const contact::ContactGeometry& g) {
  c.overlap = g.overlap;
  c.normal = g.normal;
  c.lever_a = g.lever_a;
  c.lever_b = g.lever_b;
}

// Per-particle data the kinematics read.
struct GatherBodies {
  Kokkos::View<const Vec3*> position, velocity, angular_velocity;
  Kokkos::View<const double*> mass;
  Kokkos::View<const int*> material, shape;
  Kokkos::View<const double*> contact_radius;     // per shape
  Kokkos::View<const double**> effective_radius;  // per shape pair
  Kokkos::View<const double*> bounding_radius;    // per shape
  Kokkos::View<const geometry::SuperQuadric*> shapes;
};

// The batch being filled: slot index (pair p >= 0, wall slot -(i * walls + w) - 1),
// kinematics and the spring the law reads.
struct GatherBatch {
  Kokkos::View<int*> source;
  Kokkos::View<ContactKinematics*> kinematics;
  Kokkos::View<double* [3]> spring;
};

KOKKOS_INLINE_FUNCTION void store_spring(const GatherBatch& out, int k, const Vec3& xi) {
  out.spring(k, 0) = xi.x;
  out.spring(k, 1) = xi.y;
  out.spring(k, 2) = xi.z;
}

// Sphere-sphere geometry of candidate pair (i, j) as superquadric_contact()
// computes it: B's nearest periodic image, the bounding-sphere test, then
// sphere_sphere() (PairState is never touched by spheres).
KOKKOS_INLINE_FUNCTION contact::ContactGeometry sphere_pair_geometry(const GatherBodies& b,
                                                                     const contact::PeriodicBox& box, int i,
                                                                     int j) {
  const int si = b.shape(i), sj = b.shape(j);
  const Vec3 xa = b.position(i);
  const Vec3 xb =
      xa + contact::CellListBroadPhase::minimum_image(b.position(j) - xa, box.length, box.periodic);
  const double reach = b.bounding_radius(si) + b.bounding_radius(sj);
  if (norm2(xb - xa) >= reach * reach) return contact::ContactGeometry{};
  return contact::sphere_sphere(xa, b.shapes(si).a, xb, b.shapes(sj).a);
}

template <bool kSpheres>
struct GatherPairs {
  using value_type = int;
  Kokkos::View<const contact::CandidatePair*> pairs;
  GatherBodies bodies;
  contact::PeriodicBox box;
  Kokkos::View<const contact::ContactGeometry*> geometry;  // narrow-phase results (not read for spheres)
  Kokkos::View<Vec3*> pair_spring;                         // history per candidate pair
  GatherBatch out;

  KOKKOS_INLINE_FUNCTION void operator()(const int s, int& offset, const bool final) const {
    const int i = pairs(s).i, j = pairs(s).j;
    if constexpr (kSpheres) {
      const contact::ContactGeometry g = sphere_pair_geometry(bodies, box, i, j);
      if (g.in_contact && final) write(s, i, j, g, offset);
      count(s, g.in_contact, offset, final);
    } else {
      const bool touching = geometry(s).in_contact;
      if (touching && final) write(s, i, j, geometry(s), offset);
      count(s, touching, offset, final);
    }
  }

  KOKKOS_INLINE_FUNCTION void count(const int s, const bool touching, int& offset, const bool final) const {
    if (touching)
      ++offset;
    else if (final)
      pair_spring(s) = Vec3{};  // the contact is broken: its tangential spring is forgotten
  }

  KOKKOS_INLINE_FUNCTION void write(const int s, const int i, const int j, const contact::ContactGeometry& g,
                                    const int k) const {
    const GatherBodies& b = bodies;
    ContactKinematics& c = out.kinematics(k);
    write_geometry(c, g);
    c.relative_velocity = (b.velocity(j) + cross(b.angular_velocity(j), g.lever_b)) -
                          (b.velocity(i) + cross(b.angular_velocity(i), g.lever_a));
    c.relative_angular_velocity = b.angular_velocity(j) - b.angular_velocity(i);
    c.effective_mass = b.mass(i) * b.mass(j) / (b.mass(i) + b.mass(j));
    c.effective_radius = b.effective_radius(b.shape(i), b.shape(j));
    c.material_a = b.material(i);
    c.material_b = b.material(j);
    out.source(k) = s;
    store_spring(out, k, pair_spring(s));
  }
};

// Wall slots, written after the `first` pair contacts of the batch.
template <bool kSpheres>
struct GatherWalls {
  using value_type = int;
  GatherBodies bodies;
  Kokkos::View<const Wall*> walls;
  int num_walls = 0;
  double time = 0.0;
  int first = 0;
  Kokkos::View<const contact::ContactGeometry*> geometry;  // per slot (not read for spheres)
  Kokkos::View<Vec3*> wall_spring;                         // history per slot
  GatherBatch out;

  KOKKOS_INLINE_FUNCTION void operator()(const int slot, int& offset, const bool final) const {
    const int i = slot / num_walls, w = slot % num_walls;
    if constexpr (kSpheres) {
      // wall_contact() of a sphere reads only the centre and the radius.
      contact::PosedShape body;
      body.shape = bodies.shapes(bodies.shape(i));
      body.x = bodies.position(i);
      const contact::ContactGeometry g = wall_contact(body, true, walls(w), time);
      if (g.in_contact && final) write(slot, i, w, g, first + offset);
      count(slot, g.in_contact, offset, final);
    } else {
      const bool touching = geometry(slot).in_contact;
      if (touching && final) write(slot, i, w, geometry(slot), first + offset);
      count(slot, touching, offset, final);
    }
  }

  KOKKOS_INLINE_FUNCTION void count(const int slot, const bool touching, int& offset,
                                    const bool final) const {
    if (touching)
      ++offset;
    else if (final)
      wall_spring(slot) = Vec3{};
  }

  KOKKOS_INLINE_FUNCTION void write(const int slot, const int i, const int w,
                                    const contact::ContactGeometry& g, const int k) const {
    const GatherBodies& b = bodies;
    ContactKinematics& c = out.kinematics(k);
    write_geometry(c, g);
    c.relative_velocity = -(b.velocity(i) + cross(b.angular_velocity(i), g.lever_a));  // walls are at rest
    c.relative_angular_velocity = -b.angular_velocity(i);
    c.effective_mass = b.mass(i);
    c.effective_radius = b.contact_radius(b.shape(i));
    c.material_a = b.material(i);
    c.material_b = walls(w).material;
    out.source(k) = -slot - 1;
    store_spring(out, k, wall_spring(slot));
  }
};

}  // namespace sqdem::dem::detail
