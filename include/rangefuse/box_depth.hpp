// The depth of an object inside its box (docs/conventions.md, "Depth inside boxes").
//
// Which pixels: the pixel-centre rule of box.hpp, clipped to the image.
// Which values: a pixel is valid when it is finite, > 0 and inside
// [valid_min, valid_max] (map units). Zero means "no data" (RealSense, Middlebury).
// A box with no valid pixel gives NaN and a count of 0; the value is then
// multiplied by `scale`.
//
// Statistics and their papers:
//   mean          UGV thesis 3.3.4
//   median        Monodepth thesis (median depth inside a box); numpy's even-count rule
//   mode          FPV-to-BEV paper, Algorithm 2; integers exact, floats binned by bin_width
//   center        Trajectories paper, Algorithm 2: the pixel under the box centre
//   percentile    numpy's 'linear' method
//   min           nearest surface
//   trimmed_mean  scipy.stats.trim_mean(valid, q / 100)
//   mad           scipy.stats.median_abs_deviation: median(|v - median(v)|), a robust spread
//   weighted      Monodepth thesis eqs. 3.8-3.10, read as the weighted mean
//                 (outer_weight * sum_outer + inner_weight * sum_inner) /
//                 (outer_weight * n_outer + inner_weight * n_inner)
//
// No heap: the caller passes a scratch buffer sized by box_depth_scratch_size().
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "rangefuse/box.hpp"
#include "rangefuse/image_view.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {

enum class Statistic : std::uint8_t { mean, median, mode, center, percentile, min, trimmed_mean, weighted, mad };

// The options a statistic reads (bit flags); the bindings refuse the others.
enum StatisticOption : std::uint8_t { option_q = 1, option_bin_width = 2, option_shrink_weights = 4 };

// One row per statistic, in Statistic's order: its name and the options it
// reads. With detail::statistic_kernels below (its checks, scratch and
// kernel), this is the single source every layer derives its list from.
struct StatisticName {
  Statistic stat;
  const char* name;
  std::uint8_t options;
};

constexpr StatisticName statistic_names[] = {
    {Statistic::mean, "mean", 0},
    {Statistic::median, "median", 0},
    {Statistic::mode, "mode", option_bin_width},
    {Statistic::center, "center", 0},
    {Statistic::percentile, "percentile", option_q},
    {Statistic::min, "min", 0},
    {Statistic::trimmed_mean, "trimmed_mean", option_q},
    {Statistic::weighted, "weighted", option_shrink_weights},
    {Statistic::mad, "mad", 0},
};
constexpr std::size_t statistic_count = sizeof(statistic_names) / sizeof(statistic_names[0]);

constexpr bool statistic_names_in_order() noexcept {
  for (std::size_t i = 0; i < statistic_count; ++i) {
    if (static_cast<std::size_t>(statistic_names[i].stat) != i) return false;
  }
  return true;
}
static_assert(statistic_names_in_order(), "statistic_names must list the statistics in Statistic's order");

constexpr bool is_statistic(Statistic stat) noexcept { return static_cast<std::size_t>(stat) < statistic_count; }

struct BoxDepthOptions {
  Statistic stat{Statistic::median};
  double q{nan_v<double>};          // percentile in [0, 100]; trimmed_mean: percent cut per end, [0, 50]
  double bin_width{nan_v<double>};  // mode: bin width in map units (required for float maps)
  double shrink{nan_v<double>};     // weighted: side ratio of the inner box, (0, 1]
  double inner_weight{1.0};         // weighted: weight of pixels in the inner box
  double outer_weight{0.0};         // weighted: weight of pixels in the outer ring
  double valid_min{-std::numeric_limits<double>::infinity()};
  double valid_max{std::numeric_limits<double>::infinity()};
  double scale{1.0};
  // Size of the image the boxes refer to; NaN means the depth map itself.
  double boxes_width{nan_v<double>}, boxes_height{nan_v<double>};
};

// One box's result: the statistic times scale (NaN when count == 0) and the
// number of valid pixels in the box (0 or 1 for center).
struct DepthValue {
  double value;
  std::size_t count;
};

template <class T>
struct BoxDepthScratch {
  T* values{nullptr};
  std::size_t value_capacity{0};
  std::uint32_t* counts{nullptr};
  std::size_t count_capacity{0};
};

struct ScratchSize {
  std::size_t values;  // elements of T
  std::size_t counts;  // std::uint32_t histogram bins
};

namespace detail {

template <class T>
constexpr bool is_depth_type_v = std::is_same<T, std::uint8_t>::value || std::is_same<T, std::uint16_t>::value ||
                                 std::is_same<T, float>::value || std::is_same<T, double>::value;

// Values sampled to bracket an order statistic (Floyd-Rivest selection).
constexpr std::size_t selection_sample = 4096;

inline bool is_percent(double q, double hi) noexcept { return q >= 0.0 && q <= hi; }

// The options each statistic reads, checked (the rows of statistic_kernels).
inline Status check_nothing(const BoxDepthOptions&) noexcept { return Status::ok; }
inline Status check_percentile(const BoxDepthOptions& o) noexcept {
  return is_percent(o.q, 100.0) ? Status::ok : Status::invalid_q;
}
inline Status check_trim(const BoxDepthOptions& o) noexcept {
  return is_percent(o.q, 50.0) ? Status::ok : Status::invalid_trim;
}
template <class T>
Status check_mode(const BoxDepthOptions& o) noexcept {
  if (std::isnan(o.bin_width)) return std::is_floating_point<T>::value ? Status::missing_bin_width : Status::ok;
  return is_positive_finite(o.bin_width) ? Status::ok : Status::invalid_bin_width;
}
inline Status check_weights(const BoxDepthOptions& o) noexcept {
  if (!(o.shrink > 0.0 && o.shrink <= 1.0)) return Status::invalid_shrink;
  const bool finite = std::isfinite(o.inner_weight) && std::isfinite(o.outer_weight);
  const bool ok = finite && o.inner_weight >= 0.0 && o.outer_weight >= 0.0 && o.inner_weight + o.outer_weight > 0.0;
  return ok ? Status::ok : Status::invalid_weights;
}

template <class T>
Status check_stat_options(const BoxDepthOptions& o) noexcept;  // defined with statistic_kernels

}  // namespace detail

template <class T>
Status check_box_depth_options(const BoxDepthOptions& o) noexcept {
  static_assert(detail::is_depth_type_v<T>, "depth maps are uint8, uint16, float or double");
  const Status stat = detail::check_stat_options<T>(o);
  if (stat != Status::ok) return stat;
  if (std::isnan(o.valid_min) || std::isnan(o.valid_max)) return Status::invalid_valid_limits;
  if (!(o.valid_min <= o.valid_max)) return Status::inverted_valid_limits;
  if (!is_positive_finite(o.scale)) return Status::invalid_scale;
  const bool no_size = std::isnan(o.boxes_width) && std::isnan(o.boxes_height);
  if (!no_size && check_image_size(o.boxes_width, o.boxes_height) != Status::ok) return Status::invalid_boxes_size;
  return Status::ok;
}

namespace detail {

// Quiet (non-signalling) comparisons: NaN compares false, and the compiler may
// evaluate both sides without branches, so the pixel loops vectorise.
template <class T>
bool at_least(T v, T bound) noexcept {
  if constexpr (std::is_floating_point<T>::value) return std::isgreaterequal(v, bound);
  return v >= bound;
}

template <class T>
bool at_most(T v, T bound) noexcept {
  if constexpr (std::is_floating_point<T>::value) return std::islessequal(v, bound);
  return v <= bound;
}

template <class T>
bool below(T v, T bound) noexcept {
  if constexpr (std::is_floating_point<T>::value) return std::isless(v, bound);
  return v < bound;
}

// a && b without the branch: both sides are already evaluated.
inline bool both(bool a, bool b) noexcept { return a & b; }

// valid <=> lo <= v <= hi, with NaN failing both comparisons.
template <class T>
struct ValidRange {
  T lo, hi;
  bool contains(T v) const noexcept { return both(at_least(v, lo), at_most(v, hi)); }
};

// The smallest float f with double(f) >= x (or the largest with <= x when up is false).
template <class T>
T round_limit(double x, bool up) noexcept {
  const double top = static_cast<double>(std::numeric_limits<T>::max());
  if (x > top) return up ? std::numeric_limits<T>::infinity() : std::numeric_limits<T>::max();
  if (x < -top) return up ? -std::numeric_limits<T>::max() : -std::numeric_limits<T>::infinity();
  T f = static_cast<T>(x);
  if (up && static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<T>::infinity());
  if (!up && static_cast<double>(f) > x) f = std::nextafter(f, -std::numeric_limits<T>::infinity());
  return f;
}

template <class T>
ValidRange<T> valid_range(const BoxDepthOptions& o) noexcept {
  if constexpr (std::is_floating_point<T>::value) {
    const T lo = std::max(std::numeric_limits<T>::denorm_min(), round_limit<T>(o.valid_min, true));
    const T hi = std::min(std::numeric_limits<T>::max(), round_limit<T>(o.valid_max, false));
    return {lo, hi};
  } else {
    const double top = static_cast<double>(std::numeric_limits<T>::max());
    const double lo = std::max(1.0, std::ceil(o.valid_min));
    const double hi = std::min(top, std::floor(o.valid_max));
    if (!(lo <= hi)) return {T(1), T(0)};  // empty
    return {static_cast<T>(lo), static_cast<T>(hi)};
  }
}

// Calls row_fn(pointer to the first pixel, count, column stride) for each row of r.
template <class T, class RowFn>
void for_each_row(const ImageView<T>& image, const PixelRange& r, RowFn&& row_fn) noexcept {
  if (r.empty()) return;
  for (std::ptrdiff_t row = r.row_begin; row < r.row_end; ++row) {
    row_fn(image.row(row) + r.col_begin * image.col_stride, r.col_end - r.col_begin, image.col_stride);
  }
}

template <class T>
using Sum = typename std::conditional<std::is_floating_point<T>::value, double, std::uint64_t>::type;

template <class T>
struct SumCount {
  Sum<T> sum{};
  std::size_t count{0};
};

// Pixels summed per block: the block's partial sums stay exact for integers
// (256 * 65535 < 2^32) and within 8 rounding steps for floats.
constexpr std::ptrdiff_t sum_block = 256;
template <class T>
using BlockSum = typename std::conditional<std::is_floating_point<T>::value, T, std::uint32_t>::type;

// Sum of up to sum_block contiguous pixels by pairwise halving: every step is
// elementwise, so it vectorises without reassociating a reduction.
template <class T>
SumCount<T> sum_block_valid(const T* p, std::ptrdiff_t length, const ValidRange<T>& valid) noexcept {
  BlockSum<T> lanes[sum_block];
  // A count as wide as the lanes keeps the comparison masks one vector type.
  typename std::conditional<sizeof(BlockSum<T>) == 8, std::uint64_t, std::uint32_t>::type count = 0;
  for (std::ptrdiff_t j = 0; j < length; ++j) {
    const bool ok = valid.contains(p[j]);
    lanes[j] = ok ? static_cast<BlockSum<T>>(p[j]) : BlockSum<T>(0);
    count += ok;
  }
  std::fill(lanes + length, lanes + sum_block, BlockSum<T>(0));
  for (std::ptrdiff_t width = sum_block / 2; width >= 8; width /= 2) {
    for (std::ptrdiff_t j = 0; j < width; ++j) lanes[j] += lanes[j + width];
  }
  BlockSum<T> total = 0;
  for (std::ptrdiff_t j = 0; j < 8; ++j) total += lanes[j];
  return {static_cast<Sum<T>>(total), count};
}

template <class T>
SumCount<T> sum_valid(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid) noexcept {
  SumCount<T> total;
  for_each_row(image, r, [&](const T* p, std::ptrdiff_t n, std::ptrdiff_t step) {
    std::ptrdiff_t c = 0;
    if (step == 1) {
      for (; c < n; c += sum_block) {
        const SumCount<T> block = sum_block_valid(p + c, std::min(sum_block, n - c), valid);
        total.sum += block.sum;
        total.count += block.count;
      }
    }
    for (; c < n; ++c) {
      const T v = p[c * step];
      const bool ok = valid.contains(v);
      total.sum += ok ? static_cast<Sum<T>>(v) : Sum<T>(0);
      total.count += ok;
    }
  });
  return total;
}

// Copies the valid pixels to out (capacity >= r.count()); returns how many.
template <class T>
std::size_t collect_valid(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, T* out) noexcept {
  std::size_t n = 0;
  for_each_row(image, r, [&](const T* p, std::ptrdiff_t count, std::ptrdiff_t step) {
    for (std::ptrdiff_t c = 0; c < count; ++c) {
      const T v = p[c * step];
      out[n] = v;
      n += valid.contains(v);
    }
  });
  return n;
}

// uint8 maps histogram into four interleaved copies, so runs of equal pixels
// do not serialise on one counter; the copies are folded into the first.
template <class T>
constexpr std::size_t histogram_copies = sizeof(T) == 1 ? 4 : 1;

// Histogram of the valid pixels of an integer map into counts[0, bins) (the
// buffer holds histogram_copies<T> * bins and is zeroed here). Every pixel is
// counted; the bins outside the valid range are cleared afterwards.
template <class T>
std::size_t histogram_valid(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid,
                            std::uint32_t* counts, std::size_t bins) noexcept {
  constexpr std::size_t copies = histogram_copies<T>;
  std::fill(counts, counts + copies * bins, 0u);
  for_each_row(image, r, [&](const T* p, std::ptrdiff_t count, std::ptrdiff_t step) {
    std::ptrdiff_t c = 0;
    if (step == 1) {
      for (; c + static_cast<std::ptrdiff_t>(copies) <= count; c += copies) {
        for (std::size_t k = 0; k < copies; ++k) ++counts[k * bins + p[c + static_cast<std::ptrdiff_t>(k)]];
      }
    }
    for (; c < count; ++c) ++counts[p[c * step]];
  });
  for (std::size_t copy = 1; copy < copies; ++copy) {
    for (std::size_t b = 0; b < bins; ++b) counts[b] += counts[copy * bins + b];
  }
  std::size_t n = 0;
  for (std::size_t b = 0; b < bins; ++b) {
    if (!valid.contains(static_cast<T>(b))) counts[b] = 0;
    n += counts[b];
  }
  return n;
}

// The k-th and (k+1)-th smallest values (0-based) of a histogram.
inline void histogram_order_pair(const std::uint32_t* counts, std::size_t bins, std::size_t k, double* kth,
                                 double* next) noexcept {
  std::size_t seen = 0, b = 0;
  for (; b < bins; ++b) {
    seen += counts[b];
    if (seen > k) break;
  }
  *kth = static_cast<double>(b);
  if (seen > k + 1) {
    *next = *kth;
    return;
  }
  std::size_t n = b + 1;
  while (n < bins && counts[n] == 0) ++n;
  *next = n < bins ? static_cast<double>(n) : *kth;
}

template <class T>
struct OrderPair {
  T kth, next;  // next is the (k+1)-th smallest, or kth when k is the last index
};

template <class T>
OrderPair<T> introselect_pair(T* values, std::size_t n, std::size_t k) noexcept {
  std::nth_element(values, values + k, values + n);
  const T kth = values[k];
  const T next = k + 1 < n ? *std::min_element(values + k + 1, values + n) : kth;
  return {kth, next};
}

// A bracket [lo, hi] around the order statistic being sought, and what one pass
// over the box found: how many valid values fall below, inside and above it.
template <class T>
struct Bracket {
  T lo, hi;
  std::size_t below{0}, inside{0}, above{0};
};

// Valid pixels on a regular grid over the box, at most `capacity` of them.
template <class T>
std::size_t grid_sample(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, T* sample,
                        std::size_t capacity) noexcept {
  const double cells = static_cast<double>(r.count()) / static_cast<double>(capacity / 2);
  const std::ptrdiff_t step = std::max<std::ptrdiff_t>(1, static_cast<std::ptrdiff_t>(std::ceil(std::sqrt(cells))));
  std::size_t n = 0;
  for (std::ptrdiff_t row = r.row_begin + step / 2; row < r.row_end; row += step) {
    for (std::ptrdiff_t col = r.col_begin + step / 2; col < r.col_end && n < capacity; col += step) {
      const T v = image(row, col);
      sample[n] = v;
      n += valid.contains(v);
    }
  }
  return n;
}

// Floyd-Rivest: sample order statistics a few standard deviations either side of
// quantile p bound the wanted value with near certainty.
template <class T>
Bracket<T> bracket_from_sample(T* sample, std::size_t n, double p) noexcept {
  const double position = p * static_cast<double>(n - 1);
  const double margin = 3.5 * std::sqrt(static_cast<double>(n) * std::max(p * (1.0 - p), 0.01)) + 2.0;
  const std::size_t lo = static_cast<std::size_t>(std::max(0.0, position - margin));
  const std::size_t hi = static_cast<std::size_t>(std::min(static_cast<double>(n - 1), position + margin));
  std::nth_element(sample, sample + lo, sample + n);
  const T lo_value = sample[lo];
  std::nth_element(sample + lo, sample + hi, sample + n);
  return {lo_value, sample[hi]};
}

// Counts below and above the bracket, and copies the values inside it, for
// `count` contiguous pixels. The flags and counts vectorise; only the copy is
// serial. Locals carry the loop: `inside` could alias the bracket's fields.
constexpr std::ptrdiff_t partition_block = 64;

template <class T>
void partition_block_pass(const T* p, std::ptrdiff_t count, const ValidRange<T>& valid, Bracket<T>& b,
                          T* inside) noexcept {
  const T lo = b.lo, hi = b.hi, valid_lo = valid.lo, valid_hi = valid.hi;
  unsigned char in[partition_block];
  std::uint32_t n_below = 0, n_above = 0;
  unsigned any = 0;
  for (std::ptrdiff_t j = 0; j < count; ++j) {
    const T v = p[j];
    in[j] = both(at_least(v, lo), at_most(v, hi));
    any |= in[j];
    n_below += both(at_least(v, valid_lo), below(v, lo));
    n_above += both(below(hi, v), at_most(v, valid_hi));
  }
  std::size_t n_inside = b.inside;
  if (any) {
    for (std::ptrdiff_t j = 0; j < count; ++j) {
      inside[n_inside] = p[j];
      n_inside += in[j];
    }
  }
  b.below += n_below, b.above += n_above, b.inside = n_inside;
}

// One pass over the box: counts the valid values below and above the bracket
// and copies those inside it to `inside` (capacity >= r.count()).
template <class T>
void partition_pass(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, Bracket<T>& b,
                    T* inside) noexcept {
  T buffer[partition_block];
  for_each_row(image, r, [&](const T* p, std::ptrdiff_t count, std::ptrdiff_t step) {
    for (std::ptrdiff_t c = 0; c < count; c += partition_block) {
      const std::ptrdiff_t n = std::min(partition_block, count - c);
      if (step == 1) {
        partition_block_pass(p + c, n, valid, b, inside);
        continue;
      }
      for (std::ptrdiff_t j = 0; j < n; ++j) buffer[j] = p[(c + j) * step];
      partition_block_pass(buffer, n, valid, b, inside);
    }
  });
}

// The smallest valid value above `bound`; only needed when the (k+1)-th value
// falls just outside the bracket.
template <class T>
T min_valid_above(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, T bound) noexcept {
  T best = std::numeric_limits<T>::max();
  for_each_row(image, r, [&](const T* p, std::ptrdiff_t count, std::ptrdiff_t step) {
    for (std::ptrdiff_t c = 0; c < count; ++c) {
      const T v = p[c * step];
      best = both(valid.contains(v), both(below(bound, v), below(v, best))) ? v : best;
    }
  });
  return best;
}

struct Rank {
  std::size_t k;
  double t;  // weight of the (k+1)-th value
};

// Boxes with fewer pixels are selected directly; the sample costs more than it saves.
constexpr std::ptrdiff_t sampled_min_pixels = 2048;

// The k-th and (k+1)-th valid values, where k = rank_of(n).k for the valid count
// n. Returns false when the box is small or the bracket missed; the caller then
// selects directly.
template <class T, class RankOf>
bool sampled_order_pair(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, double p,
                        RankOf&& rank_of, T* scratch, std::size_t* n_out, Rank* rank, OrderPair<T>* out) noexcept {
  if (r.count() < sampled_min_pixels) return false;
  T* sample = scratch + r.count();
  // About one pixel in eight, between 256 and selection_sample values.
  const auto pixels = static_cast<std::size_t>(r.count());
  const std::size_t wanted = std::min<std::size_t>(selection_sample, std::max<std::size_t>(256, pixels / 8));
  const std::size_t samples = grid_sample(image, r, valid, sample, wanted);
  if (samples < 64) return false;
  Bracket<T> b = bracket_from_sample(sample, samples, p);
  partition_pass(image, r, valid, b, scratch);
  const std::size_t n = b.below + b.inside + b.above;
  *n_out = n;
  *rank = rank_of(n);
  const std::size_t k = rank->k;
  if (k < b.below || k >= b.below + b.inside) return false;
  if (b.lo == b.hi) {
    *out = {b.lo, b.lo};  // every value inside the bracket is lo (a flat region: common in depth maps)
  } else {
    *out = introselect_pair(scratch, b.inside, k - b.below);
  }
  if (k - b.below + 1 == b.inside && k + 1 < n) out->next = min_valid_above(image, r, valid, b.hi);
  return true;
}

// numpy's 'linear' interpolation between neighbours a <= b at fraction t.
inline double numpy_lerp(double a, double b, double t) noexcept {
  const double diff = b - a;
  return t >= 0.5 ? b - diff * (1.0 - t) : a + diff * t;
}

// numpy.percentile(..., method='linear'): virtual index (n - 1) * q / 100.
inline Rank percentile_rank(std::size_t n, double q) noexcept {
  const double index = static_cast<double>(n - 1) * (q / 100.0);
  const double k = std::floor(index);
  return {static_cast<std::size_t>(k), index - k};
}

// The median as numpy defines it: the mean of the two middle values for even n.
inline Rank median_rank(std::size_t n) noexcept { return n % 2 ? Rank{n / 2, 0.0} : Rank{n / 2 - 1, 0.5}; }

inline double interpolate(double kth, double next, const Rank& rank, bool median) noexcept {
  if (median) {
    if (rank.t == 0.0) return kth;
    const double sum = kth + next;
    return std::isfinite(sum) ? sum / 2.0 : kth / 2.0 + next / 2.0;  // values near the largest double
  }
  return rank.t == 0.0 ? kth : numpy_lerp(kth, next, rank.t);
}

// Counters a uint16 order statistic needs: the high-byte histogram and the
// low-byte histograms of the bucket holding rank k and of the next bucket.
constexpr std::size_t radix_counters = 3 * 256;

// The k-th and (k+1)-th valid values of a uint16 box by a two-pass radix
// select: a 256-bin histogram of the high bytes finds the bucket of rank k, a
// second pass histograms the low bytes of that bucket and the next non-empty
// one. Exact, with radix_counters counters and no copy of the box. n gets the
// valid count; k is taken from rank_of(n).
template <class RankOf>
OrderPair<std::uint16_t> radix_order_pair(const ImageView<std::uint16_t>& image, const PixelRange& r,
                                          const ValidRange<std::uint16_t>& valid, RankOf&& rank_of,
                                          std::uint32_t* counts, std::size_t* n_out, Rank* rank) noexcept {
  std::uint32_t* high = counts;
  std::uint32_t* low = counts + 256;       // the bucket of rank k
  std::uint32_t* low_next = counts + 512;  // the next non-empty bucket
  std::fill(counts, counts + radix_counters, 0u);
  for_each_row(image, r, [&](const std::uint16_t* p, std::ptrdiff_t count, std::ptrdiff_t step) {
    for (std::ptrdiff_t c = 0; c < count; ++c) {
      const std::uint16_t v = p[c * step];
      high[v >> 8] += valid.contains(v);
    }
  });
  std::size_t n = 0;
  for (std::size_t b = 0; b < 256; ++b) n += high[b];
  *n_out = n;
  if (n == 0) return {0, 0};
  *rank = rank_of(n);
  const std::size_t k = rank->k;
  std::size_t bucket = 0, before = 0;
  while (before + high[bucket] <= k) before += high[bucket++];
  std::size_t next_bucket = bucket + 1;
  while (next_bucket < 256 && high[next_bucket] == 0) ++next_bucket;
  for_each_row(image, r, [&](const std::uint16_t* p, std::ptrdiff_t count, std::ptrdiff_t step) {
    for (std::ptrdiff_t c = 0; c < count; ++c) {
      const std::uint16_t v = p[c * step];
      if (!valid.contains(v)) continue;
      const std::size_t hi = v >> 8;
      if (hi == bucket) ++low[v & 0xff];
      if (hi == next_bucket) ++low_next[v & 0xff];
    }
  });
  const std::size_t within = k - before;
  double kth_low = 0, next_low = 0;
  histogram_order_pair(low, 256, within, &kth_low, &next_low);
  const auto kth = static_cast<std::uint16_t>((bucket << 8) | static_cast<std::size_t>(kth_low));
  if (k + 1 >= n) return {kth, kth};
  if (within + 1 < high[bucket]) {
    return {kth, static_cast<std::uint16_t>((bucket << 8) | static_cast<std::size_t>(next_low))};
  }
  std::size_t first = 0;
  while (low_next[first] == 0) ++first;  // next_bucket is non-empty: k + 1 < n
  return {kth, static_cast<std::uint16_t>((next_bucket << 8) | first)};
}

template <class T>
DepthValue order_statistic(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid,
                           const BoxDepthOptions& o, BoxDepthScratch<T> s) noexcept {
  const bool median = o.stat == Statistic::median;
  if constexpr (std::is_same<T, std::uint16_t>::value) {
    const auto rank_of = [&](std::size_t n) { return median ? median_rank(n) : percentile_rank(n, o.q); };
    std::size_t n = 0;
    Rank rank{};
    const OrderPair<std::uint16_t> pair = radix_order_pair(image, r, valid, rank_of, s.counts, &n, &rank);
    if (n == 0) return {nan_v<double>, 0};
    return {interpolate(static_cast<double>(pair.kth), static_cast<double>(pair.next), rank, median), n};
  } else if constexpr (std::is_same<T, std::uint8_t>::value) {
    const std::size_t n = histogram_valid(image, r, valid, s.counts, 256);
    if (n == 0) return {nan_v<double>, 0};
    const Rank rank = median ? median_rank(n) : percentile_rank(n, o.q);
    double kth = 0, next = 0;
    histogram_order_pair(s.counts, 256, rank.k, &kth, &next);
    return {interpolate(kth, next, rank, median), n};
  } else {
    const auto rank_of = [&](std::size_t n) { return median ? median_rank(n) : percentile_rank(n, o.q); };
    std::size_t n = 0;
    Rank rank{};
    OrderPair<T> pair{};
    const double p = median ? 0.5 : o.q / 100.0;
    if (!sampled_order_pair(image, r, valid, p, rank_of, s.values, &n, &rank, &pair)) {
      n = collect_valid(image, r, valid, s.values);
      if (n == 0) return {nan_v<double>, 0};
      rank = rank_of(n);
      pair = introselect_pair(s.values, n, rank.k);
    }
    return {interpolate(static_cast<double>(pair.kth), static_cast<double>(pair.next), rank, median), n};
  }
}

// scipy.stats.trim_mean: cut int(q/100 * n) values from each end, mean the rest.
template <class T>
DepthValue trimmed_mean(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid,
                        const BoxDepthOptions& o, BoxDepthScratch<T> s) noexcept {
  const std::size_t n = collect_valid(image, r, valid, s.values);
  if (n == 0) return {nan_v<double>, 0};
  const std::size_t cut = static_cast<std::size_t>(o.q / 100.0 * static_cast<double>(n));
  const std::size_t end = n - cut;
  if (cut >= end) return {nan_v<double>, n};
  T* v = s.values;
  if (cut > 0) std::nth_element(v, v + cut, v + n);
  if (end < n) std::nth_element(v + cut, v + end, v + n);
  Sum<T> sum{};
  for (std::size_t i = cut; i < end; ++i) sum += static_cast<Sum<T>>(v[i]);
  const double count = static_cast<double>(end - cut);
  if (std::isfinite(static_cast<double>(sum))) return {static_cast<double>(sum) / count, n};
  double scaled = 0;  // the sum overflowed: add v / count instead, bounded by the largest value
  for (std::size_t i = cut; i < end; ++i) scaled += static_cast<double>(v[i]) / count;
  return {scaled, n};
}

// The median absolute deviation median(|v - median(v)|) of the valid pixels, as
// scipy.stats.median_abs_deviation (scale 1; x1.4826 estimates a normal
// sigma): a robust spread, e.g. of the depth inside a box. The deviations are
// ordered in place by a comparator, so integer maps need no wider scratch.
template <class T>
DepthValue median_abs_deviation(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid,
                                BoxDepthScratch<T> s) noexcept {
  const std::size_t n = collect_valid(image, r, valid, s.values);
  if (n == 0) return {nan_v<double>, 0};
  const Rank rank = median_rank(n);
  const OrderPair<T> middle = introselect_pair(s.values, n, rank.k);
  const double centre = interpolate(static_cast<double>(middle.kth), static_cast<double>(middle.next), rank, true);
  const auto deviation = [centre](T v) { return std::fabs(static_cast<double>(v) - centre); };
  const auto closer = [&](T a, T b) { return deviation(a) < deviation(b); };
  T* v = s.values;
  std::nth_element(v, v + rank.k, v + n, closer);
  const double kth = deviation(v[rank.k]);
  const double next = rank.k + 1 < n ? deviation(*std::min_element(v + rank.k + 1, v + n, closer)) : kth;
  return {interpolate(kth, next, rank, true), n};
}

// The most frequent value of an integer map; ties go to the smallest value.
template <class T>
DepthValue integer_mode(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid,
                        BoxDepthScratch<T> s) noexcept {
  constexpr std::size_t bins = std::size_t{1} << (8 * sizeof(T));
  const std::size_t n = histogram_valid(image, r, valid, s.counts, bins);
  if (n == 0) return {nan_v<double>, 0};
  const std::uint32_t* best = std::max_element(s.counts, s.counts + bins);  // first maximum
  return {static_cast<double>(best - s.counts), n};
}

// The centre of the fullest bin [k w, (k+1) w); ties go to the lower bin.
template <class T>
DepthValue binned_mode(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, double width,
                       BoxDepthScratch<T> s) noexcept {
  const std::size_t n = collect_valid(image, r, valid, s.values);
  if (n == 0) return {nan_v<double>, 0};
  std::sort(s.values, s.values + n);  // floor(v / w) is non-decreasing in v
  // A bin index past the largest double has no bin: the width is too small for
  // these values, so the mode is undefined (NaN with the count), not a clamp.
  if (!std::isfinite(static_cast<double>(s.values[n - 1]) / width)) return {nan_v<double>, n};
  double best_bin = 0, run_bin = std::floor(static_cast<double>(s.values[0]) / width);
  std::size_t best_run = 0, run = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double bin = std::floor(static_cast<double>(s.values[i]) / width);
    run = bin == run_bin ? run + 1 : 1;
    run_bin = bin;
    if (run > best_run) best_run = run, best_bin = bin;
  }
  const double centre = (best_bin + 0.5) * width;  // <= largest value + width / 2
  return {std::isfinite(centre) ? centre : nan_v<double>, n};
}

template <class T>
DepthValue minimum(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid) noexcept {
  T best = std::numeric_limits<T>::max();
  std::size_t n = 0;
  for_each_row(image, r, [&](const T* p, std::ptrdiff_t count, std::ptrdiff_t step) {
    for (std::ptrdiff_t c = 0; c < count; ++c) {
      const T v = p[c * step];
      const bool ok = valid.contains(v);
      n += ok;
      best = both(ok, below(v, best)) ? v : best;
    }
  });
  return {n ? static_cast<double>(best) : nan_v<double>, n};
}

// The weighted mean sum(v * w) / sum(w) with each pixel's weight scaled by
// 1 / sum(w) first, so no partial sum exceeds the largest value. Only used when
// the plain sums overflowed (values or weights near the largest double).
template <class T>
double rescaled_weighted_mean(const ImageView<T>& image, const PixelRange& all, const PixelRange& inner,
                              const ValidRange<T>& valid, double outer_weight, double inner_weight, double n_out,
                              double n_in) noexcept {
  const double largest = std::max(outer_weight, inner_weight);
  const double a = outer_weight / largest, b = inner_weight / largest, total = a * n_out + b * n_in;
  const double w_out = a / total, w_in = b / total;
  double sum = 0;
  for (std::ptrdiff_t row = all.row_begin; row < all.row_end; ++row) {
    const bool inner_row = row >= inner.row_begin && row < inner.row_end;
    for (std::ptrdiff_t col = all.col_begin; col < all.col_end; ++col) {
      const T v = image(row, col);
      const bool in = inner_row && col >= inner.col_begin && col < inner.col_end;
      if (valid.contains(v)) sum += static_cast<double>(v) * (in ? w_in : w_out);
    }
  }
  return sum;
}

template <class T>
DepthValue mean(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid) noexcept {
  const SumCount<T> sc = sum_valid(image, r, valid);
  if (sc.count == 0) return {nan_v<double>, 0};
  const double n = static_cast<double>(sc.count), value = static_cast<double>(sc.sum) / n;
  if (std::isfinite(value)) return {value, sc.count};
  return {rescaled_weighted_mean(image, r, PixelRange{0, 0, 0, 0}, valid, 1.0, 1.0, n, 0.0), sc.count};
}

// Trajectories paper, Algorithm 2: the pixel (row floor(cy), column floor(cx))
// under the centre of a finite, non-inverted box, even one too small to hold a
// pixel centre; NaN when that pixel is off the map or not valid.
template <class T>
DepthValue center(const ImageView<T>& image, const Box<double>& box, const ValidRange<T>& valid) noexcept {
  const bool finite = std::isfinite(box.x1) && std::isfinite(box.y1) && std::isfinite(box.x2) && std::isfinite(box.y2);
  if (!finite || box.x2 < box.x1 || box.y2 < box.y1) return {nan_v<double>, 0};
  const double cx = std::floor(box.center_x()), cy = std::floor(box.center_y());
  if (!(cx >= 0.0 && cy >= 0.0 && cx < static_cast<double>(image.cols) && cy < static_cast<double>(image.rows))) {
    return {nan_v<double>, 0};
  }
  const T v = image(static_cast<std::ptrdiff_t>(cy), static_cast<std::ptrdiff_t>(cx));
  return valid.contains(v) ? DepthValue{static_cast<double>(v), 1} : DepthValue{nan_v<double>, 0};
}

// Sum over `all` minus `inner` (inner lies within all), summed directly as the
// bands above and below inner and the strips left and right of it: never as a
// difference of two sums, which cancels when the inner values dominate.
template <class T>
SumCount<T> ring_sum(const ImageView<T>& image, const PixelRange& all, const PixelRange& inner,
                     const ValidRange<T>& valid) noexcept {
  if (inner.empty()) return sum_valid(image, all, valid);
  const PixelRange parts[4] = {{all.col_begin, all.col_end, all.row_begin, inner.row_begin},
                               {all.col_begin, all.col_end, inner.row_end, all.row_end},
                               {all.col_begin, inner.col_begin, inner.row_begin, inner.row_end},
                               {inner.col_end, all.col_end, inner.row_begin, inner.row_end}};
  SumCount<T> total;
  for (const PixelRange& part : parts) {
    const SumCount<T> s = sum_valid(image, part, valid);
    total.sum += s.sum;
    total.count += s.count;
  }
  return total;
}

// Monodepth thesis eqs. 3.8-3.10 as a weighted mean over the valid pixels.
template <class T>
DepthValue weighted(const ImageView<T>& image, const Box<double>& box, const ValidRange<T>& valid,
                    const BoxDepthOptions& o) noexcept {
  const PixelRange all = pixel_range(box, image.cols, image.rows);
  // Clamped into `all`, so rounding in shrink_box can never add a pixel.
  PixelRange inner = pixel_range(shrink_box(box, o.shrink), image.cols, image.rows);
  inner = {std::max(inner.col_begin, all.col_begin), std::min(inner.col_end, all.col_end),
           std::max(inner.row_begin, all.row_begin), std::min(inner.row_end, all.row_end)};
  const SumCount<T> in = sum_valid(image, inner, valid);
  const SumCount<T> out = ring_sum(image, all, inner, valid);
  const std::size_t count = in.count + out.count;
  if (count == 0) return {nan_v<double>, 0};
  const double sum_in = static_cast<double>(in.sum), sum_out = static_cast<double>(out.sum);
  const double n_in = static_cast<double>(in.count), n_out = static_cast<double>(out.count);
  const double denominator = o.outer_weight * n_out + o.inner_weight * n_in;
  if (!(denominator > 0.0)) return {nan_v<double>, count};
  const double value = (o.outer_weight * sum_out + o.inner_weight * sum_in) / denominator;
  if (std::isfinite(value) && std::isfinite(denominator)) return {value, count};
  return {rescaled_weighted_mean(image, all, inner, valid, o.outer_weight, o.inner_weight, n_out, n_in), count};
}

template <class T>
Box<double> box_on_map(const ImageView<T>& image, const Box<double>& box, const BoxDepthOptions& o) noexcept {
  if (std::isnan(o.boxes_width)) return box;
  return scale_box(box, o.boxes_width, o.boxes_height, static_cast<double>(image.cols),
                   static_cast<double>(image.rows));
}

// Histogram counters the statistic needs on an integer map (0: none, it copies
// values instead): uint8 order statistics and modes count in histogram_copies
// 256-bin copies, uint16 order statistics select by radix (O(1) scratch), and a
// uint16 mode counts every value.
template <class T>
std::size_t histogram_counters(const BoxDepthOptions& o) noexcept {
  if (!std::is_integral<T>::value) return 0;
  const bool order = o.stat == Statistic::median || o.stat == Statistic::percentile;
  const bool exact_mode = o.stat == Statistic::mode && std::isnan(o.bin_width);
  if (sizeof(T) == 1) return order || exact_mode ? histogram_copies<T> * 256 : 0;
  if (order) return radix_counters;
  return exact_mode ? std::size_t{1} << 16 : 0;
}

// Uniform kernel signatures over the statistics of this header.
template <class T>
using Kernel = DepthValue (*)(const ImageView<T>&, const Box<double>&, const PixelRange&, const ValidRange<T>&,
                              const BoxDepthOptions&, BoxDepthScratch<T>) noexcept;

template <class T>
DepthValue run_mean(const ImageView<T>& image, const Box<double>&, const PixelRange& r, const ValidRange<T>& valid,
                    const BoxDepthOptions&, BoxDepthScratch<T>) noexcept {
  return mean(image, r, valid);
}
template <class T>
DepthValue run_min(const ImageView<T>& image, const Box<double>&, const PixelRange& r, const ValidRange<T>& valid,
                   const BoxDepthOptions&, BoxDepthScratch<T>) noexcept {
  return minimum(image, r, valid);
}
template <class T>
DepthValue run_center(const ImageView<T>& image, const Box<double>& box, const PixelRange&, const ValidRange<T>& valid,
                      const BoxDepthOptions&, BoxDepthScratch<T>) noexcept {
  return center(image, box, valid);
}
template <class T>
DepthValue run_weighted(const ImageView<T>& image, const Box<double>& box, const PixelRange&,
                        const ValidRange<T>& valid, const BoxDepthOptions& o, BoxDepthScratch<T>) noexcept {
  return weighted(image, box, valid, o);
}
template <class T>
DepthValue run_trimmed(const ImageView<T>& image, const Box<double>&, const PixelRange& r, const ValidRange<T>& valid,
                       const BoxDepthOptions& o, BoxDepthScratch<T> s) noexcept {
  return trimmed_mean(image, r, valid, o, s);
}
template <class T>
DepthValue run_order(const ImageView<T>& image, const Box<double>&, const PixelRange& r, const ValidRange<T>& valid,
                     const BoxDepthOptions& o, BoxDepthScratch<T> s) noexcept {
  return order_statistic(image, r, valid, o, s);
}
template <class T>
DepthValue run_mode(const ImageView<T>& image, const Box<double>&, const PixelRange& r, const ValidRange<T>& valid,
                    const BoxDepthOptions& o, BoxDepthScratch<T> s) noexcept {
  if constexpr (std::is_integral<T>::value) {
    if (std::isnan(o.bin_width)) return integer_mode(image, r, valid, s);
  }
  return binned_mode(image, r, valid, o.bin_width, s);
}

template <class T>
DepthValue run_mad(const ImageView<T>& image, const Box<double>&, const PixelRange& r, const ValidRange<T>& valid,
                   const BoxDepthOptions&, BoxDepthScratch<T> s) noexcept {
  return median_abs_deviation(image, r, valid, s);
}

// Scratch of each statistic for boxes of at most max_pixels pixels.
inline ScratchSize no_scratch(std::size_t, const BoxDepthOptions&) noexcept { return {0, 0}; }
inline ScratchSize copy_scratch(std::size_t max_pixels, const BoxDepthOptions&) noexcept { return {max_pixels, 0}; }
template <class T>
ScratchSize order_scratch(std::size_t max_pixels, const BoxDepthOptions& o) noexcept {
  const std::size_t counters = histogram_counters<T>(o);
  return counters > 0 ? ScratchSize{0, counters} : ScratchSize{max_pixels + selection_sample, 0};
}
template <class T>
ScratchSize mode_scratch(std::size_t max_pixels, const BoxDepthOptions& o) noexcept {
  const std::size_t counters = histogram_counters<T>(o);
  return counters > 0 ? ScratchSize{0, counters} : ScratchSize{max_pixels, 0};
}

// A statistic's option check, scratch and kernel: one row per statistic, in
// statistic_names' order.
template <class T>
struct StatisticKernel {
  Status (*check)(const BoxDepthOptions&) noexcept;
  ScratchSize (*scratch)(std::size_t, const BoxDepthOptions&) noexcept;
  Kernel<T> run;
};

template <class T>
constexpr StatisticKernel<T> statistic_kernels[] = {
    {check_nothing, no_scratch, run_mean<T>},            // mean
    {check_nothing, order_scratch<T>, run_order<T>},     // median
    {check_mode<T>, mode_scratch<T>, run_mode<T>},       // mode
    {check_nothing, no_scratch, run_center<T>},          // center
    {check_percentile, order_scratch<T>, run_order<T>},  // percentile
    {check_nothing, no_scratch, run_min<T>},             // min
    {check_trim, copy_scratch, run_trimmed<T>},          // trimmed_mean
    {check_weights, no_scratch, run_weighted<T>},        // weighted
    {check_nothing, copy_scratch, run_mad<T>},           // mad
};
static_assert(sizeof(statistic_kernels<float>) / sizeof(statistic_kernels<float>[0]) == statistic_count,
              "every statistic has a kernel row");

// Precondition: is_statistic(stat).
template <class T>
const StatisticKernel<T>& kernel_of(Statistic stat) noexcept {
  return statistic_kernels<T>[static_cast<std::size_t>(stat)];
}

template <class T>
Status check_stat_options(const BoxDepthOptions& o) noexcept {
  return is_statistic(o.stat) ? kernel_of<T>(o.stat).check(o) : Status::invalid_statistic;
}

}  // namespace detail

// The statistic of one box (already on the map's pixel grid). Preconditions:
// check_box_depth_options<T>(o) == ok and s is at least box_depth_scratch_size().
template <class T>
DepthValue box_depth_one(const ImageView<T>& image, const Box<double>& box, const BoxDepthOptions& o,
                         BoxDepthScratch<T> s) noexcept {
  const detail::ValidRange<T> valid = detail::valid_range<T>(o);
  const PixelRange r = pixel_range(box, image.cols, image.rows);
  const DepthValue result = detail::kernel_of<T>(o.stat).run(image, box, r, valid, o, s);
  if (result.count == 0) return {nan_v<double>, 0};
  const double scaled = result.value * o.scale;  // NaN, never inf, when the product overflows
  return {std::isinf(scaled) ? nan_v<double> : scaled, result.count};
}

// The largest number of pixels any of the boxes holds on the map.
template <class T>
std::size_t max_box_pixels(const ImageView<T>& image, const Box<double>* boxes, std::size_t count,
                           const BoxDepthOptions& o) noexcept {
  std::size_t most = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const PixelRange r = pixel_range(detail::box_on_map(image, boxes[i], o), image.cols, image.rows);
    most = std::max(most, static_cast<std::size_t>(r.count()));
  }
  return most;
}

// Scratch that box_depth needs for boxes of at most max_pixels pixels.
template <class T>
ScratchSize box_depth_scratch_size(std::size_t max_pixels, const BoxDepthOptions& o) noexcept {
  if (!is_statistic(o.stat)) return {0, 0};
  return detail::kernel_of<T>(o.stat).scratch(max_pixels, o);
}

// The statistic of every box. Boxes are xyxy in the map's pixels, or in an
// image of boxes_width x boxes_height when those are set.
template <class T>
Status box_depth(const ImageView<T>& image, const Box<double>* boxes, std::size_t count, const BoxDepthOptions& o,
                 BoxDepthScratch<T> s, DepthValue* out) noexcept {
  const Status status = check_box_depth_options<T>(o);
  if (status != Status::ok) return status;
  const ScratchSize need = box_depth_scratch_size<T>(max_box_pixels(image, boxes, count, o), o);
  if (s.value_capacity < need.values || s.count_capacity < need.counts) return Status::scratch_too_small;
  for (std::size_t i = 0; i < count; ++i) out[i] = box_depth_one(image, detail::box_on_map(image, boxes[i], o), o, s);
  return Status::ok;
}

}  // namespace rangefuse
