// The built-in rangers (size prior, depth map, laser sector), their fusion and
// the tracker update for Python: `_measure` is one ranger's Measurement, `_fuse`
// fuses estimates a Python Fusion gathered, and `_process_frame` runs a whole
// frame (every ranger, the fusion, the tracker) in one call with the GIL
// released. The frame runs in the engine (src/frame_engine.hpp, over the core's
// frame.hpp); here are the conversions from and to Python.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <tuple>
#include <variant>
#include <vector>

#include <pybind11/stl.h>

#include "box_depth_args.hpp"
#include "common.hpp"
#include "frame_engine.hpp"
#include "rangefuse/camera.hpp"
#include "rangefuse/frame.hpp"
#include "rangefuse/fusion.hpp"
#include "rangefuse/rangers.hpp"
#include "rangefuse/ranging.hpp"
#include "rangefuse/scan.hpp"
#include "rangefuse/uncertainty.hpp"
#include "tracker_binding.hpp"

namespace rangefuse::bindings {

// The LaserScan binding's object (bind_scan.cpp).
const LaserScan<double>* scan_view(py::handle scan);

namespace {

using Pinhole = PinholeCamera<double>;
using Fov = FovCamera<double>;
using engine::Columns;
using engine::DepthMapPlan;
using engine::FrameData;
using engine::FramePlan;
using engine::LaserSectorPlan;
using engine::Measured;
using engine::RangerPlan;
using engine::SizePriorPlan;
using engine::WorldPose;

// The tracker updated with a frame's rows: their ids in c->ids.
Status update_tracker(PyTracker* tracker, const FrameData& f, const std::uint8_t* second_pass, double t,
                      double fallback_variance, Columns* c) {
  std::vector<double> xy, boxes;
  engine::tracker_inputs(f, *c, &xy, &boxes);
  const TrackerRows rows{
      xy.data(),        c->cov.data(),          c->sources.data(), second_pass,
      c->height.data(), c->height_sigma.data(), boxes.data(),      c->biased ? c->bias.data() : nullptr};
  return tracker->update_rows(rows, f.boxes.size(), t, fallback_variance, c->ids.data());
}

struct PyRangerPlan {
  RangerPlan plan;
};

struct PyFusionGate {
  FusionGate<double> gate;
};

template <class T>
py::array_t<T> column(const std::vector<T>& values, std::vector<py::ssize_t> shape) {
  py::array_t<T> out(shape);
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

FrameData frame_data(py::handle boxes, py::handle depth, py::handle scan, py::object* owner, DepthImage* image) {
  FrameData f;
  f.boxes = as_boxes(boxes, "boxes").boxes();
  if (!depth.is_none()) *image = as_depth_image(depth, owner), f.depth = image;
  if (!scan.is_none()) f.scan = scan_view(scan);
  return f;
}

// The errors of a ranger without its data (also raised by the Python rangers: _core.MISSING_DEPTH, MISSING_SCAN).
constexpr const char* missing_depth =
    "DepthMap needs a depth map: pass depth= to process() or a depth source to Pipeline";
constexpr const char* missing_scan = "LaserSector needs a scan: pass scan= (an rf.LaserScan) to process()";

void check_data(const RangerPlan& plan, const FrameData& f) {
  if (std::holds_alternative<DepthMapPlan>(plan) && !f.depth) throw py::value_error(missing_depth);
  if (std::holds_alternative<LaserSectorPlan>(plan) && !f.scan) throw py::value_error(missing_scan);
  if (const auto* d = std::get_if<DepthMapPlan>(&plan)) raise_if_failed(check_options(*f.depth, d->options));
}

// Calls f(camera) with the camera as its C++ type.
template <class F>
auto with_camera(py::handle camera, F&& f) {
  if (py::isinstance<Pinhole>(camera)) return f(py::cast<const Pinhole&>(camera));
  if (py::isinstance<Fov>(camera)) return f(py::cast<const Fov&>(camera));
  throw py::type_error("camera must be an rf.PinholeCamera or rf.FovCamera, got " + describe(camera));
}

// One ranger's Measurement columns: (depth, bearing, depth_sigma, bearing_sigma, ground, cov, bias); a ray
// ranger has no ground (its point is on the box's ray), one that locates the object no sigmas, and bias
// (the part of cov repeated every frame, Estimate::bias) is None when it is zero.
AnyTuple measure_py(const PyRangerPlan& p, CameraArg camera_obj, ArrayLike boxes, OptionalDepthImage depth,
                    OptionalScan scan) {
  py::object owner;
  DepthImage image{};
  FrameData f = frame_data(boxes, depth, scan, &owner, &image);
  check_data(p.plan, f);
  const std::size_t threads = engine::frame_threads({p.plan}, as_threads(py::none()));
  Measured m;
  with_camera(camera_obj, [&](const auto& camera) {
    Status s;
    {
      ReleaseGil release;
      engine::locate(camera, threads, &f);
      s = engine::measure_any(p.plan, camera, f, &m);
    }
    raise_if_failed(s);
    return 0;
  });
  const auto n = static_cast<py::ssize_t>(f.boxes.size());
  std::vector<double> depth_col(f.boxes.size()), sigma(f.boxes.size()), ground(2 * f.boxes.size()),
      cov(4 * f.boxes.size()), bias(4 * f.boxes.size());
  bool biased = false;
  for (std::size_t i = 0; i < f.boxes.size(); ++i) {
    const Estimate<double>& e = m.estimates[i];
    depth_col[i] = e.depth, sigma[i] = e.depth_sigma;
    ground[2 * i] = e.xy.x, ground[2 * i + 1] = e.xy.y;
    cov[4 * i] = e.cov.xx, cov[4 * i + 1] = cov[4 * i + 2] = e.cov.xy, cov[4 * i + 3] = e.cov.yy;
    bias[4 * i] = e.bias.xx, bias[4 * i + 1] = bias[4 * i + 2] = e.bias.xy, bias[4 * i + 3] = e.bias.yy;
    biased = biased || e.bias.xx != 0 || e.bias.yy != 0;
  }
  const py::object none = py::none();
  const py::object bias_col = biased ? py::object(column(bias, {n, 2, 2})) : none;
  if (m.on_ray) {
    return py::make_tuple(column(depth_col, {n}), column(m.bearing, {n}), column(sigma, {n}),
                          column(m.bearing_sigma, {n}), none, column(cov, {n, 2, 2}), bias_col);
  }
  return py::make_tuple(column(depth_col, {n}), column(m.bearing, {n}), none, none, column(ground, {n, 2}),
                        column(cov, {n, 2, 2}), bias_col);
}

// Each estimate's bias from (N, 2, 2) covariances, read as cov is.
void set_biases(const FlatArray& bias, std::vector<Estimate<double>>* e) {
  if (static_cast<std::size_t>(bias.size()) != 4 * e->size()) {
    throw py::value_error("a source's bias must be (N, 2, 2) for the N boxes, or None");
  }
  for (std::size_t i = 0; i < e->size(); ++i) {
    const double* c = bias.data() + 4 * i;
    (*e)[i].bias = {c[0], (c[1] + c[2]) / 2, c[3]};
  }
}

// Estimates from arrays a Python Fusion gathered: (on_ray, depth, depth_sigma, bearing_sigma, xy, cov,
// shares_bearing, bias or None) per source.
std::vector<Estimate<double>> estimates_of(py::handle source, std::size_t n) {
  const auto t = py::cast<py::tuple>(source);
  if (t.size() != 8) {
    throw py::value_error(
        "every source is (on_ray, depth, depth_sigma, bearing_sigma, xy, cov, shares_bearing, bias or None)");
  }
  const bool ray = py::cast<bool>(t[0]), shares_bearing = py::cast<bool>(t[6]);
  const FlatArray depth = as_flat(t[1], "depth"), xy = as_flat(t[4], "xy"), cov = as_flat(t[5], "cov");
  const FlatArray depth_sigma = ray ? as_flat(t[2], "depth_sigma") : FlatArray(),
                  bearing_sigma = ray ? as_flat(t[3], "bearing_sigma") : FlatArray();
  if (static_cast<std::size_t>(depth.size()) != n || static_cast<std::size_t>(xy.size()) != 2 * n ||
      static_cast<std::size_t>(cov.size()) != 4 * n ||
      (ray &&
       (static_cast<std::size_t>(depth_sigma.size()) != n || static_cast<std::size_t>(bearing_sigma.size()) != n))) {
    throw py::value_error("every source needs depth (N,), xy (N, 2) and cov (N, 2, 2) for the N boxes");
  }
  std::vector<Estimate<double>> e(n);
  for (std::size_t i = 0; i < n; ++i) {
    e[i].on_ray = ray, e[i].shares_bearing = shares_bearing, e[i].depth = depth.data()[i];
    if (ray) e[i].depth_sigma = depth_sigma.data()[i], e[i].bearing_sigma = bearing_sigma.data()[i];
    e[i].xy = {xy.data()[2 * i], xy.data()[2 * i + 1]};
    const double* c = cov.data() + 4 * i;
    e[i].cov = {c[0], (c[1] + c[2]) / 2, c[3]};
  }
  if (!t[7].is_none()) set_biases(as_flat(t[7], "bias"), &e);
  return e;
}

// (depth, xy, cov, sources, bias) of the fusion of the given sources for each box; bias None
// when no source has one.
AnyTuple fuse_py(const PyFusionGate& g, CameraArg camera_obj, ArrayLike boxes, const EstimateList& sources_obj) {
  FrameData f;
  f.boxes = as_boxes(boxes, "boxes").boxes();
  if (sources_obj.size() > max_fusion_sources) raise_if_failed(Status::too_many_sources);
  std::vector<std::vector<Estimate<double>>> sources;
  for (py::handle s : sources_obj) sources.push_back(estimates_of(s, f.boxes.size()));
  std::vector<const std::vector<Estimate<double>>*> pointers;
  for (const auto& s : sources) pointers.push_back(&s);
  std::vector<Fused<double>> fused;
  const std::size_t threads = as_threads(py::none());
  with_camera(camera_obj, [&](const auto& camera) {
    ReleaseGil release;
    engine::locate(camera, threads, &f);
    engine::fuse_frame(camera, f, g.gate, pointers, &fused);
    return 0;
  });
  const auto n = static_cast<py::ssize_t>(f.boxes.size());
  std::vector<double> depth(fused.size()), xy(2 * fused.size()), cov(4 * fused.size()), bias(4 * fused.size());
  std::vector<std::int64_t> mask(fused.size());
  for (std::size_t i = 0; i < fused.size(); ++i) {
    const Fused<double>& r = fused[i];
    depth[i] = r.depth, xy[2 * i] = r.xy.x, xy[2 * i + 1] = r.xy.y, mask[i] = r.sources;
    cov[4 * i] = r.cov.xx, cov[4 * i + 1] = cov[4 * i + 2] = r.cov.xy, cov[4 * i + 3] = r.cov.yy;
    bias[4 * i] = r.bias.xx, bias[4 * i + 1] = bias[4 * i + 2] = r.bias.xy, bias[4 * i + 3] = r.bias.yy;
  }
  bool biased = false;
  for (py::handle s : sources_obj) biased = biased || !py::cast<py::tuple>(s)[7].is_none();
  return py::make_tuple(column(depth, {n}), column(xy, {n, 2}), column(cov, {n, 2, 2}), column(mask, {n}),
                        biased ? py::object(column(bias, {n, 2, 2})) : py::object(py::none()));
}

// A whole frame in one call: a dict of Observations' columns (track_id from the tracker, when given).
AnyDict process_frame_py(const PlanList& rangers, const std::vector<int>& positions, OptionalGate gate_obj,
                         CameraArg camera_obj, ArrayLike boxes, OptionalDepthImage depth, OptionalScan scan,
                         OptionalPose pose_obj, OptionalTracker tracker_obj, double t, double fallback_variance,
                         OptionalArrayLike second_pass_obj, std::int64_t box_height_bits) {
  FramePlan plan;
  for (py::handle r : rangers) plan.rangers.push_back(py::cast<const PyRangerPlan&>(r).plan);
  if (plan.rangers.empty()) throw py::value_error("a frame needs at least one ranger");
  if (plan.rangers.size() > max_fusion_sources) raise_if_failed(Status::too_many_sources);
  if (positions.size() != plan.rangers.size()) throw py::value_error("positions must name each ranger's bit");
  plan.positions = positions;
  plan.box_height_bits = box_height_bits;
  plan.fused = !gate_obj.is_none();
  if (plan.fused) plan.gate = py::cast<const PyFusionGate&>(gate_obj).gate;
  py::object owner;
  DepthImage image{};
  FrameData f = frame_data(boxes, depth, scan, &owner, &image);
  for (const RangerPlan& r : plan.rangers) {
    if (!plan.fused || engine::has_data(r, f)) check_data(r, f);
  }
  PyTracker* tracker = tracker_obj.is_none() ? nullptr : &py::cast<PyTracker&>(tracker_obj);
  WorldPose world_pose;
  if (py::isinstance<Pose3D<double>>(pose_obj)) {
    world_pose = py::cast<const Pose3D<double>&>(pose_obj);
  } else if (!pose_obj.is_none()) {
    world_pose = py::cast<const Pose2D<double>&>(pose_obj);
  }
  const WorldPose* pose = pose_obj.is_none() ? nullptr : &world_pose;
  if (tracker && f.boxes.size() > tracker->capacity()) {
    throw py::value_error(std::to_string(f.boxes.size()) + " observations exceed the tracker's capacity of " +
                          std::to_string(tracker->capacity()) + " per update; build it with a larger capacity=");
  }
  const SecondPass second_pass(second_pass_obj, static_cast<py::ssize_t>(f.boxes.size()));
  Columns c(f.boxes.size());
  const std::size_t threads = engine::frame_threads(plan.rangers, as_threads(py::none()));
  with_camera(camera_obj, [&](const auto& camera) {
    Status s;
    {
      ReleaseGil release;
      engine::locate(camera, threads, &f);
      s = engine::run_frame(plan, camera, f, pose, &c);
      if (s == Status::ok && tracker) s = update_tracker(tracker, f, second_pass.data(), t, fallback_variance, &c);
    }
    if (s != Status::too_late) raise_if_failed(s);  // a refused late update: ids -1, the tracker counts it
    return 0;
  });
  const auto n = static_cast<py::ssize_t>(f.boxes.size());
  py::dict out;
  out["depth"] = column(c.depth, {n}), out["bearing"] = column(c.bearing, {n}), out["range"] = column(c.range, {n});
  out["x"] = column(c.x, {n}), out["y"] = column(c.y, {n}), out["cov"] = column(c.cov, {n, 2, 2});
  out["valid"] = column(c.valid, {n}).attr("astype")("bool");
  out["depth_sigma"] = c.sigmas ? py::object(column(c.depth_sigma, {n})) : py::object(py::none());
  out["bearing_sigma"] = c.sigmas ? py::object(column(c.bearing_sigma, {n})) : py::object(py::none());
  out["sources"] = c.fused ? py::object(column(c.sources, {n})) : py::object(py::none());
  out["track_id"] = column(c.ids, {n});
  out["height"] = column(c.height, {n}), out["height_sigma"] = column(c.height_sigma, {n});
  out["bias_cov"] = c.biased ? py::object(column(c.bias, {n, 2, 2})) : py::object(py::none());
  return out;
}

// (height, height_sigma) (N,) of rows as Observations hold them (depth, range,
// cov (N, 2, 2), sources (N,) for a fusion's rows, None for a lone ranger's),
// NaN where the range came from the box height alone (range_beyond_box_height)
// or the row is invalid: the compiled frame path's fill_heights, for the Python path.
Arrays2 object_heights_py(CameraArg camera_obj, ArrayLike boxes_obj, ArrayLike depth_obj, ArrayLike range_obj,
                          ArrayLike cov_obj, OptionalArrayLike sources_obj, std::int64_t box_height_bits) {
  const std::vector<Box<double>> boxes = as_boxes(boxes_obj, "boxes").boxes();
  const std::size_t n = boxes.size();
  using Contiguous = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const Contiguous depth(as_float64_array(depth_obj, "depth")), range(as_float64_array(range_obj, "range"));
  const Contiguous cov(as_float64_array(cov_obj, "cov"));
  const bool fused = !sources_obj.is_none();
  const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> sources(
      fused ? py::reinterpret_borrow<py::object>(sources_obj) : py::object(py::array_t<std::int64_t>(0)));
  if (static_cast<std::size_t>(depth.size()) != n || static_cast<std::size_t>(range.size()) != n ||
      static_cast<std::size_t>(cov.size()) != 4 * n || (fused && static_cast<std::size_t>(sources.size()) != n)) {
    throw py::value_error("depth, range, cov (N, 2, 2) and sources (or None) must have one row per box");
  }
  const auto rows = static_cast<py::ssize_t>(n);
  py::array_t<double> height(rows), sigma(rows);
  with_camera(camera_obj, [&](const auto& camera) {
    for (std::size_t i = 0; i < n; ++i) {
      const double z = depth.data()[i], r = range.data()[i];
      const bool beyond = range_beyond_box_height(fused, fused ? sources.data()[i] : 0, box_height_bits);
      const bool known = beyond && std::isfinite(z) && std::isfinite(r);
      const double* c = cov.data() + 4 * i;
      const double nan = nan_v<double>;
      const ObservationRow<double> row{z, nan, r, nan, nan, {c[0], (c[1] + c[2]) / 2, c[3]}, true};
      const auto [h, s] =
          known ? engine::height_and_sigma(camera, ideal_box(camera, boxes[i]), row) : std::pair{nan, nan};
      height.mutable_data()[i] = h, sigma.mutable_data()[i] = s;
    }
    return 0;
  });
  return py::make_tuple(height, sigma);
}

// Each row's ray: box i's through a mounted camera (its mount into *mount),
// else the level ray at bearing[i] (camera None or unmounted; *mount left as is).
std::vector<BoxRay<double>> row_rays(py::handle camera_obj, py::handle boxes_obj, const FlatArray& bearing,
                                     Mount<double>* mount) {
  const auto n = static_cast<std::size_t>(bearing.size());
  std::vector<BoxRay<double>> rays(n);
  for (std::size_t i = 0; i < n; ++i) rays[i] = level_ray(bearing.data()[i]);
  if (camera_obj.is_none() || n == 0) return rays;
  with_camera(camera_obj, [&](const auto& camera) {
    if (camera.mount.is_identity()) return 0;
    const std::vector<Box<double>> boxes = as_boxes(boxes_obj, "boxes").boxes();
    if (boxes.size() != n) {
      throw py::value_error("boxes must have one row per depth: through a mounted camera each ray is its box's");
    }
    locate_boxes(camera, boxes.data(), 0, n, rays.data());
    *mount = camera.mount;
    return 0;
  });
  return rays;
}

// (N, 2, 2): what the calibration covariance cov (7, 7) of (focal, x, y, z,
// roll, pitch, yaw) adds to the ground point of each raw pixel (u[i], v[i])
// (uncertainty.hpp, calibration_ground_cov).
py::array_t<double> calibration_cov_py(const Pinhole& camera, ArrayLike cov_obj, ArrayLike u_obj, ArrayLike v_obj,
                                       double min_depression) {
  const FlatArray cov = as_flat(cov_obj, "cov");
  const py::array shaped = as_float64_array(cov_obj, "cov");
  if (shaped.ndim() != 2 || shaped.shape(0) != 7 || shaped.shape(1) != 7) {
    throw py::value_error(
        "the calibration's cov must be 7x7 over (focal, x, y, z, roll, pitch, yaw), as "
        "rf.fit_camera(...).cov; got shape " +
        shape_text(shaped));
  }
  for (py::ssize_t i = 0; i < 49; ++i) {
    if (!std::isfinite(cov.data()[i])) throw py::value_error("the calibration's cov must be finite");
  }
  const auto [u, v] = as_same_shape(u_obj, "u", v_obj, "v");
  const auto n = u.size();
  py::array_t<double> out({n, py::ssize_t{2}, py::ssize_t{2}});
  double* o = out.mutable_data();
  ReleaseGil release;
  for (py::ssize_t i = 0; i < n; ++i) {
    const Cov2<double> c = calibration_ground_cov(camera, cov.data(), u.data()[i], v.data()[i], min_depression);
    o[4 * i] = c.xx, o[4 * i + 1] = o[4 * i + 2] = c.xy, o[4 * i + 3] = c.yy;
  }
  return out;
}

// The (N, 2, 2) covariance of each row's ground point at z-depth depth[i] for
// sigmas depth_sigma[i] and bearing_sigma[i] (uncertainty.hpp ray_cov) on its row_rays ray.
py::array_t<double> ray_cov_py(OptionalCamera camera_obj, OptionalArrayLike boxes_obj, ArrayLike depth_obj,
                               ArrayLike bearing_obj, ArrayLike depth_sigma_obj, ArrayLike bearing_sigma_obj) {
  const FlatArray depth = as_flat(depth_obj, "depth"), bearing = as_flat(bearing_obj, "bearing");
  const FlatArray depth_sigma = as_flat(depth_sigma_obj, "depth_sigma");
  const FlatArray bearing_sigma = as_flat(bearing_sigma_obj, "bearing_sigma");
  const auto n = static_cast<std::size_t>(depth.size());
  if (bearing.size() != depth.size() || depth_sigma.size() != depth.size() || bearing_sigma.size() != depth.size()) {
    throw py::value_error("depth, bearing, depth_sigma and bearing_sigma must have one value per row");
  }
  Mount<double> unused;
  const std::vector<BoxRay<double>> rays = row_rays(camera_obj, boxes_obj, bearing, &unused);
  py::array_t<double> out({static_cast<py::ssize_t>(n), py::ssize_t{2}, py::ssize_t{2}});
  double* o = out.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const Cov2<double> c = ray_cov(rays[i], depth.data()[i], depth_sigma.data()[i], bearing_sigma.data()[i]);
    o[4 * i] = c.xx, o[4 * i + 1] = o[4 * i + 2] = c.xy, o[4 * i + 3] = c.yy;
  }
  return out;
}

// (N, 2) ground points at z-depth depth[i] on each row's row_rays ray (uncertainty.hpp, ray_point).
py::array_t<double> ground_points_py(OptionalCamera camera_obj, ArrayLike boxes_obj, ArrayLike depth_obj,
                                     ArrayLike bearing_obj) {
  const FlatArray depth = as_flat(depth_obj, "depth"), bearing = as_flat(bearing_obj, "bearing");
  const auto n = static_cast<std::size_t>(depth.size());
  if (bearing.size() != depth.size()) throw py::value_error("depth and bearing must have one value per row");
  Mount<double> mount;
  const std::vector<BoxRay<double>> rays = row_rays(camera_obj, boxes_obj, bearing, &mount);
  py::array_t<double> out({static_cast<py::ssize_t>(n), py::ssize_t{2}});
  double* o = out.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2<double> p = ray_point(mount, rays[i], depth.data()[i]);
    o[2 * i] = p.x, o[2 * i + 1] = p.y;
  }
  return out;
}

// (valid, range, x, y, cov or None) of rows of depth, bearing, ground xy (N, 2)
// and cov (N, 2, 2) or None (frame.hpp, observation_row); a valid row keeps its
// cov as given (symmetric positive definite), an invalid one is NaN.
ObservationColumns observation_rows_py(ArrayLike depth_obj, ArrayLike bearing_obj, ArrayLike xy_obj,
                                       OptionalArrayLike cov_obj) {
  const FlatArray depth = as_flat(depth_obj, "depth"), bearing = as_flat(bearing_obj, "bearing");
  const FlatArray xy = as_flat(xy_obj, "xy");
  const bool has_cov = !cov_obj.is_none();
  const FlatArray cov = has_cov ? as_flat(cov_obj, "cov") : FlatArray();
  const auto n = static_cast<std::size_t>(depth.size());
  if (bearing.size() != depth.size() || static_cast<std::size_t>(xy.size()) != 2 * n ||
      (has_cov && static_cast<std::size_t>(cov.size()) != 4 * n)) {
    throw py::value_error("depth, bearing, xy (N, 2) and cov (N, 2, 2) or None must have one row each");
  }
  const auto rows = static_cast<py::ssize_t>(n);
  py::array_t<bool> valid(rows);
  py::array_t<double> range(rows), x(rows), y(rows);
  py::array_t<double> cov_out(has_cov ? std::vector<py::ssize_t>{rows, 2, 2} : std::vector<py::ssize_t>{0});
  for (std::size_t i = 0; i < n; ++i) {
    const double* c = has_cov ? cov.data() + 4 * i : nullptr;
    const Point2<double> p{xy.data()[2 * i], xy.data()[2 * i + 1]};
    const ObservationRow<double> row = c ? observation_row(depth.data()[i], bearing.data()[i], p, {c[0], c[1], c[3]})
                                         : observation_row(depth.data()[i], bearing.data()[i], p);
    const bool ok = row.valid && (!c || symmetric_positive_definite(c));  // as given, the lower entry included
    const double nan = nan_v<double>;
    valid.mutable_data()[i] = ok;
    range.mutable_data()[i] = ok ? row.range : nan, x.mutable_data()[i] = ok ? row.x : nan;
    y.mutable_data()[i] = ok ? row.y : nan;
    for (std::size_t k = 0; c && k < 4; ++k) cov_out.mutable_data()[4 * i + k] = ok ? c[k] : nan;
  }
  return py::make_tuple(valid, range, x, y, has_cov ? py::object(cov_out) : py::object(py::none()));
}

// Each fused mask (N,) with bit j as bit positions[j] (frame.hpp, frame_sources).
py::array_t<std::int64_t> frame_sources_py(ArrayLike mask_obj, const std::vector<int>& positions) {
  const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> mask(
      py::reinterpret_borrow<py::object>(mask_obj));
  if (positions.size() > max_fusion_sources) raise_if_failed(Status::too_many_sources);
  for (int p : positions) {
    if (p < 0 || p > 62) throw py::value_error("positions must be bit numbers in [0, 62]");
  }
  py::array_t<std::int64_t> out(mask.size());
  for (py::ssize_t i = 0; i < mask.size(); ++i) {
    const auto bits = static_cast<std::uint32_t>(mask.data()[i]);
    out.mutable_data()[i] = frame_sources(bits, positions.data(), positions.size());
  }
  return out;
}

// Each box's bearing sigma for edges of hypot(pixel_sigma, box_sigma * h) px
// (uncertainty.hpp box_bearing_sigma: the rangers' ray_bearing_sigma without the rest of the ray).
py::array_t<double> box_bearing_sigma_py(CameraArg camera_obj, ArrayLike boxes_obj, double pixel_sigma,
                                         double box_sigma) {
  const std::vector<Box<double>> boxes = as_boxes(boxes_obj, "boxes").boxes();
  py::array_t<double> out(static_cast<py::ssize_t>(boxes.size()));
  double* o = out.mutable_data();
  with_camera(camera_obj, [&](const auto& camera) {
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      o[i] = box_bearing_sigma(camera, boxes[i], pixel_sigma, box_sigma);
    }
    return 0;
  });
  return out;
}

// (N, 2, 2): GroundPlane's covariance of each box's foot point points[i] (N, 2),
// seen from the camera's mount (uncertainty.hpp, ground_plane_cov).
py::array_t<double> ground_plane_cov_py(CameraArg camera_obj, ArrayLike boxes_obj, ArrayLike points_obj,
                                        double pitch_sigma, double height_sigma, double pixel_sigma, double box_sigma) {
  const std::vector<Box<double>> boxes = as_boxes(boxes_obj, "boxes").boxes();
  const Rows points(points_obj, "points", 2, "[x, y] in the base frame");
  if (points.size() != static_cast<py::ssize_t>(boxes.size())) {
    throw py::value_error("points must hold one ground point per box");
  }
  py::array_t<double> out({points.size(), py::ssize_t{2}, py::ssize_t{2}});
  double* o = out.mutable_data();
  with_camera(camera_obj, [&](const auto& camera) {
    const Mount<double>& m = camera.mount;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const auto k = static_cast<py::ssize_t>(i);
      const double edge = box_edge_sigma(pixel_sigma, box_sigma, boxes[i].y2 - boxes[i].y1);
      const double bearing = box_bearing_sigma(camera, boxes[i], pixel_sigma, box_sigma);
      const Cov2<double> c = ground_plane_cov(points.at(k, 0) - m.x, points.at(k, 1) - m.y, m.z, height_sigma,
                                              pitch_sigma, edge, focal_y(camera), bearing);
      o[4 * i] = c.xx, o[4 * i + 1] = o[4 * i + 2] = c.xy, o[4 * i + 3] = c.yy;
    }
    return 0;
  });
  return out;
}

// (N,): each box's edge sigma hypot(pixel_sigma, box_sigma h) (uncertainty.hpp, box_edge_sigma).
py::array_t<double> box_edge_sigma_py(ArrayLike boxes_obj, double pixel_sigma, double box_sigma) {
  const std::vector<Box<double>> boxes = as_boxes(boxes_obj, "boxes").boxes();
  py::array_t<double> out(static_cast<py::ssize_t>(boxes.size()));
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    out.mutable_data()[i] = box_edge_sigma(pixel_sigma, box_sigma, boxes[i].y2 - boxes[i].y1);
  }
  return out;
}

// (N,): the size prior's sigma of each z-depth depth[i] from box i's height
// (uncertainty.hpp, size_prior_sigma), for rangers whose depth is a size prior.
py::array_t<double> size_prior_sigma_py(ArrayLike depth_obj, ArrayLike boxes_obj, double height_sigma,
                                        double pixel_sigma, double box_sigma) {
  const FlatArray depth = as_flat(depth_obj, "depth");
  const std::vector<Box<double>> boxes = as_boxes(boxes_obj, "boxes").boxes();
  if (depth.size() != static_cast<py::ssize_t>(boxes.size())) {
    throw py::value_error("depth must hold one z-depth per box");
  }
  py::array_t<double> out(depth.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const double h = boxes[i].y2 - boxes[i].y1;
    out.mutable_data()[i] =
        size_prior_sigma(depth.data()[i], h, height_sigma, box_edge_sigma(pixel_sigma, box_sigma, h));
  }
  return out;
}

PyRangerPlan depth_map_plan(StrArg stat, const AnyDict& options, double z2_coefficient, double relative_sigma,
                            double pixel_sigma, double box_sigma, OptionalInt threads) {
  DepthMapPlan p{parse_box_depth_options(parse_stat(stat), options),
                 {z2_coefficient, relative_sigma, pixel_sigma, box_sigma},
                 as_threads(threads)};
  return {p};
}

}  // namespace

void bind_frame(py::module_& m) {
  py::class_<PyRangerPlan>(m, "_RangerPlan", "A built-in ranger's parameters, as the C++ frame path reads them.")
      .def_static(
          "size_prior",
          [](double real_height, double height_sigma, double pixel_sigma, double box_sigma) {
            return PyRangerPlan{SizePriorPlan{real_height, height_sigma, pixel_sigma, box_sigma}};
          },
          py::arg("real_height"), py::arg("height_sigma"), py::arg("pixel_sigma"), py::arg("box_sigma"))
      .def_static("depth_map", &depth_map_plan, py::arg("stat"), py::arg("options"), py::arg("z2_coefficient"),
                  py::arg("relative_sigma"), py::arg("pixel_sigma"), py::arg("box_sigma"), py::arg("threads"))
      .def_static(
          "laser_sector",
          [](const Mount<double>& mount, double range_sigma, double cluster_depth) {
            return PyRangerPlan{LaserSectorPlan{mount, range_sigma, cluster_depth}};
          },
          py::arg("mount"), py::arg("range_sigma"), py::arg("cluster_depth"));
  py::class_<PyFusionGate>(m, "_FusionGate", "A fusion's chi-square thresholds for every degree of freedom.")
      .def(py::init([](double probability) { return PyFusionGate{unwrap(FusionGate<double>::create(probability))}; }),
           py::arg("probability"))
      .def_property_readonly("probability", [](const PyFusionGate& g) { return g.gate.probability; })
      .def(
          "threshold",
          [](const PyFusionGate& g, int dof) {
            if (dof < 1 || dof > max_fusion_dof) throw py::value_error("dof must be in [1, 16]");
            return g.gate.threshold[dof];
          },
          py::arg("dof"));
  m.def("_measure", &measure_py, py::arg("plan"), py::arg("camera"), py::arg("boxes"), py::arg("depth"),
        py::arg("scan"));
  m.def("_fuse", &fuse_py, py::arg("gate"), py::arg("camera"), py::arg("boxes"), py::arg("sources"));
  m.def("_process_frame", &process_frame_py, py::arg("rangers"), py::arg("positions"), py::arg("gate"),
        py::arg("camera"), py::arg("boxes"), py::arg("depth"), py::arg("scan"), py::arg("pose"), py::arg("tracker"),
        py::arg("t"), py::arg("fallback_variance"), py::arg("second_pass"), py::arg("box_height_bits"));
  m.def("_object_heights", &object_heights_py, py::arg("camera"), py::arg("boxes"), py::arg("depth"), py::arg("range"),
        py::arg("cov"), py::arg("sources"), py::arg("box_height_bits"));
  m.attr("DEFAULT_PIXEL_SIGMA") = default_pixel_sigma<double>;  // box-edge noise defaults (uncertainty.hpp)
  m.attr("DEFAULT_BOX_SIGMA") = default_box_sigma<double>;
  m.def("_ray_cov", &ray_cov_py, py::arg("camera"), py::arg("boxes"), py::arg("depth"), py::arg("bearing"),
        py::arg("depth_sigma"), py::arg("bearing_sigma"));
  m.def("_calibration_cov", &calibration_cov_py, py::arg("camera"), py::arg("cov"), py::arg("u"), py::arg("v"),
        py::arg("min_depression"));
  m.def("_ground_points", &ground_points_py, py::arg("camera"), py::arg("boxes"), py::arg("depth"), py::arg("bearing"));
  m.def("_observation_rows", &observation_rows_py, py::arg("depth"), py::arg("bearing"), py::arg("xy"), py::arg("cov"));
  m.def("_frame_sources", &frame_sources_py, py::arg("mask"), py::arg("positions"));
  m.def("_box_bearing_sigma", &box_bearing_sigma_py, py::arg("camera"), py::arg("boxes"), py::arg("pixel_sigma"),
        py::arg("box_sigma"));
  m.def("_ground_plane_cov", &ground_plane_cov_py, py::arg("camera"), py::arg("boxes"), py::arg("points"),
        py::arg("pitch_sigma"), py::arg("height_sigma"), py::arg("pixel_sigma"), py::arg("box_sigma"));
  m.def("_box_edge_sigma", &box_edge_sigma_py, py::arg("boxes"), py::arg("pixel_sigma"), py::arg("box_sigma"));
  m.def("_size_prior_sigma", &size_prior_sigma_py, py::arg("depth"), py::arg("boxes"), py::arg("height_sigma"),
        py::arg("pixel_sigma"), py::arg("box_sigma"));
  m.attr("MAX_FUSION_SOURCES") = max_fusion_sources;  // rangers a Fusion takes at most (fusion.hpp)
  m.attr("MISSING_DEPTH") = missing_depth;
  m.attr("MISSING_SCAN") = missing_scan;
  m.def(
      "_focal_y",
      [](CameraArg camera) -> double { return with_camera(camera, [](const auto& c) { return focal_y(c); }); },
      py::arg("camera"), "fy in pixels; for a FovCamera, the pinhole fy of the same vertical FOV (rangers.hpp).");
  m.def("chi2_cdf", py::vectorize([](double x, int dof) { return chi2_cdf(x, dof); }), py::arg("x"), py::arg("dof"),
        "P(X <= x) for a chi-square X with dof degrees of freedom (fusion.hpp).");
  m.def("chi2_z", py::vectorize([](double x, int dof) { return chi2_z(x, dof); }), py::arg("statistic"), py::arg("dof"),
        "The Wilson-Hilferty normal score of a chi-square statistic (fusion.hpp).");
  m.def("chi2_quantile", py::vectorize([](double p, int dof) { return chi2_quantile(p, dof); }), py::arg("probability"),
        py::arg("dof"), "x with chi2_cdf(x, dof) = probability (fusion.hpp).");
}

}  // namespace rangefuse::bindings
