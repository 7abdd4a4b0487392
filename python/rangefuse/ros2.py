"""A ROS 2 node: boxes, depth, a LIDAR scan and odometry in; tracked objects with their uncertainty out.

    python -m rangefuse.ros2 --detector module:factory [--ranger fusion] [--real-height 1.7]

Subscribes (topic names are ROS parameters of the same name, remappable):

- ``camera_info`` (sensor_msgs/CameraInfo): the camera, as image_geometry
  reads it (``rf.PinholeCamera.from_camera_info``); nothing is published
  before the first one;
- ``image`` (sensor_msgs/Image): each frame goes through the ``--detector``
  (a factory returning image -> boxes or rf.Detections, as ``rangefuse
  video`` takes); ``detections`` (vision_msgs/Detection2DArray) instead, when
  vision_msgs is importable;
- ``depth`` (sensor_msgs/Image, 32FC1 in metres or 16UC1 in millimetres, the
  REP-118 encodings), ``scan`` (sensor_msgs/LaserScan) and ``odom``
  (nav_msgs/Odometry): the one stamped nearest a frame within ``slop``
  seconds (a ROS parameter, default 0.1, as message_filters'
  approximate-time slop), whichever arrived first: a frame is held until its
  ranger's sensors have sent a message stamped at its time or later, or for
  ``slop`` seconds (farther, the frame runs without it, or is skipped when
  its lone ranger needs it); a scan once
  only, measured at its own stamp (``scan_t``: the tracker takes it at that
  time, re-filtering it in when it is older than the frame). With
  odometry, observations and tracks are in its world frame (``header.frame_id``,
  usually odom), with the pose at each time (the frame's, the scan's)
  interpolated between the odometry messages around it (``rf.Pose2D.interpolate``;
  the nearest message outside them: no extrapolation).

Publishes, for every frame, at the frame's stamp:

- ``tracks/markers`` (visualization_msgs/MarkerArray): per live track a flat
  cylinder covering its 95 % position ellipse and a text with its id; tracks
  that ended are deleted;
- ``tracks/poses`` (geometry_msgs/PoseArray): the live tracks' positions;
- ``tracks/pose`` (geometry_msgs/PoseWithCovarianceStamped): one message per
  live track, the (x, y) block of the covariance filled;
- ``tracks/diagnostics`` (std_msgs/String): JSON with the frame's stamp, the
  live and confirmed track counts, the frame's processing time (ms) and the
  tracker's consistency per source (``rf.Tracker.consistency()``: pairs,
  mean normalised innovation squared, 2 when the noise is honest, and the
  noise scales in use).

Ranger, camera and frame parameters: ``ranger`` (size_prior, depth_map,
fusion or lidar; default size_prior, or ``--ranger``), ``real_height`` (the
size prior's object height, 1.7 m, or ``--real-height``),
``camera.rectified`` (False: the boxes are in the raw image, CameraInfo's K
and D; True: in image_proc's rectified image, its P) and ``base_frame``
(base_link: the frame_id of what is published before any odometry).

Tracker parameters (when no Tracker is passed in): ``tracker.accel_sigma``
(1.0), ``tracker.manoeuvre_sigma`` (10.0; 0 for one constant-velocity model),
``tracker.gate`` (0.997), ``tracker.n_init`` (3), ``tracker.max_missed`` (5)
``tracker.score_threshold`` (0.0: off; detections scoring below it take
only the tracks the others left) and ``tracker.iou_weight`` (0.0: off; the
image-plane overlap cue), as ``rf.Tracker`` takes them.

Requires the ``ros2`` extra (rclpy and the message packages from PyPI).
"""

from __future__ import annotations

import argparse
import bisect
import json
import math
import sys
import time
from collections import Counter, deque
from collections.abc import Sequence

import numpy as np

from . import metrics
from . import ros as ros_shapes
from ._core import Pose2D
from .camera_files import resized
from .detections import Detections
from .fusion import Fusion
from .pipeline import Pipeline
from .rangers import DepthMap, LaserSector, SizePrior
from .tracker import Tracker

# The 95 % quantile of chi-square with 2 degrees of freedom: the ellipse's squared radius.
CHI2_95_2DOF = -2.0 * math.log(0.05)
RANGERS = ("size_prior", "depth_map", "fusion", "lidar")


def require_rclpy():
    try:
        import rclpy  # noqa: F401
    except ImportError as error:
        raise ImportError(f"the ROS 2 node needs rclpy and the ROS message packages: pip install '.[ros2]' "
                          f"in rangefuse's clone "
                          f"({error})") from None  # fmt: skip


def stamp_seconds(stamp) -> float:
    """A builtin_interfaces/Time as seconds."""
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


def image_array(msg) -> np.ndarray:
    """A sensor_msgs/Image as an array: 32FC1 metres and 16UC1 millimetres as float32 metres (0 -> NaN),
    mono8 (H, W) and rgb8 / bgr8 / rgba8 / bgra8 (H, W, 3, BGR order as OpenCV's, alpha dropped) as uint8.
    Data shorter than height x step is a ValueError."""
    layouts = {"32FC1": (np.float32, 1), "16UC1": (np.uint16, 1), "mono8": (np.uint8, 1), "8UC1": (np.uint8, 1),
               "bgr8": (np.uint8, 3), "rgb8": (np.uint8, 3),
               "bgra8": (np.uint8, 4), "rgba8": (np.uint8, 4)}  # fmt: skip
    if msg.encoding not in layouts:
        raise ValueError(f"image encoding {msg.encoding!r} is not read; use one of {sorted(layouts)}")
    dtype, channels = layouts[msg.encoding]
    item = np.dtype(dtype).itemsize
    if msg.step < msg.width * channels * item:
        raise ValueError(f"image step {msg.step} is shorter than a row of {msg.width} {msg.encoding} pixels")
    data = bytes(msg.data)
    if len(data) < msg.height * msg.step:
        raise ValueError(f"image data is {len(data)} bytes, shorter than height {msg.height} x step {msg.step}")
    raw = np.frombuffer(data[: msg.height * msg.step], np.uint8).reshape(msg.height, msg.step)
    raw = raw[:, : msg.width * channels * item]
    array = raw.copy().view(np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<"))
    array = array.reshape(msg.height, msg.width, channels) if channels > 1 else array.reshape(msg.height, msg.width)
    if msg.encoding in ("rgb8", "rgba8"):
        return np.ascontiguousarray(array[..., 2::-1])
    if msg.encoding == "bgra8":
        return np.ascontiguousarray(array[..., :3])
    if msg.encoding == "16UC1":
        metres = array.astype(np.float32) / 1000.0
        return np.where(array == 0, np.float32(np.nan), metres)  # REP-118: 0 is no measurement
    if msg.encoding == "32FC1":
        return array.astype(np.float32)
    return array


def boxes_from_detection_array(msg) -> Detections:
    """vision_msgs/Detection2DArray as Detections (pixel boxes from each bbox's centre and size)."""
    rows, scores = [], []
    for detection in msg.detections:
        box = detection.bbox
        centre = box.center.position if hasattr(box.center, "position") else box.center
        rows.append([centre.x - box.size_x / 2, centre.y - box.size_y / 2,
                     centre.x + box.size_x / 2, centre.y + box.size_y / 2])  # fmt: skip
        results = getattr(detection, "results", [])
        scores.append(max((r.hypothesis.score for r in results), default=1.0) if results else 1.0)
    return Detections(np.array(rows).reshape(-1, 4), np.array(scores))


def ellipse_axes(cov: np.ndarray) -> tuple[float, float, float]:
    """(major, minor) diameters of the 95 % ellipse of a 2x2 covariance, and the major axis's angle (rad)."""
    width, height, angle = metrics.ellipse_axes(np.asarray(cov, dtype=np.float64)[None], math.sqrt(CHI2_95_2DOF))
    return float(width[0]), float(height[0]), float(angle[0])


def yaw_quaternion_values(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the rotation by `yaw` (rad) about z."""
    return 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)


def yaw_quaternion(yaw: float):
    from geometry_msgs.msg import Quaternion

    x, y, z, w = yaw_quaternion_values(yaw)
    return Quaternion(x=x, y=y, z=z, w=w)


def published_tracks(tracker):
    """The tracks the node publishes: the confirmed and coasting ones (tentative ones are not yet tracks)."""
    return [track for track in tracker.active() if track.state != "tentative"]


def track_markers(tracks, ended: Sequence[int], header):
    """MarkerArray: a 95 % ellipse (flat cylinder) and an id text per live track; DELETE for ended ones."""
    from visualization_msgs.msg import Marker, MarkerArray

    markers = []
    for track in tracks:
        major, minor, angle = ellipse_axes(track.position_cov)
        ellipse = Marker(header=header, ns="rangefuse/ellipse", id=int(track.id), type=Marker.CYLINDER,
                         action=Marker.ADD)  # fmt: skip
        ellipse.pose.position.x, ellipse.pose.position.y = float(track.position[0]), float(track.position[1])
        ellipse.pose.orientation = yaw_quaternion(angle)
        ellipse.scale.x, ellipse.scale.y, ellipse.scale.z = max(major, 1e-3), max(minor, 1e-3), 0.02
        ellipse.color.r, ellipse.color.g, ellipse.color.b, ellipse.color.a = 0.1, 0.6, 1.0, 0.5
        text = Marker(header=header, ns="rangefuse/id", id=int(track.id), type=Marker.TEXT_VIEW_FACING,
                      action=Marker.ADD, text=f"{track.id} {track.state}")  # fmt: skip
        text.pose.position.x, text.pose.position.y, text.pose.position.z = ellipse.pose.position.x, \
            ellipse.pose.position.y, 1.0  # fmt: skip
        text.pose.orientation.w = 1.0
        text.scale.z, text.color.a, text.color.r, text.color.g, text.color.b = 0.3, 1.0, 1.0, 1.0, 1.0
        markers += [ellipse, text]
    for track_id in ended:
        for ns in ("rangefuse/ellipse", "rangefuse/id"):
            markers.append(Marker(header=header, ns=ns, id=int(track_id), action=Marker.DELETE))
    return MarkerArray(markers=markers)


def track_pose_values(track) -> tuple[float, float, float, list[float]]:
    """A track's pose as tracks/poses and tracks/pose carry it: x, y, the heading of its velocity
    (0 at rest) and the row-major 6x6 covariance with the (x, y) block filled."""
    speed = track.velocity
    heading = math.atan2(speed[1], speed[0]) if np.hypot(*speed) > 0 else 0.0
    covariance = [float(v) for v in ros_shapes.covariance_36(track.position_cov)]
    return float(track.position[0]), float(track.position[1]), heading, covariance


def track_poses(tracks, header):
    """PoseArray of the live tracks, and a PoseWithCovarianceStamped per track."""
    from geometry_msgs.msg import Pose, PoseArray, PoseWithCovarianceStamped

    array, each = PoseArray(header=header), []
    for track in tracks:
        x, y, heading, covariance = track_pose_values(track)
        pose = Pose()
        pose.position.x, pose.position.y = x, y
        pose.orientation = yaw_quaternion(heading)
        array.poses.append(pose)
        stamped = PoseWithCovarianceStamped(header=header)
        stamped.pose.pose = pose
        stamped.pose.covariance = covariance
        each.append(stamped)
    return array, each


def make_ranger(name: str, real_height: float):
    if name not in RANGERS:
        raise ValueError(f"ranger (--ranger, or the ROS parameter) must be one of {', '.join(RANGERS)}, got {name!r}")
    return {"size_prior": lambda: SizePrior(real_height), "depth_map": DepthMap,
            "fusion": lambda: Fusion([SizePrior(real_height), DepthMap(), LaserSector()]),
            "lidar": LaserSector}[name]()  # fmt: skip


class Recent:
    """The last `kept` messages of one sensor with their stamps (s), in arrival order.

    A frame's partner is the message whose stamp is nearest the frame's, within
    the slop, whichever of the two arrived first: message_filters'
    ApproximateTime pairs the same way. A depth image recorded 2 ns after its
    camera image is its partner, as is one recorded 2 ns before.
    """

    def __init__(self, kept: int = 16):
        self.kept = kept
        self.items: list[tuple[float, object]] = []

    def add(self, stamp: float, value) -> None:
        self.items.append((stamp, value))
        del self.items[: -self.kept]

    def nearest(self, t: float, slop: float):
        """(stamp, value) of the message nearest t within slop, or None."""
        near = [(abs(stamp - t), k) for k, (stamp, _) in enumerate(self.items) if abs(stamp - t) <= slop]
        return self.items[min(near)[1]] if near else None

    def remove(self, stamp: float) -> None:
        self.items = [item for item in self.items if item[0] != stamp]

    @property
    def latest(self):
        return self.items[-1] if self.items else (None, None)


class FrameRunner:
    """The latest camera, depth, scan and odometry, and each frame through a Pipeline and its Tracker.

    What the node and ``rangefuse bag`` share; no ROS import. ``process``
    returns the frame's Observations, or None (with the reason in ``skipped``)
    before a CameraInfo, or while a lone ranger's data has not arrived.
    A depth image or scan is used with a frame only when its stamp is within
    ``slop`` seconds of the frame's: the nearest of the last few (Recent),
    whether it arrived before the frame or after it (a caller that holds a
    frame until its partners may have arrived, as ``rangefuse bag`` does for
    ``slop`` seconds of the bag's time, pairs both orders of arrival). Each scan is used once, at its own stamp
    (Pipeline.process's scan_t). The pose at a time is interpolated between
    the odometry messages around it (the last ``odometry_kept``, by stamp),
    or the nearest one outside them.
    """

    odometry_kept = 256  # 2.5 s of 100 Hz odometry

    def __init__(
        self, ranger=None, tracker=None, slop: float = 0.1, rectified: bool = False, base_frame: str = "base_link"
    ):
        if not (isinstance(slop, (int, float)) and math.isfinite(slop) and slop >= 0):
            raise ValueError(f"slop must be seconds >= 0 (how far a depth image or scan may be from a frame), "
                             f"got {slop!r}")  # fmt: skip
        self.ranger = ranger if ranger is not None else SizePrior()
        self.tracker = tracker if tracker is not None else Tracker()
        self.slop = float(slop)
        self.rectified, self.base_frame = bool(rectified), str(base_frame)
        self.camera = self.pipeline = None
        self.depths, self.scans = Recent(), Recent()
        self.rescaled = None  # (image size, the pipeline of the CameraInfo's camera rescaled to it)
        self.pose_stamps: list[float] = []  # increasing, with the poses in the same order
        self.poses: list[Pose2D] = []
        self.world_frame = "odom"
        self.frames = 0
        self.skipped = ""

    def on_camera_info(self, msg) -> None:
        camera = ros_shapes.camera_from_camera_info(msg, rectified=self.rectified)
        if self.camera is None or repr(camera) != repr(self.camera):
            self.camera, self.pipeline = camera, Pipeline(camera, self.ranger, tracker=self.tracker)
            self.rescaled = None

    def on_depth(self, msg) -> None:
        self.depths.add(stamp_seconds(msg.header.stamp), image_array(msg))

    def on_scan(self, msg) -> None:
        self.scans.add(stamp_seconds(msg.header.stamp), ros_shapes.scan_from_ros(msg))

    @property
    def depth_t(self) -> float | None:
        """The stamp of the depth image that arrived last (None: none yet)."""
        return self.depths.latest[0]

    @property
    def scan(self):
        """The scan that arrived last and is not yet used (None: none)."""
        return self.scans.latest[1]

    def on_odometry(self, msg) -> None:
        stamp = stamp_seconds(msg.header.stamp)
        k = bisect.bisect_right(self.pose_stamps, stamp)
        self.pose_stamps.insert(k, stamp)
        self.poses.insert(k, ros_shapes.pose_from_odometry(msg))
        del self.pose_stamps[: -self.odometry_kept]
        del self.poses[: -self.odometry_kept]
        self.world_frame = msg.header.frame_id or "odom"

    def pose_at(self, t: float) -> Pose2D | None:
        """The odometry pose at time t (None before any odometry)."""
        if not self.poses:
            return None
        k = bisect.bisect_left(self.pose_stamps, t)
        if k == 0 or k == len(self.poses):
            return self.poses[min(k, len(self.poses) - 1)]
        t_a, t_b = self.pose_stamps[k - 1], self.pose_stamps[k]
        return Pose2D.interpolate(self.poses[k - 1], self.poses[k], (t - t_a) / (t_b - t_a))

    @property
    def frame_id(self) -> str:
        return self.world_frame if self.poses else self.base_frame

    def frame_ready(self, t: float) -> bool:
        """Whether a frame at t need not wait for more: every sensor its ranger reads (a Fusion: every one
        that has sent anything) has a message stamped at t or later, so no nearer one is still to come."""
        buffers = {"depth": self.depths, "scan": self.scans}
        if isinstance(self.ranger, Fusion):
            needs = [name for name, buffer in buffers.items() if buffer.items]
        else:
            needs = [name for name in getattr(self.ranger, "needs", ()) if name in buffers]
        return all(buffers[name].items and max(stamp for stamp, _ in buffers[name].items) >= t for name in needs)

    def pipeline_for(self, image_size) -> Pipeline:
        """The pipeline for images of image_size (width, height; None: the CameraInfo's): the CameraInfo's
        camera rescaled when only the resolution differs, a ValueError when the aspect ratio does."""
        if image_size is None or self.camera.width is None or tuple(image_size) == (self.camera.width,
                                                                                    self.camera.height):  # fmt: skip
            return self.pipeline
        if self.rescaled is None or self.rescaled[0] != tuple(image_size):
            camera = resized(self.camera, image_size[0], image_size[1], "the CameraInfo")
            self.rescaled = (tuple(image_size), Pipeline(camera, self.ranger, tracker=self.tracker))
        return self.rescaled[1]

    def process(self, detections, stamp, image_size=None):
        if self.pipeline is None:
            self.skipped = "no camera_info yet: frame skipped"
            return None
        pipeline = self.pipeline_for(image_size)
        t = stamp_seconds(stamp)
        depth, scan = self.depths.nearest(t, self.slop), self.scans.nearest(t, self.slop)
        data = {"depth": None if depth is None else depth[1], "scan": None if scan is None else scan[1]}
        if not isinstance(self.ranger, Fusion):  # a Fusion uses what is present; a ranger only its own
            needs = set(getattr(self.ranger, "needs", ()))
            if any(data[n] is None for n in needs):
                self.skipped = f"waiting for {sorted(needs)} within slop {self.slop} s of the frame: frame skipped"
                return None
            data = {key: value for key, value in data.items() if key in needs}
        if data.get("scan") is not None:
            data.update(scan_t=scan[0], scan_pose=self.pose_at(scan[0]))
            self.scans.remove(scan[0])  # measured once, at its own time
        obs = pipeline.process(detections=detections, t=t, pose=self.pose_at(t), **data)
        self.frames += 1
        return obs


# Frames the node holds for their partners at most (a flood beyond it drops the oldest, counted).
max_pending = 32

TRACKER_PARAMETERS = {"accel_sigma": 1.0, "manoeuvre_sigma": 10.0, "gate": 0.997, "n_init": 3, "max_missed": 5,
                      "score_threshold": 0.0, "iou_weight": 0.0}  # fmt: skip


def diagnostics(tracker: Tracker, stamp: float, milliseconds: float, refused=None, skipped=None) -> str:
    """The JSON of tracks/diagnostics: counts, the frame's processing time, the tracker's consistency, and the
    messages refused per topic and the frames skipped per reason so far."""
    states = [track.state for track in tracker.active()]
    sources = {str(source): {"pairs": c.count, "mean_nis": None if math.isnan(c.mean_nis) else c.mean_nis,
                             "scale": list(c.scale)}
               for source, c in tracker.consistency().items()}  # fmt: skip
    return json.dumps({"stamp": stamp, "live": len(states), "confirmed": states.count("confirmed"),
                       "processing_ms": milliseconds, "sources": sources, "refused": dict(refused or {}),
                       "skipped": dict(skipped or {})})  # fmt: skip


def create_node(detector=None, ranger=None, tracker=None, node_name: str = "rangefuse", parameter_overrides=None):
    """The node (an rclpy Node; rclpy must be initialised). `detector`: image -> boxes, or None to read
    vision_msgs/Detection2DArray from ``detections``. Without `tracker`, one is built from the node's
    ``tracker.*`` parameters."""
    require_rclpy()
    from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped
    from nav_msgs.msg import Odometry
    from rclpy.node import Node
    from sensor_msgs.msg import CameraInfo, Image, LaserScan
    from std_msgs.msg import String
    from visualization_msgs.msg import MarkerArray

    class RangefuseNode(Node):
        def __init__(self):
            super().__init__(node_name, parameter_overrides=parameter_overrides or [])
            topics = {name: self.declare_parameter(name, name).value
                      for name in ("camera_info", "image", "detections", "depth", "scan", "odom")}  # fmt: skip
            self.runner = FrameRunner(
                ranger if ranger is not None else self.ranger_from_parameters(),
                tracker if tracker is not None else self.tracker_from_parameters(),
                self.declare_parameter("slop", 0.1).value,
                self.declare_parameter("camera.rectified", False).value,
                self.declare_parameter("base_frame", "base_link").value,
            )
            self.detector = detector
            self.refused: Counter = Counter()  # messages refused, per topic
            self.skipped: Counter = Counter()  # frames skipped, per reason
            subscribe = self.create_guarded_subscription
            subscribe(CameraInfo, topics["camera_info"], self.runner.on_camera_info)
            subscribe(Image, topics["depth"], lambda msg: self.with_release(self.runner.on_depth, msg))
            subscribe(LaserScan, topics["scan"], lambda msg: self.with_release(self.runner.on_scan, msg))
            subscribe(Odometry, topics["odom"], self.runner.on_odometry)
            if detector is not None:
                subscribe(Image, topics["image"], self.on_image)
            else:
                try:
                    from vision_msgs.msg import Detection2DArray
                except ImportError:
                    raise ImportError("without --detector the node reads vision_msgs/Detection2DArray, and "
                                      "vision_msgs is not importable") from None  # fmt: skip
                subscribe(Detection2DArray, topics["detections"], self.on_detections)
            self.markers = self.create_publisher(MarkerArray, "tracks/markers", 10)
            self.poses = self.create_publisher(PoseArray, "tracks/poses", 10)
            self.pose_each = self.create_publisher(PoseWithCovarianceStamped, "tracks/pose", 10)
            self.diagnostics = self.create_publisher(String, "tracks/diagnostics", 10)
            self.live: set[int] = set()
            # frames held until their depth and scan may have come (frame_ready), at most slop seconds
            self.pending: deque = deque()
            self.create_timer(max(self.runner.slop / 4, 0.005), self.release)
            frames = topics["image"] if detector is not None else topics["detections"]
            self.get_logger().info(
                f"rangefuse: ranger {type(self.runner.ranger).__name__}, frames from {frames}, camera from "
                f"{topics['camera_info']}, depth {topics['depth']}, scan {topics['scan']}, odometry "
                f"{topics['odom']}; publishing tracks/poses, tracks/pose, tracks/markers, tracks/diagnostics; "
                f"waiting for camera_info on {topics['camera_info']}"
            )

        def create_guarded_subscription(self, kind, topic: str, callback) -> None:
            """A subscription whose callback's failure costs that message alone: counted in self.refused
            (and tracks/diagnostics) and logged, throttled, with the topic and the reason; the node goes on."""

            def guarded(msg) -> None:
                try:
                    callback(msg)
                except Exception as error:  # a malformed message, or a detector that raises or returns garbage
                    self.refused[topic] += 1
                    reason = f"{type(error).__name__}: {error}"
                    self.get_logger().warning(f"{topic}: message refused ({self.refused[topic]} so far): {reason}",
                                              throttle_duration_sec=5.0)  # fmt: skip

            self.create_subscription(kind, topic, guarded, 10)

        def ranger_from_parameters(self):
            name = self.declare_parameter("ranger", "size_prior").value
            return make_ranger(name, self.declare_parameter("real_height", 1.7).value)

        def tracker_from_parameters(self) -> Tracker:
            values = {name: self.declare_parameter("tracker." + name, default).value
                      for name, default in TRACKER_PARAMETERS.items()}  # fmt: skip
            values["score_threshold"] = values["score_threshold"] or None  # 0.0: off
            return Tracker(**values)

        @property
        def frames(self) -> int:
            return self.runner.frames

        @property
        def camera(self):
            return self.runner.camera

        @property
        def pose(self):
            """The newest odometry pose by stamp (None before any)."""
            return self.runner.poses[-1] if self.runner.poses else None

        def on_image(self, msg):
            self.hold(self.detector(image_array(msg)), msg.header, (msg.width, msg.height))

        def on_detections(self, msg):
            self.hold(boxes_from_detection_array(msg), msg.header)

        def hold(self, detections, header, image_size=None) -> None:
            """Queues a frame until frame_ready or `slop` seconds; the oldest gives way past max_pending."""
            if len(self.pending) == max_pending:
                self.pending.popleft()
                self.skipped["more frames waiting for their partners than the node holds"] += 1
            detections = Detections.coerce(detections)  # a detector's garbage is the image's fault, refused now
            self.pending.append((time.monotonic(), detections, header, image_size))
            self.release()

        def with_release(self, callback, msg) -> None:
            callback(msg)
            self.release()

        def release(self) -> None:
            """Processes the held frames, oldest first, that are ready or have waited `slop` seconds."""
            while self.pending:
                arrived, detections, header, image_size = self.pending[0]
                waited = time.monotonic() - arrived >= self.runner.slop
                if not (waited or self.runner.frame_ready(stamp_seconds(header.stamp))):
                    return
                self.pending.popleft()
                try:
                    self.process(detections, header, image_size)
                except Exception as error:  # a frame the pipeline refuses costs that frame alone
                    self.refused["frames"] += 1
                    self.get_logger().warning(f"frame refused: {type(error).__name__}: {error}",
                                              throttle_duration_sec=5.0)  # fmt: skip

        def process(self, detections, header, image_size=None) -> None:
            start = time.perf_counter()
            if self.runner.process(detections, header.stamp, image_size) is None:
                self.skipped[self.runner.skipped.replace(": frame skipped", "")] += 1
                self.get_logger().warning(self.runner.skipped, throttle_duration_sec=5.0)
                return
            self.publish(header)
            stamp = header.stamp.sec + header.stamp.nanosec * 1e-9
            milliseconds = 1e3 * (time.perf_counter() - start)
            report = diagnostics(self.runner.tracker, stamp, milliseconds, self.refused, self.skipped)
            self.diagnostics.publish(String(data=report))

        def publish(self, image_header) -> None:
            from std_msgs.msg import Header

            header = Header(stamp=image_header.stamp, frame_id=self.runner.frame_id)
            tracks = published_tracks(self.runner.tracker)
            ids = {int(track.id) for track in tracks}
            self.markers.publish(track_markers(tracks, sorted(self.live - ids), header))
            self.live = ids
            array, each = track_poses(tracks, header)
            self.poses.publish(array)
            for stamped in each:
                self.pose_each.publish(stamped)

    return RangefuseNode()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m rangefuse.ros2", description=__doc__.split("\n\n")[0])
    parser.add_argument("--detector", help="module:factory returning image -> boxes (else vision_msgs detections)")
    parser.add_argument("--ranger", choices=RANGERS, help="the ranger (default: the ROS parameter ranger, size_prior)")
    parser.add_argument("--real-height", type=float, help="the size prior's object height (m; default 1.7)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args, ros_args = build_parser().parse_known_args(argv)
    try:
        require_rclpy()
        from .video import load_detector

        detector = load_detector(args.detector) if args.detector else None
        make_ranger(args.ranger or "size_prior", args.real_height or 1.7)  # refuses bad ones before ROS starts
    except (ImportError, ValueError) as error:
        print(f"rangefuse.ros2: {error}", file=sys.stderr)
        return 2
    import rclpy
    from rclpy.parameter import Parameter

    rclpy.init(args=ros_args)
    given = {"ranger": args.ranger, "real_height": args.real_height}
    overrides = [Parameter(name, value=value) for name, value in given.items() if value is not None]
    try:
        node = create_node(detector, parameter_overrides=overrides)
    except ValueError as error:  # a bad ROS parameter (ranger, real_height, slop, tracker.*)
        print(f"rangefuse.ros2: {error}", file=sys.stderr)
        rclpy.shutdown()
        return 2
    from rclpy.executors import ExternalShutdownException

    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):  # SIGINT, or SIGTERM through rclpy's handlers: exit 0
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
