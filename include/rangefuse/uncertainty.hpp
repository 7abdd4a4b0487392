// The rangers' noise models and their first-order propagation to the ground.
//
// A ranger on the camera ray reports a z-depth Z with sigma_Z and the box's
// bearing b with sigma_b; its ground point lies on the ray through the box
// centre. A ranger that locates the object itself (a LIDAR return) reports a
// ground position with a 2x2 covariance. Heap-free, no exceptions; S is the
// scalar (float on a Cortex-M4F).
#pragma once

#include <cmath>
#include <limits>

#include "rangefuse/config.hpp"

#include "box.hpp"
#include "camera.hpp"
#include "frames.hpp"
#include "point.hpp"
#include "scan.hpp"
#include "status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

// A symmetric 2x2 covariance [[xx, xy], [xy, yy]] of a ground position (x, y).
template <class S>
struct Cov2 {
  S xx{0}, xy{0}, yy{0};

  S det() const noexcept { return xx * yy - xy * xy; }
  bool positive_definite() const noexcept { return xx > S(0) && yy > S(0) && det() > S(0); }
  bool finite() const noexcept { return std::isfinite(xx) && std::isfinite(xy) && std::isfinite(yy); }
  // The inverse, through the matrix scaled by its larger variance, so that
  // neither the determinant nor the result overflows or underflows needlessly.
  Cov2 inverse() const noexcept {
    const S scale = std::fabs(xx) > std::fabs(yy) ? std::fabs(xx) : std::fabs(yy);
    const S a = xx / scale, b = xy / scale, c = yy / scale;
    const S d = (a * c - b * b) * scale;
    return {c / d, -b / d, a / d};
  }
  // Positive definite against rounding: each variance at least a few ulps of
  // the larger one, the correlation's magnitude below 1. Unchanged when it
  // already is (NaN stays NaN).
  Cov2 floored() const noexcept {
    if (positive_definite() || !finite()) return *this;
    const S m = std::fabs(xx) > std::fabs(yy) ? std::fabs(xx) : std::fabs(yy);
    const S tiny = S(64) * std::numeric_limits<S>::epsilon() * m;
    const S a = xx > tiny ? xx : tiny, c = yy > tiny ? yy : tiny;
    const S bound = std::sqrt(a) * std::sqrt(c) * (S(1) - S(64) * std::numeric_limits<S>::epsilon());
    const S b = xy > bound ? bound : (xy < -bound ? -bound : xy);
    return {a, b, c};
  }
  Cov2 operator+(const Cov2& o) const noexcept { return {xx + o.xx, xy + o.xy, yy + o.yy}; }
  Point2<S> operator*(const Point2<S>& v) const noexcept { return {xx * v.x + xy * v.y, xy * v.x + yy * v.y}; }
  // v^T C v
  S quadratic(const Point2<S>& v) const noexcept { return v.x * (xx * v.x + xy * v.y) + v.y * (xy * v.x + yy * v.y); }
};

// Whether the n x n row-major cov is a covariance: finite, symmetric to
// 1e-9 of its largest entry, with a non-negative diagonal.
template <class S>
bool valid_pose_covariance(const S* cov, int n) noexcept {
  S scale = S(0);
  for (int k = 0; k < n * n; ++k) {
    if (!std::isfinite(cov[k])) return false;
    scale = std::fabs(cov[k]) > scale ? std::fabs(cov[k]) : scale;
  }
  for (int r = 0; r < n; ++r) {
    if (!(cov[r * n + r] >= S(0))) return false;
    for (int c = r + 1; c < n; ++c) {
      if (std::fabs(cov[r * n + c] - cov[c * n + r]) > S(1e-9) * scale) return false;
    }
  }
  return true;
}

// The base frame's pose in the world (odom) frame, as REP-105's odom ->
// base_link: position (x, y), heading yaw (radians, counter-clockwise from
// the world's x axis) and the covariance of (x, y, yaw), row-major. A
// base-frame ground point p is R(yaw) p + (x, y) in the world; its covariance
// R C R^T + J P J^T, with P the pose's covariance and J = [I | dR/dyaw p] the
// first-order sensitivity of the world point to the pose.
template <class S>
struct Pose2D {
  S x{0}, y{0}, yaw{0};
  S cov[9]{};

  static Result<Pose2D> create(S x, S y, S yaw, const S* cov = nullptr) noexcept {
    Pose2D p;
    p.x = x, p.y = y, p.yaw = yaw;
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw)) return {p, Status::invalid_pose};
    if (!cov) return {p, Status::ok};
    if (!valid_pose_covariance(cov, 3)) return {p, Status::invalid_pose};
    for (int k = 0; k < 9; ++k) p.cov[k] = cov[k];
    return {p, Status::ok};
  }

  Point2<S> to_world(const Point2<S>& q) const noexcept {
    const S c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * q.x - s * q.y, y + s * q.x + c * q.y};
  }

  // The covariance in the world of a base-frame point q with covariance m.
  Cov2<S> to_world(const Point2<S>& q, const Cov2<S>& m) const noexcept {
    const S c = std::cos(yaw), s = std::sin(yaw);
    // R m R^T
    const S a = c * m.xx - s * m.xy, b = c * m.xy - s * m.yy;  // first row of R m
    const S d = s * m.xx + c * m.xy, e = s * m.xy + c * m.yy;  // second row
    Cov2<S> out{a * c - b * s, a * s + b * c, d * s + e * c};
    // J P J^T with J = [[1, 0, gx], [0, 1, gy]], (gx, gy) = dR/dyaw q
    const S gx = -s * q.x - c * q.y, gy = c * q.x - s * q.y;
    const S* p = cov;
    out.xx += p[0] + S(2) * gx * p[2] + gx * gx * p[8];
    out.xy += p[1] + gx * p[5] + gy * p[2] + gx * gy * p[8];
    out.yy += p[4] + S(2) * gy * p[5] + gy * gy * p[8];
    return out;
  }
};

// The pose a fraction f of the way from a (f = 0) to b (f = 1): position and
// covariance linearly (a mix of two covariances stays positive semi-definite),
// yaw along the shorter turn, (b.yaw - a.yaw) wrapped to [-pi, pi]. Between
// two odometry messages, f = (t - t_a) / (t_b - t_a); f outside [0, 1]
// extrapolates.
template <class S>
Pose2D<S> interpolate(const Pose2D<S>& a, const Pose2D<S>& b, S f) noexcept {
  const S turn = std::remainder(b.yaw - a.yaw, S(2) * pi_v<S>);
  Pose2D<S> p;
  p.x = a.x + f * (b.x - a.x), p.y = a.y + f * (b.y - a.y), p.yaw = a.yaw + f * turn;
  for (int k = 0; k < 9; ++k) p.cov[k] = a.cov[k] + f * (b.cov[k] - a.cov[k]);
  return p;
}

// The base frame's full pose in the world (odom) frame, for a platform that
// rolls and pitches (a slope, a boat, a legged robot): position (x, y, z),
// orientation R = Rz(yaw) Ry(pitch) Rx(roll) (REP-103's fixed axes, as Mount's)
// and the 6x6 covariance of (x, y, z, roll, pitch, yaw), row-major, in ROS's
// PoseWithCovariance order. A ground point q = (a, b) of the base frame (on its
// z = 0 plane) is R (a, b, 0) + (x, y, z) in the world; its world ground
// position is that point's (x, y), and its covariance A C A^T + J P J^T with A
// the top-left 2x2 of R and J the 2x6 sensitivity of that position to the
// pose: [I | 0] for the position, (r2 b, r5 b) for roll, (cos yaw, sin yaw) w
// for pitch (w = r6 a + r7 b, the point's height in the world before the
// translation) and (-(r3 a + r4 b), r0 a + r1 b) for yaw. With roll and pitch
// 0 it is Pose2D, to rounding.
template <class S>
struct Pose3D {
  Mount<S> orientation{};  // x, y, z, roll, pitch, yaw and R
  S cov[36]{};

  static Result<Pose3D> create(S x, S y, S z, S roll, S pitch, S yaw, const S* cov = nullptr) noexcept {
    Pose3D p;
    const Result<Mount<S>> m = Mount<S>::create(x, y, z, roll, pitch, yaw);
    p.orientation = m.value;
    if (!m.ok()) return {p, Status::invalid_pose};
    if (!cov) return {p, Status::ok};
    if (!valid_pose_covariance(cov, 6)) return {p, Status::invalid_pose};
    for (int k = 0; k < 36; ++k) p.cov[k] = cov[k];
    return {p, Status::ok};
  }

  Point2<S> to_world(const Point2<S>& q) const noexcept {
    const S* r = orientation.r;
    return {orientation.x + r[0] * q.x + r[1] * q.y, orientation.y + r[3] * q.x + r[4] * q.y};
  }

  // The covariance in the world of a base-frame point q with covariance m.
  Cov2<S> to_world(const Point2<S>& q, const Cov2<S>& m) const noexcept {
    const S* r = orientation.r;
    // A m A^T, A = [[r0, r1], [r3, r4]]
    const S a0 = r[0] * m.xx + r[1] * m.xy, a1 = r[0] * m.xy + r[1] * m.yy;  // first row of A m
    const S b0 = r[3] * m.xx + r[4] * m.xy, b1 = r[3] * m.xy + r[4] * m.yy;  // second row
    Cov2<S> out{a0 * r[0] + a1 * r[1], a0 * r[3] + a1 * r[4], b0 * r[3] + b1 * r[4]};
    // J P J^T over (x, y, z, roll, pitch, yaw); z does not move the ground position
    const S w = r[6] * q.x + r[7] * q.y;
    const S jx[6] = {S(1), S(0), S(0), r[2] * q.y, std::cos(orientation.yaw) * w, -(r[3] * q.x + r[4] * q.y)};
    const S jy[6] = {S(0), S(1), S(0), r[5] * q.y, std::sin(orientation.yaw) * w, r[0] * q.x + r[1] * q.y};
    for (int i = 0; i < 6; ++i) {
      for (int k = 0; k < 6; ++k) {
        const S c = cov[i * 6 + k];
        out.xx += jx[i] * c * jx[k], out.xy += jx[i] * c * jy[k], out.yy += jy[i] * c * jy[k];
      }
    }
    return out;
  }
};

// s^2 v v^T: the covariance of s times a unit normal deviate along v.
template <class S>
Cov2<S> outer(const Point2<S>& v, S s) noexcept {
  const S s2 = s * s;
  return {s2 * v.x * v.x, s2 * v.x * v.y, s2 * v.y * v.y};
}

// 1 / Phi^-1(3/4): a normal sigma from its median absolute deviation.
template <class S>
constexpr S mad_to_sigma = S(1.4826);

// Box-edge noise defaults (per edge): pixel_sigma 1 px and box_sigma 0.02 of
// the box height, from OpenCV's HOG detections on vtest.avi
// (examples/box_noise.py): the per-edge SD about each tracklet's local line is
// 0.018-0.028 of the height on 128-390 px boxes.
template <class S>
constexpr S default_pixel_sigma = S(1);
template <class S>
constexpr S default_box_sigma = S(0.02);

// The noise of one box edge, in pixels: a fixed pixel_sigma and a part that
// grows with the box, box_sigma times its height h (detector and annotation
// jitter scale with the object, as DeepSORT's 1/20 of the height), in quadrature.
template <class S>
S box_edge_sigma(S pixel_sigma, S box_sigma, S height_px) noexcept {
  return std::hypot(pixel_sigma, box_sigma * height_px);
}

// Size prior Z = fy H / h (Trajectories paper, eqs. 1-3) to first order:
// sigma_Z / Z = sqrt((sigma_H / H)^2 + (sigma_h / h)^2), with height_sigma =
// sigma_H / H the class's relative height spread and sigma_h = sqrt(2)
// edge_sigma in pixels (the top and the bottom edge, each edge_sigma).
template <class S>
S size_prior_sigma(S z, S height_px, S height_sigma, S edge_sigma) noexcept {
  return z * std::hypot(height_sigma, std::sqrt(S(2)) * edge_sigma / height_px);
}

// A depth sensor's noise sigma_Z = c Z^2: stereo c = sigma_d / (f b) (a
// disparity error sigma_d px at focal f px and baseline b), RGB-D c = k. c = 0:
// no sensor term.
template <class S>
S sensor_sigma(S z2_coefficient, S z) noexcept {
  return z2_coefficient * (z * z);
}

// A depth map's sigma_Z for a box: the valid pixels' spread, mad_to_sigma * MAD,
// over sqrt(n) for n samples and times the statistic's inefficiency (sqrt(pi/2)
// for the median), in quadrature with the sensor's c Z^2 and with an error
// shared by the whole object, relative_sigma * Z (a depth net's scale error, a
// box that mixes surfaces: not reduced by sqrt(n)). NaN without a depth, or
// where the result would overflow.
template <class S>
S depth_map_sigma(S z, S mad, S samples, S inefficiency, S z2_coefficient, S relative_sigma) noexcept {
  if (!std::isfinite(z)) return nan_v<S>;
  const S spread = inefficiency * mad_to_sigma<S> * mad / std::sqrt(samples);
  const S shared = std::hypot(sensor_sigma(z2_coefficient, z), relative_sigma * z);
  const S sigma = std::hypot(spread, shared);
  return std::isfinite(sigma) ? sigma : nan_v<S>;
}

// |d bearing| for a one-pixel shift of the box (a central difference of the
// camera's box_bearing over moves of -0.5 and +0.5 px): the bearing's noise
// per pixel of the box's centre.
template <class S>
S bearing_step_of(const BoxBearings<S>& b) noexcept {
  return std::fabs(b.plus - b.minus);
}

template <class Camera, class S>
S box_bearing_step(const Camera& camera, const Box<S>& box) noexcept {
  return bearing_step_of(camera.box_bearings(box, S(0.5)));
}

// sigma of a box's bearing for edge_sigma on each vertical edge: the centre
// moves by edge_sigma / sqrt(2), through the bearing step above.
template <class S>
S bearing_sigma_of_step(S bearing_step, S edge_sigma) noexcept {
  return edge_sigma == S(0) ? S(0) : bearing_step * edge_sigma / std::sqrt(S(2));
}

// sigma of a raw box's bearing for edges of box_edge_sigma(pixel_sigma, box_sigma, h).
template <class Camera, class S>
S box_bearing_sigma(const Camera& camera, const Box<S>& box, S pixel_sigma, S box_sigma) noexcept {
  const S edge = box_edge_sigma(pixel_sigma, box_sigma, box.height());
  return edge == S(0) ? S(0) : bearing_sigma_of_step(box_bearing_step(camera, box), edge);
}

// The ground point at z-depth Z on the ray through a box centre, to first order
// in (Z, b): point = origin + Z * per_depth; d point / d b = Z * per_bearing.
// Without a mount, x = Z and y = -Z tan b in the camera's level frame; with one,
// the body-frame derivatives rotate into the base frame. Everything a frame
// needs of the box's (undistorted) geometry, computed once per box.
template <class S>
struct BoxRay {
  S bearing, bearing_step;
  bool mounted;
  Box<S> ideal;       // the camera's undistort_box (the box itself without a lens model)
  Point3<S> optical;  // the camera's box_ray: the centre's ray in the optical frame, z = 1
  Point2<S> origin, per_depth, per_bearing;
};

// The ray at bearing b (radians, positive right) of an unmounted camera, in
// its level frame: x = Z, y = -Z tan b. Its bearing step and ideal box are unknown (NaN).
template <class S>
BoxRay<S> level_ray(S b) noexcept {
  const S c = std::cos(b), nan = nan_v<S>;
  return {b, nan, false, {nan, nan, nan, nan}, {}, {S(0), S(0)}, {S(1), -std::tan(b)}, {S(0), -S(1) / (c * c)}};
}

template <class Camera, class S>
BoxRay<S> box_ray(const Camera& camera, const Box<S>& box) noexcept {
  const BoxBearings<S> view = camera.box_bearings(box, S(0.5));
  const S b = view.centre;
  const S c = std::cos(b);
  const S slope = -S(1) / (c * c);  // d(-tan b) / db
  const Mount<S>& m = camera.mount;
  const S step = bearing_step_of(view);
  if (m.is_identity()) {
    BoxRay<S> level = level_ray(b);
    level.bearing_step = step, level.ideal = view.ideal;
    return level;
  }
  const Point3<S> r = camera.ideal_box_ray(view.ideal);
  const Point3<S> unit = m.to_base(optical_to_body(r));  // box_to_base at z-depth 1
  const Point3<S> turn = m.rotate(Point3<S>{S(0), slope, S(0)});
  return {b, step, true, view.ideal, r, {m.x, m.y}, {unit.x - m.x, unit.y - m.y}, {turn.x, turn.y}};
}

// The ground position at z-depth z on a box's ray (NaN unless z is positive and
// finite when mounted): box_to_base's arithmetic, without undistorting the box again.
template <class S>
Point2<S> ray_point(const Mount<S>& mount, const BoxRay<S>& ray, S z) noexcept {
  if (!ray.mounted) return {z, -z * std::tan(ray.bearing)};
  if (!is_positive_finite(z)) return {nan_v<S>, nan_v<S>};
  const Point3<S> p = mount.to_base(optical_to_body(Point3<S>{ray.optical.x * z, ray.optical.y * z, z}));
  return {p.x, p.y};
}

// Covariance of the ray's ground point for sigma_Z and sigma_b (J diag(sZ^2, sb^2) J^T).
template <class S>
Cov2<S> ray_cov(const BoxRay<S>& ray, S z, S depth_sigma, S bearing_sigma) noexcept {
  return outer(ray.per_depth, depth_sigma) +
         outer(Point2<S>{ray.per_bearing.x * z, ray.per_bearing.y * z}, bearing_sigma);
}

// Covariance of (r cos a, r sin a) for sigma_r on the range and sigma_a on the angle.
template <class S>
Cov2<S> polar_cov(S r, S a, S range_sigma, S angle_sigma) noexcept {
  const S c = std::cos(a), s = std::sin(a);
  return outer(Point2<S>{c, s}, range_sigma) + outer(Point2<S>{-s * r, c * r}, angle_sigma);
}

// GroundPlane's noise of a foot point (dx, dy) from the camera's ground position,
// seen from height h: a foot ray at depression theta meets the ground at d = h /
// tan(theta), so along the line of sight sigma_d^2 = (d sigma_h / h)^2 + ((d^2 +
// h^2) / h)^2 (pitch_sigma^2 + (edge_sigma / fy)^2), the foot row's edge sigma
// through fy; across it d times the bearing's sigma.
template <class S>
Cov2<S> ground_plane_cov(S dx, S dy, S height, S height_sigma, S pitch_sigma, S edge_sigma, S focal_y,
                         S bearing_sigma) noexcept {
  const S d = std::hypot(dx, dy), row = edge_sigma / focal_y;
  const S along = std::hypot(d * height_sigma / height,
                             (d * d + height * height) / height * std::sqrt(pitch_sigma * pitch_sigma + row * row));
  return polar_cov(d, std::atan2(dy, dx), along, bearing_sigma);
}

// The nearest of an object's k returns in a LIDAR sector, as an estimate of the
// object's nearest surface: in range, its offset from the mean of the returns
// (the least reading's bias below the surface, about the noise's expected
// minimum of k, and the object's own depth) in quadrature with the mean's
// noise sigma_b / sqrt(k); one return gives sigma_b. In angle, the beam's
// quantisation and the angular spread of the returns (the nearest may be any).
template <class S>
struct NearestReturnSigma {
  S range, angle;
};

template <class S>
NearestReturnSigma<S> nearest_return_sigma(S range_sigma, S angle_sigma, S nearest,
                                           const SectorSpread<S>& object) noexcept {
  if (object.count < 2) return {range_sigma, angle_sigma};
  const S offset = object.mean_range - nearest;
  return {std::hypot(range_sigma / std::sqrt(static_cast<S>(object.count)), offset),
          std::hypot(angle_sigma, object.angle_sd)};
}

// R C R^T for the top-left 2x2 block R of a mount's rotation (a sensor's
// horizontal covariance in the base frame).
template <class S>
Cov2<S> rotate_cov(const Mount<S>& m, const Cov2<S>& c) noexcept {
  const S a = m.r[0], b = m.r[1], d = m.r[3], e = m.r[4];
  const S xx = a * (a * c.xx + b * c.xy) + b * (a * c.xy + b * c.yy);
  const S xy = d * (a * c.xx + b * c.xy) + e * (a * c.xy + b * c.yy);
  const S yy = d * (d * c.xx + e * c.xy) + e * (d * c.xy + e * c.yy);
  return {xx, xy, yy};
}

// Calibration parameters q = (focal, x, y, z, roll, pitch, yaw), in fit_camera's
// order: a copy of `camera` whose fx and fy both change by q's focal change and
// whose mount is q's.
template <class S>
PinholeCamera<S> with_calibration(const PinholeCamera<S>& camera, const S* q) noexcept {
  const S change = q[0] - camera.fx;
  PinholeCamera<S> c = PinholeCamera<S>::create(camera.fx + change, camera.fy + change, camera.cx, camera.cy,
                                                camera.width, camera.height, camera.distortion)
                           .value;
  c.mount = Mount<S>::create(q[1], q[2], q[3], q[4], q[5], q[6]).value;
  return c;
}

// jx[k], jy[k] = d(x, y)/dq_k of the ground point of raw pixel (u, v)
// (ground_point) in the calibration's parameters q = (focal, x, y, z, roll,
// pitch, yaw) at the camera's own values: central differences of step cbrt(eps)
// times the parameter's scale (the focal length, the height, a radian); NaN
// where the pixel or a step has no ground point.
template <class S>
void calibration_jacobian(const PinholeCamera<S>& camera, S u, S v, S min_depression, S* jx, S* jy) noexcept {
  const Mount<S>& m = camera.mount;
  const S q0[7] = {camera.fx, m.x, m.y, m.z, m.roll, m.pitch, m.yaw};
  const S step = std::cbrt(std::numeric_limits<S>::epsilon()), length = std::fmax(S(1), std::fabs(m.z));
  const S scale[7] = {camera.fx, length, length, length, S(1), S(1), S(1)};
  for (int k = 0; k < 7; ++k) {
    S q[7];
    for (int j = 0; j < 7; ++j) q[j] = q0[j];
    const S h = step * scale[k];
    q[k] = q0[k] + h;
    const Point3<S> up = ground_point(with_calibration(camera, q), u, v, min_depression);
    q[k] = q0[k] - h;
    const Point3<S> down = ground_point(with_calibration(camera, q), u, v, min_depression);
    jx[k] = (up.x - down.x) / (2 * h), jy[k] = (up.y - down.y) / (2 * h);
  }
}

// The covariance a camera's calibration error adds to the ground point of raw
// pixel (u, v): J C J^T, J the calibration_jacobian and C the 7x7 covariance of
// (focal, x, y, z, roll, pitch, yaw) (row-major, fit_camera's). That error is
// one for every pixel of every frame: a bias all the rows share, which no
// number of them averages out.
template <class S>
Cov2<S> calibration_ground_cov(const PinholeCamera<S>& camera, const S* cov, S u, S v, S min_depression) noexcept {
  S jx[7], jy[7];
  calibration_jacobian(camera, u, v, min_depression, jx, jy);
  S xx = 0, xy = 0, yy = 0;
  for (int a = 0; a < 7; ++a) {
    for (int b = 0; b < 7; ++b) {
      const S c = cov[7 * a + b];
      xx += jx[a] * c * jx[b], xy += jx[a] * c * jy[b], yy += jy[a] * c * jy[b];
    }
  }
  return {xx, xy, yy};
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
