// Order statistics of the valid pixels of a box: numpy's rank rules, and the
// selection algorithms behind them (histograms for uint8, a two-pass radix for
// uint16, Floyd-Rivest bracketing then introselect for floats). S is the scalar
// of ranks and results.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "rangefuse/config.hpp"
#include "rangefuse/detail/pixel_loops.hpp"

// x86 builds with AVX2 or AVX-512 enabled (-mavx2, -mavx512f; the Python
// wheel builds both beside its portable kernels and picks one by CPUID) get
// compress-store partition passes; every other build, the firmware's included,
// uses the portable loop below.
#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {
namespace detail {

template <class S>
struct Rank {
  std::size_t k;
  S t;  // weight of the (k+1)-th value
};

// numpy.percentile(..., method='linear'): virtual index (n - 1) * q / 100.
template <class S>
Rank<S> percentile_rank(std::size_t n, S q) noexcept {
  const S index = static_cast<S>(n - 1) * (q / S(100));
  const S k = std::floor(index);
  return {static_cast<std::size_t>(k), index - k};
}

// The median as numpy defines it: the mean of the two middle values for even n.
template <class S>
Rank<S> median_rank(std::size_t n) noexcept {
  return n % 2 ? Rank<S>{n / 2, S(0)} : Rank<S>{n / 2 - 1, S(0.5)};
}

// numpy's 'linear' interpolation between neighbours a <= b at fraction t.
template <class S>
S numpy_lerp(S a, S b, S t) noexcept {
  const S diff = b - a;
  return t >= S(0.5) ? b - diff * (S(1) - t) : a + diff * t;
}

template <class S>
S interpolate(S kth, S next, const Rank<S>& rank, bool median) noexcept {
  if (median) {
    if (rank.t == S(0)) return kth;
    const S sum = kth + next;
    return std::isfinite(sum) ? sum / S(2) : kth / S(2) + next / S(2);  // values near the largest S
  }
  return rank.t == S(0) ? kth : numpy_lerp(kth, next, rank.t);
}

// The k-th and (k+1)-th smallest bins (0-based) of a histogram.
inline void histogram_order_pair(const std::uint32_t* counts, std::size_t bins, std::size_t k, std::size_t* kth,
                                 std::size_t* next) noexcept {
  std::size_t seen = 0, b = 0;
  for (; b < bins; ++b) {
    seen += counts[b];
    if (seen > k) break;
  }
  *kth = b;
  if (seen > k + 1) {
    *next = b;
    return;
  }
  std::size_t n = b + 1;
  while (n < bins && counts[n] == 0) ++n;
  *next = n < bins ? n : b;
}

template <class T>
struct OrderPair {
  T kth, next;  // next is the (k+1)-th smallest, or kth when k is the last index
};

// Quickselect with a branch-free partition: a comparison's outcome moves an
// index instead of choosing a branch, so random depths cost no mispredictions
// (std::nth_element's branches are a coin toss on them). The median of three
// picks the pivot; past 2 log2(n) + 8 rounds std::nth_element finishes, so the
// worst case stays O(n log n).
constexpr std::size_t select_small = 16;

// The value itself as the key it is ordered by.
struct Identity {
  template <class T>
  T operator()(T v) const noexcept {
    return v;
  }
};

// Moves the values of [lo, hi) whose key is below pivot (or not above it, with
// or_equal) to its front, in any order; returns where they end.
template <class T, class K, class Key>
std::size_t partition_below(T* a, std::size_t lo, std::size_t hi, K pivot, bool or_equal, Key key) noexcept {
  std::size_t store = lo;
  for (std::size_t i = lo; i < hi; ++i) {
    const T v = a[i];
    const K kv = key(v);
    const bool moves = or_equal ? !(pivot < kv) : kv < pivot;
    a[i] = a[store];  // [lo, store) moved, [store, i) stayed: swapping i and store keeps both
    a[store] = v;
    store += moves;
  }
  return store;
}

template <class K>
K median_of_three(K a, K b, K c) noexcept {
  return std::max(std::min(a, b), std::min(std::max(a, b), c));
}

#if defined(__AVX2__)
// Lane orders that put the lanes set in an 8-bit mask first and the others
// after them, each group in lane order: entry m for mask m.
struct SplitTable {
  alignas(32) std::int32_t lanes[256][8];
  constexpr SplitTable() noexcept : lanes{} {
    for (int m = 0; m < 256; ++m) {
      int n = 0;
      for (int bit = 0; bit < 8; ++bit) {
        if (m & (1 << bit)) lanes[m][n++] = bit;
      }
      for (int bit = 0; bit < 8; ++bit) {
        if (!(m & (1 << bit))) lanes[m][n++] = bit;
      }
    }
  }
};
inline constexpr SplitTable split_table{};

// Appends the floats of src[0, count) for which moves_one(v) holds to
// moved[*n_moved], the others to kept[*n_kept], each in order, 8 at a time:
// moves(v) is moves_one of each lane of v as a bit mask, and split_table's
// lane orders put each group first for one full-width store (the buffers
// have 8 floats of slack). The loads do not wait on the stores, so vectors
// overlap.
template <class Moves, class MovesOne>
void split_into(const float* src, std::size_t count, Moves&& moves, MovesOne&& moves_one, float* moved,
                std::size_t* n_moved, float* kept, std::size_t* n_kept) noexcept {
  std::size_t i = 0, m = *n_moved, k = *n_kept;
  for (; i + 8 <= count; i += 8) {
    const __m256 v = _mm256_loadu_ps(src + i);
    const unsigned mask = moves(v);
    const auto ones = reinterpret_cast<const __m256i*>(split_table.lanes[mask]);
    const auto others = reinterpret_cast<const __m256i*>(split_table.lanes[~mask & 255u]);
    _mm256_storeu_ps(moved + m, _mm256_permutevar8x32_ps(v, _mm256_load_si256(ones)));
    _mm256_storeu_ps(kept + k, _mm256_permutevar8x32_ps(v, _mm256_load_si256(others)));
    const auto moving = static_cast<std::size_t>(__builtin_popcount(mask));
    m += moving, k += 8 - moving;
  }
  for (; i < count; ++i) {
    const float v = src[i];
    moved[m] = v, kept[k] = v;
    const bool moves_v = moves_one(v);
    m += moves_v, k += !moves_v;
  }
  *n_moved = m, *n_kept = k;
}

// Moves the floats of a[0, n) for which moves_one(v) holds to its front, in
// any order, in place; returns where they end. Blocks of split_block values
// are split into local buffers (split_into) and copied back to the two write
// ends: the first block from each end is held aside, so each end has room
// for a block, and each block comes from the end with less room (both ends
// then keep at least a block's room). What is held aside and the few values
// left are split last, into the room between the ends.
constexpr std::size_t split_block = 64;

template <class Moves, class MovesOne>
std::size_t split_avx2(float* a, std::size_t n, Moves&& moves, MovesOne&& moves_one) noexcept {
  constexpr std::size_t last_most = 3 * split_block;
  float moved[last_most + 8], kept[last_most + 8], aside[last_most];
  std::size_t write_left = 0, write_right = n, count = 0;
  if (n >= last_most) {
    std::copy(a, a + split_block, aside);
    std::copy(a + n - split_block, a + n, aside + split_block);
    count = 2 * split_block;
    std::size_t read_left = split_block, read_right = n - split_block;
    while (read_right - read_left >= split_block) {
      const float* block = nullptr;
      if (read_left - write_left <= write_right - read_right) {
        block = a + read_left, read_left += split_block;
      } else {
        read_right -= split_block, block = a + read_right;
      }
      std::size_t n_moved = 0, n_kept = 0;
      split_into(block, split_block, moves, moves_one, moved, &n_moved, kept, &n_kept);
      std::copy(moved, moved + n_moved, a + write_left);
      std::copy(kept, kept + n_kept, a + write_right - n_kept);
      write_left += n_moved, write_right -= n_kept;
    }
    std::copy(a + read_left, a + read_right, aside + count);
    count += read_right - read_left;
  } else {
    std::copy(a, a + n, aside);
    count = n;
  }
  std::size_t n_moved = 0, n_kept = 0;  // [write_left, write_right) is free and holds count slots
  split_into(aside, count, moves, moves_one, moved, &n_moved, kept, &n_kept);
  std::copy(moved, moved + n_moved, a + write_left);
  std::copy(kept, kept + n_kept, a + write_left + n_moved);
  return write_left + n_moved;
}

// partition_below for floats by value, split_avx2's way.
inline std::size_t partition_below_avx2(float* a, std::size_t n, float pivot, bool or_equal) noexcept {
  const __m256 p = _mm256_set1_ps(pivot);
  return split_avx2(
      a, n,
      [&](__m256 v) {
        const __m256 moves = or_equal ? _mm256_cmp_ps(v, p, _CMP_LE_OQ) : _mm256_cmp_ps(v, p, _CMP_LT_OQ);
        return static_cast<unsigned>(_mm256_movemask_ps(moves));
      },
      [&](float v) { return or_equal ? !(pivot < v) : v < pivot; });
}

// partition_below for floats by their deviation |v - centre| in double, split_avx2's way.
inline std::size_t partition_deviation_avx2(float* a, std::size_t n, double centre, double pivot,
                                            bool or_equal) noexcept {
  const __m256d c = _mm256_set1_pd(centre), p = _mm256_set1_pd(pivot);
  const __m256d sign = _mm256_set1_pd(-0.0);
  const auto moves4 = [&](__m128 half) {
    const __m256d deviation = _mm256_andnot_pd(sign, _mm256_sub_pd(_mm256_cvtps_pd(half), c));
    const __m256d moves = or_equal ? _mm256_cmp_pd(deviation, p, _CMP_LE_OQ) : _mm256_cmp_pd(deviation, p, _CMP_LT_OQ);
    return static_cast<unsigned>(_mm256_movemask_pd(moves));
  };
  return split_avx2(
      a, n, [&](__m256 v) { return moves4(_mm256_castps256_ps128(v)) | moves4(_mm256_extractf128_ps(v, 1)) << 4; },
      [&](float v) {
        const double deviation = std::fabs(static_cast<double>(v) - centre);
        return or_equal ? !(pivot < deviation) : deviation < pivot;
      });
}
#endif

// partition_below ordering by the values themselves, for a selection that
// needs only the values either side of its k-th, not their order: floats take
// the vector partition where the build has one.
template <class T>
std::size_t partition_values(T* a, std::size_t lo, std::size_t hi, T pivot, bool or_equal) noexcept {
#if defined(__AVX2__)
  if constexpr (std::is_same<T, float>::value) return lo + partition_below_avx2(a + lo, hi - lo, pivot, or_equal);
#endif
  return partition_below(a, lo, hi, pivot, or_equal, Identity{});
}

// Like std::nth_element(a, a + k, a + n) ordering by key(value), with
// partition(a, lo, hi, pivot, or_equal) as partition_below; keys without NaN.
template <class T, class Key, class Partition>
void select_nth_with(T* a, std::size_t n, std::size_t k, Key key, Partition&& partition) noexcept {
  std::size_t lo = 0, hi = n, rounds = 8;
  for (std::size_t m = n; m > 1; m /= 2) rounds += 2;
  while (hi - lo > select_small) {
    if (rounds-- == 0) {
      std::nth_element(a + lo, a + k, a + hi, [&key](T x, T y) { return key(x) < key(y); });
      return;
    }
    const auto pivot = median_of_three(key(a[lo]), key(a[lo + (hi - lo) / 2]), key(a[hi - 1]));
    const std::size_t below = partition(a, lo, hi, pivot, false);
    if (k < below) {
      hi = below;  // the pivot's value is not below: the range shrinks
      continue;
    }
    if (below > lo) {
      lo = below;
      continue;
    }
    const std::size_t equal = partition(a, lo, hi, pivot, true);  // the pivot is the least: split off ties
    if (k < equal) return;
    lo = equal;
  }
  for (std::size_t i = lo + 1; i < hi; ++i) {  // insertion sort of the last few
    const T v = a[i];
    std::size_t j = i;
    for (; j > lo && key(v) < key(a[j - 1]); --j) a[j] = a[j - 1];
    a[j] = v;
  }
}

// Like std::nth_element(a, a + k, a + n) ordering by key(value); keys without NaN.
template <class T, class Key = Identity>
void select_nth(T* a, std::size_t n, std::size_t k, Key key = {}) noexcept {
  select_nth_with(a, n, k, key, [&key](T* v, std::size_t lo, std::size_t hi, auto pivot, bool or_equal) {
    return partition_below(v, lo, hi, pivot, or_equal, key);
  });
}

// select_nth by value, where only the values matter: the k-th lands at a[k]
// with no greater value before it and no smaller after it, but either side may
// be in another order than select_nth leaves (sums over them round differently).
template <class T>
void select_value(T* a, std::size_t n, std::size_t k) noexcept {
  select_nth_with(a, n, k, Identity{}, partition_values<T>);
}

// The deviation |v - centre| of a value, in S, as the MAD orders values.
template <class T, class S>
struct Deviation {
  S centre;
  S operator()(T v) const noexcept { return std::fabs(static_cast<S>(v) - centre); }
};

// select_value by deviation from `centre`: the value of the k-th smallest
// deviation lands at a[k], none of smaller deviation after it, none of larger
// before it (float maps in double take the vector partition where the build has one).
template <class T, class S>
void select_by_deviation(T* a, std::size_t n, std::size_t k, S centre) noexcept {
  const Deviation<T, S> key{centre};
#if defined(__AVX2__)
  if constexpr (std::is_same<T, float>::value && std::is_same<S, double>::value) {
    select_nth_with(a, n, k, key, [centre](float* v, std::size_t lo, std::size_t hi, double pivot, bool or_equal) {
      return lo + partition_deviation_avx2(v + lo, hi - lo, centre, pivot, or_equal);
    });
    return;
  }
#endif
  select_nth(a, n, k, key);
}

template <class T>
OrderPair<T> introselect_pair(T* values, std::size_t n, std::size_t k) noexcept {
  select_value(values, n, k);
  const T kth = values[k];
  const T next = k + 1 < n ? *std::min_element(values + k + 1, values + n) : kth;
  return {kth, next};
}

// Values sampled to bracket an order statistic (Floyd-Rivest selection).
constexpr std::size_t selection_sample = 4096;

// A bracket [lo, hi] around the order statistic being sought, and what one pass
// over the box found: how many valid values fall below, inside and above it.
template <class T>
struct Bracket {
  T lo, hi;
  std::size_t below{0}, inside{0}, above{0};
};

// Valid pixels on a regular grid over the box, at most `capacity` of them.
template <class S, class T>
std::size_t grid_sample(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, T* sample,
                        std::size_t capacity) noexcept {
  const S cells = static_cast<S>(r.count()) / static_cast<S>(capacity / 2);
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
template <class S, class T>
Bracket<T> bracket_from_sample(T* sample, std::size_t n, S p) noexcept {
  const S position = p * static_cast<S>(n - 1);
  const S margin = S(3.5) * std::sqrt(static_cast<S>(n) * std::max(p * (S(1) - p), S(0.01))) + S(2);
  const std::size_t lo = static_cast<std::size_t>(std::max(S(0), position - margin));
  const std::size_t hi = static_cast<std::size_t>(std::min(static_cast<S>(n - 1), position + margin));
  select_value(sample, n, lo);
  const T lo_value = sample[lo];
  select_value(sample + lo, n - lo, hi - lo);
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

#if defined(__AVX512F__)
// Lanes past the end of the copy that a compress-store pass may write: the
// caller's `inside` buffer has this much slack (the sample follows it).
constexpr std::ptrdiff_t partition_slack = 16;

// AVX-512 operations on a vector of T: 16 floats or 8 doubles, a bit per lane.
template <class T>
struct Avx512;

template <>
struct Avx512<float> {
  using Vector = __m512;
  using Mask = __mmask16;
  static constexpr std::ptrdiff_t lanes = 16;
  static Vector broadcast(float x) noexcept { return _mm512_set1_ps(x); }
  static Vector load(Mask m, const float* p) noexcept { return _mm512_maskz_loadu_ps(m, p); }
  template <int Predicate>
  static Mask compare(Mask m, Vector a, Vector b) noexcept {
    return _mm512_mask_cmp_ps_mask(m, a, b, Predicate);
  }
  static void store_compressed(float* out, Mask m, Vector v) noexcept {
    _mm512_storeu_ps(out, _mm512_maskz_compress_ps(m, v));
  }
};

template <>
struct Avx512<double> {
  using Vector = __m512d;
  using Mask = __mmask8;
  static constexpr std::ptrdiff_t lanes = 8;
  static Vector broadcast(double x) noexcept { return _mm512_set1_pd(x); }
  static Vector load(Mask m, const double* p) noexcept { return _mm512_maskz_loadu_pd(m, p); }
  template <int Predicate>
  static Mask compare(Mask m, Vector a, Vector b) noexcept {
    return _mm512_mask_cmp_pd_mask(m, a, b, Predicate);
  }
  static void store_compressed(double* out, Mask m, Vector v) noexcept {
    _mm512_storeu_pd(out, _mm512_maskz_compress_pd(m, v));
  }
};

// The block pass with AVX-512 masks: a vector of values compared at once, the
// counts by popcount and the bracketed values appended by a register compress
// and a full-width store (its tail lanes land in the slack).
template <class T, class Isa = Avx512<T>>
void partition_block_pass_avx512(const T* p, std::ptrdiff_t count, const ValidRange<T>& valid, Bracket<T>& b,
                                 T* inside) noexcept {
  using Mask = typename Isa::Mask;
  const auto lo = Isa::broadcast(b.lo), hi = Isa::broadcast(b.hi);
  const auto valid_lo = Isa::broadcast(valid.lo), valid_hi = Isa::broadcast(valid.hi);
  std::size_t n_below = 0, n_above = 0, n_inside = b.inside;
  for (std::ptrdiff_t j = 0; j < count; j += Isa::lanes) {
    const auto left = static_cast<unsigned>(count - j);
    const Mask lanes = static_cast<Mask>(left >= Isa::lanes ? ~0u : (1u << left) - 1u);
    const auto v = Isa::load(lanes, p + j);
    const Mask ok =
        Isa::template compare<_CMP_GE_OQ>(lanes, v, valid_lo) & Isa::template compare<_CMP_LE_OQ>(lanes, v, valid_hi);
    const Mask under = Isa::template compare<_CMP_LT_OQ>(ok, v, lo);
    const Mask over = Isa::template compare<_CMP_GT_OQ>(ok, v, hi);
    const Mask in = static_cast<Mask>(ok & ~under & ~over);
    n_below += static_cast<std::size_t>(__builtin_popcount(under));
    n_above += static_cast<std::size_t>(__builtin_popcount(over));
    Isa::store_compressed(inside + n_inside, in, v);
    n_inside += static_cast<std::size_t>(__builtin_popcount(in));
  }
  b.below += n_below, b.above += n_above, b.inside = n_inside;
}

inline void partition_block_pass(const float* p, std::ptrdiff_t count, const ValidRange<float>& valid,
                                 Bracket<float>& b, float* inside) noexcept {
  partition_block_pass_avx512(p, count, valid, b, inside);
}
inline void partition_block_pass(const double* p, std::ptrdiff_t count, const ValidRange<double>& valid,
                                 Bracket<double>& b, double* inside) noexcept {
  partition_block_pass_avx512(p, count, valid, b, inside);
}
#elif defined(__AVX2__)
constexpr std::ptrdiff_t partition_slack = 8;

// The block pass with AVX2: 8 floats compared at once; the bracketed values
// are appended by a lane permutation from split_table (AVX2 has no compress
// instruction; the lanes past the set ones land in the slack) and a full store.
// The last count % 8 values take a masked load (no byte past p + count is
// read), so a narrow box's rows need no scalar, branching tail.
inline void partition_block_pass(const float* p, std::ptrdiff_t count, const ValidRange<float>& valid,
                                 Bracket<float>& b, float* inside) noexcept {
  const __m256 lo = _mm256_set1_ps(b.lo), hi = _mm256_set1_ps(b.hi);
  const __m256 valid_lo = _mm256_set1_ps(valid.lo), valid_hi = _mm256_set1_ps(valid.hi);
  std::size_t n_below = 0, n_above = 0, n_inside = b.inside;
  // Counts and appends the lanes of v set in `lanes`.
  const auto pass = [&](__m256 v, __m256 lanes) {
    const __m256 in_range =
        _mm256_and_ps(_mm256_cmp_ps(v, valid_lo, _CMP_GE_OQ), _mm256_cmp_ps(v, valid_hi, _CMP_LE_OQ));
    const __m256 ok = _mm256_and_ps(lanes, in_range);
    const __m256 under = _mm256_and_ps(ok, _mm256_cmp_ps(v, lo, _CMP_LT_OQ));
    const __m256 over = _mm256_and_ps(ok, _mm256_cmp_ps(v, hi, _CMP_GT_OQ));
    const __m256 in = _mm256_andnot_ps(_mm256_or_ps(under, over), ok);
    n_below += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(under))));
    n_above += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(over))));
    const unsigned mask = static_cast<unsigned>(_mm256_movemask_ps(in));
    const __m256i order = _mm256_load_si256(reinterpret_cast<const __m256i*>(split_table.lanes[mask]));
    _mm256_storeu_ps(inside + n_inside, _mm256_permutevar8x32_ps(v, order));
    n_inside += static_cast<std::size_t>(__builtin_popcount(mask));
  };
  const __m256 every_lane = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
  std::ptrdiff_t j = 0;
  for (; j + 8 <= count; j += 8) pass(_mm256_loadu_ps(p + j), every_lane);
  if (j < count) {
    const __m256i tail =
        _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(count - j)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    pass(_mm256_maskload_ps(p + j, tail), _mm256_castsi256_ps(tail));
  }
  b.below += n_below, b.above += n_above, b.inside = n_inside;
}
#else
constexpr std::ptrdiff_t partition_slack = 0;
#endif
static_assert(static_cast<std::ptrdiff_t>(selection_sample) >= partition_slack && selection_sample >= 512,
              "the sample region after the copied values absorbs a compress store's tail");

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

// Boxes with fewer pixels are selected directly; the sample costs more than it saves.
constexpr std::ptrdiff_t sampled_min_pixels = 2048;

// Copied values past which the bracket is narrowed again before introselect.
constexpr std::size_t refine_min_values = 2048;
constexpr std::size_t refine_sample = 512;

// Narrows a bracket that holds rank k within its copied values (values[0,
// b.inside), contiguous, all valid): a strided sample of them brackets k again,
// and one partition pass keeps the values inside the new bracket, in place
// (the pass never writes past what it has read). Returns false when the new
// bracket misses k; the values are then lost and the caller selects directly.
template <class S, class T>
bool refine_bracket(T* values, T* sample, std::size_t k, Bracket<T>& b) noexcept {
  const std::size_t n = b.inside, local = k - b.below;
  for (std::size_t i = 0; i < refine_sample; ++i) sample[i] = values[i * n / refine_sample];
  Bracket<T> narrow = bracket_from_sample(sample, refine_sample, static_cast<S>(local) / static_cast<S>(n - 1));
  const ValidRange<T> all{b.lo, b.hi};
  for (std::size_t c = 0; c < n; c += static_cast<std::size_t>(partition_block)) {
    const auto count = static_cast<std::ptrdiff_t>(std::min<std::size_t>(partition_block, n - c));
    partition_block_pass(values + c, count, all, narrow, values);
  }
  if (local < narrow.below || local >= narrow.below + narrow.inside) return false;
  b = {narrow.lo, narrow.hi, b.below + narrow.below, narrow.inside, b.above + narrow.above};
  return true;
}

// What a selection found: the valid count n, the rank rank_of(n) and the pair.
template <class T, class S>
struct Selection {
  std::size_t n{0};
  Rank<S> rank{0, S(0)};
  OrderPair<T> pair{};
};

// The k-th and (k+1)-th valid values, where k = rank_of(n).k for the valid count
// n, through a bracket from a grid sample and one partition pass. Returns false
// when the box is small or the bracket missed; the caller then selects directly.
template <class T, class S, class RankOf>
bool sampled_order_pair(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, S p,
                        RankOf&& rank_of, T* scratch, Selection<T, S>* out) noexcept {
  if (r.count() < sampled_min_pixels) return false;
  T* sample = scratch + r.count();
  // About one pixel in eight, between 256 and selection_sample values.
  const auto pixels = static_cast<std::size_t>(r.count());
  const std::size_t wanted = std::min<std::size_t>(selection_sample, std::max<std::size_t>(256, pixels / 8));
  const std::size_t samples = grid_sample<S>(image, r, valid, sample, wanted);
  if (samples < 64) return false;
  Bracket<T> b = bracket_from_sample(sample, samples, p);
  partition_pass(image, r, valid, b, scratch);
  const std::size_t n = b.below + b.inside + b.above;
  out->n = n;
  out->rank = rank_of(n);
  const std::size_t k = out->rank.k;
  if (k < b.below || k >= b.below + b.inside) return false;
  while (b.inside > refine_min_values && b.lo != b.hi) {
    const std::size_t before = b.inside;
    if (!refine_bracket<S>(scratch, sample, k, b)) return false;
    if (b.inside > before / 2) break;  // few distinct values: the bracket no longer narrows
  }
  if (b.lo == b.hi) {
    out->pair = {b.lo, b.lo};  // every value inside the bracket is lo (a flat region: common in depth maps)
  } else {
    out->pair = introselect_pair(scratch, b.inside, k - b.below);
  }
  if (k - b.below + 1 == b.inside && k + 1 < n) out->pair.next = min_valid_above(image, r, valid, b.hi);
  return true;
}

// The pair of a float map: sampled when that works, else a copy and introselect.
template <class T, class S, class RankOf>
Selection<T, S> float_order_pair(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, S p,
                                 RankOf&& rank_of, T* scratch) noexcept {
  Selection<T, S> s;
  if (sampled_order_pair(image, r, valid, p, rank_of, scratch, &s)) return s;
  s.n = collect_valid(image, r, valid, scratch);
  if (s.n == 0) return s;
  s.rank = rank_of(s.n);
  s.pair = introselect_pair(scratch, s.n, s.rank.k);
  return s;
}

// The pair of a uint8 map from its histogram (histogram_copies * 256 counters).
template <class S, class RankOf>
Selection<std::uint8_t, S> histogram_select(const ImageView<std::uint8_t>& image, const PixelRange& r,
                                            const ValidRange<std::uint8_t>& valid, RankOf&& rank_of,
                                            std::uint32_t* counts) noexcept {
  Selection<std::uint8_t, S> s;
  s.n = histogram_valid(image, r, valid, counts, 256);
  if (s.n == 0) return s;
  s.rank = rank_of(s.n);
  std::size_t kth = 0, next = 0;
  histogram_order_pair(counts, 256, s.rank.k, &kth, &next);
  s.pair = {static_cast<std::uint8_t>(kth), static_cast<std::uint8_t>(next)};
  return s;
}

// A uint16 order statistic selects among the offsets w = v - lo of the valid
// values v (lo the least valid value), whose order is theirs, in two passes:
// - pass 1 histograms each pixel's w-bucket, bits 8-16 of the 32-bit w: 0-255
//   for v >= lo, 256-511 for v < lo (w wraps, setting bit 16), so that only
//   an upper limit below the type's top needs a test per pixel;
// - pass 2 histograms the low bytes of the map-value buckets (v >> 8) that
//   the w-buckets of ranks k and k + 1 span (two each, unless lo is a
//   multiple of 256), each pixel through a per-bucket address: one load.
// Counters: pass 1's 512; pass 2's four histograms and one the other
// buckets' pixels are counted into unread (so it needs no branch).
constexpr std::size_t radix_counters = 5 * 256;

// Adds add(v) to counter(v) for every pixel v of the box; contiguous rows by
// pointer. Plain loops over plain function objects, kept out of line: -Os
// then gives the loop the registers it needs, where inlined it spills.
template <class Counter, class Add>
[[gnu::noinline]] void count_pixels(const ImageView<std::uint16_t>& image, const PixelRange& r, Counter counter,
                                    Add add) noexcept {
  if (r.empty()) return;
  const std::ptrdiff_t width = r.col_end - r.col_begin, step = image.col_stride;
  for (std::ptrdiff_t row = r.row_begin; row < r.row_end; ++row) {
    const std::uint16_t* p = image.row(row) + r.col_begin * step;
    if (step == 1) {  // width >= 1: a bottom-tested loop, one compare and branch per pixel
      const std::uint16_t* const end = p + width;
      do {
        const std::uint32_t v = *p++;
        counter(v) += add(v);
      } while (p != end);
    } else {
      for (std::ptrdiff_t c = 0; c < width; ++c) counter(p[c * step]) += add(p[c * step]);
    }
  }
}

// Pass 1's counter of v: the w-bucket (v - lo) >> 8 for v >= lo, 256 or above for v < lo.
struct OffsetBucket {
  std::uint32_t* counts;
  std::uint32_t lo;
  std::uint32_t& operator()(std::uint32_t v) const noexcept { return counts[((v - lo) >> 8) & 0x1ffu]; }
};

// 1 for w = v - lo <= span, as one unsigned comparison: v - lo wraps above span below lo.
struct InRange {
  std::uint32_t lo, span;
  std::uint32_t operator()(std::uint32_t v) const noexcept { return (v - lo) <= span ? 1u : 0u; }
};

struct One {
  std::uint32_t operator()(std::uint32_t) const noexcept { return 1u; }
};

// Pass 2's counter of v: at address base[v >> 8] + 4 v, which is its low
// byte's counter in the histogram of its bucket's slot (set_slot).
struct SlotOfBucket {
  const std::uintptr_t* base;
  std::uint32_t& operator()(std::uint32_t v) const noexcept {
    return *reinterpret_cast<std::uint32_t*>(base[v >> 8] + v * sizeof(std::uint32_t));
  }
};

// Pass 2's slots: the map-value buckets whose low bytes are histogrammed
// (at most four, in counts + 256 * slot), every other bucket up to
// top_bucket (the highest any pixel holds) into the last.
class BucketSlots {
 public:
  BucketSlots(std::uint32_t* counts, std::size_t top_bucket) noexcept : counts_(counts) {
    std::fill(slot_, slot_ + 256, unused);
    const std::uintptr_t rest = address(unused);
    for (std::size_t b = 0; b <= top_bucket; ++b) base_[b] = rest - b * 256 * sizeof(std::uint32_t);
  }
  // Gives the buckets of the values lo + first ... lo + first + 255 (first a
  // multiple of 256) slots of their own.
  void add_w_bucket(std::uint32_t lo, std::uint32_t first) noexcept {
    for (std::uint32_t v : {lo + first, lo + first + 255}) {
      const std::uint32_t b = v >> 8;
      if (b < 256 && slot_[b] == unused) set(b, used_++);
    }
  }
  SlotOfBucket counter() const noexcept { return {base_}; }
  // Pixels of value v counted in pass 2.
  std::uint32_t count(std::uint32_t v) const noexcept {
    return counts_[256 * std::size_t{slot_[v >> 8]} + (v & 0xffu)];
  }

 private:
  static constexpr std::uint8_t unused = 4;
  std::uintptr_t address(std::uint8_t slot) const noexcept {
    return reinterpret_cast<std::uintptr_t>(counts_ + 256 * std::size_t{slot});
  }
  // Bucket b's histogram in slot `slot`, zeroed: base + 4 v is then the counter of v's low byte.
  void set(std::size_t bucket, std::uint8_t slot) noexcept {
    slot_[bucket] = slot;
    std::fill(counts_ + 256 * std::size_t{slot}, counts_ + 256 * std::size_t{slot} + 256, 0u);
    base_[bucket] = address(slot) - bucket * 256 * sizeof(std::uint32_t);
  }
  std::uint32_t* counts_;
  std::uintptr_t base_[256];
  std::uint8_t slot_[256];
  std::uint8_t used_{0};
};

// The values of w-bucket `bucket` (lo + 256 bucket + j, j < 256, up to hi)
// of ranks `within` and within + 1 among them; the second is hi + 1 when
// the bucket has no more.
inline OrderPair<std::uint32_t> order_pair_in_w_bucket(const BucketSlots& slots, std::uint32_t lo, std::uint32_t hi,
                                                       std::size_t bucket, std::size_t within) noexcept {
  const std::uint32_t first = lo + 256 * static_cast<std::uint32_t>(bucket);
  const std::uint32_t last = first + 255 < hi ? first + 255 : hi;
  std::size_t seen = 0;
  std::uint32_t v = first;
  for (;; ++v) {  // the bucket holds more than `within` values: the scan stops by `last`
    seen += slots.count(v);
    if (seen > within || v == last) break;
  }
  if (seen > within + 1) return {v, v};
  std::uint32_t next = v + 1;
  while (next <= last && slots.count(next) == 0) ++next;
  return {v, next <= last ? next : hi + 1};
}

// The k-th and (k+1)-th valid values of a uint16 box by the two-pass radix
// select above: exact, with radix_counters counters and no copy of the box.
template <class S, class RankOf>
Selection<std::uint16_t, S> radix_select(const ImageView<std::uint16_t>& image, const PixelRange& r,
                                         const ValidRange<std::uint16_t>& valid, RankOf&& rank_of,
                                         std::uint32_t* counts) noexcept {
  Selection<std::uint16_t, S> s;
  if (valid.hi < valid.lo) return s;
  const std::uint32_t lo = valid.lo, hi = valid.hi;
  std::uint32_t* high = counts;
  std::fill(high, high + 512, 0u);
  if (hi == 0xffffu) {
    count_pixels(image, r, OffsetBucket{high, lo}, One{});
  } else {
    count_pixels(image, r, OffsetBucket{high, lo}, InRange{lo, hi - lo});
  }
  std::size_t top = 0;  // the highest non-empty w-bucket
  for (std::size_t b = 0; b < 256; ++b) s.n += high[b], top = high[b] ? b : top;
  if (s.n == 0) return s;
  s.rank = rank_of(s.n);
  const std::size_t k = s.rank.k;
  std::size_t bucket = 0, before = 0;
  while (before + high[bucket] <= k) before += high[bucket++];
  std::size_t next_bucket = bucket + 1;
  while (next_bucket < 256 && high[next_bucket] == 0) ++next_bucket;
  // Without an upper limit every pixel is below lo or in a counted w-bucket: none above top's values.
  const std::uint32_t top_value =
      hi == 0xffffu ? std::min(hi, lo + 256 * static_cast<std::uint32_t>(top) + 255) : 0xffffu;
  BucketSlots slots(counts, top_value >> 8);  // pass 1's counts are read no more
  slots.add_w_bucket(lo, 256 * static_cast<std::uint32_t>(bucket));
  if (next_bucket < 256) slots.add_w_bucket(lo, 256 * static_cast<std::uint32_t>(next_bucket));
  count_pixels(image, r, slots.counter(), One{});
  const OrderPair<std::uint32_t> in_bucket = order_pair_in_w_bucket(slots, lo, hi, bucket, k - before);
  const auto kth = static_cast<std::uint16_t>(in_bucket.kth);
  s.pair = {kth, kth};
  if (k + 1 >= s.n) return s;
  if (in_bucket.next <= hi) {
    s.pair.next = static_cast<std::uint16_t>(in_bucket.next);
    return s;
  }
  s.pair.next = static_cast<std::uint16_t>(order_pair_in_w_bucket(slots, lo, hi, next_bucket, 0).kth);
  return s;
}

// The order pair of any depth map type, by its selection algorithm; p is the
// quantile in [0, 1] the float sampler brackets.
template <class T, class S, class RankOf>
Selection<T, S> select_order_pair(const ImageView<T>& image, const PixelRange& r, const ValidRange<T>& valid, S p,
                                  RankOf&& rank_of, T* values, std::uint32_t* counts) noexcept {
  if constexpr (std::is_same<T, std::uint16_t>::value) {
    return radix_select<S>(image, r, valid, rank_of, counts);
  } else if constexpr (std::is_same<T, std::uint8_t>::value) {
    return histogram_select<S>(image, r, valid, rank_of, counts);
  } else {
    return float_order_pair(image, r, valid, p, rank_of, values);
  }
}

}  // namespace detail
}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
