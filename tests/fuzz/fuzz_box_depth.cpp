// libFuzzer harness for box_depth: random maps of every dtype and layout,
// random boxes and options (NaN and inf included, roi and boxes_size too).
// Checks, beyond ASan and UBSan: counts never exceed the box's pixels, a NaN
// value means count 0 (or an empty trimmed set), order statistics lie between
// the valid min and max, the median, percentile and MAD equal a sort of the
// valid pixels, and the batch path (split_by_weight into 1-9 worker ranges,
// each with scratch sized for its own boxes, as the Python binding runs it)
// equals one call.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include "fuzz_input.hpp"
#include "rangefuse/box_depth.hpp"
#include "rangefuse/detail/partition.hpp"

using rangefuse::fuzz::Reader;
using rangefuse::fuzz::require;

namespace {

// The median of sorted values by numpy's rule (the mean of the middle pair).
double sorted_median(const std::vector<double>& v) {
  const std::size_t n = v.size();
  const double sum = v[(n - 1) / 2] + v[n / 2];
  return n % 2 ? v[n / 2] : (std::isfinite(sum) ? sum / 2 : v[(n - 1) / 2] / 2 + v[n / 2] / 2);
}

// The valid pixels of the box in double, sorted.
template <class T>
std::vector<double> sorted_valid(const rangefuse::ImageView<T>& image, const rangefuse::PixelRange& r,
                                 const rangefuse::detail::ValidRange<T>& valid) {
  std::vector<double> v;
  for (std::ptrdiff_t row = r.row_begin; row < r.row_end; ++row) {
    for (std::ptrdiff_t col = r.col_begin; col < r.col_end; ++col) {
      if (valid.contains(image(row, col))) v.push_back(static_cast<double>(image(row, col)));
    }
  }
  std::sort(v.begin(), v.end());
  return v;
}

// Median and percentile against brute force: sort the valid pixels, then
// numpy's rules (the mean of the middle pair; 'linear' interpolation), exactly.
template <class T>
void check_order_statistic(const rangefuse::ImageView<T>& image, const rangefuse::PixelRange& r,
                           const rangefuse::detail::ValidRange<T>& valid, const rangefuse::BoxDepthOptions& o,
                           const rangefuse::DepthValue& out) {
  const bool median = o.stat == rangefuse::Statistic::median;
  if (!median && o.stat != rangefuse::Statistic::percentile) return;
  std::vector<double> v = sorted_valid(image, r, valid);
  require(v.size() == out.count);
  const std::size_t n = v.size();
  double want = 0;
  if (median) {
    want = sorted_median(v);
  } else {
    const double index = static_cast<double>(n - 1) * (o.q / 100.0), k = std::floor(index), t = index - k;
    const double a = v[static_cast<std::size_t>(k)], b = t > 0 ? v[static_cast<std::size_t>(k) + 1] : a;
    want = t == 0 ? a : (t >= 0.5 ? b - (b - a) * (1 - t) : a + (b - a) * t);
  }
  require(out.value == want * o.scale);
}

// The MAD against brute force: the median of the sorted deviations from the
// median of the sorted valid pixels, exactly.
template <class T>
void check_mad(const rangefuse::ImageView<T>& image, const rangefuse::PixelRange& r,
               const rangefuse::detail::ValidRange<T>& valid, const rangefuse::BoxDepthOptions& o,
               const rangefuse::DepthValue& out) {
  if (o.stat != rangefuse::Statistic::mad) return;
  std::vector<double> v = sorted_valid(image, r, valid);
  require(v.size() == out.count);
  const double centre = sorted_median(v);
  for (double& x : v) x = std::fabs(x - centre);
  std::sort(v.begin(), v.end());
  require(out.value == sorted_median(v) * o.scale);
}

template <class T>
void check_bounds(const rangefuse::ImageView<T>& image, const rangefuse::Box<double>& box,
                  const rangefuse::BoxDepthOptions& o, const rangefuse::DepthValue& out) {
  const rangefuse::PixelRange r =
      rangefuse::pixel_range(rangefuse::detail::box_on_map(image, box, o), image.cols, image.rows);
  if (o.stat != rangefuse::Statistic::center) require(static_cast<std::ptrdiff_t>(out.count) <= r.count());
  const auto valid = rangefuse::detail::valid_range<T>(o);
  double lo = INFINITY, hi = -INFINITY;
  for (std::ptrdiff_t row = r.row_begin; row < r.row_end; ++row) {
    for (std::ptrdiff_t col = r.col_begin; col < r.col_end; ++col) {
      const T v = image(row, col);
      if (valid.contains(v)) lo = std::fmin(lo, static_cast<double>(v)), hi = std::fmax(hi, static_cast<double>(v));
    }
  }
  require(!std::isinf(out.value));
  if (std::isnan(out.value)) {
    // NaN with a count: an empty trimmed set or zero weights, or a result past
    // the largest double (times scale, or a bin index of hi / bin_width).
    const bool empty_ok = o.stat == rangefuse::Statistic::trimmed_mean || o.stat == rangefuse::Statistic::weighted;
    const bool binned = o.stat == rangefuse::Statistic::mode && !std::isnan(o.bin_width);
    const bool overflow =
        !std::isfinite((hi + (binned ? o.bin_width : 0.0)) * o.scale) || (binned && !std::isfinite(hi / o.bin_width));
    require(out.count == 0 || empty_ok || overflow);
    return;
  }
  require(out.count > 0);
  check_order_statistic(image, r, valid, o, out);
  check_mad(image, r, valid, o, out);
  const bool ordered = o.stat == rangefuse::Statistic::median || o.stat == rangefuse::Statistic::percentile ||
                       o.stat == rangefuse::Statistic::min || o.stat == rangefuse::Statistic::mean;
  if (!ordered) return;
  const double value = out.value / o.scale, slack = 1e-6 * std::fmax(1.0, std::fabs(hi));
  require(value >= lo - slack && value <= hi + slack);
}

bool same(const rangefuse::DepthValue& a, const rangefuse::DepthValue& b) {
  const bool values = std::isnan(a.value) ? std::isnan(b.value) : a.value == b.value;
  return values && a.count == b.count;
}

// The batch as the binding's workers run it: one range per worker from
// split_by_weight over the boxes' pixel counts.
template <class T>
void check_batch(const rangefuse::ImageView<T>& image, const std::vector<rangefuse::Box<double>>& boxes,
                 const rangefuse::BoxDepthOptions& o, std::size_t parts,
                 const std::vector<rangefuse::DepthValue>& whole) {
  std::vector<std::size_t> pixels(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) pixels[i] = rangefuse::max_box_pixels(image, &boxes[i], 1, o);
  std::vector<std::size_t> bounds(parts + 1);
  const std::size_t ranges = rangefuse::detail::split_by_weight(pixels.data(), pixels.size(), parts, bounds.data());
  require(ranges == (parts < boxes.size() ? parts : boxes.size()));
  require(bounds[0] == 0 && bounds[ranges] == boxes.size());
  std::vector<rangefuse::DepthValue> out(boxes.size());
  for (std::size_t w = 0; w < ranges; ++w) {
    const std::size_t begin = bounds[w], end = bounds[w + 1];
    require(begin < end);
    std::size_t most = 0;
    for (std::size_t i = begin; i < end; ++i) most = pixels[i] > most ? pixels[i] : most;
    const auto need = rangefuse::box_depth_scratch_size<T>(most, o);
    std::vector<T> values(need.values);
    std::vector<std::uint32_t> counts(need.counts);
    const rangefuse::BoxDepthScratch<T> scratch{values.data(), values.size(), counts.data(), counts.size()};
    require(rangefuse::box_depth(image, boxes.data() + begin, end - begin, o, scratch, out.data() + begin) ==
            rangefuse::Status::ok);
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) require(same(out[i], whole[i]));
}

// Depth-like noise: a base level plus xorshift noise over `spread` + 1 units,
// with holes (0) and, for floats, NaN.
template <class T>
void fill_noisy(std::vector<T>& storage, std::uint32_t state, std::uint8_t spread) {
  const double width = 1.0 + spread;
  for (T& v : storage) {
    state ^= state << 13, state ^= state >> 17, state ^= state << 5;
    const double u = static_cast<double>(state) / 4294967296.0;
    if (u < 0.04) {
      v = T(0);
    } else if (u < 0.05 && std::is_floating_point<T>::value) {
      v = static_cast<T>(NAN);
    } else {
      const double level =
          std::min(20.0 + width * (u - 0.05) / 0.95, static_cast<double>(std::numeric_limits<T>::max()));
      // Integer levels for integer maps, and for float maps of small spread: few
      // distinct values, as in flat regions, where a bracket cannot narrow.
      v = static_cast<T>(std::is_floating_point<T>::value && spread >= 16 ? level : std::floor(level));
    }
  }
}

template <class T>
void run_on(Reader& in, const std::vector<T>& storage, int rows, int cols, int col_step, bool flip);

template <class T>
void run(Reader& in) {
  const int rows = 1 + in.take<std::uint8_t>() % 150, cols = 1 + in.take<std::uint8_t>() % 150;
  const int col_step = 1 + in.take<std::uint8_t>() % 3;
  const bool flip = in.take<std::uint8_t>() & 1;
  // Pixels from the input, or (for large noisy maps, where the sampled
  // selection and its refinement run) from a generator seeded by it.
  const std::uint8_t source = in.take<std::uint8_t>();
  // Noisy maps hold 4.5e4 to 2e5 pixels: past the sampled selection's threshold
  // and, for boxes over most of the map, its refinement's.
  const bool noisy = source & 1;
  const int big_rows = noisy ? 150 + 2 * rows : rows, big_cols = noisy ? 150 + 2 * cols : cols;
  std::vector<T> storage(static_cast<std::size_t>(big_rows * big_cols * col_step));
  if (noisy) {
    fill_noisy(storage, in.take<std::uint32_t>() | 1u, in.take<std::uint8_t>());
  } else {
    for (T& v : storage) v = in.take<T>();
  }
  return run_on(in, storage, big_rows, big_cols, col_step, flip);
}

template <class T>
void run_on(Reader& in, const std::vector<T>& storage, int rows, int cols, int col_step, bool flip) {
  const std::ptrdiff_t row_stride = flip ? -cols * col_step : cols * col_step;
  const T* origin = flip ? storage.data() + (rows - 1) * cols * col_step : storage.data();
  const auto image = rangefuse::ImageView<T>::create(origin, rows, cols, row_stride, col_step);
  require(image.ok());
  rangefuse::BoxDepthOptions o;
  o.stat = static_cast<rangefuse::Statistic>(in.take<std::uint8_t>() % rangefuse::statistic_count);
  o.q = in.take<double>(), o.bin_width = in.take<double>(), o.shrink = in.take<double>();
  o.inner_weight = in.take<double>(), o.outer_weight = in.take<double>();
  if (in.take<std::uint8_t>() & 1) o.valid_min = in.take<double>(), o.valid_max = in.take<double>();
  if (in.take<std::uint8_t>() & 1) o.boxes_width = in.take<double>(), o.boxes_height = in.take<double>();
  if (in.take<std::uint8_t>() & 1) o.roi = in.take<double>();
  if (rangefuse::check_box_depth_options<T>(o) != rangefuse::Status::ok) return;
  const std::size_t parts = 1 + in.take<std::uint8_t>() % 9;
  std::vector<rangefuse::Box<double>> boxes(in.take<std::uint8_t>() % 16);
  for (auto& b : boxes) b = {in.take<double>(), in.take<double>(), in.take<double>(), in.take<double>()};
  const auto need =
      rangefuse::box_depth_scratch_size<T>(rangefuse::max_box_pixels(image.value, boxes.data(), boxes.size(), o), o);
  std::vector<T> values(need.values);
  std::vector<std::uint32_t> counts(need.counts);
  std::vector<rangefuse::DepthValue> out(boxes.size());
  const rangefuse::BoxDepthScratch<T> scratch{values.data(), values.size(), counts.data(), counts.size()};
  require(rangefuse::box_depth(image.value, boxes.data(), boxes.size(), o, scratch, out.data()) ==
          rangefuse::Status::ok);
  for (std::size_t i = 0; i < boxes.size(); ++i) check_bounds(image.value, boxes[i], o, out[i]);
  check_batch(image.value, boxes, o, parts, out);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  switch (in.take<std::uint8_t>() % 4) {
    case 0:
      run<std::uint8_t>(in);
      break;
    case 1:
      run<std::uint16_t>(in);
      break;
    case 2:
      run<float>(in);
      break;
    default:
      run<double>(in);
      break;
  }
  return 0;
}
