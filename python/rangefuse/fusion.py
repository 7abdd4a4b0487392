"""Fusion of several rangers per detection: a chi-square consistency gate, then inverse-covariance weighting."""

from __future__ import annotations

import math

import numpy as np

from . import rangers, uncertainty
from .pipeline import ground_positions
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


def chi2_z(statistic: np.ndarray, dof: int) -> np.ndarray:
    """The normal score of a chi-square statistic (Wilson-Hilferty): comparable across dof, and never
    saturating as a tail probability does far out in the tail."""
    k = float(dof)
    return ((np.asarray(statistic, dtype=np.float64) / k) ** (1 / 3) - (1 - 2 / (9 * k))) / math.sqrt(2 / (9 * k))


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


class Source:
    """One ranger's estimates for all detections of a frame, as arrays.

    A ranger on the camera ray (no position or covariance of its own, only depth
    and bearing sigmas: SizePrior, DepthMap) shares the box's bearing, and so its
    error, with the other ray rangers: those are fused in depth, a degree of
    freedom each, before the ray's point joins the others in the plane.
    """

    def __init__(self, k: int, m: Measurement, xy: np.ndarray, cov: np.ndarray):
        self.k, self.depth, self.xy, self.cov = k, m.depth, xy, cov
        own_position = m.ground is not None or m.ground_cov is not None
        self.on_ray = not own_position and m.depth_sigma is not None and m.bearing_sigma is not None
        self.depth_sigma, self.bearing, self.bearing_sigma = m.depth_sigma, m.bearing, m.bearing_sigma
        with np.errstate(invalid="ignore"):
            det = cov[:, 0, 0] * cov[:, 1, 1] - cov[:, 0, 1] * cov[:, 1, 0]
            definite = (cov[:, 0, 0] > 0) & (cov[:, 1, 1] > 0) & (det > 0)
            self.usable = (np.isfinite(m.depth) & (m.depth > 0) & np.isfinite(xy).all(axis=1)
                           & np.isfinite(cov).all(axis=(1, 2)) & definite)  # fmt: skip
            if self.on_ray:
                self.usable &= (m.depth_sigma > 0) & np.isfinite(m.bearing_sigma)


def matvec(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    return np.einsum("nij,nj->ni", a, x)


def combine(members: list[Source], rows: np.ndarray, camera, boxes: np.ndarray):
    """Fused z-depth, position and covariance of `members` at detections `rows`; the chi-square statistic, dof."""
    ray = [m for m in members if m.on_ray]
    plane = [m for m in members if not m.on_ray]
    statistic, dof, depth = np.zeros(len(rows)), 0, None
    points, covs = [m.xy[rows] for m in plane], [m.cov[rows] for m in plane]
    if ray:
        weights = np.stack([1 / m.depth_sigma[rows] ** 2 for m in ray])
        depths = np.stack([m.depth[rows] for m in ray])
        depth = (weights * depths).sum(axis=0) / weights.sum(axis=0)
        statistic += (weights * (depths - depth) ** 2).sum(axis=0)
        dof += len(ray) - 1
        sigma = np.sqrt(1 / weights.sum(axis=0))
        bearing, bearing_sigma = ray[0].bearing[rows], ray[0].bearing_sigma[rows]
        points.append(ground_positions(depth, bearing, boxes[rows], camera, None))
        covs.append(uncertainty.depth_bearing_cov(depth, bearing, sigma, bearing_sigma, camera, boxes[rows]))
    infos = [np.linalg.inv(c) for c in covs]
    cov = np.linalg.inv(sum(infos))
    xy = matvec(cov, sum(matvec(w, x) for w, x in zip(infos, points)))
    statistic += sum(np.einsum("ni,ni->n", x - xy, matvec(w, x - xy)) for w, x in zip(infos, points))
    dof += 2 * (len(points) - 1)
    if plane:
        depth = depth_on_ray(camera, boxes[rows], xy, cov)
    return depth, xy, cov, statistic, dof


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
        sources = []
        for k, m in enumerate(self.measurements(camera, detections, depth=depth, scan=scan)):
            if m is None:
                continue
            cov = m.cov(camera, boxes)
            if cov is None:
                raise ValueError(f"Fusion: {self.source_names[k]} gives no covariance; give it a noise model")
            sources.append(Source(k, m, ground_of(m, camera, boxes), cov))
        chosen = np.zeros(n, np.int64)
        for source in sources:
            chosen |= source.usable.astype(np.int64) << source.k
        depth_out, xy_out = np.full(n, np.nan), np.full((n, 2), np.nan)
        cov_out = np.full((n, 2, 2), np.nan)
        chosen = self.gate_sets(sources, chosen, camera, boxes, (depth_out, xy_out, cov_out))
        for source in sources:  # one estimate left: exactly that ranger's
            alone = chosen == 1 << source.k
            depth_out[alone], xy_out[alone], cov_out[alone] = source.depth[alone], source.xy[alone], source.cov[alone]
        result = Measurement(depth_out, rangers.bearings(camera, boxes), ground=xy_out, ground_cov=cov_out)
        result.sources, result.source_names = chosen, self.source_names
        return result

    def threshold(self, dof: int) -> float:
        if dof not in self._thresholds:
            self._thresholds[dof] = chi2_quantile(self.gate, dof)
        return self._thresholds[dof]

    def gate_sets(self, sources: list[Source], chosen: np.ndarray, camera, boxes, out) -> np.ndarray:
        """Each detection's consistent set of rangers (bit masks), writing fused results of sets of two or more.

        Detections with the same set are gated together; a failing set of three or
        more loses the member whose removal leaves the rest most consistent (the
        lowest chi2_z of their statistic), a failing pair keeps its first-listed.
        """
        chosen = chosen.copy()
        settled = np.array([bin(int(c)).count("1") <= 1 for c in chosen], dtype=bool)
        while not settled.all():
            for mask in np.unique(chosen[~settled]):
                rows = np.flatnonzero((chosen == mask) & ~settled)
                members = [s for s in sources if mask >> s.k & 1]
                depth, xy, cov, statistic, dof = combine(members, rows, camera, boxes)
                passed = statistic <= self.threshold(dof)
                for array, value in zip(out, (depth, xy, cov)):
                    array[rows[passed]] = value[passed]
                settled[rows[passed]] = True
                failed = rows[~passed]
                if not len(failed):
                    continue
                if len(members) == 2:
                    chosen[failed] = 1 << members[0].k
                    settled[failed] = True
                    continue
                scores = []
                for drop in members:
                    rest = [s for s in members if s is not drop]
                    *_, stat, rest_dof = combine(rest, failed, camera, boxes)
                    scores.append(chi2_z(stat, rest_dof))
                best = np.argmin(np.array(scores), axis=0)
                chosen[failed] = [mask & ~(1 << members[j].k) for j in best]
                settled[failed] = [bin(int(c)).count("1") <= 1 for c in chosen[failed]]
        return chosen


def ground_of(m: Measurement, camera, boxes: np.ndarray) -> np.ndarray:
    """A Measurement's ground positions: its own, or the box-centre ray at its z-depth."""
    return ground_positions(m.depth, m.bearing, boxes, camera, m.ground)


def depth_on_ray(camera, boxes: np.ndarray, xy: np.ndarray, cov: np.ndarray) -> np.ndarray:
    """Per row, the z-depth Z whose point on the box-centre ray is nearest xy in the metric cov^-1 (least squares)."""
    origin = np.zeros(2)
    mount = getattr(camera, "mount", None)
    if mount is not None and not mount.is_identity:
        origin = np.array([mount.x, mount.y])
    bearing = np.asarray(camera.box_bearing(boxes), dtype=np.float64).reshape(len(boxes))
    per_unit = ground_positions(np.ones(len(boxes)), bearing, boxes, camera, None) - origin
    weight = np.linalg.inv(cov)
    return np.einsum("ni,ni->n", per_unit, matvec(weight, xy - origin)) / np.einsum(
        "ni,ni->n", per_unit, matvec(weight, per_unit)
    )
