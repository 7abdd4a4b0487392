// The per-frame pipeline in firmware style, against the headers alone: fixed
// arrays, statuses instead of exceptions, no heap.
//
// Each frame: detector boxes + a 16-bit depth image (millimetres) + a 2D LIDAR
// scan. For each box, three rangers with their noise models (uncertainty.hpp):
// the size prior, the median depth with an RGB-D sensor's sigma_Z = k Z^2, and
// the LIDAR's nearest return in the box's bearing span; their chi-square gated
// fusion (frame.hpp, as the Python pipeline's one-call frame runs them) gives
// the REP-103 ground position and its covariance,
// which the Kalman tracker takes as its measurement noise (tracker.hpp:
// constant velocity, chi-square gate, optimal assignment, track states), with
// the part of it that repeats every frame (the size prior's height spread) as
// the track's bias.
// The camera rides a moving base: each frame's odometry pose (Pose2D,
// uncertainty.hpp) takes the fused row and its covariance into the world
// (odom) frame (frame.hpp, row_to_world), where the tracker runs, so the robot's own motion does not
// appear as the person's. Beside it, a streaming PolyFitAccumulator of the
// lateral world position (velocity from the fitted derivative). Every fifth
// frame's observation arrives late, after the next frame's (a message held up
// on a bus): the re-filtering tracker (tracker.hpp, ReorderingTracker) takes
// it at its own time and ends exactly where a tracker fed in order does.
// Everything runs in float, with no heap.
//
// The scene is synthetic with known truth: one person walks across the view
// while the robot drives forward at 0.3 m/s and turns right at 0.1 rad/s.
// Exits non-zero if the estimates stray from the truth.
#include <rangefuse/box_depth.hpp>
#include <rangefuse/camera.hpp>
#include <rangefuse/frame.hpp>
#include <rangefuse/fusion.hpp>
#include <rangefuse/polar.hpp>
#include <rangefuse/poly_accumulator.hpp>
#include <rangefuse/rangers.hpp>
#include <rangefuse/ranging.hpp>
#include <rangefuse/scan.hpp>
#include <rangefuse/tracker.hpp>
#include <rangefuse/uncertainty.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>

namespace {

using namespace rangefuse;

constexpr int kWidth = 320, kHeight = 240, kFrames = 30;
constexpr float kFrameSeconds = 0.1f;

std::uint16_t depth_mm[kHeight * kWidth];           // the frame's depth image
float scan_ranges[LaserScan<float>::hokuyo_beams];  // the frame's LIDAR scan
// A uint16 median selects by radix over 256-bin histograms: 5 KB of counters,
// not a copy of the box (box_depth_scratch_size says so at run time below).
std::uint32_t scratch_counts[detail::radix_counters];

struct Person {
  float x, y;  // ground truth, metres, REP-103
};

Person truth_at(int frame) { return {6.0f - 0.05f * frame, 1.5f - 0.1f * frame}; }  // in the world

// The base's odometry pose at a frame: 0.3 m/s forward along the world x, turning at -0.1 rad/s.
Pose2D<float> base_at(int frame) {
  const float t = kFrameSeconds * static_cast<float>(frame);
  const float cov[9] = {1e-4f, 0.0f, 0.0f, 0.0f, 1e-4f, 0.0f, 0.0f, 0.0f, 1e-5f};
  return Pose2D<float>::create(0.3f * t, 0.0f, -0.1f * t, cov).value;
}

// A world point in the base frame: R(-yaw) (p - position).
Person in_base(const Pose2D<float>& base, const Person& p) {
  const float c = std::cos(base.yaw), s = std::sin(base.yaw), dx = p.x - base.x, dy = p.y - base.y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

// Renders the person's box, depth and scan returns; returns the box.
Box<float> render(const PinholeCamera<float>& camera, const Person& p) {
  const float right = -p.y;
  const Point2<float> top = camera.project({right - 0.25f, 1.0f - 1.7f, p.x});
  const Point2<float> bottom = camera.project({right + 0.25f, 1.0f, p.x});
  const Box<float> box{std::round(top.x), std::round(top.y), std::round(bottom.x), std::round(bottom.y)};
  const PixelRange r = pixel_range(box, kWidth, kHeight);
  for (int i = 0; i < kWidth * kHeight; ++i) depth_mm[i] = (i % 17 == 0) ? 0 : 20000;  // background and holes
  for (std::ptrdiff_t row = r.row_begin; row < r.row_end; ++row) {
    for (std::ptrdiff_t col = r.col_begin; col < r.col_end; ++col) {
      if ((row * kWidth + col) % 17 != 0) depth_mm[row * kWidth + col] = static_cast<std::uint16_t>(p.x * 1000.0f);
    }
  }
  const float range = std::hypot(p.x, p.y), angle = std::atan2(p.y, p.x);
  for (std::size_t i = 0; i < LaserScan<float>::hokuyo_beams; ++i) {
    const float a = deg_to_rad(-134.75f + 0.25f * static_cast<float>(i));
    scan_ranges[i] = std::fabs(a - angle) < 0.2f / range ? range : 25.0f;
  }
  return box;
}

}  // namespace

int main() {
  const auto camera = PinholeCamera<float>::from_fov(float(kWidth), float(kHeight), deg_to_rad(70.0f));
  auto track = PolyFitAccumulator<2, float>::create(0.0f, kFrameSeconds * (kFrames - 1));
  TrackerOptions<float> tracking;
  tracking.accel_sigma = 0.5f;
  // In order, and with every fifth frame's observation delivered after the next frame's.
  static ReorderingTracker<4, 4, 4, float> in_order, late;  // static: their kept updates are not for the stack
  const float max_delay = 0.25f;
  const auto gate = FusionGate<float>::create(0.997f);  // chi-square thresholds, computed once
  if (!camera.ok() || !track.ok() || !gate.ok()) return 1;
  if (in_order.reset(tracking, max_delay) != Status::ok || late.reset(tracking, max_delay) != Status::ok) return 1;
  PositionObservation<float> held{};
  float held_t = -1.0f;                 // < 0: nothing held
  unsigned delivered_late = 0;          // held messages delivered after a later frame's
  BasicBoxDepthOptions<float> options;  // boxes, options and results in float: no double arithmetic
  options.scale = 0.001f;               // millimetres to metres
  float worst = 0.0f;
  for (int frame = 0; frame < kFrames; ++frame) {
    const Person truth = truth_at(frame);
    const Pose2D<float> base = base_at(frame);
    const Box<float> box = render(camera.value, in_base(base, truth));
    const auto image = ImageView<std::uint16_t>::contiguous(depth_mm, kHeight, kWidth);
    const auto scan = LaserScan<float>::hokuyo_utm30lx(scan_ranges, LaserScan<float>::hokuyo_beams, 0.1f, 30.0f);
    BasicDepthValue<float> median{};
    if (!image.ok() || !scan.ok()) return 1;
    const ScratchSize need =
        box_depth_scratch_size<std::uint16_t>(max_box_pixels(image.value, &box, 1, options), options);
    if (need.values != 0 || need.counts > sizeof(scratch_counts) / sizeof(scratch_counts[0])) return 1;
    const BoxDepthScratch<std::uint16_t> s{nullptr, 0, scratch_counts, need.counts};
    if (box_depth(image.value, &box, 1, options, s, &median) != Status::ok) return 1;
    // The three rangers of frame.hpp, as the Python pipeline's frame runs them: a 1.7 m person
    // with box edges of a pixel and 2 % of the height, the median with an RGB-D sensor's
    // sigma_Z = 0.004 Z^2 (the box is one surface: a spread MAD of 0), and the LIDAR (at the
    // camera) with 3 cm range noise.
    BoxRay<float> ray;
    locate_boxes(camera.value, &box, 0, 1, &ray);
    const SizePriorParams<float> size_prior{1.7f, 0.07f, 1.0f, 0.02f};
    const DepthMapNoise<float> depth_noise{0.004f, 0.0f, 1.0f, 0.02f};
    const LaserSectorParams<float> lidar{Mount<float>{}, 0.03f, 0.3f};
    const float no_spread = 0.0f;
    const std::int64_t count = median.count;
    Estimate<float> rangers[3];
    size_prior_estimates(size_prior, camera.value, &box, &ray, 1, &rangers[0]);
    depth_map_estimates(depth_noise, options.stat, camera.value, &box, &ray, &median.value, &no_spread, &count, 1,
                        &rangers[1]);
    laser_sector_estimates(lidar, camera.value, scan.value, &box, 1, &rangers[2]);
    const Estimate<float>* sources[3] = {&rangers[0], &rangers[1], &rangers[2]};
    Fused<float> fused;
    fuse_boxes(camera.value, gate.value, sources, 3, &ray, 1, &fused);
    if (fused.sources != 7u) return 1;  // the three agree on this scene
    ObservationRow<float> row = observation_row(fused.depth, ray.bearing, fused.xy, fused.cov);
    // The size prior's height spread, through the fusion's gains, is the same in every frame: the
    // track carries it instead of averaging it away (tracker.hpp, PositionObservation's bias).
    const Cov2<float> bias = bias_to_world(base, Point2<float>{row.x, row.y}, fused.bias);
    row_to_world(base, &row);  // the fusion's covariance and the pose's
    if (!row.valid) return 1;
    track.value.add(kFrameSeconds * frame, row.y);
    const PositionObservation<float> seen = tracker_observation(row, bias, 0u, 0.25f);
    const float t = kFrameSeconds * static_cast<float>(frame);
    std::int64_t id = -1;
    if (in_order.update(&seen, 1, t, &id) != Status::ok || id != 0) return 1;
    if (frame % 5 == 4) {
      held = seen, held_t = t;  // this frame's message is held up until after the next frame's
    } else {
      if (late.update(&seen, 1, t, &id) != Status::ok || id != 0) return 1;
      if (held_t >= 0.0f && (late.update(&held, 1, held_t, &id) != Status::ok || id != 0)) return 1;
      delivered_late += held_t >= 0.0f;
      held_t = -1.0f;
    }
    worst = std::fmax(worst, std::hypot(row.x - truth.x, row.y - truth.y));
  }
  if (track.value.solve() != Status::ok) return 1;
  const float t_end = kFrameSeconds * (kFrames - 1);
  const float lateral_speed = track.value.derivative(t_end);  // truth: -0.1 m per frame = -1 m/s
  std::int64_t last_id = -1;  // the last frame's held message arrives after the scene's end
  if (held_t >= 0.0f && (late.update(&held, 1, held_t, &last_id) != Status::ok || last_id != 0)) return 1;
  TrackView<float> person{}, refiltered{};
  in_order.tracker().for_each([&](const TrackView<float>& v) { person = v; });
  late.tracker().for_each([&](const TrackView<float>& v) { refiltered = v; });
  bool same = late.tracker().size() == 1 && refiltered.x == person.x && refiltered.y == person.y &&
              refiltered.vx == person.vx && refiltered.vy == person.vy;
  for (int k = 0; k < 16; ++k) same = same && refiltered.p[k] == person.p[k];
  const bool confirmed = in_order.tracker().size() == 1 && person.state == TrackState::confirmed;
  std::printf(
      "from a moving base, worst fused world error %.3f m; fitted lateral speed %.3f m/s (truth -1.000); "
      "Kalman track %s, velocity (%.3f, %.3f) m/s (truth (-0.500, -1.000)); %u late observations "
      "re-filtered, the track %s the in-order one\n",
      static_cast<double>(worst), static_cast<double>(lateral_speed), confirmed ? "confirmed" : "lost",
      static_cast<double>(person.vx), static_cast<double>(person.vy), static_cast<unsigned>(late.late()),
      same ? "bit for bit" : "differs from");
  const bool kalman_ok = confirmed && std::fabs(person.vx + 0.5f) < 0.1f && std::fabs(person.vy + 1.0f) < 0.1f;
  const bool late_ok = same && late.late() == delivered_late && delivered_late > 0 && late.refused() == 0;
  return worst < 0.2f && std::fabs(lateral_speed + 1.0f) < 0.05f && kalman_ok && late_ok ? 0 : 1;
}
