"""box_depth against the per-box numpy loop users write, in the same run.

Workload (issue 3): a 1920x1080 float32 depth map with 5 % zero holes and 100
boxes from 40x80 to 400x700 px (about 9 Mpx in all), plus a uint8 grayscale map
for the mode. Baselines: np.median / mean / percentile of d[y1:y2, x1:x2][valid]
per box, np.bincount for the uint8 mode, and cv2.mean with a mask when OpenCV is
installed. Prints Mpx/s and the ratio numpy time / rangefuse time.
"""

from __future__ import annotations

import numpy as np
from timing import best_time

import rangefuse as rf

RNG = np.random.default_rng(42)
HEIGHT, WIDTH = 1080, 1920


def workload():
    depth = RNG.gamma(6.0, 1.5, (HEIGHT, WIDTH)).astype(np.float32)
    depth[RNG.random(depth.shape) < 0.05] = 0
    gray = RNG.integers(0, 256, (HEIGHT, WIDTH)).astype(np.uint8)
    w = RNG.uniform(40, 400, 100)
    h = RNG.uniform(80, 700, 100)
    x1 = RNG.uniform(0, WIDTH - w)
    y1 = RNG.uniform(0, HEIGHT - h)
    boxes = np.round(np.column_stack([x1, y1, x1 + w, y1 + h]))
    return depth, gray, boxes


def slices(boxes):
    return [(int(y1), int(y2), int(x1), int(x2)) for x1, y1, x2, y2 in boxes]


def numpy_loop(depth, boxes, reduce):
    out = np.empty(len(boxes))
    for i, (y1, y2, x1, x2) in enumerate(slices(boxes)):
        region = depth[y1:y2, x1:x2]
        valid = region[np.isfinite(region) & (region > 0)]
        out[i] = reduce(valid) if valid.size else np.nan
    return out


def numpy_mode(gray, boxes):
    out = np.empty(len(boxes))
    for i, (y1, y2, x1, x2) in enumerate(slices(boxes)):
        region = gray[y1:y2, x1:x2]
        counts = np.bincount(region[region > 0], minlength=256)
        out[i] = np.argmax(counts)
    return out


def cv2_mean(depth, boxes):
    import cv2

    out = np.empty(len(boxes))
    for i, (y1, y2, x1, x2) in enumerate(slices(boxes)):
        region = depth[y1:y2, x1:x2]
        mask = (region > 0).astype(np.uint8)
        out[i] = cv2.mean(region, mask=mask)[0]
    return out


def row(name, pixels, t_rf, t_base, baseline):
    rate = pixels / t_rf / 1e6
    ours = f"rangefuse {t_rf * 1e3:8.2f} ms {rate:8.0f} Mpx/s"
    print(f"{name:<12} {ours} | {baseline:<22} {t_base * 1e3:8.2f} ms  ratio {t_base / t_rf:6.1f}x")


def main():
    depth, gray, boxes = workload()
    pixels = float(((boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])).sum())
    print(f"rangefuse {rf.__version__}, numpy {np.__version__}: {len(boxes)} boxes, {pixels / 1e6:.2f} Mpx/call")
    cases = [
        ("median", {}, np.median),
        ("percentile", {"q": 90.0}, lambda v: np.percentile(v, 90.0)),
        ("mean", {}, np.mean),
    ]
    for stat, kw, reduce in cases:
        ours = rf.box_depth(depth, boxes, stat, **kw)
        theirs = numpy_loop(depth, boxes, reduce)
        np.testing.assert_allclose(ours, theirs, rtol=1e-5)
        t_rf = best_time(lambda stat=stat, kw=kw: rf.box_depth(depth, boxes, stat, **kw))
        t_np = best_time(lambda reduce=reduce: numpy_loop(depth, boxes, reduce))
        row(stat, pixels, t_rf, t_np, f"numpy np.{stat}")
    try:
        import cv2  # noqa: F401

        np.testing.assert_allclose(rf.box_depth(depth, boxes, "mean"), cv2_mean(depth, boxes), rtol=1e-5)
        row("mean", pixels, best_time(lambda: rf.box_depth(depth, boxes, "mean")),
            best_time(lambda: cv2_mean(depth, boxes)), "cv2.mean(mask=)")  # fmt: skip
    except ImportError:
        print("mean vs cv2.mean skipped: pip install opencv-python-headless")
    flat = np.ascontiguousarray(depth.reshape(-1)[: int(pixels)])
    t_sum = best_time(lambda: flat.sum())
    t_mean = best_time(lambda: rf.box_depth(depth, boxes, "mean"))
    print(f"{'mean':<12} rangefuse {pixels / t_mean / 1e6:8.0f} Mpx/s vs numpy contiguous .sum() "
          f"{pixels / t_sum / 1e6:8.0f} Mpx/s: {t_sum / t_mean:.2f} of its throughput")  # fmt: skip
    np.testing.assert_array_equal(rf.box_depth(gray, boxes, "mode"), numpy_mode(gray, boxes))
    row("mode uint8", pixels, best_time(lambda: rf.box_depth(gray, boxes, "mode")),
        best_time(lambda: numpy_mode(gray, boxes)), "np.bincount")  # fmt: skip


if __name__ == "__main__":
    main()
