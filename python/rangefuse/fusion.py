"""Fusion of several rangers per detection: a chi-square consistency gate, then inverse-covariance weighting.

The gate and the weighting run compiled (fusion.hpp), for rangers of your own as
for the built-in ones.
"""

from __future__ import annotations

import numpy as np

from . import rangers
from ._core import MAX_FUSION_SOURCES, _frame_sources, _fuse, _FusionGate, chi2_cdf, chi2_quantile, chi2_z
from .rangers import Measurement

__all__ = ["Fusion", "chi2_cdf", "chi2_quantile", "chi2_z"]


class Fusion:
    """Several rangers per detection, combined where they agree.

    Each detection is measured by every ranger whose frame data is present
    (``depth=`` for DepthMap, ``scan=`` for LaserScan). Estimates with a
    finite position and a positive-definite covariance are combined by
    inverse-covariance weighting, after a chi-square consistency gate at
    probability ``gate``. Rangers on the camera ray (SizePrior, DepthMap) share
    the box's bearing and its error, so they are combined in z-depth first
    (inverse-variance, a degree of freedom each); that point on the ray then
    joins the rangers that locate the object themselves (LaserSector,
    GroundPlane) in the ground plane (two degrees of freedom each). A position
    read at the box's centre column (``Measurement.shares_bearing``: GroundPlane's
    foot point, a mounted InversePixelProjection) has the box's bearing error
    too, so it joins the ray as its depth along it, and that one error is
    counted once, at the largest bearing sigma of the ray's members. The gate
    compares the sum of the normalised squared residuals with the chi-square
    quantile of its degrees of freedom.
    When it fails, with three or more estimates the one whose removal leaves the
    rest most consistent (the lowest Wilson-Hilferty score of the rest's
    statistic) is dropped and the gate applied again; when two disagree, the
    one with the wider claim (the larger ground covariance) is kept, the first
    listed on a tie: if both covariances are honest, the wide one misses by
    that much only 1 - gate of the time, so the confident one is the likely
    outlier (an occluded depth box, a return off another surface).
    One ranger alone gives exactly that ranger's result. The Measurement's
    ``sources`` holds, per detection, a bit per contributing ranger (bit k for
    ``rangers[k]``), named in ``source_names``. At most 8 rangers. A member's
    shared error (``ground_bias_cov``: a GroundPlane's calibration, a
    SizePrior's height spread) reaches the fused rows' ``ground_bias_cov``
    through the fusion's gains, G B G^T, so a Tracker keeps it as it does the
    ranger's own.
    """

    def __init__(self, rangers_: list, gate: float = 0.997):
        if isinstance(rangers_, (str, bytes)) or not hasattr(rangers_, "__iter__"):
            raise TypeError(f"Fusion takes a list of rangers, e.g. Fusion([rf.GroundPlane(), rf.SizePrior()]), "
                            f"got {type(rangers_).__name__}")  # fmt: skip
        rangers_ = list(rangers_)
        for k, ranger in enumerate(rangers_):
            rangers.check_ranger(ranger, f"Fusion's rangers[{k}]")
        if not rangers_:
            raise ValueError("Fusion needs at least one ranger")
        if len(rangers_) > MAX_FUSION_SOURCES:
            raise ValueError(f"Fusion takes at most {MAX_FUSION_SOURCES} rangers, got {len(rangers_)}")
        if not (isinstance(gate, (int, float)) and 0 < gate < 1):
            raise ValueError(f"gate must be a probability in (0, 1), e.g. 0.997; got {gate!r}")
        self.rangers, self.gate = list(rangers_), float(gate)
        self.needs = tuple(sorted({need for r in self.rangers for need in rangers.needs(r)}))
        self.source_names = [type(r).__name__ for r in self.rangers]
        self._gate = None

    def __repr__(self) -> str:
        return f"Fusion([{', '.join(repr(r) for r in self.rangers)}], gate={self.gate})"

    def __getstate__(self):
        return {**self.__dict__, "_gate": None}

    def compiled_gate(self):
        """The gate's chi-square thresholds (computed once per gate probability)."""
        if self._gate is None or self._gate.probability != self.gate:
            self._gate = _FusionGate(self.gate)
        return self._gate

    def present(self, depth=None, scan=None) -> list[int]:
        """Indices of the rangers whose frame data is present."""
        frame = {"depth": depth, "scan": scan}
        return [k for k, r in enumerate(self.rangers) if all(frame.get(need) is not None for need in rangers.needs(r))]

    def measurements(self, camera, detections, depth=None, scan=None) -> list[Measurement | None]:
        """Each ranger's Measurement, or None where its frame data is missing."""
        present = set(self.present(depth, scan))
        return [
            rangers.measure(r, camera, detections, depth=depth, scan=scan) if k in present else None
            for k, r in enumerate(self.rangers)
        ]

    def measure(self, camera, detections, depth=None, scan=None) -> Measurement:
        boxes = detections.xyxy
        sources, index = [], []
        for k, m in enumerate(self.measurements(camera, detections, depth=depth, scan=scan)):
            if m is None:
                continue
            cov = m.cov(camera, boxes)
            if cov is None:
                raise ValueError(f"Fusion: {self.source_names[k]} gives no covariance; give it a noise model")
            sources.append(estimate_arrays(m, camera, boxes, cov))
            index.append(k)
        depth_out, xy, cov, mask, bias = _fuse(self.compiled_gate(), camera, boxes, sources)
        result = Measurement(depth_out, rangers.bearings(camera, boxes), ground=xy, ground_cov=cov,
                             ground_bias_cov=bias)  # fmt: skip
        result.sources = _frame_sources(mask, index)  # bit j of the fusion as the Fusion's bit index[j]
        result.source_names = self.source_names
        return result


def estimate_arrays(m: Measurement, camera, boxes: np.ndarray, cov: np.ndarray) -> tuple:
    """A Measurement as the compiled fusion reads it.

    That is (on_ray, depth, depth_sigma, bearing_sigma, xy, cov, shares_bearing, bias or None).

    A ranger with depth and bearing sigmas and no position of its own is on the
    box's ray; one with a position (or a ground covariance) locates the object,
    sharing the box's bearing error when ``m.shares_bearing``.
    """
    own_position = m.ground is not None or m.ground_cov is not None
    on_ray = not own_position and m.depth_sigma is not None and m.bearing_sigma is not None
    xy = rangers.ground_positions(m.depth, m.bearing, boxes, camera, m.ground)
    shares_bearing, bias = getattr(m, "shares_bearing", False), getattr(m, "ground_bias_cov", None)
    return (on_ray, m.depth, m.depth_sigma, m.bearing_sigma, xy, cov, shares_bearing, bias)
