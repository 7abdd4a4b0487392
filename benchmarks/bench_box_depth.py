"""box_depth against the per-box numpy loop users write, in the same run.

Workload (issue 3): a 1920x1080 float32 depth map with 5 % zero holes and 100
boxes from 40x80 to 400x700 px (about 9 Mpx in all), plus a uint8 grayscale map
for the mode. Baselines: np.median / mean / percentile of d[y1:y2, x1:x2][valid]
per box, np.bincount for the uint8 mode, and cv2.mean with a mask when OpenCV is
installed. Prints the ratio numpy time / rangefuse time on 1 thread and on all
threads (the count is printed), rangefuse's Mpx/s, the instruction set of its
kernels (rf.isa(); RANGEFUSE_ISA pins one) and this machine's read bandwidth,
measured here, as the physical limit of a pass over float32 pixels.
"""

from __future__ import annotations

import numpy as np
from timing import best_time, compare, header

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


def read_bandwidth() -> float:
    """Bytes per second one core reads: numpy's SIMD sum over 512 MB, far beyond every cache."""
    big = np.ones(1 << 27, np.float32)
    return big.nbytes / best_time(lambda: big.sum(), repeats=5)


def row(name, pixels, ours, baseline, baseline_name, limit=None):
    times = compare(name, ours, baseline, baseline_name, width=12)
    text = f"{'':<12} {pixels / times['one'] / 1e6:8.0f} Mpx/s on 1 thread, {pixels / times['all'] / 1e6:8.0f} on all"
    if limit:
        text += f"; the read bandwidth allows {limit / 1e6:.0f} Mpx/s per pass on 1 core"
    print(text)


def main():
    depth, gray, boxes = workload()
    pixels = float(((boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])).sum())
    print(f"rangefuse {rf.__version__}, numpy {np.__version__}: {len(boxes)} boxes, {pixels / 1e6:.2f} Mpx/call")
    print(f"kernels: {rf.isa()} (this CPU runs {', '.join(rf.available_isas())})")
    bandwidth = read_bandwidth()
    limit = bandwidth / 4  # float32 pixels per second
    print(f"read bandwidth, 1 core: {bandwidth / 1e9:.1f} GB/s = {limit / 1e6:.0f} Mpx/s of float32")
    print(header())
    exact = depth.astype(np.float64)  # numpy's float32 median rounds the middle pair's mean; in float64 it is exact
    for stat, reduce in (("median", np.median), ("percentile", lambda v: np.percentile(v, 90.0))):
        kw = {"q": 90.0} if stat == "percentile" else {}
        np.testing.assert_array_equal(rf.box_depth(depth, boxes, stat, **kw), numpy_loop(exact, boxes, reduce))
    cases = [
        ("median", {}, np.median),
        ("percentile", {"q": 90.0}, lambda v: np.percentile(v, 90.0)),
        ("mean", {}, np.mean),
    ]
    for stat, kw, reduce in cases:
        for threads in (1, 2):
            ours = rf.box_depth(depth, boxes, stat, threads=threads, **kw)
            np.testing.assert_allclose(ours, numpy_loop(depth, boxes, reduce), rtol=1e-5)
        row(
            stat,
            pixels,
            lambda threads, stat=stat, kw=kw: rf.box_depth(depth, boxes, stat, threads=threads, **kw),
            lambda reduce=reduce: numpy_loop(depth, boxes, reduce),
            f"numpy np.{stat} loop",
            limit,
        )
    try:
        import cv2  # noqa: F401

        np.testing.assert_allclose(rf.box_depth(depth, boxes, "mean"), cv2_mean(depth, boxes), rtol=1e-5)
        row("mean", pixels, lambda threads: rf.box_depth(depth, boxes, "mean", threads=threads),
            lambda: cv2_mean(depth, boxes), "cv2.mean(mask=) loop")  # fmt: skip
    except ImportError:
        print("mean vs cv2.mean skipped: pip install opencv-python-headless")
    flat = np.resize(depth.reshape(-1), int(pixels))  # contiguous, as many pixels as the boxes hold
    t_sum = best_time(lambda: flat.sum())
    t_mean = best_time(lambda: rf.box_depth(depth, boxes, "mean", threads=1))
    print(f"{'mean':<12} rangefuse 1 thread {pixels / t_mean / 1e6:8.0f} Mpx/s vs numpy contiguous .sum() "
          f"{pixels / t_sum / 1e6:8.0f} Mpx/s: {t_sum / t_mean:.2f} of its throughput")  # fmt: skip
    np.testing.assert_array_equal(rf.box_depth(gray, boxes, "mode"), numpy_mode(gray, boxes))
    row("mode uint8", pixels, lambda threads: rf.box_depth(gray, boxes, "mode", threads=threads),
        lambda: numpy_mode(gray, boxes), "np.bincount loop")  # fmt: skip


if __name__ == "__main__":
    main()
