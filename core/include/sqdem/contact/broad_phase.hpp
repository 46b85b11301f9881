#pragma once
// Broad phase of the contact detection (paper sec. 2.2.1, DESIGN.md step 1):
// a cell list on bounding spheres producing the candidate pairs (i < j) whose
// bounding spheres, grown by a skin, overlap. The list stays valid until some
// particle has moved more than skin/2 since the build (then two particles can
// have closed the skin between them), which needs_rebuild() reports.
//
// Non-spherical shapes: a caller may drop candidates whose shapes are
// provably more than a skin apart (candidate_filter.hpp) and then asks the
// rotation-aware needs_rebuild(), which also counts how far a rotation since
// the build has moved each particle's surface.
#include <sqdem/plugin/candidate_pair.hpp>
#include <sqdem/plugin/periodic_box.hpp>
#include <sqdem/plugin/vec3.hpp>

#include <Kokkos_Core.hpp>
#include <array>

namespace sqdem::contact {

struct BroadPhaseOptions {
  double skin = 0.0;  // [m], >= 0
  std::array<bool, 3> periodic{false, false, false};
  Vec3 lo, hi;  // periodic box (only periodic directions are read)
};

class CellListBroadPhase {
 public:
  using PositionView = Kokkos::View<const Vec3*>;
  using RadiusView = Kokkos::View<const double*>;
  using PairView = Kokkos::View<CandidatePair*>;
  using OrientationView = Kokkos::View<const Quat*>;

  // Throws std::invalid_argument for a negative skin or a periodic box that is
  // not longer than twice the pair cutoff in a periodic direction (minimum
  // image would miss the second image).
  explicit CellListBroadPhase(const BroadPhaseOptions& options);

  // Bins the bounding spheres (centre positions(i), radius radii(i)) into cells
  // of size >= largest bounding diameter + skin and fills the candidate list.
  void build(const PositionView& positions, const RadiusView& radii);

  // Host query: has any particle moved more than skin/2 since the last build
  // (minimum image in periodic directions)? True before the first build.
  bool needs_rebuild(const PositionView& positions) const;

  // As above, for a list whose candidates were filtered by shape: has any
  // surface point moved more than skin/2 since the build? With R = R0 R_r
  // (R_r the rotation since the build, angle theta about the body-frame
  // axis u, v = sin(theta/2) u the vector part of q0^* q), a point at body
  // offset b moves by at most |dx| + |(R_r - I) b| = |dx| + 2 |b x v|.
  // turn_extent(i) holds the semi-axes of a centred, body-aligned ellipsoid
  // that contains particle i (its own semi-axes for an ellipsoid, the
  // bounding radius thrice for other shapes, zero for a sphere, which a
  // rotation does not move); max |b x v| over it is bounded by
  // max_surface_turn(). Needs record_orientations() after the build; true
  // if it is missing.
  using ExtentView = Kokkos::View<const Vec3*>;
  bool needs_rebuild(const PositionView& positions, const OrientationView& orientations,
                     const ExtentView& turn_extent) const;

  // The bound |dx| + 2 max|b x v| of how far a surface point moved, from
  // the centre's displacement dx and the orientations then (q0) and now.
  // v = sin(theta/2) u is the vector part of q0^* q, exact for small angles
  // (no 1 - cos cancellation); the sign of q does not matter.
  KOKKOS_INLINE_FUNCTION static double surface_move(const Vec3& dx, const Quat& q0, const Quat& q,
                                                    const Vec3& turn_extent) {
    const Quat rel = conjugate(q0) * q;
    return std::sqrt(norm2(dx)) + 2.0 * max_surface_turn(turn_extent, Vec3{rel.x, rel.y, rel.z});
  }

  // Upper bound of max |b x v| over the ellipsoid of semi-axes e: the
  // square root of the largest eigenvalue of |v|^2 E^2 - (E v)(E v)^T,
  // E = diag(e), bounded by Gershgorin's row sums and by max(e) |v|. Exact
  // for spin about a principal axis (a spheroid rolling about its axis
  // moves its surface by its short semi-axis, not its long one).
  KOKKOS_INLINE_FUNCTION static double max_surface_turn(const Vec3& e, const Vec3& v) {
    const double v2 = norm2(v);
    const double ax = e.x * std::fabs(v.x), ay = e.y * std::fabs(v.y), az = e.z * std::fabs(v.z);
    const double rx = e.x * e.x * (v2 - v.x * v.x) + ax * (ay + az);
    const double ry = e.y * e.y * (v2 - v.y * v.y) + ay * (ax + az);
    const double rz = e.z * e.z * (v2 - v.z * v.z) + az * (ax + ay);
    double row = rx > ry ? rx : ry;
    row = row > rz ? row : rz;
    const double emax = e.x > e.y ? (e.x > e.z ? e.x : e.z) : (e.y > e.z ? e.y : e.z);
    const double sphere = emax * emax * v2;
    return std::sqrt(row < sphere ? row : sphere);
  }
  // The orientations the current list holds for (after build() and any
  // retain(); on a restart, those of the checkpoint).
  void record_orientations(const OrientationView& orientations);
  Kokkos::View<const Quat*> reference_orientations() const { return reference_orientations_; }

  // Keeps the candidates p with keep(p) != 0, in their order (p < num_pairs()).
  void retain(const Kokkos::View<const int*>& keep);

  // When needs_rebuild() is true because a few particles moved far (a
  // stream falling out of a hopper, say), the list need not be rebuilt:
  // the pairs in the list are evaluated every step whatever their distance,
  // so only unlisted pairs depend on the criterion. Each mover i is searched
  // against all particles it is not listed with; those whose bounding
  // sphere comes within r_i + r_j + 3 skin/2 are appended to the list (at
  // the end, as (min, max)), and i's reference position (and orientation)
  // is reset to where it is now. That is safe: every other particle is
  // within skin/2 of its reference, so within skin of where it is now, and
  // the mover stays within skin/2 of its new reference, which leaves every
  // unlisted pair apart. Returns the movers reset and the pairs appended
  // (the caller extends its per-pair arrays with fresh entries), or
  // movers = -1 when the list must be rebuilt: a mover whose centre is
  // below `floor_z` (the caller deletes those at rebuilds), more than
  // `max_reset` movers or `max_added` new pairs, or resets that since the
  // last build would have cost more than a rebuild (each mover costs a
  // pass over all particles). The movement measure is needs_rebuild()'s
  // (orientations and turn_extent empty: translation only). `radii` are
  // the build's.
  struct MoverReset {
    int movers = -1;  // < 0: rebuild
    int added = 0;    // pairs appended at [num_pairs() - added, num_pairs())
  };
  MoverReset reset_clear_movers(const PositionView& positions, const RadiusView& radii,
                                const OrientationView& orientations, const ExtentView& turn_extent,
                                double floor_z, int max_reset, int max_added);
  // Work spent by reset_clear_movers() since the last build (it declines
  // once a rebuild would be cheaper); a restart restores it for the same bits.
  long reset_work() const { return reset_work_; }
  void restore_reset_work(long work) { reset_work_ = work; }

  // Candidate pairs of the last build, entries [0, num_pairs()).
  PairView pairs() const { return pairs_; }
  int num_pairs() const { return num_pairs_; }
  int builds() const { return builds_; }
  std::array<int, 3> cells_per_direction() const { return ncell_; }

  // Separation vector x_j - x_i under the minimum-image convention
  // (contact::minimum_image, plugin/periodic_box.hpp).
  KOKKOS_INLINE_FUNCTION static Vec3 minimum_image(Vec3 d, const Vec3& length,
                                                   const Kokkos::Array<bool, 3>& periodic) {
    return contact::minimum_image(d, length, periodic);
  }
  Vec3 box_length() const { return length_; }
  // Positions at the last build (what needs_rebuild() compares against).
  Kokkos::View<const Vec3*> reference_positions() const { return reference_positions_; }
  // Restores a list built earlier (restart from a checkpoint): the pairs in
  // their original order and the positions they were built at, so that the
  // next needs_rebuild() and every later step match an uninterrupted run.
  void restore(const Kokkos::View<const Vec3*>& reference_positions,
               const Kokkos::View<const CandidatePair*>& pairs, int num_pairs);
  const BroadPhaseOptions& options() const { return options_; }

 private:
  BroadPhaseOptions options_;
  Vec3 length_;
  std::array<int, 3> ncell_{1, 1, 1};
  Kokkos::View<Vec3*> reference_positions_;     // positions at the last build
  Kokkos::View<Quat*> reference_orientations_;  // orientations at the last build (if recorded)
  PairView spare_pairs_;                        // retain()'s output buffer, swapped with pairs_
  // Host adjacency of the list (CSR, both directions), built on the first
  // reset_clear_movers() after a build, retain() or restore().
  std::vector<int> adjacency_start_, adjacency_;
  bool adjacency_valid_ = false;
  long reset_work_ = 0;
  void build_adjacency(std::size_t n);
  PairView pairs_;
  Kokkos::View<int*> scratch_;         // per particle, its first candidates found by the counting pass
  int scratch_capacity_ = 24;          // candidates per particle the scratch rows hold
  Kokkos::View<Vec3*> cell_position_;  // centres in cell order (reused between builds)
  Kokkos::View<double*> cell_radius_;  // radii in cell order
  int num_pairs_ = 0;
  int builds_ = 0;
};

}  // namespace sqdem::contact
