// The batch scheduler of box_depth (box_depth_batch.hpp).
#include "box_depth_batch.hpp"

#include <algorithm>
#include <cstring>
#include <type_traits>
#include <vector>

#include "rangefuse/detail/partition.hpp"
#include "thread_pool.hpp"

namespace rangefuse::engine {
namespace {

template <class T>
ImageView<T> view_of(const DepthImage& d) noexcept {
  return {static_cast<const T*>(d.data), d.rows, d.cols, d.row_stride, d.col_stride};
}

// Workers pay off past about 64 kpx of boxes each (tens of microseconds of
// selection against a few of waking a pooled thread).
constexpr std::size_t pixels_per_worker = std::size_t{1} << 16;

// Scratch of at most this many elements stays with its thread between calls.
constexpr std::size_t kept_scratch_elements = std::size_t{1} << 22;

// n elements of scratch for the calling thread. A fresh buffer per call costs
// page faults and a fill on every call, and on several threads the faults
// serialise on the process's memory map; so each thread keeps its buffer
// (up to kept_scratch_elements) and grows it when a call needs more. `spare`
// holds a larger one for this call only.
template <class E>
E* thread_scratch(std::size_t n, std::vector<E>* spare) {
  thread_local std::vector<E> kept;
  if (n <= kept.size()) return kept.data();
  if (n <= kept_scratch_elements) {
    kept.resize(n);
    return kept.data();
  }
  spare->resize(n);
  return spare->data();
}

// The options as the kernel builds receive them, field by field.
JobOptions job_options(const BoxDepthOptions& o) noexcept {
  static_assert(sizeof(BoxDepthOptions) == sizeof(JobOptions), "JobOptions holds every field of BoxDepthOptions");
  return {static_cast<std::uint8_t>(o.stat),
          o.q,
          o.bin_width,
          o.shrink,
          o.inner_weight,
          o.outer_weight,
          o.valid_min,
          o.valid_max,
          o.scale,
          o.boxes_width,
          o.boxes_height,
          o.roi};
}

// One kernel job: `count` boxes of the map with options o, each box's results at values[i], counts[i].
BoxDepthJob job_of(const DepthImage& d, const Box<double>* boxes, std::size_t count, const BoxDepthOptions& o,
                   void* scratch_values, std::size_t value_capacity, std::uint32_t* scratch_counts,
                   std::size_t count_capacity, double* values, std::int64_t* counts) {
  static_assert(sizeof(Box<double>) == 4 * sizeof(double) && std::is_trivially_copyable<Box<double>>::value,
                "a box is x1, y1, x2, y2 and nothing else");
  return {d.pixel,        d.data,         d.rows,         d.cols,         d.row_stride,   d.col_stride, boxes, count,
          job_options(o), scratch_values, value_capacity, scratch_counts, count_capacity, values,       counts};
}

// The boxes split by pixel count over the pool's workers; each runs the
// kernel build chosen by CPUID (box_depth_kernels.hpp) with its own scratch.
// With a spread request, each box's MAD on the map read every steps[i]-th pixel
// follows its statistic at once, while the box is in cache.
template <class T>
Status run(const DepthImage& d, const Box<double>* boxes, std::size_t count, const BoxDepthOptions& o,
           std::size_t threads, double* values, std::int64_t* counts, const SpreadRequest* spread) {
  const ImageView<T> image = view_of<T>(d);
  for (const BoxDepthOptions* options : {&o, spread ? &spread->options : &o}) {
    const Status checked = check_box_depth_options<T>(*options);
    if (checked != Status::ok) return checked;
  }
  std::vector<std::size_t> pixels(count);
  std::size_t total = 0;
  for (std::size_t i = 0; i < count; ++i) total += pixels[i] = max_box_pixels(image, &boxes[i], 1, o);
  const std::size_t per_worker = pixels_per_worker / statistic_info[static_cast<std::size_t>(o.stat)].work_per_pixel;
  const std::size_t parts = std::max<std::size_t>(1, std::min(threads, total / per_worker));
  std::vector<std::size_t> bounds(parts + 1);
  const std::size_t ranges = detail::split_by_weight(pixels.data(), pixels.size(), parts, bounds.data());
  std::vector<Status> status(ranges, Status::ok);
  const BoxDepthKernel kernel = box_depth_kernel();
  parallel_for(ranges, threads, [&](std::size_t w) {
    const std::size_t begin = bounds[w], end = bounds[w + 1];
    const std::size_t most = *std::max_element(pixels.begin() + begin, pixels.begin() + end);
    ScratchSize need = box_depth_scratch_size<T>(most, o);
    if (spread) {  // a grid of the box holds at most its pixels
      const ScratchSize mad = box_depth_scratch_size<T>(most, spread->options);
      need = {std::max(need.values, mad.values), std::max(need.counts, mad.counts)};
    }
    std::vector<T> spare_values;
    std::vector<std::uint32_t> spare_counts;
    T* const sv = thread_scratch(need.values, &spare_values);
    std::uint32_t* const sc = thread_scratch(need.counts, &spare_counts);
    if (!spread) {
      status[w] = static_cast<Status>(kernel(
          job_of(d, boxes + begin, end - begin, o, sv, need.values, sc, need.counts, values + begin, counts + begin)));
      return;
    }
    std::int64_t ignored = 0;
    for (std::size_t i = begin; i < end && status[w] == Status::ok; ++i) {
      status[w] = static_cast<Status>(
          kernel(job_of(d, boxes + i, 1, o, sv, need.values, sc, need.counts, values + i, counts + i)));
      if (status[w] != Status::ok) break;
      status[w] = static_cast<Status>(kernel(job_of(d.every(spread->steps[i]), boxes + i, 1, spread->options, sv,
                                                    need.values, sc, need.counts, spread->mad + i, &ignored)));
    }
  });
  for (const Status st : status) {
    if (st != Status::ok) return st;
  }
  return Status::ok;
}

}  // namespace

Status check_options(const DepthImage& image, const BoxDepthOptions& o) noexcept {
  switch (image.pixel) {
    case Pixel::u8:
      return check_box_depth_options<std::uint8_t>(o);
    case Pixel::u16:
      return check_box_depth_options<std::uint16_t>(o);
    case Pixel::f32:
      return check_box_depth_options<float>(o);
    default:
      return check_box_depth_options<double>(o);
  }
}

Status box_depth_batch(const DepthImage& image, const Box<double>* boxes, std::size_t count, const BoxDepthOptions& o,
                       std::size_t threads, double* values, std::int64_t* counts, const SpreadRequest* spread) {
  switch (image.pixel) {
    case Pixel::u8:
      return run<std::uint8_t>(image, boxes, count, o, threads, values, counts, spread);
    case Pixel::u16:
      return run<std::uint16_t>(image, boxes, count, o, threads, values, counts, spread);
    case Pixel::f32:
      return run<float>(image, boxes, count, o, threads, values, counts, spread);
    default:
      return run<double>(image, boxes, count, o, threads, values, counts, spread);
  }
}

}  // namespace rangefuse::engine
