"""Rangers: each turns detections plus a frame's data into z-depth and bearing per box.

A ranger has ``needs`` (the frame data it reads: "depth", "scan") and
``measure(camera, detections, depth=None, scan=None)`` returning
``(depth, bearing)``: the forward z-depth (not the range along the ray) and the
camera bearing in radians, positive right, one per box (NaN where it has none).
"""

from __future__ import annotations

import math

import numpy as np

from ._core import FovCamera, InversePixelProjection, box_depth, distance_from_size


def focal_y(camera) -> float:
    """fy in pixels; for a FovCamera, the pinhole fy with the same vertical FOV."""
    if isinstance(camera, FovCamera):
        return (camera.height / 2) / math.tan(camera.vfov / 2)
    return camera.fy


class SizePrior:
    """Triangle similarity on the box height (Trajectories paper, eqs. 1-3): Z = fy * H / h.

    An upright object of height H at z-depth Z spans fy * H / Z pixels wherever it is
    in the image, so this gives z-depth, not slant range.
    """

    needs: tuple[str, ...] = ()

    def __init__(self, real_height: float = 1.7):
        if not (math.isfinite(real_height) and real_height > 0):
            raise ValueError("real_height must be finite and > 0 (metres, or the unit you want out)")
        self.real_height = float(real_height)

    def measure(self, camera, detections, depth=None, scan=None):
        boxes = detections.xyxy
        z = distance_from_size(focal_y(camera), self.real_height, boxes[:, 3] - boxes[:, 1])
        return np.asarray(z, dtype=np.float64), np.asarray(camera.box_bearing(boxes), dtype=np.float64)

    def __repr__(self) -> str:
        return f"SizePrior(real_height={self.real_height})"


class DepthMap:
    """One box_depth statistic of a depth map per box (z-depth maps: stereo, RealSense, Monodepth).

    Parameters
    ----------
    stat : str
        Any `box_depth` statistic; 'median' is the robust default.
    scale : float
        Multiplies the map's values (0.001 for millimetres).
    **options
        Other `box_depth` keywords (q, valid_min, valid_max, shrink, threads, ...).
        When the map's size differs from the camera image, boxes are rescaled onto
        it; so the camera must know its image size (or pass boxes_size=).
    """

    needs = ("depth",)

    def __init__(self, stat: str = "median", scale: float = 1.0, **options):
        self.stat, self.scale, self.options = stat, scale, options

    def measure(self, camera, detections, depth=None, scan=None):
        if depth is None:
            raise ValueError("DepthMap needs a depth map: pass depth= to process() or a depth source to Pipeline")
        depth = np.asanyarray(depth)  # a masked array keeps its mask: masked pixels are "no data"
        options = dict(self.options)
        if "boxes_size" not in options:
            options["boxes_size"] = boxes_on(camera, depth)
        z = box_depth(depth, detections.xyxy, self.stat, scale=self.scale, **options)
        return np.asarray(z, dtype=np.float64).reshape(len(detections)), camera.box_bearing(detections.xyxy)

    def __repr__(self) -> str:
        return f"DepthMap(stat={self.stat!r}, scale={self.scale}, **{self.options})"


def boxes_on(camera, depth) -> tuple[float, float] | None:
    """The boxes' image size for box_depth when the map has another size; None when they match.

    A camera without a size cannot say where its boxes fall on the map: that is an
    error when the map's shape does not settle it, never a silent guess.
    """
    if camera.width is None or camera.height is None:
        raise ValueError(
            f"DepthMap cannot place the boxes on the {depth.shape[1]}x{depth.shape[0]} depth map: the camera has no "
            "image size. Give the camera width and height (e.g. PinholeCamera(..., width=W, height=H))"
        )
    size = (camera.width, camera.height)
    return None if depth.shape[:2] == (size[1], size[0]) else size


class LaserSector:
    """The nearest 2D LIDAR return over each box's bearing span (Trajectories paper, camera + LIDAR).

    The box edges' camera bearings (positive right) become scan angles
    (counter-clockwise) with the camera's yaw in the scan frame, ``mount_yaw``
    (radians, CCW). ``lateral_offset`` is the camera's position left of the
    scanner (REP-103 y); the return is moved into the camera's frame, the sector
    itself ignores that small parallax.
    """

    needs = ("scan",)

    def __init__(self, mount_yaw: float = 0.0, lateral_offset: float = 0.0):
        self.mount_yaw, self.lateral_offset = float(mount_yaw), float(lateral_offset)

    def measure(self, camera, detections, depth=None, scan=None):
        if scan is None:
            raise ValueError("LaserSector needs a scan: pass scan= (an rf.LaserScan) to process()")
        boxes = detections.xyxy
        lo = self.mount_yaw - np.asarray(camera.bearing(boxes[:, 2]), dtype=np.float64)
        hi = self.mount_yaw - np.asarray(camera.bearing(boxes[:, 0]), dtype=np.float64)
        # An inverted (or NaN) box has no bearing span: NaN, not a sector wrapping the whole turn.
        lo[~(boxes[:, 0] <= boxes[:, 2])] = np.nan
        r, a = scan.nearest_in_sector(lo, hi)  # sectors may cross the scan's +-pi seam
        px, py = r * np.cos(a), r * np.sin(a) - self.lateral_offset
        c, s = math.cos(self.mount_yaw), math.sin(self.mount_yaw)
        forward = c * px + s * py
        bearing = np.asarray(camera.box_bearing(boxes), dtype=np.float64)
        return np.asarray(forward, dtype=np.float64).reshape(len(boxes)), bearing

    def __repr__(self) -> str:
        return f"LaserSector(mount_yaw={self.mount_yaw}, lateral_offset={self.lateral_offset})"


def measure(ranger, camera, detections, depth=None, scan=None):
    """(depth, bearing) per box from any ranger, including an rf.InversePixelProjection.

    The FPV-to-BEV paper's inverse pixel projection brings its own bearing,
    atan(x / K3), and reads K2 / h as the slant distance, so its z-depth is the
    paper's forward distance.
    """
    if isinstance(ranger, InversePixelProjection):
        boxes = detections.xyxy
        n = len(boxes)
        return np.asarray(ranger.forward(boxes)).reshape(n), np.asarray(ranger.bearing(boxes)).reshape(n)
    return ranger.measure(camera, detections, depth=depth, scan=scan)


def needs(ranger) -> tuple[str, ...]:
    return () if isinstance(ranger, InversePixelProjection) else tuple(getattr(ranger, "needs", ()))
