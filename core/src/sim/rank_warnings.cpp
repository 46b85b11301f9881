#include "rank_warnings.hpp"

#include <filesystem>
#include <fstream>

namespace sqdem::sim {

namespace {

// A log line without its "[   t s] " time stamp.
std::string text_of(const std::string& line) {
  const std::size_t end = line.find("] ");
  return line.size() > 0 && line[0] == '[' && end != std::string::npos ? line.substr(end + 2) : line;
}

bool is_warning(const std::string& text) { return text.rfind("WARNING", 0) == 0 || text.rfind("ERROR", 0) == 0; }

// Every rank's strings on rank 0, in rank order (collective; empty elsewhere).
std::vector<std::vector<std::string>> gather(const std::vector<std::string>& mine, int rank, int ranks, MPI_Comm comm) {
  std::string packed;
  for (const std::string& s : mine) packed += s + '\n';
  int size = static_cast<int>(packed.size());
  std::vector<int> sizes(static_cast<std::size_t>(ranks)), offsets(static_cast<std::size_t>(ranks));
  MPI_Gather(&size, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, comm);
  int total = 0;
  for (int r = 0; r < ranks; ++r) offsets[static_cast<std::size_t>(r)] = total, total += sizes[static_cast<std::size_t>(r)];
  std::string all(rank == 0 ? static_cast<std::size_t>(total) : 0, '\0');
  MPI_Gatherv(packed.data(), size, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0, comm);
  std::vector<std::vector<std::string>> out(rank == 0 ? static_cast<std::size_t>(ranks) : 0);
  for (std::size_t r = 0; r < out.size(); ++r) {
    const std::string part = all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(sizes[r]));
    for (std::size_t at = 0, end; (end = part.find('\n', at)) != std::string::npos; at = end + 1)
      out[r].push_back(part.substr(at, end - at));
  }
  return out;
}

}  // namespace

RankWarnings::RankWarnings(io::RunDirectory& run, MPI_Comm comm) : run_(run), comm_(comm) {
  MPI_Comm_rank(comm, &rank_);
  MPI_Comm_size(comm, &ranks_);
}

void RankWarnings::read_new_lines() {
  const std::filesystem::path file = run_.path() / "log.txt";
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec || size <= read_) return;
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(read_));
  std::string line;
  // Whole lines only (Log flushes each); a line being written waits for the next call.
  while (std::getline(in, line) && !in.eof()) {
    read_ += line.size() + 1;
    const std::string text = text_of(line);
    if (!is_warning(text)) continue;
    if (rank_ == 0)
      seen_.insert(text);
    else
      waiting_.push_back(text);
  }
}

bool RankWarnings::pending() {
  if (ranks_ == 1) return false;
  read_new_lines();
  return !waiting_.empty();
}

void RankWarnings::forward() {
  if (ranks_ == 1) return;
  read_new_lines();
  const auto all = gather(waiting_, rank_, ranks_, comm_);
  waiting_.clear();
  for (std::size_t r = 1; r < all.size(); ++r)
    for (const std::string& text : all[r])
      if (seen_.insert(text).second) run_.log().line("rank " + std::to_string(r) + ": " + text);
  // Rank 0's own forwarded lines are its log's now, not warnings to send.
  if (rank_ == 0) read_new_lines();
}

void RankWarnings::log_every_rank(const std::string& text) {
  if (ranks_ == 1) {
    run_.log().line(text);
    return;
  }
  const auto all = gather({text}, rank_, ranks_, comm_);
  for (std::size_t r = 0; r < all.size(); ++r)
    for (const std::string& t : all[r]) run_.log().line(r == 0 ? t : "rank " + std::to_string(r) + ": " + t);
}

}  // namespace sqdem::sim
