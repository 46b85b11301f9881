// Batch driver of the narrow phase (see narrow_phase.hpp).
#include <sqdem/contact/ellipsoid_warm_lanes.hpp>
#include <sqdem/contact/narrow_phase.hpp>

#include <new>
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

// The warm ellipsoid contacts of one block of pairs, solved together at the
// block's end (ellipsoid_warm_lanes.hpp): pair index, particles and the
// lane. Lanes are constructed only when a pair takes one (a constructed
// array would be zero-filled per block); the posed bodies are rebuilt from
// the particles when the pair is finished (cheaper than carrying them).
struct WarmEllipsoidBatch {
  static constexpr int kCapacity = 16;  // = NarrowPhaseKernel::kBlock
  int count = 0;
  int pair[kCapacity], first[kCapacity], second[kCapacity];
  detail::EllipsoidWarmLaneSlot lane[kCapacity];
};

// Reduction functor: evaluates one block of kBlock consecutive pairs and
// folds their results into the counters (a struct-valued reduction needs
// init/join). Pairs are independent (each writes only its own state and
// result), so the order within a block does not matter: the warm
// ellipsoid contacts are deferred to the block's end and solved together.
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
  Kokkos::View<const double*> travel;          // per particle, when carrying gaps
  bool carry_gaps = false;
  int num_pairs = 0;
  // use_warm_start && use_warm_polish: superquadric_contact_into() would warm-polish a pair in contact, so
  // the batched links (the start of that polish) may take it.
  bool batch_warm_ellipsoids = false;
  static constexpr int kAhead = 4;  // pairs take ~50-200 ns each: enough to cover a miss
  static constexpr int kBlock = WarmEllipsoidBatch::kCapacity;  // pairs per work item

  KOKKOS_INLINE_FUNCTION void operator()(const int block, ContactCounters& c) const {
    WarmEllipsoidBatch batch;
    const int begin = block * kBlock;
    const int end = begin + kBlock < num_pairs ? begin + kBlock : num_pairs;
    for (int k = begin; k < end; ++k) pair(k, c, batch);
    solve_warm_batch(batch, c);
  }

  KOKKOS_INLINE_FUNCTION void pair(const int k, ContactCounters& c, WarmEllipsoidBatch& batch) const {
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
    // A pair in contact last call reads and writes its whole state (normals
    // and midway point on the next cache lines) and its result: its flags,
    // prefetched two pairs ago, say whether to load the rest now.
    // Selected, not branched on: the flag follows no pattern a branch
    // predictor could learn (a pair apart prefetches its first lines again).
    if (k + kAhead / 2 < num_pairs) {
      const char* s = reinterpret_cast<const char*>(&states(k + kAhead / 2));
      const bool valid = states(k + kAhead / 2).valid;
      prefetch(valid ? s + 64 : s);
      prefetch(valid ? s + sizeof(PairState) - 1 : s);
      prefetch(&results(k + kAhead / 2));
    }
    const int i = pairs(k).i, j = pairs(k).j;
    // The state is updated in place: most pairs read a few of its fields and write fewer.
    PairState& state = states(k);
    const int si = p.shape_id(i), sj = p.shape_id(j);
    const geometry::SuperQuadric& qa = p.shapes(si);
    const geometry::SuperQuadric& qb = p.shapes(sj);
    const bool closed_form =
        qa.kind() != geometry::ShapeKind::SuperQuadric && qb.kind() != geometry::ShapeKind::SuperQuadric;
    // Carried gap (narrow_phase.hpp): still apart by the last certificate's
    // or OBB axis's gap minus both bodies' travel since; nothing else is
    // loaded, not even the positions (about 4 in 10 candidates of a settled
    // bed end here). Counted as the test that set the budget would be (a
    // pair's separation direction is only dropped once its certificate
    // fails). A budget is a lower bound of the gap whatever the centres'
    // distance, so this may run before the bounding-sphere test.
    if (carry_gaps && closed_form && !state.valid && travel(i) + travel(j) < state.gap_budget) {
      decided(k, (state.has_separation ? kSeparationCertificate : kRejectedByObb) | kCarriedGap, c);
      return;
    }
    const Vec3 xa = p.position(i);
    // Nearest periodic image of B relative to A.
    const Vec3 xb = xa + CellListBroadPhase::minimum_image(p.position(j) - xa, box.length, box.periodic);
    const double ra = p.bounding_radius(si), rb = p.bounding_radius(sj);
    // superquadric_contact()'s first test, before any rotation is loaded.
    const double reach = ra + rb;
    if (norm2(xb - xa) >= reach * reach) {
      // Written only when it changes (a pair that just left its bounding
      // spheres): most of these candidates stay apart for many steps, and
      // a store would dirty the state's cache line every step.
      if (state.valid) state.valid = false;
      decided(k, kConverged, c);
      return;
    }
    // A warm ellipsoid contact (superquadric_contact_into() would go straight
    // to its warm polish): to the block's batch, with the start normal and
    // what the batched links read, before any body is posed.
    const bool sphere_pair = options.sphere_short_path && qa.kind() == geometry::ShapeKind::Sphere &&
                             qb.kind() == geometry::ShapeKind::Sphere;
    if (batch_warm_ellipsoids && closed_form && !sphere_pair && state.valid) {
      const int l = batch.count++;
      batch.pair[l] = k;
      batch.first[l] = i;
      batch.second[l] = j;
      detail::EllipsoidWarmLane& L = *new (&batch.lane[l].lane) detail::EllipsoidWarmLane;
      L.MA = &moment(i);
      L.MB = &moment(j);
      L.kA = detail::ellipsoid_min_axis2(qa);
      L.kB = detail::ellipsoid_min_axis2(qb);
      L.xa = xa;
      L.xb = xb;
      L.n = detail::ellipsoid_warm_start(rotation(i), rotation(j), state);
      L.has_turn_hessian = state.has_turn_hessian;
      L.P = state.turn_hessian();
      return;
    }
    PosedShape A, B;
    A.shape = qa;
    A.x = xa;
    A.R = rotation(i);
    A.bounding_radius = ra;
    if (A.shape.kind() != geometry::ShapeKind::SuperQuadric) A.moment = &moment(i);
    B.shape = qb;
    B.x = xb;
    B.R = rotation(j);
    B.bounding_radius = rb;
    if (B.shape.kind() != geometry::ShapeKind::SuperQuadric) B.moment = &moment(j);
    // superquadric_contact()'s quick decisions, in its order (spheres take
    // their short path first), here so that a decided pair writes only its
    // result instead of returning a whole ContactGeometry through the call.
    if (!sphere_pair && !state.valid) {
      if (options.use_separation_certificate && state.has_separation) {
        double gap = 0.0;
        if (detail::separation_certified(A, B, state, carry_gaps ? &gap : nullptr)) {
          if (carry_gaps && closed_form) carry_gap(state, travel(i) + travel(j), gap, reach);
          decided(k, kSeparationCertificate, c);
          return;
        }
        state.has_separation = false;  // the full method finds a new one if still apart
      }
      if (options.use_obb) {
        const Obb oa{A.x, A.R, geometry::obb_half_extents(A.shape)};
        const Obb ob{B.x, B.R, geometry::obb_half_extents(B.shape)};
        double gap = 0.0;
        const int axis = obb_separating_axis(oa, ob, state.separating_axis, carry_gaps ? &gap : nullptr);
        if (axis >= 0) {
          state.separating_axis = static_cast<signed char>(axis);
          if (carry_gaps && closed_form) carry_gap(state, travel(i) + travel(j), gap, reach);
          decided(k, kRejectedByObb, c);
          return;
        }
      }
    }
    ContactGeometry& g = results(k);  // written in place, not returned and copied
    superquadric_contact_into(A, B, state, solve_options, g);
    c.add(g);
  }

  // The block's warm ellipsoid contacts: the first links of their warm
  // polish side by side, then each pair finished as warm_polish_contact()
  // would finish it; a pair those links leave undecided takes
  // superquadric_contact_into() from the start. Either way the bits of
  // superquadric_contact_into() on the pair alone.
  KOKKOS_INLINE_FUNCTION void solve_warm_batch(WarmEllipsoidBatch& batch, ContactCounters& c) const {
    if (batch.count == 0) return;
    detail::ellipsoid_warm_lanes(batch.lane, batch.count, solve_options.polish_tolerance,
                                 solve_options.polish_accept);
    for (int l = 0; l < batch.count; ++l) {
      const int k = batch.pair[l];
      PairState& state = states(k);
      ContactGeometry& g = results(k);
      const detail::EllipsoidWarmLane& L = batch.lane[l].lane;
      const PosedShape A = posed(batch.first[l], L.xa), B = posed(batch.second[l], L.xb);
      if (L.out.converged) {
        // superquadric_contact_into()'s record up to its warm polish, then the polish's end.
        g.in_contact = false;
        g.status = kWarmStarted;
        g.iterations = L.out.iterations;
        if (detail::ellipsoid_warm_finish(A, B, L.out, L.has_turn_hessian, state, g)) {
          g.status |= kWarmPolish;
          c.add(g);
          continue;
        }
      }
      superquadric_contact_into(A, B, state, solve_options, g);
      c.add(g);
    }
  }

  // Particle q posed at x (its centroid or the nearest periodic image), as pair() poses it.
  KOKKOS_INLINE_FUNCTION PosedShape posed(const int q, const Vec3& x) const {
    PosedShape b;
    b.shape = p.shapes(p.shape_id(q));
    b.x = x;
    b.R = rotation(q);
    b.bounding_radius = p.bounding_radius(p.shape_id(q));
    if (b.shape.kind() != geometry::ShapeKind::SuperQuadric) b.moment = &moment(q);
    return b;
  }

  // Budget from a certified gap (a lower bound along a unit direction, world
  // frame at this call): apart while the travel sum stays below it. 0.999
  // and the 1e-12 margin cover the round-off of the gap's division and of
  // the travel sums. Not across a periodic box shorter than 3 reaches: the
  // pair is within reach (|d| < reach) and the budget allows a relative
  // travel below the gap (< |d| < reach), so any other periodic image stays
  // farther than L - 2 reach >= reach, out of contact; the minimum image the
  // skipped certificate would have used is the only one that can touch.
  // (The paper's bed is 24 mm deep: 3.8 reaches of its AR-2 ellipsoids.)
  KOKKOS_INLINE_FUNCTION void carry_gap(PairState& state, const double travel_sum, const double gap,
                                        const double reach) const {
    for (int a = 0; a < 3; ++a)
      if (box.periodic[a] && !(box.length[a] >= 3.0 * reach)) return;
    const double budget = travel_sum + 0.999 * gap - 1e-12 * (travel_sum + reach);
    if (budget > travel_sum) state.gap_budget = budget;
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
    dst.carried_gaps += src.carried_gaps;
  }
};

// The workspace's per-particle matrices, formed exactly as the pair kernels
// would form them (rotation_matrix(), ellipsoid_moment()): same bits. With
// carry_gaps, the travel bounds too (narrow_phase.hpp); returns true when
// tracking (re)starts here, i.e. every stored gap budget must be cleared.
bool fill_workspace(const NarrowPhaseParticles& p, NarrowPhaseWorkspace& ws) {
  const std::size_t n = p.position.extent(0);
  bool restart = ws.tracked != n;  // first call, another particle count, or forget_motion()
  if (ws.rotation.extent(0) < n) {
    ws.rotation = Kokkos::View<Mat3*>(Kokkos::view_alloc(Kokkos::WithoutInitializing, "rotation"), n);
    ws.moment = Kokkos::View<Mat3*>(Kokkos::view_alloc(Kokkos::WithoutInitializing, "moment"), n);
    restart = true;  // the last rotations are gone
  }
  const bool carry = ws.carry_gaps;
  if (carry && ws.travel.extent(0) < n) {
    ws.last_position =
        Kokkos::View<Vec3*>(Kokkos::view_alloc(Kokkos::WithoutInitializing, "last_position"), n);
    ws.travel = Kokkos::View<double*>(Kokkos::view_alloc(Kokkos::WithoutInitializing, "travel"), n);
    restart = true;
  }
  if (!carry) restart = false;
  const auto rotation = ws.rotation;
  const auto moment = ws.moment;
  const auto last_position = ws.last_position;
  const auto travel = ws.travel;
  const auto position = p.position;
  const auto orientation = p.orientation;
  const auto shape_id = p.shape_id;
  const auto shapes = p.shapes;
  const auto bounding_radius = p.bounding_radius;
  Kokkos::parallel_for(
      "sqdem::contact::narrow_phase_rotations", n, KOKKOS_LAMBDA(const int i) {
        const Mat3 R = rotation_matrix(orientation(i));
        if (carry) {
          if (restart) {
            travel(i) = 0.0;
          } else {
            // Any point p of the body (|p| <= r_bound about the centroid)
            // moved by |dx + dR p| <= |dx| + |dR|_F r_bound. The factors
            // round the sum up (relative round-off of each step <= 1e-15).
            double dR2 = 0.0;
            for (int a = 0; a < 3; ++a)
              for (int b = 0; b < 3; ++b) {
                const double e = R.m[a][b] - rotation(i).m[a][b];
                dR2 += e * e;
              }
            const double step =
                norm(position(i) - last_position(i)) + std::sqrt(dR2) * bounding_radius(shape_id(i));
            travel(i) = (travel(i) + step * (1.0 + 1e-10)) * (1.0 + 1e-15);
          }
          last_position(i) = position(i);
        }
        rotation(i) = R;
        const geometry::SuperQuadric q = shapes(shape_id(i));
        if (q.kind() != geometry::ShapeKind::SuperQuadric) moment(i) = detail::ellipsoid_moment(q, R);
      });
  ws.tracked = carry ? n : 0;
  return restart;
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
  // Gap budgets belong to this workspace's travel and to these pairs: cleared
  // when either starts anew (narrow_phase.hpp).
  const bool restart = fill_workspace(particles, workspace);
  if (workspace.carry_gaps && (restart || workspace.last_states != states.data())) {
    Kokkos::parallel_for(
        "sqdem::contact::narrow_phase_forget_gaps", states.extent(0),
        KOKKOS_LAMBDA(const int k) { states(k).gap_budget = -1.0; });
    workspace.last_states = states.data();
  }
  NewtonOptions solve_options = options;
  solve_options.use_separation_certificate = false;
  solve_options.use_obb = false;
  ContactCounters counters;
  const bool batch_warm = options.use_warm_start && options.use_warm_polish;
  const int blocks = (num_pairs + NarrowPhaseKernel::kBlock - 1) / NarrowPhaseKernel::kBlock;
  Kokkos::parallel_reduce(
      "sqdem::contact::narrow_phase", blocks,
      NarrowPhaseKernel{pairs, particles, box, states, results, options, solve_options, workspace.rotation,
                        workspace.moment, workspace.travel, workspace.carry_gaps, num_pairs, batch_warm},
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
