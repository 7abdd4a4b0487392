// Triangle similarity, inverse pixel projection, stereo and Monodepth2 (ranging.hpp).
#include <cmath>
#include <vector>

#include "common.hpp"
#include "rangefuse/ranging.hpp"

namespace rangefuse::bindings {
namespace {

using Ipp = InversePixelProjection<double>;

template <double (Ipp::*Method)(const Box<double>&) const noexcept>
FloatOrArray per_box(const Ipp& model, ArrayLike boxes) {
  return map_boxes_to_values(as_boxes(boxes, "boxes"), [&model](const Box<double>& b) { return (model.*Method)(b); });
}

FloatsOrArrays2 locate_boxes(const Ipp& model, ArrayLike boxes) {
  return py::make_tuple(per_box<&Ipp::forward>(model, boxes), per_box<&Ipp::lateral>(model, boxes));
}

Ipp fit_ipp(ArrayLike boxes_obj, ArrayLike distances_obj, OptionalArrayLike lateral_obj, FloatArg k1, FloatArg k3) {
  const Rows rows = as_boxes(boxes_obj, "boxes");
  const FlatArray distances = as_series(distances_obj, "distances");
  if (distances.size() != rows.size()) throw py::value_error("distances must have one value per box");
  FlatArray lateral;
  if (!lateral_obj.is_none()) {
    lateral = as_series(lateral_obj, "lateral");
    if (lateral.size() != rows.size()) throw py::value_error("lateral must have one value per box");
  }
  const std::vector<Box<double>> boxes = rows.boxes();
  const auto result = fit_inverse_pixel_projection<double>(boxes.data(), distances.data(),
                                                           lateral_obj.is_none() ? nullptr : lateral.data(),
                                                           boxes.size(), as_real(k1, "k1"), as_real(k3, "k3"));
  return unwrap(result);
}

void bind_inverse_pixel_projection(py::module_& m) {
  py::class_<Ipp>(m, "InversePixelProjection", py::dynamic_attr(),
                  R"doc(Inverse pixel projection (FPV-to-BEV paper, eqs. 1-4).

x = (x1 + x2)/2 - k1 (eq. 1); diagonal = k2 / (y2 - y1) (eq. 2);
forward = diagonal / sqrt(1 + (x/k3)^2) (eq. 3); lateral = forward * x / k3
(eq. 4, whose printed form is a typesetting error; see docs/methods.md). Hence
diagonal^2 = forward^2 + lateral^2 and bearing = atan(x / k3).

The defaults are the paper's Pixel 3a constants; with them distances are in
feet. The paper treats k2/h as the slant distance, which holds only near the
optical axis. Lateral is positive to the right, like camera bearing.

Parameters
----------
k1 : float
    Image centre column in pixels.
k2 : float
    Distance times box height (distance unit x px), > 0.
k3 : float
    Focal length in pixels, > 0.
)doc")
      .def(py::init([](FloatArg k1, FloatArg k2, FloatArg k3) {
             return unwrap(Ipp::create(as_real(k1, "k1"), as_real(k2, "k2"), as_real(k3, "k3")));
           }),
           py::arg("k1") = 800.0, py::arg("k2") = 7500.0, py::arg("k3") = 1300.0)
      .def_readonly("k1", &Ipp::k1)
      .def_readonly("k2", &Ipp::k2)
      .def_readonly("k3", &Ipp::k3)
      .def("diagonal", &per_box<&Ipp::diagonal>, py::arg("boxes"),
           "Straight-line distance k2 / (y2 - y1) per xyxy box (eq. 2); NaN where y2 <= y1.")
      .def("forward", &per_box<&Ipp::forward>, py::arg("boxes"), "Forward distance per box (eq. 3).")
      .def("lateral", &per_box<&Ipp::lateral>, py::arg("boxes"),
           "Lateral distance per box, positive right (eq. 4 read as forward * x / k3).")
      .def("bearing", &per_box<&Ipp::bearing>, py::arg("boxes"), "Bearing atan(x / k3) in radians, positive right.")
      .def("locate", &locate_boxes, py::arg("boxes"), "(forward, lateral) per box, as two arrays.")
      .def_static("fit", &fit_ipp, py::arg("boxes"), py::arg("distances"), py::arg("lateral") = py::none(),
                  py::arg("k1") = 800.0, py::arg("k3") = 1300.0,
                  R"doc(Least-squares calibration of the constants from measured boxes.

The FPV-to-BEV paper's "statistical estimation of the homogeneity matrix
constants": k2 minimises sum (d - k2/h)^2 over the boxes; with lateral truths,
tan(bearing) = lateral / forward = (cx - k1) / k3 is fitted as a line in the box
centre cx for k1 and k3. Without them k1 and k3 keep the given values.

Parameters
----------
boxes : array_like, shape (N, 4)
distances : array_like, shape (N,)
    Measured straight-line (diagonal) distances.
lateral : array_like, shape (N,), optional
    Measured lateral offsets, positive right, same unit.
)doc")
      .def("__repr__",
           [](const Ipp& p) {
             return std::string(py::str("InversePixelProjection(k1={!r}, k2={!r}, k3={!r})").format(p.k1, p.k2, p.k3));
           })
      // the noise model's height_sigma and pixel_sigma may be set per instance (rangers.py): kept by pickle
      .def(py::pickle(
          [](const py::object& self) {
            const Ipp& p = self.cast<const Ipp&>();
            return py::make_tuple(p.k1, p.k2, p.k3, py::dict(self.attr("__dict__")));
          },
          [](const py::tuple& t) {
            auto made = unwrap(Ipp::create(t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>()));
            py::dict attributes = t.size() > 3 ? t[3].cast<py::dict>() : py::dict();
            return std::make_pair(made, attributes);
          }));
}

void bind_size_ranging(py::module_& m) {
  m.def(
      "focal_from_reference",
      [](ArrayLike distance, ArrayLike real_size, ArrayLike pixel_size) -> FloatOrArray {
        return map_values<3>({distance, real_size, pixel_size}, {"distance", "real_size", "pixel_size"},
                             [](const std::array<double, 3>& a) { return focal_from_reference(a[0], a[1], a[2]); });
      },
      py::arg("distance"), py::arg("real_size"), py::arg("pixel_size"),
      R"doc(Focal length in pixels from one reference shot (Trajectories paper, eq. 2).

f = distance * pixel_size / real_size. Broadcasts; NaN unless all inputs are finite and > 0.

Parameters
----------
distance : float or array_like
    Distance of the reference object (any unit).
real_size : float or array_like
    Its real width or height (same unit as `distance`).
pixel_size : float or array_like
    Its width or height in the image (px).
)doc");
  m.def(
      "distance_from_size",
      [](ArrayLike focal_px, ArrayLike real_size, ArrayLike pixel_size) -> FloatOrArray {
        return map_values<3>({focal_px, real_size, pixel_size}, {"focal_px", "real_size", "pixel_size"},
                             [](const std::array<double, 3>& a) { return distance_from_size(a[0], a[1], a[2]); });
      },
      py::arg("focal_px"), py::arg("real_size"), py::arg("pixel_size"),
      R"doc(Triangle similarity d = focal_px * real_size / pixel_size (Trajectories paper, eqs. 1, 3).

With an upright object's height and fy, this is the forward z-depth, not the
range along the ray. Broadcasts; NaN unless all inputs are finite and > 0.

Parameters
----------
focal_px : float or array_like
    Focal length in pixels.
real_size : float or array_like
    Real size of the object (its unit is the result's).
pixel_size : float or array_like
    Size of the object in the image (px).
)doc");
}

void bind_depth_maps(py::module_& m) {
  m.def(
      "depth_from_disparity",
      [](ArrayLike disparity, FloatArg focal_px, FloatArg baseline, FloatArg doffs) -> FloatOrArray {
        const double f = as_real(focal_px, "focal_px"), b = as_real(baseline, "baseline");
        const double offset = as_real(doffs, "doffs");
        raise_if_failed(check_stereo(f, b));
        if (!std::isfinite(offset)) throw py::value_error("doffs must be a finite disparity offset in pixels");
        return map_values<1>({disparity}, {"disparity"}, [f, b, offset](const std::array<double, 1>& d) {
          return depth_from_disparity(d[0], f, b, offset);
        });
      },
      py::arg("disparity"), py::arg("focal_px"), py::arg("baseline"), py::arg("doffs") = 0.0,
      R"doc(Stereo depth Z = focal_px * baseline / (disparity + doffs) (UGV thesis, 2.4).

Parameters
----------
disparity : float or array_like
    Disparity in pixels. Values <= 0 or not finite give NaN (no depth), before
    the offset is added: a matcher's "invalid" value (SGBM's -1) never becomes
    a depth. So does a non-positive disparity + doffs.
focal_px : float
    Focal length in pixels, > 0.
baseline : float
    Stereo baseline, > 0; its unit is the depth's.
doffs : float
    The disparity offset between the two principal points, cx_right - cx_left
    (Middlebury calib.txt's doffs), in pixels; 0 (default) for rectified pairs
    that share their principal point.

Returns
-------
float or ndarray of float64, shaped like `disparity`
)doc");
  m.def(
      "disp_to_depth",
      [](ArrayLike sigmoid, FloatArg min_depth, FloatArg max_depth) -> FloatOrArray {
        const double lo = as_real(min_depth, "min_depth"), hi = as_real(max_depth, "max_depth");
        raise_if_failed(check_depth_range(lo, hi));
        return map_values<1>({sigmoid}, {"sigmoid"},
                             [lo, hi](const std::array<double, 1>& s) { return disp_to_depth(s[0], lo, hi); });
      },
      py::arg("sigmoid"), py::arg("min_depth") = 0.1, py::arg("max_depth") = 100.0,
      R"doc(Monodepth2's sigmoid output to depth (Monodepth thesis, eq. 3.7).

depth = 1 / (1/max_depth + (1/min_depth - 1/max_depth) * sigmoid), so 0 maps to
max_depth and 1 to min_depth. Sigmoid values outside [0, 1] give NaN.

Parameters
----------
sigmoid : float or array_like
    Network output in [0, 1].
min_depth, max_depth : float
    Depth range, 0 < min_depth < max_depth (Monodepth2: 0.1 and 100 m).
)doc");
}

}  // namespace

void bind_ranging(py::module_& m) {
  bind_inverse_pixel_projection(m);
  bind_size_ranging(m);
  bind_depth_maps(m);
}

}  // namespace rangefuse::bindings
