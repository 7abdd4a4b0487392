// Fusion of several rangers' estimates of one detection: a chi-square
// consistency gate, then inverse-covariance weighting.
//
// Estimates on the camera ray (z-depth with sigma_Z, sharing the box's bearing
// and so its error: size prior, depth map) are fused in z-depth first
// (inverse-variance weights, one degree of freedom each, the members' largest
// bearing sigma); that point on the ray joins the estimates that locate the
// object themselves (a LIDAR return) in the ground plane, in information form
// (two degrees of freedom each). An estimate of its own position that reads
// the box's centre column (a ground plane's foot point) shares the bearing
// error too: it joins the ray's members as its position in the ray's own
// coordinates (on_the_ray), so the one bearing error is not counted twice. The gate
// compares the sum of normalised squared residuals with the chi-square
// quantile of its degrees of freedom. A failing set of three or more loses the
// member whose removal leaves the rest most consistent (the lowest
// Wilson-Hilferty score). A failing pair keeps the estimate with the larger
// ground covariance (determinant; the first listed on a tie): when two honest
// covariances disagree beyond the gate, the wide one misses by that much only
// 1 - gate of the time, so the confident one is the likely outlier (an
// occluded depth box, a LIDAR return off another surface). One estimate alone
// is returned exactly. Heap-free, no exceptions; S is the scalar.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "rangefuse/config.hpp"
#include "rangefuse/status.hpp"
#include "rangefuse/uncertainty.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

// P(dof / 2, x / 2), the regularised lower incomplete gamma function, by its power series.
template <class S>
S chi2_cdf(S x, int dof) noexcept {
  if (!(x > S(0))) return S(0);
  const S a = S(dof) / S(2), half = x / S(2);
  S term = S(1) / a, total = term;
  for (int n = 1; term > std::numeric_limits<S>::epsilon() / S(8) * total && n < 10000; ++n) {
    term *= half / (a + S(n));
    total += term;
  }
  const S p = std::exp(a * std::log(half) - half - std::lgamma(a)) * total;
  return p < S(1) ? p : S(1);
}

// x with chi2_cdf(x, dof) = probability, by bisection.
template <class S>
S chi2_quantile(S probability, int dof) noexcept {
  S hi = S(1);
  while (chi2_cdf(hi, dof) < probability && hi < S(1e30)) hi *= S(2);
  S lo = S(0);
  for (int i = 0; i < 200 && lo < hi; ++i) {
    const S mid = (lo + hi) / S(2);
    if (mid <= lo || mid >= hi) break;
    (chi2_cdf(mid, dof) < probability ? lo : hi) = mid;
  }
  return (lo + hi) / S(2);
}

// The normal score of a chi-square statistic (Wilson-Hilferty): comparable
// across degrees of freedom, never saturating as a tail probability does.
template <class S>
S chi2_z(S statistic, int dof) noexcept {
  const S k = S(dof);
  return (std::cbrt(statistic / k) - (S(1) - S(2) / (S(9) * k))) / std::sqrt(S(2) / (S(9) * k));
}

// Estimates per detection a fusion takes (bit k of a source mask is estimate k).
constexpr std::size_t max_fusion_sources = 8;
constexpr int max_fusion_dof = 2 * static_cast<int>(max_fusion_sources);

// The gate's chi-square thresholds for every degree of freedom a fusion can have.
template <class S>
struct FusionGate {
  S probability{S(0.997)};
  S threshold[max_fusion_dof + 1]{};

  static Result<FusionGate> create(S probability) noexcept {
    if (!(probability > S(0) && probability < S(1))) return {{}, Status::invalid_gate};
    FusionGate g;
    g.probability = probability;
    for (int dof = 1; dof <= max_fusion_dof; ++dof) g.threshold[dof] = chi2_quantile(probability, dof);
    return {g, Status::ok};
  }
};

// One ranger's estimate of one detection. Ray estimates also carry their ray
// point and ray_cov in xy and cov.
template <class S>
struct Estimate {
  bool on_ray{false};
  // Off the ray, whether the error across the ray is the box's bearing error
  // (the position reads the box's centre column): fused as on_the_ray(*this).
  bool shares_bearing{false};
  S depth{nan_v<S>}, depth_sigma{nan_v<S>}, bearing_sigma{nan_v<S>};
  Point2<S> xy{nan_v<S>, nan_v<S>};
  Cov2<S> cov{nan_v<S>, nan_v<S>, nan_v<S>};
  // The part of cov that is one error repeated in every frame: shared by every
  // box (a fixed camera's calibration error) or by the rows of one object (its
  // height against a size prior); zero: none. Fused through the fusion's gains.
  Cov2<S> bias{};

  // A finite, positive depth with a finite position and a positive-definite covariance.
  bool usable() const noexcept {
    const bool located = std::isfinite(depth) && depth > S(0) && std::isfinite(xy.x) && std::isfinite(xy.y) &&
                         cov.finite() && cov.positive_definite();
    return located && (!on_ray || (depth_sigma > S(0) && std::isfinite(bearing_sigma)));
  }
};

template <class S>
struct Fused {
  S depth{nan_v<S>};
  Point2<S> xy{nan_v<S>, nan_v<S>};
  Cov2<S> cov{nan_v<S>, nan_v<S>, nan_v<S>};
  std::uint32_t sources{0};  // bit k: estimate k contributed
  Cov2<S> bias{};            // the part of cov repeated every frame: the members' biases through their gains
};

namespace detail {

inline int bit_count(std::uint32_t mask) noexcept {
  int n = 0;
  for (; mask; mask &= mask - 1) ++n;
  return n;
}

template <class S>
struct Combination {
  Fused<S> fused;
  S statistic{0};
  int dof{0};
  // The ray step's: its members' summed depth weights (1 / depth_sigma^2; 0
  // without members), its z-depth, the member whose bearing sigma it carries,
  // and its point's information in the ground plane.
  S depth_weights{0}, ray_depth{0};
  std::size_t bearing_of{0};
  Cov2<S> ray_info{};
};

// The rows of [per_depth per_bearing]^-1: a ground offset from the ray's
// origin in the ray's own coordinates (Z, t = Z db), to first order.
template <class S>
struct RayCoordinates {
  Point2<S> to_depth, to_shift;
};

template <class S>
RayCoordinates<S> ray_coordinates(const BoxRay<S>& ray) noexcept {
  const Point2<S> u = ray.per_depth, p = ray.per_bearing;
  const S det = u.x * p.y - u.y * p.x;
  return {{p.y / det, -p.x / det}, {-u.y / det, u.x / det}};
}

// G B G^T for the fusion gain G = P W of an estimate of information W in a
// fusion of covariance P, as (G L)(G L)^T with B = L L^T (Cholesky, B's
// rounding below zero floored), so that its variances are never negative.
template <class S>
Cov2<S> through_gain(const Cov2<S>& p, const Cov2<S>& w, const Cov2<S>& b) noexcept {
  const S g11 = p.xx * w.xx + p.xy * w.xy, g12 = p.xx * w.xy + p.xy * w.yy;
  const S g21 = p.xy * w.xx + p.yy * w.xy, g22 = p.xy * w.xy + p.yy * w.yy;
  const S l11 = b.xx > S(0) ? std::sqrt(b.xx) : S(0), l21 = l11 > S(0) ? b.xy / l11 : S(0);
  const S rest = b.yy - l21 * l21, l22 = rest > S(0) ? std::sqrt(rest) : S(0);
  const S m11 = g11 * l11 + g12 * l21, m12 = g12 * l22;  // G L, L lower triangular
  const S m21 = g21 * l11 + g22 * l21, m22 = g22 * l22;
  return {m11 * m11 + m12 * m12, m11 * m21 + m12 * m22, m21 * m21 + m22 * m22};
}

// A shares_bearing estimate as one on the ray: its position solved for (Z, t)
// in xy = origin + Z per_depth + t per_bearing (t = Z db, BoxRay's first
// order), with depth Z, and the sigmas of Z and t / Z from its covariance. Its
// offset across the ray (db) is dropped: the ray's bearing is the fused one.
// Unusable (NaN) where the ray's two directions are parallel.
template <class S>
Estimate<S> on_the_ray(const Estimate<S>& e, const BoxRay<S>& ray) noexcept {
  const RayCoordinates<S> c = ray_coordinates(ray);
  const Point2<S> d{e.xy.x - ray.origin.x, e.xy.y - ray.origin.y};
  Estimate<S> r = e;
  r.on_ray = true, r.shares_bearing = false;
  r.depth = c.to_depth.x * d.x + c.to_depth.y * d.y;
  r.depth_sigma = std::sqrt(e.cov.quadratic(c.to_depth));
  r.bearing_sigma = std::sqrt(e.cov.quadratic(c.to_shift)) / r.depth;
  return r;
}

// The z-depth whose ray point is nearest xy in the metric cov^-1 (least squares on the ray).
template <class S>
S depth_on_ray(const BoxRay<S>& ray, const Point2<S>& xy, const Cov2<S>& cov) noexcept {
  const Cov2<S> w = cov.inverse();
  const Point2<S> wu = w * ray.per_depth;
  const Point2<S> d{xy.x - ray.origin.x, xy.y - ray.origin.y};
  return (wu.x * d.x + wu.y * d.y) / (wu.x * ray.per_depth.x + wu.y * ray.per_depth.y);
}

// The fused estimate of the estimates in `mask`, its chi-square statistic and degrees of freedom.
template <class S, class PointOnRay>
Combination<S> combine(const Estimate<S>* e, std::size_t n, std::uint32_t mask, const BoxRay<S>& ray,
                       PointOnRay&& point_on_ray) noexcept {
  Combination<S> c;
  S weights = S(0), weighted = S(0);
  int on_ray = 0, in_plane = 0;
  S bearing_sigma = S(0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!(mask >> k & 1u) || !e[k].on_ray) continue;
    const S w = S(1) / (e[k].depth_sigma * e[k].depth_sigma);
    weights += w, weighted += w * e[k].depth, ++on_ray;
    if (on_ray == 1 || e[k].bearing_sigma > bearing_sigma) bearing_sigma = e[k].bearing_sigma, c.bearing_of = k;
  }
  Cov2<S> info{};
  Point2<S> info_xy{S(0), S(0)};
  Point2<S> ray_xy{};
  Cov2<S> ray_info{};
  if (on_ray) {
    const S depth = weighted / weights;
    for (std::size_t k = 0; k < n; ++k) {
      if (!(mask >> k & 1u) || !e[k].on_ray) continue;
      const S r = e[k].depth - depth;
      c.statistic += r * r / (e[k].depth_sigma * e[k].depth_sigma);
    }
    c.dof = on_ray - 1;
    c.fused.depth = depth;
    ray_xy = point_on_ray(depth);
    ray_info = ray_cov(ray, depth, std::sqrt(S(1) / weights), bearing_sigma).inverse();
    info = ray_info;
    info_xy = ray_info * ray_xy;
    c.depth_weights = weights, c.ray_depth = depth, c.ray_info = ray_info;
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!(mask >> k & 1u) || e[k].on_ray) continue;
    const Cov2<S> w = e[k].cov.inverse();
    const Point2<S> wx = w * e[k].xy;
    info = info + w, info_xy = {info_xy.x + wx.x, info_xy.y + wx.y}, ++in_plane;
  }
  c.fused.cov = info.inverse().floored();
  c.fused.xy = c.fused.cov * info_xy;
  const Point2<S> xy = c.fused.xy;
  if (on_ray) c.statistic += ray_info.quadratic({ray_xy.x - xy.x, ray_xy.y - xy.y});
  for (std::size_t k = 0; k < n; ++k) {
    if (!(mask >> k & 1u) || e[k].on_ray) continue;
    c.statistic += e[k].cov.inverse().quadratic({e[k].xy.x - xy.x, e[k].xy.y - xy.y});
  }
  c.dof += 2 * ((on_ray ? 1 : 0) + in_plane - 1);
  if (in_plane) c.fused.depth = depth_on_ray(ray, xy, c.fused.cov);
  c.fused.sources = mask;
  return c;
}

// The shared part of the ray point's covariance, in ray_cov's form: its
// members' depth biases through their depth weights, and the bias of the
// bearing it carries (that member's).
template <class S>
Cov2<S> ray_bias(const Estimate<S>* e, std::size_t n, std::uint32_t mask, const Combination<S>& c,
                 const BoxRay<S>& ray) noexcept {
  const RayCoordinates<S> rc = ray_coordinates(ray);
  S depth_bias = S(0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!(mask >> k & 1u) || !e[k].on_ray) continue;
    const S w = S(1) / (e[k].depth_sigma * e[k].depth_sigma);
    depth_bias += w * w * e[k].bias.quadratic(rc.to_depth);
  }
  const Estimate<S>& b = e[c.bearing_of];
  const S shift = std::sqrt(b.bias.quadratic(rc.to_shift));
  return ray_cov(ray, c.ray_depth, std::sqrt(depth_bias) / c.depth_weights, shift / b.depth);
}

// The shared part of a combination's covariance: each member's bias through its gain.
template <class S>
Cov2<S> fused_bias(const Estimate<S>* e, std::size_t n, std::uint32_t mask, const Combination<S>& c,
                   const BoxRay<S>& ray) noexcept {
  Cov2<S> bias{};
  if (c.depth_weights > S(0)) bias = through_gain(c.fused.cov, c.ray_info, ray_bias(e, n, mask, c, ray));
  for (std::size_t k = 0; k < n; ++k) {
    if (!(mask >> k & 1u) || e[k].on_ray) continue;
    bias = bias + through_gain(c.fused.cov, e[k].cov.inverse(), e[k].bias);
  }
  return bias;
}

// The member of a failing set of three or more whose removal leaves the rest most consistent.
template <class S, class PointOnRay>
std::uint32_t least_consistent(const Estimate<S>* e, std::size_t n, std::uint32_t mask, const BoxRay<S>& ray,
                               PointOnRay&& point_on_ray) noexcept {
  std::uint32_t drop = 0;
  S best = S(0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t bit = std::uint32_t{1} << k;
    if (!(mask & bit)) continue;
    const Combination<S> rest = combine(e, n, mask & ~bit, ray, point_on_ray);
    const S score = chi2_z(rest.statistic, rest.dof);
    if (!drop || score < best) drop = bit, best = score;
  }
  return drop;
}

// The member of a failing pair with the larger ground covariance (the first listed on a tie).
template <class S>
std::uint32_t wider_of_pair(const Estimate<S>* e, std::size_t n, std::uint32_t mask) noexcept {
  std::size_t a = n, b = n;
  for (std::size_t k = 0; k < n; ++k) {
    if (!(mask >> k & 1u)) continue;
    (a == n ? a : b) = k;
  }
  // sqrt(det) = sqrt(xx yy (1 - rho^2)), in factors that neither overflow nor underflow
  const auto root_det = [](const Cov2<S>& c) {
    const S rho = c.xy / std::sqrt(c.xx) / std::sqrt(c.yy);
    return std::sqrt(c.xx) * std::sqrt(c.yy) * std::sqrt(S(1) - rho * rho);
  };
  return std::uint32_t{1} << (root_det(e[b].cov) > root_det(e[a].cov) ? b : a);
}

// The gate and the weighting of the estimates e[0, n), combined as `fused_as`
// (e itself, or e with its shares_bearing members on the ray); n <= max_fusion_sources.
template <class S, class PointOnRay>
Fused<S> fuse_as(const Estimate<S>* e, const Estimate<S>* fused_as, std::size_t n, const FusionGate<S>& gate,
                 const BoxRay<S>& ray, PointOnRay&& point_on_ray) noexcept {
  std::uint32_t mask = 0;
  bool biased = false;
  for (std::size_t k = 0; k < n; ++k) {
    mask |= std::uint32_t{e[k].usable()} << k;
    biased = biased || e[k].bias.xx != S(0) || e[k].bias.yy != S(0);
  }
  for (;;) {
    const int members = bit_count(mask);
    if (members == 0) return {};
    if (members == 1) {
      std::size_t k = 0;
      while (!(mask >> k & 1u)) ++k;
      return {e[k].depth, e[k].xy, e[k].cov, mask, e[k].bias};
    }
    Combination<S> c = combine(fused_as, n, mask, ray, point_on_ray);
    if (c.statistic <= gate.threshold[c.dof]) {
      if (biased) c.fused.bias = fused_bias(fused_as, n, mask, c, ray);
      return c.fused;
    }
    mask = members == 2 ? wider_of_pair(e, n, mask) : mask & ~least_consistent(fused_as, n, mask, ray, point_on_ray);
  }
}

}  // namespace detail

// The fusion of one detection's estimates e[0, n) on the box's ray (estimates
// past max_fusion_sources are ignored); point_on_ray(z) gives the ray's ground
// point at z-depth z.
template <class S, class PointOnRay>
Fused<S> fuse(const Estimate<S>* e, std::size_t n, const FusionGate<S>& gate, const BoxRay<S>& ray,
              PointOnRay&& point_on_ray) noexcept {
  n = n < max_fusion_sources ? n : max_fusion_sources;
  bool shared = false;
  for (std::size_t k = 0; k < n; ++k) shared = shared || (e[k].shares_bearing && !e[k].on_ray);
  if (!shared) return detail::fuse_as(e, e, n, gate, ray, point_on_ray);
  Estimate<S> on_ray[max_fusion_sources];  // e, with its shares_bearing estimates on the ray where they can be
  for (std::size_t k = 0; k < n; ++k) {
    const Estimate<S> moved = e[k].shares_bearing && !e[k].on_ray ? detail::on_the_ray(e[k], ray) : e[k];
    on_ray[k] = moved.usable() ? moved : e[k];
  }
  return detail::fuse_as(e, on_ray, n, gate, ray, point_on_ray);
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
