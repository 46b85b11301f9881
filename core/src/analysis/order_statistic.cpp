// Order statistics over ranks by bisection on the ordered bit patterns.
#include "sqdem/analysis/order_statistic.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace sqdem::analysis {

namespace {
// An unsigned key in the order of the doubles (-0 and +0 differ by one).
std::uint64_t key_of(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits >> 63 ? ~bits : bits | (std::uint64_t{1} << 63);
}
double value_of(std::uint64_t key) {
  const std::uint64_t bits = key >> 63 ? key & ~(std::uint64_t{1} << 63) : ~key;
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}
}  // namespace

double kth_smallest(const ObserverComm& comm, const std::vector<double>& values, long k) {
  long bad = 0;
  std::vector<std::uint64_t> keys(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (std::isnan(values[i])) ++bad;
    keys[i] = key_of(values[i]);
  }
  long counts[2] = {static_cast<long>(values.size()), bad};
  comm.sum(counts, 2);
  if (counts[1] > 0)
    throw std::invalid_argument("kth_smallest: " + std::to_string(counts[1]) + " NaN value(s)");
  if (k < 0 || k >= counts[0])
    throw std::invalid_argument("kth_smallest: k = " + std::to_string(k) + " of " +
                                std::to_string(counts[0]) + " values");
  // The smallest key with more than k keys at or below it, bit by bit from the top.
  std::uint64_t key = 0;
  for (int bit = 63; bit >= 0; --bit) {
    const std::uint64_t below = key | ((std::uint64_t{1} << bit) - 1);  // the top half stays open
    long at_or_below = 0;
    for (std::uint64_t x : keys) at_or_below += x <= below ? 1 : 0;
    at_or_below = comm.sum(at_or_below);
    if (at_or_below <= k) key |= std::uint64_t{1} << bit;
  }
  return value_of(key);
}

}  // namespace sqdem::analysis
