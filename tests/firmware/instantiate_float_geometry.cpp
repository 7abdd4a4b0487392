// The geometry core in float (cameras with lens distortion, mounts, ranging,
// polar, scans, the Kalman tracker and its assignment): on a Cortex-M4F it must run on the single-precision FPU with
// no soft-double helper. check_firmware.cmake (FORBID_DOUBLE) audits the object.
#include "rangefuse/camera.hpp"
#include "rangefuse/detail/assignment.hpp"
#include "rangefuse/distortion.hpp"
#include "rangefuse/frames.hpp"
#include "rangefuse/polar.hpp"
#include "rangefuse/ranging.hpp"
#include "rangefuse/scan.hpp"
#include "rangefuse/tracker.hpp"

namespace rangefuse {

template struct Distortion<float>;
template struct Mount<float>;
template struct FovCamera<float>;
template struct PinholeCamera<float>;
template struct InversePixelProjection<float>;
template struct LaserScan<float>;
template Point3<float> optical_to_body<float>(const Point3<float>&) noexcept;
template Point3<float> body_to_optical<float>(const Point3<float>&) noexcept;
template Point3<float> pixel_to_base<PinholeCamera<float>, float>(const PinholeCamera<float>&, float, float,
                                                                  float) noexcept;
template Point3<float> box_to_base<PinholeCamera<float>, float>(const PinholeCamera<float>&, const Box<float>&,
                                                                float) noexcept;
template Point3<float> ground_point<PinholeCamera<float>, float>(const PinholeCamera<float>&, float, float,
                                                                 float) noexcept;
template Point3<float> ground_point<FovCamera<float>, float>(const FovCamera<float>&, float, float, float) noexcept;
template float distance_from_size<float>(float, float, float) noexcept;
template float depth_from_disparity<float>(float, float, float) noexcept;
template Point2<float> bev_from_camera<float>(float, float) noexcept;
template class KalmanTracker<16, 16, float>;
template Status detail::linear_sum_assignment<float>(const float*, std::size_t, std::size_t, std::ptrdiff_t,
                                                     std::ptrdiff_t, bool, detail::AssignmentWorkspace<float>,
                                                     std::ptrdiff_t*) noexcept;

}  // namespace rangefuse
