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


def write(name: str, cells: list[tuple[str, str]]) -> None:
    notebook = nbformat.v4.new_notebook()
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    make = {"markdown": nbformat.v4.new_markdown_cell, "code": nbformat.v4.new_code_cell}
    notebook.cells = [make[kind](source) for kind, source in cells]
    nbformat.write(notebook, EXAMPLES / name)


if __name__ == "__main__":
    write("which_box_statistic.ipynb", WHICH_BOX_STATISTIC)
