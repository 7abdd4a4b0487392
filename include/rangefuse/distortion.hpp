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

#include "rangefuse/config.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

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
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) return failed();
    if (!active) return {q, true};
    return model == DistortionModel::equidistant ? undistort_fisheye(q) : undistort_radial_tangential(q);
  }

  // undistort(q), with Newton's method started from `near`: the preimage of a
  // point close to q, inside the field. A few steps then reach the same root;
  // when they do not converge, undistort(q) from scratch.
  Undistorted<T> undistort_near(Normalized<T> q, Normalized<T> near) const noexcept {
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) return failed();
    if (!active) return {q, true};
    const bool usable = std::isfinite(near.x) && std::isfinite(near.y) && in_field(near);
    if (model == DistortionModel::equidistant || !usable) return undistort(q);
    const Undistorted<T> warm = newton_from(near, q);
    return warm.converged ? warm : undistort(q);
  }

  // undistort(q[i]) into out[i] for each i < n, with the same arithmetic and
  // results. The radial-tangential Newton steps of up to newton_lanes points
  // are interleaved: a point's steps form one chain of dependent divisions, and
  // independent chains side by side let the processor overlap them.
  void undistort_all(const Normalized<T>* q, Undistorted<T>* out, std::size_t n) const noexcept {
    if (!active || model == DistortionModel::equidistant) {
      for (std::size_t i = 0; i < n; ++i) out[i] = undistort(q[i]);
      return;
    }
    newton_batches(
        q, out, n, [&](std::size_t i) { return newton_start(q[i]); },
        [&](std::size_t i) { return radial_restart(q[i]); });
  }

  // undistort_near(q[i], near[i]) into out[i] for each i < n, interleaved as undistort_all.
  void undistort_all_near(const Normalized<T>* q, const Normalized<T>* near, Undistorted<T>* out,
                          std::size_t n) const noexcept {
    if (!active || model == DistortionModel::equidistant) {
      for (std::size_t i = 0; i < n; ++i) out[i] = undistort_near(q[i], near[i]);
      return;
    }
    const auto start = [&](std::size_t i) {
      const Normalized<T> p = near[i];
      return std::isfinite(p.x) && std::isfinite(p.y) && in_field(p) ? p : newton_start(q[i]);
    };
    newton_batches(q, out, n, start, [&](std::size_t i) { return undistort(q[i]); });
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
  // theta_d) stops increasing, or where the rational model's denominator
  // reaches zero (a pole: the map still increases up to it, to +inf, and comes
  // back from -inf beyond): found by stepping out from the centre to a
  // 170-degree field (r = tan 85 deg), then bisecting the first step where the
  // slope or the denominator is not positive, or the map did not increase.
  // The denominator's sign changes are also found exactly, between its
  // extrema, so two close roots inside one step are not missed. A dip of the
  // slope below zero narrower than a step lies in a valley of the slope: each
  // sampled local minimum of the slope is refined (golden section over its
  // two steps), and the field ends before it when the least slope there is
  // not positive.
  T find_limit() const noexcept {
    constexpr int steps = 2048;
    const bool fisheye = model == DistortionModel::equidistant;
    const T top = fisheye ? pi_v<T> / T(2) : T(11.430052302761343);  // pi/2, or tan(85 deg)
    const T pole = fisheye ? top : first_pole(top * top);
    auto map = [&](T s) { return fisheye ? theta_d(s) : s * radial_factor(s * s); };
    auto slope = [&](T s) {  // d map / ds
      const T r2 = s * s;
      return fisheye ? theta_d_slope(s) : radial_factor(r2) + T(2) * r2 * radial_slope(r2);
    };
    auto valid = [&](T s) {
      return fisheye ? slope(s) > T(0) : s * s < pole && denominator(s * s) > T(0) && slope(s) > T(0);
    };
    auto first_invalid_after = [&](T lo, T hi) {  // valid(lo), !valid(hi): the boundary between
      for (int it = 0; it < 60; ++it) {
        const T mid = (lo + hi) / T(2);
        (valid(mid) ? lo : hi) = mid;
      }
      return fisheye ? lo : lo * lo;
    };
    T lo = 0, previous = T(0), step_before = T(0), slope_before = slope(T(0)), slope_at_lo = slope_before;
    for (int i = 1; i <= steps; ++i) {
      const T s = top * static_cast<T>(i) / T(steps);
      const T value = map(s);
      if (!valid(s) || !(value > previous)) return first_invalid_after(lo, s);
      const T slope_here = slope(s);
      if (i >= 2 && slope_at_lo < slope_before && slope_at_lo <= slope_here) {
        const T least = least_slope(slope, step_before, s);
        if (!valid(least)) return first_invalid_after(step_before, least);
      }
      step_before = lo, slope_before = slope_at_lo;
      lo = s, previous = value, slope_at_lo = slope_here;
    }
    return fisheye ? top : std::numeric_limits<T>::infinity();
  }

  // Where f is least on [a, b], by golden-section search (f unimodal there).
  template <class F>
  static T least_slope(F&& f, T a, T b) noexcept {
    const T ratio = T(0.6180339887498949);
    T c = b - ratio * (b - a), d = a + ratio * (b - a), fc = f(c), fd = f(d);
    for (int it = 0; it < 60; ++it) {
      if (fc < fd) {
        b = d, d = c, fd = fc, c = b - ratio * (b - a), fc = f(c);
      } else {
        a = c, c = d, fc = fd, d = a + ratio * (b - a), fd = f(d);
      }
    }
    return fc < fd ? c : d;
  }

  // 1 + k4 u + k5 u^2 + k6 u^3 at u = r^2 (1 for plumb_bob).
  T denominator(T u) const noexcept { return T(1) + u * (k[5] + u * (k[6] + u * k[7])); }

  // The least u in (0, u_max] where the denominator is <= 0 (u_max when none):
  // it is monotone between its extrema (the roots of 3 k6 u^2 + 2 k5 u + k4), so
  // checking those and bisecting the first interval whose end is <= 0 finds it.
  T first_pole(T u_max) const noexcept {
    T ends[3];
    int ends_found = 0;
    const T a = T(3) * k[7], b = T(2) * k[6], c = k[5];
    if (a != T(0)) {
      const T disc = b * b - T(4) * a * c;
      if (disc >= T(0)) {
        const T root = std::sqrt(disc), q = -(b + (b >= T(0) ? root : -root)) / T(2);
        const T u1 = q / a, u2 = q != T(0) ? c / q : u1;
        const T sorted[2] = {u1 < u2 ? u1 : u2, u1 < u2 ? u2 : u1};
        for (const T u : sorted) {
          if (u > T(0) && u < u_max) ends[ends_found++] = u;
        }
      }
    } else if (b != T(0) && -c / b > T(0) && -c / b < u_max) {
      ends[ends_found++] = -c / b;
    }
    ends[ends_found++] = u_max;
    T lo = T(0);
    for (int i = 0; i < ends_found; ++i) {
      if (denominator(ends[i]) > T(0)) {
        lo = ends[i];
        continue;
      }
      T hi = ends[i];
      for (int it = 0; it < 100; ++it) {
        const T mid = (lo + hi) / T(2);
        (denominator(mid) > T(0) ? lo : hi) = mid;
      }
      return lo;
    }
    return u_max;
  }

  static T tolerance() noexcept { return T(32) * std::numeric_limits<T>::epsilon(); }

  // The radius r in the valid field whose radial map r radial(r^2) is rd: a
  // root of g(r) = r num(r^2) - rd den(r^2), which has the residual's sign
  // where den > 0 and no pole, by Newton's method kept inside a shrinking
  // bracket (bisection when a step leaves it; the map increases over the
  // field). NaN when rd is beyond the image of the field.
  T radial_preimage(T rd) const noexcept {
    T lo = T(0), hi = std::isfinite(limit) ? std::sqrt(limit) : T(11.430052302761343);
    auto map = [&](T r) { return r * radial_factor(r * r); };
    for (int grow = 0; grow < 64 && !std::isfinite(limit) && map(hi) < rd; ++grow) hi *= T(2);
    if (!(map(hi) >= rd)) return nan_v<T>;
    T r = rd < hi ? rd : hi;
    for (int it = 0; it < 200; ++it) {
      const T u = r * r;
      const T num = T(1) + u * (k[0] + u * (k[1] + u * k[4])), den = denominator(u);
      const T dnum = k[0] + u * (T(2) * k[1] + T(3) * k[4] * u), dden = k[5] + u * (T(2) * k[6] + T(3) * k[7] * u);
      const T g = r * num - rd * den;
      (g > T(0) ? hi : lo) = r;
      T next = r - g / (num + T(2) * u * dnum - T(2) * r * rd * dden);
      if (!(next > lo && next < hi)) next = (lo + hi) / T(2);
      const bool done = std::fabs(next - r) <= T(4) * std::numeric_limits<T>::epsilon() * (T(1) + r);
      r = next;
      if (done || !(hi > lo)) break;
    }
    return r;
  }

  // Newton's method on the 2x2 system distort(p) = q from p = q (pulled inside
  // the field), each step halved until it stays inside the field: across a
  // pole the map has a second, wrong preimage. Where that does not converge
  // (a steep map near a pole or a fold), again from the radial preimage of q:
  // the root of the map along the ray, bracketed inside the field (exact
  // without tangential terms; the field's edge when q lies beyond the radial
  // image and only the tangential terms can reach it).
  Undistorted<T> undistort_radial_tangential(Normalized<T> q) const noexcept {
    const Undistorted<T> direct = newton_from(newton_start(q), q);
    return direct.converged ? direct : radial_restart(q);
  }

  // Where Newton's method starts for q: q itself, pulled inside the field.
  Normalized<T> newton_start(Normalized<T> q) const noexcept {
    const T q2 = q.x * q.x + q.y * q.y;
    if (!(q2 > limit * T(0.98))) return q;
    const T pull = std::sqrt(limit * T(0.98) / q2);
    return {q.x * pull, q.y * pull};
  }

  // Newton's method again from the radial preimage of q (see undistort_radial_tangential).
  Undistorted<T> radial_restart(Normalized<T> q) const noexcept {
    const T rd = std::sqrt(q.x * q.x + q.y * q.y);
    if (rd == T(0)) return finish(q, q);
    T r = radial_preimage(rd);
    if (!std::isfinite(r)) r = std::isfinite(limit) ? T(0.99) * std::sqrt(limit) : rd;
    return newton_from({q.x * (r / rd), q.y * (r / rd)}, q);
  }

  static constexpr int newton_iterations = 40;
  static constexpr std::size_t newton_lanes = 16;

  // Newton's step for distort(p) = q, before it is kept inside the field, and
  // the Jacobian's determinant: not positive and finite where the map folds
  // over (outside the field).
  struct NewtonDelta {
    T dx, dy, det;
    bool folded() const noexcept { return !(det > T(0)) || !std::isfinite(det); }
  };

  NewtonDelta newton_delta(Normalized<T> p, Normalized<T> q) const noexcept {
    const T p1 = k[2], p2 = k[3];
    // distort(p) - q and its Jacobian [a b; b e], from one radial factor and slope.
    const T r2 = p.x * p.x + p.y * p.y, inverse_den = T(1) / denominator(r2);
    const T num = T(1) + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
    const T dnum = k[0] + r2 * (T(2) * k[1] + T(3) * k[4] * r2), dden = k[5] + r2 * (T(2) * k[6] + T(3) * k[7] * r2);
    const T radial = num * inverse_den, slope = (dnum - radial * dden) * inverse_den;  // radial' = d radial / d r^2
    const T ex = p.x * radial + T(2) * p1 * p.x * p.y + p2 * (r2 + T(2) * p.x * p.x) - q.x;
    const T ey = p.y * radial + p1 * (r2 + T(2) * p.y * p.y) + T(2) * p2 * p.x * p.y - q.y;
    const T a = radial + T(2) * p.x * p.x * slope + T(2) * p1 * p.y + T(6) * p2 * p.x;
    const T b = T(2) * p.x * p.y * slope + T(2) * p1 * p.x + T(2) * p2 * p.y;
    const T e = radial + T(2) * p.y * p.y * slope + T(6) * p1 * p.y + T(2) * p2 * p.x;
    const T det = a * e - b * b, inverse_det = T(1) / det;
    return {(e * ex - b * ey) * inverse_det, (a * ey - b * ex) * inverse_det, det};
  }

  // Moves p by -(dx, dy), the step halved until it stays inside the field;
  // returns whether p has converged, *last the size of the step before (0 at
  // first), now of this one. Converged: the step was within tolerance, or it
  // shrank by 1000 times or more (the quadratic regime, where the next step is
  // about step^3 / last^2) and that next step would be.
  bool take_step(Normalized<T>& p, T dx, T dy, T* last) const noexcept {
    for (int halve = 0; halve < 40 && !in_field({p.x - dx, p.y - dy}); ++halve) dx /= T(2), dy /= T(2);
    p = {p.x - dx, p.y - dy};
    const T bound = tolerance() * (T(1) + std::fabs(p.x) + std::fabs(p.y));
    const T step = std::fabs(dx) + std::fabs(dy), before = *last;
    *last = step;
    return step <= bound || (step <= T(1e-3) * before && step * step * step <= bound * before * before);
  }

  // One step of Newton's method on distort(p) = q; false where the map folds
  // over. *done: p has converged (take_step).
  bool newton_step(Normalized<T>& p, Normalized<T> q, T* last, bool* done) const noexcept {
    const NewtonDelta d = newton_delta(p, q);
    if (d.folded()) return false;
    *done = take_step(p, d.dx, d.dy, last);
    return true;
  }

  Undistorted<T> newton_from(Normalized<T> p, Normalized<T> q) const noexcept {
    T last = T(0);
    for (int it = 0; it < newton_iterations; ++it) {
      bool done = false;
      if (!newton_step(p, q, &last, &done)) return failed();
      if (done) break;
    }
    return finish(p, q);
  }

  // Newton's method for each q[i] from start(i), newton_all's way in batches
  // of newton_lanes points; then failed() where q[i] is not finite and
  // retry(i) where the method did not converge.
  template <class Start, class Retry>
  void newton_batches(const Normalized<T>* q, Undistorted<T>* out, std::size_t n, Start&& start,
                      Retry&& retry) const noexcept {
    for (std::size_t begin = 0; begin < n; begin += newton_lanes) {
      const std::size_t lanes = n - begin < newton_lanes ? n - begin : newton_lanes;
      Normalized<T> from[newton_lanes];
      for (std::size_t i = 0; i < lanes; ++i) from[i] = start(begin + i);
      newton_all(from, q + begin, out + begin, lanes);
      for (std::size_t i = begin; i < begin + lanes; ++i) {
        if (!std::isfinite(q[i].x) || !std::isfinite(q[i].y)) {
          out[i] = failed();
        } else if (!out[i].converged) {
          out[i] = retry(i);
        }
      }
    }
  }

  // newton_from(start[i], q[i]) into out[i] for each i < n <= newton_lanes,
  // the points' steps interleaved: each iteration computes every point's step
  // in one branch-free loop (which vectorises), then takes the steps of the
  // points still running.
  void newton_all(const Normalized<T>* start, const Normalized<T>* q, Undistorted<T>* out,
                  std::size_t n) const noexcept {
    enum : unsigned char { running, stopped, folded };
    T x[newton_lanes], y[newton_lanes], qx[newton_lanes], qy[newton_lanes], last[newton_lanes];
    NewtonDelta d[newton_lanes];
    unsigned char state[newton_lanes];
    for (std::size_t i = 0; i < n; ++i) x[i] = start[i].x, y[i] = start[i].y, qx[i] = q[i].x, qy[i] = q[i].y;
    for (std::size_t i = 0; i < n; ++i) state[i] = running, last[i] = T(0);
    std::size_t left = n;
    for (int it = 0; it < newton_iterations && left > 0; ++it) {
      for (std::size_t i = 0; i < n; ++i) d[i] = newton_delta({x[i], y[i]}, {qx[i], qy[i]});
      for (std::size_t i = 0; i < n; ++i) {
        if (state[i] != running) continue;
        Normalized<T> p{x[i], y[i]};
        state[i] = d[i].folded() ? folded : (take_step(p, d[i].dx, d[i].dy, &last[i]) ? stopped : running);
        x[i] = p.x, y[i] = p.y;
        left -= state[i] != running;
      }
    }
    for (std::size_t i = 0; i < n; ++i) out[i] = state[i] == folded ? failed() : finish({x[i], y[i]}, q[i]);
  }

  // theta_d(theta) = |q| on [0, limit], where theta_d increases: Newton's
  // method kept inside a shrinking bracket (bisection when a step leaves it),
  // then back along the same direction.
  Undistorted<T> undistort_fisheye(Normalized<T> q) const noexcept {
    const T rd = std::sqrt(q.x * q.x + q.y * q.y);
    if (rd == T(0)) return {q, true};
    T lo = T(0), hi = limit;
    if (!(theta_d(hi) >= rd)) return failed();  // beyond the image of the valid field
    T theta = rd < limit ? rd : limit;
    for (int it = 0; it < 100; ++it) {
      const T residual = theta_d(theta) - rd;
      (residual > T(0) ? hi : lo) = theta;
      T next = theta - residual / theta_d_slope(theta);
      if (!(next > lo && next < hi)) next = (lo + hi) / T(2);
      const bool done = std::fabs(next - theta) <= T(4) * std::numeric_limits<T>::epsilon() * (T(1) + theta);
      theta = next;
      if (done || !(hi > lo)) break;
    }
    // Converged: the residual is what theta's own rounding (through the slope) and rd's allow.
    const T resolution = T(1) + rd + theta_d_slope(theta) * theta;
    if (!(std::fabs(theta_d(theta) - rd) <= T(64) * std::numeric_limits<T>::epsilon() * resolution)) return failed();
    if (!(theta < pi_v<T> / T(2))) return failed();
    const T scale = std::tan(theta) / rd;
    const Normalized<T> p{q.x * scale, q.y * scale};
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return failed();
    return {p, true};
  }

  Undistorted<T> finish(Normalized<T> p, Normalized<T> q) const noexcept {
    const Normalized<T> d = distort(p);
    const T error = std::fabs(d.x - q.x) + std::fabs(d.y - q.y);
    bool converged = error <= T(64) * std::numeric_limits<T>::epsilon() * (T(1) + std::fabs(q.x) + std::fabs(q.y));
    if (!converged && k[2] == T(0) && k[3] == T(0)) {
      // A radial map steep near a pole: the root lies within a few ulps of |p| when the map brackets |q| there.
      const T r = std::sqrt(p.x * p.x + p.y * p.y), rd = std::sqrt(q.x * q.x + q.y * q.y);
      const T lo = r * (T(1) - T(8) * std::numeric_limits<T>::epsilon());
      const T hi = r * (T(1) + T(8) * std::numeric_limits<T>::epsilon());
      converged = lo * radial_factor(lo * lo) <= rd && hi * radial_factor(hi * hi) >= rd;
    }
    if (!converged || !in_field(p)) return failed();
    return {p, true};
  }
};

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
