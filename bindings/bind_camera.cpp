// FovCamera and PinholeCamera (camera.hpp).
#include <pybind11/stl.h>

#include "common.hpp"
#include "rangefuse/camera.hpp"

namespace rangefuse::bindings {
namespace {

using Fov = FovCamera<double>;
using Pinhole = PinholeCamera<double>;

template <class Camera>
py::object bearings(const Camera& camera, py::handle u) {
  return map_values<1>({u}, {"u"}, [&camera](const std::array<double, 1>& in) { return camera.bearing(in[0]); });
}

template <class Camera>
py::object elevations(const Camera& camera, py::handle v) {
  return map_values<1>({v}, {"v"}, [&camera](const std::array<double, 1>& in) { return camera.elevation(in[0]); });
}

template <class Camera>
py::object box_bearings(const Camera& camera, py::handle boxes) {
  return map_boxes_to_values(as_boxes(boxes, "boxes"),
                             [&camera](const Box<double>& b) { return camera.box_bearing(b); });
}

// A 3x3 intrinsic matrix as a row-major array; ValueError unless shape (3, 3).
std::array<double, 9> as_matrix(py::handle k_obj) {
  const Rows k(k_obj, "K", 3, "of a 3x3 intrinsic matrix");
  if (k.single() || k.size() != 3)
    throw py::value_error("K must have shape (3, 3), got " + std::to_string(k.size()) + " rows");
  std::array<double, 9> out{};
  for (py::ssize_t r = 0; r < 3; ++r) {
    for (py::ssize_t c = 0; c < 3; ++c) out[static_cast<std::size_t>(3 * r + c)] = k.at(r, c);
  }
  return out;
}

Pinhole pinhole_from(const std::array<double, 9>& k, py::handle width, py::handle height, bool opencv) {
  double raw[9];
  for (std::size_t i = 0; i < 9; ++i) raw[i] = k[i];
  const double w = as_optional_real(width, "width"), h = as_optional_real(height, "height");
  return unwrap(opencv ? Pinhole::from_opencv(raw, w, h) : Pinhole::from_matrix(raw, w, h));
}

double known_fov(double fov, const char* what) {
  if (std::isnan(fov)) {
    throw py::value_error(std::string(what) + " needs the image size: construct the camera with width= and height=");
  }
  return fov;
}

void bind_fov_camera(py::module_& m) {
  py::class_<Fov>(m, "FovCamera", R"doc(The FPV-to-BEV paper's linear bearing model.

bearing(u) = hfov/2 * (u - width/2) / (width/2): linear in the pixel column,
exact at the centre and the edges. A pinhole camera (`PinholeCamera`) gives
atan((u - cx)/fx) instead; the two agree at the centre and the edges only.

Parameters
----------
width, height : float
    Image size in pixels, > 0.
hfov_deg : float
    Horizontal field of view in degrees, in (0, 180).
vfov_deg : float, optional
    Vertical field of view in degrees, in (0, 180). By default it is derived
    for square pixels: tan(vfov/2) = tan(hfov/2) * height / width.
)doc")
      .def(py::init([](py::handle width, py::handle height, py::handle hfov_deg, py::handle vfov_deg) {
             return unwrap(Fov::from_deg(as_real(width, "width"), as_real(height, "height"),
                                         as_real(hfov_deg, "hfov_deg"), as_optional_real(vfov_deg, "vfov_deg")));
           }),
           py::arg("width"), py::arg("height"), py::arg("hfov_deg"), py::arg("vfov_deg") = py::none())
      .def_readonly("width", &Fov::width, "Image width in pixels.")
      .def_readonly("height", &Fov::height, "Image height in pixels.")
      .def_readonly("hfov", &Fov::hfov, "Horizontal field of view in radians.")
      .def_readonly("vfov", &Fov::vfov, "Vertical field of view in radians.")
      .def("bearing", &bearings<Fov>, py::arg("u"),
           "Bearing in radians (positive right of centre) of pixel column(s) `u` (px, continuous).")
      .def("elevation", &elevations<Fov>, py::arg("v"),
           "Elevation in radians (positive below centre) of pixel row(s) `v` (px, continuous).")
      .def("box_bearing", &box_bearings<Fov>, py::arg("boxes"),
           "Bearing in radians of each xyxy box centre; shape (N,) for (N, 4) boxes.")
      .def("__repr__",
           [](const Fov& c) {
             return "FovCamera(width=" + std::string(py::str(py::float_(c.width))) +
                    ", height=" + std::string(py::str(py::float_(c.height))) +
                    ", hfov_deg=" + std::string(py::str(py::float_(rad_to_deg(c.hfov)))) +
                    ", vfov_deg=" + std::string(py::str(py::float_(rad_to_deg(c.vfov)))) + ")";
           })
      .def(py::pickle([](const Fov& c) { return py::make_tuple(c.width, c.height, c.hfov, c.vfov); },
                      [](const py::tuple& t) {
                        return unwrap(Fov::create(t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(),
                                                  t[3].cast<double>()));
                      }));
}

const char* const pinhole_doc = R"doc(Pinhole intrinsics in rangefuse pixel coordinates.

Pixel centres sit at j + 0.5 (the image spans [0, width]); OpenCV and ROS put
them at integers, so use `from_opencv` for their K. The camera frame is the
optical frame: x right, y down, z forward.

Parameters
----------
fx, fy : float
    Focal lengths in pixels, > 0.
cx, cy : float
    Principal point in rangefuse pixel coordinates.
width, height : float, optional
    Image size in pixels; needed only by `hfov` and `vfov`.
)doc";

void bind_pinhole_constructors(py::class_<Pinhole>& cls) {
  cls.def(py::init([](py::handle fx, py::handle fy, py::handle cx, py::handle cy, py::handle width, py::handle height) {
            return unwrap(Pinhole::create(as_real(fx, "fx"), as_real(fy, "fy"), as_real(cx, "cx"), as_real(cy, "cy"),
                                          as_optional_real(width, "width"), as_optional_real(height, "height")));
          }),
          py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("width") = py::none(),
          py::arg("height") = py::none())
      .def_static(
          "from_fov",
          [](py::handle width, py::handle height, py::handle hfov_deg, py::handle vfov_deg) {
            return unwrap(Pinhole::from_fov(as_real(width, "width"), as_real(height, "height"),
                                            deg_to_rad(as_real(hfov_deg, "hfov_deg")),
                                            deg_to_rad(as_optional_real(vfov_deg, "vfov_deg"))));
          },
          py::arg("width"), py::arg("height"), py::arg("hfov_deg"), py::arg("vfov_deg") = py::none(),
          R"doc(A centred pinhole camera with the given field of view.

fx = (width/2) / tan(hfov/2), principal point (width/2, height/2). Without
`vfov_deg` the pixels are square (fy = fx).

Parameters
----------
width, height : float
    Image size in pixels, > 0.
hfov_deg : float
    Horizontal field of view in degrees, in (0, 180).
vfov_deg : float, optional
    Vertical field of view in degrees, in (0, 180).
)doc")
      .def_static(
          "from_matrix",
          [](py::handle k, py::handle width, py::handle height) {
            return pinhole_from(as_matrix(k), width, height, false);
          },
          py::arg("K"), py::arg("width") = py::none(), py::arg("height") = py::none(),
          R"doc(From a 3x3 K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] already in rangefuse coordinates.

Parameters
----------
K : array_like, shape (3, 3)
    Intrinsic matrix with zero skew.
width, height : float, optional
    Image size in pixels.
)doc")
      .def_static(
          "from_opencv",
          [](py::handle k, py::handle width, py::handle height) {
            return pinhole_from(as_matrix(k), width, height, true);
          },
          py::arg("K"), py::arg("width") = py::none(), py::arg("height") = py::none(),
          R"doc(From an OpenCV / ROS K, whose pixel centres sit at integers: cx and cy gain 0.5.

Parameters
----------
K : array_like, shape (3, 3)
    OpenCV camera matrix (sensor_msgs/CameraInfo ``K`` reshaped to 3x3).
width, height : float, optional
    Image size in pixels.
)doc");
}

py::object rays(const Pinhole& c, py::handle u, py::handle v, bool normalize) {
  return map_elementwise<double, 2, 3, true>({u, v}, {"u", "v"}, [&c, normalize](const std::array<double, 2>& in) {
    const Point3<double> r = normalize ? c.unit_ray(in[0], in[1]) : c.ray(in[0], in[1]);
    return std::array<double, 3>{r.x, r.y, r.z};
  });
}

py::object deprojections(const Pinhole& c, py::handle u, py::handle v, py::handle depth) {
  return map_elementwise<double, 3, 3, true>({u, v, depth}, {"u", "v", "depth"}, [&c](const std::array<double, 3>& in) {
    const Point3<double> p = c.deproject(in[0], in[1], in[2]);
    return std::array<double, 3>{p.x, p.y, p.z};
  });
}

py::array_t<double> projections(const Pinhole& c, py::handle points_obj) {
  const Rows points(points_obj, "points", 3, "[x, y, z] in the camera frame");
  auto out = points.make_output<double>(2);
  double* o = out.mutable_data();
  py::gil_scoped_release release;
  for (py::ssize_t i = 0; i < points.size(); ++i) {
    const Point2<double> uv = c.project({points.at(i, 0), points.at(i, 1), points.at(i, 2)});
    o[2 * i] = uv.x, o[2 * i + 1] = uv.y;
  }
  return out;
}

void bind_pinhole_methods(py::class_<Pinhole>& cls) {
  cls.def_readonly("fx", &Pinhole::fx, "Horizontal focal length in pixels.")
      .def_readonly("fy", &Pinhole::fy, "Vertical focal length in pixels.")
      .def_readonly("cx", &Pinhole::cx, "Principal point column, rangefuse coordinates (px).")
      .def_readonly("cy", &Pinhole::cy, "Principal point row, rangefuse coordinates (px).")
      .def_property_readonly(
          "width", [](const Pinhole& c) { return none_if_nan(c.width); }, "Image width (px) or None.")
      .def_property_readonly(
          "height", [](const Pinhole& c) { return none_if_nan(c.height); }, "Image height (px) or None.")
      .def_property_readonly(
          "K",
          [](const Pinhole& c) {
            py::array_t<double> k({3, 3});
            double* d = k.mutable_data();
            const double values[9] = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
            std::copy(values, values + 9, d);
            return k;
          },
          "The 3x3 intrinsic matrix in rangefuse coordinates.")
      .def_property_readonly(
          "hfov", [](const Pinhole& c) { return known_fov(c.hfov(), "hfov"); },
          "Horizontal field of view in radians over [0, width].")
      .def_property_readonly(
          "vfov", [](const Pinhole& c) { return known_fov(c.vfov(), "vfov"); },
          "Vertical field of view in radians over [0, height].")
      .def("bearing", &bearings<Pinhole>, py::arg("u"),
           "Bearing atan((u - cx) / fx) in radians, positive right, of pixel column(s) `u`.")
      .def("elevation", &elevations<Pinhole>, py::arg("v"),
           "Elevation atan((v - cy) / fy) in radians, positive down, of pixel row(s) `v`.")
      .def("box_bearing", &box_bearings<Pinhole>, py::arg("boxes"),
           "Bearing in radians of each xyxy box centre; shape (N,) for (N, 4) boxes.")
      .def("ray", &rays, py::arg("u"), py::arg("v"), py::arg("normalize") = true,
           R"doc(Rays through pixels (u, v), shape (..., 3) in the camera frame.

With normalize=True (default) the rays have unit length, as ROS Python's
image_geometry returns them; with normalize=False they have z = 1, as ROS C++'s
projectPixelTo3dRay does.
)doc")
      .def("project", &projections, py::arg("points"),
           R"doc(Project camera-frame points, shape (N, 3), to pixels (N, 2); NaN where z <= 0.)doc")
      .def("deproject", &deprojections, py::arg("u"), py::arg("v"), py::arg("depth"),
           R"doc(Camera-frame points (..., 3) at z-depth `depth` (not range) through pixels (u, v).

NaN where depth is not finite and > 0.
)doc")
      .def("__repr__",
           [](const Pinhole& c) {
             return std::string(py::str("PinholeCamera(fx={!r}, fy={!r}, cx={!r}, cy={!r}, width={!r}, height={!r})")
                                    .format(c.fx, c.fy, c.cx, c.cy, none_if_nan(c.width), none_if_nan(c.height)));
           })
      .def(py::pickle([](const Pinhole& c) { return py::make_tuple(c.fx, c.fy, c.cx, c.cy, c.width, c.height); },
                      [](const py::tuple& t) {
                        return unwrap(Pinhole::create(t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(),
                                                      t[3].cast<double>(), t[4].cast<double>(), t[5].cast<double>()));
                      }));
}

}  // namespace

void bind_camera(py::module_& m) {
  bind_fov_camera(m);
  py::class_<Pinhole> pinhole(m, "PinholeCamera", pinhole_doc);
  bind_pinhole_constructors(pinhole);
  bind_pinhole_methods(pinhole);
}

}  // namespace rangefuse::bindings
