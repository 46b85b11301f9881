// ObserverComm by MPI_Allreduce and the byte exchange of the particle
// migration (parallel::exchange_bytes).
#include "sqdem/sim/mpi_observer_comm.hpp"

#include <limits>
#include <stdexcept>

#include "sqdem/parallel/particle_exchange.hpp"

namespace sqdem::sim {

MpiObserverComm::MpiObserverComm(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &ranks_);
}

void MpiObserverComm::reduce(void* values, std::size_t n, MPI_Datatype type, MPI_Op op) const {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::length_error("ObserverComm: an array of more than 2^31 - 1 values");
  // Every rank calls, also with n == 0, so the calls stay matched.
  MPI_Allreduce(MPI_IN_PLACE, values, static_cast<int>(n), type, op, comm_);
}

void MpiObserverComm::sum(double* v, std::size_t n) const { reduce(v, n, MPI_DOUBLE, MPI_SUM); }
void MpiObserverComm::sum(long* v, std::size_t n) const { reduce(v, n, MPI_LONG, MPI_SUM); }
void MpiObserverComm::min(double* v, std::size_t n) const { reduce(v, n, MPI_DOUBLE, MPI_MIN); }
void MpiObserverComm::max(double* v, std::size_t n) const { reduce(v, n, MPI_DOUBLE, MPI_MAX); }
void MpiObserverComm::min(long* v, std::size_t n) const { reduce(v, n, MPI_LONG, MPI_MIN); }
void MpiObserverComm::max(long* v, std::size_t n) const { reduce(v, n, MPI_LONG, MPI_MAX); }

std::vector<std::vector<unsigned char>> MpiObserverComm::exchange(
    const std::vector<std::vector<unsigned char>>& to_rank) const {
  if (to_rank.size() != static_cast<std::size_t>(ranks_))
    throw std::invalid_argument("ObserverComm::exchange: one list per rank expected");
  std::vector<std::vector<char>> send(to_rank.size());
  for (std::size_t r = 0; r < to_rank.size(); ++r) send[r].assign(to_rank[r].begin(), to_rank[r].end());
  std::vector<std::vector<unsigned char>> out;
  for (const auto& b : parallel::exchange_bytes(send, comm_)) out.emplace_back(b.begin(), b.end());
  return out;
}

}  // namespace sqdem::sim
