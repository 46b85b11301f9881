// The run directory's three modes: a fresh run refuses a folder that holds
// files; --overwrite removes an earlier run's outputs (so its snapshots
// cannot mix with the new ones) but leaves the user's own files; a restart
// keeps everything.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sqdem/io/run_directory.hpp"

namespace {

namespace fs = std::filesystem;

fs::path earlier_run(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sqdem_run_directory_" + name);
  fs::remove_all(d);
  fs::create_directories(d / "particles");
  fs::create_directories(d / "monitors");
  std::ofstream(d / "particles" / "snapshot_0000000100.h5") << "old";
  std::ofstream(d / "monitors" / "dem.csv") << "old";
  std::ofstream(d / "particles.xmf") << "old";
  std::ofstream(d / "notes.txt") << "mine";
  return d;
}

TEST(RunDirectory, FreshRunRefusesAFolderWithFiles) {
  const fs::path d = earlier_run("fresh");
  EXPECT_THROW(sqdem::io::RunDirectory(d, false), std::runtime_error);
  EXPECT_TRUE(fs::exists(d / "particles" / "snapshot_0000000100.h5"));  // nothing touched
}

TEST(RunDirectory, OverwriteRemovesTheEarlierRunsOutputsOnly) {
  const fs::path d = earlier_run("overwrite");
  sqdem::io::RunDirectory run(d, true);
  EXPECT_FALSE(fs::exists(d / "particles"));
  EXPECT_FALSE(fs::exists(d / "particles.xmf"));
  EXPECT_FALSE(fs::exists(d / "monitors" / "dem.csv"));
  EXPECT_TRUE(fs::exists(d / "monitors"));   // recreated for the new run
  EXPECT_TRUE(fs::exists(d / "notes.txt"));  // not ours: kept
}

TEST(RunDirectory, RestartKeepsEverything) {
  const fs::path d = earlier_run("resume");
  sqdem::io::RunDirectory run(d, false, true);
  EXPECT_TRUE(fs::exists(d / "particles" / "snapshot_0000000100.h5"));
  EXPECT_TRUE(fs::exists(d / "monitors" / "dem.csv"));
}

}  // namespace
