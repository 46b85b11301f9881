#pragma once
// Sub-domains of the particles, one per MPI rank (issue 16, docs/distributed-dem.md):
// axis-aligned boxes from Zoltan2's multi-jagged geometric partitioner (a
// recursive coordinate bisection that may cut a level into more than two),
// weighted by particle count. A particle is owned by the rank whose box
// holds its centre. The boxes tile all of space (the outer ones reach to
// +-infinity), so every centre has exactly one owner.
//
// Zoltan2 headers stay in particle_partition.cpp (compile cost).
#include <mpi.h>

#include <vector>

#include "sqdem/math/vec3.hpp"
#include "sqdem/observer.hpp"

namespace sqdem::parallel {

struct SubDomain {
  Vec3 lower, upper;  // centres x with lower <= x < upper are owned (may be +-infinite)
};

class ParticlePartition {
 public:
  // One box per rank of `comm` (collective). `local_centres` are this rank's
  // share of the points to balance (any split of them over the ranks gives
  // the same boxes up to Zoltan2's own tie-breaking); `box` is the domain.
  static ParticlePartition from_centres(const std::vector<Vec3>& local_centres, const Box& box,
                                        MPI_Comm comm);
  // Boxes given directly (tests, or a partition read back).
  ParticlePartition(std::vector<SubDomain> domains, const Box& box);

  int parts() const { return static_cast<int>(domains_.size()); }
  const SubDomain& domain(int part) const { return domains_[static_cast<std::size_t>(part)]; }
  // The part whose box holds x (ties on a shared face go to the upper box).
  int owner(const Vec3& x) const;
  // The shortest distance from x to part's box, over the periodic images of
  // x in the domain's periodic directions.
  double distance(const Vec3& x, int part) const;

 private:
  std::vector<SubDomain> domains_;
  Box box_;
};

}  // namespace sqdem::parallel
