#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "catch_compat.hpp"
#include "rangefuse/box_depth.hpp"

using rangefuse::Box;
using rangefuse::BoxDepthOptions;
using rangefuse::BoxDepthScratch;
using rangefuse::DepthValue;
using rangefuse::ImageView;
using rangefuse::Statistic;
using rangefuse::Status;

namespace {

// Brute force from docs/conventions.md: the pixel-centre rule, the validity rule, then the
// statistic of the sorted valid values.
template <class T>
std::vector<double> sorted_valid(const std::vector<T>& map, int rows, int cols, const Box<double>& b) {
  std::vector<double> v;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x = c + 0.5, y = r + 0.5, d = static_cast<double>(map[r * cols + c]);
      if (x >= b.x1 && x < b.x2 && y >= b.y1 && y < b.y2 && std::isfinite(d) && d > 0) v.push_back(d);
    }
  }
  std::sort(v.begin(), v.end());
  return v;
}

double numpy_percentile(const std::vector<double>& s, double q) {
  const double index = (s.size() - 1) * (q / 100.0);
  const std::size_t k = static_cast<std::size_t>(std::floor(index));
  const double t = index - k;
  if (t == 0.0) return s[k];
  const double a = s[k], b = s[k + 1];
  return t >= 0.5 ? b - (b - a) * (1 - t) : a + (b - a) * t;
}

double median(const std::vector<double>& s) {
  const std::size_t n = s.size();
  return n % 2 ? s[n / 2] : (s[n / 2 - 1] + s[n / 2]) / 2;
}

template <class T, class S>
rangefuse::BasicDepthValue<S> run(const std::vector<T>& map, int rows, int cols, const Box<S>& box,
                                  const rangefuse::BasicBoxDepthOptions<S>& o) {
  const auto image = ImageView<T>::contiguous(map.data(), rows, cols);
  REQUIRE(image.ok());
  const auto need = rangefuse::box_depth_scratch_size<T>(rangefuse::max_box_pixels(image.value, &box, 1, o), o);
  std::vector<T> values(need.values);
  std::vector<std::uint32_t> counts(need.counts);
  rangefuse::BasicDepthValue<S> out{};
  const BoxDepthScratch<T> scratch{values.data(), values.size(), counts.data(), counts.size()};
  REQUIRE(rangefuse::box_depth(image.value, &box, 1, o, scratch, &out) == Status::ok);
  return out;
}

template <class T>
std::vector<T> random_map(std::mt19937& rng, int rows, int cols) {
  std::vector<T> map(static_cast<std::size_t>(rows * cols));
  std::uniform_real_distribution<double> u(0, 1);
  for (T& v : map) {
    const double draw = u(rng);
    if (std::is_floating_point<T>::value) {
      v = draw < 0.05 ? T(0) : (draw < 0.08 ? std::numeric_limits<T>::quiet_NaN() : static_cast<T>(1 + 50 * u(rng)));
    } else {
      v = draw < 0.05 ? T(0) : static_cast<T>(1 + std::floor(200 * u(rng)));
    }
  }
  return map;
}

// A box with corners anywhere from 20 % before to 20 % past the map's edges.
Box<double> random_box(std::mt19937& rng, int rows, int cols) {
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  double xs[2] = {u(rng) * cols, u(rng) * cols}, ys[2] = {u(rng) * rows, u(rng) * rows};
  return {std::min(xs[0], xs[1]), std::min(ys[0], ys[1]), std::max(xs[0], xs[1]), std::max(ys[0], ys[1])};
}

template <class T>
void check_order_statistics(int rows, int cols, std::uint32_t seed) {
  std::mt19937 rng(seed);
  const std::vector<T> map = random_map<T>(rng, rows, cols);
  for (int trial = 0; trial < 20; ++trial) {
    const Box<double> box = random_box(rng, rows, cols);
    const std::vector<double> s = sorted_valid(map, rows, cols, box);
    BoxDepthOptions o;
    o.stat = Statistic::median;
    const DepthValue med = run(map, rows, cols, box, o);
    CHECK(med.count == s.size());
    if (s.empty()) {
      CHECK(std::isnan(med.value));
      continue;
    }
    CHECK(med.value == median(s));
    o.stat = Statistic::percentile;
    for (double q : {0.0, 12.5, 90.0, 100.0}) {
      o.q = q;
      CHECK(run(map, rows, cols, box, o).value == numpy_percentile(s, q));
    }
    o.stat = Statistic::min;
    CHECK(run(map, rows, cols, box, o).value == s.front());
  }
}

}  // namespace

TEST_CASE("order statistics match brute force on small boxes", "[box_depth]") {
  check_order_statistics<std::uint8_t>(30, 40, 1);
  check_order_statistics<std::uint16_t>(30, 40, 2);
  check_order_statistics<float>(30, 40, 3);
  check_order_statistics<double>(30, 40, 4);
}

TEST_CASE("order statistics match brute force on boxes large enough to be sampled", "[box_depth]") {
  check_order_statistics<std::uint16_t>(240, 320, 5);
  check_order_statistics<float>(240, 320, 6);
}

TEST_CASE("mean and weighted mean", "[box_depth]") {
  const std::vector<float> map = {1, 2,  3,  4,  //
                                  5, 0,  7,  8,  //
                                  9, 10, 11, 12};
  BoxDepthOptions o;
  o.stat = Statistic::mean;
  const DepthValue all = run(map, 3, 4, Box<double>{0, 0, 4, 3}, o);
  CHECK(all.count == 11);
  CHECK(rangefuse::test::close(all.value, 72.0 / 11.0));
  // Monodepth thesis eqs. 3.8-3.10 as a weighted mean: the ShrinkBox of [0,0,4,3]
  // at 0.5 is [1,0.75,3,2.25], holding pixels (1,1)=0 (invalid) and (1,2)=7.
  o.stat = Statistic::weighted;
  o.shrink = 0.5;
  o.inner_weight = 3.0;
  o.outer_weight = 1.0;
  const DepthValue w = run(map, 3, 4, Box<double>{0, 0, 4, 3}, o);
  CHECK(rangefuse::test::close(w.value, (1.0 * (72.0 - 7.0) + 3.0 * 7.0) / (1.0 * 10 + 3.0 * 1)));
}

TEST_CASE("mode, center, scale and options", "[box_depth]") {
  const std::vector<std::uint8_t> gray = {5, 5, 9, 9, 0, 0, 0, 2};
  BoxDepthOptions o;
  o.stat = Statistic::mode;
  CHECK(run(gray, 1, 8, Box<double>{0, 0, 8, 1}, o).value == 5.0);  // tie 5/9 -> smallest
  o.stat = Statistic::center;
  o.scale = 0.5;
  CHECK(run(gray, 1, 8, Box<double>{1, 0, 5, 1}, o).value == 4.5);  // pixel (0, 3) = 9, times 0.5
  CHECK(rangefuse::check_box_depth_options<float>(BoxDepthOptions{Statistic::mode}) == Status::missing_bin_width);
  BoxDepthOptions bad;
  bad.stat = Statistic::percentile;
  bad.q = 101;
  CHECK(rangefuse::check_box_depth_options<float>(bad) == Status::invalid_q);
  bad = BoxDepthOptions{};
  bad.valid_min = 5, bad.valid_max = 1;
  CHECK(rangefuse::check_box_depth_options<float>(bad) == Status::inverted_valid_limits);
  bad = BoxDepthOptions{};
  bad.stat = Statistic::weighted;
  bad.shrink = 1.5;
  CHECK(rangefuse::check_box_depth_options<double>(bad) == Status::invalid_shrink);
}

TEST_CASE("roi reads the centred part of each box: brute force over that box", "[box_depth]") {
  std::mt19937 rng(11);
  const int rows = 37, cols = 53;
  const std::vector<float> map = random_map<float>(rng, rows, cols);
  for (int trial = 0; trial < 40; ++trial) {
    const Box<double> box = random_box(rng, rows, cols);
    for (double roi : {1.0, 0.7, 0.5, 0.25}) {
      // The centred box of roi times the sides, written out (not shrink_box).
      const double cx = (box.x1 + box.x2) / 2, cy = (box.y1 + box.y2) / 2;
      const double hw = (box.x2 - box.x1) * roi / 2, hh = (box.y2 - box.y1) * roi / 2;
      const std::vector<double> s = sorted_valid(map, rows, cols, Box<double>{cx - hw, cy - hh, cx + hw, cy + hh});
      BoxDepthOptions o;
      o.roi = roi;
      const DepthValue med = run(map, rows, cols, box, o);
      CHECK(med.count == s.size());
      if (s.empty()) {
        CHECK(std::isnan(med.value));
      } else {
        CHECK(med.value == median(s));
      }
      // Boxes of an image twice the map's size: the roi is taken before the rescale.
      o.boxes_width = 2.0 * cols, o.boxes_height = 2.0 * rows;
      const Box<double> twice{2 * box.x1, 2 * box.y1, 2 * box.x2, 2 * box.y2};
      CHECK(run(map, rows, cols, twice, o).count == s.size());
    }
  }
  for (double bad : {0.0, -0.5, 1.5, std::nan("")}) {
    BoxDepthOptions o;
    o.roi = bad;
    CHECK(rangefuse::check_box_depth_options<float>(o) == Status::invalid_roi);
  }
}

TEST_CASE("box_depth refuses a scratch buffer that is too small", "[box_depth]") {
  const std::vector<float> map(100, 1.0f);
  const auto image = ImageView<float>::contiguous(map.data(), 10, 10).value;
  const Box<double> box{0, 0, 10, 10};
  float values[10];
  DepthValue out{};
  CHECK(rangefuse::box_depth(image, &box, 1, BoxDepthOptions{}, BoxDepthScratch<float>{values, 10, nullptr, 0}, &out) ==
        Status::scratch_too_small);
}

TEST_CASE("weighted mean does not depend on memory layout (no all - inner cancellation)", "[box_depth]") {
  // Inner pixels 1e8, the outer ring 1: with outer_weight 1 and inner_weight 0
  // the answer is the ring's mean, 1, exactly. Summing all pixels in float32
  // blocks and subtracting the inner sum lost the ring entirely in one layout.
  const int rows = 64, cols = 64;
  std::vector<float> c_order(static_cast<std::size_t>(rows * cols)), f_order(c_order.size());
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const bool inner = r >= 16 && r < 48 && c >= 16 && c < 48;
      c_order[static_cast<std::size_t>(r * cols + c)] = inner ? 1e8f : 1.0f;
      f_order[static_cast<std::size_t>(c * rows + r)] = inner ? 1e8f : 1.0f;
    }
  }
  BoxDepthOptions o;
  o.stat = Statistic::weighted;
  o.shrink = 0.5, o.inner_weight = 0.0, o.outer_weight = 1.0;
  const Box<double> box{0, 0, 64, 64};
  const auto c_view = ImageView<float>::create(c_order.data(), rows, cols, cols, 1);
  const auto f_view = ImageView<float>::create(f_order.data(), rows, cols, 1, rows);
  REQUIRE(c_view.ok());
  REQUIRE(f_view.ok());
  for (const ImageView<float>& image : {c_view.value, f_view.value}) {
    DepthValue out{};
    REQUIRE(rangefuse::box_depth(image, &box, 1, o, BoxDepthScratch<float>{}, &out) == Status::ok);
    CHECK(out.value == 1.0);
    CHECK(out.count == 64u * 64u);
  }
  o.inner_weight = 1.0, o.outer_weight = 0.0;  // and the inner mean alone
  DepthValue out{};
  REQUIRE(rangefuse::box_depth(f_view.value, &box, 1, o, BoxDepthScratch<float>{}, &out) == Status::ok);
  CHECK(out.value == 1e8);
}

TEST_CASE("results are never inf: binned mode past the largest bin index, scale overflow", "[box_depth]") {
  const std::vector<double> map(16, 1e300);
  BoxDepthOptions o;
  o.stat = Statistic::mode;
  o.bin_width = 1e-10;  // 1e300 / 1e-10 overflows: no bin index exists
  const DepthValue mode = run(map, 4, 4, Box<double>{0, 0, 4, 4}, o);
  CHECK(std::isnan(mode.value));
  CHECK(mode.count == 16);
  o.bin_width = 1e290;  // representable: the bin [k w, (k + 1) w) holding 1e300
  const DepthValue binned = run(map, 4, 4, Box<double>{0, 0, 4, 4}, o);
  CHECK(binned.value == Approx(1e300).epsilon(1e-9));
  BoxDepthOptions mean;
  mean.stat = Statistic::mean;
  mean.scale = 1e10;  // 1e300 * 1e10 is past the largest double
  const DepthValue scaled = run(map, 4, 4, Box<double>{0, 0, 4, 4}, mean);
  CHECK(std::isnan(scaled.value));
  CHECK(scaled.count == 16);
}

TEST_CASE("center is the pixel under the box centre, even for a box holding no pixel centre", "[box_depth]") {
  // docs/conventions.md: center is the pixel (row floor(cy), column floor(cx)); a NaN or
  // inverted box is invalid, and so is a centre off the map.
  std::vector<float> map(100);
  for (int i = 0; i < 100; ++i) map[static_cast<std::size_t>(i)] = static_cast<float>(i + 1);
  BoxDepthOptions o;
  o.stat = Statistic::center;
  CHECK(run(map, 10, 10, Box<double>{3.2, 3.2, 3.4, 3.4}, o).value == 34.0);  // row 3, column 3
  CHECK(run(map, 10, 10, Box<double>{6.0, 2.0, 6.0, 2.0}, o).value == 27.0);  // a zero-size box
  CHECK(run(map, 10, 10, Box<double>{-4.0, 0.0, 6.0, 2.0}, o).value == 12.0);
  CHECK(std::isnan(run(map, 10, 10, Box<double>{5.0, 5.0, 4.0, 6.0}, o).value));  // inverted
  CHECK(std::isnan(run(map, 10, 10, Box<double>{std::nan(""), 5.0, 4.0, 6.0}, o).value));
  CHECK(std::isnan(run(map, 10, 10, Box<double>{-20.0, 0.0, -2.0, 2.0}, o).value));  // centre off the map
}

TEST_CASE("sampled selection falls back when every sampled pixel is an outlier", "[box_depth]") {
  // grid_sample reads a regular grid; values planted exactly there make the
  // Floyd-Rivest bracket miss, which sampled_order_pair must report (false) so
  // that the direct selection runs; the result still equals brute force.
  const int rows = 100, cols = 100;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(1, 100);
  std::vector<double> map(static_cast<std::size_t>(rows * cols));
  for (double& v : map) v = u(rng);
  const std::size_t wanted = 1250;  // the sample size box_depth asks for a 10^4-pixel box
  const int step = static_cast<int>(std::ceil(std::sqrt(10000.0 / (wanted / 2))));
  for (int r = step / 2; r < rows; r += step) {
    for (int c = step / 2; c < cols; c += step) map[static_cast<std::size_t>(r * cols + c)] = 5000.0;
  }
  const auto image = ImageView<double>::contiguous(map.data(), rows, cols);
  REQUIRE(image.ok());
  const Box<double> box{0, 0, 100, 100};
  const rangefuse::PixelRange range = rangefuse::pixel_range(box, cols, rows);
  BoxDepthOptions o;
  const auto valid = rangefuse::detail::valid_range<double>(o);
  std::vector<double> scratch(10000 + rangefuse::detail::selection_sample);
  rangefuse::detail::Selection<double, double> found;
  const auto rank_of = [](std::size_t count) { return rangefuse::detail::median_rank<double>(count); };
  CHECK_FALSE(rangefuse::detail::sampled_order_pair(image.value, range, valid, 0.5, rank_of, scratch.data(), &found));
  const std::vector<double> s = sorted_valid(map, rows, cols, box);
  CHECK(run(map, rows, cols, box, o).value == median(s));
  o.stat = Statistic::percentile;
  o.q = 25.0;
  CHECK(run(map, rows, cols, box, o).value == numpy_percentile(s, 25.0));
}

TEST_CASE("mad is the median absolute deviation of the valid pixels (brute force)", "[box_depth]") {
  std::mt19937 rng(31);
  const int rows = 37, cols = 53;
  const std::vector<std::uint16_t> map = random_map<std::uint16_t>(rng, rows, cols);
  const std::vector<float> fmap = random_map<float>(rng, rows, cols);
  BoxDepthOptions o;
  o.stat = Statistic::mad;
  for (const Box<double>& box :
       {Box<double>{0, 0, 53, 37}, Box<double>{3.5, 2.2, 40.1, 30.7}, Box<double>{7, 7, 9, 8}}) {
    for (int which = 0; which < 2; ++which) {
      const std::vector<double> s = which ? sorted_valid(fmap, rows, cols, box) : sorted_valid(map, rows, cols, box);
      const double centre = median(s);
      std::vector<double> dev;
      for (const double v : s) dev.push_back(std::fabs(v - centre));
      std::sort(dev.begin(), dev.end());
      const DepthValue got = which ? run(fmap, rows, cols, box, o) : run(map, rows, cols, box, o);
      CHECK(got.count == s.size());
      CHECK(got.value == Approx(median(dev)).epsilon(which ? 1e-6 : 1e-15));
    }
  }
}

// The firmware path: boxes, options and results in float (box_depth<T, float>).
// Reference: brute force in double over the same pixels. Integer maps' order
// statistics, modes, minima and centres are small integers or halves, exact in
// float; sums and spreads agree to float rounding.
template <class T>
void check_float_scalar(std::uint32_t seed) {
  std::mt19937 rng(seed);
  const int rows = 61, cols = 83;
  const std::vector<T> map = random_map<T>(rng, rows, cols);
  const Box<double> box{2.5, 3.2, 77.9, 58.1};
  const Box<float> fbox{2.5f, 3.2f, 77.9f, 58.1f};
  const std::vector<double> s = sorted_valid(map, rows, cols, box);
  rangefuse::BasicBoxDepthOptions<float> o;
  double sum = 0;
  for (const double v : s) sum += v;
  const bool exact = std::is_integral<T>::value;
  const auto check = [&](Statistic stat, double want) {
    o.stat = stat;
    const rangefuse::BasicDepthValue<float> got = run(map, rows, cols, fbox, o);
    CHECK(got.count == (stat == Statistic::center ? std::size_t{1} : s.size()));
    if (exact) {
      CHECK(static_cast<double>(got.value) == want);
    } else {
      CHECK(static_cast<double>(got.value) == Approx(want).epsilon(1e-6));
    }
  };
  check(Statistic::median, median(s));
  check(Statistic::min, s.front());
  o.q = 90.0f;
  check(Statistic::percentile, numpy_percentile(s, 90.0));
  o.stat = Statistic::mean;
  const rangefuse::BasicDepthValue<float> mean = run(map, rows, cols, fbox, o);
  CHECK(static_cast<double>(mean.value) == Approx(sum / static_cast<double>(s.size())).epsilon(1e-6));
  const double centre = static_cast<double>(map[30 * cols + 40]);  // floor of the box centre (40.2, 30.65)
  if (std::isfinite(centre) && centre > 0) check(Statistic::center, centre);
}

TEST_CASE("box_depth with a float scalar (the Cortex-M4F path) equals brute force in double", "[box_depth]") {
  check_float_scalar<std::uint8_t>(41);
  check_float_scalar<std::uint16_t>(42);
  check_float_scalar<float>(43);
}

TEST_CASE("selection terminates and is exact on maps of few distinct values", "[box_depth]") {
  // Flat regions (a person at one depth, a wall) make the inside of the
  // Floyd-Rivest bracket all but constant: refining it cannot narrow it. The
  // pairs {3, 5} and {3, 4, 5} with the median between or on them.
  const int rows = 300, cols = 300;
  for (int distinct = 2; distinct <= 3; ++distinct) {
    std::vector<float> map(static_cast<std::size_t>(rows * cols));
    for (std::size_t i = 0; i < map.size(); ++i)
      map[i] = static_cast<float>(3 + (i * 7919 % distinct) * (distinct == 2 ? 2 : 1));
    const Box<double> box{0, 0, cols, rows};
    const std::vector<double> s = sorted_valid(map, rows, cols, box);
    BoxDepthOptions o;
    CHECK(run(map, rows, cols, box, o).value == median(s));
    o.stat = Statistic::percentile;
    o.q = 50.0 + 1.0 / 3.0;
    CHECK(run(map, rows, cols, box, o).value == numpy_percentile(s, o.q));
  }
}

TEST_CASE("the statistics table has one row per statistic and the median's inefficiency", "[box_depth]") {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < rangefuse::statistic_count; ++i) {
    const auto& info = rangefuse::statistic_info[i];
    CHECK(static_cast<std::size_t>(info.stat) == i);
    CHECK(rangefuse::statistic_rows<std::uint16_t, double>[i].stat == info.stat);
    CHECK(std::string(rangefuse::statistic_rows<double, double>[i].name) == info.name);
    names.emplace_back(info.name);
  }
  std::sort(names.begin(), names.end());
  CHECK(std::adjacent_find(names.begin(), names.end()) == names.end());
  // The sample median's asymptotic variance is pi/2 the mean's for normal data (Kendall & Stuart,
  // The Advanced Theory of Statistics, vol. 1, 10.10): sqrt(pi / 2) = 1.2533141373155003.
  CHECK(rangefuse::statistic_inefficiency<double>(Statistic::median) == Approx(1.2533141373155003).epsilon(1e-15));
  CHECK(rangefuse::statistic_inefficiency<float>(Statistic::percentile) == Approx(1.2533141f).epsilon(1e-6));
  CHECK(rangefuse::statistic_inefficiency<double>(Statistic::mean) == 1.0);
  CHECK(rangefuse::statistic_samples<double>(Statistic::center, 40) == 1.0);
  CHECK(rangefuse::statistic_samples<double>(Statistic::mean, 40) == 40.0);
  CHECK(rangefuse::statistic_samples<double>(Statistic::mean, 0) == 1.0);
}

TEST_CASE("uint16 order statistics match brute force across buckets, limits and strides", "[box_depth]") {
  // Values over the whole type (zero holes, runs at a bucket's edges, the top value), so the
  // radix select's buckets, the limits that cut them and a strided view all matter.
  std::mt19937 rng(17);
  const int rows = 40, cols = 60;
  std::vector<std::uint16_t> map(static_cast<std::size_t>(rows * cols));
  std::uniform_int_distribution<int> any(0, 65535), edge(-3, 3), pick(0, 9);
  for (std::uint16_t& v : map) {
    const int k = pick(rng);
    const int near_edge = 256 * (1 + pick(rng)) + edge(rng);
    v = static_cast<std::uint16_t>(k == 0 ? 0 : k == 1 ? 65535 : k < 5 ? near_edge : any(rng));
  }
  const double limits[][2] = {{-1e300, 1e300}, {300, 1e300}, {4096, 70000}, {255, 2050}, {257, 65534}, {1, 1}};
  for (const auto& limit : limits) {
    for (const int stride : {1, 2}) {
      const auto image = ImageView<std::uint16_t>::create(map.data(), rows, cols / stride, cols, stride);
      REQUIRE(image.ok());
      const Box<double> box{3.0, 2.0, cols / stride - 4.0, rows - 1.0};
      std::vector<double> s;
      for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < cols / stride; ++c) {
          const double x = c + 0.5, y = r + 0.5, d = map[static_cast<std::size_t>(r * cols + c * stride)];
          const bool inside = x >= box.x1 && x < box.x2 && y >= box.y1 && y < box.y2;
          if (inside && d > 0 && d >= limit[0] && d <= limit[1]) s.push_back(d);
        }
      }
      std::sort(s.begin(), s.end());
      BoxDepthOptions o;
      o.valid_min = limit[0], o.valid_max = limit[1];
      const auto need =
          rangefuse::box_depth_scratch_size<std::uint16_t>(rangefuse::max_box_pixels(image.value, &box, 1, o), o);
      std::vector<std::uint32_t> counts(need.counts);
      const BoxDepthScratch<std::uint16_t> scratch{nullptr, 0, counts.data(), counts.size()};
      for (const double q : {0.0, 12.5, 50.0, 90.0, 100.0}) {
        o.stat = Statistic::percentile, o.q = q;
        DepthValue out{};
        REQUIRE(rangefuse::box_depth(image.value, &box, 1, o, scratch, &out) == Status::ok);
        CHECK(out.count == s.size());
        if (s.empty()) {
          CHECK(std::isnan(out.value));
        } else {
          CHECK(out.value == numpy_percentile(s, q));
        }
      }
    }
  }
}
