// Points in the image (pixels) and in 3D (a sensor's or the base frame).
#pragma once

#include "rangefuse/config.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

template <class T>
struct Point2 {
  T x, y;
};

template <class T>
struct Point3 {
  T x, y, z;
};

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
