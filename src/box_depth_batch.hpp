// box_depth over a batch of boxes on the persistent pool (thread_pool.hpp), for
// rf.box_depth and for the one-call frame path. Plain C++: the bindings convert
// the arrays and call it with the GIL released.
#pragma once

#include <cstddef>
#include <cstdint>

#include "box_depth_kernels.hpp"
#include "rangefuse/box_depth.hpp"

namespace rangefuse::engine {

// A depth map of any supported dtype, read in place.
struct DepthImage {
  Pixel pixel;
  const void* data;
  std::ptrdiff_t rows, cols, row_stride, col_stride;  // in elements

  // The map read every `step`-th row and column (depth[::step, ::step]).
  DepthImage every(std::ptrdiff_t step) const noexcept {
    return {pixel, data, (rows + step - 1) / step, (cols + step - 1) / step, row_stride * step, col_stride * step};
  }
};

template <class T>
constexpr Pixel pixel_of() noexcept {
  if constexpr (std::is_same<T, std::uint8_t>::value) return Pixel::u8;
  if constexpr (std::is_same<T, std::uint16_t>::value) return Pixel::u16;
  if constexpr (std::is_same<T, float>::value) return Pixel::f32;
  return Pixel::f64;
}

// The options checked against the map's dtype.
Status check_options(const DepthImage& image, const BoxDepthOptions& o) noexcept;

// Also each box's spread: mad[i] is statistic `options` (a MAD) of box i on the map
// read every steps[i]-th row and column (boxes placed by options' boxes_size).
struct SpreadRequest {
  BoxDepthOptions options;
  const std::ptrdiff_t* steps;
  double* mad;
};

// values[i] (and counts[i]) for boxes[i]; the boxes split over up to `threads`
// workers. Throws what the pool throws (std::bad_alloc for scratch).
Status box_depth_batch(const DepthImage& image, const Box<double>* boxes, std::size_t count, const BoxDepthOptions& o,
                       std::size_t threads, double* values, std::int64_t* counts,
                       const SpreadRequest* spread = nullptr);

}  // namespace rangefuse::engine
