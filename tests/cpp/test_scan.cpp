#include <array>

#include "catch_compat.hpp"
#include "rangefuse/scan.hpp"

using rangefuse::deg_to_rad;
using rangefuse::LaserScan;
using rangefuse::Status;
using rangefuse::test::close;

TEST_CASE("Hokuyo UTM-30LX layout reproduces the Trajectories paper eq. 9", "[scan]") {
  std::array<double, 1080> ranges{};
  ranges.fill(1.0);
  const auto scan = LaserScan<double>::hokuyo_utm30lx(ranges.data(), ranges.size());
  REQUIRE(scan.ok());
  for (int value = 1; value <= 1080; ++value) {
    // Eq. 9: alpha = (-270/2 + value/1080 * 270) * pi / 180.
    const double alpha = (-270.0 / 2 + value / 1080.0 * 270.0) * rangefuse::pi_v<double> / 180.0;
    INFO("value=" << value);
    CHECK(close(scan.value.angle(static_cast<std::size_t>(value - 1)), alpha));
  }
  CHECK(scan.value.angle(539) == 0.0);
  CHECK(LaserScan<double>::hokuyo_utm30lx(ranges.data(), 1000).status == Status::invalid_beam_count);
}

TEST_CASE("LaserScan validity follows ROS LaserScan", "[scan]") {
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  const double ranges[] = {1.0, nan, inf, -1.0, 0.05, 5.0, 10.0, 10.5};
  const auto scan = LaserScan<double>::create(ranges, 8, -0.4, 0.1, 0.1, 10.0);
  REQUIRE(scan.ok());
  const bool expected[] = {true, false, false, false, false, true, true, false};
  for (std::size_t i = 0; i < 8; ++i) CHECK(scan.value.is_valid(i) == expected[i]);
  CHECK(std::isnan(scan.value.point(1).x));
  CHECK(close(scan.value.point(5).x, 5.0 * std::cos(-0.4 + 5 * 0.1)));
  CHECK(close(scan.value.point(5).y, 5.0 * std::sin(-0.4 + 5 * 0.1)));
}

TEST_CASE("LaserScan rejects bad layouts", "[scan]") {
  const double r[] = {1.0};
  CHECK(LaserScan<double>::create(r, 1, 0.0, 0.0).status == Status::invalid_angle_increment);
  CHECK(LaserScan<double>::create(r, 1, 0.0, -0.1).status == Status::invalid_angle_increment);
  CHECK(LaserScan<double>::create(r, 1, std::nan(""), 0.1).status == Status::invalid_angle_min);
  CHECK(LaserScan<double>::create(r, 1, 0.0, 0.1, 5.0, 1.0).status == Status::inverted_range_limits);
  CHECK(LaserScan<double>::create(r, 1, 0.0, 0.1, -1.0, 1.0).status == Status::invalid_range_min);
  CHECK(LaserScan<double>::create(r, 1, 0.0, 0.1, 0.0, std::nan("")).status == Status::invalid_range_max);
}

TEST_CASE("beam_index and nearest_in_sector against brute force", "[scan]") {
  double ranges[41];
  for (int i = 0; i < 41; ++i) ranges[i] = 3.0 + std::fabs(i - 25) * 0.1;
  ranges[26] = std::nan("");
  const auto scan = LaserScan<double>::create(ranges, 41, deg_to_rad(-20.0), deg_to_rad(1.0));
  REQUIRE(scan.ok());
  CHECK(scan.value.beam_index(0.0) == 20);
  CHECK(scan.value.beam_index(deg_to_rad(-20.4)) == 0);
  CHECK(scan.value.beam_index(deg_to_rad(-20.6)) == -1);
  CHECK(scan.value.beam_index(deg_to_rad(20.4)) == 40);
  CHECK(scan.value.beam_index(deg_to_rad(21.0)) == -1);
  CHECK(scan.value.beam_index(std::nan("")) == -1);
  for (double lo_deg = -25; lo_deg <= 25; lo_deg += 2.5) {
    for (double hi_deg = lo_deg; hi_deg <= 25; hi_deg += 3.5) {
      double best = std::nan("");
      for (std::size_t i = 0; i < 41; ++i) {
        const double a = scan.value.angle(i);
        if (a >= deg_to_rad(lo_deg) && a <= deg_to_rad(hi_deg) && scan.value.is_valid(i) && !(ranges[i] >= best)) {
          best = ranges[i];
        }
      }
      const auto hit = scan.value.nearest_in_sector(deg_to_rad(lo_deg), deg_to_rad(hi_deg));
      INFO("lo=" << lo_deg << " hi=" << hi_deg);
      CHECK(close(hit.range, best));
    }
  }
  // The exact beam angle is inside a sector that starts or ends on it.
  const double a10 = scan.value.angle(10);
  CHECK(scan.value.nearest_in_sector(a10, a10).index == 10);
  CHECK(std::isnan(scan.value.nearest_in_sector(0.2, 0.1).range));
}
