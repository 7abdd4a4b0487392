// box_depth's Python arguments: a depth ndarray as an engine::DepthImage, and
// stat= and its keywords as BoxDepthOptions. The batch itself is plain C++
// (src/box_depth_batch.hpp) and runs with the GIL released.
#pragma once

#include "box_depth_batch.hpp"
#include "common.hpp"
#include "rangefuse/box_depth.hpp"

namespace rangefuse::bindings {

using engine::box_depth_batch;
using engine::check_options;
using engine::DepthImage;
using engine::SpreadRequest;

// A 2D ndarray (a masked array's masked pixels as 0) kept alive by `owner`.
DepthImage as_depth_image(py::handle depth, py::object* owner);

// stat and the box_depth keywords (q, shrink, ..., scale, boxes_size) as options.
Statistic parse_stat(py::handle stat);
BoxDepthOptions parse_box_depth_options(Statistic stat, const py::dict& keywords);

}  // namespace rangefuse::bindings
