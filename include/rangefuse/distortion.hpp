// Lens distortion with OpenCV's and ROS's models, coefficient order and meaning
// (docs/conventions.md, "Real cameras: lens distortion"). Points are normalised image
// coordinates (x, y) = (X/Z, Y/Z) of the optical frame.
//
//   plumb_bob            k1, k2, p1, p2[, k3]           (cv2.projectPoints, 4 or 5 coefficients)
//   rational_polynomial  k1, k2, p1, p2, k3, k4, k5, k6  (cv2.projectPoints with 8)
//   equidistant          k1, k2, k3, k4                  (cv2.fisheye.projectPoints)
//
// Radial-tangential (plumb_bob, rational_polynomial), with r^2 = x^2 + y^2:
//   radial = (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)
//   x_d = x radial + 2 p1 x y + p2 (r^2 + 2 x^2)
//   y_d = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y
// Equidistant (Kannala-Brandt), with theta = atan(r):
//   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
//   (x_d, y_d) = (theta_d / r) (x, y)
//
// distort() is the closed form. undistort() inverts it by Newton's method and
// reports whether it converged; it gives NaN outside the model's valid field,
// the disc (or, for the fisheye, the angle) over which the radial map still
// increases, where a second, wrong preimage would otherwise be returned.
// Heap-free, no exceptions, templated on the scalar.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "rangefuse/status.hpp"

namespace rangefuse {

enum class DistortionModel : std::uint8_t { none, plumb_bob, rational_polynomial, equidistant };

template <class T>
struct Normalized {
  T x, y;
};

template <class T>
struct Undistorted {
  Normalized<T> point;  // NaN when not converged or outside the valid field
  bool converged;
};

template <class T>
struct Distortion {
  DistortionModel model{DistortionModel::none};
  // plumb_bob and rational: k1, k2, p1, p2, k3, k4, k5, k6; equidistant: k1..k4.
  T k[8]{};
  // Radial limit of the valid field: r^2 for radial-tangential, theta for the fisheye.
  T limit{std::numeric_limits<T>::infinity()};
  std::uint8_t count{0};  // coefficients given
  bool active{false};     // false: no coefficients, or all zero (the ideal pinhole)

  static constexpr std::size_t max_coefficients = 8;

  // Coefficients in OpenCV's order: plumb_bob takes 4 or 5, rational_polynomial
  // 8, equidistant 4; all-zero coefficients (or none) give the ideal pinhole.
  static Result<Distortion> create(DistortionModel model, const T* coefficients, std::size_t count) noexcept {
    Distortion d;
    d.model = model;
    if (count == 0 || model == DistortionModel::none) return {d, count == 0 ? Status::ok : Status::invalid_distortion};
    const bool sized = (model == DistortionModel::plumb_bob && (count == 4 || count == 5)) ||
                       (model == DistortionModel::rational_polynomial && count == 8) ||
                       (model == DistortionModel::equidistant && count == 4);
    if (!sized) return {d, Status::invalid_distortion_count};
    bool any = false;
    d.count = static_cast<std::uint8_t>(count);
    for (std::size_t i = 0; i < count; ++i) {
      if (!std::isfinite(coefficients[i])) return {d, Status::invalid_distortion};
      d.k[i] = coefficients[i];
      any = any || coefficients[i] != T(0);
    }
    if (!any) return {d, Status::ok};
    d.active = true;
    d.limit = d.find_limit();
    return {d, Status::ok};
  }

  bool is_identity() const noexcept { return !active; }

  Normalized<T> distort(Normalized<T> p) const noexcept {
    if (!active) return p;
    if (model == DistortionModel::equidistant) {
      const T r = std::sqrt(p.x * p.x + p.y * p.y);
      if (r == T(0)) return p;
      const T scale = theta_d(std::atan(r)) / r;
      return {p.x * scale, p.y * scale};
    }
    const T r2 = p.x * p.x + p.y * p.y, radial = radial_factor(r2);
    const T p1 = k[2], p2 = k[3];
    return {p.x * radial + T(2) * p1 * p.x * p.y + p2 * (r2 + T(2) * p.x * p.x),
            p.y * radial + p1 * (r2 + T(2) * p.y * p.y) + T(2) * p2 * p.x * p.y};
  }

  // The point whose distortion is `q`, to the scalar's precision.
  Undistorted<T> undistort(Normalized<T> q) const noexcept {
    if (!active) return {q, true};
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) return failed();
    return model == DistortionModel::equidistant ? undistort_fisheye(q) : undistort_radial_tangential(q);
  }

  // Whether the undistorted point p lies in the valid field.
  bool in_field(Normalized<T> p) const noexcept {
    if (!active) return true;
    const T r2 = p.x * p.x + p.y * p.y;
    if (model == DistortionModel::equidistant) return std::atan(std::sqrt(r2)) <= limit;
    return r2 <= limit;
  }

 private:
  static Undistorted<T> failed() noexcept { return {{nan_v<T>, nan_v<T>}, false}; }

  T radial_factor(T r2) const noexcept {
    const T num = T(1) + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
    const T den = T(1) + r2 * (k[5] + r2 * (k[6] + r2 * k[7]));
    return num / den;
  }

  // d(radial)/d(r^2).
  T radial_slope(T r2) const noexcept {
    const T num = T(1) + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
    const T den = T(1) + r2 * (k[5] + r2 * (k[6] + r2 * k[7]));
    const T dnum = k[0] + r2 * (T(2) * k[1] + T(3) * k[4] * r2);
    const T dden = k[5] + r2 * (T(2) * k[6] + T(3) * k[7] * r2);
    return (dnum * den - num * dden) / (den * den);
  }

  T theta_d(T theta) const noexcept {
    const T t2 = theta * theta;
    return theta * (T(1) + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
  }

  T theta_d_slope(T theta) const noexcept {
    const T t2 = theta * theta;
    return T(1) + t2 * (T(3) * k[0] + t2 * (T(5) * k[1] + t2 * (T(7) * k[2] + t2 * T(9) * k[3])));
  }

  // The valid field ends where the radial map r -> r radial(r^2) (or theta ->
  // theta_d) stops increasing: found by stepping out from the centre to a
  // 170-degree field (r = tan 85 deg), then bisecting the first sign change.
  T find_limit() const noexcept {
    constexpr int steps = 512;
    const bool fisheye = model == DistortionModel::equidistant;
    const T top = fisheye ? pi_v<T> / T(2) : T(11.430052302761343);  // pi/2, or tan(85 deg)
    auto slope = [&](T s) {
      if (fisheye) return theta_d_slope(s);
      const T r2 = s * s;
      return radial_factor(r2) + T(2) * r2 * radial_slope(r2);  // d(r radial)/dr
    };
    T lo = 0;
    for (int i = 1; i <= steps; ++i) {
      const T s = top * static_cast<T>(i) / T(steps);
      if (!(slope(s) > T(0))) {
        T hi = s;
        for (int it = 0; it < 60; ++it) {
          const T mid = (lo + hi) / T(2);
          (slope(mid) > T(0) ? lo : hi) = mid;
        }
        return fisheye ? lo : lo * lo;
      }
      lo = s;
    }
    return fisheye ? top : std::numeric_limits<T>::infinity();
  }

  static T tolerance() noexcept { return T(32) * std::numeric_limits<T>::epsilon(); }

  // Newton's method on the 2x2 system distort(p) = q from p = q.
  Undistorted<T> undistort_radial_tangential(Normalized<T> q) const noexcept {
    Normalized<T> p = q;
    const T p1 = k[2], p2 = k[3];
    for (int it = 0; it < 40; ++it) {
      const Normalized<T> d = distort(p);
      const T ex = d.x - q.x, ey = d.y - q.y;
      const T r2 = p.x * p.x + p.y * p.y, radial = radial_factor(r2), slope = radial_slope(r2);
      const T a = radial + T(2) * p.x * p.x * slope + T(2) * p1 * p.y + T(6) * p2 * p.x;
      const T b = T(2) * p.x * p.y * slope + T(2) * p1 * p.x + T(2) * p2 * p.y;
      const T c = b;
      const T e = radial + T(2) * p.y * p.y * slope + T(6) * p1 * p.y + T(2) * p2 * p.x;
      const T det = a * e - b * c;
      if (!(det > T(0)) || !std::isfinite(det)) return failed();  // folded over: outside the field
      const T dx = (e * ex - b * ey) / det, dy = (a * ey - c * ex) / det;
      p = {p.x - dx, p.y - dy};
      const T scale = T(1) + std::fabs(p.x) + std::fabs(p.y);
      if (std::fabs(dx) + std::fabs(dy) <= tolerance() * scale) return finish(p, q);
    }
    return finish(p, q);
  }

  // Newton's method on theta_d(theta) = |q|, then back along the same direction.
  Undistorted<T> undistort_fisheye(Normalized<T> q) const noexcept {
    const T rd = std::sqrt(q.x * q.x + q.y * q.y);
    if (rd == T(0)) return {q, true};
    T theta = rd < limit ? rd : limit;
    for (int it = 0; it < 40; ++it) {
      const T step = (theta_d(theta) - rd) / theta_d_slope(theta);
      theta -= step;
      if (!(theta >= T(0) && theta <= limit)) return failed();
      if (std::fabs(step) <= tolerance() * (T(1) + theta)) break;
    }
    if (!(std::fabs(theta_d(theta) - rd) <= T(64) * std::numeric_limits<T>::epsilon() * (T(1) + rd))) return failed();
    if (!(theta < pi_v<T> / T(2))) return failed();
    const T scale = std::tan(theta) / rd;
    return {{q.x * scale, q.y * scale}, true};
  }

  Undistorted<T> finish(Normalized<T> p, Normalized<T> q) const noexcept {
    const Normalized<T> d = distort(p);
    const T error = std::fabs(d.x - q.x) + std::fabs(d.y - q.y);
    const bool converged =
        error <= T(64) * std::numeric_limits<T>::epsilon() * (T(1) + std::fabs(q.x) + std::fabs(q.y));
    if (!converged || !in_field(p)) return failed();
    return {p, true};
  }
};

}  // namespace rangefuse
