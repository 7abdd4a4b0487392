// The engine's one-call frame (src/frame_engine.hpp) against the core's one-box
// functions: a lone size prior's rows are its estimates' rows; any thread
// count gives the same columns bit for bit; a ranger without its data drops
// out of a fusion, whose mask keeps the others' bit positions; a pose carries
// every row into the world as the core's row_to_world does.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <variant>
#include <vector>

#include "catch_compat.hpp"
#include "frame_engine.hpp"

namespace {

using rangefuse::Box;
using rangefuse::Status;
namespace engine = rangefuse::engine;

struct Scene {
  std::vector<float> map;
  engine::DepthImage image{};
  std::vector<double> ranges;
  rangefuse::LaserScan<double> scan{};
  std::vector<Box<double>> boxes;
};

// A 480 x 640 float map of people-sized boxes at 4-20 m, and a scan that sees them.
Scene random_scene(unsigned seed) {
  Scene s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> column(20.0, 600.0), distance(4.0, 20.0), noise(-0.05, 0.05);
  s.map.assign(480 * 640, 0.0f);
  for (int i = 0; i < 24; ++i) {
    const double z = distance(rng), h = 500.0 * 1.7 / z, x = column(rng);
    const Box<double> b{x, 300.0 - h / 2, x + h * 0.4, 300.0 + h / 2};
    s.boxes.push_back(b);
    for (int r = std::max(0, static_cast<int>(b.y1)); r < std::min(480, static_cast<int>(b.y2)); ++r) {
      for (int c = std::max(0, static_cast<int>(b.x1)); c < std::min(640, static_cast<int>(b.x2)); ++c) {
        s.map[static_cast<std::size_t>(r * 640 + c)] = static_cast<float>(z * (1.0 + noise(rng)));
      }
    }
  }
  s.image = {rangefuse::engine::pixel_of<float>(), s.map.data(), 480, 640, 640, 1};
  s.ranges.assign(720, 15.0);
  const double pi = rangefuse::pi_v<double>;
  s.scan = rangefuse::LaserScan<double>::create(s.ranges.data(), s.ranges.size(), -pi / 2, pi / 720, 0.1, 30.0).value;
  return s;
}

rangefuse::PinholeCamera<double> distorted_camera() {
  const double k[5] = {-0.2, 0.05, 0.001, -0.001, 0.0};
  const auto dist = rangefuse::Distortion<double>::create(rangefuse::DistortionModel::plumb_bob, k, 5).value;
  auto camera = rangefuse::PinholeCamera<double>::create(500.0, 500.0, 320.0, 240.0, 640.0, 480.0, dist).value;
  camera.mount = rangefuse::Mount<double>::create(0.2, 0.0, 1.2, 0.0, 0.05, 0.0).value;
  return camera;
}

engine::DepthMapPlan depth_map_plan(std::size_t threads) {
  engine::DepthMapPlan p;
  p.options.roi = 0.5;
  p.noise = {0.001, 0.05, 1.0, 0.02};
  p.threads = threads;
  return p;
}

engine::FramePlan fused_plan(std::size_t threads) {
  engine::FramePlan plan;
  plan.rangers = {engine::SizePriorPlan{1.7, 0.07, 1.0, 0.02}, depth_map_plan(threads),
                  engine::LaserSectorPlan{rangefuse::Mount<double>::create(0, 0, 0, 0, 0, 0).value, 0.03, 0.5}};
  plan.positions = {3, 1, 0};
  plan.fused = true;
  plan.gate = rangefuse::FusionGate<double>::create(0.99).value;
  return plan;
}

engine::FrameData frame_of(const Scene& s, bool with_depth) {
  engine::FrameData f;
  f.boxes = s.boxes;
  f.depth = with_depth ? &s.image : nullptr;
  f.scan = &s.scan;
  return f;
}

engine::Columns run(const engine::FramePlan& plan, const rangefuse::PinholeCamera<double>& camera, engine::FrameData f,
                    std::size_t threads, const engine::WorldPose* pose = nullptr) {
  engine::Columns c(f.boxes.size());
  engine::locate(camera, threads, &f);
  REQUIRE(engine::run_frame(plan, camera, f, pose, &c) == Status::ok);
  return c;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

void check_same_columns(const engine::Columns& a, const engine::Columns& b) {
  REQUIRE(a.valid.size() == b.valid.size());
  for (std::size_t i = 0; i < a.valid.size(); ++i) {
    CHECK(a.valid[i] == b.valid[i]);
    CHECK(a.sources[i] == b.sources[i]);
    for (auto column : {&engine::Columns::depth, &engine::Columns::range, &engine::Columns::x, &engine::Columns::y,
                        &engine::Columns::height, &engine::Columns::height_sigma}) {
      CHECK(same((a.*column)[i], (b.*column)[i]));
    }
    for (std::size_t k = 0; k < 4; ++k) CHECK(same(a.cov[4 * i + k], b.cov[4 * i + k]));
  }
}

}  // namespace

TEST_CASE("a lone size prior's rows are its one-box estimates' rows", "[frame_engine]") {
  const Scene s = random_scene(1);
  const auto camera = distorted_camera();
  engine::FramePlan plan;
  const rangefuse::SizePriorParams<double> p{1.7, 0.07, 1.0, 0.02};
  plan.rangers = {p};
  plan.positions = {0};
  plan.box_height_bits = 1;
  const engine::Columns c = run(plan, camera, frame_of(s, false), 1);
  CHECK_FALSE(c.fused);
  CHECK(c.sigmas);
  for (std::size_t i = 0; i < s.boxes.size(); ++i) {
    const auto ray = rangefuse::box_ray(camera, s.boxes[i]);
    const auto e = rangefuse::size_prior_estimate(p, camera, s.boxes[i], ray);
    const auto row = rangefuse::observation_row(e.depth, ray.bearing, e.xy, e.cov);
    CHECK(c.valid[i] == row.valid);
    CHECK(same(c.depth[i], row.depth));
    CHECK(same(c.x[i], row.x));
    CHECK(same(c.y[i], row.y));
    CHECK(same(c.depth_sigma[i], e.depth_sigma));
    CHECK(same(c.cov[4 * i], row.cov.xx));
    CHECK(std::isnan(c.height[i]));  // a lone size prior's height is its prior, not a measurement
  }
}

TEST_CASE("any thread count gives the engine's frame bit for bit", "[frame_engine]") {
  const auto camera = distorted_camera();  // undistorting boxes is what the threaded locate spreads
  for (unsigned seed = 0; seed < 4; ++seed) {
    const Scene s = random_scene(seed);
    const engine::Columns one = run(fused_plan(1), camera, frame_of(s, true), 1);
    const engine::Columns two = run(fused_plan(2), camera, frame_of(s, true), 2);
    const engine::Columns three = run(fused_plan(3), camera, frame_of(s, true), 3);
    check_same_columns(one, two);
    check_same_columns(one, three);
    std::size_t valid = 0;
    for (std::uint8_t v : one.valid) valid += v;
    CHECK(valid > s.boxes.size() / 2);  // the scene is one the rangers see
  }
}

TEST_CASE("a ranger without its data drops out of a fusion, keeping the others' bits", "[frame_engine]") {
  const Scene s = random_scene(7);
  const auto camera = distorted_camera();
  const engine::Columns without_depth = run(fused_plan(1), camera, frame_of(s, false), 1);
  engine::FramePlan two = fused_plan(1);
  two.rangers = {two.rangers[0], two.rangers[2]};  // the size prior and the laser sector
  two.positions = {3, 0};
  check_same_columns(without_depth, run(two, camera, frame_of(s, false), 1));
  const engine::Columns all = run(fused_plan(1), camera, frame_of(s, true), 1);
  for (std::size_t i = 0; i < s.boxes.size(); ++i) {
    CHECK((without_depth.sources[i] & ~std::int64_t{0b1001}) == 0);  // bits 3 and 0 only
    CHECK((all.sources[i] & ~std::int64_t{0b1011}) == 0);
  }
}

TEST_CASE("a pose carries every row into the world as row_to_world does", "[frame_engine]") {
  const Scene s = random_scene(3);
  const auto camera = distorted_camera();
  const double pose_cov[9] = {0.01, 0, 0, 0, 0.02, 0, 0, 0, 0.001};
  const auto pose = rangefuse::Pose2D<double>::create(5.0, -2.0, 0.7, pose_cov).value;
  const engine::WorldPose world = pose;
  const engine::Columns base = run(fused_plan(1), camera, frame_of(s, true), 1);
  const engine::Columns moved = run(fused_plan(1), camera, frame_of(s, true), 1, &world);
  for (std::size_t i = 0; i < s.boxes.size(); ++i) {
    auto row = base.row(i);
    rangefuse::row_to_world(pose, &row);
    CHECK(same(moved.x[i], row.x));
    CHECK(same(moved.y[i], row.y));
    CHECK(same(moved.cov[4 * i + 1], row.cov.xy));
    CHECK(same(moved.range[i], base.range[i]));  // the range stays the camera's
  }
}
