// A frame of built-in rangers (frame.hpp) against hand arithmetic and the
// one-box functions it runs for each box: rows valid only when every value is
// finite, the fused mask in the frame's bit positions, rows carried into the
// world by a pose (R p + t, R C R^T), and per-box loops equal to one box at a time.
#include <cmath>
#include <cstdint>
#include <limits>

#include "catch_compat.hpp"
#include "rangefuse/frame.hpp"

using rangefuse::Box;
using rangefuse::BoxRay;
using rangefuse::Cov2;
using rangefuse::Estimate;
using rangefuse::ObservationRow;
using rangefuse::PinholeCamera;
using rangefuse::Point2;

namespace {

const PinholeCamera<double> camera = PinholeCamera<double>::create(500.0, 500.0, 320.0, 240.0, 640.0, 480.0).value;
const double not_a_number = std::numeric_limits<double>::quiet_NaN();

}  // namespace

TEST_CASE("a row's range is z / cos(bearing), and a row with anything non-finite is NaN", "[frame]") {
  const ObservationRow<double> row = rangefuse::observation_row(4.0, 0.25, Point2<double>{4.0, -1.0}, {0.1, 0.01, 0.2});
  CHECK(row.valid);
  CHECK(row.range == Approx(4.0 / std::cos(0.25)).epsilon(1e-15));
  CHECK(row.x == 4.0);
  CHECK(row.y == -1.0);
  CHECK(row.cov.xy == 0.01);
  const double inf = std::numeric_limits<double>::infinity();
  const ObservationRow<double> bad[] = {
      rangefuse::observation_row(0.0, 0.1, Point2<double>{0.0, 0.0}, {0.1, 0.0, 0.1}),           // z must be > 0
      rangefuse::observation_row(4.0, not_a_number, Point2<double>{4.0, 0.0}, {0.1, 0.0, 0.1}),  // no bearing
      rangefuse::observation_row(4.0, 0.1, Point2<double>{4.0, 0.0}, {inf, 0.0, 0.1}),           // an inf variance
      rangefuse::observation_row(1e308, 1.5, Point2<double>{1e308, 0.0}, {0.1, 0.0, 0.1}),       // the range overflows
      rangefuse::observation_row(4.0, 0.1, Point2<double>{4.0, 0.0}, {0.0, 0.0, 0.0}),           // underflowed to zero
      rangefuse::observation_row(4.0, 0.1, Point2<double>{4.0, 0.0}, {-0.1, 0.0, 0.1}),          // a negative variance
      rangefuse::observation_row(4.0, 0.1, Point2<double>{4.0, 0.0}, {1.0, 2.0, 1.0}),           // eigenvalues 3 and -1
  };
  for (const ObservationRow<double>& r : bad) {
    CHECK_FALSE(r.valid);
    CHECK(std::isnan(r.range));
    CHECK(std::isnan(r.x));
    CHECK(std::isnan(r.y));
    CHECK(std::isnan(r.cov.xx));
    CHECK(std::isnan(r.cov.xy));
    CHECK(std::isnan(r.cov.yy));
  }
  CHECK(bad[1].depth == 4.0);  // the measured depth and bearing are kept
}

TEST_CASE("a fused mask's bit j becomes the frame's bit positions[j]", "[frame]") {
  const int positions[] = {3, 0, 5};
  CHECK(rangefuse::frame_sources(0b101u, positions, 3) == (std::int64_t{1} << 3 | std::int64_t{1} << 5));
  CHECK(rangefuse::frame_sources(0b010u, positions, 3) == 1);
  CHECK(rangefuse::frame_sources(0u, positions, 3) == 0);
  CHECK(rangefuse::frame_sources(0b111u, positions, 2) == (std::int64_t{1} << 3 | 1));  // only the first 2 are present
}

TEST_CASE("a row goes into the world as R p + t with covariance R C R^T plus the pose's", "[frame]") {
  const double pi = std::acos(-1.0);
  const auto pose = rangefuse::Pose2D<double>::create(1.0, 2.0, pi / 2).value;  // no pose covariance
  ObservationRow<double> row = rangefuse::observation_row(3.0, 0.0, Point2<double>{3.0, 0.0}, {0.09, 0.0, 0.01});
  rangefuse::row_to_world(pose, &row);
  CHECK(row.x == Approx(1.0).margin(1e-15));  // (1, 2) + R(90 deg) (3, 0) = (1, 5)
  CHECK(row.y == Approx(5.0).epsilon(1e-15));
  CHECK(row.cov.xx == Approx(0.01).epsilon(1e-14));  // the axes swap
  CHECK(row.cov.yy == Approx(0.09).epsilon(1e-14));
  CHECK(row.cov.xy == Approx(0.0).margin(1e-17));
  const double cov[9] = {0.04, 0.0, 0.0, 0.0, 0.04, 0.0, 0.0, 0.0, 0.0};
  const auto uncertain = rangefuse::Pose2D<double>::create(0.0, 0.0, 0.0, cov).value;
  ObservationRow<double> r2 = rangefuse::observation_row(3.0, 0.0, Point2<double>{3.0, 0.0}, {0.09, 0.0, 0.01});
  rangefuse::row_to_world(uncertain, &r2);
  CHECK(r2.cov.xx == Approx(0.13).epsilon(1e-14));  // the pose's position variance adds
  CHECK(r2.cov.yy == Approx(0.05).epsilon(1e-14));
  ObservationRow<double> invalid = rangefuse::observation_row(-1.0, 0.0, Point2<double>{-1.0, 0.0}, {0.1, 0.0, 0.1});
  rangefuse::row_to_world(pose, &invalid);
  CHECK(std::isnan(invalid.x));  // an invalid row stays NaN, not moved by the pose
  // Checked again in the world: a pose covariance of 1e308 (valid as a pose) overflows the row's.
  const double huge[9] = {1e308, 0.0, 0.0, 0.0, 1e308, 0.0, 0.0, 0.0, 1e308};
  const auto vague = rangefuse::Pose2D<double>::create(0.0, 0.0, 0.3, huge);
  REQUIRE(vague.status == rangefuse::Status::ok);
  ObservationRow<double> r3 = rangefuse::observation_row(3.0, 0.0, Point2<double>{3.0, 0.0}, {0.09, 0.0, 0.01});
  rangefuse::row_to_world(vague.value, &r3);
  CHECK_FALSE(r3.valid);
  CHECK(std::isnan(r3.cov.xx));
  CHECK(r3.depth == 3.0);  // as measured
}

TEST_CASE("the frame's loops give each box what the one-box functions give it", "[frame]") {
  const Box<double> boxes[3] = {
      {300.0, 100.0, 340.0, 220.0}, {100.0, 150.0, 130.0, 230.0}, {500.0, 90.0, 560.0, 260.0}};
  BoxRay<double> rays[3];
  rays[0].bearing = 42.0;
  rangefuse::locate_boxes(camera, boxes, 1, 3, rays);
  CHECK(rays[0].bearing == 42.0);  // outside [begin, end): untouched
  for (int i = 1; i < 3; ++i) CHECK(rays[i].bearing == rangefuse::box_ray(camera, boxes[i]).bearing);
  rangefuse::locate_boxes(camera, boxes, 0, 1, rays);
  const rangefuse::DepthMapNoise<double> noise{0.004, 0.05, 1.0, 0.02};
  const double z[3] = {6.0, not_a_number, 9.0}, mad[3] = {0.1, 0.1, not_a_number};
  const std::int64_t counts[3] = {400, -1, 900};
  Estimate<double> e[3];
  rangefuse::depth_map_estimates(noise, rangefuse::Statistic::median, camera, boxes, rays, z, mad, counts, 3, e);
  const double inefficiency = std::sqrt(std::acos(-1.0) / 2);  // the median's, for Gaussian pixels
  const double samples[3] = {400.0, 0.0, 900.0};               // a negative count: no pixel
  for (int i = 0; i < 3; ++i) {
    const Estimate<double> one =
        rangefuse::depth_map_estimate(noise, camera.mount, boxes[i], rays[i], z[i], mad[i], samples[i], inefficiency);
    CHECK(e[i].usable() == one.usable());
    if (one.usable()) CHECK(e[i].depth_sigma == Approx(one.depth_sigma).epsilon(1e-15));
  }
  CHECK(e[0].usable());
  CHECK_FALSE(e[1].usable());  // nothing read
  const rangefuse::SizePriorParams<double> prior{1.7, 0.07, 1.0, 0.02};
  Estimate<double> sp[3];
  rangefuse::size_prior_estimates(prior, camera, boxes, rays, 3, sp);
  const Estimate<double>* sources[2] = {sp, e};
  const auto gate = rangefuse::FusionGate<double>::create(0.997).value;
  rangefuse::Fused<double> fused[3];
  rangefuse::fuse_boxes(camera, gate, sources, 2, rays, 3, fused);
  for (int i = 0; i < 3; ++i) {
    const Estimate<double> pair[2] = {sp[i], e[i]};
    const rangefuse::Fused<double> one = rangefuse::fuse(
        pair, 2, gate, rays[i], [&](double d) { return rangefuse::ray_point(camera.mount, rays[i], d); });
    CHECK(fused[i].sources == one.sources);
    CHECK((fused[i].depth == one.depth || (std::isnan(fused[i].depth) && std::isnan(one.depth))));
  }
  CHECK(fused[1].sources == 1u);  // the depth map read nothing there: the size prior alone
  CHECK(fused[0].sources == 3u);
}

TEST_CASE("the tracker takes a row's covariance only when it is symmetric positive definite", "[frame]") {
  const double pd[4] = {0.04, 0.01, 0.01, 0.09}, indefinite[4] = {0.04, 0.1, 0.1, 0.09};
  const double asymmetric[4] = {0.04, 0.01, 0.02, 0.09}, rounded[4] = {0.04, 0.01, 0.01 + 1e-12, 0.09};
  const auto kept = rangefuse::tracker_observation(1.0, 2.0, pd, 3u, 0.25);
  CHECK(kept.xx == 0.04);
  CHECK(kept.xy == 0.01);
  CHECK(kept.yy == 0.09);
  CHECK(kept.source == 3u);
  CHECK(rangefuse::tracker_observation(1.0, 2.0, rounded, 0u, 0.25).xy == Approx(0.01).epsilon(1e-9));
  for (const double* refused : {indefinite, asymmetric, static_cast<const double*>(nullptr)}) {
    const auto z = rangefuse::tracker_observation(1.0, 2.0, refused, 0u, 0.25);
    CHECK(z.xx == 0.25);  // 0.04 * 0.09 < 0.1^2, an asymmetry of 1e-2, or none: the fallback
    CHECK(z.xy == 0.0);
    CHECK(z.yy == 0.25);
  }
  const ObservationRow<double> row = rangefuse::observation_row(4.0, 0.0, Point2<double>{4.0, 0.0}, {0.04, 0.0, 0.09});
  const auto from_row = rangefuse::tracker_observation(row, 1u, 0.25);
  CHECK(from_row.x == 4.0);
  CHECK(from_row.yy == 0.09);
}
