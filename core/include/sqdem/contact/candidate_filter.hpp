#pragma once
// Shape-aware trim of the broad phase's candidate list, at each rebuild.
//
// The cell list pairs bounding spheres grown by the skin. For elongated or
// flat bodies the bounding sphere is loose: in the settled AR-2 ellipsoid bed
// of bench/dem about two thirds of the candidates never touch, and the narrow
// phase pays for each of them every step (a bounding-sphere, OBB or
// separation-certificate reject). A pair whose oriented bounding boxes, each
// grown by skin/2, are disjoint at the build cannot touch before the list
// is rebuilt, as long as no surface point moves more than skin/2: the
// rotation-aware CellListBroadPhase::needs_rebuild() guarantees that (every
// point of the body stays within skin/2 of where it was, so inside its grown
// box). Such pairs are dropped. Sphere-sphere pairs keep the bounding-sphere
// test, which is already exact for them.
//
// Only pairs of two particles allowed to (`may_drop`) are dropped: the
// caller leaves out fast-spinning particles (a few rattlers in a settled
// bed), whose rotation would otherwise expire the whole list within a few
// steps; their pairs stay, and their rotation is not counted.
#include <sqdem/contact/broad_phase.hpp>
#include <sqdem/contact/narrow_phase.hpp>

namespace sqdem::contact {

struct CandidateFilterCounts {
  int examined = 0;  // candidates before the trim
  int dropped = 0;   // proved more than 2 * margin apart
};

// Drops from `broad`'s list the pairs (i, j) with may_drop(i) and
// may_drop(j) non-zero whose OBBs grown by `margin` (skin/2) are separated;
// keeps the order of the others. Call right after build(), then record the
// orientations (broad.record_orientations) and use the rotation-aware
// needs_rebuild() with a non-zero turn extent for every particle that may
// drop pairs.
CandidateFilterCounts drop_separated_candidates(CellListBroadPhase& broad,
                                                const NarrowPhaseParticles& particles, const PeriodicBox& box,
                                                const Kokkos::View<const int*>& may_drop, double margin);

}  // namespace sqdem::contact
