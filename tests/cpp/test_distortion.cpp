// Lens models and mounts in the core, in double and in float: the closed-form
// distortion inverted by undistort() (a brute-force round trip), the valid
// field against a brute-force scan of the radial map, and Mount's rotation
// against its definition R = Rz(yaw) Ry(pitch) Rx(roll) built from elementary
// rotations here. Undistorting many points at once gives each point's own
// undistort bit for bit, and a box's hull is the hull of its edge points
// undistorted one by one (to 1e-9 px).
#include <cmath>
#include <limits>
#include <random>
#include <utility>

#include "catch_compat.hpp"
#include "rangefuse/camera.hpp"
#include "rangefuse/distortion.hpp"
#include "rangefuse/frames.hpp"

using rangefuse::Distortion;
using rangefuse::DistortionModel;
using rangefuse::Mount;
using rangefuse::Normalized;
using rangefuse::Status;

namespace {

template <class T>
void check_round_trip(DistortionModel model, const T* k, std::size_t count, T tolerance) {
  const auto d = Distortion<T>::create(model, k, count);
  REQUIRE(d.ok());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Normalized<T> p{static_cast<T>(u(rng)), static_cast<T>(u(rng) * 0.6)};
    if (!d.value.in_field(p)) continue;
    const auto back = d.value.undistort(d.value.distort(p));
    INFO("p = " << p.x << ", " << p.y);
    REQUIRE(back.converged);
    CHECK(std::fabs(back.point.x - p.x) <= tolerance);
    CHECK(std::fabs(back.point.y - p.y) <= tolerance);
    ++checked;
  }
  CHECK(checked > 1000);
}

template <class T>
bool same(const rangefuse::Undistorted<T>& a, const rangefuse::Undistorted<T>& b) {
  const auto equal = [](T x, T y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  return a.converged == b.converged && equal(a.point.x, b.point.x) && equal(a.point.y, b.point.y);
}

// 37 points (more than two batches of lanes): inside and beyond the field, on
// the axis, at the centre, NaN and inf; warm starts from the true preimage,
// from a neighbour's, from outside the field and from NaN.
template <class T>
void check_batches(DistortionModel model, const T* k, std::size_t count) {
  const auto made = Distortion<T>::create(model, k, count);
  REQUIRE(made.ok());
  const Distortion<T>& d = made.value;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  constexpr std::size_t n = 37;
  Normalized<T> q[n], near[n];
  for (std::size_t i = 0; i < n; ++i) q[i] = {static_cast<T>(u(rng)), static_cast<T>(u(rng) * 0.7)};
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  q[3] = {T(0), T(0)}, q[4] = {nan, T(0.1)}, q[5] = {T(0.2), inf}, q[6] = {T(0.3), T(0)}, q[7] = {T(30), T(-20)};
  rangefuse::Undistorted<T> all[n], near_all[n];
  d.undistort_all(q, all, n);
  int converged = 0;
  for (std::size_t i = 0; i < n; ++i) {
    INFO("model " << static_cast<int>(model) << ", point " << i << ": " << q[i].x << ", " << q[i].y);
    CHECK(same(all[i], d.undistort(q[i])));
    converged += all[i].converged;
    const Normalized<T> neighbour = all[(i + 1) % n].point;
    near[i] = i % 4 == 0
                  ? all[i].point
                  : (i % 4 == 1 ? neighbour : (i % 4 == 2 ? Normalized<T>{T(9), T(9)} : Normalized<T>{nan, nan}));
  }
  CHECK(converged > 10);
  CHECK(converged < static_cast<int>(n));
  d.undistort_all_near(q, near, near_all, n);
  for (std::size_t i = 0; i < n; ++i) {
    INFO("model " << static_cast<int>(model) << ", point " << i);
    CHECK(same(near_all[i], d.undistort_near(q[i], near[i])));
  }
}

}  // namespace

TEST_CASE("undistorting points together gives each point's own undistort, bit for bit", "[distortion]") {
  const double plumb[5] = {-0.3, 0.1, 1e-3, -2e-3, -0.02};
  const double rational[8] = {0, 0, 0, 0, -1.19, -1.93, 0, -0.52};  // a pole of the denominator inside r = 1
  const double fisheye[4] = {-0.05, 0.01, -2e-3, 5e-4};
  check_batches<double>(DistortionModel::plumb_bob, plumb, 5);
  check_batches<double>(DistortionModel::rational_polynomial, rational, 8);
  check_batches<double>(DistortionModel::equidistant, fisheye, 4);
  const float plumb_f[5] = {-0.3f, 0.1f, 1e-3f, -2e-3f, -0.02f};
  check_batches<float>(DistortionModel::plumb_bob, plumb_f, 5);
}

TEST_CASE("undistorting pixels together gives each pixel's undistort_pixel, bit for bit", "[distortion]") {
  const double k[5] = {-0.5, 0.0, 1e-4, -2e-4, 0.0};  // the radial map folds at r = 0.82: about 760 px out
  const auto d = Distortion<double>::create(DistortionModel::plumb_bob, k, 5);
  REQUIRE(d.ok());
  const auto made = rangefuse::PinholeCamera<double>::create(1400.0, 1400.0, 960.0, 540.0, 1920.0, 1080.0, d.value);
  REQUIRE(made.ok());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-400.0, 2300.0), v(-300.0, 1400.0);  // some beyond the field
  constexpr std::size_t n = 75;                                                 // two chunks and a part
  rangefuse::Point2<double> raw[n], ideal[n];
  for (auto& p : raw) p = {u(rng), v(rng)};
  raw[9] = {std::nan(""), 100.0};
  made.value.undistort_pixels(raw, ideal, n);
  int beyond = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto one = made.value.undistort_pixel(raw[i].x, raw[i].y);
    INFO("pixel " << raw[i].x << ", " << raw[i].y);
    CHECK((ideal[i].x == one.x || (std::isnan(ideal[i].x) && std::isnan(one.x))));
    CHECK((ideal[i].y == one.y || (std::isnan(ideal[i].y) && std::isnan(one.y))));
    beyond += std::isnan(one.x);
  }
  CHECK(beyond > 5);
  CHECK(beyond < 60);
}

TEST_CASE("an undistorted box is the hull of its edge points undistorted one by one", "[distortion]") {
  const double k[5] = {-0.28, 0.07, 1e-4, -2e-4, 0.0};
  const auto d = Distortion<double>::create(DistortionModel::plumb_bob, k, 5);
  REQUIRE(d.ok());
  const auto made = rangefuse::PinholeCamera<double>::create(1371.0, 1371.0, 960.0, 540.0, 1920.0, 1080.0, d.value);
  REQUIRE(made.ok());
  const auto& camera = made.value;
  const rangefuse::Box<double> boxes[3] = {{20, 10, 66, 112}, {900, 500, 1000, 700}, {1500, 300, 1900, 1000}};
  for (const auto& box : boxes) {
    double x1 = 1e300, y1 = 1e300, x2 = -1e300, y2 = -1e300;
    constexpr int samples = 9;  // per side, corners included: PinholeCamera::box_edge_samples
    for (int i = 0; i < samples; ++i) {
      const double f = i / double(samples - 1);
      const double u = box.x1 + f * (box.x2 - box.x1), v = box.y1 + f * (box.y2 - box.y1);
      for (const auto& [pu, pv] :
           {std::pair{u, box.y1}, std::pair{u, box.y2}, std::pair{box.x1, v}, std::pair{box.x2, v}}) {
        const auto p = camera.undistort_pixel(pu, pv);
        x1 = std::fmin(x1, p.x), y1 = std::fmin(y1, p.y), x2 = std::fmax(x2, p.x), y2 = std::fmax(y2, p.y);
      }
    }
    const auto ideal = camera.undistort_box(box);  // its inner edge points start from their corners': 1e-9 px
    CHECK(ideal.x1 == Approx(x1).margin(1e-9));
    CHECK(ideal.y1 == Approx(y1).margin(1e-9));
    CHECK(ideal.x2 == Approx(x2).margin(1e-9));
    CHECK(ideal.y2 == Approx(y2).margin(1e-9));
    const auto bearings = camera.box_bearings(box, 0.5);
    const rangefuse::Box<double> minus{box.x1 - 0.5, box.y1, box.x2 - 0.5, box.y2},
        plus{box.x1 + 0.5, box.y1, box.x2 + 0.5, box.y2};
    CHECK(bearings.minus == Approx(camera.box_bearing(minus)).epsilon(1e-13).margin(1e-15));
    CHECK(bearings.plus == Approx(camera.box_bearing(plus)).epsilon(1e-13).margin(1e-15));
    CHECK(bearings.centre == camera.box_bearing(box));
  }
}

TEST_CASE("distort then undistort returns the point, every model, double and float", "[distortion]") {
  const double plumb[5] = {-0.3, 0.1, 1e-3, -2e-3, -0.02};
  const double rational[8] = {0.2, -0.3, 1e-3, -2e-3, 0.05, 0.4, -0.2, 0.1};
  const double fisheye[4] = {-0.05, 0.01, -2e-3, 5e-4};
  check_round_trip<double>(DistortionModel::plumb_bob, plumb, 5, 1e-12);
  check_round_trip<double>(DistortionModel::rational_polynomial, rational, 8, 1e-12);
  check_round_trip<double>(DistortionModel::equidistant, fisheye, 4, 1e-12);
  const float plumb_f[5] = {-0.3f, 0.1f, 1e-3f, -2e-3f, -0.02f};
  const float fisheye_f[4] = {-0.05f, 0.01f, -2e-3f, 5e-4f};
  check_round_trip<float>(DistortionModel::plumb_bob, plumb_f, 5, 2e-5f);
  check_round_trip<float>(DistortionModel::equidistant, fisheye_f, 4, 2e-5f);
}

TEST_CASE("the valid field ends where the radial map folds, and undistort says so", "[distortion]") {
  const double k[5] = {-0.5, 0, 0, 0, 0};  // r (1 - 0.5 r^2) peaks at r = 1/sqrt(1.5)
  const auto d = Distortion<double>::create(DistortionModel::plumb_bob, k, 5);
  REQUIRE(d.ok());
  CHECK(d.value.limit == Approx(1.0 / 1.5).epsilon(1e-9));
  const double peak = std::sqrt(d.value.limit) * (1 - 0.5 * d.value.limit);
  const auto inside = d.value.undistort({0.999 * peak, 0.0});
  CHECK(inside.converged);
  CHECK(inside.point.x * inside.point.x < d.value.limit);
  const auto beyond = d.value.undistort({1.001 * peak, 0.0});
  CHECK_FALSE(beyond.converged);
  CHECK(std::isnan(beyond.point.x));
  const auto nan_in = d.value.undistort({std::nan(""), 0.0});
  CHECK_FALSE(nan_in.converged);
}

TEST_CASE("a fold of the radial map narrower than the search's step still ends the field", "[distortion]") {
  // The fuzzer's lens: r radial(r^2) dips by 4e-8 over 0.003 around r = 0.657, inside one step (0.0056)
  // of the stepping search. The field ends where the slope first stops being positive, found here by a
  // dense scan of the slope (1e6 samples), independent of the search.
  const double k[8] = {0, -2, 0, 0, 2, 2, -2, 0.57254901960784332};
  const auto d = Distortion<double>::create(DistortionModel::rational_polynomial, k, 8);
  REQUIRE(d.ok());
  const auto slope = [&](double r) {
    const double u = r * r, num = 1 + u * (k[0] + u * (k[1] + u * k[4])), den = 1 + u * (k[5] + u * (k[6] + u * k[7]));
    const double dnum = k[0] + u * (2 * k[1] + 3 * k[4] * u), dden = k[5] + u * (2 * k[6] + 3 * k[7] * u);
    return num / den + 2 * u * (dnum * den - num * dden) / (den * den);
  };
  double first_fold = 0;
  for (int i = 1; i <= 1000000 && first_fold == 0; ++i) {
    if (!(slope(1.3 * i / 1e6) > 0)) first_fold = 1.3 * i / 1e6;
  }
  REQUIRE(first_fold > 0.65);
  CHECK(std::sqrt(d.value.limit) == Approx(first_fold).margin(2e-6));
  const auto beyond = d.value.undistort({-4.0, 0.0});  // its preimage, r = 1.281, lies past the fold
  CHECK_FALSE(beyond.converged);
}

TEST_CASE("distortion arguments are checked", "[distortion]") {
  const double k[8] = {0.1, 0, 0, 0, 0, 0, 0, 0};
  CHECK(Distortion<double>::create(DistortionModel::plumb_bob, k, 3).status == Status::invalid_distortion_count);
  CHECK(Distortion<double>::create(DistortionModel::equidistant, k, 5).status == Status::invalid_distortion_count);
  CHECK(Distortion<double>::create(DistortionModel::rational_polynomial, k, 8).ok());
  const double bad[4] = {std::nan(""), 0, 0, 0};
  CHECK(Distortion<double>::create(DistortionModel::plumb_bob, bad, 4).status == Status::invalid_distortion);
  const double zeros[5] = {0, 0, 0, 0, 0};
  const auto none = Distortion<double>::create(DistortionModel::plumb_bob, zeros, 5);
  REQUIRE(none.ok());
  CHECK(none.value.is_identity());
}

TEST_CASE("Mount is R = Rz(yaw) Ry(pitch) Rx(roll) plus the position", "[frames]") {
  const double roll = 0.3, pitch = -0.2, yaw = 2.1;
  const auto m = Mount<double>::create(1.0, -2.0, 0.5, roll, pitch, yaw);
  REQUIRE(m.ok());
  const double rx[9] = {1, 0, 0, 0, std::cos(roll), -std::sin(roll), 0, std::sin(roll), std::cos(roll)};
  const double ry[9] = {std::cos(pitch), 0, std::sin(pitch), 0, 1, 0, -std::sin(pitch), 0, std::cos(pitch)};
  const double rz[9] = {std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1};
  double zy[9] = {}, r[9] = {};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) zy[3 * i + j] += rz[3 * i + k] * ry[3 * k + j];
    }
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) r[3 * i + j] += zy[3 * i + k] * rx[3 * k + j];
    }
  }
  for (int i = 0; i < 9; ++i) CHECK(m.value.r[i] == Approx(r[i]).margin(1e-15));
  const rangefuse::Point3<double> p{0.3, -0.7, 1.9};
  const auto back = m.value.from_base(m.value.to_base(p));
  CHECK(back.x == Approx(p.x).margin(1e-14));
  CHECK(back.y == Approx(p.y).margin(1e-14));
  CHECK(back.z == Approx(p.z).margin(1e-14));
  CHECK(Mount<double>::create(0, 0, std::nan(""), 0, 0, 0).status == Status::invalid_mount);
}

TEST_CASE("ground_point: the principal ray of a camera 1.2 m up, 10 deg down, and the horizon", "[frames]") {
  auto camera = rangefuse::PinholeCamera<double>::from_fov(1280, 720, rangefuse::deg_to_rad(70.0));
  REQUIRE(camera.ok());
  camera.value.mount = Mount<double>::create(0, 0, 1.2, 0, rangefuse::deg_to_rad(10.0), 0).value;
  const auto g = rangefuse::ground_point(camera.value, camera.value.cx, camera.value.cy, 1e-3);
  CHECK(g.x == Approx(1.2 / std::tan(rangefuse::deg_to_rad(10.0))).epsilon(1e-12));
  CHECK(g.y == Approx(0.0).margin(1e-12));
  CHECK(std::isnan(rangefuse::ground_point(camera.value, camera.value.cx, 0.0, 1e-3).x));
  const auto fcam = rangefuse::PinholeCamera<float>::from_fov(1280.0f, 720.0f, rangefuse::deg_to_rad(70.0f));
  REQUIRE(fcam.ok());
  auto f = fcam.value;
  f.mount = Mount<float>::create(0, 0, 1.2f, 0, rangefuse::deg_to_rad(10.0f), 0).value;
  CHECK(rangefuse::ground_point(f, f.cx, f.cy, 1e-3f).x == Approx(6.8055f).epsilon(1e-4));
}
