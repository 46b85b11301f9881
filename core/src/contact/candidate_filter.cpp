// Shape-aware trim of the candidate list (see candidate_filter.hpp).
#include <sqdem/contact/candidate_filter.hpp>
#include <sqdem/contact/obb.hpp>

#include <stdexcept>

namespace sqdem::contact {
namespace {

KOKKOS_INLINE_FUNCTION double min_component(const Vec3& v) {
  return v.x < v.y ? (v.x < v.z ? v.x : v.z) : (v.y < v.z ? v.y : v.z);
}

}  // namespace

CandidateFilterCounts drop_separated_candidates(CellListBroadPhase& broad,
                                                const NarrowPhaseParticles& particles, const PeriodicBox& box,
                                                const Kokkos::View<const int*>& may_drop, double margin) {
  if (!(margin >= 0.0)) throw std::invalid_argument("candidate filter: the margin must be >= 0");
  if (may_drop.extent(0) != particles.position.extent(0))
    throw std::invalid_argument("candidate filter: may_drop needs a flag per particle");
  CandidateFilterCounts counts;
  counts.examined = broad.num_pairs();
  if (counts.examined == 0) return counts;
  const std::size_t n = particles.position.extent(0);
  // One rotation matrix per particle rather than two per pair.
  Kokkos::View<Mat3*> rotation(
      Kokkos::view_alloc(Kokkos::WithoutInitializing, "sqdem::contact::filter_rotation"), n);
  const auto orientation = particles.orientation;
  Kokkos::parallel_for(
      "sqdem::contact::filter_rotations", n,
      KOKKOS_LAMBDA(const int i) { rotation(i) = rotation_matrix(orientation(i)); });
  Kokkos::View<int*> keep(Kokkos::view_alloc(Kokkos::WithoutInitializing, "sqdem::contact::filter_keep"),
                          static_cast<std::size_t>(counts.examined));
  const auto pairs = broad.pairs();
  const auto position = particles.position;
  const auto shape_id = particles.shape_id;
  const auto shapes = particles.shapes;
  const Vec3 grow{margin, margin, margin};
  int dropped = 0;
  Kokkos::parallel_reduce(
      "sqdem::contact::filter_candidates", counts.examined,
      KOKKOS_LAMBDA(const int p, int& drops) {
        const int i = pairs(p).i, j = pairs(p).j;
        const geometry::SuperQuadric& qa = shapes(shape_id(i));
        const geometry::SuperQuadric& qb = shapes(shape_id(j));
        if (!may_drop(i) || !may_drop(j) ||
            (qa.kind() == geometry::ShapeKind::Sphere && qb.kind() == geometry::ShapeKind::Sphere)) {
          keep(p) = 1;
          return;
        }
        const Vec3 d = CellListBroadPhase::minimum_image(position(j) - position(i), box.length, box.periodic);
        const Vec3 ea = geometry::obb_half_extents(qa) + grow, eb = geometry::obb_half_extents(qb) + grow;
        // The balls inscribed in the grown boxes overlap: so do the boxes
        // (most pairs of a dense packing end here, without the 15 axes).
        const double inner = min_component(ea) + min_component(eb);
        if (norm2(d) < inner * inner) {
          keep(p) = 1;
          return;
        }
        const Vec3 xa = position(i);
        const Obb oa{xa, rotation(i), ea};
        const Obb ob{xa + d, rotation(j), eb};
        const bool apart = obb_separating_axis(oa, ob) >= 0;
        keep(p) = apart ? 0 : 1;
        if (apart) ++drops;
      },
      dropped);
  counts.dropped = dropped;
  if (dropped > 0) broad.retain(keep);
  return counts;
}

}  // namespace sqdem::contact
