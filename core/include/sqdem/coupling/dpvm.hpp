#pragma once
// Divided particle volume method (DPVM, paper eqs. 18-20).
//
// Every shape's body-frame bounding box [-a, a] x [-b, b] x [-c, c] is cut
// into Nx x Ny x Nz sub-boxes; the N_in sub-box centres inside the particle
// (eq. 4) are kept. Each step they are placed in the world with the
// particle's position and orientation and sorted into gas cells; particle i
// gives cell j the weight w_ij = N_ij / N_in (eq. 20). Every kept point
// carries V_p / N_in, so the solid volume a particle puts on the grid is V_p
// exactly, whatever the sub-box count (the count only controls how finely it
// is spread). The same weights map particle forces to cells (eq. 19) and
// interpolate cell fields to particles (their weighted mean), which makes
// the two mappings adjoint: sum_j w_ij F_j equals the force sum of the
// particles it came from, so momentum exchange conserves to round-off.
//
// Points outside the grid: periodic directions wrap; in the others the point
// is put in the boundary cell (a particle pressed against a wall keeps all
// its volume inside the domain). Those points are counted.
//
// Storage: per particle its distinct cells with their weights (usually 1-8
// entries, so spreads and gathers cost a few operations per particle, not
// one per point). A particle whose bounding box lies in one cell gets that
// cell with weight 1 without visiting its points. Spheres skip the rotation
// (their volume mapping must not depend on an orientation).
#include <Kokkos_Core.hpp>
#include <array>
#include <cstdint>
#include <utility>

#include "sqdem/dem/particle_state.hpp"
#include "sqdem/dem/shape_table.hpp"
#include "sqdem/math/vec3.hpp"

namespace sqdem::coupling {

// The gas grid as the particle side sees it: all cells, global index
// g = i + nx (j + ny k).
struct GridGeometry {
  Vec3 origin;   // lower corner [m]
  Vec3 spacing;  // cell edge lengths [m]
  int cells[3] = {1, 1, 1};
  bool periodic[3] = {false, false, false};
  std::int64_t num_cells() const { return static_cast<std::int64_t>(cells[0]) * cells[1] * cells[2]; }
  double cell_volume() const { return spacing.x * spacing.y * spacing.z; }
  // Cell holding world point x (wrapped or clamped as described above);
  // `outside` is set when the point was outside a non-periodic side.
  KOKKOS_INLINE_FUNCTION int cell_of(const Vec3& x, bool& outside) const {
    outside = false;
    const int i = axis_index(0, x[0], outside), j = axis_index(1, x[1], outside),
              k = axis_index(2, x[2], outside);
    return cell_index(i, j, k);
  }
  // Cell index along axis d of coordinate xd, wrapped or clamped as above
  // (sets `outside` when clamped, never clears it).
  KOKKOS_INLINE_FUNCTION int axis_index(const int d, const double xd, bool& outside) const {
    int k = static_cast<int>(std::floor((xd - origin[d]) / spacing[d]));
    if (periodic[d]) {
      if (k < 0 || k >= cells[d]) {  // the integer division only off the grid
        k %= cells[d];
        if (k < 0) k += cells[d];
      }
    } else if (k < 0) {
      k = 0;
      outside = true;
    } else if (k >= cells[d]) {
      k = cells[d] - 1;
      outside = true;
    }
    return k;
  }
  KOKKOS_INLINE_FUNCTION int cell_index(const int i, const int j, const int k) const {
    return i + cells[0] * (j + cells[1] * k);
  }
};

class DpvmMap {
 public:
  // sub_boxes: Nx, Ny, Nz >= 1 per shape bounding box. Throws
  // std::invalid_argument when a shape keeps no sub-box centre.
  DpvmMap(const GridGeometry& grid, const dem::ShapeTable& shapes, std::array<int, 3> sub_boxes);

  // Sorts every particle's points into cells (call after particles moved).
  // With `mapped` (one flag per particle; empty: all), only those particles
  // are: the others have no cells (they spread nothing, gather zero). A rank
  // of a distributed run maps its own particles, not its ghost copies.
  void update(const dem::ParticleState& state, Kokkos::View<const bool*> mapped = {});

  // The cells of the last update()'s entries: [first, last + 1) in global
  // index, empty (0, 0) without any.
  std::pair<int, int> cell_range() const;
  // The per-cell views below hold the cells [first, first + extent) (a rank
  // of a distributed run: the window its own particles touch, which must
  // hold cell_range()); 0, the default: every cell of the grid.
  void set_cell_window(int first) { window_first_ = first; }
  int cell_window() const { return window_first_; }
  // Per cell: sum_i w_ij V_p,i [m^3] (eq. 18 before dividing by V_cell).
  void solid_volume(Kokkos::View<double*> per_cell) const;
  // Per cell: sum_i w_ij value_i (eq. 19 before dividing by V_cell). The
  // output is zeroed first.
  void spread(Kokkos::View<const double*> per_particle, Kokkos::View<double*> per_cell) const;
  void spread(Kokkos::View<const Vec3*> per_particle, Kokkos::View<Vec3*> per_cell) const;
  // Per particle: sum_j w_ij field_j (the weighted mean over its cells).
  void gather(Kokkos::View<const double*> per_cell, Kokkos::View<double*> per_particle) const;
  void gather(Kokkos::View<const Vec3*> per_cell, Kokkos::View<Vec3*> per_particle) const;

  const GridGeometry& grid() const { return grid_; }
  // Kept points of shape s (N_in of eq. 20).
  int points_of_shape(int s) const;
  // Points that fell outside a non-periodic side in the last update().
  long outside_points() const { return outside_; }
  std::size_t particles() const {
    return particle_offset_.extent(0) == 0 ? 0 : particle_offset_.extent(0) - 1;
  }

 private:
  GridGeometry grid_;
  Kokkos::View<Vec3*> body_points_;   // all shapes' kept points, body frame
  Kokkos::View<int*> shape_offset_;   // shape s: points [offset(s), offset(s+1))
  Kokkos::View<double*> volume_;      // per shape V_p
  Kokkos::View<double*> reach_;       // per shape bounding radius [m]
  Kokkos::View<bool*> sphere_;        // per shape: a = b = c, n1 = n2 = 2
  Kokkos::View<bool*> inside_reach_;  // per shape: every kept point below the bounding radius
  // Per particle: entries [particle_offset(i), particle_offset(i) + entries(i))
  // of (cell, weight); the slots reserved per particle are its point count.
  Kokkos::View<std::int64_t*> particle_offset_;
  Kokkos::View<int*> entries_;
  Kokkos::View<int*> entry_cell_;
  Kokkos::View<double*> entry_weight_;
  Kokkos::View<double*> particle_volume_;
  long outside_ = 0;
  int window_first_ = 0;
};

}  // namespace sqdem::coupling
