// Mount: a sensor's pose in the REP-103 base frame (frames.hpp).
#include "common.hpp"
#include "rangefuse/frames.hpp"

namespace rangefuse::bindings {
namespace {

using MountD = Mount<double>;

py::array_t<double> transform(const MountD& m, py::handle points_obj, bool to_base) {
  const Rows points(points_obj, "points", 3, "[x, y, z]");
  auto out = points.make_output<double>(3);
  double* o = out.mutable_data();
  py::gil_scoped_release release;
  for (py::ssize_t i = 0; i < points.size(); ++i) {
    const Point3<double> p{points.at(i, 0), points.at(i, 1), points.at(i, 2)};
    const Point3<double> q = to_base ? m.to_base(p) : m.from_base(p);
    o[3 * i] = q.x, o[3 * i + 1] = q.y, o[3 * i + 2] = q.z;
  }
  return out;
}

const char* const mount_doc = R"doc(A sensor's pose in the vehicle's base frame (ROS REP-103 base_link).

The base frame has x forward, y left, z up. (x, y, z) is the sensor's position
and (roll, pitch, yaw) its orientation as ROS's fixed-axis RPY in radians:
R = Rz(yaw) @ Ry(pitch) @ Rx(roll), and a point p in the sensor's frame sits at
R @ p + (x, y, z).

For a camera this is the pose of its body frame (ROS camera_link: x along the
optical axis, y to the image's left, z to the image's top). Positive pitch
tilts the optical axis down, positive yaw turns it left, positive roll turns
the image clockwise as the camera sees it. A camera 1.2 m up, looking 10 deg
down: Mount(z=1.2, pitch=math.radians(10)). For a 2D LIDAR it is the pose of
its scan frame.

Parameters
----------
x, y, z : float
    Position in the base frame (the caller's length unit).
roll, pitch, yaw : float
    Radians.
)doc";

}  // namespace

void bind_frames(py::module_& m) {
  py::class_<MountD>(m, "Mount", mount_doc)
      .def(py::init([](py::handle x, py::handle y, py::handle z, py::handle roll, py::handle pitch, py::handle yaw) {
             return unwrap(MountD::create(as_real(x, "x"), as_real(y, "y"), as_real(z, "z"), as_real(roll, "roll"),
                                          as_real(pitch, "pitch"), as_real(yaw, "yaw")));
           }),
           py::arg("x") = 0.0, py::arg("y") = 0.0, py::arg("z") = 0.0, py::arg("roll") = 0.0, py::arg("pitch") = 0.0,
           py::arg("yaw") = 0.0)
      .def_readonly("x", &MountD::x)
      .def_readonly("y", &MountD::y)
      .def_readonly("z", &MountD::z)
      .def_readonly("roll", &MountD::roll, "Radians.")
      .def_readonly("pitch", &MountD::pitch, "Radians; positive tilts a camera's optical axis down.")
      .def_readonly("yaw", &MountD::yaw, "Radians; positive turns left (counter-clockwise seen from above).")
      .def_property_readonly(
          "rotation",
          [](const MountD& mount) {
            py::array_t<double> r({3, 3});
            std::copy(mount.r, mount.r + 9, r.mutable_data());
            return r;
          },
          "R = Rz(yaw) @ Ry(pitch) @ Rx(roll), shape (3, 3): sensor-frame directions to base-frame ones.")
      .def_property_readonly("is_identity", &MountD::is_identity, "True for the default pose (the sensor's own frame).")
      .def(
          "to_base", [](const MountD& mount, py::handle points) { return transform(mount, points, true); },
          py::arg("points"), "Sensor-frame points (N, 3) in the base frame: R @ p + (x, y, z).")
      .def(
          "from_base", [](const MountD& mount, py::handle points) { return transform(mount, points, false); },
          py::arg("points"), "Base-frame points (N, 3) in the sensor's frame: R.T @ (p - (x, y, z)).")
      .def("__eq__",
           [](const MountD& a, const MountD& b) {
             return a.x == b.x && a.y == b.y && a.z == b.z && a.roll == b.roll && a.pitch == b.pitch && a.yaw == b.yaw;
           })
      .def("__repr__",
           [](const MountD& mount) {
             return std::string(py::str("Mount(x={!r}, y={!r}, z={!r}, roll={!r}, pitch={!r}, yaw={!r})")
                                    .format(mount.x, mount.y, mount.z, mount.roll, mount.pitch, mount.yaw));
           })
      .def(py::pickle(
          [](const MountD& mount) {
            return py::make_tuple(mount.x, mount.y, mount.z, mount.roll, mount.pitch, mount.yaw);
          },
          [](const py::tuple& t) {
            return unwrap(MountD::create(t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(),
                                         t[3].cast<double>(), t[4].cast<double>(), t[5].cast<double>()));
          }));
}

}  // namespace rangefuse::bindings
