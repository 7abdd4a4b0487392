// detail::linear_sum_assignment against brute force over every assignment of
// small random matrices, in double and float, wide and tall, with forbidden pairs.
#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "brute_force_assignment.hpp"
#include "catch_compat.hpp"
#include "rangefuse/detail/assignment.hpp"

using rangefuse::Status;

namespace {

template <class T>
void check_random(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> size(0, 5), value(0, 6);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const auto nr = static_cast<std::size_t>(size(rng)), nc = static_cast<std::size_t>(size(rng));
    std::vector<T> cost(nr * nc);
    for (T& c : cost) c = u(rng) < 0.15 ? std::numeric_limits<T>::infinity() : static_cast<T>(value(rng));
    const auto need = rangefuse::detail::assignment_workspace_size(nr, nc);
    std::vector<T> values(need.values);
    std::vector<std::ptrdiff_t> indices(need.indices), col(nr);
    const Status status = rangefuse::detail::linear_sum_assignment<T>(
        cost.data(), nr, nc, static_cast<std::ptrdiff_t>(nc), 1, false,
        {values.data(), values.size(), indices.data(), indices.size()}, col.data());
    const double expected = rangefuse::test::brute_force_assignment(cost, nr, nc);
    INFO("nr=" << nr << " nc=" << nc << " trial " << trial);
    if (!(expected < std::numeric_limits<double>::infinity())) {
      CHECK((status == Status::infeasible_assignment || (nr == 0 || nc == 0)));
      continue;
    }
    REQUIRE(status == Status::ok);
    double total = 0;
    std::vector<bool> used(nc, false);
    std::size_t pairs = 0;
    for (std::size_t r = 0; r < nr; ++r) {
      if (col[r] < 0) continue;
      const auto c = static_cast<std::size_t>(col[r]);
      CHECK_FALSE(used[c]);
      used[c] = true, ++pairs;
      total += static_cast<double>(cost[r * nc + c]);
    }
    CHECK(pairs == std::min(nr, nc));
    CHECK(total == Approx(expected));
  }
}

}  // namespace

TEST_CASE("linear_sum_assignment equals brute force on small matrices", "[assignment]") {
  check_random<double>(1);
  check_random<float>(2);
}

TEST_CASE("linear_sum_assignment refuses NaN and a too small workspace", "[assignment]") {
  const double cost[4] = {1.0, std::numeric_limits<double>::quiet_NaN(), 2.0, 3.0};
  double values[8];
  std::ptrdiff_t indices[16], col[2];
  CHECK(rangefuse::detail::linear_sum_assignment<double>(cost, 2, 2, 2, 1, false, {values, 8, indices, 16}, col) ==
        Status::invalid_cost);
  const double fine[4] = {1.0, 2.0, 2.0, 1.0};
  CHECK(rangefuse::detail::linear_sum_assignment<double>(fine, 2, 2, 2, 1, false, {values, 1, indices, 16}, col) ==
        Status::scratch_too_small);
  REQUIRE(rangefuse::detail::linear_sum_assignment<double>(fine, 2, 2, 2, 1, false, {values, 8, indices, 16}, col) ==
          Status::ok);
  CHECK(col[0] == 0);
  CHECK(col[1] == 1);
}
