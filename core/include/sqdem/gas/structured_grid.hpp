#pragma once
// Uniform Cartesian cell-centred grid over a box, decomposed over an MPI
// communicator in slabs of whole k-planes (z is vertical, DESIGN.md).
//
// Indexing:
//  - global cell index g = i + nx * (j + ny * k)   (i fastest, then j, then k);
//  - each rank owns the k-planes [k_begin(), k_end()), so its cells are the
//    contiguous global range [owned_global_begin(), owned_global_end());
//  - local index l = g - owned_global_begin() = i + nx * (j + ny * (k - k_begin())).
// Slabs are balanced: the first nz % P ranks own one plane more than the rest.
// Constructing a grid with fewer k-planes than ranks is an error.
//
// The grid stores the MPI_Comm handle it was given (no duplicate); the caller
// keeps the communicator alive for the grid's lifetime.
#include <mpi.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include <sqdem/math/vec3.hpp>

namespace sqdem::gas {

// Grid-cell coordinates; k is always the GLOBAL plane index.
struct CellIndex {
  int i = 0, j = 0, k = 0;
  friend bool operator==(const CellIndex& a, const CellIndex& b) {
    return a.i == b.i && a.j == b.j && a.k == b.k;
  }
};

// The six faces of the box (and of a cell), in the order x-, x+, y-, y+, z-, z+.
enum class BoxFace : int { x_minus = 0, x_plus = 1, y_minus = 2, y_plus = 3, z_minus = 4, z_plus = 5 };
inline constexpr int kNumBoxFaces = 6;
// Axis 0, 1, 2 (x, y, z) a face is normal to, and whether it is the high side.
constexpr int axis_of(BoxFace f) { return static_cast<int>(f) / 2; }
constexpr bool is_upper(BoxFace f) { return static_cast<int>(f) % 2 == 1; }
constexpr BoxFace face_of(int axis, bool upper) { return static_cast<BoxFace>(2 * axis + (upper ? 1 : 0)); }
std::string to_string(BoxFace f);  // "x-", "x+", ...

class StructuredGrid {
 public:
  // origin: lower corner of the box [m]; lengths: box edge lengths [m] (> 0);
  // nx, ny, nz >= 1 cells per direction. Throws std::invalid_argument on bad
  // sizes or when the communicator has more ranks than k-planes.
  StructuredGrid(const Vec3& origin, const Vec3& lengths, int nx, int ny, int nz, MPI_Comm comm);

  // --- geometry ---
  const Vec3& origin() const { return origin_; }
  const Vec3& lengths() const { return lengths_; }
  int cells(int axis) const { return n_[axis]; }
  int nx() const { return n_[0]; }
  int ny() const { return n_[1]; }
  int nz() const { return n_[2]; }
  double spacing(int axis) const { return h_[axis]; }
  Vec3 spacing() const { return {h_[0], h_[1], h_[2]}; }
  double cell_volume() const { return h_[0] * h_[1] * h_[2]; }
  // Area of a cell face normal to `axis`.
  double face_area(int axis) const { return cell_volume() / h_[axis]; }
  Vec3 cell_centre(const CellIndex& c) const;
  std::int64_t num_global_cells() const { return static_cast<std::int64_t>(n_[0]) * n_[1] * n_[2]; }

  // --- decomposition ---
  MPI_Comm comm() const { return comm_; }
  int rank() const { return rank_; }
  int num_ranks() const { return num_ranks_; }
  int k_begin() const { return k_begin_of(rank_); }
  int k_end() const { return k_begin_of(rank_ + 1); }
  // First k-plane owned by rank r (r == num_ranks() gives nz).
  int k_begin_of(int r) const;
  // Rank owning k-plane k (0 <= k < nz).
  int owner_of_plane(int k) const;
  int owner_of(const CellIndex& c) const { return owner_of_plane(c.k); }
  std::int64_t num_owned_cells() const { return plane_size() * (k_end() - k_begin()); }
  std::int64_t owned_global_begin() const { return plane_size() * k_begin(); }
  std::int64_t owned_global_end() const { return plane_size() * k_end(); }
  bool is_owned(const CellIndex& c) const { return c.k >= k_begin() && c.k < k_end(); }

  // --- index maps ---
  std::int64_t global_index(const CellIndex& c) const {
    return c.i + static_cast<std::int64_t>(n_[0]) * (c.j + static_cast<std::int64_t>(n_[1]) * c.k);
  }
  CellIndex cell_of_global(std::int64_t g) const;
  // Local index of an OWNED cell (caller ensures is_owned(c)).
  std::int64_t local_index(const CellIndex& c) const { return global_index(c) - owned_global_begin(); }
  CellIndex cell_of_local(std::int64_t l) const { return cell_of_global(l + owned_global_begin()); }
  std::int64_t global_of_local(std::int64_t l) const { return l + owned_global_begin(); }

  // Neighbour of c across `face`. At the box boundary: wraps around when
  // `periodic` is true, otherwise returns nullopt. The neighbour may be owned
  // by another rank (see owner_of).
  std::optional<CellIndex> neighbour(const CellIndex& c, BoxFace face, bool periodic) const;
  // True when c lies on the given face of the box.
  bool on_boundary(const CellIndex& c, BoxFace face) const;

 private:
  std::int64_t plane_size() const { return static_cast<std::int64_t>(n_[0]) * n_[1]; }

  Vec3 origin_, lengths_;
  std::array<int, 3> n_{};
  std::array<double, 3> h_{};
  MPI_Comm comm_;
  int rank_ = 0, num_ranks_ = 1;
};

}  // namespace sqdem::gas
