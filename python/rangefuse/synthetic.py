"""Synthetic scenes with known truth, for tutorials, tests and benchmarks.

A pinhole camera (1280x720, 70 deg horizontal FOV) 1.4 m above flat ground looks
along the ground's x axis; 1.7 m tall, 0.5 m wide people stand at known REP-103
ground positions (x forward, y left). Their boxes are projected and rounded to
whole pixels, as a detector reports them; a rendered z-depth map and a simulated
2D LIDAR scan see the same people.
"""

from __future__ import annotations

import numpy as np

from ._core import PinholeCamera

IMAGE_WIDTH = 1280
IMAGE_HEIGHT = 720
HFOV_DEG = 70.0
CAMERA_HEIGHT_M = 1.4
PERSON_HEIGHT_M = 1.7
PERSON_WIDTH_M = 0.5

#: The people of the built-in scene: ground positions in metres, REP-103 (x forward, y left).
PEOPLE_XY = np.array([[4.0, 1.0], [6.5, -1.5], [9.0, 2.5], [12.0, -3.0], [15.0, 0.5], [7.5, 3.2], [20.0, -6.0]])


def camera() -> PinholeCamera:
    """The scene's camera: 1280x720, 70 deg horizontal FOV, an ideal pinhole."""
    return PinholeCamera.from_fov(IMAGE_WIDTH, IMAGE_HEIGHT, HFOV_DEG)


def people_boxes(camera: PinholeCamera, ground_xy) -> np.ndarray:
    """Whole-pixel xyxy boxes of upright people standing at `ground_xy` (N, 2) metres, seen by a level camera."""
    ground_xy = np.asarray(ground_xy, dtype=float).reshape(-1, 2)
    lateral_right = -ground_xy[:, 1]
    depth = ground_xy[:, 0]
    top_left = np.column_stack(
        [lateral_right - PERSON_WIDTH_M / 2, np.full_like(depth, CAMERA_HEIGHT_M - PERSON_HEIGHT_M), depth]
    )
    bottom_right = np.column_stack([lateral_right + PERSON_WIDTH_M / 2, np.full_like(depth, CAMERA_HEIGHT_M), depth])
    boxes = np.hstack([camera.project(top_left), camera.project(bottom_right)])
    return np.round(boxes)


def depth_map(camera: PinholeCamera, ground_xy, boxes, seed: int = 0) -> np.ndarray:
    """A float32 z-depth map: people (narrower than their boxes) over a 40 m background, 2 % noise, 10 % holes."""
    rng = np.random.default_rng(seed)
    ground_xy = np.asarray(ground_xy, dtype=float).reshape(-1, 2)
    depth = np.full((int(camera.height), int(camera.width)), 40.0, np.float32)
    for k in np.argsort(-ground_xy[:, 0]):  # far first: near people occlude
        x1, y1, x2, y2 = np.asarray(boxes[k]).astype(int)
        margin = int(0.15 * (x2 - x1))
        depth[y1:y2, x1 + margin : x2 - margin] = ground_xy[k][0]
    depth *= rng.normal(1.0, 0.02, depth.shape).astype(np.float32)
    depth[rng.random(depth.shape) < 0.1] = 0
    return depth


def scan_ranges(ground_xy, seed: int = 0, background: float = 30.0) -> np.ndarray:
    """1080 Hokuyo UTM-30LX ranges (the Trajectories paper's layout) that see 0.4 m wide people."""
    rng = np.random.default_rng(seed)
    angles = np.radians(-134.75 + 0.25 * np.arange(1080))
    ranges = np.full(1080, background)
    for x, y in np.asarray(ground_xy, dtype=float).reshape(-1, 2):
        r, a = np.hypot(x, y), np.arctan2(y, x)
        beams = np.abs(angles - a) < 0.2 / r
        ranges[beams] = r + rng.normal(0, 0.02, beams.sum())  # each beam its own noise
    return ranges


def walking_person(frames: int = 40, dt: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """(t, ground xy) of a person crossing the view from left to right while approaching at 1.5 m/s each way."""
    t = np.arange(frames) * dt
    return t, np.column_stack([12.0 - 1.5 * t, 3.0 - 1.5 * t])
