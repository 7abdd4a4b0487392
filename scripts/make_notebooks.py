"""Writes the example notebooks in examples/ from the cell sources below.

Run it after editing a notebook's cells here; the tests execute the notebooks.
"""

from __future__ import annotations

import pathlib

import nbformat

EXAMPLES = pathlib.Path(__file__).resolve().parent.parent / "examples"

WHICH_BOX_STATISTIC = [
    (
        "markdown",
        """# Which box statistic should give an object's depth?

A detector gives a box; a depth source gives a map. The object's depth is *some*
statistic of the map inside the box, and the papers disagree on which:
the **mode** (FPV-to-BEV paper, Algorithm 2), the **mean** (UGV thesis 3.3.4),
the **centre pixel** (Trajectories paper, Algorithm 2) and a **weighted
shrink-box** mean (Monodepth thesis eqs. 3.8-3.10). None of them publishes a
comparison. This notebook makes one on real data.

**Data.** The Middlebury *Aloe* stereo pair with its ground-truth disparity, as
shipped in OpenCV's samples (Debian: `apt-get install opencv-doc`).

**Method.**
1. Disparity from OpenCV's StereoSGBM, then depth with `rf.depth_from_disparity`.
   Middlebury's 2006 rig has f = 3740 px and b = 160 mm; we apply no disparity
   offset, so absolute depths are in a consistent but not calibrated metre scale.
   Ground truth goes through the same conversion.
2. "Objects" are the connected regions of the ground truth at similar disparity;
   each one's true depth is the median ground-truth depth of its own pixels.
3. Each object's box is its bounding box grown by 10 % on every side, as a
   detector's box is: it holds background and stereo holes as well as the object.
4. Every `rf.box_depth` statistic is computed on the SGBM depth inside each box
   and scored against the truth.""",
    ),
    (
        "code",
        """import cv2
import matplotlib.pyplot as plt
import numpy as np

import rangefuse as rf
from rangefuse.datasets import opencv_sample

left = cv2.imread(opencv_sample("aloeL.jpg"), cv2.IMREAD_GRAYSCALE)
right = cv2.imread(opencv_sample("aloeR.jpg"), cv2.IMREAD_GRAYSCALE)
gt_disparity = cv2.imread(opencv_sample("aloeGT.png"), cv2.IMREAD_UNCHANGED)  # uint8 px, 0 = unknown

sgbm = cv2.StereoSGBM_create(
    minDisparity=0, numDisparities=224, blockSize=5, P1=8 * 25, P2=32 * 25,
    uniquenessRatio=10, speckleWindowSize=100, speckleRange=2, mode=cv2.STEREO_SGBM_MODE_SGBM_3WAY,
)
disparity = sgbm.compute(left, right).astype(np.float32) / 16  # SGBM returns 16 x disparity; < 0 = invalid

FOCAL_PX, BASELINE_M = 3740.0, 0.160
depth = rf.depth_from_disparity(disparity, FOCAL_PX, BASELINE_M).astype(np.float32)  # NaN where no disparity
gt_depth = rf.depth_from_disparity(gt_disparity.astype(np.float32), FOCAL_PX, BASELINE_M)
height, width = depth.shape
print(f"{width}x{height} px; SGBM valid on {np.isfinite(depth).mean():.0%} of pixels, "
      f"ground truth on {np.isfinite(gt_depth).mean():.0%}")""",
    ),
    (
        "code",
        """def ground_truth_objects(gt_disparity, gt_depth, layer_px=8, min_area=1500, pad=0.10):
    \"\"\"Connected regions of similar true disparity, their padded boxes and true depths.\"\"\"
    boxes, truths = [], []
    for lo in range(1, int(gt_disparity.max()) + 1, layer_px):
        layer = ((gt_disparity >= lo) & (gt_disparity < lo + layer_px)).astype(np.uint8)
        count, labels, stats, _ = cv2.connectedComponentsWithStats(layer, connectivity=8)
        for i in range(1, count):
            x, y, w, h, area = stats[i]
            if area < min_area or w < 20 or h < 20 or area < 0.3 * w * h:
                continue
            boxes.append([x - pad * w, y - pad * h, x + (1 + pad) * w, y + (1 + pad) * h])
            truths.append(np.median(gt_depth[labels == i]))
    return rf.clip_boxes(np.array(boxes), width, height), np.array(truths)


boxes, truth = ground_truth_objects(gt_disparity, gt_depth)
print(f"{len(boxes)} objects, true depth {truth.min():.2f} to {truth.max():.2f} m")""",
    ),
    (
        "code",
        """STATISTICS = {
    "mean": ("mean", {}),
    "median": ("median", {}),
    "mode (5 cm bins)": ("mode", {"bin_width": 0.05}),
    "center pixel": ("center", {}),
    "25th percentile": ("percentile", {"q": 25.0}),
    "min": ("min", {}),
    "trimmed mean 10%": ("trimmed_mean", {"q": 10.0}),
    "weighted (0.5, 3:1)": ("weighted", {"shrink": 0.5, "inner_weight": 3.0, "outer_weight": 1.0}),
}

estimates = {label: rf.box_depth(depth, boxes, stat, **kw) for label, (stat, kw) in STATISTICS.items()}
centre, median = estimates["center pixel"], estimates["median"]
estimates["center, else median"] = np.where(np.isfinite(centre), centre, median)

results = {}
for label, estimate in estimates.items():
    found = np.isfinite(estimate)
    error = np.abs(estimate[found] - truth[found])
    results[label] = {
        "answered": found.mean(),
        "mae": error.mean(),
        "median_error": np.median(error),
        "within_5pct": np.mean(error / truth[found] < 0.05),
        "estimate": estimate,
    }

print(f"{'statistic':<22}{'answered':>9}{'MAE m':>9}{'median |e| m':>14}{'within 5%':>11}")
for label, r in sorted(results.items(), key=lambda item: item[1]["median_error"]):
    print(f"{label:<22}{r['answered']:>9.0%}{r['mae']:>9.3f}{r['median_error']:>14.3f}{r['within_5pct']:>11.0%}")""",
    ),
    (
        "code",
        """ratios = {"width_ratios": [1.1, 1]}
fig, (ax_img, ax_err) = plt.subplots(1, 2, figsize=(13, 4.8), gridspec_kw=ratios)
ax_img.imshow(left, cmap="gray")
for x1, y1, x2, y2 in boxes:
    ax_img.add_patch(plt.Rectangle((x1, y1), x2 - x1, y2 - y1, fill=False, color="tab:orange", lw=1))
ax_img.set_title(f"Aloe (left view) and the {len(boxes)} object boxes")
ax_img.axis("off")

order = sorted(results, key=lambda label: results[label]["median_error"])
positions = np.arange(len(order))
ax_err.barh(positions - 0.2, [results[k]["median_error"] for k in order], 0.4, label="median |error|")
ax_err.barh(positions + 0.2, [results[k]["mae"] for k in order], 0.4, label="mean |error|")
ax_err.set_yticks(positions, order)
ax_err.invert_yaxis()
ax_err.set_xlabel("depth error (m)")
ax_err.set_title("Error of each statistic against the ground truth")
ax_err.legend(loc="center right")
fig.tight_layout()""",
    ),
    (
        "markdown",
        """The table and the plot above are the evidence; the cell below checks the
statements of the recommendation against them, so the notebook fails (and this
text gets revisited) if a future OpenCV or rangefuse changes the picture.""",
    ),
    (
        "code",
        """single = [k for k in STATISTICS if k != "center pixel"]
best_single = min(single, key=lambda k: results[k]["median_error"])
assert best_single == "median", best_single
assert results["center, else median"]["answered"] == results["median"]["answered"]
assert results["center, else median"]["median_error"] < results["median"]["median_error"]
assert results["median"]["median_error"] < 0.5 * results["mean"]["median_error"]
assert results["min"]["median_error"] > results["median"]["median_error"]
assert results["center pixel"]["answered"] < 1.0  # the centre pixel is often a stereo hole
print(f"median: median |error| {results['median']['median_error']:.3f} m vs mean "
      f"{results['mean']['median_error']:.3f} m; the centre pixel answers for only "
      f"{results['center pixel']['answered']:.0%} of the boxes")""",
    ),
    (
        "markdown",
        """## Recommendation

**Default to `stat="median"`.** Of the statistics that answer for every box
with any valid pixel, it has by far the smallest typical error: background
pixels and stereo outliers pull the mean (and the trimmed and weighted means)
away from the object, `min` locks onto the nearest outlier, and the mode needs a
bin width matched to the depth noise.

**If your boxes are centred on solid objects, take the centre pixel and fall
back to the median.** The centre pixel (the Trajectories paper's choice) was the
most accurate value here *when it existed*, but the map has no depth under the
centre of a noticeable share of boxes. It also assumes the box centre lands on
the object, which holds for these compact regions and for upright pedestrians,
not for hollow or thin objects (a chair, a bicycle), where the median stays the
safer choice.""",
    ),
]

QUICKSTART = [
    (
        "markdown",
        """# rangefuse quickstart

Boxes in, ranges and ground positions out. This notebook needs nothing but
rangefuse: a pinhole camera, a few detector-style boxes of 1.7 m people, and the
size prior that turns box height into depth.""",
    ),
    (
        "code",
        """import matplotlib.pyplot as plt
import numpy as np

import rangefuse as rf

camera = rf.PinholeCamera.from_fov(1280, 720, hfov_deg=70)
# Boxes as any detector returns them: xyxy pixels, score, class.
detections = np.array([
    [560, 200, 640, 480, 0.91, 0],
    [900, 260, 950, 415, 0.84, 0],
    [180, 300, 215, 392, 0.62, 0],
])
pipeline = rf.Pipeline(camera, rf.SizePrior(real_height=1.7))
obs = pipeline.process(detections=detections)
for row in obs.to_records():
    print(f"depth {row['depth']:5.2f} m  range {row['range']:5.2f} m  bearing {np.degrees(row['bearing']):+6.2f} deg"
          f"  ground x {row['x']:5.2f} m  y {row['y']:+5.2f} m")""",
    ),
    (
        "markdown",
        """`depth` is the forward z-depth (what a size prior or a depth map measures);
`range` is along the ray; `x` forward and `y` left are ROS REP-103 ground
coordinates. The map below is drawn forward-up, as the FPV-to-BEV paper draws it.""",
    ),
    (
        "code",
        """labels = [f"{d:.1f} m" for d in obs.range]
ax = rf.plot.bev(obs, hfov=camera.hfov, labels=labels, title="Quickstart: three people")
assert np.allclose(obs.x, obs.depth) and np.all(obs.valid)""",
    ),
]

RANGING_METHODS = [
    (
        "markdown",
        """# The papers' ranging methods side by side

A synthetic scene with known truth: seven 1.7 m people in front of a 1280x720
camera with a 70 deg FOV, their whole-pixel boxes, a rendered z-depth map with
holes, and a 2D LIDAR scan. Each paper's method ranges the same boxes:

* **FOV + inverse pixel projection**, FPV-to-BEV paper eqs. 1-4, with K1-K3
  calibrated on this camera by `InversePixelProjection.fit`;
* **triangle similarity**, Trajectories paper eqs. 1-3 (`SizePrior`);
* **depth-map statistics**, median (Monodepth thesis) and mean (UGV thesis);
* **LIDAR sector**, Trajectories paper (`LaserSector`).""",
    ),
    (
        "code",
        """import matplotlib.pyplot as plt
import numpy as np

import rangefuse as rf
from rangefuse import demo

camera = rf.PinholeCamera.from_fov(1280, 720, 70)
truth = demo.TRUE_GROUND_XY
boxes = demo.render_boxes(camera, truth)
true_range = np.hypot(truth[:, 0], truth[:, 1])

depth = demo.synthetic_depth_map(camera, truth, boxes)  # people narrower than their boxes, noise, 10 % holes
scan = rf.presets.hokuyo_utm30lx(demo.synthetic_scan_ranges(truth), range_min=0.1, range_max=30.0)

ipp = rf.InversePixelProjection.fit(boxes, true_range, -truth[:, 1])
rangers = {
    "inverse pixel projection (fitted)": ipp,
    "triangle similarity": rf.SizePrior(1.7),
    "depth map, median": rf.DepthMap("median"),
    "depth map, mean": rf.DepthMap("mean"),
    "LIDAR sector": rf.LaserSector(),
}
results = {
    name: rf.Pipeline(camera, r).process(detections=boxes, depth=depth, scan=scan) for name, r in rangers.items()
}""",
    ),
    (
        "code",
        """print(f"{'method':<36}{'MAE m':>8}{'RMSE m':>8}{'MRE %':>8}{'accuracy %':>12}{'delta<=0.5m':>13}")
for name, obs in results.items():
    m = rf.metrics
    print(f"{name:<36}{m.mae(true_range, obs.range):>8.3f}{m.rmse(true_range, obs.range):>8.3f}"
          f"{m.mre(true_range, obs.range):>8.2f}{m.accuracy(true_range, obs.range):>12.2f}"
          f"{m.delta_abs(true_range, obs.range, threshold=0.5):>13.2f}")""",
    ),
    (
        "code",
        """fig, axes = plt.subplots(1, 2, figsize=(12, 5.5))
for name, obs in results.items():
    axes[0].scatter(-obs.y, obs.x, s=30, label=name)
axes[0].scatter(-truth[:, 1], truth[:, 0], s=120, facecolors="none", edgecolors="black", label="truth")
rf.plot.fov_wedge(axes[0], camera.hfov, 23)
axes[0].set_aspect("equal")
axes[0].set_xlabel("right of camera (m)")
axes[0].set_ylabel("forward (m)")
axes[0].legend(fontsize=8, loc="lower right")
axes[0].set_title("Ground positions from each method")
mean_range = results["depth map, mean"].range
rf.plot.covariance(true_range, mean_range, ax=axes[1], title="Mean depth: estimate vs truth (Fig. 9 style)")
fig.tight_layout()""",
    ),
    (
        "markdown",
        """What the table shows: the background inside each box pulls the **mean**
away while the **median** holds; **triangle similarity** is as good as the boxes'
whole-pixel heights; the **fitted inverse pixel projection** inherits the
paper's reading of K2/h as a slant distance. The **LIDAR sector** is exact for
people it can see, but persons 2 and 3 stand behind persons 0 and 1 in bearing,
and the nearest return over their boxes' span is the occluder: a limit of the
nearest-in-sector rule that a real pipeline meets too. The depth-map statistics
meet the same occlusion: most of those two boxes shows the nearer person.""",
    ),
    (
        "code",
        """m = rf.metrics
assert m.mae(true_range, results["depth map, median"].range) < m.mae(true_range, results["depth map, mean"].range)
assert m.mae(true_range, results["triangle similarity"].range) < 0.2
lidar = results["LIDAR sector"].range
occluded, occluders = np.array([2, 3]), np.array([0, 1])
visible = np.setdiff1d(np.arange(len(truth)), occluded)
assert np.allclose(lidar[visible], true_range[visible], rtol=0.02)
assert np.all(np.abs(lidar[occluded] - true_range[occluders]) < 0.5)  # the occluders' ranges""",
    ),
]

LIDAR_FUSION = [
    (
        "markdown",
        """# Camera + 2D LIDAR fusion on a simulated scan

The camera says *which* object and *where* in bearing; the scan says how far.
`LaserSector` turns each box's bearing span into the scan's frame (with the
camera's mounting yaw) and takes the nearest valid return (Trajectories paper).
Here the camera is yawed 15 deg left of the scanner's forward axis and the scan
has NaN and out-of-range beams, as real ones do.""",
    ),
    (
        "code",
        """import matplotlib.pyplot as plt
import numpy as np

import rangefuse as rf
from rangefuse import demo

camera = rf.PinholeCamera.from_fov(1280, 720, 70)
yaw = np.radians(15)
truth_camera = np.array([[4.0, 1.5], [7.0, -1.5], [11.0, 0.0], [15.0, -5.0]])  # camera ground frame
boxes = demo.render_boxes(camera, truth_camera)
c, s = np.cos(yaw), np.sin(yaw)
truth_scan = truth_camera @ np.array([[c, s], [-s, c]])  # rotate into the scanner's frame

rng = np.random.default_rng(1)
angles = np.radians(-134.75 + 0.25 * np.arange(1080))
ranges = 25 + 3 * np.cos(3 * angles) + rng.normal(0, 0.02, 1080)  # walls behind the people
for x, y in truth_scan:
    r, a = np.hypot(x, y), np.arctan2(y, x)
    ranges[np.abs(angles - a) < 0.22 / r] = r + rng.normal(0, 0.01)
ranges[rng.random(1080) < 0.05] = np.nan
scan = rf.presets.hokuyo_utm30lx(ranges, range_min=0.1, range_max=30.0)

obs = rf.Pipeline(camera, rf.LaserSector(mount_yaw=yaw)).process(detections=boxes, scan=scan)
print("z-depth from the scan:", np.round(obs.depth, 3), " truth:", truth_camera[:, 0])""",
    ),
    (
        "code",
        """points, valid = scan.to_cartesian()
fig, ax = plt.subplots(figsize=(7, 7))
ax.scatter(-points[valid, 1], points[valid, 0], s=2, color="0.6", label="scan (scanner frame)")
est_scan = obs.xy @ np.array([[c, s], [-s, c]])
ax.scatter(-est_scan[:, 1], est_scan[:, 0], marker="x", s=80, color="tab:red", label="fused estimate")
ax.scatter(-truth_scan[:, 1], truth_scan[:, 0], s=120, facecolors="none", edgecolors="tab:green", label="truth")
ax.set_aspect("equal")
ax.set_xlabel("right of scanner (m)")
ax.set_ylabel("forward (m)")
ax.legend(loc="lower right")
ax.set_title("Camera boxes fused with a 2D LIDAR scan")
assert np.allclose(obs.depth, truth_camera[:, 0], rtol=0.02)""",
    ),
]

TRAJECTORY_SMOOTHING = [
    (
        "markdown",
        """# Trajectory smoothing with degree selection

The Trajectories paper smooths tracks by polynomial regression and reports
degrees 10, 5, 4 and 3 (Table 3). Which degree? `select_degree` answers with
cross-validation (one-standard-error rule), AIC or BIC. The track here has
timestamps near 1.7e9 s (Unix time), where `numpy.polyfit` at high degree
breaks down and `rf.fit_polynomial` does not.""",
    ),
    (
        "code",
        """import warnings

import matplotlib.pyplot as plt
import numpy as np

import rangefuse as rf

rng = np.random.default_rng(4)
t = 1.7e9 + np.linspace(0, 30, 150)
s = (t - t[0]) / 30
truth = np.column_stack([3 + 8 * s - 2 * s**2, -2 + 4 * s - 6 * s**2 + 5 * s**3])
observed = truth + rng.normal(0, 0.15, truth.shape)
observed[60:75] = np.nan  # missed detections
for method in ("cv", "aic", "bic"):
    degrees = [rf.select_degree(t, observed[:, k], max_degree=10, method=method) for k in range(2)]
    print(f"{method}: degree of x(t), y(t) = {degrees}")
track = rf.smooth_trajectory(t, observed)
print("chosen:", track.degree, "RMSE", np.round(track.rmse, 3), "R^2", np.round(track.r2, 4))""",
    ),
    (
        "code",
        """with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    ok = np.isfinite(observed[:, 0])
    raw10 = np.polyval(np.polyfit(t[ok], observed[ok, 0], 10), t)
ours10 = rf.fit_polynomial(t, observed[:, 0], 10)(t)
fig, (ax_map, ax_t) = plt.subplots(1, 2, figsize=(12, 5))
rf.plot.trajectories({0: (t, observed)}, smoothed={0: track.xy}, ax=ax_map, title="Track: observed and smoothed")
ax_map.plot(-truth[:, 1], truth[:, 0], "k--", lw=1, label="truth")
ax_map.legend(fontsize=8)
ax_t.plot(t - t[0], observed[:, 0], ".", ms=3, label="observed x")
ax_t.plot(t - t[0], ours10, label="rf.fit_polynomial, degree 10")
ax_t.plot(t - t[0], raw10, label="np.polyfit, degree 10")
ax_t.set_ylim(np.nanmin(observed[:, 0]) - 2, np.nanmax(observed[:, 0]) + 2)
ax_t.set_xlabel("t - 1.7e9 (s)")
ax_t.legend(fontsize=8)
ax_t.set_title("Degree 10 on Unix timestamps")
fig.tight_layout()
assert np.nanmax(np.abs(track.xy - truth)) < 0.3
assert rf.metrics.spearman(truth[:, 0], track.xy[:, 0]) > 0.99""",
    ),
]

VTEST = [
    (
        "markdown",
        """# vtest.avi end to end

OpenCV's pedestrian video (768x576, 10 fps; Debian `opencv-doc`), OpenCV's
built-in HOG people detector, ranging by a 1.7 m person height, a tracker in
the ground frame and smoothed trajectories: what `rangefuse video` does, step by
step. The camera's field of view is not published; we assume 60 deg, so the
distances are as good as that guess.""",
    ),
    (
        "code",
        """import numpy as np

import rangefuse as rf
from rangefuse import video

result = video.run(rf.datasets.opencv_sample("vtest.avi"), frames=60, hfov_deg=60, progress=False)
print(video.summary(result))
tracks = result.tracker.trajectories(min_length=4)
for track_id, (t, xy) in list(tracks.items())[:5]:
    speed = np.linalg.norm(result.tracker.tracks[track_id].velocity)
    print(f"track {track_id}: {len(t)} frames, from ({xy[0, 0]:.1f}, {xy[0, 1]:+.1f}) m to "
          f"({xy[-1, 0]:.1f}, {xy[-1, 1]:+.1f}) m, speed {speed:.2f} m/s")""",
    ),
    (
        "code",
        """import matplotlib.pyplot as plt

fig, ax = plt.subplots(figsize=(7, 7))
rf.plot.trajectories(tracks, smoothed=result.smoothed, hfov=result.camera.hfov, ax=ax,
                     title="vtest.avi: tracks in the ground frame (metres)")
ranges = np.array([row[4] for row in result.rows])
assert len(tracks) >= 3 and np.all((ranges > 2) & (ranges < 25))""",
    ),
]

STEREO = [
    (
        "markdown",
        """# Stereo depth on the Middlebury Aloe pair

StereoSGBM disparity to depth with `rf.depth_from_disparity`, compared with the
ground-truth disparity through the same conversion (f = 3740 px, b = 160 mm, no
disparity offset). `which_box_statistic.ipynb` continues from here to the
choice of box statistic.""",
    ),
    (
        "code",
        """import cv2
import matplotlib.pyplot as plt
import numpy as np

import rangefuse as rf

left = cv2.imread(rf.datasets.opencv_sample("aloeL.jpg"), cv2.IMREAD_GRAYSCALE)
right = cv2.imread(rf.datasets.opencv_sample("aloeR.jpg"), cv2.IMREAD_GRAYSCALE)
gt = cv2.imread(rf.datasets.opencv_sample("aloeGT.png"), cv2.IMREAD_UNCHANGED)
sgbm = cv2.StereoSGBM_create(minDisparity=0, numDisparities=224, blockSize=5, P1=200, P2=800,
                             uniquenessRatio=10, speckleWindowSize=100, speckleRange=2)
disparity = sgbm.compute(left, right).astype(np.float32) / 16
depth = rf.depth_from_disparity(disparity, 3740.0, 0.160)
gt_depth = rf.depth_from_disparity(gt.astype(np.float32), 3740.0, 0.160)
both = np.isfinite(depth) & np.isfinite(gt_depth)
error = np.abs(depth[both] - gt_depth[both]) / gt_depth[both]
print(f"SGBM has depth on {np.isfinite(depth).mean():.0%} of pixels; median relative error {np.median(error):.2%}, "
      f"{np.mean(error < 0.05):.0%} within 5 %")""",
    ),
    (
        "code",
        """fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
axes[0].imshow(left, cmap="gray")
axes[0].set_title("left view")
for ax, image, title in ((axes[1], gt_depth, "ground-truth depth (m)"), (axes[2], depth, "SGBM depth (m)")):
    shown = ax.imshow(image, cmap="viridis", vmin=4, vmax=14)
    ax.set_title(title)
    fig.colorbar(shown, ax=ax, fraction=0.046)
for ax in axes:
    ax.axis("off")
fig.tight_layout()
assert np.median(error) < 0.02""",
    ),
]


def write(name: str, cells: list[tuple[str, str]]) -> None:
    notebook = nbformat.v4.new_notebook()
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    make = {"markdown": nbformat.v4.new_markdown_cell, "code": nbformat.v4.new_code_cell}
    notebook.cells = [make[kind](source) for kind, source in cells]
    nbformat.write(notebook, EXAMPLES / name)


if __name__ == "__main__":
    write("quickstart.ipynb", QUICKSTART)
    write("ranging_methods.ipynb", RANGING_METHODS)
    write("lidar_fusion.ipynb", LIDAR_FUSION)
    write("trajectory_smoothing.ipynb", TRAJECTORY_SMOOTHING)
    write("vtest_end_to_end.ipynb", VTEST)
    write("stereo_aloe.ipynb", STEREO)
    write("which_box_statistic.ipynb", WHICH_BOX_STATISTIC)
