"""The ROS 2 node (python -m rangefuse.ros2) with real rclpy, in one process: messages in, tracks out.

Reference: the same frames through rf.Pipeline directly (the node must
publish exactly what the library computes), and the message definitions
themselves (sensor_msgs, nav_msgs, geometry_msgs, visualization_msgs from
PyPI).
"""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest
from conftest import require_module

import rangefuse as rf

K = [500.0, 0.0, 319.5, 0.0, 500.0, 239.5, 0.0, 0.0, 1.0]
BOXES = np.array([[200.0, 150, 240, 330], [400, 170, 436, 330]])


@pytest.fixture(scope="module")
def ros():
    rclpy = require_module("rclpy")
    rclpy.init()
    yield rclpy
    rclpy.shutdown()


def camera_info():
    from sensor_msgs.msg import CameraInfo

    msg = CameraInfo(width=640, height=480, distortion_model="plumb_bob")
    msg.k, msg.d = K, [0.0] * 5
    msg.p = [500.0, 0.0, 319.5, 0.0, 0.0, 500.0, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0]
    msg.r = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
    return msg


def image(k):
    from sensor_msgs.msg import Image

    msg = Image(height=480, width=640, encoding="mono8", step=640, data=bytes(640 * 480))
    msg.header.stamp.sec, msg.header.stamp.nanosec = 100 + k // 10, (k % 10) * 100_000_000
    msg.header.frame_id = "camera"
    return msg


def odometry(k):
    from nav_msgs.msg import Odometry

    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = "odom", "base_link"
    msg.pose.pose.position.x, msg.pose.pose.position.y = 0.5 * k * 0.1, 0.0
    yaw = 0.02 * k
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    cov = np.zeros((6, 6))
    cov[0, 0] = cov[1, 1] = 0.01
    cov[5, 5] = 1e-4
    msg.pose.covariance = cov.ravel().tolist()
    return msg


def moving_boxes(k):
    return BOXES + [[-2 * k, 0, -2 * k, 0], [2 * k, 0, 2 * k, 0]]


class NodeProbe:
    """A probe node beside the node under test, on one executor: it publishes the inputs
    (`publish`: topic -> message type) and records the node's tracks/poses, tracks/pose,
    tracks/markers and tracks/diagnostics in `received`."""

    def __init__(self, ros, node, name: str, publish: dict):
        from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped
        from rclpy.executors import SingleThreadedExecutor
        from std_msgs.msg import String
        from visualization_msgs.msg import MarkerArray

        self.node, self.probe = node, ros.create_node(name)
        self.publishers = {topic: self.probe.create_publisher(kind, topic, 10) for topic, kind in publish.items()}
        self.received = {"poses": [], "pose": [], "markers": [], "diagnostics": []}
        for key, kind, depth in (("poses", PoseArray, 50), ("pose", PoseWithCovarianceStamped, 100),
                                 ("markers", MarkerArray, 50), ("diagnostics", String, 50)):  # fmt: skip
            self.probe.create_subscription(kind, f"tracks/{key}", self.received[key].append, depth)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(node)
        self.executor.add_node(self.probe)

    def publish(self, topic: str, message) -> None:
        self.publishers[topic].publish(message)

    def spin_until(self, done, limit=400) -> None:
        for _ in range(limit):
            self.executor.spin_once(timeout_sec=0.01)
            if done():
                return
        raise AssertionError(f"timed out: {len(self.received['poses'])} frames received, {self.node.frames} processed")

    def settle(self) -> None:
        """Lets the last frame's per-track messages arrive."""
        for _ in range(20):
            self.executor.spin_once(timeout_sec=0.01)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.probe.destroy_node()


def test_the_node_publishes_what_the_pipeline_computes(ros):
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import CameraInfo, Image

    from rangefuse import ros2

    frames = 12
    boxes_by_stamp = {}

    def detector(frame):
        assert frame.shape == (480, 640) and frame.dtype == np.uint8
        k = len(boxes_by_stamp)
        boxes_by_stamp[k] = moving_boxes(k)
        return boxes_by_stamp[k]

    node = ros2.create_node(detector, rf.SizePrior(), rf.Tracker(n_init=2))
    probe = NodeProbe(ros, node, "probe", {"camera_info": CameraInfo, "image": Image, "odom": Odometry})
    received = probe.received
    try:
        probe.publish("camera_info", camera_info())
        probe.spin_until(lambda: node.camera is not None)
        for k in range(frames):
            probe.publish("odom", odometry(k))
            probe.spin_until(lambda k=k: node.pose is not None and abs(node.pose.x - 0.05 * k) < 1e-12)
            probe.publish("image", image(k))
            probe.spin_until(lambda k=k: len(received["poses"]) == k + 1)
        probe.settle()
    finally:
        probe.close()

    # The same frames through the library.
    camera = rf.PinholeCamera.from_camera_info(camera_info())
    pipeline = rf.Pipeline(camera, rf.SizePrior(), tracker=rf.Tracker(n_init=2))
    for k in range(frames):
        pose = rf.Pose2D.from_odometry(odometry(k))
        pipeline.process(detections=boxes_by_stamp[k], t=100 + k // 10 + (k % 10) * 0.1, pose=pose)
    expected = sorted((t.id, *t.position) for t in pipeline.tracker.active() if t.state != "tentative")
    last = received["poses"][-1]
    assert last.header.frame_id == "odom" and (last.header.stamp.sec, last.header.stamp.nanosec) == (101, 100_000_000)
    got = sorted((p.position.x, p.position.y) for p in last.poses)
    np.testing.assert_allclose(got, sorted(e[1:] for e in expected), rtol=1e-12)
    each = [m for m in received["pose"] if (m.header.stamp.sec, m.header.stamp.nanosec) == (101, 100_000_000)]
    assert len(each) == len(expected)
    by_x = sorted(expected, key=lambda e: e[1])
    for message, (_, x, _y) in zip(sorted(each, key=lambda m: m.pose.pose.position.x), by_x):
        assert message.pose.pose.position.x == pytest.approx(x, rel=1e-12)
        assert message.pose.covariance[0] > 0 and message.pose.covariance[7] > 0  # x and y variances
    markers = received["markers"][-1].markers
    assert {m.ns for m in markers} == {"rangefuse/ellipse", "rangefuse/id"} and len(markers) == 2 * len(expected)
    report = json.loads(received["diagnostics"][-1].data)
    assert report["stamp"] == pytest.approx(101.1) and report["confirmed"] == len(expected)
    assert 0 < report["processing_ms"] < 1e4
    latencies = [json.loads(m.data)["processing_ms"] for m in received["diagnostics"]]
    print(f"\nnode: {frames} frames in, tracks out; processing {np.median(latencies):.2f} ms per frame (median)")
    consistency = pipeline.tracker.consistency()
    assert sorted(report["sources"]) == sorted(str(s) for s in consistency)
    for source, c in consistency.items():
        got = report["sources"][str(source)]
        assert got["pairs"] == c.count and got["scale"] == list(c.scale)
        assert got["mean_nis"] == pytest.approx(c.mean_nis, rel=1e-12)


def test_images_decode_as_rep_118_says():
    require_module("rclpy")
    from sensor_msgs.msg import Image

    from rangefuse.ros2 import image_array

    depth_mm = np.array([[0, 1500], [2000, 65535]], np.uint16)
    msg = Image(height=2, width=2, encoding="16UC1", step=4, data=depth_mm.tobytes())
    np.testing.assert_array_equal(image_array(msg), np.array([[np.nan, 1.5], [2.0, 65.535]], np.float32))
    metres = np.array([[1.25, np.nan], [3.0, 0.5]], np.float32)
    msg = Image(height=2, width=2, encoding="32FC1", step=8, data=metres.tobytes())
    np.testing.assert_array_equal(image_array(msg), metres)
    rgb = np.arange(12, dtype=np.uint8).reshape(2, 2, 3)
    msg = Image(height=2, width=2, encoding="rgb8", step=6, data=rgb.tobytes())
    np.testing.assert_array_equal(image_array(msg), rgb[..., ::-1])  # BGR, as OpenCV's
    with pytest.raises(ValueError, match="encoding 'yuv422'"):
        image_array(Image(height=1, width=1, encoding="yuv422", step=2, data=bytes(2)))
    # bgra8 and rgba8 (cameras and simulators publish them; they ended the node): BGR with the alpha dropped,
    # as cv2.cvtColor(COLOR_BGRA2BGR) and (COLOR_RGBA2BGR) give
    cv2 = require_module("cv2")
    rgba = np.arange(16, dtype=np.uint8).reshape(2, 2, 4)
    for encoding, code in (("bgra8", cv2.COLOR_BGRA2BGR), ("rgba8", cv2.COLOR_RGBA2BGR)):
        msg = Image(height=2, width=2, encoding=encoding, step=8, data=rgba.tobytes())
        np.testing.assert_array_equal(image_array(msg), cv2.cvtColor(rgba, code))
    with pytest.raises(ValueError, match="image data is 100 bytes, shorter than height 480 x step 640"):
        image_array(Image(height=480, width=640, encoding="mono8", step=640, data=bytes(100)))


def test_the_command_line_refuses_a_bad_detector_with_one_line():
    require_module("rclpy")
    from rangefuse import ros2

    assert ros2.main(["--detector", "no_such_module:make"]) == 2
    with pytest.raises(SystemExit):
        ros2.main(["--ranger", "sonar"])


def test_ellipse_axes_are_the_95_percent_ellipse():
    from rangefuse.ros2 import ellipse_axes

    major, minor, angle = ellipse_axes(np.array([[4.0, 0.0], [0.0, 1.0]]))
    assert major == pytest.approx(2 * 2 * math.sqrt(5.991464547107979))
    assert minor == pytest.approx(2 * math.sqrt(5.991464547107979)) and abs(math.sin(angle)) < 1e-12


def test_the_tracker_comes_from_the_nodes_parameters(ros):
    from rclpy.parameter import Parameter

    from rangefuse import ros2

    node = ros2.create_node(lambda image: BOXES, rf.SizePrior())
    tracker = node.runner.tracker
    assert (tracker.accel_sigma, tracker.manoeuvre_sigma, tracker.score_threshold) == (1.0, 10.0, None)
    assert tracker.iou_weight == 0.0 and node.runner.slop == 0.1
    node.destroy_node()
    overrides = [Parameter("tracker.manoeuvre_sigma", value=0.0), Parameter("tracker.score_threshold", value=0.4),
                 Parameter("tracker.n_init", value=1), Parameter("tracker.iou_weight", value=4.0),
                 Parameter("slop", value=0.05)]  # fmt: skip
    node = ros2.create_node(lambda image: BOXES, rf.SizePrior(), parameter_overrides=overrides)
    tracker = node.runner.tracker
    assert (tracker.manoeuvre_sigma, tracker.score_threshold, tracker.n_init, tracker.iou_weight) == (0.0, 0.4, 1, 4.0)
    assert node.runner.slop == 0.05
    node.destroy_node()


def scan_message(seconds):
    from sensor_msgs.msg import LaserScan

    msg = LaserScan(angle_min=-math.pi / 2, angle_max=math.pi / 2, range_min=0.1, range_max=30.0)
    msg.angle_increment = math.pi / 720
    msg.ranges = [8.0] * 721
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(seconds), round((seconds % 1) * 1e9)
    return msg


def test_each_scan_is_measured_once_at_its_own_stamp():
    """The node's FrameRunner passes a scan's stamp as scan_t, and uses each scan for one frame only."""
    require_module("sensor_msgs")
    from rangefuse.ros2 import FrameRunner

    runner = FrameRunner(rf.Fusion([rf.SizePrior(), rf.LaserSector()]))
    runner.on_camera_info(camera_info())
    stamps = []
    for k in range(6):
        if k % 2 == 0:  # a scan every other camera frame, 50 ms after it
            runner.on_scan(scan_message(100.05 + 0.1 * k))
        obs = runner.process(BOXES, image(k).header.stamp)
        scan_obs = getattr(obs, "scan_observations", None)
        stamps.append(None if scan_obs is None else round(scan_obs.t, 6))
        assert obs.t == pytest.approx(100 + 0.1 * k)
    assert stamps == [100.05, None, 100.25, None, 100.45, None]
    assert runner.tracker.refused_updates == 0 and runner.tracker.late_updates == 0


def stamped_odometry(seconds, x, yaw):
    msg = odometry(0)
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(seconds), round((seconds % 1) * 1e9)
    msg.pose.pose.position.x = x
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


def test_the_pose_at_a_frame_and_at_a_scan_is_interpolated_between_odometry():
    """Odometry at 100.0 s and 100.1 s (x 0 -> 0.1 m, yaw 0 -> 0.2 rad), received out of order: a frame at
    100.05 s is placed with the pose halfway, a scan at 100.08 s with the pose 80 % of the way, and a frame
    after the last message with that message."""
    require_module("nav_msgs")
    from rangefuse.ros2 import FrameRunner

    runner = FrameRunner(rf.Fusion([rf.SizePrior(), rf.LaserSector()]))
    runner.on_camera_info(camera_info())
    runner.on_odometry(stamped_odometry(100.1, 0.1, 0.2))
    runner.on_odometry(stamped_odometry(100.0, 0.0, 0.0))
    runner.on_scan(scan_message(100.08))
    frame = image(0)
    frame.header.stamp.nanosec = 50_000_000
    obs = runner.process(BOXES, frame.header.stamp)
    scan = rf.ros.scan_from_ros(scan_message(100.08))
    in_base = {
        "camera": rf.Pipeline(runner.camera, rf.SizePrior()).process(detections=BOXES).xy,
        "scan": rf.Pipeline(runner.camera, rf.LaserSector()).process(detections=BOXES, scan=scan).xy,
    }
    cov = np.diag([0.01, 0.01, 1e-4])
    for observed, part, x, yaw in ((obs, "camera", 0.05, 0.1), (obs.scan_observations, "scan", 0.08, 0.16)):
        expected, _ = rf.Pose2D(x, 0.0, yaw, cov=cov).to_world(in_base[part])
        np.testing.assert_allclose(observed.xy, expected, rtol=0, atol=1e-9)
    late = runner.process(BOXES, image(3).header.stamp)  # 100.3 s: the last message's pose, not extrapolated
    expected, _ = rf.Pose2D(0.1, 0.0, 0.2, cov=cov).to_world(in_base["camera"])
    np.testing.assert_allclose(late.xy, expected, rtol=0, atol=1e-9)


def test_pose2d_interpolate_turns_the_short_way_and_mixes_covariances():
    a = rf.Pose2D(1.0, 2.0, 3.1, cov=np.diag([0.01, 0.02, 1e-3]))
    b = rf.Pose2D(3.0, -2.0, -3.1, cov=np.diag([0.03, 0.02, 3e-3]))
    mid = rf.Pose2D.interpolate(a, b, 0.25)
    turn = 2 * math.pi - 6.2  # from 3.1 rad through pi to -3.1 rad
    assert (mid.x, mid.y) == (1.5, 1.0) and math.remainder(mid.yaw - (3.1 + 0.25 * turn), 2 * math.pi) == 0.0
    np.testing.assert_allclose(mid.cov, np.diag([0.015, 0.02, 1.5e-3]), rtol=1e-15)
    assert rf.Pose2D.interpolate(a, b, 0.0) == a
    with pytest.raises(ValueError, match="fraction must lie in"):
        rf.Pose2D.interpolate(a, b, 1.5)


def test_detection_arrays_become_pixel_boxes_with_their_best_score():
    """vision_msgs/Detection2DArray, shaped as its Python messages are (vision_msgs is on neither
    registry, so duck-typed): a bbox is a centre and a size in pixels (Humble and later put the centre
    in center.position, older releases in center itself); a detection's score is its best hypothesis's."""
    from types import SimpleNamespace as Msg

    from rangefuse.ros2 import boxes_from_detection_array

    def hypothesis(score):
        return Msg(hypothesis=Msg(class_id="person", score=score))

    humble = Msg(center=Msg(position=Msg(x=320.0, y=240.0), theta=0.0), size_x=40.0, size_y=100.0)
    foxy = Msg(center=Msg(x=100.5, y=50.0, theta=0.0), size_x=21.0, size_y=60.0)
    message = Msg(detections=[Msg(bbox=humble, results=[hypothesis(0.4), hypothesis(0.9)]),
                              Msg(bbox=foxy, results=[])])  # fmt: skip
    detections = boxes_from_detection_array(message)
    np.testing.assert_array_equal(detections.xyxy, [[300.0, 190, 340, 290], [90, 20, 111, 80]])
    np.testing.assert_array_equal(detections.scores, [0.9, 1.0])
    assert boxes_from_detection_array(Msg(detections=[])).xyxy.shape == (0, 4)


def depth_message(seconds, metres=6.0):
    """A 32FC1 depth image (metres) stamped `seconds`: `metres` everywhere, or the (480, 640) array given."""
    from sensor_msgs.msg import Image

    depth = np.broadcast_to(np.asarray(metres, np.float32), (480, 640))
    msg = Image(height=480, width=640, encoding="32FC1", step=640 * 4, data=np.ascontiguousarray(depth).tobytes())
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(seconds), round((seconds % 1) * 1e9)
    return msg


def test_a_depth_image_or_scan_farther_than_the_slop_is_not_used_with_a_frame():
    """Approximate-time synchronisation: a depth image 0.25 s from the frame (slop 0.1 s) is not
    measured; a lone DepthMap waits (the frame is skipped, saying why), a Fusion ranges with the size
    prior alone; with slop=0.3 the same depth is used. A scan outside the slop waits for a nearer frame."""
    require_module("sensor_msgs")
    from rangefuse.ros2 import FrameRunner

    lone = FrameRunner(rf.DepthMap())
    lone.on_camera_info(camera_info())
    lone.on_depth(depth_message(99.75))
    assert lone.process(BOXES, image(0).header.stamp) is None and "slop 0.1 s" in lone.skipped
    lone.on_depth(depth_message(100.05))
    np.testing.assert_allclose(lone.process(BOXES, image(0).header.stamp).depth, 6.0)
    fused = FrameRunner(rf.Fusion([rf.SizePrior(), rf.DepthMap()]))
    fused.on_camera_info(camera_info())
    fused.on_depth(depth_message(99.75))
    alone = rf.Pipeline(fused.camera, rf.SizePrior()).process(detections=BOXES).depth
    np.testing.assert_allclose(fused.process(BOXES, image(0).header.stamp).depth, alone, rtol=1e-12)
    wide = FrameRunner(rf.Fusion([rf.SizePrior(), rf.DepthMap()]), slop=0.3)
    wide.on_camera_info(camera_info())
    wide.on_depth(depth_message(99.75))
    assert not np.allclose(wide.process(BOXES, image(0).header.stamp).depth, alone)
    scans = FrameRunner(rf.Fusion([rf.SizePrior(), rf.LaserSector()]))
    scans.on_camera_info(camera_info())
    scans.on_scan(scan_message(100.35))
    assert getattr(scans.process(BOXES, image(0).header.stamp), "scan_observations", None) is None  # 0.35 s off
    assert scans.process(BOXES, image(3).header.stamp).scan_observations.t == pytest.approx(100.35)
    for bad in (-0.1, math.nan, math.inf, "0.1"):
        with pytest.raises(ValueError, match="slop"):
            FrameRunner(slop=bad)


def test_the_ranger_camera_and_frames_come_from_the_nodes_parameters(ros):
    from rclpy.parameter import Parameter

    from rangefuse import ros2

    node = ros2.create_node(lambda image: BOXES)
    runner = node.runner
    assert isinstance(runner.ranger, rf.SizePrior) and runner.ranger.real_height == 1.7
    assert (runner.rectified, runner.frame_id) == (False, "base_link")
    node.destroy_node()
    overrides = [Parameter("ranger", value="fusion"), Parameter("real_height", value=1.5),
                 Parameter("camera.rectified", value=True), Parameter("base_frame", value="robot")]  # fmt: skip
    node = ros2.create_node(lambda image: BOXES, parameter_overrides=overrides)
    runner = node.runner
    assert isinstance(runner.ranger, rf.Fusion) and runner.ranger.rangers[0].real_height == 1.5
    info = camera_info()
    info.p = [480.0, 0.0, 310.0, 0.0, 0.0, 480.0, 230.0, 0.0, 0.0, 0.0, 1.0, 0.0]  # the rectified model differs
    runner.on_camera_info(info)
    # P's principal point in rangefuse's pixel coordinates: ROS's pixel centres are integers, ours + 0.5
    assert (runner.camera.fx, runner.camera.cx) == (480.0, 310.5) and runner.frame_id == "robot"
    node.destroy_node()
    with pytest.raises(ValueError, match="ranger"):
        ros2.create_node(lambda image: BOXES, parameter_overrides=[Parameter("ranger", value="sonar")])


# --- the node on all five inputs, against the truth -------------------------------------

PEOPLE = np.array([[8.0, 1.0], [10.0, -1.5]])  # standing in the odom frame (m)


def robot_at(k):
    """The robot's odometry pose at frame k: 0.5 m/s forward, turning at 0.2 rad/s."""
    return 0.05 * k, 0.0, 0.02 * k


def people_in_base(k):
    x, y, yaw = robot_at(k)
    c, s = math.cos(yaw), math.sin(yaw)
    return (PEOPLE - [x, y]) @ np.array([[c, -s], [s, c]])


def true_boxes(k):
    """The people's boxes (1.7 m tall, 0.5 m wide, feet 1.5 m below the camera) through camera_info()'s K."""
    base = people_in_base(k)
    forward, right = base[:, 0], -base[:, 1]
    u = 320.0 + 500.0 * right / forward  # rangefuse pixel coordinates: ROS's cx 319.5 + 0.5
    top, bottom, half = 240.0 - 500.0 * 0.2 / forward, 240.0 + 500.0 * 1.5 / forward, 500.0 * 0.25 / forward
    return np.column_stack([u - half, top, u + half, bottom])


def depth_image(k, rng):
    """Frame k's depth image: each person's box at its z-depth (1 % noise per pixel), the background at 30 m."""
    depth = np.full((480, 640), 30.0, np.float32)
    for (x1, y1, x2, y2), z in sorted(zip(true_boxes(k), people_in_base(k)[:, 0]), key=lambda b: -b[1]):
        rows, cols = slice(max(int(y1), 0), int(y2)), slice(max(int(x1), 0), int(x2))
        depth[rows, cols] = z * (1 + 0.01 * rng.standard_normal(depth[rows, cols].shape))
    return depth_message(100 + 0.1 * k, depth)


LEGS = 0.06  # m: the radius of a person's legs together, as a 2D LIDAR at shin height sees them


def laser_scan(k, seconds):
    """A scan from the base frame's origin, returns on LEGS circles around the people, 30 m elsewhere."""
    msg = scan_message(seconds)
    angles = msg.angle_min + msg.angle_increment * np.arange(len(msg.ranges))
    ranges = np.full(len(angles), 30.0)
    for cx, cy in people_in_base(k):  # the nearer root of |r (cos a, sin a) - c| = LEGS
        along = cx * np.cos(angles) + cy * np.sin(angles)
        closest2 = cx**2 + cy**2 - along**2
        hit = (closest2 <= LEGS**2) & (along > 0)
        ranges = np.where(hit, np.minimum(ranges, along - np.sqrt(np.maximum(LEGS**2 - closest2, 0))), ranges)
    msg.ranges = ranges.tolist()
    return msg


def test_the_node_tracks_people_from_camera_depth_scan_and_odometry_against_the_truth(ros):
    """A robot driving and turning past two people standing still: CameraInfo, images, 32FC1 depth,
    LaserScans 20 ms after each frame and odometry, published over DDS to the node (Fusion of the size
    prior, the depth map and the LIDAR). Its tracks in odom must be where the people stand, inside their
    published covariance."""
    from nav_msgs.msg import Odometry
    from rclpy.parameter import Parameter
    from sensor_msgs.msg import CameraInfo, Image, LaserScan

    from rangefuse import ros2

    frames, rng = 15, np.random.default_rng(5)
    detected = []

    def detector(frame):
        detected.append(len(detected))
        return true_boxes(detected[-1])

    node = ros2.create_node(detector, parameter_overrides=[Parameter("ranger", value="fusion")])
    kinds = {"camera_info": CameraInfo, "image": Image, "depth": Image, "scan": LaserScan, "odom": Odometry}
    probe = NodeProbe(ros, node, "truth_probe", kinds)
    received = probe.received
    try:
        probe.publish("camera_info", camera_info())
        probe.spin_until(lambda: node.camera is not None)
        for k in range(frames):
            t = 100 + 0.1 * k
            x, y, yaw = robot_at(k)
            probe.publish("odom", stamped_odometry(t, x, yaw))
            probe.publish("depth", depth_image(k, rng))
            probe.publish("scan", laser_scan(k, t + 0.02))
            probe.spin_until(lambda t=t: node.runner.depth_t is not None and abs(node.runner.depth_t - t) < 1e-6
                             and node.runner.scan is not None)  # fmt: skip
            probe.publish("image", image(k))
            probe.spin_until(lambda k=k: len(received["poses"]) == k + 1)
        probe.settle()
    finally:
        probe.close()

    last = received["poses"][-1]
    assert last.header.frame_id == "odom" and len(last.poses) == 2
    stamp = (last.header.stamp.sec, last.header.stamp.nanosec)
    each = [m for m in received["pose"] if (m.header.stamp.sec, m.header.stamp.nanosec) == stamp]
    assert len(each) == 2
    errors, nees = [], []
    for message in each:
        p = message.pose.pose.position
        truth = PEOPLE[np.argmin(np.hypot(*(PEOPLE - [p.x, p.y]).T))]
        e = np.array([p.x, p.y]) - truth
        cov = np.asarray(message.pose.covariance).reshape(6, 6)[:2, :2]
        errors.append(float(np.hypot(*e))), nees.append(float(e @ np.linalg.solve(cov, e)))
        assert errors[-1] < 0.1 and nees[-1] < 13.8, (e, cov)  # chi-square 2 dof, 0.999
        assert np.sqrt(cov[0, 0]) < 0.1  # the LIDAR's and the depth's precision, not the size prior's
    latencies = [json.loads(m.data)["processing_ms"] for m in received["diagnostics"]]
    print(f"\nnode, five inputs: {frames} frames; track errors {np.round(errors, 3)} m, NEES {np.round(nees, 2)}; "
          f"processing {np.median(latencies):.2f} ms per frame (median)")  # fmt: skip


def test_no_malformed_message_takes_the_node_down(ros):
    """Before: 11 of 17 malformed messages ended the node with a traceback (a bgra8 image among them, which is
    now read). Each is now refused, counted per
    topic in tracks/diagnostics, and the next good frame is tracked as if nothing had come."""
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import CameraInfo, Image

    from rangefuse import ros2

    calls = {"n": 0}

    def detector(frame):
        calls["n"] += 1
        if calls["n"] == 1:
            raise RuntimeError("the detector failed on this frame")
        if calls["n"] == 2:
            return "garbage"
        return BOXES

    node = ros2.create_node(detector, rf.SizePrior(), rf.Tracker(n_init=1))
    probe = NodeProbe(ros, node, "malformed_probe", {"camera_info": CameraInfo, "image": Image, "odom": Odometry,
                                                      "depth": Image})  # fmt: skip
    nan_info = camera_info()
    nan_info.k = [float("nan")] * 9
    short = image(0)
    short.data = bytes(100)
    yuv = Image(height=480, width=640, encoding="yuv422", step=640 * 2, data=bytes(640 * 480 * 2))
    depth3 = Image(height=480, width=640, encoding="8UC3", step=640 * 3, data=bytes(640 * 480 * 3))
    still = odometry(0)
    still.pose.pose.orientation.z = still.pose.pose.orientation.w = 0.0  # a zero quaternion
    bad = [("camera_info", nan_info), ("odom", still), ("depth", depth3)]
    try:
        for topic, message in bad:
            probe.publish(topic, message)
        probe.spin_until(lambda: sum(node.refused.values()) == 3)
        probe.publish("camera_info", camera_info())
        probe.spin_until(lambda: node.camera is not None)
        for message in (short, yuv, image(1), image(2)):  # two bad images, then the detector raises and lies
            probe.publish("image", message)
        probe.spin_until(lambda: sum(node.refused.values()) == 7)
        probe.publish("image", image(3))
        probe.spin_until(lambda: len(probe.received["poses"]) == 1)
        probe.settle()
    finally:
        probe.close()
    report = json.loads(probe.received["diagnostics"][-1].data)
    assert report["refused"] == {"camera_info": 1, "odom": 1, "depth": 1, "image": 4}, report
    assert len(probe.received["poses"][-1].poses) == 2  # the good frame: both people, confirmed at n_init=1


def test_sigterm_ends_the_node_with_status_0_and_no_traceback(tmp_path):
    """Started as docs/ros2.md says (the console script, the example parameters file), the node logs what it
    reads and waits for, and SIGTERM (before: a traceback and "terminate called") ends it with status 0."""
    import pathlib
    import signal
    import subprocess
    import sysconfig
    import time

    require_module("rclpy")
    script = pathlib.Path(sysconfig.get_path("scripts")) / "rangefuse-ros2"
    params = pathlib.Path(__file__).resolve().parents[2] / "examples" / "ros2" / "rangefuse.params.yaml"
    (tmp_path / "still.py").write_text("import numpy as np\ndef make():\n    return lambda image: np.zeros((0, 4))\n")
    node = subprocess.Popen([str(script), "--detector", "still:make", "--ros-args", "--params-file", str(params)],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    time.sleep(4)
    node.send_signal(signal.SIGTERM)
    out, err = node.communicate(timeout=30)
    assert node.returncode == 0, err
    assert "Traceback" not in err and "terminate called" not in err
    assert "waiting for camera_info" in out + err  # the start-up log names what it waits for
    assert "ranger DepthMap" in out + err  # the parameters file's ranger


def test_an_image_of_another_size_than_its_camera_info_is_rescaled_or_refused():
    """Before: a 640x480 image with a CameraInfo for 320x240 was ranged with the 320x240 intrinsics, without a
    word. Same aspect ratio: the intrinsics scale with the image (image_geometry's binning); another: refused."""
    from rangefuse import ros2

    info = camera_info()
    info.width, info.height = 320, 240
    info.k = [250.0, 0.0, 159.5, 0.0, 250.0, 119.5, 0.0, 0.0, 1.0]
    info.p = [250.0, 0.0, 159.5, 0.0, 0.0, 250.0, 119.5, 0.0, 0.0, 0.0, 1.0, 0.0]
    runner = ros2.FrameRunner(rf.SizePrior(), rf.Tracker())
    runner.on_camera_info(info)
    stamp = image(0).header.stamp
    obs = runner.process(BOXES, stamp, (640, 480))
    full = rf.PinholeCamera(500.0, 500.0, 320.0, 240.0, 640, 480)  # the 320x240 calibration at 640x480
    expected = rf.Pipeline(full, rf.SizePrior()).process(detections=BOXES)
    np.testing.assert_allclose(obs.xy, expected.xy, rtol=1e-12)
    with pytest.raises(ValueError, match="CameraInfo was calibrated at 320x240 but the images are 640x360"):
        runner.process(BOXES, stamp, (640, 360))


@pytest.mark.parametrize("depth_first", [False, True], ids=["depth after its image", "depth before its image"])
def test_the_node_pairs_depth_that_arrives_after_its_image(ros, depth_first):
    """Before: depth stamped as its frame but arriving just after it was not paired: the live node published
    14 of 30 frames. The node now holds a frame until its depth may have come (at most the slop): 30 of 30,
    in both orders of arrival."""
    from sensor_msgs.msg import CameraInfo, Image

    from rangefuse import ros2

    node = ros2.create_node(lambda frame: BOXES, rf.DepthMap(), rf.Tracker(n_init=1),
                            parameter_overrides=[ros_parameter("slop", 0.05)])  # fmt: skip
    probe = NodeProbe(ros, node, "pairing_probe", {"camera_info": CameraInfo, "image": Image, "depth": Image})
    try:
        probe.publish("camera_info", camera_info())
        probe.spin_until(lambda: node.camera is not None)
        for k in range(30):
            frame, depth = image(k), depth_message(100 + 0.1 * k)
            depth.header.stamp = frame.header.stamp  # stamped as its frame
            for topic, message in (("depth", depth), ("image", frame))[:: 1 if depth_first else -1]:
                probe.publish(topic, message)
            probe.spin_until(lambda k=k: len(probe.received["poses"]) == k + 1)
        probe.settle()
    finally:
        probe.close()
    assert len(probe.received["poses"]) == 30 and node.skipped == {}


def ros_parameter(name, value):
    from rclpy.parameter import Parameter

    return Parameter(name, value=value)


def test_a_30_second_flood_of_1000_images_a_second_keeps_memory_flat_and_counts_what_it_skips(ros):
    """Issue 40's flood: 30 s of images at 1000 a second to a node whose depth never comes. Frames wait at most
    the slop, at most 32 of them; every one the node could not range is counted (skipped, per reason), and the
    process's memory stays flat (under +50 MB from the first second to the end)."""
    import resource

    from sensor_msgs.msg import CameraInfo, Image

    from rangefuse import ros2

    small = camera_info()
    small.width, small.height = 64, 48
    small.k = [50.0, 0.0, 31.5, 0.0, 50.0, 23.5, 0.0, 0.0, 1.0]
    small.p = [50.0, 0.0, 31.5, 0.0, 0.0, 50.0, 23.5, 0.0, 0.0, 0.0, 1.0, 0.0]
    node = ros2.create_node(lambda frame: np.array([[20.0, 10, 30, 40]]), rf.DepthMap(), rf.Tracker())
    probe = NodeProbe(ros, node, "flood_probe", {"camera_info": CameraInfo, "image": Image})
    sent, start, rss = 0, time.monotonic(), []
    try:
        probe.publish("camera_info", small)
        probe.spin_until(lambda: node.camera is not None)
        while time.monotonic() - start < 30.0:
            due = int((time.monotonic() - start) * 1000)
            while sent < due:
                msg = Image(height=48, width=64, encoding="mono8", step=64, data=bytes(64 * 48))
                msg.header.stamp.sec, msg.header.stamp.nanosec = 100 + sent // 1000, (sent % 1000) * 1_000_000
                probe.publish("image", msg)
                sent += 1
            probe.executor.spin_once(timeout_sec=0.0)
            if not rss or time.monotonic() - start > len(rss):
                rss.append(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
        for _ in range(50):
            probe.executor.spin_once(timeout_sec=0.01)
    finally:
        probe.close()
    skipped = sum(node.skipped.values())
    print(f"\nflood: {sent} images sent in 30 s, {skipped} skipped by the node "
          f"({dict(node.skipped)}), peak memory {rss[1]:.0f} -> {rss[-1]:.0f} MB")  # fmt: skip
    assert sent >= 25_000 and skipped > 0 and node.frames == 0
    assert rss[-1] - rss[1] < 50
