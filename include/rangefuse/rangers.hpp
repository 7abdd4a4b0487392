// The built-in rangers, one box at a time: the size prior, the depth map and
// the laser sector, each giving an Estimate (fusion.hpp) with its noise model
// (uncertainty.hpp). The Python one-call frame path and the firmware example
// both measure through these functions.
//
// Heap-free, exception-free, templated on the scalar S (float on a Cortex-M4F):
// the caller loops over the boxes, computes each box's BoxRay once
// (uncertainty.hpp, box_ray) and reads the depth map with box_depth.hpp.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>

#include "rangefuse/box.hpp"
#include "rangefuse/camera.hpp"
#include "rangefuse/config.hpp"
#include "rangefuse/frames.hpp"
#include "rangefuse/fusion.hpp"
#include "rangefuse/ranging.hpp"
#include "rangefuse/scan.hpp"
#include "rangefuse/status.hpp"
#include "rangefuse/uncertainty.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

// SizePrior: an object of real_height (m), with relative height spread
// height_sigma, seen through box edges of pixel_sigma px plus box_sigma of the
// box height each.
template <class S>
struct SizePriorParams {
  S real_height, height_sigma, pixel_sigma, box_sigma;
};

// DepthMap's noise: the sensor's sigma_Z = z2_coefficient Z^2, an error shared
// by the whole object relative_sigma Z, and the box edges' noise for its bearing.
template <class S>
struct DepthMapNoise {
  S z2_coefficient, relative_sigma, pixel_sigma, box_sigma;
};

// LaserSector: the scanner's pose in the base frame, its range noise (m), and
// the depth behind the nearest return within which returns are the object's.
template <class S>
struct LaserSectorParams {
  Mount<S> mount;
  S range_sigma, cluster_depth;
};

// fy in pixels; for a FovCamera, the pinhole fy with the same vertical FOV.
template <class S>
S focal_y(const PinholeCamera<S>& c) noexcept {
  return c.fy;
}
template <class S>
S focal_y(const FovCamera<S>& c) noexcept {
  return (c.height / S(2)) / std::tan(c.vfov / S(2));
}

// The box as an ideal pinhole would see it (undistorted; a FovCamera has no lens model).
template <class S>
Box<S> ideal_box(const PinholeCamera<S>& c, const Box<S>& b) noexcept {
  return c.undistort_box(b);
}
template <class S>
Box<S> ideal_box(const FovCamera<S>&, const Box<S>& b) noexcept {
  return b;
}

// sigma of the box's bearing for edges of pixel_sigma plus box_sigma of the raw box's height.
template <class S>
S ray_bearing_sigma(const BoxRay<S>& ray, const Box<S>& box, S pixel_sigma, S box_sigma) noexcept {
  return bearing_sigma_of_step(ray.bearing_step, box_edge_sigma(pixel_sigma, box_sigma, box.height()));
}

// A ranger on the box's ray: z-depth z with depth_sigma, the bearing's sigma,
// the ground point and its covariance J diag(sZ^2, sb^2) J^T.
template <class S>
Estimate<S> ray_estimate(const Mount<S>& camera_mount, const BoxRay<S>& ray, S z, S depth_sigma,
                         S bearing_sigma) noexcept {
  Estimate<S> e;
  e.on_ray = true, e.depth = z, e.depth_sigma = depth_sigma, e.bearing_sigma = bearing_sigma;
  e.xy = ray_point(camera_mount, ray, z);
  e.cov = ray_cov(ray, z, depth_sigma, bearing_sigma);
  return e;
}

// The size prior Z = fy H / h (Trajectories paper, eqs. 1-3) on the ideal box's height;
// ray is box_ray(camera, box). Its bias is the class's height spread along the
// ray, sigma_Z = Z sigma_H / H: one object's height is off by the same share in
// every frame, an error its track cannot average out (the box edges' is new
// each frame).
template <class Camera, class S>
Estimate<S> size_prior_estimate(const SizePriorParams<S>& p, const Camera& camera, const Box<S>& box,
                                const BoxRay<S>& ray) noexcept {
  const S h = ray.ideal.y2 - ray.ideal.y1;
  const S z = distance_from_size(focal_y(camera), p.real_height, h);
  const S edge = box_edge_sigma(p.pixel_sigma, p.box_sigma, box.height());
  const S bearing_sigma = bearing_sigma_of_step(ray.bearing_step, edge);
  Estimate<S> e = ray_estimate(camera.mount, ray, z, size_prior_sigma(z, h, p.height_sigma, edge), bearing_sigma);
  e.bias = outer(ray.per_depth, z * p.height_sigma);
  return e;
}

// The depth map's estimate from the box's statistic z, the MAD of its spread
// samples (NaN: none) over `samples` pixels, and the statistic's inefficiency
// (box_depth.hpp: statistic_inefficiency, statistic_samples).
template <class S>
Estimate<S> depth_map_estimate(const DepthMapNoise<S>& p, const Mount<S>& camera_mount, const Box<S>& box,
                               const BoxRay<S>& ray, S z, S mad, S samples, S inefficiency) noexcept {
  const S sigma = depth_map_sigma(z, mad, samples, inefficiency, p.z2_coefficient, p.relative_sigma);
  return ray_estimate(camera_mount, ray, z, sigma, ray_bearing_sigma(ray, box, p.pixel_sigma, p.box_sigma));
}

// Whether a row's range came from more than its box's height (and so gives the
// object's height): a fused row (sources, its rangers' mask) when a ranger
// outside box_height_bits, the rangers ranging by box height (a size prior),
// took part in it; a lone ranger's row when it is not such a ranger
// (box_height_bits 0).
inline bool range_beyond_box_height(bool fused, std::int64_t sources, std::int64_t box_height_bits) noexcept {
  return fused ? (sources & ~box_height_bits) != 0 : box_height_bits == 0;
}

// The physical height of an object standing in a box: its estimate (m) and variance (m^2).
template <class S>
struct ObjectHeight {
  S height, variance;
};

// The height H = h z / f_y of an object whose ideal box is h px high at z-depth
// z (m), for a camera of focal length f_y (px), and its variance to first
// order, var_H / H^2 = 2 sigma_e^2 / h^2 + var_r / r^2: the box's two edges of
// sigma_e = box_edge_sigma(pixel_sigma, box_sigma, h) each, and the range r's
// variance var_r (the ground covariance's major eigenvalue for a camera
// ranger: the line of sight). NaN for a box or range that does not give one.
template <class S>
ObjectHeight<S> object_height(S box_height_px, S depth, S range, S range_variance, S focal_y, S pixel_sigma,
                              S box_sigma) noexcept {
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const bool ok = box_height_px > S(0) && depth > S(0) && range > S(0) && range_variance >= S(0) && focal_y > S(0);
  if (!ok) return {nan, nan};
  const S height = box_height_px * (depth / focal_y);
  const S edge = box_edge_sigma(pixel_sigma, box_sigma, box_height_px) / box_height_px;
  const S relative = range_variance / range / range;
  const S variance = height * height * (S(2) * edge * edge + relative);
  if (!std::isfinite(height) || !std::isfinite(variance) || !(variance > S(0))) return {nan, nan};
  return {height, variance};
}

// The larger eigenvalue of a 2x2 covariance: (a + c) / 2 + hypot((a - c) / 2, b).
template <class S>
S major_variance(const Cov2<S>& c) noexcept {
  return (c.xx + c.yy) / S(2) + std::hypot((c.xx - c.yy) / S(2), c.xy);
}

// Pixels per box the depth map's spread reads (about; a power-of-two grid step).
template <class S>
constexpr S spread_samples = S(512);

// The grid step the spread reads a box with: the power of two nearest
// sqrt(pixels / spread_samples) from below, for the pixels of the box clipped
// to its image of width x height (1 for small or NaN boxes); map_share is the
// map's pixels per image pixel.
template <class S>
std::ptrdiff_t spread_step(const Box<S>& b, S width, S height, S map_share) noexcept {
  const auto clip = [](S v, S limit) { return v < S(0) ? S(0) : (limit < v ? limit : v); };  // NaN stays NaN
  const S w = clip(b.x2, width) - clip(b.x1, width), h = clip(b.y2, height) - clip(b.y1, height);
  const S pixels = w > S(0) && h > S(0) ? w * h * map_share : S(1);
  const S step = std::exp2(std::floor(std::log2(std::sqrt(pixels / spread_samples<S>))));
  return std::isfinite(step) && step > S(1) ? static_cast<std::ptrdiff_t>(step) : 1;
}

// Scan angle, in the scanner's frame, of the ray through pixel (u, v).
template <class Camera, class S>
S scan_angle(const Camera& camera, const Mount<S>& scanner, S u, S v) noexcept {
  const Point3<S> far = pixel_to_base(camera, u, v, S(2)), near = pixel_to_base(camera, u, v, S(1));
  const Point3<S> in_scan = scanner.unrotate({far.x - near.x, far.y - near.y, far.z - near.z});
  return std::atan2(in_scan.y, in_scan.x);
}

// The laser sector: the nearest return between the scan angles of the box's
// vertical edges at its centre row, placed in the base frame, with the polar
// covariance of nearest_return_sigma (the object's returns' spread) rotated by
// the scanner's mount. Not on the ray: depth is the point's camera z-depth.
template <class Camera, class S>
Estimate<S> laser_sector_estimate(const LaserSectorParams<S>& p, const Camera& camera, const LaserScan<S>& scan,
                                  const Box<S>& box) noexcept {
  const S row = (box.y1 + box.y2) / S(2);
  const S lo = box.x1 <= box.x2 ? scan_angle(camera, p.mount, box.x2, row) : nan_v<S>;
  const S hi = scan_angle(camera, p.mount, box.x1, row);
  const SectorHit<S> hit = scan.nearest_in_sector(lo, hi);
  const SectorSpread<S> object = scan.spread_in_sector(lo, hi, hit.range + p.cluster_depth);
  const Point3<S> point = p.mount.to_base({hit.range * std::cos(hit.angle), hit.range * std::sin(hit.angle), S(0)});
  const S angle_sigma = std::fabs(scan.angle_increment) / std::sqrt(S(12));
  const NearestReturnSigma<S> sigma = nearest_return_sigma(p.range_sigma, angle_sigma, hit.range, object);
  Estimate<S> e;
  e.depth = camera.mount.from_base(point).x;
  e.xy = {point.x, point.y};
  e.cov = rotate_cov(p.mount, polar_cov(hit.range, hit.angle, sigma.range, sigma.angle));
  return e;
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
