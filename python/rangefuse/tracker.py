"""Tracking observations over frames in the ground frame.

``Tracker`` is a constant-velocity Kalman filter per track with Mahalanobis
gating, optimal assignment and track states, running in C++ (tracker.hpp);
``NearestNeighbourTracker`` is the earlier nearest-prediction tracker, kept for
comparison.
"""

from __future__ import annotations

import math
import os
import threading
import warnings
import weakref
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ._core import _KalmanTracker, linear_sum_assignment
from .ros import OBJECT_TRACKED, object_message

STATES = ("tentative", "confirmed", "coasting")
ROW_STATES = np.array([*STATES, None], object)  # by _KalmanTracker.row_states' codes

VELOCITY_WINDOW = 10

# Every live Tracker, for the fork handlers below, and the locks the last fork took.
_LIVE_TRACKERS: weakref.WeakSet = weakref.WeakSet()
_HELD_FOR_FORK: list = []
# Seconds a fork waits for an update in another thread to end (one that waits on the forking thread itself,
# from an on_finished callback, would otherwise hang the fork).
FORK_WAIT_SECONDS = 5.0


def _hold_tracker_locks() -> None:
    """Before fork: takes every tracker's lock, so that no update is half done in the child."""
    _HELD_FOR_FORK.clear()
    for tracker in list(_LIVE_TRACKERS):
        if tracker._lock.acquire(timeout=FORK_WAIT_SECONDS):
            _HELD_FOR_FORK.append(tracker._lock)


def _release_tracker_locks() -> None:
    for lock in _HELD_FOR_FORK:
        lock.release()
    _HELD_FOR_FORK.clear()


def _renew_tracker_locks() -> None:
    """In a forked child: each tracker gets a free lock (the parent's threads are not there to free theirs)."""
    _HELD_FOR_FORK.clear()
    for tracker in list(_LIVE_TRACKERS):
        tracker._lock = threading.RLock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(before=_hold_tracker_locks, after_in_parent=_release_tracker_locks,
                        after_in_child=_renew_tracker_locks)  # fmt: skip


def _is_count_to_report(count: int) -> bool:
    """True for 1, 10, 100, ...: a cause repeated a million times warns 7 times, not a million."""
    while count >= 10 and count % 10 == 0:
        count //= 10
    return count == 1


class Track:
    """One object's history: times, ground positions and its current velocity.

    The velocity is the slope of a least-squares line through the last
    VELOCITY_WINDOW samples of each axis: the fitted derivative, refreshed on
    every update (for all updated tracks at once, see fitted_velocities).
    """

    def __init__(self, track_id: int, t: float, xy):
        self.id = track_id
        self.t = [float(t)]
        self.xy = [np.asarray(xy, dtype=np.float64)]
        self.missed = 0
        self.velocity = np.zeros(2)

    def __repr__(self) -> str:
        return f"Track(id={self.id}, {len(self.t)} samples, missed={self.missed})"

    def predict(self, t: float) -> np.ndarray:
        return self.xy[-1] + self.velocity * (t - self.t[-1])

    def add(self, t: float, xy) -> None:
        self.t.append(float(t))
        self.xy.append(np.asarray(xy, dtype=np.float64))
        self.missed = 0


def fitted_velocities(tracks: list[Track], window: int = VELOCITY_WINDOW) -> np.ndarray:
    """(dx/dt, dy/dt) per track: least-squares slopes over the last `window` samples, all tracks in one pass."""
    t = np.full((len(tracks), window), np.nan)
    xy = np.full((len(tracks), window, 2), np.nan)
    for k, track in enumerate(tracks):
        n = min(window, len(track.t))
        t[k, :n] = track.t[-n:]
        xy[k, :n] = track.xy[-n:]
    with np.errstate(invalid="ignore", divide="ignore"):
        dt = t - np.nanmean(t, axis=1, keepdims=True)
        dxy = xy - np.nanmean(xy, axis=1, keepdims=True)
        slope = np.nansum(dt[..., None] * dxy, axis=1) / np.nansum(dt**2, axis=1)[:, None]
    return np.where(np.isfinite(slope), slope, 0.0)


class NearestNeighbourTracker:
    """Optimal assignment (rf.linear_sum_assignment, in C++) of observations to nearest predictions.

    An observation joins the track whose constant-velocity prediction is nearest,
    if within ``max_distance`` (ground units); unmatched observations start new
    tracks; a track survives ``max_missed`` frames without a match.
    """

    def __init__(self, max_distance: float = 1.0, max_missed: int = 5):
        if not max_distance > 0:
            raise ValueError("max_distance must be > 0 (ground units)")
        if max_missed < 0:
            raise ValueError("max_missed must be >= 0")
        self.max_distance, self.max_missed = float(max_distance), int(max_missed)
        self.tracks: dict[int, Track] = {}
        self._next_id = 0
        self._frame = 0

    def __repr__(self) -> str:
        return (f"NearestNeighbourTracker(max_distance={self.max_distance}, max_missed={self.max_missed}; "
                f"{len(self.active())} active of {len(self.tracks)} tracks)")  # fmt: skip

    def active(self) -> list[Track]:
        return [track for track in self.tracks.values() if track.missed <= self.max_missed]

    def update(self, observations, t: float | None = None) -> NDArray[np.int64]:
        """Assigns track ids to `observations` (and stores them in observations.track_id); -1 for invalid rows."""
        if t is None:
            t = observations.t if observations.t is not None else float(self._frame)
        self._frame += 1
        ids = np.full(len(observations.valid), -1, np.int64)
        rows = np.flatnonzero(observations.valid)
        points = observations.xy[rows]
        tracks = self.active()
        matched_tracks: set[int] = set()
        if len(rows) and tracks:
            predicted = np.array([track.predict(t) for track in tracks])
            cost = np.linalg.norm(points[:, None, :] - predicted[None, :, :], axis=2)
            gated = np.where(cost <= self.max_distance, cost, 1e12)
            for r, c in zip(*linear_sum_assignment(gated)):
                if cost[r, c] <= self.max_distance:
                    tracks[c].add(t, points[r])
                    ids[rows[r]] = tracks[c].id
                    matched_tracks.add(tracks[c].id)
        updated = [self.tracks[i] for i in matched_tracks]
        if updated:
            for track, velocity in zip(updated, fitted_velocities(updated)):
                track.velocity = velocity
        for k, row in enumerate(rows):
            if ids[row] < 0:
                self.tracks[self._next_id] = Track(self._next_id, t, points[k])
                ids[row] = self._next_id
                matched_tracks.add(self._next_id)
                self._next_id += 1
        for track in tracks:
            if track.id not in matched_tracks:
                track.missed += 1
        observations.track_id = ids
        return ids

    def trajectories(self, min_length: int = 1) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """{track id: (t, xy)} for every track with at least `min_length` samples, ready for smooth_trajectory."""
        return {
            track.id: (np.asarray(track.t), np.asarray(track.xy))
            for track in self.tracks.values()
            if len(track.t) >= min_length
        }


@dataclass
class TrackEstimate:
    """A live track of ``Tracker``: its state and filtered estimate, and its recent observed history.

    ``position`` and ``velocity`` are ground-frame 2-vectors (units and units/s),
    ``position_cov`` and ``velocity_cov`` their 2x2 covariances (of the IMM's
    mixture); ``manoeuvre_probability`` is the probability of the manoeuvring
    model (0 with ``manoeuvre_sigma=0``); ``height`` and ``height_sigma`` the
    object's physical height and its sigma (m, the size cue; NaN when no
    observation gave one); ``box`` the track's box [x1, y1, x2, y2] predicted
    to the tracker's time (pixels, the overlap cue; NaN when no observation
    gave one); ``t`` (K,) and
    ``xy`` (K, 2) hold the times and observed positions last assigned to it (at
    most the tracker's ``keep_history``), oldest first.
    """

    id: int
    state: str
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    position_cov: NDArray[np.float64]
    velocity_cov: NDArray[np.float64]
    manoeuvre_probability: float = 0.0
    height: float = math.nan
    height_sigma: float = math.nan
    box: NDArray[np.float64] = field(default_factory=lambda: np.full(4, np.nan), repr=False)
    t: NDArray[np.float64] = field(default_factory=lambda: np.empty(0), repr=False)
    xy: NDArray[np.float64] = field(default_factory=lambda: np.empty((0, 2)), repr=False)

    def __repr__(self) -> str:
        x, y = self.position
        vx, vy = self.velocity
        sx, sy = np.sqrt(np.diag(self.position_cov))
        return (f"TrackEstimate(id={self.id}, state={self.state!r}, position=({x:.3f}, {y:.3f}) +- ({sx:.3f}, "
                f"{sy:.3f}), velocity=({vx:.3f}, {vy:.3f}), manoeuvre_probability={self.manoeuvre_probability:.3f}, "
                f"height={self.height:.3f}, {len(self.t)} points)")  # fmt: skip


@dataclass
class FinishedTrack:
    """A deleted track's observed history (at most keep_history points) and the state it ended in."""

    id: int
    last_state: str
    t: NDArray[np.float64] = field(repr=False)
    xy: NDArray[np.float64] = field(repr=False)


@dataclass(frozen=True)
class NoiseConsistency:
    """How one source's observations agree with the tracks (``Tracker.consistency()``).

    ``mean_nis`` is the mean normalised innovation squared r'S^-1 r of its
    matched pairs over about ``noise_window`` of them, with the scaled noise: 2
    (its degrees of freedom) when honest, NaN before any pair. ``scale`` is the
    pair of variance scales in use, along the major axis of the source's
    covariances and across it (1, 1 until 30 pairs, or with adapt_noise=False).
    ``count`` is the pairs seen.
    """

    source: int
    count: int
    mean_nis: float
    scale: tuple[float, float]


class CallbackError(RuntimeError):
    """``on_finished`` raised: the update itself completed, and every finished track was kept.

    ``observations`` is the frame's Observations (tracked), ``errors`` every
    exception the callback raised in that update (the first is also the cause).
    """

    def __init__(self, message: str, observations, errors: list[BaseException]):
        super().__init__(message)
        self.observations, self.errors = observations, errors


def check_count(name: str, value) -> None:
    """TypeError unless value is an integer (an int, a numpy integer, or an integral float)."""
    integral = isinstance(value, (int, np.integer)) or (isinstance(value, float) and value.is_integer())
    if isinstance(value, bool) or not integral:
        raise TypeError(f"{name} must be an integer, got {value!r}")


def _is_real(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def _finite_above(low: float, inclusive: bool = False):
    return lambda v: _is_real(v) and math.isfinite(v) and (v >= low if inclusive else v > low)


# Each Tracker setting's rule: (test, what it must be). check_settings applies
# the rules of the settings it is given; counts are integers first (TypeError).
_SETTING_RULES = {
    "accel_sigma": (_finite_above(0), "a finite value > 0 (m/s^2)"),
    "manoeuvre_sigma": (
        _finite_above(0, True),
        "a finite value >= 0 (m/s^2; 0 for the constant-velocity filter alone)",
    ),
    "manoeuvre_rate": (_finite_above(0), "a finite value > 0 (mode switches per second)"),
    "gate": (lambda v: _is_real(v) and 0 < v < 1, "a probability in (0, 1), e.g. 0.997"),
    "max_distance": (lambda v: _is_real(v) and v > 0, "> 0 (ground units), or math.inf for none"),
    "n_init": (lambda v: v >= 1, "an integer >= 1"),
    "max_missed": (lambda v: v >= 0, "an integer >= 0"),
    "tentative_misses": (lambda v: v >= 0, "an integer >= 0"),
    "measurement_sigma": (_finite_above(0), "a finite value > 0 (ground units)"),
    "initial_speed_sigma": (_finite_above(0), "a finite value > 0 (units/s)"),
    "keep_finished": (lambda v: v >= 0, "an integer >= 0"),
    "keep_history": (lambda v: v >= 0, "an integer >= 0 (points kept per live track)"),
    "capacity": (lambda v: v >= 1, "an integer >= 1 (live tracks, and observations per update)"),
    "noise_window": (lambda v: v >= 1, "an integer >= 1 (pairs averaged per source)"),
    "score_threshold": (
        lambda v: v is None or (_is_real(v) and math.isfinite(v)),
        "a finite detector score (e.g. 0.5), or None",
    ),
    "iou_weight": (
        lambda v: _is_real(v) and 0 <= v <= 1e6,
        "a weight in [0, 1e6] (the cost of boxes that do not overlap; 0: the cue is off)",
    ),
    "max_delay": (_finite_above(0, True), "seconds >= 0 (0: refuse every late update)"),
    "dt": (lambda v: v is None or (_is_real(v) and math.isfinite(v) and v > 0), "seconds > 0, or None"),
}
_COUNT_SETTINGS = ("n_init", "max_missed", "keep_finished", "keep_history", "capacity", "tentative_misses",
                   "noise_window")  # fmt: skip
_FLAG_SETTINGS = ("adapt_noise", "size_cue")


def check_settings(**settings) -> None:
    """TypeError or ValueError naming the first Tracker setting that breaks its rule (_SETTING_RULES)."""
    for name in _FLAG_SETTINGS:
        if name in settings and not isinstance(settings[name], (bool, np.bool_)):
            raise TypeError(f"{name} must be True or False, got {settings[name]!r}")
    for name in _COUNT_SETTINGS:
        if name in settings:
            check_count(name, settings[name])
    if "on_finished" in settings and not (settings["on_finished"] is None or callable(settings["on_finished"])):
        raise TypeError(f"on_finished must be a callable taking a FinishedTrack, or None, got "
                        f"{settings['on_finished']!r}")  # fmt: skip
    for name, value in settings.items():
        if name not in _SETTING_RULES:
            continue
        if not (_is_real(value) or (value is None and name in ("dt", "score_threshold"))):
            raise TypeError(f"{name} must be a number, got {value!r}")
        test, rule = _SETTING_RULES[name]
        if not test(value):
            raise ValueError(f"{name} must be {rule}, got {value!r}")


# A saved Tracker's attributes besides its lock (__setstate__ fills in those that older states lack).
_SAVED_ATTRIBUTES = ("dt", "_last_time", "accel_sigma", "gate", "max_distance", "n_init", "max_missed",
                     "tentative_misses", "measurement_sigma", "adapt_noise", "noise_window", "manoeuvre_sigma",
                     "manoeuvre_rate", "score_threshold", "size_cue", "iou_weight", "on_finished", "_core",
                     "_finished", "_last_finished", "_frame")  # fmt: skip


def check_saved_state(state) -> None:
    """ValueError (TypeError for a state that is not a dict) unless `state` is a Tracker's saved __dict__."""
    if not isinstance(state, dict):
        raise TypeError(f"Tracker state must be the dict a Tracker pickles, got {type(state).__name__}")
    missing = [name for name in _SAVED_ATTRIBUTES if name not in state]
    unknown = [name for name in state if name not in _SAVED_ATTRIBUTES]
    if missing or unknown:
        raise ValueError(f"Tracker state: not a saved Tracker (missing {missing}, unknown {unknown})")
    if not isinstance(state["_core"], _KalmanTracker):
        raise ValueError(f"Tracker state: _core must be the compiled tracker, got {type(state['_core']).__name__}")
    finished, last = state["_finished"], state["_last_finished"]
    if not isinstance(finished, deque) or finished.maxlen is None or not isinstance(last, list):
        raise ValueError("Tracker state: the finished tracks must be a bounded deque and a list")
    if not all(isinstance(track, FinishedTrack) for track in (*finished, *last)):
        raise ValueError("Tracker state: the finished tracks must be FinishedTrack values")
    last_time, frame = state["_last_time"], state["_frame"]
    if not (last_time is None or (_is_real(last_time) and math.isfinite(last_time))):
        raise ValueError(f"Tracker state: the last update's time must be finite or None, got {last_time!r}")
    if not (isinstance(frame, int) and frame >= 0):
        raise ValueError(f"Tracker state: the frame count must be an integer >= 0, got {frame!r}")
    names = [name for name in _SAVED_ATTRIBUTES if name in _SETTING_RULES or name in _FLAG_SETTINGS]
    try:
        check_settings(**{name: state[name] for name in names}, on_finished=state["on_finished"])
    except (TypeError, ValueError) as error:
        raise ValueError(f"Tracker state: {error}") from None


ZED_STATES = {"tentative": "off", "confirmed": "ok", "coasting": "searching"}  # ZED's OBJECT_TRACKING_STATE


class Tracker:
    """IMM Kalman tracking in the ground frame (C++, tracker.hpp).

    Each track's state is (x, y, vx, vy). Prediction over dt uses white
    acceleration noise of density ``accel_sigma``**2 (m/s^2). People turn,
    stop and start, so each track runs two such constant-velocity models, a
    quiet one (``accel_sigma``) and a manoeuvring one (``manoeuvre_sigma``,
    default 10 m/s^2), as an interacting multiple model filter: the modes
    switch at ``manoeuvre_rate`` per second each way, each update weighs them
    by their likelihoods, and a track's estimate, gate and covariance are
    their mixture. ``manoeuvre_sigma=0`` gives the single constant-velocity
    filter.

    Low-score detections (``score_threshold``, off by default): rows whose
    ``observations.score`` is below it are matched in a second pass, only to
    the tracks the other rows left unmatched, and never start a track, as
    ByteTrack does. An occluded person's weak detection then keeps the track,
    and clutter starts none. Rows without a score (NaN) count as high.

    Physical size (``size_cue``, default on): where the observations carry
    ``height`` and ``height_sigma`` (metres: the box height times the range,
    which Pipeline fills wherever the range does not come from the box height
    itself, i.e. not for a SizePrior alone), each track keeps a height
    estimate, and a pair's association cost gains (H_obs - H_track)^2 / (var_obs
    + var_track), capped at the gate so that an occluded (short) box never
    rules its track out. Two people of different heights who meet at one place
    and bearing then keep their identities. ``size_cue=False`` associates on
    position alone.

    Image-plane overlap (``iou_weight``, default 0: off): each track predicts
    its detector box (``observations.xyxy``) with an alpha-beta filter of each
    edge (the edges' rates learnt from the boxes matched, at gain 0.5), and a
    pair's association cost gains ``iou_weight`` * (1 - IoU) of the predicted
    and the observed box: at most ``iou_weight``, so a box cut by occlusion
    never rules its track out. The boxes are one camera's: tracks seen by
    several cameras, or from a camera that turns fast, should leave it off.
    docs/methods.md gives what it changes on the tracking benchmark (little:
    the ground position already holds the box's bearing and size).

    Each observation's
    covariance (``observations.cov``, (N, 2, 2), when the rangers give it; else
    ``measurement_sigma``**2 I) is its measurement noise. Its part repeated in
    every frame (``observations.bias_cov``: a calibration's error, an object's
    height against a size prior) is left out of the filter and added to the
    track's ``position_cov``, as the track's last row had it; where
    ``cov - bias_cov`` is not a covariance, or ``bias_cov`` is not finite with
    non-negative variances, the row is filtered on its whole ``cov`` and keeps
    none (tracker.hpp, PositionObservation). A track and an
    observation may pair when the squared Mahalanobis distance of the
    innovation is within the chi-square quantile of ``gate`` (2 degrees of
    freedom) and the distance within ``max_distance``; pairs are chosen by
    optimal assignment. States: ``tentative`` until ``n_init`` hits,
    ``confirmed``, ``coasting`` while unmatched, deleted after more than
    ``max_missed`` misses in a row; a tentative track is deleted after more
    than ``tentative_misses`` misses in all (default 1: a missed detection
    inside the confirmation window does not end it). Deleted tracks
    leave the live set, so memory and time per update stay flat; their
    histories go to ``finished()`` (the last ``keep_finished``) and to
    ``on_finished(track)``, oldest track first. Each track keeps its last
    ``keep_history`` observed points (default 1000; ``trajectories()``,
    ``active()`` and ``finished()`` hold those), so a track that lives for ever
    costs bounded memory and time. ``capacity`` bounds the live tracks and the
    observations per update (64, 256 or 1024 are built).

    Times: each update's ``t`` (or ``observations.t``). Without times, ``dt``
    (seconds between updates) must be given; the update then comes ``dt``
    after the previous one. Without either, update refuses with a ValueError
    rather than guess a frame rate.

    Late updates (sensors that do not fire together, messages that arrive out
    of order): an update up to ``max_delay`` seconds (default 0.5) earlier
    than the latest one is re-filtered in. The tracker keeps its last 16
    updates, each with the state before it, goes back to the state before the
    first later one, applies the late update and the later ones again in time
    order, and ends exactly where the updates in order would have (the late
    update's ids are returned; the ones applied again keep those they were
    given). An update later than that, or before the oldest kept update, is
    refused: every id is -1, ``refused_updates`` counts it and a
    RuntimeWarning says so (for the 1st, 10th, 100th, ... refused update, so
    that a flood of late data cannot flood stderr or the warnings registry),
    but it is never applied out of order.
    ``late_updates`` counts the ones re-filtered in. ``max_delay=0`` refuses
    every late update and keeps none (keeping them copies the live tracks'
    state at each update: about a tenth of an update's time).

    The covariance update is the Joseph form, kept symmetric and positive
    definite for any time gap and any finite observation variances.

    Noise adaptation (``adapt_noise``, default on): per source (the
    observations' ``sources`` mask; one source when they have none) the tracker
    learns how far the rangers' covariances are off, from the innovations of
    tracks matched after two hits (covariance matching): two variance scales,
    along the covariance's major axis (the line of sight for a camera ranger)
    and across it, each the mean of (u'r)^2/l minus that of u'Pu/l over about
    ``noise_window`` pairs (r and P the quiet model's innovation and predicted
    covariance, so that a liar's excess noise is not explained away as
    manoeuvres), bounded to [1, 1e4] and used after 30 pairs. A
    ranger 10x too confident thus stops gating its own detections out within a
    few hundred pairs. ``consistency()`` reports, per source, the mean
    normalised innovation squared (2 when honest) and the scales in use. With
    ``adapt_noise=False`` the covariances are used as given. The scales also
    absorb what the quiet model misses of lasting manoeuvres, as covariance
    matching cannot tell measurement noise from process noise.

    Thread safety: a Tracker may be shared between threads; its updates (and
    those of Pipelines holding it) are serialised by a lock, in the order the
    threads take it; an update whose time comes before another's is a late one (above).
    ``os.fork`` while another thread updates waits for that update to end, so
    the child gets a whole tracker with its lock free; a daemon thread inside an
    update when the interpreter exits is parked, never aborting the process.
    A Tracker pickles and deep-copies mid-stream (``on_finished`` must then be
    picklable too); the copy continues with identical ids, states and positions,
    and keeps the updates it may re-filter, so that a late update after
    unpickling is re-filtered as the original re-filters it.
    A state to unpickle is checked field by field (finite estimates with
    positive definite covariances, histories of live tracks within
    ``keep_history``, at most ``capacity`` tracks, each length before anything
    of that length is allocated): anything else is a ValueError.

    When ``on_finished`` raises, the update still completes: every finished
    track is kept and handed to the callback, then a ``CallbackError`` carrying
    the frame's Observations (``error.observations``) is raised.
    """

    def __init__(
        self,
        accel_sigma: float = 1.0,
        gate: float = 0.997,
        max_distance: float = math.inf,
        n_init: int = 3,
        max_missed: int = 5,
        *,
        tentative_misses: int = 1,
        measurement_sigma: float = 0.5,
        initial_speed_sigma: float = 2.0,
        keep_finished: int = 1000,
        on_finished: Callable[[FinishedTrack], None] | None = None,
        capacity: int = 256,
        keep_history: int = 1000,
        dt: float | None = None,
        adapt_noise: bool = True,
        noise_window: int = 200,
        manoeuvre_sigma: float = 10.0,
        manoeuvre_rate: float = 1.0,
        score_threshold: float | None = None,
        size_cue: bool = True,
        max_delay: float = 0.5,
        iou_weight: float = 0.0,
    ):
        check_settings(accel_sigma=accel_sigma, gate=gate, max_distance=max_distance, n_init=n_init,
                       max_missed=max_missed, tentative_misses=tentative_misses, measurement_sigma=measurement_sigma,
                       initial_speed_sigma=initial_speed_sigma, keep_finished=keep_finished, capacity=capacity,
                       keep_history=keep_history, dt=dt, adapt_noise=adapt_noise, noise_window=noise_window,
                       manoeuvre_sigma=manoeuvre_sigma, manoeuvre_rate=manoeuvre_rate,
                       score_threshold=score_threshold, size_cue=size_cue, max_delay=max_delay,
                       iou_weight=iou_weight, on_finished=on_finished)  # fmt: skip
        self.dt = None if dt is None else float(dt)
        self._last_time: float | None = None

        self.accel_sigma, self.gate, self.max_distance = float(accel_sigma), float(gate), float(max_distance)
        self.n_init, self.max_missed, self.tentative_misses = int(n_init), int(max_missed), int(tentative_misses)
        self.measurement_sigma = float(measurement_sigma)
        self.adapt_noise, self.noise_window = bool(adapt_noise), int(noise_window)
        self.manoeuvre_sigma, self.manoeuvre_rate = float(manoeuvre_sigma), float(manoeuvre_rate)
        self.score_threshold = None if score_threshold is None else float(score_threshold)
        self.size_cue = bool(size_cue)
        self.iou_weight = float(iou_weight)
        self.on_finished = on_finished
        self._core = _KalmanTracker(
            self.accel_sigma, self.gate, self.max_distance, self.n_init, self.max_missed,
            float(initial_speed_sigma), int(capacity), int(keep_history), int(tentative_misses),
            self.adapt_noise, self.noise_window, self.manoeuvre_sigma, self.manoeuvre_rate, self.size_cue,
            float(max_delay), self.iou_weight,
        )  # fmt: skip
        self._finished: deque[FinishedTrack] = deque(maxlen=int(keep_finished))
        self._last_finished: list[FinishedTrack] = []  # deleted by the last update
        self._frame = 0
        self._lock = threading.RLock()
        _LIVE_TRACKERS.add(self)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        del state["_lock"]
        return state

    def __setstate__(self, state: dict) -> None:
        if not isinstance(state, dict):
            raise TypeError(f"Tracker state must be the dict a Tracker pickles, got {type(state).__name__}")
        state = dict(state)
        state.setdefault("size_cue", False)  # saved before the size cue: it ran without
        state.setdefault("iou_weight", 0.0)  # saved before the overlap cue: it ran without
        state.setdefault("_last_finished", [])  # saved before to_ros reported deleted tracks
        if state.pop("_bias", None):  # kept here before the compiled tracker kept it
            warnings.warn("Tracker: this tracker was saved by an earlier rangefuse, which kept its tracks' "
                          "shared errors (bias_cov) outside its state; each track takes its own back from its "
                          "next observation", RuntimeWarning, stacklevel=2)  # fmt: skip
        check_saved_state(state)
        self.__dict__.update(state)
        self._lock = threading.RLock()
        _LIVE_TRACKERS.add(self)

    def __repr__(self) -> str:
        settings = f"accel_sigma={self.accel_sigma}, gate={self.gate}, n_init={self.n_init}"
        settings += f", max_missed={self.max_missed}"
        return f"Tracker({settings}; {len(self._core.tracks()[0])} live, {len(self._finished)} finished kept)"

    def update(self, observations, t: float | None = None) -> NDArray[np.int64]:
        """Assigns track ids to `observations` (also stored in observations.track_id); -1 for rows not tracked."""
        with self._lock:
            return self.tracked(observations, lambda time: self.core_update(observations, time), t)

    def core_update(self, observations, t: float) -> np.ndarray:
        xy = np.where(np.asarray(observations.valid)[:, None], observations.xy, np.nan)
        cov, sources = getattr(observations, "cov", None), getattr(observations, "sources", None)
        second_pass = self.second_pass(getattr(observations, "score", None))
        height, height_sigma = getattr(observations, "height", None), getattr(observations, "height_sigma", None)
        if height is None or height_sigma is None:
            height = height_sigma = None
        boxes = getattr(observations, "xyxy", None)
        bias = getattr(observations, "bias_cov", None) if cov is not None else None
        ids = self._core.update(xy, cov, t, self.measurement_sigma**2, sources, second_pass, height, height_sigma,
                                boxes, bias)  # fmt: skip
        observations.track_id = ids
        return ids

    def second_pass(self, scores) -> np.ndarray | None:
        """The rows left to the second pass: scores below score_threshold (NaN: none); None without one."""
        if self.score_threshold is None or scores is None:
            return None
        return np.asarray(scores, dtype=np.float64) < self.score_threshold

    @property
    def max_delay(self) -> float:
        """Seconds an update may come before the latest one and still be re-filtered in."""
        return self._core.max_delay

    @property
    def late_updates(self) -> int:
        """Updates that came late (within max_delay) and were re-filtered in."""
        return self._core.late

    @property
    def refused_updates(self) -> int:
        """Updates that came too late (beyond max_delay or the kept updates): refused, not applied."""
        return self._core.refused

    def consistency(self) -> dict[int, NoiseConsistency]:
        """{source mask: NoiseConsistency} for every source seen (0: observations without ``sources``)."""
        with self._lock:
            rows = self._core.consistency()
        return {source: NoiseConsistency(source, count, nis, scale) for source, count, nis, scale in rows}

    def tracked(self, observations, run, t):
        """run(time) under the lock at the update's time, then the hand-over of finished tracks.

        The update's time is t, else observations.t, else the last update's
        time plus ``dt`` (0 for the first); a failed update changes no time. Returns run's result, or raises
        CallbackError (observations attached) when on_finished raised.
        """
        with self._lock:
            time = self.update_time(observations, t)
            refused = self._core.refused
            result = run(time)
            self._frame += 1
            self._last_time = time if self._last_time is None else max(self._last_time, time)
            if self._core.refused > refused:
                self.warn_refused(time)
            self.set_track_states(result if observations is None else observations)
            errors = self.hand_over_finished()
        if errors:
            frame = result if observations is None else observations
            message = f"on_finished raised {errors[0]!r}; the update completed and kept every finished track"
            raise CallbackError(message + " (error.observations has the frame)", frame, errors) from errors[0]
        return result

    def warn_refused(self, time: float) -> None:
        """A RuntimeWarning for the 1st, 10th, 100th, ... refused update; refused_updates counts every one."""
        count = self._core.refused
        if not _is_count_to_report(count):
            return
        warnings.warn(f"Tracker: an update at t={time} is more than max_delay={self._core.max_delay} s before the "
                      f"latest (t={self._last_time}) or before the updates kept: refused, not applied; "
                      f"{count} refused so far (refused_updates counts them; this warning repeats only at the "
                      f"10th, 100th, ...)", RuntimeWarning, stacklevel=4)  # fmt: skip

    def set_track_states(self, observations) -> None:
        """observations.track_state: each row's track state after the update (None where not tracked)."""
        observations.track_state = ROW_STATES[self._core.row_states(observations.track_id)]

    def update_time(self, observations, t) -> float:
        """The time of the next update (seconds); a ValueError when there is none and no dt."""
        if t is None:
            t = getattr(observations, "t", None)
        if t is not None:
            return float(t)
        if self.dt is None:
            raise ValueError("the observations have no time: pass t= to update() or Pipeline.process(), or build "
                             "the Tracker with dt= (seconds between updates)")  # fmt: skip
        return 0.0 if self._last_time is None else self._last_time + self.dt

    def hand_over_finished(self) -> list[BaseException]:
        """Tracks deleted by the last update go to finished() and on_finished, oldest first.

        Every track reaches finished() before any callback runs; the callback's
        exceptions are returned, not raised, so none is lost.
        """
        done = [
            FinishedTrack(i, STATES[state], times, points) for i, state, times, points in self._core.take_finished()
        ]
        self._last_finished = done
        if self._finished.maxlen:
            self._finished.extend(done)
        errors: list[BaseException] = []
        if self.on_finished is not None:
            for track in done:
                try:
                    self.on_finished(track)
                except Exception as error:  # raised after the update, see tracked()
                    errors.append(error)
        return errors

    def active(self) -> list[TrackEstimate]:
        """The live tracks (tentative, confirmed and coasting), oldest first, with their filtered estimates."""
        with self._lock:
            ids, states, x, p, manoeuvre, height, height_sigma, box, bias = self._core.tracks()
            history = self._core.histories()
        out = []
        for k, track_id in enumerate(ids.tolist()):
            times, points = history.get(track_id, (np.empty(0), np.empty((0, 2))))
            position_cov = p[k, :2, :2] + bias[k]  # the filter's and its last observation's bias
            estimate = (x[k, :2].copy(), x[k, 2:].copy(), position_cov, p[k, 2:, 2:].copy())
            size = float(height[k]), float(height_sigma[k])
            cues = (float(manoeuvre[k]), *size, box[k].copy())
            out.append(TrackEstimate(track_id, STATES[states[k]], *estimate, *cues, times, points))
        return out

    def finished(self) -> list[FinishedTrack]:
        """The most recently deleted tracks (at most keep_finished), oldest first."""
        return list(self._finished)

    def trajectories(self, min_length: int = 1) -> dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]]:
        """{track id: (t, xy)} of observed positions, kept finished tracks and live ones, for smooth_trajectory."""
        with self._lock:
            out = {f.id: (f.t, f.xy) for f in self._finished if len(f.t) >= min_length}
            out.update(self._core.histories(min_length))
        return out

    def to_ros(self, frame_id: str = "base_link", stamp: float | None = None, *,
               tracking_state: bool = False) -> list[dict[str, object]]:  # fmt: skip
        """The live tracks as dicts shaped like derived_object_msgs/ObjectWithCovariance.

        Field names are the message's own (``pose.pose.position.x``,
        ``pose.covariance`` as 36 row-major entries of (x, y, z, roll, pitch,
        yaw), ``twist.twist.linear``, ``detection_level`` = OBJECT_TRACKED, ...),
        ready for ``rosidl_runtime_py.set_message_fields``; no ROS import.
        Only the (x, y) blocks of the covariances are estimated; the rows and
        columns of z and the angles are zero. ``stamp`` is in seconds and
        defaults to the last update's time.

        ``tracking_state=True`` adds ZED's ``tracking_state`` to each dict
        (a key the ROS message lacks, so off by default): "off" for a
        tentative track, "ok" for a confirmed one, "searching" for one
        coasting unseen; and one dict per track the last update deleted,
        "terminated", at its last observed position with a zero (unknown)
        covariance (none when ``keep_history=0`` kept no position).
        """
        with self._lock:  # the live tracks and the deleted ones of one update
            tracks, ended = self.active(), list(self._last_finished)
            if stamp is None:
                stamp = self._last_time
        messages = []
        for track in tracks:
            message = object_message(track.id, OBJECT_TRACKED, track.position, track.position_cov, frame_id, stamp,
                                     velocity=track.velocity, velocity_cov=track.velocity_cov)  # fmt: skip
            if tracking_state:
                message["tracking_state"] = ZED_STATES[track.state]
            messages.append(message)
        if not tracking_state:
            return messages
        for gone in ended:
            if len(gone.xy):
                message = object_message(gone.id, OBJECT_TRACKED, gone.xy[-1], np.zeros((2, 2)), frame_id, stamp)
                messages.append({**message, "tracking_state": "terminated"})
        return messages
