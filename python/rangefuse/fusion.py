"""Fusion of several rangers per detection: a chi-square consistency gate, then inverse-covariance weighting."""

from __future__ import annotations

import math

import numpy as np

from . import rangers, uncertainty
from .rangers import Measurement


def chi2_cdf(x: float, dof: int) -> float:
    """P(dof / 2, x / 2), the regularised lower incomplete gamma function, by its power series."""
    if x <= 0:
        return 0.0
    a, half = dof / 2, x / 2
    term = total = 1.0 / a
    n = 1
    while term > 1e-17 * total and n < 10_000:
        term *= half / (a + n)
        total += term
        n += 1
    return min(1.0, math.exp(a * math.log(half) - half - math.lgamma(a)) * total)


def chi2_quantile(probability: float, dof: int) -> float:
    """x with chi2_cdf(x, dof) = probability, by bisection."""
    hi = 1.0
    while chi2_cdf(hi, dof) < probability:
        hi *= 2
    lo = 0.0
    for _ in range(100):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if chi2_cdf(mid, dof) < probability else (lo, mid)
    return (lo + hi) / 2


def weighted_mean(xs: list[np.ndarray], ps: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, float]:
    """Inverse-covariance weighted mean, its covariance, and the consistency statistic sum e^T P^-1 e."""
    infos = [np.linalg.inv(p) for p in ps]
    cov = np.linalg.inv(sum(infos))
    mean = cov @ sum(w @ x for w, x in zip(infos, xs))
    statistic = float(sum((x - mean) @ w @ (x - mean) for w, x in zip(infos, xs)))
    return mean, cov, statistic


class Estimate:
    """One ranger's estimate for one detection.

    Rangers on the camera ray (no ground of their own) share the box's bearing,
    and so its error: they are fused in depth (1 degree of freedom each) before
    the ray's point joins the others in the plane.
    """

    def __init__(self, k, depth, xy, cov, depth_sigma=None, bearing=None, bearing_sigma=None):
        self.k, self.depth, self.xy, self.cov = k, depth, xy, cov
        self.depth_sigma, self.bearing, self.bearing_sigma = depth_sigma, bearing, bearing_sigma

    @property
    def on_ray(self) -> bool:
        return self.depth_sigma is not None


class Combined:
    """The fused position of a set of estimates, its covariance, and its chi-square statistic and dof."""

    def __init__(self, estimates: list[Estimate], camera, box):
        ray = [e for e in estimates if e.on_ray]
        plane = [e for e in estimates if not e.on_ray]
        self.statistic, self.dof, self.depth = 0.0, 0, None
        points, covs = [e.xy for e in plane], [e.cov for e in plane]
        if ray:
            weights = np.array([1 / e.depth_sigma**2 for e in ray])
            depths = np.array([e.depth for e in ray])
            self.depth = float(weights @ depths / weights.sum())
            self.statistic += float(weights @ (depths - self.depth) ** 2)
            self.dof += len(ray) - 1
            sigma = math.sqrt(1 / weights.sum())
            xy = ground_of(Measurement([self.depth], [ray[0].bearing]), camera, box[None])[0]
            cov = uncertainty.depth_bearing_cov([self.depth], [ray[0].bearing], [sigma], [ray[0].bearing_sigma],
                                                camera, box[None])[0]  # fmt: skip
            points.append(xy)
            covs.append(cov)
        self.xy, self.cov, planar = weighted_mean(points, covs)
        self.statistic += planar
        self.dof += 2 * (len(points) - 1)
        if plane:
            self.depth = depth_on_ray(camera, box, self.xy, self.cov)


class Fusion:
    """Several rangers per detection, combined where they agree.

    Each detection is measured by every ranger whose frame data is present
    (``depth=`` for DepthMap, ``scan=`` for LaserSector). Estimates with a
    finite position and a positive-definite covariance are combined by
    inverse-covariance weighting, after a chi-square consistency gate at
    probability ``gate``. Rangers on the camera ray (SizePrior, DepthMap) share
    the box's bearing and its error, so they are combined in z-depth first
    (inverse-variance, a degree of freedom each); that point on the ray then
    joins the rangers that locate the object themselves (LaserSector,
    GroundPlane) in the ground plane (two degrees of freedom each). The gate
    compares the sum of the normalised squared residuals with the chi-square
    quantile of its degrees of freedom.
    When it fails, with three or more estimates the one whose removal leaves the
    rest most consistent is dropped (and the gate applied again); when two
    disagree, the ranger listed first wins: the list's order is its priority.
    One ranger alone gives exactly that ranger's result. The Measurement's
    ``sources`` holds, per detection, a bit per contributing ranger (bit k for
    ``rangers[k]``), named in ``source_names``.
    """

    def __init__(self, rangers_: list, gate: float = 0.997):
        if not rangers_:
            raise ValueError("Fusion needs at least one ranger")
        if not 0 < gate < 1:
            raise ValueError(f"gate must be a probability in (0, 1), e.g. 0.997; got {gate!r}")
        self.rangers, self.gate = list(rangers_), float(gate)
        self.needs = tuple(sorted({need for r in self.rangers for need in rangers.needs(r)}))
        self.source_names = [type(r).__name__ for r in self.rangers]
        self._thresholds: dict[int, float] = {}

    def __repr__(self) -> str:
        return f"Fusion([{', '.join(repr(r) for r in self.rangers)}], gate={self.gate})"

    def measurements(self, camera, detections, depth=None, scan=None) -> list[Measurement | None]:
        """Each ranger's Measurement, or None where its frame data is missing."""
        frame = {"depth": depth, "scan": scan}
        out = []
        for ranger in self.rangers:
            missing = any(frame.get(need) is None for need in rangers.needs(ranger))
            out.append(None if missing else rangers.measure(ranger, camera, detections, depth=depth, scan=scan))
        return out

    def measure(self, camera, detections, depth=None, scan=None) -> Measurement:
        boxes = detections.xyxy
        n = len(boxes)
        per_ranger = []
        for k, m in enumerate(self.measurements(camera, detections, depth=depth, scan=scan)):
            if m is None:
                continue
            cov = m.cov(camera, boxes)
            if cov is None:
                raise ValueError(f"Fusion: {self.source_names[k]} gives no covariance; give it a noise model")
            per_ranger.append((k, m, ground_of(m, camera, boxes), cov))
        depth_out, xy_out = np.full(n, np.nan), np.full((n, 2), np.nan)
        cov_out, sources = np.full((n, 2, 2), np.nan), np.zeros(n, np.int64)
        for i in range(n):
            usable = [estimate_of(k, m, xy, cov, i) for k, m, xy, cov in per_ranger]
            chosen = self.consistent([e for e in usable if e is not None], camera, boxes[i])
            if not chosen:
                continue
            sources[i] = sum(1 << e.k for e in chosen)
            if len(chosen) == 1:
                depth_out[i], xy_out[i], cov_out[i] = chosen[0].depth, chosen[0].xy, chosen[0].cov
                continue
            fused = Combined(chosen, camera, boxes[i])
            depth_out[i], xy_out[i], cov_out[i] = fused.depth, fused.xy, fused.cov
        result = Measurement(depth_out, rangers.bearings(camera, boxes), ground=xy_out, ground_cov=cov_out)
        result.sources, result.source_names = sources, self.source_names
        return result

    def passes(self, combined: Combined) -> bool:
        if combined.dof not in self._thresholds:
            self._thresholds[combined.dof] = chi2_quantile(self.gate, combined.dof)
        return combined.statistic <= self._thresholds[combined.dof]

    def consistent(self, estimates: list[Estimate], camera, box) -> list[Estimate]:
        """The estimates that pass the gate: outliers dropped one at a time, or the first-listed of two."""
        while len(estimates) >= 2:
            if self.passes(Combined(estimates, camera, box)):
                return estimates
            if len(estimates) == 2:
                return estimates[:1]
            rest = [estimates[:j] + estimates[j + 1 :] for j in range(len(estimates))]
            # the removal that leaves the rest most consistent (lowest tail probability of the statistic)
            scores = []
            for r in rest:
                c = Combined(r, camera, box)
                scores.append(chi2_cdf(c.statistic, c.dof))
            estimates = rest[int(np.argmin(scores))]
        return estimates


def estimate_of(k: int, m: Measurement, xy: np.ndarray, cov: np.ndarray, i: int) -> Estimate | None:
    """Ranger k's estimate of detection i, or None when it is not usable."""
    if not is_usable(m.depth[i], xy[i], cov[i]):
        return None
    # on the camera ray: no position or covariance of its own, only depth and bearing sigmas
    on_ray = m.ground is None and m.ground_cov is None and m.depth_sigma is not None and m.bearing_sigma is not None
    if on_ray and not (m.depth_sigma[i] > 0 and np.isfinite(m.bearing_sigma[i])):
        return None
    if not on_ray:
        return Estimate(k, m.depth[i], xy[i], cov[i])
    return Estimate(k, m.depth[i], xy[i], cov[i], m.depth_sigma[i], m.bearing[i], m.bearing_sigma[i])


def is_usable(depth: float, xy: np.ndarray, cov: np.ndarray) -> bool:
    if not (np.isfinite(depth) and depth > 0 and np.isfinite(xy).all() and np.isfinite(cov).all()):
        return False
    return cov[0, 0] > 0 and cov[1, 1] > 0 and cov[0, 0] * cov[1, 1] - cov[0, 1] * cov[1, 0] > 0


def ground_of(m: Measurement, camera, boxes: np.ndarray) -> np.ndarray:
    """A Measurement's ground positions: its own, or the box-centre ray at its z-depth."""
    from .pipeline import ground_positions

    return ground_positions(m.depth, m.bearing, boxes, camera, m.ground)


def depth_on_ray(camera, box: np.ndarray, xy: np.ndarray, cov: np.ndarray) -> float:
    """The z-depth Z whose point on the box-centre ray is nearest xy in the metric cov^-1 (weighted least squares)."""
    origin = np.zeros(2)
    mount = getattr(camera, "mount", None)
    if mount is not None and not mount.is_identity:
        origin = np.array([mount.x, mount.y])
    per_unit = np.asarray(ground_of(Measurement([1.0], camera.box_bearing(box)), camera, box[None]))[0] - origin
    weight = np.linalg.inv(cov)
    return float(per_unit @ weight @ (xy - origin) / (per_unit @ weight @ per_unit))
