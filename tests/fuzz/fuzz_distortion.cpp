// libFuzzer harness for distortion.hpp: random models and coefficients, random
// points (NaN, inf and far outside the field included). Checks, beyond ASan and
// UBSan: undistort answers only inside the valid field, and only with a point
// that distorts back to its input (or, where a pole makes the map too steep
// for that, whose radius brackets the input's within a few ulps); for radial models that field is checked
// against a brute-force scan of the radial map and its denominator (which must
// stay positive and increasing from the centre out to the answer); a point of
// the field distorts and undistorts back to itself; distort never gives inf;
// undistort_all and undistort_all_near give each point's undistort and
// undistort_near bit for bit.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "rangefuse/distortion.hpp"

using rangefuse::Distortion;
using rangefuse::DistortionModel;
using rangefuse::Normalized;
using rangefuse::fuzz::Reader;
using rangefuse::fuzz::require;

namespace {

// Whether the radial map is increasing with a positive denominator on [0, r], by dense sampling.
bool brute_force_in_field(const Distortion<double>& d, double r) {
  constexpr int samples = 2000;
  const double* k = d.k;
  double previous = -1.0;
  for (int i = 0; i <= samples; ++i) {
    const double s = r * i / samples, u = s * s;
    const double den = 1 + u * (k[5] + u * (k[6] + u * k[7]));
    if (!(den > 0)) return false;
    const double mapped = s * (1 + u * (k[0] + u * (k[1] + u * k[4]))) / den;
    if (i > 0 && !(mapped > previous - 1e-12 * (1 + std::fabs(previous)))) return false;
    previous = mapped;
  }
  return true;
}

// Near a pole the map is too steep for distort(p) to land on q: there the
// radial map must bracket |q| within a few ulps of |p| (the root is that close).
bool radial_root_near(const Distortion<double>& d, const Normalized<double>& p, const Normalized<double>& q) {
  const double* k = d.k;
  auto map = [k](double s) {
    const double u = s * s;
    return s * (1 + u * (k[0] + u * (k[1] + u * k[4]))) / (1 + u * (k[5] + u * (k[6] + u * k[7])));
  };
  const double r = std::hypot(p.x, p.y), rd = std::hypot(q.x, q.y), ulp = 2.220446049250313e-16;
  for (int i = -16; i < 16; ++i) {  // a crossing of rd between neighbouring samples within 16 ulps of r
    if (map(r * (1 + i * ulp)) <= rd && rd <= map(r * (1 + (i + 1) * ulp))) return true;
  }
  return false;
}

bool same(const rangefuse::Undistorted<double>& a, const rangefuse::Undistorted<double>& b) {
  const auto equal = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  return a.converged == b.converged && equal(a.point.x, b.point.x) && equal(a.point.y, b.point.y);
}

// The batch forms against one point at a time; each point starts its warm
// Newton's method from the previous point's preimage.
void check_batches(const Distortion<double>& d, const Normalized<double>* q, std::size_t n) {
  rangefuse::Undistorted<double> all[64], near_all[64];
  Normalized<double> near[64];
  d.undistort_all(q, all, n);
  for (std::size_t i = 0; i < n; ++i) {
    require(same(all[i], d.undistort(q[i])));
    near[i] = i > 0 ? all[i - 1].point : Normalized<double>{0.0, 0.0};
  }
  d.undistort_all_near(q, near, near_all, n);
  for (std::size_t i = 0; i < n; ++i) require(same(near_all[i], d.undistort_near(q[i], near[i])));
}

bool close(const Normalized<double>& a, const Normalized<double>& b, double tolerance) {
  return std::fabs(a.x - b.x) + std::fabs(a.y - b.y) <= tolerance * (1 + std::fabs(b.x) + std::fabs(b.y));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  const int which = in.take<std::uint8_t>() % 3;
  const DistortionModel model = which == 0   ? DistortionModel::plumb_bob
                                : which == 1 ? DistortionModel::rational_polynomial
                                             : DistortionModel::equidistant;
  const std::size_t count = model == DistortionModel::rational_polynomial ? 8 : (which == 0 ? 5 : 4);
  double k[8];
  for (std::size_t i = 0; i < count; ++i) k[i] = in.take<std::uint8_t>() < 40 ? 0.0 : in.in(-2.0, 2.0);
  const bool tangential = in.take<std::uint8_t>() < 64 && model != DistortionModel::equidistant;
  if (!tangential && model != DistortionModel::equidistant) k[2] = k[3] = 0.0;
  if (tangential) k[2] *= 0.05, k[3] *= 0.05;
  const auto made = Distortion<double>::create(model, k, count);
  if (!made.ok()) return 0;
  const Distortion<double>& d = made.value;
  const bool radial = d.active && model != DistortionModel::equidistant && k[2] == 0.0 && k[3] == 0.0;
  Normalized<double> points[64];
  std::size_t points_count = 0;
  while (in.size >= 10) {
    const Normalized<double> q{in.any(20.0), in.any(20.0)};
    if (points_count < 64) points[points_count++] = q;
    const auto u = d.undistort(q);
    if (!u.converged) {
      require(std::isnan(u.point.x) && std::isnan(u.point.y));
      continue;
    }
    require(std::isfinite(u.point.x) && std::isfinite(u.point.y));
    require(d.in_field(u.point));
    require(close(d.distort(u.point), q, 1e-9) || (radial && radial_root_near(d, u.point, q)));
    const double r = std::hypot(u.point.x, u.point.y);
    if (radial && r < 1e6) require(brute_force_in_field(d, r));
    // A point of the field comes back to itself (radial maps are one-to-one there).
    const Normalized<double> p{u.point.x * 0.5, u.point.y * 0.5};
    const Normalized<double> dp = d.distort(p);
    require(std::isfinite(dp.x) && std::isfinite(dp.y));
    if (radial || model == DistortionModel::equidistant) {
      const auto back = d.undistort(dp);
      require(back.converged && close(back.point, p, 1e-7));
    }
  }
  check_batches(d, points, points_count);
  return 0;
}
