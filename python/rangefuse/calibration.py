"""A fixed camera calibrated from surveyed ground points, which keeps how well it was calibrated.

``rf.fit_camera`` is the compiled calibration (fit.hpp); its ``camera`` is a
CalibratedCamera: a PinholeCamera that also carries the calibration's (7, 7)
covariance, so that a GroundPlane on it uses the error the calibration leaves
instead of a hand-set mount's 0.5 deg of pitch.
"""

from __future__ import annotations

import types
import warnings

import numpy as np
from numpy.typing import ArrayLike

from . import _core

__all__ = ["CalibratedCamera", "calibration_cov", "fit_camera"]


def is_covariance(cov: np.ndarray) -> bool:
    """Whether the finite square `cov` is symmetric and positive semi-definite, to rounding."""
    scale = float(np.abs(np.diag(cov)).max())
    symmetric = np.allclose(cov, cov.T, rtol=1e-9, atol=1e-12 * scale)
    return symmetric and np.linalg.eigvalsh((cov + cov.T) / 2).min() >= -1e-9 * scale


def calibration_cov(calibration) -> np.ndarray:
    """The (7, 7) covariance of (focal, x, y, z, roll, pitch, yaw) of rf.fit_camera's result or of its cov."""
    cov = np.asarray(getattr(calibration, "cov", calibration), dtype=np.float64)
    if cov.shape != (7, 7) or not np.all(np.isfinite(cov)):
        raise ValueError(
            "calibration must be rf.fit_camera's result or its finite (7, 7) cov over (focal, x, y, z, roll, "
            f"pitch, yaw), got shape {cov.shape}"
        )
    if not is_covariance(cov):
        raise ValueError("calibration must be a covariance: symmetric and positive semi-definite (no negative "
                         "variance); rf.fit_camera's result.cov is one")  # fmt: skip
    return cov


def camera_calibration(camera) -> np.ndarray | None:
    """A CalibratedCamera's (7, 7) calibration covariance; None for any other camera."""
    return camera.calibration if isinstance(camera, CalibratedCamera) else None


class CalibratedCamera(_core.PinholeCamera):
    """A PinholeCamera with its calibration's covariance, as rf.fit_camera returns it.

    Everything takes it where a PinholeCamera goes. ``calibration`` is the (7, 7)
    covariance of (focal, x, y, z, roll, pitch, yaw): GroundPlane() on this
    camera carries it into every foot point (as ``GroundPlane(calibration=)``
    does) and its mount's hand-set sigmas default to 0. The camera's methods that
    make another camera (``with_mount``, ``scaled``...) return a plain
    PinholeCamera: the calibration is of this one. Pickles and copies keep it.
    """

    __slots__ = ("calibration",)

    def __init__(self, camera: _core.PinholeCamera, calibration):
        if not isinstance(camera, _core.PinholeCamera):
            raise TypeError(f"CalibratedCamera needs an rf.PinholeCamera, got {camera!r}")
        cov = np.array(calibration_cov(calibration))
        _core.PinholeCamera.__setstate__(self, _core.PinholeCamera.__getstate__(camera))
        cov.setflags(write=False)
        self.calibration = cov

    def uncalibrated(self) -> _core.PinholeCamera:
        """The same camera as a plain PinholeCamera (GroundPlane then assumes a hand-set mount)."""
        return self.with_mount(self.mount)

    def __reduce__(self):
        return (CalibratedCamera, (self.uncalibrated(), np.array(self.calibration)))

    def __repr__(self) -> str:
        pitch = np.degrees(np.sqrt(self.calibration[5, 5]))
        return f"CalibratedCamera({_core.PinholeCamera.__repr__(self)}, calibration=<7x7, pitch sigma {pitch:.3g} deg>)"


def fit_camera(
    boxes: ArrayLike,
    world_xy: ArrayLike,
    width: float,
    height: float,
    *,
    focal: float | None = None,
    dist: ArrayLike | None = None,
    model: str = "plumb_bob",
    robust: bool = True,
) -> types.SimpleNamespace:
    fit = _core.fit_camera(boxes, world_xy, width, height, focal=focal, dist=dist, model=model, robust=robust)
    if not (np.isfinite(fit.cov).all() and is_covariance(fit.cov)):
        raise ValueError(f"fit_camera: the survey does not pin the camera down (the fit's covariance is no finite "
                         f"covariance; "
                         f"condition {fit.condition:.3g}, rms {fit.rms:.3g} px): check that each box is of its survey "
                         "point and that the points spread over the ground")  # fmt: skip
    fit.camera = CalibratedCamera(fit.camera, fit.cov)
    if not fit.trusted:
        limits = fit.limits
        warnings.warn(f"fit_camera: the fit is past its limits and not to be trusted: rms {fit.rms:.3g} px (limit "
                      f"{limits['rms_px']:.3g}), focal {fit.camera.fx:.4g} px (limits {limits['focal_px'][0]:.3g}-"
                      f"{limits['focal_px'][1]:.4g}), condition {fit.condition:.3g} (limit {limits['condition']:.3g}); "
                      "check that each box is of its survey point and that the points spread over the ground",
                      RuntimeWarning, stacklevel=2)  # fmt: skip
    return fit


# The compiled calibration's own documentation, with the camera it returns here.
fit_camera.__doc__ = (_core.fit_camera.__doc__ or "").replace(
    "``camera`` (a PinholeCamera whose", "``camera`` (a CalibratedCamera, keeping ``cov``, whose"
)
