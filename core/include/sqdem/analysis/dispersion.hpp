#pragma once
// Solid dispersion coefficients (paper eqs. 25-26, DESIGN.md reading: r_i0
// is the position at the start of the window, positions unwrapped across
// periodic boundaries):
//   D_k = 1/N_p sum_i (r_ik(t) - r_ik(t - dt))^2 / (2 dt),  k = x, y, z,
// over the N_p particles (matched by global id) present at both ends of the
// window. With `subtract_mean_drift` the mean displacement over those
// particles is removed first,
//   D_k = 1/N_p sum_i (dr_ik - <dr_k>)^2 / (2 dt),
// so a bulk translation U adds nothing (otherwise it adds U_k^2 dt / 2 plus
// the cross term U_k <dr_k>); for a pure random walk that estimator is
// biased low by the factor (N_p - 1)/N_p.
#include <Kokkos_Core.hpp>
#include <cstddef>
#include <cstdint>

#include "sqdem/math/vec3.hpp"
#include "sqdem/observer.hpp"

namespace sqdem::analysis {

// Unwrapped positions at one time, sorted by global id.
struct PositionSnapshot {
  double time = 0.0;
  Kokkos::View<std::int64_t*, Kokkos::HostSpace> id;
  Kokkos::View<double* [3], Kokkos::HostSpace> position;
  std::size_t size() const { return id.extent(0); }
};

// x + image * L per axis (image counters as given; an empty image view
// means the positions are unwrapped already). Throws std::invalid_argument
// on a duplicated id.
PositionSnapshot unwrapped_snapshot(const ParticleFrame& frame);

struct DispersionResult {
  Vec3 coefficient{0, 0, 0};        // D_x, D_y, D_z [m^2/s]
  Vec3 mean_displacement{0, 0, 0};  // <dr> over the matched particles [m]
  std::size_t particles = 0;        // N_p: ids present at both ends
  double dt = 0.0;                  // end.time - start.time [s]
};

// Throws std::invalid_argument unless end.time > start.time. With no
// common particle the coefficients are NaN.
DispersionResult dispersion_coefficients(const PositionSnapshot& start, const PositionSnapshot& end,
                                         bool subtract_mean_drift);
// The same over the ranks of `comm` (collective): each rank holds both ends
// of the ids it keeps (e.g. routed to ObserverComm::home_of), the sums over
// the matched pairs are added over the ranks. On one rank the same numbers
// as above.
DispersionResult dispersion_coefficients(const PositionSnapshot& start, const PositionSnapshot& end,
                                         bool subtract_mean_drift, const ObserverComm& comm);

}  // namespace sqdem::analysis
