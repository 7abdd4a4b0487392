"""Tracking quality and speed against peers, on the same observations and covariances.

Scenes (simulated, seeded; 10 Hz): people crossing in straight lines, people
who turn (up to 1.6 rad/s, also when they turn back at the area's edges) and
stop and start (1.5 m/s^2), the same people turning back at the edges at once
(up to 180 degrees in a frame: a stress test beyond 90 deg/s), and groups of
two to four walking side by side 0.6-0.8 m apart, groups crossing groups; each
with every detection seen and with 20 % missed. Each person's height differs from the
size prior's (a range bias per person), box heights jitter by 4 %, bearings by
2 px; the covariances are the size prior's own. The camera sees 65 degrees
across (a 1280 px image, focal length 1000 px): people outside it are neither
detected nor scored, so the straight walkers enter and leave the view, and the
turning people's area lies inside it.

Trackers, each on the same frames: rf.Tracker at its defaults; a plain
constant-velocity Kalman filter in numpy + scipy's linear_sum_assignment (the
30 lines users write; also the speed baseline); rf.NearestNeighbourTracker and
norfair (when installed) at their best gate of a few; and an "oracle" that
knows the true ids but reports the measured positions (its misses are the
detector's, and the scorer can still pair near neighbours crosswise when a
range bias moves one past the other). Scored with py-motmetrics: IDF1 and
identity switches, MOTA. The trackers differ in their rules, so their outputs
are compared by score, not for equality; the speed ratio is per frame on the
same frames. Then the update time of 100 and 1,000 tracks (people on a grid,
one observation each), rf.Tracker (a fresh tracker's first updates, and the
updates after them) against the plain numpy Kalman. The tracker
is single-threaded: one core and all cores are the same figure.
"""

from __future__ import annotations

import math
import time
from functools import partial

import numpy as np
from scipy.optimize import linear_sum_assignment

import rangefuse as rf

DT = 0.1
MATCH_METRES = 2.0
# The camera's image is 1280 x 720 px, its focal length 1000 px and its principal point at the
# centre (65 deg across): people beyond this bearing (rad) are outside the image, neither
# detected nor scored.
HALF_FIELD = math.atan(640 / 1000)
# The bearing (rad) of the edges of the turning scenes' area: 0.1 rad inside the image's.
AREA_HALF_FIELD = HALF_FIELD - 0.1
# Seeds per scene: a scene's identity switches vary by 1-3 between seeds, so a mean over
# six is what a bar of +2 switches can be read against.
SEEDS = range(6)


def in_view(x, y):
    return x > 0 and abs(math.atan2(y, x)) <= HALF_FIELD


def observe(rng, pos, height_factor, p_detect, focal=1000.0, boxes=False):
    """Size-prior observations (N, 2) and covariances (N, 2, 2) of the people at `pos`, and who was seen.

    With boxes=True also the detector boxes (N, 4) they were ranged from: a camera 1.5 m above the
    ground, principal point (640, 360), the box as tall as the size prior saw it, 0.5 m wide
    (scaled with the person), centred on the measured bearing, its bottom and sides off by 2 px.
    """
    seen, zs, rs, xyxy = [], [], [], []
    for i, (x, y) in enumerate(pos):
        if not in_view(x, y) or rng.random() > p_detect:
            continue
        bearing = -math.atan2(y, x)
        box_height = focal * 1.7 * height_factor[i] / x * (1 + rng.normal(0, 0.04))
        depth = focal * 1.7 / box_height
        sb = 2.0 / focal
        b = bearing + rng.normal(0, sb)
        sz = depth * math.hypot(0.07, 0.04)
        j = np.array([[1.0, 0.0], [-math.tan(b), -depth / math.cos(b) ** 2]])
        seen.append(i), zs.append([depth, -depth * math.tan(b)]), rs.append(j @ np.diag([sz**2, sb**2]) @ j.T)
        if boxes:
            u, bottom = 640 + focal * math.tan(b), 360 + focal * 1.5 / x + rng.normal(0, 2.0)
            half = focal * 0.25 * height_factor[i] / x + rng.normal(0, 1.0)
            xyxy.append([u - half, bottom - box_height, u + half, bottom])
    out = seen, np.array(zs).reshape(-1, 2), np.array(rs).reshape(-1, 2, 2)
    return (*out, np.array(xyxy).reshape(-1, 4)) if boxes else out


def observe_depth(rng, pos, heights, p_detect, focal=1000.0, range_sigma=0.03):
    """Depth-sensor observations: range off by range_sigma (relative), bearings by 2 px, and each
    person's height as the pipeline measures it (the box height, 4 % jitter, times the measured
    depth) with the sigma it gives (two edges of 0.02 of the box and the range's). Returns
    (seen, observations (N, 2), covariances (N, 2, 2), (heights, sigmas))."""
    seen, zs, rs, hs = [], [], [], []
    for i, (x, y) in enumerate(pos):
        if not in_view(x, y) or rng.random() > p_detect:
            continue
        b = -math.atan2(y, x) + rng.normal(0, 2.0 / focal)
        depth = x * (1 + rng.normal(0, range_sigma))
        sz, sb = depth * range_sigma, 2.0 / focal
        j = np.array([[1.0, 0.0], [-math.tan(b), -depth / math.cos(b) ** 2]])
        seen.append(i), zs.append([depth, -depth * math.tan(b)]), rs.append(j @ np.diag([sz**2, sb**2]) @ j.T)
        hs.append(heights[i] * (1 + rng.normal(0, 0.04)) * depth / x)
    sigma = np.array(hs) * math.hypot(math.sqrt(2) * 0.02, range_sigma)
    return seen, np.array(zs).reshape(-1, 2), np.array(rs).reshape(-1, 2, 2), (np.array(hs), sigma)


def crossing(seed, p_detect, people=16, frames=200, depth=False, boxes=False):
    """Pairs walking across the view in opposite directions, passing 0.6 m apart in depth."""
    rng = np.random.default_rng(seed)
    starts, velocities = [], []
    for _ in range(people // 2):
        x = rng.uniform(6.0, 14.0)
        for side in (-1, 1):
            v = np.array([rng.normal(0, 0.1), -side * rng.uniform(1.1, 1.5)])
            starts.append(np.array([x + 0.3 * side, 0.0]) - v * rng.uniform(3, 8)), velocities.append(v)
    return straight_scene(rng, starts, velocities, p_detect, frames, depth, boxes)


def observed(rng, pos, factor, p_detect, depth, boxes=False):
    """A frame's (truth, seen, observations, covariances[, heights or boxes]): size-prior or depth-sensor
    ones. truth is (ids, positions) of the people in the camera's view, the only ones scored."""
    visible = np.flatnonzero([in_view(x, y) for x, y in pos])
    truth = (visible, pos[visible])
    if depth:
        return (truth, *observe_depth(rng, pos, 1.7 * factor, p_detect))
    return (truth, *observe(rng, pos, factor, p_detect, boxes=boxes))


def straight_scene(rng, starts, velocities, p_detect, frames, depth=False, boxes=False):
    """Frames (observed()) of people walking from `starts` at `velocities`."""
    factor = rng.normal(1, 0.07, len(starts))
    scene = []
    for k in range(frames):
        pos = np.array(starts) + np.array(velocities) * k * DT
        scene.append(observed(rng, pos, factor, p_detect, depth, boxes))
    return scene


def turning(seed, p_detect, people=16, frames=200, depth=False, boxes=False, reversals=False):
    """People in an area of the view 4-15 m ahead, at most 5 m and AREA_HALF_FIELD to the side, who
    turn (up to 1.6 rad/s, about 90 deg/s), stop and start; one who leaves the area turns back towards
    its centre at 1.6 rad/s. With reversals=True they turn back at once instead (a heading change of up
    to 180 deg in one frame: beyond the scene's 90 deg/s)."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(5, 14, people)
    pos = np.column_stack([x, rng.uniform(-1, 1, people) * np.minimum(4, x * math.tan(AREA_HALF_FIELD))])
    heading, speed = rng.uniform(-np.pi, np.pi, people), rng.uniform(1.0, 1.5, people)
    target, turn, factor = speed.copy(), np.zeros(people), rng.normal(1, 0.07, people)
    scene = []
    for _ in range(frames):
        turn = np.where(rng.random(people) < 0.02, rng.uniform(-1.6, 1.6, people), turn)
        turn = np.where(rng.random(people) < 0.03, 0.0, turn)
        stop = rng.random(people) < 0.01
        target = np.where(stop, np.where(target > 0, 0.0, rng.uniform(1.0, 1.5, people)), target)
        speed = speed + np.clip(target - speed, -1.5 * DT, 1.5 * DT)
        inward = np.arctan2(-pos[:, 1], 9.5 - pos[:, 0])
        out = outside_area(pos)
        if reversals:
            heading = heading + turn * DT
            pos = pos + DT * speed[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])
            out = outside_area(pos)
            heading = np.where(out, np.arctan2(-pos[:, 1], 9.5 - pos[:, 0]), heading)
        else:
            back = np.clip(np.angle(np.exp(1j * (inward - heading))), -1.6 * DT, 1.6 * DT)
            heading = np.where(out, heading + back, heading + turn * DT)
            pos = pos + DT * speed[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])
        scene.append(observed(rng, pos.copy(), factor, p_detect, depth, boxes))
    return scene


def outside_area(pos):
    bearing = np.abs(np.arctan2(pos[:, 1], pos[:, 0]))
    return (pos[:, 0] < 4) | (pos[:, 0] > 15) | (np.abs(pos[:, 1]) > 5) | (bearing > AREA_HALF_FIELD)


def groups(seed, p_detect, people=16, frames=200, depth=False, boxes=False):
    """Groups of 2-4 people walking abreast 0.6-0.8 m apart; groups walk across the view both ways."""
    rng = np.random.default_rng(seed)
    starts, velocities = [], []
    while len(starts) < people:
        size = min(int(rng.integers(2, 5)), people - len(starts))
        x, side = rng.uniform(6.0, 14.0), rng.choice([-1, 1])
        speed, gap = rng.uniform(1.0, 1.5), rng.uniform(0.6, 0.8)
        v = np.array([rng.normal(0, 0.05), -side * speed])
        origin = np.array([x, side * rng.uniform(3, 9)])
        for member in range(size):
            starts.append(origin + [(member - (size - 1) / 2) * gap, 0.0]), velocities.append(v)
    return straight_scene(rng, starts, velocities, p_detect, frames, depth, boxes)


class PlainKalman:
    """A constant-velocity Kalman filter per track, Mahalanobis gate, scipy's optimal assignment."""

    def __init__(self, accel=1.0, gate=11.83, n_init=3, max_missed=5):
        self.f = np.eye(4)
        self.f[0, 2] = self.f[1, 3] = DT
        g = np.array([[DT**2 / 2, 0], [0, DT**2 / 2], [DT, 0], [0, DT]])
        self.q, self.gate, self.n_init, self.max_missed = accel**2 * g @ g.T, gate, n_init, max_missed
        self.x, self.p = np.zeros((0, 4)), np.zeros((0, 4, 4))
        self.ids, self.hits, self.missed, self.next_id = np.zeros(0, int), np.zeros(0, int), np.zeros(0, int), 0

    def update(self, zs, rs, size=None):
        self.x, self.p = self.x @ self.f.T, self.f @ self.p @ self.f.T + self.q
        matched_tracks, matched_obs = np.zeros(len(self.x), bool), np.zeros(len(zs), bool)
        if len(self.x) and len(zs):
            s = self.p[:, None, :2, :2] + rs[None]
            r = zs[None] - self.x[:, None, :2]
            d2 = np.einsum("tni,tni->tn", r, np.linalg.solve(s, r[..., None])[..., 0])
            rows, cols = linear_sum_assignment(np.where(d2 <= self.gate, d2, 1e9))
            for t, n in zip(rows, cols):
                if d2[t, n] > self.gate:
                    continue
                k = self.p[t][:, :2] @ np.linalg.inv(s[t, n])
                self.x[t] = self.x[t] + k @ r[t, n]
                self.p[t] = (np.eye(4) - k @ np.eye(2, 4)) @ self.p[t]
                matched_tracks[t], matched_obs[n] = True, True
        self.hits = np.where(matched_tracks, self.hits + 1, self.hits)
        self.missed = np.where(matched_tracks, 0, self.missed + 1)
        keep = (self.missed <= self.max_missed) & ((self.hits >= self.n_init) | (self.missed == 0))
        self.x, self.p, self.ids, self.hits, self.missed = (a[keep] for a in (self.x, self.p, self.ids, self.hits,
                                                                               self.missed))  # fmt: skip
        new = np.flatnonzero(~matched_obs)
        if len(new):
            p0 = np.zeros((len(new), 4, 4))
            p0[:, :2, :2], p0[:, 2, 2], p0[:, 3, 3] = rs[new], 4.0, 4.0
            self.x = np.vstack([self.x, np.column_stack([zs[new], np.zeros((len(new), 2))])])
            self.p = np.concatenate([self.p, p0])
            self.ids = np.concatenate([self.ids, self.next_id + np.arange(len(new))])
            self.hits, self.missed = np.concatenate([self.hits, np.ones(len(new), int)]), np.concatenate(
                [self.missed, np.zeros(len(new), int)])  # fmt: skip
            self.next_id += len(new)
        shown = self.hits >= self.n_init
        return self.ids[shown].tolist(), self.x[shown, :2]


def rangefuse_tracker(**options):
    tracker = rf.Tracker(**options)
    frame = {"t": 0}

    def step(zs, rs, size=None, scores=None, boxes=None):
        height, sigma = (None, None) if size is None else size
        xyxy = np.tile([1.0, 1, 2, 2], (len(zs), 1)) if boxes is None else boxes
        obs = rf.Observations(zs[:, 0], -np.arctan2(zs[:, 1], zs[:, 0]), rf.Detections(xyxy, scores=scores),
                              ground=zs, cov=rs, height=height, height_sigma=sigma)  # fmt: skip
        tracker.update(obs, t=frame["t"] * DT)
        frame["t"] += 1
        shown = [t for t in tracker.active() if t.state != "tentative"]
        return [t.id for t in shown], np.array([t.position for t in shown]).reshape(-1, 2)

    return step


def nearest(max_distance):
    tracker = rf.NearestNeighbourTracker(max_distance=max_distance)
    frame = {"t": 0}

    def step(zs, rs, size=None):
        obs = rf.Observations(zs[:, 0], -np.arctan2(zs[:, 1], zs[:, 0]), rf.Detections(np.tile([1.0, 1, 2, 2],
                              (len(zs), 1))), ground=zs)  # fmt: skip
        ids = tracker.update(obs, t=frame["t"] * DT)
        frame["t"] += 1
        return ids.tolist(), zs

    return step


def norfair_tracker(threshold):
    import norfair

    tracker = norfair.Tracker(distance_function="euclidean", distance_threshold=threshold)

    def step(zs, rs, size=None):
        tracked = tracker.update([norfair.Detection(points=z[None]) for z in zs])
        return [t.id for t in tracked], np.array([t.estimate[0] for t in tracked]).reshape(-1, 2)

    return step


def score(mm, scene, make, oracle=False):
    acc = mm.MOTAccumulator(auto_id=True)
    step = None if oracle else make()
    elapsed = 0.0
    for (truth_ids, pos), seen, zs, rs, *size in scene:
        if oracle:
            ids, xy = seen, zs
        else:
            start = time.perf_counter()
            ids, xy = step(zs, rs, *size)
            elapsed += time.perf_counter() - start
        acc.update(truth_ids.tolist(), ids, mm.distances.norm2squared_matrix(pos, xy, max_d2=MATCH_METRES**2))
    summary = mm.metrics.create().compute(acc, metrics=["idf1", "num_switches", "mota"], name="run")
    idf1, switches, mota = (float(summary[key].iloc[0]) for key in ("idf1", "num_switches", "mota"))
    return idf1, switches, mota, elapsed / len(scene)


def best_of(mm, scenes, makers):
    """The (label, IDF1, switches, MOTA, seconds per frame) of the maker with the best mean IDF1."""
    results = []
    for label, make in makers:
        runs = [score(mm, scene, make) for scene in scenes]
        results.append((label, *np.mean(runs, axis=0)))
    return max(results, key=lambda r: r[1])


def main():
    import motmetrics as mm

    try:
        import norfair  # noqa: F401

        have_norfair = True
    except ImportError:
        have_norfair = False
    print(f"rangefuse {rf.__version__}: mean over {len(SEEDS)} seeds of 16 people, 200 frames at 10 Hz")
    reversing = partial(turning, reversals=True)
    scenes = {"crossing": (crossing, 1.0), "crossing, 20 % missed": (crossing, 0.8), "turning": (turning, 1.0),
              "turning, 20 % missed": (turning, 0.8), "turning back at once at the edges": (reversing, 1.0),
              "turning back at once, 20 % missed": (reversing, 0.8), "groups": (groups, 1.0),
              "groups, 20 % missed": (groups, 0.8)}  # fmt: skip
    for name, (make_scene, p_detect) in scenes.items():
        runs = [make_scene(seed, p_detect) for seed in SEEDS]
        gates = (0.5, 1.0, 2.0)
        rows = [best_of(mm, runs, [("rf.Tracker()", rangefuse_tracker)]),
                best_of(mm, runs, [("plain numpy Kalman", lambda: PlainKalman().update)]),
                best_of(mm, runs, [(f"NearestNeighbour gate {g}", lambda g=g: nearest(g)) for g in gates])]  # fmt: skip
        if have_norfair:
            rows.append(best_of(mm, runs, [(f"norfair threshold {d}", lambda d=d: norfair_tracker(d))
                                           for d in gates]))  # fmt: skip
        oracle = np.mean([score(mm, scene, None, oracle=True) for scene in runs], axis=0)
        rows.append(("oracle (true ids)", *oracle))
        print(f"\n{name}")
        for label, idf1, switches, mota, seconds in rows:
            timing = f"  {seconds * 1e3:6.2f} ms/frame" if seconds else ""
            print(f"  {label:<28} IDF1 {idf1:.3f}  switches {switches:6.1f}  MOTA {mota:.3f}{timing}")
        ours, plain = rows[0][4], rows[1][4]
        print(f"  rf.Tracker per frame: {plain / ours:.1f}x the plain numpy Kalman's speed (1 core = all cores)")
    if not have_norfair:
        print("\nnorfair skipped: pip install norfair --no-deps (and rich)")
    for name, make_scene in (("crossing", crossing), ("turning", turning)):
        print(f"\n{name}, 20 % of detections occluded to a low score, 3 low-score clutter detections per frame")
        runs = [with_scores(make_scene(seed, 1.0), seed) for seed in SEEDS]
        for label, idf1, switches, mota in scored_runs(mm, runs):
            print(f"  {label:<32} IDF1 {idf1:.3f}  switches {switches:6.1f}  MOTA {mota:.3f}")
    size_cue(mm, have_norfair)
    overlap_cue(mm)
    update_times()


def size_cue(mm, have_norfair):
    """The size cue's effect: the same scenes seen by a depth sensor, whose observations carry heights."""
    print("\nseen by a depth sensor (3 % range noise), people 1.7 m +- 7 %: the size cue (Observations.height)")
    scenes = {"crossing": (crossing, 1.0), "turning": (turning, 1.0), "groups": (groups, 1.0),
              "groups, 20 % missed": (groups, 0.8)}  # fmt: skip
    for name, (make_scene, p_detect) in scenes.items():
        runs = [make_scene(seed, p_detect, depth=True) for seed in SEEDS]
        rows = [best_of(mm, runs, [("rf.Tracker()", rangefuse_tracker)]),
                best_of(mm, runs, [("rf.Tracker(size_cue=False)", lambda: rangefuse_tracker(size_cue=False))]),
                best_of(mm, runs, [("plain numpy Kalman", lambda: PlainKalman().update)])]  # fmt: skip
        if have_norfair:
            rows.append(best_of(mm, runs, [(f"norfair threshold {d}", lambda d=d: norfair_tracker(d))
                                           for d in (0.5, 1.0, 2.0)]))  # fmt: skip
        rows.append(("oracle (true ids)", *np.mean([score(mm, scene, None, oracle=True) for scene in runs], axis=0)))
        print(f"\n{name}, depth sensor")
        for label, idf1, switches, mota, _ in rows:
            print(f"  {label:<28} IDF1 {idf1:.3f}  switches {switches:6.1f}  MOTA {mota:.3f}")


def overlap_cue(mm):
    """The overlap cue's effect: the size-prior scenes with the boxes the observations came from."""
    print("\nthe overlap cue (iou_weight) on the size-prior scenes, with their detector boxes")
    scenes = {"crossing": (crossing, 1.0), "turning": (turning, 1.0), "turning, 20 % missed": (turning, 0.8),
              "groups": (groups, 1.0), "groups, 20 % missed": (groups, 0.8)}  # fmt: skip

    def with_boxes(**options):
        return lambda: (lambda step: lambda zs, rs, boxes: step(zs, rs, boxes=boxes))(rangefuse_tracker(**options))

    for name, (make_scene, p_detect) in scenes.items():
        runs = [make_scene(seed, p_detect, boxes=True) for seed in SEEDS]
        rows = [best_of(mm, runs, [("rf.Tracker()", with_boxes())])]
        rows += [best_of(mm, runs, [(f"rf.Tracker(iou_weight={w})", with_boxes(iou_weight=w))]) for w in (1, 4)]
        rows.append(("oracle (true ids)", *np.mean([score(mm, scene, None, oracle=True) for scene in runs], axis=0)))
        print(f"\n{name}, with boxes")
        for label, idf1, switches, mota, _ in rows:
            print(f"  {label:<28} IDF1 {idf1:.3f}  switches {switches:6.1f}  MOTA {mota:.3f}")


def with_scores(scene, seed, low_share=0.2, clutter=3):
    """Scores for a scene's detections: low_share of them occluded (score 0.2-0.5), the rest 0.6-1.0,
    plus `clutter` false detections per frame at 0.1-0.45 anywhere in the view 5-15 m ahead, with size-prior
    covariances."""
    rng = np.random.default_rng(1000 + seed)
    out = []
    for truth, seen, zs, rs in scene:
        occluded = rng.random(len(zs)) < low_share
        scores = np.where(occluded, rng.uniform(0.2, 0.5, len(zs)), rng.uniform(0.6, 1.0, len(zs)))
        x = rng.uniform(5, 15, clutter)
        fake = np.column_stack([x, rng.uniform(-1, 1, clutter) * np.minimum(6, x * math.tan(HALF_FIELD))])
        _, _, fake_rs = observe(rng, fake, np.ones(clutter), 1.0)
        out.append((truth, seen, np.vstack([zs, fake]), np.concatenate([rs, fake_rs]),
                    np.concatenate([scores, rng.uniform(0.1, 0.45, clutter)])))  # fmt: skip
    return out


def scored_runs(mm, runs):
    """The second pass against the users' score threshold, on scored scenes: (label, IDF1, switches, MOTA)."""

    def high_only(make):
        def wrapped():
            step = make()
            return lambda zs, rs, scores: step(zs[scores >= 0.5], rs[scores >= 0.5])

        return wrapped

    makers = [("rf.Tracker(), every detection", lambda: (lambda step: lambda zs, rs, sc: step(zs, rs))(
                  rangefuse_tracker())),
              ("rf.Tracker(), scores >= 0.5", high_only(rangefuse_tracker)),
              ("rf.Tracker(score_threshold=0.5)",
               lambda: (lambda step: lambda zs, rs, sc: step(zs, rs, scores=sc))(
                   rangefuse_tracker(score_threshold=0.5))),
              ("plain numpy Kalman, >= 0.5", high_only(lambda: PlainKalman().update))]  # fmt: skip
    try:
        import norfair  # noqa: F401

        makers.append(("norfair threshold 2.0, >= 0.5", high_only(lambda: norfair_tracker(2.0))))
    except ImportError:
        pass
    rows = []
    for label, make in makers:
        results = []
        for scene in runs:
            acc, step = mm.MOTAccumulator(auto_id=True), make()
            for (truth_ids, pos), _, zs, rs, scores in scene:
                ids, xy = step(zs, rs, scores)
                distances = mm.distances.norm2squared_matrix(pos, xy, max_d2=MATCH_METRES**2)
                acc.update(truth_ids.tolist(), ids, distances)
            summary = mm.metrics.create().compute(acc, metrics=["idf1", "num_switches", "mota"], name="run")
            results.append([float(summary[key].iloc[0]) for key in ("idf1", "num_switches", "mota")])
        rows.append((label, *np.mean(results, axis=0)))
    return rows


def update_times(frames=250, first=50):
    """Microseconds per update of n tracks, each matched by one observation, after they confirmed.

    rf.Tracker's median over a fresh tracker's updates 10 to `first` (its buffers still being
    touched for the first time) and over the updates after them (a tracker that has run a while);
    the plain numpy Kalman's over updates 10 to `first` (its cost does not change with time).
    """
    print("\nupdate of n confirmed tracks, one observation each (people 3 m apart on a grid, walking)")
    for n in (100, 1000):
        side = int(math.ceil(math.sqrt(n)))
        grid = np.stack(np.meshgrid(np.arange(side), np.arange(side)), -1).reshape(-1, 2)[:n] * 3.0 + [5.0, -40.0]
        rng = np.random.default_rng(n)
        velocity = np.array([1.0, 0.3]) + rng.normal(0, 0.1, (n, 2))  # a crowd walking one way
        rs = np.broadcast_to(np.diag([0.04, 0.01]), (n, 2, 2)).copy()
        frames_xy = [grid + velocity * k * DT + rng.normal(0, 0.1, (n, 2)) for k in range(frames)]
        tracker = rf.Tracker(capacity=1024)
        core = rf.Tracker(capacity=1024)._core  # the compiled update itself: arrays in, ids out
        plain = PlainKalman()
        ours, through_python, theirs = [], [], []
        for k, xy in enumerate(frames_xy):  # each tracker's stream on its own, as users run it
            start = time.perf_counter()
            ids = core.update(xy, rs, k * DT, 0.25)
            ours.append(time.perf_counter() - start)
        boxes = rf.Detections(np.tile([1.0, 1, 2, 2], (n, 1)))
        for k, xy in enumerate(frames_xy):
            obs = rf.Observations(xy[:, 0], -np.arctan2(xy[:, 1], xy[:, 0]), boxes, t=k * DT, ground=xy, cov=rs)
            start = time.perf_counter()
            tracker.update(obs)
            through_python.append(time.perf_counter() - start)
        assert np.array_equal(obs.track_id, ids)  # the same update either way
        for xy in frames_xy[:first]:
            start = time.perf_counter()
            plain.update(xy, rs)
            theirs.append(time.perf_counter() - start)
        assert len(set(ids.tolist())) == n and (ids >= 0).all()  # every person tracked, none shared
        fresh_us, warm_us = 1e6 * np.median(ours[10:first]), 1e6 * np.median(ours[first:])
        python_us, theirs_us = 1e6 * np.median(through_python[first:]), 1e6 * np.median(theirs[10:])
        print(f"  {n:5d} tracks: rf.Tracker {fresh_us:8.1f} us over updates 10-{first}, {warm_us:.1f} us after them "
              f"(Tracker.update {python_us:.1f} us), plain numpy Kalman {theirs_us:9.1f} us: "
              f"{theirs_us / fresh_us:.1f}x (1 core = all cores)")  # fmt: skip


if __name__ == "__main__":
    main()
