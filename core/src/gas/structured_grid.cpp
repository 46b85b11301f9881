#include <sqdem/gas/structured_grid.hpp>

#include <stdexcept>

namespace sqdem::gas {

std::string to_string(BoxFace f) {
  static const char* names[kNumBoxFaces] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  return names[static_cast<int>(f)];
}

StructuredGrid::StructuredGrid(const Vec3& origin, const Vec3& lengths, int nx, int ny, int nz, MPI_Comm comm)
    : origin_(origin), lengths_(lengths), n_{nx, ny, nz}, comm_(comm) {
  for (int d = 0; d < 3; ++d) {
    if (n_[d] < 1)
      throw std::invalid_argument("StructuredGrid: cell count along axis " + std::to_string(d) +
                                  " must be >= 1, got " + std::to_string(n_[d]));
    if (!(lengths_[d] > 0.0))
      throw std::invalid_argument("StructuredGrid: box length along axis " + std::to_string(d) +
                                  " must be > 0, got " + std::to_string(lengths_[d]));
    h_[d] = lengths_[d] / n_[d];
  }
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &num_ranks_);
  if (num_ranks_ > nz)
    throw std::invalid_argument(
        "StructuredGrid: " + std::to_string(num_ranks_) + " ranks but only " + std::to_string(nz) +
        " k-planes; every rank must own at least one plane (use fewer ranks or more nz)");
}

int StructuredGrid::k_begin_of(int r) const {
  const int base = n_[2] / num_ranks_;
  const int extra = n_[2] % num_ranks_;
  return r * base + (r < extra ? r : extra);
}

int StructuredGrid::owner_of_plane(int k) const {
  const int base = n_[2] / num_ranks_;
  const int extra = n_[2] % num_ranks_;
  const int split = extra * (base + 1);  // planes below this belong to the "big" ranks
  return k < split ? k / (base + 1) : extra + (k - split) / base;
}

Vec3 StructuredGrid::cell_centre(const CellIndex& c) const {
  return {origin_.x + (c.i + 0.5) * h_[0], origin_.y + (c.j + 0.5) * h_[1], origin_.z + (c.k + 0.5) * h_[2]};
}

CellIndex StructuredGrid::cell_of_global(std::int64_t g) const {
  const std::int64_t plane = plane_size();
  CellIndex c;
  c.k = static_cast<int>(g / plane);
  const std::int64_t r = g - plane * c.k;
  c.j = static_cast<int>(r / n_[0]);
  c.i = static_cast<int>(r - static_cast<std::int64_t>(n_[0]) * c.j);
  return c;
}

bool StructuredGrid::on_boundary(const CellIndex& c, BoxFace face) const {
  const int axis = axis_of(face);
  const int ijk[3] = {c.i, c.j, c.k};
  return is_upper(face) ? ijk[axis] == n_[axis] - 1 : ijk[axis] == 0;
}

std::optional<CellIndex> StructuredGrid::neighbour(const CellIndex& c, BoxFace face, bool periodic) const {
  const int axis = axis_of(face);
  int ijk[3] = {c.i, c.j, c.k};
  ijk[axis] += is_upper(face) ? 1 : -1;
  if (ijk[axis] < 0 || ijk[axis] >= n_[axis]) {
    if (!periodic) return std::nullopt;
    ijk[axis] = (ijk[axis] + n_[axis]) % n_[axis];
  }
  return CellIndex{ijk[0], ijk[1], ijk[2]};
}

}  // namespace sqdem::gas
