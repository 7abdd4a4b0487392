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
//
// fit_camera calibrates a fixed camera from the same data when neither its
// focal length nor its position is known: unknowns focal (square pixels,
// principal point at the image centre), x, y, z, roll, pitch, yaw. The start
// is the ground-to-image homography H (normalised DLT): with
// w = diag(1/f^2, 1/f^2, 1), a rotation's first two columns h1, h2 satisfy
// h1^T w h2 = 0 and h1^T w h1 = h2^T w h2 (Zhang 2000, planar calibration,
// one view), which give f by least squares; K^-1 H = lambda [r1 r2 t] then
// gives the pose. Levenberg-Marquardt refines all seven on the pixel
// residuals, with Huber weights (threshold twice the median residual,
// reweighted to convergence) when robust. The parameter covariance is
// s^2 (J^T W J)^-1 with s^2 the weighted residual variance per coordinate.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "rangefuse/camera.hpp"
#include "rangefuse/config.hpp"
#include "rangefuse/frames.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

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

// The central-difference Jacobian of residuals(q, &r) at q; false where a
// step leaves the model's domain.
template <class T, class Residuals>
bool numeric_jacobian(Residuals& residuals, const Eigen::Matrix<T, Eigen::Dynamic, 1>& q, Eigen::Index rows,
                      Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>* J) {
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  J->resize(rows, q.size());
  for (Eigen::Index k = 0; k < q.size(); ++k) {
    const T h = T(1e-6) * std::max(T(1), std::fabs(q(k)));
    Vector up = q, down = q, ru, rd;
    up(k) += h, down(k) -= h;
    if (!residuals(up, &ru) || !residuals(down, &rd)) return false;
    J->col(k) = (ru - rd) / (T(2) * h);
  }
  return true;
}

// Levenberg-Marquardt on residuals(q, &r) (false outside the model's
// domain), from *q; returns the final cost r^T r.
template <class T, class Residuals>
T levenberg_marquardt(Residuals&& residuals, Eigen::Matrix<T, Eigen::Dynamic, 1>* q) {
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  Vector r;
  T cost = squared_norm_or_inf(residuals(*q, &r), r);
  T lambda = T(1e-3);
  for (int it = 0; it < 200 && std::isfinite(cost); ++it) {
    Matrix J;
    if (!numeric_jacobian<T>(residuals, *q, r.size(), &J)) return cost;
    const Matrix JtJ = J.transpose() * J;
    const Vector g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      Matrix A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal().cwiseMax(T(1e-12));
      const Vector step = A.ldlt().solve(-g);
      const Vector next = *q + step;
      Vector rn;
      const T next_cost = squared_norm_or_inf(residuals(next, &rn), rn);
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

// Refines the mount's (z, roll, pitch, yaw) from q; returns the final cost.
template <class T>
T refine_mount(const PinholeCamera<T>& camera, const Mount<T>& start, const Point2<T>* foot, const Point2<T>* ground,
               std::size_t n, Eigen::Matrix<T, 4, 1>* q) {
  Eigen::Matrix<T, Eigen::Dynamic, 1> p = *q;
  const auto residuals = [&](const Eigen::Matrix<T, Eigen::Dynamic, 1>& v, Eigen::Matrix<T, Eigen::Dynamic, 1>* r) {
    return v(0) > T(0) && mount_residuals(camera, mount_of(Eigen::Matrix<T, 4, 1>(v), start), foot, ground, n, r);
  };
  const T cost = levenberg_marquardt<T>(residuals, &p);
  *q = p;
  return cost;
}

// Whether the ground points spread across the plane, not along one line
// (the smaller principal spread above 1e-10 of the larger).
template <class T>
bool spread_on_the_ground(const std::vector<Point2<T>>& g) {
  Eigen::Matrix<T, 2, 1> mean = Eigen::Matrix<T, 2, 1>::Zero();
  for (const Point2<T>& p : g) mean += Eigen::Matrix<T, 2, 1>(p.x, p.y);
  mean /= static_cast<T>(g.size());
  Eigen::Matrix<T, 2, 2> scatter = Eigen::Matrix<T, 2, 2>::Zero();
  for (const Point2<T>& p : g) {
    const Eigen::Matrix<T, 2, 1> d(p.x - mean(0), p.y - mean(1));
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<T, 2, 2>> eig(scatter);
  return eig.eigenvalues()(0) > T(1e-10) * eig.eigenvalues()(1);
}

// The pairs (foot[i], ground[i]) whose four coordinates are finite.
template <class T>
void finite_pairs(const Point2<T>* foot, const Point2<T>* ground, std::size_t n, std::vector<Point2<T>>* f,
                  std::vector<Point2<T>>* g) {
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(foot[i].x) && std::isfinite(foot[i].y) && std::isfinite(ground[i].x) &&
        std::isfinite(ground[i].y)) {
      f->push_back(foot[i]), g->push_back(ground[i]);
    }
  }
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
  std::vector<Point2<T>> f, g;
  detail::finite_pairs(foot, ground, n, &f, &g);
  if (f.size() < 3) return Status::too_few_points;
  if (!detail::spread_on_the_ground(g)) return Status::degenerate_fit;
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

// A camera calibrated to surveyed ground points (fit_camera).
template <class T>
struct CameraFit {
  PinholeCamera<T> camera;  // its mount in the survey's frame
  T rms{nan_v<T>};          // pixels, per coordinate, unweighted
  std::size_t count{0};
  // Covariance of (focal, x, y, z, roll, pitch, yaw), row-major; focal's row
  // and column are zero when the focal length was given.
  T cov[49]{};
  // The condition number of J^T J with its columns scaled to unit diagonal
  // (how nearly the parameters trade off against each other; inf: some do exactly).
  T condition{nan_v<T>};
};

// The limits past which a camera fit is not to be trusted (camera_fit_trusted):
// a residual above this share of the image's larger side (the foot pixels are
// then not of these survey points: swapped rows, random boxes), a focal length
// outside this range of the image width (a field of view below about 6 or
// above about 175 degrees), or a condition number above this (parameters the
// survey cannot tell apart: points nearly on one line, or all at one range).
template <class T>
constexpr T camera_fit_max_rms_share = T(0.02);
template <class T>
constexpr T camera_fit_min_focal_share = T(0.05);
template <class T>
constexpr T camera_fit_max_focal_share = T(10);
template <class T>
constexpr T camera_fit_max_condition = T(1e12);

// Whether a fit of a width x height image is within the limits above.
template <class T>
bool camera_fit_trusted(const CameraFit<T>& fit, T width, T height) noexcept {
  const T side = width > height ? width : height;
  const T focal = fit.camera.fx;
  return fit.rms <= camera_fit_max_rms_share<T> * side && focal >= camera_fit_min_focal_share<T> * width &&
         focal <= camera_fit_max_focal_share<T> * width && fit.condition <= camera_fit_max_condition<T>;
}

namespace detail {

// The camera of parameters q = (focal, x, y, z, roll, pitch, yaw), or q =
// (x, ..., yaw) with `focal` fixed when it is finite.
template <class T>
PinholeCamera<T> camera_of(const Eigen::Matrix<T, Eigen::Dynamic, 1>& q, T focal, T width, T height,
                           const Distortion<T>& dist) {
  const bool fixed = std::isfinite(focal);
  const Eigen::Index o = fixed ? 0 : 1;
  PinholeCamera<T> c =
      PinholeCamera<T>::create(fixed ? focal : q(0), fixed ? focal : q(0), width / 2, height / 2, width, height, dist)
          .value;
  c.mount = Mount<T>::create(q(o), q(o + 1), q(o + 2), q(o + 3), q(o + 4), q(o + 5)).value;
  return c;
}

// Stacked, weighted (du, dv) of each ground point projected through `camera`
// against its foot pixel; false if one falls behind the camera or outside the lens.
template <class T>
bool camera_residuals(const PinholeCamera<T>& camera, const std::vector<Point2<T>>& foot,
                      const std::vector<Point2<T>>& ground, const std::vector<T>& weight,
                      Eigen::Matrix<T, Eigen::Dynamic, 1>* out) {
  out->resize(static_cast<Eigen::Index>(2 * foot.size()));
  for (std::size_t i = 0; i < foot.size(); ++i) {
    const Point2<T> uv =
        camera.project(body_to_optical(camera.mount.from_base(Point3<T>{ground[i].x, ground[i].y, T(0)})));
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return false;
    const T w = std::sqrt(weight[i]);
    (*out)(static_cast<Eigen::Index>(2 * i)) = w * (uv.x - foot[i].x);
    (*out)(static_cast<Eigen::Index>(2 * i + 1)) = w * (uv.y - foot[i].y);
  }
  return true;
}

// The homography H with (u - cx, v - cy, 1) ~ H (X, Y, 1), by the DLT on
// coordinates centred and scaled to a mean distance of sqrt(2) (Hartley).
template <class T>
Eigen::Matrix<T, 3, 3> ground_homography(const std::vector<Point2<T>>& foot, const std::vector<Point2<T>>& ground, T cx,
                                         T cy) {
  using M3 = Eigen::Matrix<T, 3, 3>;
  const auto normaliser = [](const std::vector<Point2<T>>& p, T ox, T oy) {
    T mx = 0, my = 0, spread = 0;
    for (const Point2<T>& v : p) mx += v.x - ox, my += v.y - oy;
    mx /= static_cast<T>(p.size()), my /= static_cast<T>(p.size());
    for (const Point2<T>& v : p) spread += std::hypot(v.x - ox - mx, v.y - oy - my);
    const T k = std::sqrt(T(2)) * static_cast<T>(p.size()) / spread;
    M3 n;
    n << k, 0, -k * (mx + ox), 0, k, -k * (my + oy), 0, 0, 1;  // maps raw (x, y, 1) to normalised
    return n;
  };
  const M3 ng = normaliser(ground, T(0), T(0)), np = normaliser(foot, cx, cy);
  const M3 centre = (M3() << 1, 0, -cx, 0, 1, -cy, 0, 0, 1).finished();
  Eigen::Matrix<T, Eigen::Dynamic, 9> a(static_cast<Eigen::Index>(2 * foot.size()), 9);
  for (std::size_t i = 0; i < foot.size(); ++i) {
    const Eigen::Matrix<T, 3, 1> g = ng * Eigen::Matrix<T, 3, 1>(ground[i].x, ground[i].y, 1);
    const Eigen::Matrix<T, 3, 1> f = np * Eigen::Matrix<T, 3, 1>(foot[i].x, foot[i].y, 1);
    const auto r = static_cast<Eigen::Index>(2 * i);
    a.row(r) << -g(0), -g(1), -1, 0, 0, 0, f(0) * g(0), f(0) * g(1), f(0);
    a.row(r + 1) << 0, 0, 0, -g(0), -g(1), -1, f(1) * g(0), f(1) * g(1), f(1);
  }
  // A = QR has A's right singular vectors in R's; the 9 x 9 SVD of R needs
  // no preconditioner.
  const Eigen::HouseholderQR<Eigen::Matrix<T, Eigen::Dynamic, 9>> qr(a);
  const Eigen::Matrix<T, 9, 9> r = qr.matrixQR().template topRows<9>().template triangularView<Eigen::Upper>();
  const Eigen::JacobiSVD<Eigen::Matrix<T, 9, 9>, Eigen::NoQRPreconditioner> svd(r, Eigen::ComputeFullV);
  const Eigen::Matrix<T, 9, 1> h = svd.matrixV().col(8);
  M3 hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  // centred pixel = centre * np^-1 * hn * ng * ground
  return centre * np.inverse() * hn * ng;
}

// The focal length of the camera behind H (square pixels, centred principal
// point), from Zhang's two constraints by least squares; NaN when they give
// no positive 1/f^2 (a view square onto the ground, say).
template <class T>
T focal_from_homography(const Eigen::Matrix<T, 3, 3>& H) {
  const T a1 = H(0, 0) * H(0, 1) + H(1, 0) * H(1, 1), b1 = H(2, 0) * H(2, 1);
  const T a2 = H(0, 0) * H(0, 0) + H(1, 0) * H(1, 0) - H(0, 1) * H(0, 1) - H(1, 1) * H(1, 1);
  const T b2 = H(2, 0) * H(2, 0) - H(2, 1) * H(2, 1);
  const T w = -(a1 * b1 + a2 * b2) / (a1 * a1 + a2 * a2);  // 1 / f^2
  return w > T(0) && std::isfinite(w) ? T(1) / std::sqrt(w) : nan_v<T>;
}

// The pose (x, y, z, roll, pitch, yaw) of the camera behind H given its
// focal length: K^-1 H = lambda [r1 r2 t], made a rotation by SVD, with the
// sign that puts the ground points in front of the camera.
template <class T>
Eigen::Matrix<T, 6, 1> pose_from_homography(const Eigen::Matrix<T, 3, 3>& H, T f, const Point2<T>& ground_mean) {
  using M3 = Eigen::Matrix<T, 3, 3>;
  M3 m = H;
  m.row(0) /= f, m.row(1) /= f;
  T lambda = T(2) / (m.col(0).norm() + m.col(1).norm());
  if (lambda * m.row(2).dot(Eigen::Matrix<T, 3, 1>(ground_mean.x, ground_mean.y, 1)) < T(0)) lambda = -lambda;
  M3 r;
  r.col(0) = lambda * m.col(0), r.col(1) = lambda * m.col(1), r.col(2) = r.col(0).cross(r.col(1));
  const Eigen::JacobiSVD<M3, Eigen::NoQRPreconditioner> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  M3 u = svd.matrixU();
  if ((u * svd.matrixV().transpose()).determinant() < T(0)) u.col(2) = -u.col(2);
  const M3 world_to_optical = u * svd.matrixV().transpose();
  const Eigen::Matrix<T, 3, 1> t = lambda * m.col(2), centre = -world_to_optical.transpose() * t;
  M3 body_to_optical_matrix;
  body_to_optical_matrix << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const M3 mount = world_to_optical.transpose() * body_to_optical_matrix;  // R = Rz(yaw) Ry(pitch) Rx(roll)
  Eigen::Matrix<T, 6, 1> pose;
  pose << centre(0), centre(1), centre(2), std::atan2(mount(2, 1), mount(2, 2)),
      std::atan2(-mount(2, 0), std::hypot(mount(0, 0), mount(1, 0))), std::atan2(mount(1, 0), mount(0, 0));
  return pose;
}

// The Huber weights min(1, delta / |e_i|) of the unweighted residuals of q,
// delta twice their median norm; false when q has none.
template <class T>
bool huber_weights(const PinholeCamera<T>& camera, const std::vector<Point2<T>>& foot,
                   const std::vector<Point2<T>>& ground, std::vector<T>* weight) {
  const std::vector<T> ones(foot.size(), T(1));
  Eigen::Matrix<T, Eigen::Dynamic, 1> r;
  if (!camera_residuals(camera, foot, ground, ones, &r)) return false;
  std::vector<T> norm(foot.size());
  for (std::size_t i = 0; i < foot.size(); ++i)
    norm[i] = std::hypot(r(2 * Eigen::Index(i)), r(2 * Eigen::Index(i) + 1));
  std::vector<T> sorted = norm;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const T delta = std::max(T(2) * sorted[sorted.size() / 2], std::numeric_limits<T>::min());
  for (std::size_t i = 0; i < foot.size(); ++i) (*weight)[i] = norm[i] <= delta ? T(1) : delta / norm[i];
  return true;
}

// The condition number of J^T J scaled to unit diagonal, D J^T J D with
// D = diag(J^T J)^(-1/2): its largest over its smallest eigenvalue (inf when
// a column of J is zero or the smallest is not positive).
template <class T>
T scaled_condition(const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& J) {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  const Matrix normal = J.transpose() * J;
  const Eigen::Matrix<T, Eigen::Dynamic, 1> diagonal = normal.diagonal();
  if (!(diagonal.minCoeff() > T(0)) || !diagonal.allFinite()) return std::numeric_limits<T>::infinity();
  const Eigen::Matrix<T, Eigen::Dynamic, 1> d = diagonal.cwiseSqrt().cwiseInverse();
  const Matrix scaled = d.asDiagonal() * normal * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix> eigen(scaled, Eigen::EigenvaluesOnly);
  const T smallest = eigen.eigenvalues().minCoeff(), largest = eigen.eigenvalues().maxCoeff();
  return smallest > T(0) ? largest / smallest : std::numeric_limits<T>::infinity();
}

}  // namespace detail

// Calibrates a fixed camera from the raw foot pixels foot[i] of objects
// standing at survey ground points ground[i] (the ground is z = 0 of the
// survey's frame): focal (unless `focal` is finite), x, y, z, roll, pitch and
// yaw, for an image of width x height with distortion `dist` (fixed).
// Refuses fewer than 6 usable pairs (too_few_points) and points on one line
// (degenerate_fit).
template <class T>
Status fit_camera(const Point2<T>* foot, const Point2<T>* ground, std::size_t n, T width, T height, T focal,
                  const Distortion<T>& dist, bool robust, CameraFit<T>* out) {
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  if (!is_positive_finite(width) || !is_positive_finite(height)) return Status::invalid_width;
  if (!std::isnan(focal) && !is_positive_finite(focal)) return Status::invalid_fx;
  std::vector<Point2<T>> f, g;
  detail::finite_pairs(foot, ground, n, &f, &g);
  if (f.size() < 6) return Status::too_few_points;
  if (!detail::spread_on_the_ground(g)) return Status::degenerate_fit;
  const bool fixed = std::isfinite(focal);
  const Eigen::Matrix<T, 3, 3> H = detail::ground_homography(f, g, width / 2, height / 2);
  Point2<T> mean{T(0), T(0)};
  for (const Point2<T>& p : g) mean.x += p.x / static_cast<T>(g.size()), mean.y += p.y / static_cast<T>(g.size());
  std::vector<T> focals;
  if (fixed) {
    focals.push_back(focal);
  } else {
    const T from_h = detail::focal_from_homography(H);
    if (std::isfinite(from_h)) focals.push_back(from_h);
    for (const T k : {T(0.5), T(1), T(2)}) focals.push_back(k * width);
  }
  std::vector<T> weight(f.size(), T(1));
  const auto residuals = [&](const Vector& q, Vector* r) {
    if (!fixed && !(q(0) > T(0))) return false;
    return detail::camera_residuals(detail::camera_of(q, focal, width, height, dist), f, g, weight, r);
  };
  T best_cost = std::numeric_limits<T>::infinity();
  Vector best;
  for (const T start_focal : focals) {
    Vector q(fixed ? 6 : 7);
    if (!fixed) q(0) = start_focal;
    q.tail(6) = detail::pose_from_homography(H, start_focal, mean);
    const T cost = detail::levenberg_marquardt<T>(residuals, &q);
    if (cost < best_cost) best_cost = cost, best = q;
  }
  if (!std::isfinite(best_cost)) return Status::degenerate_fit;
  for (int round = 0; robust && round < 20; ++round) {  // iteratively reweighted to a fixed point
    const std::vector<T> before = weight;
    if (!detail::huber_weights(detail::camera_of(best, focal, width, height, dist), f, g, &weight)) break;
    best_cost = detail::levenberg_marquardt<T>(residuals, &best);
    T change = T(0);
    for (std::size_t i = 0; i < weight.size(); ++i) change = std::max(change, std::fabs(weight[i] - before[i]));
    if (change < T(1e-6)) break;
  }
  const Eigen::Index o = fixed ? 0 : 1;
  for (Eigen::Index k = o + 3; k < o + 6; ++k) best(k) = std::remainder(best(k), T(2) * pi_v<T>);
  out->camera = detail::camera_of(best, focal, width, height, dist);
  const std::vector<T> ones(f.size(), T(1));
  Vector plain;
  detail::camera_residuals(out->camera, f, g, ones, &plain);
  out->rms = std::sqrt(plain.squaredNorm() / static_cast<T>(plain.size()));
  out->count = f.size();
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> J;
  Vector r;
  const bool ok = residuals(best, &r) && detail::numeric_jacobian<T>(residuals, best, r.size(), &J);
  const T dof = static_cast<T>(r.size() - best.size());
  const auto p = best.size();
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> cov =
      ok && dof > T(0)
          ? Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>(
                (J.transpose() * J).ldlt().solve(Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>::Identity(p, p)) *
                (r.squaredNorm() / dof))
          : Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>::Constant(p, p, nan_v<T>);
  out->condition = ok ? detail::scaled_condition<T>(J) : std::numeric_limits<T>::infinity();
  for (int i = 0; i < 49; ++i) out->cov[i] = T(0);
  for (Eigen::Index i = 0; i < p; ++i) {
    for (Eigen::Index j = 0; j < p; ++j) out->cov[(i + 7 - p) * 7 + (j + 7 - p)] = cov(i, j);
  }
  return Status::ok;
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
