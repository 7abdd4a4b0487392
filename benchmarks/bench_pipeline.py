"""Per-frame pipeline cost against a straightforward numpy + scipy pipeline, in the same run.

Workload (issue 5): 100 detections per frame on a 1920x1080 float32 depth map
with 5 % holes; median depth per box (of its centred half, DepthMap's default
region), bearings, ground positions with their covariances and a Kalman
tracker update, in one compiled call per frame
(Pipeline(..., tracker=Tracker())); then the same with a Fusion of the size
prior and the depth map. The depth is either painted flat per box or, as a stereo or RGB-D map
is, noisy (2 % multiplicative noise on every pixel, a noisy floor behind).
The baseline does the same with a per-box np.median loop, np.arctan and
scipy's linear_sum_assignment. Timed on 1 thread and on all threads (the
count is printed); also prints the frame's median box_depth alone (the rest
of the compiled call is the noise models' spread, the fusion and the
tracker) and the Python side of a frame: its time outside the one compiled
call (Detections, the rangers' parameters, Observations). Also the two-step
path users write (``obs = pipeline.process(...)``, then ``tracker.update(obs)``)
and a distorted, mounted camera's frame time against the plain camera's.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.optimize import linear_sum_assignment

import rangefuse as rf

RNG = np.random.default_rng(3)
WIDTH, HEIGHT, PEOPLE, FRAMES = 1920, 1080, 100, 20
CAMERA = rf.PinholeCamera.from_fov(WIDTH, HEIGHT, 70)
ROI = rf.DepthMap().roi  # the centred part of each box DepthMap reads, by default


def grid_scene(frame):
    """100 small people in a 10 x 10 grid of image cells (z 4-24 m), drifting a little per frame."""
    cols, rows = np.meshgrid(np.arange(10), np.arange(10))
    cell_w, cell_h = WIDTH / 10, HEIGHT / 10
    z = 4 + (cols + 10 * rows).ravel() * 0.2 + 0.02 * frame
    height = np.minimum(CAMERA.fy * 1.7 / z, 0.95 * cell_h)
    width = 0.45 * height
    cx = (cols.ravel() + 0.5) * cell_w + 5 * np.sin(frame / 5 + np.arange(PEOPLE))
    cy = (rows.ravel() + 0.5) * cell_h
    boxes = np.round(np.column_stack([cx - width / 2, cy - height / 2, cx + width / 2, cy + height / 2]))
    return boxes, paint(boxes, z)


SIZES = np.random.default_rng(11)
BOX_W, BOX_H = SIZES.uniform(40, 400, PEOPLE), SIZES.uniform(80, 700, PEOPLE)
BOX_X, BOX_Y = SIZES.uniform(0, WIDTH - BOX_W), SIZES.uniform(0, HEIGHT - BOX_H)


def box_depth_scene(frame):
    """Issue 3's box sizes: 100 boxes from 40x80 to 400x700 px (about 9 Mpx), drifting 2 px per frame."""
    x1 = np.clip(BOX_X + 2 * frame, 0, WIDTH - BOX_W)
    boxes = np.round(np.column_stack([x1, BOX_Y, x1 + BOX_W, BOX_Y + BOX_H]))
    z = CAMERA.fy * 1.7 / BOX_H
    return boxes, paint(boxes, z)


NOISY = False  # set per scene by main()


def paint(boxes, z):
    """The boxes' z-depth over a 50 m background, far first so near boxes occlude; 5 % zero holes.

    With NOISY, every pixel carries 2 % multiplicative noise (the boxes) or lies on a
    noisy ground ramp (the background), so no box region is flat.
    """
    if NOISY:
        rows = np.linspace(8.0, 60.0, HEIGHT, dtype=np.float32)[::-1, None]
        depth = rows * (1 + 0.05 * RNG.standard_normal((HEIGHT, WIDTH), dtype=np.float32))
    else:
        depth = np.full((HEIGHT, WIDTH), 50.0, np.float32)
    for k in np.argsort(-z):
        x1, y1, x2, y2 = boxes[k].astype(int)
        region = depth[y1:y2, x1:x2]
        noise = 1 + 0.02 * RNG.standard_normal(region.shape, dtype=np.float32) if NOISY else 1
        depth[y1:y2, x1:x2] = z[k] * noise
    depth[RNG.random(depth.shape) < 0.05] = 0
    return depth


def central_pixels(boxes, roi):
    """(col0, row0, col1, row1) of the pixels whose centres lie in each box's centred roi (DepthMap's region)."""
    centre, half = (boxes[:, :2] + boxes[:, 2:]) / 2, (boxes[:, 2:] - boxes[:, :2]) * roi / 2
    region = np.hstack([centre - half, centre + half])
    return np.clip(np.ceil(region - 0.5), 0, [WIDTH, HEIGHT, WIDTH, HEIGHT]).astype(int)


def numpy_frame(boxes, depth, state):
    values = np.empty(len(boxes))
    for i, (x1, y1, x2, y2) in enumerate(central_pixels(boxes, ROI)):
        region = depth[y1:y2, x1:x2]
        valid = region[np.isfinite(region) & (region > 0)]
        values[i] = np.median(valid) if valid.size else np.nan
    bearing = np.arctan(((boxes[:, 0] + boxes[:, 2]) / 2 - CAMERA.cx) / CAMERA.fx)
    xy = np.column_stack([values, -values * np.tan(bearing)])
    if state:
        last = state["xy"]
        cost = np.linalg.norm(xy[:, None] - last[None], axis=2)
        rows, cols = linear_sum_assignment(np.where(cost < 0.5, cost, 1e12))
        state["velocity"] = xy[rows] - last[cols]
    state["xy"] = xy
    return xy


def time_rangefuse(frames, threads, fused=False):
    """Median frame times of the whole pipeline (one compiled call) and of its box_depth alone, each in its own pass
    over the frames, so both read maps equally cold."""
    depth_map = rf.DepthMap("median", threads=threads)
    ranger = rf.Fusion([rf.SizePrior(1.7), depth_map]) if fused else depth_map
    pipeline = rf.Pipeline(CAMERA, ranger, tracker=rf.Tracker(max_distance=0.5))
    ours, core, call = np.zeros(FRAMES), np.zeros(FRAMES), np.zeros(FRAMES)
    for f, (boxes, depth) in enumerate(frames):
        start = time.perf_counter()
        pipeline.process(detections=boxes, depth=depth, t=f * 0.1)
        ours[f] = time.perf_counter() - start
    for f, (boxes, depth) in enumerate(frames):
        start = time.perf_counter()
        rf.box_depth(depth, boxes, "median", roi=ROI, threads=threads)
        core[f] = time.perf_counter() - start
    frame_call = rf.pipeline._process_frame
    timed = {}

    def timed_call(*args):
        start = time.perf_counter()
        out = frame_call(*args)
        timed["call"] = time.perf_counter() - start
        return out

    rf.pipeline._process_frame = timed_call
    try:
        for f, (boxes, depth) in enumerate(frames):
            start = time.perf_counter()
            pipeline.process(detections=boxes, depth=depth, t=(FRAMES + f) * 0.1)
            call[f] = (time.perf_counter() - start) - timed["call"]
    finally:
        rf.pipeline._process_frame = frame_call
    return np.median(ours), np.median(core), np.median(call), pipeline


def time_two_step(frames, threads):
    """Median frame time of the path written in two steps: obs = pipeline.process(...), then tracker.update(obs)."""
    pipeline = rf.Pipeline(CAMERA, rf.DepthMap("median", threads=threads))
    tracker = rf.Tracker(max_distance=0.5)
    times = np.zeros(FRAMES)
    for f, (boxes, depth) in enumerate(frames):
        start = time.perf_counter()
        tracker.update(pipeline.process(detections=boxes, depth=depth, t=f * 0.1))
        times[f] = time.perf_counter() - start
    return np.median(times)


# A real lens and mount: OpenCV-style radial-tangential distortion, 1.2 m up, 10 degrees down.
DISTORTED = rf.PinholeCamera(CAMERA.fx, CAMERA.fy, CAMERA.cx, CAMERA.cy, WIDTH, HEIGHT,
                             dist=[-0.28, 0.07, 1e-4, -2e-4, 0.0]).with_mount(rf.Mount(z=1.2, pitch=0.17))  # fmt: skip


def time_camera(frames, threads, camera):
    """Median one-call frame time (DepthMap + Tracker) through `camera`."""
    pipeline = rf.Pipeline(camera, rf.DepthMap("median", threads=threads), tracker=rf.Tracker(max_distance=0.5))
    times = np.zeros(FRAMES)
    for f, (boxes, depth) in enumerate(frames):
        start = time.perf_counter()
        pipeline.process(detections=boxes, depth=depth, t=f * 0.1)
        times[f] = time.perf_counter() - start
    return np.median(times)


def measure(scene):
    frames = [scene(f) for f in range(FRAMES)]
    many = rf.default_threads()
    timings = {threads: time_rangefuse(frames, threads) for threads in sorted({1, many})}
    fused = {threads: time_rangefuse(frames, threads, fused=True) for threads in sorted({1, many})}
    pipeline = rf.Pipeline(CAMERA, rf.DepthMap("median"))
    theirs = np.zeros(FRAMES)
    state: dict = {}
    for f, (boxes, depth) in enumerate(frames):
        start = time.perf_counter()
        xy = numpy_frame(boxes, depth, state)
        theirs[f] = time.perf_counter() - start
        np.testing.assert_allclose(pipeline.process(detections=boxes, depth=depth).xy, xy, rtol=1e-5)
    pixels = ROI**2 * float(np.mean([np.prod(b[:, 2:] - b[:, :2], axis=1).sum() for b, _ in frames]))
    t_np = np.median(theirs)
    print(f"{scene.__doc__.splitlines()[0]}{' Noisy depth.' if NOISY else ' Painted-flat depth.'}")
    print(f"  {PEOPLE} detections/frame on {WIDTH}x{HEIGHT} float32, {pixels / 1e6:.1f} Mpx read (DepthMap's roi), "
          f"median of {FRAMES} frames; numpy + scipy {t_np * 1e3:7.2f} ms/frame")  # fmt: skip
    for threads in sorted({1, many}):
        label = f"{threads} thread{'s' if threads > 1 else ' '}"
        two_step = time_two_step(frames, threads)
        plain, distorted = time_camera(frames, threads, CAMERA), time_camera(frames, threads, DISTORTED)
        print(f"  {label} two-step: process, then tracker.update {two_step * 1e3:6.2f} ms/frame ratio "
              f"{t_np / two_step:5.1f}x | a distorted, mounted camera {distorted / plain:4.2f}x the plain camera's "
              f"frame time ({distorted * 1e3:.2f} against {plain * 1e3:.2f} ms)")  # fmt: skip
    for title, results in (("DepthMap + Tracker", timings), ("Fusion(SizePrior, DepthMap) + Tracker", fused)):
        for threads, (t_rf, t_core, t_python, _) in results.items():
            label = f"{threads} thread{'s' if threads > 1 else ' '}"
            print(f"  {label} {title:38s} {t_rf * 1e3:6.2f} ms/frame ratio {t_np / t_rf:5.1f}x | its median "
                  f"box_depth alone {t_core * 1e3:5.2f} ms; Python side of the one-call frame "
                  f"{t_python * 1e6:4.0f} us")  # fmt: skip


def main():
    global NOISY
    print(f"rangefuse {rf.__version__}; threads: 1 and {rf.default_threads()} (all cores)")
    for noisy in (True, False):
        NOISY = noisy
        measure(box_depth_scene)
        measure(grid_scene)


if __name__ == "__main__":
    main()
