#pragma once
// How an observer reaches the other MPI ranks of a run, without MPI headers
// or an MPI link in the plugin. On N ranks each rank's ParticleFrame holds
// only the particles it owns, so an observer reduces over the ranks what it
// needs: sums, minima and maxima of arrays (counts and sums per sampling
// cell, a discharged mass), and records routed to chosen ranks (state that
// follows particles by id, e.g. a rendezvous on rank id % ranks()).
//
// Every call is collective: every rank makes the same calls in the same
// order with the same array lengths (an observer's calls must not depend on
// what its own rank holds). `sqdem analyze` and unit tests use one rank
// (one_rank_comm()), where the reductions do nothing and routing returns
// what was sent to rank 0.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace sqdem {

class ObserverComm {
 public:
  virtual ~ObserverComm() = default;
  virtual int ranks() const = 0;
  virtual int rank() const = 0;
  // Rank 0 writes monitors/<name>.csv and its results are the summary's.
  bool is_root() const { return rank() == 0; }

  // In place over every rank; every rank gets the result.
  virtual void sum(double* values, std::size_t n) const = 0;
  virtual void sum(long* values, std::size_t n) const = 0;
  virtual void min(double* values, std::size_t n) const = 0;
  virtual void max(double* values, std::size_t n) const = 0;
  virtual void min(long* values, std::size_t n) const = 0;
  virtual void max(long* values, std::size_t n) const = 0;

  // to_rank[r] goes to rank r (to_rank.size() == ranks(), this rank
  // included); returns what every rank sent here, indexed by source rank.
  virtual std::vector<std::vector<unsigned char>> exchange(
      const std::vector<std::vector<unsigned char>>& to_rank) const = 0;

  double sum(double v) const { return reduced(v, &ObserverComm::sum); }
  long sum(long v) const { return reduced(v, &ObserverComm::sum); }
  double min(double v) const { return reduced(v, &ObserverComm::min); }
  double max(double v) const { return reduced(v, &ObserverComm::max); }
  long min(long v) const { return reduced(v, &ObserverComm::min); }
  long max(long v) const { return reduced(v, &ObserverComm::max); }
  void sum(std::vector<double>& v) const { sum(v.data(), v.size()); }
  void sum(std::vector<long>& v) const { sum(v.data(), v.size()); }

  // The rank that keeps the state of particle `id` (a rendezvous that does
  // not move with the particle).
  int home_of(std::int64_t id) const { return static_cast<int>(id % ranks()); }

  // Trivially copyable records to chosen ranks: what arrived here, in the
  // order of the source ranks and, within one, as sent.
  template <class Record>
  std::vector<Record> route(const std::vector<std::vector<Record>>& to_rank) const {
    static_assert(std::is_trivially_copyable_v<Record>, "route() copies records as bytes");
    if (to_rank.size() != static_cast<std::size_t>(ranks()))
      throw std::invalid_argument("ObserverComm::route: one list per rank expected");
    std::vector<std::vector<unsigned char>> bytes(to_rank.size());
    for (std::size_t r = 0; r < to_rank.size(); ++r) {
      bytes[r].resize(to_rank[r].size() * sizeof(Record));
      if (!bytes[r].empty()) std::memcpy(bytes[r].data(), to_rank[r].data(), bytes[r].size());
    }
    std::vector<Record> out;
    for (const auto& b : exchange(bytes)) {
      const std::size_t at = out.size();
      out.resize(at + b.size() / sizeof(Record));
      if (!b.empty()) std::memcpy(static_cast<void*>(out.data() + at), b.data(), b.size());
    }
    return out;
  }

 private:
  template <class T>
  T reduced(T v, void (ObserverComm::*op)(T*, std::size_t) const) const {
    (this->*op)(&v, 1);
    return v;
  }
};

// One rank: `sqdem analyze`, unit tests, and a run on one rank.
class OneRankComm final : public ObserverComm {
 public:
  using ObserverComm::max;  // the helpers for one value and for vectors
  using ObserverComm::min;
  using ObserverComm::sum;
  int ranks() const override { return 1; }
  int rank() const override { return 0; }
  void sum(double*, std::size_t) const override {}
  void sum(long*, std::size_t) const override {}
  void min(double*, std::size_t) const override {}
  void max(double*, std::size_t) const override {}
  void min(long*, std::size_t) const override {}
  void max(long*, std::size_t) const override {}
  std::vector<std::vector<unsigned char>> exchange(
      const std::vector<std::vector<unsigned char>>& to_rank) const override {
    return to_rank;
  }
};

inline const ObserverComm& one_rank_comm() {
  static const OneRankComm comm;
  return comm;
}

}  // namespace sqdem
