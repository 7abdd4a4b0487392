"""Plots (matplotlib, the 'plot' extra), drawn as the FPV-to-BEV paper draws its map: forward up, right to the right.

Ground positions are REP-103 (x forward, y left), so a point (x, y) is drawn at
(-y, x).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import metrics

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ._core import PinholeCamera
    from .pipeline import Observations
    from .tracker import Tracker


def require_cv2():
    """OpenCV's module, or an ImportError saying how to install it (drawing frames, rangefuse video)."""
    try:
        import cv2
    except ImportError:
        raise ImportError(
            "rangefuse video needs OpenCV: pip install opencv-python-headless, or pip install '.[cv]' "
            "in rangefuse's clone"
        ) from None
    return cv2


def _axes(ax: Axes | None) -> Axes:
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(6, 6))
    return ax


def _finish(ax: Axes, title: str | None) -> Axes:
    ax.set_xlabel("right of camera (m)")
    ax.set_ylabel("forward (m)")
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)
    return ax


def fov_wedge(ax: Axes, hfov: float, reach: float, **style: Any) -> None:
    """The camera at the origin and its horizontal field of view (radians) out to `reach`."""
    half = hfov / 2
    style = {"color": "0.6", "lw": 1, "label": "field of view", **style}
    ax.plot(reach * math.sin(half) * np.array([-1, 0, 1]), reach * math.cos(half) * np.array([1, 0, 1]), **style)
    ax.plot([0], [0], marker="^", color="black", ms=9, ls="none", label="camera")


def bev(
    xy: ArrayLike | Observations,
    *,
    truth: ArrayLike | None = None,
    hfov: float | None = None,
    ax: Axes | None = None,
    labels: Iterable[object] | None = None,
    title: str | None = "Bird's-eye view",
) -> Axes:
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
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)  # beside: inside covers the view
    return _finish(ax, title)


def covariance_ellipses(ax: Axes, xy: ArrayLike, cov: ArrayLike, n_sigma: float = 2.0, **style: Any) -> Axes:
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


def track_colour(index: int) -> tuple[float, float, float, float]:
    """A qualitative colour per track: tab20's 20 hues, so tracks listed next to each other never share one."""
    import matplotlib

    return matplotlib.colormaps["tab20"](index % 20)


def fit_axes(ax: Axes, points: list[np.ndarray], margin: float = 0.08) -> None:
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


def trajectories(tracks: Mapping[int, tuple[ArrayLike, ArrayLike]], *, smoothed: Mapping[int, ArrayLike] | None = None,
                 hfov: float | None = None, ax: Axes | None = None,
                 title: str | None = "Trajectories: raw and smoothed", labels: bool = True) -> Axes:  # fmt: skip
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
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8)
    finished = _finish(ax, title)
    fit_axes(ax, points)
    return finished


def covariance(
    truth: ArrayLike,
    estimate: ArrayLike,
    *,
    n_std: float = 2.0,
    ax: Axes | None = None,
    title: str | None = "Truth against estimate",
) -> Axes:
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


# --- annotated frames (OpenCV) ---------------------------------------------------

LABEL_FONT_SCALE = 0.5
DASH_PX, GAP_PX = 8, 6  # a tentative track's dashed box
UNTRACKED_BGR = (160, 160, 160)


def annotate(
    frame: ArrayLike, observations: Observations, tracker: Tracker | None = None, camera: PinholeCamera | None = None
) -> NDArray[np.uint8]:
    """A copy of `frame` (BGR, as OpenCV reads it) with each detection's box, track id and range.

    A colour per track. A confirmed track's box is solid, a tentative one's
    dashed with "?" after its id, and a row no track took is grey. Each label
    sits on a filled background above its box (inside it at the top of the
    frame), always wholly inside the frame. Given the `tracker` and the
    `camera` (a PinholeCamera), coasting tracks (not detected this frame) are
    drawn too: a dashed circle at their predicted ground point seen through
    the camera, labelled "coasting" (observations in the base frame only).
    Needs OpenCV.
    """
    cv2 = require_cv2()
    out = np.ascontiguousarray(frame).copy()
    ids = np.asarray(observations.track_id)
    states = getattr(observations, "track_state", None)
    placed: list[tuple[int, int, int, int]] = []  # the labels drawn so far: none is drawn over another
    for i, box in enumerate(np.asarray(observations.xyxy, dtype=np.float64)):
        if not np.isfinite(box).all():
            continue
        track, state = int(ids[i]), None if states is None else states[i]
        colour = track_bgr(cv2, track)
        x1, y1, x2, y2 = (int(round(v)) for v in box)
        if state == "tentative":
            dashed_rectangle(cv2, out, (x1, y1), (x2, y2), colour)
        else:
            cv2.rectangle(out, (x1, y1), (x2, y2), colour, 2 if track >= 0 else 1)
        distance = f"{observations.range[i]:.1f} m" if observations.valid[i] else "no range"
        name = f"#{track}{'?' if state == 'tentative' else ''} " if track >= 0 else ""
        draw_label(cv2, out, name + distance, x1, y1, colour, placed)
    projects = hasattr(camera, "project")  # a PinholeCamera (an FovCamera has no lens model to project with)
    if tracker is not None and projects and getattr(observations, "frame", "base") == "base":
        draw_coasting(cv2, out, tracker, camera)
    return out


def track_bgr(cv2, track: int) -> tuple:
    """A bright colour per track id (hue steps of 47 of OpenCV's 180), grey for no track."""
    if track < 0:
        return UNTRACKED_BGR
    hsv = np.uint8([[[(track * 47) % 180, 200, 255]]])
    return tuple(int(c) for c in cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)[0, 0])


def dashed_rectangle(cv2, image, top_left, bottom_right, colour) -> None:
    (x1, y1), (x2, y2) = top_left, bottom_right
    for a, b in (((x1, y1), (x2, y1)), ((x2, y1), (x2, y2)), ((x2, y2), (x1, y2)), ((x1, y2), (x1, y1))):
        length = max(abs(b[0] - a[0]), abs(b[1] - a[1]))
        for start in range(0, length, DASH_PX + GAP_PX):
            end = min(start + DASH_PX, length)
            p = [round(a[k] + (b[k] - a[k]) * start / length) for k in (0, 1)]
            q = [round(a[k] + (b[k] - a[k]) * end / length) for k in (0, 1)]
            cv2.line(image, tuple(p), tuple(q), colour, 2)


def draw_label(cv2, image, text: str, x: int, y: int, colour, placed: list | None = None) -> None:
    """text on a filled box of `colour` just above (x, y), moved inside the image where it would leave it.

    With `placed` (the labels' rectangles drawn so far, which this one joins), a label that would overlap one
    moves down a line at a time until it overlaps none (or reaches the image's bottom): neighbours' labels
    stay readable.
    """
    font = cv2.FONT_HERSHEY_SIMPLEX
    (width, height), baseline = cv2.getTextSize(text, font, LABEL_FONT_SCALE, 1)
    box_w, box_h = width + 6, height + baseline + 6
    rows, cols = image.shape[:2]
    left = int(np.clip(x, 0, max(cols - box_w, 0)))
    top = int(np.clip(y - box_h, 0, max(rows - box_h, 0)))
    if placed is not None:

        def overlaps(t: int) -> bool:
            return any(left < r[2] and r[0] < left + box_w and t < r[3] and r[1] < t + box_h for r in placed)

        while overlaps(top) and top + box_h < rows - box_h:
            top += box_h
        placed.append((left, top, left + box_w, top + box_h))
    cv2.rectangle(image, (left, top), (left + box_w - 1, top + box_h - 1), colour, -1)
    ink = (0, 0, 0) if sum(colour) > 380 else (255, 255, 255)  # dark text on light colours
    cv2.putText(image, text, (left + 3, top + 3 + height), font, LABEL_FONT_SCALE, ink, 1, cv2.LINE_AA)


def draw_coasting(cv2, image, tracker, camera) -> None:
    """Each coasting track's predicted ground point through the camera: a dashed circle and its id."""
    for track in tracker.active():
        if track.state != "coasting":
            continue
        body = camera.mount.from_base([[track.position[0], track.position[1], 0.0]])[0]
        u, v = camera.project([[-body[1], -body[2], body[0]]])[0]  # optical frame: x right, y down, z forward
        if not (np.isfinite(u) and np.isfinite(v)):
            continue
        colour = track_bgr(cv2, track.id)
        centre = (int(round(u)), int(round(v)))
        for start in range(0, 360, 40):
            cv2.ellipse(image, centre, (12, 12), 0, start, start + 22, colour, 2)
        draw_label(cv2, image, f"#{track.id} coasting", centre[0] - 12, centre[1] - 14, colour)
