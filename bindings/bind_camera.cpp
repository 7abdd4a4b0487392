// FovCamera and PinholeCamera (camera.hpp).
#include <pybind11/stl.h>

#include <vector>

#include "common.hpp"
#include "rangefuse/camera.hpp"
#include "rangefuse/frames.hpp"

namespace rangefuse::bindings {
namespace {

using Fov = FovCamera<double>;
using Pinhole = PinholeCamera<double>;

template <class Camera>
FloatOrArray bearings(const Camera& camera, ArrayLike u) {
  return map_values<1>({u}, {"u"}, [&camera](const std::array<double, 1>& in) { return camera.bearing(in[0]); });
}

template <class Camera>
FloatOrArray elevations(const Camera& camera, ArrayLike v) {
  return map_values<1>({v}, {"v"}, [&camera](const std::array<double, 1>& in) { return camera.elevation(in[0]); });
}

template <class Camera>
FloatOrArray box_bearings(const Camera& camera, ArrayLike boxes) {
  return map_boxes_to_values(as_boxes(boxes, "boxes"),
                             [&camera](const Box<double>& b) { return camera.box_bearing(b); });
}

template <class Camera>
Camera with_mount(Camera camera, OptionalMount mount) {
  if (!mount.is_none()) camera.mount = cast_arg<Mount<double>>(mount, "mount", "an rf.Mount or None");
  return camera;
}

// Base-frame points (..., 3) at z-depth `depth` through pixels (u, v).
template <class Camera>
Float64Array points_to_base(const Camera& c, ArrayLike u, ArrayLike v, ArrayLike depth) {
  return map_elementwise<double, 3, 3, true>({u, v, depth}, {"u", "v", "depth"}, [&c](const std::array<double, 3>& in) {
    if (!is_positive_finite(in[2])) return std::array<double, 3>{nan_v<double>, nan_v<double>, nan_v<double>};
    const Point3<double> p = pixel_to_base(c, in[0], in[1], in[2]);
    return std::array<double, 3>{p.x, p.y, p.z};
  });
}

// Base-frame points (N, 3) at z-depth depth[i] through the centre of box i.
template <class Camera>
py::array_t<double> boxes_to_base(const Camera& c, ArrayLike boxes_obj, ArrayLike depth_obj) {
  const Rows boxes = as_boxes(boxes_obj, "boxes");
  const FlatArray depth = as_flat(depth_obj, "depth");
  if (depth.size() != boxes.size() && depth.size() != 1) {
    throw py::value_error("depth must hold one z-depth per box (" + std::to_string(boxes.size()) + "), got " +
                          std::to_string(depth.size()));
  }
  auto out = boxes.make_output<double>(3);
  double* o = out.mutable_data();
  const double* d = depth.data();
  ReleaseGil release;
  for (py::ssize_t i = 0; i < boxes.size(); ++i) {
    const double z = d[depth.size() == 1 ? 0 : i];
    const Point3<double> p = is_positive_finite(z) ? box_to_base(c, boxes.box(i), z)
                                                   : Point3<double>{nan_v<double>, nan_v<double>, nan_v<double>};
    o[3 * i] = p.x, o[3 * i + 1] = p.y, o[3 * i + 2] = p.z;
  }
  return out;
}

// Where rays through pixels (u, v) meet the base frame's ground plane z = 0.
template <class Camera>
Float64Array ground_points(const Camera& c, ArrayLike u, ArrayLike v, double min_depression) {
  if (!(min_depression >= 0.0 && min_depression < pi_v<double> / 2)) {
    throw py::value_error("min_depression must be in [0, pi/2) radians");
  }
  return map_elementwise<double, 2, 3, true>({u, v}, {"u", "v"}, [&](const std::array<double, 2>& in) {
    const Point3<double> p = ground_point(c, in[0], in[1], min_depression);
    return std::array<double, 3>{p.x, p.y, p.z};
  });
}

template <class Camera>
void bind_mount_methods(py::class_<Camera>& cls) {
  cls.def_readonly("mount", &Camera::mount, "The camera body's pose in the base frame (rf.Mount).")
      .def("with_mount", &with_mount<Camera>, py::arg("mount"),
           "A copy of this camera with its body at `mount` (rf.Mount) in the base frame.")
      .def("to_base", &points_to_base<Camera>, py::arg("u"), py::arg("v"), py::arg("depth"),
           R"doc(Base-frame points (..., 3) at z-depth `depth` on the rays through pixels (u, v).

Optical frame -> camera body (x forward, y left, z up) -> the mount's pose.
NaN where depth is not finite and > 0.
)doc")
      .def("box_to_base", &boxes_to_base<Camera>, py::arg("boxes"), py::arg("depth"),
           "Base-frame points (N, 3) at z-depth depth[i] on the ray through the centre of box i.")
      .def("ground_points", &ground_points<Camera>, py::arg("u"), py::arg("v"), py::arg("min_depression") = 1e-3,
           R"doc(Where the rays through pixels (u, v) meet the ground plane z = 0 of the base frame, (..., 3).

NaN unless the camera is above the ground (mount.z > 0) and the ray points at
least `min_depression` radians below the horizon: a ray at or above the
horizon has no ground point.
)doc");
}

const std::pair<const char*, DistortionModel> model_names[] = {
    {"plumb_bob", DistortionModel::plumb_bob},
    {"rational_polynomial", DistortionModel::rational_polynomial},
    {"equidistant", DistortionModel::equidistant},
    {"fisheye", DistortionModel::equidistant},  // OpenCV's name for the same model
};

DistortionModel as_model(py::handle model) {
  if (!py::isinstance<py::str>(model)) throw py::type_error("model must be a str, got " + describe(model));
  const std::string name = py::cast<std::string>(model);
  for (const auto& entry : model_names) {
    if (name == entry.first) return entry.second;
  }
  throw py::value_error("model must be 'plumb_bob', 'rational_polynomial' or 'equidistant' ('fisheye'), got '" + name +
                        "'");
}

std::string model_name(DistortionModel model) {
  for (const auto& entry : model_names) {
    if (entry.second == model) return entry.first;
  }
  return "plumb_bob";
}

}  // namespace

Distortion<double> as_distortion(py::handle dist, py::handle model) {
  const DistortionModel m = as_model(model);
  if (dist.is_none()) return unwrap(Distortion<double>::create(m, nullptr, 0));
  const FlatArray d = as_flat(dist, "dist");
  return unwrap(Distortion<double>::create(m, d.data(), static_cast<std::size_t>(d.size())));
}

namespace {

py::array_t<double> coefficients(const Distortion<double>& d) {
  py::array_t<double> out(d.count);
  std::copy(d.k, d.k + d.count, out.mutable_data());
  return out;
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

Pinhole pinhole_from(const std::array<double, 9>& k, py::handle width, py::handle height, bool opencv,
                     const Distortion<double>& dist, py::handle mount) {
  double raw[9];
  for (std::size_t i = 0; i < 9; ++i) raw[i] = k[i];
  const double w = as_optional_real(width, "width"), h = as_optional_real(height, "height");
  return with_mount(unwrap(opencv ? Pinhole::from_opencv(raw, w, h, dist) : Pinhole::from_matrix(raw, w, h, dist)),
                    mount);
}

double known_fov(double fov, const char* what) {
  if (std::isnan(fov)) {
    throw py::value_error(std::string(what) + " needs the image size: construct the camera with width= and height=");
  }
  return fov;
}

FloatOrArray fov_bearings(const Fov& camera, ArrayLike u, OptionalArrayLike) { return bearings(camera, u); }
FloatOrArray fov_elevations(const Fov& camera, ArrayLike v, OptionalArrayLike) { return elevations(camera, v); }

// A field of view below this many degrees is most likely radians passed as
// degrees (hfov_deg=1.2 for 69 degrees): a UserWarning says so, the value is kept.
constexpr double fov_hint_below_deg = 5.0;

// deg, with the hint above for a finite value in (0, fov_hint_below_deg) (NaN: not given).
double hinted_fov_deg(double deg, const char* name) {
  if (deg > 0.0 && deg < fov_hint_below_deg) {
    const auto text = [](double v) { return std::string(py::str(py::float_(v))); };
    const std::string message = std::string(name) + "=" + text(deg) + " is a field of view below " +
                                text(fov_hint_below_deg) + " degrees; if it is in radians, pass " + name +
                                "=math.degrees(" + text(deg) + ") = " + text(deg * 180.0 / pi_v<double>) + " instead";
    if (PyErr_WarnEx(PyExc_UserWarning, message.c_str(), 1) != 0) throw py::error_already_set();
  }
  return deg;
}

void bind_fov_camera(py::module_& m) {
  py::class_<Fov> cls(m, "FovCamera", R"doc(The FPV-to-BEV paper's linear bearing model.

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
mount : rf.Mount, optional
    The camera body's pose in the base frame; observations are then reported
    in the base frame.
)doc");
  cls.def(py::init([](FloatArg width, FloatArg height, FloatArg hfov_deg, OptionalFloat vfov_deg, OptionalMount mount) {
            return with_mount(unwrap(Fov::from_deg(as_real(width, "width"), as_real(height, "height"),
                                                   hinted_fov_deg(as_real(hfov_deg, "hfov_deg"), "hfov_deg"),
                                                   hinted_fov_deg(as_optional_real(vfov_deg, "vfov_deg"), "vfov_deg"))),
                              mount);
          }),
          py::arg("width"), py::arg("height"), py::arg("hfov_deg"), py::arg("vfov_deg") = py::none(), py::kw_only(),
          py::arg("mount") = py::none())
      .def_readonly("width", &Fov::width, "Image width in pixels.")
      .def_readonly("height", &Fov::height, "Image height in pixels.")
      .def_readonly("hfov", &Fov::hfov, "Horizontal field of view in radians.")
      .def_readonly("vfov", &Fov::vfov, "Vertical field of view in radians.")
      .def("bearing", &fov_bearings, py::arg("u"), py::arg("v") = py::none(),
           "Bearing in radians (positive right of centre) of pixel column(s) `u` (px, continuous); v is unused.")
      .def("elevation", &fov_elevations, py::arg("v"), py::arg("u") = py::none(),
           "Elevation in radians (positive below centre) of pixel row(s) `v` (px, continuous); u is unused.")
      .def("box_bearing", &box_bearings<Fov>, py::arg("boxes"),
           "Bearing in radians of each xyxy box centre; shape (N,) for (N, 4) boxes.")
      .def("__repr__",
           [](const Fov& c) {
             std::string text = "FovCamera(width=" + std::string(py::str(py::float_(c.width))) +
                                ", height=" + std::string(py::str(py::float_(c.height))) +
                                ", hfov_deg=" + std::string(py::str(py::float_(rad_to_deg(c.hfov)))) +
                                ", vfov_deg=" + std::string(py::str(py::float_(rad_to_deg(c.vfov))));
             if (!c.mount.is_identity()) text += ", mount=" + std::string(py::str(py::repr(py::cast(c.mount))));
             return text + ")";
           })
      .def(py::pickle([](const Fov& c) { return py::make_tuple(c.width, c.height, c.hfov, c.vfov, c.mount); },
                      [](const py::tuple& t) {
                        Fov c = unwrap(Fov::create(t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(),
                                                   t[3].cast<double>()));
                        return with_mount(c, py::object(t[4]));
                      }));
  bind_mount_methods(cls);
}

const char* const pinhole_doc = R"doc(Pinhole intrinsics in rangefuse pixel coordinates, with optional lens distortion.

Pixel centres sit at j + 0.5 (the image spans [0, width]); OpenCV and ROS put
them at integers, so use `from_opencv` for their K. The camera frame is the
optical frame: x right, y down, z forward. With distortion, every method that
takes pixels takes raw pixels (as a detector sees them) and undistorts first;
`project` distorts.

Parameters
----------
fx, fy : float
    Focal lengths in pixels, > 0.
cx, cy : float
    Principal point in rangefuse pixel coordinates.
width, height : float, optional
    Image size in pixels; needed by `hfov`, `vfov` and rangers that rescale boxes.
dist : array_like, optional
    Distortion coefficients in OpenCV's order: plumb_bob (k1, k2, p1, p2[, k3]),
    rational_polynomial (k1, k2, p1, p2, k3, k4, k5, k6), equidistant (k1..k4,
    as cv2.fisheye). None or all zeros: an ideal pinhole.
model : str
    'plumb_bob' (default), 'rational_polynomial' or 'equidistant' ('fisheye').
mount : rf.Mount, optional
    The camera body's pose in the base frame; observations are then reported
    in the base frame.
)doc";

void bind_pinhole_constructors(py::class_<Pinhole>& cls) {
  cls.def(py::init([](FloatArg fx, FloatArg fy, FloatArg cx, FloatArg cy, OptionalFloat width, OptionalFloat height,
                      OptionalArrayLike dist, StrArg model, OptionalMount mount) {
            return with_mount(unwrap(Pinhole::create(as_real(fx, "fx"), as_real(fy, "fy"), as_real(cx, "cx"),
                                                     as_real(cy, "cy"), as_optional_real(width, "width"),
                                                     as_optional_real(height, "height"), as_distortion(dist, model))),
                              mount);
          }),
          py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("width") = py::none(),
          py::arg("height") = py::none(), py::arg("dist") = py::none(), py::arg("model") = "plumb_bob",
          py::arg("mount") = py::none())
      .def_static(
          "from_fov",
          [](FloatArg width, FloatArg height, FloatArg hfov_deg, OptionalFloat vfov_deg, OptionalMount mount) {
            return with_mount(unwrap(Pinhole::from_fov(
                                  as_real(width, "width"), as_real(height, "height"),
                                  deg_to_rad(hinted_fov_deg(as_real(hfov_deg, "hfov_deg"), "hfov_deg")),
                                  deg_to_rad(hinted_fov_deg(as_optional_real(vfov_deg, "vfov_deg"), "vfov_deg")))),
                              mount);
          },
          py::arg("width"), py::arg("height"), py::arg("hfov_deg"), py::arg("vfov_deg") = py::none(), py::kw_only(),
          py::arg("mount") = py::none(),
          R"doc(A centred ideal pinhole camera with the given field of view.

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
mount : rf.Mount, optional
    The camera body's pose in the base frame.
)doc")
      .def_static(
          "from_matrix",
          [](ArrayLike k, OptionalFloat width, OptionalFloat height, OptionalArrayLike dist, StrArg model,
             OptionalMount mount) {
            return pinhole_from(as_matrix(k), width, height, false, as_distortion(dist, model), mount);
          },
          py::arg("K"), py::arg("width") = py::none(), py::arg("height") = py::none(), py::arg("dist") = py::none(),
          py::arg("model") = "plumb_bob", py::arg("mount") = py::none(),
          R"doc(From a 3x3 K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] already in rangefuse coordinates.

Parameters
----------
K : array_like, shape (3, 3)
    Intrinsic matrix with zero skew.
width, height : float, optional
    Image size in pixels.
dist, model, mount
    As for the constructor.
)doc")
      .def_static(
          "from_camera_info",
          [](Message msg, bool rectified) -> PinholeResult {
            // Reading ROS messages is the Python package's job (rangefuse.ros); this binds it as the class's own.
            return py::module_::import("rangefuse.ros").attr("camera_from_camera_info")(msg, rectified);
          },
          py::arg("msg"), py::arg("rectified") = false,
          R"doc(From sensor_msgs/CameraInfo (a message or a dict), as ROS image_geometry's PinholeCameraModel reads it.

See rangefuse.ros.camera_from_camera_info: K, D, distortion_model, R, P,
binning and roi; rectified=True gives the camera of the rectified image (P).
)doc")
      .def_static(
          "from_opencv",
          [](ArrayLike k, OptionalFloat width, OptionalFloat height, OptionalArrayLike dist, StrArg model,
             OptionalMount mount) {
            return pinhole_from(as_matrix(k), width, height, true, as_distortion(dist, model), mount);
          },
          py::arg("K"), py::arg("width") = py::none(), py::arg("height") = py::none(), py::arg("dist") = py::none(),
          py::arg("model") = "plumb_bob", py::arg("mount") = py::none(),
          R"doc(From an OpenCV / ROS K and distortion, whose pixel centres sit at integers: cx and cy gain 0.5.

The result matches cv2.projectPoints / cv2.undistortPoints(P=K) (and
cv2.fisheye for model='equidistant') with every pixel 0.5 larger.

Parameters
----------
K : array_like, shape (3, 3)
    OpenCV camera matrix (sensor_msgs/CameraInfo ``K`` reshaped to 3x3).
width, height : float, optional
    Image size in pixels.
dist : array_like, optional
    cv2.calibrateCamera's distortion coefficients (or CameraInfo ``D``).
model : str
    'plumb_bob', 'rational_polynomial' or 'equidistant' ('fisheye').
mount : rf.Mount, optional
    The camera body's pose in the base frame.
)doc");
}

FloatOrArray pinhole_bearings(const Pinhole& c, ArrayLike u, OptionalArrayLike v) {
  if (v.is_none()) return bearings(c, u);
  return map_values<2>({u, v}, {"u", "v"}, [&c](const std::array<double, 2>& in) { return c.bearing(in[0], in[1]); });
}

FloatOrArray pinhole_elevations(const Pinhole& c, ArrayLike v, OptionalArrayLike u) {
  if (u.is_none()) return elevations(c, v);
  return map_values<2>({v, u}, {"v", "u"}, [&c](const std::array<double, 2>& in) { return c.elevation(in[0], in[1]); });
}

// Pixels (..., 2) through `f` (undistort or distort), the same shape out.
template <class F>
py::array_t<double> map_pixels(py::handle uv_obj, F&& f) {
  const Rows uv(uv_obj, "uv", 2, "[u, v] in pixels");
  auto out = uv.make_output<double>(2);
  double* o = out.mutable_data();
  ReleaseGil release;
  for (py::ssize_t i = 0; i < uv.size(); ++i) {
    const Point2<double> p = f(uv.at(i, 0), uv.at(i, 1));
    o[2 * i] = p.x, o[2 * i + 1] = p.y;
  }
  return out;
}

// Raw pixels (N, 2) to ideal ones, undistorted together (PinholeCamera::undistort_pixels).
py::array_t<double> undistort_pixels(const Pinhole& c, ArrayLike uv_obj) {
  const Rows uv(uv_obj, "uv", 2, "[u, v] in pixels");
  auto out = uv.make_output<double>(2);
  std::vector<Point2<double>> raw(static_cast<std::size_t>(uv.size())), ideal(raw.size());
  for (py::ssize_t i = 0; i < uv.size(); ++i) raw[static_cast<std::size_t>(i)] = {uv.at(i, 0), uv.at(i, 1)};
  {
    ReleaseGil release;
    c.undistort_pixels(raw.data(), ideal.data(), raw.size());
  }
  double* o = out.mutable_data();
  for (std::size_t i = 0; i < ideal.size(); ++i) o[2 * i] = ideal[i].x, o[2 * i + 1] = ideal[i].y;
  return out;
}

Float64Array rays(const Pinhole& c, ArrayLike u, ArrayLike v, bool normalize) {
  return map_elementwise<double, 2, 3, true>({u, v}, {"u", "v"}, [&c, normalize](const std::array<double, 2>& in) {
    const Point3<double> r = normalize ? c.unit_ray(in[0], in[1]) : c.ray(in[0], in[1]);
    return std::array<double, 3>{r.x, r.y, r.z};
  });
}

Float64Array deprojections(const Pinhole& c, ArrayLike u, ArrayLike v, ArrayLike depth) {
  return map_elementwise<double, 3, 3, true>({u, v, depth}, {"u", "v", "depth"}, [&c](const std::array<double, 3>& in) {
    const Point3<double> p = c.deproject(in[0], in[1], in[2]);
    return std::array<double, 3>{p.x, p.y, p.z};
  });
}

py::array_t<double> projections(const Pinhole& c, ArrayLike points_obj) {
  const Rows points(points_obj, "points", 3, "[x, y, z] in the camera frame");
  auto out = points.make_output<double>(2);
  double* o = out.mutable_data();
  ReleaseGil release;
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
          "width", [](const Pinhole& c) -> OptionalFloatResult { return none_if_nan(c.width); },
          "Image width (px) or None.")
      .def_property_readonly(
          "height", [](const Pinhole& c) -> OptionalFloatResult { return none_if_nan(c.height); },
          "Image height (px) or None.")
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
      .def_property_readonly(
          "dist", [](const Pinhole& c) { return coefficients(c.distortion); },
          "The distortion coefficients in OpenCV's order (empty for an ideal pinhole).")
      .def_property_readonly(
          "model", [](const Pinhole& c) { return model_name(c.distortion.model); },
          "The distortion model: 'plumb_bob', 'rational_polynomial' or 'equidistant'.")
      .def_property_readonly(
          "has_distortion", [](const Pinhole& c) { return !c.distortion.is_identity(); },
          "False for an ideal pinhole (no or all-zero coefficients).")
      .def("bearing", &pinhole_bearings, py::arg("u"), py::arg("v") = py::none(),
           R"doc(Bearing atan(X/Z) in radians, positive right, of raw pixel(s) (u, v).

Without distortion it is atan((u - cx) / fx) for any v; with it the pixel is
undistorted first, so the row matters: v defaults to the principal row cy.
NaN outside the lens model's valid field.
)doc")
      .def("elevation", &pinhole_elevations, py::arg("v"), py::arg("u") = py::none(),
           R"doc(Elevation atan(Y/Z) in radians, positive down, of raw pixel(s) (u, v); u defaults to cx.)doc")
      .def("box_bearing", &box_bearings<Pinhole>, py::arg("boxes"),
           "Bearing in radians of each raw xyxy box's centre (of the undistorted box); shape (N,) for (N, 4) boxes.")
      .def(
          "undistort_points", [](const Pinhole& c, ArrayLike uv) { return undistort_pixels(c, uv); }, py::arg("uv"),
          R"doc(Raw pixels (N, 2) to ideal (undistorted) pixels of the same K.

Matches cv2.undistortPoints(..., P=K) (cv2.fisheye.undistortPoints) iterated
to convergence, in rangefuse coordinates. NaN where the pixel lies beyond the
model's valid field (where the lens map folds over) or the iteration fails.
)doc")
      .def(
          "distort_points",
          [](const Pinhole& c, ArrayLike uv) {
            return map_pixels(uv, [&c](double u, double v) { return c.distort_pixel(u, v); });
          },
          py::arg("uv"),
          "Ideal pixels (N, 2) to the raw pixels the lens images them at; the inverse of undistort_points.")
      .def(
          "undistort_boxes",
          [](const Pinhole& c, ArrayLike boxes) {
            return map_boxes_to_boxes(as_boxes(boxes, "boxes"),
                                      [&c](const Box<double>& b) { return c.undistort_box(b); });
          },
          py::arg("boxes"),
          R"doc(Raw xyxy boxes (N, 4) to ideal-pixel boxes: the axis-aligned hull of each box's undistorted edge points.

Corners and 9 points per side are undistorted; NaN rows where any of them is
outside the valid field. Triangle similarity uses this box's height.
)doc")
      .def(
          "foot_points",
          [](const Pinhole& c, ArrayLike boxes) {
            const Rows rows = as_boxes(boxes, "boxes");
            auto out = rows.make_output<double>(2);
            double* o = out.mutable_data();
            for (py::ssize_t i = 0; i < rows.size(); ++i) {
              const Point2<double> p = c.foot_point(rows.box(i));
              o[2 * i] = p.x, o[2 * i + 1] = p.y;
            }
            return out;
          },
          py::arg("boxes"), "Each raw box's bottom-centre pixel ((x1 + x2)/2, y2), undistorted on its own: (N, 2).")
      .def("ray", &rays, py::arg("u"), py::arg("v"), py::arg("normalize") = true,
           R"doc(Rays through pixels (u, v), shape (..., 3) in the camera frame.

With normalize=True (default) the rays have unit length, as ROS Python's
image_geometry returns them; with normalize=False they have z = 1, as ROS C++'s
projectPixelTo3dRay does.
)doc")
      .def("project", &projections, py::arg("points"),
           R"doc(Project camera-frame points, shape (N, 3), to raw pixels (N, 2) through the lens.

Matches cv2.projectPoints (cv2.fisheye.projectPoints) plus 0.5. NaN where
z <= 0 or the point is outside the lens model's valid field.
)doc")
      .def("deproject", &deprojections, py::arg("u"), py::arg("v"), py::arg("depth"),
           R"doc(Camera-frame points (..., 3) at z-depth `depth` (not range) through pixels (u, v).

NaN where depth is not finite and > 0.
)doc")
      .def("__repr__",
           [](const Pinhole& c) {
             std::string text = py::str("PinholeCamera(fx={!r}, fy={!r}, cx={!r}, cy={!r}, width={!r}, height={!r}")
                                    .format(c.fx, c.fy, c.cx, c.cy, none_if_nan(c.width), none_if_nan(c.height));
             if (c.distortion.count > 0) {
               text += py::str(", dist={!r}, model={!r}")
                           .format(coefficients(c.distortion).attr("tolist")(), model_name(c.distortion.model))
                           .cast<std::string>();
             }
             if (!c.mount.is_identity()) text += ", mount=" + std::string(py::str(py::repr(py::cast(c.mount))));
             return text + ")";
           })
      .def(py::pickle(
          [](const Pinhole& c) {
            return py::make_tuple(c.fx, c.fy, c.cx, c.cy, c.width, c.height, coefficients(c.distortion),
                                  model_name(c.distortion.model), c.mount);
          },
          [](const py::tuple& t) {
            const py::object dist = py::len(t[6]) ? py::object(t[6]) : py::object(py::none());
            return with_mount(unwrap(Pinhole::create(t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(),
                                                     t[3].cast<double>(), t[4].cast<double>(), t[5].cast<double>(),
                                                     as_distortion(dist, t[7]))),
                              py::object(t[8]));
          }));
  bind_mount_methods(cls);
}

}  // namespace

void bind_camera(py::module_& m) {
  bind_fov_camera(m);
  py::class_<Pinhole> pinhole(m, "PinholeCamera", pinhole_doc);
  bind_pinhole_constructors(pinhole);
  bind_pinhole_methods(pinhole);
}

}  // namespace rangefuse::bindings
