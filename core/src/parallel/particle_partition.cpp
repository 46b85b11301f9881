#include "sqdem/parallel/particle_partition.hpp"

#include <Teuchos_DefaultMpiComm.hpp>
#include <Teuchos_ParameterList.hpp>
#include <Zoltan2_BasicVectorAdapter.hpp>
#include <Zoltan2_PartitioningProblem.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sqdem::parallel {

namespace {

using Types = Zoltan2::BasicUserTypes<double, int, long long>;
using Adapter = Zoltan2::BasicVectorAdapter<Types>;

}  // namespace

ParticlePartition ParticlePartition::from_centres(const std::vector<Vec3>& local_centres, const Box& box,
                                                  MPI_Comm comm) {
  int ranks = 1, rank = 0;
  MPI_Comm_size(comm, &ranks);
  MPI_Comm_rank(comm, &rank);
  const double inf = std::numeric_limits<double>::infinity();
  if (ranks == 1) return ParticlePartition({SubDomain{{-inf, -inf, -inf}, {inf, inf, inf}}}, box);
  const std::size_t n = local_centres.size();
  // Global ids of the points: this rank's offset plus the local index.
  long long count = static_cast<long long>(n), offset = 0;
  MPI_Exscan(&count, &offset, 1, MPI_LONG_LONG, MPI_SUM, comm);
  if (rank == 0) offset = 0;
  std::vector<long long> gids(n);
  std::vector<double> x(n), y(n), z(n);
  for (std::size_t i = 0; i < n; ++i) {
    gids[i] = offset + static_cast<long long>(i);
    x[i] = local_centres[i].x;
    y[i] = local_centres[i].y;
    z[i] = local_centres[i].z;
  }
  Adapter adapter(static_cast<int>(n), n ? gids.data() : nullptr, n ? x.data() : nullptr,
                  n ? y.data() : nullptr, n ? z.data() : nullptr, 1, 1, 1);
  Teuchos::ParameterList params("sqdem particle partition");
  params.set("algorithm", "multijagged");
  params.set("num_global_parts", ranks);
  params.set("imbalance_tolerance", 1.05);
  params.set("mj_keep_part_boxes", true);  // the boxes decide ownership of centres not partitioned here
  const Teuchos::RCP<const Teuchos::Comm<int>> tcomm = Teuchos::rcp(new Teuchos::MpiComm<int>(comm));
  Zoltan2::PartitioningProblem<Adapter> problem(&adapter, &params, tcomm);
  problem.solve();
  const auto& boxes = problem.getSolution().getPartBoxesView();
  if (static_cast<int>(boxes.size()) != ranks)
    throw std::runtime_error("Zoltan2 multi-jagged returned " + std::to_string(boxes.size()) + " boxes for " +
                             std::to_string(ranks) + " ranks");
  std::vector<SubDomain> domains(static_cast<std::size_t>(ranks));
  for (const auto& b : boxes) {
    const int part = b.getpId();
    if (part < 0 || part >= ranks)
      throw std::runtime_error("Zoltan2 returned a box of part " + std::to_string(part));
    const double* lo = b.getlmins();
    const double* hi = b.getlmaxs();
    // Zoltan2 marks the open outer faces with the largest double.
    auto open = [&](double v, double s) {
      return std::abs(v) >= 0.5 * std::numeric_limits<double>::max() ? s * inf : v;
    };
    domains[static_cast<std::size_t>(part)] = SubDomain{{open(lo[0], -1), open(lo[1], -1), open(lo[2], -1)},
                                                        {open(hi[0], 1), open(hi[1], 1), open(hi[2], 1)}};
  }
  // The boxes tile the points' bounding box; its outer faces open to
  // infinity, so that every centre, also one beyond the points, has a box.
  for (int k = 0; k < 3; ++k) {
    double lo = inf, hi = -inf;
    for (const auto& d : domains) {
      lo = std::min(lo, d.lower[k]);
      hi = std::max(hi, d.upper[k]);
    }
    for (auto& d : domains) {
      if (d.lower[k] == lo) d.lower[k] = -inf;
      if (d.upper[k] == hi) d.upper[k] = inf;
    }
  }
  return ParticlePartition(std::move(domains), box);
}

ParticlePartition::ParticlePartition(std::vector<SubDomain> domains, const Box& box)
    : domains_(std::move(domains)), box_(box) {
  if (domains_.empty()) throw std::invalid_argument("a particle partition needs at least one sub-domain");
}

int ParticlePartition::owner(const Vec3& x) const {
  // The last box holding x, so a centre on a shared face goes to one rank.
  int found = -1;
  for (int p = 0; p < parts(); ++p) {
    const SubDomain& d = domain(p);
    bool in = true;
    for (int k = 0; k < 3; ++k) in = in && d.lower[k] <= x[k] && x[k] <= d.upper[k];
    if (in) found = p;
  }
  if (found < 0) throw std::runtime_error("particle centre outside every sub-domain (not finite?)");
  return found;
}

double ParticlePartition::distance(const Vec3& x, int part) const {
  const SubDomain& d = domain(part);
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const auto dim = static_cast<std::size_t>(k);
    // In a periodic direction the outer boxes end at the domain's faces
    // (beyond them lie the images of the other side).
    double lo = d.lower[k], hi = d.upper[k];
    if (box_.periodic[dim]) {
      lo = std::max(lo, box_.lower[k]);
      hi = std::min(hi, box_.upper[k]);
    }
    auto gap = [&](double c) { return c < lo ? lo - c : (c > hi ? c - hi : 0.0); };
    double g = gap(x[k]);
    if (box_.periodic[dim]) {
      const double length = box_.upper[k] - box_.lower[k];
      g = std::min({g, gap(x[k] - length), gap(x[k] + length)});
    }
    sum += g * g;
  }
  return std::sqrt(sum);
}

}  // namespace sqdem::parallel
