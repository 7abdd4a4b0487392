"""rf.metrics against the papers' tables, numpy and scipy."""

import math

import numpy as np
import pytest
import scipy.stats

import rangefuse as rf

M = rf.metrics
RNG = np.random.default_rng(99)


def test_fpv_to_bev_fig5_average_loss_and_accuracy():
    """FPV to BEV, Fig. 5: truths 11, 24, 19 ft and estimates 10, 23, 20 ft -> MAE 1 ft, accuracy 93.83 %."""
    truth, estimate = [11, 24, 19], [10, 23, 20]
    assert M.mae(truth, estimate) == 1.0
    assert M.mae(truth, estimate) * 0.3048 == pytest.approx(0.3048)
    assert M.accuracy(truth, estimate) == pytest.approx(93.83, abs=0.005)


@pytest.mark.parametrize(
    ("truth", "estimate", "percent"),
    [(2.75, 3.02, 9.8), (5.50, 4.99, 9.27), (7.25, 6.5, 10.3), (9.00, 8.01, 11.0), (2.75, 2.745, 0.18),
     (7.25, 8.1, 11.72), (9.00, 10.2, 13.33)],
)  # fmt: skip
def test_trajectories_table_1_derr(truth, estimate, percent):
    """Trajectories paper, eq. 10 and Table 1: DERR = |Z - Z'| / Z."""
    assert 100 * M.derr(truth, estimate) == pytest.approx(percent, abs=0.05)


def test_trajectories_table_1_misprinted_row():
    """Table 1 prints 6.36 % for (5.50, 5.86); the formula gives 6.545 % (docs/methods.md)."""
    assert 100 * M.derr(5.50, 5.86) == pytest.approx(6.545, abs=5e-4)
    assert 100 * M.derr(5.50, 5.86) != pytest.approx(6.36, abs=0.05)


def test_errors_against_numpy_with_nan_pairs():
    g = RNG.uniform(0.5, 30, 500)
    e = g + RNG.normal(0, 1, 500)
    g[::17] = np.nan
    e[::23] = np.inf
    ok = np.isfinite(g) & np.isfinite(e)
    expected = pytest.approx(np.mean(np.abs(e[ok] - g[ok])), rel=1e-12)
    assert M.mae(g, e, return_count=True) == (expected, ok.sum())
    assert M.rmse(g, e) == pytest.approx(np.sqrt(np.mean((e[ok] - g[ok]) ** 2)), rel=1e-12)
    assert M.mre(g, e) == pytest.approx(100 * np.mean(np.abs(e[ok] - g[ok]) / g[ok]), rel=1e-12)
    ss_res, ss_tot = np.sum((g[ok] - e[ok]) ** 2), np.sum((g[ok] - g[ok].mean()) ** 2)
    assert M.r2(g, e) == pytest.approx(1 - ss_res / ss_tot, rel=1e-12)


def delta_reference(g, e, hit):
    """docs/conventions.md, Metrics: a NaN pair is skipped; an impossible estimate (inf, <= 0 for a ratio) is a miss."""
    scores = []
    for gi, ei in zip(g, e):
        if math.isnan(gi) or math.isnan(ei) or not math.isfinite(gi) or gi <= 0:
            continue
        scores.append(1.0 if math.isfinite(ei) and hit(gi, ei) else 0.0)
    return sum(scores) / len(scores), len(scores)


def test_threshold_metrics_count_impossible_estimates_as_misses():
    g = RNG.uniform(0.5, 30, 500)
    e = g * RNG.uniform(0.6, 1.6, 500)
    g[::17] = np.nan
    e[::23] = np.inf
    e[::29] = -e[::29]  # impossible depths
    e[::31] = 0.0
    e[::37] = np.nan  # missed detections
    for k in (1, 2, 3):
        expected, n = delta_reference(g, e, lambda a, b, k=k: b > 0 and max(b / a, a / b) < 1.25**k)
        assert M.delta_ratio(g, e, k=k, return_count=True) == (pytest.approx(expected, rel=1e-12), n)
    expected, n = delta_reference(g, e, lambda a, b: abs(b - a) <= 0.5)
    assert M.delta_abs(g, e, threshold=0.5, return_count=True) == (pytest.approx(expected, rel=1e-12), n)
    # The probe's case: one right, one impossible estimate is half right, not all right.
    assert M.delta_ratio([1, 1], [1, -5]) == 0.5
    assert M.delta_ratio([1, 1], [1, np.nan]) == 1.0


def test_spearman_matches_scipy_with_ties():
    a = RNG.integers(0, 20, 1000).astype(float)  # many ties
    b = a + RNG.integers(-3, 4, 1000)
    assert M.spearman(a, b) == pytest.approx(scipy.stats.spearmanr(a, b).statistic, rel=1e-12)
    c = RNG.normal(size=5000)
    d = -(c**3) + RNG.normal(size=5000)
    c[[3, 5]] = -0.0, 0.0
    assert M.spearman(c, d) == pytest.approx(scipy.stats.spearmanr(c, d).statistic, rel=1e-12)
    with_nan = c.copy()
    with_nan[10] = np.nan
    keep = np.isfinite(with_nan)
    value, count = M.spearman(with_nan, d, return_count=True)
    assert count == keep.sum()
    assert value == pytest.approx(scipy.stats.spearmanr(c[keep], d[keep]).statistic, rel=1e-12)


def test_covariance_and_ellipse_against_numpy():
    x = RNG.normal(3, 2, 400)
    y = 0.6 * x + RNG.normal(-1, 0.5, 400)
    np.testing.assert_allclose(M.covariance(x, y), np.cov(x, y), rtol=1e-12)
    cx, cy, width, height, angle = M.covariance_ellipse(x, y, n_std=2.0)
    values, vectors = np.linalg.eigh(np.cov(x, y))
    assert (cx, cy) == (pytest.approx(x.mean(), rel=1e-12), pytest.approx(y.mean(), rel=1e-12))
    assert width == pytest.approx(2 * 2.0 * np.sqrt(values[1]), rel=1e-10)
    assert height == pytest.approx(2 * 2.0 * np.sqrt(values[0]), rel=1e-10)
    major = vectors[:, 1]
    expected = np.arctan2(major[1], major[0])
    assert np.isclose(np.tan(angle), np.tan(expected), rtol=1e-9)  # a direction: modulo pi


def test_ellipse_axes_of_covariances_against_numpy():
    a = RNG.normal(size=(50, 2, 2))
    cov = a @ a.transpose(0, 2, 1) + 0.01 * np.eye(2)
    width, height, angle = M.ellipse_axes(cov, n_std=2.4477)
    values, vectors = np.linalg.eigh(cov)
    np.testing.assert_allclose(width, 2 * 2.4477 * np.sqrt(values[:, 1]), rtol=1e-10)
    np.testing.assert_allclose(height, 2 * 2.4477 * np.sqrt(values[:, 0]), rtol=1e-10)
    major = vectors[:, :, 1]
    np.testing.assert_allclose(np.sin(2 * angle), np.sin(2 * np.arctan2(major[:, 1], major[:, 0])), atol=1e-9)
    with pytest.raises(ValueError, match=r"shape \(N, 2, 2\)"):
        M.ellipse_axes(np.eye(2))


def test_binned_mae_monodepth_bands():
    """Monodepth thesis Table 4.1 bands: 0-10, 10-25, 25+ m."""
    g = np.array([2.0, 8.0, 12.0, 30.0, 40.0])
    e = np.array([3.0, 7.0, 14.0, 25.0, 41.0])
    np.testing.assert_allclose(M.binned_mae(g, e), [1.0, 2.0, 3.0], rtol=1e-15)
    out = M.binned_mae(g, e, edges=(0, 1, 10))
    assert np.isnan(out[0]) and out[1] == 1.0


def test_bad_metric_input():
    with pytest.raises(ValueError, match="same shape"):
        M.mae([1, 2, 3], [1, 2])
    with pytest.raises(ValueError, match="threshold"):
        M.delta_abs([1.0], [1.0], threshold=-1.0)
    with pytest.raises(TypeError, match="truth"):
        M.mae("abc", [1.0])
    with pytest.raises(ValueError, match="increasing"):
        M.binned_mae([1.0], [1.0], edges=(5, 1))
    assert np.isnan(M.mae([np.nan], [1.0]))
    assert M.mae([], [], return_count=True)[1] == 0


# Found by probing from outside (formerly test_regressions.py, items 4 and 12)


def test_delta_ratio_counts_impossible_estimates_as_misses():
    assert rf.metrics.delta_ratio([1, 1], [1, -5]) == 0.5
    assert rf.metrics.delta_ratio([1, 1, 1], [1, 0, np.inf], return_count=True) == (pytest.approx(1 / 3), 3)


def test_masked_truth_is_left_out():
    truth = np.ma.masked_array([1.0, 2.0, 3.0], mask=[False, True, False])
    assert rf.metrics.mae(truth, [1.5, 100.0, 3.5], return_count=True) == (0.5, 2)
