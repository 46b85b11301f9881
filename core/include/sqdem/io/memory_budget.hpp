#pragma once
// What a run may allocate, checked before the big allocations (particles,
// gas cells, sampling grids) so an impossible deck is a located error with
// the estimate instead of std::bad_alloc: SQDEM_MEMORY_LIMIT (bytes, or with
// a K, M or G suffix) if set, else the machine's physical memory.
#include <string>

namespace sqdem::io {

double memory_budget_bytes();

// "about 3.7 GB"
std::string bytes_text(double bytes);

// Throws std::invalid_argument "<what> would need about X (estimate); this
// machine has Y (SQDEM_MEMORY_LIMIT ...)" when `bytes` exceeds the budget.
void check_memory(const std::string& what, double bytes);

}  // namespace sqdem::io
