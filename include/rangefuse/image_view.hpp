// A non-owning view of a 2D image (docs/conventions.md, "Depth inside boxes").
// Element (row r, column c) is data[r * row_stride + c * col_stride]; strides are
// in elements and may be negative or zero (numpy views of any layout).
#pragma once

#include <cstddef>

#include "rangefuse/config.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

template <class T>
struct ImageView {
  const T* data{nullptr};
  std::ptrdiff_t rows{0}, cols{0};
  std::ptrdiff_t row_stride{0}, col_stride{1};

  static Result<ImageView> create(const T* data, std::ptrdiff_t rows, std::ptrdiff_t cols, std::ptrdiff_t row_stride,
                                  std::ptrdiff_t col_stride = 1) noexcept {
    if (rows < 0 || cols < 0 || (data == nullptr && rows * cols > 0)) return {{}, Status::invalid_image};
    return {{data, rows, cols, row_stride, col_stride}, Status::ok};
  }

  // A C-contiguous rows x cols image.
  static Result<ImageView> contiguous(const T* data, std::ptrdiff_t rows, std::ptrdiff_t cols) noexcept {
    return create(data, rows, cols, cols, 1);
  }

  const T* row(std::ptrdiff_t r) const noexcept { return data + r * row_stride; }
  const T& operator()(std::ptrdiff_t r, std::ptrdiff_t c) const noexcept {
    return data[r * row_stride + c * col_stride];
  }
};

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
