#pragma once
// Broad phase of the contact detection (paper sec. 2.2.1, DESIGN.md step 1):
// a cell list on bounding spheres producing the candidate pairs (i < j) whose
// bounding spheres, grown by a skin, overlap. The list stays valid until some
// particle has moved more than skin/2 since the build (then two particles can
// have closed the skin between them), which needs_rebuild() reports.
#include <sqdem/math/vec3.hpp>

#include <Kokkos_Core.hpp>
#include <array>

namespace sqdem::contact {

struct CandidatePair {
  int i = 0, j = 0;  // particle indices, i < j
};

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

  // Candidate pairs of the last build, entries [0, num_pairs()).
  PairView pairs() const { return pairs_; }
  int num_pairs() const { return num_pairs_; }
  int builds() const { return builds_; }
  std::array<int, 3> cells_per_direction() const { return ncell_; }

  // Separation vector x_j - x_i under the minimum-image convention,
  // d - L round(d / L). Within half a box round() is 0 and d - L * 0 == d
  // exactly, so the division and the libm call (not inlined) are skipped for
  // |d| < 0.4999 L, where d / L < 0.5 for certain: the same bits, at a
  // comparison instead of ~2 divisions per pair (most pairs are close).
  KOKKOS_INLINE_FUNCTION static Vec3 minimum_image(Vec3 d, const Vec3& length,
                                                   const Kokkos::Array<bool, 3>& periodic) {
    for (int k = 0; k < 3; ++k)
      if (periodic[k] && !(std::fabs(d[k]) < 0.4999 * length[k])) {
        const double r = d[k] / length[k];
        if (!(r < 0.5 && r > -0.5)) d[k] -= length[k] * std::round(r);
      }
    return d;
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
  Kokkos::View<Vec3*> reference_positions_;  // positions at the last build
  PairView pairs_;
  Kokkos::View<int*> scratch_;         // per particle, its first candidates found by the counting pass
  Kokkos::View<Vec3*> cell_position_;  // centres in cell order (reused between builds)
  Kokkos::View<double*> cell_radius_;  // radii in cell order
  int num_pairs_ = 0;
  int builds_ = 0;
};

}  // namespace sqdem::contact
