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

// ellipsoid_width_eval for kWarmGroup lanes at once, as structure of
// arrays: each lane runs ellipsoid_width_eval's operations in its order
// (same bits; test_narrow_phase_batch.cpp compares), and the loop over the
// lanes has no branch, so the compiler can run two lanes per vector
// instruction. `d` = x_B - x_A; M_A, M_B row-major entries per lane.
constexpr int kWarmGroup = 4;
struct WidthEvalGroup {
  double pa[3][kWarmGroup], pb[3][kWarmGroup];
  double ha[kWarmGroup], hb[kWarmGroup], iha[kWarmGroup], ihb[kWarmGroup], w[kWarmGroup];
  double r[3][kWarmGroup], lambda_lb[kWarmGroup], r2[kWarmGroup];
};
struct WidthInputGroup {
  double MA[9][kWarmGroup], MB[9][kWarmGroup], kA[kWarmGroup], kB[kWarmGroup];
  double d[3][kWarmGroup], n[3][kWarmGroup];
};
KOKKOS_INLINE_FUNCTION void width_eval_group(const WidthInputGroup& in, WidthEvalGroup& v) {
  for (int l = 0; l < kWarmGroup; ++l) {
    const double nx = in.n[0][l], ny = in.n[1][l], nz = in.n[2][l];
    double pa[3], pb[3];
    for (int i = 0; i < 3; ++i) {  // M n, as Mat3 * Vec3
      pa[i] = in.MA[3 * i][l] * nx + in.MA[3 * i + 1][l] * ny + in.MA[3 * i + 2][l] * nz;
      pb[i] = in.MB[3 * i][l] * nx + in.MB[3 * i + 1][l] * ny + in.MB[3 * i + 2][l] * nz;
    }
    const double qa = nx * pa[0] + ny * pa[1] + nz * pa[2], qb = nx * pb[0] + ny * pb[1] + nz * pb[2];
    const double ha = std::sqrt(qa), hb = std::sqrt(qb);
    const double iqa = 1.0 / qa, iqb = 1.0 / qb;
    const double iha = ha * iqa, ihb = hb * iqb;
    const double w = ha + hb - (nx * in.d[0][l] + ny * in.d[1][l] + nz * in.d[2][l]);
    double grad[3];
    for (int i = 0; i < 3; ++i) grad[i] = iha * pa[i] + ihb * pb[i] - in.d[i][l];
    const double gn = grad[0] * nx + grad[1] * ny + grad[2] * nz;
    const double r0 = grad[0] - gn * nx, r1 = grad[1] - gn * ny, r2 = grad[2] - gn * nz;
    for (int i = 0; i < 3; ++i) {
      v.pa[i][l] = pa[i];
      v.pb[i][l] = pb[i];
    }
    v.ha[l] = ha;
    v.hb[l] = hb;
    v.iha[l] = iha;
    v.ihb[l] = ihb;
    v.w[l] = w;
    v.r[0][l] = r0;
    v.r[1][l] = r1;
    v.r[2][l] = r2;
    v.lambda_lb[l] = in.kA[l] * iha + in.kB[l] * ihb - w;
    v.r2[l] = r0 * r0 + r1 * r1 + r2 * r2;
  }
}

// Lane l of a group, accepted: EllipsoidWidthEval::store's fields.
KOKKOS_INLINE_FUNCTION void store_lane(const WidthEvalGroup& v, int l, EllipsoidWarmLane& L) {
  EllipsoidNormal& out = L.out;
  out.n = L.n;
  out.width = v.w[l];
  out.h_a = v.ha[l];
  out.h_b = v.hb[l];
  const Vec3 pa{v.pa[0][l], v.pa[1][l], v.pa[2][l]}, pb{v.pb[0][l], v.pb[1][l], v.pb[2][l]};
  out.support_a = L.xa + v.iha[l] * pa;
  out.support_b = L.xb - v.ihb[l] * pb;
  out.residual = Vec3{v.r[0][l], v.r[1][l], v.r[2][l]};
  out.converged = true;
}

KOKKOS_INLINE_FUNCTION bool lane_accepted(const WidthEvalGroup& v, int l, double accept2) {
  return v.lambda_lb[l] > 0.0 && v.r2[l] <= accept2 * v.lambda_lb[l] * v.lambda_lb[l];
}

// Lanes [0, count) of `slots`, all constructed, in groups of kWarmGroup
// (the last one padded with copies of its first lane, whose results are
// dropped). `tol`, `accept`: as ellipsoid_common_normal's (accept capped at tol).
KOKKOS_INLINE_FUNCTION void ellipsoid_warm_lanes(EllipsoidWarmLaneSlot* slots, int count, double tol,
                                                 double accept) {
  if (accept > tol) accept = tol;
  const double accept2 = accept * accept;
  for (int g0 = 0; g0 < count; g0 += kWarmGroup) {
    const int live = count - g0 < kWarmGroup ? count - g0 : kWarmGroup;
    WidthInputGroup in;
    for (int l = 0; l < kWarmGroup; ++l) {
      const EllipsoidWarmLane& L = slots[g0 + (l < live ? l : 0)].lane;
      for (int e = 0; e < 9; ++e) {
        in.MA[e][l] = L.MA->m[e / 3][e % 3];
        in.MB[e][l] = L.MB->m[e / 3][e % 3];
      }
      in.kA[l] = L.kA;
      in.kB[l] = L.kB;
      const Vec3 d = L.xb - L.xa;
      in.d[0][l] = d.x;
      in.d[1][l] = d.y;
      in.d[2][l] = d.z;
      in.n[0][l] = L.n.x;
      in.n[1][l] = L.n.y;
      in.n[2][l] = L.n.z;
    }
    // Link 1: the width at the start; accepted, or turned by the chord.
    WidthEvalGroup v;
    width_eval_group(in, v);
    bool any_chord = false;
    for (int l = 0; l < live; ++l) {
      EllipsoidWarmLane& L = slots[g0 + l].lane;
      if (lane_accepted(v, l, accept2)) {
        store_lane(v, l, L);
        L.out.rule = 1;
      } else if (L.has_turn_hessian && carried_chord_turn(L.P, Vec3{v.r[0][l], v.r[1][l], v.r[2][l]}, L.n)) {
        L.out.iterations = 1;
        L.chord = true;
        any_chord = true;
        in.n[0][l] = L.n.x;
        in.n[1][l] = L.n.y;
        in.n[2][l] = L.n.z;
      }
    }
    if (!any_chord) continue;
    // Link 2: the chord turn's end, accepted by rule 1 only (rule 4).
    width_eval_group(in, v);
    for (int l = 0; l < live; ++l) {
      EllipsoidWarmLane& L = slots[g0 + l].lane;
      if (L.chord && lane_accepted(v, l, accept2)) {
        store_lane(v, l, L);
        L.out.rule = 4;
      }
    }
  }
}

}  // namespace sqdem::contact::detail
