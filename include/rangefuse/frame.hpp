// A frame of the built-in rangers, box by box: each box's ray, each ranger's
// estimates, their fusion and the rows of observations (valid, range, the
// ground position and its covariance, in the base or the world frame), with
// each row's object height, the source mask the tracker adapts its noise by,
// and the tracker's observation of a row. The engine's one-call frame
// (src/frame_engine.hpp, which the Python bindings call) and the firmware
// example both run these.
//
// Heap-free and templated on the scalar: every array is the caller's, of n
// boxes (sources: of source_count arrays of n). Reading the depth map (the
// box statistic and the spread's MAD, box_depth.hpp) and any threading are
// the caller's too: depth_map_estimates takes their results.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "rangefuse/box.hpp"
#include "rangefuse/box_depth.hpp"
#include "rangefuse/camera.hpp"
#include "rangefuse/config.hpp"
#include "rangefuse/fusion.hpp"
#include "rangefuse/rangers.hpp"
#include "rangefuse/scan.hpp"
#include "rangefuse/tracker.hpp"
#include "rangefuse/uncertainty.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

// Whether a box's ray costs undistorting it (tens of Newton solves, microseconds):
// worth spreading over threads.
template <class S>
bool locate_undistorts(const PinholeCamera<S>& camera) noexcept {
  return !camera.distortion.is_identity();
}
template <class S>
bool locate_undistorts(const FovCamera<S>&) noexcept {
  return false;
}

// rays[i] = box_ray(camera, boxes[i]) for i in [begin, end): each box's ray,
// bearing and bearing step, once per frame for every ranger and the fusion.
template <class Camera, class S>
void locate_boxes(const Camera& camera, const Box<S>* boxes, std::size_t begin, std::size_t end,
                  BoxRay<S>* rays) noexcept {
  for (std::size_t i = begin; i < end; ++i) rays[i] = box_ray(camera, boxes[i]);
}

// The size prior's estimate of each box.
template <class Camera, class S>
void size_prior_estimates(const SizePriorParams<S>& p, const Camera& camera, const Box<S>* boxes, const BoxRay<S>* rays,
                          std::size_t n, Estimate<S>* out) noexcept {
  for (std::size_t i = 0; i < n; ++i) out[i] = size_prior_estimate(p, camera, boxes[i], rays[i]);
}

// The depth map's estimate of each box from what box_depth read there: the
// statistic `stat`'s value z[i] over counts[i] valid pixels (negative: none)
// and the MAD of its spread samples, mad[i] (NaN: none).
template <class Camera, class S>
void depth_map_estimates(const DepthMapNoise<S>& p, Statistic stat, const Camera& camera, const Box<S>* boxes,
                         const BoxRay<S>* rays, const S* z, const S* mad, const std::int64_t* counts, std::size_t n,
                         Estimate<S>* out) noexcept {
  const S inefficiency = statistic_inefficiency<S>(stat);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t valid = counts[i] > 0 ? static_cast<std::size_t>(counts[i]) : 0;
    const S samples = statistic_samples<S>(stat, valid);
    out[i] = depth_map_estimate(p, camera.mount, boxes[i], rays[i], z[i], mad[i], samples, inefficiency);
  }
}

// The step of each box's spread grid (spread_step) on a map whose boxes are
// in a frame of boxes_width x boxes_height px, the map holding map_share of
// that frame's pixels, for the centred roi of each box that is read (the
// options' roi, in (0, 1]).
template <class S>
void spread_steps(const Box<S>* boxes, std::size_t n, S boxes_width, S boxes_height, S map_share, S roi,
                  std::ptrdiff_t* steps) noexcept {
  for (std::size_t i = 0; i < n; ++i)
    steps[i] = spread_step(roi_of(boxes[i], roi), boxes_width, boxes_height, map_share);
}

// The laser sector's estimate of each box.
template <class Camera, class S>
void laser_sector_estimates(const LaserSectorParams<S>& p, const Camera& camera, const LaserScan<S>& scan,
                            const Box<S>* boxes, std::size_t n, Estimate<S>* out) noexcept {
  for (std::size_t i = 0; i < n; ++i) out[i] = laser_sector_estimate(p, camera, scan, boxes[i]);
}

// out[i] = the gated fusion of sources[k][i] over the source_count sources,
// each box's point on its own ray (sources past max_fusion_sources are
// ignored, as fuse ignores them).
template <class Camera, class S>
void fuse_boxes(const Camera& camera, const FusionGate<S>& gate, const Estimate<S>* const* sources,
                std::size_t source_count, const BoxRay<S>* rays, std::size_t n, Fused<S>* out) noexcept {
  Estimate<S> row[max_fusion_sources];
  const std::size_t count = source_count < max_fusion_sources ? source_count : max_fusion_sources;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < count; ++k) row[k] = sources[k][i];
    const BoxRay<S>& ray = rays[i];
    out[i] = fuse(row, count, gate, ray, [&](S z) { return ray_point(camera.mount, ray, z); });
  }
}

// A fused row's sources as the frame names them: bit j of the fusion's mask
// (the j-th ranger that had data) becomes bit positions[j].
inline std::int64_t frame_sources(std::uint32_t fused_mask, const int* positions, std::size_t count) noexcept {
  std::int64_t sources = 0;
  for (std::size_t j = 0; j < count; ++j) sources |= std::int64_t{(fused_mask >> j) & 1u} << positions[j];
  return sources;
}

// Whether a row-major 2x2 covariance is symmetric (to a relative 1e-9 in
// double, 1e-5 in float) and positive definite; scaled, so nothing overflows.
template <class S>
bool symmetric_positive_definite(const S* cov) noexcept {
  const S tolerance = std::numeric_limits<S>::digits > 30 ? S(1e-9) : S(1e-5);
  const S xx = cov[0], yy = cov[3], scale = std::fabs(xx) > std::fabs(yy) ? std::fabs(xx) : std::fabs(yy);
  if (!(xx > S(0) && yy > S(0) && std::isfinite(scale))) return false;
  if (!(std::fabs(cov[1] - cov[2]) <= tolerance * scale)) return false;
  const S a = xx / scale, b = (cov[1] + cov[2]) / (S(2) * scale), c = yy / scale;
  return a * c - b * b > S(0);
}

// One row of observations: z-depth and bearing as measured, and, when valid,
// the range, the ground position and its covariance; NaN otherwise.
template <class S>
struct ObservationRow {
  S depth, bearing, range, x, y;
  Cov2<S> cov;
  bool valid;
};

// The row, valid when z > 0, every value is finite and cov_ok.
template <class S>
ObservationRow<S> checked_row(S z, S bearing, const Point2<S>& xy, const Cov2<S>& cov, bool cov_ok) noexcept {
  const S range = z / std::cos(bearing);
  const bool ok = std::isfinite(z) && z > S(0) && std::isfinite(bearing) && std::isfinite(xy.x) &&
                  std::isfinite(xy.y) && std::isfinite(range) && cov_ok;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  if (!ok) return {z, bearing, nan, nan, nan, {nan, nan, nan}, false};
  return {z, bearing, range, xy.x, xy.y, cov, true};
}

// Whether cov is a covariance a row may carry: symmetric positive definite
// (an all-zero one, underflowed from sigmas of 1e-300, is not).
template <class S>
bool usable_covariance(const Cov2<S>& cov) noexcept {
  const S c[4] = {cov.xx, cov.xy, cov.xy, cov.yy};
  return symmetric_positive_definite(c);
}

// The row of a ground position and covariance. It is valid when z > 0, every
// value (the range z / cos(bearing) included) is finite, never inf, and the
// covariance is positive definite; otherwise its range, position and
// covariance are NaN.
template <class S>
ObservationRow<S> observation_row(S z, S bearing, const Point2<S>& xy, const Cov2<S>& cov) noexcept {
  return checked_row(z, bearing, xy, cov, usable_covariance(cov));
}

// The row of a ground position that comes without a covariance (a ranger of
// the user's that has no noise model): valid on its values alone, cov NaN.
template <class S>
ObservationRow<S> observation_row(S z, S bearing, const Point2<S>& xy) noexcept {
  const S nan = std::numeric_limits<S>::quiet_NaN();
  return checked_row(z, bearing, xy, Cov2<S>{nan, nan, nan}, true);
}

// A valid row's position and covariance in the world frame of `pose` (a
// Pose2D or Pose3D of the base, uncertainty.hpp), the pose's own covariance
// included; an invalid row is left as it is. The row is checked again in the
// world frame, as observation_row checks it: a pose far away (4e175 m) or a
// pose covariance of 1e308 makes it invalid, never a valid row with an inf or
// NaN covariance.
template <class Pose, class S>
void row_to_world(const Pose& pose, ObservationRow<S>* row) noexcept {
  if (!row->valid) return;
  const Point2<S> base{row->x, row->y};
  const Point2<S> world = pose.to_world(base);
  *row = observation_row(row->depth, row->bearing, world, pose.to_world(base, row->cov));
}

// A row's bias (the part of its covariance repeated every frame) in the world
// frame of `pose`, at the row's base-frame position: turned with the base
// frame, R B R^T, without the pose's own covariance, which row_to_world gives
// the row.
template <class Pose, class S>
Cov2<S> bias_to_world(const Pose& pose, const Point2<S>& base, const Cov2<S>& bias) noexcept {
  Pose exact = pose;
  for (S& c : exact.cov) c = S(0);
  return exact.to_world(base, bias);
}

// The physical height of a valid row's object (rangers.hpp, object_height)
// from its ideal box, at the default box noise, with the row's range variance
// the major eigenvalue of its ground covariance (the line of sight).
template <class Camera, class S>
ObjectHeight<S> row_height(const Camera& camera, const Box<S>& ideal, const ObservationRow<S>& row) noexcept {
  return object_height(ideal.height(), row.depth, row.range, major_variance(row.cov), focal_y(camera),
                       default_pixel_sigma<S>, default_box_sigma<S>);
}

// The tracker's observation at (x, y) with the row-major covariance cov (null:
// none) from noise source `source`: cov when it is symmetric positive
// definite, else fallback_variance on both axes (never a covariance the
// filter cannot invert), with the row-major bias (null: none), the part of cov
// repeated in every frame (Estimate::bias), kept only with cov itself. A
// non-finite position is kept: the tracker skips it.
template <class S>
PositionObservation<S> tracker_observation(S x, S y, const S* cov, const S* bias, std::uint32_t source,
                                           S fallback_variance) noexcept {
  if (!(cov && symmetric_positive_definite(cov))) return {x, y, fallback_variance, S(0), fallback_variance, source};
  PositionObservation<S> z{x, y, cov[0], (cov[1] + cov[2]) / S(2), cov[3], source};
  if (bias) z.bias_xx = bias[0], z.bias_xy = (bias[1] + bias[2]) / S(2), z.bias_yy = bias[3];
  return z;
}

// As above, without a bias.
template <class S>
PositionObservation<S> tracker_observation(S x, S y, const S* cov, std::uint32_t source, S fallback_variance) noexcept {
  return tracker_observation(x, y, cov, static_cast<const S*>(nullptr), source, fallback_variance);
}

// The tracker's observation of a row (invalid rows are NaN: not tracked).
template <class S>
PositionObservation<S> tracker_observation(const ObservationRow<S>& row, std::uint32_t source,
                                           S fallback_variance) noexcept {
  const S cov[4] = {row.cov.xx, row.cov.xy, row.cov.xy, row.cov.yy};
  return tracker_observation(row.x, row.y, cov, source, fallback_variance);
}

// The tracker's observation of a row and its bias (a fusion's Fused::bias, in the row's frame).
template <class S>
PositionObservation<S> tracker_observation(const ObservationRow<S>& row, const Cov2<S>& bias, std::uint32_t source,
                                           S fallback_variance) noexcept {
  const S cov[4] = {row.cov.xx, row.cov.xy, row.cov.xy, row.cov.yy};
  const S shared[4] = {bias.xx, bias.xy, bias.xy, bias.yy};
  return tracker_observation(row.x, row.y, cov, shared, source, fallback_variance);
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
