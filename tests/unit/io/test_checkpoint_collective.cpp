// A checkpoint written collectively by every rank (sqdem/io/checkpoint.hpp):
// one file whatever the rank count, each rank's particle rows after the
// lower ranks', arrays spread by rows or placed at their offsets, shared
// ones from rank 0; read back by one process with the particles sorted by
// id, every value bit for bit. The reference is the data itself: every rank
// rebuilds what each rank wrote from the same seeds.
#include <gtest/gtest.h>
#include <mpi.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <sqdem/dem/particle_fields.hpp>
#include <sqdem/io/checkpoint.hpp>

#include "io_test_support.hpp"

namespace {

using namespace sqdem_io_test;
using sqdem::io::CheckpointData;
using sqdem::io::ExtraArray;

int rank_of() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
int ranks_of() {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

// Rank r's part: 4 + 3 r particles whose ids interleave with the other
// ranks' (id = ranks * k + ranks - 1 - r: the file is not in id order).
CheckpointData part_of(int r, int ranks) {
  CheckpointData d;
  const std::size_t n = 4 + 3 * static_cast<std::size_t>(r);
  d.particles = awkward_state(n, 100 + static_cast<std::uint64_t>(r), 2);
  std::vector<std::int64_t> ids(n);
  for (std::size_t k = 0; k < n; ++k) ids[k] = static_cast<std::int64_t>(k) * ranks + ranks - 1 - r;
  sqdem::dem::set_field_rows(d.particles.id, ids);
  d.particles_by_rank = true;
  d.time = 0.25;
  d.step = 17;
  d.rng_state = "rng of rank " + std::to_string(r);  // shared: rank 0's is written
  ExtraArray rows = ExtraArray::integers("rows", {n, 2}, std::vector<std::int64_t>(2 * n, 10 * r + 1));
  rows.spread = ExtraArray::Spread::rows;
  // Placed: 3 rows x 2 per rank, in reverse rank order.
  const std::size_t block = 3;
  ExtraArray placed = ExtraArray::doubles("placed", {block, 2}, std::vector<double>(2 * block, 0.5 + r));
  placed.spread = ExtraArray::Spread::placed;
  placed.row_offset = block * static_cast<std::size_t>(ranks - 1 - r);
  placed.global_rows = block * static_cast<std::size_t>(ranks);
  d.extras = {ExtraArray::doubles("shared", {2}, {1.0 * r, 2.0}), std::move(rows), std::move(placed)};
  return d;
}

fs::path shared_dir(const std::string& name) {
  long pid = ::getpid();
  MPI_Bcast(&pid, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  const fs::path dir = fs::temp_directory_path() / ("sqdem_io_test_" + name + "_" + std::to_string(pid));
  if (rank_of() == 0) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  return dir;
}

TEST(CollectiveCheckpoint, OneFileHoldsEveryRanksRowsOnceBitForBit) {
  const int rank = rank_of(), ranks = ranks_of();
  const fs::path dir = shared_dir("ckpt_collective");
  const fs::path path = dir / "c.h5";
  sqdem::io::write_checkpoint(path, part_of(rank, ranks), MPI_COMM_WORLD);
  EXPECT_TRUE(fs::exists(path));
  EXPECT_TRUE(files_ending_with(dir, ".tmp").empty());
  const CheckpointData back = sqdem::io::read_checkpoint(path);
  EXPECT_EQ(back.ranks, ranks);
  EXPECT_TRUE(back.particles_by_rank);
  EXPECT_EQ(back.rng_state, "rng of rank 0");
  EXPECT_EQ(back.step, 17);

  // Every particle once, sorted by id, each field as its rank wrote it.
  std::size_t total = 0;
  for (int r = 0; r < ranks; ++r) total += part_of(r, ranks).particles.size();
  ASSERT_EQ(back.particles.size(), total);
  const std::vector<std::int64_t> ids = sqdem::dem::field_rows(back.particles.id);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const int r = ranks - 1 - static_cast<int>(ids[k] % ranks);
    const std::size_t row = static_cast<std::size_t>(ids[k] / ranks);
    const CheckpointData mine = part_of(r, ranks);
    if (k > 0) {
      EXPECT_LT(ids[k - 1], ids[k]);
    }
    const auto a = sqdem::dem::field_rows(back.particles.position, k, 1);
    const auto b = sqdem::dem::field_rows(mine.particles.position, row, 1);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * 3), 0) << "id " << ids[k];
    const auto qa = sqdem::dem::field_rows(back.particles.orientation, k, 1);
    const auto qb = sqdem::dem::field_rows(mine.particles.orientation, row, 1);
    EXPECT_EQ(std::memcmp(qa.data(), qb.data(), sizeof(double) * 4), 0) << "id " << ids[k];
  }

  const ExtraArray* shared = back.find_extra("shared");
  ASSERT_NE(shared, nullptr);
  EXPECT_EQ(shared->as_doubles(), (std::vector<double>{0.0, 2.0}));
  EXPECT_TRUE(shared->rank_rows.empty());
  const ExtraArray* rows = back.find_extra("rows");
  ASSERT_NE(rows, nullptr);
  ASSERT_EQ(rows->rank_rows.size(), static_cast<std::size_t>(ranks));
  std::vector<std::int64_t> expected;
  for (int r = 0; r < ranks; ++r) {
    EXPECT_EQ(rows->rank_rows[static_cast<std::size_t>(r)], 4u + 3u * static_cast<std::size_t>(r));
    expected.insert(expected.end(), 2 * (4 + 3 * static_cast<std::size_t>(r)), 10 * r + 1);
  }
  EXPECT_EQ(rows->as_integers(), expected);
  const ExtraArray* placed = back.find_extra("placed");
  ASSERT_NE(placed, nullptr);
  EXPECT_EQ(placed->shape, (std::vector<std::size_t>{3u * static_cast<std::size_t>(ranks), 2}));
  for (std::size_t i = 0; i < placed->as_doubles().size(); ++i)
    EXPECT_EQ(placed->as_doubles()[i], 0.5 + (ranks - 1 - static_cast<int>(i / 6))) << i;
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank == 0) fs::remove_all(dir);
}

// A write that fails on one rank (here rank 0 cannot create the folder)
// throws on every rank, naming the path, and leaves nothing behind.
TEST(CollectiveCheckpoint, AFailureOnOneRankFailsEveryRank) {
  const int rank = rank_of(), ranks = ranks_of();
  const fs::path dir = shared_dir("ckpt_collective_fail");
  std::ofstream(dir / "file") << "a file where a folder should be";
  const fs::path path = dir / "file" / "checkpoints" / "c.h5";
  try {
    sqdem::io::write_checkpoint(path, part_of(rank, ranks), MPI_COMM_WORLD);
    ADD_FAILURE() << "the write succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank == 0) fs::remove_all(dir);
}

}  // namespace
