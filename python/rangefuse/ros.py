"""ROS messages, duck-typed (ROS 1 and ROS 2 field names): rangefuse does not depend on ROS."""

from __future__ import annotations

import numpy as np

from ._core import LaserScan, PinholeCamera


def _field(msg, *names):
    """The first of `names` that the message has, as an attribute or (ROS 2 messages as dicts) a key."""
    for name in names:
        if isinstance(msg, dict):
            if name in msg:
                return msg[name]
        elif hasattr(msg, name):
            return getattr(msg, name)
    raise ValueError(f"the message has none of the fields {', '.join(names)}; pass a sensor_msgs message or a dict")


def camera_from_camera_info(msg) -> PinholeCamera:
    """A PinholeCamera from sensor_msgs/CameraInfo (``K`` in ROS 1, ``k`` in ROS 2).

    ROS puts pixel centres at integers, so the principal point moves by +0.5
    (as ``PinholeCamera.from_opencv``).
    """
    k = np.asarray(_field(msg, "k", "K"), dtype=np.float64).reshape(3, 3)
    width, height = int(_field(msg, "width")), int(_field(msg, "height"))
    return PinholeCamera.from_opencv(k, width=width or None, height=height or None)


def scan_from_ros(msg) -> LaserScan:
    """A LaserScan from sensor_msgs/LaserScan (same field names in ROS 1 and ROS 2)."""
    return LaserScan(
        np.asarray(msg.ranges, dtype=np.float64),
        float(msg.angle_min),
        float(msg.angle_increment),
        range_min=float(msg.range_min),
        range_max=float(msg.range_max),
    )
