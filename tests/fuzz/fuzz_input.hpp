// Reading a libFuzzer input as typed values, and the failure hook the harnesses share.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace rangefuse::fuzz {

struct Reader {
  const std::uint8_t* data;
  std::size_t size;

  // The next sizeof(V) bytes as a V (zero-padded once the input runs out).
  template <class V>
  V take() {
    V value{};
    const std::size_t n = size < sizeof(V) ? size : sizeof(V);
    std::memcpy(&value, data, n);
    data += n, size -= n;
    return value;
  }

  // A value in [lo, hi], from one byte.
  double in(double lo, double hi) { return lo + (hi - lo) * take<std::uint8_t>() / 255.0; }

  // 10^e for e in [lo, hi], from one byte: magnitudes across the whole range the harness allows.
  double magnitude(double lo, double hi) { return std::pow(10.0, in(lo, hi)); }

  // A raw double from the input, or a bounded one (a byte picks which): NaN and inf included.
  double any(double bound) {
    const std::uint8_t kind = take<std::uint8_t>();
    const double raw = take<double>();
    if (kind < 32) return raw;
    if (!std::isfinite(raw)) return 0.0;
    return std::fmod(raw, bound);
  }
};

inline void require(bool condition) {
  if (!condition) __builtin_trap();
}

}  // namespace rangefuse::fuzz
