#pragma once
// The k-th smallest of values spread over the ranks of an ObserverComm
// (a percentile bed height, a median split), found exactly without
// gathering them: a bisection on the doubles' ordered bit patterns, one sum
// over the ranks of a count per bit (64 reductions). The result is one of
// the values, the same on every rank and the same as on one rank.
#include <cstdint>
#include <vector>

#include "sqdem/plugin/observer_comm.hpp"

namespace sqdem::analysis {

// k counts from 0 over all ranks' values (collective). Throws
// std::invalid_argument unless 0 <= k < the number of values, or if a value
// is NaN.
double kth_smallest(const ObserverComm& comm, const std::vector<double>& values, long k);

}  // namespace sqdem::analysis
