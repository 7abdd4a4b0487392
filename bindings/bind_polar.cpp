// Polar coordinates and the ground frame (polar.hpp).
#include "common.hpp"
#include "rangefuse/polar.hpp"

namespace rangefuse::bindings {

void bind_polar(py::module_& m) {
  m.def(
      "polar_to_cartesian",
      [](ArrayLike r, ArrayLike angle) -> FloatsOrArrays2 {
        return map_elementwise<double, 2, 2, false>({r, angle}, {"r", "angle"}, [](const std::array<double, 2>& a) {
          const Point2<double> p = polar_to_cartesian(a[0], a[1]);
          return std::array<double, 2>{p.x, p.y};
        });
      },
      py::arg("r"), py::arg("angle"),
      R"doc(x = r cos(angle), y = r sin(angle) (Trajectories paper, eqs. 5-6).

Parameters
----------
r : float or array_like
    Range (any unit).
angle : float or array_like
    Angle in radians, counter-clockwise from the x axis.

Returns
-------
(x, y) : tuple of float or ndarray, broadcast together
)doc");
  m.def(
      "cartesian_to_polar",
      [](ArrayLike x, ArrayLike y) -> FloatsOrArrays2 {
        return map_elementwise<double, 2, 2, false>({x, y}, {"x", "y"}, [](const std::array<double, 2>& a) {
          const Polar<double> p = cartesian_to_polar(a[0], a[1]);
          return std::array<double, 2>{p.range, p.angle};
        });
      },
      py::arg("x"), py::arg("y"),
      R"doc(r = hypot(x, y), angle = atan2(y, x) in (-pi, pi].

Returns
-------
(r, angle) : tuple of float or ndarray, broadcast together
)doc");
  m.def(
      "bev_from_camera",
      [](ArrayLike range, ArrayLike bearing) -> FloatsOrArrays2 {
        return map_elementwise<double, 2, 2, false>({range, bearing}, {"range", "bearing"},
                                                    [](const std::array<double, 2>& a) {
                                                      const Point2<double> p = bev_from_camera(a[0], a[1]);
                                                      return std::array<double, 2>{p.x, p.y};
                                                    });
      },
      py::arg("range"), py::arg("bearing"),
      R"doc(Ground-frame (REP-103) position of an object seen by the camera.

x = range * cos(bearing) (forward), y = -range * sin(bearing) (left), for a
camera bearing that is positive to the right.

Parameters
----------
range : float or array_like
    Distance along the ray (any unit). For a z-depth Z, range = Z / cos(bearing).
bearing : float or array_like
    Camera bearing in radians, positive right.

Returns
-------
(x, y) : tuple of float or ndarray, broadcast together
)doc");
}

}  // namespace rangefuse::bindings
