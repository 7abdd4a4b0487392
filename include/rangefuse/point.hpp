// Points in the image (pixels) and in 3D (a sensor's or the base frame).
#pragma once

namespace rangefuse {

template <class T>
struct Point2 {
  T x, y;
};

template <class T>
struct Point3 {
  T x, y, z;
};

}  // namespace rangefuse
