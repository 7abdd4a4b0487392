"""rf.linear_sum_assignment against scipy.optimize.linear_sum_assignment on seeded random cost matrices."""

import numpy as np
import pytest
import scipy.optimize

import rangefuse as rf


def both(cost, maximize=False):
    try:
        ref = scipy.optimize.linear_sum_assignment(cost, maximize=maximize)
    except ValueError:
        ref = None
    try:
        ours = rf.linear_sum_assignment(cost, maximize=maximize)
    except ValueError as error:
        assert "infeasible" in str(error) or "NaN" in str(error)
        ours = None
    return ref, ours


@pytest.mark.parametrize("kind", ["normal", "integer ties", "forbidden pairs", "maximize"])
def test_matches_scipy_on_random_rectangular_matrices(kind):
    rng = np.random.default_rng(sum(map(ord, kind)))
    for _ in range(400):
        n, m = int(rng.integers(0, 10)), int(rng.integers(0, 10))
        cost = rng.integers(0, 4, (n, m)).astype(float) if kind == "integer ties" else rng.normal(size=(n, m))
        if kind == "forbidden pairs":
            cost[rng.random(cost.shape) < 0.3] = np.inf
        maximize = kind == "maximize"
        ref, ours = both(cost, maximize)
        assert (ref is None) == (ours is None), (cost, ref, ours)
        if ref is None:
            continue
        rows, cols = ours
        assert rows.tolist() == sorted(rows.tolist()) and len(set(cols.tolist())) == len(cols) == min(n, m)
        assert cost[rows, cols].sum() == pytest.approx(cost[ref].sum(), rel=1e-12, abs=1e-12)


def test_large_and_strided_matrices():
    rng = np.random.default_rng(7)
    cost = rng.uniform(0, 100, (150, 220))
    ref = scipy.optimize.linear_sum_assignment(cost)
    rows, cols = rf.linear_sum_assignment(cost)
    assert cost[rows, cols].sum() == pytest.approx(cost[ref].sum(), rel=1e-12)
    view = np.asfortranarray(cost)[::2, ::-1]  # any strides, no copy needed
    ref = scipy.optimize.linear_sum_assignment(view)
    rows, cols = rf.linear_sum_assignment(view)
    assert view[rows, cols].sum() == pytest.approx(view[ref].sum(), rel=1e-12)


def test_bad_cost_matrices():
    with pytest.raises(ValueError, match="NaN"):
        rf.linear_sum_assignment([[1.0, np.nan]])
    with pytest.raises(ValueError, match="infeasible"):
        rf.linear_sum_assignment([[np.inf, np.inf], [1.0, 2.0]])
    with pytest.raises(ValueError, match="2-D"):
        rf.linear_sum_assignment([1.0, 2.0])
    with pytest.raises(TypeError, match="cost_matrix"):
        rf.linear_sum_assignment("abc")
    rows, cols = rf.linear_sum_assignment(np.empty((0, 3)))
    assert rows.size == cols.size == 0
