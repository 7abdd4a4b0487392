// libFuzzer harness for fusion.hpp: one to eight random estimates per
// detection, on the ray (z-depth, sigma_Z, sigma_b) and in the plane (a point
// with a covariance of condition numbers up to 1e27, some sharing the box's
// bearing), NaN and zero sigmas included, some with a shared part (bias) of
// their covariance. Checks, beyond ASan and UBSan: the fused covariance is
// finite and positive definite whenever an estimate contributed, NaN
// otherwise, and its shared part finite with a non-negative diagonal; the
// sources are a subset of the usable estimates; a lone usable estimate is
// returned exactly, its shared part too.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "rangefuse/fusion.hpp"

using rangefuse::BoxRay;
using rangefuse::Estimate;
using rangefuse::Fused;
using rangefuse::FusionGate;
using rangefuse::fuzz::Reader;
using rangefuse::fuzz::require;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  const auto camera = rangefuse::PinholeCamera<double>::from_fov(640.0, 480.0, 1.2);
  const auto gate = FusionGate<double>::create(in.in(0.5, 0.999999));
  const rangefuse::Box<double> box{in.in(0, 600), in.in(0, 200), in.in(0, 40), in.in(10, 280)};
  const rangefuse::Box<double> b{box.x1, box.y1, box.x1 + box.x2 + 1, box.y1 + box.y2};
  const BoxRay<double> ray = rangefuse::box_ray(camera.value, b);
  auto point_on_ray = [&](double z) { return rangefuse::ray_point(camera.value.mount, ray, z); };
  const std::size_t n = 1 + in.take<std::uint8_t>() % rangefuse::max_fusion_sources;
  Estimate<double> e[rangefuse::max_fusion_sources];
  std::uint32_t usable = 0;
  for (std::size_t k = 0; k < n; ++k) {
    Estimate<double>& x = e[k];
    const std::uint8_t kind = in.take<std::uint8_t>();
    x.on_ray = kind % 2 == 0;
    x.depth = kind < 6 ? std::nan("") : in.magnitude(-1, 2);
    if (x.on_ray) {
      x.depth_sigma = kind < 12 ? 0.0 : in.magnitude(-9, 6);
      x.bearing_sigma = in.magnitude(-14, 0);
      x.xy = point_on_ray(x.depth);
      x.cov = rangefuse::ray_cov(ray, x.depth, x.depth_sigma, x.bearing_sigma);
    } else {
      const double angle = in.in(-3.2, 3.2), c = std::cos(angle), s = std::sin(angle);
      const double big = in.magnitude(-6, 14), small = big * in.magnitude(-27, 0);
      x.xy = point_on_ray(x.depth);
      x.xy = {x.xy.x + in.in(-2, 2), x.xy.y + in.in(-2, 2)};
      x.cov = {big * c * c + small * s * s, (big - small) * c * s, big * s * s + small * c * c};
      x.shares_bearing = kind % 4 == 1;
    }
    if (kind % 3 == 0) {
      const double share = in.in(0, 1);
      x.bias = {share * x.cov.xx, share * x.cov.xy, share * x.cov.yy};
    }
    usable |= std::uint32_t{x.usable()} << k;
  }
  const Fused<double> f = rangefuse::fuse(e, n, gate.value, ray, point_on_ray);
  require((f.sources & ~usable) == 0);
  if (f.sources == 0) {
    require(usable == 0 && std::isnan(f.depth) && std::isnan(f.cov.xx));
    return 0;
  }
  require(f.cov.finite() && f.cov.positive_definite());
  require(f.bias.finite() && f.bias.xx >= -1e-9 * f.cov.xx && f.bias.yy >= -1e-9 * f.cov.yy);
  if (rangefuse::detail::bit_count(usable) == 1) {
    std::size_t k = 0;
    while (!(usable >> k & 1u)) ++k;
    require(f.depth == e[k].depth && f.xy.x == e[k].xy.x && f.xy.y == e[k].xy.y);
    require(f.cov.xx == e[k].cov.xx && f.cov.xy == e[k].cov.xy && f.cov.yy == e[k].cov.yy);
    require(f.bias.xx == e[k].bias.xx && f.bias.yy == e[k].bias.yy);
  }
  return 0;
}
