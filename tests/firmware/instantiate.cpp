// Instantiates every template of the dependency-free core with float, the
// scalar of a Cortex-M4F, so that the cross-compile sees all of their code.
// Also built on the host with -Wall -Wextra -Wpedantic -Werror -fno-exceptions -fno-rtti.
#include "rangefuse/metrics.hpp"
#include "rangefuse/poly_accumulator.hpp"
#include "rangefuse/rangefuse.hpp"

namespace rangefuse {

template struct Box<float>;
template struct FovCamera<float>;
template struct PinholeCamera<float>;
template struct InversePixelProjection<float>;
template struct LaserScan<float>;

template PixelRange pixel_range<float>(const Box<float>&, std::ptrdiff_t, std::ptrdiff_t) noexcept;
template Box<float> xywh_to_xyxy<float>(float, float, float, float) noexcept;
template Box<float> cxcywh_to_xyxy<float>(float, float, float, float) noexcept;
template Status check_image_size<float>(float, float) noexcept;
template Box<float> normalized_to_pixels<float>(const Box<float>&, float, float) noexcept;
template Box<float> scale_box<float>(const Box<float>&, float, float, float, float) noexcept;
template Box<float> clip_box<float>(const Box<float>&, float, float) noexcept;
template Status check_shrink_factor<float>(float) noexcept;
template Box<float> shrink_box<float>(const Box<float>&, float) noexcept;
template float iou<float>(const Box<float>&, const Box<float>&) noexcept;
template Status check_fov<float>(float, Status) noexcept;
template float vfov_from_aspect<float>(float, float, float) noexcept;
template float focal_from_reference<float>(float, float, float) noexcept;
template float distance_from_size<float>(float, float, float) noexcept;
template Status check_stereo<float>(float, float) noexcept;
template float depth_from_disparity<float>(float, float, float, float) noexcept;
template Status check_depth_range<float>(float, float) noexcept;
template float disp_to_depth<float>(float, float, float) noexcept;
template Point2<float> polar_to_cartesian<float>(float, float) noexcept;
template Polar<float> cartesian_to_polar<float>(float, float) noexcept;
template Point2<float> bev_from_camera<float>(float, float) noexcept;

template class PolyFitAccumulator<3, float>;
template MetricValue mae<float>(const float*, const float*, std::size_t) noexcept;
template MetricValue rmse<float>(const float*, const float*, std::size_t) noexcept;
template MetricValue mre<float>(const float*, const float*, std::size_t) noexcept;
template MetricValue accuracy<float>(const float*, const float*, std::size_t) noexcept;
template MetricValue r2<float>(const float*, const float*, std::size_t) noexcept;
template Covariance covariance<float>(const float*, const float*, std::size_t) noexcept;
template Ellipse covariance_ellipse<float>(const float*, const float*, std::size_t, double) noexcept;
template Result<InversePixelProjection<float>> fit_inverse_pixel_projection<float>(const Box<float>*, const float*,
                                                                                   const float*, std::size_t, float,
                                                                                   float) noexcept;

template struct ImageView<float>;
template struct ImageView<std::uint8_t>;
template struct ImageView<std::uint16_t>;
template Status box_depth<float>(const ImageView<float>&, const Box<double>*, std::size_t, const BoxDepthOptions&,
                                 BoxDepthScratch<float>, DepthValue*) noexcept;
template Status box_depth<std::uint8_t>(const ImageView<std::uint8_t>&, const Box<double>*, std::size_t,
                                        const BoxDepthOptions&, BoxDepthScratch<std::uint8_t>, DepthValue*) noexcept;
template Status box_depth<std::uint16_t>(const ImageView<std::uint16_t>&, const Box<double>*, std::size_t,
                                         const BoxDepthOptions&, BoxDepthScratch<std::uint16_t>, DepthValue*) noexcept;

}  // namespace rangefuse

// A firmware-style frame step: fixed storage, statuses instead of exceptions.
extern "C" float rangefuse_firmware_frame(const float* ranges, unsigned count, float box_x1, float box_y1, float box_x2,
                                          float box_y2) {
  using namespace rangefuse;
  const auto camera = PinholeCamera<float>::from_fov(640.0f, 480.0f, deg_to_rad(60.0f));
  const auto scan = LaserScan<float>::hokuyo_utm30lx(ranges, count);
  if (!camera.ok() || !scan.ok()) return nan_v<float>;
  const Box<float> box{box_x1, box_y1, box_x2, box_y2};
  const float bearing = camera.value.box_bearing(box);
  // Camera bearing is positive right; scan angles are counter-clockwise.
  const SectorHit<float> hit =
      scan.value.nearest_in_sector(-camera.value.bearing(box.x2), -camera.value.bearing(box.x1));
  const Point2<float> ground = bev_from_camera(hit.range, bearing);
  return ground.x + ground.y;
}

// The median depth of one box from a 16-bit depth camera, in metres, with
// statically allocated scratch for boxes of up to 64 x 48 pixels.
extern "C" float rangefuse_firmware_box_median(const std::uint16_t* depth_mm, int rows, int cols, float x1, float y1,
                                               float x2, float y2) {
  using namespace rangefuse;
  static std::uint16_t values[64 * 48 + detail::selection_sample];
  const auto image = ImageView<std::uint16_t>::contiguous(depth_mm, rows, cols);
  if (!image.ok()) return nan_v<float>;
  BoxDepthOptions options;
  options.scale = 0.001;
  const Box<double> box{x1, y1, x2, y2};
  DepthValue out{};
  const BoxDepthScratch<std::uint16_t> scratch{values, sizeof(values) / sizeof(values[0]), nullptr, 0};
  if (box_depth(image.value, &box, 1, options, scratch, &out) != Status::ok) return nan_v<float>;
  return static_cast<float>(out.value);
}

// A track smoothed on the device: 3rd-degree fit over a 10 s window, then the
// position and velocity at the newest sample.
extern "C" float rangefuse_firmware_track(const float* t, const float* x, unsigned n, float* velocity) {
  auto fit = rangefuse::PolyFitAccumulator<3, float>::create(t[0], t[n - 1]);
  if (!fit.ok()) return rangefuse::nan_v<float>;
  for (unsigned i = 0; i < n; ++i) fit.value.add(t[i], x[i]);
  if (fit.value.solve() != rangefuse::Status::ok) return rangefuse::nan_v<float>;
  *velocity = fit.value.derivative(t[n - 1]);
  return fit.value(t[n - 1]);
}
