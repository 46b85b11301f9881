// Checkpoint/restart (sqdem/io/checkpoint.hpp). The reference for a restart
// is the state itself: IEEE 754 binary64 values must come back bit for bit
// (a restarted run then repeats the original exactly), integers exactly, and
// a restored RNG must continue the original random sequence.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <random>
#include <sqdem/io/checkpoint.hpp>
#include <sqdem/io/particle_snapshots.hpp>
#include <sstream>
#include <stdexcept>

#include "io_test_support.hpp"

namespace {

using namespace sqdem_io_test;
using sqdem::io::CheckpointData;
using sqdem::io::ExtraArray;

// What the DEM loop stores for its contact history: pair ids (int64 P x 2),
// tangential springs (P x 3) and narrow-phase state as raw doubles (P x 7),
// plus a scalar, an empty array and a 3-d array.
std::vector<ExtraArray> contact_history(std::mt19937_64& rng) {
  const std::size_t pairs = 9;
  std::vector<std::int64_t> ids(2 * pairs);
  for (auto& v : ids) v = static_cast<std::int64_t>(rng());
  std::vector<double> springs(3 * pairs), narrow(7 * pairs), cube(2 * 3 * 4);
  std::size_t k = 0;
  for (auto* v : {&springs, &narrow, &cube})
    for (double& x : *v) x = awkward_double(k++, rng);
  return {ExtraArray::integers("contact_pair_ids", {pairs, 2}, ids),
          ExtraArray::doubles("tangential_spring", {pairs, 3}, springs),
          ExtraArray::doubles("narrow_phase_state", {pairs, 7}, narrow),
          ExtraArray::doubles("skin_distance", {}, {-0.0}),
          ExtraArray::integers("no_pairs_yet", {0, 2}, {}),
          ExtraArray::doubles("cube", {2, 3, 4}, cube)};
}

CheckpointData sample_checkpoint(std::size_t n, std::uint64_t seed) {
  CheckpointData d;
  d.particles = awkward_state(n, seed, 3);
  d.time = 0.123456789012345678;
  d.step = 9876543210L;
  std::mt19937_64 engine(seed);
  for (int i = 0; i < 1000; ++i) engine();  // not at the seed state
  std::ostringstream s;
  s << engine;
  d.rng_state = s.str();
  d.rng_state.push_back('\0');  // opaque bytes: a NUL must survive too
  d.rng_state += "tail";
  std::mt19937_64 rng(seed + 1);
  d.extras = contact_history(rng);
  return d;
}

void expect_same_particles(const sqdem::dem::ParticleState& a, const sqdem::dem::ParticleState& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(same_bytes(a.position, b.position, "position"));
  EXPECT_TRUE(same_bytes(a.velocity, b.velocity, "velocity"));
  EXPECT_TRUE(same_bytes(a.angular_velocity, b.angular_velocity, "angular_velocity"));
  EXPECT_TRUE(same_bytes(a.orientation, b.orientation, "orientation"));
  EXPECT_TRUE(same_bytes(a.force, b.force, "force"));
  EXPECT_TRUE(same_bytes(a.torque, b.torque, "torque"));
  EXPECT_TRUE(same_bytes(a.image, b.image, "image"));
  EXPECT_TRUE(same_bytes(a.mass, b.mass, "mass"));
  EXPECT_TRUE(same_bytes(a.inertia, b.inertia, "inertia"));
  EXPECT_TRUE(same_bytes(a.shape, b.shape, "shape"));
  EXPECT_TRUE(same_bytes(a.material, b.material, "material"));
  EXPECT_TRUE(same_bytes(a.colour, b.colour, "colour"));
  EXPECT_TRUE(same_bytes(a.id, b.id, "id"));
}

TEST(Checkpoint, RoundTripIsBitExact) {
  const fs::path dir = scratch_dir("ckpt_roundtrip");
  const CheckpointData original = sample_checkpoint(257, 42);
  const fs::path path = sqdem::io::checkpoint_path(dir, original.step);
  sqdem::io::write_checkpoint(path, original);
  const CheckpointData back = sqdem::io::read_checkpoint(path);

  expect_same_particles(original.particles, back.particles);
  EXPECT_EQ(std::memcmp(&original.time, &back.time, sizeof(double)), 0);
  EXPECT_EQ(back.step, original.step);
  EXPECT_EQ(back.rng_state, original.rng_state);

  // Extras: same order, names, element types, shapes and bytes.
  ASSERT_EQ(back.extras.size(), original.extras.size());
  for (std::size_t i = 0; i < original.extras.size(); ++i) {
    const ExtraArray& a = original.extras[i];
    const ExtraArray& b = back.extras[i];
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.shape, a.shape) << a.name;
    ASSERT_EQ(b.holds_doubles(), a.holds_doubles()) << a.name;
    if (a.holds_doubles()) {
      ASSERT_EQ(b.as_doubles().size(), a.as_doubles().size()) << a.name;
      const std::size_t bytes = a.as_doubles().size() * sizeof(double);
      EXPECT_TRUE(bytes == 0 || std::memcmp(a.as_doubles().data(), b.as_doubles().data(), bytes) == 0)
          << a.name;
    } else {
      EXPECT_EQ(b.as_integers(), a.as_integers()) << a.name;
    }
  }
  ASSERT_NE(back.find_extra("tangential_spring"), nullptr);
  EXPECT_EQ(back.find_extra("missing"), nullptr);
  EXPECT_THROW(back.find_extra("contact_pair_ids")->as_doubles(), std::runtime_error);
  EXPECT_TRUE(files_ending_with(dir, ".tmp").empty());
  fs::remove_all(dir);
}

// A restart must continue the random sequence where the run stopped: the
// engine restored from the stored state draws what the original draws next.
TEST(Checkpoint, RestoredRngContinuesTheSequence) {
  const fs::path dir = scratch_dir("ckpt_rng");
  std::mt19937_64 engine(7);
  for (int i = 0; i < 12345; ++i) engine();
  CheckpointData d;
  d.particles = awkward_state(3, 1, 1);
  std::ostringstream s;
  s << engine;
  d.rng_state = s.str();
  sqdem::io::write_checkpoint(dir / "c.h5", d);
  std::mt19937_64 restored;
  std::istringstream(sqdem::io::read_checkpoint(dir / "c.h5").rng_state) >> restored;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(restored(), engine()) << "draw " << i;
  fs::remove_all(dir);
}

TEST(Checkpoint, EmptyStateRoundTrips) {
  const fs::path dir = scratch_dir("ckpt_empty");
  CheckpointData d;
  d.particles = sqdem::dem::ParticleState(0);
  sqdem::io::write_checkpoint(dir / "empty.h5", d);
  const CheckpointData back = sqdem::io::read_checkpoint(dir / "empty.h5");
  EXPECT_EQ(back.particles.size(), 0u);
  EXPECT_TRUE(back.extras.empty());
  EXPECT_TRUE(back.rng_state.empty());
  fs::remove_all(dir);
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// A failed write throws a std::runtime_error naming the path, leaves the
// previous checkpoint readable and identical, and leaves no temporary file.
TEST(Checkpoint, FailedWriteKeepsThePreviousCheckpoint) {
  const fs::path dir = scratch_dir("ckpt_fail");
  const fs::path path = dir / "checkpoints" / "latest.h5";
  const CheckpointData first = sample_checkpoint(31, 3);
  sqdem::io::write_checkpoint(path, first);
  const CheckpointData second = sample_checkpoint(40, 4);

  const auto expect_previous_intact = [&](const char* when) {
    SCOPED_TRACE(when);
    const CheckpointData back = sqdem::io::read_checkpoint(path);
    expect_same_particles(first.particles, back.particles);
    EXPECT_EQ(back.step, first.step);
    EXPECT_FALSE(fs::exists(path.string() + ".tmp") && fs::is_regular_file(path.string() + ".tmp"));
  };

  // 1. Unwritable directory. Root ignores permission bits, so this case
  //    only bites for ordinary users; cases 2-4 fail for everyone.
  if (::geteuid() != 0) {
    fs::permissions(path.parent_path(), fs::perms::owner_read | fs::perms::owner_exec);
    const std::string msg = message_of([&] { sqdem::io::write_checkpoint(path, second); });
    fs::permissions(path.parent_path(), fs::perms::owner_all);
    EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
    expect_previous_intact("unwritable directory");
  }
  // 2. The temporary name is taken by a non-empty directory: creating the
  //    HDF5 file fails (as it would on a full or read-only file system).
  {
    const fs::path blocker = path.string() + ".tmp";
    fs::create_directories(blocker);
    std::ofstream(blocker / "keep") << "x";
    const std::string msg = message_of([&] { sqdem::io::write_checkpoint(path, second); });
    EXPECT_NE(msg.find("cannot write checkpoint " + path.string()), std::string::npos) << msg;
    fs::remove_all(blocker);
    expect_previous_intact("temporary name blocked");
  }
  // 3. A parent "directory" that is a regular file.
  {
    const fs::path file = dir / "not_a_dir";
    std::ofstream(file) << "x";
    const fs::path bad = file / "c.h5";
    const std::string msg = message_of([&] { sqdem::io::write_checkpoint(bad, second); });
    EXPECT_NE(msg.find(bad.string()), std::string::npos) << msg;
  }
  // 4. Inconsistent extras are rejected before anything is written.
  {
    CheckpointData bad = second;
    bad.extras.push_back(ExtraArray::doubles("tangential_spring", {1}, {1.0}));  // duplicate name
    EXPECT_NE(message_of([&] { sqdem::io::write_checkpoint(path, bad); }).find("given twice"),
              std::string::npos);
    bad.extras.back() = ExtraArray::doubles("wrong_shape", {2, 2}, {1.0, 2.0, 3.0});
    EXPECT_NE(message_of([&] { sqdem::io::write_checkpoint(path, bad); }).find("3 values"),
              std::string::npos);
    bad.extras.back() = ExtraArray::doubles("a/b", {1}, {1.0});
    EXPECT_NE(message_of([&] { sqdem::io::write_checkpoint(path, bad); }).find("'a/b'"), std::string::npos);
    expect_previous_intact("bad extras");
  }
  EXPECT_TRUE(files_ending_with(dir, ".tmp").empty());
  fs::remove_all(dir);
}

TEST(Checkpoint, ReadErrorsNameTheFile) {
  const fs::path dir = scratch_dir("ckpt_read");
  const std::string missing = message_of([&] { sqdem::io::read_checkpoint(dir / "nope.h5"); });
  EXPECT_NE(missing.find((dir / "nope.h5").string()), std::string::npos) << missing;
  // A particle snapshot is HDF5 but not a checkpoint.
  sqdem::io::SnapshotWriter writer(dir, {sqdem::geometry::SuperQuadric{}});
  sqdem::dem::ParticleState p(2);
  const fs::path snap = writer.write(p, 0.0, 0);
  const std::string wrong = message_of([&] { sqdem::io::read_checkpoint(snap); });
  EXPECT_NE(wrong.find(snap.string()), std::string::npos) << wrong;
  EXPECT_NE(wrong.find("format"), std::string::npos) << wrong;
  fs::remove_all(dir);
}

TEST(Checkpoint, LatestCheckpointIsTheHighestStep) {
  const fs::path dir = scratch_dir("ckpt_latest");
  EXPECT_FALSE(sqdem::io::latest_checkpoint(dir).has_value());
  CheckpointData d;
  d.particles = sqdem::dem::ParticleState(1);
  for (long step : {900L, 10000L, 50L}) {
    d.step = step;
    sqdem::io::write_checkpoint(sqdem::io::checkpoint_path(dir, step), d);
  }
  const auto latest = sqdem::io::latest_checkpoint(dir);
  ASSERT_TRUE(latest.has_value());
  EXPECT_EQ(sqdem::io::read_checkpoint(*latest).step, 10000L);
  fs::remove_all(dir);
}

// The handlers only record the request: the process keeps running after
// the signal, and the default action is back for a second signal.
TEST(Checkpoint, SignalsOnlyRequestACheckpoint) {
  sqdem::io::clear_checkpoint_request();
  sqdem::io::install_checkpoint_signal_handlers();
  EXPECT_FALSE(sqdem::io::checkpoint_requested());
  ASSERT_EQ(std::raise(SIGTERM), 0);
  EXPECT_TRUE(sqdem::io::checkpoint_requested());
  EXPECT_EQ(sqdem::io::checkpoint_signal(), SIGTERM);

  sqdem::io::clear_checkpoint_request();
  EXPECT_FALSE(sqdem::io::checkpoint_requested());
  ASSERT_EQ(std::raise(SIGINT), 0);
  EXPECT_EQ(sqdem::io::checkpoint_signal(), SIGINT);
  sqdem::io::clear_checkpoint_request();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

// A second signal of either kind while the first request is pending ends
// the process at once by that signal (a run stuck before its next check).
TEST(Checkpoint, SecondSignalEndsTheProcessAtOnce) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        sqdem::io::install_checkpoint_signal_handlers();
        std::raise(SIGTERM);
        std::raise(SIGINT);
        std::exit(0);  // not reached
      },
      testing::KilledBySignal(SIGINT), "");
  EXPECT_EXIT(
      {
        sqdem::io::install_checkpoint_signal_handlers();
        std::raise(SIGINT);
        std::raise(SIGINT);
        std::exit(0);
      },
      testing::KilledBySignal(SIGINT), "");
}

}  // namespace
