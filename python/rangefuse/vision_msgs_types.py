"""The vision_msgs interface definitions rangefuse reads (ROS 2 Humble's vision_msgs 4.x), as .msg text.

vision_msgs does not install from PyPI, so ``rangefuse bag`` registers these
definitions with rosbags' typestore to read Detection2DArray messages from
bags. They are the interfaces' specifications, written out; the fields are
vision_msgs' own.
"""

from __future__ import annotations

DEFINITIONS = {
    "vision_msgs/msg/Point2D": "float64 x\nfloat64 y\n",
    "vision_msgs/msg/Pose2D": "vision_msgs/Point2D position\nfloat64 theta\n",
    "vision_msgs/msg/BoundingBox2D": "vision_msgs/Pose2D center\nfloat64 size_x\nfloat64 size_y\n",
    "vision_msgs/msg/ObjectHypothesis": "string class_id\nfloat64 score\n",
    "vision_msgs/msg/ObjectHypothesisWithPose": (
        "vision_msgs/ObjectHypothesis hypothesis\ngeometry_msgs/PoseWithCovariance pose\n"
    ),
    "vision_msgs/msg/Detection2D": (
        "std_msgs/Header header\nvision_msgs/ObjectHypothesisWithPose[] results\nvision_msgs/BoundingBox2D bbox\n"
        "string id\n"
    ),
    "vision_msgs/msg/Detection2DArray": "std_msgs/Header header\nvision_msgs/Detection2D[] detections\n",
}


def register(typestore) -> None:
    """Adds the definitions to a rosbags typestore (leaves any it has already)."""
    from rosbags.typesys import get_types_from_msg

    types = {}
    for name, text in DEFINITIONS.items():
        if name not in typestore.types:
            types.update(get_types_from_msg(text, name))
    if types:
        typestore.register(types)
