"""rangefuse: range, bearing and bird's-eye-view positions from boxes, depth and 2D LIDAR.

Conventions (docs/conventions.md): angles in radians unless a name ends in ``_deg``;
continuous pixel coordinates (pixel centre j + 0.5, boxes are xyxy and an
integer box equals a numpy slice); camera bearing positive to the right; the
ground frame is ROS REP-103 (x forward, y left); depth maps give z-depth.
"""

import os as _os

from . import batch, datasets, depth_sources, metrics, plot, presets, synthetic, uncertainty
from ._core import (
    BoxDepthStatistic,
    FovCamera,
    LaserScan,
    LinearModel,
    Mount,
    PinholeCamera,
    Polynomial,
    Pose2D,
    Pose3D,
    Trajectory,
    __version__,
    available_isas,
    bev_from_camera,
    box_depth,
    box_depth_statistics,
    cartesian_to_polar,
    clip_boxes,
    cxcywh_to_xyxy,
    default_threads,
    depth_from_disparity,
    disp_to_depth,
    distance_from_size,
    fit_linear,
    fit_mount,
    fit_polynomial,
    fit_scale_shift,
    focal_from_reference,
    iou,
    isa,
    linear_sum_assignment,
    normalized_to_pixels,
    polar_to_cartesian,
    rpy_from_quaternion,
    scale_boxes,
    select_degree,
    set_isa,
    shrink_boxes,
    smooth_trajectory,
    xywh_to_xyxy,
    yaw_from_quaternion,
)
from ._paths import get_cmake_dir, get_include
from .calibration import CalibratedCamera, fit_camera
from .detections import Detections
from .fusion import Fusion
from .noise_fit import NoiseReport, fit_noise
from .pipeline import Observations, Pipeline
from .rangers import DepthMap, GroundPlane, InversePixelProjection, LaserSector, Measurement, Ranger, SizePrior
from .tracker import CallbackError, FinishedTrack, NearestNeighbourTracker, NoiseConsistency, Tracker, TrackEstimate

# RANGEFUSE_ISA=baseline|avx2|avx512 pins box_depth's kernels (default: the widest this CPU runs).
if _os.environ.get("RANGEFUSE_ISA"):
    set_isa(_os.environ["RANGEFUSE_ISA"])

__all__ = [
    "DepthMap",
    "Detections",
    "Fusion",
    "NoiseReport",
    "fit_noise",
    "GroundPlane",
    "LaserSector",
    "Measurement",
    "Ranger",
    "Observations",
    "Pipeline",
    "SizePrior",
    "Tracker",
    "TrackEstimate",
    "FinishedTrack",
    "CallbackError",
    "NoiseConsistency",
    "NearestNeighbourTracker",
    "FovCamera",
    "InversePixelProjection",
    "LaserScan",
    "LinearModel",
    "Mount",
    "Pose2D",
    "Pose3D",
    "PinholeCamera",
    "CalibratedCamera",
    "Polynomial",
    "Trajectory",
    "__version__",
    "batch",
    "datasets",
    "depth_sources",
    "metrics",
    "plot",
    "presets",
    "synthetic",
    "uncertainty",
    "available_isas",
    "bev_from_camera",
    "box_depth",
    "box_depth_statistics",
    "BoxDepthStatistic",
    "cartesian_to_polar",
    "clip_boxes",
    "cxcywh_to_xyxy",
    "default_threads",
    "depth_from_disparity",
    "disp_to_depth",
    "distance_from_size",
    "yaw_from_quaternion",
    "rpy_from_quaternion",
    "fit_linear",
    "fit_camera",
    "fit_mount",
    "get_cmake_dir",
    "get_include",
    "fit_polynomial",
    "fit_scale_shift",
    "focal_from_reference",
    "iou",
    "isa",
    "linear_sum_assignment",
    "normalized_to_pixels",
    "polar_to_cartesian",
    "scale_boxes",
    "select_degree",
    "set_isa",
    "shrink_boxes",
    "smooth_trajectory",
    "xywh_to_xyxy",
]
