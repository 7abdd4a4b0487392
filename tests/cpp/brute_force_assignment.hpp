// The reference for linear_sum_assignment, shared by its Catch2 test and its fuzzer.
#pragma once

#include <algorithm>
#include <cstddef>
#include <limits>
#include <numeric>
#include <vector>

namespace rangefuse::test {

// The least total cost over all injections of the shorter side of the
// row-major nr x nc `cost`, by enumeration; inf if none is allowed.
template <class T>
double brute_force_assignment(const std::vector<T>& cost, std::size_t nr, std::size_t nc) {
  const std::size_t small = std::min(nr, nc), large = std::max(nr, nc);
  std::vector<std::size_t> pick(large);
  std::iota(pick.begin(), pick.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double total = 0;
    for (std::size_t k = 0; k < small; ++k) {
      total += nr <= nc ? static_cast<double>(cost[k * nc + pick[k]]) : static_cast<double>(cost[pick[k] * nc + k]);
    }
    best = std::min(best, total);
  } while (std::next_permutation(pick.begin(), pick.end()));
  return best;
}

}  // namespace rangefuse::test
