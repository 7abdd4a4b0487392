"""Ranging and polar helpers against numpy formulas and hypothesis properties."""

import math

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


# The papers' worked examples (docs/methods.md; formerly test_papers.py): expected values are the papers'
# printed digits, or docs/methods.md's resolution of a misprint, never values computed by rangefuse.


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


def test_polar_refuses_unbroadcastable_shapes_naming_both():
    with pytest.raises(ValueError, match="r with shape .* and angle with shape .* cannot be broadcast"):
        rf.polar_to_cartesian(np.ones(3), np.ones(4))
