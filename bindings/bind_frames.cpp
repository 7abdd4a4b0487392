// Mount: a sensor's pose in the REP-103 base frame (frames.hpp).
#include <algorithm>

#include "common.hpp"
#include "rangefuse/frames.hpp"
#include "rangefuse/uncertainty.hpp"

namespace rangefuse::bindings {
namespace {

using MountD = Mount<double>;

py::array_t<double> transform(const MountD& m, py::handle points_obj, bool to_base) {
  const Rows points(points_obj, "points", 3, "[x, y, z]");
  auto out = points.make_output<double>(3);
  double* o = out.mutable_data();
  ReleaseGil release;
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

using PoseD = Pose2D<double>;

PoseD pose_from(FloatArg x, FloatArg y, FloatArg yaw, OptionalArrayLike cov_obj) {
  const double values[3] = {as_real(x, "x"), as_real(y, "y"), as_real(yaw, "yaw")};
  if (cov_obj.is_none()) return unwrap(PoseD::create(values[0], values[1], values[2]));
  const Rows cov(cov_obj, "cov", 3, "of the 3x3 covariance of (x, y, yaw)");
  if (cov.single() || cov.size() != 3) {
    throw py::value_error("cov must have shape (3, 3): the covariance of (x, y, yaw), got " +
                          std::to_string(cov.size()) + " rows");
  }
  double c[9];
  for (py::ssize_t r = 0; r < 3; ++r) {
    for (py::ssize_t k = 0; k < 3; ++k) c[3 * r + k] = cov.at(r, k);
  }
  return unwrap(PoseD::create(values[0], values[1], values[2], c));
}

using Pose3 = Pose3D<double>;

Pose3 pose3_from(FloatArg x, FloatArg y, FloatArg z, FloatArg roll, FloatArg pitch, FloatArg yaw,
                 OptionalArrayLike cov_obj) {
  const double v[6] = {as_real(x, "x"),       as_real(y, "y"),         as_real(z, "z"),
                       as_real(roll, "roll"), as_real(pitch, "pitch"), as_real(yaw, "yaw")};
  if (cov_obj.is_none()) return unwrap(Pose3::create(v[0], v[1], v[2], v[3], v[4], v[5]));
  const Rows cov(cov_obj, "cov", 6, "of the 6x6 covariance of (x, y, z, roll, pitch, yaw)");
  if (cov.single() || cov.size() != 6) {
    throw py::value_error(
        "cov must have shape (6, 6): the covariance of (x, y, z, roll, pitch, yaw) as ROS's "
        "PoseWithCovariance orders it, got " +
        std::to_string(cov.size()) + " rows");
  }
  double c[36];
  for (py::ssize_t r = 0; r < 6; ++r) {
    for (py::ssize_t k = 0; k < 6; ++k) c[6 * r + k] = cov.at(r, k);
  }
  return unwrap(Pose3::create(v[0], v[1], v[2], v[3], v[4], v[5], c));
}

// (xy (N, 2), cov (N, 2, 2) or None) of base-frame points in the world.
template <class Pose>
WorldPoints pose_to_world(const Pose& pose, ArrayLike xy_obj, OptionalArrayLike cov_obj) {
  const Rows xy(xy_obj, "xy", 2, "[x, y] in the base frame");
  const auto n = xy.size();
  FlatArray cov;
  if (!cov_obj.is_none()) {
    cov = as_flat(cov_obj, "cov");
    if (cov.size() != 4 * n) {
      throw py::value_error("cov must have shape (N, 2, 2) with N = " + std::to_string(n) + " rows of xy");
    }
  }
  py::array_t<double> out_xy({n, py::ssize_t{2}}), out_cov({n, py::ssize_t{2}, py::ssize_t{2}});
  double* p = out_xy.mutable_data();
  double* c = out_cov.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i) {
    const Point2<double> q{xy.at(i, 0), xy.at(i, 1)}, w = pose.to_world(q);
    p[2 * i] = w.x, p[2 * i + 1] = w.y;
    if (cov_obj.is_none()) continue;
    const double* m = cov.data() + 4 * i;
    const Cov2<double> world = pose.to_world(q, {m[0], (m[1] + m[2]) / 2, m[3]});
    c[4 * i] = world.xx, c[4 * i + 1] = c[4 * i + 2] = world.xy, c[4 * i + 3] = world.yy;
  }
  return py::make_tuple(out_xy, cov_obj.is_none() ? py::object(py::none()) : py::object(out_cov));
}

py::array_t<double> pose3_cov(const Pose3& pose) {
  py::array_t<double> out({6, 6});
  std::copy(pose.cov, pose.cov + 36, out.mutable_data());
  return out;
}

py::array_t<double> pose_cov(const PoseD& pose) {
  py::array_t<double> out({3, 3});
  std::copy(pose.cov, pose.cov + 9, out.mutable_data());
  return out;
}

constexpr const char* pose_doc = R"doc(The base frame's pose in the world (odom) frame, for a moving platform.

Pose2D(x=0, y=0, yaw=0, cov=None): position (x, y) in the world frame's units
and heading yaw in radians (counter-clockwise from the world's x axis), as
ROS's odom -> base_link; cov is the 3x3 covariance of (x, y, yaw) (None:
exactly known). Pipeline.process(..., pose=pose) reports observations in the
world frame, their covariance including the pose's: R C R^T + J P J^T with J
the sensitivity of a world point to (x, y, yaw) (uncertainty.hpp).
)doc";

}  // namespace

constexpr const char* pose3_doc =
    R"doc(The base frame's full pose in the world (odom) frame: a platform that rolls and pitches.

Pose3D(x=0, y=0, z=0, roll=0, pitch=0, yaw=0, cov=None): position and
orientation R = Rz(yaw) Ry(pitch) Rx(roll) (radians, REP-103's fixed axes, as
Mount's), as ROS's odom -> base_link; cov is the 6x6 covariance of (x, y, z,
roll, pitch, yaw) in PoseWithCovariance's order (None: exactly known). A
base-frame ground point (a, b) (on the base's z = 0 plane) is R (a, b, 0) + (x,
y, z) in the world, whose (x, y) is its world ground position; its covariance
A C A^T + J P J^T (uncertainty.hpp). With roll = pitch = 0 it equals the Pose2D
of (x, y, yaw), to rounding. Pipeline.process(..., pose=...) takes either.
)doc";

void bind_frames(py::module_& m) {
  py::class_<Pose3>(m, "Pose3D", pose3_doc)
      .def(py::init(&pose3_from), py::arg("x") = 0.0, py::arg("y") = 0.0, py::arg("z") = 0.0, py::arg("roll") = 0.0,
           py::arg("pitch") = 0.0, py::arg("yaw") = 0.0, py::arg("cov") = py::none())
      .def_property_readonly("x", [](const Pose3& p) { return p.orientation.x; })
      .def_property_readonly("y", [](const Pose3& p) { return p.orientation.y; })
      .def_property_readonly("z", [](const Pose3& p) { return p.orientation.z; })
      .def_property_readonly(
          "roll", [](const Pose3& p) { return p.orientation.roll; }, "Radians.")
      .def_property_readonly(
          "pitch", [](const Pose3& p) { return p.orientation.pitch; }, "Radians.")
      .def_property_readonly(
          "yaw", [](const Pose3& p) { return p.orientation.yaw; }, "Radians.")
      .def_property_readonly("cov", &pose3_cov, "The 6x6 covariance of (x, y, z, roll, pitch, yaw).")
      .def("to_world", &pose_to_world<Pose3>, py::arg("xy"), py::arg("cov") = py::none(),
           "(xy (N, 2), cov (N, 2, 2) or None) of base-frame ground points in the world frame.")
      .def("__eq__",
           [](const Pose3& a, const Pose3& b) {
             const Mount<double>&u = a.orientation, &v = b.orientation;
             return u.x == v.x && u.y == v.y && u.z == v.z && u.roll == v.roll && u.pitch == v.pitch &&
                    u.yaw == v.yaw && std::equal(a.cov, a.cov + 36, b.cov);
           })
      .def("__repr__",
           [](const Pose3& p) {
             const Mount<double>& o = p.orientation;
             const bool exact = std::all_of(p.cov, p.cov + 36, [](double v) { return v == 0; });
             std::string text = py::str("Pose3D(x={!r}, y={!r}, z={!r}, roll={!r}, pitch={!r}, yaw={!r}")
                                    .format(o.x, o.y, o.z, o.roll, o.pitch, o.yaw);
             return text + (exact ? ")" : ", cov=...)");
           })
      .def_static("from_odometry", ros_reader<Pose3DResult>("pose3d_from_odometry"), py::arg("msg"),
                  "From nav_msgs/Odometry or geometry_msgs/PoseWithCovariance[Stamped] (a message or a dict): the "
                  "position, the roll, pitch and yaw of the orientation (rpy_from_quaternion) and the whole 6x6 "
                  "covariance, as rangefuse.ros.pose3d_from_odometry.")
      .def(py::pickle(
          [](const Pose3& p) {
            const Mount<double>& o = p.orientation;
            return py::make_tuple(o.x, o.y, o.z, o.roll, o.pitch, o.yaw, pose3_cov(p));
          },
          [](const py::tuple& t) {
            return pose3_from(py::object(t[0]), py::object(t[1]), py::object(t[2]), py::object(t[3]), py::object(t[4]),
                              py::object(t[5]), py::object(t[6]));
          }));
  py::class_<PoseD>(m, "Pose2D", pose_doc)
      .def(py::init(&pose_from), py::arg("x") = 0.0, py::arg("y") = 0.0, py::arg("yaw") = 0.0,
           py::arg("cov") = py::none())
      .def_readonly("x", &PoseD::x)
      .def_readonly("y", &PoseD::y)
      .def_readonly("yaw", &PoseD::yaw, "Radians, counter-clockwise from the world's x axis.")
      .def_property_readonly("cov", &pose_cov, "The 3x3 covariance of (x, y, yaw).")
      .def("to_world", &pose_to_world<PoseD>, py::arg("xy"), py::arg("cov") = py::none(),
           "(xy (N, 2), cov (N, 2, 2) or None) of base-frame ground points in the world frame.")
      .def("__eq__",
           [](const PoseD& a, const PoseD& b) {
             return a.x == b.x && a.y == b.y && a.yaw == b.yaw && std::equal(a.cov, a.cov + 9, b.cov);
           })
      .def("__repr__",
           [](const PoseD& p) {
             const bool exact = std::all_of(p.cov, p.cov + 9, [](double v) { return v == 0; });
             std::string text = py::str("Pose2D(x={!r}, y={!r}, yaw={!r}").format(p.x, p.y, p.yaw);
             return text + (exact ? ")" : ", cov=...)");
           })
      .def_static(
          "interpolate",
          [](const PoseD& a, const PoseD& b, FloatArg fraction) {
            const double f = as_real(fraction, "fraction");
            if (!(f >= 0.0 && f <= 1.0)) throw py::value_error("fraction must lie in [0, 1] (0: a, 1: b)");
            return interpolate(a, b, f);
          },
          py::arg("a"), py::arg("b"), py::arg("fraction"),
          "The pose `fraction` of the way from a to b: x, y and the covariance linearly, the yaw along the shorter "
          "turn. Between odometry at t_a and t_b, fraction = (t - t_a) / (t_b - t_a).")
      .def_static(
          "from_odometry", ros_reader<Pose2DResult>("pose_from_odometry"), py::arg("msg"),
          "From nav_msgs/Odometry or geometry_msgs/PoseWithCovariance[Stamped] (a message or a dict): x, y, the "
          "yaw of the orientation and the (x, y, yaw) block of the covariance, as rangefuse.ros.pose_from_odometry.")
      .def(py::pickle([](const PoseD& p) { return py::make_tuple(p.x, p.y, p.yaw, pose_cov(p)); },
                      [](const py::tuple& t) {
                        return pose_from(py::object(t[0]), py::object(t[1]), py::object(t[2]), py::object(t[3]));
                      }));
  m.def(
      "yaw_from_quaternion", [](double x, double y, double z, double w) { return yaw_from_quaternion(x, y, z, w); },
      py::arg("x"), py::arg("y"), py::arg("z"), py::arg("w"),
      "The yaw (radians) of a unit quaternion (x, y, z, w), as tf2's getYaw: atan2(2(wz + xy), 1 - 2(y^2 + z^2)).");
  m.def(
      "rpy_from_quaternion",
      [](double x, double y, double z, double w) {
        const RollPitchYaw<double> a = rpy_from_quaternion(x, y, z, w);
        return py::make_tuple(a.roll, a.pitch, a.yaw);
      },
      py::arg("x"), py::arg("y"), py::arg("z"), py::arg("w"),
      "(roll, pitch, yaw) in radians of a unit quaternion (x, y, z, w), as tf2's Matrix3x3::getRPY: R = Rz(yaw) "
      "Ry(pitch) Rx(roll). At pitch +-pi/2 yaw is 0 and roll carries the rotation about the vertical.");
  py::class_<MountD>(m, "Mount", mount_doc)
      .def(py::init([](FloatArg x, FloatArg y, FloatArg z, FloatArg roll, FloatArg pitch, FloatArg yaw) {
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
          "to_base", [](const MountD& mount, ArrayLike points) { return transform(mount, points, true); },
          py::arg("points"), "Sensor-frame points (N, 3) in the base frame: R @ p + (x, y, z).")
      .def(
          "from_base", [](const MountD& mount, ArrayLike points) { return transform(mount, points, false); },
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
