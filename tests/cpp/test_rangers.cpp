// The built-in rangers of rangers.hpp against hand arithmetic and brute force:
// the size prior Z = fy H / h (Trajectories paper, eq. 1) with its first-order
// sigma, the depth map's sigma terms, the spread grid's powers of two, and the
// laser sector's nearest return found by scanning every beam; GroundPlane's
// noise and a calibration's covariance against the ground point's derivatives.
#include <cmath>
#include <limits>
#include <vector>

#include "catch_compat.hpp"
#include "rangefuse/rangers.hpp"

using rangefuse::Box;
using rangefuse::BoxRay;
using rangefuse::Estimate;
using rangefuse::PinholeCamera;

namespace {

const PinholeCamera<double> camera = PinholeCamera<double>::create(500.0, 500.0, 320.0, 240.0, 640.0, 480.0).value;

}  // namespace

TEST_CASE("the size prior is fy H / h with its first-order sigma on the box's ray", "[rangers]") {
  const Box<double> box{340.0, 100.0, 380.0, 200.0};  // h = 100 px, centre column 360
  const BoxRay<double> ray = rangefuse::box_ray(camera, box);
  const rangefuse::SizePriorParams<double> p{1.7, 0.07, 1.0, 0.02};
  const Estimate<double> e = rangefuse::size_prior_estimate(p, camera, box, ray);
  const double z = 500.0 * 1.7 / 100.0, edge = std::hypot(1.0, 0.02 * 100.0);
  const double bearing = std::atan((360.0 - 320.0) / 500.0);
  CHECK(e.on_ray);
  CHECK(e.depth == Approx(z).epsilon(1e-14));
  CHECK(e.depth_sigma == Approx(z * std::hypot(0.07, std::sqrt(2.0) * edge / 100.0)).epsilon(1e-12));
  CHECK(e.xy.x == Approx(z).epsilon(1e-14));
  CHECK(e.xy.y == Approx(-z * std::tan(bearing)).epsilon(1e-12));
  // J = [[1, 0], [-tan b, -z / cos^2 b]] on (z, b); the bearing's sigma is the centre's edge / sqrt(2) over fx.
  const double sb = e.bearing_sigma, sz = e.depth_sigma, t = std::tan(bearing),
               c2 = std::cos(bearing) * std::cos(bearing);
  CHECK(sb == Approx(edge / std::sqrt(2.0) / 500.0 * c2).epsilon(1e-6));  // d atan(u / f) / du = cos^2 b / f
  CHECK(e.cov.xx == Approx(sz * sz).epsilon(1e-12));
  CHECK(e.cov.xy == Approx(-t * sz * sz).epsilon(1e-12));
  CHECK(e.cov.yy == Approx(t * t * sz * sz + (z / c2) * (z / c2) * sb * sb).epsilon(1e-12));
  // The bias is the height spread's part alone, along the ray: J diag((0.07 z)^2, 0) J^T.
  const double sh = 0.07 * z;
  CHECK(e.bias.xx == Approx(sh * sh).epsilon(1e-12));
  CHECK(e.bias.xy == Approx(-t * sh * sh).epsilon(1e-12));
  CHECK(e.bias.yy == Approx(t * t * sh * sh).epsilon(1e-12));
}

TEST_CASE("the depth map's sigma adds the spread, the sensor and the shared error in quadrature", "[rangers]") {
  const Box<double> box{300.0, 100.0, 340.0, 220.0};
  const BoxRay<double> ray = rangefuse::box_ray(camera, box);
  const rangefuse::DepthMapNoise<double> p{0.004, 0.05, 1.0, 0.02};
  const double z = 6.0, mad = 0.1, n = 400.0, inefficiency = std::sqrt(std::acos(-1.0) / 2);
  const Estimate<double> e = rangefuse::depth_map_estimate(p, camera.mount, box, ray, z, mad, n, inefficiency);
  const double spread = inefficiency * 1.4826 * mad / std::sqrt(n);
  const double expected = std::sqrt(spread * spread + std::pow(0.004 * z * z, 2) + std::pow(0.05 * z, 2));
  CHECK(e.depth_sigma == Approx(expected).epsilon(1e-12));
  CHECK(e.depth == z);
  const Estimate<double> none =
      rangefuse::depth_map_estimate(p, camera.mount, box, ray, std::numeric_limits<double>::quiet_NaN(), mad, n, 1.0);
  CHECK_FALSE(none.usable());
}

TEST_CASE("the spread reads a box on a power-of-two grid of about 512 samples", "[rangers]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(rangefuse::spread_step(Box<double>{0, 0, 32, 16}, 640.0, 480.0, 1.0) == 1);      // 512 px
  CHECK(rangefuse::spread_step(Box<double>{0, 0, 64, 32}, 640.0, 480.0, 1.0) == 2);      // 2048 px: sqrt(4)
  CHECK(rangefuse::spread_step(Box<double>{0, 0, 128, 64}, 640.0, 480.0, 1.0) == 4);     // 8192 px: sqrt(16)
  CHECK(rangefuse::spread_step(Box<double>{0, 0, 128, 63}, 640.0, 480.0, 1.0) == 2);     // just under: floor
  CHECK(rangefuse::spread_step(Box<double>{-64, 0, 64, 64}, 640.0, 480.0, 1.0) == 2);    // clipped to 64 x 64
  CHECK(rangefuse::spread_step(Box<double>{0, 0, 128, 64}, 640.0, 480.0, 0.25) == 2);    // a quarter-size map
  CHECK(rangefuse::spread_step(Box<double>{nan, 0, 640, 480}, 640.0, 480.0, 1.0) == 1);  // NaN box
}

TEST_CASE("the laser sector takes the nearest beam between the box's edges, by brute force", "[rangers]") {
  std::vector<double> ranges(1080);
  for (std::size_t i = 0; i < ranges.size(); ++i) ranges[i] = 10.0 + 0.01 * static_cast<double>(i % 37);
  ranges[560] = 4.0;  // inside the box's sector (near +1.25 deg)
  ranges[300] = 1.0;  // far outside it
  const auto scan = rangefuse::LaserScan<double>::hokuyo_utm30lx(ranges.data(), ranges.size()).value;
  const Box<double> box{280.0, 100.0, 330.0, 300.0};
  const rangefuse::LaserSectorParams<double> p{rangefuse::Mount<double>{}, 0.03, 0.3};
  const Estimate<double> e = rangefuse::laser_sector_estimate(p, camera, scan, box);
  // Brute force: the level, undistorted pinhole's sector is [-atan((x2 - cx) / fx), -atan((x1 - cx) / fx)].
  const double lo = -std::atan((330.0 - 320.0) / 500.0), hi = -std::atan((280.0 - 320.0) / 500.0);
  double nearest = std::numeric_limits<double>::infinity(), angle = 0;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double a = scan.angle(i);
    if (a >= lo && a <= hi && ranges[i] < nearest) nearest = ranges[i], angle = a;
  }
  CHECK_FALSE(e.on_ray);
  CHECK(e.xy.x == Approx(nearest * std::cos(angle)).epsilon(1e-12));
  CHECK(e.xy.y == Approx(nearest * std::sin(angle)).epsilon(1e-12));
  CHECK(e.depth == Approx(nearest * std::cos(angle)).epsilon(1e-12));
  CHECK(e.usable());
}

TEST_CASE("a calibration's covariance reaches the ground as the geometry's derivatives say", "[rangers]") {
  // A level camera (no roll or yaw) h above the ground, pitched theta down: the
  // centre column's foot row v has depression a = theta + atan((v - cy) / fy) and
  // meets the ground at d = h / tan(a), so dd/dpitch = -(d^2 + h^2) / h, dd/dz =
  // d / h and the point moves with the camera's x and y one for one.
  PinholeCamera<double> c = camera;
  const double h = 4.0, theta = 0.1, v = 300.0;
  c.mount = rangefuse::Mount<double>::create(1.0, -2.0, h, 0.0, theta, 0.0).value;
  const double a = theta + std::atan((v - 240.0) / 500.0), d = h / std::tan(a);
  const auto only = [](int k, double variance) {
    std::vector<double> cov(49, 0.0);
    cov[static_cast<std::size_t>(8 * k)] = variance;
    return cov;
  };
  const double sigma = 1e-3;
  const auto pitch = rangefuse::calibration_ground_cov(c, only(5, sigma * sigma).data(), 320.0, v, 1e-3);
  CHECK(pitch.xx == Approx(std::pow((d * d + h * h) / h * sigma, 2)).epsilon(1e-7));
  CHECK(std::fabs(pitch.xy) < 1e-12);
  CHECK(std::fabs(pitch.yy) < 1e-12);
  const auto height = rangefuse::calibration_ground_cov(c, only(3, sigma * sigma).data(), 320.0, v, 1e-3);
  CHECK(height.xx == Approx(std::pow(d / h * sigma, 2)).epsilon(1e-7));
  const auto y = rangefuse::calibration_ground_cov(c, only(2, sigma * sigma).data(), 320.0, v, 1e-3);
  CHECK(y.yy == Approx(sigma * sigma).epsilon(1e-7));
  CHECK(std::fabs(y.xx) < 1e-12);
  // GroundPlane's closed form (ground_plane_cov) for a pitch and a height error,
  // against the same errors as a calibration's, by central differences.
  std::vector<double> both(49, 0.0);
  both[8 * 3] = 0.02 * 0.02, both[8 * 5] = sigma * sigma;
  const auto numeric = rangefuse::calibration_ground_cov(c, both.data(), 320.0, v, 1e-3);
  const auto closed = rangefuse::ground_plane_cov(d, 0.0, h, 0.02, sigma, 0.0, 500.0, 0.0);
  CHECK(closed.xx == Approx(numeric.xx).epsilon(1e-7));
  CHECK(std::fabs(closed.xy) < 1e-12);
  // A pixel above the horizon has no ground point, so no covariance either.
  const auto sky = rangefuse::calibration_ground_cov(c, only(5, sigma * sigma).data(), 320.0, 10.0, 1e-3);
  CHECK(std::isnan(sky.xx));
}
