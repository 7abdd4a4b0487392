#include <random>
#include <vector>

#include "catch_compat.hpp"
#include "rangefuse/fit.hpp"
#include "rangefuse/metrics.hpp"
#include "rangefuse/mount_fit.hpp"
#include "rangefuse/poly_accumulator.hpp"
#include "rangefuse/trajectory.hpp"

using rangefuse::Polynomial;
using rangefuse::Status;
using rangefuse::test::close;

TEST_CASE("fit_polynomial recovers an exact cubic and its derivative", "[fit]") {
  std::vector<double> x, y;
  for (int i = 0; i < 50; ++i) {
    const double xi = -2.0 + 0.1 * i;
    x.push_back(xi), y.push_back(1.0 - 2.0 * xi + 0.5 * xi * xi * xi);
  }
  Polynomial<double> p;
  REQUIRE(rangefuse::fit_polynomial<double>(x.data(), y.data(), nullptr, x.size(), 3, &p) == Status::ok);
  const auto coef = p.coef();
  CHECK(close(coef(0), 1.0, 1e-10));
  CHECK(close(coef(1), -2.0, 1e-10));
  CHECK(std::fabs(coef(2)) < 1e-10);
  CHECK(close(coef(3), 0.5, 1e-10));
  CHECK(close(p.derivative()(1.0), -2.0 + 1.5, 1e-10));
  CHECK(p.r2 == Approx(1.0));
  CHECK(rangefuse::fit_polynomial<double>(x.data(), y.data(), nullptr, 3, 3, &p) == Status::degree_too_high);
}

TEST_CASE("PolyFitAccumulator agrees with fit_polynomial", "[fit]") {
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<double> t, v;
  auto acc = rangefuse::PolyFitAccumulator<3, double>::create(0.0, 10.0);
  REQUIRE(acc.ok());
  for (int i = 0; i <= 200; ++i) {
    const double ti = 0.05 * i, vi = 0.2 * ti * ti - ti + 3 + noise(rng);
    t.push_back(ti), v.push_back(vi);
    acc.value.add(ti, vi);
  }
  acc.value.add(std::nan(""), 1.0);  // a missed detection is skipped
  REQUIRE(acc.value.solve() == rangefuse::Status::ok);
  Polynomial<double> p;
  REQUIRE(rangefuse::fit_polynomial<double>(t.data(), v.data(), nullptr, t.size(), 3, &p) == Status::ok);
  for (double ti : {0.0, 2.5, 7.3, 10.0}) {
    CHECK(close(acc.value(ti), p(ti), 1e-9));
    CHECK(close(acc.value.derivative(ti), p.derivative()(ti), 1e-8));
  }
  auto few = rangefuse::PolyFitAccumulator<3, double>::create(0.0, 1.0).value;
  few.add(0.1, 1.0), few.add(0.2, 2.0);
  CHECK(few.solve() == rangefuse::Status::singular_fit);
  CHECK(std::isnan(few(0.5)));
  CHECK(rangefuse::PolyFitAccumulator<2, float>::create(1.0f, 1.0f).status == rangefuse::Status::invalid_window);
}

TEST_CASE("metrics against hand-computed values", "[metrics]") {
  // Translating Pedestrian Indoor Images Into Maps, Fig. 5.
  const double truth[] = {11, 24, 19}, estimate[] = {10, 23, 20};
  CHECK(rangefuse::mae(truth, estimate, 3).value == 1.0);
  CHECK(std::fabs(rangefuse::accuracy(truth, estimate, 3).value - 93.83) < 0.005);
  // Trajectories paper, Table 1: (2.75, 3.02) gives 9.8 %.
  CHECK(std::fabs(100 * rangefuse::derr(2.75, 3.02) - 9.8) < 0.05);
  const double g[] = {1, 2, 3, std::nan("")}, e[] = {1, 2, 4, 1};
  const auto r = rangefuse::rmse(g, e, 4);
  CHECK(r.count == 3);
  CHECK(close(r.value, std::sqrt(1.0 / 3.0)));
  const auto c = rangefuse::covariance(g, e, 4);
  CHECK(close(c.xx, 1.0));  // var(1, 2, 3), ddof = 1
  CHECK(close(c.xy, 1.5));  // cov((1,2,3), (1,2,4))
}

TEST_CASE("spearman with ties averages ranks", "[metrics]") {
  const double a[] = {1, 2, 2, 3}, b[] = {4, 3, 3, 1};
  std::vector<double> buffer(16);
  std::vector<std::uint64_t> keys(8);
  std::vector<std::uint32_t> order(8), counts(65536);
  const rangefuse::SpearmanScratch s{buffer.data(), keys.data(), order.data(), counts.data()};
  // ranks (1, 2.5, 2.5, 4) and (4, 2.5, 2.5, 1): perfectly anti-correlated.
  CHECK(close(rangefuse::spearman(a, b, 4, s).value, -1.0));
}

TEST_CASE("fit_trajectory skips missed detections", "[fit]") {
  std::vector<double> t, x, y;
  for (int i = 0; i < 40; ++i) {
    t.push_back(i), x.push_back(0.5 * i), y.push_back(i % 7 == 3 ? std::nan("") : 2.0 - 0.1 * i);
  }
  rangefuse::TrajectoryFit<double> fit;
  REQUIRE(rangefuse::fit_trajectory<double>(t.data(), x.data(), y.data(), t.size(), 1,
                                            rangefuse::TrajectoryMode::parametric, 10, rangefuse::DegreeMethod::cv,
                                            &fit) == Status::ok);
  CHECK(fit.first.count == 34);
  CHECK(close(fit.second(3.0), 2.0 - 0.3, 1e-10));  // the gap at t = 3 is filled
}

TEST_CASE("fit_camera recovers a rendered camera's focal and pose, and refuses points on a line", "[fit]") {
  using rangefuse::Point2;
  using rangefuse::Point3;
  const auto mount = rangefuse::Mount<double>::create(3.0, -2.0, 6.0, 0.01, 0.35, 0.6).value;
  auto camera = rangefuse::PinholeCamera<double>::create(1100.0, 1100.0, 640.0, 360.0, 1280.0, 720.0).value;
  camera.mount = mount;
  std::vector<Point2<double>> foot, ground;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> where(-10.0, 40.0);
  while (foot.size() < 30) {
    const Point2<double> g{where(rng), where(rng)};
    const Point2<double> uv = camera.project(rangefuse::body_to_optical(mount.from_base(Point3<double>{g.x, g.y, 0})));
    if (!(uv.x > 0 && uv.x < 1280 && uv.y > 0 && uv.y < 720)) continue;
    foot.push_back(uv), ground.push_back(g);
  }
  rangefuse::CameraFit<double> fit;
  REQUIRE(rangefuse::fit_camera(foot.data(), ground.data(), foot.size(), 1280.0, 720.0, rangefuse::nan_v<double>, {},
                                true, &fit) == Status::ok);
  CHECK(fit.count == 30);
  CHECK(fit.rms < 1e-9);
  CHECK(fit.camera.fx == Approx(1100.0).epsilon(1e-12));
  const double got[6] = {fit.camera.mount.x,    fit.camera.mount.y,     fit.camera.mount.z,
                         fit.camera.mount.roll, fit.camera.mount.pitch, fit.camera.mount.yaw};
  const double want[6] = {3.0, -2.0, 6.0, 0.01, 0.35, 0.6};
  for (int k = 0; k < 6; ++k) CHECK(got[k] == Approx(want[k]).margin(1e-9));
  std::vector<Point2<double>> line(foot.size());
  for (std::size_t i = 0; i < line.size(); ++i) line[i] = {static_cast<double>(i), 2.0};
  CHECK(rangefuse::fit_camera(foot.data(), line.data(), foot.size(), 1280.0, 720.0, rangefuse::nan_v<double>, {}, true,
                              &fit) == Status::degenerate_fit);
  CHECK(rangefuse::fit_camera(foot.data(), ground.data(), 5, 1280.0, 720.0, 1100.0, {}, true, &fit) ==
        Status::too_few_points);
}
