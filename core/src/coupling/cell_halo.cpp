#include "sqdem/coupling/cell_halo.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace sqdem::coupling {

namespace {

// Planes both [a0, a1) and [b0, b1) hold (possibly empty: end <= begin).
struct Overlap {
  int begin, end;
  int planes() const { return std::max(0, end - begin); }
};
Overlap overlap(int a0, int a1, int b0, int b1) { return {std::max(a0, b0), std::min(a1, b1)}; }

// Doubles of `counts` not meant for `self`.
std::int64_t sent_elsewhere(const std::vector<int>& counts, int self) {
  std::int64_t n = 0;
  for (std::size_t r = 0; r < counts.size(); ++r)
    if (static_cast<int>(r) != self) n += counts[r];
  return n;
}

}  // namespace

CellHalo::CellHalo(const gas::StructuredGrid& grid, bool replicated_particles)
    : comm_(grid.comm()),
      rank_(grid.rank()),
      ranks_(grid.num_ranks()),
      plane_(static_cast<std::int64_t>(grid.nx()) * grid.ny()),
      nz_(grid.nz()),
      replicated_(replicated_particles) {
  for (int r = 0; r <= ranks_; ++r) slab_.push_back(grid.k_begin_of(r));
  window_.assign(static_cast<std::size_t>(2 * ranks_), 0);
  for (int r = 0; r < ranks_; ++r) window_[static_cast<std::size_t>(2 * r + 1)] = nz_;
}

void CellHalo::set_window(int k0, int k1) {
  if (replicated_) return;
  if (k0 < 0 || k1 > nz_ || k0 > k1)
    throw std::invalid_argument("CellHalo: window of planes [" + std::to_string(k0) + ", " + std::to_string(k1) +
                                ") outside the grid's " + std::to_string(nz_));
  const int mine[2] = {k0, k1};
  MPI_Allgather(mine, 2, MPI_INT, window_.data(), 2, MPI_INT, comm_);
}

void CellHalo::owned_to_window(const double* owned, int per, double* window) const {
  const std::int64_t cell = plane_ * per;  // doubles per plane
  std::vector<int> send(static_cast<std::size_t>(ranks_)), sdispl(send.size()), recv(send.size()),
      rdispl(send.size());
  std::vector<double> buffer;
  for (int q = 0; q < ranks_; ++q) {
    // My slab's planes in q's window, packed in q order (they may overlap each other).
    const Overlap o = overlap(slab_begin(rank_), slab_end(rank_), window_[static_cast<std::size_t>(2 * q)],
                              window_[static_cast<std::size_t>(2 * q + 1)]);
    sdispl[static_cast<std::size_t>(q)] = static_cast<int>(buffer.size());
    send[static_cast<std::size_t>(q)] = static_cast<int>(o.planes() * cell);
    if (o.planes() > 0)
      buffer.insert(buffer.end(), owned + (o.begin - slab_begin(rank_)) * cell, owned + (o.end - slab_begin(rank_)) * cell);
    // r's slab in my window: disjoint ranges of it, received in place.
    const Overlap in = overlap(slab_begin(q), slab_end(q), window_begin(), window_end());
    recv[static_cast<std::size_t>(q)] = static_cast<int>(in.planes() * cell);
    rdispl[static_cast<std::size_t>(q)] = static_cast<int>(std::max(0, in.begin - window_begin()) * cell);
  }
  if (ranks_ == 1) {
    std::copy(buffer.begin(), buffer.end(), window);
    return;
  }
  bytes_sent_ += 8.0 * static_cast<double>(sent_elsewhere(send, rank_));
  MPI_Alltoallv(buffer.data(), send.data(), sdispl.data(), MPI_DOUBLE, window, recv.data(), rdispl.data(),
                MPI_DOUBLE, comm_);
}

void CellHalo::sum_window_to_owned(const double* window, int per, double* owned) const {
  const std::int64_t cell = plane_ * per;
  const std::int64_t owned_doubles = (slab_end(rank_) - slab_begin(rank_)) * cell;
  if (replicated_) {  // every window is the whole grid: the own slab of it
    std::copy(window + slab_begin(rank_) * cell, window + slab_end(rank_) * cell, owned);
    return;
  }
  std::vector<int> send(static_cast<std::size_t>(ranks_)), sdispl(send.size()), recv(send.size()),
      rdispl(send.size());
  int received = 0;
  for (int q = 0; q < ranks_; ++q) {
    // My window's planes in q's slab: disjoint ranges of the window.
    const Overlap o = overlap(window_begin(), window_end(), slab_begin(q), slab_end(q));
    send[static_cast<std::size_t>(q)] = static_cast<int>(o.planes() * cell);
    sdispl[static_cast<std::size_t>(q)] = static_cast<int>(std::max(0, o.begin - window_begin()) * cell);
    // q's window in my slab (they overlap each other): one buffer per sender.
    const Overlap in = overlap(window_[static_cast<std::size_t>(2 * q)], window_[static_cast<std::size_t>(2 * q + 1)],
                               slab_begin(rank_), slab_end(rank_));
    recv[static_cast<std::size_t>(q)] = static_cast<int>(in.planes() * cell);
    rdispl[static_cast<std::size_t>(q)] = received;
    received += recv[static_cast<std::size_t>(q)];
  }
  std::vector<double> buffer(static_cast<std::size_t>(received));
  if (ranks_ == 1) {
    std::copy(window, window + send[0], buffer.begin());
  } else {
    bytes_sent_ += 8.0 * static_cast<double>(sent_elsewhere(send, rank_));
    MPI_Alltoallv(window, send.data(), sdispl.data(), MPI_DOUBLE, buffer.data(), recv.data(), rdispl.data(),
                  MPI_DOUBLE, comm_);
  }
  // The sums in rank order, the same on every rank count that gives the same windows.
  std::fill(owned, owned + owned_doubles, 0.0);
  for (int q = 0; q < ranks_; ++q) {
    const Overlap in = overlap(window_[static_cast<std::size_t>(2 * q)], window_[static_cast<std::size_t>(2 * q + 1)],
                               slab_begin(rank_), slab_end(rank_));
    if (in.planes() <= 0) continue;
    double* to = owned + (in.begin - slab_begin(rank_)) * cell;
    const double* from = buffer.data() + rdispl[static_cast<std::size_t>(q)];
    for (std::int64_t k = 0; k < in.planes() * cell; ++k) to[k] += from[k];
  }
}

}  // namespace sqdem::coupling
