# Generated from the compiled module by scripts/make_stubs.py (make stubs): edit the bindings, not this.
"""
Scores of estimates against truth; NaN pairs are excluded.
"""

from __future__ import annotations

import typing

import numpy
import numpy.typing

__all__: list[str] = [
    "accuracy",
    "binned_mae",
    "covariance",
    "covariance_ellipse",
    "delta_abs",
    "delta_ratio",
    "derr",
    "ellipse_axes",
    "mae",
    "mre",
    "r2",
    "rmse",
    "spearman",
]

@typing.overload
def accuracy(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[False] = False,
    return_count: typing.Literal[False] | None = None,
) -> float:
    """
    FPV-to-BEV paper: mean of 1 - |e - g| / g in percent (truth <= 0 excluded).
    """

@typing.overload
def accuracy(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[True],
    return_count: bool | None = None,
) -> tuple[float, int]: ...
@typing.overload
def accuracy(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: bool = False,
    return_count: typing.Literal[True],
) -> tuple[float, int]: ...
def binned_mae(
    truth: numpy.typing.ArrayLike, estimate: numpy.typing.ArrayLike, edges: numpy.typing.ArrayLike = ...
) -> numpy.typing.NDArray[numpy.float64]:
    """
    MAE per truth band [edges[i], edges[i+1]) (Monodepth thesis Table 4.1); NaN for an empty band.
    """

def covariance(truth: numpy.typing.ArrayLike, estimate: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
    """
    The 2x2 sample covariance (ddof = 1, as np.cov) of truth and estimate; NaN with fewer than 2 pairs.
    """

def covariance_ellipse(
    x: numpy.typing.ArrayLike, y: numpy.typing.ArrayLike, n_std: typing.SupportsFloat | typing.SupportsIndex = 2.0
) -> tuple[float, float, float, float, float]:
    """
    The covariance ellipse of (x, y) (FPV-to-BEV paper, Fig. 9): (cx, cy, width, height, angle).

    width and height are the full major and minor axis lengths 2 n_std sqrt(eigenvalue);
    angle is the major axis's direction in radians from +x (matplotlib's Ellipse
    takes degrees: np.degrees(angle)).
    """

@typing.overload
def delta_abs(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    threshold: float,
    return_counts: typing.Literal[False] = False,
    return_count: typing.Literal[False] | None = None,
) -> float:
    """
    Share of pairs with |estimate - truth| <= threshold (UGV thesis 4.1, an absolute delta).

    A NaN estimate (a missed detection) is skipped; an infinite one counts as a miss.
    """

@typing.overload
def delta_abs(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    threshold: float,
    return_counts: typing.Literal[True],
    return_count: bool | None = None,
) -> tuple[float, int]: ...
@typing.overload
def delta_abs(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    threshold: float,
    return_counts: bool = False,
    return_count: typing.Literal[True],
) -> tuple[float, int]: ...
@typing.overload
def delta_ratio(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    k: float = 1.0,
    return_counts: typing.Literal[False] = False,
    return_count: typing.Literal[False] | None = None,
) -> float:
    """
    Share of pairs with max(estimate/truth, truth/estimate) < 1.25**k (the depth-benchmark delta).

    A NaN estimate (a missed detection) is skipped; a non-positive or infinite estimate is an impossible
    depth and counts as a miss, never as an exclusion. Pairs with truth <= 0 are excluded.
    """

@typing.overload
def delta_ratio(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    k: float = 1.0,
    return_counts: typing.Literal[True],
    return_count: bool | None = None,
) -> tuple[float, int]: ...
@typing.overload
def delta_ratio(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    k: float = 1.0,
    return_counts: bool = False,
    return_count: typing.Literal[True],
) -> tuple[float, int]: ...
@typing.overload
def derr(truth: float, estimate: float) -> float:
    """
    Trajectories paper eq. 10: DERR = |Z - Z'| / Z per pair (a fraction; x100 for Table 1's percent).
    """

@typing.overload
def derr(truth: numpy.typing.ArrayLike, estimate: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
def ellipse_axes(
    cov: numpy.typing.ArrayLike, n_std: typing.SupportsFloat | typing.SupportsIndex = 2.0
) -> tuple[
    numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]
]:
    """
    The n_std ellipses of 2x2 covariances (N, 2, 2): (width, height, angle), each (N,).

    width and height are the full major and minor axis lengths 2 n_std sqrt(eigenvalue),
    angle the major axis's direction in radians from +x, as covariance_ellipse.
    """

@typing.overload
def mae(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[False] = False,
    return_count: typing.Literal[False] | None = None,
) -> float:
    """
    Mean absolute error.
    """

@typing.overload
def mae(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[True],
    return_count: bool | None = None,
) -> tuple[float, int]: ...
@typing.overload
def mae(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: bool = False,
    return_count: typing.Literal[True],
) -> tuple[float, int]: ...
@typing.overload
def mre(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[False] = False,
    return_count: typing.Literal[False] | None = None,
) -> float:
    """
    Mean relative error |e - g| / g in percent (pairs with truth <= 0 excluded).
    """

@typing.overload
def mre(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[True],
    return_count: bool | None = None,
) -> tuple[float, int]: ...
@typing.overload
def mre(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: bool = False,
    return_count: typing.Literal[True],
) -> tuple[float, int]: ...
@typing.overload
def r2(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[False] = False,
    return_count: typing.Literal[False] | None = None,
) -> float:
    """
    1 - SS_res / SS_tot of the estimate as a prediction of the truth.
    """

@typing.overload
def r2(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[True],
    return_count: bool | None = None,
) -> tuple[float, int]: ...
@typing.overload
def r2(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: bool = False,
    return_count: typing.Literal[True],
) -> tuple[float, int]: ...
@typing.overload
def rmse(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[False] = False,
    return_count: typing.Literal[False] | None = None,
) -> float:
    """
    Root mean squared error.
    """

@typing.overload
def rmse(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[True],
    return_count: bool | None = None,
) -> tuple[float, int]: ...
@typing.overload
def rmse(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: bool = False,
    return_count: typing.Literal[True],
) -> tuple[float, int]: ...
@typing.overload
def spearman(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[False] = False,
    return_count: typing.Literal[False] | None = None,
) -> float:
    """
    Spearman rank correlation, ties given their average rank (as scipy.stats.spearmanr).
    """

@typing.overload
def spearman(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[True],
    return_count: bool | None = None,
) -> tuple[float, int]: ...
@typing.overload
def spearman(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: bool = False,
    return_count: typing.Literal[True],
) -> tuple[float, int]: ...
