"""Trajectory smoothing (Trajectories paper, section 6.3) with gaps, timestamps and degree selection."""

import pickle

import numpy as np
import pytest
from numpy.polynomial import Polynomial as NpPolynomial

import rangefuse as rf

RNG = np.random.default_rng(6)


def walking_track(n=200, t0=1.7e9):
    t = t0 + np.linspace(0, 20, n)
    s = (t - t0) / 20
    xy = np.column_stack([2 + 6 * s - 1.5 * s**2, -1 + 3 * s**3])
    return t, xy


def test_parametric_smoothing_matches_numpy_per_axis():
    t, xy = walking_track()
    noisy = xy + RNG.normal(0, 0.05, xy.shape)
    tr = rf.smooth_trajectory(t, noisy, degree=3)
    for axis in range(2):
        # numpy loses digits to cancellation at t ~ 1.7e9; shifting t first is the same model.
        expected = NpPolynomial.fit(t - t[0], noisy[:, axis], 3)(t - t[0])
        np.testing.assert_allclose(tr.xy[:, axis], expected, rtol=1e-9, atol=1e-9)
    assert tr.degree == (3, 3)
    assert all(r2 > 0.99 for r2 in tr.r2)


def test_missed_detections_are_skipped_and_filled():
    t, xy = walking_track()
    noisy = xy + RNG.normal(0, 0.02, xy.shape)
    noisy[50:60] = np.nan  # missed detections
    tr = rf.smooth_trajectory(t, noisy, degree=3)
    assert np.isfinite(tr.xy).all()
    np.testing.assert_allclose(tr.xy[50:60], xy[50:60], atol=0.05)
    assert tr.fits[0].count == 190


def test_auto_degree_and_velocity():
    t, xy = walking_track()
    noisy = xy + RNG.normal(0, 0.01, xy.shape)
    tr = rf.smooth_trajectory(t, noisy)
    assert tr.degree == (2, 3)
    s_rate = 1 / 20
    s = (t - t[0]) / 20
    expected = np.column_stack([(6 - 3 * s) * s_rate, 9 * s**2 * s_rate])
    np.testing.assert_allclose(tr.velocity(), expected, atol=0.01)


def test_y_of_x_mode_as_the_paper_fits():
    x = np.linspace(0, 5, 100)
    y = 0.5 * x**2 - x + RNG.normal(0, 0.01, 100)
    tr = rf.smooth_trajectory(np.arange(100.0), np.column_stack([x, y]), degree=2, mode="y_of_x")
    np.testing.assert_allclose(tr.xy[:, 1], NpPolynomial.fit(x, y, 2)(x), rtol=1e-9)
    assert len(tr.fits) == 1
    with pytest.raises(ValueError, match="parametric"):
        tr.velocity()


def test_bad_trajectory_input():
    t, xy = walking_track(10)
    with pytest.raises(ValueError, match="degree must be smaller"):
        rf.smooth_trajectory(t, xy, degree=12)
    with pytest.raises(ValueError, match="one time per row"):
        rf.smooth_trajectory(t[:5], xy)
    with pytest.raises(ValueError, match="mode"):
        rf.smooth_trajectory(t, xy, mode="spline")
    with pytest.raises(ValueError, match="too few"):
        rf.smooth_trajectory(t, np.full_like(xy, np.nan))
    with pytest.raises(TypeError, match="degree"):
        rf.smooth_trajectory(t, xy, degree=2.5)


# Short tracks and pickling, found by probing from outside (formerly test_regressions.py, item 3 and the
# new user's paper cuts)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
@pytest.mark.parametrize("method", ["cv", "aic", "bic"])
def test_short_tracks_smooth_with_the_documented_fallback(n, method):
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
        expected = NpPolynomial.fit(t, xy[:, axis], degree)(t) if n > 1 else xy[:, axis]
        np.testing.assert_allclose(tr.xy[:, axis], expected, rtol=1e-9, atol=1e-12)
    if n == 2:
        assert tr.degree == (1, 1)  # a line through both points


def test_short_track_with_gaps_and_one_time():
    """Two samples at the same time (and a missed detection) leave a constant, not an error."""
    tr = rf.smooth_trajectory([0.0, 0.0, np.nan], [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    assert tr.degree == (0, 0)
    np.testing.assert_allclose(tr.xy[:2], [[2.0, 3.0], [2.0, 3.0]])


def test_a_trajectory_pickles_and_prints_what_it_holds():
    tr = rf.smooth_trajectory([0.0, 1.0, 2.0], [[0, 0], [1, 1], [2, 2.1]])
    clone = pickle.loads(pickle.dumps(tr))
    np.testing.assert_array_equal(clone.xy, tr.xy)
    assert clone.degree == tr.degree and clone.mode == tr.mode
    assert repr(tr).startswith("Trajectory(3 samples")
