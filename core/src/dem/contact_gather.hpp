#pragma once
// Gather of the DEM step's contacts into the contact law's batch (private to
// dem_solver.cpp), for laws without a fused path (ContactLaw::compute_fused). One parallel_scan over the
// candidate pairs and one over the (particle, wall) slots: a slot in contact gets the next batch index and
// its ContactKinematics and tangential spring are written there in the same pass; a slot out of contact
// forgets its spring.
//
// Spheres (every shape of the scene a sphere, sphere short path on) compute
// their geometry inside the scan, exactly as superquadric_contact() and
// wall_contact() do it for spheres, so no ContactGeometry array is written
// and read back and no rotation matrix is built per pair. The same bits come
// out either way. Geometry and kinematics expressions are those of
// contact_laws/contact_kinematics.hpp, which the fused kernels use too.
#include "sqdem/contact_laws/contact_kinematics.hpp"
#include "sqdem/plugin/candidate_pair.hpp"

namespace sqdem::dem::detail {

// Per-particle data the kinematics read (the fused kernels read the same).
using GatherBodies = contact_laws::ContactBodies;
using contact_laws::sphere_pair_geometry;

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
    contact_laws::write_pair_kinematics(out.kinematics(k), bodies, i, j, g);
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
      const contact::ContactGeometry g = contact_laws::sphere_wall_geometry(bodies, walls(w), time, i);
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
    contact_laws::write_wall_kinematics(out.kinematics(k), bodies, i, walls(w).material, g);
    out.source(k) = -slot - 1;
    store_spring(out, k, wall_spring(slot));
  }
};

}  // namespace sqdem::dem::detail
