#pragma once
// Result and bookkeeping types of the narrow phase (paper sec. 2.2.1).
//
// Overlap definition (used by every path, so A-B and B-A agree):
//   delta = h_A(n) + h_B(-n) - n . (x_B - x_A)
// with h the support function about each centroid and n the unit contact
// normal pointing from A to B. delta is the width of the intersection of A
// and B measured along n; for the sphere, plane and ellipsoid paths n is the
// common normal of the two surfaces and delta the penetration depth along it.
// Swapping A and B flips n and leaves delta unchanged.
#include "sqdem/plugin/vec3.hpp"

namespace sqdem::contact {

// Bit flags describing how a pair was resolved. A pair with kUnresolved set
// has in_contact == false AND must be reported by the caller: no method
// produced a trustworthy answer, so it is neither a contact nor a miss.
enum ContactStatus : unsigned {
  kConverged = 0u,
  kWarmStarted = 1u << 0,            // Newton started from the stored pair state
  kRejectedByObb = 1u << 1,          // separating axis found, no Newton run
  kFallbackCold = 1u << 2,           // warm start failed, restarted cold
  kFallbackMorph = 1u << 3,          // continuation from volume-equivalent spheres
  kFallbackRobust = 1u << 4,         // slow damped method
  kUnresolved = 1u << 5,             // nothing converged: flag, never a silent miss
  kWarmPolish = 1u << 6,             // resolved from the stored normal alone (no midway solve)
  kWarmMiss = 1u << 7,               // the warm polish could not decide; the full method ran
  kSeparationCertificate = 1u << 8,  // separated along the stored direction: no solve run
  kCarriedChord = 1u << 9,           // ellipsoid: accepted after one chord turn with the carried Hessian
  kCarriedGap = 1u << 10,            // with kSeparationCertificate or kRejectedByObb: by their carried gap
};

struct ContactGeometry {
  // First, together: all the batch narrow phase writes for a pair it finds
  // apart without a solve (one cache line instead of the whole record).
  bool in_contact = false;
  unsigned status = kConverged;
  int iterations = 0;     // Newton iterations spent, all attempts
  double overlap = 0.0;   // delta >= 0 [m] (definition above)
  Vec3 normal;            // unit, from A to B
  Vec3 point;             // world contact point
  Vec3 lever_a, lever_b;  // point - x_A, point - x_B
};

// Inverse sphere Hessian of an ellipsoid pair's last full Newton turn, as
// the world matrix P = T S^-1 T^T (T the tangent basis, S the sphere Hessian
// of ellipsoid_width.hpp), symmetric: the next call's first turn is the chord
// turn y = -P r, without tangent frame or curvature. Floats: it only
// proposes a turn, accepted by a rigorous rule alone (ellipsoid_common_normal).
struct TurnHessian {
  float xx = 0.0f, yy = 0.0f, zz = 0.0f, xy = 0.0f, xz = 0.0f, yz = 0.0f;
  KOKKOS_INLINE_FUNCTION Vec3 times(const Vec3& r) const {
    const double a = static_cast<double>(xx), b = static_cast<double>(yy), c = static_cast<double>(zz);
    const double d = static_cast<double>(xy), e = static_cast<double>(xz), f = static_cast<double>(yz);
    return {a * r.x + d * r.y + e * r.z, d * r.x + b * r.y + f * r.z, e * r.x + f * r.y + c * r.z};
  }
};

// Per-pair state the caller keeps between steps (contact history keyed by
// the pair): the last midway point (in both body frames, so it moves with
// the bodies) and multiplier for the warm start, the last contact normal,
// the OBB axis that separated the pair last time, and either a separating
// direction found by the last solve that proved separation or, for an
// ellipsoid pair in contact, the last turn's inverse Hessian, and the
// batch narrow phase's carried gap. 144 bytes (was 168: the pairs are
// streamed twice per step); the flags first, as the pairs decided without a
// solve read only them, the carried words and the gap budget.
struct PairState {
  signed char separating_axis = -1;  // 0..14, -1 = none cached
  bool valid = false;                // midway/lambda/normal hold a converged solve
  bool has_separation = false;       // carried[] holds a separating direction
  bool has_turn_hessian = false;     // carried[] holds a TurnHessian (never with has_separation)
  // The separation certificate's direction in A's (0-2) and B's (3-5) body
  // frames, carried by the rotations like the normal and re-checked exactly
  // on the next call (superquadric_contact.hpp), or a TurnHessian. Floats:
  // either only proposes what the double-precision check then proves. The
  // two are never live together (a pair is either in contact or separated).
  float carried[6] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  // Carried gap of an ellipsoid pair (run_narrow_phase, narrow_phase.cpp):
  // apart while travel_i + travel_j < gap_budget (the workspace's per-
  // particle motion bounds). < 0: none.
  double gap_budget = -1.0;
  double lambda = 1.0;  // multiplier of the last solve (> 0)
  Vec3 normal_in_a;     // last contact normal in A's and B's body frames:
  Vec3 normal_in_b;     // the start of the next normal polish
  Vec3 midway_in_a;     // last midway point in A's body frame ...
  Vec3 midway_in_b;     // ... and in B's: both follow their body's rigid motion

  KOKKOS_INLINE_FUNCTION Vec3 separation_in_a() const {
    return {static_cast<double>(carried[0]), static_cast<double>(carried[1]),
            static_cast<double>(carried[2])};
  }
  KOKKOS_INLINE_FUNCTION Vec3 separation_in_b() const {
    return {static_cast<double>(carried[3]), static_cast<double>(carried[4]),
            static_cast<double>(carried[5])};
  }
  KOKKOS_INLINE_FUNCTION void set_separation(const Vec3& in_a, const Vec3& in_b) {
    carried[0] = static_cast<float>(in_a.x);
    carried[1] = static_cast<float>(in_a.y);
    carried[2] = static_cast<float>(in_a.z);
    carried[3] = static_cast<float>(in_b.x);
    carried[4] = static_cast<float>(in_b.y);
    carried[5] = static_cast<float>(in_b.z);
    has_separation = true;
    has_turn_hessian = false;
  }
  KOKKOS_INLINE_FUNCTION TurnHessian turn_hessian() const {
    TurnHessian P;
    P.xx = carried[0];
    P.yy = carried[1];
    P.zz = carried[2];
    P.xy = carried[3];
    P.xz = carried[4];
    P.yz = carried[5];
    return P;
  }
  KOKKOS_INLINE_FUNCTION void set_turn_hessian(const TurnHessian& P) {
    carried[0] = P.xx;
    carried[1] = P.yy;
    carried[2] = P.zz;
    carried[3] = P.xy;
    carried[4] = P.xz;
    carried[5] = P.yz;
    has_turn_hessian = true;
    has_separation = false;
  }
};

// Counters a run reports at its end (summary.json "contact" block).
struct ContactCounters {
  long pairs = 0;          // narrow-phase calls
  long obb_rejects = 0;    // pairs the separating-axis test discarded
  long newton_solves = 0;  // pairs that reached Newton
  long iterations = 0;     // Newton iterations, all attempts
  long warm_starts = 0;
  long fallbacks = 0;    // solves that needed any fallback
  long failures = 0;     // unresolved pairs (status kUnresolved)
  long contacts = 0;     // pairs with in_contact
  long warm_polish = 0;  // pairs resolved by the warm polish alone
  long warm_misses = 0;  // warm polish tried, full method needed (not a fallback: no accuracy lost)
  long separation_certificates = 0;  // pairs proved separated by the stored direction (no OBB, no Newton)
  long carried_chords = 0;           // ellipsoid contacts accepted after the carried-Hessian chord turn alone
  long carried_gaps = 0;             // of separation_certificates and obb_rejects: by the carried gap alone

  KOKKOS_INLINE_FUNCTION void add(const ContactGeometry& g) {
    ++pairs;
    if (g.status & kRejectedByObb) {
      ++obb_rejects;
    } else if (g.status & kSeparationCertificate) {
      ++separation_certificates;
    } else {
      ++newton_solves;
    }
    iterations += g.iterations;
    if (g.status & kWarmStarted) ++warm_starts;
    if (g.status & (kFallbackCold | kFallbackMorph | kFallbackRobust)) ++fallbacks;
    if (g.status & kUnresolved) ++failures;
    if (g.in_contact) ++contacts;
    if (g.status & kWarmPolish) ++warm_polish;
    if (g.status & kWarmMiss) ++warm_misses;
    if (g.status & kCarriedChord) ++carried_chords;
    if (g.status & kCarriedGap) ++carried_gaps;
  }
  KOKKOS_INLINE_FUNCTION ContactCounters& operator+=(const ContactCounters& o) {
    pairs += o.pairs;
    obb_rejects += o.obb_rejects;
    newton_solves += o.newton_solves;
    iterations += o.iterations;
    warm_starts += o.warm_starts;
    fallbacks += o.fallbacks;
    failures += o.failures;
    contacts += o.contacts;
    warm_polish += o.warm_polish;
    warm_misses += o.warm_misses;
    separation_certificates += o.separation_certificates;
    carried_chords += o.carried_chords;
    carried_gaps += o.carried_gaps;
    return *this;
  }
};

// Fill point and levers from the two surface points along the normal: the
// contact point is the middle of the overlap region along n.
KOKKOS_INLINE_FUNCTION void set_contact_point(ContactGeometry& g, const Vec3& point, const Vec3& xa,
                                              const Vec3& xb) {
  g.point = point;
  g.lever_a = point - xa;
  g.lever_b = point - xb;
}

}  // namespace sqdem::contact
