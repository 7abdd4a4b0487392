// The depth of an object inside its box (docs/conventions.md, "Depth inside boxes").
//
// Which pixels: the pixel-centre rule of box.hpp, clipped to the image.
// Which values: a pixel is valid when it is finite, > 0 and inside
// [valid_min, valid_max] (map units). Zero means "no data" (RealSense, Middlebury).
// A box with no valid pixel gives NaN and a count of 0; the value is then
// multiplied by `scale`.
//
// The statistics, with their papers and reference definitions, are the rows
// of statistic_rows below.
//
// No heap: the caller passes a scratch buffer sized by box_depth_scratch_size().
//
// Two template parameters: T, the map's pixel type (uint8, uint16, float,
// double), and S, the scalar of boxes, options and results (deduced from the
// boxes: double from Python, float on a Cortex-M4F, where box_depth<T, float>
// runs on the single-precision FPU with no double arithmetic for integer and
// float maps). BoxDepthOptions and DepthValue are the double ones.
//
// One place per statistic: its row in statistic_rows (name, options read,
// robustness, efficiency, option check, scratch size, kernel). The pixel
// loops live in detail/pixel_loops.hpp, the selection algorithms in
// detail/selection.hpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "rangefuse/box.hpp"
#include "rangefuse/config.hpp"
#include "rangefuse/detail/pixel_loops.hpp"
#include "rangefuse/detail/selection.hpp"
#include "rangefuse/image_view.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

enum class Statistic : std::uint8_t { mean, median, mode, center, percentile, min, trimmed_mean, weighted, mad };

// The options a statistic reads (bit flags); the bindings refuse the others.
enum StatisticOption : std::uint8_t { option_q = 1, option_bin_width = 2, option_shrink_weights = 4 };

// The option names a statistic may read, by bit: the Python keywords.
struct StatisticOptionName {
  StatisticOption option;
  const char* name;
};
constexpr StatisticOptionName statistic_option_names[] = {
    {option_q, "q"},
    {option_bin_width, "bin_width"},
    {option_shrink_weights, "shrink"},
    {option_shrink_weights, "inner_weight"},
    {option_shrink_weights, "outer_weight"},
};

// How DepthMap's sigma of a box's statistic scales with its n valid pixels
// (uncertainty.hpp, depth_map_sigma): as a mean's, sigma / sqrt(n); as a
// median's, sqrt(pi / 2) sigma / sqrt(n) (its variance is pi/2 a mean's for
// normal data); or as one pixel's (n = 1).
enum class Efficiency : std::uint8_t { as_mean, as_median, one_pixel };
constexpr const char* efficiency_names[] = {"as_mean", "as_median", "one_pixel"};  // in Efficiency's order

template <class S>
struct BasicBoxDepthOptions {
  static_assert(std::is_floating_point<S>::value, "the options' scalar is float or double");
  Statistic stat{Statistic::median};
  S q{nan_v<S>};          // percentile in [0, 100]; trimmed_mean: percent cut per end, [0, 50]
  S bin_width{nan_v<S>};  // mode: bin width in map units (required for float maps)
  S shrink{nan_v<S>};     // weighted: side ratio of the inner box, (0, 1]
  S inner_weight{1};      // weighted: weight of pixels in the inner box
  S outer_weight{0};      // weighted: weight of pixels in the outer ring
  S valid_min{-std::numeric_limits<S>::infinity()};
  S valid_max{std::numeric_limits<S>::infinity()};
  S scale{1};
  // Size of the image the boxes refer to; NaN means the depth map itself.
  S boxes_width{nan_v<S>}, boxes_height{nan_v<S>};
  // Side ratio, (0, 1], of the centred part of each box that is read (shrink_box);
  // 1 reads the whole box.
  S roi{1};
};
using BoxDepthOptions = BasicBoxDepthOptions<double>;

// One box's result: the statistic times scale (NaN when count == 0) and the
// number of valid pixels in the box (0 or 1 for center).
template <class S>
struct BasicDepthValue {
  S value;
  std::size_t count;
};
using DepthValue = BasicDepthValue<double>;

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

template <class S>
bool is_percent(S q, S hi) noexcept {
  return q >= S(0) && q <= hi;
}

// The options each statistic reads, checked (the rows of statistic_rows).
template <class S>
Status check_nothing(const BasicBoxDepthOptions<S>&) noexcept {
  return Status::ok;
}
template <class S>
Status check_percentile(const BasicBoxDepthOptions<S>& o) noexcept {
  return is_percent(o.q, S(100)) ? Status::ok : Status::invalid_q;
}
template <class S>
Status check_trim(const BasicBoxDepthOptions<S>& o) noexcept {
  return is_percent(o.q, S(50)) ? Status::ok : Status::invalid_trim;
}
template <class T, class S>
Status check_mode(const BasicBoxDepthOptions<S>& o) noexcept {
  if (std::isnan(o.bin_width)) return std::is_floating_point<T>::value ? Status::missing_bin_width : Status::ok;
  return is_positive_finite(o.bin_width) ? Status::ok : Status::invalid_bin_width;
}
template <class S>
Status check_weights(const BasicBoxDepthOptions<S>& o) noexcept {
  if (!(o.shrink > S(0) && o.shrink <= S(1))) return Status::invalid_shrink;
  const bool finite = std::isfinite(o.inner_weight) && std::isfinite(o.outer_weight);
  const bool ok = finite && o.inner_weight >= S(0) && o.outer_weight >= S(0) && o.inner_weight + o.outer_weight > S(0);
  return ok ? Status::ok : Status::invalid_weights;
}

template <class T, class S>
Status check_stat_options(const BasicBoxDepthOptions<S>& o) noexcept;  // defined with statistic_rows

}  // namespace detail

template <class T, class S>
Status check_box_depth_options(const BasicBoxDepthOptions<S>& o) noexcept {
  static_assert(detail::is_depth_type_v<T>, "depth maps are uint8, uint16, float or double");
  const Status stat = detail::check_stat_options<T>(o);
  if (stat != Status::ok) return stat;
  if (std::isnan(o.valid_min) || std::isnan(o.valid_max)) return Status::invalid_valid_limits;
  if (!(o.valid_min <= o.valid_max)) return Status::inverted_valid_limits;
  if (!is_positive_finite(o.scale)) return Status::invalid_scale;
  const bool no_size = std::isnan(o.boxes_width) && std::isnan(o.boxes_height);
  if (!no_size && check_image_size(o.boxes_width, o.boxes_height) != Status::ok) return Status::invalid_boxes_size;
  if (!(o.roi > S(0) && o.roi <= S(1))) return Status::invalid_roi;
  return Status::ok;
}

// The part of a box that options with this roi read: its centred roi (shrink_box)
// for roi in (0, 1), else the box itself (1, or a roi the options check refuses).
template <class S>
Box<S> roi_of(const Box<S>& box, S roi) noexcept {
  return roi > S(0) && roi < S(1) ? shrink_box(box, roi) : box;
}

namespace detail {

template <class T, class S>
ValidRange<T> valid_range(const BasicBoxDepthOptions<S>& o) noexcept {
  return valid_range_of<T>(o.valid_min, o.valid_max);
}

template <class S>
using Value = BasicDepthValue<S>;

template <class S>
Rank<S> rank_for(const BasicBoxDepthOptions<S>& o, std::size_t n) noexcept {
  return o.stat == Statistic::median ? median_rank<S>(n) : percentile_rank<S>(n, o.q);
}

template <class T, class S>
Value<S> order_statistic(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid,
                         const BasicBoxDepthOptions<S>& o, BoxDepthScratch<T> s) noexcept {
  const bool median = o.stat == Statistic::median;
  const S p = median ? S(0.5) : o.q / S(100);
  const auto rank_of = [&](std::size_t n) { return rank_for(o, n); };
  const Selection<T, S> found = select_order_pair(image, r, valid, p, rank_of, s.values, s.counts);
  if (found.n == 0) return {nan_v<S>, 0};
  return {interpolate(static_cast<S>(found.pair.kth), static_cast<S>(found.pair.next), found.rank, median), found.n};
}

// scipy.stats.trim_mean: cut int(q/100 * n) values from each end, mean the rest.
template <class T, class S>
Value<S> trimmed_mean(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid,
                      const BasicBoxDepthOptions<S>& o, BoxDepthScratch<T> s) noexcept {
  const std::size_t n = collect_valid(image, r, valid, s.values);
  if (n == 0) return {nan_v<S>, 0};
  const std::size_t cut = static_cast<std::size_t>(o.q / S(100) * static_cast<S>(n));
  const std::size_t end = n - cut;
  if (cut >= end) return {nan_v<S>, n};
  T* v = s.values;
  if (cut > 0) select_nth(v, n, cut);
  if (end < n) select_nth(v + cut, n - cut, end - cut);
  Sum<T, S> sum{};
  for (std::size_t i = cut; i < end; ++i) sum += static_cast<Sum<T, S>>(v[i]);
  const S count = static_cast<S>(end - cut);
  if (std::isfinite(static_cast<S>(sum))) return {static_cast<S>(sum) / count, n};
  S scaled = 0;  // the sum overflowed: add v / count instead, bounded by the largest value
  for (std::size_t i = cut; i < end; ++i) scaled += static_cast<S>(v[i]) / count;
  return {scaled, n};
}

// The median absolute deviation median(|v - median(v)|) of the valid pixels, as
// scipy.stats.median_abs_deviation (scale 1; x1.4826 estimates a normal
// sigma): a robust spread, e.g. of the depth inside a box. The values are
// ordered in place by their deviation, so integer maps need no wider scratch.
template <class T, class S>
Value<S> median_abs_deviation(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid,
                              BoxDepthScratch<T> s) noexcept {
  const std::size_t n = collect_valid(image, r, valid, s.values);
  if (n == 0) return {nan_v<S>, 0};
  const Rank<S> rank = median_rank<S>(n);
  const OrderPair<T> middle = introselect_pair(s.values, n, rank.k);
  const S centre = interpolate(static_cast<S>(middle.kth), static_cast<S>(middle.next), rank, true);
  const Deviation<T, S> deviation{centre};
  const auto closer = [&](T a, T b) { return deviation(a) < deviation(b); };
  T* v = s.values;
  select_by_deviation(v, n, rank.k, centre);
  const S kth = deviation(v[rank.k]);
  const S next = rank.k + 1 < n ? deviation(*std::min_element(v + rank.k + 1, v + n, closer)) : kth;
  return {interpolate(kth, next, rank, true), n};
}

// The most frequent value of an integer map; ties go to the smallest value.
template <class T, class S>
Value<S> integer_mode(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid,
                      BoxDepthScratch<T> s) noexcept {
  constexpr std::size_t bins = std::size_t{1} << (8 * sizeof(T));
  const std::size_t n = histogram_valid(image, r, valid, s.counts, bins);
  if (n == 0) return {nan_v<S>, 0};
  const std::uint32_t* best = std::max_element(s.counts, s.counts + bins);  // first maximum
  return {static_cast<S>(best - s.counts), n};
}

// The centre of the fullest bin [k w, (k+1) w); ties go to the lower bin.
template <class T, class S>
Value<S> binned_mode(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, S width,
                     BoxDepthScratch<T> s) noexcept {
  const std::size_t n = collect_valid(image, r, valid, s.values);
  if (n == 0) return {nan_v<S>, 0};
  std::sort(s.values, s.values + n);  // floor(v / w) is non-decreasing in v
  // A bin index past the largest S has no bin: the width is too small for
  // these values, so the mode is undefined (NaN with the count), not a clamp.
  if (!std::isfinite(static_cast<S>(s.values[n - 1]) / width)) return {nan_v<S>, n};
  S best_bin = 0, run_bin = std::floor(static_cast<S>(s.values[0]) / width);
  std::size_t best_run = 0, run = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const S bin = std::floor(static_cast<S>(s.values[i]) / width);
    run = bin == run_bin ? run + 1 : 1;
    run_bin = bin;
    if (run > best_run) best_run = run, best_bin = bin;
  }
  const S centre = (best_bin + S(0.5)) * width;  // <= largest value + width / 2
  return {std::isfinite(centre) ? centre : nan_v<S>, n};
}

template <class T, class S>
Value<S> minimum(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid) noexcept {
  std::size_t n = 0;
  const T best = min_valid(image, r, valid, &n);
  return {n ? static_cast<S>(best) : nan_v<S>, n};
}

// The weighted mean sum(v * w) / sum(w) with each pixel's weight scaled by
// 1 / sum(w) first, so no partial sum exceeds the largest value. Only used when
// the plain sums overflowed (values or weights near the largest S).
template <class T, class S>
S rescaled_weighted_mean(const ImageView<T>& image, const PixelRange& all, const PixelRange& inner,
                         const ValidRange<T>& valid, S outer_weight, S inner_weight, S n_out, S n_in) noexcept {
  const S largest = std::max(outer_weight, inner_weight);
  const S a = outer_weight / largest, b = inner_weight / largest, total = a * n_out + b * n_in;
  const S w_out = a / total, w_in = b / total;
  S sum = 0;
  for (std::ptrdiff_t row = all.row_begin; row < all.row_end; ++row) {
    const bool inner_row = row >= inner.row_begin && row < inner.row_end;
    for (std::ptrdiff_t col = all.col_begin; col < all.col_end; ++col) {
      const T v = image(row, col);
      const bool in = inner_row && col >= inner.col_begin && col < inner.col_end;
      if (valid.contains(v)) sum += static_cast<S>(v) * (in ? w_in : w_out);
    }
  }
  return sum;
}

template <class T, class S>
Value<S> mean(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid) noexcept {
  const SumCount<T, S> sc = sum_valid<S>(image, r, valid);
  if (sc.count == 0) return {nan_v<S>, 0};
  const S n = static_cast<S>(sc.count), value = static_cast<S>(sc.sum) / n;
  if (std::isfinite(value)) return {value, sc.count};
  return {rescaled_weighted_mean(image, r, PixelRange{0, 0, 0, 0}, valid, S(1), S(1), n, S(0)), sc.count};
}

// Trajectories paper, Algorithm 2: the pixel (row floor(cy), column floor(cx))
// under the centre of a finite, non-inverted box, even one too small to hold a
// pixel centre; NaN when that pixel is off the map or not valid.
template <class T, class S>
Value<S> center(const ImageView<T>& image, const Box<S>& box, const ValidRange<T>& valid) noexcept {
  const bool finite = std::isfinite(box.x1) && std::isfinite(box.y1) && std::isfinite(box.x2) && std::isfinite(box.y2);
  if (!finite || box.x2 < box.x1 || box.y2 < box.y1) return {nan_v<S>, 0};
  const S cx = std::floor(box.center_x()), cy = std::floor(box.center_y());
  if (!(cx >= S(0) && cy >= S(0) && cx < static_cast<S>(image.cols) && cy < static_cast<S>(image.rows))) {
    return {nan_v<S>, 0};
  }
  const T v = image(static_cast<std::ptrdiff_t>(cy), static_cast<std::ptrdiff_t>(cx));
  return valid.contains(v) ? Value<S>{static_cast<S>(v), 1} : Value<S>{nan_v<S>, 0};
}

// Sum over `all` minus `inner` (inner lies within all), summed directly as the
// bands above and below inner and the strips left and right of it: never as a
// difference of two sums, which cancels when the inner values dominate.
template <class S, class T>
SumCount<T, S> ring_sum(const ImageView<T>& image, const PixelRange& all, const PixelRange& inner,
                        const ValidRange<T>& valid) noexcept {
  if (inner.empty()) return sum_valid<S>(image, all, valid);
  const PixelRange parts[4] = {{all.col_begin, all.col_end, all.row_begin, inner.row_begin},
                               {all.col_begin, all.col_end, inner.row_end, all.row_end},
                               {all.col_begin, inner.col_begin, inner.row_begin, inner.row_end},
                               {inner.col_end, all.col_end, inner.row_begin, inner.row_end}};
  SumCount<T, S> total;
  for (const PixelRange& part : parts) {
    const SumCount<T, S> s = sum_valid<S>(image, part, valid);
    total.sum += s.sum;
    total.count += s.count;
  }
  return total;
}

// Monodepth thesis eqs. 3.8-3.10 as a weighted mean over the valid pixels.
template <class T, class S>
Value<S> weighted(const ImageView<T>& image, const Box<S>& box, const ValidRange<T>& valid,
                  const BasicBoxDepthOptions<S>& o) noexcept {
  const PixelRange all = pixel_range(box, image.cols, image.rows);
  // Clamped into `all`, so rounding in shrink_box can never add a pixel.
  PixelRange inner = pixel_range(shrink_box(box, o.shrink), image.cols, image.rows);
  inner = {std::max(inner.col_begin, all.col_begin), std::min(inner.col_end, all.col_end),
           std::max(inner.row_begin, all.row_begin), std::min(inner.row_end, all.row_end)};
  const SumCount<T, S> in = sum_valid<S>(image, inner, valid);
  const SumCount<T, S> out = ring_sum<S>(image, all, inner, valid);
  const std::size_t count = in.count + out.count;
  if (count == 0) return {nan_v<S>, 0};
  const S sum_in = static_cast<S>(in.sum), sum_out = static_cast<S>(out.sum);
  const S n_in = static_cast<S>(in.count), n_out = static_cast<S>(out.count);
  const S denominator = o.outer_weight * n_out + o.inner_weight * n_in;
  if (!(denominator > S(0))) return {nan_v<S>, count};
  const S value = (o.outer_weight * sum_out + o.inner_weight * sum_in) / denominator;
  if (std::isfinite(value) && std::isfinite(denominator)) return {value, count};
  return {rescaled_weighted_mean(image, all, inner, valid, o.outer_weight, o.inner_weight, n_out, n_in), count};
}

template <class T, class S>
Box<S> box_on_map(const ImageView<T>& image, const Box<S>& box, const BasicBoxDepthOptions<S>& o) noexcept {
  const Box<S> read = roi_of(box, o.roi);
  if (std::isnan(o.boxes_width)) return read;
  return scale_box(read, o.boxes_width, o.boxes_height, static_cast<S>(image.cols), static_cast<S>(image.rows));
}

// Histogram counters the statistic needs on an integer map (0: none, it copies
// values instead): uint8 order statistics and modes count in histogram_copies
// 256-bin copies, uint16 order statistics select by radix (O(1) scratch), and a
// uint16 mode counts every value.
template <class T, class S>
std::size_t histogram_counters(const BasicBoxDepthOptions<S>& o) noexcept {
  if (!std::is_integral<T>::value) return 0;
  const bool order = o.stat == Statistic::median || o.stat == Statistic::percentile;
  const bool exact_mode = o.stat == Statistic::mode && std::isnan(o.bin_width);
  if (sizeof(T) == 1) return order || exact_mode ? histogram_copies<T> * 256 : 0;
  if (order) return radix_counters;
  return exact_mode ? std::size_t{1} << 16 : 0;
}

// Uniform kernel signatures over the statistics of this header.
template <class T, class S>
using Kernel = Value<S> (*)(const ImageView<T>&, const Box<S>&, const PixelRange&, const ValidRange<T>&,
                            const BasicBoxDepthOptions<S>&, BoxDepthScratch<T>) noexcept;

template <class T, class S>
Value<S> run_mean(const ImageView<T>& image, const Box<S>&, const PixelRange& r, const ValidRange<T>& valid,
                  const BasicBoxDepthOptions<S>&, BoxDepthScratch<T>) noexcept {
  return mean<T, S>(image, r, valid);
}
template <class T, class S>
Value<S> run_min(const ImageView<T>& image, const Box<S>&, const PixelRange& r, const ValidRange<T>& valid,
                 const BasicBoxDepthOptions<S>&, BoxDepthScratch<T>) noexcept {
  return minimum<T, S>(image, r, valid);
}
template <class T, class S>
Value<S> run_center(const ImageView<T>& image, const Box<S>& box, const PixelRange&, const ValidRange<T>& valid,
                    const BasicBoxDepthOptions<S>&, BoxDepthScratch<T>) noexcept {
  return center(image, box, valid);
}
template <class T, class S>
Value<S> run_weighted(const ImageView<T>& image, const Box<S>& box, const PixelRange&, const ValidRange<T>& valid,
                      const BasicBoxDepthOptions<S>& o, BoxDepthScratch<T>) noexcept {
  return weighted(image, box, valid, o);
}
template <class T, class S>
Value<S> run_trimmed(const ImageView<T>& image, const Box<S>&, const PixelRange& r, const ValidRange<T>& valid,
                     const BasicBoxDepthOptions<S>& o, BoxDepthScratch<T> s) noexcept {
  return trimmed_mean(image, r, valid, o, s);
}
template <class T, class S>
Value<S> run_order(const ImageView<T>& image, const Box<S>&, const PixelRange& r, const ValidRange<T>& valid,
                   const BasicBoxDepthOptions<S>& o, BoxDepthScratch<T> s) noexcept {
  return order_statistic(image, r, valid, o, s);
}
template <class T, class S>
Value<S> run_mode(const ImageView<T>& image, const Box<S>&, const PixelRange& r, const ValidRange<T>& valid,
                  const BasicBoxDepthOptions<S>& o, BoxDepthScratch<T> s) noexcept {
  if constexpr (std::is_integral<T>::value) {
    if (std::isnan(o.bin_width)) return integer_mode<T, S>(image, r, valid, s);
  }
  return binned_mode(image, r, valid, o.bin_width, s);
}
template <class T, class S>
Value<S> run_mad(const ImageView<T>& image, const Box<S>&, const PixelRange& r, const ValidRange<T>& valid,
                 const BasicBoxDepthOptions<S>&, BoxDepthScratch<T> s) noexcept {
  return median_abs_deviation<T, S>(image, r, valid, s);
}

// Scratch of each statistic for boxes of at most max_pixels pixels.
template <class T, class S>
ScratchSize no_scratch(std::size_t, const BasicBoxDepthOptions<S>&) noexcept {
  return {0, 0};
}
template <class T, class S>
ScratchSize copy_scratch(std::size_t max_pixels, const BasicBoxDepthOptions<S>&) noexcept {
  return {max_pixels, 0};
}
template <class T, class S>
ScratchSize order_scratch(std::size_t max_pixels, const BasicBoxDepthOptions<S>& o) noexcept {
  const std::size_t counters = histogram_counters<T>(o);
  return counters > 0 ? ScratchSize{0, counters} : ScratchSize{max_pixels + selection_sample, 0};
}
template <class T, class S>
ScratchSize mode_scratch(std::size_t max_pixels, const BasicBoxDepthOptions<S>& o) noexcept {
  const std::size_t counters = histogram_counters<T>(o);
  return counters > 0 ? ScratchSize{0, counters} : ScratchSize{max_pixels, 0};
}

}  // namespace detail

// One row per statistic, in Statistic's order: everything each layer knows of
// it. Its name (the Python stat=), the options it reads (bits of
// StatisticOption; the bindings refuse the others), whether it is robust (a
// few wrong pixels move it a bounded amount), its Efficiency, the work per
// pixel relative to a single pass (the batch scheduler's share per worker),
// its definition, and its option check, scratch size and kernel. Adding a statistic is one row
// and its kernel.
template <class T, class S>
struct StatisticRow {
  Statistic stat;
  const char* name;
  std::uint8_t options;
  bool robust;
  Efficiency efficiency;
  std::uint8_t work_per_pixel;
  const char* summary;  // its definition and source, for the docs
  Status (*check)(const BasicBoxDepthOptions<S>&) noexcept;
  ScratchSize (*scratch)(std::size_t, const BasicBoxDepthOptions<S>&) noexcept;
  detail::Kernel<T, S> run;
};

template <class T, class S>
constexpr StatisticRow<T, S> statistic_rows[] = {
    {Statistic::mean, "mean", 0, false, Efficiency::as_mean, 1, "UGV thesis 3.3.4", detail::check_nothing<S>,
     detail::no_scratch<T, S>, detail::run_mean<T, S>},
    {Statistic::median, "median", 0, true, Efficiency::as_median, 1,
     "Monodepth thesis; the mean of the middle two for even counts, as numpy", detail::check_nothing<S>,
     detail::order_scratch<T, S>, detail::run_order<T, S>},
    {Statistic::mode, "mode", option_bin_width, true, Efficiency::as_mean, 1,
     "FPV-to-BEV paper, Algorithm 2: the most frequent value for integer maps, ties to the smallest; "
     "for floats the centre of the fullest bin [k*bin_width, (k+1)*bin_width), ties to the lower bin",
     detail::check_mode<T, S>, detail::mode_scratch<T, S>, detail::run_mode<T, S>},
    {Statistic::center, "center", 0, false, Efficiency::one_pixel, 1,
     "Trajectories paper, Algorithm 2: the pixel under the box centre", detail::check_nothing<S>,
     detail::no_scratch<T, S>, detail::run_center<T, S>},
    {Statistic::percentile, "percentile", option_q, true, Efficiency::as_median, 1, "numpy's linear method",
     detail::check_percentile<S>, detail::order_scratch<T, S>, detail::run_order<T, S>},
    {Statistic::min, "min", 0, false, Efficiency::as_mean, 1, "the nearest surface", detail::check_nothing<S>,
     detail::no_scratch<T, S>, detail::run_min<T, S>},
    {Statistic::trimmed_mean, "trimmed_mean", option_q, true, Efficiency::as_mean, 1,
     "scipy.stats.trim_mean(valid, q / 100)", detail::check_trim<S>, detail::copy_scratch<T, S>,
     detail::run_trimmed<T, S>},
    {Statistic::weighted, "weighted", option_shrink_weights, false, Efficiency::as_mean, 1,
     "Monodepth thesis eqs. 3.8-3.10 as the weighted mean (outer_weight * sum_outer + inner_weight * "
     "sum_inner) / (outer_weight * n_outer + inner_weight * n_inner) of the ShrinkBox and the outer ring",
     detail::check_weights<S>, detail::no_scratch<T, S>, detail::run_weighted<T, S>},
    {Statistic::mad, "mad", 0, true, Efficiency::as_mean, 4,
     "scipy.stats.median_abs_deviation: median(|v - median(v)|), a robust spread; x1.4826 estimates a "
     "normal sigma",  // selects twice over a copy
     detail::check_nothing<S>, detail::copy_scratch<T, S>, detail::run_mad<T, S>},
};

// The rows' fields that do not depend on the map's type (name, options,
// robust, efficiency, work), read from one instantiation.
using StatisticInfo = StatisticRow<float, float>;
inline constexpr const auto& statistic_info = statistic_rows<float, float>;
constexpr std::size_t statistic_count = sizeof(statistic_info) / sizeof(statistic_info[0]);

constexpr bool statistic_rows_in_order() noexcept {
  for (std::size_t i = 0; i < statistic_count; ++i) {
    if (static_cast<std::size_t>(statistic_info[i].stat) != i) return false;
  }
  return true;
}
static_assert(statistic_rows_in_order(), "statistic_rows must list the statistics in Statistic's order");

constexpr bool is_statistic(Statistic stat) noexcept { return static_cast<std::size_t>(stat) < statistic_count; }

// DepthMap's inefficiency factor of a statistic (see Efficiency), and the
// sample count its sigma divides by, given the box's valid pixel count.
template <class S>
S statistic_inefficiency(Statistic stat) noexcept {
  const bool as_median =
      is_statistic(stat) && statistic_info[static_cast<std::size_t>(stat)].efficiency == Efficiency::as_median;
  return as_median ? std::sqrt(std::acos(S(-1)) / S(2)) : S(1);
}
template <class S>
S statistic_samples(Statistic stat, std::size_t valid_pixels) noexcept {
  const bool one =
      is_statistic(stat) && statistic_info[static_cast<std::size_t>(stat)].efficiency == Efficiency::one_pixel;
  return one ? S(1) : static_cast<S>(valid_pixels > 0 ? valid_pixels : 1);
}

namespace detail {

// Precondition: is_statistic(stat).
template <class T, class S>
const StatisticRow<T, S>& kernel_of(Statistic stat) noexcept {
  return statistic_rows<T, S>[static_cast<std::size_t>(stat)];
}

template <class T, class S>
Status check_stat_options(const BasicBoxDepthOptions<S>& o) noexcept {
  return is_statistic(o.stat) ? kernel_of<T, S>(o.stat).check(o) : Status::invalid_statistic;
}

}  // namespace detail

// The statistic of one box (already on the map's pixel grid). Preconditions:
// check_box_depth_options<T>(o) == ok and s is at least box_depth_scratch_size().
template <class T, class S>
BasicDepthValue<S> box_depth_one(const ImageView<T>& image, const Box<S>& box, const BasicBoxDepthOptions<S>& o,
                                 BoxDepthScratch<T> s) noexcept {
  const detail::ValidRange<T> valid = detail::valid_range<T>(o);
  const PixelRange r = pixel_range(box, image.cols, image.rows);
  const BasicDepthValue<S> result = detail::kernel_of<T, S>(o.stat).run(image, box, r, valid, o, s);
  if (result.count == 0) return {nan_v<S>, 0};
  const S scaled = result.value * o.scale;  // NaN, never inf, when the product overflows
  return {std::isinf(scaled) ? nan_v<S> : scaled, result.count};
}

// The largest number of pixels any of the boxes holds on the map.
template <class T, class S>
std::size_t max_box_pixels(const ImageView<T>& image, const Box<S>* boxes, std::size_t count,
                           const BasicBoxDepthOptions<S>& o) noexcept {
  std::size_t most = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const PixelRange r = pixel_range(detail::box_on_map(image, boxes[i], o), image.cols, image.rows);
    most = std::max(most, static_cast<std::size_t>(r.count()));
  }
  return most;
}

// Scratch that box_depth needs for boxes of at most max_pixels pixels.
template <class T, class S>
ScratchSize box_depth_scratch_size(std::size_t max_pixels, const BasicBoxDepthOptions<S>& o) noexcept {
  if (!is_statistic(o.stat)) return {0, 0};
  return detail::kernel_of<T, S>(o.stat).scratch(max_pixels, o);
}

// The statistic of every box. Boxes are xyxy in the map's pixels, or in an
// image of boxes_width x boxes_height when those are set.
template <class T, class S>
Status box_depth(const ImageView<T>& image, const Box<S>* boxes, std::size_t count, const BasicBoxDepthOptions<S>& o,
                 BoxDepthScratch<T> s, BasicDepthValue<S>* out) noexcept {
  const Status status = check_box_depth_options<T>(o);
  if (status != Status::ok) return status;
  const ScratchSize need = box_depth_scratch_size<T>(max_box_pixels(image, boxes, count, o), o);
  if (s.value_capacity < need.values || s.count_capacity < need.counts) return Status::scratch_too_small;
  for (std::size_t i = 0; i < count; ++i) out[i] = box_depth_one(image, detail::box_on_map(image, boxes[i], o), o, s);
  return Status::ok;
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
