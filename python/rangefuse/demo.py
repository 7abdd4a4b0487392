"""The built-in synthetic scene behind ``rangefuse demo``.

A pinhole camera (1280x720, 70 degree horizontal FOV) mounted 1.4 m above flat
ground looks along the ground's x axis. Several 1.7 m tall, 0.5 m wide people
stand at known REP-103 ground positions (x forward, y left). Their boxes are
projected and rounded to whole pixels, as a detector reports them, and range
and bearing are recovered from the boxes alone: triangle similarity on the box
height for the z-depth, and the pinhole or the linear FOV model for bearing.
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass

import numpy as np

from ._core import FovCamera, PinholeCamera, bev_from_camera, distance_from_size

IMAGE_WIDTH = 1280
IMAGE_HEIGHT = 720
HFOV_DEG = 70.0
CAMERA_HEIGHT_M = 1.4
PERSON_HEIGHT_M = 1.7
PERSON_WIDTH_M = 0.5

# Ground truth, metres, REP-103 (x forward, y left).
TRUE_GROUND_XY = np.array([[4.0, 1.0], [6.5, -1.5], [9.0, 2.5], [12.0, -3.0], [15.0, 0.5], [7.5, 3.2], [20.0, -6.0]])


@dataclass
class DemoResult:
    """Truth and estimates of the synthetic scene, one row per person."""

    boxes: np.ndarray  # (N, 4) xyxy pixels
    true_xy: np.ndarray  # (N, 2) metres
    true_range: np.ndarray
    true_bearing: np.ndarray  # radians, positive right
    depth: np.ndarray  # z-depth from the box height
    bearing: np.ndarray  # pinhole bearing of the box centre
    bearing_fov: np.ndarray  # FPV-to-BEV linear bearing of the box centre
    range: np.ndarray  # depth / cos(bearing)
    xy: np.ndarray  # estimated ground position


def render_boxes(camera: PinholeCamera, ground_xy: np.ndarray) -> np.ndarray:
    """Whole-pixel boxes of upright people standing at `ground_xy` (metres)."""
    ground_xy = np.asarray(ground_xy, dtype=float)
    lateral_right = -ground_xy[:, 1]
    depth = ground_xy[:, 0]
    top_left = np.column_stack(
        [lateral_right - PERSON_WIDTH_M / 2, np.full_like(depth, CAMERA_HEIGHT_M - PERSON_HEIGHT_M), depth]
    )
    bottom_right = np.column_stack([lateral_right + PERSON_WIDTH_M / 2, np.full_like(depth, CAMERA_HEIGHT_M), depth])
    boxes = np.hstack([camera.project(top_left), camera.project(bottom_right)])
    return np.round(boxes)


def run(ground_xy: np.ndarray = TRUE_GROUND_XY) -> DemoResult:
    """Render the scene and recover every person's range, bearing and position."""
    camera = PinholeCamera.from_fov(IMAGE_WIDTH, IMAGE_HEIGHT, HFOV_DEG)
    fov_camera = FovCamera(IMAGE_WIDTH, IMAGE_HEIGHT, HFOV_DEG)
    boxes = render_boxes(camera, ground_xy)
    true_xy = np.asarray(ground_xy, dtype=float)
    depth = distance_from_size(camera.fy, PERSON_HEIGHT_M, boxes[:, 3] - boxes[:, 1])
    bearing = camera.box_bearing(boxes)
    slant = depth / np.cos(bearing)
    x, y = bev_from_camera(slant, bearing)
    return DemoResult(
        boxes=boxes,
        true_xy=true_xy,
        true_range=np.hypot(true_xy[:, 0], true_xy[:, 1]),
        true_bearing=np.arctan2(-true_xy[:, 1], true_xy[:, 0]),
        depth=depth,
        bearing=bearing,
        bearing_fov=fov_camera.box_bearing(boxes),
        range=slant,
        xy=np.column_stack([x, y]),
    )


def format_table(result: DemoResult) -> str:
    """Truth against estimate, one line per person, then the mean errors."""
    head = (
        f"{'id':>2} {'true x':>7} {'true y':>7} {'range':>7} {'est':>7} {'err':>6}"
        f" {'bearing':>8} {'pinhole':>8} {'fov':>8}"
    )
    lines = [
        "rangefuse demo: 1280x720 pinhole camera, 70 deg HFOV, people 1.7 m tall",
        "ranges in metres (triangle similarity on box height), bearings in degrees (positive right)",
        head,
        "-" * len(head),
    ]
    range_error = result.range - result.true_range
    bearings_deg = np.degrees([result.true_bearing, result.bearing, result.bearing_fov])
    for i in range(len(result.boxes)):
        true_bearing, pinhole, fov = bearings_deg[:, i]
        lines.append(
            f"{i:>2} {result.true_xy[i, 0]:7.2f} {result.true_xy[i, 1]:7.2f}"
            f" {result.true_range[i]:7.2f} {result.range[i]:7.2f} {range_error[i]:+6.2f}"
            f" {true_bearing:8.2f} {pinhole:8.2f} {fov:8.2f}"
        )
    lines.append("-" * len(head))
    pinhole_error, fov_error = np.mean(np.abs(bearings_deg[1:] - bearings_deg[0]), axis=1)
    lines.append(
        f"mean |range error| {np.mean(np.abs(range_error)):.3f} m;"
        f" mean |bearing error| pinhole {pinhole_error:.3f} deg, linear FOV {fov_error:.3f} deg"
    )
    return "\n".join(lines)


CSV_COLUMNS = [
    "id", "x1", "y1", "x2", "y2", "true_x", "true_y", "true_range", "true_bearing",
    "depth", "range", "bearing", "bearing_fov", "x", "y",
]  # fmt: skip


def write_csv(result: DemoResult, path: str) -> None:
    """observations.csv: boxes, truth and estimates; metres and radians."""
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(CSV_COLUMNS)
        for i in range(len(result.boxes)):
            writer.writerow(
                [i, *result.boxes[i], *result.true_xy[i], result.true_range[i], result.true_bearing[i],
                 result.depth[i], result.range[i], result.bearing[i], result.bearing_fov[i], *result.xy[i]]
            )  # fmt: skip


def write_bev_png(result: DemoResult, path: str) -> None:
    """The bird's-eye view, forward up and right to the right, camera at the origin."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 7))
    reach = 1.1 * float(np.max(result.true_range))
    half_fov = np.radians(HFOV_DEG) / 2
    wedge_x = reach * np.sin(half_fov) * np.array([-1, 0, 1])
    wedge_y = reach * np.cos(half_fov) * np.array([1, 0, 1])
    ax.plot(wedge_x, wedge_y, color="0.6", lw=1, label="field of view")
    ax.scatter(-result.true_xy[:, 1], result.true_xy[:, 0], marker="o", s=60, facecolors="none",
               edgecolors="tab:green", label="truth")  # fmt: skip
    ax.scatter(-result.xy[:, 1], result.xy[:, 0], marker="x", color="tab:red", label="estimate")
    ax.plot([0], [0], marker="^", color="black", ms=10, label="camera")
    ax.set_xlabel("right of camera (m)")
    ax.set_ylabel("forward (m)")
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    ax.set_title("rangefuse demo: bird's-eye view")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_outputs(result: DemoResult, out_dir: str) -> list[str]:
    """Writes observations.csv, and bev.png when matplotlib is installed; returns the paths."""
    os.makedirs(out_dir, exist_ok=True)
    written = [os.path.join(out_dir, "observations.csv")]
    write_csv(result, written[0])
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return written
    written.append(os.path.join(out_dir, "bev.png"))
    write_bev_png(result, written[1])
    return written
