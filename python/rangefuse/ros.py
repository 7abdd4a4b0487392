"""ROS messages, duck-typed (ROS 1 and ROS 2 field names): rangefuse does not depend on ROS."""

from __future__ import annotations

import math

import numpy as np

from ._core import LaserScan, PinholeCamera

# The sensor_msgs/distortion_models names rangefuse reads (as image_geometry does).
DISTORTION_MODELS = ("plumb_bob", "rational_polynomial", "equidistant")


def _field(msg, *names, default=None, required=True):
    """The first of `names` that the message has, as an attribute or (ROS 2 messages as dicts) a key."""
    for name in names:
        if isinstance(msg, dict):
            if name in msg:
                return msg[name]
        elif hasattr(msg, name):
            return getattr(msg, name)
    if required:
        raise ValueError(f"the message has none of the fields {', '.join(names)}; pass a sensor_msgs message or a dict")
    return default


def _matrix(msg, names, shape, required=False):
    values = _field(msg, *names, required=required)
    if values is None or np.size(values) == 0:
        return None
    array = np.asarray(values, dtype=np.float64)
    if array.size != shape[0] * shape[1]:
        raise ValueError(f"CameraInfo {names[-1]} must hold {shape[0] * shape[1]} numbers, got {array.size}")
    return array.reshape(shape)


def _binning_and_roi(msg):
    """(binning_x, binning_y) (0 means 1, as image_geometry reads it) and the ROI (x, y, width, height)."""
    bx = int(_field(msg, "binning_x", default=0, required=False) or 0) or 1
    by = int(_field(msg, "binning_y", default=0, required=False) or 0) or 1
    roi = _field(msg, "roi", default=None, required=False)
    x, y, w, h = (0, 0, 0, 0)
    if roi is not None:
        names = ("x_offset", "y_offset", "width", "height")
        x, y, w, h = (int(_field(roi, name, default=0, required=False)) for name in names)
    return bx, by, (x, y, w, h)


def _adjust(matrix, bx, by, roi):
    """image_geometry's K / P for binning and ROI: shift the principal point by the ROI offset, then scale."""
    m = matrix.copy()
    m[0, 2] -= roi[0]
    m[1, 2] -= roi[1]
    m[0, 0] /= bx
    m[0, 2] /= bx
    m[1, 1] /= by
    m[1, 2] /= by
    if m.shape[1] == 4:
        m[0, 3] /= bx
        m[1, 3] /= by
    return m


def camera_from_camera_info(msg, rectified: bool = False) -> PinholeCamera:
    """A PinholeCamera from sensor_msgs/CameraInfo, as ROS image_geometry's PinholeCameraModel reads it.

    Reads ``K``, ``D``, ``distortion_model``, ``R``, ``P``, ``binning_x/y`` and ``roi``
    (ROS 1 upper-case or ROS 2 lower-case names; a message object or a dict).

    Parameters
    ----------
    msg : sensor_msgs/CameraInfo or dict
    rectified : bool
        False (default): the raw image's camera, K with the distortion D, so raw
        detector boxes range correctly. True: image_geometry's rectified model,
        P's 3x3 part and no distortion (fx = P[0], fy = P[5], cx = P[2],
        cy = P[6]), for images that were rectified (image_proc's image_rect).

    Binning and ROI rescale and shift the intrinsics as image_geometry's
    fx()/cx() do, and the width and height are the binned ROI's. ROS puts pixel
    centres at integers, so the principal point moves by +0.5 (as
    ``PinholeCamera.from_opencv``). An all-zero K (an uncalibrated camera) is a
    ValueError.
    """
    k = _matrix(msg, ("k", "K"), (3, 3), required=True)
    if k is None or not np.any(k):
        raise ValueError("CameraInfo K is all zero: the camera is uncalibrated (calibrate it, e.g. camera_calibration)")
    width, height = int(_field(msg, "width")), int(_field(msg, "height"))
    bx, by, roi = _binning_and_roi(msg)
    size_w = (roi[2] or width) // bx or None
    size_h = (roi[3] or height) // by or None
    if rectified:
        p = _matrix(msg, ("p", "P"), (3, 4))
        if p is None or not np.any(p[:, :3]):
            raise ValueError("CameraInfo P is all zero: there is no rectified model; use rectified=False")
        if p[0, 3] != 0 or p[1, 3] != 0:
            raise ValueError(
                "CameraInfo P has a translation (Tx, Ty != 0: the second camera of a stereo pair), whose rays start "
                "at the other camera's centre; use the first camera's CameraInfo or rectified=False"
            )
        return PinholeCamera.from_opencv(_adjust(p, bx, by, roi)[:, :3], width=size_w, height=size_h)
    d = np.asarray(_field(msg, "d", "D", default=(), required=False), dtype=np.float64).reshape(-1)
    model = str(_field(msg, "distortion_model", default="", required=False) or "")
    dist = None
    if d.size and np.any(d):
        if model not in DISTORTION_MODELS:
            raise ValueError(f"CameraInfo distortion_model {model!r} is not one of {', '.join(DISTORTION_MODELS)}")
        dist = d[:8] if model == "rational_polynomial" and d.size > 8 and not np.any(d[8:]) else d
    model = model if dist is not None else "plumb_bob"
    return PinholeCamera.from_opencv(_adjust(k, bx, by, roi), width=size_w, height=size_h, dist=dist, model=model)


def scan_from_ros(msg) -> LaserScan:
    """A LaserScan from sensor_msgs/LaserScan (same field names in ROS 1 and ROS 2; an object or a dict)."""
    return LaserScan(
        np.asarray(_field(msg, "ranges"), dtype=np.float64),
        float(_field(msg, "angle_min")),
        float(_field(msg, "angle_increment")),
        range_min=float(_field(msg, "range_min")),
        range_max=float(_field(msg, "range_max")),
    )


# derived_object_msgs/Object constants.
OBJECT_DETECTED, OBJECT_TRACKED, CLASSIFICATION_UNKNOWN = 0, 1, 0


def covariance_36(block) -> list[float]:
    """A 6x6 row-major covariance over (x, y, z, roll, pitch, yaw) with the (x, y) block filled, the rest zero."""
    full = np.zeros((6, 6))
    full[:2, :2] = block
    return full.reshape(-1).tolist()


# builtin_interfaces/Time holds sec as an int32.
MAX_STAMP = 2**31 - 1


def ros_header(frame_id: str, stamp: float | None) -> dict[str, object]:
    """std_msgs/Header with the stamp (seconds) split into sec and nanosec.

    A stamp must be a finite number of seconds in [-2^31, 2^31) (ROS Time's
    int32 sec); anything else is a ValueError or TypeError naming ``stamp``.
    """
    if stamp is not None and (isinstance(stamp, bool) or not isinstance(stamp, (int, float, np.integer, np.floating))):
        raise TypeError(f"stamp must be a time in seconds (a number) or None, got {stamp!r}")
    seconds = 0.0 if stamp is None else float(stamp)
    if not (math.isfinite(seconds) and -(2**31) <= seconds < MAX_STAMP + 1):
        raise ValueError(f"stamp must be finite seconds within ROS Time's int32 range [-2^31, 2^31), got {stamp!r}")
    sec = math.floor(seconds)
    nanosec = min(int(round((seconds - sec) * 1e9)), 999_999_999)
    return {"frame_id": frame_id, "stamp": {"sec": int(sec), "nanosec": nanosec}}


def object_message(object_id, detection_level, position, position_cov, frame_id, stamp, *, velocity=None,
                   velocity_cov=None) -> dict[str, object]:  # fmt: skip
    """A dict shaped like derived_object_msgs/ObjectWithCovariance (the message's own field names; no ROS import).

    Only the ground (x, y) blocks are estimated: the covariances' rows and columns
    of z and the angles are zero, as are the twist of an untracked detection and
    the acceleration.
    """
    zero3 = {"x": 0.0, "y": 0.0, "z": 0.0}
    x, y = (float(v) for v in position)
    vx, vy = (0.0, 0.0) if velocity is None else (float(v) for v in velocity)
    return {
        "header": ros_header(frame_id, stamp),
        "id": int(object_id),
        "detection_level": int(detection_level),
        "object_classified": False,
        "pose": {
            "pose": {"position": {"x": x, "y": y, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
            "covariance": covariance_36(position_cov),
        },
        "twist": {
            "twist": {"linear": {"x": vx, "y": vy, "z": 0.0}, "angular": dict(zero3)},
            "covariance": covariance_36(np.zeros((2, 2)) if velocity_cov is None else velocity_cov),
        },
        "accel": {"accel": {"linear": dict(zero3), "angular": dict(zero3)}, "covariance": [0.0] * 36},
        "classification": CLASSIFICATION_UNKNOWN,
        "classification_certainty": 0,
        "classification_age": 0,
    }


def _pose_with_covariance(msg):
    """(position, quaternion [x, y, z, w], 6x6 covariance or None) of an Odometry or PoseWithCovariance[Stamped]."""
    with_cov = msg  # PoseWithCovariance: pose (with position) and covariance; Odometry wraps one in .pose
    for _ in range(2):
        pose = _field(with_cov, "pose")
        if _field(pose, "position", required=False) is not None:
            break
        with_cov = pose
    position, orientation = _field(pose, "position"), _field(pose, "orientation")
    q = [float(_field(orientation, name)) for name in ("x", "y", "z", "w")]
    if not math.isclose(sum(v * v for v in q), 1.0, rel_tol=1e-3):
        raise ValueError(f"pose.orientation must be a unit quaternion (x, y, z, w), got {q}")
    covariance = _field(with_cov, "covariance", required=False)
    cov = None
    if covariance is not None and np.size(covariance):
        full = np.asarray(covariance, dtype=np.float64)
        if full.size != 36:
            raise ValueError(f"pose.covariance must have 36 entries (6x6 row-major), got {full.size}")
        cov = full.reshape(6, 6)
    return position, q, cov


def pose_from_odometry(msg):
    """An rf.Pose2D from a nav_msgs/Odometry (or geometry_msgs PoseWithCovariance[Stamped]) message or dict.

    Reads ``pose.pose.position`` (x, y), the yaw of ``pose.pose.orientation``
    (as tf2's getYaw) and the (x, y, yaw) block of the 6x6 row-major
    ``pose.covariance`` (rows and columns 0, 1, 5); a missing covariance is
    zero. The pose is that of ``child_frame_id`` (base_link) in ``header.frame_id`` (odom).
    """
    from ._core import Pose2D, yaw_from_quaternion

    position, q, cov = _pose_with_covariance(msg)
    planar = None if cov is None else cov[np.ix_([0, 1, 5], [0, 1, 5])]
    return Pose2D(float(_field(position, "x")), float(_field(position, "y")), yaw_from_quaternion(*q), planar)


def pose3d_from_odometry(msg):
    """An rf.Pose3D from a nav_msgs/Odometry (or geometry_msgs PoseWithCovariance[Stamped]) message or dict.

    Reads the position (x, y, z), the roll, pitch and yaw of the orientation
    (rf.rpy_from_quaternion, as tf2's getRPY) and the whole 6x6 row-major
    covariance of (x, y, z, roll, pitch, yaw); a missing covariance is zero.
    Wheel odometry often marks z, roll and pitch as unobserved with variances
    such as 1e6: a Pose3D propagates them into every world position, so a
    planar robot takes Pose2D.from_odometry instead.
    """
    from ._core import Pose3D, rpy_from_quaternion

    position, q, cov = _pose_with_covariance(msg)
    x, y = float(_field(position, "x")), float(_field(position, "y"))
    z = float(_field(position, "z", default=0.0, required=False))  # a dict may leave it out
    return Pose3D(x, y, z, *rpy_from_quaternion(*q), cov)
