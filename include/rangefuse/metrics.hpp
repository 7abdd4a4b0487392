// Scores of estimates against truth (docs/conventions.md, "Metrics"). Every function takes
// (truth, estimate, n); a pair with a NaN (or inf) on either side is excluded,
// and so is a pair whose truth makes a relative metric undefined (truth <= 0).
// The threshold metrics (delta_abs, delta_ratio) differ for the estimate: only
// a NaN one is excluded; an impossible one (inf, or <= 0 for a ratio) is a miss.
// Each returns the value with the number of pairs it used; with none, NaN.
// No heap: spearman takes caller scratch.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "rangefuse/config.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

struct MetricValue {
  double value;
  std::size_t count;
};

namespace detail {

inline bool finite_pair(double g, double e) noexcept { return std::isfinite(g) && std::isfinite(e); }
inline bool relative_pair(double g, double e) noexcept { return finite_pair(g, e) && g > 0.0; }
// Threshold metrics score every estimate but a NaN one (a missed detection).
inline bool scored_pair(double g, double e) noexcept { return std::isfinite(g) && !std::isnan(e); }

// Mean of term(g, e) over the pairs accepted by keep(g, e).
template <class T, class Keep, class Term>
MetricValue mean_over(const T* truth, const T* estimate, std::size_t n, Keep&& keep, Term&& term) noexcept {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double g = static_cast<double>(truth[i]), e = static_cast<double>(estimate[i]);
    if (!keep(g, e)) continue;
    sum += term(g, e);
    ++count;
  }
  return {count ? sum / static_cast<double>(count) : nan_v<double>, count};
}

}  // namespace detail

// Trajectories paper, eq. 10: DERR = |Z - Z'| / Z for one pair (a fraction); NaN
// when the pair is excluded.
inline double derr(double truth, double estimate) noexcept {
  return detail::relative_pair(truth, estimate) ? std::fabs(estimate - truth) / truth : nan_v<double>;
}

template <class T>
MetricValue mae(const T* truth, const T* estimate, std::size_t n) noexcept {
  return detail::mean_over(truth, estimate, n, detail::finite_pair,
                           [](double g, double e) { return std::fabs(e - g); });
}

template <class T>
MetricValue rmse(const T* truth, const T* estimate, std::size_t n) noexcept {
  MetricValue m =
      detail::mean_over(truth, estimate, n, detail::finite_pair, [](double g, double e) { return (e - g) * (e - g); });
  m.value = std::sqrt(m.value);
  return m;
}

// Mean relative error in percent (UGV thesis 4.1).
template <class T>
MetricValue mre(const T* truth, const T* estimate, std::size_t n) noexcept {
  return detail::mean_over(truth, estimate, n, detail::relative_pair,
                           [](double g, double e) { return 100.0 * std::fabs(e - g) / g; });
}

// FPV-to-BEV paper: mean of 1 - |e - g| / g, in percent.
template <class T>
MetricValue accuracy(const T* truth, const T* estimate, std::size_t n) noexcept {
  return detail::mean_over(truth, estimate, n, detail::relative_pair,
                           [](double g, double e) { return 100.0 * (1.0 - std::fabs(e - g) / g); });
}

// UGV thesis 4.1: the share of pairs with |e - g| <= threshold (absolute).
// A NaN estimate (a missed detection) is skipped; an infinite one is a miss.
template <class T>
MetricValue delta_abs(const T* truth, const T* estimate, std::size_t n, double threshold) noexcept {
  return detail::mean_over(truth, estimate, n, detail::scored_pair, [threshold](double g, double e) {
    return std::isfinite(e) && std::fabs(e - g) <= threshold ? 1.0 : 0.0;
  });
}

// The usual depth benchmark delta: the share with max(e/g, g/e) < 1.25^k. A
// NaN estimate is skipped; a non-positive or infinite one is an impossible
// depth and counts as a miss, never as an exclusion.
template <class T>
MetricValue delta_ratio(const T* truth, const T* estimate, std::size_t n, double k) noexcept {
  const double bound = std::pow(1.25, k);
  return detail::mean_over(
      truth, estimate, n, [](double g, double e) { return detail::scored_pair(g, e) && g > 0.0; },
      [bound](double g, double e) {
        return e > 0.0 && std::isfinite(e) && std::max(e / g, g / e) < bound ? 1.0 : 0.0;
      });
}

// Coefficient of determination of the estimate as a prediction of the truth:
// 1 - sum (g - e)^2 / sum (g - mean g)^2; NaN when the truth is constant.
template <class T>
MetricValue r2(const T* truth, const T* estimate, std::size_t n) noexcept {
  const MetricValue mean_truth =
      detail::mean_over(truth, estimate, n, detail::finite_pair, [](double g, double) { return g; });
  double ssr = 0.0, sst = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double g = static_cast<double>(truth[i]), e = static_cast<double>(estimate[i]);
    if (!detail::finite_pair(g, e)) continue;
    ssr += (g - e) * (g - e);
    sst += (g - mean_truth.value) * (g - mean_truth.value);
  }
  return {sst > 0.0 ? 1.0 - ssr / sst : nan_v<double>, mean_truth.count};
}

// MAE per band [edges[b], edges[b+1]) of the truth (Monodepth thesis Table 4.1);
// out has n_edges - 1 entries, NaN for an empty band.
template <class T>
void binned_mae(const T* truth, const T* estimate, std::size_t n, const double* edges, std::size_t n_edges,
                MetricValue* out) noexcept {
  for (std::size_t b = 0; b + 1 < n_edges; ++b) {
    const double lo = edges[b], hi = edges[b + 1];
    out[b] = detail::mean_over(
        truth, estimate, n, [lo, hi](double g, double e) { return detail::finite_pair(g, e) && g >= lo && g < hi; },
        [](double g, double e) { return std::fabs(e - g); });
  }
}

struct Covariance {
  double xx, xy, yy;
  std::size_t count;
  double mean_x, mean_y;
};

// The 2x2 sample covariance of (x, y) with ddof = 1, as numpy.cov.
template <class T>
Covariance covariance(const T* x, const T* y, std::size_t n) noexcept {
  double sx = 0, sy = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!detail::finite_pair(static_cast<double>(x[i]), static_cast<double>(y[i]))) continue;
    sx += static_cast<double>(x[i]), sy += static_cast<double>(y[i]), ++count;
  }
  const double mx = count ? sx / static_cast<double>(count) : nan_v<double>;
  const double my = count ? sy / static_cast<double>(count) : nan_v<double>;
  if (count < 2) return {nan_v<double>, nan_v<double>, nan_v<double>, count, mx, my};
  double xx = 0, xy = 0, yy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = static_cast<double>(x[i]), b = static_cast<double>(y[i]);
    if (!detail::finite_pair(a, b)) continue;
    xx += (a - mx) * (a - mx), xy += (a - mx) * (b - my), yy += (b - my) * (b - my);
  }
  const double dof = static_cast<double>(count - 1);
  return {xx / dof, xy / dof, yy / dof, count, mx, my};
}

// FPV-to-BEV paper, Problem Statement: the covariance drawn as an ellipse.
// width and height are the full axis lengths 2 n_std sqrt(lambda) of the major
// and minor axes; angle (radians) is the major axis's direction from +x.
struct Ellipse {
  double cx, cy, width, height, angle;
  std::size_t count;
};

// The n_std ellipse of the covariance [[xx, xy], [xy, yy]] centred at (cx, cy).
inline Ellipse ellipse_of(double cx, double cy, double xx, double xy, double yy, double n_std,
                          std::size_t count) noexcept {
  // Eigenvalues of [[a, b], [b, d]]: mean +- hypot((a - d) / 2, b).
  const double half_gap = std::hypot((xx - yy) / 2.0, xy), centre = (xx + yy) / 2.0;
  const double major = centre + half_gap, minor = std::max(centre - half_gap, 0.0);
  const double angle = 0.5 * std::atan2(2.0 * xy, xx - yy);
  return {cx, cy, 2.0 * n_std * std::sqrt(major), 2.0 * n_std * std::sqrt(minor), angle, count};
}

template <class T>
Ellipse covariance_ellipse(const T* x, const T* y, std::size_t n, double n_std) noexcept {
  const Covariance c = covariance(x, y, n);
  if (c.count < 2) return {nan_v<double>, nan_v<double>, nan_v<double>, nan_v<double>, nan_v<double>, c.count};
  return ellipse_of(c.mean_x, c.mean_y, c.xx, c.xy, c.yy, n_std, c.count);
}

namespace detail {

// Order-preserving unsigned key of a double: flip all bits of negatives, the
// sign bit of the rest; -0.0 and 0.0 get adjacent keys and are tied by value.
inline std::uint64_t sort_key(double v) noexcept {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return (bits >> 63) ? ~bits : bits | (std::uint64_t{1} << 63);
}

// LSD radix argsort, 16 bits a pass; stable. keys/order are the input (order
// 0..n-1 on entry); the *_tmp buffers hold n each. counts holds 65536.
inline void radix_argsort(std::uint64_t* keys, std::uint32_t* order, std::uint64_t* keys_tmp, std::uint32_t* order_tmp,
                          std::size_t n, std::uint32_t* counts) noexcept {
  for (int shift = 0; shift < 64; shift += 16) {
    std::fill(counts, counts + 65536, 0u);
    for (std::size_t i = 0; i < n; ++i) ++counts[(keys[i] >> shift) & 0xFFFF];
    if (counts[(keys[0] >> shift) & 0xFFFF] == n) continue;  // this digit is the same everywhere
    std::uint32_t total = 0;
    for (std::size_t d = 0; d < 65536; ++d) {
      const std::uint32_t c = counts[d];
      counts[d] = total;
      total += c;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t slot = counts[(keys[i] >> shift) & 0xFFFF]++;
      keys_tmp[slot] = keys[i], order_tmp[slot] = order[i];
    }
    std::swap_ranges(keys_tmp, keys_tmp + n, keys);
    std::swap_ranges(order_tmp, order_tmp + n, order);
  }
}

// ranks[i] = 1-based rank of values[i], ties sharing their average rank (scipy).
inline void average_ranks(const double* values, std::size_t n, std::uint64_t* keys, std::uint32_t* order,
                          std::uint64_t* keys_tmp, std::uint32_t* order_tmp, std::uint32_t* counts,
                          double* ranks) noexcept {
  for (std::size_t i = 0; i < n; ++i) keys[i] = sort_key(values[i]), order[i] = static_cast<std::uint32_t>(i);
  radix_argsort(keys, order, keys_tmp, order_tmp, n, counts);
  for (std::size_t start = 0; start < n;) {
    std::size_t end = start + 1;
    while (end < n && values[order[end]] == values[order[start]]) ++end;
    const double rank = (static_cast<double>(start + 1) + static_cast<double>(end)) / 2.0;
    for (std::size_t j = start; j < end; ++j) ranks[order[j]] = rank;
    start = end;
  }
}

// Neumaier's compensated sum: the rounding error of each addition is carried,
// so a million terms add up to about one rounding.
struct CompensatedSum {
  double sum{0}, carry{0};
  void add(double v) noexcept {
    const double t = sum + v;
    carry += std::fabs(sum) >= std::fabs(v) ? (sum - t) + v : (v - t) + sum;
    sum = t;
  }
  double value() const noexcept { return sum + carry; }
};

// Pearson correlation of two rank vectors; ranks 1..n (ties averaged) always
// have the mean (n + 1) / 2.
inline double rank_pearson(const double* a, const double* b, std::size_t n) noexcept {
  const double mean = (static_cast<double>(n) + 1.0) / 2.0;
  CompensatedSum sab, saa, sbb;
  for (std::size_t i = 0; i < n; ++i) {
    const double da = a[i] - mean, db = b[i] - mean;
    sab.add(da * db), saa.add(da * da), sbb.add(db * db);
  }
  return sab.value() / std::sqrt(saa.value() * sbb.value());
}

}  // namespace detail

// Scratch for spearman over n pairs: buffers of n doubles and keys and indices.
struct SpearmanScratch {
  double* a;              // 4 * n
  std::uint64_t* keys;    // 2 * n
  std::uint32_t* order;   // 2 * n
  std::uint32_t* counts;  // 65536
};

// Spearman rank correlation with ties given their average rank, as
// scipy.stats.spearmanr; NaN for fewer than 2 pairs or a constant side.
inline MetricValue spearman(const double* truth, const double* estimate, std::size_t n, SpearmanScratch s) noexcept {
  double* g = s.a;
  double* e = s.a + n;
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!detail::finite_pair(truth[i], estimate[i])) continue;
    g[count] = truth[i], e[count] = estimate[i], ++count;
  }
  if (count < 2) return {nan_v<double>, count};
  double* rank_g = s.a + 2 * n;
  double* rank_e = s.a + 3 * n;
  detail::average_ranks(g, count, s.keys, s.order, s.keys + n, s.order + n, s.counts, rank_g);
  detail::average_ranks(e, count, s.keys, s.order, s.keys + n, s.order + n, s.counts, rank_e);
  return {detail::rank_pearson(rank_g, rank_e, count), count};
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
