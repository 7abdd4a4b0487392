"""Geometry throughput against the numpy code users write, measured in the same run.

Workloads: bearings and ground positions of 1e6 boxes (pinhole camera,
triangle-similarity depth, REP-103 x/y), a 1000 x 1000 IoU matrix, 2D LIDAR
work on 1080-beam scans (projection to points, 100 nearest-in-sector queries),
and the undistortion of 100,000 raw pixels of a 1080p lens against OpenCV's
cv2.undistortPointsIter iterated to convergence (its default cv2.undistortPoints
stops after 5 fixed-point steps, 0.1 px short at this lens's corners).
Baselines are the vectorised numpy a competent user writes (one array
expression over all boxes, or over all scans at once). Prints the best of
several repeats and the ratio numpy time / rangefuse time; these paths run on
one thread, so the 1-thread and all-thread columns agree.
"""

from __future__ import annotations

import numpy as np
from timing import compare, header

import rangefuse as rf

RNG = np.random.default_rng(0)


def report(name, rangefuse_fn, numpy_fn, check):
    check(rangefuse_fn(), numpy_fn())
    compare(name, lambda threads: rangefuse_fn(), numpy_fn, "numpy")


def allclose(a, b):
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=1e-12, equal_nan=True)


def bench_boxes_to_ground(n=1_000_000):
    camera = rf.PinholeCamera.from_fov(1920, 1080, 70)
    x1 = RNG.uniform(0, 1800, n)
    y1 = RNG.uniform(0, 700, n)
    boxes = np.column_stack([x1, y1, x1 + RNG.uniform(10, 120, n), y1 + RNG.uniform(40, 380, n)])
    fx, fy, cx = camera.fx, camera.fy, camera.cx

    def with_rangefuse():
        # the library's path: size-prior z-depth, then the box centre's ray at that
        # depth in the REP-103 base frame (camera.mount), x forward and y left
        depth = rf.distance_from_size(fy, 1.7, boxes[:, 3] - boxes[:, 1])
        ground = camera.box_to_base(boxes, depth)
        return ground[:, 0], ground[:, 1]

    def with_polar_calls():
        # the same through the polar helpers, one call per step (scalar libm atan, sin, cos)
        depth = rf.distance_from_size(fy, 1.7, boxes[:, 3] - boxes[:, 1])
        bearing = camera.box_bearing(boxes)
        return rf.bev_from_camera(depth / np.cos(bearing), bearing)

    def with_numpy():
        # the paper's steps as vectorised numpy: bearing, slant range, polar -> REP-103
        depth = fy * 1.7 / (boxes[:, 3] - boxes[:, 1])
        bearing = np.arctan(((boxes[:, 0] + boxes[:, 2]) / 2 - cx) / fx)
        slant = depth / np.cos(bearing)
        return slant * np.cos(bearing), -slant * np.sin(bearing)

    def with_numpy_without_trig():
        # what a user who simplifies the trigonometry writes: x = Z, y = -Z (u - cx) / fx
        depth = fy * 1.7 / (boxes[:, 3] - boxes[:, 1])
        return depth, -depth * (((boxes[:, 0] + boxes[:, 2]) / 2 - cx) / fx)

    report(f"boxes -> ground x, y ({n:.0e} boxes)", with_rangefuse, with_numpy, allclose)
    report("  the same vs numpy without trig", with_rangefuse, with_numpy_without_trig, allclose)
    report("  via box_bearing + bev_from_camera", with_polar_calls, with_numpy, allclose)


def bench_iou(n=1000):
    def boxes():
        lo = RNG.uniform(0, 1000, (n, 2))
        return np.hstack([lo, lo + RNG.uniform(5, 200, (n, 2))])

    a, b = boxes(), boxes()

    def with_numpy():
        area_a = (a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1])
        area_b = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
        wh = np.clip(np.minimum(a[:, None, 2:], b[None, :, 2:]) - np.maximum(a[:, None, :2], b[None, :, :2]), 0, None)
        inter = wh[..., 0] * wh[..., 1]
        return inter / (area_a[:, None] + area_b[None, :] - inter)

    report(f"iou matrix ({n} x {n})", lambda: rf.iou(a, b), with_numpy, lambda x, y: allclose([x], [y]))


def bench_scan(scans=200, sectors=100):
    ranges = RNG.uniform(0.05, 40, (scans, 1080))
    ranges[RNG.random(ranges.shape) < 0.05] = np.nan
    angle_min, inc = np.radians(-134.75), np.radians(0.25)
    angles = angle_min + np.arange(1080) * inc

    def project_rangefuse():
        return [rf.LaserScan(r, angle_min, inc, 0.1, 30.0).to_cartesian()[0] for r in ranges]

    cos, sin = np.cos(angles), np.sin(angles)

    def project_numpy():
        # Vectorised over all scans at once, with ROS's range_min <= r < range_max.
        valid = np.isfinite(ranges) & (ranges >= 0.1) & (ranges < 30.0)
        pts = np.stack([ranges * cos, ranges * sin], axis=-1)
        pts[~valid] = np.nan
        return list(pts)

    report(f"scan -> points ({scans} x 1080 beams)", project_rangefuse, project_numpy, allclose)

    lo = RNG.uniform(-2.3, 2.0, sectors)
    hi = lo + RNG.uniform(0.02, 0.3, sectors)
    scan = rf.LaserScan(ranges[0], angle_min, inc, 0.1, 30.0)
    r0 = ranges[0]
    valid0 = np.isfinite(r0) & (r0 >= 0.1) & (r0 < 30.0)

    def sector_numpy():
        out = np.full(sectors, np.nan)
        for i in range(sectors):
            inside = valid0 & (angles >= lo[i]) & (angles <= hi[i])
            if inside.any():
                out[i] = r0[inside].min()
        return out

    report(
        f"nearest_in_sector ({sectors} sectors)",
        lambda: scan.nearest_in_sector(lo, hi)[0],
        sector_numpy,
        lambda x, y: allclose([x], [y]),
    )


def bench_undistort(n=100_000):
    try:
        import cv2
    except ImportError:
        print("undistort_points: OpenCV not installed, skipped")
        return
    dist = np.array([-0.28, 0.07, 1e-4, -2e-4, 0.0])
    fx = 960 / np.tan(np.radians(35))
    camera = rf.PinholeCamera(fx, fx, 960.0, 540.0, 1920, 1080, dist=dist)
    uv = RNG.uniform([0, 0], [1920, 1080], (n, 2))
    k = np.array([[fx, 0, 959.5], [0, fx, 539.5], [0, 0, 1]])  # OpenCV's pixel centres sit at integers
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 500, 1e-16)

    def with_opencv():
        shifted = (uv - 0.5).reshape(-1, 1, 2)
        return cv2.undistortPointsIter(shifted, k, dist, None, k, criteria).reshape(-1, 2) + 0.5

    def with_rangefuse(threads):  # one thread: the path is serial
        return camera.undistort_points(uv)

    np.testing.assert_allclose(with_rangefuse(1), with_opencv(), atol=1e-6)  # px
    compare(f"undistort_points ({n} px)", with_rangefuse, with_opencv, "cv2.undistortPointsIter")


if __name__ == "__main__":
    print(f"rangefuse {rf.__version__}, numpy {np.__version__}; {header()}")
    bench_boxes_to_ground()
    bench_iou()
    bench_scan()
    bench_undistort()
