#pragma once
// Warm ellipsoid contacts solved side by side. In a settled bed almost every
// ellipsoid contact is decided by the first two links of
// ellipsoid_common_normal's chain: the evaluation at the carried start and,
// when that is not yet accepted, the carried chord turn and its evaluation
// (rule 4). One pair's links are a dependent chain of square roots and
// divisions (latency-bound, the core idles); the batch narrow phase
// collects the warm ellipsoid pairs of a block of candidates and runs each
// link for all of them before the next link, so the chains of different
// pairs overlap in the core.
//
// Per lane the same operations as ellipsoid_common_normal (both call
// ellipsoid_width_eval and carried_chord_turn), hence the same bits: a lane
// accepted here gets the EllipsoidNormal the one-pair solve returns with
// want_hessian (no full turn was taken, so none is returned). A lane not
// accepted after those two links is left with converged = false, and the
// caller runs the one-pair path on it from the start (a few % of a bed's
// contacts: the links computed here are then computed again).
#include <sqdem/contact/ellipsoid_width.hpp>

#include <new>

namespace sqdem::contact::detail {

struct EllipsoidWarmLane {
  // Inputs: both bodies' M (ellipsoid_moment) and ellipsoid_min_axis2,
  // centroids, the start normal (ellipsoid_warm_start) and the carried
  // TurnHessian, if any.
  const Mat3* MA = nullptr;
  const Mat3* MB = nullptr;
  double kA = 0.0, kB = 0.0;
  Vec3 xa, xb, n;
  bool has_turn_hessian = false;
  TurnHessian P;
  // Output: accepted (out.converged) by rule 1 at the start or rule 4 after the chord turn.
  EllipsoidNormal out;
  bool chord = false;  // internal: the chord turn was taken, its end awaits evaluation
};

// Storage for one lane, constructed only when a pair takes it
// (`new (&slot.lane) EllipsoidWarmLane`): an array of constructed lanes
// would be zero-filled whole for every batch, most of it unused.
union EllipsoidWarmLaneSlot {
  EllipsoidWarmLane lane;
  char unused;
  KOKKOS_INLINE_FUNCTION EllipsoidWarmLaneSlot() : unused() {}
};

// Lanes [0, count) of `slots`, all constructed. `tol`, `accept`: as
// ellipsoid_common_normal's (accept capped at tol).
KOKKOS_INLINE_FUNCTION void ellipsoid_warm_lanes(EllipsoidWarmLaneSlot* slots, int count, double tol,
                                                 double accept) {
  if (accept > tol) accept = tol;
  const double accept2 = accept * accept;
  // Link 1 of every lane: the width at the start; accepted, or turned by the chord.
  for (int l = 0; l < count; ++l) {
    EllipsoidWarmLane& L = slots[l].lane;
    const EllipsoidWidthEval v = ellipsoid_width_eval(*L.MA, *L.MB, L.kA, L.kB, L.xb - L.xa, L.n);
    if (v.accepted(accept2)) {
      v.store(L.xa, L.xb, L.n, L.out);
      L.out.rule = 1;
    } else if (L.has_turn_hessian && carried_chord_turn(L.P, v.r, L.n)) {
      L.out.iterations = 1;
      L.chord = true;
    }
  }
  // Link 2: the chord turn's end, accepted by rule 1 only (rule 4).
  for (int l = 0; l < count; ++l) {
    EllipsoidWarmLane& L = slots[l].lane;
    if (!L.chord) continue;
    const EllipsoidWidthEval v = ellipsoid_width_eval(*L.MA, *L.MB, L.kA, L.kB, L.xb - L.xa, L.n);
    if (v.accepted(accept2)) {
      v.store(L.xa, L.xb, L.n, L.out);
      L.out.rule = 4;
    }
  }
}

}  // namespace sqdem::contact::detail
