// A streaming, heap-free least-squares polynomial of fixed degree over a known
// x window, for smoothing a track on a microcontroller.
//
// The basis is Legendre polynomials of u = (x - mid) * 2 / (x_max - x_min), so
// for samples spread over the window the normal matrix is nearly diagonal and
// its Cholesky factorisation stays accurate even in float (raw powers would not).
#pragma once

#include <cstddef>

#include "rangefuse/config.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

template <int Degree, class T = float>
class PolyFitAccumulator {
  static_assert(Degree >= 0, "Degree must be >= 0");

 public:
  static constexpr int terms = Degree + 1;

  static Result<PolyFitAccumulator> create(T x_min, T x_max) noexcept {
    if (!std::isfinite(x_min) || !std::isfinite(x_max) || !(x_min < x_max)) return {{}, Status::invalid_window};
    PolyFitAccumulator a;
    a.mid_ = x_min / T(2) + x_max / T(2);
    a.scale_ = T(2) / (x_max - x_min);
    return {a, Status::ok};
  }

  // Adds one sample; NaN samples (missed detections) and non-positive weights are skipped.
  void add(T x, T y, T weight = T(1)) noexcept {
    if (!std::isfinite(x) || !std::isfinite(y) || !(weight > T(0)) || !std::isfinite(weight)) return;
    T basis[terms];
    legendre(u_of(x), basis);
    for (int i = 0; i < terms; ++i) {
      for (int j = i; j < terms; ++j) gram_[i][j] += weight * basis[i] * basis[j];
      rhs_[i] += weight * basis[i] * y;
    }
    ++count_;
  }

  void reset() noexcept { *this = PolyFitAccumulator(mid_, scale_); }
  std::size_t count() const noexcept { return count_; }

  // Solves the normal equations by Cholesky; singular_fit when the samples do
  // not determine the polynomial.
  Status solve() noexcept {
    T l[terms][terms] = {};
    for (int j = 0; j < terms; ++j) {
      T d = gram_[j][j];
      for (int k = 0; k < j; ++k) d -= l[j][k] * l[j][k];
      // A pivot lost to cancellation means the samples do not pin this term down.
      if (!(d > gram_[j][j] * std::numeric_limits<T>::epsilon() * T(1000) && d > T(0))) return Status::singular_fit;
      l[j][j] = std::sqrt(d);
      for (int i = j + 1; i < terms; ++i) {
        T s = gram_[j][i];
        for (int k = 0; k < j; ++k) s -= l[i][k] * l[j][k];
        l[i][j] = s / l[j][j];
      }
    }
    T z[terms];
    for (int i = 0; i < terms; ++i) {
      T s = rhs_[i];
      for (int k = 0; k < i; ++k) s -= l[i][k] * z[k];
      z[i] = s / l[i][i];
    }
    // Back-substitution into a local, then published: with the stores to coef_
    // read back inside this loop, GCC 12.2 at -O2 (x86-64) dropped them, and
    // derivative() alone then read zeros (tests: optimised_firmware_pipeline_runs).
    T c[terms];
    for (int i = terms; i-- > 0;) {
      T s = z[i];
      for (int k = i + 1; k < terms; ++k) s -= l[k][i] * c[k];
      c[i] = s / l[i][i];
    }
    for (int i = 0; i < terms; ++i) coef_[i] = c[i];
    solved_ = true;
    return Status::ok;
  }

  // The fitted value at x; NaN before a successful solve().
  T operator()(T x) const noexcept {
    if (!solved_) return nan_v<T>;
    T basis[terms];
    legendre(u_of(x), basis);
    T value = T(0);
    for (int k = 0; k < terms; ++k) value += coef_[k] * basis[k];
    return value;
  }

  // dp/dx at x (velocity along a track); P'_{k+1} = P'_{k-1} + (2k + 1) P_k.
  T derivative(T x) const noexcept {
    if (!solved_) return nan_v<T>;
    T basis[terms], slope[terms];
    legendre(u_of(x), basis);
    slope[0] = T(0);
    if (terms > 1) slope[1] = T(1);
    for (int k = 1; k + 1 < terms; ++k) slope[k + 1] = slope[k - 1] + T(2 * k + 1) * basis[k];
    T value = T(0);
    for (int k = 0; k < terms; ++k) value += coef_[k] * slope[k];
    return value * scale_;
  }

  // Prefer create(); a default accumulator has the window [-1, 1].
  PolyFitAccumulator() = default;

 private:
  PolyFitAccumulator(T mid, T scale) : mid_(mid), scale_(scale) {}

  T u_of(T x) const noexcept { return (x - mid_) * scale_; }

  // P_0 .. P_Degree at u: (k + 1) P_{k+1} = (2k + 1) u P_k - k P_{k-1}.
  static void legendre(T u, T (&p)[terms]) noexcept {
    p[0] = T(1);
    if (terms > 1) p[1] = u;
    for (int k = 1; k + 1 < terms; ++k) p[k + 1] = (T(2 * k + 1) * u * p[k] - T(k) * p[k - 1]) / T(k + 1);
  }

  T mid_{0}, scale_{1};
  T gram_[terms][terms] = {};
  T rhs_[terms] = {};
  T coef_[terms] = {};
  std::size_t count_{0};
  bool solved_{false};
};

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
