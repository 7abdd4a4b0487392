#include "catch_compat.hpp"
#include "rangefuse/box.hpp"

using rangefuse::Box;
using rangefuse::test::close;

namespace {
// Brute force of the pixel-centre rule (docs/conventions.md, "Pixels"): column j is inside
// when x1 <= j + 0.5 < x2.
std::ptrdiff_t brute_count(double lo, double hi, std::ptrdiff_t limit, std::ptrdiff_t* first) {
  std::ptrdiff_t count = 0;
  *first = limit;
  for (std::ptrdiff_t j = 0; j < limit; ++j) {
    const double centre = static_cast<double>(j) + 0.5;
    if (lo <= centre && centre < hi) {
      if (count == 0) *first = j;
      ++count;
    }
  }
  return count;
}
}  // namespace

TEST_CASE("an integer box covers exactly the numpy slice", "[box]") {
  const auto r = rangefuse::pixel_range(Box<double>{10, 20, 30, 40}, 100, 100);
  CHECK(r.col_begin == 10);
  CHECK(r.col_end == 30);
  CHECK(r.row_begin == 20);
  CHECK(r.row_end == 40);
  CHECK(r.count() == 400);
}

TEST_CASE("pixel_range matches the brute-force pixel-centre rule", "[box]") {
  const double edges[] = {-3.0, -0.5, 0.0, 0.49, 0.5, 0.51, 1.0, 2.5, 7.25, 9.5, 9.99, 10.0, 10.5, 13.0};
  for (double lo : edges) {
    for (double hi : edges) {
      if (hi < lo) continue;
      const auto r = rangefuse::pixel_range(Box<double>{lo, lo, hi, hi}, 10, 10);
      std::ptrdiff_t first = 0;
      const std::ptrdiff_t expected = brute_count(lo, hi, 10, &first);
      INFO("lo=" << lo << " hi=" << hi);
      CHECK(r.col_end - r.col_begin == expected);
      if (expected > 0) CHECK(r.col_begin == first);
    }
  }
}

TEST_CASE("ill-formed boxes hold no pixel and huge ones clamp", "[box]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(rangefuse::pixel_range(Box<double>{nan, 0, 5, 5}, 10, 10).empty());
  CHECK(rangefuse::pixel_range(Box<double>{6, 0, 5, 5}, 10, 10).empty());
  CHECK(rangefuse::pixel_range(Box<double>{0, 0, inf, 5}, 10, 10).empty());
  CHECK(rangefuse::pixel_range(Box<double>{-1e300, -1e300, 1e300, 1e300}, 10, 7).count() == 70);
  CHECK(rangefuse::pixel_range(Box<double>{20, 20, 30, 30}, 10, 10).empty());
  CHECK(rangefuse::pixel_range(Box<double>{0, 0, 5, 5}, 0, 10).empty());
}

TEST_CASE("format conversions", "[box]") {
  const Box<double> a = rangefuse::xywh_to_xyxy(10.0, 20.0, 5.0, 8.0);
  CHECK((a.x1 == 10 && a.y1 == 20 && a.x2 == 15 && a.y2 == 28));
  const Box<double> b = rangefuse::cxcywh_to_xyxy(10.0, 20.0, 4.0, 6.0);
  CHECK((b.x1 == 8 && b.y1 == 17 && b.x2 == 12 && b.y2 == 23));
  CHECK(std::isnan(rangefuse::xywh_to_xyxy(0.0, 0.0, -1.0, 1.0).x1));
  const Box<double> n = rangefuse::normalized_to_pixels(Box<double>{0.25, 0.5, 0.75, 1.0}, 640.0, 480.0);
  CHECK((n.x1 == 160 && n.y1 == 240 && n.x2 == 480 && n.y2 == 480));
}

TEST_CASE("scale, clip and shrink", "[box]") {
  // UGV thesis 3.3.4: a box on the full image onto the 1/4-resolution depth map.
  const Box<double> s = rangefuse::scale_box(Box<double>{100, 40, 500, 480}, 1280.0, 720.0, 320.0, 180.0);
  CHECK((s.x1 == 25 && s.y1 == 10 && s.x2 == 125 && s.y2 == 120));
  const Box<double> c = rangefuse::clip_box(Box<double>{-5, 3, 700, 900}, 640.0, 480.0);
  CHECK((c.x1 == 0 && c.y1 == 3 && c.x2 == 640 && c.y2 == 480));
  CHECK(std::isnan(rangefuse::clip_box(Box<double>{std::nan(""), 0, 1, 1}, 640.0, 480.0).x1));
  const Box<double> k = rangefuse::shrink_box(Box<double>{0, 0, 100, 50}, 0.5);
  CHECK((k.x1 == 25 && k.y1 == 12.5 && k.x2 == 75 && k.y2 == 37.5));
  CHECK(rangefuse::check_shrink_factor(0.0) == rangefuse::Status::invalid_factor);
  CHECK(rangefuse::check_image_size(640.0, -1.0) == rangefuse::Status::invalid_height);
}

TEST_CASE("iou against hand-computed areas", "[box]") {
  // [0,10]^2 and [5,15]^2 overlap in 25 of 175.
  CHECK(close(rangefuse::iou(Box<double>{0, 0, 10, 10}, Box<double>{5, 5, 15, 15}), 25.0 / 175.0));
  CHECK(rangefuse::iou(Box<double>{0, 0, 10, 10}, Box<double>{10, 0, 20, 10}) == 0.0);
  CHECK(rangefuse::iou(Box<double>{0, 0, 10, 10}, Box<double>{0, 0, 10, 10}) == 1.0);
  CHECK(std::isnan(rangefuse::iou(Box<double>{0, 0, 0, 0}, Box<double>{1, 1, 1, 1})));
  CHECK(std::isnan(rangefuse::iou(Box<double>{5, 0, 0, 10}, Box<double>{0, 0, 10, 10})));
}
