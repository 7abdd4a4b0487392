"""``rangefuse bag``: the ROS 2 node's pipeline, offline, on a rosbag2 or ROS 1 bag (read with rosbags).

Messages are taken in the bag's time order: CameraInfo, depth images,
LaserScans and Odometry update the latest of each, as the node's
subscriptions do, and each image goes through the detector and the
Pipeline (rangefuse.ros2.FrameRunner, the node's own). Writes
``observations.csv``: one row per valid observation, with its frame's stamp,
the track id and state, the ground position (in the odometry's frame when
the bag has odometry) and its covariance; and the tracks as the node
publishes them, into a rosbag2 ``tracks`` beside it: ``/tracks/poses``
(geometry_msgs/PoseArray) and ``/tracks/pose`` (one
geometry_msgs/PoseWithCovarianceStamped per confirmed or coasting track),
at each frame's stamp.
"""

from __future__ import annotations

import csv
import pathlib

import numpy as np

from .ros2 import FrameRunner, image_array, published_tracks, track_pose_values, yaw_quaternion_values

TOPICS = {"camera_info": "/camera_info", "image": "/image", "depth": "/depth", "scan": "/scan", "odom": "/odom"}
COLUMNS = ("t", "frame", "frame_id", "track_id", "track_state", "x", "y", "cov_xx", "cov_xy", "cov_yy")


def rosbags_modules():
    """rosbags' AnyReader, rosbag2 Writer and the ROS 2 Humble typestore."""
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.rosbag2 import Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError as error:
        raise ImportError(
            f"rangefuse bag reads bags with rosbags: pip install rosbags, or pip install '.[ros2]' "
            f"in rangefuse's clone ({error})"
        ) from None
    return AnyReader, Writer, get_typestore(Stores.ROS2_HUMBLE)


def with_progress(messages, total: int, progress: bool):
    """The messages, counted on a tqdm bar on stderr when `progress` (and tqdm is importable)."""
    if not progress:
        return messages
    try:
        from tqdm import tqdm
    except ImportError:
        return messages
    return tqdm(messages, total=total, unit="msg", desc="rangefuse bag")


def read_messages(path: pathlib.Path, topics: dict[str, str], progress: bool = False):
    """(role, message) in the bag's time order, for the topics of `topics` (role -> topic name)."""
    AnyReader, _, typestore = rosbags_modules()
    role_of = {topic: role for role, topic in topics.items()}
    with AnyReader([path], default_typestore=typestore) as reader:
        wanted = [c for c in reader.connections if c.topic in role_of]
        missing = sorted({topics["camera_info"], topics["image"]} - {c.topic for c in wanted})
        if missing:
            present = sorted({c.topic for c in reader.connections})
            raise ValueError(f"the bag has no topic {missing[0]!r}; it has {present}: name them with --topic ROLE=NAME")
        messages = with_progress(reader.messages(connections=wanted), sum(c.msgcount for c in wanted), progress)
        for connection, _, raw in messages:
            yield role_of[connection.topic], reader.deserialize(raw, connection.msgtype)


class TrackBag:
    """A rosbag2 of the tracks at each frame, as the node publishes them (module docstring)."""

    topics = {
        "/tracks/poses": "geometry_msgs/msg/PoseArray",
        "/tracks/pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
    }

    def __init__(self, path: pathlib.Path):
        _, Writer, self.typestore = rosbags_modules()
        self.types = self.typestore.types
        self.writer = Writer(path, version=8)

    def __enter__(self) -> TrackBag:
        self.writer.open()
        self.connections = {topic: self.writer.add_connection(topic, kind, typestore=self.typestore)
                            for topic, kind in self.topics.items()}  # fmt: skip
        return self

    def __exit__(self, *exc) -> None:
        self.writer.close()

    def write(self, runner: FrameRunner, stamp) -> None:
        """The runner's confirmed and coasting tracks at `stamp` (builtin_interfaces/Time)."""
        T = self.types
        header = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=stamp.sec, nanosec=stamp.nanosec),
                                          frame_id=runner.frame_id)  # fmt: skip
        poses, each = [], []
        for track in published_tracks(runner.tracker):
            x, y, heading, covariance = track_pose_values(track)
            qx, qy, qz, qw = yaw_quaternion_values(heading)
            orientation = T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw)
            pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                                               orientation=orientation)  # fmt: skip
            poses.append(pose)
            with_cov = T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.array(covariance))
            each.append(T["geometry_msgs/msg/PoseWithCovarianceStamped"](header=header, pose=with_cov))
        ns = stamp.sec * 10**9 + stamp.nanosec
        self.put("/tracks/poses", ns, T["geometry_msgs/msg/PoseArray"](header=header, poses=poses))
        for message in each:
            self.put("/tracks/pose", ns, message)

    def put(self, topic: str, ns: int, message) -> None:
        self.writer.write(self.connections[topic], ns, self.typestore.serialize_cdr(message, self.topics[topic]))


def run(
    path,
    detector,
    ranger=None,
    topics: dict[str, str] | None = None,
    *,
    tracks: TrackBag | None = None,
    progress: bool = False,
    slop: float = 0.1,
) -> tuple[list[dict], FrameRunner]:
    """The observation rows of every image of the bag, and the runner (its tracker holds the tracks);
    each frame's tracks also go to `tracks` when given. `progress` shows a bar of the messages read;
    `slop` is FrameRunner's (s)."""
    path = pathlib.Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no bag at {str(path)!r}")
    runner = FrameRunner(ranger, slop=slop)
    handlers = {"camera_info": runner.on_camera_info, "depth": runner.on_depth, "scan": runner.on_scan,
                "odom": runner.on_odometry}  # fmt: skip
    rows = []
    for role, msg in read_messages(path, {**TOPICS, **(topics or {})}, progress):
        if role != "image":
            handlers[role](msg)
            continue
        obs = runner.process(detector(image_array(msg)), msg.header.stamp)
        if obs is None:
            continue
        if tracks is not None:
            tracks.write(runner, msg.header.stamp)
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
    path = pathlib.Path(out) / "observations.csv"
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    return path
