// Mount calibration from boxes at surveyed ground points (Eigen layer): the
// geometric counterpart of InversePixelProjection.fit for the FPV-to-BEV
// paper's K1-K3 (docs/methods.md).
//
// Unknowns: the camera's height z and its roll, pitch, yaw; x and y stay those
// of the start mount (a camera's position on the vehicle is measured, its angles
// are not). Residuals: the pixel distance between each surveyed ground point
// (X, Y, 0), projected through the candidate mount and the lens, and the raw
// foot pixel of its box. Levenberg-Marquardt from several starts; the best fit
// and its RMS residual in pixels are reported.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "rangefuse/camera.hpp"
#include "rangefuse/frames.hpp"

namespace rangefuse {

template <class T>
struct MountFit {
  Mount<T> mount;
  T rms{nan_v<T>};  // pixels
  std::size_t count{0};
};

namespace detail {

// The mount with parameters (z, roll, pitch, yaw) and the start's x, y.
template <class T>
Mount<T> mount_of(const Eigen::Matrix<T, 4, 1>& q, const Mount<T>& start) {
  return Mount<T>::create(start.x, start.y, q(0), q(1), q(2), q(3)).value;
}

// Stacked (du, dv) residuals in pixels; false if a ground point falls behind
// the camera or outside the lens's valid field.
template <class T>
bool mount_residuals(const PinholeCamera<T>& camera, const Mount<T>& mount, const Point2<T>* foot,
                     const Point2<T>* ground, std::size_t n, Eigen::Matrix<T, Eigen::Dynamic, 1>* out) {
  out->resize(static_cast<Eigen::Index>(2 * n));
  for (std::size_t i = 0; i < n; ++i) {
    const Point3<T> optical = body_to_optical(mount.from_base(Point3<T>{ground[i].x, ground[i].y, T(0)}));
    const Point2<T> uv = camera.project(optical);
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return false;
    (*out)(static_cast<Eigen::Index>(2 * i)) = uv.x - foot[i].x;
    (*out)(static_cast<Eigen::Index>(2 * i + 1)) = uv.y - foot[i].y;
  }
  return true;
}

template <class T>
T squared_norm_or_inf(bool ok, const Eigen::Matrix<T, Eigen::Dynamic, 1>& r) {
  return ok ? r.squaredNorm() : std::numeric_limits<T>::infinity();
}

// Levenberg-Marquardt with a central-difference Jacobian; returns the final cost.
template <class T>
T refine_mount(const PinholeCamera<T>& camera, const Mount<T>& start, const Point2<T>* foot, const Point2<T>* ground,
               std::size_t n, Eigen::Matrix<T, 4, 1>* q) {
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  Vector r;
  T cost = squared_norm_or_inf(mount_residuals(camera, mount_of(*q, start), foot, ground, n, &r), r);
  T lambda = T(1e-3);
  for (int it = 0; it < 200 && std::isfinite(cost); ++it) {
    Eigen::Matrix<T, Eigen::Dynamic, 4> J(static_cast<Eigen::Index>(2 * n), 4);
    for (int k = 0; k < 4; ++k) {
      const T h = T(1e-6) * std::max(T(1), std::fabs((*q)(k)));
      Eigen::Matrix<T, 4, 1> up = *q, down = *q;
      up(k) += h, down(k) -= h;
      Vector ru, rd;
      if (!mount_residuals(camera, mount_of(up, start), foot, ground, n, &ru) ||
          !mount_residuals(camera, mount_of(down, start), foot, ground, n, &rd)) {
        return cost;
      }
      J.col(k) = (ru - rd) / (T(2) * h);
    }
    const Eigen::Matrix<T, 4, 4> JtJ = J.transpose() * J;
    const Eigen::Matrix<T, 4, 1> g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      Eigen::Matrix<T, 4, 4> A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal().cwiseMax(T(1e-12));
      const Eigen::Matrix<T, 4, 1> step = A.ldlt().solve(-g);
      const Eigen::Matrix<T, 4, 1> next = *q + step;
      Vector rn;
      const T next_cost =
          next(0) > T(0) ? squared_norm_or_inf(mount_residuals(camera, mount_of(next, start), foot, ground, n, &rn), rn)
                         : std::numeric_limits<T>::infinity();
      if (next_cost < cost) {
        const bool done = cost - next_cost <= T(1e-15) * (T(1) + cost) || step.norm() <= T(1e-13);
        *q = next, r = rn, cost = next_cost, lambda = std::max(lambda / T(10), T(1e-12)), improved = true;
        if (done) return cost;
      } else {
        lambda *= T(10);
      }
    }
    if (!improved) return cost;
  }
  return cost;
}

}  // namespace detail

// Least-squares mount of `camera` from raw foot pixels foot[i] of objects
// standing at base-frame ground points ground[i]. Refuses fewer than 3 points
// (too_few_points) and ground points on one line (degenerate_fit: the camera
// could turn about that line). Of several starts (heights 1 and 3, pitches -0.2
// to 0.8 rad, and `start`'s own values) the three that fit best are refined.
template <class T>
Status fit_mount(const PinholeCamera<T>& camera, const Point2<T>* foot, const Point2<T>* ground, std::size_t n,
                 const Mount<T>& start, MountFit<T>* out) {
  std::vector<std::size_t> use;
  for (std::size_t i = 0; i < n; ++i) {
    const bool finite = std::isfinite(foot[i].x) && std::isfinite(foot[i].y) && std::isfinite(ground[i].x) &&
                        std::isfinite(ground[i].y);
    if (finite) use.push_back(i);
  }
  if (use.size() < 3) return Status::too_few_points;
  std::vector<Point2<T>> f(use.size()), g(use.size());
  Eigen::Matrix<T, 2, 1> mean = Eigen::Matrix<T, 2, 1>::Zero();
  for (std::size_t j = 0; j < use.size(); ++j) {
    f[j] = foot[use[j]], g[j] = ground[use[j]];
    mean += Eigen::Matrix<T, 2, 1>(g[j].x, g[j].y);
  }
  mean /= static_cast<T>(use.size());
  Eigen::Matrix<T, 2, 2> scatter = Eigen::Matrix<T, 2, 2>::Zero();
  for (const Point2<T>& p : g) {
    const Eigen::Matrix<T, 2, 1> d(p.x - mean(0), p.y - mean(1));
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<T, 2, 2>> eig(scatter);
  if (!(eig.eigenvalues()(0) > T(1e-10) * eig.eigenvalues()(1))) return Status::degenerate_fit;
  // Every start is scored once; the three best are refined (the cost of a fit
  // stays a few hundred residual passes however many starts there are).
  const T heights[] = {start.z > T(0) ? start.z : T(1.5), T(1), T(3)};
  const T pitches[] = {start.pitch, T(-0.2), T(0.1), T(0.4), T(0.8)};
  std::vector<std::pair<T, Eigen::Matrix<T, 4, 1>>> starts;
  for (const T h : heights) {
    for (const T p : pitches) {
      const Eigen::Matrix<T, 4, 1> q(h, start.roll, p, start.yaw);
      Eigen::Matrix<T, Eigen::Dynamic, 1> r;
      const bool ok = detail::mount_residuals(camera, detail::mount_of(q, start), f.data(), g.data(), f.size(), &r);
      starts.push_back({detail::squared_norm_or_inf(ok, r), q});
    }
  }
  std::sort(starts.begin(), starts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  T best_cost = std::numeric_limits<T>::infinity();
  Eigen::Matrix<T, 4, 1> best;
  for (std::size_t k = 0; k < 3 && k < starts.size(); ++k) {
    Eigen::Matrix<T, 4, 1> q = starts[k].second;
    const T cost = detail::refine_mount(camera, start, f.data(), g.data(), f.size(), &q);
    if (cost < best_cost) best_cost = cost, best = q;
  }
  if (!std::isfinite(best_cost)) return Status::degenerate_fit;
  for (int k = 1; k < 4; ++k) best(k) = std::remainder(best(k), T(2) * pi_v<T>);
  out->mount = detail::mount_of(best, start);
  out->rms = std::sqrt(best_cost / static_cast<T>(2 * f.size()));
  out->count = f.size();
  return Status::ok;
}

}  // namespace rangefuse
