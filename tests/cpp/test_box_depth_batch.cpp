// The engine's box_depth batch (src/box_depth_batch.cpp): any worker count and
// every kernel build this CPU runs give, box for box, what the core's
// single-threaded box_depth gives, and the pixel counts of a brute-force count.
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "box_depth_batch.hpp"
#include "catch_compat.hpp"

namespace {

using rangefuse::Box;
using rangefuse::BoxDepthOptions;
using rangefuse::Statistic;
using rangefuse::Status;

struct Scene {
  int rows = 300, cols = 400;
  std::vector<float> map;
  std::vector<Box<double>> boxes;
};

Scene random_scene(unsigned seed) {
  Scene s;
  std::mt19937 rng(seed);
  std::gamma_distribution<float> depth(4.0f, 2.0f);
  std::uniform_real_distribution<double> u(-20.0, 420.0);
  s.map.resize(static_cast<std::size_t>(s.rows * s.cols));
  for (float& v : s.map) v = rng() % 20 == 0 ? 0.0f : depth(rng);
  for (int i = 0; i < 60; ++i) {
    const double x = u(rng), y = u(rng) * 0.75, w = std::fabs(u(rng)) * 0.5, h = std::fabs(u(rng)) * 0.6;
    s.boxes.push_back({x, y, x + w, y + h});
  }
  return s;
}

std::int64_t brute_force_count(const Scene& s, const Box<double>& b) {
  std::int64_t n = 0;
  for (int r = 0; r < s.rows; ++r) {
    for (int c = 0; c < s.cols; ++c) {
      const double x = c + 0.5, y = r + 0.5;
      n += x >= b.x1 && x < b.x2 && y >= b.y1 && y < b.y2 && s.map[static_cast<std::size_t>(r * s.cols + c)] > 0;
    }
  }
  return n;
}

}  // namespace

TEST_CASE("the box_depth batch equals the core's box_depth for every split and build", "[box_depth_batch]") {
  const Scene s = random_scene(7);
  const rangefuse::engine::DepthImage image{rangefuse::engine::Pixel::f32, s.map.data(), s.rows, s.cols, s.cols, 1};
  const auto view = rangefuse::ImageView<float>::create(s.map.data(), s.rows, s.cols, s.cols, 1).value;
  for (const Statistic stat : {Statistic::median, Statistic::mean, Statistic::mad, Statistic::percentile}) {
    BoxDepthOptions o;
    o.stat = stat;
    o.q = 30.0;
    std::vector<float> scratch(static_cast<std::size_t>(s.rows * s.cols) + rangefuse::detail::selection_sample);
    std::vector<rangefuse::DepthValue> expected(s.boxes.size());
    REQUIRE(rangefuse::box_depth(view, s.boxes.data(), s.boxes.size(), o, {scratch.data(), scratch.size(), nullptr, 0},
                                 expected.data()) == Status::ok);
    for (const std::string& isa : rangefuse::engine::available_isas()) {
      rangefuse::engine::set_isa(isa);
      for (const std::size_t threads : {1u, 2u, 5u}) {
        std::vector<double> values(s.boxes.size());
        std::vector<std::int64_t> counts(s.boxes.size());
        REQUIRE(rangefuse::engine::box_depth_batch(image, s.boxes.data(), s.boxes.size(), o, threads, values.data(),
                                                   counts.data()) == Status::ok);
        for (std::size_t i = 0; i < s.boxes.size(); ++i) {
          INFO(isa << " threads " << threads << " box " << i);
          CHECK(counts[i] == static_cast<std::int64_t>(expected[i].count));
          if (std::isnan(expected[i].value)) {
            CHECK(std::isnan(values[i]));
          } else {
            CHECK(values[i] == expected[i].value);
          }
        }
        if (stat == Statistic::mean) {
          for (std::size_t i = 0; i < s.boxes.size(); ++i) CHECK(counts[i] == brute_force_count(s, s.boxes[i]));
        }
      }
    }
  }
  rangefuse::engine::set_isa("baseline");
}

TEST_CASE("the batch refuses bad options and set_isa unknown builds", "[box_depth_batch]") {
  const std::vector<float> map(16, 1.0f);
  const rangefuse::engine::DepthImage image{rangefuse::engine::Pixel::f32, map.data(), 4, 4, 4, 1};
  const Box<double> box{0, 0, 4, 4};
  BoxDepthOptions o;
  o.stat = Statistic::mode;  // a float map needs bin_width
  double value = 0;
  std::int64_t count = 0;
  CHECK(rangefuse::engine::box_depth_batch(image, &box, 1, o, 2, &value, &count) == Status::missing_bin_width);
  CHECK_THROWS_AS(rangefuse::engine::set_isa("neon"), std::invalid_argument);
  CHECK(rangefuse::engine::available_isas().front() == "baseline");
}
