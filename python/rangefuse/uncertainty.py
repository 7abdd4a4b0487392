"""Measurement uncertainty: the noise models of the rangers and their propagation to the ground.

Every ranger reports, per box, the standard deviations of its z-depth and bearing
(or, when it locates the object itself, the covariance of its ground position).
This module holds the shared pieces:

- box noise: each edge has sigma hypot(``pixel_sigma``, ``box_sigma`` * h) for
  a box h pixels high (detector jitter grows with the box); the bearing gets
  that sigma / sqrt(2) on the box centre, through the camera model (the
  bearing's derivative in u);
- depth-map sensor models: ``stereo(focal_px, baseline, disparity_sigma)`` with
  sigma_Z = Z^2 sigma_d / (f b) (a disparity error at depth Z = f b / d), and
  ``proportional(k)`` with sigma_Z = k Z^2 (structured-light and time-of-flight
  RGB-D cameras, e.g. k of about 0.0012 to 0.004 per metre);
- the ground covariance: (sigma_Z, sigma_b) through the Jacobian of the map from
  (z-depth, bearing) to the REP-103 ground position, and through the camera's mount.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from . import _core

SensorModel = Callable[[np.ndarray], np.ndarray]


class ZSquaredModel:
    """sigma_Z = c Z^2 (c = ``z2_coefficient``): a depth sensor's noise, as the compiled DepthMap reads it.

    Call it with z-depths for their sigmas. Built by ``stereo()`` and
    ``proportional()``; it pickles, compares by value and shows how it was built.
    """

    def __init__(self, z2_coefficient: float, text: str):
        self.z2_coefficient, self.text = float(z2_coefficient), text

    def __call__(self, z):
        z = np.asarray(z, dtype=np.float64)
        with np.errstate(over="ignore", invalid="ignore"):
            sigma = self.z2_coefficient * (z * z)
        return np.where(np.isfinite(sigma), sigma, np.nan)

    def __repr__(self) -> str:
        return self.text

    def __eq__(self, other) -> bool:
        return isinstance(other, ZSquaredModel) and other.z2_coefficient == self.z2_coefficient

    def __hash__(self) -> int:
        return hash(self.z2_coefficient)


def positive_parameter(function: str, name: str, value) -> float:
    """value as a finite float > 0, else a TypeError or ValueError naming function and argument."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{function}(): {name} must be a number, got {value!r}")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{function}(): {name} must be finite and > 0, got {value!r}")
    return float(value)


def z2_coefficient(function: str, value: float) -> float:
    """The model's c, refused when it underflows to 0 or overflows (a sigma would be 0 or inf at every depth)."""
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{function}(): the parameters give a coefficient sigma_Z / Z^2 of {value!r}; it must be "
                         "finite and > 0")  # fmt: skip
    return value


def stereo(focal_px: float, baseline: float, disparity_sigma: float = 0.25) -> ZSquaredModel:
    """sigma_Z = Z^2 sigma_d / (f b): a stereo rig's depth noise from its disparity noise (pixels)."""
    f = positive_parameter("stereo", "focal_px", focal_px)
    b = positive_parameter("stereo", "baseline", baseline)
    d = positive_parameter("stereo", "disparity_sigma", disparity_sigma)
    text = f"stereo(focal_px={f!r}, baseline={b!r}, disparity_sigma={d!r})"
    with np.errstate(over="ignore", divide="ignore"):
        c = float(np.float64(d) / (np.float64(f) * np.float64(b)))
    return ZSquaredModel(z2_coefficient("stereo", c), text)


def proportional(k: float) -> ZSquaredModel:
    """sigma_Z = k Z^2 (units^-1): the depth noise of structured-light and time-of-flight cameras."""
    k = positive_parameter("proportional", "k", k)
    return ZSquaredModel(k, f"proportional(k={k!r})")


def check_sigma(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a number, got {value!r}")
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    return float(value)


def positive_sigma(name: str, value: float) -> float:
    """A sigma that must be > 0: zero would give a singular covariance, which a fusion could only drop."""
    value = check_sigma(name, value)
    if value == 0:
        raise ValueError(f"{name} must be > 0 (a zero gives a singular covariance), got 0")
    return value


def edge_sigma(boxes: np.ndarray, pixel_sigma: float, box_sigma: float = 0.0) -> np.ndarray:
    """Each box edge's sigma in pixels: hypot(pixel_sigma, box_sigma * box height) (uncertainty.hpp, box_edge_sigma)."""
    return _core._box_edge_sigma(np.asarray(boxes, dtype=np.float64).reshape(-1, 4), pixel_sigma, box_sigma)


def bearing_sigma(camera, boxes: np.ndarray, pixel_sigma: float, bearing_of=None, box_sigma: float = 0.0) -> np.ndarray:
    """sigma of each box's bearing (radians) for the edge sigma on each vertical edge: |d bearing / du| sigma / sqrt(2).

    The edge sigma is hypot(pixel_sigma, box_sigma * h). The derivative is a
    central difference of ``bearing_of(boxes)`` over a one-pixel shift of the
    box; by default, of the camera's ``box_bearing``, as the compiled rangers
    take it (uncertainty.hpp box_bearing_sigma).
    """
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    if not len(boxes) or (pixel_sigma == 0 and box_sigma == 0):
        return np.zeros(len(boxes))
    if bearing_of is None:
        return _core._box_bearing_sigma(camera, boxes, pixel_sigma, box_sigma)
    step = np.array([0.5, 0.0, 0.5, 0.0])
    plus = np.asarray(bearing_of(boxes + step), dtype=np.float64).reshape(-1)
    minus = np.asarray(bearing_of(boxes - step), dtype=np.float64).reshape(-1)
    return np.abs(plus - minus) * edge_sigma(boxes, pixel_sigma, box_sigma) / math.sqrt(2)


# Box-edge noise defaults (per edge), uncertainty.hpp's: pixel_sigma 1 px and
# box_sigma 0.02 of the box height, measured on real detections (examples/box_noise.py).
DEFAULT_PIXEL_SIGMA: float = _core.DEFAULT_PIXEL_SIGMA
DEFAULT_BOX_SIGMA: float = _core.DEFAULT_BOX_SIGMA


def depth_bearing_cov(depth, bearing, depth_sigma, bearing_sigma, camera=None, boxes=None) -> np.ndarray:
    """(N, 2, 2) covariance of the ground position on the ray at z-depth Z and bearing b.

    In the camera's level frame x = Z and y = -Z tan b, so the Jacobian with
    respect to (Z, b) is [[1, 0], [-tan b, -Z / cos^2 b]]. With a camera mount
    the ray is each box centre's (``boxes`` then needed), its body-frame
    derivatives rotated into the base frame, and the (x, y) block is kept. The
    compiled rangers' own propagation (uncertainty.hpp ray_cov).
    """
    values = [np.asarray(v, dtype=np.float64) for v in (depth, bearing, depth_sigma, bearing_sigma)]
    try:
        columns = np.broadcast_arrays(*values)
    except ValueError:
        shapes = ", ".join(str(v.shape) for v in values)
        raise ValueError(f"depth, bearing, depth_sigma and bearing_sigma must broadcast to one value per row, "
                         f"got shapes {shapes}") from None  # fmt: skip
    z, b, sz, sb = (np.ascontiguousarray(c).reshape(-1) for c in columns)
    return _core._ray_cov(camera, boxes, z, b, sz, sb)
