// Trajectory smoothing by polynomial regression (Trajectories paper, section 6.3,
// Tables 3-5). Samples with a NaN time or coordinate (missed detections) are
// skipped, not propagated.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "rangefuse/config.hpp"
#include "rangefuse/fit.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

enum class TrajectoryMode : std::uint8_t {
  parametric,  // x(t) and y(t)
  y_of_x,      // y(x), as the Trajectories paper fits its tracks
};

template <class T>
struct TrajectoryFit {
  TrajectoryMode mode{TrajectoryMode::parametric};
  Polynomial<T> first;   // x(t), or y(x) in y_of_x mode
  Polynomial<T> second;  // y(t); unused in y_of_x mode
};

namespace detail {

// Cross-validation folds for automatic degrees (fewer on short tracks, so no
// fold is empty).
constexpr std::size_t trajectory_folds = 5;

// The automatic degree of a short or awkward track: select_degree with
// min(5, n) folds from 3 points on; when that cannot choose (too few points for
// the method), a line through 2 or more distinct samples, else a constant.
template <class T>
int auto_degree(const std::vector<T>& a, const std::vector<T>& b, int max_degree, DegreeMethod method) {
  const std::size_t n = a.size();
  int degree = -1;
  if (n >= 3) {
    const int folds = static_cast<int>(std::min(trajectory_folds, n));
    if (select_degree<T>(a.data(), b.data(), n, max_degree, method, folds, &degree) == Status::ok) return degree;
  }
  const std::size_t distinct = distinct_x<T>(a.data(), b.data(), nullptr, n, 2);
  return std::min(max_degree, distinct >= 2 ? 1 : 0);
}

template <class T>
Status fit_axis(const std::vector<T>& a, const std::vector<T>& b, int degree, int max_degree, DegreeMethod method,
                Polynomial<T>* out) {
  if (degree < 0) degree = auto_degree(a, b, std::max(max_degree, 0), method);
  return fit_polynomial<T>(a.data(), b.data(), nullptr, a.size(), degree, out);
}

}  // namespace detail

// degree < 0 selects each axis's degree with select_degree(max_degree, method),
// falling back on short tracks as auto_degree says.
template <class T>
Status fit_trajectory(const T* t, const T* x, const T* y, std::size_t n, int degree, TrajectoryMode mode,
                      int max_degree, DegreeMethod method, TrajectoryFit<T>* out) {
  std::vector<T> tt, xx, yy;
  for (std::size_t i = 0; i < n; ++i) {
    const bool seen =
        std::isfinite(x[i]) && std::isfinite(y[i]) && (mode == TrajectoryMode::y_of_x || std::isfinite(t[i]));
    if (seen) tt.push_back(t ? t[i] : T(0)), xx.push_back(x[i]), yy.push_back(y[i]);
  }
  if (xx.empty()) return Status::too_few_points;
  out->mode = mode;
  if (mode == TrajectoryMode::y_of_x) return detail::fit_axis(xx, yy, degree, max_degree, method, &out->first);
  const Status s = detail::fit_axis(tt, xx, degree, max_degree, method, &out->first);
  if (s != Status::ok) return s;
  return detail::fit_axis(tt, yy, degree, max_degree, method, &out->second);
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
