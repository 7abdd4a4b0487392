// 2D LIDAR scans with the meaning of ROS sensor_msgs/LaserScan: beam i points at
// angle_min + i * angle_increment (radians, counter-clockwise, 0 = forward) and is
// valid when its range is finite and range_min <= r <= range_max.
#pragma once

#include <cstddef>

#include "rangefuse/polar.hpp"

namespace rangefuse {

// The nearest valid return in a sector; NaN range and angle and index -1 if none.
template <class T>
struct SectorHit {
  T range;
  T angle;
  std::ptrdiff_t index;
};

// A non-owning view of one scan. The caller keeps `ranges` alive.
template <class T>
struct LaserScan {
  const T* ranges{nullptr};
  std::size_t count{0};
  T angle_min{}, angle_increment{}, range_min{}, range_max{};

  static Result<LaserScan> create(const T* ranges, std::size_t count, T angle_min, T angle_increment,
                                  T range_min = T(0), T range_max = std::numeric_limits<T>::infinity()) noexcept {
    if (!std::isfinite(angle_min)) return {{}, Status::invalid_angle_min};
    if (!is_positive_finite(angle_increment)) return {{}, Status::invalid_angle_increment};
    if (!(std::isfinite(range_min) && range_min >= T(0))) return {{}, Status::invalid_range_min};
    if (std::isnan(range_max) || !(range_max > T(0))) return {{}, Status::invalid_range_max};
    if (!(range_min < range_max)) return {{}, Status::inverted_range_limits};
    return {{ranges, count, angle_min, angle_increment, range_min, range_max}, Status::ok};
  }

  // The Hokuyo UTM-30LX layout of the Trajectories paper, eq. 9: 1080 beams of
  // 0.25 deg over 270 deg, alpha(value) = (-135 + value / 1080 * 270) deg for
  // value = 1..1080, so beam i = value - 1 sits at -134.75 + 0.25 i degrees.
  static constexpr std::size_t hokuyo_beams = 1080;

  static Result<LaserScan> hokuyo_utm30lx(const T* ranges, std::size_t count, T range_min = T(0),
                                          T range_max = std::numeric_limits<T>::infinity()) noexcept {
    if (count != hokuyo_beams) return {{}, Status::invalid_beam_count};
    return create(ranges, count, deg_to_rad(T(-134.75)), deg_to_rad(T(0.25)), range_min, range_max);
  }

  T angle(std::size_t i) const noexcept { return angle_min + static_cast<T>(i) * angle_increment; }
  T angle_max() const noexcept { return count == 0 ? angle_min : angle(count - 1); }

  bool is_valid(std::size_t i) const noexcept {
    const T r = ranges[i];
    return std::isfinite(r) && r >= range_min && r <= range_max;
  }

  // Beam i in the scan's own frame; NaN for an invalid beam.
  Point2<T> point(std::size_t i) const noexcept {
    if (!is_valid(i)) return {nan_v<T>, nan_v<T>};
    return polar_to_cartesian(ranges[i], angle(i));
  }

  // Index of the beam nearest to `angle_rad` (each beam covers +-increment/2);
  // -1 outside the scan or for NaN.
  std::ptrdiff_t beam_index(T angle_rad) const noexcept {
    const T position = std::floor((angle_rad - angle_min) / angle_increment + T(0.5));
    if (!(position >= T(0) && position < static_cast<T>(count))) return -1;
    return static_cast<std::ptrdiff_t>(position);
  }

  // Minimum valid range over the beams whose angle lies in [angle_lo, angle_hi]
  // (Trajectories paper: the nearest object at an angle). Ties keep the lower angle.
  SectorHit<T> nearest_in_sector(T angle_lo, T angle_hi) const noexcept {
    SectorHit<T> best{nan_v<T>, nan_v<T>, -1};
    if (!(angle_lo <= angle_hi) || count == 0) return best;
    const std::size_t begin = first_beam_at_or_after(angle_lo);
    for (std::size_t i = begin; i < count && angle(i) <= angle_hi; ++i) {
      if (is_valid(i) && !(ranges[i] >= best.range)) best = {ranges[i], angle(i), static_cast<std::ptrdiff_t>(i)};
    }
    return best;
  }

 private:
  // Smallest i with angle(i) >= a, or count; exact with respect to angle(i).
  std::size_t first_beam_at_or_after(T a) const noexcept {
    const T guess = std::ceil((a - angle_min) / angle_increment);
    if (!(guess > T(0))) return 0;
    if (guess >= static_cast<T>(count)) return count;
    std::size_t i = static_cast<std::size_t>(guess);
    while (i > 0 && angle(i - 1) >= a) --i;
    while (i < count && angle(i) < a) ++i;
    return i;
  }
};

}  // namespace rangefuse
