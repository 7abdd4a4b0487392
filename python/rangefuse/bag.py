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
import math
import pathlib
from collections import Counter, deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import vision_msgs_types
from .ros2 import (
    FrameRunner,
    boxes_from_detection_array,
    image_array,
    published_tracks,
    track_pose_values,
    yaw_quaternion_values,
)

TOPICS = {"camera_info": "/camera_info", "image": "/image", "depth": "/depth", "scan": "/scan", "odom": "/odom",
          "detections": "/detections"}  # fmt: skip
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
    typestore = get_typestore(Stores.ROS2_HUMBLE)
    vision_msgs_types.register(typestore)  # Detection2DArray, which no PyPI package ships
    return AnyReader, Writer, typestore


def with_progress(messages, total: int, progress: bool):
    """The messages, counted on a tqdm bar on stderr when `progress` (and tqdm is importable)."""
    if not progress:
        return messages
    try:
        from tqdm import tqdm
    except ImportError:
        return messages
    return tqdm(messages, total=total, unit="msg", desc="rangefuse bag")


def open_reader(path: pathlib.Path, typestore):
    """rosbags' AnyReader on `path`, opened; a missing, empty or unreadable bag is one ValueError naming it."""
    AnyReader, _, _ = rosbags_modules()
    try:
        reader = AnyReader([path], default_typestore=typestore)
        reader.open()
    except Exception as error:  # rosbags raises its own errors, and OSError, sqlite3 or struct ones, for a bad file
        raise ValueError(f"{path} is not a bag rosbags can read (a rosbag2 folder or a ROS 1 .bag): "
                         f"{type(error).__name__}: {error}") from None  # fmt: skip
    return reader


def frames_role(connection, role_of: dict, detections: bool) -> bool:
    """Whether a connection is read: frames come from images (with a detector) or from detections, not both."""
    role = role_of[connection.topic]
    return role != ("image" if detections else "detections")


def read_messages(path: pathlib.Path, topics: dict[str, str], progress: bool = False, detections: bool = False):
    """Each Message in the bag's time order, for the topics of `topics` (role -> topic name).

    Frames are the images (for a detector), or with `detections` the vision_msgs/Detection2DArray messages.
    Its decode() deserializes it: a torn message raises there, costing that message alone. A bag damaged
    part way raises BagDamaged from the iteration, after every message before the damage.
    """
    _, _, typestore = rosbags_modules()
    role_of = {topic: role for role, topic in topics.items()}
    reader = open_reader(path, typestore)
    try:
        wanted = [c for c in reader.connections if c.topic in role_of and frames_role(c, role_of, detections)]
        frames = topics["detections"] if detections else topics["image"]
        missing = sorted({topics["camera_info"], frames} - {c.topic for c in wanted})
        if missing:
            present = sorted({c.topic for c in reader.connections})
            raise ValueError(f"the bag has no topic {missing[0]!r}; it has {present}: name them with --topic ROLE=NAME")
        messages = with_progress(reader.messages(connections=wanted), sum(c.msgcount for c in wanted), progress)
        index = -1
        try:
            for index, (connection, ns, raw) in enumerate(messages):
                decode = lambda raw=raw, kind=connection.msgtype: reader.deserialize(raw, kind)  # noqa: E731
                yield Message(index, role_of[connection.topic], connection.topic, ns, decode)
        except Exception as error:  # rosbags', sqlite3's, struct's and OSError for a file cut or overwritten
            raise BagDamaged(f"{path}: unreadable after message {index}: {type(error).__name__}: {error}") from None
    finally:
        try:
            reader.close()
        except Exception:  # closing a damaged bag may fail too; what was read stands
            pass


@dataclass
class Message:
    """A message of the bag: its index, role, topic, record time (ns) and its decoder."""

    index: int
    role: str
    topic: str
    ns: int
    decode: Callable


class BagDamaged(Exception):
    """A bag that cannot be read past some message (truncated, overwritten): the message says where."""


@dataclass
class BagSummary:
    """What a run of a bag read and did: messages, images, frames tracked, skipped frames by reason, bad
    messages (index, topic, reason), and the damage that ended it early (None: read to the end)."""

    messages: int = 0
    images: int = 0
    frames: int = 0
    skipped: Counter = field(default_factory=Counter)
    bad: list = field(default_factory=list)
    damaged: str | None = None
    fallbacks: Counter = field(default_factory=Counter)  # a Fusion's rows, by the rangers they went without

    def line(self) -> str:
        skipped = sum(self.skipped.values())
        reasons = "; ".join(f"{n} {reason}" for reason, n in self.skipped.most_common())
        text = (f"{self.messages} messages read: {self.images} images, {self.frames} frames tracked, {skipped} "
                f"skipped{f' ({reasons})' if reasons else ''}, {len(self.bad)} bad messages")  # fmt: skip
        if self.fallbacks:
            text += "; fused rows without " + ", ".join(f"{' and '.join(k)}: {n}" for k, n in self.fallbacks.items())
        return text + (f"; stopped early: {self.damaged}" if self.damaged else "")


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
    on_rows=None,
) -> tuple[list[dict], FrameRunner, BagSummary]:
    """The observation rows of every image of the bag (through `detector`; None: every vision_msgs
    Detection2DArray of the detections topic instead), the runner (its tracker holds the tracks) and a
    BagSummary. Each frame's tracks go to `tracks` and its rows to `on_rows(rows)` as the frame is processed,
    so that a later failure costs nothing before it. An image is held until the bag's time passes its own by
    `slop`, so that a depth image or scan recorded just after it is still its partner (FrameRunner pairs the
    nearest within slop). A message that does not decode, or that the detector,
    the camera model or the pipeline refuses, costs that message alone: it is counted in summary.bad with its
    index, topic and reason. A bag damaged part way is read up to the damage (summary.damaged says where).
    `progress` shows a bar of the messages read; `slop` is FrameRunner's (s)."""
    path = pathlib.Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no bag at {str(path)!r}")
    runner = FrameRunner(ranger, slop=slop)
    handlers = {"camera_info": runner.on_camera_info, "depth": runner.on_depth, "scan": runner.on_scan,
                "odom": runner.on_odometry}  # fmt: skip
    rows: list[dict] = []
    summary = BagSummary()
    pending: deque = deque()  # images held for `slop` s of the bag's time: their partners may follow them

    def release(until_ns: float) -> None:
        while pending and pending[0][0].ns < until_ns:
            message, image = pending.popleft()
            frame_rows = guarded(message, lambda image=image: take_image(runner, image, detector, tracks, summary),
                                 summary)  # fmt: skip
            rows.extend(frame_rows or [])
            if on_rows is not None and frame_rows:
                on_rows(frame_rows)

    try:
        for message in read_messages(path, {**TOPICS, **(topics or {})}, progress, detections=detector is None):
            release(message.ns - slop * 1e9)
            summary.messages += 1
            summary.images += message.role in ("image", "detections")
            msg = guarded(message, message.decode, summary)
            if msg is None:
                continue
            if message.role in ("image", "detections"):
                pending.append((message, msg))
            else:
                guarded(message, lambda role=message.role, msg=msg: handlers[role](msg), summary)
    except BagDamaged as damage:
        summary.damaged = str(damage)
    release(math.inf)
    return rows, runner, summary


def guarded(message: Message, step: Callable, summary: BagSummary):
    """step()'s result; None, with the message counted bad, when it fails (the message's own fault: a torn
    image, a CameraInfo of NaN, a detector that raises)."""
    try:
        result = step()
    except Exception as error:
        summary.bad.append((message.index, message.topic, f"{type(error).__name__}: {error}"))
        return None
    return True if result is None else result


def take_image(runner: FrameRunner, msg, detector, tracks, summary: BagSummary) -> list[dict]:
    """An image through the detector and the runner (or, without a detector, a Detection2DArray's boxes): its
    frame's rows (none while a frame is skipped)."""
    if detector is None:
        obs = runner.process(boxes_from_detection_array(msg), msg.header.stamp)
    else:
        obs = runner.process(detector(image_array(msg)), msg.header.stamp, (msg.width, msg.height))
    if obs is None:
        summary.skipped[runner.skipped.replace(": frame skipped", "")] += 1
        return []
    summary.frames += 1
    count_fallbacks(obs, summary.fallbacks)
    if tracks is not None:
        tracks.write(runner, msg.header.stamp)
    frame_rows = []
    for i in np.flatnonzero(obs.valid):
        cov = obs.cov[i] if obs.cov is not None else [[float("nan")] * 2] * 2
        frame_rows.append({"t": obs.t, "frame": runner.frames - 1, "frame_id": runner.frame_id,
                           "track_id": int(obs.track_id[i]), "track_state": obs.track_state[i],
                           "x": obs.x[i], "y": obs.y[i], "cov_xx": cov[0][0], "cov_xy": cov[0][1],
                           "cov_yy": cov[1][1]})  # fmt: skip
    return frame_rows


def count_fallbacks(obs, fallbacks: Counter) -> None:
    """Counts a Fusion's valid rows by the rangers missing from their sources (a row of the size prior alone
    when the depth map had no depth there: ("DepthMap",)); nothing for a lone ranger."""
    names = getattr(obs, "source_names", None)
    if obs.sources is None or not names or len(names) < 2:
        return
    for mask in obs.sources[obs.valid]:
        missing = tuple(name for j, name in enumerate(names) if not (int(mask) >> j) & 1)
        if missing:
            fallbacks[missing] += 1


class CsvRows:
    """observations.csv in `out`, written a frame at a time (its header first) and flushed after each frame.

    The file is made at the first rows, or by finish() for a bag with none: a run refused before it read a
    frame leaves no file behind.
    """

    def __init__(self, out):
        self.path = pathlib.Path(out) / "observations.csv"
        self.handle = None

    def __call__(self, rows: list[dict]) -> None:
        if self.handle is None:
            self.handle = self.path.open("w", newline="")
            self.writer = csv.DictWriter(self.handle, fieldnames=COLUMNS)
            self.writer.writeheader()
        self.writer.writerows(rows)
        self.handle.flush()

    def finish(self) -> None:
        """The file, with its header alone when no frame had rows; closed."""
        self([])
        self.close()

    def close(self) -> None:
        if self.handle is not None:
            self.handle.close()
