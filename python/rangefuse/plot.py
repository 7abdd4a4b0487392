"""Plots (matplotlib, the 'plot' extra), drawn as the FPV-to-BEV paper draws its map: forward up, right to the right.

Ground positions are REP-103 (x forward, y left), so a point (x, y) is drawn at
(-y, x).
"""

from __future__ import annotations

import math

import numpy as np


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(6, 6))
    return ax


def _finish(ax, title):
    ax.set_xlabel("right of camera")
    ax.set_ylabel("forward")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)
    return ax


def fov_wedge(ax, hfov: float, reach: float, **style):
    """The camera at the origin and its horizontal field of view (radians) out to `reach`."""
    half = hfov / 2
    style = {"color": "0.6", "lw": 1, "label": "field of view", **style}
    ax.plot(reach * math.sin(half) * np.array([-1, 0, 1]), reach * math.cos(half) * np.array([1, 0, 1]), **style)
    ax.plot([0], [0], marker="^", color="black", ms=9, ls="none", label="camera")


def bev(xy, *, truth=None, hfov=None, ax=None, labels=None, title="Bird's-eye view"):
    """Ground positions (N, 2) (or Observations) on the forward-up map, with the FOV wedge when hfov is given."""
    ax = _axes(ax)
    xy = np.asarray(xy.xy if hasattr(xy, "xy") else xy, dtype=float).reshape(-1, 2)
    points = [xy] + ([np.asarray(truth, dtype=float).reshape(-1, 2)] if truth is not None else [])
    reach = 1.1 * max(float(np.nanmax(np.hypot(p[:, 0], p[:, 1]))) if np.isfinite(p).any() else 1.0 for p in points)
    if hfov is not None:
        fov_wedge(ax, hfov, reach)
    if truth is not None:
        t = points[1]
        ax.scatter(-t[:, 1], t[:, 0], s=70, facecolors="none", edgecolors="tab:green", label="truth")
    ax.scatter(-xy[:, 1], xy[:, 0], marker="x", color="tab:red", label="estimate")
    if labels is not None:
        for (x, y), text in zip(xy, labels):
            if np.isfinite(x) and np.isfinite(y):
                ax.annotate(str(text), (-y, x), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.legend(loc="lower right")
    return _finish(ax, title)


def trajectories(tracks, *, smoothed=None, hfov=None, ax=None, title="Trajectories: raw and smoothed"):
    """Raw tracks {id: (t, xy)} as dots and, when given, smoothed tracks {id: xy} as lines."""
    ax = _axes(ax)
    reach = 1.0
    for track_id, (_, xy) in tracks.items():
        xy = np.asarray(xy, dtype=float)
        reach = max(reach, float(np.nanmax(np.hypot(xy[:, 0], xy[:, 1]))))
        line = ax.plot(-xy[:, 1], xy[:, 0], ".", ms=4, alpha=0.6, label=f"track {track_id} raw")[0]
        if smoothed is not None and track_id in smoothed:
            s = np.asarray(smoothed[track_id], dtype=float)
            ax.plot(-s[:, 1], s[:, 0], "-", color=line.get_color(), lw=2, label=f"track {track_id} smoothed")
    if hfov is not None:
        fov_wedge(ax, hfov, 1.1 * reach)
    if len(tracks) <= 8:
        ax.legend(loc="lower right", fontsize=8)
    return _finish(ax, title)


def covariance(truth, estimate, *, n_std=2.0, ax=None, title="Truth against estimate"):
    """Scatter of estimate against truth with their covariance ellipse (FPV-to-BEV paper, Fig. 9)."""
    from matplotlib.patches import Ellipse

    from . import metrics

    ax = _axes(ax)
    truth, estimate = np.asarray(truth, dtype=float), np.asarray(estimate, dtype=float)
    ax.scatter(truth, estimate, s=12, label="pairs")
    cx, cy, width, height, angle = metrics.covariance_ellipse(truth, estimate, n_std=n_std)
    ax.add_patch(Ellipse((cx, cy), width, height, angle=math.degrees(angle), fill=False, color="tab:red",
                         label=f"{n_std:g}-sigma covariance"))  # fmt: skip
    finite = np.isfinite(truth) & np.isfinite(estimate)
    lo, hi = float(np.min(truth[finite])), float(np.max(truth[finite]))
    ax.plot([lo, hi], [lo, hi], "--", color="0.5", label="estimate = truth")
    ax.set_xlabel("truth")
    ax.set_ylabel("estimate")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="upper left")
    ax.set_title(title)
    return ax
