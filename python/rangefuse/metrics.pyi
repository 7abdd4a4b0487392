"""Type stubs for rangefuse.metrics (rangefuse._core.metrics); the flag is return_counts, return_count an alias."""

from typing import Literal, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

@overload
def accuracy(
    truth: ArrayLike,
    estimate: ArrayLike,
    *,
    return_counts: Literal[False] = False,
    return_count: Literal[False] | None = None,
) -> float: ...
@overload
def accuracy(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: Literal[True], return_count: bool | None = None
) -> tuple[float, int]: ...
@overload
def accuracy(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: bool = False, return_count: Literal[True]
) -> tuple[float, int]: ...
@overload
def mae(
    truth: ArrayLike,
    estimate: ArrayLike,
    *,
    return_counts: Literal[False] = False,
    return_count: Literal[False] | None = None,
) -> float: ...
@overload
def mae(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: Literal[True], return_count: bool | None = None
) -> tuple[float, int]: ...
@overload
def mae(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: bool = False, return_count: Literal[True]
) -> tuple[float, int]: ...
@overload
def mre(
    truth: ArrayLike,
    estimate: ArrayLike,
    *,
    return_counts: Literal[False] = False,
    return_count: Literal[False] | None = None,
) -> float: ...
@overload
def mre(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: Literal[True], return_count: bool | None = None
) -> tuple[float, int]: ...
@overload
def mre(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: bool = False, return_count: Literal[True]
) -> tuple[float, int]: ...
@overload
def r2(
    truth: ArrayLike,
    estimate: ArrayLike,
    *,
    return_counts: Literal[False] = False,
    return_count: Literal[False] | None = None,
) -> float: ...
@overload
def r2(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: Literal[True], return_count: bool | None = None
) -> tuple[float, int]: ...
@overload
def r2(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: bool = False, return_count: Literal[True]
) -> tuple[float, int]: ...
@overload
def rmse(
    truth: ArrayLike,
    estimate: ArrayLike,
    *,
    return_counts: Literal[False] = False,
    return_count: Literal[False] | None = None,
) -> float: ...
@overload
def rmse(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: Literal[True], return_count: bool | None = None
) -> tuple[float, int]: ...
@overload
def rmse(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: bool = False, return_count: Literal[True]
) -> tuple[float, int]: ...
@overload
def spearman(
    truth: ArrayLike,
    estimate: ArrayLike,
    *,
    return_counts: Literal[False] = False,
    return_count: Literal[False] | None = None,
) -> float: ...
@overload
def spearman(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: Literal[True], return_count: bool | None = None
) -> tuple[float, int]: ...
@overload
def spearman(
    truth: ArrayLike, estimate: ArrayLike, *, return_counts: bool = False, return_count: Literal[True]
) -> tuple[float, int]: ...
@overload
def delta_abs(
    truth: ArrayLike,
    estimate: ArrayLike,
    *,
    threshold: float,
    return_counts: Literal[False] = False,
    return_count: Literal[False] | None = None,
) -> float: ...
@overload
def delta_abs(
    truth: ArrayLike,
    estimate: ArrayLike,
    *,
    threshold: float,
    return_counts: Literal[True],
    return_count: bool | None = None,
) -> tuple[float, int]: ...
@overload
def delta_abs(
    truth: ArrayLike, estimate: ArrayLike, *, threshold: float, return_counts: bool = False, return_count: Literal[True]
) -> tuple[float, int]: ...
@overload
def delta_ratio(
    truth: ArrayLike,
    estimate: ArrayLike,
    *,
    k: float = 1.0,
    return_counts: Literal[False] = False,
    return_count: Literal[False] | None = None,
) -> float: ...
@overload
def delta_ratio(
    truth: ArrayLike,
    estimate: ArrayLike,
    *,
    k: float = 1.0,
    return_counts: Literal[True],
    return_count: bool | None = None,
) -> tuple[float, int]: ...
@overload
def delta_ratio(
    truth: ArrayLike, estimate: ArrayLike, *, k: float = 1.0, return_counts: bool = False, return_count: Literal[True]
) -> tuple[float, int]: ...
def binned_mae(truth: ArrayLike, estimate: ArrayLike, edges: ArrayLike = ...) -> NDArray[np.float64]: ...
def covariance(truth: ArrayLike, estimate: ArrayLike) -> NDArray[np.float64]: ...
def covariance_ellipse(x: ArrayLike, y: ArrayLike, n_std: float = 2.0) -> tuple[float, float, float, float, float]: ...
def ellipse_axes(
    cov: ArrayLike, n_std: float = 2.0
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]: ...
@overload
def derr(truth: float, estimate: float) -> float: ...
@overload
def derr(truth: ArrayLike, estimate: ArrayLike) -> NDArray[np.float64]: ...
