"""rf.Tracker, the C++ Kalman tracker, against references that do not come from it.

- The filter: a textbook constant-velocity Kalman filter written here in numpy.
- Consistency: the NEES of confirmed tracks on scenes whose noise is white and
  follows the models, inside its 95 % chi-square bounds (independent runs).
- Tracking quality: py-motmetrics (MOTA, IDF1, ID switches) on seeded crossing
  pedestrians with missed detections and the size prior's height spread,
  against the nearest-neighbour tracker at its defaults and at its best gate.
- Endless streams: 10^5 updates with people coming and going, flat memory
  (tracemalloc) and flat time per update.
"""

from __future__ import annotations

import math
import pickle
import time
import tracemalloc
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.stats
from conftest import require_module

import rangefuse as rf

DT = 0.1
# A track matches a person within this ground distance: the size prior's range
# spread at 6-14 m (7 % of the range, 1 sigma) is up to a metre.
MATCH_METRES = 2.0


def frame(xy, cov=None, t=None):
    """The parts of Observations a tracker reads."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    return SimpleNamespace(xy=xy, valid=np.isfinite(xy).all(axis=1), cov=cov, t=t, track_id=None)


# --- the filter against numpy ------------------------------------------------


def reference_filter(zs, rs, accel_sigma, speed_sigma):
    """Constant velocity, discrete white-noise acceleration, the first measurement as the initial state."""
    x = np.array([*zs[0], 0.0, 0.0])
    p = np.zeros((4, 4))
    p[:2, :2] = rs[0]
    p[2:, 2:] = np.eye(2) * speed_sigma**2
    f = np.eye(4)
    f[0, 2] = f[1, 3] = DT
    g = np.array([[DT**2 / 2, 0], [0, DT**2 / 2], [DT, 0], [0, DT]])
    q = accel_sigma**2 * g @ g.T
    h = np.eye(2, 4)
    out = [(x.copy(), p.copy())]
    for z, r in zip(zs[1:], rs[1:]):
        x, p = f @ x, f @ p @ f.T + q
        s = h @ p @ h.T + r
        k = p @ h.T @ np.linalg.inv(s)
        x = x + k @ (z - h @ x)
        p = (np.eye(4) - k @ h) @ p
        out.append((x.copy(), p.copy()))
    return out


def reference_imm(zs, rs, times, sigmas, rate, speed_sigma):
    """The IMM of Bar-Shalom, Li and Kirubarajan (2001), 11.6.6, over constant-velocity models of the given
    process noises; mode switches of `rate` per second each way. Yields (mixed x, mixed P, mode probabilities)."""
    m = len(sigmas)
    x0 = np.array([*zs[0], 0.0, 0.0])
    p0 = np.zeros((4, 4))
    p0[:2, :2], p0[2:, 2:] = rs[0], np.eye(2) * speed_sigma**2
    xs, ps, mu = np.tile(x0, (m, 1)), np.tile(p0, (m, 1, 1)), np.full(m, 1.0 / m)
    h = np.eye(2, 4)

    def mixture(weights, xs, ps):
        x = weights @ xs
        d = xs - x
        return x, np.einsum("j,jab->ab", weights, ps + d[:, :, None] * d[:, None, :])

    yield (*mixture(mu, xs, ps), mu.copy())
    for k in range(1, len(zs)):
        dt = times[k] - times[k - 1]
        switch = (1 - np.exp(-2 * rate * dt)) / 2  # symmetric two-state chain
        pi = np.array([[1 - switch, switch], [switch, 1 - switch]])
        c = pi.T @ mu
        w = pi * mu[:, None] / c[None, :]
        mixed = [mixture(w[:, j], xs, ps) for j in range(m)]
        f = np.eye(4)
        f[0, 2] = f[1, 3] = dt
        g = np.array([[dt**2 / 2, 0], [0, dt**2 / 2], [dt, 0], [0, dt]])
        likelihood = np.zeros(m)
        for j, (x, p) in enumerate(mixed):
            x, p = f @ x, f @ p @ f.T + sigmas[j] ** 2 * g @ g.T
            s = h @ p @ h.T + rs[k]
            likelihood[j] = scipy.stats.multivariate_normal(h @ x, s).pdf(zs[k])
            gain = p @ h.T @ np.linalg.inv(s)
            xs[j], ps[j] = x + gain @ (zs[k] - h @ x), (np.eye(4) - gain @ h) @ p
        mu = c * likelihood / (c @ likelihood)
        yield (*mixture(mu, xs, ps), mu.copy())


def test_one_track_follows_the_textbook_imm_through_a_turn():
    """The default Tracker against a numpy/scipy IMM, on a walker who turns at 90 deg/s, then stops."""
    rng = np.random.default_rng(14)
    times = np.cumsum(rng.uniform(0.05, 0.15, 60))
    heading = np.where(times < 2, 0.0, np.minimum(times - 2, 1.0) * np.pi / 2 + 0.3)
    speed = np.clip(1.4 - 1.5 * (times - 4.5), 0.0, 1.4)  # stops at 1.5 m/s^2
    steps = np.diff(times, prepend=times[0])[:, None] * speed[:, None]
    truth = np.cumsum(steps * np.column_stack([np.cos(heading), np.sin(heading)]), axis=0) + [6.0, -1.0]
    rs = []
    for _ in times:
        a = rng.normal(size=(2, 2)) * 0.1
        rs.append(a @ a.T + np.eye(2) * 0.005)
    zs = [p + rng.multivariate_normal([0, 0], r) for p, r in zip(truth, rs)]
    tracker = rf.Tracker(n_init=1, adapt_noise=False)  # IMM at its defaults: 1 and 10 m/s^2, 1 switch/s
    reference = reference_imm(zs, rs, times, (1.0, 10.0), 1.0, 2.0)
    manoeuvring = []
    for k, (z, r) in enumerate(zip(zs, rs)):
        tracker.update(frame(z, cov=r[None]), t=times[k])
        (track,) = tracker.active()
        x, p, mu = next(reference)
        np.testing.assert_allclose(track.position, x[:2], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(track.velocity, x[2:], rtol=1e-9, atol=1e-11)
        np.testing.assert_allclose(track.position_cov, p[:2, :2], rtol=1e-9, atol=1e-14)
        np.testing.assert_allclose(track.velocity_cov, p[2:, 2:], rtol=1e-9, atol=1e-14)
        assert track.manoeuvre_probability == pytest.approx(mu[1], abs=1e-10)
        manoeuvring.append(track.manoeuvre_probability)
    manoeuvring = np.array(manoeuvring)
    straight, turn = manoeuvring[(times > 1) & (times < 2)], manoeuvring[(times > 2) & (times < 3.2)]
    assert turn.mean() > 1.2 * straight.mean()  # the turn is seen as a manoeuvre (0.29 against 0.19)


def test_one_track_follows_the_textbook_kalman_filter():
    rng = np.random.default_rng(5)
    n = 40
    truth = np.column_stack([3 + 0.8 * DT * np.arange(n), -2 + 0.3 * DT * np.arange(n)])
    rs = []
    for _ in range(n):
        a = rng.normal(size=(2, 2)) * 0.2
        rs.append(a @ a.T + np.eye(2) * 0.01)
    zs = [p + rng.multivariate_normal([0, 0], r) for p, r in zip(truth, rs)]
    tracker = rf.Tracker(accel_sigma=0.7, n_init=1, initial_speed_sigma=1.5, adapt_noise=False, manoeuvre_sigma=0)
    for k, (z, r) in enumerate(zip(zs, rs)):
        tracker.update(frame(z, cov=r[None]), t=k * DT)
        (track,) = tracker.active()
        x, p = reference_filter(zs[: k + 1], rs[: k + 1], 0.7, 1.5)[-1]
        np.testing.assert_allclose(track.position, x[:2], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(track.velocity, x[2:], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(track.position_cov, p[:2, :2], rtol=1e-9, atol=1e-14)
        np.testing.assert_allclose(track.velocity_cov, p[2:, 2:], rtol=1e-9, atol=1e-14)


def test_association_is_scipys_optimal_assignment_on_the_gated_mahalanobis_costs():
    """Each update pairs tracks and observations as scipy's linear_sum_assignment does on d^2 with the gates.

    People stand in tight groups, so the allowed pairs form clusters of several
    tracks (the tracker assigns cluster by cluster); the reference predicts
    every track in numpy and assigns over the whole matrix.
    """
    optimize = require_module("scipy.optimize")
    stats = require_module("scipy.stats")
    rng = np.random.default_rng(21)
    groups = rng.uniform([4, -10], [30, 10], (12, 2))
    people = (groups[:, None] + rng.normal(0, 0.4, (12, 4, 2))).reshape(-1, 2)
    cov = np.broadcast_to(np.diag([0.09, 0.04]), (len(people), 2, 2)).copy()
    accel, gate, max_distance = 1.5, 0.99, 1.5
    tracker = rf.Tracker(accel_sigma=accel, gate=gate, max_distance=max_distance, n_init=1, max_missed=3,
                         adapt_noise=False, manoeuvre_sigma=0)  # fmt: skip
    threshold = stats.chi2.ppf(gate, 2)
    q = accel**2 * np.array([[DT**4 / 4, DT**3 / 2], [DT**3 / 2, DT**2]])
    checked_pairs = 0
    for step in range(12):
        z = people + 0.2 * step * DT + rng.normal(0, 0.25, people.shape)
        z = z[rng.permutation(len(z))[: len(z) - rng.integers(0, 5)]]  # some people missed
        ids_before, _, x, p = tracker._core.tracks()[:4]
        ids = tracker.update(frame(z, cov[: len(z)], t=step * DT))
        if not len(ids_before):
            continue
        cost = np.full((len(ids_before), len(z)), np.inf)
        for r in range(len(ids_before)):
            xp = x[r, :2] + DT * x[r, 2:]
            pp = p[r].copy()
            f = np.eye(4)
            f[0, 2] = f[1, 3] = DT
            pp = f @ pp @ f.T
            pp[np.ix_([0, 2], [0, 2])] += q
            pp[np.ix_([1, 3], [1, 3])] += q
            for c in range(len(z)):
                res = z[c] - xp
                d2 = res @ np.linalg.inv(pp[:2, :2] + cov[c]) @ res
                if d2 <= threshold and np.hypot(*res) <= max_distance:
                    cost[r, c] = d2
        big = 4 * threshold * (cost.size + 1)
        rows, cols = optimize.linear_sum_assignment(np.where(np.isfinite(cost), cost, big))
        expected = {int(c): int(ids_before[r]) for r, c in zip(rows, cols) if np.isfinite(cost[r, c])}
        got = {c: int(i) for c, i in enumerate(ids) if int(i) in set(ids_before.tolist())}
        assert got == expected, step
        checked_pairs += len(expected)
    assert checked_pairs > 300


def test_states_follow_n_init_and_max_missed():
    finished = []
    tracker = rf.Tracker(n_init=3, max_missed=2, on_finished=finished.append, keep_finished=1)
    states = []
    for k in range(8):
        seen = k < 4  # four hits, then misses
        tracker.update(frame([[5.0 + 0.1 * k, 1.0]] if seen else np.empty((0, 2))), t=k * DT)
        states.append([track.state for track in tracker.active()])
    assert states == [["tentative"], ["tentative"], ["confirmed"], ["confirmed"], ["coasting"], ["coasting"], [], []]
    assert [(f.id, f.last_state, len(f.t)) for f in finished] == [(0, "coasting", 4)]
    tracker.update(frame([[20.0, 0.0]]), t=1.0)  # a tentative track survives one miss, dies on its second
    tracker.update(frame(np.empty((0, 2))), t=1.1)
    assert [t.state for t in tracker.active()] == ["tentative"]
    tracker.update(frame(np.empty((0, 2))), t=1.2)
    assert [f.last_state for f in finished] == ["coasting", "tentative"]
    assert [f.id for f in tracker.finished()] == [1]  # keep_finished=1 keeps the last only


def test_bad_arguments_are_refused_with_their_names():
    bad = {"gate": 1.0, "accel_sigma": 0, "n_init": 0, "max_missed": -1, "measurement_sigma": math.nan}
    for name, value in bad.items():
        with pytest.raises(ValueError, match=name):
            rf.Tracker(**{name: value})
    tracker = rf.Tracker(capacity=64)
    with pytest.raises(ValueError, match="capacity"):
        tracker.update(frame(np.ones((65, 2))), t=0.0)
    tracker.update(frame([[1.0, 1.0]]), t=1.0)
    assert tracker.update(frame([[1.0, 1.0]]), t=0.5).tolist() == [0] and tracker.late_updates == 1  # re-filtered
    with pytest.warns(RuntimeWarning, match="refused"):  # beyond max_delay: never applied out of order
        assert tracker.update(frame([[1.0, 1.0]]), t=0.2).tolist() == [-1]
    for name, value in (("t", math.nan), ("t", math.inf)):
        with pytest.raises(ValueError, match="finite"):
            tracker.update(frame([[1.0, 1.0]]), **{name: value})
    with pytest.raises(ValueError, match="capacity must be at most 1024"):
        rf.Tracker(capacity=5000)
    ids = rf.Tracker().update(frame([[np.nan, 1.0], [2.0, 2.0]]), t=0.0)  # an invalid row is not tracked
    assert ids.tolist() == [-1, 0]
    # a noise model of zeros (a singular covariance) falls back to measurement_sigma, not to "untracked"
    ids = rf.Tracker().update(frame([[2.0, 2.0], [5.0, 1.0]], cov=np.zeros((2, 2, 2))), t=0.0)
    assert ids.tolist() == [0, 1]


def test_to_ros_is_shaped_like_object_with_covariance():
    tracker = rf.Tracker(n_init=1)
    tracker.update(frame([[4.0, 1.0]], cov=np.array([[[0.2, 0.05], [0.05, 0.1]]])), t=12.25)
    (message,) = tracker.to_ros(frame_id="odom", stamp=12.25)
    assert message["header"] == {"frame_id": "odom", "stamp": {"sec": 12, "nanosec": 250_000_000}}
    assert message["detection_level"] == 1 and message["id"] == 0
    assert message["pose"]["pose"]["position"] == {"x": 4.0, "y": 1.0, "z": 0.0}
    cov = np.array(message["pose"]["covariance"]).reshape(6, 6)
    np.testing.assert_allclose(cov[:2, :2], [[0.2, 0.05], [0.05, 0.1]])
    assert len(message["twist"]["covariance"]) == 36 and np.count_nonzero(cov[2:]) == 0
    assert set(message) >= {"header", "id", "detection_level", "object_classified", "pose", "twist", "accel",
                            "classification", "classification_certainty", "classification_age"}  # fmt: skip


# --- consistency ---------------------------------------------------------------


def white_noise_run(rng, accel_sigma, frames, targets):
    """Truth by the constant-velocity filter's own motion model, measurements with white noise of known covariance."""
    g = np.array([[DT**2 / 2, 0], [0, DT**2 / 2], [DT, 0], [0, DT]])
    f = np.eye(4)
    f[0, 2] = f[1, 3] = DT
    states = [np.array([10.0 * i, 20.0 * (i % 2), rng.normal(0, 1), rng.normal(0, 1)]) for i in range(targets)]
    tracker = rf.Tracker(accel_sigma=accel_sigma, n_init=3, max_distance=5.0, manoeuvre_sigma=0)
    errors = []
    for k in range(frames):
        rs, zs = [], []
        for i in range(targets):
            states[i] = f @ states[i] + g @ rng.normal(0, accel_sigma, 2)
            a = rng.normal(size=(2, 2)) * 0.3
            r = a @ a.T + np.eye(2) * 0.02
            rs.append(r)
            zs.append(states[i][:2] + rng.multivariate_normal([0, 0], r))
        ids = tracker.update(frame(zs, cov=np.array(rs)), t=k * DT)
        if k == frames - 1:
            by_id = {track.id: track for track in tracker.active() if track.state == "confirmed"}
            for i, track_id in enumerate(ids):
                track = by_id[int(track_id)]
                e = track.position - states[i][:2]
                errors.append(e @ np.linalg.solve(track.position_cov, e))
    return errors


def test_confirmed_tracks_are_consistent_nees_within_chi2_bounds():
    stats = require_module("scipy.stats")
    rng = np.random.default_rng(2024)
    nees = []
    for _ in range(60):
        nees += white_noise_run(rng, accel_sigma=0.5, frames=40, targets=4)
    m = len(nees)
    lo, hi = stats.chi2.ppf([0.025, 0.975], 2 * m) / m
    assert lo <= np.mean(nees) <= hi, (np.mean(nees), lo, hi)


def manoeuvring_run(manoeuvre_sigma, seed, people=8, frames=300):  # None: the default
    """People 30 m apart who turn (up to 1.6 rad/s), stop and start (1.5 m/s^2): motion off both models.

    Returns the confirmed tracks' position NEES (after 2 s), the share inside the 95 % ellipse and the
    tracks started.
    """
    rng = np.random.default_rng(seed)
    pos = np.column_stack([np.arange(people) * 30.0, np.zeros(people)])
    heading, speed = rng.uniform(-np.pi, np.pi, people), rng.uniform(1.0, 1.5, people)
    target, turn = speed.copy(), np.zeros(people)
    tracker = rf.Tracker() if manoeuvre_sigma is None else rf.Tracker(manoeuvre_sigma=manoeuvre_sigma)
    nees = []
    for k in range(frames):
        turn = np.where(rng.random(people) < 0.02, rng.uniform(-1.6, 1.6, people), turn)
        turn = np.where(rng.random(people) < 0.03, 0.0, turn)
        stop = rng.random(people) < 0.01
        target = np.where(stop, np.where(target > 0, 0.0, rng.uniform(1.0, 1.5, people)), target)
        speed = speed + np.clip(target - speed, -1.5 * DT, 1.5 * DT)
        heading = heading + turn * DT
        pos = pos + DT * speed[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])
        a = rng.normal(size=(people, 2, 2)) * 0.15
        rs = a @ a.transpose(0, 2, 1) + np.eye(2) * 0.01
        zs = np.array([p + rng.multivariate_normal([0, 0], r) for p, r in zip(pos, rs)])
        ids = tracker.update(frame(zs, cov=rs), t=k * DT)
        by_id = {track.id: track for track in tracker.active() if track.state == "confirmed"}
        for i, track_id in enumerate(ids.tolist()):
            if k > 20 and track_id in by_id:
                e = by_id[track_id].position - pos[i]
                nees.append(e @ np.linalg.solve(by_id[track_id].position_cov, e))
    started = len(tracker.active()) + len(tracker.finished())
    return float(np.mean(nees)), float(np.mean(np.array(nees) <= 5.991)), started


def test_the_imm_keeps_manoeuvring_people_and_stays_honest():
    """Measured (3 seeds): the default IMM NEES 1.49, 98 % inside, 9-10 tracks for 8 people; the
    constant-velocity filter alone: NEES 2.3, 91 %, 18-22 tracks (it loses people at their turns)."""
    imm = [manoeuvring_run(None, seed) for seed in range(3)]
    cv = [manoeuvring_run(0.0, seed) for seed in range(3)]
    for nees, inside, started in imm:
        assert 1.0 < nees < 2.5 and inside > 0.93 and started <= 12, imm
    assert all(started >= 16 for _, _, started in cv), cv  # without the IMM: people lost at their turns


# --- noise adaptation against numpy -----------------------------------------


def adaptive_reference(zs, rs, accel_sigma, speed_sigma, window, min_pairs=30, bounds=(1.0, 1e4)):
    """One track with covariance matching, from the documented equations (numpy.linalg.eigh for the axes).

    Returns the final state, covariance, learnt scales (major, minor axis), mean NIS and pairs seen.
    """
    f = np.eye(4)
    f[0, 2] = f[1, 3] = DT
    g = np.array([[DT**2 / 2, 0], [0, DT**2 / 2], [DT, 0], [0, DT]])
    q_process, h = accel_sigma**2 * g @ g.T, np.eye(2, 4)
    x = np.array([*zs[0], 0.0, 0.0])
    p = np.zeros((4, 4))
    p[:2, :2], p[2:, 2:] = rs[0], np.eye(2) * speed_sigma**2
    hits, count, mean_q, mean_t, mean_nis, scale = 1, 0, np.zeros(2), np.zeros(2), 0.0, np.ones(2)
    for z, r in zip(zs[1:], rs[1:]):
        x, p = f @ x, f @ p @ f.T + q_process
        lam, u = np.linalg.eigh(r)
        axes, lengths = u[:, ::-1].T, lam[::-1]  # major axis first
        if lam[0] == lam[1]:
            axes = np.eye(2)  # an isotropic covariance's major axis is x
        r_used = sum(s * length * np.outer(a, a) for s, length, a in zip(scale, lengths, axes))
        innovation_cov = h @ p @ h.T + r_used
        res = z - x[:2]
        if hits >= 2:
            count += 1
            w = 1.0 / min(count, window)
            mean_q += w * ((axes @ res) ** 2 / lengths - mean_q)
            mean_t += w * (np.einsum("ki,ij,kj->k", axes, p[:2, :2], axes) / lengths - mean_t)
            mean_nis += w * (res @ np.linalg.solve(innovation_cov, res) - mean_nis)
        k = p @ h.T @ np.linalg.inv(innovation_cov)
        x = x + k @ res
        p = (np.eye(4) - k @ h) @ p
        hits += 1
        if count >= min_pairs:
            scale = np.clip(mean_q - mean_t, *bounds)
    return x, p, scale, mean_nis, count


def test_noise_adaptation_follows_covariance_matching_computed_in_numpy():
    """A ranger 3x too confident along its axis and 6x across it: the tracker learns both, as numpy does."""
    rng = np.random.default_rng(17)
    n = 400
    truth = np.column_stack([5 + 0.6 * DT * np.arange(n), 1 - 0.2 * DT * np.arange(n)])
    rs, zs = [], []
    for p in truth:
        angle = np.arctan2(p[1], p[0])  # elongated along the line of sight, as a camera ranger's
        u = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
        r = u @ np.diag([0.04, 0.002]) @ u.T
        rs.append(r)
        zs.append(p + rng.multivariate_normal([0, 0], u @ np.diag([3 * 0.04, 6 * 0.002]) @ u.T))
    tracker = rf.Tracker(accel_sigma=0.3, n_init=1, gate=1 - 1e-15, noise_window=100, manoeuvre_sigma=0)
    for k, (z, r) in enumerate(zip(zs, rs)):
        assert tracker.update(frame(z, cov=r[None]), t=k * DT).tolist() == [0]  # never gated out
    x, p, scale, nis, count = adaptive_reference(zs, rs, 0.3, 2.0, window=100)
    (track,) = tracker.active()
    (report,) = tracker.consistency().values()
    np.testing.assert_allclose(track.position, x[:2], rtol=1e-9)
    np.testing.assert_allclose(track.position_cov, p[:2, :2], rtol=1e-7)
    np.testing.assert_allclose(report.scale, scale, rtol=1e-8)
    assert report.count == count == n - 2 and report.mean_nis == pytest.approx(nis, rel=1e-8)
    assert 2 < scale[0] < 4.5 and 4 < scale[1] < 8.5, scale  # 3 and 6 in truth
    assert 1.5 < nis < 2.6, nis


def test_without_adaptation_the_covariances_are_used_as_given_and_still_reported():
    rng = np.random.default_rng(3)
    zs = [np.array([5.0 + 0.1 * k, 0.0]) + rng.normal(0, 0.2, 2) for k in range(200)]
    cov = np.eye(2)[None] * 0.01  # 4x too confident
    gate = 1 - 1e-15
    adaptive = rf.Tracker(n_init=1, gate=gate, manoeuvre_sigma=0)
    fixed = rf.Tracker(n_init=1, gate=gate, adapt_noise=False, manoeuvre_sigma=0)
    for k, z in enumerate(zs):
        assert adaptive.update(frame(z, cov=cov), t=k * DT).tolist() == [0]
        assert fixed.update(frame(z, cov=cov), t=k * DT).tolist() == [0]
    (a,), (f,) = adaptive.consistency().values(), fixed.consistency().values()
    assert f.scale == (1.0, 1.0) and f.mean_nis > 4, f
    assert min(a.scale) > 2.5 and a.mean_nis < 3, a
    x, _, _, _, _ = adaptive_reference(zs, [cov[0]] * len(zs), 1.0, 2.0, window=200)
    np.testing.assert_allclose(adaptive.active()[0].position, x[:2], rtol=1e-9)


def test_each_source_adapts_on_its_own():
    """Two rangers feed one tracker, one honest and one 16x too confident: only the liar's scale grows."""
    rng = np.random.default_rng(8)
    tracker = rf.Tracker(n_init=1, gate=0.999999)
    cov = np.eye(2)[None] * 0.04
    for k in range(600):
        truth = np.array([6.0 + 0.05 * k * DT, 2.0])
        source, sigma = (1, 0.2) if k % 2 else (2, 0.8)
        obs = frame(truth + rng.normal(0, sigma, 2), cov=cov)
        obs.sources = np.array([source])
        tracker.update(obs, t=k * DT)
    report = tracker.consistency()
    assert sorted(report) == [1, 2]
    assert max(report[1].scale) < 1.6 and 1.3 < report[1].mean_nis < 2.8, report[1]
    assert min(report[2].scale) > 9 and 1.3 < report[2].mean_nis < 3.2, report[2]  # the window still holds early pairs


def test_adaptation_recovers_the_crossings_from_a_ranger_10x_too_confident():
    """Crossing pedestrians whose ranger reports a tenth of its variance (6 seeds, 300 frames).

    Measured at the defaults (IMM): honest covariances IDF1 0.951; told 10x too
    small, IDF1 0.769 without adaptation and 0.865 with it (mean NIS 2.6 -> 2.2).
    With the constant-velocity filter alone (manoeuvre_sigma=0) it was 0.567 ->
    0.838: the manoeuvring model absorbs part of what the liar hides.
    """
    mm = require_module("motmetrics")

    def run(scene, adapt, shrink):
        tracker = rf.Tracker(adapt_noise=adapt)

        def run_frame(k, zs, rs):
            tracker.update(frame(zs, cov=rs.reshape(-1, 2, 2) / shrink), t=k * DT)
            shown = [track for track in tracker.active() if track.state != "tentative"]
            return [track.id for track in shown], np.array([track.position for track in shown]).reshape(-1, 2)

        return mot_scores(mm, scene, run_frame)["idf1"], tracker.consistency()[0].mean_nis

    scenes = [crossing_scene(seed, frames=300) for seed in range(6)]
    honest = np.mean([run(scene, True, 1.0)[0] for scene in scenes])
    fixed = np.mean([run(scene, False, 10.0) for scene in scenes], axis=0)
    adapted = np.mean([run(scene, True, 10.0) for scene in scenes], axis=0)
    summary = f"honest {honest:.3f}; 10x too confident: fixed {fixed}, adapted {adapted}"
    print("\n" + summary)
    assert adapted[0] > fixed[0] + 0.06 and adapted[0] > honest - 0.1, summary
    assert adapted[1] < 0.8 * fixed[1] and adapted[1] < 2.8, summary


# --- tracking quality with py-motmetrics ------------------------------------------


def crossing_scene(seed, frames=150, p_detect=0.9, height_sigma=0.07, jitter=0.04, pixel_sigma=2.0, focal=1000.0):
    """Pairs of pedestrians crossing at 6-14 m, seen through a size prior.

    Each person's real height differs from the prior by a factor N(1, height_sigma)
    that stays with them (the size prior's height spread: a range bias per person),
    and each frame the detector's box height jitters by `jitter` (relative, 1 sigma);
    bearings get `pixel_sigma` of noise on the box centre. Detections are missed
    with probability 1 - p_detect. Returns per frame: truth ids and positions,
    measured positions and their covariances.
    """
    rng = np.random.default_rng(seed)
    people = []
    for pair in range(4):
        start, depth = pair * 30, rng.uniform(6.0, 14.0)
        for side in (-1, 1):
            # walking across the view in opposite directions, passing 0.6 m apart in depth
            velocity = np.array([rng.normal(0, 0.1), -side * rng.uniform(1.1, 1.5)])
            p0 = np.array([depth + 0.3 * side, 0.0]) - velocity * 4.0  # level with each other after 4 s
            people.append((len(people), start, start + 80, p0, velocity, rng.normal(1.0, height_sigma)))
    scene = []
    for k in range(frames):
        truth_ids, truth_xy, zs, rs = [], [], [], []
        for pid, begin, end, p0, v, height_factor in people:
            if not begin <= k < end:
                continue
            xy = p0 + v * (k - begin) * DT
            truth_ids.append(pid)
            truth_xy.append(xy)
            if rng.random() > p_detect:
                continue
            z_true, bearing = xy[0], -np.arctan2(xy[1], xy[0])
            h_px = focal * 1.7 * height_factor / z_true * (1 + rng.normal(0, jitter))
            depth = focal * 1.7 / h_px
            sb = pixel_sigma / focal  # radians, near the optical axis
            b = bearing + rng.normal(0, sb)
            zs.append([depth, -depth * np.tan(b)])
            sz = depth * math.hypot(height_sigma, jitter)
            j = np.array([[1.0, 0.0], [-np.tan(b), -depth / np.cos(b) ** 2]])
            rs.append(j @ np.diag([sz**2, sb**2]) @ j.T)
        scene.append((truth_ids, np.array(truth_xy).reshape(-1, 2), np.array(zs).reshape(-1, 2), np.array(rs)))
    return scene


def mot_scores(mm, scene, run_frame):
    acc = mm.MOTAccumulator(auto_id=True)
    for k, (truth_ids, truth_xy, zs, rs) in enumerate(scene):
        hyp_ids, hyp_xy = run_frame(k, zs, rs)
        d = mm.distances.norm2squared_matrix(truth_xy, hyp_xy, max_d2=MATCH_METRES**2)
        acc.update(truth_ids, hyp_ids, d)
    summary = mm.metrics.create().compute(acc, metrics=["mota", "idf1", "num_switches"], name="run")
    return {name: float(summary[name].iloc[0]) for name in ("mota", "idf1", "num_switches")}


def run_kalman(scene):
    tracker = rf.Tracker()

    def run_frame(k, zs, rs):
        tracker.update(frame(zs, cov=rs.reshape(-1, 2, 2)), t=k * DT)
        shown = [track for track in tracker.active() if track.state != "tentative"]
        return [track.id for track in shown], np.array([track.position for track in shown]).reshape(-1, 2)

    return run_frame


def run_nearest(scene, max_distance):
    tracker = rf.NearestNeighbourTracker(max_distance=max_distance)

    def run_frame(k, zs, rs):
        ids = tracker.update(frame(zs), t=k * DT)
        return ids.tolist(), zs

    return run_frame


def test_kalman_defaults_beat_nearest_neighbour_on_crossing_pedestrians():
    mm = require_module("motmetrics")
    seeds = range(6)
    scenes = [crossing_scene(seed) for seed in seeds]

    def mean_scores(make):
        runs = [mot_scores(mm, scene, make(scene)) for scene in scenes]
        return {key: float(np.mean([r[key] for r in runs])) for key in runs[0]}

    kalman = mean_scores(run_kalman)
    nn_default = mean_scores(lambda scene: run_nearest(scene, 1.0))
    gates = (0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0)
    nn_by_gate = {g: mean_scores(lambda scene, g=g: run_nearest(scene, g)) for g in gates}
    best_gate = max(gates, key=lambda g: nn_by_gate[g]["idf1"])
    nn_best = nn_by_gate[best_gate]
    table = "\n".join(
        f"{name:<28} MOTA {s['mota']:.3f}  IDF1 {s['idf1']:.3f}  ID switches {s['num_switches']:.1f}"
        for name, s in [
            ("Kalman (defaults)", kalman),
            ("nearest, max_distance=1.0", nn_default),
            (f"nearest, best gate {best_gate}", nn_best),
        ]  # fmt: skip
    )
    print("\n" + table)
    assert kalman["idf1"] >= nn_best["idf1"] + 0.05, table
    assert kalman["mota"] >= nn_best["mota"], table
    assert kalman["num_switches"] <= 0.5 * nn_default["num_switches"], table


# --- endless streams ----------------------------------------------------------------


def test_memory_and_work_per_update_stay_flat_over_1e5_updates():
    """What an update holds and walks stays bounded: traced memory, live tracks, kept points and finished tracks.

    The time per update is printed, not asserted (benchmarks measure speed): on this
    shared VM even CPU time varies 2x between chunks of identical work.
    """
    rng = np.random.default_rng(11)
    tracker = rf.Tracker(keep_finished=200, keep_history=50)
    slots = 12  # people in view at most; each walks for 2-20 s, then leaves
    position, velocity = np.zeros((slots, 2)), np.zeros((slots, 2))
    frames_left = np.zeros(slots, np.int64)
    spawn = rng.random(100_000) < 0.1
    noise = rng.normal(0, 0.1, (4096, slots, 2))
    tracemalloc.start()
    chunk, memory, points, live, seconds = 10_000, {}, {}, [], []
    start = time.process_time()
    for k in range(100_000):
        if spawn[k] and (frames_left <= 0).any():
            i = int(np.argmin(frames_left))
            position[i], velocity[i] = rng.uniform(-10, 10, 2), rng.normal(0, 1, 2)
            frames_left[i] = rng.integers(20, 200)
        position += velocity * DT
        frames_left -= 1
        seen = frames_left > 0
        tracker.update(frame((position + noise[k % 4096])[seen]), t=k * DT)
        if (k + 1) % chunk == 0:
            now = time.process_time()
            seconds.append(now - start)
            memory[k + 1] = tracemalloc.get_traced_memory()[0]
            points[k + 1] = sum(len(t) for t, _ in tracker.trajectories().values())
            live.append(len(tracker.active()))
            start = time.process_time()
    tracemalloc.stop()
    kb = {k: round(v / 1e3) for k, v in memory.items()}
    print(f"\nsoak: traced memory {kb[20_000]} kB after 2e4 updates, {kb[100_000]} kB after 1e5; kept points "
          f"{points[20_000]} and {points[100_000]}; CPU {1e6 * seconds[1] / chunk:.1f} us per update at 1-2e4, "
          f"{1e6 * seconds[-1] / chunk:.1f} at 9e4-1e5 (under tracemalloc)")  # fmt: skip
    assert memory[100_000] - memory[20_000] < 50_000, memory
    # every kept point belongs to a live track (at most keep_history each) or a kept finished one
    assert max(points.values()) <= (max(live) + 200) * 50, points
    assert len(tracker.finished()) == 200 and max(live) <= 3 * slots


def test_observations_to_ros_carry_the_covariance():
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    boxes = np.array([[300, 200, 340, 330], [np.nan, 0, 1, 1], [100, 150, 130, 250]], float)
    obs = rf.Pipeline(camera, rf.SizePrior()).process(detections=boxes, t=3.5)
    messages = obs.to_ros(frame_id="camera_base")
    assert [m["id"] for m in messages] == [0, 2]  # the invalid row has no message
    for m, i in zip(messages, (0, 2)):
        assert m["detection_level"] == 0 and m["header"]["stamp"] == {"sec": 3, "nanosec": 500_000_000}
        assert (m["pose"]["pose"]["position"]["x"], m["pose"]["pose"]["position"]["y"]) == (obs.x[i], obs.y[i])
        np.testing.assert_array_equal(np.reshape(m["pose"]["covariance"], (6, 6))[:2, :2], obs.cov[i])
    rf.Tracker(n_init=1).update(obs)
    assert [m["id"] for m in obs.to_ros()] == obs.track_id[[0, 2]].tolist()


# --- reliability (issue 22): threads, pickling, bounded history, Joseph form ---


def walkers(frames: int, people: int = 6, seed: int = 0):
    """(frame index, (people, 2) positions) of people walking in straight lines 2 m apart, seeded."""
    rng = np.random.default_rng(seed)
    start = np.column_stack([np.full(people, 8.0), np.arange(people) * 2.0])
    velocity = rng.uniform(-0.5, 0.5, (people, 2))
    for k in range(frames):
        yield k, start + velocity * k * DT + rng.normal(0, 0.05, (people, 2))


def tracker_state(tracker):
    return [
        (e.id, e.state, e.position.tolist(), e.position_cov.tolist(), e.velocity.tolist()) for e in tracker.active()
    ]


def test_a_tracker_shared_by_threads_is_serialised_not_corrupted():
    """8 threads updating one Tracker (and one Pipeline holding it): every update lands, the process lives.

    Run in a subprocess: before the lock, 7 of 12 such runs segfaulted.
    """
    code = r"""
import threading, numpy as np, rangefuse as rf
from types import SimpleNamespace
tracker = rf.Tracker(capacity=64, dt=0.1)
camera = rf.PinholeCamera.from_fov(1280, 720, 70)
pipeline = rf.Pipeline(camera, rf.SizePrior(), tracker=tracker)
boxes = np.array([[100.0 + 40 * k, 200, 130.0 + 40 * k, 400] for k in range(20)])
def work(seed):
    rng = np.random.default_rng(seed)
    for _ in range(150):
        xy = rng.uniform(0, 30, (20, 2))
        if seed % 2:
            tracker.update(SimpleNamespace(xy=xy, valid=np.ones(20, bool), cov=None, t=None, track_id=None))
        else:
            pipeline.process(detections=boxes + rng.normal(0, 2, boxes.shape))
threads = [threading.Thread(target=work, args=(s,)) for s in range(8)]
[t.start() for t in threads]; [t.join() for t in threads]
print(tracker._frame, len(tracker.active()) <= 64)
"""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["1200", "True"]


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_a_tracker_copied_mid_stream_continues_identically(how):
    import copy
    import pickle

    frames = list(walkers(120))
    tracker = rf.Tracker(keep_history=30, measurement_sigma=0.02)  # too confident: the noise scale is learning
    for k, xy in frames[:60]:
        tracker.update(frame(xy), t=k * DT)
    twin = pickle.loads(pickle.dumps(tracker)) if how == "pickle" else copy.deepcopy(tracker)
    assert tracker_state(twin) == tracker_state(tracker)
    assert twin.consistency() == tracker.consistency() and min(tracker.consistency()[0].scale) > 2
    for k, xy in frames[60:]:
        ids = tracker.update(frame(xy), t=k * DT)
        assert np.array_equal(twin.update(frame(xy), t=k * DT), ids)
    assert tracker_state(twin) == tracker_state(tracker) and twin.consistency() == tracker.consistency()
    assert {k: v[0].tolist() for k, v in twin.trajectories().items()} == {
        k: v[0].tolist() for k, v in tracker.trajectories().items()
    }


def test_a_pipeline_with_its_tracker_and_sensor_model_pickles_mid_stream():
    import pickle

    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    depth = np.full((480, 640), 7.0, np.float32)
    ranger = rf.Fusion([rf.SizePrior(), rf.DepthMap(sensor=rf.uncertainty.stereo(500.0, 0.12))])
    pipeline = rf.Pipeline(camera, ranger, tracker=rf.Tracker())
    boxes = np.array([[100.0, 100, 140, 260], [400, 120, 440, 280]])
    for k in range(10):
        pipeline.process(detections=boxes + k, depth=depth, t=k * DT)
    twin = pickle.loads(pickle.dumps(pipeline))
    for k in range(10, 20):
        a = pipeline.process(detections=boxes + k, depth=depth, t=k * DT)
        b = twin.process(detections=boxes + k, depth=depth, t=k * DT)
        assert np.array_equal(a.track_id, b.track_id) and np.array_equal(a.cov, b.cov)
    assert tracker_state(twin.tracker) == tracker_state(pipeline.tracker)
    for sensor in (rf.uncertainty.stereo(500.0, 0.12, 0.3), rf.uncertainty.proportional(0.002)):
        copy = pickle.loads(pickle.dumps(sensor))
        assert copy(np.array([2.0, 5.0])).tolist() == sensor(np.array([2.0, 5.0])).tolist()


def test_a_long_lived_track_keeps_only_its_last_keep_history_points():
    tracker = rf.Tracker(keep_history=50)
    for k in range(2000):
        tracker.update(frame([[5.0 + 0.01 * k, 1.0]]), t=k * DT)
    (track,) = tracker.active()
    assert track.t.shape == (50,) and track.xy.shape == (50, 2)
    np.testing.assert_allclose(track.t, np.arange(1950, 2000) * DT)
    (times, points) = tracker.trajectories()[track.id]
    assert np.array_equal(times, track.t) and np.array_equal(points, track.xy)
    assert "xy=" not in repr(track)  # the history stays out of the repr
    assert len(rf.Tracker().active()) == 0 and rf.Tracker()._core.keep_history == 1000


def exact_update(prior_var, gap, var, accel_sigma=1.0, speed_sigma=2.0):
    """Position covariance after a start at variance prior_var, a gap, and an update at variance var, in Fractions."""
    from fractions import Fraction as F

    q, dt, v2 = F(accel_sigma) ** 2, F(gap), F(speed_sigma) ** 2
    pp, pv, vv = F(prior_var) + v2 * dt**2 + q * dt**4 / 4, v2 * dt + q * dt**3 / 2, v2 + q * dt**2
    del pv, vv
    s = pp + F(var)
    return float(pp - pp * pp / s)  # per axis: the axes are independent and alike


@pytest.mark.parametrize("gap", [0.0, 1e-3, 1.0, 1e4, 1.7e9, 1e10])
@pytest.mark.parametrize("var", [1e-12, 1e-2, 1.0, 1e130, 1e300])
def test_position_cov_stays_positive_definite_and_exact_for_any_gap_and_variance(gap, var):
    """Joseph form: before it a 1e4 s gap gave 0, a 1.7e9 s gap 3e20 m^2 and 1e130 negative variances."""
    tracker = rf.Tracker(gate=0.999999, n_init=1, manoeuvre_sigma=0)  # the reference is one model's
    imm = rf.Tracker(gate=0.999999, n_init=1)
    cov = np.eye(2)[None] * var
    imm.update(frame([[1.0, 2.0]], cov=cov), t=0.0)
    assert imm.update(frame([[1.0, 2.0]], cov=cov), t=gap).tolist() == [0]
    full = imm._core.tracks()[3][0]
    assert np.isfinite(full).all() and np.all(np.linalg.eigvalsh(full / np.abs(np.diag(full)).max()) > -1e-12)
    tracker.update(frame([[1.0, 2.0]], cov=cov), t=0.0)
    ids = tracker.update(frame([[1.0, 2.0]], cov=cov), t=gap)
    assert ids.tolist() == [0]
    (track,) = tracker.active()
    p = track.position_cov
    assert np.isfinite(p).all() and np.all(np.linalg.eigvalsh(p) > 0)
    np.testing.assert_allclose(np.diag(p), exact_update(var, gap, var), rtol=1e-9)
    full = tracker._core.tracks()[3][0]
    assert np.isfinite(full).all() and np.allclose(full, full.T, rtol=0, atol=0)
    assert np.all(np.linalg.eigvalsh(full / np.abs(np.diag(full)).max()) > -1e-12)


def test_on_finished_errors_lose_nothing_and_come_oldest_first():
    handed = []

    def fail(track):
        handed.append(track.id)
        raise KeyError(track.id)

    tracker = rf.Tracker(n_init=1, max_missed=0, on_finished=fail)
    tracker.update(frame([[1.0, 0.0], [5.0, 0.0], [9.0, 0.0]]), t=0.0)
    with pytest.raises(rf.CallbackError) as raised:
        tracker.update(frame([[30.0, 0.0]]), t=0.1)
    assert handed == [0, 1, 2] and [f.id for f in tracker.finished()] == [0, 1, 2]
    assert len(raised.value.errors) == 3 and raised.value.observations.track_id.tolist() == [3]
    # The one-call frame path: the frame's Observations ride on the error; the tracker has moved on consistently.
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    pipeline = rf.Pipeline(camera, rf.SizePrior(), tracker=rf.Tracker(n_init=1, max_missed=0, on_finished=fail))
    pipeline.process(detections=[[100.0, 100, 140, 260], [400, 120, 440, 280]], t=0.0)
    with pytest.raises(rf.CallbackError) as raised:
        pipeline.process(detections=np.empty((0, 4)), t=0.1)
    assert len(raised.value.observations) == 0
    assert [f.id for f in pipeline.tracker.finished()] == [0, 1]


def test_asymmetric_or_indefinite_covariances_fall_back_to_measurement_sigma():
    for cov in ([[1.0, 1.0], [0.0, 1.0]], [[1.0, 2.0], [2.0, 1.0]], [[0.0, 0.0], [0.0, 0.0]]):
        a, b = rf.Tracker(measurement_sigma=0.3), rf.Tracker(measurement_sigma=0.3)
        assert a.update(frame([[3.0, 1.0]], cov=np.array([cov])), t=0.0).tolist() == [0]
        b.update(frame([[3.0, 1.0]]), t=0.0)
        assert tracker_state(a) == tracker_state(b)


def test_a_refused_update_uses_up_no_time():
    tracker = rf.Tracker(capacity=64, dt=0.5)
    with pytest.raises(ValueError, match="capacity"):
        tracker.update(frame(np.zeros((65, 2))))
    tracker.update(frame([[1.0, 1.0]]))
    tracker.update(frame([[1.0, 1.0]]))
    assert tracker.to_ros()[0]["header"]["stamp"] == {"sec": 0, "nanosec": 500_000_000}  # 0, then 0 + dt


def test_a_tracker_without_times_needs_dt_and_stamps_with_the_last_update():
    """Issue 21: the update index was used as seconds, silently; t = 1.0 then None gave dt = 0; to_ros() said 0."""
    tracker = rf.Tracker()
    with pytest.raises(ValueError, match="no time: pass t="):
        tracker.update(frame([[1.0, 1.0]]))
    tracker.update(frame([[1.0, 1.0]]), t=1.0)
    with pytest.raises(ValueError, match="dt="):
        tracker.update(frame([[1.0, 1.0]]))
    assert tracker.to_ros()[0]["header"]["stamp"] == {"sec": 1, "nanosec": 0}
    timed = rf.Tracker(dt=0.25)
    timed.update(frame([[1.0, 1.0]]), t=1.0)
    timed.update(frame([[1.0, 1.0]]))  # dt after the previous update
    assert timed.to_ros()[0]["header"]["stamp"] == {"sec": 1, "nanosec": 250_000_000}
    with pytest.raises(ValueError, match="dt"):
        rf.Tracker(dt=0.0)


@pytest.mark.parametrize("name", ["n_init", "max_missed", "keep_finished", "keep_history", "capacity"])
@pytest.mark.parametrize("value", [math.inf, math.nan, 2.5, "3", True])
def test_count_arguments_refuse_non_integers_with_a_type_error(name, value):
    with pytest.raises(TypeError, match=name):
        rf.Tracker(**{name: value})


class PythonSizePrior:
    """A ranger of your own that measures as rf.SizePrior does: its frames run through the Python path."""

    needs = ()

    def measure(self, camera, detections, depth=None, scan=None):
        return rf.SizePrior().measure(camera, detections)


@pytest.mark.parametrize("compiled", [True, False])
def test_observations_carry_each_rows_track_state(compiled):
    """obs.track_state per row, on the one-call path and the Python path (a plug-in ranger)."""
    camera = rf.PinholeCamera.from_fov(640, 480, 70)

    pipeline = rf.Pipeline(camera, rf.SizePrior() if compiled else PythonSizePrior(), tracker=rf.Tracker(n_init=2))
    boxes = np.array([[100.0, 100, 140, 260], [400, 120, 440, 280], [np.nan, 0, 1, 1]])
    first = pipeline.process(detections=boxes, t=0.0)
    assert first.track_state.tolist() == ["tentative", "tentative", None]
    second = pipeline.process(detections=boxes, t=0.1)
    assert second.track_state.tolist() == ["confirmed", "confirmed", None]
    assert second.to_records()[0]["track_state"] == "confirmed"


def test_tentative_tracks_that_survive_a_miss_lose_fewer_people():
    """Issue 18: a tentative track died at its first missed frame, so identities fragmented. On crossings with 30 %
    of detections missed (6 seeds), surviving one miss lifts MOTA 0.859 -> 0.879 and IDF1 0.915 -> 0.926, with no
    more identity switches."""
    mm = require_module("motmetrics")

    def run(scene, misses):
        tracker = rf.Tracker(tentative_misses=misses)

        def run_frame(k, zs, rs):
            tracker.update(frame(zs, cov=rs.reshape(-1, 2, 2)), t=k * DT)
            shown = [track for track in tracker.active() if track.state != "tentative"]
            return [track.id for track in shown], np.array([track.position for track in shown]).reshape(-1, 2)

        return mot_scores(mm, scene, run_frame)

    scenes = [crossing_scene(seed, p_detect=0.7) for seed in range(6)]
    strict = [run(scene, 0) for scene in scenes]
    default = [run(scene, 1) for scene in scenes]
    mean = {k: (np.mean([r[k] for r in strict]), np.mean([r[k] for r in default])) for k in strict[0]}
    assert mean["mota"][1] > mean["mota"][0] + 0.01 and mean["idf1"][1] > mean["idf1"][0], mean
    assert mean["num_switches"][1] <= mean["num_switches"][0], mean
    assert rf.Tracker().tentative_misses == 1


# --- low-score detections: ByteTrack's second pass ------------------------------------


def scored(xy, score):
    obs = frame(xy)
    obs.score = np.asarray(score, dtype=np.float64)
    return obs


@pytest.mark.parametrize("threshold", [None, 0.5])
def test_low_score_detections_only_take_tracks_the_others_left(threshold):
    """ByteTrack's rule (Zhang et al. 2022, Alg. 1): high-score detections are matched first; a low-score one
    only to a track left unmatched, and it never starts a track. Without a threshold every row is alike."""
    tracker = rf.Tracker(n_init=1, score_threshold=threshold)
    for k in range(5):
        tracker.update(scored([[5 + 0.1 * k, 0.0]], [0.9]), t=0.1 * k)
    # The person's high-score box 0.28 m ahead of the prediction, a low-score box 0.02 m from it, clutter.
    ids = tracker.update(scored([[5.78, 0.0], [5.52, 0.0], [9.0, 3.0]], [0.9, 0.3, 0.2]), t=0.5).tolist()
    if threshold is None:
        assert ids == [1, 0, 2]  # the nearer low-score box takes the track; the others start tracks
    else:
        assert ids == [0, -1, -1]  # the high-score box keeps it; low-score boxes start nothing
    ids = tracker.update(scored([[5.85, 0.0], [9.0, 3.0]], [0.3, 0.2]), t=0.6).tolist()
    if threshold is None:
        assert ids == [1, 2]  # the person now on the track their high-score box started; clutter tracked
    else:
        assert ids == [0, -1]  # occluded (low score) and nothing else: the low-score box keeps the track


def test_the_one_call_pipeline_passes_low_scores_to_the_second_pass():
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    pipeline = rf.Pipeline(camera, rf.SizePrior(), tracker=rf.Tracker(n_init=1, score_threshold=0.5))
    person = np.array([300.0, 150, 340, 330])
    for k in range(4):
        pipeline.process(detections=rf.Detections(person[None] + k, scores=[0.9]), t=0.1 * k)
    clutter = np.array([50.0, 200, 70, 240])
    obs = pipeline.process(detections=rf.Detections(np.array([person + 4, clutter]), scores=[0.35, 0.2]), t=0.4)
    assert obs.track_id.tolist() == [0, -1]
    with pytest.raises(ValueError, match="score_threshold"):
        rf.Tracker(score_threshold=math.nan)
    with pytest.raises(ValueError, match="second_pass"):
        rf.Tracker()._core.update(np.zeros((2, 2)), None, 0.0, 0.25, None, np.array([1, 0]))


def test_to_ros_reports_zeds_tracking_state_when_asked():
    tracker = rf.Tracker(n_init=2, max_missed=1)
    states = []
    for k, xy in enumerate([[[4.0, 1.0]], [[4.1, 1.0]], [], [], []]):
        tracker.update(frame(np.reshape(xy, (-1, 2))), t=0.1 * k)
        messages = tracker.to_ros(tracking_state=True)
        states.append([(m["id"], m["tracking_state"]) for m in messages])
        assert all("tracking_state" not in m for m in tracker.to_ros())  # the message's own fields by default
        if k == 3:
            (gone,) = messages
            assert gone["pose"]["pose"]["position"]["x"] == 4.1 and gone["pose"]["covariance"] == [0.0] * 36
            assert gone["header"]["stamp"] == {"sec": 0, "nanosec": 300_000_000}
    assert states == [[(0, "off")], [(0, "ok")], [(0, "searching")], [(0, "terminated")], []]


# --- the size cue ----------------------------------------------------------------

HEIGHTS = (1.55, 1.90)


def meeting_pair(seed, frames=60, range_sigma=0.3, bearing_sigma=0.02):
    """Two people of HEIGHTS on one line of sight who meet at 9 m at t = 2.5 s and walk back.

    Observations as a depth sensor gives them: range noise range_sigma (m),
    lateral noise bearing_sigma (m), and each frame's height the box height
    (3 % jitter) times the measured range, with its sigma from both.
    """
    rng = np.random.default_rng(seed)
    cov = np.array([np.diag([range_sigma**2, bearing_sigma**2])] * 2)
    for k in range(frames):
        t = k * DT
        walked = min(t, 2.5) - max(t - 2.5, 0.0)
        x = np.array([6 + 1.2 * walked, 12 - 1.2 * walked])
        measured = x + rng.normal(0, range_sigma, 2)
        height = np.array(HEIGHTS) * (1 + rng.normal(0, 0.03, 2)) * measured / x
        observations = frame(np.column_stack([measured, rng.normal(0, bearing_sigma, 2)]), cov, t)
        observations.height, observations.height_sigma = height, height * np.hypot(0.03, range_sigma / x)
        yield observations


def identities_kept(tracker, frames) -> bool:
    """Whether each person keeps the track they had before the meeting until the end."""
    ids = np.array([tracker.update(f) for f in frames])
    return bool((ids[30:] == ids[20]).all())


def test_the_size_cue_keeps_two_people_of_different_heights_who_meet_and_turn_back():
    """Position and velocity alone predict that they pass through each other; only their heights tell.

    Measured over 20 seeds: 0 kept without the cue, 16 with it.
    """
    kept = {
        cue: sum(identities_kept(rf.Tracker(size_cue=cue), meeting_pair(seed)) for seed in range(20))
        for cue in (False, True)
    }
    assert kept[False] <= 4 and kept[True] >= 14, kept
    tracker = rf.Tracker()
    identities_kept(tracker, meeting_pair(0))
    for track, true_height in zip(tracker.active(), HEIGHTS):
        assert abs(track.height - true_height) < 4 * track.height_sigma + 0.02 and track.height_sigma < 0.05


def test_the_size_cue_changes_nothing_without_heights_and_pickles_mid_stream():
    import pickle

    plain, cued = rf.Tracker(size_cue=False), rf.Tracker()
    for f in meeting_pair(3):
        positions_only = frame(f.xy, f.cov, f.t)
        assert np.array_equal(plain.update(positions_only), cued.update(positions_only))
    assert all(math.isnan(t.height) for t in cued.active())
    frames = list(meeting_pair(1))
    tracker = rf.Tracker()
    for f in frames[:25]:
        tracker.update(f)
    twin = pickle.loads(pickle.dumps(tracker))
    assert [(t.height, t.height_sigma) for t in twin.active()] == [(t.height, t.height_sigma) for t in tracker.active()]
    for f in frames[25:]:
        assert np.array_equal(twin.update(f), tracker.update(f))
    assert [(t.id, t.height) for t in twin.active()] == [(t.id, t.height) for t in tracker.active()]
    with pytest.raises(ValueError, match="height"):
        rf.Tracker()._core.update(np.zeros((2, 2)), None, 0.0, 0.25, None, None, np.ones(2), None)
    with pytest.raises(TypeError, match="size_cue"):
        rf.Tracker(size_cue="yes")


@pytest.mark.parametrize("compiled", [True, False], ids=["one-call", "python"])
def test_observations_heights_are_the_box_height_times_depth_over_fy(compiled):
    """Observations.height = h Z / fy, sigma from two edges of the default box noise and the range variance (numpy)."""
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    z = np.array([4.0, 7.0, 11.0])
    u = np.array([200.0, 330.0, 450.0])
    h = camera.fy * np.array([1.6, 1.75, 1.9]) / z
    boxes = np.column_stack([u - 0.2 * h, 240 - 0.6 * h, u + 0.2 * h, 240 + 0.4 * h])
    depth = np.full((480, 640), 30.0, np.float32)
    for k in np.argsort(-z):
        x1, y1, x2, y2 = np.round(boxes[k]).astype(int)
        depth[y1:y2, x1:x2] = z[k]
    sensor = rf.uncertainty.proportional(0.02) if compiled else (lambda d: 0.02 * d)  # a callable: the Python path
    ranger = rf.DepthMap(sensor=sensor)
    obs = rf.Pipeline(camera, ranger).process(detections=boxes, depth=depth)
    box_h = boxes[:, 3] - boxes[:, 1]
    np.testing.assert_allclose(obs.height, box_h * obs.depth / camera.fy, rtol=1e-12)
    edge = np.hypot(rf.uncertainty.DEFAULT_PIXEL_SIGMA, rf.uncertainty.DEFAULT_BOX_SIGMA * box_h) / box_h
    range_var = np.linalg.eigvalsh(obs.cov)[:, 1]
    expected = obs.height * np.sqrt(2 * edge**2 + range_var / obs.range**2)
    np.testing.assert_allclose(obs.height_sigma, expected, rtol=1e-9)
    np.testing.assert_allclose(obs.height, [1.6, 1.75, 1.9], rtol=0.02)
    size_only = rf.Pipeline(camera, rf.SizePrior()).process(detections=boxes)
    assert np.isnan(size_only.height).all() and np.isnan(size_only.height_sigma).all()
    fused = rf.Pipeline(camera, rf.Fusion([rf.SizePrior(), ranger])).process(detections=boxes, depth=depth)
    assert np.isfinite(fused.height).all()  # the depth map measured every row
    fused_size_only = rf.Pipeline(camera, rf.Fusion([rf.SizePrior(), ranger])).process(detections=boxes)
    assert np.isnan(fused_size_only.height).all()  # no depth map this frame: the size prior alone


# --- late updates ------------------------------------------------------------------


def two_sensor_frames(seed, frames=30):
    """(camera frame, scan frame) pairs of two walkers: the scan 50 ms after each camera frame."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(frames):
        pair = []
        for t in (DT * k, DT * k + 0.05):
            xy = [[3 + 0.8 * t, 1 - 0.3 * t], [6 - 0.5 * t, -1 + 0.2 * t]] + rng.normal(0, 0.05, (2, 2))
            pair.append(frame(xy, np.diag([0.01, 0.01])[None].repeat(2, 0), t))
        out.append(pair)
    return out


@pytest.mark.parametrize("compiled", [False, True], ids=["Tracker.update", "one-call Pipeline"])
def test_a_scan_that_arrives_after_the_next_camera_frame_gives_the_in_order_result(compiled):
    """Re-filtering: each scan delivered after the next camera frame; the tracks end bit for bit as in order."""
    in_order, late = rf.Tracker(), rf.Tracker()
    held = None
    for camera, scan in two_sensor_frames(4):
        in_order.update(camera), in_order.update(scan)
        late.update(camera)
        if held is not None:
            assert (late.update(held) >= 0).all()
        held = scan
    late.update(held)
    assert late.late_updates == 29 and late.refused_updates == 0
    assert tracker_state(late) == tracker_state(in_order)
    times = late.trajectories()[0][0]
    assert np.all(np.diff(times) > 0) and len(times) == 60  # late points sit where their time puts them
    with pytest.warns(RuntimeWarning, match="max_delay"):
        ids = late.update(two_sensor_frames(5, 1)[0][0], t=2.9 - 0.6)
    assert (ids == -1).all() and late.refused_updates == 1 and tracker_state(late) == tracker_state(in_order)
    with pytest.raises(ValueError, match="max_delay"):
        rf.Tracker(max_delay=-1)
    strict = rf.Tracker(max_delay=0)  # keeps no updates: every late one is refused
    strict.update(frame([[1.0, 1.0]]), t=1.0)
    with pytest.warns(RuntimeWarning, match="refused"):
        assert strict.update(frame([[1.0, 1.0]]), t=0.999).tolist() == [-1]
    if compiled:  # the one-call frame path refuses the same way, without raising
        camera = rf.PinholeCamera.from_fov(640, 480, 70)
        pipeline = rf.Pipeline(camera, rf.SizePrior(), tracker=rf.Tracker(max_delay=0.2))
        person = np.array([[300.0, 150, 340, 330]])
        for k in range(5):
            pipeline.process(detections=person + k, t=0.1 * k)
        assert pipeline.process(detections=person + 2.5, t=0.25).track_id.tolist() == [0]
        with pytest.warns(RuntimeWarning, match="refused"):
            assert pipeline.process(detections=person, t=0.1).track_id.tolist() == [-1]
        assert pipeline.tracker.late_updates == 1 and pipeline.tracker.refused_updates == 1


# Bad input: a ValueError or TypeError naming the argument, or NaN (formerly test_bad_input.py)

NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize("stamp", [INF, -INF, NAN, 1e20, 2.0**31, -(2.0**31) - 1])
def test_ros_stamps_outside_int32_seconds_are_refused(stamp):
    tracker = rf.Tracker()
    tracker.update(SimpleNamespace(xy=np.array([[1.0, 2.0]]), valid=np.array([True]), cov=None, t=0.0, track_id=None))
    with pytest.raises(ValueError, match="stamp"):
        tracker.to_ros(stamp=stamp)
    with pytest.raises(TypeError, match="stamp"):
        tracker.to_ros(stamp="now")
    assert tracker.to_ros(stamp=2.0**31 - 1)[0]["header"]["stamp"]["sec"] == 2**31 - 1


def test_a_state_with_a_live_history_saved_twice_is_refused():
    # The live histories are kept by id (bind_tracker.cpp); a state naming one id twice is corrupt,
    # never silently merged.
    tracker = rf.Tracker()
    for k in range(3):
        tracker._core.update(np.array([[5.0, 0.0], [8.0, 1.0]]) + 0.1 * k, None, 0.1 * k, 0.25)
    state = list(tracker._core.__getstate__())
    state[11] = [*state[11], state[11][0]]
    with pytest.raises(ValueError, match="saved twice"):
        type(tracker._core).__new__(type(tracker._core)).__setstate__(tuple(state))


# --- the overlap cue -------------------------------------------------------------


def child_before_adult(seed, frames=80, jitter_px=2.0):
    """Boxes of a 1.2 m child at 6 m in front of a 1.8 m adult at 9 m, on one line of sight.

    Camera 1000 px focal, principal point (640, 360), 1.5 m above flat ground.
    Both boxes are 200 px tall, so a 1.7 m size prior ranges both at 8.5 m:
    their ground positions coincide, while the adult's box stands 83 px higher.
    The line of sight sweeps at 0.1 rad/s; every edge jitters by jitter_px.
    Yields (t, boxes (2, 4): child then adult).
    """
    rng = np.random.default_rng(seed)
    for k in range(frames):
        bearing = -0.3 + 0.1 * k * DT
        u = 640 + 1000 * math.tan(bearing)
        rows = []
        for depth, height in ((6.0, 1.2), (9.0, 1.8)):
            bottom = 360 + 1000 * 1.5 / depth
            half_width = 1000 * 0.25 / depth
            rows.append([u - half_width, bottom - 1000 * height / depth, u + half_width, bottom])
        yield k * DT, np.array(rows) + rng.normal(0, jitter_px, (2, 4))


def kept_share(pipeline, frames) -> float:
    """The share of frames in which the child's box keeps the child's first track."""
    ids = np.array([pipeline.process(detections=boxes, t=t).track_id for t, boxes in frames])
    return float(np.mean(ids[5:, 0] == ids[4, 0]))


@pytest.mark.parametrize("compiled", [True, False])
def test_the_overlap_cue_keeps_a_child_in_front_of_an_adult(compiled):
    """A size prior puts both at one place (their boxes are equally tall); only the boxes tell them apart.

    Measured over 10 seeds: the child keeps its track in 0.50 of the frames on
    average without the cue (the pairing is a coin toss), 1.00 with iou_weight=4.
    """
    camera = rf.PinholeCamera(1000.0, 1000.0, 640.0, 360.0, 1280, 720)

    def share(weight, seed):
        ranger = rf.SizePrior() if compiled else PythonSizePrior()
        return kept_share(rf.Pipeline(camera, ranger, tracker=rf.Tracker(iou_weight=weight)), child_before_adult(seed))

    without = np.mean([share(0.0, seed) for seed in range(10)])
    with_cue = np.mean([share(4.0, seed) for seed in range(10)])
    assert without < 0.8 and with_cue > 0.97, (without, with_cue)


def test_the_overlap_cue_predicts_boxes_pickles_and_refuses_bad_weights():
    import pickle

    camera = rf.PinholeCamera(1000.0, 1000.0, 640.0, 360.0, 1280, 720)
    frames = list(child_before_adult(2))
    pipeline = rf.Pipeline(camera, rf.SizePrior(), tracker=rf.Tracker(iou_weight=4.0))
    for t, boxes in frames[:30]:
        pipeline.process(detections=boxes, t=t)
    twin = pickle.loads(pickle.dumps(pipeline))
    assert [t.box.tolist() for t in twin.tracker.active()] == [t.box.tolist() for t in pipeline.tracker.active()]
    for t, boxes in frames[30:]:
        a, b = pipeline.process(detections=boxes, t=t), twin.process(detections=boxes, t=t)
        assert np.array_equal(a.track_id, b.track_id)
    # The predicted box follows the boxes: within the jitter of the last one, moved by its rate.
    last = frames[-1][1]
    for track in pipeline.tracker.active():
        assert np.abs(track.box - last).sum(axis=1).min() < 4 * 4 * 2.0, track.box
    for bad in (-1.0, math.nan, 1e7):
        with pytest.raises(ValueError, match="iou_weight"):
            rf.Tracker(iou_weight=bad)
    with pytest.raises(ValueError, match="boxes"):
        rf.Tracker()._core.update(np.zeros((2, 2)), None, 0.0, 0.25, boxes=np.zeros((2, 3)))


def test_a_state_saved_before_the_overlap_cue_loads_and_a_corrupt_box_state_is_refused():
    tracker = rf.Tracker(iou_weight=4.0)
    for k in range(3):
        boxes = np.array([[100.0, 50, 160, 230], [400, 60, 450, 210]]) + k
        tracker._core.update(np.array([[5.0, 0.0], [8.0, 1.0]]) + 0.1 * k, None, 0.1 * k, 0.25, boxes=boxes)
    state = list(tracker._core.__getstate__())
    assert state[0] == 7 and state[20].shape == (2, 9)
    np.testing.assert_allclose(state[20][0, :4], [102.0, 52, 162, 232])  # the last box, predicted 0 s on
    np.testing.assert_allclose(state[20][0, 8], 0.0)
    old = type(tracker._core).__new__(type(tracker._core))
    old.__setstate__((4, state[1][:14], *state[2:20]))  # a version-4 state: no box state, no iou_weight
    assert np.isnan(old.tracks()[7]).all()
    for corrupt in ([100.0, 50, 90, 230, 0, 0, 0, 0, 0], [100.0, 50, 160, 230, 0, 0, 0, 0, -1.0],
                    [np.nan, 50, 160, 230, 0, 0, 0, 0, 0], [100.0, 50, 160, 230, np.inf, 0, 0, 0, 0]):  # fmt: skip
        bad = [*state]
        bad[20] = state[20].copy()
        bad[20][0] = corrupt
        with pytest.raises(ValueError, match="tracker state"):
            type(tracker._core).__new__(type(tracker._core)).__setstate__(tuple(bad))


def test_a_tracks_bias_is_its_last_observations_and_survives_its_state():
    """The filter weighs cov - bias and the track reports its filter's covariance plus its last
    observation's bias: against a numpy Kalman filter of the same constant-velocity model. A version-5
    state (before biases) loads with none; a bias that is not finite or has a negative variance is refused."""
    tracker = rf.Tracker(n_init=1, accel_sigma=1.0, initial_speed_sigma=2.0, adapt_noise=False, manoeuvre_sigma=0)
    cov, bias = np.array([[0.09, 0.01], [0.01, 0.04]]), np.array([[0.5, 0.1], [0.1, 0.2]])
    rng = np.random.default_rng(7)
    x, p = None, None
    for k in range(6):
        z = np.array([[3.0 + 0.5 * k, 1.0]]) + rng.normal(0, 0.2, (1, 2))
        tracker._core.update(z, (cov + bias)[None], 0.1 * k, 0.25, bias=bias[None])
        if x is None:  # the first observation starts the track at its own (independent) noise
            x, p = np.array([*z[0], 0, 0]), np.diag([0.0, 0.0, 4.0, 4.0])
            p[:2, :2] = cov
            continue
        f = np.eye(4)
        f[0, 2] = f[1, 3] = 0.1
        g = np.array([[0.005, 0], [0, 0.005], [0.1, 0], [0, 0.1]])  # white acceleration over dt = 0.1 s
        x, p = f @ x, f @ p @ f.T + g @ g.T
        h = np.eye(2, 4)
        gain = p @ h.T @ np.linalg.inv(h @ p @ h.T + cov)
        x, p = x + gain @ (z[0] - h @ x), (np.eye(4) - gain @ h) @ p
    track = tracker.active()[0]
    np.testing.assert_allclose(track.position, x[:2], rtol=1e-12)
    np.testing.assert_allclose(track.position_cov, p[:2, :2] + bias, rtol=1e-10)
    copied = pickle.loads(pickle.dumps(tracker))
    np.testing.assert_array_equal(copied.active()[0].position_cov, track.position_cov)
    state = list(tracker._core.__getstate__())
    assert state[0] == 7 and state[21].shape == (1, 3)
    old = type(tracker._core).__new__(type(tracker._core))
    old.__setstate__((5, *state[1:21]))
    np.testing.assert_array_equal(old.tracks()[8], 0.0)
    for corrupt in ([np.nan, 0, 0.1], [-0.1, 0, 0.1], [0.1, np.inf, 0.1]):
        bad = [*state]
        bad[21] = np.array([corrupt])
        with pytest.raises(ValueError, match="tracker state"):
            type(tracker._core).__new__(type(tracker._core)).__setstate__(tuple(bad))
    with pytest.raises(ValueError, match=r"bias must have shape \(N, 2, 2\)"):
        tracker._core.update(np.zeros((2, 2)), np.tile(cov, (2, 1, 1)), 1.0, 0.25, bias=np.zeros((2, 3)))


@pytest.mark.parametrize(
    "bias",
    [[[0.2, 0.0], [0.0, 0.01]], [[np.nan, 0.0], [0.0, 0.01]], [[-0.01, 0.0], [0.0, 0.01]]],
    ids=["more than cov", "not finite", "negative"],
)
def test_a_bias_the_covariance_cannot_hold_is_filtered_with_it_and_not_kept(bias):
    """As documented on Tracker: the row is filtered on its whole cov and its track keeps no bias."""
    cov = np.array([[[0.1, 0.0], [0.0, 0.1]]])
    with_bias, plain = rf.Tracker(n_init=1), rf.Tracker(n_init=1)
    for k in range(4):
        obs = frame([[5.0 + 0.1 * k, 1.0]], cov=cov, t=k * DT)
        obs.bias_cov = np.array([bias])
        with_bias.update(obs)
        plain.update(frame([[5.0 + 0.1 * k, 1.0]], cov=cov, t=k * DT))
    assert tracker_state(with_bias) == tracker_state(plain)


def test_a_tracker_saved_with_its_biases_outside_its_state_says_so():
    tracker = rf.Tracker()
    state = tracker.__getstate__()
    state["_bias"] = {0: np.eye(2)}  # how the Python Tracker kept them before
    with pytest.warns(RuntimeWarning, match="next observation"):
        rf.Tracker.__new__(rf.Tracker).__setstate__(state)


def test_a_count_that_is_not_an_integer_is_a_type_error_naming_it():
    with pytest.raises(TypeError, match="n_init"):
        rf.Tracker(n_init=float("inf"))
