"""Plots (matplotlib, the 'plot' extra), drawn as the FPV-to-BEV paper draws its map: forward up, right to the right.

Ground positions are REP-103 (x forward, y left), so a point (x, y) is drawn at
(-y, x).
"""

from __future__ import annotations

import math

import numpy as np

from . import metrics


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(6, 6))
    return ax


def _finish(ax, title):
    ax.set_xlabel("right of camera (m)")
    ax.set_ylabel("forward (m)")
    ax.set_aspect("equal", adjustable="box")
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


def covariance_ellipses(ax, xy, cov, n_sigma: float = 2.0, **style):
    """n_sigma ellipses of ground covariances (N, 2, 2) around positions (N, 2), drawn forward-up."""
    from matplotlib.patches import Ellipse

    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    cov = np.asarray(cov, dtype=float).reshape(-1, 2, 2)
    flip = np.array([[0.0, -1.0], [1.0, 0.0]])  # (x forward, y left) -> (right, forward) on the page
    style = {"fill": False, "color": "tab:blue", "lw": 1.2, **style}
    keep = np.isfinite(xy).all(axis=1) & np.isfinite(cov).all(axis=(1, 2))
    widths, heights, angles = metrics.ellipse_axes(flip @ cov[keep] @ flip.T, n_sigma)
    for p, width, height, angle in zip(xy[keep], widths, heights, angles):
        ax.add_patch(Ellipse((-p[1], p[0]), width, height, angle=np.degrees(angle), **style))
    return ax


def track_colour(index: int):
    """A qualitative colour per track: tab20's 20 hues, so tracks listed next to each other never share one."""
    import matplotlib

    return matplotlib.colormaps["tab20"](index % 20)


def fit_axes(ax, points: list[np.ndarray], margin: float = 0.08):
    """Axes around the data (drawn forward-up) and the camera at the origin, not around a wide FOV wedge."""
    finite = [p[np.isfinite(p).all(axis=1)] for p in points if len(p)]
    finite = [p for p in finite if len(p)]
    if not finite:
        return
    xy = np.vstack(finite + [np.zeros((1, 2))])
    right, forward = -xy[:, 1], xy[:, 0]
    span = max(float(np.ptp(right)), float(np.ptp(forward)), 1.0)
    ax.set_xlim(right.min() - margin * span, right.max() + margin * span)
    ax.set_ylim(forward.min() - margin * span, forward.max() + margin * span)


def trajectories(tracks, *, smoothed=None, hfov=None, ax=None, title="Trajectories: raw and smoothed", labels=True):
    """Raw tracks {id: (t, xy)} as dots and, when given, smoothed tracks {id: xy} as lines.

    Each track has its own colour and (with ``labels``) its id written at its last
    sample; the legend explains the marks; the axes fit the tracks and the camera.
    """
    from matplotlib.lines import Line2D

    ax = _axes(ax)
    points = []
    for k, (track_id, (_, xy)) in enumerate(tracks.items()):
        xy = np.asarray(xy, dtype=float)
        colour = track_colour(k)
        points.append(xy)
        ax.plot(-xy[:, 1], xy[:, 0], ".", ms=4, alpha=0.6, color=colour, label=f"track {track_id} raw")
        if smoothed is not None and track_id in smoothed:
            s = np.asarray(smoothed[track_id], dtype=float)
            ax.plot(-s[:, 1], s[:, 0], "-", color=colour, lw=2, label=f"track {track_id} smoothed")
        last = xy[np.isfinite(xy).all(axis=1)]
        if labels and len(last):
            ax.annotate(str(track_id), (-last[-1, 1], last[-1, 0]), textcoords="offset points", xytext=(3, 3),
                        fontsize=7, color=colour)  # fmt: skip
    if hfov is not None:
        reach = max([1.0] + [float(np.nanmax(np.hypot(p[:, 0], p[:, 1]))) for p in points if np.isfinite(p).any()])
        fov_wedge(ax, hfov, 1.1 * reach)
    handles = [Line2D([], [], ls="none", marker=".", color="0.3", label="raw samples (one colour per track)")]
    if smoothed:
        handles.append(Line2D([], [], color="0.3", lw=2, label="smoothed"))
    if labels:
        handles.append(Line2D([], [], ls="none", marker="$7$", color="0.3", label="track id at its last sample"))
    if hfov is not None:
        handles += [Line2D([], [], color="0.6", lw=1, label="field of view"),
                    Line2D([], [], ls="none", marker="^", color="black", label="camera")]  # fmt: skip
    ax.legend(handles=handles, loc="lower right", fontsize=8)
    finished = _finish(ax, title)
    fit_axes(ax, points)
    return finished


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
