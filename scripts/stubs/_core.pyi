"""Overloads of rangefuse._core that one compiled signature cannot state; scripts/make_stubs.py puts them in place of
the generated defs of the same names, which must take the same parameters.

A per-box method given one box as a (4,) array returns a float at run time, as it does for a
4-tuple; these stubs type arrays of boxes as arrays."""

import typing

import numpy
import numpy.typing

# One real number: what a scalar-in, float-out overload takes.
_Scalar: typing.TypeAlias = float | numpy.floating[typing.Any] | numpy.integer[typing.Any]

class FovCamera:
    @typing.overload
    def box_bearing(self, boxes: tuple[float, float, float, float]) -> float: ...
    @typing.overload
    def box_bearing(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def bearing(self, u: float, v: float | None = None) -> float: ...
    @typing.overload
    def bearing(
        self, u: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike | None = None
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def elevation(self, v: float, u: float | None = None) -> float: ...
    @typing.overload
    def elevation(
        self, v: numpy.typing.ArrayLike, u: numpy.typing.ArrayLike | None = None
    ) -> numpy.typing.NDArray[numpy.float64]: ...

class PinholeCamera:
    @typing.overload
    def box_bearing(self, boxes: tuple[float, float, float, float]) -> float: ...
    @typing.overload
    def box_bearing(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def bearing(self, u: float, v: float | None = None) -> float: ...
    @typing.overload
    def bearing(
        self, u: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike | None = None
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def elevation(self, v: float, u: float | None = None) -> float: ...
    @typing.overload
    def elevation(
        self, v: numpy.typing.ArrayLike, u: numpy.typing.ArrayLike | None = None
    ) -> numpy.typing.NDArray[numpy.float64]: ...

@typing.overload
def focal_from_reference(
    distance: _Scalar,
    real_size: _Scalar,
    pixel_size: _Scalar,
) -> float: ...
@typing.overload
def focal_from_reference(
    distance: numpy.typing.ArrayLike, real_size: numpy.typing.ArrayLike, pixel_size: numpy.typing.ArrayLike
) -> numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def distance_from_size(
    focal_px: _Scalar,
    real_size: _Scalar,
    pixel_size: _Scalar,
) -> float: ...
@typing.overload
def distance_from_size(
    focal_px: numpy.typing.ArrayLike, real_size: numpy.typing.ArrayLike, pixel_size: numpy.typing.ArrayLike
) -> numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def depth_from_disparity(
    disparity: _Scalar,
    focal_px: float,
    baseline: float,
    doffs: float = 0.0,
) -> float: ...
@typing.overload
def depth_from_disparity(
    disparity: numpy.typing.ArrayLike, focal_px: float, baseline: float, doffs: float = 0.0
) -> numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def disp_to_depth(
    sigmoid: _Scalar,
    min_depth: float = 0.1,
    max_depth: float = 100.0,
) -> float: ...
@typing.overload
def disp_to_depth(
    sigmoid: numpy.typing.ArrayLike, min_depth: float = 0.1, max_depth: float = 100.0
) -> numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def polar_to_cartesian(
    r: _Scalar,
    angle: _Scalar,
) -> tuple[float, float]: ...
@typing.overload
def polar_to_cartesian(
    r: numpy.typing.ArrayLike, angle: numpy.typing.ArrayLike
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]: ...
@typing.overload
def cartesian_to_polar(
    x: _Scalar,
    y: _Scalar,
) -> tuple[float, float]: ...
@typing.overload
def cartesian_to_polar(
    x: numpy.typing.ArrayLike, y: numpy.typing.ArrayLike
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]: ...
@typing.overload
def bev_from_camera(
    range: _Scalar,
    bearing: _Scalar,
) -> tuple[float, float]: ...
@typing.overload
def bev_from_camera(
    range: numpy.typing.ArrayLike, bearing: numpy.typing.ArrayLike
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]: ...
@typing.overload
def box_depth(
    depth: numpy.typing.NDArray[numpy.uint8]
    | numpy.typing.NDArray[numpy.uint16]
    | numpy.typing.NDArray[numpy.float32]
    | numpy.typing.NDArray[numpy.float64],
    boxes: numpy.typing.ArrayLike,
    stat: str = "median",
    *,
    q: float | None = None,
    shrink: float | None = None,
    inner_weight: float | None = None,
    outer_weight: float | None = None,
    bin_width: float | None = None,
    valid_min: float | None = None,
    valid_max: float | None = None,
    scale: float = 1.0,
    boxes_size: tuple[float, float] | None = None,
    roi: float | None = None,
    return_counts: typing.Literal[False] = False,
    threads: int | None = None,
    return_count: typing.Literal[False] | None = None,
) -> numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def box_depth(
    depth: numpy.typing.NDArray[numpy.uint8]
    | numpy.typing.NDArray[numpy.uint16]
    | numpy.typing.NDArray[numpy.float32]
    | numpy.typing.NDArray[numpy.float64],
    boxes: numpy.typing.ArrayLike,
    stat: str = "median",
    *,
    q: float | None = None,
    shrink: float | None = None,
    inner_weight: float | None = None,
    outer_weight: float | None = None,
    bin_width: float | None = None,
    valid_min: float | None = None,
    valid_max: float | None = None,
    scale: float = 1.0,
    boxes_size: tuple[float, float] | None = None,
    roi: float | None = None,
    return_counts: typing.Literal[True],
    threads: int | None = None,
    return_count: bool | None = None,
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int64]]: ...
@typing.overload
def box_depth(
    depth: numpy.typing.NDArray[numpy.uint8]
    | numpy.typing.NDArray[numpy.uint16]
    | numpy.typing.NDArray[numpy.float32]
    | numpy.typing.NDArray[numpy.float64],
    boxes: numpy.typing.ArrayLike,
    stat: str = "median",
    *,
    q: float | None = None,
    shrink: float | None = None,
    inner_weight: float | None = None,
    outer_weight: float | None = None,
    bin_width: float | None = None,
    valid_min: float | None = None,
    valid_max: float | None = None,
    scale: float = 1.0,
    boxes_size: tuple[float, float] | None = None,
    roi: float | None = None,
    return_counts: bool = False,
    threads: int | None = None,
    return_count: typing.Literal[True],
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int64]]: ...

class BoxDepthStatistic(typing.NamedTuple):
    name: str
    options: tuple[str, ...]
    robust: bool
    efficiency: typing.Literal["as_mean", "as_median", "one_pixel"]
    summary: str

class Polynomial:
    @typing.overload
    def __call__(self, x: float) -> float: ...
    @typing.overload
    def __call__(self, x: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...

@typing.overload
def chi2_cdf(x: float, dof: int) -> float: ...
@typing.overload
def chi2_cdf(x: numpy.typing.ArrayLike, dof: numpy.typing.ArrayLike) -> float | numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def chi2_quantile(probability: float, dof: int) -> float: ...
@typing.overload
def chi2_quantile(
    probability: numpy.typing.ArrayLike, dof: numpy.typing.ArrayLike
) -> float | numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def chi2_z(statistic: float, dof: int) -> float: ...
@typing.overload
def chi2_z(
    statistic: numpy.typing.ArrayLike, dof: numpy.typing.ArrayLike
) -> float | numpy.typing.NDArray[numpy.float64]: ...

class InversePixelProjection:
    @typing.overload
    def diagonal(self, boxes: tuple[float, float, float, float]) -> float: ...
    @typing.overload
    def diagonal(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def forward(self, boxes: tuple[float, float, float, float]) -> float: ...
    @typing.overload
    def forward(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def lateral(self, boxes: tuple[float, float, float, float]) -> float: ...
    @typing.overload
    def lateral(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def bearing(self, boxes: tuple[float, float, float, float]) -> float: ...
    @typing.overload
    def bearing(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def locate(self, boxes: tuple[float, float, float, float]) -> tuple[float, float]: ...
    @typing.overload
    def locate(
        self, boxes: numpy.typing.ArrayLike
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]: ...

class LaserScan:
    @typing.overload
    def beam_index(self, angle: float) -> int: ...
    @typing.overload
    def beam_index(self, angle: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.int64]: ...
    @typing.overload
    def nearest_in_sector(self, angle_lo: float, angle_hi: float) -> tuple[float, float]: ...
    @typing.overload
    def nearest_in_sector(
        self, angle_lo: numpy.typing.ArrayLike, angle_hi: numpy.typing.ArrayLike
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]: ...

@typing.overload
def iou(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float: ...
@typing.overload
def iou(a: numpy.typing.ArrayLike, b: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
