// Negative control for the emulated Cortex-M4 run: a median that disagrees with
// its expected value must make the program exit 1, and the QEMU test fail.
#include <rangefuse/box_depth.hpp>

#include <cstdint>
#include <cstdio>

int main() {
  using namespace rangefuse;
  static const std::uint16_t depth[2 * 3] = {1000, 2000, 3000, 4000, 5000, 6000};
  std::uint32_t counts[detail::radix_counters];
  const auto image = ImageView<std::uint16_t>::contiguous(depth, 2, 3);
  const Box<float> box{0.0f, 0.0f, 3.0f, 2.0f};
  BasicBoxDepthOptions<float> options;
  BasicDepthValue<float> median{};
  if (!image.ok() ||
      box_depth(image.value, &box, 1, options, {nullptr, 0, counts, detail::radix_counters}, &median) != Status::ok) {
    return 2;
  }
  std::printf("median %.1f; fitted nothing: this check expects 0 on purpose\n", static_cast<double>(median.value));
  return median.value == 0.0f ? 0 : 1;  // the true median is 3500
}
