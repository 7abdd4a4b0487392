"""Every worked example of docs/methods.md for cameras, boxes, ranging, polar and scans.

Each test names the paper and equation it reproduces. Expected values are the
papers' printed digits (or docs/methods.md's resolution of a misprint), never values
computed by rangefuse.
"""

import math

import numpy as np
import pytest

import rangefuse as rf

FPV_TO_BEV = "Translating Pedestrian Indoor Images Into Maps"
TRAJECTORIES = "Detection of Objects and Trajectories in Real-time using Deep Learning by a Controlled Robot"
MONODEPTH = "Monodepth-based Object Detection and Depth Sensing for Autonomous Vehicle Vision Systems"


def test_fpv_to_bev_angle_equation_worked_checks():
    """FPV to BEV, "Angle" equation: W/2 -> 0, W -> +FOV/2, 3W/4 -> +FOV/4."""
    width, fov_deg = 1920, 69.0
    camera = rf.FovCamera(width, 1080, fov_deg)
    half = math.radians(fov_deg) / 2
    assert camera.bearing(width / 2) == 0.0
    assert camera.bearing(width) == pytest.approx(half, rel=1e-12)
    assert camera.bearing(3 * width / 4) == pytest.approx(half / 2, rel=1e-12)


def test_fpv_to_bev_inverse_pixel_projection_eqs_1_to_4():
    """FPV to BEV eqs. 1-4, K1-K3 = 800, 7500, 1300: the box (1100, 300, 1300, 982)."""
    ipp = rf.InversePixelProjection(800, 7500, 1300)
    box = [1100, 300, 1300, 982]
    assert ipp.diagonal(box) == pytest.approx(10.99707, abs=5e-6)  # eq. 2
    assert ipp.forward(box) == pytest.approx(10.51077, abs=5e-6)  # eq. 3
    assert ipp.lateral(box) == pytest.approx(3.23408, abs=5e-6)  # eq. 4, read as forward * x / K3
    forward, lateral = ipp.locate(box)
    assert math.hypot(forward, lateral) == pytest.approx(ipp.diagonal(box), rel=1e-12)
    assert ipp.bearing(box) == pytest.approx(math.atan(400 / 1300), rel=1e-12)


def test_fpv_to_bev_default_constants_are_the_papers():
    ipp = rf.InversePixelProjection()
    assert (ipp.k1, ipp.k2, ipp.k3) == (800.0, 7500.0, 1300.0)


def test_fpv_to_bev_inverted_box_has_no_distance():
    """FPV to BEV: a box with y2 <= y1 gives NaN, never inf."""
    ipp = rf.InversePixelProjection()
    out = ipp.diagonal([[0, 500, 10, 500], [0, 500, 10, 400]])
    assert np.isnan(out).all()


def test_trajectories_triangle_similarity_eqs_2_and_3():
    """Trajectories eq. 2: f = 380 cm * 346 px / 34 cm = 3867.0588 px; eq. 3: 302.2529 cm."""
    f = rf.focal_from_reference(380.0, 34.0, 346.0)
    assert f == pytest.approx(3867.0588, abs=1e-4)
    d = rf.distance_from_size(f, 34.0, 435.0)
    assert d == pytest.approx(302.2529, abs=1e-4)
    assert round(d / 100, 2) == 3.02  # the paper's 3.02 m


def test_trajectories_lidar_eqs_7_8_with_the_papers_pi():
    """Trajectories eqs. 7-8: r = 2000 mm * 0.05 at 90 deg, with pi ~ 3.14 -> x = 0.079, y = -99.99."""
    r = 2000 * 0.05
    x, y = rf.polar_to_cartesian(r, 90 * 3.14 / 180)
    assert x == pytest.approx(0.0796, abs=5e-5)
    assert math.floor(x * 1000) / 1000 == 0.079  # the paper truncates
    assert -y == pytest.approx(-99.99997, abs=5e-6)  # the paper plots -sin


def test_trajectories_lidar_eqs_7_8_with_exact_pi():
    x, y = rf.polar_to_cartesian(100.0, math.pi / 2)
    assert abs(x) < 1e-13
    assert y == pytest.approx(100.0, rel=1e-15)


def test_trajectories_scan_table_eq_9():
    """Trajectories eq. 9: alpha(value) = (-270/2 + value/1080 * 270) * pi / 180, value = 1..1080."""
    scan = rf.LaserScan.hokuyo_utm30lx(np.ones(1080))
    value = np.arange(1, 1081)
    table = (-270 / 2 + value / 1080 * 270) * np.pi / 180
    np.testing.assert_allclose(scan.angles(), table, rtol=1e-12, atol=1e-15)
    assert math.degrees(scan.angles()[0]) == pytest.approx(-134.75, abs=1e-12)
    assert scan.angles()[539] == 0.0
    assert math.degrees(scan.angle_max) == pytest.approx(135.0, abs=1e-12)
    assert len(scan) == 1080


def test_trajectories_nearest_object_in_a_sector():
    """Trajectories: the nearest object at an angle is the minimum valid range of that sector."""
    ranges = np.full(1080, 8.0)
    ranges[535:545] = [3.1, 2.9, np.nan, 3.0, 2.95, np.inf, 3.3, -1.0, 2.7, 4.0]
    scan = rf.LaserScan.hokuyo_utm30lx(ranges)
    r, a = scan.nearest_in_sector(math.radians(-1.0), math.radians(1.0))
    # Beams 535..543 span -1.0 .. +1.0 deg; the smallest valid range there is 2.7 at beam 543.
    assert r == 2.7
    assert a == pytest.approx(math.radians(-134.75 + 0.25 * 543), rel=1e-12)


def test_ugv_thesis_stereo_depth():
    """UGV thesis 2.4: d = f b / z; z <= 0 has no depth."""
    out = rf.depth_from_disparity(np.array([64.0, 0.0, -2.0, 8.0]), 700.0, 0.12)
    np.testing.assert_allclose(out[[0, 3]], [700 * 0.12 / 64, 700 * 0.12 / 8], rtol=1e-15)
    assert np.isnan(out[1]) and np.isnan(out[2])


def test_monodepth_disp_to_depth_eq_3_7():
    """Monodepth thesis eq. 3.7 (Monodepth2's disp_to_depth): 0 -> 100, 1 -> 0.1, 0.5 -> 0.1998."""
    out = rf.disp_to_depth(np.array([0.0, 1.0, 0.5]))
    assert out[0] == pytest.approx(100.0, rel=1e-12)
    assert out[1] == pytest.approx(0.1, rel=1e-12)
    assert out[2] == pytest.approx(0.1998, abs=5e-5)
    # Monodepth2's own code: scaled_disp = min_disp + (max_disp - min_disp) * disp.
    min_disp, max_disp = 1 / 100, 1 / 0.1
    assert out[2] == pytest.approx(1 / (min_disp + (max_disp - min_disp) * 0.5), rel=1e-15)


def test_ugv_thesis_box_rescaled_to_quarter_resolution_depth():
    """UGV thesis 3.3.4: the depth net predicts at 1/4 resolution; boxes move with it."""
    out = rf.scale_boxes([[100, 40, 500, 480]], (1280, 720), (320, 180))
    np.testing.assert_array_equal(out, [[25, 10, 125, 120]])
