// The pieces of distributed particles in isolation (issue 16):
//  - the Zoltan2 multi-jagged partition of a lattice of points gives every
//    point exactly one owner, the box that holds it, and balanced counts
//    (reference: the point count, which the boxes must split evenly within
//    Zoltan2's imbalance tolerance, 5%, plus one lattice layer);
//  - the periodic distance to a sub-domain is the minimum over images
//    (reference: hand-computed distances);
//  - packing a particle and sending it to another rank carries every field
//    of the particle list bit for bit (reference: the sent values);
//  - the ghost refresh's packing (PackedFields::stepped) overwrites the
//    fields a DEM step writes, bit for bit, and leaves the others.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "sqdem/dem/particle_fields.hpp"
#include "sqdem/parallel/particle_exchange.hpp"
#include "sqdem/parallel/particle_partition.hpp"

namespace {

using namespace sqdem;

int rank_of(MPI_Comm c) {
  int r = 0;
  MPI_Comm_rank(c, &r);
  return r;
}
int size_of(MPI_Comm c) {
  int r = 1;
  MPI_Comm_size(c, &r);
  return r;
}

Box unit_box(bool periodic_x) {
  Box b;
  b.lower = {0.0, 0.0, 0.0};
  b.upper = {1.0, 0.5, 2.0};
  b.periodic = {periodic_x, false, false};
  return b;
}

TEST(ParticlePartition, EveryPointHasOneOwnerAndTheCountsBalance) {
  const int ranks = size_of(MPI_COMM_WORLD), rank = rank_of(MPI_COMM_WORLD);
  // A 20 x 10 x 40 lattice, dealt to the ranks round robin.
  std::vector<Vec3> all, mine;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 40; ++k)
        all.push_back({(i + 0.5) / 20.0, 0.5 * (j + 0.5) / 10.0, 2.0 * (k + 0.5) / 40.0});
  for (std::size_t n = static_cast<std::size_t>(rank); n < all.size(); n += static_cast<std::size_t>(ranks))
    mine.push_back(all[n]);
  const auto p = parallel::ParticlePartition::from_centres(mine, unit_box(true), MPI_COMM_WORLD);
  ASSERT_EQ(p.parts(), ranks);
  std::vector<int> count(static_cast<std::size_t>(ranks), 0);
  for (const Vec3& x : all) {
    const int o = p.owner(x);
    ASSERT_GE(o, 0);
    ++count[static_cast<std::size_t>(o)];
    EXPECT_EQ(p.distance(x, o), 0.0);
    // Its box holds it (faces included: Zoltan2 may cut through a lattice plane).
    const auto& d = p.domain(o);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(d.lower[k], x[k]);
      EXPECT_LE(x[k], d.upper[k]);
    }
  }
  const double mean = static_cast<double>(all.size()) / ranks;
  for (int r = 0; r < ranks; ++r) {
    // 5% tolerance plus one layer of the coarsest cut (20 x 10 points).
    EXPECT_LE(count[static_cast<std::size_t>(r)], 1.05 * mean + 200) << "rank " << r;
    EXPECT_GT(count[static_cast<std::size_t>(r)], 0);
  }
}

TEST(ParticlePartition, PeriodicDistanceIsTheNearestImage) {
  const double inf = std::numeric_limits<double>::infinity();
  const parallel::ParticlePartition p(
      {{{-inf, -inf, -inf}, {0.25, inf, inf}}, {{0.25, -inf, -inf}, {inf, inf, inf}}}, unit_box(true));
  EXPECT_EQ(p.owner({0.1, 0.2, 0.3}), 0);
  EXPECT_EQ(p.owner({0.9, 0.2, 0.3}), 1);
  // x = 0.95 is 0.7 from [.., 0.25] directly but 0.05 through the periodic face x = 0 / 1.
  EXPECT_NEAR(p.distance({0.95, 0.2, 0.3}, 0), 0.05, 1e-15);
  const parallel::ParticlePartition walls(
      {{{-inf, -inf, -inf}, {0.25, inf, inf}}, {{0.25, -inf, -inf}, {inf, inf, inf}}}, unit_box(false));
  EXPECT_NEAR(walls.distance({0.95, 0.2, 0.3}, 0), 0.70, 1e-15);
}

// Values with every bit pattern class: negative zero, subnormals, large.
double awkward(std::size_t k) {
  const double v[] = {-0.0, 4.9e-324, 1.0 / 3.0, -1e300, 6.02e23, 2.2250738585072014e-308};
  return v[k % 6] * (1.0 + 1e-3 * static_cast<double>(k));
}

dem::ParticleState awkward_state(std::size_t n, std::int64_t first_id) {
  dem::ParticleState s(n);
  std::size_t k = 0;
  dem::for_each_particle_field(
      [&](const dem::ParticleFieldInfo& f, auto& view) {
        using View = std::decay_t<decltype(view)>;
        std::vector<dem::ParticleFieldScalar<View>> v(n * dem::particle_field_components<View>);
        for (std::size_t i = 0; i < v.size(); ++i) {
          if constexpr (std::is_floating_point_v<dem::ParticleFieldScalar<View>>)
            v[i] = awkward(k++);
          else
            v[i] = static_cast<dem::ParticleFieldScalar<View>>(
                std::strcmp(f.name, "id") == 0 ? first_id + static_cast<std::int64_t>(i)
                                               : static_cast<std::int64_t>(7 * i + k++) - 50);
        }
        dem::set_field_rows(view, v);
      },
      s);
  return s;
}

TEST(ParticleExchange, EveryFieldArrivesBitForBit) {
  const int ranks = size_of(MPI_COMM_WORLD), rank = rank_of(MPI_COMM_WORLD);
  // Rank r makes 5 particles with ids 100 r ..; row i goes to rank (r + i) % ranks.
  const dem::ParticleState mine = awkward_state(5, 100 * rank);
  std::vector<std::vector<std::size_t>> send(static_cast<std::size_t>(ranks));
  for (std::size_t i = 0; i < 5; ++i)
    send[(static_cast<std::size_t>(rank) + i) % static_cast<std::size_t>(ranks)].push_back(i);
  const dem::ParticleState got = parallel::exchange_particles(mine, send, MPI_COMM_WORLD);
  // What rank s sent here, rebuilt from the same recipe.
  std::size_t row = 0;
  for (int s = 0; s < ranks; ++s) {
    const dem::ParticleState theirs = awkward_state(5, 100 * s);
    for (std::size_t i = 0; i < 5; ++i) {
      if ((static_cast<std::size_t>(s) + i) % static_cast<std::size_t>(ranks) !=
          static_cast<std::size_t>(rank))
        continue;
      dem::for_each_particle_field(
          [&](const dem::ParticleFieldInfo& f, const auto& a, const auto& b) {
            const auto va = dem::field_rows(a, i, 1);
            const auto vb = dem::field_rows(b, row, 1);
            ASSERT_EQ(va.size(), vb.size());
            EXPECT_EQ(std::memcmp(va.data(), vb.data(), va.size() * sizeof(va[0])), 0)
                << f.name << " of particle " << i << " from rank " << s;
          },
          theirs, got);
      ++row;
    }
  }
  EXPECT_EQ(row, got.size());
}

TEST(ParticleExchange, SteppedFieldsOverwriteOnlyThemselves) {
  const dem::ParticleState from = awkward_state(4, 0), before = awkward_state(3, 1000);
  dem::ParticleState into = awkward_state(3, 1000);
  const std::vector<std::size_t> rows{3, 0}, at{2, 0};
  const std::vector<char> bytes = parallel::pack_particles(from, rows, parallel::PackedFields::stepped);
  ASSERT_EQ(bytes.size(), rows.size() * parallel::packed_size(parallel::PackedFields::stepped));
  EXPECT_LT(parallel::packed_size(parallel::PackedFields::stepped), parallel::packed_size());
  parallel::unpack_particles_into(bytes, into, at, parallel::PackedFields::stepped);
  int stepped = 0;
  dem::for_each_particle_field(
      [&](const dem::ParticleFieldInfo& f, const auto& src, const auto& old, const auto& now) {
        stepped += f.stepped ? 1 : 0;
        for (std::size_t k = 0; k < 3; ++k) {
          // Row at[m] takes row rows[m] of `from` if the field is stepped; others keep their values.
          const auto m = static_cast<std::size_t>(std::find(at.begin(), at.end(), k) - at.begin());
          const auto expect =
              f.stepped && m < at.size() ? dem::field_rows(src, rows[m], 1) : dem::field_rows(old, k, 1);
          const auto got = dem::field_rows(now, k, 1);
          ASSERT_EQ(expect.size(), got.size());
          EXPECT_EQ(std::memcmp(expect.data(), got.data(), got.size() * sizeof(got[0])), 0)
              << f.name << " of row " << k;
        }
      },
      from, before, into);
  EXPECT_EQ(stepped, 7) << "position, velocity, angular velocity, force, torque, orientation, image";
}

}  // namespace
