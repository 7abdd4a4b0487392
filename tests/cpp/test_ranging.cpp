#include "catch_compat.hpp"
#include "rangefuse/polar.hpp"
#include "rangefuse/ranging.hpp"

using rangefuse::Box;
using rangefuse::test::close;

TEST_CASE("triangle similarity: Trajectories paper eqs. 2-3 worked example", "[ranging]") {
  // Detection of Objects and Trajectories..., eq. 2: f = 380 cm * 346 px / 34 cm.
  const double f = rangefuse::focal_from_reference(380.0, 34.0, 346.0);
  CHECK(close(f, 380.0 * 346.0 / 34.0));
  CHECK(std::fabs(f - 3867.0588) < 1e-4);
  // Eq. 3: d = 3867.0588 * 34 / 435 = 302.2529 cm.
  CHECK(std::fabs(rangefuse::distance_from_size(f, 34.0, 435.0) - 302.2529) < 1e-4);
  CHECK(std::isnan(rangefuse::distance_from_size(f, 34.0, 0.0)));
  CHECK(std::isnan(rangefuse::distance_from_size(f, -34.0, 10.0)));
  CHECK(std::isnan(rangefuse::focal_from_reference(std::nan(""), 34.0, 10.0)));
}

TEST_CASE("inverse pixel projection: FPV-to-BEV paper eqs. 1-4 worked check", "[ranging]") {
  const auto ipp = rangefuse::InversePixelProjection<double>::create(800.0, 7500.0, 1300.0);
  REQUIRE(ipp.ok());
  const Box<double> box{1100, 300, 1300, 982};
  CHECK(ipp.value.offset(box) == 400.0);                        // eq. 1
  CHECK(std::fabs(ipp.value.diagonal(box) - 10.99707) < 5e-6);  // eq. 2
  CHECK(std::fabs(ipp.value.forward(box) - 10.51077) < 5e-6);   // eq. 3
  CHECK(std::fabs(ipp.value.lateral(box) - 3.23408) < 5e-6);    // eq. 4 (corrected)
  CHECK(close(std::hypot(ipp.value.forward(box), ipp.value.lateral(box)), ipp.value.diagonal(box)));
  CHECK(close(ipp.value.bearing(box), std::atan(400.0 / 1300.0)));
  CHECK(std::isnan(ipp.value.diagonal(Box<double>{0, 10, 5, 10})));
  CHECK(std::isnan(ipp.value.forward(Box<double>{0, 10, 5, 4})));
  CHECK(std::isnan(ipp.value.bearing(Box<double>{0, 10, 5, 4})));
  CHECK(rangefuse::InversePixelProjection<double>::create(800.0, 0.0, 1300.0).status == rangefuse::Status::invalid_k2);
}

TEST_CASE("stereo and Monodepth2 depth", "[ranging]") {
  // UGV thesis 2.4: d = f b / z.
  CHECK(close(rangefuse::depth_from_disparity(20.0, 700.0, 0.12), 700.0 * 0.12 / 20.0));
  CHECK(std::isnan(rangefuse::depth_from_disparity(0.0, 700.0, 0.12)));
  CHECK(std::isnan(rangefuse::depth_from_disparity(-3.0, 700.0, 0.12)));
  CHECK(rangefuse::check_stereo(0.0, 0.1) == rangefuse::Status::invalid_focal);
  // Monodepth thesis eq. 3.7 checks: sigma 0 -> 100, 1 -> 0.1, 0.5 -> 0.1998.
  CHECK(close(rangefuse::disp_to_depth(0.0), 100.0));
  CHECK(close(rangefuse::disp_to_depth(1.0), 0.1));
  CHECK(std::fabs(rangefuse::disp_to_depth(0.5) - 0.1998) < 5e-5);
  CHECK(std::isnan(rangefuse::disp_to_depth(1.5)));
  CHECK(rangefuse::check_depth_range(10.0, 1.0) == rangefuse::Status::inverted_depth_range);
}

TEST_CASE("polar and the ground frame", "[polar]") {
  // Trajectories paper eqs. 7-8 with the paper's pi ~ 3.14: r = 2000 * 0.05 at 1.57 rad.
  const auto p = rangefuse::polar_to_cartesian(2000.0 * 0.05, 1.57);
  CHECK(std::fabs(p.x - 0.0796) < 5e-5);
  CHECK(std::fabs(-p.y - -99.99997) < 5e-6);
  // With the exact pi: x ~ 6e-15, y = 100.
  const auto exact = rangefuse::polar_to_cartesian(100.0, rangefuse::pi_v<double> / 2);
  CHECK(std::fabs(exact.x) < 1e-13);
  CHECK(close(exact.y, 100.0));
  const auto back = rangefuse::cartesian_to_polar(3.0, -4.0);
  CHECK(close(back.range, 5.0));
  CHECK(close(back.angle, std::atan2(-4.0, 3.0)));
  // REP-103: an object to the right (positive bearing) has negative y.
  const auto g = rangefuse::bev_from_camera(10.0, 0.3);
  CHECK(close(g.x, 10.0 * std::cos(0.3)));
  CHECK(close(g.y, -10.0 * std::sin(0.3)));
}
