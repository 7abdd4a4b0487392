// fusion.hpp and uncertainty.hpp in C++ (double and float): chi-square values
// from scipy.stats.chi2, inverse-variance weights worked by hand, the gate's
// first-listed rule, and a lone estimate returned exactly.
#include <cmath>
#include <random>

#include "catch_compat.hpp"
#include "rangefuse/fusion.hpp"

using rangefuse::Box;
using rangefuse::BoxRay;
using rangefuse::Cov2;
using rangefuse::Estimate;
using rangefuse::Fused;
using rangefuse::FusionGate;
using rangefuse::PinholeCamera;
using rangefuse::test::close;

namespace {

template <class S>
Estimate<S> on_ray(const PinholeCamera<S>& camera, const Box<S>& box, S z, S depth_sigma) {
  const BoxRay<S> ray = rangefuse::box_ray(camera, box);
  Estimate<S> e;
  e.on_ray = true, e.depth = z, e.depth_sigma = depth_sigma, e.bearing_sigma = S(0.002);
  e.xy = rangefuse::ray_point(camera.mount, ray, z);
  e.cov = rangefuse::ray_cov(ray, z, depth_sigma, e.bearing_sigma);
  return e;
}

template <class S>
Fused<S> fuse_all(const PinholeCamera<S>& camera, const Box<S>& box, const Estimate<S>* e, std::size_t n) {
  const auto gate = FusionGate<S>::create(S(0.997));
  REQUIRE(gate.ok());
  const BoxRay<S> ray = rangefuse::box_ray(camera, box);
  return rangefuse::fuse(e, n, gate.value, ray, [&](S z) { return rangefuse::ray_point(camera.mount, ray, z); });
}

}  // namespace

TEST_CASE("chi-square quantiles and tail are scipy.stats.chi2's", "[fusion]") {
  // scipy.stats.chi2.ppf(0.997, 1), .ppf(0.997, 2), .ppf(0.95, 4) and .cdf(3.0, 3)
  CHECK(close(rangefuse::chi2_quantile(0.997, 1), 8.807468393511947, 1e-9));
  CHECK(close(rangefuse::chi2_quantile(0.997, 2), 11.618285980628055, 1e-9));
  CHECK(close(rangefuse::chi2_quantile(0.95, 4), 9.487729036781154, 1e-9));
  CHECK(close(rangefuse::chi2_cdf(3.0, 3), 0.6083748237289110, 1e-12));
  CHECK(close(rangefuse::chi2_quantile(0.997f, 2), 11.618286f, 1e-4f));
  CHECK(!FusionGate<double>::create(1.0).ok());
}

TEST_CASE("two consistent ray estimates fuse by inverse variance, a lone one is returned exactly", "[fusion]") {
  const auto camera = PinholeCamera<double>::from_fov(640, 480, 70.0 * std::acos(-1.0) / 180.0);
  REQUIRE(camera.ok());
  const Box<double> box{300, 100, 340, 300};
  const Estimate<double> e[2] = {on_ray(camera.value, box, 10.0, 0.5), on_ray(camera.value, box, 10.4, 1.0)};
  const Fused<double> both = fuse_all(camera.value, box, e, 2);
  CHECK(both.sources == 3u);
  // weights 4 and 1: (4 * 10 + 10.4) / 5 = 10.08, sigma^2 = 1 / 5
  CHECK(close(both.depth, 10.08));
  CHECK(both.cov.xx < e[0].cov.xx);
  const Fused<double> alone = fuse_all(camera.value, box, e + 1, 1);
  CHECK(alone.sources == 1u);
  CHECK(alone.depth == e[1].depth);
  CHECK(alone.xy.x == e[1].xy.x);
  CHECK(alone.cov.yy == e[1].cov.yy);
}

TEST_CASE("a position sharing the box's bearing joins the ray as its depth, in float too", "[fusion]") {
  rangefuse::Mount<float> mount{};
  mount.z = 3.0f, mount.pitch = 0.1f, mount.yaw = 0.2f;
  auto made = PinholeCamera<float>::from_fov(640, 480, 1.2217305f);
  REQUIRE(made.ok());
  PinholeCamera<float> camera = made.value;
  camera.mount = mount;
  const Box<float> box{400, 150, 440, 300};
  const BoxRay<float> ray = rangefuse::box_ray(camera, box);
  // A position 0.5 m farther on the ray than z = 12, shifted across it by t = 0.3 (db = 0.3 / 12.5), with the
  // covariance of depth sigma 0.4 and bearing sigma 0.004 at 12.5 m: on the ray it is exactly those three.
  Estimate<float> foot;
  foot.shares_bearing = true, foot.depth = 99.0f;  // its own depth (optical, of the foot) is not the ray's
  const rangefuse::Point2<float> p = rangefuse::ray_point(camera.mount, ray, 12.5f);
  foot.xy = {p.x + 0.3f * ray.per_bearing.x, p.y + 0.3f * ray.per_bearing.y};
  foot.cov = rangefuse::ray_cov(ray, 12.5f, 0.4f, 0.004f);
  const Estimate<float> on = rangefuse::detail::on_the_ray(foot, ray);
  CHECK(on.on_ray);
  CHECK(std::fabs(on.depth - 12.5f) < 1e-4f);
  CHECK(std::fabs(on.depth_sigma - 0.4f) < 1e-5f);
  CHECK(std::fabs(on.bearing_sigma - 0.004f) < 1e-6f);
  // Fused with a size prior at 12.5 m of the same bearing sigma: the across-ray variance is that bearing's once,
  // where two independent positions would halve it.
  const Estimate<float> prior = on_ray(camera, box, 12.5f, 0.4f);
  Estimate<float> pair[2] = {foot, prior};
  pair[1].bearing_sigma = 0.004f, pair[1].cov = rangefuse::ray_cov(ray, 12.5f, 0.4f, 0.004f);
  const Fused<float> fused = fuse_all(camera, box, pair, 2);
  CHECK(fused.sources == 3u);
  const Cov2<float> expected = rangefuse::ray_cov(ray, 12.5f, 0.4f / std::sqrt(2.0f), 0.004f);
  CHECK(std::fabs(fused.cov.yy - expected.yy) < 1e-4f * expected.yy + 1e-7f);
  CHECK(std::fabs(fused.cov.xx - expected.xx) < 1e-4f * expected.xx + 1e-7f);
  CHECK(std::fabs(fused.depth - 12.5f) < 1e-4f);
}

namespace {

// An estimate of its own position at xy with covariance cov and shared part bias.
Estimate<double> located(rangefuse::Point2<double> xy, Cov2<double> cov, Cov2<double> bias) {
  Estimate<double> e;
  e.depth = 1.0, e.xy = xy, e.cov = cov, e.bias = bias;
  return e;
}

}  // namespace

TEST_CASE("a fused bias is each member's bias through its gain, the gain measured by moving the member", "[fusion]") {
  auto made = PinholeCamera<double>::from_fov(640, 480, 1.2217305);
  REQUIRE(made.ok());
  PinholeCamera<double> camera = made.value;
  camera.mount.z = 3.0, camera.mount.pitch = 0.05;
  const Box<double> box{400, 150, 440, 300};
  // Two positions of their own near (10, -2): one with a calibration-like shared part, one (a LIDAR's) without.
  Estimate<double> e[2] = {located({10.0, -2.0}, {0.30, 0.05, 0.04}, {0.10, 0.02, 0.01}),
                           located({10.1, -2.05}, {0.02, -0.004, 0.05}, {0.0, 0.0, 0.0})};
  const Fused<double> f = fuse_all(camera, box, e, 2);
  REQUIRE(f.sources == 3u);
  // The gain of member 0, column by column: how far the fused point moves when its position moves.
  const double h = 1e-4;
  double gain[2][2];
  for (int axis = 0; axis < 2; ++axis) {
    Estimate<double> moved[2] = {e[0], e[1]};
    (axis == 0 ? moved[0].xy.x : moved[0].xy.y) += h;
    const Fused<double> g = fuse_all(camera, box, moved, 2);
    gain[0][axis] = (g.xy.x - f.xy.x) / h, gain[1][axis] = (g.xy.y - f.xy.y) / h;
  }
  const Cov2<double> b = e[0].bias;
  const double gb[2][2] = {{gain[0][0] * b.xx + gain[0][1] * b.xy, gain[0][0] * b.xy + gain[0][1] * b.yy},
                           {gain[1][0] * b.xx + gain[1][1] * b.xy, gain[1][0] * b.xy + gain[1][1] * b.yy}};
  CHECK(close(f.bias.xx, gb[0][0] * gain[0][0] + gb[0][1] * gain[0][1], 1e-9));
  CHECK(close(f.bias.xy, gb[0][0] * gain[1][0] + gb[0][1] * gain[1][1], 1e-9));
  CHECK(close(f.bias.yy, gb[1][0] * gain[1][0] + gb[1][1] * gain[1][1], 1e-9));
  // What remains is a covariance: the shared part never exceeds the whole.
  const Cov2<double> rest{f.cov.xx - f.bias.xx, f.cov.xy - f.bias.xy, f.cov.yy - f.bias.yy};
  CHECK(rest.positive_definite());
  // Alone, a member keeps its own.
  CHECK(fuse_all(camera, box, e, 1).bias.xx == b.xx);
  CHECK(fuse_all(camera, box, e + 1, 1).bias.xx == 0.0);
}

TEST_CASE("a failing pair keeps the wider estimate (the first listed on a tie), and unusable ones are left out",
          "[fusion]") {
  const auto camera = PinholeCamera<float>::from_fov(640, 480, 1.2217305f);
  REQUIRE(camera.ok());
  const Box<float> box{300, 100, 340, 300};
  // 10 m with sigma 0.5 against 6 m with sigma 0.05 (a confident liar), 8 sigma apart; the third has no depth.
  Estimate<float> e[3] = {on_ray(camera.value, box, 10.0f, 0.5f), on_ray(camera.value, box, 6.0f, 0.05f),
                          on_ray(camera.value, box, -1.0f, 0.2f)};
  const Fused<float> kept = fuse_all(camera.value, box, e, 3);
  CHECK(kept.sources == 1u);
  CHECK(kept.depth == 10.0f);
  std::swap(e[0], e[1]);  // the order does not decide
  CHECK(fuse_all(camera.value, box, e, 3).depth == 10.0f);
  // Equal claims at one depth differ only in position: identical covariances keep the first listed.
  Estimate<float> twins[2] = {on_ray(camera.value, box, 8.0f, 0.05f), on_ray(camera.value, box, 8.0f, 0.05f)};
  twins[1].depth = 9.0f;  // same covariance (it is computed at 8 m), 20 sigma apart
  CHECK(fuse_all(camera.value, box, twins, 2).depth == 8.0f);
  std::swap(twins[0], twins[1]);
  CHECK(fuse_all(camera.value, box, twins, 2).depth == 9.0f);
}

TEST_CASE("a fused covariance stays positive definite for nearly singular inputs", "[fusion]") {
  const auto camera = PinholeCamera<double>::from_fov(640.0, 480.0, rangefuse::deg_to_rad(70.0));
  const Box<double> box{300, 100, 340, 380};
  const BoxRay<double> ray = rangefuse::box_ray(camera.value, box);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto log_uniform = [&](double lo, double hi) { return std::pow(10.0, lo + (hi - lo) * unit(rng)); };
  int fused_count = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Estimate<double> e[3];
    e[0] = on_ray(camera.value, box, 10.0 * (1 + 0.01 * unit(rng)), log_uniform(-8, 8));
    e[0].bearing_sigma = log_uniform(-12, -1);
    e[0].cov = rangefuse::ray_cov(ray, e[0].depth, e[0].depth_sigma, e[0].bearing_sigma);
    for (int k = 1; k < 3; ++k) {
      // Condition numbers up to 1e27, nearly aligned with the ray.
      const double angle = ray.bearing + 1e-6 * (unit(rng) - 0.5), c = std::cos(angle), s = std::sin(angle);
      const double big = log_uniform(0, 14), small = big * log_uniform(-27, -10);
      e[k].on_ray = false, e[k].depth = 10.0, e[k].xy = e[0].xy;
      e[k].cov = {big * c * c + small * s * s, (big - small) * c * s, big * s * s + small * c * c};
    }
    // The two in-plane estimates alone, with the ray's, or two ray estimates (a size prior and a depth map).
    Fused<double> f;
    if (trial % 3 == 0) {
      f = fuse_all(camera.value, box, e + 1, 2);
    } else if (trial % 3 == 1) {
      f = fuse_all(camera.value, box, e, 3);
    } else {
      e[1] = on_ray(camera.value, box, e[0].depth * (1 + 1e-3 * unit(rng)), log_uniform(-8, 8));
      e[1].bearing_sigma = e[0].bearing_sigma;
      e[1].cov = rangefuse::ray_cov(ray, e[1].depth, e[1].depth_sigma, e[1].bearing_sigma);
      f = fuse_all(camera.value, box, e, 2);
    }
    if (f.sources == 0 || rangefuse::detail::bit_count(f.sources) < 2) continue;
    ++fused_count;
    INFO("trial " << trial);
    REQUIRE(f.cov.finite());
    REQUIRE(f.cov.positive_definite());
  }
  CHECK(fused_count > 1000);
}

TEST_CASE("a pose moves ground points and their covariance to the world, in float too", "[fusion]") {
  const double cov[9] = {0.02, 0.005, 0.001, 0.005, 0.03, -0.002, 0.001, -0.002, 0.0009};
  const auto pose = rangefuse::Pose2D<double>::create(3.0, -1.0, 0.7, cov);
  REQUIRE(pose.ok());
  const rangefuse::Point2<double> q{12.0, -4.0};
  const rangefuse::Cov2<double> m{0.09, 0.02, 0.01};
  // Reference: R m R^T + J P J^T with J by central differences of the transform in (x, y, yaw).
  const auto world = [&](double x, double y, double yaw) {
    return rangefuse::Point2<double>{x + std::cos(yaw) * q.x - std::sin(yaw) * q.y,
                                     y + std::sin(yaw) * q.x + std::cos(yaw) * q.y};
  };
  double j[2][3];
  for (int k = 0; k < 3; ++k) {
    double up[3] = {3.0, -1.0, 0.7}, down[3] = {3.0, -1.0, 0.7};
    up[k] += 1e-6, down[k] -= 1e-6;
    const auto a = world(up[0], up[1], up[2]), b = world(down[0], down[1], down[2]);
    j[0][k] = (a.x - b.x) / 2e-6, j[1][k] = (a.y - b.y) / 2e-6;
  }
  const double c = std::cos(0.7), s = std::sin(0.7);
  const double r[2][2] = {{c, -s}, {s, c}}, mm[2][2] = {{m.xx, m.xy}, {m.xy, m.yy}};
  double expected[2][2] = {};
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      for (int k = 0; k < 2; ++k)
        for (int l = 0; l < 2; ++l) expected[a][b] += r[a][k] * mm[k][l] * r[b][l];
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) expected[a][b] += j[a][k] * cov[3 * k + l] * j[b][l];
    }
  }
  const auto got = pose.value.to_world(q, m);
  CHECK(got.xx == Approx(expected[0][0]).epsilon(1e-7));
  CHECK(got.xy == Approx(expected[0][1]).epsilon(1e-7));
  CHECK(got.yy == Approx(expected[1][1]).epsilon(1e-7));
  const auto p = pose.value.to_world(q);
  CHECK(p.x == Approx(world(3.0, -1.0, 0.7).x).epsilon(1e-14));
  const float covf[9] = {0.02f, 0.005f, 0.001f, 0.005f, 0.03f, -0.002f, 0.001f, -0.002f, 0.0009f};
  const auto posef = rangefuse::Pose2D<float>::create(3.0f, -1.0f, 0.7f, covf).value;
  const auto gotf = posef.to_world(rangefuse::Point2<float>{12.0f, -4.0f}, rangefuse::Cov2<float>{0.09f, 0.02f, 0.01f});
  CHECK(gotf.xx == Approx(expected[0][0]).epsilon(1e-5));
  CHECK(gotf.yy == Approx(expected[1][1]).epsilon(1e-5));
  const double bad[9] = {0.02, 0.5, 0, 0, 0.03, 0, 0, 0, 0.001};  // not symmetric
  CHECK(rangefuse::Pose2D<double>::create(0.0, 0.0, 0.0, bad).status == rangefuse::Status::invalid_pose);
  CHECK(rangefuse::Pose2D<double>::create(std::nan(""), 0.0, 0.0).status == rangefuse::Status::invalid_pose);
}

TEST_CASE("a full pose tilts ground points into the world as Rz Ry Rx does, in float too", "[fusion]") {
  // Reference: the three rotations multiplied here, and central differences in the 6 pose parameters.
  const double pose6[6] = {2.0, -1.0, 0.4, 0.08, -0.15, 0.9};
  double cov[36] = {};
  for (int k = 0; k < 6; ++k) cov[7 * k] = 0.01 * (k + 1);
  cov[1] = cov[6] = 0.004, cov[5 * 6 + 3] = cov[3 * 6 + 5] = 0.002;
  const auto pose = rangefuse::Pose3D<double>::create(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5], cov);
  REQUIRE(pose.ok());
  const rangefuse::Point2<double> q{9.0, 3.0};
  const auto world = [&](const double* p) {
    const double cr = std::cos(p[3]), sr = std::sin(p[3]), cp = std::cos(p[4]), sp = std::sin(p[4]);
    const double cy = std::cos(p[5]), sy = std::sin(p[5]);
    // Rx (a, b, 0), then Ry, then Rz
    const double x1 = q.x, y1 = cr * q.y, z1 = sr * q.y;
    const double x2 = cp * x1 + sp * z1, y2 = y1;
    return rangefuse::Point2<double>{p[0] + cy * x2 - sy * y2, p[1] + sy * x2 + cy * y2};
  };
  double j[2][6];
  for (int k = 0; k < 6; ++k) {
    double up[6], down[6];
    for (int i = 0; i < 6; ++i) up[i] = down[i] = pose6[i];
    up[k] += 1e-6, down[k] -= 1e-6;
    const auto a = world(up), b = world(down);
    j[0][k] = (a.x - b.x) / 2e-6, j[1][k] = (a.y - b.y) / 2e-6;
  }
  double expected[2][2] = {};  // q's own covariance is zero here: the pose's part alone
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int k = 0; k < 6; ++k)
        for (int l = 0; l < 6; ++l) expected[a][b] += j[a][k] * cov[6 * k + l] * j[b][l];
  const auto got = pose.value.to_world(q, rangefuse::Cov2<double>{0.0, 0.0, 0.0});
  CHECK(got.xx == Approx(expected[0][0]).epsilon(1e-7));
  CHECK(got.xy == Approx(expected[0][1]).epsilon(1e-7));
  CHECK(got.yy == Approx(expected[1][1]).epsilon(1e-7));
  CHECK(pose.value.to_world(q).x == Approx(world(pose6).x).epsilon(1e-14));
  CHECK(pose.value.to_world(q).y == Approx(world(pose6).y).epsilon(1e-14));
  const auto posef = rangefuse::Pose3D<float>::create(2.0f, -1.0f, 0.4f, 0.08f, -0.15f, 0.9f).value;
  CHECK(posef.to_world(rangefuse::Point2<float>{9.0f, 3.0f}).x == Approx(world(pose6).x).epsilon(1e-5));
  cov[1] = 0.5;  // not symmetric
  CHECK(rangefuse::Pose3D<double>::create(0, 0, 0, 0, 0, 0, cov).status == rangefuse::Status::invalid_pose);
}
