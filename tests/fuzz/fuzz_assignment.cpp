// libFuzzer harness for detail/assignment.hpp: random costs up to 6 x 6 (ties,
// forbidden +inf pairs, NaN and -inf), checked against brute force over every
// injection of the shorter side: the optimal total, min(rows, cols) distinct
// pairs, infeasible exactly when no allowed injection exists.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "../cpp/brute_force_assignment.hpp"
#include "fuzz_input.hpp"
#include "rangefuse/detail/assignment.hpp"

using rangefuse::Status;
using rangefuse::fuzz::Reader;
using rangefuse::fuzz::require;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  const std::size_t nr = in.take<std::uint8_t>() % 7, nc = in.take<std::uint8_t>() % 7;
  std::vector<double> cost(nr * nc);
  bool invalid = false;
  for (double& c : cost) {
    const std::uint8_t kind = in.take<std::uint8_t>();
    c = kind < 30    ? std::numeric_limits<double>::infinity()
        : kind < 33  ? std::numeric_limits<double>::quiet_NaN()
        : kind < 35  ? -std::numeric_limits<double>::infinity()
        : kind < 140 ? static_cast<double>(kind % 5)  // ties
                     : in.in(-1e3, 1e3);
    invalid = invalid || std::isnan(c) || c == -std::numeric_limits<double>::infinity();
  }
  const auto need = rangefuse::detail::assignment_workspace_size(nr, nc);
  std::vector<double> values(need.values);
  std::vector<std::ptrdiff_t> indices(need.indices), col(nr);
  const Status status = rangefuse::detail::linear_sum_assignment<double>(
      cost.data(), nr, nc, static_cast<std::ptrdiff_t>(nc), 1, false,
      {values.data(), values.size(), indices.data(), indices.size()}, col.data());
  if (nr == 0 || nc == 0) {
    require(status == Status::ok);
    return 0;
  }
  if (invalid) {
    require(status == Status::invalid_cost);
    return 0;
  }
  const double expected = rangefuse::test::brute_force_assignment(cost, nr, nc);
  if (!(expected < std::numeric_limits<double>::infinity())) {
    require(status == Status::infeasible_assignment);
    return 0;
  }
  require(status == Status::ok);
  std::vector<bool> used(nc, false);
  std::size_t pairs = 0;
  double total = 0;
  for (std::size_t r = 0; r < nr; ++r) {
    if (col[r] < 0) continue;
    const auto c = static_cast<std::size_t>(col[r]);
    require(c < nc && !used[c]);
    used[c] = true, ++pairs;
    total += cost[r * nc + c];
  }
  require(pairs == std::min(nr, nc));
  require(std::fabs(total - expected) <= 1e-9 * (1 + std::fabs(expected)));
  return 0;
}
