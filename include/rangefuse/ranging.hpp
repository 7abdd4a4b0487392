// Ranging from box size, inverse pixel projection, stereo and Monodepth2.
// Distances are in the caller's unit. Invalid values give NaN, never inf.
#pragma once

#include "rangefuse/box.hpp"
#include "rangefuse/config.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

// One-shot focal calibration (Trajectories paper, eq. 2): f = D * w_ref / W, in
// pixels. NaN unless every argument is finite and > 0.
template <class T>
T focal_from_reference(T distance, T real_size, T pixel_size) noexcept {
  if (!is_positive_finite(distance) || !is_positive_finite(real_size) || !is_positive_finite(pixel_size)) {
    return nan_v<T>;
  }
  return finite_or_nan(distance * pixel_size / real_size);
}

// Triangle similarity (Trajectories paper, eqs. 1 and 3): d = f * W / w. With an
// upright object's height and fy this is the z-depth, not the slant range.
// NaN unless every argument is finite and > 0.
template <class T>
T distance_from_size(T focal_px, T real_size, T pixel_size) noexcept {
  if (!is_positive_finite(focal_px) || !is_positive_finite(real_size) || !is_positive_finite(pixel_size)) {
    return nan_v<T>;
  }
  return finite_or_nan(focal_px * real_size / pixel_size);
}

// Inverse pixel projection (FPV-to-BEV paper, eqs. 1-4). Eq. 4 is read as
// lateral = forward * x / k3 (see docs/methods.md), so diagonal^2 = forward^2 + lateral^2
// and bearing = atan(x / k3). Lateral is positive to the right, like bearing.
// The published constants (Pixel 3a) give distances in feet.
template <class T>
struct InversePixelProjection {
  T k1{800}, k2{7500}, k3{1300};

  static Result<InversePixelProjection> create(T k1, T k2, T k3) noexcept {
    if (!std::isfinite(k1)) return {{}, Status::invalid_k1};
    if (!is_positive_finite(k2)) return {{}, Status::invalid_k2};
    if (!is_positive_finite(k3)) return {{}, Status::invalid_k3};
    return {{k1, k2, k3}, Status::ok};
  }

  // Eq. 1: horizontal pixel offset of the box centre from k1.
  T offset(const Box<T>& box) const noexcept { return box.center_x() - k1; }

  // Eq. 2: straight-line distance k2 / (y2 - y1); NaN for y2 <= y1 or NaN input.
  T diagonal(const Box<T>& box) const noexcept {
    const T h = box.height();
    if (!(h > T(0)) || !std::isfinite(box.x1) || !std::isfinite(box.x2) || !std::isfinite(h)) return nan_v<T>;
    return finite_or_nan(k2 / h);
  }

  // Eq. 3: forward = diagonal / sqrt(1 + (x / k3)^2).
  T forward(const Box<T>& box) const noexcept {
    const T ratio = offset(box) / k3;
    return diagonal(box) / std::sqrt(T(1) + ratio * ratio);
  }

  // Eq. 4, corrected: lateral = forward * x / k3.
  T lateral(const Box<T>& box) const noexcept { return finite_or_nan(forward(box) * offset(box) / k3); }

  // atan(x / k3), radians, positive right; NaN where the box has no distance.
  T bearing(const Box<T>& box) const noexcept {
    if (std::isnan(diagonal(box))) return nan_v<T>;
    return std::atan(offset(box) / k3);
  }
};

// Least-squares calibration of the constants from measured boxes (FPV-to-BEV
// paper, "statistical estimation of the homogeneity matrix constants").
// k2 minimises sum (d_i - k2 / h_i)^2, so k2 = sum(d_i / h_i) / sum(1 / h_i^2).
// With lateral truths, tan(bearing_i) = lateral_i / forward_i = (cx_i - k1) / k3
// is a line in the box centre cx_i; its least-squares slope a and intercept b
// give k3 = 1 / a and k1 = -b / a. Without them k1 and k3 are kept as given.
// Pairs with a NaN, a box height <= 0 or |lateral| >= diagonal are skipped.
template <class T>
Result<InversePixelProjection<T>> fit_inverse_pixel_projection(const Box<T>* boxes, const T* diagonal, const T* lateral,
                                                               std::size_t n, T k1, T k3) noexcept {
  T s_dh = 0, s_hh = 0, s_c = 0, s_t = 0, s_cc = 0, s_ct = 0, m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const T h = boxes[i].height(), d = diagonal[i];
    if (!(h > T(0)) || !std::isfinite(h) || !is_positive_finite(d) || !std::isfinite(boxes[i].center_x())) continue;
    s_dh += d / h, s_hh += T(1) / (h * h);
    if (lateral == nullptr || !std::isfinite(lateral[i]) || !(std::fabs(lateral[i]) < d)) continue;
    const T cx = boxes[i].center_x(), tangent = lateral[i] / std::sqrt(d * d - lateral[i] * lateral[i]);
    s_c += cx, s_t += tangent, s_cc += cx * cx, s_ct += cx * tangent, m += T(1);
  }
  if (!(s_hh > T(0))) return {{}, Status::too_few_points};
  const T k2 = s_dh / s_hh;
  if (lateral != nullptr) {
    if (m < T(2)) return {{}, Status::too_few_points};
    const T var = s_cc - s_c * s_c / m, cov = s_ct - s_c * s_t / m;
    if (!(var > T(0)) || !(cov != T(0))) return {{}, Status::singular_fit};
    const T slope = cov / var, intercept = (s_t - slope * s_c) / m;
    k3 = T(1) / slope, k1 = -intercept / slope;
  }
  return InversePixelProjection<T>::create(k1, k2, k3);
}

template <class T>
Status check_stereo(T focal_px, T baseline) noexcept {
  if (!is_positive_finite(focal_px)) return Status::invalid_focal;
  if (!is_positive_finite(baseline)) return Status::invalid_baseline;
  return Status::ok;
}

// Stereo depth (UGV thesis 2.4): Z = f * b / (d + doffs), with doffs the
// disparity offset between the two principal points (Middlebury's calib.txt
// doffs = cx1 - cx0; 0 for rectified pairs with a shared principal point). A
// disparity d <= 0 or not finite (a matcher's "invalid", e.g. SGBM's -1) gives
// NaN before the offset is added, so no invalid pixel becomes a valid depth;
// so does a non-positive d + doffs.
// Precondition: check_stereo(focal_px, baseline) == Status::ok and doffs finite.
template <class T>
T depth_from_disparity(T disparity, T focal_px, T baseline, T doffs = T(0)) noexcept {
  RANGEFUSE_ASSERT(check_stereo(focal_px, baseline) == Status::ok);
  if (!is_positive_finite(disparity)) return nan_v<T>;
  const T shifted = disparity + doffs;
  if (!is_positive_finite(shifted)) return nan_v<T>;
  return finite_or_nan(focal_px * baseline / shifted);
}

template <class T>
Status check_depth_range(T min_depth, T max_depth) noexcept {
  if (!is_positive_finite(min_depth)) return Status::invalid_min_depth;
  if (!is_positive_finite(max_depth)) return Status::invalid_max_depth;
  if (!(min_depth < max_depth)) return Status::inverted_depth_range;
  return Status::ok;
}

// Monodepth2's disp_to_depth (Monodepth thesis eq. 3.7): with min_disp = 1/max_depth
// and max_disp = 1/min_depth, depth = 1 / (min_disp + (max_disp - min_disp) * sigmoid).
// NaN for a sigmoid outside [0, 1]. Precondition: check_depth_range(...) == ok.
template <class T>
T disp_to_depth(T sigmoid, T min_depth = T(0.1), T max_depth = T(100)) noexcept {
  RANGEFUSE_ASSERT(check_depth_range(min_depth, max_depth) == Status::ok);
  if (!(sigmoid >= T(0) && sigmoid <= T(1))) return nan_v<T>;
  const T min_disp = T(1) / max_depth;
  const T max_disp = T(1) / min_depth;
  return T(1) / (min_disp + (max_disp - min_disp) * sigmoid);
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
