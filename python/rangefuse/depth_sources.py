"""Depth sources to plug into a Pipeline: callables from a frame to a z-depth map.

* `StereoSGBM`: OpenCV's semi-global matching on a rectified (left, right) pair,
  then `depth_from_disparity` (with Middlebury's disparity offset `doffs`;
  `read_middlebury_calib` reads it and the rest of a `calib.txt`).
* `scaled_depth`: RealSense-style uint16 frames with a depth scale.
* `Monodepth2`: a network's sigmoid disparity through `disp_to_depth`.
* `RelativeDepth`: a relative (inverse) depth network (MiDaS, Depth Anything)
  aligned to metric anchors by `fit_scale_shift`; anchors from a 2D LIDAR
  (`anchors_from_scan`) or from size-prior depths of detected people
  (`anchors_from_sizes`).

Each returns float32 z-depth with NaN (or 0, for scaled_depth) where there is none.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ._core import depth_from_disparity, disp_to_depth, fit_scale_shift


class StereoSGBM:
    """Depth from a rectified stereo pair with cv2.StereoSGBM: Z = focal_px * baseline / (disparity + doffs).

    Call it with ``(left, right)`` (grayscale or BGR images of one size).
    ``doffs`` is the disparity offset between the two principal points
    (cx_right - cx_left, Middlebury's calib.txt ``doffs``; 0 when they
    coincide). SGBM's invalid disparities (minDisparity - 1, i.e. -1) and any
    disparity <= 0 are NaN before the offset is added.
    """

    def __init__(self, focal_px: float, baseline: float, doffs: float = 0.0, num_disparities: int = 128,
                 block_size: int = 5, **sgbm):  # fmt: skip
        import cv2

        depth_from_disparity(1.0, focal_px, baseline, doffs)  # validates all three with clear messages
        if isinstance(num_disparities, bool) or not isinstance(num_disparities, int):
            raise TypeError(f"num_disparities must be an int (a positive multiple of 16), got {num_disparities!r}")
        if num_disparities <= 0 or num_disparities % 16:
            raise ValueError("num_disparities must be a positive multiple of 16")
        channels = 1
        options = {"P1": 8 * channels * block_size**2, "P2": 32 * channels * block_size**2, **sgbm}
        self.matcher = cv2.StereoSGBM_create(minDisparity=0, numDisparities=num_disparities, blockSize=block_size,
                                             **options)  # fmt: skip
        self.focal_px, self.baseline, self.doffs = float(focal_px), float(baseline), float(doffs)
        self.num_disparities, self.block_size = num_disparities, block_size

    def disparity(self, pair) -> np.ndarray:
        """SGBM's disparity in pixels (float32), NaN where it found no match."""
        import cv2

        left, right = pair
        if left.ndim == 3:
            left, right = cv2.cvtColor(left, cv2.COLOR_BGR2GRAY), cv2.cvtColor(right, cv2.COLOR_BGR2GRAY)
        raw = self.matcher.compute(left, right)  # 16 x disparity; invalid (minDisparity - 1) * 16
        return np.where(raw > 0, raw.astype(np.float32) / 16, np.float32(np.nan))

    def __call__(self, pair) -> np.ndarray:
        disparity = self.disparity(pair)
        return np.asarray(depth_from_disparity(disparity, self.focal_px, self.baseline, self.doffs), np.float32)

    def __repr__(self) -> str:
        return (f"StereoSGBM(focal_px={self.focal_px}, baseline={self.baseline}, doffs={self.doffs}, "
                f"num_disparities={self.num_disparities}, block_size={self.block_size})")  # fmt: skip


class MiddleburyCalib(NamedTuple):
    """A Middlebury stereo ``calib.txt``: the left camera's intrinsics and the pair's geometry.

    ``focal``, ``cx``, ``cy`` are the left camera's (cam0) in pixels with
    Middlebury's (and OpenCV's) pixel centres at integers; ``baseline`` is in
    metres (the file gives millimetres); ``doffs`` = cx1 - cx0 in pixels.
    """

    focal: float
    cx: float
    cy: float
    baseline: float
    doffs: float
    width: int | None
    height: int | None
    ndisp: int | None

    def camera(self):
        """The left camera as an rf.PinholeCamera (from_opencv: the principal point moves by +0.5)."""
        from ._core import PinholeCamera

        k = np.array([[self.focal, 0, self.cx], [0, self.focal, self.cy], [0, 0, 1]])
        return PinholeCamera.from_opencv(k, self.width, self.height)


def read_middlebury_calib(path) -> MiddleburyCalib:
    """Reads a Middlebury ``calib.txt`` (2014 and 2021 datasets): focal, cx, cy, baseline (m), doffs, size.

    Lines are ``key=value``; ``cam0`` is ``[f 0 cx; 0 f cy; 0 0 1]`` and
    ``baseline`` is in millimetres. A missing key or a malformed matrix is a
    ValueError naming it.
    """
    fields = {}
    for line in Path(path).read_text().splitlines():
        key, sep, value = line.partition("=")
        if sep:
            fields[key.strip()] = value.strip()
    for key in ("cam0", "doffs", "baseline"):
        if key not in fields:
            raise ValueError(f"{path}: no {key}= line; is it a Middlebury calib.txt?")
    numbers = [float(x) for x in re.split(r"[\s;\[\]]+", fields["cam0"]) if x]
    if len(numbers) != 9:
        raise ValueError(f"{path}: cam0 must be a 3x3 matrix [f 0 cx; 0 f cy; 0 0 1], got {fields['cam0']!r}")
    size = {key: int(fields[key]) if key in fields else None for key in ("width", "height", "ndisp")}
    return MiddleburyCalib(numbers[0], numbers[2], numbers[5], float(fields["baseline"]) / 1000.0,
                           float(fields["doffs"]), size["width"], size["height"], size["ndisp"])  # fmt: skip


def scaled_depth(frame, depth_scale: float = 0.001) -> np.ndarray:
    """RealSense-style raw depth (uint16, 0 = no data) times its depth scale, as float32 metres (0 stays 0)."""
    if not depth_scale > 0:
        raise ValueError("depth_scale must be > 0 (RealSense: 0.001 m per unit)")
    return np.asarray(frame, dtype=np.float32) * np.float32(depth_scale)


class Monodepth2:
    """A Monodepth2-style network (image -> sigmoid disparity in [0, 1]) as a depth source (eq. 3.7)."""

    def __init__(self, model, min_depth: float = 0.1, max_depth: float = 100.0):
        disp_to_depth(0.5, min_depth, max_depth)  # validates the range
        self.model, self.min_depth, self.max_depth = model, min_depth, max_depth

    def __call__(self, image) -> np.ndarray:
        sigmoid = np.squeeze(np.asarray(self.model(image), dtype=np.float64))
        return np.asarray(disp_to_depth(sigmoid, self.min_depth, self.max_depth), np.float32)


def anchors_from_scan(camera, scan, mount_yaw: float = 0.0, lidar_height: float = 0.0):
    """Pixels (u, v) and z-depths of a 2D LIDAR's returns seen by the camera.

    The scan plane lies `lidar_height` below the camera centre (metres, + down)
    and the camera looks along `mount_yaw` (radians, CCW) of the scan frame.
    """
    points, valid = scan.to_cartesian()
    c, s = np.cos(mount_yaw), np.sin(mount_yaw)
    forward = c * points[valid, 0] + s * points[valid, 1]
    left = -s * points[valid, 0] + c * points[valid, 1]
    in_front = forward > 0
    xyz = np.column_stack([-left[in_front], np.full(in_front.sum(), lidar_height), forward[in_front]])
    uv = camera.project(xyz)
    inside = (uv[:, 0] >= 0) & (uv[:, 0] < camera.width) & (uv[:, 1] >= 0) & (uv[:, 1] < camera.height)
    return uv[inside], xyz[inside, 2]


def anchors_from_sizes(observations):
    """Box centres and size-prior z-depths of valid observations (e.g. from a SizePrior pipeline)."""
    keep = observations.valid
    boxes = observations.xyxy[keep]
    uv = np.column_stack([(boxes[:, 0] + boxes[:, 2]) / 2, (boxes[:, 1] + boxes[:, 3]) / 2])
    return uv, observations.depth[keep]


class RelativeDepth:
    """A relative-depth network aligned to metric anchors each frame.

    ``model(image)`` returns relative inverse depth (MiDaS, Depth Anything:
    space='inverse') or relative depth (space='depth'). ``align(relative, uv,
    depth)`` fits scale and shift at the anchor pixels (robust Huber by default,
    since anchors can hit the wrong surface) and returns metric z-depth.
    """

    def __init__(self, model=None, space: str = "inverse", robust: bool = True):
        if space not in ("inverse", "depth"):
            raise ValueError("space must be 'inverse' or 'depth'")
        self.model, self.space, self.robust = model, space, robust

    def align(self, relative, uv, depth) -> np.ndarray:
        relative = np.asarray(relative, dtype=np.float64)
        cols = np.clip(np.floor(np.asarray(uv)[:, 0]).astype(int), 0, relative.shape[1] - 1)
        rows = np.clip(np.floor(np.asarray(uv)[:, 1]).astype(int), 0, relative.shape[0] - 1)
        scale, shift = fit_scale_shift(relative[rows, cols], np.asarray(depth, float), space=self.space,
                                       robust=self.robust)  # fmt: skip
        aligned = scale * relative + shift
        with np.errstate(divide="ignore", invalid="ignore"):
            metric = 1.0 / aligned if self.space == "inverse" else aligned
        return np.where(np.isfinite(metric) & (metric > 0), metric, np.nan).astype(np.float32)

    def __call__(self, image, uv, depth) -> np.ndarray:
        if self.model is None:
            raise ValueError("RelativeDepth was built without a model; call align(relative, uv, depth)")
        return self.align(self.model(image), uv, depth)
