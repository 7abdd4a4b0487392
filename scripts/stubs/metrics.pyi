"""Overloads of rangefuse._core.metrics that one compiled signature cannot state; scripts/make_stubs.py puts them in place of
the generated defs of the same names, which must take the same parameters."""

import typing

import numpy
import numpy.typing

@typing.overload
def accuracy(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[False] = False,
    return_count: typing.Literal[False] | None = None,
) -> float: ...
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
@typing.overload
def mae(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    return_counts: typing.Literal[False] = False,
    return_count: typing.Literal[False] | None = None,
) -> float: ...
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
) -> float: ...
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
) -> float: ...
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
) -> float: ...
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
) -> float: ...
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
@typing.overload
def delta_abs(
    truth: numpy.typing.ArrayLike,
    estimate: numpy.typing.ArrayLike,
    *,
    threshold: float,
    return_counts: typing.Literal[False] = False,
    return_count: typing.Literal[False] | None = None,
) -> float: ...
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
) -> float: ...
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
def derr(truth: float, estimate: float) -> float: ...
@typing.overload
def derr(truth: numpy.typing.ArrayLike, estimate: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
