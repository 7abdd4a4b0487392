"""rangefuse: range, bearing and bird's-eye-view positions from boxes, depth and 2D LIDAR.

Conventions (see API.md): angles in radians unless a name ends in ``_deg``;
continuous pixel coordinates (pixel centre j + 0.5, boxes are xyxy and an
integer box equals a numpy slice); camera bearing positive to the right; the
ground frame is ROS REP-103 (x forward, y left); depth maps give z-depth.
"""

from . import datasets
from ._core import (
    FovCamera,
    InversePixelProjection,
    LaserScan,
    PinholeCamera,
    __version__,
    bev_from_camera,
    box_depth,
    cartesian_to_polar,
    clip_boxes,
    cxcywh_to_xyxy,
    depth_from_disparity,
    disp_to_depth,
    distance_from_size,
    focal_from_reference,
    iou,
    normalized_to_pixels,
    polar_to_cartesian,
    scale_boxes,
    shrink_boxes,
    xywh_to_xyxy,
)

__all__ = [
    "FovCamera",
    "InversePixelProjection",
    "LaserScan",
    "PinholeCamera",
    "__version__",
    "datasets",
    "bev_from_camera",
    "box_depth",
    "cartesian_to_polar",
    "clip_boxes",
    "cxcywh_to_xyxy",
    "depth_from_disparity",
    "disp_to_depth",
    "distance_from_size",
    "focal_from_reference",
    "iou",
    "normalized_to_pixels",
    "polar_to_cartesian",
    "scale_boxes",
    "shrink_boxes",
    "xywh_to_xyxy",
]
