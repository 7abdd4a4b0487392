"""rf.presets hold the papers' published constants (each check cites its paper and equation)."""

import math

import numpy as np
import pytest

import rangefuse as rf


def test_fpv_to_bev_projection_constants():
    """Translating Pedestrian Indoor Images Into Maps, eqs. 1-4: K1 = 800, K2 = 7500, K3 = 1300 (feet)."""
    p = rf.presets.fpv_to_bev_projection()
    assert (p.k1, p.k2, p.k3) == (800.0, 7500.0, 1300.0)
    assert p.diagonal([1100, 300, 1300, 982]) == pytest.approx(10.99707, abs=5e-6)


def test_grayscale_quadratic_eq_5():
    """Translating Pedestrian Indoor Images Into Maps, eq. 5 read as x^2: 63.013 at 100, 125.673 at 50."""
    q = rf.presets.grayscale_to_distance()
    assert q(100.0) == pytest.approx(63.013, abs=5e-4)
    assert q(50.0) == pytest.approx(125.673, abs=5e-4)
    vertex = -q.coef[1] / (2 * q.coef[2])
    assert vertex == pytest.approx(208, abs=0.5)
    assert q.derivative()(100.0) < 0  # falls over the useful range


def test_median_rgb_model_eq_3_11():
    """Monodepth thesis eq. 3.11: medians (100, 100, 100) give 30.339."""
    assert rf.presets.median_rgb_to_distance()([100, 100, 100]) == pytest.approx(30.339, abs=1e-9)


def test_monodepth2_range_eq_3_7():
    lo, hi = rf.presets.monodepth2_depth_range()
    assert rf.disp_to_depth(0.5, lo, hi) == pytest.approx(0.1998, abs=5e-5)


def test_hokuyo_layout_eq_9():
    scan = rf.presets.hokuyo_utm30lx(np.ones(1080))
    assert math.degrees(scan.angle_min) == pytest.approx(-134.75)
    assert math.degrees(scan.angle_increment) == pytest.approx(0.25)
