// Polynomial fits, degree selection, linear models, scale-and-shift alignment
// and trajectory smoothing (fit.hpp, trajectory.hpp).
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "common.hpp"
#include "rangefuse/fit.hpp"
#include "rangefuse/mount_fit.hpp"
#include "rangefuse/trajectory.hpp"

namespace rangefuse::bindings {
namespace {

using Poly = Polynomial<double>;
using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1>;

void require_same_length(const py::array& a, const char* a_name, const py::array& b, const char* b_name) {
  if (a.size() != b.size()) {
    throw py::value_error(std::string(a_name) + " and " + b_name + " must have the same length, got " +
                          std::to_string(a.size()) + " and " + std::to_string(b.size()));
  }
}

py::array_t<double> to_numpy(const Vector& v) {
  py::array_t<double> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

Vector to_vector(const py::array_t<double>& a) {
  return Eigen::Map<const Vector>(a.data(), static_cast<Eigen::Index>(a.size()));
}

DegreeMethod parse_method(const std::string& method) {
  if (method == "cv") return DegreeMethod::cv;
  if (method == "aic") return DegreeMethod::aic;
  if (method == "bic") return DegreeMethod::bic;
  throw py::value_error("method must be 'cv', 'aic' or 'bic', got '" + method + "'");
}

int as_degree(py::handle degree) {
  if (py::isinstance<py::bool_>(degree) || !py::isinstance<py::int_>(degree)) {
    throw py::type_error("degree must be an int, got " + describe(degree));
  }
  return degree.cast<int>();
}

Poly fit_polynomial_py(ArrayLike x_obj, ArrayLike y_obj, IntArg degree, OptionalArrayLike weights) {
  const auto x = as_series(x_obj, "x"), y = as_series(y_obj, "y");
  require_same_length(x, "x", y, "y");
  py::array_t<double> w;
  if (!weights.is_none()) {
    w = as_series(weights, "weights");
    require_same_length(x, "x", w, "weights");
  }
  const int d = as_degree(degree);
  Poly p;
  Status status;
  {
    ReleaseGil release;
    status = fit_polynomial<double>(x.data(), y.data(), weights.is_none() ? nullptr : w.data(),
                                    static_cast<std::size_t>(x.size()), d, &p);
  }
  raise_if_failed(status);
  return p;
}

int select_degree_py(ArrayLike x_obj, ArrayLike y_obj, IntArg max_degree, const std::string& method, int folds) {
  const auto x = as_series(x_obj, "x"), y = as_series(y_obj, "y");
  require_same_length(x, "x", y, "y");
  if (folds < 2) throw py::value_error("folds must be >= 2");
  const DegreeMethod m = parse_method(method);
  const int max_d = as_degree(max_degree);
  int best = -1;
  Status status;
  {
    ReleaseGil release;
    status = select_degree<double>(x.data(), y.data(), static_cast<std::size_t>(x.size()), max_d, m, folds, &best);
  }
  raise_if_failed(status);
  return best;
}

void bind_polynomial(py::module_& m) {
  py::class_<Poly>(m, "Polynomial", R"doc(A polynomial, fitted by `fit_polynomial` or built from coefficients.

Evaluation works in the scaled variable u = (x - mid) * 2 / (hi - lo) of the
fit's `domain` (numpy's Polynomial.fit convention), which keeps high degrees on
large x (timestamps) exact.

Parameters
----------
coef : array_like
    Ascending coefficients in powers of x: coef[0] + coef[1] x + ...
)doc")
      .def(py::init([](ArrayLike coef) { return Poly::from_coef(to_vector(as_series(coef, "coef"))); }),
           py::arg("coef"))
      .def(
          "__call__",
          [](const Poly& p, ArrayLike x) -> FloatOrArray {
            return map_values<1>({x}, {"x"}, [&p](const std::array<double, 1>& a) { return p(a[0]); });
          },
          py::arg("x"), "Evaluate at x (scalar or array, broadcast).")
      .def_property_readonly(
          "coef", [](const Poly& p) { return to_numpy(p.coef()); },
          "Ascending coefficients in powers of the original x (ill-conditioned far from 0).")
      .def_property_readonly(
          "window_coef", [](const Poly& p) { return to_numpy(p.window_coef); },
          "Ascending coefficients in the scaled variable u of `domain` (numpy's .coef).")
      .def_property_readonly("degree", &Poly::degree)
      .def_property_readonly(
          "domain", [](const Poly& p) { return py::make_tuple(p.lo, p.hi); },
          "(lo, hi): the x interval mapped onto u in [-1, 1].")
      .def_readonly("rmse", &Poly::rmse, "Root mean squared residual of the fit (unweighted); NaN if not fitted.")
      .def_readonly("r2", &Poly::r2, "Coefficient of determination of the fit; NaN if not fitted.")
      .def_readonly("count", &Poly::count, "Number of points the fit used.")
      .def("derivative", &Poly::derivative, "d/dx of the polynomial, e.g. velocity along a track.")
      .def("__repr__",
           [](const Poly& p) {
             return std::string(py::str("Polynomial(degree={}, domain=({!r}, {!r}), rmse={!r}, r2={!r})")
                                    .format(p.degree(), p.lo, p.hi, p.rmse, p.r2));
           })
      .def(py::pickle(
          [](const Poly& p) { return py::make_tuple(to_numpy(p.window_coef), p.lo, p.hi, p.rmse, p.r2, p.count); },
          [](const py::tuple& t) {
            Poly p;
            p.window_coef = to_vector(as_series(t[0], "coef"));
            p.lo = t[1].cast<double>(), p.hi = t[2].cast<double>();
            p.rmse = t[3].cast<double>(), p.r2 = t[4].cast<double>(), p.count = t[5].cast<std::size_t>();
            return p;
          }));
}

void bind_polynomial_fits(py::module_& m) {
  m.def("fit_polynomial", &fit_polynomial_py, py::arg("x"), py::arg("y"), py::arg("degree"),
        py::arg("weights") = py::none(),
        R"doc(Least-squares polynomial of `degree` through (x, y), domain-scaled and solved by QR.

Parameters
----------
x, y : array_like, shape (N,)
    Points; pairs with a NaN are skipped.
degree : int
    >= 0 and smaller than the number of distinct finite x.
weights : array_like, shape (N,), optional
    Non-negative weights on the unsquared residuals, as numpy's `w` (1/sigma).

Returns
-------
Polynomial
    With `rmse`, `r2` and `count` of the fit.
)doc");
  m.def("select_degree", &select_degree_py, py::arg("x"), py::arg("y"), py::arg("max_degree") = 10,
        py::arg("method") = "cv", py::arg("folds") = 5,
        R"doc(The polynomial degree in [0, max_degree] that best explains (x, y).

method 'cv' minimises the k-fold cross-validated MSE (fold of the j-th point is
j % folds, deterministic) with the one-standard-error rule. 'aic' and 'bic'
minimise, over k = d + 1 coefficients and n points,
AICc = n ln(RSS/n) + 2k + 2k(k+1)/(n-k-1) (Hurvich and Tsai, 1989) and
BIC = n ln(RSS/n) + k ln(n) + 2k(k+1)/(n-k-1) (with the same small-sample term),
among the degrees that leave n - k - 1 >= 1: the interpolating polynomial is
never a candidate, and 'aic'/'bic' need at least 3 points. Ties go to the lower
degree; degrees the points cannot support are skipped.
)doc");
}

using Linear = LinearModel<double>;

void bind_linear(py::module_& m) {
  py::class_<Linear>(m, "LinearModel", R"doc(y = intercept + X @ coef (Monodepth thesis eq. 3.11).

Parameters
----------
coef : array_like, shape (P,)
intercept : float
)doc")
      .def(py::init([](ArrayLike coef, FloatArg intercept) {
             Linear model;
             model.coef = to_vector(as_series(coef, "coef"));
             model.intercept = as_real(intercept, "intercept");
             return model;
           }),
           py::arg("coef"), py::arg("intercept"))
      .def_property_readonly("coef", [](const Linear& l) { return to_numpy(l.coef); })
      .def_readonly("intercept", &Linear::intercept)
      .def(
          "__call__",
          [](const Linear& l, ArrayLike X_obj) -> FloatOrArray {
            const Rows X(X_obj, "X", l.coef.size(), "of features");
            auto out = X.make_output<double>(0);
            double* o = out.mutable_data();
            for (py::ssize_t i = 0; i < X.size(); ++i) {
              double v = l.intercept;
              for (Eigen::Index j = 0; j < l.coef.size(); ++j) v += l.coef(j) * X.at(i, j);
              o[i] = v;
            }
            if (X.single()) return py::object(py::float_(o[0]));
            return py::object(out);
          },
          py::arg("X"), "Predictions for X of shape (N, P) or (P,).")
      .def("__repr__", [](const Linear& l) {
        return std::string(py::str("LinearModel(coef={!r}, intercept={!r})").format(to_numpy(l.coef), l.intercept));
      });
  m.def(
      "fit_linear",
      [](ArrayLike X_obj, ArrayLike y_obj) {
        const py::array X = as_float64_array(X_obj, "X");
        if (X.ndim() != 2) throw py::value_error("X must have shape (N, P), got " + shape_text(X));
        const auto Xc = py::array_t < double, py::array::c_style | py::array::forcecast > ::ensure(X);
        const auto y = as_series(y_obj, "y");
        if (y.size() != X.shape(0)) throw py::value_error("y must have one value per row of X");
        Linear model;
        raise_if_failed(fit_linear<double>(Xc.data(), y.data(), static_cast<std::size_t>(X.shape(0)),
                                           static_cast<std::size_t>(X.shape(1)), &model));
        return model;
      },
      py::arg("X"), py::arg("y"),
      R"doc(Least-squares linear model with intercept (Monodepth thesis eq. 3.11: median RGB to distance).

Rows with a NaN are skipped; more rows than features are needed.
)doc");
}

Floats2 fit_scale_shift_py(ArrayLike rel_obj, ArrayLike metric_obj, OptionalArrayLike mask_obj,
                           const std::string& space, bool robust) {
  const auto [r, g] = as_same_shape(rel_obj, "relative", metric_obj, "metric");
  const py::array rel = as_float64_array(rel_obj, "relative");
  using FlatMask = py::array_t<bool, py::array::c_style | py::array::forcecast>;
  FlatMask mask;
  if (!mask_obj.is_none()) {
    const py::array m = py::array::ensure(mask_obj);
    if (!m || m.dtype().kind() != 'b' || !m.attr("shape").equal(rel.attr("shape"))) {
      throw py::value_error("mask must be a boolean array of the same shape as relative");
    }
    mask = FlatMask::ensure(m.attr("reshape")(-1));
  }
  if (space != "inverse" && space != "depth")
    throw py::value_error("space must be 'inverse' or 'depth', got '" + space + "'");
  double s = 0, t = 0;
  Status status;
  {
    ReleaseGil release;
    status = fit_scale_shift<double>(r.data(), g.data(), mask_obj.is_none() ? nullptr : mask.data(),
                                     static_cast<std::size_t>(r.size()),
                                     space == "inverse" ? DepthSpace::inverse : DepthSpace::depth, robust, &s, &t);
  }
  if (status == Status::too_few_points) {
    throw py::value_error(
        "fit_scale_shift needs at least 2 points where relative and metric are finite, metric > 0 "
        "and mask is set");
  }
  if (status == Status::degenerate_fit) throw py::value_error("relative is constant over the usable points");
  return py::make_tuple(s, t);
}

// Each box's raw foot pixel ((x1 + x2) / 2, y2) and its surveyed ground point, one row each.
struct SurveyPoints {
  std::vector<Point2<double>> foot, ground;

  // Inverted boxes (x2 < x1 or y2 < y1) are refused: their foot row is a head's.
  SurveyPoints(py::handle boxes_obj, py::handle ground_obj, const char* name, const char* layout) {
    const Rows boxes = as_boxes(boxes_obj, "boxes");
    for (py::ssize_t i = 0; i < boxes.size(); ++i) {
      const Box<double> b = boxes.box(i);
      if (b.x2 < b.x1 || b.y2 < b.y1) {
        throw py::value_error("boxes[" + std::to_string(i) + "] is inverted (x2 < x1 or y2 < y1): boxes are " +
                              "[x1, y1, x2, y2] with y2 the bottom row, the foot; cv2's (x, y, w, h) needs " +
                              "rf.Detections.from_xywh");
      }
    }
    const Rows points(ground_obj, name, 2, layout);
    if (points.size() != boxes.size()) {
      throw py::value_error(std::string("boxes and ") + name + " must have one row each per object, got " +
                            std::to_string(boxes.size()) + " and " + std::to_string(points.size()));
    }
    for (py::ssize_t i = 0; i < boxes.size(); ++i) {
      const Box<double> b = boxes.box(i);
      foot.push_back({b.center_x(), b.y2});
      ground.push_back({points.at(i, 0), points.at(i, 1)});
    }
  }
};

Namespace fit_mount_py(ArrayLike boxes_obj, ArrayLike ground_obj, const PinholeCamera<double>& camera,
                       OptionalMount start_obj) {
  const Mount<double> start =
      start_obj.is_none() ? camera.mount : cast_arg<Mount<double>>(start_obj, "start", "an rf.Mount or None");
  const SurveyPoints points(boxes_obj, ground_obj, "ground_xy", "[x, y] in the base frame");
  const std::vector<Point2<double>>&foot = points.foot, &xy = points.ground;
  MountFit<double> fit;
  Status status;
  {
    ReleaseGil release;
    status = fit_mount(camera, foot.data(), xy.data(), foot.size(), start, &fit);
  }
  if (status == Status::too_few_points) {
    throw py::value_error("fit_mount needs at least 3 boxes with finite ground points");
  }
  if (status == Status::degenerate_fit) {
    throw py::value_error(
        "fit_mount: the ground points lie on one line (or no start reaches them); survey points "
        "spread across the ground, not along one line");
  }
  raise_if_failed(status);
  py::dict result;
  result["mount"] = fit.mount;
  result["rms"] = fit.rms;
  result["count"] = fit.count;
  return py::module_::import("types").attr("SimpleNamespace")(**result);
}

Namespace fit_camera_py(ArrayLike boxes_obj, ArrayLike world_obj, double width, double height, OptionalFloat focal_obj,
                        OptionalArrayLike dist, StrArg model, bool robust) {
  const SurveyPoints points(boxes_obj, world_obj, "world_xy", "[x, y] of surveyed ground points");
  const std::vector<Point2<double>>&foot = points.foot, &xy = points.ground;
  if (!(width > 0 && height > 0 && std::isfinite(width) && std::isfinite(height))) {
    throw py::value_error("width and height must be the image size in pixels, > 0");
  }
  const double focal = focal_obj.is_none() ? nan_v<double> : cast_arg<double>(focal_obj, "focal", "pixels, or None");
  if (!focal_obj.is_none() && !(focal > 0 && std::isfinite(focal))) {
    throw py::value_error("focal must be the focal length in pixels (> 0), or None to fit it");
  }
  const Distortion<double> distortion = as_distortion(dist, model);
  CameraFit<double> fit;
  Status status;
  {
    ReleaseGil release;
    status = fit_camera(foot.data(), xy.data(), foot.size(), width, height, focal, distortion, robust, &fit);
  }
  if (status == Status::too_few_points) {
    throw py::value_error("fit_camera needs at least 6 boxes with finite survey points, got " +
                          std::to_string(fit.count));
  }
  if (status == Status::degenerate_fit) {
    throw py::value_error(
        "fit_camera: the survey points lie on one line (or no start reaches them); survey points spread across "
        "the ground, not along one line");
  }
  raise_if_failed(status);
  py::array_t<double> cov({py::ssize_t{7}, py::ssize_t{7}});
  std::copy(fit.cov, fit.cov + 49, cov.mutable_data());
  py::dict result;
  result["camera"] = fit.camera;
  result["rms"] = fit.rms;
  result["count"] = fit.count;
  result["cov"] = cov;
  result["parameters"] = py::make_tuple("focal", "x", "y", "z", "roll", "pitch", "yaw");
  result["condition"] = fit.condition;
  result["trusted"] = camera_fit_trusted(fit, width, height);
  result["limits"] = py::dict(py::arg("rms_px") = camera_fit_max_rms_share<double> * std::max(width, height),
                              py::arg("focal_px") = py::make_tuple(camera_fit_min_focal_share<double> * width,
                                                                   camera_fit_max_focal_share<double> * width),
                              py::arg("condition") = camera_fit_max_condition<double>);
  return py::module_::import("types").attr("SimpleNamespace")(**result);
}

}  // namespace

void bind_fit(py::module_& m) {
  m.def("fit_camera", &fit_camera_py, py::arg("boxes"), py::arg("world_xy"), py::arg("width"), py::arg("height"),
        py::kw_only(), py::arg("focal") = py::none(), py::arg("dist") = py::none(), py::arg("model") = "plumb_bob",
        py::arg("robust") = true,
        R"doc(Calibrates a fixed camera from boxes of objects standing at surveyed ground points.

Fits the focal length (square pixels, principal point at the image centre;
unless `focal` is given) and the camera's pose x, y, z, roll, pitch, yaw in the
survey's frame (ground z = 0), so that each survey point projects onto its
box's raw foot pixel ((x1 + x2)/2, y2). The start comes from the ground-to-image
homography (Zhang's planar constraints give the focal length), then
Levenberg-Marquardt refines all parameters, with Huber weights when `robust`
(a few wrong survey points do not pull the fit). The lens distortion `dist`
(OpenCV coefficients of `model`) is held fixed.

Parameters
----------
boxes : (N, 4) boxes [x1, y1, x2, y2], N >= 6
world_xy : (N, 2) survey ground points [x, y] (the survey's own frame and units)
width, height : image size in pixels

Returns
-------
SimpleNamespace with ``camera`` (a PinholeCamera whose Mount is in the survey's
frame: GroundPlane then gives survey coordinates), ``rms`` (residual, pixels
per coordinate), ``count`` (points used), ``cov`` (7x7 covariance of
``parameters`` = (focal, x, y, z, roll, pitch, yaw); focal's row and column are
zero when it was given), ``condition`` (of J^T J scaled to unit diagonal: how
nearly the parameters trade off), ``trusted`` and its ``limits``: False, with
a RuntimeWarning, when the rms exceeds 2 % of the image's larger side, the
focal length lies outside 0.05-10 times the width, or the condition exceeds
1e12 (the boxes are not of these points, or the survey cannot pin the camera).

Raises ValueError for fewer than 6 usable points, points on one line, or an
inverted box.)doc");
  m.def("fit_mount", &fit_mount_py, py::arg("boxes"), py::arg("ground_xy"), py::arg("camera"),
        py::arg("start") = py::none(),
        R"doc(Least-squares camera mount from boxes of objects at surveyed ground points.

Fits the height z and roll, pitch, yaw (x and y stay the start's) so that each
ground point (x, y, 0) of the base frame projects, through the mount and the
lens, onto its box's raw foot pixel ((x1 + x2)/2, y2): the geometric
counterpart of InversePixelProjection.fit. Levenberg-Marquardt from several
starts.

Parameters
----------
boxes : array_like, shape (N, 4)
    Raw xyxy boxes, N >= 3.
ground_xy : array_like, shape (N, 2)
    Where each object stands, in the base frame; not all on one line.
camera : PinholeCamera
    Intrinsics and distortion (its mount is the default start).
start : Mount, optional
    Start and fixed x, y; default the camera's mount.

Returns
-------
types.SimpleNamespace
    ``mount`` (rf.Mount), ``rms`` (pixels) and ``count`` (points used).
)doc");
  bind_polynomial(m);
  bind_polynomial_fits(m);
  bind_linear(m);
  m.def("fit_scale_shift", &fit_scale_shift_py, py::arg("relative"), py::arg("metric"), py::arg("mask") = py::none(),
        py::arg("space") = "inverse", py::arg("robust") = false,
        R"doc(Align a relative depth map (MiDaS, Depth Anything) to metric points: (scale, shift).

In space='inverse', 1/metric ~ scale * relative + shift (relative is an inverse
depth, as those networks output); in space='depth', metric ~ scale * relative +
shift. Least squares over the points where both are finite, metric > 0 and mask
is set (e.g. LIDAR returns projected into the image, NaN elsewhere).

Parameters
----------
relative, metric : array_like, same shape
mask : array of bool, optional
space : {'inverse', 'depth'}
robust : bool
    Huber IRLS (k = 1.345 robust sigmas) after the least-squares start, for
    anchors with outliers.
)doc");
}

}  // namespace rangefuse::bindings
