// Boxes in continuous pixel coordinates (docs/conventions.md, "Pixels").
// Pixel (row i, column j) is the square [j, j+1) x [i, i+1); a box [x1, y1, x2, y2]
// holds the pixels whose centres (j + 0.5, i + 0.5) lie in [x1, x2) x [y1, y2),
// so the integer box [10, 20, 30, 40] is exactly depth[20:40, 10:30].
// Invalid boxes (NaN, or x2 < x1, or y2 < y1) propagate as NaN.
#pragma once

#include <cstddef>

#include "rangefuse/config.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

template <class T>
struct Box {
  T x1, y1, x2, y2;

  T width() const noexcept { return x2 - x1; }
  T height() const noexcept { return y2 - y1; }
  T center_x() const noexcept { return (x1 + x2) / T(2); }
  T center_y() const noexcept { return (y1 + y2) / T(2); }
  // Finite and not inverted; a zero-area box is well formed (it holds no pixel).
  bool well_formed() const noexcept {
    return std::isfinite(x1) && std::isfinite(y1) && std::isfinite(x2) && std::isfinite(y2) && x2 >= x1 && y2 >= y1;
  }
  T area() const noexcept { return well_formed() ? width() * height() : nan_v<T>; }
};

template <class T>
constexpr Box<T> nan_box() noexcept {
  return {nan_v<T>, nan_v<T>, nan_v<T>, nan_v<T>};
}

// Half-open index ranges [col_begin, col_end) x [row_begin, row_end) of the pixels
// a box holds inside a cols x rows image. Empty for invalid boxes.
struct PixelRange {
  std::ptrdiff_t col_begin, col_end, row_begin, row_end;

  bool empty() const noexcept { return col_begin >= col_end || row_begin >= row_end; }
  std::ptrdiff_t count() const noexcept { return empty() ? 0 : (col_end - col_begin) * (row_end - row_begin); }
};

namespace detail {
// First index whose pixel centre (index + 0.5) is >= edge, clamped to [0, limit].
// Clamping happens in floating point so a huge edge never overflows the cast.
template <class T>
std::ptrdiff_t first_centre_at_or_after(T edge, std::ptrdiff_t limit) noexcept {
  const T index = std::ceil(edge - T(0.5));
  if (!(index > T(0))) return 0;
  if (index >= static_cast<T>(limit)) return limit;
  return static_cast<std::ptrdiff_t>(index);
}
}  // namespace detail

template <class T>
PixelRange pixel_range(const Box<T>& box, std::ptrdiff_t cols, std::ptrdiff_t rows) noexcept {
  if (!box.well_formed() || cols <= 0 || rows <= 0) return {0, 0, 0, 0};
  return {detail::first_centre_at_or_after(box.x1, cols), detail::first_centre_at_or_after(box.x2, cols),
          detail::first_centre_at_or_after(box.y1, rows), detail::first_centre_at_or_after(box.y2, rows)};
}

// (x, y) top-left corner plus width and height; a negative size gives a NaN box.
template <class T>
Box<T> xywh_to_xyxy(T x, T y, T w, T h) noexcept {
  if (!(w >= T(0) && h >= T(0))) return nan_box<T>();
  return {x, y, x + w, y + h};
}

// (cx, cy) centre plus width and height (YOLO); a negative size gives a NaN box.
template <class T>
Box<T> cxcywh_to_xyxy(T cx, T cy, T w, T h) noexcept {
  if (!(w >= T(0) && h >= T(0))) return nan_box<T>();
  return {cx - w / T(2), cy - h / T(2), cx + w / T(2), cy + h / T(2)};
}

template <class T>
Status check_image_size(T width, T height) noexcept {
  if (!is_positive_finite(width)) return Status::invalid_width;
  if (!is_positive_finite(height)) return Status::invalid_height;
  return Status::ok;
}

// Normalised [0, 1] coordinates to pixels of a width x height image.
// Precondition: check_image_size(width, height) == Status::ok.
template <class T>
Box<T> normalized_to_pixels(const Box<T>& box, T width, T height) noexcept {
  RANGEFUSE_ASSERT(check_image_size(width, height) == Status::ok);
  return {box.x1 * width, box.y1 * height, box.x2 * width, box.y2 * height};
}

// Rescales a box from an image of from_w x from_h onto one of to_w x to_h (UGV
// thesis 3.3.4: detector image onto a 1/4-resolution depth map).
// Precondition: both sizes pass check_image_size.
template <class T>
Box<T> scale_box(const Box<T>& box, T from_w, T from_h, T to_w, T to_h) noexcept {
  RANGEFUSE_ASSERT(check_image_size(from_w, from_h) == Status::ok);
  RANGEFUSE_ASSERT(check_image_size(to_w, to_h) == Status::ok);
  const T sx = to_w / from_w;
  const T sy = to_h / from_h;
  return {box.x1 * sx, box.y1 * sy, box.x2 * sx, box.y2 * sy};
}

namespace detail {
// Clamps to [0, limit]; NaN stays NaN.
template <class T>
T clamp_coordinate(T value, T limit) noexcept {
  if (value < T(0)) return T(0);
  if (value > limit) return limit;
  return value;
}
}  // namespace detail

// Clamps the corners into [0, width] x [0, height]. Precondition: valid size.
template <class T>
Box<T> clip_box(const Box<T>& box, T width, T height) noexcept {
  RANGEFUSE_ASSERT(check_image_size(width, height) == Status::ok);
  return {detail::clamp_coordinate(box.x1, width), detail::clamp_coordinate(box.y1, height),
          detail::clamp_coordinate(box.x2, width), detail::clamp_coordinate(box.y2, height)};
}

template <class T>
Status check_shrink_factor(T factor) noexcept {
  return is_positive_finite(factor) ? Status::ok : Status::invalid_factor;
}

// The box with the same centre whose sides are `factor` times the original's
// (Monodepth thesis eq. 3.8, the ShrinkBox). Ill-formed boxes give a NaN box.
// Precondition: check_shrink_factor(factor) == Status::ok.
template <class T>
Box<T> shrink_box(const Box<T>& box, T factor) noexcept {
  RANGEFUSE_ASSERT(check_shrink_factor(factor) == Status::ok);
  if (!box.well_formed()) return nan_box<T>();
  const T half_w = box.width() * factor / T(2);
  const T half_h = box.height() * factor / T(2);
  const T cx = box.center_x();
  const T cy = box.center_y();
  return {cx - half_w, cy - half_h, cx + half_w, cy + half_h};
}

// Intersection over union of the two areas. NaN when either box is ill-formed or
// both have zero area; 0 for disjoint boxes.
template <class T>
T iou(const Box<T>& a, const Box<T>& b) noexcept {
  if (!a.well_formed() || !b.well_formed()) return nan_v<T>;
  const T iw = std::fmin(a.x2, b.x2) - std::fmax(a.x1, b.x1);
  const T ih = std::fmin(a.y2, b.y2) - std::fmax(a.y1, b.y1);
  const T intersection = (iw > T(0) && ih > T(0)) ? iw * ih : T(0);
  const T union_area = a.area() + b.area() - intersection;
  if (!(union_area > T(0))) return nan_v<T>;
  return intersection / union_area;
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
