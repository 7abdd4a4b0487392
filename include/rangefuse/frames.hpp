// Sensor mounts in the vehicle's base frame (docs/conventions.md, "Mounts and the base frame").
//
// Base frame: ROS REP-103 base_link, x forward, y left, z up. A Mount is a
// sensor's pose there: its position (x, y, z) and its orientation as ROS's
// fixed-axis roll, pitch, yaw (radians): R = Rz(yaw) Ry(pitch) Rx(roll), so a
// point p in the sensor's frame sits at R p + (x, y, z) in the base frame.
//
// A camera's mount is the pose of its body frame, ROS camera_link: x along the
// optical axis, y to the image's left, z to the image's top. The optical frame
// (z forward, x right, y down) follows: body = (z_opt, -x_opt, -y_opt).
// Positive pitch turns the optical axis down (about +y, which points left, +x
// turns toward -z); positive yaw turns it left. A LIDAR's mount is the pose of
// its scan frame (x forward at angle 0, y left, angles counter-clockwise).
#pragma once

#include <cmath>
#include <limits>

#include "rangefuse/config.hpp"
#include "rangefuse/point.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

template <class T>
struct Mount {
  T x{0}, y{0}, z{0};
  T roll{0}, pitch{0}, yaw{0};
  T r[9]{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major R = Rz(yaw) Ry(pitch) Rx(roll)

  static Result<Mount> create(T x, T y, T z, T roll, T pitch, T yaw) noexcept {
    const T values[6] = {x, y, z, roll, pitch, yaw};
    for (const T v : values) {
      if (!std::isfinite(v)) return {{}, Status::invalid_mount};
    }
    Mount m;
    m.x = x, m.y = y, m.z = z, m.roll = roll, m.pitch = pitch, m.yaw = yaw;
    const T cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
    const T cy = std::cos(yaw), sy = std::sin(yaw);
    const T rotation[9] = {cy * cp,
                           cy * sp * sr - sy * cr,
                           cy * sp * cr + sy * sr,
                           sy * cp,
                           sy * sp * sr + cy * cr,
                           sy * sp * cr - cy * sr,
                           -sp,
                           cp * sr,
                           cp * cr};
    for (int i = 0; i < 9; ++i) m.r[i] = rotation[i];
    return {m, Status::ok};
  }

  bool is_identity() const noexcept {
    return x == T(0) && y == T(0) && z == T(0) && roll == T(0) && pitch == T(0) && yaw == T(0);
  }

  // A direction in the sensor's frame, in the base frame (rotation only).
  Point3<T> rotate(const Point3<T>& v) const noexcept {
    return {r[0] * v.x + r[1] * v.y + r[2] * v.z, r[3] * v.x + r[4] * v.y + r[5] * v.z,
            r[6] * v.x + r[7] * v.y + r[8] * v.z};
  }

  // A base-frame direction in the sensor's frame (R^T v).
  Point3<T> unrotate(const Point3<T>& v) const noexcept {
    return {r[0] * v.x + r[3] * v.y + r[6] * v.z, r[1] * v.x + r[4] * v.y + r[7] * v.z,
            r[2] * v.x + r[5] * v.y + r[8] * v.z};
  }

  // A point in the sensor's frame, in the base frame.
  Point3<T> to_base(const Point3<T>& p) const noexcept {
    const Point3<T> v = rotate(p);
    return {v.x + x, v.y + y, v.z + z};
  }

  // A base-frame point in the sensor's frame.
  Point3<T> from_base(const Point3<T>& p) const noexcept { return unrotate({p.x - x, p.y - y, p.z - z}); }
};

// The yaw (rotation about z, radians) of the unit quaternion (x, y, z, w), as
// tf2's getYaw: atan2(2 (w z + x y), 1 - 2 (y^2 + z^2)).
template <class T>
T yaw_from_quaternion(T x, T y, T z, T w) noexcept {
  return std::atan2(T(2) * (w * z + x * y), T(1) - T(2) * (y * y + z * z));
}

// Roll, pitch and yaw (radians) with R = Rz(yaw) Ry(pitch) Rx(roll).
template <class T>
struct RollPitchYaw {
  T roll, pitch, yaw;
};

// The roll, pitch and yaw of the unit quaternion (x, y, z, w), as tf2's
// Matrix3x3::getRPY, from its rotation matrix r: pitch = atan2(-r20,
// hypot(r00, r10)), yaw = atan2(r10, r00), roll = atan2(r21, r22). At pitch
// +-pi/2 only roll - yaw (or roll + yaw) is defined, and near it the two
// angles carry the entries' rounding over cos(pitch): below sqrt(epsilon),
// yaw is 0 and roll = atan2(-r12, r11), which rebuild R to about that much.
template <class T>
RollPitchYaw<T> rpy_from_quaternion(T x, T y, T z, T w) noexcept {
  const T r00 = T(1) - T(2) * (y * y + z * z), r10 = T(2) * (x * y + w * z), r20 = T(2) * (x * z - w * y);
  const T r21 = T(2) * (y * z + w * x), r22 = T(1) - T(2) * (x * x + y * y);
  const T cos_pitch = std::hypot(r00, r10), pitch = std::atan2(-r20, cos_pitch);
  if (cos_pitch > std::sqrt(std::numeric_limits<T>::epsilon()))
    return {std::atan2(r21, r22), pitch, std::atan2(r10, r00)};
  const T r11 = T(1) - T(2) * (x * x + z * z), r12 = T(2) * (y * z - w * x);
  return {std::atan2(-r12, r11), pitch, T(0)};
}

// The optical frame (x right, y down, z forward) in a camera's body frame.
template <class T>
Point3<T> optical_to_body(const Point3<T>& p) noexcept {
  return {p.z, -p.x, -p.y};
}

template <class T>
Point3<T> body_to_optical(const Point3<T>& p) noexcept {
  return {-p.y, -p.z, p.x};
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
