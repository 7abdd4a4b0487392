// The one-call frame of the built-in rangers over vectors and threads: each
// ranger's plan and its reads of the frame's data (the depth map's through
// box_depth_batch), the columns of its Measurement, the fusion and the rows in
// the base or the world frame. The per-box arithmetic is the core's
// (rangefuse/frame.hpp); here are the arrays it runs over and the threads.
// The Python bindings convert arrays and call it (bindings/bind_frame.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <variant>
#include <vector>

#include "box_depth_batch.hpp"
#include "rangefuse/camera.hpp"
#include "rangefuse/frame.hpp"
#include "rangefuse/frames.hpp"
#include "rangefuse/fusion.hpp"
#include "rangefuse/rangers.hpp"
#include "rangefuse/scan.hpp"
#include "thread_pool.hpp"

namespace rangefuse::engine {

using Pinhole = PinholeCamera<double>;
using Fov = FovCamera<double>;

using SizePriorPlan = SizePriorParams<double>;
using LaserSectorPlan = LaserSectorParams<double>;

struct DepthMapPlan {
  BoxDepthOptions options;  // the statistic, scale and boxes_size (NaN: the map's own pixels)
  DepthMapNoise<double> noise;
  std::size_t threads;
};

using RangerPlan = std::variant<SizePriorPlan, DepthMapPlan, LaserSectorPlan>;

// The threads a frame may use: the fewest any of its DepthMap rangers was
// given (threads=), or `default_threads` when none reads a depth map.
inline std::size_t frame_threads(const std::vector<RangerPlan>& rangers, std::size_t default_threads) {
  std::size_t threads = 0;
  for (const RangerPlan& r : rangers) {
    if (const auto* d = std::get_if<DepthMapPlan>(&r)) threads = threads ? std::min(threads, d->threads) : d->threads;
  }
  return threads ? threads : default_threads;
}

// A frame's data as the rangers read it; rays[i] is box i's geometry (locate()).
struct FrameData {
  std::vector<Box<double>> boxes;
  const DepthImage* depth{nullptr};
  const LaserScan<double>* scan{nullptr};
  std::vector<BoxRay<double>> rays;
};

// Boxes per task of a threaded locate(): a few tens of microseconds of work each.
constexpr std::size_t boxes_per_locate_task = 8;

// Each box's ray, bearing and bearing step, once per frame for every ranger and
// the fusion; on `threads` threads when the lens must be undistorted.
template <class Camera>
void locate(const Camera& camera, std::size_t threads, FrameData* f) {
  const std::size_t n = f->boxes.size();
  f->rays.resize(n);
  const auto locate_task = [&](std::size_t task) {
    const std::size_t end = std::min(n, (task + 1) * boxes_per_locate_task);
    locate_boxes(camera, f->boxes.data(), task * boxes_per_locate_task, end, f->rays.data());
  };
  const std::size_t tasks = (n + boxes_per_locate_task - 1) / boxes_per_locate_task;
  if (threads > 1 && tasks > 1 && locate_undistorts(camera)) {
    engine::parallel_for(tasks, threads, locate_task);
  } else {
    for (std::size_t task = 0; task < tasks; ++task) locate_task(task);
  }
}

// One ranger's results for every box: the estimates the fusion takes, and the
// columns of its Measurement (sigmas NaN-free only for rangers on the ray).
struct Measured {
  std::vector<Estimate<double>> estimates;
  std::vector<double> bearing, bearing_sigma;
  bool on_ray{true};
};

// Each box's bearing, and the sigma the estimate carries (NaN off the ray).
inline void fill_bearings(const FrameData& f, Measured* m) {
  const std::size_t n = f.boxes.size();
  m->bearing.resize(n), m->bearing_sigma.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    m->bearing[i] = f.rays[i].bearing;
    m->bearing_sigma[i] = m->estimates[i].on_ray ? m->estimates[i].bearing_sigma : nan_v<double>;
  }
}

template <class Camera>
Status measure(const SizePriorPlan& p, const Camera& camera, const FrameData& f, Measured* m) {
  m->estimates.resize(f.boxes.size());
  size_prior_estimates(p, camera, f.boxes.data(), f.rays.data(), f.boxes.size(), m->estimates.data());
  fill_bearings(f, m);
  return Status::ok;
}

// The spread's MAD options and each box's grid step, for the map of f.
inline SpreadRequest spread_request(const DepthMapPlan& p, const FrameData& f, std::vector<std::ptrdiff_t>* steps,
                                    double* mad) {
  BoxDepthOptions o;
  o.stat = Statistic::mad;
  o.valid_min = p.options.valid_min, o.valid_max = p.options.valid_max, o.scale = p.options.scale;
  o.roi = p.options.roi;
  const bool given = !std::isnan(p.options.boxes_width);
  o.boxes_width = given ? p.options.boxes_width : static_cast<double>(f.depth->cols);
  o.boxes_height = given ? p.options.boxes_height : static_cast<double>(f.depth->rows);
  const double share = static_cast<double>(f.depth->rows * f.depth->cols) / (o.boxes_width * o.boxes_height);
  steps->resize(f.boxes.size());
  spread_steps(f.boxes.data(), f.boxes.size(), o.boxes_width, o.boxes_height, share, o.roi, steps->data());
  return {o, steps->data(), mad};
}

template <class Camera>
Status measure(const DepthMapPlan& p, const Camera& camera, const FrameData& f, Measured* m) {
  const std::size_t n = f.boxes.size();
  const BoxDepthOptions& o = p.options;
  std::vector<double> z(n), mad(n, nan_v<double>);
  std::vector<std::int64_t> counts(n);
  std::vector<std::ptrdiff_t> steps;
  const SpreadRequest spread = spread_request(p, f, &steps, mad.data());
  const Status s = box_depth_batch(*f.depth, f.boxes.data(), n, o, p.threads, z.data(), counts.data(), &spread);
  if (s != Status::ok) return s;
  m->estimates.resize(n);
  depth_map_estimates(p.noise, o.stat, camera, f.boxes.data(), f.rays.data(), z.data(), mad.data(), counts.data(), n,
                      m->estimates.data());
  fill_bearings(f, m);
  return Status::ok;
}

template <class Camera>
Status measure(const LaserSectorPlan& p, const Camera& camera, const FrameData& f, Measured* m) {
  m->on_ray = false;
  m->estimates.resize(f.boxes.size());
  laser_sector_estimates(p, camera, *f.scan, f.boxes.data(), f.boxes.size(), m->estimates.data());
  fill_bearings(f, m);
  return Status::ok;
}

inline bool has_data(const RangerPlan& plan, const FrameData& f) {
  if (std::holds_alternative<DepthMapPlan>(plan)) return f.depth != nullptr;
  if (std::holds_alternative<LaserSectorPlan>(plan)) return f.scan != nullptr;
  return true;
}

template <class Camera>
Status measure_any(const RangerPlan& plan, const Camera& camera, const FrameData& f, Measured* m) {
  return std::visit([&](const auto& p) { return measure(p, camera, f, m); }, plan);
}

// Fuses (*sources[k])[i] over the sources k for each box i (frame.hpp, fuse_boxes).
template <class Camera>
void fuse_frame(const Camera& camera, const FrameData& f, const FusionGate<double>& gate,
                const std::vector<const std::vector<Estimate<double>>*>& sources, std::vector<Fused<double>>* out) {
  out->resize(f.boxes.size());
  const Estimate<double>* arrays[max_fusion_sources];
  for (std::size_t k = 0; k < sources.size(); ++k) arrays[k] = sources[k]->data();
  fuse_boxes(camera, gate, arrays, sources.size(), f.rays.data(), f.boxes.size(), out->data());
}

// One frame's columns as Observations hold them.
struct Columns {
  std::vector<double> depth, bearing, range, x, y, cov, depth_sigma, bearing_sigma, height, height_sigma;
  std::vector<double> bias;  // (n, 2, 2): the part of cov repeated every frame (Estimate::bias); NaN where invalid
  std::vector<std::uint8_t> valid;
  std::vector<std::int64_t> sources, ids;
  bool sigmas{false}, fused{false}, biased{false};

  explicit Columns(std::size_t n)
      : depth(n),
        bearing(n),
        range(n),
        x(n),
        y(n),
        cov(4 * n),
        depth_sigma(n),
        bearing_sigma(n),
        height(n),
        height_sigma(n),
        bias(4 * n),
        valid(n),
        sources(n),
        ids(n, -1) {}

  // Row i (frame.hpp, observation_row: invalid rows are NaN).
  void set(std::size_t i, const ObservationRow<double>& r) {
    depth[i] = r.depth, bearing[i] = r.bearing, range[i] = r.range, x[i] = r.x, y[i] = r.y, valid[i] = r.valid;
    const double entries[4] = {r.cov.xx, r.cov.xy, r.cov.xy, r.cov.yy};
    for (int k = 0; k < 4; ++k) cov[4 * i + k] = entries[k];
  }
  ObservationRow<double> row(std::size_t i) const {  // as set() left it: cov[4i + 1] == cov[4i + 2]
    const double* c = cov.data() + 4 * i;
    return {depth[i], bearing[i], range[i], x[i], y[i], {c[0], c[1], c[3]}, valid[i] != 0};
  }
  // Row i's bias (after set(i, ...)): NaN where the row is invalid.
  void set_bias(std::size_t i, const Cov2<double>& b) {
    const double nan = nan_v<double>;
    const Cov2<double> v = valid[i] ? b : Cov2<double>{nan, nan, nan};
    const double entries[4] = {v.xx, v.xy, v.xy, v.yy};
    for (int k = 0; k < 4; ++k) bias[4 * i + k] = entries[k];
    biased = biased || (valid[i] && (b.xx != 0 || b.yy != 0));
  }
  Cov2<double> bias_of(std::size_t i) const {
    const double* c = bias.data() + 4 * i;
    return {c[0], c[1], c[3]};
  }
};

// A row's object height and its sigma (frame.hpp, row_height); NaN when unknown.
template <class Camera>
std::pair<double, double> height_and_sigma(const Camera& camera, const Box<double>& ideal,
                                           const ObservationRow<double>& row) {
  const ObjectHeight<double> h = row_height(camera, ideal, row);
  return {h.height, std::sqrt(h.variance)};
}

// Each row's height and sigma where `measured(i)`: its range did not come from
// the box's height alone (a size prior's height is its prior); NaN elsewhere.
template <class Camera, class F>
void fill_heights(const Camera& camera, const std::vector<BoxRay<double>>& rays, F&& measured, Columns* out) {
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const bool known = out->valid[i] && measured(i);
    const auto [h, sigma] =
        known ? height_and_sigma(camera, rays[i].ideal, out->row(i)) : std::pair{nan_v<double>, nan_v<double>};
    out->height[i] = h, out->height_sigma[i] = sigma;
  }
}

struct FramePlan {
  std::vector<RangerPlan> rangers;
  std::vector<int> positions;       // ranger k's bit in the sources mask
  std::int64_t box_height_bits{0};  // the bits of the rangers that range by box height (1: such a lone ranger)
  bool fused{false};
  FusionGate<double> gate{};
};

// Rows of valid observations from the base frame to the world frame of `pose`.
// A frame's pose: the base frame in the world, planar or full.
using WorldPose = std::variant<Pose2D<double>, Pose3D<double>>;

template <class Pose>
void to_world(const Pose& pose, Columns* out) {
  for (std::size_t i = 0; i < out->valid.size(); ++i) {
    ObservationRow<double> r = out->row(i);
    if (out->biased && r.valid) out->set_bias(i, bias_to_world(pose, Point2<double>{r.x, r.y}, out->bias_of(i)));
    row_to_world(pose, &r);
    out->set(i, r);
  }
}

// Every ranger with data, the fusion (of a Fusion plan) and the world frame
// (of a pose): the rows the tracker is then updated with.
template <class Camera>
Status run_frame(const FramePlan& plan, const Camera& camera, const FrameData& f, const WorldPose* pose, Columns* out) {
  std::vector<Measured> measured(plan.rangers.size());
  std::vector<const std::vector<Estimate<double>>*> present;
  std::vector<std::size_t> index;
  for (std::size_t k = 0; k < plan.rangers.size(); ++k) {
    if (!has_data(plan.rangers[k], f)) continue;
    const Status s = measure_any(plan.rangers[k], camera, f, &measured[k]);
    if (s != Status::ok) return s;
    present.push_back(&measured[k].estimates), index.push_back(k);
  }
  const std::size_t n = f.boxes.size();
  if (plan.fused) {
    std::vector<Fused<double>> fused;
    fuse_frame(camera, f, plan.gate, present, &fused);
    out->fused = true;
    int positions[max_fusion_sources];
    for (std::size_t j = 0; j < index.size(); ++j) positions[j] = plan.positions[index[j]];
    for (std::size_t i = 0; i < n; ++i) {
      out->sources[i] = frame_sources(fused[i].sources, positions, index.size());
      out->set(i, observation_row(fused[i].depth, f.rays[i].bearing, fused[i].xy, fused[i].cov));
      out->set_bias(i, fused[i].bias);
    }
  } else {
    const Measured& m = measured.front();
    out->sigmas = m.on_ray;
    for (std::size_t i = 0; i < n; ++i) {
      const Estimate<double>& e = m.estimates[i];
      out->set(i, observation_row(e.depth, m.bearing[i], e.xy, e.cov));
      out->set_bias(i, e.bias);
      out->depth_sigma[i] = std::isfinite(e.depth_sigma) ? e.depth_sigma : nan_v<double>;
      out->bearing_sigma[i] = std::isfinite(m.bearing_sigma[i]) ? m.bearing_sigma[i] : nan_v<double>;
    }
  }
  fill_heights(
      camera, f.rays,
      [&](std::size_t i) { return range_beyond_box_height(plan.fused, out->sources[i], plan.box_height_bits); }, out);
  if (pose) std::visit([out](const auto& p) { to_world(p, out); }, *pose);
  return Status::ok;
}

// The (x, y) (n, 2) and the boxes (n, 4) of a frame's rows, row-major, as the tracker takes them.
inline void tracker_inputs(const FrameData& f, const Columns& c, std::vector<double>* xy, std::vector<double>* boxes) {
  const std::size_t n = f.boxes.size();
  xy->resize(2 * n), boxes->resize(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Box<double>& b = f.boxes[i];
    (*xy)[2 * i] = c.x[i], (*xy)[2 * i + 1] = c.y[i];
    (*boxes)[4 * i] = b.x1, (*boxes)[4 * i + 1] = b.y1, (*boxes)[4 * i + 2] = b.x2, (*boxes)[4 * i + 3] = b.y2;
  }
}

}  // namespace rangefuse::engine
