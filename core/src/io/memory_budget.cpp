#include "sqdem/io/memory_budget.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace sqdem::io {

double memory_budget_bytes() {
  if (const char* env = std::getenv("SQDEM_MEMORY_LIMIT")) {
    char* end = nullptr;
    double v = std::strtod(env, &end);
    if (end != env && v > 0.0) {
      if (*end == 'K' || *end == 'k') v *= 1024.0;
      if (*end == 'M' || *end == 'm') v *= 1024.0 * 1024.0;
      if (*end == 'G' || *end == 'g') v *= 1024.0 * 1024.0 * 1024.0;
      return v;
    }
  }
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) return static_cast<double>(pages) * static_cast<double>(page);
  return 1e18;  // unknown: do not refuse
}

std::string bytes_text(double bytes) {
  const char* unit[] = {"B", "KB", "MB", "GB", "TB", "PB"};
  int k = 0;
  while (bytes >= 1000.0 && k < 5) bytes /= 1000.0, ++k;
  char buf[64];
  if (bytes >= 1e6)
    std::snprintf(buf, sizeof buf, "%.3g %s", bytes, unit[k]);
  else
    std::snprintf(buf, sizeof buf, "%.1f %s", bytes, unit[k]);
  return buf;
}

void check_memory(const std::string& what, double bytes) {
  const double budget = memory_budget_bytes();
  if (!(bytes <= budget))
    throw std::invalid_argument(
        what + " would need about " + bytes_text(bytes) + " (an estimate); " +
        (std::getenv("SQDEM_MEMORY_LIMIT") ? "SQDEM_MEMORY_LIMIT allows " : "this machine has ") +
        bytes_text(budget));
}

}  // namespace sqdem::io
