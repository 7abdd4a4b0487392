"""Defects found by probing the released code from outside, one test each (numbered as found).

Every reference here comes from the contract (the docs' conventions), numpy, scipy,
ROS's rules or brute force, never from the code under test.
"""

import math
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest
from numpy.polynomial import Polynomial

import rangefuse as rf

# 2. select_degree with information criteria ------------------------------------------


@pytest.mark.parametrize("method", ["aic", "bic"])
def test_2_information_criteria_do_not_pick_the_interpolating_polynomial(method):
    t = np.linspace(0, 1, 8)
    picks = []
    for seed in range(100):
        y = 2 * t + np.random.default_rng(seed).normal(0, 0.05, t.size)
        picks.append(rf.select_degree(t, y, method=method))
    assert max(picks) <= t.size - 3  # at least two residual degrees of freedom
    assert np.mean(np.array(picks) == 1) >= 0.85, np.bincount(picks)


@pytest.mark.parametrize("method", ["aic", "bic"])
def test_2_information_criteria_still_find_a_true_quadratic(method):
    t = np.linspace(0, 1, 12)
    picks = [
        rf.select_degree(t, 2 * t - 3 * t**2 + np.random.default_rng(s).normal(0, 0.05, t.size), method=method)
        for s in range(100)
    ]
    assert np.mean(np.array(picks) == 2) >= 0.8, np.bincount(picks)


# 3. smooth_trajectory on short tracks ---------------------------------------------------


@pytest.mark.parametrize("n", [1, 2, 3, 4])
@pytest.mark.parametrize("method", ["cv", "aic", "bic"])
def test_3_short_tracks_smooth_with_the_documented_fallback(n, method):
    rng = np.random.default_rng(n)
    t = np.arange(n, dtype=float) * 0.1
    xy = np.column_stack([1 + 2 * t, 3 - t]) + rng.normal(0, 0.01, (n, 2))
    tr = rf.smooth_trajectory(t, xy, method=method)
    assert tr.xy.shape == (n, 2) and np.isfinite(tr.xy).all()
    if n == 1:
        assert tr.degree == (0, 0)
        np.testing.assert_allclose(tr.xy, xy)
    for axis, degree in enumerate(tr.degree):
        assert degree <= max(0, n - 1)
        expected = Polynomial.fit(t, xy[:, axis], degree)(t) if n > 1 else xy[:, axis]
        np.testing.assert_allclose(tr.xy[:, axis], expected, rtol=1e-9, atol=1e-12)
    if n == 2:
        assert tr.degree == (1, 1)  # a line through both points


def test_3_short_track_with_gaps_and_one_time():
    """Two samples at the same time (and a missed detection) leave a constant, not an error."""
    tr = rf.smooth_trajectory([0.0, 0.0, np.nan], [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    assert tr.degree == (0, 0)
    np.testing.assert_allclose(tr.xy[:2], [[2.0, 3.0], [2.0, 3.0]])


# 4. delta_ratio counts impossible estimates as misses (see test_metrics) -----------------


def test_4_delta_ratio_probe_case():
    assert rf.metrics.delta_ratio([1, 1], [1, -5]) == 0.5
    assert rf.metrics.delta_ratio([1, 1, 1], [1, 0, np.inf], return_count=True) == (pytest.approx(1 / 3), 3)


# 5. Detections refuses arrays that are not boxes ---------------------------------------


@pytest.mark.parametrize("columns", [5, 6])
def test_5_detections_refuses_detector_arrays_and_points_at_coerce(columns):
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


# 6, 8, 9. LaserSector: the +-pi seam, clockwise scans, one inverted box ---------------

CAMERA = rf.PinholeCamera.from_fov(640, 480, hfov_deg=60)


def rear_scene(clockwise):
    """A 360-beam scan with one return 4 m away at -3.10 rad, just past the seam from +pi."""
    step = math.radians(1.0)
    start, increment = (math.pi - step / 2, -step) if clockwise else (-math.pi + step / 2, step)
    angles = start + np.arange(360) * increment
    ranges = np.full(360, np.inf)
    beam = int(np.argmin(np.abs(angles - (-3.10))))
    ranges[beam] = 4.0
    return rf.LaserScan(ranges, start, increment, range_max=30.0), angles[beam]


@pytest.mark.parametrize("clockwise", [False, True])
def test_6_8_rear_camera_sees_a_return_past_the_seam(clockwise):
    scan, angle = rear_scene(clockwise)
    # A camera looking backwards (yaw pi). The return at scan angle a sits at camera
    # bearing pi - a (positive right), wrapped: for a = -3.10, bearing -0.0416 rad.
    bearing = math.remainder(math.pi - angle, 2 * math.pi)
    u = CAMERA.cx + CAMERA.fx * math.tan(bearing)
    boxes = rf.Detections([[u - 30, 100, u + 30, 300]])
    depth, _ = rf.LaserSector(mount_yaw=math.pi).measure(CAMERA, boxes, scan=scan)
    # The forward (z) depth of a 4 m return at that bearing: 4 cos(bearing).
    assert depth[0] == pytest.approx(4.0 * math.cos(bearing), rel=1e-9)


def test_9_one_inverted_box_is_nan_and_the_others_are_ranged():
    scan = rf.LaserScan(np.full(181, 5.0), -math.pi / 2, math.radians(1.0))
    boxes = rf.Detections([[300, 100, 340, 300], [340, 100, 300, 300], [np.nan, 0, 10, 10], [100, 50, 200, 400]])
    depth, bearing = rf.LaserSector().measure(CAMERA, boxes, scan=scan)
    assert np.isnan(depth[1]) and np.isnan(depth[2])
    assert np.isfinite(depth[[0, 3]]).all()
    obs = rf.Pipeline(CAMERA, rf.LaserSector()).process(detections=boxes, scan=scan)
    assert obs.valid.tolist() == [True, False, False, True]


# 7. range_max is "no return" (see test_scan, test_pipeline) ---------------------------


def test_7_range_max_is_no_return_as_in_ros():
    scan = rf.LaserScan([1.0, 30.0, 0.1, 0.05], 0.0, 0.1, range_min=0.1, range_max=30.0)
    assert scan.to_cartesian()[1].tolist() == [True, False, True, False]
    r, _ = scan.nearest_in_sector(0.05, 0.15)  # beam 1 holds range_max only
    assert np.isnan(r)


# 11. Never inf -------------------------------------------------------------------------


def test_11_overflowing_results_are_nan_not_inf():
    assert math.isnan(rf.depth_from_disparity(5e-324, 700, 0.1))
    assert math.isnan(rf.distance_from_size(900, 1.7, 5e-324))
    assert math.isnan(rf.focal_from_reference(1e300, 1e-300, 1e10))
    camera = rf.PinholeCamera(500, 500, 320, 240, 640, 480)
    assert np.isnan(camera.project(np.array([[1.0, 1.0, 1e-320]]))).all()
    np.testing.assert_allclose(camera.project(np.array([[1.0, 1.0, 2.0]])), [[570.0, 490.0]])
    big = np.full((4, 4), 1e300)
    value, count = rf.box_depth(big, [0, 0, 4, 4], "mode", bin_width=1e-10, return_counts=True)
    assert math.isnan(value) and count == 16  # no bin index exists for 1e300 / 1e-10
    assert math.isnan(rf.box_depth(big, [0, 0, 4, 4], "mean", scale=1e10))
    ipp = rf.InversePixelProjection()
    assert math.isnan(ipp.diagonal([0, 0, 10, 5e-321]))


# 12. Smaller ---------------------------------------------------------------------------


def test_12_camera_info_as_a_dict_and_a_clear_error():
    k = [500.0, 0, 319.5, 0, 510.0, 239.5, 0, 0, 1]
    camera = rf.PinholeCamera.from_camera_info({"k": k, "width": 640, "height": 480})
    assert (camera.fx, camera.cx, camera.cy, camera.width) == (500.0, 320.0, 240.0, 640)
    with pytest.raises(ValueError, match="none of the fields"):
        rf.PinholeCamera.from_camera_info({"width": 640, "height": 480})
    with pytest.raises(ValueError, match="none of the fields"):
        rf.PinholeCamera.from_camera_info(SimpleNamespace(width=640))


def test_12_nan_class_ids_are_unknown_not_int64_min():
    det = rf.Detections([[0, 0, 1, 1], [0, 0, 2, 2]], class_ids=[np.nan, 3.0])
    assert det.class_ids.tolist() == [-1, 3]
    with pytest.raises(ValueError, match="whole numbers"):
        rf.Detections([[0, 0, 1, 1]], class_ids=[2.5])


def test_12_coerce_takes_one_box_as_detections_does():
    np.testing.assert_array_equal(rf.Detections.coerce([1, 2, 3, 4]).xyxy, rf.Detections([1, 2, 3, 4]).xyxy)
    det = rf.Detections.coerce([1, 2, 3, 4, 0.5, 7])
    assert det.scores.tolist() == [0.5] and det.class_ids.tolist() == [7]


def test_12_depth_map_without_camera_size_is_an_error_not_a_silent_skip():
    camera = rf.PinholeCamera(500, 500, 320, 240)  # no width, height
    det = rf.Detections([[10, 10, 50, 50]])
    depth = np.full((240, 320), 2.0, np.float32)
    with pytest.raises(ValueError, match="no image size"):
        rf.DepthMap().measure(camera, det, depth=depth)
    z, _ = rf.DepthMap(boxes_size=(640, 480)).measure(camera, det, depth=depth)  # said explicitly: fine
    assert z.tolist() == [2.0]


def test_12_masked_arrays_honour_their_masks():
    d = np.ma.masked_array(np.arange(1.0, 17.0).reshape(4, 4), mask=False)
    d.mask[0, :] = True  # the first row is "no data"
    assert rf.box_depth(d, [0, 0, 4, 4], "mean") == pytest.approx(np.mean(np.arange(5.0, 17.0)))
    assert rf.box_depth(d, [0, 0, 4, 4], "min") == 5.0
    d8 = np.ma.masked_array(np.arange(1, 17, dtype=np.uint8).reshape(4, 4), mask=np.eye(4, dtype=bool))
    assert rf.box_depth(d8, [0, 0, 4, 4], "median") == np.ma.median(d8)
    truth = np.ma.masked_array([1.0, 2.0, 3.0], mask=[False, True, False])
    assert rf.metrics.mae(truth, [1.5, 100.0, 3.5], return_count=True) == (0.5, 2)
    scan = rf.LaserScan(np.ma.masked_array([1.0, 2.0], mask=[True, False]), 0.0, 0.1)
    assert scan.to_cartesian()[1].tolist() == [False, True]
    depth, _ = rf.DepthMap("min").measure(
        CAMERA,
        rf.Detections([[0, 0, 640, 480]]),
        depth=np.ma.masked_less(np.linspace(1, 2, 640 * 480).reshape(480, 640), 1.5),
    )
    assert depth[0] >= 1.5


# Paper cuts found by a new user ---------------------------------------------------------


def test_paper_cuts_empty_lists_pickles_reprs_and_early_errors():
    import pickle

    assert rf.box_depth(np.ones((4, 4), np.float32), []).shape == (0,)  # as an empty (0, 4) array
    tr = rf.smooth_trajectory([0.0, 1.0, 2.0], [[0, 0], [1, 1], [2, 2.1]])
    clone = pickle.loads(pickle.dumps(tr))
    np.testing.assert_array_equal(clone.xy, tr.xy)
    assert clone.degree == tr.degree and clone.mode == tr.mode
    assert repr(tr).startswith("Trajectory(3 samples") and "object at 0x" not in repr(rf.Tracker())
    with pytest.raises(ValueError, match="DepthMap\\('medain'"):
        rf.DepthMap("medain")
    with pytest.raises(ValueError, match="q"):
        rf.DepthMap("percentile")  # q missing: said at construction, not at the first frame
    assert repr(rf.DepthMap("percentile", q=10)) == "DepthMap(stat='percentile', scale=1.0, relative_sigma=0.05, q=10)"
    assert "**{}" not in repr(rf.DepthMap())
    # The core's messages are neutral; the binding says "None" where Python users pass None.
    with pytest.raises(ValueError, match="or None to derive it"):
        rf.FovCamera(640, 480, 60, vfov_deg=200)


def test_6_huge_sector_angles_return_at_once():
    """Angles far beyond a turn (1e20 rad) must not hang: a bounded number of sector copies (a hang detector)."""
    code = (
        "import math, numpy as np, rangefuse as rf\n"
        "scan = rf.LaserScan(np.full(360, 5.0), -math.pi, math.radians(1.0))\n"
        "for lo in (1e20, -1e20, 1e300):\n"
        "    scan.nearest_in_sector(lo, lo + 0.2)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
    scan = rf.LaserScan(np.full(360, 5.0), -math.pi, math.radians(1.0))
    assert scan.nearest_in_sector(7.0 * 2 * math.pi + 0.1, 7.0 * 2 * math.pi + 0.3)[0] == 5.0  # 7 turns on
