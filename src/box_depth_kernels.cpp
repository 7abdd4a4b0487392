// One build of box_depth's kernels, for the instruction set named by
// RANGEFUSE_KERNEL_ISA (baseline, avx2, avx512): CMake compiles this file once
// per set, with that set's -m flags and RANGEFUSE_ISA_NAMESPACE=isa_<name>, so
// every rangefuse function in it has names of its own (config.hpp).
#include "box_depth_kernels.hpp"

#include <cstdint>
#include <cstring>

#include "rangefuse/box_depth.hpp"

#define RANGEFUSE_CONCAT_(a, b) a##b
#define RANGEFUSE_CONCAT(a, b) RANGEFUSE_CONCAT_(a, b)
#define RANGEFUSE_KERNEL_FUNCTION RANGEFUSE_CONCAT(box_depth_, RANGEFUSE_KERNEL_ISA)

namespace rangefuse::engine {
namespace {

namespace core = ::rangefuse::RANGEFUSE_ISA_NAMESPACE;

core::BoxDepthOptions options_of(const JobOptions& j) noexcept {
  core::BoxDepthOptions o;
  o.stat = static_cast<core::Statistic>(j.stat);
  o.q = j.q, o.bin_width = j.bin_width, o.shrink = j.shrink;
  o.inner_weight = j.inner_weight, o.outer_weight = j.outer_weight;
  o.valid_min = j.valid_min, o.valid_max = j.valid_max, o.scale = j.scale;
  o.boxes_width = j.boxes_width, o.boxes_height = j.boxes_height, o.roi = j.roi;
  return o;
}

template <class T>
int run(const BoxDepthJob& job) noexcept {
  const auto image =
      core::ImageView<T>::create(static_cast<const T*>(job.data), job.rows, job.cols, job.row_stride, job.col_stride);
  if (image.status != core::Status::ok) return static_cast<int>(image.status);
  const core::BoxDepthOptions o = options_of(job.options);
  const core::BoxDepthScratch<T> scratch{static_cast<T*>(job.scratch_values), job.value_capacity, job.scratch_counts,
                                         job.count_capacity};
  for (std::size_t i = 0; i < job.count; ++i) {
    double b[4];
    std::memcpy(b, static_cast<const unsigned char*>(job.boxes) + i * sizeof(b), sizeof(b));
    const core::Box<double> box{b[0], b[1], b[2], b[3]};
    core::DepthValue out{};
    const core::Status status = core::box_depth(image.value, &box, 1, o, scratch, &out);
    if (status != core::Status::ok) return static_cast<int>(status);
    job.out_values[i] = out.value;
    job.out_counts[i] = static_cast<std::int64_t>(out.count);
  }
  return static_cast<int>(core::Status::ok);
}

}  // namespace

int RANGEFUSE_KERNEL_FUNCTION(const BoxDepthJob& job) noexcept {
  switch (job.pixel) {
    case Pixel::u8:
      return run<std::uint8_t>(job);
    case Pixel::u16:
      return run<std::uint16_t>(job);
    case Pixel::f32:
      return run<float>(job);
    case Pixel::f64:
      return run<double>(job);
  }
  return static_cast<int>(core::Status::invalid_image);
}

}  // namespace rangefuse::engine
