// Trajectory smoothing (trajectory.hpp).
#include <pybind11/stl.h>

#include <string>

#include "common.hpp"
#include "rangefuse/trajectory.hpp"

namespace rangefuse::bindings {
namespace {

using Poly = Polynomial<double>;

struct Trajectory {
  py::array_t<double> t, raw, xy;
  std::string mode;
  std::vector<Poly> fits;
};

py::array_t<double> column(const py::array_t<double, py::array::c_style>& xy, int c) {
  py::array_t<double> out(xy.shape(0));
  for (py::ssize_t i = 0; i < xy.shape(0); ++i) out.mutable_data()[i] = xy.at(i, c);
  return out;
}

// Smoothed points: (x(t), y(t)) at every finite t, or (x, y(x)) at every finite x.
py::array_t<double> smoothed(const Trajectory& tr) {
  const auto n = tr.raw.shape(0);
  py::array_t<double> out({n, py::ssize_t{2}});
  double* o = out.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i) {
    if (tr.mode == "parametric") {
      const double t = tr.t.at(i);
      o[2 * i] = std::isfinite(t) ? tr.fits[0](t) : nan_v<double>;
      o[2 * i + 1] = std::isfinite(t) ? tr.fits[1](t) : nan_v<double>;
    } else {
      const double x = tr.raw.at(i, 0);
      o[2 * i] = x, o[2 * i + 1] = std::isfinite(x) ? tr.fits[0](x) : nan_v<double>;
    }
  }
  return out;
}

Trajectory smooth(ArrayLike t_obj, ArrayLike xy_obj, IntOrStr degree, const std::string& mode, int max_degree,
                  const std::string& method) {
  const Rows rows(xy_obj, "xy", 2, "[x, y]");
  py::array_t<double, py::array::c_style> xy({rows.size(), py::ssize_t{2}});
  for (py::ssize_t i = 0; i < rows.size(); ++i)
    xy.mutable_at(i, 0) = rows.at(i, 0), xy.mutable_at(i, 1) = rows.at(i, 1);
  py::array_t<double> t = as_series(t_obj, "t");
  if (t.size() != xy.shape(0)) throw py::value_error("t must have one time per row of xy");
  if (mode != "parametric" && mode != "y_of_x") throw py::value_error("mode must be 'parametric' or 'y_of_x'");
  int d = -1;
  if (py::isinstance<py::str>(degree)) {
    if (degree.cast<std::string>() != "auto") throw py::value_error("degree must be an int or 'auto'");
  } else if (py::isinstance<py::int_>(degree) && !py::isinstance<py::bool_>(degree)) {
    d = degree.cast<int>();
    if (d < 0) throw py::value_error("degree must be >= 0 or 'auto'");
  } else {
    throw py::type_error("degree must be an int or 'auto', got " + describe(degree));
  }
  DegreeMethod m = DegreeMethod::cv;
  if (method == "aic")
    m = DegreeMethod::aic;
  else if (method == "bic")
    m = DegreeMethod::bic;
  else if (method != "cv")
    throw py::value_error("method must be 'cv', 'aic' or 'bic'");
  const auto x = column(xy, 0), y = column(xy, 1);
  TrajectoryFit<double> fit;
  const TrajectoryMode tm = mode == "parametric" ? TrajectoryMode::parametric : TrajectoryMode::y_of_x;
  Status status;
  {
    ReleaseGil release;
    status = fit_trajectory<double>(t.data(), x.data(), y.data(), static_cast<std::size_t>(t.size()), d, tm, max_degree,
                                    m, &fit);
  }
  raise_if_failed(status);
  Trajectory tr{t, xy, {}, mode, {fit.first}};
  if (tm == TrajectoryMode::parametric) tr.fits.push_back(fit.second);
  tr.xy = smoothed(tr);
  return tr;
}

}  // namespace

void bind_trajectory(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory", "A smoothed trajectory; see `smooth_trajectory`.")
      .def_readonly("t", &Trajectory::t, "Sample times, shape (N,).")
      .def_readonly("raw", &Trajectory::raw, "Observed points, shape (N, 2); NaN rows are missed detections.")
      .def_readonly("xy", &Trajectory::xy, "Smoothed points, shape (N, 2); gaps in t are filled in parametric mode.")
      .def_readonly("mode", &Trajectory::mode)
      .def_property_readonly(
          "fits", [](const Trajectory& tr) -> PolynomialTuple { return py::tuple(py::cast(tr.fits)); },
          "(x(t), y(t)) in parametric mode, (y(x),) in y_of_x mode.")
      .def_property_readonly("degree",
                             [](const Trajectory& tr) -> IntTuple {
                               py::list out;
                               for (const Poly& p : tr.fits) out.append(p.degree());
                               return py::tuple(out);
                             })
      .def_property_readonly("rmse",
                             [](const Trajectory& tr) -> FloatTuple {
                               py::list out;
                               for (const Poly& p : tr.fits) out.append(p.rmse);
                               return py::tuple(out);
                             })
      .def_property_readonly("r2",
                             [](const Trajectory& tr) -> FloatTuple {
                               py::list out;
                               for (const Poly& p : tr.fits) out.append(p.r2);
                               return py::tuple(out);
                             })
      .def(
          "velocity",
          [](const Trajectory& tr) {
            if (tr.mode != "parametric") throw py::value_error("velocity needs mode='parametric' (x(t) and y(t))");
            const auto n = tr.t.size();
            py::array_t<double> out({n, py::ssize_t{2}});
            const Poly vx = tr.fits[0].derivative(), vy = tr.fits[1].derivative();
            for (py::ssize_t i = 0; i < n; ++i) {
              out.mutable_at(i, 0) = vx(tr.t.at(i)), out.mutable_at(i, 1) = vy(tr.t.at(i));
            }
            return out;
          },
          "(dx/dt, dy/dt) of the fitted track at each t, shape (N, 2).")
      .def("__repr__",
           [](const Trajectory& tr) {
             py::list degrees;
             for (const Poly& p : tr.fits) degrees.append(p.degree());
             return std::string(py::str("Trajectory({} samples, mode={!r}, degree={})")
                                    .format(tr.t.size(), tr.mode, py::tuple(degrees)));
           })
      .def(py::pickle(
          [](const Trajectory& tr) { return py::make_tuple(tr.t, tr.raw, tr.xy, tr.mode, py::cast(tr.fits)); },
          [](const py::tuple& state) {
            Trajectory tr{state[0].cast<py::array_t<double>>(), state[1].cast<py::array_t<double>>(),
                          state[2].cast<py::array_t<double>>(), state[3].cast<std::string>(),
                          state[4].cast<std::vector<Poly>>()};
            return tr;
          }));
  m.def("smooth_trajectory", &smooth, py::arg("t"), py::arg("xy"), py::arg("degree") = "auto",
        py::arg("mode") = "parametric", py::arg("max_degree") = 10, py::arg("method") = "cv",
        R"doc(Smooth a track by polynomial regression (Trajectories paper, section 6.3, Table 3).

Parameters
----------
t : array_like, shape (N,)
    Sample times (any unit; timestamps near 1.7e9 are fine).
xy : array_like, shape (N, 2)
    Ground positions; rows with a NaN (missed detections) are skipped.
degree : int or 'auto'
    'auto' picks each axis's degree with `select_degree(max_degree, method)`,
    with min(5, N) cross-validation folds, from 3 valid samples on. When that
    cannot choose (fewer points than the method needs), a track with two or
    more distinct times gets a line and a single sample a constant.
mode : {'parametric', 'y_of_x'}
    Fit x(t) and y(t), or y(x) as the paper does.

Returns
-------
Trajectory
    `xy` (smoothed), `fits`, `degree`, `rmse`, `r2`, and `velocity()`.
)doc");
}

}  // namespace rangefuse::bindings
