// The run directory's three modes: a fresh run refuses a folder that holds
// files; --overwrite removes an earlier run's outputs (so its snapshots
// cannot mix with the new ones) but leaves the user's own files; a restart
// keeps everything.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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

std::string read(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Monitors are durable: under their final name from the first row, every
// row on disk as soon as it is written (a SIGKILL loses nothing), no *.tmp.
TEST(CsvWriter, RowsAreOnDiskUnderTheFinalNameAtOnce) {
  const fs::path d = fs::temp_directory_path() / "sqdem_csv_durable";
  fs::remove_all(d);
  fs::create_directories(d);
  sqdem::io::CsvWriter csv(d / "dem.csv", {"time", "x"}, {"s", "m"});
  csv.row({"0.1", "1"});
  EXPECT_EQ(read(d / "dem.csv"), "time,x\n#s,m\n0.1,1\n");  // the writer is still open
  EXPECT_FALSE(fs::exists(d / "dem.csv.tmp"));
}

// A restart keeps the rows up to the checkpoint's time and drops the later
// ones and a row a kill cut off; new rows follow.
TEST(CsvWriter, RestartKeepsRowsUpToTheCheckpoint) {
  const fs::path d = fs::temp_directory_path() / "sqdem_csv_restart";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "dem.csv") << "time,x\n#s,m\n0.1,1\n0.2,2\n0.3,3\n0.4,4";
  {
    sqdem::io::CsvWriter csv(d / "dem.csv", {"time", "x"}, {"s", "m"}, true, 0.25);
    csv.row({"0.3", "30"});
  }
  EXPECT_EQ(read(d / "dem.csv"), "time,x\n#s,m\n0.1,1\n0.2,2\n0.3,30\n");
  std::ofstream(d / "cut.csv") << "time,x\n#s,m\n0.1,1\n0.2,2";  // the last row lost its end
  { sqdem::io::CsvWriter csv(d / "cut.csv", {"time", "x"}, {"s", "m"}, true, 1.0); }
  EXPECT_EQ(read(d / "cut.csv"), "time,x\n#s,m\n0.1,1\n");
}

// A failed write (here /dev/full: ENOSPC, as on a full disk) is an error
// naming the file, never a silently short CSV.
TEST(CsvWriter, AFullDiskIsAnError) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  try {
    sqdem::io::CsvWriter csv("/dev/full", {"time"}, {"s"});
    for (int k = 0; k < 10; ++k) csv.row({"1"});
    FAIL() << "writing to /dev/full did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write /dev/full"), std::string::npos) << e.what();
  }
}

TEST(RunDirectory, MonitorNamesArePlainNames) {
  const fs::path d = fs::temp_directory_path() / "sqdem_run_directory_names";
  fs::remove_all(d);
  sqdem::io::RunDirectory run(d, false);
  EXPECT_EQ(run.monitor_path("bed_height-2.v1"), d / "monitors" / "bed_height-2.v1.csv");
  for (const char* bad : {"../../x", "/tmp/x", "a/b", "..", ".hidden", "", "-x", "a b"})
    EXPECT_THROW(run.monitor_path(bad), std::runtime_error) << bad;
}

}  // namespace
