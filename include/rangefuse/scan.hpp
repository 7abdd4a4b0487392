// 2D LIDAR scans with the meaning of ROS sensor_msgs/LaserScan: beam i points at
// angle_min + i * angle_increment (radians, counter-clockwise, 0 = forward; a
// negative increment is a clockwise scan) and is valid when its range is finite
// and range_min <= r < range_max, as ROS laser_geometry's projectLaser keeps
// it (REP-117: r = range_max means "no return").
#pragma once

#include <cstddef>

#include "rangefuse/config.hpp"
#include "rangefuse/polar.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

// The nearest valid return in a sector; NaN range and angle and index -1 if none.
template <class T>
struct SectorHit {
  T range;
  T angle;
  std::ptrdiff_t index;
};

// A non-owning view of one scan. The caller keeps `ranges` alive.
template <class T>
struct SectorSpread {
  std::size_t count;
  T mean_range, angle_sd;  // NaN without returns; angle_sd the population standard deviation
};

template <class T>
struct LaserScan {
  const T* ranges{nullptr};
  std::size_t count{0};
  T angle_min{}, angle_increment{}, range_min{}, range_max{};

  static Result<LaserScan> create(const T* ranges, std::size_t count, T angle_min, T angle_increment,
                                  T range_min = T(0), T range_max = std::numeric_limits<T>::infinity()) noexcept {
    if (!std::isfinite(angle_min)) return {{}, Status::invalid_angle_min};
    if (!(std::isfinite(angle_increment) && angle_increment != T(0))) return {{}, Status::invalid_angle_increment};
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
    return std::isfinite(r) && r >= range_min && r < range_max;
  }

  // Beam i in the scan's own frame; NaN for an invalid beam.
  Point2<T> point(std::size_t i) const noexcept {
    if (!is_valid(i)) return {nan_v<T>, nan_v<T>};
    return polar_to_cartesian(ranges[i], angle(i));
  }

  // Index of the beam nearest to `angle_rad` (each beam covers +-increment/2),
  // with angles equal modulo 2 pi treated as one; -1 outside the scan or for NaN.
  std::ptrdiff_t beam_index(T angle_rad) const noexcept {
    if (!std::isfinite(angle_rad) || count == 0) return -1;
    const T turn = T(2) * pi_v<T>;
    const T centre = (angle_min + angle_max()) / T(2);
    const T a = angle_rad - turn * std::round((angle_rad - centre) / turn);  // nearest to the scan's middle
    const T position = std::floor((a - angle_min) / angle_increment + T(0.5));
    if (!(position >= T(0) && position < static_cast<T>(count))) return -1;
    return static_cast<std::ptrdiff_t>(position);
  }

  // Minimum valid range over the beams in the sector swept counter-clockwise
  // from angle_lo to angle_hi (Trajectories paper: the nearest object at an
  // angle). Angles are modulo 2 pi, so a sector may cross the +-pi seam: (3.0,
  // -3.0) is the 0.28 rad sector through pi, and angle_lo > angle_hi always
  // means such a wrap. Ties keep the beam nearest to angle_lo counter-clockwise.
  // The hit's angle is the beam's own angle(i).
  SectorHit<T> nearest_in_sector(T angle_lo, T angle_hi) const noexcept {
    Nearest best;
    for_each_in_sector(angle_lo, angle_hi, [&](std::size_t i, T start) { consider(i, start, best); });
    return best.hit;
  }

  // The valid returns of the sector (as nearest_in_sector reads it) no farther
  // than range_limit: how many, their mean range, and the population standard
  // deviation of their angles (measured from the sector's start, so a sector
  // across the +-pi seam has no jump).
  SectorSpread<T> spread_in_sector(T angle_lo, T angle_hi, T range_limit) const noexcept {
    std::size_t n = 0;
    T mean_r{0}, mean_a{0}, m2_a{0};  // Welford
    for_each_in_sector(angle_lo, angle_hi, [&](std::size_t i, T start) {
      if (!is_valid(i) || !(ranges[i] <= range_limit)) return;
      ++n;
      const T da = (angle(i) - start) - mean_a;
      mean_r += (ranges[i] - mean_r) / static_cast<T>(n), mean_a += da / static_cast<T>(n);
      m2_a += da * ((angle(i) - start) - mean_a);
    });
    if (n == 0) return {0, nan_v<T>, nan_v<T>};
    return {n, mean_r, std::sqrt(m2_a / static_cast<T>(n))};
  }

 private:
  // Calls visit(i, start) for every beam in the sector [angle_lo, angle_hi]
  // (counter-clockwise, possibly across the seam), start being the sector's
  // start angle in the copy of the sector (shifted by whole turns) the beam is in.
  template <class Visit>
  void for_each_in_sector(T angle_lo, T angle_hi, Visit&& visit) const noexcept {
    if (!(std::isfinite(angle_lo) && std::isfinite(angle_hi)) || count == 0) return;
    const T turn = T(2) * pi_v<T>;
    T width = angle_hi - angle_lo;
    if (width < T(0)) width = std::fmod(width, turn) + turn;  // in (0, 2 pi]
    width = std::min(width, turn);
    const T low = std::min(angle_min, angle_max()), high = std::max(angle_min, angle_max());
    // The copies of the sector shifted by whole turns that can overlap the scan;
    // m = 0 compares against angle_lo and angle_hi themselves, exactly.
    const T first = std::ceil((low - angle_lo - width) / turn), last = std::floor((high - angle_lo) / turn);
    // A scan spans a few turns at most; the cap also ends the loop for angles so
    // large that adding 1 no longer changes the copy index.
    constexpr int max_copies = 8;
    for (int k = 0; k < max_copies && first + T(k) <= last; ++k) {
      const T m = first + T(k);
      const T a = m == T(0) ? angle_lo : angle_lo + m * turn;
      const T b = m == T(0) && angle_hi >= angle_lo ? angle_hi : a + width;
      visit_between(a, b, visit);
    }
  }

  struct Nearest {
    SectorHit<T> hit{nan_v<T>, nan_v<T>, -1};
    T offset{0};  // of the hit from the sector's start
  };

  // visit(i, a) for the beams with a <= angle(i) <= b.
  template <class Visit>
  void visit_between(T a, T b, Visit& visit) const noexcept {
    if (angle_increment > T(0)) {
      for (std::size_t i = first_index_at_or_above(a); i < count && angle(i) <= b; ++i) visit(i, a);
    } else {
      for (std::size_t i = first_index_at_or_below(b); i < count && angle(i) >= a; ++i) visit(i, a);
    }
  }

  void consider(std::size_t i, T start, Nearest& best) const noexcept {
    if (!is_valid(i)) return;
    const T r = ranges[i], offset = angle(i) - start;
    if (best.hit.index >= 0 && (r > best.hit.range || (r == best.hit.range && offset >= best.offset))) return;
    best.hit = {r, angle(i), static_cast<std::ptrdiff_t>(i)};
    best.offset = offset;
  }

  // Counter-clockwise scans: the smallest i with angle(i) >= a, or count;
  // exact with respect to angle(i).
  std::size_t first_index_at_or_above(T a) const noexcept {
    const T guess = std::ceil((a - angle_min) / angle_increment);
    if (!(guess > T(0))) return 0;
    if (guess >= static_cast<T>(count)) return count;
    std::size_t i = static_cast<std::size_t>(guess);
    while (i > 0 && angle(i - 1) >= a) --i;
    while (i < count && angle(i) < a) ++i;
    return i;
  }

  // Clockwise scans: the smallest i with angle(i) <= b, or count.
  std::size_t first_index_at_or_below(T b) const noexcept {
    const T guess = std::ceil((b - angle_min) / angle_increment);
    if (!(guess > T(0))) return 0;
    if (guess >= static_cast<T>(count)) return count;
    std::size_t i = static_cast<std::size_t>(guess);
    while (i > 0 && angle(i - 1) <= b) --i;
    while (i < count && angle(i) > b) ++i;
    return i;
  }
};

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
