#pragma once
// Batch narrow phase: one Kokkos::parallel_for over the candidate pairs of
// the broad phase, writing each pair's ContactGeometry and updating its
// PairState, and a reduction of the ContactCounters.
//
// Pair state is indexed like the candidate list. When the broad phase
// rebuilds, the caller (contact history keyed by global id pairs) must carry
// the states over to the new indices or reset them (state.valid = false
// only costs a cold start). Separated pairs with state.has_separation are
// worth carrying too: their certificate skips the solve (~50 ns instead of
// ~1 us for AR-2 ellipsoids).
#include <sqdem/contact/broad_phase.hpp>
#include <sqdem/contact/superquadric_contact.hpp>

#include <Kokkos_Core.hpp>

namespace sqdem::contact {

struct NarrowPhaseParticles {
  Kokkos::View<const Vec3*> position;
  Kokkos::View<const Quat*> orientation;  // body -> world, scalar first
  Kokkos::View<const int*> shape_id;      // index into shapes
  Kokkos::View<const geometry::SuperQuadric*> shapes;
  Kokkos::View<const double*> bounding_radius;  // per shape: geometry::bounding_radius
};

// Per-particle products of the orientation that every pair of a particle
// would otherwise rebuild: the rotation matrix and, for ellipsoids and
// spheres, M = R diag(a^2, b^2, c^2) R^T of the closed-form ellipsoid
// kernels. Filled once per call in one pass over the particles; keep one
// per caller so its views are reused (grown when the particle count grows).
//
// Carried gaps (carry_gaps): the pass also bounds how far any point of
// each particle has moved since the workspace began tracking, travel_i =
// sum over calls of |x - x_prev| + |R - R_prev|_F r_bound (raw positions, so
// a periodic wrap counts as a jump of a box length). A separated pair of
// closed-form shapes (ellipsoids, spheres) whose certificate showed a gap g
// along a fixed world direction then stays apart while the two bodies'
// travel since adds up to less than g: the pair stores the budget
// travel_i + travel_j + g (PairState::gap_budget) and is decided by two
// loads until the budget is spent, with no rotation or support function.
// Travel is keyed by particle index and budgets by the workspace's frame:
// every budget of the states view is cleared when the workspace starts
// tracking, when the particle count changes, and when the states view
// changes (a rebuild's new pair list); a caller that renumbers particles
// without either must call forget_motion(). The contact results are
// unchanged bit for bit (such a pair's later contacts are cold solves,
// whatever it was decided by while apart); only which counter it lands in.
//
// Off by default: the travel is not in a checkpoint, so a restarted run
// forgets every budget and evaluates certificates where the uninterrupted
// run skipped them; its contacts stay the same, but its pair history (the
// budgets, and a state a failed certificate would have changed) need not,
// and restarts are promised bit for bit (tests/regression/restart). Turning
// it on needs the caller to checkpoint last_position and travel (rotation
// is recomputed from the orientations) and restore tracked/last_states:
// DemSolver does (history(), restore_gap_travel()) and turns it on.
struct NarrowPhaseWorkspace {
  Kokkos::View<Mat3*> rotation;
  Kokkos::View<Mat3*> moment;  // entries of super-quadric particles are not written
  bool carry_gaps = false;
  Kokkos::View<Vec3*> last_position;  // raw positions of the last call
  Kokkos::View<double*> travel;       // per particle, see above
  std::size_t tracked = 0;            // particles tracked (0: not tracking yet)
  const void* last_states = nullptr;  // states view of the last call
  void forget_motion() { tracked = 0; }
};

// Runs the narrow phase for pairs [0, num_pairs) of `pairs`; results and
// states must hold at least num_pairs entries. Returns the counters of this
// call (add them to the run's total). Pairs flagged kUnresolved are counted
// in `failures`; the caller turns a non-zero count into an error with the
// pair's ids. Same results, bit for bit, as superquadric_contact() on each
// pair: pairs beyond their bounding spheres are decided before any rotation
// is looked at, the others read the workspace's per-particle matrices, and
// the warm ellipsoid contacts of each block of 16 pairs are solved side by
// side (ellipsoid_warm_lanes.hpp: the same operations per pair, their
// dependency chains overlapped; a pair those links leave undecided takes
// the one-pair path from the start).
// A pair out of contact (found apart without a solve, or by one) gets only
// in_contact = false, status and iterations written: its other result
// fields keep whatever they held (read none of them for a pair out of
// contact). Results are written in place (superquadric_contact_into()).
ContactCounters run_narrow_phase(const Kokkos::View<const CandidatePair*>& pairs, int num_pairs,
                                 const NarrowPhaseParticles& particles, const PeriodicBox& box,
                                 const Kokkos::View<PairState*>& states,
                                 const Kokkos::View<ContactGeometry*>& results, const NewtonOptions& options,
                                 NarrowPhaseWorkspace& workspace);

// As above with a workspace of its own (allocated per call).
ContactCounters run_narrow_phase(const Kokkos::View<const CandidatePair*>& pairs, int num_pairs,
                                 const NarrowPhaseParticles& particles, const PeriodicBox& box,
                                 const Kokkos::View<PairState*>& states,
                                 const Kokkos::View<ContactGeometry*>& results,
                                 const NewtonOptions& options = {});

}  // namespace sqdem::contact
