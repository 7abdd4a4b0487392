// Cameras: bearings, rays and projection (API.md, "Cameras and bearings").
// Pixel coordinates are continuous (centre of pixel j at j + 0.5). Bearing is
// measured from the optical axis, positive to the right; elevation is positive
// down. Camera frame: x right, y down, z forward (OpenCV / ROS optical frame).
#pragma once

#include "rangefuse/box.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {

template <class T>
struct Point2 {
  T x, y;
};

template <class T>
struct Point3 {
  T x, y, z;
};

template <class T>
Status check_fov(T fov, Status error) noexcept {
  return (std::isfinite(fov) && fov > T(0) && fov < pi_v<T>) ? Status::ok : error;
}

// Vertical FOV of square pixels: tan(vfov/2) = tan(hfov/2) * height / width.
template <class T>
T vfov_from_aspect(T hfov, T width, T height) noexcept {
  return T(2) * std::atan(std::tan(hfov / T(2)) * height / width);
}

// The FPV-to-BEV paper's linear mapping ("Angle" equation):
// bearing(u) = hfov/2 * (u - width/2) / (width/2). Exact at the centre and the
// edges; a pinhole camera differs in between.
template <class T>
struct FovCamera {
  T width{}, height{};
  T hfov{}, vfov{};  // radians

  // Angles in radians; a NaN vfov is derived from hfov and the aspect ratio.
  static Result<FovCamera> create(T width, T height, T hfov, T vfov = nan_v<T>) noexcept {
    Status status = check_image_size(width, height);
    if (status != Status::ok) return {{}, status};
    if ((status = check_fov(hfov, Status::invalid_hfov)) != Status::ok) return {{}, status};
    if (std::isnan(vfov)) vfov = vfov_from_aspect(hfov, width, height);
    if ((status = check_fov(vfov, Status::invalid_vfov)) != Status::ok) return {{}, status};
    return {{width, height, hfov, vfov}, Status::ok};
  }

  static Result<FovCamera> from_deg(T width, T height, T hfov_deg, T vfov_deg = nan_v<T>) noexcept {
    return create(width, height, deg_to_rad(hfov_deg), deg_to_rad(vfov_deg));
  }

  T bearing(T u) const noexcept { return hfov / T(2) * (u - width / T(2)) / (width / T(2)); }
  T elevation(T v) const noexcept { return vfov / T(2) * (v - height / T(2)) / (height / T(2)); }
  T box_bearing(const Box<T>& box) const noexcept { return bearing(box.center_x()); }
};

// Pinhole intrinsics in rangefuse pixel coordinates. width and height are
// optional (NaN when unknown); only hfov() and vfov() need them.
template <class T>
struct PinholeCamera {
  T fx{}, fy{}, cx{}, cy{};
  T width{nan_v<T>}, height{nan_v<T>};

  static Result<PinholeCamera> create(T fx, T fy, T cx, T cy, T width = nan_v<T>, T height = nan_v<T>) noexcept {
    if (!is_positive_finite(fx)) return {{}, Status::invalid_fx};
    if (!is_positive_finite(fy)) return {{}, Status::invalid_fy};
    if (!std::isfinite(cx)) return {{}, Status::invalid_cx};
    if (!std::isfinite(cy)) return {{}, Status::invalid_cy};
    if (!std::isnan(width) && !is_positive_finite(width)) return {{}, Status::invalid_width};
    if (!std::isnan(height) && !is_positive_finite(height)) return {{}, Status::invalid_height};
    return {{fx, fy, cx, cy, width, height}, Status::ok};
  }

  // fx = (width/2) / tan(hfov/2), principal point at the image centre; without a
  // vfov the pixels are square (fy = fx). Angles in radians.
  static Result<PinholeCamera> from_fov(T width, T height, T hfov, T vfov = nan_v<T>) noexcept {
    const auto fov = FovCamera<T>::create(width, height, hfov, vfov);
    if (!fov.ok()) return {{}, fov.status};
    const T fx = (width / T(2)) / std::tan(hfov / T(2));
    const T fy = std::isnan(vfov) ? fx : (height / T(2)) / std::tan(vfov / T(2));
    return create(fx, fy, width / T(2), height / T(2), width, height);
  }

  // From a row-major 3x3 K already in rangefuse coordinates; skew must be 0.
  static Result<PinholeCamera> from_matrix(const T (&k)[9], T width = nan_v<T>, T height = nan_v<T>) noexcept {
    const bool shape_ok = k[1] == T(0) && k[3] == T(0) && k[6] == T(0) && k[7] == T(0) && k[8] == T(1);
    if (!shape_ok) return {{}, Status::invalid_matrix};
    return create(k[0], k[4], k[2], k[5], width, height);
  }

  // From OpenCV / ROS intrinsics, whose pixel centres sit at integers: the
  // principal point moves by +0.5 into rangefuse coordinates.
  static Result<PinholeCamera> from_opencv(const T (&k)[9], T width = nan_v<T>, T height = nan_v<T>) noexcept {
    const T shifted[9] = {k[0], k[1], k[2] + T(0.5), k[3], k[4], k[5] + T(0.5), k[6], k[7], k[8]};
    return from_matrix(shifted, width, height);
  }

  T bearing(T u) const noexcept { return std::atan((u - cx) / fx); }
  T elevation(T v) const noexcept { return std::atan((v - cy) / fy); }
  T box_bearing(const Box<T>& box) const noexcept { return bearing(box.center_x()); }

  // Full field of view across [0, width], allowing an off-centre principal point.
  T hfov() const noexcept { return std::atan(cx / fx) + std::atan((width - cx) / fx); }
  T vfov() const noexcept { return std::atan(cy / fy) + std::atan((height - cy) / fy); }

  // The ray through (u, v) with z = 1, as ROS C++ image_geometry returns it.
  Point3<T> ray(T u, T v) const noexcept { return {(u - cx) / fx, (v - cy) / fy, T(1)}; }

  // The unit ray through (u, v), as ROS Python image_geometry returns it.
  Point3<T> unit_ray(T u, T v) const noexcept {
    const Point3<T> r = ray(u, v);
    const T norm = std::sqrt(r.x * r.x + r.y * r.y + T(1));
    return {r.x / norm, r.y / norm, T(1) / norm};
  }

  // Pixel of a camera-frame point; NaN unless z > 0 and the point is finite.
  Point2<T> project(const Point3<T>& p) const noexcept {
    if (!(p.z > T(0)) || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      return {nan_v<T>, nan_v<T>};
    }
    const Point2<T> uv{fx * p.x / p.z + cx, fy * p.y / p.z + cy};  // overflows only as z -> 0
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return {nan_v<T>, nan_v<T>};
    return uv;
  }

  // The camera-frame point at z-depth `depth` (not range) on the ray through
  // (u, v); NaN unless depth is finite and > 0.
  Point3<T> deproject(T u, T v, T depth) const noexcept {
    if (!is_positive_finite(depth)) return {nan_v<T>, nan_v<T>, nan_v<T>};
    const Point3<T> r = ray(u, v);
    return {finite_or_nan(r.x * depth), finite_or_nan(r.y * depth), depth};
  }
};

}  // namespace rangefuse
