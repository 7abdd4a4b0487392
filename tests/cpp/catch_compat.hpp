// One include for Catch2 v2 (Debian 12) and v3 (Debian 13).
#pragma once

#if __has_include(<catch2/catch_test_macros.hpp>)
#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
using Catch::Approx;  // v2 has Approx at global scope
#else
#include <catch2/catch.hpp>
#endif

#include <cmath>
#include <limits>

namespace rangefuse::test {

// Relative-or-absolute closeness with a default per scalar type (DESIGN.md).
template <class T>
constexpr T default_tolerance() {
  return sizeof(T) == sizeof(float) ? T(1e-5) : T(1e-12);
}

template <class T>
bool close(T actual, T expected, T tolerance = default_tolerance<T>()) {
  if (std::isnan(expected)) return std::isnan(actual);
  return std::fabs(actual - expected) <= tolerance * std::fmax(T(1), std::fabs(expected));
}

}  // namespace rangefuse::test
