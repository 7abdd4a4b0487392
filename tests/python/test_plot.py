"""The plots draw REP-103 ground positions forward-up (the FPV-to-BEV paper's map): (x, y) at (-y, x)."""

import math

import numpy as np
import pytest
from conftest import require_module

import rangefuse as rf

matplotlib = require_module("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def test_bev_draws_forward_up_right_to_the_right():
    xy = np.array([[10.0, 2.0], [5.0, -1.0]])  # 2 m left, then 1 m right
    ax = rf.plot.bev(xy, truth=xy, hfov=math.radians(60))
    estimate = next(c for c in ax.collections if c.get_label() == "estimate")
    np.testing.assert_allclose(estimate.get_offsets(), [[-2.0, 10.0], [1.0, 5.0]])
    wedge = next(line for line in ax.lines if line.get_label() == "field of view")
    x, y = wedge.get_data()
    assert x[0] < 0 < x[2] and y[1] == 0  # the camera at the origin, the wedge opening upwards
    assert math.isclose(math.atan2(x[2], y[2]), math.radians(30))
    plt.close("all")


def test_trajectories_and_covariance_plots():
    t = np.linspace(0, 1, 10)
    xy = np.column_stack([5 + t, t])
    ax = rf.plot.trajectories({3: (t, xy)}, smoothed={3: xy})
    raw = next(line for line in ax.lines if line.get_label() == "track 3 raw")
    np.testing.assert_allclose(raw.get_xydata(), np.column_stack([-xy[:, 1], xy[:, 0]]))
    rng = np.random.default_rng(0)
    truth = rng.uniform(2, 20, 50)
    estimate = truth + rng.normal(0, 0.5, 50)
    ax = rf.plot.covariance(truth, estimate)
    ellipse = ax.patches[0]
    cx, cy, width, height, angle = rf.metrics.covariance_ellipse(truth, estimate)
    assert ellipse.center == pytest.approx((cx, cy))
    assert (ellipse.width, ellipse.height) == pytest.approx((width, height))
    assert ellipse.angle == pytest.approx(math.degrees(angle))
    plt.close("all")


def test_trajectories_plot_is_readable_with_many_tracks():
    """Neighbouring tracks get different colours, each is labelled by id, and the axes fit the data."""
    t = np.linspace(0, 1, 6)
    tracks = {k: (t, np.column_stack([10 + k + t, -2 + 0.3 * k + t])) for k in range(12)}
    ax = rf.plot.trajectories(tracks, hfov=math.radians(60))
    colours = [line.get_color() for line in ax.lines if line.get_label().endswith(" raw")]
    assert len(colours) == 12 and all(a != b for a, b in zip(colours, colours[1:]))
    assert {text.get_text() for text in ax.texts} == {str(k) for k in range(12)}
    assert ax.get_legend() is not None
    top = ax.get_ylim()[1]
    assert 21 < top < 25  # the data reach 22 m forward; the axes are not stretched to the FOV wedge's reach
    plt.close("all")
