// box_depth's pixel work, built once per x86 instruction set (portable, AVX2,
// AVX-512) and chosen at run time by CPUID, so that the wheel stays portable.
//
// Each build compiles the rangefuse headers with its own
// RANGEFUSE_ISA_NAMESPACE (config.hpp), so no inline function compiled for
// AVX-512 can be picked by the linker for portable code. The builds meet only
// here, through plain types: the job below, its options field by field, and a
// status code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace rangefuse::engine {

enum class Pixel : std::uint8_t { u8, u16, f32, f64 };

// BasicBoxDepthOptions<double>'s fields, as plain data (each build converts
// it to its own options type; box_depth_batch.cpp checks that none is missed).
struct JobOptions {
  std::uint8_t stat;
  double q, bin_width, shrink, inner_weight, outer_weight, valid_min, valid_max, scale, boxes_width, boxes_height, roi;
};

struct BoxDepthJob {
  Pixel pixel;
  const void* data;  // the map: element (r, c) at data[r * row_stride + c * col_stride]
  std::ptrdiff_t rows, cols, row_stride, col_stride;
  const void* boxes;  // count boxes of four doubles each: x1, y1, x2, y2 (a Box<double> array)
  std::size_t count;
  JobOptions options;
  void* scratch_values;  // BoxDepthScratch: elements of the map's type
  std::size_t value_capacity;
  std::uint32_t* scratch_counts;
  std::size_t count_capacity;
  double* out_values;
  std::int64_t* out_counts;
};

// Runs box_depth on the job; returns the rangefuse::Status as an integer.
using BoxDepthKernel = int (*)(const BoxDepthJob&) noexcept;

// The kernel in use (the widest this CPU runs, unless set_isa chose another).
BoxDepthKernel box_depth_kernel() noexcept;

// The instruction sets built into this module that this CPU runs, narrowest first.
std::vector<std::string> available_isas();
std::string current_isa();
// Selects a kernel by name; throws std::invalid_argument when it is unknown or
// this CPU lacks it.
void set_isa(const std::string& name);

}  // namespace rangefuse::engine
