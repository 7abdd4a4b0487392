"""Detections adapters, rangers, the Pipeline, Observations and the Tracker."""

import math
import pickle
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import require_module

import rangefuse as rf

CAMERA = rf.PinholeCamera.from_fov(1280, 720, 70)
RNG = np.random.default_rng(12)


def person_boxes(ground_xy, height=1.7, width=0.5, camera_height=1.4):
    """Exact pinhole boxes of upright people at REP-103 ground positions."""
    ground_xy = np.asarray(ground_xy, float)
    z, right = ground_xy[:, 0], -ground_xy[:, 1]
    top = np.column_stack([right - width / 2, np.full_like(z, camera_height - height), z])
    bottom = np.column_stack([right + width / 2, np.full_like(z, camera_height), z])
    return np.hstack([CAMERA.project(top), CAMERA.project(bottom)])


class FakeTensor:
    """What a torch tensor on a GPU offers: detach().cpu().numpy()."""

    def __init__(self, values):
        self.values = np.asarray(values)

    def detach(self):
        return self

    def cpu(self):
        return self

    def numpy(self):
        return self.values


def test_detections_from_ultralytics_supervision_and_arrays():
    boxes = np.array([[10, 20, 50, 120], [200, 40, 260, 200]], float)
    ultra = SimpleNamespace(boxes=SimpleNamespace(xyxy=FakeTensor(boxes), conf=FakeTensor([0.9, 0.5]),
                                                  cls=FakeTensor([0.0, 2.0])))  # fmt: skip
    d = rf.Detections.from_ultralytics(ultra)
    np.testing.assert_array_equal(d.xyxy, boxes)
    np.testing.assert_array_equal(d.class_ids, [0, 2])
    sv = SimpleNamespace(xyxy=boxes, confidence=np.array([0.9, 0.5]), class_id=np.array([0, 2]))
    np.testing.assert_array_equal(rf.Detections.from_supervision(sv).scores, [0.9, 0.5])
    np.testing.assert_array_equal(rf.Detections.coerce([ultra]).xyxy, boxes)
    six = np.column_stack([boxes, [0.9, 0.5], [0, 2]])
    np.testing.assert_array_equal(rf.Detections.coerce(six).class_ids, [0, 2])
    yolo = rf.Detections.from_xywh([[0.5, 0.5, 0.1, 0.2]], center=True, image_size=(640, 480))
    np.testing.assert_allclose(yolo.xyxy, [[288, 192, 352, 288]])
    with pytest.raises(ValueError, match=r"\(N, 4\|5\|6\)"):
        rf.Detections.coerce(np.zeros((3, 3)))


def test_ros_messages_ros1_and_ros2():
    k = [500.0, 0, 319.5, 0, 510.0, 239.5, 0, 0, 1]
    ros1 = SimpleNamespace(K=k, width=640, height=480)
    ros2 = SimpleNamespace(k=k, width=640, height=480)
    for msg in (ros1, ros2):
        camera = rf.PinholeCamera.from_camera_info(msg)
        assert (camera.cx, camera.cy, camera.width) == (320.0, 240.0, 640)
    # ROS keeps range_min <= r < range_max: 0.05 is a return, 30.0 (= range_max) is not.
    scan_msg = SimpleNamespace(ranges=[1.0, 2.0, float("inf"), 0.05, 30.0], angle_min=-0.1, angle_increment=0.1,
                               range_min=0.05, range_max=30.0)  # fmt: skip
    scan = rf.LaserScan.from_ros(scan_msg)
    assert len(scan) == 5 and scan.range_max == 30.0
    assert scan.to_cartesian()[1].tolist() == [True, True, False, True, False]


def test_size_prior_recovers_z_depth_and_ground_position():
    truth = np.column_stack([RNG.uniform(3, 25, 20), RNG.uniform(-4, 4, 20)])
    pipeline = rf.Pipeline(CAMERA, rf.SizePrior(1.7))
    obs = pipeline.process(detections=person_boxes(truth), t=1.0)
    np.testing.assert_allclose(obs.depth, truth[:, 0], rtol=1e-10)
    np.testing.assert_allclose(obs.xy, truth, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(obs.range, np.hypot(truth[:, 0], truth[:, 1]), rtol=1e-9)
    assert obs.valid.all()


def test_depth_map_ranger_on_a_rendered_z_depth_map():
    truth = np.array([[6.0, 1.0], [12.0, -2.0]])
    boxes = person_boxes(truth)
    depth = np.full((180, 320), 40.0, np.float32)  # a quarter-resolution map: boxes are rescaled
    for (x, _), box in zip(truth, rf.scale_boxes(boxes, (1280, 720), (320, 180))):
        x1, y1, x2, y2 = np.round(box).astype(int)
        depth[y1:y2, x1:x2] = x
    with pytest.raises(ValueError, match="depth map is 320x180 but the camera's images are 1280x720"):
        rf.Pipeline(CAMERA, rf.DepthMap("median")).process(detections=boxes, depth=depth)  # never rescaled silently
    with pytest.raises(ValueError, match="depth map is 180x320"):  # transposed
        rf.Pipeline(CAMERA, rf.DepthMap("median")).process(detections=boxes, depth=depth.T)
    obs = rf.Pipeline(CAMERA, rf.DepthMap("median", boxes_size=(1280, 720))).process(detections=boxes, depth=depth)
    np.testing.assert_allclose(obs.depth, truth[:, 0], rtol=1e-6)
    with pytest.raises(ValueError, match="needs a depth map"):
        rf.Pipeline(CAMERA, rf.DepthMap()).process(detections=boxes)


def test_laser_sector_finds_the_person_in_the_scan():
    """Trajectories paper: the nearest LIDAR return over the box's bearing span."""
    truth = np.array([[5.0, 1.0], [9.0, -2.0]])
    angles = np.radians(-135 + np.arange(1080) * 0.25 + 0.25)
    ranges = np.full(1080, 25.0)
    for x, y in truth:  # a 0.4 m wide person seen from the scanner at the camera
        r, a = math.hypot(x, y), math.atan2(y, x)
        ranges[np.abs(angles - a) < 0.2 / r] = r
    scan = rf.presets.hokuyo_utm30lx(ranges)
    obs = rf.Pipeline(CAMERA, rf.LaserSector()).process(detections=person_boxes(truth), scan=scan)
    expected = np.hypot(truth[:, 0], truth[:, 1]) * np.cos(np.arctan2(-truth[:, 1], truth[:, 0]))
    np.testing.assert_allclose(obs.depth, expected, rtol=0.02)
    yawed = rf.LaserSector(mount_yaw=math.radians(10))
    rotated = rf.presets.hokuyo_utm30lx(np.roll(ranges, 40))  # scan turned 10 deg CCW: camera looks 10 deg left
    np.testing.assert_allclose(yawed.measure(CAMERA, rf.Detections(person_boxes(truth)), scan=rotated)[0],
                               obs.depth, rtol=0.02)  # fmt: skip


def test_inverse_pixel_projection_as_a_ranger():
    ipp = rf.presets.fpv_to_bev_projection()
    obs = rf.Pipeline(CAMERA, ipp).process(detections=[[1100, 300, 1300, 982]])
    assert obs.depth[0] == pytest.approx(10.51077, abs=5e-6)  # the paper's forward distance (feet)
    assert obs.range[0] == pytest.approx(10.99707, abs=5e-6)


def test_pipeline_with_detector_and_depth_callables_and_pickling():
    boxes = person_boxes([[8.0, 0.0]])
    pipeline = rf.Pipeline(CAMERA, rf.DepthMap("mean"), detector=lambda image: boxes,
                           depth=lambda image: np.full((720, 1280), 8.0, np.float32))  # fmt: skip
    obs = pipeline.process(np.zeros((720, 1280, 3), np.uint8))
    assert obs.depth[0] == pytest.approx(8.0)
    clone = pickle.loads(pickle.dumps(obs))
    np.testing.assert_array_equal(clone.xy, obs.xy)
    plain = pickle.loads(pickle.dumps(rf.Pipeline(CAMERA, rf.SizePrior())))
    assert plain.process(detections=boxes).depth[0] == pytest.approx(8.0, rel=1e-9)
    records = obs.to_records()
    assert records[0]["x"] == obs.x[0] and records[0]["track_id"] == -1
    pandas = require_module("pandas")
    assert isinstance(obs.to_pandas(), pandas.DataFrame)
    with pytest.raises(ValueError, match="detector"):
        rf.Pipeline(CAMERA, rf.SizePrior()).process()


def test_invalid_boxes_become_invalid_observations():
    obs = rf.Pipeline(CAMERA, rf.SizePrior()).process(detections=[[10, 50, 20, 50], [np.nan, 0, 1, 1]])
    assert not obs.valid.any()
    assert np.isnan(obs.x).all() and np.isnan(obs.range).all()


def test_observations_built_in_python_follow_the_row_rules_and_refuse_wrong_shapes():
    # Hand-computed rows: range = z / cos(b), ground (z, -z tan b) on a plain camera; a row with any
    # non-finite value or z <= 0 is invalid and NaN (issue 20: these rules are frame.hpp's, not numpy's).
    boxes = rf.Detections(np.tile([10.0, 10, 20, 40], (4, 1)))
    cov = np.broadcast_to(np.diag([0.1, 0.2]), (4, 2, 2)).copy()
    cov[2, 1, 0] = np.inf  # the lower entry alone
    obs = rf.Observations([4.0, -1.0, 5.0, 6.0], [0.3, 0.0, 0.1, np.nan], boxes, camera=CAMERA, cov=cov)
    assert obs.valid.tolist() == [True, False, False, False]
    assert obs.range[0] == pytest.approx(4.0 / np.cos(0.3), rel=1e-15)
    np.testing.assert_allclose([obs.x[0], obs.y[0]], [4.0, -4.0 * np.tan(0.3)], rtol=1e-15)
    assert np.isnan(obs.cov[1:]).all() and np.isnan(obs.x[1:]).all() and np.isnan(obs.range[1:]).all()
    np.testing.assert_array_equal(obs.cov[0], cov[0])
    with pytest.raises(ValueError, match="one row each"):
        rf.Observations([4.0, 5.0], [0.0, 0.0], rf.Detections(np.tile([10.0, 10, 20, 40], (2, 1))),
                        ground=np.zeros((3, 2)))  # fmt: skip
    with pytest.raises(ValueError, match="positions"):
        rf._core._frame_sources(np.array([1, 2]), [0, 63])


def test_tracker_follows_two_people_through_a_miss():
    tracker = rf.Tracker(max_distance=1.0, max_missed=2)
    pipeline = rf.Pipeline(CAMERA, rf.SizePrior())
    for frame in range(12):
        t = frame * 0.1
        people = np.array([[6 + 0.5 * t, -1 + 1.0 * t], [10.0, 2 - 0.8 * t]])
        if frame == 5:
            people = people[:1]  # the second person is missed once
        tracker.update(pipeline.process(detections=person_boxes(people), t=t), t)
    tracks = tracker.trajectories()
    assert sorted(len(t) for t, _ in tracks.values()) == [11, 12]
    live = tracker.active()
    assert [track.state for track in live] == ["confirmed", "confirmed"]
    walker = next(track for track in live if len(track.t) == 12)
    # truth at t = 1.1 s: (6.55, 0.1) moving at (0.5, 1.0) m/s
    np.testing.assert_allclose(walker.position, [6.55, 0.1], atol=0.05)
    np.testing.assert_allclose(walker.velocity, [0.5, 1.0], atol=0.15)
    assert walker.position_cov.shape == (2, 2) and np.all(np.linalg.eigvalsh(walker.velocity_cov) > 0)
    smoothed = rf.smooth_trajectory(*tracks[walker.id], degree=1)
    np.testing.assert_allclose(smoothed.velocity()[-1], [0.5, 1.0], atol=0.05)


def test_tracker_gates_far_jumps():
    tracker = rf.Tracker(max_distance=0.5)
    first = rf.Pipeline(CAMERA, rf.SizePrior()).process(detections=person_boxes([[8.0, 0.0]]), t=0.0)
    second = rf.Pipeline(CAMERA, rf.SizePrior()).process(detections=person_boxes([[8.0, 3.0]]), t=0.1)
    a, b = tracker.update(first), tracker.update(second)
    assert a[0] != b[0]
    with pytest.raises(ValueError, match="max_distance"):
        rf.Tracker(max_distance=0)


def test_reprs_say_what_they_hold_and_supervision_names_work():
    """Issue 21: FovCamera hid its mount, "Detections(1 boxes)"; supervision users know confidence / tracker_id."""
    camera = rf.FovCamera(640, 480, 60).with_mount(rf.Mount(z=1.5))
    assert "mount=Mount(" in repr(camera) and "mount" not in repr(rf.FovCamera(640, 480, 60))
    assert repr(rf.Detections([[0, 0, 1, 1]])) == "Detections(1 box)"
    assert repr(rf.Detections([[0, 0, 1, 1]] * 2)) == "Detections(2 boxes)"
    obs = rf.Pipeline(CAMERA, rf.SizePrior()).process(detections=rf.Detections([[10.0, 10, 50, 90]], scores=[0.7]))
    assert obs.confidence.tolist() == [0.7] and obs.tracker_id.tolist() == [-1]


def test_a_track_prints_on_one_short_line():
    """Issue 21: a TrackEstimate printed its arrays over five lines. Now one line: the estimate to the mm, its
    sigmas, and how many points its history holds (not the points)."""
    tracker = rf.Tracker()
    for k in range(30):
        obs = rf.Observations([5.0], [0.0], rf.Detections([[1.0, 1, 2, 2]]), t=k * 0.1,
                              ground=[[5.0 + 0.1 * k, -2.0]], cov=[np.eye(2) * 0.01])  # fmt: skip
        tracker.update(obs)
    track = tracker.active()[0]
    text = repr(track)
    sigma = math.sqrt(track.position_cov[0, 0])
    assert "\n" not in text and len(text) < 200, text
    assert f"position=({track.position[0]:.3f}, -2.000) +- ({sigma:.3f}," in text
    assert "state='confirmed'" in text and text.endswith("30 points)")


# Detections and DepthMap, found by probing from outside (formerly test_regressions.py, items 5 and 12, and
# the new user's paper cuts)

CAMERA_640 = rf.PinholeCamera.from_fov(640, 480, hfov_deg=60)


@pytest.mark.parametrize("columns", [5, 6])
def test_detections_refuses_detector_arrays_and_points_at_coerce(columns):
    array = np.column_stack([[[0, 0, 10, 20], [5, 5, 15, 30]], [[0.9, 2.0], [0.9, 2.0]]])[:, :columns]
    with pytest.raises(ValueError, match=r"Detections\.coerce"):
        rf.Detections(array)
    det = rf.Detections.coerce(array)
    np.testing.assert_array_equal(det.xyxy, array[:, :4])
    np.testing.assert_array_equal(det.scores, [0.9, 0.9])
    with pytest.raises(ValueError, match=r"shape \(N, 4\)"):
        rf.Detections(np.zeros(8))  # two boxes' worth of numbers, but not boxes
    with pytest.raises(ValueError, match=r"shape \(N, 4\)"):
        rf.Detections(np.zeros((2, 2, 4)))


def test_nan_class_ids_are_unknown_not_int64_min():
    det = rf.Detections([[0, 0, 1, 1], [0, 0, 2, 2]], class_ids=[np.nan, 3.0])
    assert det.class_ids.tolist() == [-1, 3]
    with pytest.raises(ValueError, match="whole numbers"):
        rf.Detections([[0, 0, 1, 1]], class_ids=[2.5])


def test_coerce_takes_one_box_as_detections_does():
    np.testing.assert_array_equal(rf.Detections.coerce([1, 2, 3, 4]).xyxy, rf.Detections([1, 2, 3, 4]).xyxy)
    det = rf.Detections.coerce([1, 2, 3, 4, 0.5, 7])
    assert det.scores.tolist() == [0.5] and det.class_ids.tolist() == [7]


def test_depth_map_without_camera_size_is_an_error_not_a_silent_skip():
    camera = rf.PinholeCamera(500, 500, 320, 240)  # no width, height
    det = rf.Detections([[10, 10, 50, 50]])
    depth = np.full((240, 320), 2.0, np.float32)
    with pytest.raises(ValueError, match="no image size"):
        rf.DepthMap().measure(camera, det, depth=depth)
    z, _ = rf.DepthMap(boxes_size=(640, 480)).measure(camera, det, depth=depth)  # said explicitly: fine
    assert z.tolist() == [2.0]


def test_depth_map_honours_a_masked_map():
    depth, _ = rf.DepthMap("min").measure(
        CAMERA_640,
        rf.Detections([[0, 0, 640, 480]]),
        depth=np.ma.masked_less(np.linspace(1, 2, 640 * 480).reshape(480, 640), 1.5),
    )
    assert depth[0] >= 1.5


def test_depth_map_errors_early_and_prints_its_settings():
    with pytest.raises(ValueError, match="DepthMap\\('medain'"):
        rf.DepthMap("medain")
    with pytest.raises(ValueError, match="q"):
        rf.DepthMap("percentile")  # q missing: said at construction, not at the first frame
    expected = "DepthMap(stat='percentile', scale=1.0, relative_sigma=0.05, roi=0.5, q=10)"
    assert repr(rf.DepthMap("percentile", q=10)) == expected
    assert "**{}" not in repr(rf.DepthMap())


def test_a_tracker_prints_its_settings_not_its_address():
    assert "object at 0x" not in repr(rf.Tracker())


# Bad input: a ValueError or TypeError naming the argument, or NaN (formerly test_bad_input.py)


def test_ragged_boxes_get_a_rangefuse_message():
    camera = rf.PinholeCamera.from_fov(64, 48, 60)
    with pytest.raises(ValueError, match="rows of equal length"):
        rf.Pipeline(camera, rf.SizePrior()).process(detections=[[0, 0, 1, 1], [0, 0, 1]])
    with pytest.raises(ValueError, match="xyxy must be rows of equal length"):
        rf.Detections([[0, 0, 1, 1], [0, 0, 1]])


def assert_no_inf(obs):
    for name in ("depth", "bearing", "range", "x", "y", "depth_sigma", "bearing_sigma", "cov"):
        values = getattr(obs, name)
        if values is not None:
            assert not np.isinf(values).any(), name
    assert not np.isfinite(obs.x[~obs.valid]).any()


def test_huge_values_give_nan_rows_never_inf():
    """Every ranger and a Fusion on values near the float range (issue 22, defects 10-12)."""
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    boxes = np.array([[300.0, 100, 340, 380], [10, 10, 20, 30]])
    huge = np.full((480, 640), 1e308)
    cases = [
        (rf.SizePrior(1e306), {}),
        (rf.SizePrior(1.7, height_sigma=1e306), {}),
        (rf.DepthMap(), {"depth": huge}),
        (rf.DepthMap(sensor=rf.uncertainty.proportional(1e300)), {"depth": np.full((480, 640), 5.0)}),
        (rf.LaserSector(), {"scan": rf.LaserScan(np.full(360, 1e308), -np.pi, np.radians(1))}),
        (rf.Fusion([rf.SizePrior(1e306), rf.DepthMap()]), {"depth": huge}),
    ]
    for ranger, data in cases:
        obs = rf.Pipeline(camera, ranger).process(detections=boxes, **data)
        assert_no_inf(obs)
        assert not obs.valid.any(), ranger


def test_a_pipeline_refuses_a_missing_camera_or_ranger_by_name():
    with pytest.raises(TypeError, match="camera"):
        rf.Pipeline(None, rf.DepthMap())
    with pytest.raises(TypeError, match="ranger"):
        rf.Pipeline(rf.PinholeCamera.from_fov(640, 480, 70), None)


# --- answers that were silently wrong: rows checked wherever they are made or moved ----------

CAMERA_720P = rf.PinholeCamera.from_fov(1280, 720, 70)
TWO_BOXES = np.array([[560.0, 200, 640, 480], [900, 260, 950, 415]])


def test_a_covariance_that_underflows_to_zero_makes_the_row_invalid():
    """Before: SizePrior(pixel_sigma=1e-300, box_sigma=0, height_sigma=0) and LaserSector(range_sigma=1e-200)
    gave valid rows with an all-zero covariance, which no filter can weigh."""
    tiny = rf.Pipeline(CAMERA_720P, rf.SizePrior(pixel_sigma=1e-300, box_sigma=0, height_sigma=0))
    obs = tiny.process(detections=TWO_BOXES)
    assert not obs.valid.any() and np.isnan(obs.cov).all()
    scan = rf.LaserScan(np.full(361, 6.0), angle_min=-np.pi / 2, angle_increment=np.radians(0.5), range_max=30.0)
    obs = rf.Pipeline(CAMERA_720P, rf.LaserSector(range_sigma=1e-200)).process(detections=TWO_BOXES, scan=scan)
    assert not obs.valid.any()
    # the reference: the defaults on the same boxes are valid, with numpy's positive eigenvalues
    obs = rf.Pipeline(CAMERA_720P, rf.SizePrior()).process(detections=TWO_BOXES)
    assert obs.valid.all() and (np.linalg.eigvalsh(obs.cov) > 0).all()


class PlugIn:
    """A ranger of the user's that returns what it is given."""

    needs = ()

    def __init__(self, **measured):
        self.measured = measured

    def measure(self, camera, detections, depth=None, scan=None):
        n = len(detections.xyxy)
        return rf.Measurement(**{"depth": np.full(n, 5.0), "bearing": camera.box_bearing(detections.xyxy),
                                 **self.measured})  # fmt: skip


def test_a_plug_in_rangers_inf_depth_or_negative_covariance_is_not_a_valid_row():
    """Before: a plug-in ranger's inf depth or negative covariance passed as a valid row."""
    obs = rf.Pipeline(CAMERA_720P, PlugIn(depth=np.array([np.inf, 5.0]))).process(detections=TWO_BOXES)
    assert obs.valid.tolist() == [False, True]
    bad_cov = np.array([[[-1.0, 0.0], [0.0, 1.0]], [[1.0, 0.0], [0.0, 1.0]]])
    located = PlugIn(ground=np.array([[5.0, 0.0], [6.0, 1.0]]), ground_cov=bad_cov)
    obs = rf.Pipeline(CAMERA_720P, located).process(detections=TWO_BOXES)
    assert obs.valid.tolist() == [False, True]
    with pytest.raises(ValueError, match="depth_sigma must be >= 0"):
        rf.Pipeline(CAMERA_720P, PlugIn(depth_sigma=np.array([-1.0, 0.1]))).process(detections=TWO_BOXES)


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled frame", "Python frame"])
def test_a_pose_of_a_huge_covariance_makes_rows_invalid_not_inf(compiled):
    """Before: a pose covariance of 1e308 gave valid rows with inf covariances."""
    ranger = rf.SizePrior() if compiled else PlugIn(depth_sigma=np.full(2, 0.1), bearing_sigma=np.full(2, 0.01))
    pose = rf.Pose2D(x=1.0, y=0.0, yaw=0.0, cov=np.eye(3) * 1e308)
    obs = rf.Pipeline(CAMERA_720P, ranger).process(detections=TWO_BOXES, pose=pose)
    assert not obs.valid.any() and np.isnan(obs.cov).all()
    fine = rf.Pipeline(CAMERA_720P, ranger).process(detections=TWO_BOXES, pose=rf.Pose2D(x=1.0, y=0.0, yaw=0.0))
    assert fine.valid.all() and np.isfinite(fine.cov).all()


def test_boxes_scaled_by_1e300_track_nothing_rather_than_ten_ghosts():
    """Before: boxes scaled by 1e300 made 10 tracks of 2 people (an underflowed covariance the filter took)."""
    tracker = rf.Tracker()
    pipeline = rf.Pipeline(CAMERA_720P, rf.SizePrior(), tracker=tracker)
    for k in range(10):
        obs = pipeline.process(detections=(TWO_BOXES + k) * 1e300, t=0.1 * k)
    assert not obs.valid.any() and tracker.active() == []


def test_a_motion_noise_whose_square_overflows_is_refused():
    """Before: accel_sigma=3e221 with a tiny dt put NaN in P (sigma^2 overflowed)."""
    for name in ("accel_sigma", "manoeuvre_sigma", "initial_speed_sigma"):
        with pytest.raises(ValueError, match="1e6"):
            rf.Tracker(**{name: 3e221})


def test_a_calibration_covariance_with_a_negative_variance_is_refused():
    """Before: GroundPlane(calibration=-np.eye(7)) gave negative variances."""
    with pytest.raises(ValueError, match="positive semi-definite"):
        rf.GroundPlane(calibration=-np.eye(7))
    asymmetric = np.eye(7)
    asymmetric[0, 1] = 0.5
    with pytest.raises(ValueError, match="symmetric"):
        rf.GroundPlane(calibration=asymmetric)
    rf.GroundPlane(calibration=np.diag([1.0, 0, 0, 1e-4, 1e-6, 1e-6, 0]))  # semi-definite: fixed parameters


def test_printed_observations_show_their_rows():
    """Before: an Observations printed only its counts. The reference is numpy's own formatting of the columns."""
    tracker = rf.Tracker()
    boxes = np.vstack([TWO_BOXES, [[0.0, 0.0, -1.0, -1.0]]])
    obs = rf.Pipeline(CAMERA_720P, rf.SizePrior(), tracker=tracker).process(detections=boxes, t=0.0)
    lines = repr(obs).splitlines()
    assert lines[0] == "Observations(3 detections, 2 valid, t=0.0, base frame)"
    for i, line in enumerate(lines[2:]):
        fields = line.split()
        assert int(fields[0]) == i and fields[1] == ("yes" if obs.valid[i] else "no")
        assert fields[2] == f"{obs.range[i]:.2f}" and fields[4] == f"{obs.x[i]:.2f}" and fields[5] == f"{obs.y[i]:.2f}"
        assert fields[6] == f"{np.sqrt(obs.cov[i, 0, 0]):.3f}" and int(fields[-1]) == obs.track_id[i]
    many = rf.Pipeline(CAMERA_720P, rf.SizePrior()).process(detections=np.tile(TWO_BOXES, (8, 1)))
    assert repr(many).splitlines()[-1] == "   ... 6 more rows (obs.to_pandas() has them all)"
