// split_by_weight: the batch splitter behind box_depth's threads, against a
// brute-force check of its contract on every split case.
#include <cstddef>
#include <random>
#include <vector>

#include "catch_compat.hpp"
#include "rangefuse/detail/partition.hpp"

using rangefuse::detail::split_by_weight;

namespace {

// The contract: n = min(parts, count) ranges, contiguous, covering [0, count),
// none empty, and each range's end is where the running weight first reaches
// (k+1)/n of the total unless that would starve a later range.
void check_split(const std::vector<std::size_t>& weights, std::size_t parts) {
  std::vector<std::size_t> bounds(parts + 1, 12345);
  const std::size_t n = split_by_weight(weights.data(), weights.size(), parts, bounds.data());
  INFO("count=" << weights.size() << " parts=" << parts);
  REQUIRE(n == std::min(parts, weights.size()));
  CHECK(bounds[0] == 0);
  if (n == 0) return;
  CHECK(bounds[n] == weights.size());
  for (std::size_t k = 0; k < n; ++k) CHECK(bounds[k] < bounds[k + 1]);
  double total = 0;
  for (const std::size_t w : weights) total += static_cast<double>(w);
  for (std::size_t k = 1; k < n; ++k) {
    double before = 0;  // weight of the items before bounds[k] minus its last one
    for (std::size_t i = 0; i + 1 < bounds[k]; ++i) before += static_cast<double>(weights[i]);
    const double target = total * static_cast<double>(k) / static_cast<double>(n);
    const bool forced_by_predecessor = bounds[k] == bounds[k - 1] + 1;
    const bool forced_by_successors = bounds[k] == weights.size() - (n - k);
    // Not past the first index that reaches the target, unless forced to.
    CHECK((before < target || forced_by_predecessor));
    double through = before + static_cast<double>(weights[bounds[k] - 1]);
    CHECK((through >= target || forced_by_successors));
  }
}

}  // namespace

TEST_CASE("split_by_weight: the case that aborted Python (heavy last box)", "[partition]") {
  // Issue: rf.box_depth(d, [[0, 0, 5, 5], [0, 0, 1920, 1080]]) on 2 cores gave an empty last range.
  const std::vector<std::size_t> weights{25, 1920 * 1080};
  std::vector<std::size_t> bounds(3);
  REQUIRE(split_by_weight(weights.data(), 2, 2, bounds.data()) == 2);
  CHECK(bounds[0] == 0);
  CHECK(bounds[1] == 1);
  CHECK(bounds[2] == 2);
  check_split(weights, 2);
  check_split({1, 1, 1, 1000000}, 3);
  check_split({1000000, 1, 1, 1}, 3);
}

TEST_CASE("split_by_weight: empty, single, zero and equal weights", "[partition]") {
  check_split({}, 4);
  check_split({7}, 0);
  check_split({7}, 1);
  check_split({7}, 8);
  check_split({0, 0, 0, 0, 0}, 3);
  check_split({5, 5, 5, 5}, 4);
  check_split({5, 5, 5, 5}, 2);
  check_split({0, 0, 9, 0, 0}, 5);
}

TEST_CASE("split_by_weight: random batches against the contract", "[partition]") {
  std::mt19937 rng(20261213);
  for (int trial = 0; trial < 2000; ++trial) {
    const std::size_t count = rng() % 40, parts = 1 + rng() % 12;
    std::vector<std::size_t> weights(count);
    for (std::size_t& w : weights) w = rng() % 4 == 0 ? rng() % 3000000 : rng() % 100;
    check_split(weights, parts);
  }
}
