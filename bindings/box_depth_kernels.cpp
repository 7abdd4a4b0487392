// One build of box_depth's kernels, for the instruction set named by
// RANGEFUSE_KERNEL_ISA (baseline, avx2, avx512: CMake compiles this file once
// per set, with that set's -m flags). The rangefuse headers are included inside
// namespace isa_<name>, after every standard and intrinsics header they use,
// so each build's inline functions have names of their own (no ODR clash
// between builds) while the standard library stays shared.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <utility>
#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "box_depth_kernels.hpp"

#define RANGEFUSE_CONCAT_(a, b) a##b
#define RANGEFUSE_CONCAT(a, b) RANGEFUSE_CONCAT_(a, b)
#define RANGEFUSE_ISA_NAMESPACE RANGEFUSE_CONCAT(isa_, RANGEFUSE_KERNEL_ISA)
#define RANGEFUSE_KERNEL_FUNCTION RANGEFUSE_CONCAT(box_depth_, RANGEFUSE_KERNEL_ISA)

namespace RANGEFUSE_ISA_NAMESPACE {
#include "rangefuse/box_depth.hpp"
}  // namespace RANGEFUSE_ISA_NAMESPACE

namespace rangefuse::bindings::kernels {
namespace {

namespace core = ::RANGEFUSE_ISA_NAMESPACE::rangefuse;

template <class T>
int run(const BoxDepthJob& job) noexcept {
  const auto image =
      core::ImageView<T>::create(static_cast<const T*>(job.data), job.rows, job.cols, job.row_stride, job.col_stride);
  if (image.status != core::Status::ok) return static_cast<int>(image.status);
  core::BoxDepthOptions o;
  static_assert(std::is_trivially_copyable<core::BoxDepthOptions>::value, "options are copied bytewise");
  if (job.options_size != sizeof(o)) return static_cast<int>(core::Status::invalid_statistic);
  std::memcpy(&o, job.options, sizeof(o));
  const core::BoxDepthScratch<T> scratch{static_cast<T*>(job.scratch_values), job.value_capacity, job.scratch_counts,
                                         job.count_capacity};
  static_assert(sizeof(core::Box<double>) == 4 * sizeof(double), "a box is x1, y1, x2, y2 and nothing else");
  const auto* boxes = static_cast<const unsigned char*>(job.boxes);
  for (std::size_t i = 0; i < job.count; ++i) {
    core::Box<double> box;
    std::memcpy(&box, boxes + i * sizeof(box), sizeof(box));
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

}  // namespace rangefuse::bindings::kernels
