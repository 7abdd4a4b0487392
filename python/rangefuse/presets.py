"""Each paper's published constants as ready objects.

Each function returns a fresh object and its docstring gives the unit and the
paper and equation the constants come from.
"""

from __future__ import annotations

import math

from ._core import LaserScan, LinearModel, Polynomial
from .rangers import InversePixelProjection


def fpv_to_bev_projection() -> InversePixelProjection:
    """K1 = 800 px, K2 = 7500 ft px, K3 = 1300 px: distances in **feet**.

    Translating Pedestrian Indoor Images Into Maps, eqs. 1-4 (Pixel 3a). K2 / h
    is read as the slant distance, which holds only near the optical axis.
    """
    return InversePixelProjection(800.0, 7500.0, 1300.0)


def grayscale_to_distance() -> Polynomial:
    """distance = 4.7e-3 g^2 - 1.9582 g + 211.833 for a grayscale depth value g.

    Translating Pedestrian Indoor Images Into Maps, eq. 5, with its printed
    "x^-2" read as x^2 (docs/methods.md). Distance in the paper's unit (cm); the curve
    falls over the useful range (vertex near g = 208).
    """
    return Polynomial([211.833, -1.9582, 4.7e-3])


def median_rgb_to_distance() -> LinearModel:
    """distance = 58.639 - 0.137 R + 0.073 G - 0.219 B over the box's median R, G, B.

    Monodepth-based Object Detection and Depth Sensing..., eq. 3.11; distance in
    metres, channels 0-255 (R, G, B order).
    """
    return LinearModel([-0.137, 0.073, -0.219], 58.639)


def monodepth2_depth_range() -> tuple[float, float]:
    """(min_depth, max_depth) = (0.1, 100.0) metres for `disp_to_depth`.

    Monodepth-based Object Detection and Depth Sensing..., eq. 3.7 (Monodepth2).
    """
    return (0.1, 100.0)


def hokuyo_utm30lx(ranges, range_min: float = 0.0, range_max: float = math.inf) -> LaserScan:
    """The Hokuyo UTM-30LX scan of the Trajectories paper, eq. 9: 1080 beams of 0.25 deg over 270 deg.

    Ranges in the caller's unit; the datasheet range is 0.1-30 m.
    """
    return LaserScan.hokuyo_utm30lx(ranges, range_min, range_max)
