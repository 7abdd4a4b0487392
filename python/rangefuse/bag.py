"""``rangefuse bag``: the ROS 2 node's pipeline, offline, on a rosbag2 or ROS 1 bag (read with rosbags).

Messages are taken in the bag's time order: CameraInfo, depth images,
LaserScans and Odometry update the latest of each, as the node's
subscriptions do, and each image goes through the detector and the
Pipeline (rangefuse.ros2.FrameRunner, the node's own). Writes
``observations.csv``: one row per valid observation, with its frame's stamp,
the track id and state, the ground position (in the odometry's frame when
the bag has odometry) and its covariance.
"""

from __future__ import annotations

import csv
import pathlib

from .ros2 import FrameRunner, image_array

TOPICS = {"camera_info": "/camera_info", "image": "/image", "depth": "/depth", "scan": "/scan", "odom": "/odom"}
COLUMNS = ("t", "frame", "frame_id", "track_id", "track_state", "x", "y", "cov_xx", "cov_xy", "cov_yy")


def read_messages(path: pathlib.Path, topics: dict[str, str]):
    """(role, message) in the bag's time order, for the topics of `topics` (role -> topic name)."""
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError as error:
        raise ImportError(f"rangefuse bag reads bags with rosbags: pip install 'rangefuse[ros2]' ({error})") from None
    role_of = {topic: role for role, topic in topics.items()}
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        wanted = [c for c in reader.connections if c.topic in role_of]
        missing = sorted({topics["camera_info"], topics["image"]} - {c.topic for c in wanted})
        if missing:
            present = sorted({c.topic for c in reader.connections})
            raise ValueError(f"the bag has no topic {missing[0]!r}; it has {present}: name them with --topic ROLE=NAME")
        for connection, _, raw in reader.messages(connections=wanted):
            yield role_of[connection.topic], reader.deserialize(raw, connection.msgtype)


def run(path, detector, ranger=None, topics: dict[str, str] | None = None) -> tuple[list[dict], FrameRunner]:
    """The observation rows of every image of the bag, and the runner (its tracker holds the tracks)."""
    path = pathlib.Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no bag at {str(path)!r}")
    runner = FrameRunner(ranger)
    handlers = {"camera_info": runner.on_camera_info, "depth": runner.on_depth, "scan": runner.on_scan,
                "odom": runner.on_odometry}  # fmt: skip
    rows = []
    for role, msg in read_messages(path, {**TOPICS, **(topics or {})}):
        if role != "image":
            handlers[role](msg)
            continue
        obs = runner.process(detector(image_array(msg)), msg.header.stamp)
        if obs is None:
            continue
        for i in range(len(obs)):
            if not obs.valid[i]:
                continue
            cov = obs.cov[i] if obs.cov is not None else [[float("nan")] * 2] * 2
            rows.append({"t": obs.t, "frame": runner.frames - 1, "frame_id": runner.frame_id,
                         "track_id": int(obs.track_id[i]), "track_state": obs.track_state[i],
                         "x": obs.x[i], "y": obs.y[i], "cov_xx": cov[0][0], "cov_xy": cov[0][1],
                         "cov_yy": cov[1][1]})  # fmt: skip
    return rows, runner


def write_csv(rows: list[dict], out) -> pathlib.Path:
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "observations.csv"
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    return path
