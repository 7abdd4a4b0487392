// The geometry core in float (cameras with lens distortion, mounts, ranging,
// polar, scans, the noise models, the rangers, the frame and the fusion, the Kalman tracker and its
// assignment, box_depth with float
// boxes, options and results on uint8, uint16 and float maps, every statistic):
// on a Cortex-M4F it must run on the single-precision FPU with no soft-double
// helper. check_firmware.cmake (FORBID_DOUBLE) audits the object.
#include "rangefuse/box_depth.hpp"
#include "rangefuse/camera.hpp"
#include "rangefuse/detail/assignment.hpp"
#include "rangefuse/distortion.hpp"
#include "rangefuse/frame.hpp"
#include "rangefuse/frames.hpp"
#include "rangefuse/fusion.hpp"
#include "rangefuse/polar.hpp"
#include "rangefuse/rangers.hpp"
#include "rangefuse/ranging.hpp"
#include "rangefuse/scan.hpp"
#include "rangefuse/tracker.hpp"
#include "rangefuse/uncertainty.hpp"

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
template float depth_from_disparity<float>(float, float, float, float) noexcept;
template Point2<float> bev_from_camera<float>(float, float) noexcept;
template class KalmanTracker<16, 16, float>;
template struct FusionGate<float>;
template float chi2_cdf<float>(float, int) noexcept;
template float chi2_quantile<float>(float, int) noexcept;
template float size_prior_sigma<float>(float, float, float, float) noexcept;
template float box_edge_sigma<float>(float, float, float) noexcept;
template float depth_map_sigma<float>(float, float, float, float, float, float) noexcept;
template float box_bearing_sigma<PinholeCamera<float>, float>(const PinholeCamera<float>&, const Box<float>&, float,
                                                              float) noexcept;
template Cov2<float> polar_cov<float>(float, float, float, float) noexcept;
template Cov2<float> rotate_cov<float>(const Mount<float>&, const Cov2<float>&) noexcept;
template Cov2<float> ground_plane_cov<float>(float, float, float, float, float, float, float, float) noexcept;
template Cov2<float> calibration_ground_cov<float>(const PinholeCamera<float>&, const float*, float, float,
                                                   float) noexcept;

// One detection's fusion on a pinhole camera's box ray, as firmware calls it.
Fused<float> fuse_on_ray(const PinholeCamera<float>& camera, const Box<float>& box, const Estimate<float>* e,
                         std::size_t n, const FusionGate<float>& gate) noexcept {
  const BoxRay<float> ray = box_ray(camera, box);
  return fuse(e, n, gate, ray, [&](float z) { return ray_point(camera.mount, ray, z); });
}
template Status box_depth<float, float>(const ImageView<float>&, const Box<float>*, std::size_t,
                                        const BasicBoxDepthOptions<float>&, BoxDepthScratch<float>,
                                        BasicDepthValue<float>*) noexcept;
template Status box_depth<std::uint8_t, float>(const ImageView<std::uint8_t>&, const Box<float>*, std::size_t,
                                               const BasicBoxDepthOptions<float>&, BoxDepthScratch<std::uint8_t>,
                                               BasicDepthValue<float>*) noexcept;
template Status box_depth<std::uint16_t, float>(const ImageView<std::uint16_t>&, const Box<float>*, std::size_t,
                                                const BasicBoxDepthOptions<float>&, BoxDepthScratch<std::uint16_t>,
                                                BasicDepthValue<float>*) noexcept;
template Estimate<float> size_prior_estimate<PinholeCamera<float>, float>(const SizePriorParams<float>&,
                                                                          const PinholeCamera<float>&,
                                                                          const Box<float>&,
                                                                          const BoxRay<float>&) noexcept;
template Estimate<float> depth_map_estimate<float>(const DepthMapNoise<float>&, const Mount<float>&, const Box<float>&,
                                                   const BoxRay<float>&, float, float, float, float) noexcept;
template Estimate<float> laser_sector_estimate<PinholeCamera<float>, float>(const LaserSectorParams<float>&,
                                                                            const PinholeCamera<float>&,
                                                                            const LaserScan<float>&,
                                                                            const Box<float>&) noexcept;
template Estimate<float> laser_sector_estimate<FovCamera<float>, float>(const LaserSectorParams<float>&,
                                                                        const FovCamera<float>&,
                                                                        const LaserScan<float>&,
                                                                        const Box<float>&) noexcept;
template std::ptrdiff_t spread_step<float>(const Box<float>&, float, float, float) noexcept;
template void locate_boxes<PinholeCamera<float>, float>(const PinholeCamera<float>&, const Box<float>*, std::size_t,
                                                        std::size_t, BoxRay<float>*) noexcept;
template void depth_map_estimates<PinholeCamera<float>, float>(const DepthMapNoise<float>&, Statistic,
                                                               const PinholeCamera<float>&, const Box<float>*,
                                                               const BoxRay<float>*, const float*, const float*,
                                                               const std::int64_t*, std::size_t,
                                                               Estimate<float>*) noexcept;
template void fuse_boxes<PinholeCamera<float>, float>(const PinholeCamera<float>&, const FusionGate<float>&,
                                                      const Estimate<float>* const*, std::size_t, const BoxRay<float>*,
                                                      std::size_t, Fused<float>*) noexcept;
template void spread_steps<float>(const Box<float>*, std::size_t, float, float, float, float, std::ptrdiff_t*) noexcept;
template ObservationRow<float> observation_row<float>(float, float, const Point2<float>&, const Cov2<float>&) noexcept;
template void row_to_world<Pose2D<float>, float>(const Pose2D<float>&, ObservationRow<float>*) noexcept;
template void row_to_world<Pose3D<float>, float>(const Pose3D<float>&, ObservationRow<float>*) noexcept;
template PositionObservation<float> tracker_observation<float>(const ObservationRow<float>&, std::uint32_t,
                                                               float) noexcept;
template ObjectHeight<float> row_height<PinholeCamera<float>, float>(const PinholeCamera<float>&, const Box<float>&,
                                                                     const ObservationRow<float>&) noexcept;
template Status detail::linear_sum_assignment<float>(const float*, std::size_t, std::size_t, std::ptrdiff_t,
                                                     std::ptrdiff_t, bool, detail::AssignmentWorkspace<float>,
                                                     std::ptrdiff_t*) noexcept;

}  // namespace rangefuse
