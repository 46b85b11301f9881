#pragma once
// A run's monitors/<name>.csv (header row, '#' units row, data rows) as
// columns by name; cells that are not numbers (e.g. dem.csv's phase) read
// as NaN. An unreadable file gives an empty map.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace sqdem_test {

inline std::map<std::string, std::vector<double>> read_monitor_csv(const std::filesystem::path& file) {
  std::map<std::string, std::vector<double>> columns;
  std::ifstream in(file);
  std::string line;
  if (!std::getline(in, line)) return columns;
  std::vector<std::string> names;
  {
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) names.push_back(cell);
  }
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream s(line);
    std::string cell;
    for (std::size_t k = 0; k < names.size() && std::getline(s, cell, ','); ++k) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      columns[names[k]].push_back(end == cell.c_str() ? std::nan("") : v);
    }
  }
  return columns;
}

}  // namespace sqdem_test
