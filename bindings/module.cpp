// rangefuse._core: the compiled half of the rangefuse package.
#include "common.hpp"
#include "rangefuse/version.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "Compiled core of rangefuse: cameras, boxes, ranging, polar, LIDAR scans, box depth, fits and metrics.";
  m.attr("__version__") = RANGEFUSE_VERSION_STRING;
  rangefuse::bindings::bind_box(m);
  rangefuse::bindings::bind_frames(m);
  rangefuse::bindings::bind_camera(m);
  rangefuse::bindings::bind_ranging(m);
  rangefuse::bindings::bind_polar(m);
  rangefuse::bindings::bind_scan(m);
  rangefuse::bindings::bind_box_depth(m);
  rangefuse::bindings::bind_fit(m);
  rangefuse::bindings::bind_trajectory(m);
  rangefuse::bindings::bind_metrics(m);
  rangefuse::bindings::bind_assignment(m);
  rangefuse::bindings::bind_tracker(m);
  rangefuse::bindings::bind_frame(m);
  m.def("default_threads", &rangefuse::bindings::default_threads_warned,
        "Threads a batch call uses when its threads= is None: RANGEFUSE_NUM_THREADS if set, else every core.");
}
