#include <algorithm>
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

// ROS laser_geometry projectLaser keeps range_min <= r < range_max (REP-117:
// range_max is "no return"); both limits are hit exactly here.
TEST_CASE("LaserScan validity follows ROS LaserScan", "[scan]") {
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  const double ranges[] = {1.0, nan, inf, -1.0, 0.05, 5.0, 10.0, 10.5, 0.1, std::nextafter(10.0, 0.0)};
  const auto scan = LaserScan<double>::create(ranges, 10, -0.4, 0.1, 0.1, 10.0);
  REQUIRE(scan.ok());
  const bool expected[] = {true, false, false, false, false, true, false, false, true, true};
  for (std::size_t i = 0; i < 10; ++i) CHECK(scan.value.is_valid(i) == expected[i]);
  CHECK(std::isnan(scan.value.point(1).x));
  CHECK(close(scan.value.point(5).x, 5.0 * std::cos(-0.4 + 5 * 0.1)));
  CHECK(close(scan.value.point(5).y, 5.0 * std::sin(-0.4 + 5 * 0.1)));
}

TEST_CASE("LaserScan rejects bad layouts", "[scan]") {
  const double r[] = {1.0};
  CHECK(LaserScan<double>::create(r, 1, 0.0, 0.0).status == Status::invalid_angle_increment);
  CHECK(LaserScan<double>::create(r, 1, 0.0, std::numeric_limits<double>::infinity()).status ==
        Status::invalid_angle_increment);
  CHECK(LaserScan<double>::create(r, 1, 0.0, -0.1).ok());  // clockwise, as ROS allows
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
  // angle_lo > angle_hi is the sector through the +-pi seam: here it misses the scan.
  CHECK(std::isnan(scan.value.nearest_in_sector(deg_to_rad(30.0), deg_to_rad(-30.0)).range));
  CHECK(std::isnan(scan.value.nearest_in_sector(std::nan(""), 0.1).range));
}

// Brute force over the contract: the sector is swept counter-clockwise from
// angle_lo to angle_hi, so its width is angle_hi - angle_lo (at most a turn),
// or that plus whole turns when angle_hi < angle_lo; beam i is inside when its
// angle, taken counter-clockwise from angle_lo modulo 2 pi, is at most the width.
void check_sectors_against_brute_force(const LaserScan<double>& scan) {
  const double turn = 2 * rangefuse::pi_v<double>;
  for (double lo = -7.0; lo <= 7.0; lo += 0.37) {
    for (double w = 0.0; w < 1.5; w += 0.29) {
      const double hi = std::remainder(lo + w, turn);  // lo > hi whenever lo + w passes +-pi
      const double width = hi >= lo ? std::min(hi - lo, turn) : std::fmod(hi - lo, turn) + turn;
      double best = std::nan("");
      for (std::size_t i = 0; i < scan.count; ++i) {
        const double offset = std::fmod(std::fmod(scan.angle(i) - lo, turn) + turn, turn);
        if ((offset <= width + 1e-12 || offset >= turn - 1e-12) && scan.is_valid(i) && !(scan.ranges[i] >= best)) {
          best = scan.ranges[i];
        }
      }
      INFO("lo=" << lo << " hi=" << hi);
      const auto hit = scan.nearest_in_sector(lo, hi);
      CHECK((std::isnan(best) ? std::isnan(hit.range) : hit.range == best));
    }
  }
}

TEST_CASE("nearest_in_sector across the +-pi seam, counter-clockwise and clockwise scans", "[scan]") {
  double ranges[360];
  for (int i = 0; i < 360; ++i) ranges[i] = 1.0 + std::fmod(i * 7.31, 13.0);
  ranges[17] = std::nan("");
  const double step = deg_to_rad(1.0);
  const auto ccw = LaserScan<double>::create(ranges, 360, -rangefuse::pi_v<double> + step / 2, step);
  const auto cw = LaserScan<double>::create(ranges, 360, rangefuse::pi_v<double> - step / 2, -step);
  REQUIRE(ccw.ok());
  REQUIRE(cw.ok());
  check_sectors_against_brute_force(ccw.value);
  check_sectors_against_brute_force(cw.value);
  // A rear sector (3.0 to -3.0 through pi) finds the returns on both sides of the seam.
  const auto rear = ccw.value.nearest_in_sector(3.0, -3.0);
  REQUIRE(rear.index >= 0);
  CHECK(std::fabs(rear.angle) > 3.0);
  // beam_index treats angles modulo 2 pi.
  CHECK(ccw.value.beam_index(rangefuse::pi_v<double> + step * 0.6) == 0);
  CHECK(cw.value.beam_index(deg_to_rad(0.4)) == 179);
}
