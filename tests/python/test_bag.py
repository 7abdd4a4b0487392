"""rangefuse bag: rosbag2 (sqlite3 and mcap) and ROS 1 bags written with rosbags (real messages), run offline.

Reference: the same frames, camera and odometry through rf.Pipeline
directly; the CLI's rows must equal them.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from conftest import require_module

import rangefuse as rf

K = [500.0, 0.0, 319.5, 0.0, 500.0, 239.5, 0.0, 0.0, 1.0]
DETECTOR = """
import numpy as np

def make():
    frames = iter(range(10**6))

    def detect(image):
        k = next(frames)
        return np.array([[200.0 - 2 * k, 150, 240 - 2 * k, 330], [400 + 2 * k, 170, 436 + 2 * k, 330]])

    return detect
"""


def write_bag(path, frames=12, storage="sqlite3", torn=None, depth_after_ns=None):
    """A bag of a walk: CameraInfo, odometry and images, as rosbag2 ("sqlite3" or "mcap", CDR) or as
    a ROS 1 bag ("ros1", at path.bag). The image of frame `torn` (None: none) is cut to 40 bytes. With
    `depth_after_ns`, each frame also has a 32FC1 depth image of 5 m stamped as its image and recorded that
    many ns after it (negative: before). Returns the odometry poses and the bag's path."""
    require_module("rosbags")
    from rosbags.typesys import Stores, get_typestore

    ros1 = storage == "ros1"
    ts = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    T = ts.types

    def header(ns, frame_id):
        stamp = T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
        return T["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id=frame_id) if ros1 else \
            T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame_id)  # fmt: skip

    roi = T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
    p = np.array([500.0, 0, 319.5, 0, 0, 500.0, 239.5, 0, 0, 0, 1, 0])
    calibration = {"d": np.zeros(5), "k": np.array(K), "r": np.eye(3).ravel(), "p": p}
    if ros1:  # ROS 1 spells the calibration arrays in capitals
        calibration = {key.upper(): value for key, value in calibration.items()}
    info = T["sensor_msgs/msg/CameraInfo"](header=header(0, "camera"), height=480, width=640,
                                           distortion_model="plumb_bob", binning_x=0, binning_y=0, roi=roi,
                                           **calibration)  # fmt: skip
    serialize = ts.serialize_ros1 if ros1 else ts.serialize_cdr
    poses = []
    if ros1:
        from rosbags.rosbag1 import Writer

        path = path.with_suffix(".bag")
        writer = Writer(path)
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        writer = Writer(path, version=8, storage_plugin=plugin)
    with writer:
        kinds = {"/camera_info": info.__msgtype__, "/image": "sensor_msgs/msg/Image", "/odom": "nav_msgs/msg/Odometry",
                 "/depth": "sensor_msgs/msg/Image"}  # fmt: skip
        connections = {topic: writer.add_connection(topic, kind, typestore=ts) for topic, kind in kinds.items()}
        writer.write(connections["/camera_info"], 1, serialize(info, info.__msgtype__))
        for k in range(frames):
            ns = 100 * 10**9 + k * 100_000_000
            yaw = 0.02 * k
            point = T["geometry_msgs/msg/Point"](x=0.05 * k, y=0.0, z=0.0)
            orientation = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))
            cov = np.zeros(36)
            cov[0] = cov[7] = 0.01
            cov[35] = 1e-4
            pose = T["geometry_msgs/msg/PoseWithCovariance"](pose=T["geometry_msgs/msg/Pose"](position=point,
                                                                                             orientation=orientation),
                                                              covariance=cov)  # fmt: skip
            zero = T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
            twist = T["geometry_msgs/msg/TwistWithCovariance"](twist=T["geometry_msgs/msg/Twist"](linear=zero,
                                                                                                  angular=zero),
                                                                covariance=np.zeros(36))  # fmt: skip
            odom = T["nav_msgs/msg/Odometry"](header=header(ns - 1000, "odom"), child_frame_id="base_link", pose=pose,
                                              twist=twist)  # fmt: skip
            writer.write(connections["/odom"], ns - 1000, serialize(odom, odom.__msgtype__))
            pixels = np.zeros(640 * 480, np.uint8)
            image = T["sensor_msgs/msg/Image"](header=header(ns, "camera"), height=480, width=640, encoding="mono8",
                                               is_bigendian=0, step=640, data=pixels)  # fmt: skip
            raw = serialize(image, image.__msgtype__)
            writer.write(connections["/image"], ns, raw[:40] if k == torn else raw)
            if depth_after_ns is not None:
                metres = np.full(640 * 480, 5.0, np.float32).view(np.uint8)
                depth = T["sensor_msgs/msg/Image"](header=header(ns, "camera"), height=480, width=640,
                                                   encoding="32FC1", is_bigendian=0, step=2560,
                                                   data=metres)  # fmt: skip
                writer.write(connections["/depth"], ns + depth_after_ns, serialize(depth, depth.__msgtype__))
            poses.append(rf.Pose2D(0.05 * k, 0.0, yaw, cov=np.diag([0.01, 0.01, 1e-4])))
    return poses, path


@pytest.mark.parametrize("storage", ["sqlite3", "mcap", "ros1"])
def test_the_bag_gives_what_the_pipeline_gives(tmp_path, monkeypatch, storage):
    from rangefuse.cli import main

    poses, bag = write_bag(tmp_path / "walk", storage=storage)
    (tmp_path / "bag_detector.py").write_text(DETECTOR)
    monkeypatch.chdir(tmp_path)
    assert main(["bag", bag.name, "--detector", "bag_detector:make", "--out", "out"]) == 0
    with open(tmp_path / "out" / "observations.csv") as f:
        rows = list(csv.DictReader(f))
    camera = rf.PinholeCamera(500.0, 500.0, 320.0, 240.0, 640, 480)
    pipeline = rf.Pipeline(camera, rf.SizePrior(), tracker=rf.Tracker())
    expected, tracks = [], []
    detect = __import__("bag_detector").make()
    for k, pose in enumerate(poses):
        # The pose at the image's time: the bag tool holds each image 0.1 s (--slop) for partners recorded after
        # it, and meanwhile reads the next odometry, 0.1 s - 1 us after this one: interpolated 1 us past pose k.
        if k + 1 < len(poses):
            pose = rf.Pose2D.interpolate(pose, poses[k + 1], 1e-6 / 0.1)
        obs = pipeline.process(detections=detect(None), t=100 + k * 0.1, pose=pose)
        expected += [(k, int(obs.track_id[i]), obs.x[i], obs.y[i], obs.cov[i, 0, 0]) for i in range(len(obs))]
        tracks.append([t for t in pipeline.tracker.active() if t.state != "tentative"])
    assert len(rows) == len(expected) == 24
    for row, (k, track_id, x, y, var) in zip(rows, expected):
        assert int(row["frame"]) == k and int(row["track_id"]) == track_id and row["frame_id"] == "odom"
        assert float(row["x"]) == pytest.approx(x, rel=1e-12) and float(row["y"]) == pytest.approx(y, rel=1e-12)
        assert float(row["cov_xx"]) == pytest.approx(var, rel=1e-12)
    arrays, each = read_tracks(tmp_path / "out" / "tracks")
    assert len(arrays) == len(poses) and len(each) == sum(map(len, tracks)) > 0
    stamps = [100 * 10**9 + k * 100_000_000 for k in range(len(poses))]
    assert [ns for ns, _ in arrays] == stamps
    for (ns, array), live in zip(arrays, tracks):
        assert array.header.frame_id == "odom" and array.header.stamp.sec * 10**9 + array.header.stamp.nanosec == ns
        got = [(p.position.x, p.position.y) for p in array.poses]
        np.testing.assert_allclose(got, [t.position for t in live], rtol=1e-12)
    flat = [t for live in tracks for t in live]
    for (_, stamped), track in zip(each, flat):
        cov = np.asarray(stamped.pose.covariance).reshape(6, 6)
        np.testing.assert_allclose(cov[:2, :2], track.position_cov, rtol=1e-12)
        vx, vy = track.velocity
        q = stamped.pose.pose.orientation
        assert math.atan2(2 * q.w * q.z, 1 - 2 * q.z**2) == pytest.approx(math.atan2(vy, vx), abs=1e-12)
    # Again into the same --out: the tracks bag is not overwritten, and nothing is left half-written.
    assert main(["bag", bag.name, "--detector", "bag_detector:make", "--out", "out", "--quiet"]) == 2


def read_tracks(path):
    """([(ns, PoseArray)], [(ns, PoseWithCovarianceStamped)]) of a tracks bag, in time order."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    arrays, each = [], []
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        for connection, ns, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            (arrays if connection.topic == "/tracks/poses" else each).append((ns, message))
    return arrays, each


def test_bad_bags_and_topics_exit_2_with_one_line(tmp_path, monkeypatch, capsys):
    from rangefuse.cli import main

    write_bag(tmp_path / "walk", frames=1)
    (tmp_path / "bag_detector.py").write_text(DETECTOR)
    monkeypatch.chdir(tmp_path)
    assert main(["bag", "missing", "--detector", "bag_detector:make"]) == 2
    assert "no bag at 'missing'" in capsys.readouterr().err
    assert not (tmp_path / "rangefuse-bag" / "tracks").exists()  # a failed run leaves no tracks bag
    assert main(["bag", "walk", "--detector", "bag_detector:make", "--topic", "image=/camera/image_raw"]) == 2
    assert "no topic '/camera/image_raw'" in capsys.readouterr().err
    assert main(["bag", "walk", "--detector", "bag_detector:make", "--topic", "lidar"]) == 2
    assert "ROLE=NAME" in capsys.readouterr().err


# --- bags that fail well ---------------------------------------------------------------------------


def run_cli(tmp_path, bag, *extra):
    """rangefuse bag in a child process (a traceback there is seen, not swallowed): (rc, stdout, stderr)."""
    import subprocess
    import sys

    (tmp_path / "bag_detector.py").write_text(DETECTOR)
    proc = subprocess.run([sys.executable, "-m", "rangefuse", "bag", str(bag), "--detector", "bag_detector:make",
                           "--out", str(tmp_path / "out"), "--quiet", *extra], capture_output=True, text=True,
                          cwd=tmp_path, timeout=300)  # fmt: skip
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc.returncode, proc.stdout, proc.stderr


def observation_frames(tmp_path):
    with open(tmp_path / "out" / "observations.csv") as f:
        return sorted({int(row["frame"]) for row in csv.DictReader(f)})


@pytest.mark.parametrize("storage", ["sqlite3", "mcap", "ros1"])
def test_a_torn_frame_costs_that_frame_alone(tmp_path, storage):
    """Before: one torn frame in the middle of a bag discarded the whole run's output (rc 2)."""
    _, bag = write_bag(tmp_path / "walk", frames=30, storage=storage, torn=15)
    rc, out, err = run_cli(tmp_path, bag)
    assert rc == 0, err
    assert "on /image refused" in err and err.count("\n") == 1
    assert "30 images, 29 frames tracked, 0 skipped, 1 bad messages" in out
    assert len(observation_frames(tmp_path)) == 29


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_truncated_bag_is_one_line_naming_it_and_keeps_what_was_read(tmp_path, storage):
    """rosbags opens neither a cut sqlite3 database nor an mcap without its footer, so such a bag is refused at
    open; damage rosbags meets later ends the run there with what was read before it written."""
    _, bag = write_bag(tmp_path / "walk", frames=30, storage=storage)
    data = next(p for p in bag.iterdir() if p.suffix in (".db3", ".mcap"))
    blob = data.read_bytes()
    data.write_bytes(blob[: len(blob) // 2])
    rc, out, err = run_cli(tmp_path, bag)
    assert rc == 2 and err.count("\n") == 1 and str(bag) in err, (rc, err)
    if (tmp_path / "out" / "observations.csv").exists():  # what was read before the damage is kept
        assert len(observation_frames(tmp_path)) < 30


@pytest.mark.parametrize("kind", ["missing", "empty folder", "empty file", "text file", "truncated ROS 1 bag"])
def test_a_bag_that_is_no_bag_is_one_line_and_exit_2(tmp_path, kind):
    """Before: 12 of 25 damaged bags ended in a rosbags traceback."""
    bag = tmp_path / "bag"
    if kind == "empty folder":
        bag.mkdir()
    elif kind == "empty file":
        bag.write_bytes(b"")
    elif kind == "text file":
        bag.write_text("not a bag\n" * 100)
    elif kind == "truncated ROS 1 bag":
        _, ros1 = write_bag(tmp_path / "walk", frames=10, storage="ros1")
        bag = ros1
        bag.write_bytes(bag.read_bytes()[:2000])
    rc, out, err = run_cli(tmp_path, bag)
    assert rc == 2 and err.count("\n") == 1, (rc, err)
    assert str(bag.name) in err


@pytest.mark.parametrize("after_ns", [2, -2], ids=["depth 2 ns after", "depth 2 ns before"])
@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_depth_image_recorded_just_after_its_image_is_paired(tmp_path, storage, after_ns):
    """Before: a depth image stamped as its frame but recorded 2 ns after it was not paired: rangefuse bag
    --ranger depth_map ranged 17 of 30 frames. Now 30 of 30 in both orders of arrival, at the map's 5 m."""
    _, bag = write_bag(tmp_path / "walk", frames=30, storage=storage, depth_after_ns=after_ns)
    rc, out, err = run_cli(tmp_path, bag, "--ranger", "depth_map", "--slop", "0.05")  # the frames are 0.1 s apart
    assert rc == 0, err
    assert "30 images, 30 frames tracked, 0 skipped" in out, out
    assert observation_frames(tmp_path) == list(range(30))


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_bag_of_detection_arrays_is_tracked_without_a_detector(tmp_path, storage):
    """Before: rangefuse bag needed --detector (vision_msgs does not install from PyPI). The bag's
    vision_msgs/Detection2DArray messages, registered from their definitions, now give the frames; the
    reference is rf.Pipeline on the same boxes."""
    require_module("rosbags")
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from rangefuse import vision_msgs_types
    from rangefuse.cli import main

    ts = get_typestore(Stores.ROS2_HUMBLE)
    vision_msgs_types.register(ts)
    T = ts.types
    path = tmp_path / "detections"
    detect = type("Detect", (), {})()
    exec(DETECTOR, detect.__dict__)
    boxes_of = detect.make()
    info = T["sensor_msgs/msg/CameraInfo"](
        header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=0, nanosec=1), frame_id="camera"),
        height=480, width=640, distortion_model="plumb_bob", binning_x=0, binning_y=0,
        roi=T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False),
        d=np.zeros(5), k=np.array(K), r=np.eye(3).ravel(),
        p=np.array([500.0, 0, 319.5, 0, 0, 500.0, 239.5, 0, 0, 0, 1, 0]))  # fmt: skip
    frames = []
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=8, storage_plugin=plugin) as writer:
        info_c = writer.add_connection("/camera_info", info.__msgtype__, typestore=ts)
        det_c = writer.add_connection("/detections", "vision_msgs/msg/Detection2DArray", typestore=ts)
        writer.write(info_c, 1, ts.serialize_cdr(info, info.__msgtype__))
        for k in range(10):
            ns = 100 * 10**9 + k * 100_000_000
            header = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=ns // 10**9,
                                                                                      nanosec=ns % 10**9),
                                              frame_id="camera")  # fmt: skip
            boxes = boxes_of(None)
            frames.append(boxes)
            detections = []
            for x1, y1, x2, y2 in boxes:
                centre = T["vision_msgs/msg/Pose2D"](
                    position=T["vision_msgs/msg/Point2D"](x=(x1 + x2) / 2, y=(y1 + y2) / 2), theta=0.0
                )
                bbox = T["vision_msgs/msg/BoundingBox2D"](center=centre, size_x=x2 - x1, size_y=y2 - y1)
                detections.append(T["vision_msgs/msg/Detection2D"](header=header, results=[], bbox=bbox, id=""))
            array = T["vision_msgs/msg/Detection2DArray"](header=header, detections=detections)
            writer.write(det_c, ns, ts.serialize_cdr(array, "vision_msgs/msg/Detection2DArray"))
    assert main(["bag", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    with open(tmp_path / "out" / "observations.csv") as f:
        rows = list(csv.DictReader(f))
    pipeline = rf.Pipeline(rf.PinholeCamera(500.0, 500.0, 320.0, 240.0, 640, 480), rf.SizePrior(), tracker=rf.Tracker())
    expected = []
    for k, boxes in enumerate(frames):
        obs = pipeline.process(detections=boxes, t=100 + 0.1 * k)
        expected += [(k, int(obs.track_id[i]), obs.x[i], obs.y[i]) for i in range(len(obs))]
    assert len(rows) == len(expected) == 20
    for row, (k, track_id, x, y) in zip(rows, expected):
        assert int(row["frame"]) == k and int(row["track_id"]) == track_id
        assert float(row["x"]) == pytest.approx(x, rel=1e-12) and float(row["y"]) == pytest.approx(y, rel=1e-12)


def test_a_fusions_rows_without_depth_are_counted_in_the_summary(tmp_path):
    """Before: --ranger fusion (SizePrior, DepthMap, LaserSector) silently fell back to fewer rangers for rows
    without their data. These bags have no scan, and one has no depth either: the summary counts each row by
    the rangers it went without (2 people in 10 frames)."""
    _, bag = write_bag(tmp_path / "walk", frames=10, depth_after_ns=2)
    rc, out, err = run_cli(tmp_path, bag, "--ranger", "fusion", "--slop", "0.05")
    assert rc == 0, err
    assert "fused rows without LaserSector: 20" in out and "DepthMap" not in out, out
    second = tmp_path / "second"
    second.mkdir()
    _, bag = write_bag(second / "nodepth", frames=10)
    rc, out, err = run_cli(second, bag, "--ranger", "fusion")
    assert rc == 0 and "fused rows without DepthMap and LaserSector: 20" in out, (out, err)
