// Cell-list broad phase. Kokkos kernels: bin particles (counting sort with
// atomics), count candidates per particle (keeping the first few in a
// scratch row), scan, copy (or, for a particle with many candidates, a
// second search pass).
#include <sqdem/contact/broad_phase.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sqdem::contact {

CellListBroadPhase::CellListBroadPhase(const BroadPhaseOptions& options) : options_(options) {
  if (!(options_.skin >= 0.0)) throw std::invalid_argument("broad phase: skin must be >= 0");
  for (int k = 0; k < 3; ++k) {
    length_[k] = options_.hi[k] - options_.lo[k];
    if (options_.periodic[k] && !(length_[k] > 0.0))
      throw std::invalid_argument("broad phase: periodic direction " + std::to_string(k) + " needs hi > lo");
  }
}

void CellListBroadPhase::restore(const Kokkos::View<const Vec3*>& reference_positions,
                                 const Kokkos::View<const CandidatePair*>& pairs, int num_pairs) {
  reference_positions_ = Kokkos::View<Vec3*>("reference_positions", reference_positions.extent(0));
  Kokkos::deep_copy(reference_positions_, reference_positions);
  pairs_ = PairView("pairs", static_cast<std::size_t>(num_pairs));
  if (num_pairs > 0) Kokkos::deep_copy(pairs_, Kokkos::subview(pairs, std::make_pair(0, num_pairs)));
  num_pairs_ = num_pairs;
  builds_ = std::max(builds_, 1);
  adjacency_valid_ = false;
}

bool CellListBroadPhase::needs_rebuild(const PositionView& positions) const {
  if (builds_ == 0 || positions.extent(0) != reference_positions_.extent(0)) return true;
  const auto ref = reference_positions_;
  const Vec3 length = length_;
  const Kokkos::Array<bool, 3> periodic{options_.periodic[0], options_.periodic[1], options_.periodic[2]};
  double max_disp2 = 0.0;
  Kokkos::parallel_reduce(
      "sqdem::contact::max_displacement", positions.extent(0),
      KOKKOS_LAMBDA(const int i, double& m) {
        const double d2 = norm2(minimum_image(positions(i) - ref(i), length, periodic));
        if (d2 > m) m = d2;
      },
      Kokkos::Max<double>(max_disp2));
  const double half_skin = 0.5 * options_.skin;
  return max_disp2 > half_skin * half_skin;
}

bool CellListBroadPhase::needs_rebuild(const PositionView& positions, const OrientationView& orientations,
                                       const ExtentView& turn_extent) const {
  const std::size_t n = positions.extent(0);
  if (builds_ == 0 || n != reference_positions_.extent(0) || n != reference_orientations_.extent(0) ||
      orientations.extent(0) != n || turn_extent.extent(0) != n)
    return true;
  const auto ref = reference_positions_;
  const auto ref_q = reference_orientations_;
  const Vec3 length = length_;
  const Kokkos::Array<bool, 3> periodic{options_.periodic[0], options_.periodic[1], options_.periodic[2]};
  double max_move = 0.0;
  Kokkos::parallel_reduce(
      "sqdem::contact::max_surface_displacement", n,
      KOKKOS_LAMBDA(const int i, double& m) {
        const double move = surface_move(minimum_image(positions(i) - ref(i), length, periodic), ref_q(i),
                                         orientations(i), turn_extent(i));
        if (move > m) m = move;
      },
      Kokkos::Max<double>(max_move));
  return max_move > 0.5 * options_.skin;
}

void CellListBroadPhase::record_orientations(const OrientationView& orientations) {
  if (reference_orientations_.extent(0) != orientations.extent(0))
    reference_orientations_ =
        Kokkos::View<Quat*>("sqdem::contact::reference_orientations", orientations.extent(0));
  Kokkos::deep_copy(reference_orientations_, orientations);
}

void CellListBroadPhase::retain(const Kokkos::View<const int*>& keep) {
  if (static_cast<int>(keep.extent(0)) < num_pairs_)
    throw std::invalid_argument("broad phase: retain() needs a flag per candidate pair");
  if (spare_pairs_.extent(0) < pairs_.extent(0))
    spare_pairs_ = PairView("sqdem::contact::pairs", pairs_.extent(0));
  const auto from = pairs_;
  const auto to = spare_pairs_;
  int kept = 0;
  // Stream compaction: each kept pair goes to the count of kept pairs before it.
  Kokkos::parallel_scan(
      "sqdem::contact::retain_pairs", num_pairs_,
      KOKKOS_LAMBDA(const int p, int& partial, const bool final) {
        if (keep(p) == 0) return;
        if (final) to(partial) = from(p);
        ++partial;
      },
      kept);
  std::swap(pairs_, spare_pairs_);
  num_pairs_ = kept;
  adjacency_valid_ = false;
}

void CellListBroadPhase::build_adjacency(std::size_t n) {
  const auto pairs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), pairs_);
  adjacency_start_.assign(n + 1, 0);
  for (int p = 0; p < num_pairs_; ++p) {
    ++adjacency_start_[static_cast<std::size_t>(pairs(p).i) + 1];
    ++adjacency_start_[static_cast<std::size_t>(pairs(p).j) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) adjacency_start_[i + 1] += adjacency_start_[i];
  adjacency_.resize(static_cast<std::size_t>(adjacency_start_[n]));
  std::vector<int> fill(adjacency_start_.begin(), adjacency_start_.end() - 1);
  for (int p = 0; p < num_pairs_; ++p) {
    adjacency_[static_cast<std::size_t>(fill[static_cast<std::size_t>(pairs(p).i)]++)] = pairs(p).j;
    adjacency_[static_cast<std::size_t>(fill[static_cast<std::size_t>(pairs(p).j)]++)] = pairs(p).i;
  }
  adjacency_valid_ = true;
}

CellListBroadPhase::MoverReset CellListBroadPhase::reset_clear_movers(
    const PositionView& positions, const RadiusView& radii, const OrientationView& orientations,
    const ExtentView& turn_extent, double floor_z, int max_reset, int max_added) {
  const MoverReset rebuild;
  const std::size_t n = positions.extent(0);
  if (builds_ == 0 || n != reference_positions_.extent(0) || n != radii.extent(0)) return rebuild;
  const bool turns =
      orientations.extent(0) == n && turn_extent.extent(0) == n && reference_orientations_.extent(0) == n;
  // Runs only when the list has expired (every few steps at most): host
  // loops over host copies (no copies on host backends).
  const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), positions);
  const auto r = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), radii);
  const auto ref = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), reference_positions_);
  Kokkos::View<const Quat*, Kokkos::HostSpace> q, ref_q;
  Kokkos::View<const Vec3*, Kokkos::HostSpace> extent;
  if (turns) {
    q = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), orientations);
    ref_q = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), reference_orientations_);
    extent = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), turn_extent);
  }
  const Kokkos::Array<bool, 3> periodic{options_.periodic[0], options_.periodic[1], options_.periodic[2]};
  const double half_skin = 0.5 * options_.skin;
  std::vector<std::size_t> moved;
  for (std::size_t i = 0; i < n; ++i) {
    // The same measure, in the same arithmetic, as needs_rebuild().
    bool over;
    if (turns) {
      over = surface_move(minimum_image(x(i) - ref(i), length_, periodic), ref_q(i), q(i), extent(i)) >
             half_skin;
    } else {
      over = norm2(minimum_image(x(i) - ref(i), length_, periodic)) > half_skin * half_skin;
    }
    if (!over) continue;
    if (!(x(i).z >= floor_z) || static_cast<int>(moved.size()) >= max_reset) return rebuild;
    moved.push_back(i);
  }
  // Resets pay while they cost less than a rebuild: a pass over the
  // particles, one per mover and the adjacency, summed since the
  // last build, against what a rebuild costs in the same units (measured:
  // ~4 ns per distance in these passes, 500-730 ns per particle for a
  // rebuild of the settled bed and of the hopper: ~128 per particle, plus
  // the carry of every pair). A stream that triggers every step thus ends
  // in a rebuild after about one rebuild's worth of resets.
  const bool stale = !adjacency_valid_ || adjacency_start_.size() != n + 1;
  // The adjacency is charged whether or not it is cached: the cache is not
  // in a checkpoint, and a restarted run must make the same decisions.
  const long work = static_cast<long>(n) * static_cast<long>(1 + moved.size()) + 2L * num_pairs_;
  if (reset_work_ + work > 128L * static_cast<long>(n) + 4L * num_pairs_) return rebuild;
  reset_work_ += work;
  if (stale) build_adjacency(n);
  std::vector<char> listed(n, 0);  // partners of the mover being searched
  std::vector<char> mover(n, 0);
  for (const std::size_t i : moved) mover[i] = 1;
  std::vector<CandidatePair> added;
  for (const std::size_t i : moved) {
    const int b = adjacency_start_[i], e = adjacency_start_[i + 1];
    for (int k = b; k < e; ++k) listed[static_cast<std::size_t>(adjacency_[static_cast<std::size_t>(k)])] = 1;
    for (std::size_t j = 0; j < n; ++j) {
      // A pair of two movers is found from both: taken from the lower one.
      if (j == i || listed[j] || (mover[j] && j < i)) continue;
      const double reach = r(i) + r(j) + 3.0 * half_skin;
      if (norm2(minimum_image(x(j) - x(i), length_, periodic)) < reach * reach)
        added.push_back({static_cast<int>(std::min(i, j)), static_cast<int>(std::max(i, j))});
    }
    for (int k = b; k < e; ++k) listed[static_cast<std::size_t>(adjacency_[static_cast<std::size_t>(k)])] = 0;
    if (static_cast<int>(added.size()) > max_added) return rebuild;
  }
  if (!added.empty()) {
    const int count = num_pairs_ + static_cast<int>(added.size());
    if (static_cast<int>(pairs_.extent(0)) < count) Kokkos::resize(pairs_, count + count / 4 + 16);
    auto h = Kokkos::create_mirror_view(pairs_);
    Kokkos::deep_copy(h, pairs_);
    for (std::size_t k = 0; k < added.size(); ++k) h(static_cast<std::size_t>(num_pairs_) + k) = added[k];
    Kokkos::deep_copy(pairs_, h);
    num_pairs_ = count;
    adjacency_valid_ = false;
  }
  for (const std::size_t i : moved) {
    Kokkos::deep_copy(Kokkos::subview(reference_positions_, i), x(i));
    if (turns) Kokkos::deep_copy(Kokkos::subview(reference_orientations_, i), q(i));
  }
  return {static_cast<int>(moved.size()), static_cast<int>(added.size())};
}

void CellListBroadPhase::build(const PositionView& positions, const RadiusView& radii) {
  const int n = static_cast<int>(positions.extent(0));
  if (static_cast<int>(radii.extent(0)) != n)
    throw std::invalid_argument("broad phase: positions and radii differ in length");
  const Kokkos::Array<bool, 3> periodic{options_.periodic[0], options_.periodic[1], options_.periodic[2]};

  // Domain: the periodic box where periodic, the particles' extent elsewhere.
  double rmax = 0.0;
  Vec3 pmin{1e300, 1e300, 1e300}, pmax{-1e300, -1e300, -1e300};
  Kokkos::parallel_reduce(
      "sqdem::contact::max_radius", n,
      KOKKOS_LAMBDA(const int i, double& m) { m = radii(i) > m ? radii(i) : m; }, Kokkos::Max<double>(rmax));
  for (int k = 0; k < 3; ++k) {
    double lo = 0.0, hi = 0.0;
    Kokkos::parallel_reduce(
        "sqdem::contact::extent_min", n,
        KOKKOS_LAMBDA(const int i, double& m) { m = positions(i)[k] < m ? positions(i)[k] : m; },
        Kokkos::Min<double>(lo));
    Kokkos::parallel_reduce(
        "sqdem::contact::extent_max", n,
        KOKKOS_LAMBDA(const int i, double& m) { m = positions(i)[k] > m ? positions(i)[k] : m; },
        Kokkos::Max<double>(hi));
    pmin[k] = n > 0 ? lo : 0.0;
    pmax[k] = n > 0 ? hi : 0.0;
  }
  const double cutoff = 2.0 * rmax + options_.skin;  // largest possible pair reach
  Vec3 origin, extent;
  std::array<int, 3> ncell{1, 1, 1};
  for (int k = 0; k < 3; ++k) {
    if (options_.periodic[k]) {
      if (!(length_[k] > 2.0 * cutoff))
        throw std::invalid_argument("broad phase: periodic length " + std::to_string(length_[k]) +
                                    " in direction " + std::to_string(k) +
                                    " must exceed twice the pair cutoff " + std::to_string(cutoff));
      origin[k] = options_.lo[k];
      extent[k] = length_[k];
    } else {
      origin[k] = pmin[k];
      extent[k] = std::max(pmax[k] - pmin[k], cutoff);
    }
    // Cells at least `cutoff` wide, so every partner lies in the 27 neighbours;
    // at most ~n^(1/3)*4 per direction keeps the empty-cell overhead bounded.
    const double max_cells = std::max(1.0, 4.0 * std::cbrt(static_cast<double>(std::max(n, 1))));
    ncell[k] = cutoff > 0.0 ? static_cast<int>(std::min(std::floor(extent[k] / cutoff), max_cells)) : 1;
    ncell[k] = std::max(ncell[k], 1);
  }
  ncell_ = ncell;
  const int nx = ncell[0], ny = ncell[1], nz = ncell[2];
  const int ncells = nx * ny * nz;
  const Vec3 inv_size{nx / extent[0], ny / extent[1], nz / extent[2]};

  // Counting sort of particles by cell.
  Kokkos::View<int*> cell_of("sqdem::contact::cell_of", n);
  Kokkos::View<int*> cell_start("sqdem::contact::cell_start", ncells + 1);
  Kokkos::View<int*> cell_fill("sqdem::contact::cell_fill", ncells);
  Kokkos::View<int*> sorted("sqdem::contact::sorted", n);
  const Kokkos::Array<int, 3> nc{nx, ny, nz};
  Kokkos::parallel_for(
      "sqdem::contact::bin", n, KOKKOS_LAMBDA(const int i) {
        int idx[3];
        for (int k = 0; k < 3; ++k) {
          double u = (positions(i)[k] - origin[k]) * inv_size[k];
          if (periodic[k]) u -= nc[k] * std::floor(u / nc[k]);
          int c = static_cast<int>(std::floor(u));
          idx[k] = c < 0 ? 0 : (c >= nc[k] ? nc[k] - 1 : c);
        }
        const int cell = (idx[2] * nc[1] + idx[1]) * nc[0] + idx[0];
        cell_of(i) = cell;
        Kokkos::atomic_fetch_add(&cell_start(cell + 1), 1);
      });
  Kokkos::parallel_scan(
      "sqdem::contact::cell_scan", ncells + 1, KOKKOS_LAMBDA(const int c, int& partial, const bool final) {
        partial += cell_start(c);
        if (final) cell_start(c) = partial;
      });
  Kokkos::parallel_for(
      "sqdem::contact::fill_cells", n, KOKKOS_LAMBDA(const int i) {
        const int c = cell_of(i);
        sorted(cell_start(c) + Kokkos::atomic_fetch_add(&cell_fill(c), 1)) = i;
      });
  // Centres and radii in cell order, so the candidate loops below read
  // contiguous memory instead of gathering by particle index.
  if (static_cast<int>(cell_position_.extent(0)) < n) {
    cell_position_ = Kokkos::View<Vec3*>("sqdem::contact::cell_position", n);
    cell_radius_ = Kokkos::View<double*>("sqdem::contact::cell_radius", n);
  }
  const auto cell_position = cell_position_;
  const auto cell_radius = cell_radius_;
  Kokkos::parallel_for(
      "sqdem::contact::cell_order", n, KOKKOS_LAMBDA(const int p) {
        cell_position(p) = positions(sorted(p));
        cell_radius(p) = radii(sorted(p));
      });

  const double skin = options_.skin;
  const Vec3 length = length_;
  // Visits each distinct neighbour cell of particle i once (with fewer than
  // three cells in a direction the 27 offsets repeat cells) and calls
  // f(j) for every j > i whose grown bounding sphere overlaps i's.
  // Neighbour cells repeat only along a periodic direction of fewer than 3 cells.
  const bool dedup = (periodic[0] && nx < 3) || (periodic[1] && ny < 3) || (periodic[2] && nz < 3);
  auto for_each_partner = [=] KOKKOS_FUNCTION(const int i, auto&& f) {
    const int ci = cell_of(i);
    const int home[3] = {ci % nc[0], (ci / nc[0]) % nc[1], ci / (nc[0] * nc[1])};
    // Neighbour cell coordinates per direction (offsets -1, 0, 1), wrapped
    // where periodic, -1 where outside: 9 values instead of 81 per particle.
    int near[3][3];
    for (int k = 0; k < 3; ++k)
      for (int o = 0; o < 3; ++o) {
        int c = home[k] + o - 1;
        if (periodic[k]) c = c < 0 ? c + nc[k] : (c >= nc[k] ? c - nc[k] : c);
        near[k][o] = (c < 0 || c >= nc[k]) ? -1 : c;
      }
    int seen[27];
    int nseen = 0;
    const Vec3 xi = positions(i);
    const double ri = radii(i);
    auto scan = [&](const int begin, const int end) {
      for (int p = begin; p < end; ++p) {
        const int j = sorted(p);
        const double reach = ri + cell_radius(p) + skin;
        // One rarely taken branch instead of an unpredictable j > i test
        // per candidate (j <= i is half of them).
        const bool hit =
            (j > i) & (norm2(minimum_image(cell_position(p) - xi, length, periodic)) < reach * reach);
        if (hit) f(j);
      }
    };
    for (int dz = 0; dz < 3; ++dz)
      for (int dy = 0; dy < 3; ++dy) {
        if (near[2][dz] < 0 || near[1][dy] < 0) continue;
        const int row = (near[2][dz] * nc[1] + near[1][dy]) * nc[0];
        // The x neighbours of a row are usually consecutive cells, whose
        // particles are consecutive in `sorted`: one range, same order.
        int first = -1, last = -1;
        bool consecutive = !dedup;
        for (int dx = 0; dx < 3 && consecutive; ++dx) {
          const int c = near[0][dx];
          if (c < 0) continue;
          if (first < 0)
            first = c;
          else if (c != last + 1)
            consecutive = false;
          last = c;
        }
        if (consecutive) {
          if (first >= 0) scan(cell_start(row + first), cell_start(row + last + 1));
          continue;
        }
        for (int dx = 0; dx < 3; ++dx) {
          if (near[0][dx] < 0) continue;
          const int cell = row + near[0][dx];
          if (dedup) {
            bool dup = false;
            for (int t = 0; t < nseen; ++t) dup = dup || seen[t] == cell;
            if (dup) continue;
            seen[nseen++] = cell;
          }
          scan(cell_start(cell), cell_start(cell + 1));
        }
      }
  };

  // One distance pass: each particle's first `capacity` partners go to a
  // scratch row as they are counted; only a particle with more needs the
  // second pass below. The capacity follows the largest count seen, so that
  // pass runs at most once while the packing stays alike (elongated shapes
  // have 30-40 bounding-sphere partners each, spheres about 7).
  const int capacity = scratch_capacity_;
  if (scratch_.extent(0) < static_cast<std::size_t>(n) * static_cast<std::size_t>(capacity))
    scratch_ = Kokkos::View<int*>("sqdem::contact::scratch", static_cast<std::size_t>(n) * capacity);
  const auto scratch = scratch_;
  Kokkos::View<int*> offset("sqdem::contact::pair_offset", n + 1);
  int most = 0;
  Kokkos::parallel_reduce(
      "sqdem::contact::count_pairs", n,
      KOKKOS_LAMBDA(const int i, int& m) {
        int count = 0;
        for_each_partner(i, [&](int j) {
          if (count < capacity) scratch(i * capacity + count) = j;
          ++count;
        });
        offset(i + 1) = count;
        if (count > m) m = count;
      },
      Kokkos::Max<int>(most));
  const bool overflow = most > capacity;
  if (overflow) scratch_capacity_ = most + most / 4 + 4;
  int total = 0;
  Kokkos::parallel_scan(
      "sqdem::contact::pair_scan", n + 1,
      KOKKOS_LAMBDA(const int i, int& partial, const bool final) {
        partial += offset(i);
        if (final) offset(i) = partial;
      },
      total);
  if (static_cast<int>(pairs_.extent(0)) < total)
    pairs_ = PairView("sqdem::contact::pairs", total + total / 4 + 16);
  const auto pairs = pairs_;
  if (!overflow) {
    Kokkos::parallel_for(
        "sqdem::contact::copy_pairs", n, KOKKOS_LAMBDA(const int i) {
          const int b = offset(i), count = offset(i + 1) - b;
          for (int k = 0; k < count; ++k) pairs(b + k) = CandidatePair{i, scratch(i * capacity + k)};
        });
  } else {
    Kokkos::parallel_for(
        "sqdem::contact::fill_pairs", n, KOKKOS_LAMBDA(const int i) {
          int p = offset(i);
          for_each_partner(i, [&](int j) { pairs(p++) = CandidatePair{i, j}; });
        });
  }
  num_pairs_ = total;

  if (static_cast<int>(reference_positions_.extent(0)) != n)
    reference_positions_ = Kokkos::View<Vec3*>("sqdem::contact::reference_positions", n);
  Kokkos::deep_copy(reference_positions_, positions);
  ++builds_;
  adjacency_valid_ = false;
  reset_work_ = 0;
}

}  // namespace sqdem::contact
