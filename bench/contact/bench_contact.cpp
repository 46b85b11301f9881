// Contact-detection benchmark: ns per pair (point, normal, overlap), Newton
// iterations, fallback/failure rates, warm vs cold start per shape family,
// the sphere path, the tolerance/error trade-off, the OBB reject, and the
// broad phase per particle. Prints tables; never passes or fails on time.
#include <algorithm>
#include <sqdem/contact/broad_phase.hpp>
#include <sqdem/contact/narrow_phase.hpp>
#include <sqdem/contact/superquadric_contact.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <vector>

#include "pair_generator.hpp"

using namespace sqdem;
using namespace sqdem::contact;

// Thread CPU time, not wall time: the build machine is shared and loaded,
// and CPU time does not count the time slices other processes take.
struct Clock {
  struct time_point {
    double s;
  };
  static time_point now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return {static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec)};
  }
};
double seconds(Clock::time_point a, Clock::time_point b) { return b.s - a.s; }

namespace {

double sink = 0.0;

struct Family {
  const char* name;
  geometry::SuperQuadric base;  // n and axis ratios; random super-quadrics when random_sq
  bool random_sq = false;
  // Rows added after a pass: drawn from their own generator so that the
  // pairs of the older rows (one shared sequence) stay the same as before.
  bool own_rng = false;
};

geometry::SuperQuadric draw(const Family& f, std::mt19937_64& rng) {
  if (!f.random_sq) return testing::scaled_to_unit_dv(f.base);
  testing::Family tf{"sq", 0.0, true};
  geometry::SuperQuadric q = testing::draw_shape(tf, rng);
  return q;
}

struct Pair {
  PosedShape A, B;
  double width;  // exact width along the constructed common normal
};

// width_lo..width_hi: log-uniform width along the constructed normal;
// separated pairs (a gap) when `gap` is set.
std::vector<Pair> make_pairs(const Family& f, int n, std::mt19937_64& rng, double width_lo = 1e-4,
                             double width_hi = 5e-2, bool gap = false) {
  std::vector<Pair> v(n);
  std::uniform_real_distribution<double> P(-1.0, 1.0);
  for (auto& p : v) {
    p.A = make_posed(draw(f, rng), Vec3{P(rng), P(rng), P(rng)},
                     rotation_matrix(testing::random_rotation(rng)));
    p.B = make_posed(draw(f, rng), Vec3{}, rotation_matrix(testing::random_rotation(rng)));
    p.width = (gap ? -1.0 : 1.0) * testing::log_uniform(rng, width_lo, width_hi);
    testing::place_pair(p.A, p.B, testing::random_unit(rng), p.width);
  }
  return v;
}

struct Stats {
  double ns = 0.0, mean_it = 0.0, fallback_rate = 0.0, failure_rate = 0.0, max_err = 0.0;
  double max_abs_err = 0.0;  // warm: max |warm - cold| overlap, d_v = 1 (round-off is ~1e-16)
  double polish_rate = 0.0,
         miss_rate = 0.0;  // warm: resolved by the warm polish alone / sent on to the full method
  double certificate_rate = 0.0, obb_rate = 0.0, contact_rate = 0.0;
  long calls = 0;
};

// Cold: fresh pair state every call.
Stats run_cold(std::vector<Pair>& pairs, const NewtonOptions& opt) {
  Stats s;
  ContactCounters c;
  int reps = 0;
  const auto t0 = Clock::now();
  double elapsed = 0.0;
  do {
    for (auto& p : pairs) {
      PairState st;
      const ContactGeometry g = superquadric_contact(p.A, p.B, st, opt);
      sink += g.overlap;
      c.add(g);
      if (reps == 0) s.max_err = std::max(s.max_err, std::fabs(g.overlap - p.width) / p.width);
    }
    ++reps;
    elapsed = seconds(t0, Clock::now());
  } while (elapsed < 0.3);
  s.calls = c.pairs;
  s.ns = 1e9 * elapsed / c.pairs;
  s.mean_it = static_cast<double>(c.iterations) / c.pairs;
  s.fallback_rate = static_cast<double>(c.fallbacks) / c.pairs;
  s.failure_rate = static_cast<double>(c.failures) / c.pairs;
  return s;
}

// Warm, DEM-like: each step both bodies turn by `angle` about random axes
// and B moves by `shift` (d_v = 1) along a random direction; the state
// carries over. Timing covers only the contact calls.
Stats run_warm(std::vector<Pair> pairs, const NewtonOptions& opt, double angle, double shift, int steps,
               std::mt19937_64& rng) {
  Stats s;
  ContactCounters c;
  std::vector<PairState> states(pairs.size());
  std::vector<ContactGeometry> results(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) superquadric_contact(pairs[k].A, pairs[k].B, states[k], opt);
  double elapsed = 0.0;
  for (int step = 0; step < steps; ++step) {
    for (auto& p : pairs) {
      p.A.R = rotation_matrix(Quat::from_axis_angle(testing::random_unit(rng), angle)) * p.A.R;
      p.B.R = rotation_matrix(Quat::from_axis_angle(testing::random_unit(rng), angle)) * p.B.R;
      p.B.x += shift * testing::random_unit(rng);
    }
    const auto t0 = Clock::now();
    for (size_t k = 0; k < pairs.size(); ++k) {
      const ContactGeometry g = superquadric_contact(pairs[k].A, pairs[k].B, states[k], opt);
      sink += g.overlap;
      c.add(g);
      results[k] = g;
    }
    elapsed += seconds(t0, Clock::now());
    // Accuracy of the warm results of this step: against a cold solve of
    // the same configuration (untimed), relative overlap difference.
    if (step == steps - 1) {
      for (size_t k = 0; k < pairs.size(); ++k) {
        PairState cold_state;
        const ContactGeometry& w = results[k];
        const ContactGeometry c0 = superquadric_contact(pairs[k].A, pairs[k].B, cold_state, opt);
        if (w.in_contact != c0.in_contact) {
          s.max_err = 1.0;
        } else if (c0.in_contact) {
          s.max_err = std::max(s.max_err, std::fabs(w.overlap - c0.overlap) / c0.overlap);
          s.max_abs_err = std::max(s.max_abs_err, std::fabs(w.overlap - c0.overlap));
        }
      }
    }
  }
  s.calls = c.pairs;
  s.ns = 1e9 * elapsed / c.pairs;
  s.mean_it = static_cast<double>(c.iterations) / c.pairs;
  s.fallback_rate = static_cast<double>(c.fallbacks) / c.pairs;
  s.failure_rate = static_cast<double>(c.failures) / c.pairs;
  s.polish_rate = static_cast<double>(c.warm_polish) / c.pairs;
  s.miss_rate = static_cast<double>(c.warm_misses) / c.pairs;
  s.certificate_rate = static_cast<double>(c.separation_certificates) / c.pairs;
  s.obb_rate = static_cast<double>(c.obb_rejects) / c.pairs;
  s.contact_rate = static_cast<double>(c.contacts) / c.pairs;
  return s;
}

// Candidate list (skin 0.1) of bodies at x with bounding radii r in a cube of side L, periodic in all
// directions.
CellListBroadPhase periodic_candidates(const Kokkos::View<Vec3*>& x, const Kokkos::View<double*>& r,
                                       double L) {
  BroadPhaseOptions bo;
  bo.skin = 0.1;
  bo.periodic = {true, true, true};
  bo.hi = {L, L, L};
  CellListBroadPhase bp(bo);
  bp.build(x, r);
  return bp;
}

geometry::SuperQuadric shape(double a, double b, double c, double n1, double n2) {
  geometry::SuperQuadric q;
  q.a = a;
  q.b = b;
  q.c = c;
  q.n1 = n1;
  q.n2 = n2;
  return q;
}

}  // namespace

int main(int argc, char** argv) {
  // --quick: only the per-family tables (for repeated comparisons).
  // --profile K: only the warm run of family K, repeated (for perf record).
  // --batch: only the batch narrow-phase table (settled-bed-like motion).
  // --accept X: NewtonOptions::polish_accept of the tables (0 = only the
  // turn <= tolerance rule of the ellipsoid common normal, as before 2026-12-12 14:00).
  // --max-iterations K: NewtonOptions::max_iterations (per attempt) of every table.
  // --fallbacks N: only the cold fallback and failure counts over N pairs per family (the
  // issue's "fewer than 1 in 10^4" needs more pairs than the tables' 4000).
  bool quick = false, batch_only = false;
  int profile = -1;
  long fallback_pairs = 0;
  NewtonOptions opt;
  for (int i = 1; i < argc; ++i) {
    quick = quick || std::strcmp(argv[i], "--quick") == 0;
    batch_only = batch_only || std::strcmp(argv[i], "--batch") == 0;
    if (std::strcmp(argv[i], "--profile") == 0 && i + 1 < argc) profile = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--accept") == 0 && i + 1 < argc) opt.polish_accept = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--fallbacks") == 0 && i + 1 < argc) fallback_pairs = std::atol(argv[i + 1]);
    if (std::strcmp(argv[i], "--max-iterations") == 0 && i + 1 < argc)
      opt.max_iterations = std::atoi(argv[i + 1]);
  }
  Kokkos::initialize(argc, argv);
  {
    std::mt19937_64 rng(42);
    const std::vector<Family> families = {
        {"sphere (short path)", shape(1, 1, 1, 2, 2)},
        {"ellipsoid AR 0.5", shape(1, 1, 0.5, 2, 2)},
        {"ellipsoid AR 2", shape(1, 1, 2, 2, 2)},
        {"ellipsoid AR 3", shape(1, 1, 3, 2, 2)},
        {"super-quadric n=4 AR 2", shape(1, 1, 2, 4, 4)},
        {"super-quadric n=8 AR 1", shape(1, 1, 1, 8, 8)},
        {"super-quadric n=8 AR 2", shape(1, 1, 2, 8, 8)},
        {"random SQ n 2..8 AR<=4", shape(1, 1, 1, 2, 2), true},
        {"SQ n1=4 n2=8 AR 2", shape(1, 1, 2, 4, 8), false, true},
    };
    std::mt19937_64 rng_new(4242);
    auto rng_for = [&](const Family& f) -> std::mt19937_64& { return f.own_rng ? rng_new : rng; };
    const int npairs = 4000;
    if (profile >= 0 && profile < static_cast<int>(families.size())) {
      auto pairs = make_pairs(families[profile], npairs, rng);
      double ns = 0.0;
      for (int k = 0; k < 10; ++k) ns += run_warm(pairs, opt, 2e-4, 1e-4, 20, rng).ns / 10.0;
      std::printf("%s: warm %.0f ns\n", families[profile].name, ns);
      Kokkos::finalize();
      return 0;
    }
    if (fallback_pairs > 0) {
      std::printf("== Cold solves: fallbacks and failures over %ld pairs per family (seed 42 + chunk) ==\n",
                  fallback_pairs);
      std::printf("%-26s %10s %10s %10s %12s\n", "family", "pairs", "fallbacks", "failures", "rate");
      for (const auto& f : families) {
        if (f.base.kind() == geometry::ShapeKind::Sphere && !f.random_sq) continue;
        long done = 0;
        double fallbacks = 0.0, failures = 0.0;
        for (int chunk = 0; done < fallback_pairs; ++chunk) {
          std::mt19937_64 chunk_rng(42 + static_cast<std::uint64_t>(chunk));
          const int n = static_cast<int>(std::min<long>(npairs, fallback_pairs - done));
          auto pairs = make_pairs(f, n, chunk_rng);
          const Stats cold = run_cold(pairs, opt);
          fallbacks += cold.fallback_rate * n;
          failures += cold.failure_rate * n;
          done += n;
        }
        std::printf("%-26s %10ld %10.0f %10.0f %12.1e\n", f.name, done, fallbacks, failures,
                    fallbacks / static_cast<double>(done));
      }
      Kokkos::finalize();
      return 0;
    }
    if (!batch_only) {
      std::printf(
          "== Narrow phase per pair in contact (overlap 1e-4..5e-2 d_v), default tolerances (Newton 1e-6, "
          "polish 1e-6 rad, ellipsoid accept %.0e rad) ==\n",
          opt.polish_accept);
      std::printf("warm: 20 steps, each body turned by 2e-4 rad, B shifted by 1e-4 d_v per step\n");
      std::printf("%-26s %8s %6s %8s %8s | %8s %6s %8s %8s %7s %8s | %9s %9s %9s\n", "family", "cold ns",
                  "cold it", "cold fb", "cold fail", "warm ns", "warm it", "warm fb", "warm fail", "polish",
                  "miss", "cold err", "warm-cold", "abs");
      for (const auto& f : families) {
        auto pairs = make_pairs(f, npairs, rng_for(f));
        const Stats cold = run_cold(pairs, opt);
        const Stats warm = run_warm(pairs, opt, 2e-4, 1e-4, 20, rng_for(f));
        std::printf(
            "%-26s %8.0f %6.2f %8.1e %8.1e | %8.0f %6.2f %8.1e %8.1e %6.1f%% %8.1e | %9.1e %9.1e %9.1e\n",
            f.name, cold.ns, cold.mean_it, cold.fallback_rate, cold.failure_rate, warm.ns, warm.mean_it,
            warm.fallback_rate, warm.failure_rate, 100.0 * warm.polish_rate, warm.miss_rate, cold.max_err,
            warm.max_err, warm.max_abs_err);
      }

      std::printf("\n== Settling-like motion: 2e-3 rad and 1e-3 d_v per step (10x the above) ==\n");
      std::printf("%-26s %10s %8s %10s %10s %8s %9s %10s\n", "family", "warm ns", "warm it", "warm fb",
                  "warm fail", "polish", "miss", "warm-cold");
      for (const auto& f : families) {
        if (f.base.kind() == geometry::ShapeKind::Sphere) continue;
        auto pairs = make_pairs(f, npairs, rng_for(f));
        const Stats warm = run_warm(pairs, opt, 2e-3, 1e-3, 20, rng_for(f));
        std::printf("%-26s %10.0f %8.2f %10.1e %10.1e %7.1f%% %9.1e %10.1e\n", f.name, warm.ns, warm.mean_it,
                    warm.fallback_rate, warm.failure_rate, 100.0 * warm.polish_rate, warm.miss_rate,
                    warm.max_err);
      }
      // Candidates of a skin list that do not touch: gap 1e-4..1e-1 d_v along
      // the constructed normal, DEM-like motion (some pairs close up and touch).
      // Without the certificate each such call is an OBB test and, when the
      // boxes overlap, a cold midway solve that proves the separation again.
      std::printf(
          "\n== Separated candidates (gap 1e-4..1e-1 d_v), 20 steps of 2e-4 rad and 1e-4 d_v: separation "
          "certificate off / on ==\n");
      std::printf("%-26s %9s %7s %7s | %9s %7s %7s %7s | %8s %9s\n", "family", "off ns", "off it", "OBB",
                  "on ns", "on it", "OBB", "cert", "contact", "warm-cold");
      for (const auto& f : families) {
        if (f.base.kind() == geometry::ShapeKind::Sphere && !f.random_sq) continue;
        auto pairs = make_pairs(f, npairs, rng_for(f), 1e-4, 1e-1, true);
        NewtonOptions off;
        off.use_separation_certificate = false;
        std::mt19937_64 rng_off(7), rng_on(7);  // same motion for both runs
        const Stats a = run_warm(pairs, off, 2e-4, 1e-4, 20, rng_off);
        const Stats b = run_warm(pairs, opt, 2e-4, 1e-4, 20, rng_on);
        std::printf("%-26s %9.0f %7.2f %6.1f%% | %9.0f %7.2f %6.1f%% %6.1f%% | %7.2f%% %9.1e\n", f.name, a.ns,
                    a.mean_it, 100.0 * a.obb_rate, b.ns, b.mean_it, 100.0 * b.obb_rate,
                    100.0 * b.certificate_rate, 100.0 * b.contact_rate, b.max_err);
      }
    }
    // The batch narrow phase in the regime of issue #4's settled bed: every
    // body turns ~1e-6 rad and moves ~1e-6 d_v per step, so nearly every
    // contact takes the carried chord and nearly every separated candidate
    // its carried gap. The rows above call superquadric_contact() one pair
    // at a time and move 100x more; this one times run_narrow_phase().
    std::printf(
        "\n== Batch narrow phase, settled-bed-like motion: AR-2 ellipsoids on a jittered lattice (periodic), "
        "1e-6 rad and 1e-6 d_v per step, carried gaps on ==\n");
    std::printf("%-26s %9s %9s %10s %10s %8s %8s %9s\n", "family", "cand/part", "cont/part", "ns/cand",
                "ns/contact", "chord", "gap", "it/cont");
    for (int rep = 0; rep < 2; ++rep) {
      std::mt19937_64 rng_bed(99);  // the same bodies and motion in both repetitions
      std::uniform_real_distribution<double> U(-1.0, 1.0);
      const geometry::SuperQuadric q = testing::scaled_to_unit_dv(shape(1, 1, 2, 2, 2));
      const int side = 16, n = side * side * side;
      const double spacing = 0.95, L = side * spacing;
      Kokkos::View<Vec3*> x("x", n);
      Kokkos::View<Quat*> qt("q", n);
      Kokkos::View<int*> sid("sid", n);
      Kokkos::View<geometry::SuperQuadric*> shapes("shapes", 1);
      Kokkos::View<double*> rad("rad", 1), r("r", n);
      shapes(0) = q;
      rad(0) = geometry::bounding_radius(q);
      for (int i = 0; i < n; ++i) {
        const int a = i % side, b = (i / side) % side, c = i / (side * side);
        x(i) = {(a + 0.5) * spacing + 0.05 * U(rng_bed), (b + 0.5) * spacing + 0.05 * U(rng_bed),
                (c + 0.5) * spacing + 0.05 * U(rng_bed)};
        qt(i) = testing::random_rotation(rng_bed);
        r(i) = rad(0);
      }
      CellListBroadPhase bp = periodic_candidates(x, r, L);
      const int np = bp.num_pairs();
      Kokkos::View<PairState*> st("st", np);
      Kokkos::View<ContactGeometry*> res("res", np);
      const PeriodicBox pb{{L, L, L}, {true, true, true}};
      NarrowPhaseWorkspace ws;
      ws.carry_gaps = true;
      ContactCounters total;
      double elapsed = 0.0;
      const int warmup = 4, steps = 60;
      for (int step = 0; step < warmup + steps; ++step) {
        const auto t0 = Clock::now();
        const ContactCounters cs =
            run_narrow_phase(bp.pairs(), np, {x, qt, sid, shapes, rad}, pb, st, res, opt, ws);
        if (step >= warmup) {
          elapsed += seconds(t0, Clock::now());
          total += cs;
        }
        for (int i = 0; i < n; ++i) {
          x(i) += 1e-6 * testing::random_unit(rng_bed);
          qt(i) = normalized(qt(i) * Quat::from_axis_angle(testing::random_unit(rng_bed), 1e-6));
        }
      }
      const double calls = static_cast<double>(total.pairs);
      std::printf("%-26s %9.2f %9.2f %10.1f %10.1f %7.1f%% %7.1f%% %9.3f%s\n", "ellipsoid AR 2, batch",
                  calls / steps / n, static_cast<double>(total.contacts) / steps / n, 1e9 * elapsed / calls,
                  1e9 * elapsed / static_cast<double>(total.contacts),
                  100.0 * static_cast<double>(total.carried_chords) / static_cast<double>(total.contacts),
                  100.0 * static_cast<double>(total.carried_gaps) / calls,
                  static_cast<double>(total.iterations) / static_cast<double>(total.contacts),
                  total.failures ? " (failures!)" : "");
    }
    if (quick || batch_only) {
      std::printf("\n(sink %g)\n", sink);
      Kokkos::finalize();
      return 0;
    }

    std::printf("\n== Newton tolerance sweep (cold; polish tolerance = Newton tolerance) ==\n");
    std::printf(
        "error = max |delta - exact| / exact over the pairs; exact = constructed common-normal width\n");
    std::printf("%-26s %10s %10s %8s %12s\n", "family", "tolerance", "ns", "it", "max rel err");
    for (const auto& f : {families[2], families[6]}) {
      auto pairs = make_pairs(f, npairs, rng);
      for (double tol : {1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12}) {
        NewtonOptions o;
        o.tolerance = tol;
        o.polish_tolerance = tol;
        const Stats s = run_cold(pairs, o);
        std::printf("%-26s %10.0e %10.0f %8.2f %12.2e\n", f.name, tol, s.ns, s.mean_it, s.max_err);
      }
      // Without the polish the normal is the midway normal (not the MTD).
      NewtonOptions o;
      o.polish_tolerance = 1e300;
      const Stats s = run_cold(pairs, o);
      std::printf("%-26s %10s %10.0f %8.2f %12.2e\n", f.name, "no polish", s.ns, s.mean_it, s.max_err);
    }

    // Candidates from a random loose packing: most candidate pairs of a skin
    // list are not in contact, which is where the OBB reject can pay.
    std::printf(
        "\n== OBB reject on broad-phase candidates (ellipsoids AR 2, random packing, skin 0.1 d_v) ==\n");
    for (const auto& f : {families[2], families[6]}) {
      const int n = 4000;
      const geometry::SuperQuadric q = testing::scaled_to_unit_dv(f.base);
      const double box = std::cbrt(n / 0.35 * (M_PI / 6.0));  // solid fraction 0.35 of d_v = 1 bodies
      Kokkos::View<Vec3*> x("x", n);
      Kokkos::View<Quat*> qt("q", n);
      Kokkos::View<int*> sid("sid", n);
      Kokkos::View<geometry::SuperQuadric*> shapes("shapes", 1);
      Kokkos::View<double*> rad("rad", 1), r("r", n);
      shapes(0) = q;
      rad(0) = geometry::bounding_radius(q);
      std::uniform_real_distribution<double> P(0.0, box);
      for (int i = 0; i < n; ++i) {
        x(i) = {P(rng), P(rng), P(rng)};
        qt(i) = testing::random_rotation(rng);
        r(i) = rad(0);
      }
      CellListBroadPhase bp = periodic_candidates(x, r, box);
      const int np = bp.num_pairs();
      Kokkos::View<PairState*> st("st", np);
      Kokkos::View<ContactGeometry*> res("res", np);
      PeriodicBox pb{{box, box, box}, {true, true, true}};
      for (int variant = 0; variant < 3; ++variant) {
        NewtonOptions o;
        o.use_obb = variant > 0;
        Kokkos::deep_copy(st, PairState{});
        ContactCounters total;
        if (variant == 2)
          run_narrow_phase(bp.pairs(), np, {x, qt, sid, shapes, rad}, pb, st, res, o);  // fill caches
        const auto t0 = Clock::now();
        const int reps = 20;
        for (int k = 0; k < reps; ++k)
          total += run_narrow_phase(bp.pairs(), np, {x, qt, sid, shapes, rad}, pb, st, res, o);
        const double dt = seconds(t0, Clock::now());
        const char* name =
            variant == 0 ? "no OBB" : (variant == 1 ? "OBB, cold axis cache" : "OBB, warm axis cache");
        std::printf(
            "%-24s %-22s candidates %6d  contacts %5ld  OBB rejects %5.1f%%  %7.0f ns/candidate  it/cand "
            "%.2f  fail %ld\n",
            f.name, name, np, total.contacts / reps, 100.0 * total.obb_rejects / total.pairs,
            1e9 * dt / total.pairs, static_cast<double>(total.iterations) / total.pairs, total.failures);
        if (variant == 1) {  // variant 1 re-runs with warm pair states after the first repetition
        }
      }
    }

    std::printf("\n== Broad phase (cell list), random positions, bounding radius 0.5, skin 0.1 ==\n");
    std::printf("%10s %14s %14s %12s\n", "particles", "build ns/part", "check ns/part", "pairs/part");
    for (int n : {2000, 20000, 100000}) {
      const double box = std::cbrt(n / 0.5 * (M_PI / 6.0));
      Kokkos::View<Vec3*> x("x", n);
      Kokkos::View<double*> r("r", n);
      std::uniform_real_distribution<double> P(0.0, box);
      for (int i = 0; i < n; ++i) x(i) = {P(rng), P(rng), P(rng)}, r(i) = 0.5;
      BroadPhaseOptions bo;
      bo.skin = 0.1;
      bo.periodic = {true, true, true};
      bo.hi = {box, box, box};
      CellListBroadPhase bp(bo);
      const int reps = 10;
      auto t0 = Clock::now();
      for (int k = 0; k < reps; ++k) bp.build(x, r);
      const double tb = seconds(t0, Clock::now()) / reps;
      t0 = Clock::now();
      bool any = false;
      for (int k = 0; k < reps; ++k) any = any || bp.needs_rebuild(x);
      const double tc = seconds(t0, Clock::now()) / reps;
      std::printf("%10d %14.1f %14.2f %12.2f%s\n", n, 1e9 * tb / n, 1e9 * tc / n,
                  static_cast<double>(bp.num_pairs()) / n, any ? " (!)" : "");
    }
    std::printf("\n(sink %g)\n", sink);
  }
  Kokkos::finalize();
  return 0;
}
