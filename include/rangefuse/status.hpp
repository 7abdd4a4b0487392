// Status codes and numeric helpers shared by every core header.
// Firmware-safe: no exceptions, no RTTI, no heap, no iostream.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "rangefuse/config.hpp"

// Debug check of a documented precondition. Compiled out by RANGEFUSE_NO_DEBUG
// or NDEBUG; a project may define its own RANGEFUSE_ASSERT(condition) instead.
#ifndef RANGEFUSE_ASSERT
#if defined(RANGEFUSE_NO_DEBUG) || defined(NDEBUG)
#define RANGEFUSE_ASSERT(condition) ((void)0)
#else
#include <cassert>
#define RANGEFUSE_ASSERT(condition) assert(condition)
#endif
#endif

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

// Why a constructor or a checked call refused its arguments. Values (a box, a
// range) that are merely invalid give NaN instead; a Status is for arguments
// that make the whole call meaningless.
enum class Status : std::uint8_t {
  ok = 0,
  invalid_width,
  invalid_height,
  invalid_hfov,
  invalid_vfov,
  invalid_fx,
  invalid_fy,
  invalid_cx,
  invalid_cy,
  invalid_matrix,
  invalid_k1,
  invalid_k2,
  invalid_k3,
  invalid_focal,
  invalid_baseline,
  invalid_min_depth,
  invalid_max_depth,
  inverted_depth_range,
  invalid_factor,
  invalid_from_size,
  invalid_to_size,
  invalid_angle_min,
  invalid_angle_increment,
  invalid_range_min,
  invalid_range_max,
  inverted_range_limits,
  invalid_beam_count,
  inverted_sector,
  invalid_image,
  invalid_q,
  invalid_trim,
  invalid_bin_width,
  missing_bin_width,
  invalid_shrink,
  invalid_weights,
  invalid_valid_limits,
  inverted_valid_limits,
  invalid_scale,
  invalid_boxes_size,
  invalid_statistic,
  scratch_too_small,
  invalid_window,
  singular_fit,
  too_few_points,
  length_mismatch,
  negative_degree,
  degree_too_high,
  negative_weight,
  degenerate_fit,
  invalid_distortion,
  invalid_distortion_count,
  invalid_mount,
  invalid_cost,
  infeasible_assignment,
  invalid_tracker_options,
  too_many_observations,
  invalid_time,
  invalid_gate,
  too_many_sources,
  invalid_tracker_state,
  invalid_pose,
  too_late,
  invalid_roi,
};

// A message that names the argument and says what a valid value is.
constexpr const char* status_message(Status status) noexcept {
  switch (status) {
    case Status::ok:
      return "ok";
    case Status::invalid_width:
      return "width must be a finite number of pixels > 0";
    case Status::invalid_height:
      return "height must be a finite number of pixels > 0";
    case Status::invalid_hfov:
      return "hfov_deg must be finite and strictly between 0 and 180 degrees (hfov in (0, pi) radians)";
    case Status::invalid_vfov:
      return "vfov_deg must be finite and strictly between 0 and 180 degrees (vfov in (0, pi) radians), "
             "or not given (NaN) to derive it from hfov and the aspect ratio";
    case Status::invalid_distortion:
      return "distortion coefficients must be finite, and given with a model (plumb_bob, rational_polynomial or "
             "equidistant)";
    case Status::invalid_distortion_count:
      return "dist has the wrong number of coefficients for its model: plumb_bob takes 4 or 5 (k1, k2, p1, p2[, k3]), "
             "rational_polynomial 8 (k1, k2, p1, p2, k3, k4, k5, k6), equidistant 4 (k1, k2, k3, k4)";
    case Status::invalid_cost:
      return "cost must not hold NaN, nor -inf (+inf when maximising): +inf forbids a pair";
    case Status::infeasible_assignment:
      return "cost is infeasible: the allowed (finite) pairs cannot pair every row of the shorter side";
    case Status::invalid_tracker_options:
      return "tracker options: accel_sigma and initial_speed_sigma in (0, 1e6], gate_probability in (0, 1), "
             "max_distance > 0, n_init >= 1, max_missed >= 0, tentative_misses >= 0, manoeuvre_sigma in [0, 1e6] "
             "(0: no IMM), manoeuvre_rate finite and > 0, noise_window >= 1, noise_scale_min <= 1 <= noise_scale_max "
             "(the sigmas at most 1e3 in float)";
    case Status::too_many_observations:
      return "more observations than the tracker's MaxObservations in one update";
    case Status::invalid_time:
      return "t must be finite and not earlier than the previous update's";
    case Status::invalid_gate:
      return "gate must be a probability in (0, 1), e.g. 0.997";
    case Status::too_many_sources:
      return "a fusion takes at most 8 rangers";
    case Status::invalid_tracker_state:
      return "tracker state: at most capacity tracks with distinct ids below next_id, states 0-2, a finite time";
    case Status::too_late:
      return "t is earlier than the last update's by more than max_delay, or than the updates kept to re-filter: "
             "refused and counted";
    case Status::invalid_pose:
      return "pose: its position and angles (radians) must be finite, and cov a symmetric covariance with finite "
             "entries and a non-negative diagonal: 3x3 of (x, y, yaw) for a Pose2D, 6x6 of (x, y, z, roll, pitch, "
             "yaw) for a Pose3D";
    case Status::invalid_mount:
      return "a mount's x, y, z (position) and roll, pitch, yaw (radians) must be finite";
    case Status::invalid_fx:
      return "fx (K[0, 0]) must be a finite focal length in pixels > 0";
    case Status::invalid_fy:
      return "fy (K[1, 1]) must be a finite focal length in pixels > 0";
    case Status::invalid_cx:
      return "cx (K[0, 2]) must be a finite pixel coordinate";
    case Status::invalid_cy:
      return "cy (K[1, 2]) must be a finite pixel coordinate";
    case Status::invalid_matrix:
      return "K must be a 3x3 intrinsic matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] with zero skew";
    case Status::invalid_k1:
      return "k1 (the image centre column, px) must be finite";
    case Status::invalid_k2:
      return "k2 (distance times box height) must be finite and > 0";
    case Status::invalid_k3:
      return "k3 (a focal length in pixels) must be finite and > 0";
    case Status::invalid_focal:
      return "focal_px must be a finite focal length in pixels > 0";
    case Status::invalid_baseline:
      return "baseline must be finite and > 0";
    case Status::invalid_min_depth:
      return "min_depth must be finite and > 0";
    case Status::invalid_max_depth:
      return "max_depth must be finite and > 0";
    case Status::inverted_depth_range:
      return "min_depth must be smaller than max_depth";
    case Status::invalid_factor:
      return "factor must be finite and > 0 (1 keeps the box, 0.5 halves each side)";
    case Status::invalid_from_size:
      return "from_size must be (width, height) with finite sizes > 0";
    case Status::invalid_to_size:
      return "to_size must be (width, height) with finite sizes > 0";
    case Status::invalid_angle_min:
      return "angle_min must be a finite angle in radians";
    case Status::invalid_angle_increment:
      return "angle_increment must be finite and non-zero radians (> 0 counter-clockwise, < 0 clockwise)";
    case Status::invalid_range_min:
      return "range_min must be finite and >= 0";
    case Status::invalid_range_max:
      return "range_max must be > 0 (inf allowed) and not NaN";
    case Status::inverted_range_limits:
      return "range_min must be smaller than range_max";
    case Status::invalid_beam_count:
      return "ranges has the wrong number of beams for this scan layout";
    case Status::inverted_sector:
      return "angle_lo must be <= angle_hi (both in radians, scan frame)";
    case Status::invalid_image:
      return "depth must be a 2D image with rows, cols >= 0 and a data pointer when it holds pixels";
    case Status::invalid_q:
      return "q must be a percentile in [0, 100]; it is required for stat='percentile'";
    case Status::invalid_trim:
      return "q must be the percent cut from each end, in [0, 50]; it is required for stat='trimmed_mean'";
    case Status::invalid_bin_width:
      return "bin_width must be finite and > 0, in the depth map's units";
    case Status::missing_bin_width:
      return "bin_width is required for stat='mode' on a float depth map (bin k is [k*bin_width, (k+1)*bin_width))";
    case Status::invalid_shrink:
      return "shrink must be in (0, 1] (side ratio of the inner box); it is required for stat='weighted'";
    case Status::invalid_weights:
      return "inner_weight and outer_weight must be finite, >= 0 and not both 0";
    case Status::invalid_valid_limits:
      return "valid_min and valid_max must not be NaN (leave a limit out, or +-inf, for none)";
    case Status::inverted_valid_limits:
      return "valid_min must be <= valid_max";
    case Status::invalid_scale:
      return "scale must be finite and > 0 (e.g. 0.001 for a map in millimetres)";
    case Status::invalid_boxes_size:
      return "boxes_size must be (width, height) of the boxes' image, finite and > 0";
    case Status::invalid_roi:
      return "roi must be in (0, 1]: the side ratio of the centred part of each box that is read (1: the whole box)";
    case Status::invalid_statistic:
      return "stat is not one of the box_depth statistics (rangefuse::statistic_rows)";
    case Status::invalid_window:
      return "the x window must be finite with x_min < x_max";
    case Status::singular_fit:
      return "the fit is singular: add points spread over the window (at least degree + 1 distinct x values)";
    case Status::too_few_points:
      return "too few valid points to fit: NaN and excluded pairs do not count";
    case Status::length_mismatch:
      return "the inputs must have the same length";
    case Status::negative_degree:
      return "degree must be >= 0";
    case Status::degree_too_high:
      return "degree must be smaller than the number of distinct finite x values; lower the degree or add points";
    case Status::negative_weight:
      return "weights must be finite and >= 0";
    case Status::degenerate_fit:
      return "the points are degenerate for this fit (e.g. every x equal)";
    case Status::scratch_too_small:
      return "the scratch buffer is smaller than box_depth_scratch_size() asks for";
  }
  return "unknown status";
}

// A value with the status of the call that made it; `value` is meaningful only
// when ok().
template <class V>
struct Result {
  V value{};
  Status status{Status::ok};
  constexpr bool ok() const noexcept { return status == Status::ok; }
};

template <class T>
constexpr T nan_v = std::numeric_limits<T>::quiet_NaN();

template <class T>
constexpr T pi_v = T(3.141592653589793238462643383279502884L);

template <class T>
constexpr T deg_to_rad(T degrees) noexcept {
  return degrees * (pi_v<T> / T(180));
}

template <class T>
constexpr T rad_to_deg(T radians) noexcept {
  return radians * (T(180) / pi_v<T>);
}

template <class T>
inline bool is_positive_finite(T value) noexcept {
  return std::isfinite(value) && value > T(0);
}

// A result that overflowed is not representable: NaN, never inf.
template <class T>
inline T finite_or_nan(T value) noexcept {
  return std::isinf(value) ? nan_v<T> : value;
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
