"""LaserScan against ROS laser_geometry's projection formulas."""

import math
import pickle
import subprocess
import sys

import numpy as np
import pytest
from conftest import NOT_NUMBERS, RAGGED

import rangefuse as rf

RNG = np.random.default_rng(3)


def laser_geometry_project(ranges, angle_min, angle_increment, range_min, range_max):
    """laser_geometry.LaserProjection.projectLaser: x = r cos(theta), y = r sin(theta).

    ROS keeps a beam when range_min <= r < range_max (laser_geometry's C++ and
    Python both test ``r < range_max``; REP-117 reads range_max as "no return").
    """
    angles = angle_min + np.arange(len(ranges)) * angle_increment
    valid = np.isfinite(ranges) & (ranges >= range_min) & (ranges < range_max)
    points = np.column_stack([ranges * np.cos(angles), ranges * np.sin(angles)])
    return points, valid


@pytest.mark.parametrize("trial", range(6))
def test_to_cartesian_matches_laser_geometry(trial):
    n = int(RNG.integers(8, 2000))
    ranges = RNG.uniform(-1, 40, n)
    ranges[RNG.random(n) < 0.05] = np.nan
    ranges[RNG.random(n) < 0.05] = np.inf
    # Both limits exactly, and the doubles either side of them.
    ranges[:6] = [0.1, 30.0, np.nextafter(0.1, 0), np.nextafter(30.0, 0), np.nextafter(30.0, 99), 29.0]
    angle_min, inc = RNG.uniform(-np.pi, 0), RNG.uniform(1e-4, 2 * np.pi / n)
    if trial % 2:
        angle_min, inc = -angle_min, -inc  # a clockwise scan, as some drivers publish
    scan = rf.LaserScan(ranges, angle_min, inc, range_min=0.1, range_max=30.0)
    points, valid = scan.to_cartesian()
    ref_points, ref_valid = laser_geometry_project(ranges, angle_min, inc, 0.1, 30.0)
    np.testing.assert_array_equal(valid[:6], [True, False, False, True, False, True])
    np.testing.assert_array_equal(valid, ref_valid)
    np.testing.assert_allclose(points[valid], ref_points[ref_valid], rtol=1e-12, atol=1e-12)
    assert np.isnan(points[~valid]).all()
    np.testing.assert_allclose(scan.angles(), angle_min + np.arange(n) * inc, rtol=1e-14, atol=1e-15)


def test_beam_index_nearest_beam():
    scan = rf.LaserScan(np.ones(100), -0.5, 0.01)
    angles = RNG.uniform(-0.6, 0.6, 500)
    expected = np.floor((angles + 0.5) / 0.01 + 0.5).astype(int)
    expected[(expected < 0) | (expected >= 100)] = -1
    np.testing.assert_array_equal(scan.beam_index(angles), expected)
    assert scan.beam_index(np.nan) == -1
    assert isinstance(scan.beam_index(0.0), int)


@pytest.mark.parametrize("clockwise", [False, True])
def test_nearest_in_sector_against_brute_force(clockwise):
    """Sectors swept counter-clockwise from angle_lo to angle_hi, modulo 2 pi, across the +-pi seam (conventions)."""
    ranges = RNG.uniform(0.5, 20, 360)
    ranges[RNG.random(360) < 0.1] = np.nan
    ranges[::37] = 15.0  # range_max itself is "no return"
    start, step = (np.pi, -np.radians(1.0)) if clockwise else (-np.pi, np.radians(1.0))
    scan = rf.LaserScan(ranges, start, step, range_min=1.0, range_max=15.0)
    lo = RNG.uniform(-3.5, 3.5, 200)
    hi = np.remainder(lo + RNG.uniform(0, 0.5, 200) + np.pi, 2 * np.pi) - np.pi  # wrapped into [-pi, pi)
    r, a = scan.nearest_in_sector(lo, hi)
    angles = scan.angles()
    valid = np.isfinite(ranges) & (ranges >= 1.0) & (ranges < 15.0)
    for i in range(200):
        width = hi[i] - lo[i] if hi[i] >= lo[i] else np.remainder(hi[i] - lo[i], 2 * np.pi)
        offset = np.remainder(angles - lo[i], 2 * np.pi)
        inside = valid & ((offset <= width) | np.isclose(offset, 2 * np.pi, rtol=0, atol=1e-12))
        if not inside.any():
            assert np.isnan(r[i]) and np.isnan(a[i])
            continue
        j = np.flatnonzero(inside)[np.argmin(ranges[inside])]
        assert r[i] == ranges[j]
        assert a[i] == angles[j]


def test_scan_copies_and_pickles():
    ranges = np.linspace(1, 2, 10)
    scan = rf.LaserScan(ranges, 0.0, 0.1)
    ranges[:] = 99
    assert scan.ranges[0] == 1.0
    assert not scan.ranges.flags.writeable
    clone = pickle.loads(pickle.dumps(scan))
    np.testing.assert_array_equal(clone.ranges, scan.ranges)
    assert clone.angle_increment == scan.angle_increment
    assert scan.range_max == np.inf


def test_empty_scan():
    scan = rf.LaserScan([], 0.0, 0.1)
    points, valid = scan.to_cartesian()
    assert points.shape == (0, 2) and valid.shape == (0,)
    r, a = scan.nearest_in_sector(-1.0, 1.0)
    assert np.isnan(r) and np.isnan(a)


# LaserSector and LaserScan, found by probing from outside (formerly test_regressions.py, items 6 to 9 and 12)

CAMERA_640 = rf.PinholeCamera.from_fov(640, 480, hfov_deg=60)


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
def test_rear_camera_sees_a_return_past_the_seam(clockwise):
    scan, angle = rear_scene(clockwise)
    # A camera looking backwards (yaw pi). The return at scan angle a sits at camera
    # bearing pi - a (positive right), wrapped: for a = -3.10, bearing -0.0416 rad.
    bearing = math.remainder(math.pi - angle, 2 * math.pi)
    u = CAMERA_640.cx + CAMERA_640.fx * math.tan(bearing)
    boxes = rf.Detections([[u - 30, 100, u + 30, 300]])
    depth, _ = rf.LaserSector(mount_yaw=math.pi).measure(CAMERA_640, boxes, scan=scan)
    # The forward (z) depth of a 4 m return at that bearing: 4 cos(bearing).
    assert depth[0] == pytest.approx(4.0 * math.cos(bearing), rel=1e-9)


def test_one_inverted_box_is_nan_and_the_others_are_ranged():
    scan = rf.LaserScan(np.full(181, 5.0), -math.pi / 2, math.radians(1.0))
    boxes = rf.Detections([[300, 100, 340, 300], [340, 100, 300, 300], [np.nan, 0, 10, 10], [100, 50, 200, 400]])
    depth, bearing = rf.LaserSector().measure(CAMERA_640, boxes, scan=scan)
    assert np.isnan(depth[1]) and np.isnan(depth[2])
    assert np.isfinite(depth[[0, 3]]).all()
    obs = rf.Pipeline(CAMERA_640, rf.LaserSector()).process(detections=boxes, scan=scan)
    assert obs.valid.tolist() == [True, False, False, True]


def test_range_max_is_no_return_as_in_ros():
    scan = rf.LaserScan([1.0, 30.0, 0.1, 0.05], 0.0, 0.1, range_min=0.1, range_max=30.0)
    assert scan.to_cartesian()[1].tolist() == [True, False, True, False]
    r, _ = scan.nearest_in_sector(0.05, 0.15)  # beam 1 holds range_max only
    assert np.isnan(r)


def test_huge_sector_angles_return_at_once():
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


def test_a_masked_scan_has_no_return_where_masked():
    scan = rf.LaserScan(np.ma.masked_array([1.0, 2.0], mask=[True, False]), 0.0, 0.1)
    assert scan.to_cartesian()[1].tolist() == [False, True]


# Bad input: a ValueError or TypeError naming the argument, or NaN (formerly test_bad_input.py)

NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize("increment", [0.0, NAN, INF, -INF])
def test_bad_scan_increment(increment):
    with pytest.raises(ValueError, match="angle_increment"):
        rf.LaserScan([1.0, 2.0], 0.0, increment)


def test_bad_scan_limits_and_shapes():
    with pytest.raises(ValueError, match="range_min must be smaller"):
        rf.LaserScan([1.0], 0.0, 0.1, range_min=5.0, range_max=1.0)
    with pytest.raises(ValueError, match="range_min"):
        rf.LaserScan([1.0], 0.0, 0.1, range_min=-1.0)
    with pytest.raises(ValueError, match="range_max"):
        rf.LaserScan([1.0], 0.0, 0.1, range_max=NAN)
    with pytest.raises(ValueError, match="ranges must be one-dimensional"):
        rf.LaserScan(np.ones((2, 3)), 0.0, 0.1)
    with pytest.raises(ValueError, match="1080"):
        rf.LaserScan.hokuyo_utm30lx(np.ones(1000))
    scan = rf.LaserScan([1.0, 2.0, 3.0], 0.0, 0.1)
    with pytest.raises(TypeError, match="angle_lo"):
        scan.nearest_in_sector("a", 0.1)


def test_nan_inf_negative_scan_ranges_are_invalid_beams():
    scan = rf.LaserScan([NAN, INF, -INF, -1.0, 2.0], 0.0, 0.1)
    points, valid = scan.to_cartesian()
    np.testing.assert_array_equal(valid, [False, False, False, False, True])
    assert np.isfinite(points[4]).all() and np.isnan(points[:4]).all()


# The papers' worked examples (docs/methods.md; formerly test_papers.py): expected values are the papers'
# printed digits, or docs/methods.md's resolution of a misprint, never values computed by rangefuse.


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


@pytest.mark.parametrize("bad", NOT_NUMBERS)
def test_scans_refuse_non_numbers_naming_the_argument(bad):
    with pytest.raises(TypeError, match="ranges"):
        rf.LaserScan(bad, 0.0, 0.1)
    with pytest.raises(ValueError, match="ranges must be a rectangular array"):
        rf.LaserScan(RAGGED, 0.0, 0.1)
