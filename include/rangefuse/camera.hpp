// Cameras: bearings, rays and projection (docs/conventions.md).
// Pixel coordinates are continuous (centre of pixel j at j + 0.5). Bearing is
// measured from the optical axis, positive to the right; elevation is positive
// down. Camera frame: x right, y down, z forward (OpenCV / ROS optical frame).
// A PinholeCamera may carry lens distortion (distortion.hpp): then every
// method that takes pixels takes raw pixels, as a detector sees them, and
// undistorts first; project() distorts.
#pragma once

#include "rangefuse/box.hpp"
#include "rangefuse/config.hpp"
#include "rangefuse/distortion.hpp"
#include "rangefuse/frames.hpp"
#include "rangefuse/point.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

template <class T>
Status check_fov(T fov, Status error) noexcept {
  return (std::isfinite(fov) && fov > T(0) && fov < pi_v<T>) ? Status::ok : error;
}

// Vertical FOV of square pixels: tan(vfov/2) = tan(hfov/2) * height / width.
template <class T>
T vfov_from_aspect(T hfov, T width, T height) noexcept {
  return T(2) * std::atan(std::tan(hfov / T(2)) * height / width);
}

// A raw box's ideal (undistorted) box, and the box_bearing of the raw box
// moved by -shift, 0 and +shift px along u.
template <class T>
struct BoxBearings {
  Box<T> ideal;
  T minus, centre, plus;
};

// The FPV-to-BEV paper's linear mapping ("Angle" equation):
// bearing(u) = hfov/2 * (u - width/2) / (width/2). Exact at the centre and the
// edges; a pinhole camera differs in between.
template <class T>
struct FovCamera {
  T width{}, height{};
  T hfov{}, vfov{};  // radians
  Mount<T> mount{};  // the camera body's pose in the base frame; identity: the camera's own frame

  // Angles in radians; a NaN vfov is derived from hfov and the aspect ratio.
  static Result<FovCamera> create(T width, T height, T hfov, T vfov = nan_v<T>) noexcept {
    Status status = check_image_size(width, height);
    if (status != Status::ok) return {{}, status};
    if ((status = check_fov(hfov, Status::invalid_hfov)) != Status::ok) return {{}, status};
    if (std::isnan(vfov)) vfov = vfov_from_aspect(hfov, width, height);
    if ((status = check_fov(vfov, Status::invalid_vfov)) != Status::ok) return {{}, status};
    return {{width, height, hfov, vfov}, Status::ok};
  }

  static Result<FovCamera> from_deg(T width, T height, T hfov_deg, T vfov_deg = nan_v<T>) noexcept {
    return create(width, height, deg_to_rad(hfov_deg), deg_to_rad(vfov_deg));
  }

  T bearing(T u) const noexcept { return hfov / T(2) * (u - width / T(2)) / (width / T(2)); }
  T elevation(T v) const noexcept { return vfov / T(2) * (v - height / T(2)) / (height / T(2)); }
  // NaN for an inverted or non-finite box, as on every camera.
  T box_bearing(const Box<T>& box) const noexcept { return box.well_formed() ? bearing(box.center_x()) : nan_v<T>; }

  // The ray at the linear bearing and elevation of (u, v), with z = 1.
  Point3<T> ray(T u, T v) const noexcept { return {std::tan(bearing(u)), std::tan(elevation(v)), T(1)}; }

  // The ray through the box centre.
  Point3<T> box_ray(const Box<T>& box) const noexcept { return ray(box.center_x(), box.center_y()); }

  // Without a lens model the ideal box is the box: these are the pinhole's
  // interface for undistorting a box once and reading its bearings and ray.
  BoxBearings<T> box_bearings(const Box<T>& box, T shift) const noexcept {
    return {box, box_bearing({box.x1 - shift, box.y1, box.x2 - shift, box.y2}), box_bearing(box),
            box_bearing({box.x1 + shift, box.y1, box.x2 + shift, box.y2})};
  }
  Point3<T> ideal_box_ray(const Box<T>& ideal) const noexcept { return box_ray(ideal); }
};

// Pinhole intrinsics in rangefuse pixel coordinates, with optional lens
// distortion. width and height are optional (NaN when unknown); only hfov()
// and vfov() need them.
template <class T>
struct PinholeCamera {
  T fx{}, fy{}, cx{}, cy{};
  T width{nan_v<T>}, height{nan_v<T>};
  Distortion<T> distortion{};
  Mount<T> mount{};  // the camera body's pose in the base frame; identity: the camera's own frame

  // Raw box edges are sampled at this many points per side when a box is undistorted.
  static constexpr int box_edge_samples = 9;

  static Result<PinholeCamera> create(T fx, T fy, T cx, T cy, T width = nan_v<T>, T height = nan_v<T>,
                                      const Distortion<T>& distortion = {}) noexcept {
    if (!is_positive_finite(fx)) return {{}, Status::invalid_fx};
    if (!is_positive_finite(fy)) return {{}, Status::invalid_fy};
    if (!std::isfinite(cx)) return {{}, Status::invalid_cx};
    if (!std::isfinite(cy)) return {{}, Status::invalid_cy};
    if (!std::isnan(width) && !is_positive_finite(width)) return {{}, Status::invalid_width};
    if (!std::isnan(height) && !is_positive_finite(height)) return {{}, Status::invalid_height};
    return {{fx, fy, cx, cy, width, height, distortion}, Status::ok};
  }

  // fx = (width/2) / tan(hfov/2), principal point at the image centre; without a
  // vfov the pixels are square (fy = fx). Angles in radians.
  static Result<PinholeCamera> from_fov(T width, T height, T hfov, T vfov = nan_v<T>) noexcept {
    const auto fov = FovCamera<T>::create(width, height, hfov, vfov);
    if (!fov.ok()) return {{}, fov.status};
    const T fx = (width / T(2)) / std::tan(hfov / T(2));
    const T fy = std::isnan(vfov) ? fx : (height / T(2)) / std::tan(vfov / T(2));
    return create(fx, fy, width / T(2), height / T(2), width, height);
  }

  // From a row-major 3x3 K already in rangefuse coordinates; skew must be 0.
  static Result<PinholeCamera> from_matrix(const T (&k)[9], T width = nan_v<T>, T height = nan_v<T>,
                                           const Distortion<T>& distortion = {}) noexcept {
    const bool shape_ok = k[1] == T(0) && k[3] == T(0) && k[6] == T(0) && k[7] == T(0) && k[8] == T(1);
    if (!shape_ok) return {{}, Status::invalid_matrix};
    return create(k[0], k[4], k[2], k[5], width, height, distortion);
  }

  // From OpenCV / ROS intrinsics, whose pixel centres sit at integers: the
  // principal point moves by +0.5 into rangefuse coordinates. Normalised
  // coordinates, and so the distortion, are unchanged by the shift.
  static Result<PinholeCamera> from_opencv(const T (&k)[9], T width = nan_v<T>, T height = nan_v<T>,
                                           const Distortion<T>& distortion = {}) noexcept {
    const T shifted[9] = {k[0], k[1], k[2] + T(0.5), k[3], k[4], k[5] + T(0.5), k[6], k[7], k[8]};
    return from_matrix(shifted, width, height, distortion);
  }

  // Undistorted normalised coordinates (X/Z, Y/Z) of the ray through raw pixel
  // (u, v); NaN outside the lens model's valid field.
  Normalized<T> normalized(T u, T v) const noexcept { return distortion.undistort(ideal_normalized(u, v)).point; }

  // Normalised coordinates of ideal (undistorted) pixel (u, v): K^-1.
  Normalized<T> ideal_normalized(T u, T v) const noexcept { return {(u - cx) / fx, (v - cy) / fy}; }

  // Raw pixel -> the ideal (undistorted) pixel of the same K.
  Point2<T> undistort_pixel(T u, T v) const noexcept { return ideal_pixel(normalized(u, v)); }

  // undistort_pixel(uv[i].x, uv[i].y) into out[i] for each i < n, the same
  // results with the points undistorted together (Distortion::undistort_all).
  void undistort_pixels(const Point2<T>* uv, Point2<T>* out, std::size_t n) const noexcept {
    constexpr std::size_t chunk = 32;
    Normalized<T> raw[chunk];
    Undistorted<T> pre[chunk];
    for (std::size_t begin = 0; begin < n; begin += chunk) {
      const std::size_t count = n - begin < chunk ? n - begin : chunk;
      for (std::size_t i = 0; i < count; ++i) raw[i] = ideal_normalized(uv[begin + i].x, uv[begin + i].y);
      distortion.undistort_all(raw, pre, count);
      for (std::size_t i = 0; i < count; ++i) out[begin + i] = ideal_pixel(pre[i].point);
    }
  }

  // Normalised coordinates -> the ideal pixel (K), NaN unless finite.
  Point2<T> ideal_pixel(const Normalized<T>& n) const noexcept { return finite_point({fx * n.x + cx, fy * n.y + cy}); }

  // Ideal pixel -> the raw pixel the lens images it at.
  Point2<T> distort_pixel(T u, T v) const noexcept {
    const Normalized<T> d = distortion.distort({(u - cx) / fx, (v - cy) / fy});
    return finite_point({fx * d.x + cx, fy * d.y + cy});
  }

  // p, or NaN in both coordinates unless both are finite (no inf ever leaves a pixel map).
  static Point2<T> finite_point(const Point2<T>& p) noexcept {
    return std::isfinite(p.x) && std::isfinite(p.y) ? p : Point2<T>{nan_v<T>, nan_v<T>};
  }

  // Bearing atan(X/Z) of raw pixel (u, v); without distortion it does not depend on v.
  T bearing(T u, T v) const noexcept { return std::atan(normalized(u, v).x); }
  T bearing(T u) const noexcept { return bearing(u, cy); }
  T elevation(T v, T u) const noexcept { return std::atan(normalized(u, v).y); }
  T elevation(T v) const noexcept { return elevation(v, cx); }

  // The axis-aligned hull, in ideal pixels, of the undistorted edge points of a
  // raw box (corners and box_edge_samples points per side); NaN if any of them
  // is outside the valid field. Without distortion, the box itself.
  Box<T> undistort_box(const Box<T>& box) const noexcept {
    if (!box.well_formed()) return nan_box();
    if (distortion.is_identity()) return box;
    return edge_preimages(box).hull(*this);
  }

  // box_bearing of the raw box moved by -shift, 0 and +shift px along u, and
  // the unmoved box's undistort_box, undistorting its edge points once. A move
  // of (shift, 0) moves every edge point's preimage; the moved hull's u-extent
  // is attained by the points whose preimages lie near the unmoved extremes
  // (within twice the extreme's own displacement), whose moved preimages start
  // Newton's method from the unmoved ones (Distortion::undistort_near).
  BoxBearings<T> box_bearings(const Box<T>& box, T shift) const noexcept {
    const Box<T> minus{box.x1 - shift, box.y1, box.x2 - shift, box.y2},
        plus{box.x1 + shift, box.y1, box.x2 + shift, box.y2};
    if (!box.well_formed() || distortion.is_identity()) {
      return {undistort_box(box), box_bearing(minus), box_bearing(box), box_bearing(plus)};
    }
    const EdgePreimages edges = edge_preimages(box);
    const Box<T> ideal = edges.hull(*this);
    if (!ideal.well_formed()) return {ideal, nan_v<T>, nan_v<T>, nan_v<T>};
    const MovedExtremes moved = moved_extremes(edges, shift / fx);  // the move in normalised coordinates
    return {ideal, std::atan((moved.x[0] + moved.x[1]) / T(2)), ideal_box_bearing(ideal),
            std::atan((moved.x[2] + moved.x[3]) / T(2))};
  }

  // The raw bottom-centre pixel ((x1 + x2)/2, y2), where an upright object meets
  // the ground, undistorted on its own (ideal pixels).
  Point2<T> foot_point(const Box<T>& box) const noexcept { return undistort_pixel(box.center_x(), box.y2); }

  // Bearing of the centre of the undistorted box; NaN for an inverted or non-finite box.
  T box_bearing(const Box<T>& box) const noexcept {
    if (!box.well_formed()) return nan_v<T>;
    if (distortion.is_identity()) return bearing(box.center_x());
    return ideal_box_bearing(undistort_box(box));
  }

  // Bearing of the centre of an ideal box (undistort_box's result); NaN for an inverted or non-finite one.
  T ideal_box_bearing(const Box<T>& ideal) const noexcept {
    return ideal.well_formed() ? std::atan((ideal.center_x() - cx) / fx) : nan_v<T>;
  }

  // The ray (z = 1) through the centre of the undistorted box.
  Point3<T> box_ray(const Box<T>& box) const noexcept {
    if (distortion.is_identity()) return ray(box.center_x(), box.center_y());
    return ideal_box_ray(undistort_box(box));
  }

  // The ray (z = 1) through the centre of an ideal box (undistort_box's
  // result); NaN for an inverted or non-finite one.
  Point3<T> ideal_box_ray(const Box<T>& ideal) const noexcept {
    if (!ideal.well_formed()) return {nan_v<T>, nan_v<T>, nan_v<T>};
    const Normalized<T> n = ideal_normalized(ideal.center_x(), ideal.center_y());
    return {n.x, n.y, T(1)};
  }

  // Full field of view across [0, width] of ideal pixels, allowing an
  // off-centre principal point.
  T hfov() const noexcept { return std::atan(cx / fx) + std::atan((width - cx) / fx); }
  T vfov() const noexcept { return std::atan(cy / fy) + std::atan((height - cy) / fy); }

  // The ray through raw pixel (u, v) with z = 1, as ROS C++ image_geometry returns it.
  Point3<T> ray(T u, T v) const noexcept {
    const Normalized<T> n = normalized(u, v);
    return {n.x, n.y, T(1)};
  }

  // The unit ray through raw pixel (u, v), as ROS Python image_geometry returns it.
  Point3<T> unit_ray(T u, T v) const noexcept {
    const Point3<T> r = ray(u, v);
    const T norm = std::sqrt(r.x * r.x + r.y * r.y + T(1));
    return {r.x / norm, r.y / norm, T(1) / norm};
  }

  // Raw pixel of a camera-frame point (through the lens); NaN unless z > 0, the
  // point is finite and, with distortion, inside the model's valid field.
  Point2<T> project(const Point3<T>& p) const noexcept {
    if (!(p.z > T(0)) || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      return {nan_v<T>, nan_v<T>};
    }
    const Normalized<T> n{p.x / p.z, p.y / p.z};
    if (!std::isfinite(n.x) || !std::isfinite(n.y) || !distortion.in_field(n)) return {nan_v<T>, nan_v<T>};
    const Normalized<T> d = distortion.distort(n);
    const Point2<T> uv{fx * d.x + cx, fy * d.y + cy};  // overflows only as z -> 0
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return {nan_v<T>, nan_v<T>};
    return uv;
  }

  // The camera-frame point at z-depth `depth` (not range) on the ray through raw
  // pixel (u, v); NaN unless depth is finite and > 0.
  Point3<T> deproject(T u, T v, T depth) const noexcept {
    if (!is_positive_finite(depth)) return {nan_v<T>, nan_v<T>, nan_v<T>};
    const Point3<T> r = ray(u, v);
    return {finite_or_nan(r.x * depth), finite_or_nan(r.y * depth), depth};
  }

 private:
  static Box<T> nan_box() noexcept { return {nan_v<T>, nan_v<T>, nan_v<T>, nan_v<T>}; }

  // The axis-aligned hull of ideal pixels; NaN once any of them is not finite.
  struct Hull {
    Box<T> hull{std::numeric_limits<T>::infinity(), std::numeric_limits<T>::infinity(),
                -std::numeric_limits<T>::infinity(), -std::numeric_limits<T>::infinity()};
    bool finite = true;
    void add(const Point2<T>& p) noexcept {
      finite = finite && std::isfinite(p.x) && std::isfinite(p.y);
      hull = {std::fmin(hull.x1, p.x), std::fmin(hull.y1, p.y), std::fmax(hull.x2, p.x), std::fmax(hull.y2, p.y)};
    }
    Box<T> box() const noexcept { return finite ? hull : nan_box(); }
  };

  // A raw box's edge points (normalised, before undistortion) and their preimages.
  struct EdgePreimages {
    static constexpr int capacity = 4 * (box_edge_samples - 1);
    Normalized<T> raw[capacity], pre[capacity];
    int count = 0;

    // The axis-aligned hull of the preimages in ideal pixels; NaN if any is.
    Box<T> hull(const PinholeCamera& camera) const noexcept {
      Hull h;
      for (int i = 0; i < count; ++i) h.add(camera.ideal_pixel(pre[i]));
      return h.box();
    }
  };

  // The edge points of a raw box and their preimages. The corners are
  // undistorted first; the other points then together, each from the point
  // between its side's corners' preimages (the side bows only a little, so a
  // few Newton steps remain).
  EdgePreimages edge_preimages(const Box<T>& box) const noexcept {
    EdgePreimages e;
    for_each_edge_point(box, [&](T u, T v) { e.raw[e.count++] = ideal_normalized(u, v); });
    constexpr int inner = 4 * (box_edge_samples - 2);  // raw[2, 2 + inner): top, bottom, left, right at each step
    const Normalized<T> corner_raw[4] = {e.raw[0], e.raw[1], e.raw[inner + 2], e.raw[inner + 3]};
    Undistorted<T> corner[4];  // (x1, y1), (x1, y2), (x2, y1), (x2, y2)
    distortion.undistort_all(corner_raw, corner, 4);
    const auto between = [&](int a, int b, T f) {
      const Normalized<T> p = corner[a].point, q = corner[b].point;
      return Normalized<T>{p.x + f * (q.x - p.x), p.y + f * (q.y - p.y)};
    };
    Normalized<T> near[inner];
    for (int i = 1; i < box_edge_samples - 1; ++i) {
      const T f = static_cast<T>(i) / static_cast<T>(box_edge_samples - 1);
      Normalized<T>* at = near + 4 * (i - 1);
      at[0] = between(0, 2, f), at[1] = between(1, 3, f), at[2] = between(0, 1, f), at[3] = between(2, 3, f);
    }
    Undistorted<T> pre[inner];
    distortion.undistort_all_near(e.raw + 2, near, pre, static_cast<std::size_t>(inner));
    e.pre[0] = corner[0].point, e.pre[1] = corner[1].point;
    e.pre[inner + 2] = corner[2].point, e.pre[inner + 3] = corner[3].point;
    for (int i = 0; i < inner; ++i) e.pre[i + 2] = pre[i].point;
    return e;
  }

  // The hull's extreme x after the raw box moves by `step` along x
  // (normalised), for the four moves: x[0] lowest and x[1] highest for -step,
  // x[2] and x[3] for +step. The point whose preimage is the unmoved extreme is
  // moved first; the extreme is then the most extreme moved x among it and the
  // points whose preimages lie within twice its displacement of it.
  struct MovedExtremes {
    T x[4];
  };

  MovedExtremes moved_extremes(const EdgePreimages& e, T step) const noexcept {
    int low = 0, high = 0;
    for (int i = 1; i < e.count; ++i) {
      low = e.pre[i].x < e.pre[low].x ? i : low;
      high = e.pre[i].x > e.pre[high].x ? i : high;
    }
    const int extreme[4] = {low, high, low, high};
    const T sign[4] = {T(-1), T(1), T(-1), T(1)}, move[4] = {-step, -step, step, step};
    MovedPoints batch;
    for (int m = 0; m < 4; ++m) batch.add(e, extreme[m], move[m], m);
    MovedExtremes out{};
    batch.undistort(distortion, [&](int m, T x) { out.x[m] = x; });
    T margin[4];
    for (int m = 0; m < 4; ++m) margin[m] = T(2) * std::fabs(out.x[m] - e.pre[extreme[m]].x);
    const auto keep = [&](int m, T x) { out.x[m] = sign[m] * x > sign[m] * out.x[m] || std::isnan(x) ? x : out.x[m]; };
    batch.count = 0;
    for (int m = 0; m < 4; ++m) {
      const T at = e.pre[extreme[m]].x;
      for (int i = 0; i < e.count; ++i) {
        if (i == extreme[m] || !(sign[m] * (at - e.pre[i].x) <= margin[m])) continue;
        if (batch.count == MovedPoints::capacity) batch.undistort(distortion, keep), batch.count = 0;
        batch.add(e, i, move[m], m);
      }
    }
    batch.undistort(distortion, keep);
    return out;
  }

  // Edge points moved along x, undistorted together from their unmoved preimages.
  struct MovedPoints {
    static constexpr int capacity = EdgePreimages::capacity;
    Normalized<T> raw[capacity], near[capacity];
    int tag[capacity];
    int count = 0;

    void add(const EdgePreimages& e, int i, T step, int t) noexcept {
      raw[count] = {e.raw[i].x + step, e.raw[i].y}, near[count] = e.pre[i], tag[count++] = t;
    }
    // Calls visit(tag, moved x) for each point, in the order added.
    template <class Visit>
    void undistort(const Distortion<T>& d, Visit&& visit) const noexcept {
      Undistorted<T> moved[capacity];
      d.undistort_all_near(raw, near, moved, static_cast<std::size_t>(count));
      for (int c = 0; c < count; ++c) visit(tag[c], moved[c].point.x);
    }
  };

  // Calls visit(u, v) once for each of the raw box's 4 * (box_edge_samples - 1)
  // edge points: box_edge_samples per side, corners included (the top and
  // bottom rows visit them; the sides only their inner points). The order,
  // which edge_preimages relies on: (x1, y1), (x1, y2), then at each inner
  // step the top, bottom, left and right points, then (x2, y1), (x2, y2).
  template <class Visit>
  static void for_each_edge_point(const Box<T>& box, Visit&& visit) noexcept {
    for (int i = 0; i < box_edge_samples; ++i) {
      const T f = static_cast<T>(i) / static_cast<T>(box_edge_samples - 1);
      const T u = box.x1 + f * (box.x2 - box.x1), v = box.y1 + f * (box.y2 - box.y1);
      visit(u, box.y1), visit(u, box.y2);
      if (i > 0 && i < box_edge_samples - 1) visit(box.x1, v), visit(box.x2, v);
    }
  }
};

// The base-frame point at z-depth `depth` (optical frame) on the ray through
// pixel (u, v) of either camera: optical -> body -> the mount's pose.
template <class Camera, class T>
Point3<T> pixel_to_base(const Camera& camera, T u, T v, T depth) noexcept {
  const Point3<T> r = camera.ray(u, v);
  return camera.mount.to_base(optical_to_body(Point3<T>{r.x * depth, r.y * depth, depth}));
}

// The base-frame point at z-depth `depth` on the ray through a box's centre
// (the undistorted box's, for a camera with distortion).
template <class Camera, class T>
Point3<T> box_to_base(const Camera& camera, const Box<T>& box, T depth) noexcept {
  const Point3<T> r = camera.box_ray(box);
  return camera.mount.to_base(optical_to_body(Point3<T>{r.x * depth, r.y * depth, depth}));
}

// The base-frame direction of the ray through pixel (u, v) (not normalised).
template <class Camera, class T>
Point3<T> pixel_ray_in_base(const Camera& camera, T u, T v) noexcept {
  return camera.mount.rotate(optical_to_body(camera.ray(u, v)));
}

// Where the ray through pixel (u, v) meets the ground plane z = 0 of the base
// frame (the geometric form of the FPV-to-BEV paper's inverse pixel projection).
// NaN unless the camera is above the ground and the ray points below the
// horizon by at least `min_depression` (radians): a ray at or above the horizon
// never gives a negative or an unbounded range.
template <class Camera, class T>
Point3<T> ground_point(const Camera& camera, T u, T v, T min_depression) noexcept {
  const Point3<T> d = pixel_ray_in_base(camera, u, v);
  const T length = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  const T height = camera.mount.z;
  if (!(height > T(0)) || !(-d.z >= length * std::sin(min_depression)) || !(d.z < T(0))) {
    return {nan_v<T>, nan_v<T>, nan_v<T>};
  }
  const T s = height / -d.z;
  return {camera.mount.x + s * d.x, camera.mount.y + s * d.y, T(0)};
}

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
