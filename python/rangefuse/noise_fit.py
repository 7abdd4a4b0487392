"""Fitting a ranger's noise parameters to labelled observations (``rf.fit_noise``).

Given boxes of objects whose ground positions are known (surveyed, or from a
better sensor), the parameters theta of a ranger's noise model are those that
maximise the Gaussian likelihood of the observed errors e_i = xy_i - truth_i
under the covariances C_i(theta) the ranger reports:

    theta = argmin sum_i log det C_i(theta) + e_i^T C_i(theta)^-1 e_i.

The covariances come from the ranger itself (the C++ core for the built-in
ones); this module only searches theta (Nelder-Mead on log theta, so every
parameter stays positive). A ranger takes part by naming its noise attributes
in ``noise_parameters``.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from .detections import Detections
from .fusion import Fusion

# The 95 % quantile of chi-square with 2 degrees of freedom, -2 ln(0.05).
CHI2_95_2DOF = -2.0 * math.log(0.05)
# An observation beyond the 99.7 % quantile (the fusion gate's default) is an
# outlier: a robust fit leaves it out of the next round.
OUTLIER_NEES = -2.0 * math.log(1 - 0.997)
# Bounds of a fitted parameter (its units: fractions, pixels, radians, metres).
SMALLEST, LARGEST = 1e-6, 1e3


@dataclass(frozen=True)
class NoiseReport:
    """How honest a ranger's covariances are on labelled data, before and after ``fit_noise``.

    ``parameters`` maps each fitted name to (before, after). NEES is the mean
    of e^T C^-1 e over the ``count`` valid observations (2 when honest);
    ``inside`` the share of errors inside the 95 % ellipse (0.95 when honest);
    both over every observation, outliers included. ``outliers`` counts those
    a robust fit left out (NEES beyond the 99.7 % quantile). A Fusion's
    report has one report per ranger in ``members``, and its own NEES is that
    of the fused observations.
    """

    parameters: dict[str, tuple[float, float]]
    count: int
    nees_before: float
    nees_after: float
    inside_before: float
    inside_after: float
    members: tuple[NoiseReport, ...] = field(default=())
    outliers: int = 0

    def __str__(self) -> str:
        fitted = ", ".join(f"{name} {a:.4g} -> {b:.4g}" for name, (a, b) in self.parameters.items())
        lines = [f"{self.count} observations: NEES {self.nees_before:.3g} -> {self.nees_after:.3g}, inside the 95 % "
                 f"ellipse {self.inside_before:.1%} -> {self.inside_after:.1%}" + (f"; {fitted}" if fitted else "")
                 + (f"; {self.outliers} outliers left out" if self.outliers else "")]  # fmt: skip
        lines += ["  " + str(member).replace("\n", "\n  ") for member in self.members]
        return "\n".join(lines)


def noise_parameters(ranger) -> tuple[str, ...]:
    """The names of a ranger's noise attributes; a TypeError for a ranger that declares none."""
    names = getattr(ranger, "noise_parameters", None)
    if names is None:
        raise TypeError(f"{type(ranger).__name__} declares no noise_parameters: a plug-in ranger lists the names "
                        "of its noise attributes, e.g. noise_parameters = ('range_sigma',)")  # fmt: skip
    names = tuple(names)
    if not all(isinstance(name, str) and hasattr(ranger, name) for name in names):
        raise TypeError(f"{type(ranger).__name__}.noise_parameters must name attributes of it, got {names!r}")
    return names


def with_parameters(ranger, values: dict[str, float]):
    """A copy of the ranger with the given noise attributes."""
    out = copy.copy(ranger)
    for name in noise_parameters(ranger):
        setattr(out, name, float(getattr(ranger, name)))
    for name, value in values.items():
        setattr(out, name, float(value))
    return out


def as_frames(boxes, ground_xy, data: dict) -> list[tuple[np.ndarray, np.ndarray, dict]]:
    """[(boxes (N, 4), truth (N, 2), that frame's data)]: one frame, or lists of them."""
    many = isinstance(boxes, (list, tuple)) and len(boxes) > 0 and np.ndim(boxes[0]) == 2
    if not many:
        boxes, ground_xy = [boxes], [ground_xy]
        data = {key: [value] for key, value in data.items()}
    if not isinstance(ground_xy, (list, tuple)) or len(ground_xy) != len(boxes):
        raise ValueError(f"ground_xy must be a list of one (N, 2) array per frame of boxes ({len(boxes)} frames)")
    for key, values in data.items():
        if not isinstance(values, (list, tuple)) or len(values) != len(boxes):
            raise ValueError(f"{key}= must be a list of one value per frame ({len(boxes)} frames) when boxes is")
    frames = []
    for k, (b, g) in enumerate(zip(boxes, ground_xy)):
        detections = Detections.coerce(b)
        truth = np.asarray(g, dtype=np.float64)
        if truth.shape != (len(detections), 2):
            raise ValueError(f"ground_xy of frame {k} must have shape ({len(detections)}, 2), got {truth.shape}")
        frames.append((detections, truth, {key: values[k] for key, values in data.items()}))
    if not ({"depth", "scan"} & set(data)) and len(frames) > 1:  # nothing per frame but boxes: one pass
        merged = Detections(np.concatenate([d.xyxy for d, _, _ in frames]).reshape(-1, 4))
        frames = [(merged, np.concatenate([t for _, t, _ in frames]), {})]
    return frames


def errors_and_covariances(ranger, camera, frames) -> tuple[np.ndarray, np.ndarray]:
    """The errors (M, 2) and covariances (M, 2, 2) of the valid observations of every frame."""
    from .pipeline import Pipeline

    pipeline = Pipeline(camera, ranger)
    errors, covariances = [], []
    for detections, truth, data in frames:
        obs = pipeline.process(detections=detections, **data)
        if obs.cov is None:
            raise TypeError(f"{type(ranger).__name__} reports no covariance: there is no noise model to fit")
        keep = np.asarray(obs.valid) & np.isfinite(truth).all(axis=1)
        errors.append(obs.xy[keep] - truth[keep])
        covariances.append(obs.cov[keep])
    return np.concatenate(errors), np.concatenate(covariances)


def nees_of(errors: np.ndarray, covariances: np.ndarray) -> np.ndarray:
    """e^T C^-1 e per row."""
    return np.einsum("ni,ni->n", errors, np.linalg.solve(covariances, errors[..., None])[..., 0])


def consistency(errors: np.ndarray, covariances: np.ndarray) -> tuple[float, float]:
    """(mean NEES, share inside the 95 % ellipse) of errors against their covariances."""
    nees = nees_of(errors, covariances)
    return float(np.mean(nees)), float(np.mean(nees <= CHI2_95_2DOF))


def negative_log_likelihood(errors: np.ndarray, covariances: np.ndarray) -> float:
    sign, log_det = np.linalg.slogdet(covariances)
    if not (sign > 0).all():
        return math.inf
    return float(np.sum(log_det + nees_of(errors, covariances)))


def as_measured_with(ranger, camera):
    """The ranger as it measures with `camera`: its ``for_camera`` (GroundPlane on a calibrated camera), else itself."""
    for_camera = getattr(ranger, "for_camera", None)
    return for_camera(camera) if callable(for_camera) else ranger


def fit_one(ranger, camera, frames, names: tuple[str, ...], robust: bool):
    """The ranger with `names` fitted by maximum likelihood (from its values with `camera`), and its report."""
    ranger = as_measured_with(ranger, camera)
    errors, before_cov = errors_and_covariances(ranger, camera, frames)
    nees_before, inside_before = consistency(errors, before_cov) if len(errors) else (math.nan, math.nan)
    if not names:  # scoring only (held-out data)
        return with_parameters(ranger, {}), NoiseReport({}, len(errors), nees_before, nees_before, inside_before,
                                                        inside_before)  # fmt: skip
    if len(errors) < 2 * len(names) + 1:
        raise ValueError(f"fit_noise needs more valid observations than {len(errors)} to fit {len(names)} "
                         f"parameters of {type(ranger).__name__}")  # fmt: skip
    values = np.array([max(float(getattr(ranger, name)), 1e-3) for name in names])
    inliers = np.ones(len(errors), bool)
    if robust:  # the start's own outliers, unless it calls most observations outliers (a start far too confident)
        keep = nees_of(errors, before_cov) <= OUTLIER_NEES
        inliers = keep if keep.sum() >= max(len(errors) / 2, 2 * len(names) + 1) else inliers
    for _ in range(5 if robust else 1):
        values = maximum_likelihood(ranger, camera, frames, names, values, inliers)
        fitted = with_parameters(ranger, dict(zip(names, values)))
        if not robust:
            break
        e, c = errors_and_covariances(fitted, camera, frames)
        keep = nees_of(e, c) <= OUTLIER_NEES
        if np.array_equal(keep, inliers) or keep.sum() < 2 * len(names) + 1:
            break
        inliers = keep
    nees_after, inside_after = consistency(*errors_and_covariances(fitted, camera, frames))
    parameters = {name: (float(getattr(ranger, name)), float(v)) for name, v in zip(names, values)}
    return fitted, NoiseReport(parameters, len(errors), nees_before, nees_after, inside_before, inside_after,
                               outliers=int((~inliers).sum()))  # fmt: skip


def maximum_likelihood(ranger, camera, frames, names, start, rows) -> np.ndarray:
    """The values of `names` (from `start`) that maximise the likelihood of the errors in `rows`."""
    from scipy.optimize import minimize

    def values_of(log_values: np.ndarray) -> np.ndarray:
        return np.exp(np.clip(log_values, math.log(SMALLEST), math.log(LARGEST)))

    def cost(log_values: np.ndarray) -> float:
        trial = with_parameters(ranger, dict(zip(names, values_of(log_values))))
        errors, covariances = errors_and_covariances(trial, camera, frames)
        return negative_log_likelihood(errors[rows], covariances[rows])

    result = minimize(cost, np.log(start), method="Nelder-Mead",
                      options={"xatol": 1e-4, "fatol": 1e-6, "maxiter": 400 * len(names)})  # fmt: skip
    return values_of(result.x)


def fit_noise(ranger, camera, boxes, ground_xy, *, parameters=None, robust=None, **data):
    """A ranger of the same kind with its noise parameters fitted to labelled observations.

    ``boxes`` (N, 4) and ``ground_xy`` (N, 2) are the detections of objects and
    their true ground positions in the camera's base frame; ``**data`` is what
    ``Pipeline.process`` takes (``depth=``, ``scan=``, ``t=``). For several
    frames, pass lists: one boxes array, one ground_xy array and one value of
    each data argument per frame. The parameters maximise the Gaussian
    likelihood of the errors under the ranger's own covariances (see the
    module's docstring); ``parameters`` (names) fits a subset, by default all
    of ``ranger.noise_parameters``, and ``parameters=()`` fits nothing: the
    report then scores the ranger as it is (on held-out data, say).

    ``robust`` leaves out of the fit the observations beyond the 99.7 % NEES
    quantile (the fusion gate's): first those of the starting parameters
    (unless that is most of them), then those of each fit, up to five rounds.
    It is the default (None) for a Fusion's rangers: an occluded box read by a
    depth map is an outlier for the gate to reject, and a Gaussian stretched
    over it would let it through. A ranger alone has no gate, so by default it
    is fitted on every observation (plain maximum likelihood). On heavy-tailed
    but valid errors a robust fit is a little confident (held-out NEES 2.4 for
    Student-t(4) box edges, 2.1 plain). The report's NEES counts every
    observation either way.

    A Fusion's rangers are each fitted on their own observations and fused
    again with the same gate; its report holds one report per ranger.

    Returns the fitted ranger, with ``.report`` (a NoiseReport: NEES and the
    share inside the 95 % ellipse, before and after). Fit on some data and
    check on other data: a fit scores its own data kindly.
    """
    unknown = sorted(set(data) - {"depth", "scan", "t"})
    if unknown:
        raise TypeError(f"fit_noise got an unexpected keyword argument {unknown[0]!r}: its data are depth=, scan= "
                        "and t=, as Pipeline.process takes them")  # fmt: skip
    frames = as_frames(boxes, ground_xy, data)
    if isinstance(ranger, Fusion):
        return fit_fusion(ranger, camera, frames, parameters, True if robust is None else bool(robust))
    names = noise_parameters(ranger)
    if parameters is not None:
        unknown = sorted(set(parameters) - set(names))
        if unknown:
            raise ValueError(f"{type(ranger).__name__} has no noise parameter {unknown[0]!r}; it has {names}")
        names = tuple(parameters)
    fitted, report = fit_one(ranger, camera, frames, names, bool(robust))
    fitted.report = report
    return fitted


def fit_fusion(fusion: Fusion, camera, frames, parameters, robust: bool) -> Fusion:
    """Each ranger fitted on its own observations (or none, for parameters=()), fused with the same gate."""
    if parameters is not None and tuple(parameters):
        raise ValueError("parameters= names one ranger's attributes; a Fusion fits each ranger's own "
                         "(or parameters=() to score it as it is)")  # fmt: skip
    members = [fit_one(r, camera, frames, () if parameters is not None else noise_parameters(r), robust)
               for r in fusion.rangers]  # fmt: skip
    fitted = Fusion([m for m, _ in members], gate=fusion.gate)
    nees_before, inside_before = consistency(*errors_and_covariances(fusion, camera, frames))
    errors, cov = errors_and_covariances(fitted, camera, frames)
    nees_after, inside_after = consistency(errors, cov)
    fitted.report = NoiseReport({}, len(errors), nees_before, nees_after, inside_before, inside_after,
                                tuple(report for _, report in members))  # fmt: skip
    return fitted
