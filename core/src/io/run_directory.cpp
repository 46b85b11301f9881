#include "sqdem/io/run_directory.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace sqdem::io {

namespace fs = std::filesystem;

Log::Log(const fs::path& file, bool quiet)
    : file_(file, std::ios::app), quiet_(quiet), start_(std::chrono::steady_clock::now()) {
  if (!file_) throw std::runtime_error("cannot open log file " + file.string());
}

void Log::line(const std::string& text) {
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::ostringstream s;
  s << "[" << std::fixed << std::setprecision(1) << std::setw(7) << t << " s] " << text;
  file_ << s.str() << "\n" << std::flush;
  if (!quiet_) std::cout << s.str() << "\n" << std::flush;
}

void Log::progress(const std::string& what, double fraction_done) {
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::ostringstream s;
  s << what << ": " << std::fixed << std::setprecision(1) << 100.0 * fraction_done << "%";
  if (fraction_done > 0.0 && fraction_done < 1.0)
    s << ", about " << std::setprecision(0) << t * (1.0 / fraction_done - 1.0) << " s left";
  line(s.str());
}

fs::path RunDirectory::prepare(const fs::path& dir, bool overwrite, bool resume) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec) && !overwrite && !resume)
    throw std::runtime_error("output directory " + dir.string() +
                             " already holds files; choose another --out or pass --overwrite");
  if (overwrite && !resume && fs::is_directory(dir, ec)) {
    // Only what sqdem itself writes; a user's own files in the folder stay.
    for (const char* name : {"particles", "fields", "monitors", "checkpoints", "particles.xmf", "fields.xmf",
                             "summary.json", "log.txt", "deck.resolved.yaml"})
      fs::remove_all(dir / name, ec);
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string file = entry.path().filename().string();
      if (file.rfind("time_average_", 0) == 0 && entry.path().extension() == ".vtk")
        fs::remove(entry.path(), ec);
    }
  }
  // The folders ranks > 0 of an MPI run kept here before (.rank-r: their
  // logs and gas slabs): nothing writes or reads them any more (a restart
  // removes them once it is done: sim/run.cpp).
  if (overwrite && !resume && fs::is_directory(dir, ec)) {
    std::vector<fs::path> old;
    for (const auto& entry : fs::directory_iterator(dir, ec))
      if (entry.path().filename().string().rfind(".rank-", 0) == 0) old.push_back(entry.path());
    for (const fs::path& p : old) fs::remove_all(p, ec);
  }
  fs::create_directories(dir / "monitors", ec);
  if (ec) throw std::runtime_error("cannot create output directory " + dir.string() + ": " + ec.message());
  return dir;
}

RunDirectory::RunDirectory(fs::path dir, bool overwrite, bool resume, bool quiet)
    : dir_(prepare(dir, overwrite, resume)), log_(dir_ / "log.txt", quiet) {}

void RunDirectory::write_file(const std::string& relative, const std::string& content) const {
  const fs::path target = dir_ / relative;
  const fs::path temporary = target.string() + ".tmp";
  {
    std::ofstream out(temporary);
    out << content;
    if (!out) throw std::runtime_error("cannot write " + temporary.string());
  }
  fs::rename(temporary, target);
}

bool is_plain_name(const std::string& name) {
  if (name.empty() || name.size() > 128 || name[0] == '.' || name[0] == '-') return false;
  for (const char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

fs::path RunDirectory::monitor_path(const std::string& name) const {
  // The last line of defence: the deck reader already refuses such names
  // with their location (sim/scene_assembly.cpp).
  if (!is_plain_name(name))
    throw std::runtime_error("monitor name '" + name +
                             "' is not a plain file name (letters, digits, '_', '-', '.'; not starting with "
                             "'.' or '-'): it would be written outside monitors/");
  return dir_ / "monitors" / (name + ".csv");
}

void RunDirectory::write_summary(const YAML::Node& summary) const {
  write_file("summary.json", to_json(summary) + "\n");
}

namespace {
[[noreturn]] void write_failed(const fs::path& file) {
  throw std::runtime_error("cannot write " + file.string() + ": " + std::strerror(errno) +
                           " (the disk may be full); the run stops here");
}
}  // namespace

// Rows go to the file under its final name and are flushed one by one, so
// the CSV can be read while the run goes and a killed run keeps every row
// it produced (DESIGN.md "A run directory").
CsvWriter::CsvWriter(const fs::path& file, const std::vector<std::string>& columns,
                     const std::vector<std::string>& units, bool append, double keep_until)
    : file_(file), temporary_(file.string() + ".tmp") {
  std::error_code ec;
  if (append && fs::exists(file, ec)) {
    // Header, unit row and the rows up to keep_until (first column); a
    // restart from an earlier checkpoint writes the later ones again. The
    // kept rows are copied to a temporary file renamed over the old one, so
    // a kill during the copy loses nothing. A last row cut off by a kill
    // (no newline) is dropped.
    {
      std::ifstream previous(file);
      std::ofstream kept(temporary_, std::ios::trunc);
      std::string line;
      for (int k = 0; std::getline(previous, line); ++k) {
        if (previous.eof()) break;  // no newline: a partial row
        if (k >= 2 && !line.empty() && line[0] != '#') {
          char* end = nullptr;
          const double t = std::strtod(line.c_str(), &end);
          if (end != line.c_str() && t > keep_until) break;
        }
        kept << line << "\n";
      }
      kept.flush();
      if (!kept) write_failed(temporary_);
    }
    fs::rename(temporary_, file_, ec);
    if (ec) throw std::runtime_error("cannot replace " + file_.string() + ": " + ec.message());
    out_.open(file_, std::ios::app);
    if (!out_) write_failed(file_);
    return;
  }
  out_.open(file_, std::ios::trunc);
  if (!out_) write_failed(file_);
  for (std::size_t i = 0; i < columns.size(); ++i) out_ << (i ? "," : "") << columns[i];
  out_ << "\n#";
  for (std::size_t i = 0; i < units.size(); ++i) out_ << (i ? "," : "") << units[i];
  out_ << "\n" << std::flush;
  if (!out_) write_failed(file_);
}

CsvWriter::CsvWriter(const fs::path& file, const std::vector<std::string>& columns,
                     const std::vector<std::string>& units, bool append)
    : CsvWriter(file, columns, units, append, std::numeric_limits<double>::infinity()) {}

CsvWriter::~CsvWriter() = default;

void CsvWriter::row(const std::vector<std::string>& cells) {
  for (std::size_t i = 0; i < cells.size(); ++i) out_ << (i ? "," : "") << cells[i];
  out_ << "\n" << std::flush;
  if (!out_) write_failed(file_);
}

std::vector<std::vector<double>> read_monitor_rows(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read the monitor " + file.string());
  std::vector<std::vector<double>> rows;
  std::string line;
  for (int k = 0; std::getline(in, line); ++k) {
    if (in.eof()) break;  // no newline: a row cut off by a kill
    if (k == 0 || line.empty() || line[0] == '#') continue;
    std::vector<double> row;
    const char* c = line.c_str();
    for (;;) {
      char* end = nullptr;
      row.push_back(std::strtod(c, &end));
      if (end == c) throw std::runtime_error(file.string() + ", line " + std::to_string(k + 1) + ": not a number");
      c = end;
      if (*c != ',') break;
      ++c;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string CsvWriter::number(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

namespace {
nlohmann::json convert(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json j = nlohmann::json::object();
      for (const auto& kv : node) j[kv.first.Scalar()] = convert(kv.second);
      return j;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& item : node) j.push_back(convert(item));
      return j;
    }
    case YAML::NodeType::Scalar: {
      const std::string& s = node.Scalar();
      if (s == "true" || s == "false") return s == "true";
      try {
        std::size_t used = 0;
        const long long i = std::stoll(s, &used);
        if (used == s.size()) return i;
      } catch (const std::exception&) {
      }
      try {
        std::size_t used = 0;
        const double d = std::stod(s, &used);
        if (used == s.size() && std::isfinite(d)) return d;
      } catch (const std::exception&) {
      }
      return s;
    }
    default:
      return nullptr;
  }
}
}  // namespace

std::string to_json(const YAML::Node& node, int indent) { return convert(node).dump(indent); }

}  // namespace sqdem::io
