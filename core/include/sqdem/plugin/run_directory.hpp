#pragma once
// A run directory (DESIGN.md "A run directory"): deck.resolved.yaml,
// log.txt, monitors/<name>.csv, summary.json. Whole files are written to a
// temporary name and renamed, so an interrupted run never leaves a
// half-written file in place of a good one; monitor CSVs grow row by row.
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace sqdem::io {

// Tee of progress and messages to standard output and log.txt.
class Log {
 public:
  explicit Log(const std::filesystem::path& file, bool quiet = false);
  void line(const std::string& text);  // one timestamped line
  // Progress: fraction done, with rate and estimated time left.
  void progress(const std::string& what, double fraction_done);

 private:
  std::ofstream file_;
  bool quiet_;
  std::chrono::steady_clock::time_point start_;
};

class RunDirectory {
 public:
  // Creates `dir` (and monitors/). An existing non-empty directory is an
  // error unless `overwrite`, so earlier results are never lost by accident.
  // With `overwrite` the outputs of an earlier run there (the files and
  // folders sqdem writes: snapshots, fields, monitors, checkpoints, ...) are
  // removed first, so stale snapshots cannot mix with the new ones; other
  // files are left alone. `resume` (a restart) keeps everything. `quiet`
  // keeps the log out of standard output (ranks > 0 of an MPI run).
  RunDirectory(std::filesystem::path dir, bool overwrite, bool resume = false, bool quiet = false);

  const std::filesystem::path& path() const { return dir_; }
  Log& log() { return log_; }
  // Writes `content` to `relative` atomically (temporary file, then rename).
  void write_file(const std::string& relative, const std::string& content) const;
  // Path of monitors/<name>.csv (the caller writes it; see CsvWriter).
  std::filesystem::path monitor_path(const std::string& name) const;
  // summary.json from a YAML tree (numbers and booleans stay typed).
  void write_summary(const YAML::Node& summary) const;

 private:
  static std::filesystem::path prepare(const std::filesystem::path& dir, bool overwrite, bool resume);
  std::filesystem::path dir_;
  Log log_;
};

// CSV with a header row of column names and a comment row of units. The
// file has its final name from the start and every row is flushed as it is
// written, so a killed run keeps its rows; a failed write (a full disk)
// throws std::runtime_error naming the file.
class CsvWriter {
 public:
  // With `append`, an existing file's rows up to keep_until in their first
  // column (time) are kept and new rows follow them (a restarted run); the
  // header is written only for a new file.
  CsvWriter(const std::filesystem::path& file, const std::vector<std::string>& columns,
            const std::vector<std::string>& units, bool append, double keep_until);
  CsvWriter(const std::filesystem::path& file, const std::vector<std::string>& columns,
            const std::vector<std::string>& units, bool append = false);  // keeps every row
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  void row(const std::vector<std::string>& cells);
  static std::string number(double v);

 private:
  std::filesystem::path file_, temporary_;
  std::ofstream out_;
};

// The numeric rows of a monitor CSV written by CsvWriter: the header and
// unit rows are skipped, and so is a last row cut off by a kill.
std::vector<std::vector<double>> read_monitor_rows(const std::filesystem::path& file);

// A name that may become a file name in the run directory: 1-128 of
// letters, digits, '_', '-', '.', not starting with '.' or '-' (so no
// "..", no '/', no absolute path, no hidden file).
bool is_plain_name(const std::string& name);

// YAML -> JSON text with typed scalars (used for summary.json).
std::string to_json(const YAML::Node& node, int indent = 2);

}  // namespace sqdem::io
