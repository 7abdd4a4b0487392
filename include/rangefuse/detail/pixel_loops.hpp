// The pixel loops of box_depth: which pixels are valid, and the passes over a
// box that sum, copy or histogram them. T is the map's pixel type; S is the
// scalar of boxes, options and results (float on a Cortex-M4F, where no pass
// here touches double unless the map itself is double).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "rangefuse/box.hpp"
#include "rangefuse/config.hpp"
#include "rangefuse/image_view.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {
namespace detail {

template <class T>
constexpr bool is_depth_type_v = std::is_same<T, std::uint8_t>::value || std::is_same<T, std::uint16_t>::value ||
                                 std::is_same<T, float>::value || std::is_same<T, double>::value;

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

// The smallest T f with f >= x (or the largest with f <= x when up is false),
// for a floating T and a limit x in the scalar S; compared in the wider type.
template <class T, class S>
T round_limit(S x, bool up) noexcept {
  using Wide = typename std::common_type<T, S>::type;
  const Wide top = static_cast<Wide>(std::numeric_limits<T>::max());
  const Wide wide_x = static_cast<Wide>(x);
  if (wide_x > top) return up ? std::numeric_limits<T>::infinity() : std::numeric_limits<T>::max();
  if (wide_x < -top) return up ? -std::numeric_limits<T>::max() : -std::numeric_limits<T>::infinity();
  T f = static_cast<T>(x);
  if (up && static_cast<Wide>(f) < wide_x) f = std::nextafter(f, std::numeric_limits<T>::infinity());
  if (!up && static_cast<Wide>(f) > wide_x) f = std::nextafter(f, -std::numeric_limits<T>::infinity());
  return f;
}

// The valid pixels of a T map for limits [lo, hi] given in S: > 0 always, and
// rounded inwards onto T's values.
template <class T, class S>
ValidRange<T> valid_range_of(S lo_limit, S hi_limit) noexcept {
  if constexpr (std::is_floating_point<T>::value) {
    const T lo = std::max(std::numeric_limits<T>::denorm_min(), round_limit<T>(lo_limit, true));
    const T hi = std::min(std::numeric_limits<T>::max(), round_limit<T>(hi_limit, false));
    return {lo, hi};
  } else {
    const S top = static_cast<S>(std::numeric_limits<T>::max());
    const S lo = std::max(S(1), std::ceil(lo_limit));
    const S hi = std::min(top, std::floor(hi_limit));
    if (!(lo <= hi)) return {T(1), T(0)};  // empty
    return {static_cast<T>(lo), static_cast<T>(hi)};
  }
}

// Rows ahead of the current one whose first cache lines are prefetched, and how
// many 64-byte lines of each. A box's rows lie a whole image row apart, each on
// a page of its own, so the hardware prefetcher does not follow them; a short
// row is all latency unless it is requested early.
constexpr std::ptrdiff_t prefetch_rows_ahead = 6;
constexpr std::ptrdiff_t prefetch_lines_per_row = 4;

template <class T>
void prefetch_row(const T* first, std::ptrdiff_t count, std::ptrdiff_t step) noexcept {
  const char* begin = reinterpret_cast<const char*>(first);
  const std::ptrdiff_t bytes = count * step * static_cast<std::ptrdiff_t>(sizeof(T));
  const std::ptrdiff_t lines = std::min(prefetch_lines_per_row, (bytes + 63) / 64);
  for (std::ptrdiff_t line = 0; line < lines; ++line) RANGEFUSE_PREFETCH(begin + 64 * line);
}

// Calls row_fn(pointer to the first pixel, count, column stride) for each row of r.
template <class T, class RowFn>
void for_each_row(const ImageView<T>& image, const PixelRange& r, RowFn&& row_fn) noexcept {
  if (r.empty()) return;
  const std::ptrdiff_t count = r.col_end - r.col_begin, step = image.col_stride;
  const auto first = [&](std::ptrdiff_t row) { return image.row(row) + r.col_begin * step; };
  const std::ptrdiff_t warm_end = std::min(r.row_end, r.row_begin + prefetch_rows_ahead);
  for (std::ptrdiff_t row = r.row_begin; row < warm_end; ++row) prefetch_row(first(row), count, step);
  for (std::ptrdiff_t row = r.row_begin; row < r.row_end; ++row) {
    if (row + prefetch_rows_ahead < r.row_end) prefetch_row(first(row + prefetch_rows_ahead), count, step);
    row_fn(first(row), count, step);
  }
}

// Sums of valid pixels: exact for integer maps, in the wider of T and S for floats.
template <class T, class S>
using Sum = typename std::conditional<std::is_floating_point<T>::value, typename std::common_type<T, S>::type,
                                      std::uint64_t>::type;

template <class T, class S>
struct SumCount {
  Sum<T, S> sum{};
  std::size_t count{0};
};

// Pixels summed per block: the block's partial sums stay exact for integers
// (256 * 65535 < 2^32) and within 8 rounding steps for floats.
constexpr std::ptrdiff_t sum_block = 256;
template <class T>
using BlockSum = typename std::conditional<std::is_floating_point<T>::value, T, std::uint32_t>::type;

// Sum of up to sum_block contiguous pixels by pairwise halving: every step is
// elementwise, so it vectorises without reassociating a reduction.
template <class T, class S>
SumCount<T, S> sum_block_valid(const T* p, std::ptrdiff_t length, const ValidRange<T>& valid) noexcept {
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
  return {static_cast<Sum<T, S>>(total), count};
}

template <class S, class T>
SumCount<T, S> sum_valid(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid) noexcept {
  SumCount<T, S> total;
  for_each_row(image, r, [&](const T* p, std::ptrdiff_t n, std::ptrdiff_t step) {
    std::ptrdiff_t c = 0;
    if (step == 1) {
      for (; c < n; c += sum_block) {
        const SumCount<T, S> block = sum_block_valid<T, S>(p + c, std::min(sum_block, n - c), valid);
        total.sum += block.sum;
        total.count += block.count;
      }
    }
    for (; c < n; ++c) {
      const T v = p[c * step];
      const bool ok = valid.contains(v);
      total.sum += ok ? static_cast<Sum<T, S>>(v) : Sum<T, S>(0);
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

// The smallest valid pixel, or T's largest value when there is none.
template <class T>
T min_valid(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, std::size_t* count) noexcept {
  constexpr std::ptrdiff_t lanes = 16;  // independent minima, so contiguous rows vectorise
  T best[lanes];
  for (T& b : best) b = std::numeric_limits<T>::max();
  std::size_t n = 0;
  for_each_row(image, r, [&](const T* p, std::ptrdiff_t length, std::ptrdiff_t step) {
    std::ptrdiff_t c = 0;
    if (step == 1) {
      for (; c + lanes <= length; c += lanes) {
        for (std::ptrdiff_t j = 0; j < lanes; ++j) {
          const T v = p[c + j];
          const bool ok = valid.contains(v);
          n += ok;
          best[j] = both(ok, below(v, best[j])) ? v : best[j];
        }
      }
    }
    for (; c < length; ++c) {
      const T v = p[c * step];
      const bool ok = valid.contains(v);
      n += ok;
      best[0] = both(ok, below(v, best[0])) ? v : best[0];
    }
  });
  *count = n;
  T least = best[0];
  for (const T b : best) least = below(b, least) ? b : least;
  return least;
}

// uint8 maps histogram into eight interleaved copies, so runs of equal pixels
// do not serialise on one counter; the copies are folded into the first.
template <class T>
constexpr std::size_t histogram_copies = sizeof(T) == 1 ? 8 : 1;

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

}  // namespace detail
}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
