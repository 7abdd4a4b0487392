"""Fits against numpy's Polynomial.fit and lstsq, and recovery of known generating parameters."""

import warnings

import numpy as np
import pytest
from numpy.polynomial import Polynomial as NpPolynomial

import rangefuse as rf

RNG = np.random.default_rng(2026)


@pytest.mark.parametrize("degree", [0, 1, 3, 5, 8])
def test_fit_polynomial_matches_numpy_polynomial_fit(degree):
    x = RNG.uniform(-3, 7, 400)
    y = np.sin(x) + 0.1 * RNG.normal(size=400)
    ours = rf.fit_polynomial(x, y, degree)
    theirs = NpPolynomial.fit(x, y, degree)
    grid = np.linspace(-3, 7, 50)
    np.testing.assert_allclose(ours(grid), theirs(grid), rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(ours.coef, theirs.convert().coef, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(ours.window_coef, theirs.coef, rtol=1e-9, atol=1e-11)
    assert ours.domain == tuple(theirs.domain)


def test_weighted_fit_matches_numpy():
    x = RNG.uniform(0, 10, 300)
    y = 2 + x - 0.3 * x**2 + RNG.normal(size=300)
    w = RNG.uniform(0.1, 3, 300)
    ours = rf.fit_polynomial(x, y, 3, weights=w)
    theirs = NpPolynomial.fit(x, y, 3, w=w)
    np.testing.assert_allclose(ours(x), theirs(x), rtol=1e-10)


def test_degree_10_on_timestamps_stays_exact():
    """Timestamps near 1.7e9 at degree 10: np.polyfit's raw powers break, the domain-scaled QR does not."""
    t = 1.7e9 + np.linspace(0, 120, 600)
    # The truth in a variable computed without cancellation: t - mid is exact (Sterbenz).
    s = (t - (t[0] / 2 + t[-1] / 2)) * (2 / (t[-1] - t[0]))
    y = np.polynomial.polynomial.polyval(s, RNG.uniform(-1, 1, 11))
    fit = rf.fit_polynomial(t, y, 10)
    np.testing.assert_allclose(fit(t), y, rtol=0, atol=1e-9 * np.abs(y).max())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", np.exceptions.RankWarning)
        raw = np.polyval(np.polyfit(t, y, 10), t)
    assert np.abs(raw - y).max() > 1e3 * np.abs(fit(t) - y).max()


def test_rmse_r2_and_derivative():
    x = np.linspace(0, 5, 200)
    y = 1 + 2 * x + 0.5 * x**2 + RNG.normal(0, 0.2, 200)
    p = rf.fit_polynomial(x, y, 2)
    residual = y - p(x)
    assert p.rmse == pytest.approx(np.sqrt(np.mean(residual**2)), rel=1e-12)
    assert p.r2 == pytest.approx(1 - np.sum(residual**2) / np.sum((y - y.mean()) ** 2), rel=1e-12)
    assert p.count == 200
    d = p.derivative()
    np.testing.assert_allclose(d(x), NpPolynomial.fit(x, y, 2).deriv()(x), rtol=1e-10)
    assert d.degree == 1


def test_nan_pairs_are_skipped():
    x = np.linspace(0, 1, 50)
    y = 3 * x + 1
    x_nan, y_nan = x.copy(), y.copy()
    x_nan[5], y_nan[9] = np.nan, np.nan
    p = rf.fit_polynomial(x_nan, y_nan, 1)
    assert p.count == 48
    np.testing.assert_allclose(p.coef, [1, 3], rtol=1e-12)


def test_polynomial_from_coefficients_and_pickle():
    import pickle

    p = rf.Polynomial([1.0, -2.0, 0.5])
    x = np.linspace(-3, 3, 7)
    np.testing.assert_allclose(p(x), 1 - 2 * x + 0.5 * x**2, rtol=1e-15)
    q = pickle.loads(pickle.dumps(rf.fit_polynomial(x, p(x), 2)))
    np.testing.assert_allclose(q(x), p(x), rtol=1e-12)


@pytest.mark.parametrize("method", ["cv", "aic", "bic"])
@pytest.mark.parametrize("true_degree", [1, 3, 5])
def test_select_degree_finds_the_generating_degree(method, true_degree):
    rng = np.random.default_rng(true_degree)
    x = np.linspace(-1, 1, 400)
    coef = rng.uniform(1, 2, true_degree + 1) * rng.choice([-1, 1], true_degree + 1)
    y = NpPolynomial(coef)(x) + rng.normal(0, 0.02, x.size)
    assert rf.select_degree(x, y, max_degree=10, method=method) == true_degree


def test_fit_linear_recovers_monodepth_eq_3_11():
    """Monodepth thesis eq. 3.11: a0 = 58.639, a1 = -0.137, a2 = 0.073, a3 = -0.219."""
    rgb = RNG.uniform(0, 255, (500, 3))
    y = 58.639 - 0.137 * rgb[:, 0] + 0.073 * rgb[:, 1] - 0.219 * rgb[:, 2]
    model = rf.fit_linear(rgb, y)
    np.testing.assert_allclose(model.coef, [-0.137, 0.073, -0.219], rtol=1e-10)
    assert model.intercept == pytest.approx(58.639, rel=1e-12)
    assert model([100, 100, 100]) == pytest.approx(30.339, abs=1e-9)  # docs/methods.md check
    noisy = rf.fit_linear(rgb, y + RNG.normal(0, 0.5, 500))
    expected, *_ = np.linalg.lstsq(np.column_stack([np.ones(500), rgb]), y + 0, rcond=None)
    assert noisy.coef == pytest.approx(expected[1:], abs=0.01)


def test_fit_linear_matches_lstsq_with_noise():
    X = RNG.normal(size=(200, 4))
    y = X @ [1.0, -2.0, 0.5, 3.0] + 0.7 + RNG.normal(size=200)
    model = rf.fit_linear(X, y)
    expected, *_ = np.linalg.lstsq(np.column_stack([np.ones(200), X]), y, rcond=None)
    np.testing.assert_allclose(np.r_[model.intercept, model.coef], expected, rtol=1e-10)


@pytest.mark.parametrize("space", ["inverse", "depth"])
def test_fit_scale_shift_recovers_parameters_with_noise(space):
    relative = RNG.uniform(0.05, 1.0, (60, 80))  # e.g. MiDaS inverse depth
    scale, shift = 2.5, 0.1
    if space == "inverse":
        metric = 1 / (scale * relative + shift)
        noisy = 1 / (1 / metric + RNG.normal(0, 1e-3, metric.shape))
    else:
        metric = scale * relative + shift
        noisy = metric + RNG.normal(0, 1e-3, metric.shape)
    sparse = np.full_like(noisy, np.nan)
    picks = RNG.random(noisy.shape) < 0.02  # a few LIDAR anchors
    sparse[picks] = noisy[picks]
    s, t = rf.fit_scale_shift(relative, sparse, space=space)
    assert s == pytest.approx(scale, rel=2e-3)
    assert t == pytest.approx(shift, abs=2e-3)
    target = 1 / sparse[picks] if space == "inverse" else sparse[picks]
    expected = np.polyfit(relative[picks], target, 1)
    np.testing.assert_allclose([s, t], expected, rtol=1e-9)


def test_fit_scale_shift_robust_ignores_outliers():
    relative = RNG.uniform(0.1, 1, 300)
    metric = 3.0 * relative + 0.5
    metric[:30] *= 3  # wrong anchors
    plain = rf.fit_scale_shift(relative, metric, space="depth")
    robust = rf.fit_scale_shift(relative, metric, space="depth", robust=True)
    assert abs(robust[0] - 3.0) < 0.05 < abs(plain[0] - 3.0)
    mask = np.ones(300, bool)
    mask[:30] = False
    masked = rf.fit_scale_shift(relative, metric, mask=mask, space="depth")
    np.testing.assert_allclose(masked, (3.0, 0.5), rtol=1e-9)


def test_ipp_fit_recovers_the_constants_from_synthetic_boxes():
    """FPV-to-BEV paper: statistical estimation of K1-K3 from boxes with measured distances."""
    truth = rf.InversePixelProjection(640.0, 5200.0, 900.0)
    x1 = RNG.uniform(0, 1200, 80)
    y1 = RNG.uniform(100, 400, 80)
    boxes = np.column_stack([x1, y1, x1 + RNG.uniform(20, 80, 80), y1 + RNG.uniform(80, 500, 80)])
    diagonal = truth.diagonal(boxes)
    lateral = truth.lateral(boxes)
    fitted = rf.InversePixelProjection.fit(boxes, diagonal, lateral)
    assert (fitted.k1, fitted.k2, fitted.k3) == pytest.approx((640.0, 5200.0, 900.0), rel=1e-9)
    only_k2 = rf.InversePixelProjection.fit(boxes, diagonal * (1 + RNG.normal(0, 0.01, 80)))
    assert only_k2.k2 == pytest.approx(5200.0, rel=0.01)
    assert (only_k2.k1, only_k2.k3) == (800.0, 1300.0)


# select_degree's information criteria, found by probing from outside (formerly test_regressions.py, item 2)


@pytest.mark.parametrize("method", ["aic", "bic"])
def test_information_criteria_do_not_pick_the_interpolating_polynomial(method):
    t = np.linspace(0, 1, 8)
    picks = []
    for seed in range(100):
        y = 2 * t + np.random.default_rng(seed).normal(0, 0.05, t.size)
        picks.append(rf.select_degree(t, y, method=method))
    assert max(picks) <= t.size - 3  # at least two residual degrees of freedom
    assert np.mean(np.array(picks) == 1) >= 0.85, np.bincount(picks)


@pytest.mark.parametrize("method", ["aic", "bic"])
def test_information_criteria_still_find_a_true_quadratic(method):
    t = np.linspace(0, 1, 12)
    picks = [
        rf.select_degree(t, 2 * t - 3 * t**2 + np.random.default_rng(s).normal(0, 0.05, t.size), method=method)
        for s in range(100)
    ]
    assert np.mean(np.array(picks) == 2) >= 0.8, np.bincount(picks)


# Bad input: a ValueError or TypeError naming the argument, or NaN (formerly test_bad_input.py)


def test_fit_bad_input():
    x = np.linspace(0, 1, 5)
    with pytest.raises(ValueError, match="degree must be smaller"):
        rf.fit_polynomial(x, x, 5)
    with pytest.raises(ValueError, match="degree must be smaller"):
        rf.fit_polynomial(np.ones(10), np.arange(10.0), 1)  # one distinct x
    with pytest.raises(ValueError, match="degree must be >= 0"):
        rf.fit_polynomial(x, x, -1)
    with pytest.raises(ValueError, match="same length"):
        rf.fit_polynomial(x, x[:4], 1)
    with pytest.raises(ValueError, match="weights must be finite and >= 0"):
        rf.fit_polynomial(x, x, 1, weights=[1, 1, -1, 1, 1])
    with pytest.raises(ValueError, match="too few"):
        rf.fit_polynomial([], [], 0)
    with pytest.raises(ValueError, match="too few"):
        rf.fit_polynomial([np.nan, np.nan], [1.0, 2.0], 0)
    with pytest.raises(TypeError, match="degree must be an int"):
        rf.fit_polynomial(x, x, 1.5)
    with pytest.raises(ValueError, match="method"):
        rf.select_degree(x, x, method="loo")
    with pytest.raises(ValueError, match="more rows|too few"):
        rf.fit_linear(np.ones((2, 3)), np.ones(2))
    with pytest.raises(ValueError, match="degenerate"):
        rf.fit_linear(np.ones((10, 2)), np.arange(10.0))
    with pytest.raises(ValueError, match="at least 2 points"):
        rf.fit_scale_shift(np.ones(3), np.full(3, np.nan))
    with pytest.raises(ValueError, match="constant"):
        rf.fit_scale_shift(np.ones(5), np.arange(1.0, 6.0))
    with pytest.raises(ValueError, match="same shape"):
        rf.fit_scale_shift(np.ones(5), np.ones(4))
    with pytest.raises(ValueError, match="space"):
        rf.fit_scale_shift(np.arange(5.0), np.arange(1.0, 6.0), space="log")


def test_fit_mount_refuses_a_start_that_is_no_mount():
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    with pytest.raises(TypeError, match="start"):
        rf.fit_mount([[0, 0, 10, 10]] * 3, [[1, 0], [2, 0], [3, 1]], camera, start="x")
