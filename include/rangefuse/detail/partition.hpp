// Contiguous work ranges of about equal weight (pixels per box) for a batch
// split across workers. Heap-free; used by the Python bindings' thread pool and
// by the fuzzer, and tested on its own.
#pragma once

#include <cstddef>

#include "rangefuse/config.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {
namespace detail {

// Splits items [0, count) into n = min(parts, count) contiguous, non-empty
// ranges [bounds[k], bounds[k + 1]), k < n. Range k ends once the running
// weight reaches (k + 1)/n of the total, but always takes at least one item and
// leaves one for each later range, so a heavy last item (or all-zero weights)
// never leaves a range empty. bounds must hold n + 1 entries. Returns n; 0 when
// count or parts is 0 (bounds[0] = 0 then).
inline std::size_t split_by_weight(const std::size_t* weights, std::size_t count, std::size_t parts,
                                   std::size_t* bounds) noexcept {
  bounds[0] = 0;
  const std::size_t n = parts < count ? parts : count;
  if (n == 0) return 0;
  double total = 0;  // a share of the total is all that matters: double is exact enough
  for (std::size_t i = 0; i < count; ++i) total += static_cast<double>(weights[i]);
  double done = 0;
  std::size_t i = 0;
  for (std::size_t k = 1; k < n; ++k) {
    const std::size_t first = bounds[k - 1] + 1, last = count - (n - k);
    const double target = total * static_cast<double>(k) / static_cast<double>(n);
    for (; i < first; ++i) done += static_cast<double>(weights[i]);
    while (i < last && done < target) done += static_cast<double>(weights[i++]);
    bounds[k] = i;
  }
  bounds[n] = count;
  return n;
}

}  // namespace detail
}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
