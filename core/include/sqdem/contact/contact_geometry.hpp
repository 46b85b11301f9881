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
#include <sqdem/math/vec3.hpp>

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

// Per-pair state the caller keeps between steps (contact history keyed by
// the pair): the last midway point (in both body frames, so it moves with the bodies) and multiplier for the
// warm start, the OBB axis that separated the pair last time, and a
// separating direction found by the last solve that proved separation.
struct PairState {
  Vec3 midway_in_a;          // last midway point in A's body frame ...
  Vec3 midway_in_b;          // ... and in B's: both follow their body's rigid motion
  Vec3 normal_in_a;          // last contact normal in A's and B's body frames:
  Vec3 normal_in_b;          // the start of the next normal polish
  double lambda = 1.0;       // multiplier of the last solve (> 0)
  int separating_axis = -1;  // 0..14, -1 = none cached
  bool valid = false;        // midway/lambda hold a converged solve
  // Separation certificate: a direction (in both body frames, carried by the
  // rotations like the normal) along which the last solve found a gap.
  // Re-checked exactly on the next call (superquadric_contact.hpp).
  Vec3 separation_in_a;
  Vec3 separation_in_b;
  bool has_separation = false;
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
