#pragma once
// The observers' ObserverComm over an MPI communicator: the run loop starts
// every observer with one, so plugins reduce over ranks without MPI headers
// (not part of the plugin API).
#include <mpi.h>

#include "sqdem/plugin/observer_comm.hpp"

namespace sqdem::sim {

class MpiObserverComm final : public ObserverComm {
 public:
  explicit MpiObserverComm(MPI_Comm comm);
  using ObserverComm::max;  // the helpers for one value and for vectors
  using ObserverComm::min;
  using ObserverComm::sum;
  int ranks() const override { return ranks_; }
  int rank() const override { return rank_; }
  void sum(double* values, std::size_t n) const override;
  void sum(long* values, std::size_t n) const override;
  void min(double* values, std::size_t n) const override;
  void max(double* values, std::size_t n) const override;
  void min(long* values, std::size_t n) const override;
  void max(long* values, std::size_t n) const override;
  std::vector<std::vector<unsigned char>> exchange(
      const std::vector<std::vector<unsigned char>>& to_rank) const override;

 private:
  void reduce(void* values, std::size_t n, MPI_Datatype type, MPI_Op op) const;
  MPI_Comm comm_;
  int rank_ = 0, ranks_ = 1;
};

}  // namespace sqdem::sim
