"""Ranging and polar helpers against numpy formulas and hypothesis properties."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rangefuse as rf

RNG = np.random.default_rng(11)
finite = st.floats(-1e6, 1e6, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(
    x1=st.floats(-2000, 4000),
    width=st.floats(0, 2000),
    y1=st.floats(-2000, 4000),
    height=st.floats(0.01, 3000),
)
def test_ipp_diagonal_is_hypot_of_forward_and_lateral(x1, width, y1, height):
    ipp = rf.InversePixelProjection()
    box = [x1, y1, x1 + width, y1 + height]
    forward, lateral = ipp.locate(box)
    assert np.hypot(forward, lateral) == pytest.approx(ipp.diagonal(box), rel=1e-12)
    assert np.arctan2(lateral, forward) == pytest.approx(ipp.bearing(box), rel=1e-12, abs=1e-15)


def test_ipp_against_numpy_formulas():
    k1, k2, k3 = 640.0, 3000.0, 900.0
    ipp = rf.InversePixelProjection(k1, k2, k3)
    x1 = RNG.uniform(0, 1200, 50)
    y1 = RNG.uniform(0, 600, 50)
    boxes = np.column_stack([x1, y1, x1 + RNG.uniform(1, 80, 50), y1 + RNG.uniform(1, 300, 50)])
    x = (boxes[:, 0] + boxes[:, 2]) / 2 - k1
    diagonal = k2 / (boxes[:, 3] - boxes[:, 1])
    forward = np.sqrt(diagonal**2 / (1 + (x / k3) ** 2))
    np.testing.assert_allclose(ipp.diagonal(boxes), diagonal, rtol=1e-14)
    np.testing.assert_allclose(ipp.forward(boxes), forward, rtol=1e-13)
    np.testing.assert_allclose(ipp.lateral(boxes), forward * x / k3, rtol=1e-13)


def test_triangle_similarity_broadcasts_and_rejects_non_positive_values():
    pixels = RNG.uniform(10, 500, 40)
    out = rf.distance_from_size(900.0, 1.7, pixels)
    np.testing.assert_allclose(out, 900.0 * 1.7 / pixels, rtol=1e-15)
    heights = np.array([[1.7], [0.5]])
    assert rf.distance_from_size(900.0, heights, pixels).shape == (2, 40)
    bad = rf.distance_from_size(900.0, 1.7, [0.0, -5.0, np.nan, np.inf])
    assert np.isnan(bad).all()
    assert np.isnan(rf.focal_from_reference(0.0, 1.0, 1.0))


@settings(max_examples=300, deadline=None)
@given(r=st.floats(1e-6, 1e6), angle=st.floats(-np.pi * 0.999, np.pi))
def test_polar_round_trip(r, angle):
    x, y = rf.polar_to_cartesian(r, angle)
    r2, a2 = rf.cartesian_to_polar(x, y)
    assert r2 == pytest.approx(r, rel=1e-12)
    assert a2 == pytest.approx(angle, rel=1e-9, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(x=finite, y=finite)
def test_cartesian_round_trip(x, y):
    r, a = rf.cartesian_to_polar(x, y)
    x2, y2 = rf.polar_to_cartesian(r, a)
    scale = max(1.0, abs(x), abs(y))
    assert x2 == pytest.approx(x, abs=1e-12 * scale)
    assert y2 == pytest.approx(y, abs=1e-12 * scale)


def test_polar_against_numpy_and_broadcasting():
    r = RNG.uniform(0, 30, (5, 1))
    a = RNG.uniform(-np.pi, np.pi, (1, 7))
    x, y = rf.polar_to_cartesian(r, a)
    assert x.shape == (5, 7)
    np.testing.assert_allclose(x, r * np.cos(a), rtol=1e-15)
    np.testing.assert_allclose(y, r * np.sin(a), rtol=1e-15)
    rr, aa = rf.cartesian_to_polar(x, y)
    np.testing.assert_allclose(rr, np.hypot(x, y), rtol=1e-15)
    np.testing.assert_allclose(aa, np.arctan2(y, x), rtol=1e-15)


def test_bev_from_camera_is_rep103():
    """docs/conventions.md: x = r cos b (forward), y = -r sin b (left); a bearing to the right means y < 0."""
    r = RNG.uniform(0, 30, 50)
    b = RNG.uniform(-1, 1, 50)
    x, y = rf.bev_from_camera(r, b)
    np.testing.assert_allclose(x, r * np.cos(b), rtol=1e-15)
    np.testing.assert_allclose(y, -r * np.sin(b), rtol=1e-15)
    x, y = rf.bev_from_camera(10.0, 0.3)
    assert y < 0 < x


def test_camera_to_ground_chain_recovers_truth():
    """A point seen by a pinhole camera lands at its true REP-103 position."""
    camera = rf.PinholeCamera.from_fov(1280, 720, 70)
    ground = np.column_stack([RNG.uniform(2, 30, 30), RNG.uniform(-5, 5, 30)])
    points = np.column_stack([-ground[:, 1], np.zeros(30), ground[:, 0]])  # camera frame: x right, z forward
    u = camera.project(points)[:, 0]
    bearing = camera.bearing(u)
    x, y = rf.bev_from_camera(np.hypot(ground[:, 0], ground[:, 1]), bearing)
    np.testing.assert_allclose(np.column_stack([x, y]), ground, rtol=1e-12)


def test_depth_helpers_keep_shape_and_dtype_rules():
    disparity = RNG.uniform(-5, 100, (4, 6)).astype(np.float32)
    out = rf.depth_from_disparity(disparity, 720.0, 0.1)
    assert out.shape == (4, 6) and out.dtype == np.float64
    d = disparity.astype(np.float64)
    np.testing.assert_allclose(out[d > 0], 72.0 / d[d > 0], rtol=1e-15)
    assert np.isnan(out[d <= 0]).all()
    s = RNG.uniform(0, 1, 100)
    np.testing.assert_allclose(rf.disp_to_depth(s, 0.5, 80), 1 / (1 / 80 + (2 - 1 / 80) * s), rtol=1e-14)
    assert np.isnan(rf.disp_to_depth([-0.1, 1.1, np.nan])).all()


# Found by probing from outside (formerly test_regressions.py, item 11)


def test_overflowing_ranges_are_nan_not_inf():
    assert np.isnan(rf.depth_from_disparity(5e-324, 700, 0.1))
    assert np.isnan(rf.distance_from_size(900, 1.7, 5e-324))
    assert np.isnan(rf.focal_from_reference(1e300, 1e-300, 1e10))
    assert np.isnan(rf.InversePixelProjection().diagonal([0, 0, 10, 5e-321]))


# Bad input: a ValueError or TypeError naming the argument, or NaN (formerly test_bad_input.py)

NAN, INF = float("nan"), float("inf")


def test_bad_ipp_constants():
    with pytest.raises(ValueError, match="k2"):
        rf.InversePixelProjection(800, 0, 1300)
    with pytest.raises(ValueError, match="k3"):
        rf.InversePixelProjection(800, 7500, -1)
    with pytest.raises(ValueError, match="k1"):
        rf.InversePixelProjection(NAN, 7500, 1300)


def test_bad_depth_ranges():
    with pytest.raises(ValueError, match="baseline"):
        rf.depth_from_disparity(1.0, 700.0, 0.0)
    with pytest.raises(ValueError, match="min_depth"):
        rf.disp_to_depth(0.5, min_depth=0.0)
    with pytest.raises(ValueError, match="min_depth must be smaller"):
        rf.disp_to_depth(0.5, min_depth=10.0, max_depth=1.0)
