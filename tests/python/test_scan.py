"""LaserScan against ROS laser_geometry's projection formulas."""

import pickle

import numpy as np
import pytest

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
