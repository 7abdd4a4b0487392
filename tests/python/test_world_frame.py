"""rf.Pose2D and Pipeline.process(pose=): observations and tracks in the world frame of a moving platform.

References: numpy (the rigid transform), a finite-difference Jacobian and
Monte Carlo sampling (the covariance), scipy's Rotation (the yaw of a
quaternion), and scenes with known truth (a robot driving past people standing
still).
"""

from __future__ import annotations

import math
import pickle
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import rangefuse as rf

POSE_COV = np.array([[0.02, 0.005, 0.001], [0.005, 0.03, -0.002], [0.001, -0.002, 0.0009]])


def world_point(pose_xyyaw, p):
    x, y, yaw = pose_xyyaw
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([x + c * p[0] - s * p[1], y + s * p[0] + c * p[1]])


def test_to_world_is_the_rigid_transform_and_its_first_order_covariance():
    rng = np.random.default_rng(0)
    pose = rf.Pose2D(3.0, -1.0, 0.7, cov=POSE_COV)
    points = rng.uniform(-20, 20, (50, 2))
    a = rng.normal(size=(50, 2, 2)) * 0.2
    cov = a @ a.transpose(0, 2, 1) + 0.01 * np.eye(2)
    xy, world_cov = pose.to_world(points, cov)
    c, s = math.cos(0.7), math.sin(0.7)
    r = np.array([[c, -s], [s, c]])
    np.testing.assert_allclose(xy, points @ r.T + [3.0, -1.0], rtol=1e-13, atol=1e-12)
    for p, m, got in zip(points, cov, world_cov):
        h = 1e-6  # central differences of the transform in the pose (x, y, yaw)
        at = np.array([3.0, -1.0, 0.7])
        j = np.column_stack([(world_point(at + h * e, p) - world_point(at - h * e, p)) / (2 * h) for e in np.eye(3)])
        np.testing.assert_allclose(got, r @ m @ r.T + j @ POSE_COV @ j.T, rtol=1e-7, atol=1e-10)
    assert pose.to_world(points)[1] is None


def test_the_world_covariance_matches_monte_carlo_sampling():
    rng = np.random.default_rng(1)
    pose = rf.Pose2D(1.0, 2.0, -0.4, cov=POSE_COV * 0.1)
    p, m = np.array([12.0, -3.0]), np.array([[0.09, 0.02], [0.02, 0.01]])
    poses = rng.multivariate_normal([1.0, 2.0, -0.4], POSE_COV * 0.1, 200_000)
    points = rng.multivariate_normal(p, m, 200_000)
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    samples = np.column_stack([poses[:, 0] + c * points[:, 0] - s * points[:, 1],
                               poses[:, 1] + s * points[:, 0] + c * points[:, 1]])  # fmt: skip
    _, cov = pose.to_world(p[None], m[None])
    np.testing.assert_allclose(cov[0], np.cov(samples.T), rtol=0.03, atol=2e-4)


def people_and_drive(frames=60, seed=3):
    """A robot driving at 1 m/s and turning at 0.1 rad/s past four people standing still; its odometry is exact."""
    rng = np.random.default_rng(seed)
    people = np.array([[8.0, 2.0], [10.0, -1.5], [14.0, 3.0], [12.0, 0.5]])
    for k in range(frames):
        t = 0.1 * k
        yaw = 0.1 * t
        x, y = (math.sin(yaw) / 0.1, (1 - math.cos(yaw)) / 0.1) if yaw else (0.0, 0.0)
        c, s = math.cos(yaw), math.sin(yaw)
        base = (people - [x, y]) @ np.array([[c, -s], [s, c]])  # the people in the robot's frame
        yield t, rf.Pose2D(x, y, yaw), base + rng.normal(0, 0.03, base.shape), people


class BaseFrameRanger:
    """A plug-in ranger that locates each box's object itself (the Python path): it reads positions from its
    `current` attribute, one per box, and gives each the covariance sigma^2 I (sigma in m)."""

    needs = ()
    sigma = 0.05
    current: np.ndarray = np.zeros((0, 2))

    def measure(self, camera, detections, depth=None, scan=None):
        xy = self.current
        depth = xy[:, 0]
        bearing = -np.arctan2(xy[:, 1], xy[:, 0])
        cov = np.broadcast_to(np.eye(2) * self.sigma**2, (len(xy), 2, 2))
        return rf.rangers.Measurement(depth, bearing, ground=xy, ground_cov=cov)


def test_a_moving_robot_tracks_people_standing_still_in_the_world_frame():
    camera = rf.PinholeCamera.from_fov(640, 480, 90)
    ranger = BaseFrameRanger()
    pipeline = rf.Pipeline(camera, ranger, tracker=rf.Tracker())
    for t, pose, base, people in people_and_drive():
        ranger.current = base
        boxes = np.tile([300.0, 200, 340, 300], (len(base), 1))
        obs = pipeline.process(detections=boxes, t=t, pose=pose)
        assert obs.frame == "world"
        np.testing.assert_allclose(obs.xy, pose.to_world(base)[0])
        assert np.abs(obs.xy - people).max() < 0.3
    tracks = [track for track in pipeline.tracker.active() if track.state == "confirmed"]
    assert len(tracks) == 4 and len(pipeline.tracker.finished()) == 0  # one track per person, throughout
    assert max(np.hypot(*track.velocity) for track in tracks) < 0.15  # standing still, though the robot moves
    assert obs.to_ros()[0]["header"]["frame_id"] == "odom"


def test_the_compiled_and_python_paths_agree_on_the_world_frame():
    camera = rf.PinholeCamera.from_fov(640, 480, 70).with_mount(rf.Mount(z=1.2, pitch=0.05))
    boxes = np.array([[100.0, 100, 140, 260], [400, 120, 440, 280], [300, 200, 320, 240]])
    pose = rf.Pose2D(5.0, -2.0, 2.5, cov=POSE_COV)
    compiled = rf.Pipeline(camera, rf.SizePrior()).process(detections=boxes, pose=pose)
    base = rf.Pipeline(camera, rf.SizePrior()).process(detections=boxes)
    xy, cov = pose.to_world(base.xy, base.cov)
    np.testing.assert_allclose(compiled.xy, xy, rtol=1e-12)
    np.testing.assert_allclose(compiled.cov, cov, rtol=1e-12)
    assert compiled.frame == "world" and base.frame == "base"
    np.testing.assert_array_equal(compiled.depth, base.depth)  # camera-relative columns stay so
    python = rf.Observations(base.depth, base.bearing, rf.Detections(boxes), camera=camera, cov=base.cov)
    python.move_to_world(pose)
    np.testing.assert_allclose(python.xy, compiled.xy, rtol=1e-12)
    with pytest.raises(ValueError, match="world frame already"):
        python.move_to_world(pose)


def test_the_pose_covariance_keeps_world_positions_honest():
    """Odometry noise drawn from the pose covariance: world-frame NEES stays at 2 only with it counted."""
    rng = np.random.default_rng(7)
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    truth_base = np.array([[9.0, 1.0]])
    nees_with, nees_without = [], []
    for _ in range(3000):
        true_pose = rng.multivariate_normal([4.0, 1.0, 0.3], POSE_COV)
        seen = truth_base + rng.multivariate_normal([0, 0], np.eye(2) * 0.0025)
        world_truth = world_point(true_pose, truth_base[0])
        ranger = BaseFrameRanger()
        ranger.current = seen
        for cov, out in ((POSE_COV, nees_with), (None, nees_without)):
            obs = rf.Pipeline(camera, ranger).process(detections=[[1.0, 1, 2, 2]], pose=rf.Pose2D(4.0, 1.0, 0.3, cov))
            e = obs.xy[0] - world_truth
            out.append(e @ np.linalg.solve(obs.cov[0], e))
    assert 1.85 < np.mean(nees_with) < 2.2 and np.mean(nees_without) > 10


def test_odometry_messages_as_ros_shapes_them():
    quaternion = Rotation.from_euler("zyx", [0.8, 0.0, 0.0]).as_quat()  # x, y, z, w
    orientation = dict(zip("xyzw", quaternion.tolist()))
    covariance = np.zeros((6, 6))
    covariance[np.ix_([0, 1, 5], [0, 1, 5])] = POSE_COV
    pose_with_cov = {"pose": {"position": {"x": 1.5, "y": -2.0, "z": 0.0}, "orientation": orientation},
                     "covariance": covariance.ravel().tolist()}  # fmt: skip
    odometry = {"header": {"frame_id": "odom"}, "child_frame_id": "base_link", "pose": pose_with_cov}

    def as_object(value):
        return SimpleNamespace(**{k: as_object(v) for k, v in value.items()}) if isinstance(value, dict) else value

    for msg in (odometry, as_object(odometry), pose_with_cov, {"pose": pose_with_cov}):
        pose = rf.Pose2D.from_odometry(msg)
        assert (pose.x, pose.y) == (1.5, -2.0) and pose.yaw == pytest.approx(0.8, abs=1e-12)
        np.testing.assert_allclose(pose.cov, POSE_COV)
    tilted = Rotation.from_euler("ZYX", [-2.0, 0.1, 0.05]).as_quat()
    yaw = rf.yaw_from_quaternion(*tilted)
    assert yaw == pytest.approx(Rotation.from_quat(tilted).as_euler("ZYX")[0], abs=1e-12)  # intrinsic: ROS RPY
    stretched = {"position": {"x": 0, "y": 0}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 2}}
    with pytest.raises(ValueError, match="unit quaternion"):
        rf.Pose2D.from_odometry({"pose": {"pose": stretched}})
    bad = {"pose": {"pose": pose_with_cov["pose"], "covariance": [0.0] * 9}}
    with pytest.raises(ValueError, match="36 entries"):
        rf.Pose2D.from_odometry(bad)


@pytest.mark.parametrize("seed", range(3))
def test_pose3d_from_odometry_is_scipys_rotation_and_the_whole_covariance(seed):
    """Roll, pitch and yaw against scipy's intrinsic ZYX angles (ROS RPY), random and at gimbal lock; the
    position's z and the 6x6 covariance as the message holds them."""
    rng = np.random.default_rng(seed)
    angles = [rng.uniform(-3, 3), rng.uniform(-1.4, 1.4), rng.uniform(-3, 3)]  # yaw, pitch, roll
    quaternion = Rotation.from_euler("ZYX", angles).as_quat()
    noise = rng.normal(size=(6, 6))
    covariance = noise @ noise.T * 1e-3
    msg = {"pose": {"pose": {"position": {"x": 1.0, "y": -2.0, "z": 0.4},
                             "orientation": dict(zip("xyzw", quaternion.tolist()))},
                    "covariance": covariance.ravel().tolist()}}  # fmt: skip
    pose = rf.Pose3D.from_odometry(msg)
    assert (pose.x, pose.y, pose.z) == (1.0, -2.0, 0.4)
    np.testing.assert_allclose([pose.yaw, pose.pitch, pose.roll], angles, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pose.cov, covariance, rtol=0, atol=1e-15)
    for pitch in (math.pi / 2, -math.pi / 2, math.pi / 2 - 1e-9, -math.pi / 2 + 3e-8):  # at and near gimbal lock
        locked = Rotation.from_euler("ZYX", [0.7, pitch, -0.3])
        roll, pitch_out, yaw = rf.rpy_from_quaternion(*locked.as_quat())
        rebuilt = Rotation.from_euler("ZYX", [yaw, pitch_out, roll])
        np.testing.assert_allclose(rebuilt.as_matrix(), locked.as_matrix(), rtol=0, atol=1e-7)
    turned = dict(zip("xyzw", Rotation.from_euler("z", 0.5).as_quat().tolist()))
    planar = {"pose": {"pose": {"position": {"x": 3.0, "y": 4.0}, "orientation": turned}}}
    level = rf.Pose3D.from_odometry(planar)
    assert level.z == 0.0 and level.yaw == pytest.approx(rf.Pose2D.from_odometry(planar).yaw, abs=1e-15)
    with pytest.raises(ValueError, match="unit quaternion"):
        rf.Pose3D.from_odometry({"pose": {"position": {"x": 0, "y": 0}, "orientation": dict(turned, w=3.0)}})


def test_bad_poses_are_refused_and_poses_pickle():
    with pytest.raises(ValueError, match="finite"):
        rf.Pose2D(math.nan, 0.0, 0.0)
    asymmetric = POSE_COV.copy()
    asymmetric[0, 1] += 0.01
    with pytest.raises(ValueError, match="symmetric"):
        rf.Pose2D(0.0, 0.0, 0.0, cov=asymmetric)
    with pytest.raises(ValueError, match="non-negative diagonal"):
        rf.Pose2D(0.0, 0.0, 0.0, cov=-np.eye(3))
    with pytest.raises(ValueError, match="cov must have shape"):
        rf.Pose2D(0.0, 0.0, 0.0, cov=np.eye(2))
    with pytest.raises(TypeError, match="pose must be an rf.Pose2D"):
        rf.Pipeline(rf.PinholeCamera.from_fov(640, 480, 70), rf.SizePrior()).process(detections=[[1, 1, 2, 2]],
                                                                                     pose=(1.0, 2.0, 0.3))  # fmt: skip
    pose = rf.Pose2D(1.0, 2.0, 0.3, cov=POSE_COV)
    assert pickle.loads(pickle.dumps(pose)) == pose and "Pose2D(x=1.0" in repr(pose)


# --- each sensor at its own time ---------------------------------------------------


def approaching_walker_bias(scan_t_apart: bool, frames: int = 40) -> float:
    """Mean x error over the last half of a track of a walker approaching at 1.5 m/s, its scans 50 ms after
    each camera frame: the track's x against the truth at the time of the tracker's last update."""
    from rangefuse import synthetic

    camera = synthetic.camera()
    tracker = rf.Tracker()
    pipeline = rf.Pipeline(camera, rf.Fusion([rf.SizePrior(), rf.LaserSector()]), tracker=tracker)
    errors = []
    for k in range(frames):
        t, scan_t = 0.1 * k, 0.1 * k + 0.05
        boxes = synthetic.people_boxes(camera, [[12.0 - 1.5 * t, 0.5]])
        ranges = synthetic.scan_ranges([[12.0 - 1.5 * scan_t, 0.5]], seed=k)
        scan = rf.LaserScan(ranges, math.radians(-134.75), math.radians(0.25), 0.1, 30.0)
        obs = pipeline.process(detections=boxes, scan=scan, t=t, scan_t=scan_t if scan_t_apart else None)
        if scan_t_apart:
            assert obs.t == t and obs.scan_observations.t == scan_t and obs.sources is None  # the camera's alone
        (track,) = tracker.active()
        errors.append(track.position[0] - (12.0 - 1.5 * (scan_t if scan_t_apart else t)))
    return float(np.mean(errors[frames // 2 :]))


def test_a_scan_at_its_own_time_removes_the_walkers_50_ms_lead():
    """Fusing a scan 50 ms later as if it were the camera's puts a 1.5 m/s walker 7.5 cm ahead (measured 10.2 cm
    with the rangers' own 2.7 cm); with scan_t each is tracked at its time and only the rangers' bias is left."""
    together, apart = approaching_walker_bias(False), approaching_walker_bias(True)
    assert together < -0.08 and abs(apart) < 0.045
    assert abs((apart - together) - 1.5 * 0.05) < 0.015


def test_scan_t_needs_the_cameras_time_and_a_pose_at_its_own_time():
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    pipeline = rf.Pipeline(camera, rf.Fusion([rf.SizePrior(), rf.LaserSector()]), tracker=rf.Tracker())
    scan = rf.LaserScan(np.full(1080, 10.0), math.radians(-134.75), math.radians(0.25), 0.1, 30.0)
    boxes = np.array([[300.0, 150, 340, 330]])
    with pytest.raises(ValueError, match="t="):
        pipeline.process(detections=boxes, scan=scan, scan_t=0.05)
    with pytest.raises(ValueError, match="scan_pose"):
        pipeline.process(detections=boxes, scan=scan, t=0.0, scan_t=0.05, pose=rf.Pose2D(0, 0, 0))
    with pytest.raises(ValueError, match="scan_t"):
        pipeline.process(detections=boxes, scan=scan, t=0.0, scan_t=math.nan)
    obs = pipeline.process(detections=boxes, scan=scan, t=0.0, scan_t=0.0)  # one time: fused as before
    assert obs.sources is not None and not hasattr(obs, "scan_observations")


# --- a platform that rolls and pitches ----------------------------------------------

POSE6 = np.array([2.0, -1.0, 0.4, 0.08, -0.15, 0.9])  # x, y, z, roll, pitch, yaw
A6 = np.random.default_rng(6).normal(size=(6, 6)) * 0.05
POSE6_COV = A6 @ A6.T + np.diag([0.01, 0.01, 0.02, 1e-4, 2e-4, 3e-4])


def world_ground_point(pose6, q):
    """scipy's rotation: R = Rz(yaw) Ry(pitch) Rx(roll) ('xyz', extrinsic) of (a, b, 0), translated; its (x, y)."""
    r = Rotation.from_euler("xyz", pose6[3:]).as_matrix()
    return (r @ np.array([q[0], q[1], 0.0]) + pose6[:3])[:2]


def test_pose3d_is_scipys_rotation_and_its_first_order_covariance():
    rng = np.random.default_rng(7)
    pose = rf.Pose3D(*POSE6, cov=POSE6_COV)
    points = rng.uniform(-15, 15, (40, 2))
    a = rng.normal(size=(40, 2, 2)) * 0.2
    cov = a @ a.transpose(0, 2, 1) + 0.01 * np.eye(2)
    xy, world_cov = pose.to_world(points, cov)
    np.testing.assert_allclose(xy, [world_ground_point(POSE6, q) for q in points], rtol=1e-13, atol=1e-12)
    h = 1e-6
    for q, m, got in zip(points, cov, world_cov):  # central differences in the point and in the pose
        jq = np.column_stack([(world_ground_point(POSE6, q + h * e) - world_ground_point(POSE6, q - h * e)) / (2 * h)
                              for e in np.eye(2)])  # fmt: skip
        jp = np.column_stack([(world_ground_point(POSE6 + h * e, q) - world_ground_point(POSE6 - h * e, q)) / (2 * h)
                              for e in np.eye(6)])  # fmt: skip
        np.testing.assert_allclose(got, jq @ m @ jq.T + jp @ POSE6_COV @ jp.T, rtol=1e-7, atol=1e-10)


def test_a_level_pose3d_is_the_pose2d_and_both_paths_take_it():
    level_cov = np.zeros((6, 6))
    level_cov[np.ix_([0, 1, 5], [0, 1, 5])] = POSE_COV
    level = rf.Pose3D(3.0, -1.0, 0.2, 0.0, 0.0, 0.7, cov=level_cov)
    planar = rf.Pose2D(3.0, -1.0, 0.7, cov=POSE_COV)
    points, cov = np.array([[5.0, 1.0], [9.0, -2.0]]), np.array([np.diag([0.2, 0.01])] * 2)
    for a, b in zip(level.to_world(points, cov), planar.to_world(points, cov)):
        np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-15)  # the same transform, summed in another order
    camera = rf.PinholeCamera.from_fov(640, 480, 70).with_mount(rf.Mount(x=0.2, z=1.0))
    boxes = np.array([[300.0, 150, 340, 330], [100, 200, 120, 260]])
    tilted = rf.Pose3D(*POSE6, cov=POSE6_COV)
    compiled = rf.Pipeline(camera, rf.SizePrior()).process(detections=boxes, pose=tilted)
    python = rf.Pipeline(camera, rf.GroundPlane()).process(detections=boxes, pose=tilted)  # the Python path
    for obs, ranger in ((compiled, rf.SizePrior()), (python, rf.GroundPlane())):
        base = rf.Pipeline(camera, ranger).process(detections=boxes)
        xy, world_cov = tilted.to_world(base.xy, base.cov)
        np.testing.assert_allclose(obs.xy, xy, rtol=1e-12)
        np.testing.assert_allclose(obs.cov, world_cov, rtol=1e-12)
        assert obs.frame == "world"
    assert pickle.loads(pickle.dumps(tilted)) == tilted and "Pose3D(x=2.0" in repr(tilted)
    with pytest.raises(ValueError, match="6x6 covariance"):
        rf.Pose3D(cov=np.eye(3))
    with pytest.raises(ValueError, match="pose"):
        rf.Pose3D(cov=-np.eye(6))
    with pytest.raises(TypeError, match="Pose3D"):
        rf.Pipeline(camera, rf.SizePrior()).process(detections=boxes, pose=(1, 2, 3))


# --- a robot that drives at 1 m/s and weaves at 30 deg/s ------------------------------

WEAVE_RATE, WEAVE_SEGMENT = math.radians(30), 1.5  # rad/s, and seconds per turn


def weaving_pose(t):
    """The odometry (x, y, yaw) at t of a robot driving at 1 m/s whose yaw rate switches between
    +30 and -30 deg/s every 1.5 s (yaw between 0 and 45 deg): arcs integrated in closed form."""
    x = y = yaw = start = 0.0
    while start < t - 1e-12:
        tau = min(WEAVE_SEGMENT, t - start)
        w = WEAVE_RATE if round(start / WEAVE_SEGMENT) % 2 == 0 else -WEAVE_RATE
        x += (math.sin(yaw + w * tau) - math.sin(yaw)) / w
        y -= (math.cos(yaw + w * tau) - math.cos(yaw)) / w
        yaw, start = yaw + w * tau, start + tau
    return x, y, yaw


WALKER_VELOCITY = np.array([[0.0, 1.2], [-0.3, -1.1]])  # m/s, in the world


def weaving_scene(seed, frames=80):
    """Four people standing 12-20 m ahead and two walking, seen from the weaving robot (odometry exact).

    Yields (t, pose, the people in the base frame (6, 2), which are in the camera's +-40 deg view, and
    the people in the world (6, 2)); people 4 and 5 walk at WALKER_VELOCITY."""
    rng = np.random.default_rng(seed)
    standing = np.column_stack([rng.uniform(12, 20, 4), rng.uniform(2, 10, 4)])
    start = np.array([[14.0, -2.0], [18.0, 12.0]])
    for k in range(frames):
        t = 0.1 * k
        x, y, yaw = weaving_pose(t)
        world = np.vstack([standing, start + WALKER_VELOCITY * t])
        c, s = math.cos(yaw), math.sin(yaw)
        base = (world - [x, y]) @ np.array([[c, -s], [s, c]])
        yield t, rf.Pose2D(x, y, yaw), base, np.abs(np.arctan2(base[:, 1], base[:, 0])) < math.radians(40), world


WEAVE_CAMERA = rf.PinholeCamera.from_fov(1280, 720, 90)


def person_boxes(base, rng, camera_height=1.5, height=1.7):
    """Boxes of 1.7 m people 0.5 m wide at base-frame ground points, from a level camera 1.5 m up,
    each edge off by 1 px (a size prior at the true height: the range is off only by the box's noise)."""
    right, forward = -base[:, 1], base[:, 0]
    top = WEAVE_CAMERA.project(np.column_stack([right, np.full(len(base), camera_height - height), forward]))
    bottom = WEAVE_CAMERA.project(np.column_stack([right, np.full(len(base), camera_height), forward]))
    half = 0.25 * WEAVE_CAMERA.fx / forward
    boxes = np.column_stack([top[:, 0] - half, top[:, 1], bottom[:, 0] + half, bottom[:, 1]])
    return boxes + rng.standard_normal(boxes.shape)


def standing_tracks(seed, with_pose):
    """(share of each standing person's detections on their most common track, speed of each standing
    person's last track) through SizePrior() on the compiled path."""
    rng = np.random.default_rng(100 + seed)
    pipeline = rf.Pipeline(WEAVE_CAMERA, rf.SizePrior(), tracker=rf.Tracker())
    ids: dict[int, list[int]] = {}
    for t, pose, base, seen, _ in weaving_scene(seed):
        who = np.flatnonzero(seen)
        obs = pipeline.process(detections=person_boxes(base[seen], rng), t=t, pose=pose if with_pose else None)
        for person, track in zip(who.tolist(), obs.track_id.tolist()):
            ids.setdefault(person, []).append(track)
    last = {track.id: track for track in pipeline.tracker.active()}
    kept = [max(map(ids[i].count, set(ids[i]))) / len(ids[i]) for i in range(4)]
    speeds = [float(np.hypot(*last[ids[i][-1]].velocity)) for i in range(4) if ids[i][-1] in last]
    return kept, speeds


def test_a_robot_weaving_at_30_deg_per_s_sees_standing_people_stand_in_the_world_frame():
    """Measured over 6 seeds: with the pose every standing person keeps one track for at least 98.6 %
    of their detections and ends at 0.00-0.27 m/s; without it (the base frame) their tracks break
    (16-81 % kept) and the fastest of the four ends at 1.3-8 m/s. (The size prior's height spread is
    each person's own error, not the frame's, so the tracks filter on the box edges' noise alone and
    follow it: 0.00-0.22 m/s when the height spread was filtered as frame noise.)"""
    for seed in range(6):
        kept, speeds = standing_tracks(seed, with_pose=True)
        assert min(kept) >= 0.9 and len(speeds) == 4 and max(speeds) < 0.35, (seed, kept, speeds)
        kept, speeds = standing_tracks(seed, with_pose=False)
        assert min(kept) < 0.9 and max(speeds) > 1.0, (seed, kept, speeds)


def test_walkers_seen_from_the_weaving_robot_get_their_velocity_within_its_covariance():
    """After 3 s, every frame's confirmed walker tracks: the world velocity's error against its
    covariance. Measured over 6 seeds (98-100 track-frames each): velocity NEES 0.29-0.50 per seed
    (the IMM's manoeuvre model keeps the velocity covariance wide), position NEES 1.3-1.7, a median
    speed error of 0.22-0.32 m/s (the default accel_sigma of 1 m/s^2 lets the velocity follow 0.1 m
    of noise). Pessimistic, never
    overconfident: the tracker compensates the robot's motion."""
    velocity_nees, position_nees, speed_error = [], [], []
    for seed in range(6):
        rng = np.random.default_rng(200 + seed)
        ranger = BaseFrameRanger()
        ranger.sigma = 0.1  # white noise of 0.1 m, as its covariance says
        pipeline = rf.Pipeline(WEAVE_CAMERA, ranger, tracker=rf.Tracker())
        for t, pose, base, seen, world in weaving_scene(seed):
            who = np.flatnonzero(seen)
            ranger.current = base[seen] + rng.normal(0, ranger.sigma, (len(who), 2))
            obs = pipeline.process(detections=np.tile([600.0, 300, 680, 500], (len(who), 1)), t=t, pose=pose)
            row = dict(zip(obs.track_id.tolist(), who.tolist()))
            for track in pipeline.tracker.active():
                person = row.get(track.id, -1)
                if t < 3.0 or track.state != "confirmed" or person < 4:
                    continue
                e, q = track.velocity - WALKER_VELOCITY[person - 4], track.position - world[person]
                velocity_nees.append(e @ np.linalg.solve(track.velocity_cov, e))
                position_nees.append(q @ np.linalg.solve(track.position_cov, q))
                speed_error.append(float(np.hypot(*e)))
    assert len(velocity_nees) >= 500
    assert 0.2 < np.mean(velocity_nees) < 2.5 and 1.0 < np.mean(position_nees) < 2.5
    assert np.median(speed_error) < 0.4
