// Dispersion coefficients: ids matched by a merge of two id-sorted
// snapshots, then reductions over the matched pairs (and over the ranks).
#include "sqdem/analysis/dispersion.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace sqdem::analysis {

PositionSnapshot unwrapped_snapshot(const ParticleFrame& frame) {
  const std::size_t n = frame.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return frame.id(a) < frame.id(b); });
  PositionSnapshot s;
  s.time = frame.time;
  s.id = Kokkos::View<std::int64_t*, Kokkos::HostSpace>("snapshot_id", n);
  s.position = Kokkos::View<double* [3], Kokkos::HostSpace>("snapshot_position", n);
  const bool has_image = frame.image.extent(0) == n && n > 0;
  const Vec3 length = frame.box.length();
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = order[j];
    s.id(j) = frame.id(i);
    if (j > 0 && s.id(j) == s.id(j - 1))
      throw std::invalid_argument("particle id " + std::to_string(s.id(j)) +
                                  " appears twice in the frame at t = " + std::to_string(frame.time) + " s");
    for (int k = 0; k < 3; ++k)
      s.position(j, k) = frame.position(i, k) + (has_image ? frame.image(i, k) * length[k] : 0.0);
  }
  return s;
}

DispersionResult dispersion_coefficients(const PositionSnapshot& start, const PositionSnapshot& end,
                                         bool subtract_mean_drift) {
  return dispersion_coefficients(start, end, subtract_mean_drift, one_rank_comm());
}

DispersionResult dispersion_coefficients(const PositionSnapshot& start, const PositionSnapshot& end,
                                         bool subtract_mean_drift, const ObserverComm& comm) {
  using Exec = Kokkos::DefaultHostExecutionSpace;
  DispersionResult r;
  r.dt = end.time - start.time;
  if (!(r.dt > 0.0))
    throw std::invalid_argument(
        "dispersion window must have positive length (start t = " + std::to_string(start.time) +
        " s, end t = " + std::to_string(end.time) + " s)");

  // Merge join on sorted ids: pairs (index in start, index in end).
  std::vector<std::size_t> from, to;
  from.reserve(std::min(start.size(), end.size()));
  to.reserve(from.capacity());
  for (std::size_t a = 0, b = 0; a < start.size() && b < end.size();) {
    if (start.id(a) < end.id(b))
      ++a;
    else if (end.id(b) < start.id(a))
      ++b;
    else {
      from.push_back(a++);
      to.push_back(b++);
    }
  }
  const std::size_t n = from.size();
  const long n_all = comm.sum(static_cast<long>(n));
  r.particles = static_cast<std::size_t>(n_all);
  if (n_all == 0) {  // the same on every rank
    const double nan = std::numeric_limits<double>::quiet_NaN();
    r.coefficient = {nan, nan, nan};
    r.mean_displacement = {nan, nan, nan};
    return r;
  }
  // The sums below run on every rank (collective), also with no pair here.
  Kokkos::View<const std::size_t*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> i0(from.data(),
                                                                                                  n),
      i1(to.data(), n);
  const auto r0 = start.position;
  const auto r1 = end.position;

  double sx = 0, sy = 0, sz = 0;
  Kokkos::parallel_reduce(
      "dispersion_mean", Kokkos::RangePolicy<Exec>(0, n),
      KOKKOS_LAMBDA(const std::size_t p, double& ax, double& ay, double& az) {
        ax += r1(i1(p), 0) - r0(i0(p), 0);
        ay += r1(i1(p), 1) - r0(i0(p), 1);
        az += r1(i1(p), 2) - r0(i0(p), 2);
      },
      sx, sy, sz);
  double sums[3] = {sx, sy, sz};
  comm.sum(sums, 3);
  sx = sums[0], sy = sums[1], sz = sums[2];
  const double inv_n = 1.0 / static_cast<double>(n_all);
  r.mean_displacement = {sx * inv_n, sy * inv_n, sz * inv_n};
  const Vec3 shift = subtract_mean_drift ? r.mean_displacement : Vec3{0, 0, 0};

  double qx = 0, qy = 0, qz = 0;
  Kokkos::parallel_reduce(
      "dispersion_square", Kokkos::RangePolicy<Exec>(0, n),
      KOKKOS_LAMBDA(const std::size_t p, double& ax, double& ay, double& az) {
        const double dx = r1(i1(p), 0) - r0(i0(p), 0) - shift.x;
        const double dy = r1(i1(p), 1) - r0(i0(p), 1) - shift.y;
        const double dz = r1(i1(p), 2) - r0(i0(p), 2) - shift.z;
        ax += dx * dx;
        ay += dy * dy;
        az += dz * dz;
      },
      qx, qy, qz);
  double squares[3] = {qx, qy, qz};
  comm.sum(squares, 3);
  qx = squares[0], qy = squares[1], qz = squares[2];
  const double scale = inv_n / (2.0 * r.dt);
  r.coefficient = {qx * scale, qy * scale, qz * scale};
  return r;
}

}  // namespace sqdem::analysis
