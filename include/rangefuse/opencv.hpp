// Optional OpenCV adapter: cv::Mat -> ImageView, cv::Rect -> Box.
// Only code that includes this header needs OpenCV (Debian libopencv-dev).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <type_traits>

#include "rangefuse/box.hpp"
#include "rangefuse/config.hpp"
#include "rangefuse/image_view.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

namespace detail {
template <class T>
constexpr int cv_depth_of() noexcept {
  if constexpr (std::is_same<T, std::uint8_t>::value) return CV_8U;
  if constexpr (std::is_same<T, std::uint16_t>::value) return CV_16U;
  if constexpr (std::is_same<T, float>::value) return CV_32F;
  if constexpr (std::is_same<T, double>::value) return CV_64F;
  return -1;
}
}  // namespace detail

// A view of a single-channel 2D Mat of element type T (CV_8U, CV_16U, CV_32F or
// CV_64F), ROIs included; invalid_image for any other Mat.
template <class T>
Result<ImageView<T>> view_of(const cv::Mat& mat) noexcept {
  if (mat.dims != 2 || mat.channels() != 1 || mat.depth() != detail::cv_depth_of<T>()) {
    return {{}, Status::invalid_image};
  }
  if (mat.step[0] % sizeof(T) != 0) return {{}, Status::invalid_image};
  const auto row_stride = static_cast<std::ptrdiff_t>(mat.step[0] / sizeof(T));
  return ImageView<T>::create(mat.ptr<T>(), mat.rows, mat.cols, row_stride, 1);
}

// cv::Rect (x, y, width, height; pixel-aligned, so exactly the pixels it covers)
// as an xyxy box.
template <class V>
Box<double> box_of(const cv::Rect_<V>& rect) noexcept {
  const auto x = static_cast<double>(rect.x), y = static_cast<double>(rect.y);
  return xywh_to_xyxy(x, y, static_cast<double>(rect.width), static_cast<double>(rect.height));
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
