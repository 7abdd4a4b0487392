// box_depth over a batch of boxes on the persistent pool, for box_depth() and
// for the one-call frame path (bind_frame.cpp). Only as_depth_image and
// parse_box_depth_options touch Python; box_depth_batch runs with the GIL
// released.
#pragma once

#include <cstddef>
#include <cstdint>

#include "box_depth_kernels.hpp"
#include "common.hpp"
#include "rangefuse/box_depth.hpp"

namespace rangefuse::bindings {

// A depth map of any supported dtype, read in place.
struct DepthImage {
  kernels::Pixel pixel;
  const void* data;
  std::ptrdiff_t rows, cols, row_stride, col_stride;  // in elements

  // The map read every `step`-th row and column (depth[::step, ::step]).
  DepthImage every(std::ptrdiff_t step) const noexcept {
    return {pixel, data, (rows + step - 1) / step, (cols + step - 1) / step, row_stride * step, col_stride * step};
  }
};

// A 2D ndarray (a masked array's masked pixels as 0) kept alive by `owner`.
DepthImage as_depth_image(py::handle depth, py::object* owner);

// stat and the box_depth keywords (q, shrink, ..., scale, boxes_size) as options.
Statistic parse_stat(py::handle stat);
BoxDepthOptions parse_box_depth_options(Statistic stat, const py::dict& keywords);

// The options checked against the map's dtype.
Status check_options(const DepthImage& image, const BoxDepthOptions& o) noexcept;

// Also each box's spread: mad[i] is statistic `options` (a MAD) of box i on the map
// read every steps[i]-th row and column (boxes placed by options' boxes_size).
struct SpreadRequest {
  BoxDepthOptions options;
  const std::ptrdiff_t* steps;
  double* mad;
};

// values[i] (and counts[i]) for boxes[i]; the boxes split over up to `threads` workers.
Status box_depth_batch(const DepthImage& image, const Box<double>* boxes, std::size_t count, const BoxDepthOptions& o,
                       std::size_t threads, double* values, std::int64_t* counts,
                       const SpreadRequest* spread = nullptr);

}  // namespace rangefuse::bindings
