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

from ._core import FovCamera, Mount, PinholeCamera, bev_from_camera, distance_from_size
from .rangers import InversePixelProjection
from .synthetic import (
    CAMERA_HEIGHT_M,
    HFOV_DEG,
    IMAGE_HEIGHT,
    IMAGE_WIDTH,
    PEOPLE_XY,
    PERSON_HEIGHT_M,
    PERSON_WIDTH_M,
    depth_map,
    people_boxes,
    scan_ranges,
    walking_person,
)

TRUE_GROUND_XY = PEOPLE_XY
render_boxes = people_boxes
synthetic_depth_map = depth_map
synthetic_scan_ranges = scan_ranges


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


def write_bev_png(result: DemoResult, path: str, tour_result: dict | None = None) -> None:
    """The bird's-eye view, forward up and right to the right, camera at the origin."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plot

    fig, ax = plt.subplots(figsize=(9.5, 6.5))
    if tour_result is not None:
        s = tour_result["smoothed"]
        ax.plot(-s.raw[:, 1], s.raw[:, 0], ".", color="tab:purple", ms=4, label="walking person (raw)")
        ax.plot(-s.xy[:, 1], s.xy[:, 0], "-", color="tab:purple", lw=2, label="walking person (smoothed)")
    plot.bev(result.xy, truth=result.true_xy, hfov=np.radians(HFOV_DEG), ax=ax, title="rangefuse demo: bird's-eye view")
    if tour_result is not None:
        draw_rangers(ax, tour_result["results"])
    ax.set_xlabel("right of camera (m)")
    ax.set_ylabel("forward (m)")
    # beside the axes: inside, any corner covers a field-of-view line or a person
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


RANGER_MARKERS = "v^<>sP"


def draw_rangers(ax, results: dict) -> None:
    """Every ranger's estimates (small markers) and the fusion's, with its 2-sigma covariance ellipses."""
    from . import plot

    for k, (name, obs) in enumerate(item for item in results.items() if not item[0].startswith("fusion")):
        ax.plot(-obs.y, obs.x, RANGER_MARKERS[k % len(RANGER_MARKERS)], ms=4, alpha=0.6, label=name)
    fused = results.get(FUSION_NAME)
    if fused is not None:
        ax.plot(-fused.y, fused.x, "o", color="tab:blue", ms=5, label="fusion (2-sigma ellipses)")
        plot.covariance_ellipses(ax, fused.xy, fused.cov)


def write_outputs(result: DemoResult, out_dir: str, tour_result: dict | None = None) -> list[str]:
    """Writes observations.csv, and bev.png when matplotlib is installed; returns the paths."""
    os.makedirs(out_dir, exist_ok=True)
    written = [os.path.join(out_dir, "observations.csv")]
    write_csv(result, written[0])
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return written
    written.append(os.path.join(out_dir, "bev.png"))
    write_bev_png(result, written[1], tour_result)
    return written


FUSION_NAME = "fusion: size prior + depth median + LIDAR"


def tour(seed: int = 0) -> dict:
    """Every ranger on the synthetic scene, and a walking person tracked and smoothed.

    Returns the per-ranger Observations with the truth, the tracker, and the
    smoothed track.
    """
    from ._core import LaserScan, smooth_trajectory
    from .fusion import Fusion
    from .pipeline import Pipeline
    from .rangers import DepthMap, LaserSector, SizePrior
    from .tracker import Tracker

    camera = PinholeCamera.from_fov(IMAGE_WIDTH, IMAGE_HEIGHT, HFOV_DEG)
    boxes = render_boxes(camera, TRUE_GROUND_XY)
    true_range = np.hypot(TRUE_GROUND_XY[:, 0], TRUE_GROUND_XY[:, 1])
    depth = synthetic_depth_map(camera, TRUE_GROUND_XY, boxes, seed)
    scan = LaserScan.hokuyo_utm30lx(synthetic_scan_ranges(TRUE_GROUND_XY, seed), 0.1, 30.0)
    rangers = {
        "inverse pixel projection (fitted)": InversePixelProjection.fit(boxes, true_range, -TRUE_GROUND_XY[:, 1]),
        "triangle similarity": SizePrior(PERSON_HEIGHT_M),
        "depth map, median": DepthMap("median"),
        "depth map, mean": DepthMap("mean"),
        "LIDAR sector": LaserSector(),
    }
    rangers[FUSION_NAME] = Fusion([SizePrior(PERSON_HEIGHT_M), DepthMap("median"), LaserSector()])
    frame = {"detections": boxes, "depth": depth, "scan": scan}
    results = {name: Pipeline(camera, r).process(**frame) for name, r in rangers.items()}
    t, walk = walking_person()
    tracker = Tracker(max_distance=1.0)
    pipeline = Pipeline(camera, SizePrior(PERSON_HEIGHT_M))
    for k in range(len(t)):
        tracker.update(pipeline.process(detections=render_boxes(camera, walk[k : k + 1]), t=t[k]), t[k])
    tracks = tracker.trajectories(min_length=len(t))
    track_id, (track_t, track_xy) = next(iter(tracks.items()))
    smoothed = smooth_trajectory(track_t, track_xy, degree="auto", max_degree=3)
    return {"camera": camera, "truth": TRUE_GROUND_XY, "true_range": true_range, "results": results,
            "walk": walk, "tracker": tracker, "track_id": track_id, "smoothed": smoothed,
            "pitched": pitched_scene()}  # fmt: skip


PITCH_DEG = 8.0
LENS = (-0.25, 0.08, 0.0, 0.0, 0.0)  # a mildly barrel-distorted lens (plumb_bob k1, k2, p1, p2, k3)


def render_pitched_boxes(camera: PinholeCamera, ground_xy: np.ndarray) -> np.ndarray:
    """Whole-pixel raw boxes of upright people seen through a mounted, distorted camera."""
    feet = np.column_stack([ground_xy, np.zeros(len(ground_xy))])
    corners = []
    for dy in (-PERSON_WIDTH_M / 2, PERSON_WIDTH_M / 2):
        for dz in (0.0, PERSON_HEIGHT_M):
            body = camera.mount.from_base(feet + [0.0, dy, dz])
            corners.append(camera.project(np.column_stack([-body[:, 1], -body[:, 2], body[:, 0]])))
    corners = np.stack(corners)  # (4, N, 2)
    return np.round(np.column_stack([corners[..., 0].min(0), corners[..., 1].min(0), corners[..., 0].max(0),
                                     corners[..., 1].max(0)]))  # fmt: skip


def pitched_scene() -> dict:
    """The same people seen by a camera 1.4 m up, pitched 8 deg down, through a distorting lens.

    GroundPlane ranges each foot point by its ray's intersection with the ground;
    SizePrior by the undistorted box height. Both report base-frame positions.
    """
    from .pipeline import Pipeline
    from .rangers import GroundPlane, SizePrior

    mount = Mount(z=CAMERA_HEIGHT_M, pitch=np.radians(PITCH_DEG))
    ideal = PinholeCamera.from_fov(IMAGE_WIDTH, IMAGE_HEIGHT, HFOV_DEG)
    camera = PinholeCamera(ideal.fx, ideal.fy, ideal.cx, ideal.cy, IMAGE_WIDTH, IMAGE_HEIGHT, dist=LENS, mount=mount)
    boxes = render_pitched_boxes(camera, TRUE_GROUND_XY)
    rangers = {"ground plane (mount)": GroundPlane(), "triangle similarity": SizePrior(PERSON_HEIGHT_M)}
    results = {name: Pipeline(camera, r).process(detections=boxes) for name, r in rangers.items()}
    return {"camera": camera, "boxes": boxes, "results": results}


def format_tour(tour_result: dict) -> str:
    """MAE and accuracy of every ranger, then the walking person's track."""
    from . import metrics

    truth = tour_result["true_range"]
    lines = ["", "every ranger on the same boxes (range in metres against truth):",
             f"{'ranger':<36}{'MAE m':>8}{'accuracy %':>12}"]  # fmt: skip
    for name, obs in tour_result["results"].items():
        lines.append(f"{name:<36}{metrics.mae(truth, obs.range):>8.3f}{metrics.accuracy(truth, obs.range):>12.2f}")
    lines.append("(persons 2 and 3 stand behind persons 0 and 1 in bearing: the depth map and the LIDAR see the"
                 " nearer person there)")  # fmt: skip
    fused = tour_result["results"].get(FUSION_NAME)
    if fused is not None:
        names = fused.source_names
        used = ["+".join(n for b, n in enumerate(names) if s >> b & 1) or "none" for s in fused.sources]
        sigma = np.sqrt(np.trace(fused.cov, axis1=1, axis2=2))
        per_person = [f"{i}: {u} (sigma {100 * s:.0f} cm)" for i, (u, s) in enumerate(zip(used, sigma))]
        lines.append("fusion sources per person: " + ", ".join(per_person))
        lines.append("(behind someone, the depth map and the LIDAR may agree on the nearer person against the size "
                     "prior: the gate drops the odd one out, right or wrong)")  # fmt: skip
    pitched = tour_result.get("pitched")
    if pitched is not None:
        lines.append(f"a camera {CAMERA_HEIGHT_M} m up, pitched {PITCH_DEG:g} deg down, through a lens with k1 = "
                     f"{LENS[0]}: ground position error in metres (whole-pixel boxes)")  # fmt: skip
        truth_xy = tour_result["truth"]
        for name, obs in pitched["results"].items():
            error = np.hypot(*(obs.xy - truth_xy).T)
            lines.append(f"  {name:<34}{'mean':>6} {np.mean(error):6.3f}  max {np.max(error):6.3f}")
    s = tour_result["smoothed"]
    velocity = s.velocity()[-1]
    lines.append(
        f"walking person: tracked over {len(s.t)} frames as track {tour_result['track_id']}, smoothed with degrees "
        f"{s.degree}, R^2 {s.r2[0]:.3f}/{s.r2[1]:.3f}, final velocity ({velocity[0]:+.2f}, {velocity[1]:+.2f}) m/s"
    )
    return "\n".join(lines)
