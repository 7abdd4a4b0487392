// libFuzzer harness for frame.hpp and the rangers (rangers.hpp): a random
// mounted camera, up to 8 boxes (inverted, NaN, huge and tiny ones included),
// the size prior, the depth map (from a random statistic, MAD and pixel
// count) and the laser sector (a random scan) with random noise parameters
// down to 1e-300, their fusion, the rows, the world frame of a random pose
// (its covariance up to 1e308) and a tracker fed with the rows. Checks, beyond
// ASan and UBSan, the invariants an outside probe held the library to:
// - every valid row has a finite range and position and a symmetric positive
//   definite covariance, and every invalid row is NaN, in the base frame and
//   again in the world frame;
// - a tracker restored from its own state (records, clock, noise adaptation)
//   continues exactly as the original: the same ids and the same estimates
//   to the bit.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_input.hpp"
#include "rangefuse/frame.hpp"

using rangefuse::Box;
using rangefuse::BoxRay;
using rangefuse::Estimate;
using rangefuse::ObservationRow;
using rangefuse::fuzz::Reader;
using rangefuse::fuzz::require;

namespace {

constexpr std::size_t max_boxes = 8;
using Tracker = rangefuse::KalmanTracker<max_boxes, max_boxes, double>;

// A row is valid with finite values and an SPD covariance, or wholly NaN.
void require_row(const ObservationRow<double>& r) {
  if (r.valid) {
    const double cov[4] = {r.cov.xx, r.cov.xy, r.cov.xy, r.cov.yy};
    require(std::isfinite(r.range) && std::isfinite(r.x) && std::isfinite(r.y));
    require(rangefuse::symmetric_positive_definite(cov));
  } else {
    require(std::isnan(r.range) && std::isnan(r.x) && std::isnan(r.y));
    require(std::isnan(r.cov.xx) && std::isnan(r.cov.xy) && std::isnan(r.cov.yy));
  }
}

Box<double> random_box(Reader& in) {
  const std::uint8_t kind = in.take<std::uint8_t>();
  if (kind < 8) return {in.any(1e6), in.any(1e6), in.any(1e6), in.any(1e6)};  // NaN, inf, inverted
  const double scale = kind < 24 ? in.magnitude(-300, 300) : 1.0;
  const double x = in.in(-50, 700), y = in.in(-50, 500), w = in.in(0, 200), h = in.in(0, 400);
  return {x * scale, y * scale, (x + w) * scale, (y + h) * scale};
}

rangefuse::PinholeCamera<double> random_camera(Reader& in) {
  auto camera = rangefuse::PinholeCamera<double>::from_fov(640.0, 480.0, in.in(0.05, 3.0)).value;
  const auto mount = rangefuse::Mount<double>::create(in.in(-1, 1), in.in(-1, 1), in.in(0.1, 10), in.in(-0.2, 0.2),
                                                      in.in(-0.6, 1.2), in.in(-3.2, 3.2));
  if (mount.status == rangefuse::Status::ok) camera.mount = mount.value;
  return camera;
}

// Rows in the world frame of a random pose, checked again.
void to_world(Reader& in, ObservationRow<double>* rows, std::size_t n) {
  double cov[9]{};
  const double variance = in.magnitude(-300, 308);
  for (int k = 0; k < 3; ++k) cov[4 * k] = variance;
  const auto pose = rangefuse::Pose2D<double>::create(in.any(1e200), in.any(1e200), in.in(-7, 7), cov);
  if (pose.status != rangefuse::Status::ok) return;
  for (std::size_t i = 0; i < n; ++i) {
    rangefuse::row_to_world(pose.value, &rows[i]);
    require_row(rows[i]);
  }
}

// Both trackers take the same observations at t; their ids and estimates must agree to the bit.
void require_same_update(Tracker& a, Tracker& b, const rangefuse::PositionObservation<double>* z, std::size_t n,
                         double t) {
  std::int64_t ids_a[max_boxes], ids_b[max_boxes];
  const rangefuse::Status sa = a.update(z, n, t, ids_a), sb = b.update(z, n, t, ids_b);
  require(sa == sb);
  if (sa != rangefuse::Status::ok) return;
  for (std::size_t i = 0; i < n; ++i) require(ids_a[i] == ids_b[i]);
  rangefuse::TrackView<double> va[max_boxes], vb[max_boxes];
  std::size_t ka = 0, kb = 0;
  a.for_each([&](const rangefuse::TrackView<double>& v) { va[ka++] = v; });
  b.for_each([&](const rangefuse::TrackView<double>& v) { vb[kb++] = v; });
  require(ka == kb);
  for (std::size_t k = 0; k < ka; ++k) {
    require(va[k].id == vb[k].id && va[k].state == vb[k].state);
    require(std::memcmp(va[k].p, vb[k].p, sizeof va[k].p) == 0);
    const double xa[4] = {va[k].x, va[k].y, va[k].vx, va[k].vy}, xb[4] = {vb[k].x, vb[k].y, vb[k].vx, vb[k].vy};
    require(std::memcmp(xa, xb, sizeof xa) == 0);
  }
}

// A tracker restored from `tracker`'s records, clock and noise adaptation.
Tracker restored(const Tracker& tracker, const rangefuse::TrackerOptions<double>& options) {
  rangefuse::TrackRecord<double> records[max_boxes];
  std::size_t n = 0;
  tracker.for_each_record([&](const rangefuse::TrackRecord<double>& r) { records[n++] = r; });
  rangefuse::NoiseSource<double> noise[rangefuse::max_noise_sources];
  std::size_t sources = 0;
  tracker.for_each_noise_source([&](const rangefuse::NoiseSource<double>& s) { noise[sources++] = s; });
  Tracker twin = Tracker::create(options).value;
  require(twin.restore(records, n, tracker.clock()) == rangefuse::Status::ok);
  require(twin.restore_noise(noise, sources) == rangefuse::Status::ok);
  return twin;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  const rangefuse::PinholeCamera<double> camera = random_camera(in);
  const std::size_t n = 1 + in.take<std::uint8_t>() % max_boxes;
  Box<double> boxes[max_boxes];
  BoxRay<double> rays[max_boxes];
  for (std::size_t i = 0; i < n; ++i) boxes[i] = random_box(in);
  rangefuse::locate_boxes(camera, boxes, 0, n, rays);

  const rangefuse::SizePriorParams<double> prior{in.in(0.1, 3), in.magnitude(-300, 0), in.magnitude(-300, 2),
                                                 in.in(0, 0.1)};
  const rangefuse::DepthMapNoise<double> map{in.magnitude(-300, 0), in.in(0, 0.2), in.magnitude(-300, 2),
                                             in.in(0, 0.1)};
  double ranges[64];
  for (double& r : ranges) r = in.take<std::uint8_t>() < 16 ? std::nan("") : in.magnitude(-2, 2);
  const auto scan = rangefuse::LaserScan<double>::create(ranges, 64, -1.6, in.in(0.001, 0.06), 0.0, 80.0);
  const rangefuse::LaserSectorParams<double> sector{camera.mount, in.magnitude(-300, 1), in.in(0, 2)};

  Estimate<double> prior_estimates[max_boxes], depth[max_boxes], laser[max_boxes];
  rangefuse::size_prior_estimates(prior, camera, boxes, rays, n, prior_estimates);
  double z[max_boxes], mad[max_boxes];
  std::int64_t counts[max_boxes];
  for (std::size_t i = 0; i < n; ++i) {
    z[i] = in.take<std::uint8_t>() < 16 ? in.any(1e300) : in.magnitude(-3, 3);
    mad[i] = in.take<std::uint8_t>() < 32 ? std::nan("") : in.magnitude(-300, 2);
    counts[i] = static_cast<std::int64_t>(in.take<std::uint16_t>()) - 64;
  }
  rangefuse::depth_map_estimates(map, rangefuse::Statistic::median, camera, boxes, rays, z, mad, counts, n, depth);
  for (std::size_t i = 0; i < n; ++i) laser[i] = Estimate<double>{};
  if (scan.status == rangefuse::Status::ok)
    rangefuse::laser_sector_estimates(sector, camera, scan.value, boxes, n, laser);

  const Estimate<double>* sources[3] = {prior_estimates, depth, laser};
  const std::size_t used = 1 + in.take<std::uint8_t>() % 3;
  rangefuse::Fused<double> fused[max_boxes];
  rangefuse::fuse_boxes(camera, rangefuse::FusionGate<double>::create(in.in(0.5, 0.9999)).value, sources, used, rays, n,
                        fused);

  ObservationRow<double> rows[max_boxes];
  rangefuse::PositionObservation<double> observations[max_boxes];
  for (std::size_t k = 0; k < 3; ++k) {  // each ranger alone, then the fusion's rows
    for (std::size_t i = 0; i < n; ++i) {
      const Estimate<double>& e = sources[k][i];
      require_row(rangefuse::observation_row(e.depth, rays[i].bearing, e.xy, e.cov));
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    rows[i] = rangefuse::observation_row(fused[i].depth, rays[i].bearing, fused[i].xy, fused[i].cov);
    require_row(rows[i]);
    observations[i] = rangefuse::tracker_observation(rows[i], fused[i].bias, 0u, 0.25);
  }

  rangefuse::TrackerOptions<double> options;
  options.n_init = 1 + in.take<std::uint8_t>() % 3;
  options.manoeuvre_sigma = in.take<std::uint8_t>() % 2 ? 0.0 : 10.0;
  Tracker tracker = Tracker::create(options).value;
  std::int64_t ids[max_boxes];
  const double t0 = in.in(0, 100);
  tracker.update(observations, n, t0, ids);
  for (std::size_t i = 0; i < n; ++i) {  // the objects move a little
    observations[i].x += in.in(-0.5, 0.5), observations[i].y += in.in(-0.5, 0.5);
  }
  tracker.update(observations, n, t0 + in.in(0.01, 1), ids);
  Tracker twin = restored(tracker, options);
  for (int step = 0; step < 3; ++step) {
    for (std::size_t i = 0; i < n; ++i) observations[i].x += in.in(-0.5, 0.5);
    require_same_update(tracker, twin, observations, n, tracker.clock().time + in.in(0, 1));
  }

  to_world(in, rows, n);
  return 0;
}
