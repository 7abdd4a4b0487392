// Least-squares fits (Eigen layer; docs/conventions.md, "Fits and trajectories").
//
// fit_polynomial maps x onto u = (x - mid) * scale in [-1, 1] (numpy's
// Polynomial.fit domain scaling; subtracting mid first keeps u exact for
// timestamps near 1.7e9) and solves the weighted Vandermonde system by
// Householder QR, streamed over blocks of rows (TSQR), so degree 10 on such
// timestamps keeps full precision where raw powers (numpy.polyfit) cannot.
// Weights multiply the unsquared residuals, as numpy's `w` does.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "rangefuse/config.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

// p(x) = sum_k c_k u^k with u = (x - mid) * scale; the fit's domain [lo, hi]
// maps onto u in [-1, 1].
template <class T = double>
struct Polynomial {
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  Vector window_coef = Vector::Zero(1);
  T lo{-1}, hi{1};
  T rmse{nan_v<T>}, r2{nan_v<T>};
  std::size_t count{0};

  // From ascending coefficients in powers of x itself (domain [-1, 1], u = x).
  static Polynomial from_coef(const Vector& coef) {
    Polynomial p;
    p.window_coef = coef.size() ? coef : Vector::Zero(1);
    return p;
  }

  int degree() const noexcept { return static_cast<int>(window_coef.size()) - 1; }
  T mid() const noexcept { return lo / T(2) + hi / T(2); }
  T scale() const noexcept { return hi > lo ? T(2) / (hi - lo) : T(1); }

  T operator()(T x) const noexcept {
    const T u = (x - mid()) * scale();
    T value = T(0);
    for (Eigen::Index k = window_coef.size(); k-- > 0;) value = value * u + window_coef(k);
    return value;
  }

  // d/dx p: the window derivative times du/dx = scale.
  Polynomial derivative() const {
    Polynomial d = *this;
    d.rmse = d.r2 = nan_v<T>;
    if (degree() == 0) {
      d.window_coef = Vector::Zero(1);
      return d;
    }
    d.window_coef.resize(degree());
    for (int k = 1; k <= degree(); ++k) d.window_coef(k - 1) = window_coef(k) * T(k) * scale();
    return d;
  }

  // Ascending coefficients in powers of x: p(x) = sum_k a_k x^k. Ill-conditioned
  // far from 0 (as numpy's convert().coef is); evaluate with operator() instead.
  Vector coef() const {
    // Horner in polynomial arithmetic: q <- q * (scale x - scale mid) + c_k.
    Vector q = Vector::Zero(window_coef.size());
    const T a = scale(), b = -mid() * scale();
    for (Eigen::Index k = window_coef.size(); k-- > 0;) {
      Vector next = Vector::Zero(q.size());
      for (Eigen::Index j = 0; j + 1 < q.size(); ++j) {
        next(j + 1) += q(j) * a;
        next(j) += q(j) * b;
      }
      next(0) += window_coef(k);
      q = next;
    }
    return q;
  }
};

namespace detail {

// Rows of the augmented least-squares problem [w * V(u) | w * y], reduced to
// the (degree + 2) x (degree + 2) triangle R of its QR factorisation, block by block.
template <class T>
class StreamingQR {
 public:
  explicit StreamingQR(int columns, Eigen::Index block = 1024)
      : columns_(columns),
        block_(block),
        r_(Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>::Zero(columns, columns)),
        stack_(block + columns, columns) {}

  // Appends one row; the last entry is the right-hand side.
  template <class RowFn>
  void add_row(RowFn&& fill) {
    fill(stack_.row(columns_ + pending_));
    if (++pending_ == block_) flush();
  }

  const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& triangle() {
    flush();
    return r_;
  }

 private:
  void flush() {
    if (pending_ == 0) return;
    stack_.topRows(columns_) = r_;
    Eigen::HouseholderQR<Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>> qr(stack_.topRows(columns_ + pending_));
    const auto& packed = qr.matrixQR();
    r_.setZero();
    const Eigen::Index rows = std::min<Eigen::Index>(columns_, columns_ + pending_);
    r_.topRows(rows) = packed.topRows(rows).template triangularView<Eigen::Upper>();
    pending_ = 0;
  }

  int columns_;
  Eigen::Index block_, pending_{0};
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> r_, stack_;
};

template <class T>
bool usable(T x, T y, T w) noexcept {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(w) && w > T(0);
}

// The number of distinct usable x values, counted up to `limit` (the fits only
// need to know whether there are more than the degree).
template <class T>
std::size_t distinct_x(const T* x, const T* y, const T* w, std::size_t n, std::size_t limit) {
  std::vector<T> seen;
  for (std::size_t i = 0; i < n && seen.size() < limit; ++i) {
    if (usable(x[i], y[i], w ? w[i] : T(1)) && std::find(seen.begin(), seen.end(), x[i]) == seen.end()) {
      seen.push_back(x[i]);
    }
  }
  return seen.size();
}

template <class T, class Row>
void fill_row(Row&& row, T u, T weight, T y, int degree) {
  T power = weight;
  for (int k = 0; k <= degree; ++k, power *= u) row(k) = power;
  row(degree + 1) = weight * y;
}

// Unweighted RMSE and R^2 of p over the usable points.
template <class T>
void score_fit(Polynomial<T>& p, const T* x, const T* y, const T* w, std::size_t n) {
  T sum = 0, count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (usable(x[i], y[i], w ? w[i] : T(1))) sum += y[i], count += 1;
  }
  const T mean = sum / count;
  T ssr = 0, sst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!usable(x[i], y[i], w ? w[i] : T(1))) continue;
    const T r = y[i] - p(x[i]), d = y[i] - mean;
    ssr += r * r, sst += d * d;
  }
  p.rmse = std::sqrt(ssr / count);
  p.r2 = sst > T(0) ? T(1) - ssr / sst : (ssr == T(0) ? T(1) : nan_v<T>);
  p.count = static_cast<std::size_t>(count);
}

}  // namespace detail

// Weighted least-squares polynomial of `degree` (weights may be null). Points
// whose x, y or weight is NaN, or whose weight is 0, are skipped.
template <class T>
Status fit_polynomial(const T* x, const T* y, const T* w, std::size_t n, int degree, Polynomial<T>* out) {
  if (degree < 0) return Status::negative_degree;
  for (std::size_t i = 0; w && i < n; ++i) {
    if (w[i] < T(0) || std::isinf(w[i])) return Status::negative_weight;
  }
  const std::size_t distinct = detail::distinct_x(x, y, w, n, static_cast<std::size_t>(degree) + 1);
  if (distinct == 0) return Status::too_few_points;
  if (distinct <= static_cast<std::size_t>(degree)) return Status::degree_too_high;
  Polynomial<T> p;
  p.lo = std::numeric_limits<T>::infinity(), p.hi = -std::numeric_limits<T>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    if (detail::usable(x[i], y[i], w ? w[i] : T(1))) p.lo = std::min(p.lo, x[i]), p.hi = std::max(p.hi, x[i]);
  }
  const T mid = p.mid(), scale = p.scale();
  detail::StreamingQR<T> qr(degree + 2);
  for (std::size_t i = 0; i < n; ++i) {
    const T weight = w ? w[i] : T(1);
    if (!detail::usable(x[i], y[i], weight)) continue;
    qr.add_row([&](auto row) { detail::fill_row<T>(row, (x[i] - mid) * scale, weight, y[i], degree); });
  }
  const auto& r = qr.triangle();
  const auto upper = r.topLeftCorner(degree + 1, degree + 1);
  for (int k = 0; k <= degree; ++k) {
    if (!(std::fabs(upper(k, k)) > T(0))) return Status::degenerate_fit;
  }
  p.window_coef = upper.template triangularView<Eigen::Upper>().solve(r.col(degree + 1).head(degree + 1));
  detail::score_fit(p, x, y, w, n);
  *out = p;
  return Status::ok;
}

enum class DegreeMethod : std::uint8_t { cv, aic, bic };

namespace detail {

template <class T>
T residual_sum(const Polynomial<T>& p, const T* x, const T* y, const std::vector<std::size_t>& idx) {
  T ssr = 0;
  for (const std::size_t i : idx) {
    const T r = y[i] - p(x[i]);
    ssr += r * r;
  }
  return ssr;
}

// k-fold cross-validated mean squared error and its standard error over the
// folds; fold of the j-th usable point is j % folds, so every fold spans the
// whole x range. NaN if a fold cannot be fitted.
template <class T>
void cross_validated_mse(const T* x, const T* y, const std::vector<std::size_t>& idx, int degree, int folds, T* mean,
                         T* standard_error) {
  T total = 0, fold_sum = 0, fold_sq = 0;
  for (int f = 0; f < folds; ++f) {
    std::vector<T> tx, ty;
    std::vector<std::size_t> held;
    for (std::size_t j = 0; j < idx.size(); ++j) {
      if (static_cast<int>(j % static_cast<std::size_t>(folds)) == f) {
        held.push_back(idx[j]);
      } else {
        tx.push_back(x[idx[j]]), ty.push_back(y[idx[j]]);
      }
    }
    Polynomial<T> p;
    if (held.empty() || fit_polynomial<T>(tx.data(), ty.data(), nullptr, tx.size(), degree, &p) != Status::ok) {
      *mean = *standard_error = nan_v<T>;
      return;
    }
    const T sse = residual_sum(p, x, y, held), mse = sse / static_cast<T>(held.size());
    total += sse, fold_sum += mse, fold_sq += mse * mse;
  }
  const T k = static_cast<T>(folds), fold_mean = fold_sum / k;
  *mean = total / static_cast<T>(idx.size());
  *standard_error = std::sqrt(std::max(fold_sq / k - fold_mean * fold_mean, T(0)) / (k - T(1)));
}

}  // namespace detail

// The degree in [0, max_degree] chosen by the criterion: for "cv", the lowest
// degree whose k-fold cross-validated MSE is within one standard error of the
// best (the one-standard-error rule, which resists over-fitting); for "aic" and
// "bic", the minimum over k = d + 1 coefficients of
//   AICc = n ln(RSS/n) + 2k + 2k(k+1)/(n-k-1)    (Hurvich and Tsai, 1989)
//   BIC  = n ln(RSS/n) + k ln n + 2k(k+1)/(n-k-1)  (the same small-sample term),
// ties to the lower degree, over the degrees that leave n - k - 1 >= 1 (so at
// least two residual degrees of freedom: the interpolating polynomial, whose RSS
// is only rounding, is never a candidate). Degrees the points cannot support are
// not considered.
template <class T>
Status select_degree(const T* x, const T* y, std::size_t n, int max_degree, DegreeMethod method, int folds, int* best) {
  if (max_degree < 0) return Status::negative_degree;
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < n; ++i) {
    if (detail::usable(x[i], y[i], T(1))) idx.push_back(i);
  }
  const std::size_t distinct = detail::distinct_x<T>(x, y, nullptr, n, static_cast<std::size_t>(max_degree) + 1);
  if (distinct == 0) return Status::too_few_points;
  const T count = static_cast<T>(idx.size());
  std::vector<T> score, error;
  for (int d = 0; d <= max_degree && static_cast<std::size_t>(d) < distinct; ++d) {
    const T k = T(d + 1), residual_dof = count - k - T(1);
    if (method != DegreeMethod::cv && !(residual_dof >= T(1))) break;
    T value = nan_v<T>, se = T(0);
    if (method == DegreeMethod::cv) {
      detail::cross_validated_mse(x, y, idx, d, folds, &value, &se);
    } else {
      Polynomial<T> p;
      if (fit_polynomial<T>(x, y, nullptr, n, d, &p) == Status::ok) {
        const T rss = std::max(detail::residual_sum(p, x, y, idx), std::numeric_limits<T>::min());
        const T penalty = method == DegreeMethod::aic ? T(2) : std::log(count);
        value = count * std::log(rss / count) + penalty * k + T(2) * k * (k + T(1)) / residual_dof;
      }
    }
    score.push_back(value), error.push_back(se);
  }
  std::size_t argmin = score.size();
  for (std::size_t d = 0; d < score.size(); ++d) {
    if (!std::isnan(score[d]) && (argmin == score.size() || score[d] < score[argmin])) argmin = d;
  }
  if (argmin == score.size()) return Status::too_few_points;
  const T bound = score[argmin] + error[argmin];
  std::size_t chosen = argmin;
  for (std::size_t d = 0; d < argmin; ++d) {
    if (score[d] <= bound) {
      chosen = d;
      break;
    }
  }
  *best = static_cast<int>(chosen);
  return Status::ok;
}

// y = intercept + X coef by least squares (Monodepth thesis eq. 3.11). X is
// row-major n x p; rows with any NaN are skipped.
template <class T>
struct LinearModel {
  Eigen::Matrix<T, Eigen::Dynamic, 1> coef;
  T intercept{0};
};

template <class T>
Status fit_linear(const T* X, const T* y, std::size_t n, std::size_t p, LinearModel<T>* out) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < n; ++i) {
    bool ok = std::isfinite(y[i]);
    for (std::size_t j = 0; j < p; ++j) ok = ok && std::isfinite(X[i * p + j]);
    if (ok) rows.push_back(i);
  }
  if (rows.size() < p + 1) return Status::too_few_points;
  const auto cols = static_cast<Eigen::Index>(p + 1);
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> A(static_cast<Eigen::Index>(rows.size()), cols);
  Eigen::Matrix<T, Eigen::Dynamic, 1> b(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto row = static_cast<Eigen::Index>(r);
    A(row, 0) = T(1);
    for (std::size_t j = 0; j < p; ++j) A(row, static_cast<Eigen::Index>(j + 1)) = X[rows[r] * p + j];
    b(row) = y[rows[r]];
  }
  const Eigen::ColPivHouseholderQR<Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>> qr(A);
  if (qr.rank() < cols) return Status::degenerate_fit;
  const Eigen::Matrix<T, Eigen::Dynamic, 1> solution = qr.solve(b);
  out->intercept = solution(0);
  out->coef = solution.tail(cols - 1);
  return Status::ok;
}

enum class DepthSpace : std::uint8_t { inverse, depth };

// Aligns relative depth to metric points: in inverse space 1/metric ~ scale *
// relative + shift, in depth space metric ~ scale * relative + shift. Points are
// used where relative and metric are finite, metric > 0 and mask (if given) is
// set. With `robust`, Huber IRLS (k = 1.345 MAD-scaled residuals) follows the
// least-squares start.
template <class T>
Status fit_scale_shift(const T* relative, const T* metric, const bool* mask, std::size_t n, DepthSpace space,
                       bool robust, T* scale, T* shift) {
  std::vector<T> u, v;
  for (std::size_t i = 0; i < n; ++i) {
    if ((mask && !mask[i]) || !std::isfinite(relative[i]) || !std::isfinite(metric[i]) || !(metric[i] > T(0))) {
      continue;
    }
    u.push_back(relative[i]);
    v.push_back(space == DepthSpace::inverse ? T(1) / metric[i] : metric[i]);
  }
  if (u.size() < 2) return Status::too_few_points;
  std::vector<T> weights(u.size(), T(1));
  const int iterations = robust ? 50 : 1;
  for (int it = 0; it < iterations; ++it) {
    T sw = 0, su = 0, sv = 0;
    for (std::size_t i = 0; i < u.size(); ++i) sw += weights[i], su += weights[i] * u[i], sv += weights[i] * v[i];
    const T mu = su / sw, mv = sv / sw;
    T suu = 0, suv = 0;
    for (std::size_t i = 0; i < u.size(); ++i) {
      suu += weights[i] * (u[i] - mu) * (u[i] - mu), suv += weights[i] * (u[i] - mu) * (v[i] - mv);
    }
    if (!(suu > T(0))) return Status::degenerate_fit;
    *scale = suv / suu;
    *shift = mv - *scale * mu;
    if (!robust) break;
    std::vector<T> residual(u.size());
    for (std::size_t i = 0; i < u.size(); ++i) residual[i] = std::fabs(v[i] - (*scale * u[i] + *shift));
    std::vector<T> sorted = residual;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const T sigma = sorted[sorted.size() / 2] / T(0.6744897501960817);
    if (!(sigma > T(0))) break;  // more than half the points fit exactly
    const T k = T(1.345) * sigma;
    for (std::size_t i = 0; i < u.size(); ++i) weights[i] = residual[i] <= k ? T(1) : k / residual[i];
  }
  return Status::ok;
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
