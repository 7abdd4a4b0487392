"""Association of observations over frames in the ground frame."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from ._core import fit_polynomial


class Track:
    """One object's history: times, ground positions and its current velocity."""

    def __init__(self, track_id: int, t: float, xy):
        self.id = track_id
        self.t = [float(t)]
        self.xy = [np.asarray(xy, dtype=np.float64)]
        self.missed = 0
        self.velocity = np.zeros(2)

    def predict(self, t: float) -> np.ndarray:
        return self.xy[-1] + self.velocity * (t - self.t[-1])

    def add(self, t: float, xy) -> None:
        self.t.append(float(t))
        self.xy.append(np.asarray(xy, dtype=np.float64))
        self.missed = 0
        self.velocity = self._fitted_velocity()

    def _fitted_velocity(self, window: int = 10) -> np.ndarray:
        """Derivative at the newest sample of a degree <= 2 fit over the last `window` samples."""
        t = np.asarray(self.t[-window:])
        xy = np.asarray(self.xy[-window:])
        if len(t) < 2 or np.ptp(t) == 0:
            return np.zeros(2)
        degree = min(2, len(t) - 1)
        return np.array([fit_polynomial(t, xy[:, k], degree).derivative()(t[-1]) for k in range(2)])


class Tracker:
    """Optimal assignment (scipy's linear_sum_assignment) of observations to tracks.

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

    def active(self) -> list[Track]:
        return [track for track in self.tracks.values() if track.missed <= self.max_missed]

    def update(self, observations, t: float | None = None) -> np.ndarray:
        """Assigns track ids to `observations` (and stores them in observations.track_id); -1 for invalid rows."""
        if t is None:
            t = observations.t if observations.t is not None else float(self._frame)
        self._frame += 1
        ids = np.full(len(observations), -1, np.int64)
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
