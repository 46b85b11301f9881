// Batch driver of the narrow phase (see narrow_phase.hpp).
#include <sqdem/contact/narrow_phase.hpp>

#include <stdexcept>

namespace sqdem::contact {
namespace {

// A hint to start loading memory that is read a few pairs later (host
// compilers; a no-op on device builds). Never faults, whatever the address.
KOKKOS_INLINE_FUNCTION void prefetch(const void* address) {
#if defined(__GNUC__) && !defined(__CUDA_ARCH__) && !defined(__HIP_DEVICE_COMPILE__)
  __builtin_prefetch(address);
#else
  (void)address;
#endif
}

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
  // `options` without the separation certificate and the OBB test, which
  // this kernel has already run when it calls superquadric_contact().
  NewtonOptions solve_options;
  Kokkos::View<const Mat3*> rotation, moment;  // per particle (NarrowPhaseWorkspace)
  int num_pairs = 0;
  static constexpr int kAhead = 4;  // pairs take ~50-200 ns each: enough to cover a miss

  KOKKOS_INLINE_FUNCTION void operator()(const int k, ContactCounters& c) const {
    // Partner j is a random access (particles are stored in insertion
    // order): start loading the data of the pair kAhead places on now, so
    // that its misses overlap this pair's solve instead of stalling it.
    if (k + kAhead < num_pairs) {
      const CandidatePair next = pairs(k + kAhead);
      prefetch_particle(next.i);
      prefetch_particle(next.j);
      // The state's leading fields (flags, carried words, gap budget): every
      // pair reads them, most pairs nothing else of it.
      prefetch(&states(k + kAhead));
    }
    const int i = pairs(k).i, j = pairs(k).j;
    const int si = p.shape_id(i), sj = p.shape_id(j);
    const Vec3 xa = p.position(i);
    // Nearest periodic image of B relative to A.
    const Vec3 xb = xa + CellListBroadPhase::minimum_image(p.position(j) - xa, box.length, box.periodic);
    const double ra = p.bounding_radius(si), rb = p.bounding_radius(sj);
    // superquadric_contact()'s first test, before any shape or rotation is
    // loaded: most skin-list candidates end here.
    const double reach = ra + rb;
    if (norm2(xb - xa) >= reach * reach) {
      // Written only when it changes (a pair that just left its bounding
      // spheres): most of these candidates stay apart for many steps, and
      // a store would dirty the state's cache line every step.
      PairState& state = states(k);
      if (state.valid) state.valid = false;
      decided(k, kConverged, c);
      return;
    }
    PosedShape A, B;
    A.shape = p.shapes(si);
    A.x = xa;
    A.R = rotation(i);
    A.bounding_radius = ra;
    if (A.shape.kind() != geometry::ShapeKind::SuperQuadric) A.moment = &moment(i);
    B.shape = p.shapes(sj);
    B.x = xb;
    B.R = rotation(j);
    B.bounding_radius = rb;
    if (B.shape.kind() != geometry::ShapeKind::SuperQuadric) B.moment = &moment(j);
    // The state is updated in place: most pairs read a few of its fields and write fewer.
    PairState& state = states(k);
    // superquadric_contact()'s quick decisions, in its order (spheres take
    // their short path first), here so that a decided pair writes only its
    // result instead of returning a whole ContactGeometry through the call.
    const bool sphere_pair = options.sphere_short_path && A.shape.kind() == geometry::ShapeKind::Sphere &&
                             B.shape.kind() == geometry::ShapeKind::Sphere;
    if (!sphere_pair && !state.valid) {
      if (options.use_separation_certificate && state.has_separation) {
        if (detail::separation_certified(A, B, state)) {
          decided(k, kSeparationCertificate, c);
          return;
        }
        state.has_separation = false;  // the full method finds a new one if still apart
      }
      if (options.use_obb) {
        const Obb oa{A.x, A.R, geometry::obb_half_extents(A.shape)};
        const Obb ob{B.x, B.R, geometry::obb_half_extents(B.shape)};
        const int axis = obb_separating_axis(oa, ob, state.separating_axis);
        if (axis >= 0) {
          state.separating_axis = axis;
          decided(k, kRejectedByObb, c);
          return;
        }
      }
    }
    ContactGeometry& g = results(k);  // written in place, not returned and copied
    superquadric_contact_into(A, B, state, solve_options, g);
    c.add(g);
  }

  KOKKOS_INLINE_FUNCTION void prefetch_particle(const int q) const {
    prefetch(&p.position(q));
    prefetch(&rotation(q));
    prefetch(&moment(q));
    prefetch(reinterpret_cast<const char*>(&moment(q)) + sizeof(Mat3) - 1);  // its last cache line
  }

  // A pair found apart without a solve: only the leading fields of its
  // result are written (narrow_phase.hpp); counted as superquadric_contact()'s would be.
  // Stored only when they change: a pair decided the same way as last step
  // (most of them) leaves its result's cache line clean.
  KOKKOS_INLINE_FUNCTION void decided(const int k, const unsigned status, ContactCounters& c) const {
    ContactGeometry& g = results(k);
    if (g.in_contact || g.status != status || g.iterations != 0) {
      g.in_contact = false;
      g.status = status;
      g.iterations = 0;
    }
    ContactGeometry none{};
    none.status = status;
    c.add(none);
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
    dst.carried_chords += src.carried_chords;
  }
};

// The workspace's per-particle matrices, formed exactly as the pair kernels
// would form them (rotation_matrix(), ellipsoid_moment()): same bits.
void fill_workspace(const NarrowPhaseParticles& p, NarrowPhaseWorkspace& ws) {
  const std::size_t n = p.position.extent(0);
  if (ws.rotation.extent(0) < n) {
    ws.rotation = Kokkos::View<Mat3*>(Kokkos::view_alloc(Kokkos::WithoutInitializing, "rotation"), n);
    ws.moment = Kokkos::View<Mat3*>(Kokkos::view_alloc(Kokkos::WithoutInitializing, "moment"), n);
  }
  const auto rotation = ws.rotation;
  const auto moment = ws.moment;
  const auto orientation = p.orientation;
  const auto shape_id = p.shape_id;
  const auto shapes = p.shapes;
  Kokkos::parallel_for(
      "sqdem::contact::narrow_phase_rotations", n, KOKKOS_LAMBDA(const int i) {
        const Mat3 R = rotation_matrix(orientation(i));
        rotation(i) = R;
        const geometry::SuperQuadric q = shapes(shape_id(i));
        if (q.kind() != geometry::ShapeKind::SuperQuadric) moment(i) = detail::ellipsoid_moment(q, R);
      });
}

}  // namespace

ContactCounters run_narrow_phase(const Kokkos::View<const CandidatePair*>& pairs, int num_pairs,
                                 const NarrowPhaseParticles& particles, const PeriodicBox& box,
                                 const Kokkos::View<PairState*>& states,
                                 const Kokkos::View<ContactGeometry*>& results, const NewtonOptions& options,
                                 NarrowPhaseWorkspace& workspace) {
  if (num_pairs < 0 || static_cast<int>(pairs.extent(0)) < num_pairs ||
      static_cast<int>(states.extent(0)) < num_pairs || static_cast<int>(results.extent(0)) < num_pairs)
    throw std::invalid_argument("run_narrow_phase: pair, state and result views must hold num_pairs entries");
  fill_workspace(particles, workspace);
  NewtonOptions solve_options = options;
  solve_options.use_separation_certificate = false;
  solve_options.use_obb = false;
  ContactCounters counters;
  Kokkos::parallel_reduce("sqdem::contact::narrow_phase", num_pairs,
                          NarrowPhaseKernel{pairs, particles, box, states, results, options, solve_options,
                                            workspace.rotation, workspace.moment, num_pairs},
                          counters);
  return counters;
}

ContactCounters run_narrow_phase(const Kokkos::View<const CandidatePair*>& pairs, int num_pairs,
                                 const NarrowPhaseParticles& particles, const PeriodicBox& box,
                                 const Kokkos::View<PairState*>& states,
                                 const Kokkos::View<ContactGeometry*>& results,
                                 const NewtonOptions& options) {
  NarrowPhaseWorkspace workspace;
  return run_narrow_phase(pairs, num_pairs, particles, box, states, results, options, workspace);
}

}  // namespace sqdem::contact
