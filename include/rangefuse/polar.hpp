// Polar coordinates and the bird's-eye-view ground frame.
// Ground frame: ROS REP-103, x forward, y left, angles counter-clockwise.
#pragma once

#include "rangefuse/camera.hpp"
#include "rangefuse/config.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

// Mathematical convention: x = r cos(angle), y = r sin(angle) (Trajectories
// paper, eqs. 5-6).
template <class T>
Point2<T> polar_to_cartesian(T range, T angle) noexcept {
  return {range * std::cos(angle), range * std::sin(angle)};
}

template <class T>
struct Polar {
  T range, angle;
};

// angle = atan2(y, x) in (-pi, pi]; range = hypot(x, y).
template <class T>
Polar<T> cartesian_to_polar(T x, T y) noexcept {
  return {std::hypot(x, y), std::atan2(y, x)};
}

// A camera object at `range` and camera `bearing` (positive right) in the ground
// frame: x = r cos(b) forward, y = -r sin(b) left (FPV-to-BEV paper, Fig. 3/4).
template <class T>
Point2<T> bev_from_camera(T range, T bearing) noexcept {
  return {range * std::cos(bearing), -range * std::sin(bearing)};
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
