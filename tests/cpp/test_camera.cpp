#include "catch_compat.hpp"
#include "rangefuse/camera.hpp"

using rangefuse::deg_to_rad;
using rangefuse::FovCamera;
using rangefuse::PinholeCamera;
using rangefuse::Status;
using rangefuse::test::close;

TEST_CASE("FovCamera: FPV-to-BEV paper's Angle equation worked checks", "[camera]") {
  // Translating Pedestrian Indoor Images Into Maps, "Angle" equation:
  // x_c = W/2 gives 0, x_c = W gives +FOV/2, x_c = 3W/4 gives +FOV/4.
  const auto cam = FovCamera<double>::from_deg(1280.0, 720.0, 70.0);
  REQUIRE(cam.ok());
  const double fov = deg_to_rad(70.0);
  CHECK(cam.value.bearing(640.0) == 0.0);
  CHECK(close(cam.value.bearing(1280.0), fov / 2));
  CHECK(close(cam.value.bearing(960.0), fov / 4));
  CHECK(close(cam.value.bearing(0.0), -fov / 2));
}

TEST_CASE("FovCamera derives vfov for square pixels", "[camera]") {
  const auto cam = FovCamera<double>::from_deg(1280.0, 720.0, 90.0);
  REQUIRE(cam.ok());
  // tan(vfov/2) = tan(45 deg) * 720 / 1280.
  CHECK(close(std::tan(cam.value.vfov / 2), 720.0 / 1280.0));
  CHECK(close(cam.value.elevation(720.0), cam.value.vfov / 2));
}

TEST_CASE("FovCamera rejects bad sizes and fields of view", "[camera]") {
  const double nan = std::nan("");
  CHECK(FovCamera<double>::from_deg(0.0, 720.0, 60.0).status == Status::invalid_width);
  CHECK(FovCamera<double>::from_deg(640.0, -1.0, 60.0).status == Status::invalid_height);
  CHECK(FovCamera<double>::from_deg(640.0, 480.0, 0.0).status == Status::invalid_hfov);
  CHECK(FovCamera<double>::from_deg(640.0, 480.0, -10.0).status == Status::invalid_hfov);
  CHECK(FovCamera<double>::from_deg(640.0, 480.0, 180.0).status == Status::invalid_hfov);
  CHECK(FovCamera<double>::from_deg(640.0, 480.0, nan).status == Status::invalid_hfov);
  CHECK(FovCamera<double>::from_deg(640.0, 480.0, 60.0, 200.0).status == Status::invalid_vfov);
}

TEST_CASE("PinholeCamera::from_fov agrees with FovCamera at the centre and the edges", "[camera]") {
  const auto pin = PinholeCamera<double>::from_fov(1280.0, 720.0, deg_to_rad(70.0));
  const auto fov = FovCamera<double>::from_deg(1280.0, 720.0, 70.0);
  REQUIRE(pin.ok());
  for (double u : {0.0, 640.0, 1280.0}) CHECK(close(pin.value.bearing(u), fov.value.bearing(u)));
  // In between the pinhole bearing atan((u - cx)/fx) differs from the linear map.
  CHECK(std::fabs(pin.value.bearing(960.0) - fov.value.bearing(960.0)) > 1e-3);
  CHECK(close(pin.value.hfov(), deg_to_rad(70.0)));
  CHECK(pin.value.fx == pin.value.fy);
}

TEST_CASE("PinholeCamera from OpenCV intrinsics shifts the principal point by 0.5", "[camera]") {
  const double k[9] = {500, 0, 319.5, 0, 510, 239.5, 0, 0, 1};
  const auto cam = PinholeCamera<double>::from_opencv(k, 640.0, 480.0);
  REQUIRE(cam.ok());
  CHECK(cam.value.cx == 320.0);
  CHECK(cam.value.cy == 240.0);
  const double skewed[9] = {500, 1, 320, 0, 500, 240, 0, 0, 1};
  CHECK(PinholeCamera<double>::from_matrix(skewed).status == Status::invalid_matrix);
  CHECK(PinholeCamera<double>::create(0.0, 1.0, 0.0, 0.0).status == Status::invalid_fx);
  CHECK(PinholeCamera<double>::create(1.0, std::nan(""), 0.0, 0.0).status == Status::invalid_fy);
}

TEST_CASE("project and deproject are inverse at z-depth", "[camera]") {
  const auto cam = PinholeCamera<double>::create(600.0, 620.0, 321.0, 239.0);
  REQUIRE(cam.ok());
  const rangefuse::Point3<double> p = cam.value.deproject(100.0, 50.0, 4.0);
  CHECK(p.z == 4.0);
  // Pinhole model: u = fx * X / Z + cx.
  CHECK(close(p.x, (100.0 - 321.0) / 600.0 * 4.0));
  const rangefuse::Point2<double> uv = cam.value.project(p);
  CHECK(close(uv.x, 100.0));
  CHECK(close(uv.y, 50.0));
  CHECK(std::isnan(cam.value.project({1.0, 1.0, 0.0}).x));
  CHECK(std::isnan(cam.value.project({1.0, 1.0, -2.0}).y));
  CHECK(std::isnan(cam.value.deproject(1.0, 1.0, -1.0).z));
  const rangefuse::Point3<double> r = cam.value.unit_ray(100.0, 50.0);
  CHECK(close(r.x * r.x + r.y * r.y + r.z * r.z, 1.0));
  CHECK(close(r.x / r.z, (100.0 - 321.0) / 600.0));
}

TEST_CASE("float instantiation matches double within float tolerance", "[camera]") {
  const auto camf = PinholeCamera<float>::from_fov(640.0f, 480.0f, deg_to_rad(60.0f));
  const auto camd = PinholeCamera<double>::from_fov(640.0, 480.0, deg_to_rad(60.0));
  REQUIRE(camf.ok());
  CHECK(close<double>(camf.value.bearing(100.0f), camd.value.bearing(100.0), 1e-5));
}
