// Batch driver of the narrow phase (see narrow_phase.hpp).
#include <sqdem/contact/narrow_phase.hpp>

#include <stdexcept>

namespace sqdem::contact {
namespace {

// Reduction functor: evaluates one pair and folds its result into the
// counters (a struct-valued reduction needs init/join).
struct NarrowPhaseKernel {
  using value_type = ContactCounters;
  Kokkos::View<const CandidatePair*> pairs;
  NarrowPhaseParticles p;
  PeriodicBox box;
  Kokkos::View<PairState*> states;
  Kokkos::View<ContactGeometry*> results;
  NewtonOptions options;

  KOKKOS_INLINE_FUNCTION void operator()(const int k, ContactCounters& c) const {
    const int i = pairs(k).i, j = pairs(k).j;
    const int si = p.shape_id(i), sj = p.shape_id(j);
    PosedShape A, B;
    A.shape = p.shapes(si);
    A.x = p.position(i);
    A.R = rotation_matrix(p.orientation(i));
    A.bounding_radius = p.bounding_radius(si);
    B.shape = p.shapes(sj);
    // Nearest periodic image of B relative to A.
    B.x = A.x + CellListBroadPhase::minimum_image(p.position(j) - A.x, box.length, box.periodic);
    B.R = rotation_matrix(p.orientation(j));
    B.bounding_radius = p.bounding_radius(sj);
    PairState s = states(k);
    ContactGeometry g = superquadric_contact(A, B, s, options);
    states(k) = s;
    results(k) = g;
    c.add(g);
  }
  KOKKOS_INLINE_FUNCTION void init(ContactCounters& c) const { c = ContactCounters{}; }
  KOKKOS_INLINE_FUNCTION void join(volatile ContactCounters& dst, const volatile ContactCounters& src) const {
    dst.pairs += src.pairs;
    dst.obb_rejects += src.obb_rejects;
    dst.newton_solves += src.newton_solves;
    dst.iterations += src.iterations;
    dst.warm_starts += src.warm_starts;
    dst.fallbacks += src.fallbacks;
    dst.failures += src.failures;
    dst.contacts += src.contacts;
    dst.warm_polish += src.warm_polish;
    dst.warm_misses += src.warm_misses;
    dst.separation_certificates += src.separation_certificates;
  }
};

}  // namespace

ContactCounters run_narrow_phase(const Kokkos::View<const CandidatePair*>& pairs, int num_pairs,
                                 const NarrowPhaseParticles& particles, const PeriodicBox& box,
                                 const Kokkos::View<PairState*>& states,
                                 const Kokkos::View<ContactGeometry*>& results,
                                 const NewtonOptions& options) {
  if (num_pairs < 0 || static_cast<int>(pairs.extent(0)) < num_pairs ||
      static_cast<int>(states.extent(0)) < num_pairs || static_cast<int>(results.extent(0)) < num_pairs)
    throw std::invalid_argument("run_narrow_phase: pair, state and result views must hold num_pairs entries");
  ContactCounters counters;
  Kokkos::parallel_reduce("sqdem::contact::narrow_phase", num_pairs,
                          NarrowPhaseKernel{pairs, particles, box, states, results, options}, counters);
  return counters;
}

}  // namespace sqdem::contact
