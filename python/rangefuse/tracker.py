"""Association of observations over frames in the ground frame."""

from __future__ import annotations

import numpy as np

from ._core import linear_sum_assignment

VELOCITY_WINDOW = 10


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


class Tracker:
    """Optimal assignment (rf.linear_sum_assignment, in C++) of observations to tracks.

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
        return (f"Tracker(max_distance={self.max_distance}, max_missed={self.max_missed}; "
                f"{len(self.active())} active of {len(self.tracks)} tracks)")  # fmt: skip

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
