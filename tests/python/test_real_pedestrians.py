"""Real pedestrians: TUD-Stadtmitte's annotated boxes with their ground positions (rf.datasets.tud_stadtmitte).

A fixed camera 20-33 m from 10 people crossing a street, 1,156 boxes. The
camera is calibrated by rf.fit_camera from 20 of the boxes (a survey) and
everything is scored on the other 1,136: ground-position NEES and the share
inside the 95 % ellipse at the defaults, the fused error against each ranger,
and the tracker's identities on the boxes jittered as a detector's.

The ground positions are MOTChallenge's, computed from the annotated foot
points through its calibration, so a GroundPlane's error against them is only
the calibrations' difference (0.06 m), not the annotation's noise: its
covariance is pessimistic here by design.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import require_module

import rangefuse as rf

CHI2_95 = 5.991


@pytest.fixture(scope="module")
def scene():
    require_module("motmetrics")
    data = rf.datasets.tud_stadtmitte()
    survey = np.random.default_rng(0).choice(len(data.boxes), 20, replace=False)
    held = np.setdiff1d(np.arange(len(data.boxes)), survey)
    fit = rf.fit_camera(data.boxes[survey], data.world_xy[survey], data.width, data.height)
    return data, fit, survey, held


def scores(ranger, camera, boxes, truth):
    """(mean NEES, share inside the 95 % ellipse, median error in m) of a ranger's held-out rows."""
    obs = rf.Pipeline(camera, ranger).process(detections=boxes)
    e = (obs.xy - truth)[obs.valid]
    d2 = np.einsum("ni,nij,nj->n", e, np.linalg.inv(obs.cov[obs.valid]), e)
    return float(d2.mean()), float(np.mean(d2 < CHI2_95)), float(np.median(np.linalg.norm(e, axis=1)))


def test_the_data_and_its_calibration(scene):
    data, fit, survey, held = scene
    assert len(data.boxes) == 1156 and len(np.unique(data.track_id)) == 10 and data.frame.max() == 179
    assert fit.count == 20 and fit.rms < 1.5  # 1.08 px
    d = np.hypot(*(data.world_xy - [fit.camera.mount.x, fit.camera.mount.y]).T)
    assert 19 < d.min() and d.max() < 34  # the "18-32 m"
    # The survey's own fit places the other 1,136 feet within centimetres.
    points = fit.camera.ground_points(*rf.PinholeCamera.foot_points(fit.camera, data.boxes[held]).T)[:, :2]
    assert np.median(np.linalg.norm(points - data.world_xy[held], axis=1)) < 0.1


def test_the_size_prior_is_honest_at_its_defaults(scene):
    """NEES 2.60 with 99.5 % inside when written (issue 17 measured 14.0 and 28 % before box_sigma)."""
    data, fit, _, held = scene
    nees, inside, median = scores(rf.SizePrior(), fit.camera, data.boxes[held], data.world_xy[held])
    assert 1.5 < nees < 3.5 and inside > 0.95, (nees, inside)
    assert 1.0 < median < 2.5  # 1.72 m: people's heights differ


def test_the_ground_plane_on_the_calibrated_camera_covers_the_real_errors(scene):
    """Median error 0.060 m; NEES 0.63, 99.6 % inside: pessimistic, as the positions come from the boxes.

    fit_camera's camera keeps its calibration, so GroundPlane() on it is
    GroundPlane(calibration=fit). On the same camera as a plain PinholeCamera
    the defaults assume a mount set by hand (0.5 deg of pitch): an along-sight
    sigma of 4.1 m at 20-33 m against a real error of 0.09 m.
    """
    data, fit, _, held = scene
    for ranger in (rf.GroundPlane(calibration=fit), rf.GroundPlane()):
        nees, inside, median = scores(ranger, fit.camera, data.boxes[held], data.world_xy[held])
        assert inside > 0.95 and nees < 2.0 and median < 0.1, (ranger, nees, inside, median)
    hand_set = rf.Pipeline(fit.camera.uncalibrated(), rf.GroundPlane()).process(detections=data.boxes[held])
    calibrated = rf.Pipeline(fit.camera, rf.GroundPlane()).process(detections=data.boxes[held])
    spread = [np.median(np.trace(obs.cov, axis1=1, axis2=2)) for obs in (hand_set, calibrated)]
    assert spread[0] > 30 * spread[1], spread


def jittered(data, rows, seed, jitter=3.0):
    """The boxes of `rows` with N(0, jitter) px on every edge, as a detector's."""
    return data.boxes[rows] + np.random.default_rng(seed).normal(0.0, jitter, (len(rows), 4))


def test_the_fusion_at_the_defaults_is_within_1_2_of_its_better_ranger_on_detector_jittered_boxes(scene):
    """Fusion([GroundPlane(), SizePrior()]) on fit_camera's camera, boxes with 3 px of jitter, 3 seeds.

    0.367 m fused against 0.341 m for the ground plane (1.08x) and 1.78 m for
    the size prior, NEES 3.10 with 86 % inside, when written (2 px: 0.272 m
    against 0.233 m, NEES 2.18 with 95 % inside). The issue
    measured 21x at the defaults of the time. On the annotated boxes
    themselves it is 0.135 m against 0.060 m: the ground positions were made
    from those very foot points, so the ground plane's foot-row noise, which
    the fusion rightly weighs, is not in its error there.
    """
    data, fit, _, held = scene
    truth = data.world_xy[held]
    fusion = rf.Fusion([rf.GroundPlane(), rf.SizePrior()])
    runs = []
    for seed in range(3):
        boxes = jittered(data, held, seed)
        runs.append([scores(r, fit.camera, boxes, truth) for r in (fusion, *fusion.rangers)])
    fused, *members = np.mean(runs, axis=0)
    assert fused[2] <= 1.2 * min(m[2] for m in members), (fused, members)
    assert 1.0 <= fused[0] <= 3.5 and fused[1] > 0.8, fused
    annotated = scores(fusion, fit.camera, data.boxes[held], truth)
    assert annotated[2] < 0.2 and annotated[1] > 0.95, annotated


def test_a_fusion_fitted_to_the_survey_is_within_1_2_of_its_better_ranger(scene):
    """fit_noise on the 20 survey boxes, scored on the rest: 0.067 m fused against 0.060 m for the ground plane.

    Its NEES is 1.39 with 100 % inside. Both rangers read the box's centre
    column, so the fusion counts that bearing error once at the larger of the
    two fitted sigmas; counted twice, across-sight NEES was 3.7 and the total 3.8.
    """
    data, fit, survey, held = scene
    fusion = rf.Fusion([rf.GroundPlane(), rf.SizePrior()])
    fitted = rf.fit_noise(fusion, fit.camera, data.boxes[survey], data.world_xy[survey])
    truth = data.world_xy[held]
    fused = scores(fitted, fit.camera, data.boxes[held], truth)
    members = [scores(r, fit.camera, data.boxes[held], truth) for r in fitted.rangers]
    better = min(m[2] for m in members)
    assert fused[2] <= 1.2 * better, (fused, members)
    assert 1.0 <= fused[0] <= 3.5 and fused[1] > 0.9, fused


def identities(ranger, data, camera, seed, jitter=3.0, drop=0.1):
    """IDF1, identity switches and MOTA of a default Tracker on boxes jittered by `jitter` px, `drop` missed.

    A track's row is scored against the annotated identity of the box it came from.
    """
    mm = require_module("motmetrics")
    rng = np.random.default_rng(seed)
    pipeline = rf.Pipeline(camera, ranger, tracker=rf.Tracker())
    acc = mm.MOTAccumulator(auto_id=True)
    for frame in np.unique(data.frame):
        rows = np.flatnonzero(data.frame == frame)
        kept = rows[rng.random(len(rows)) > drop]
        boxes = data.boxes[kept] + rng.normal(0.0, jitter, (len(kept), 4))
        obs = pipeline.process(detections=boxes, t=(frame - 1) / data.fps)
        tracked = [(int(i), row) for i, row in zip(obs.track_id, kept) if i >= 0]
        same_box = np.array([[0.0 if row == r else np.nan for _, r in tracked] for row in rows])
        acc.update(data.track_id[rows].tolist(), [i for i, _ in tracked], same_box.reshape(len(rows), len(tracked)))
    summary = mm.metrics.create().compute(acc, metrics=["idf1", "num_switches", "mota"])
    return float(summary["idf1"].iloc[0]), int(summary["num_switches"].iloc[0]), float(summary["mota"].iloc[0])


@pytest.mark.parametrize("ranger", ["ground_plane", "size_prior", "fusion"])
def test_the_tracker_keeps_real_people_through_detector_jitter_at_its_defaults(scene, ranger):
    """3 px of jitter on every edge and 10 % of the boxes dropped, on fit_camera's camera, 3 seeds.

    IDF1 0.943 (ground plane), 0.942 (size prior) and 0.938 (their Fusion) when written.

    Issue 17 measured IDF1 0.34 with 311 switches at the defaults of the time.
    """
    data, fit, _, _ = scene
    make = {
        "ground_plane": rf.GroundPlane,
        "size_prior": rf.SizePrior,
        "fusion": lambda: rf.Fusion([rf.GroundPlane(), rf.SizePrior()]),
    }[ranger]
    runs = [identities(make(), data, fit.camera, seed) for seed in range(3)]
    idf1 = np.mean([r[0] for r in runs])
    assert idf1 >= 0.9, runs
    assert np.mean([r[2] for r in runs]) > 0.85, runs  # 10 % missed caps MOTA at 0.9


def track_errors(ranger, data, camera, shared=True):
    """(mean NEES along the line of sight, across it, 2-dof mean NEES, share inside the 95 % ellipse) of the
    confirmed tracks of a default Tracker on the annotated boxes, each track scored against the ground
    position of the person of its row; with shared=False the rows' bias_cov is filtered as frame noise."""
    pipeline, tracker = rf.Pipeline(camera, ranger), rf.Tracker()
    camera_xy = np.array([camera.mount.x, camera.mount.y])
    along, across, d2 = [], [], []
    for frame in np.unique(data.frame):
        rows = np.flatnonzero(data.frame == frame)
        obs = pipeline.process(detections=data.boxes[rows], t=(frame - 1) / data.fps)
        if not shared:
            obs.bias_cov = None
        person = dict(zip(tracker.update(obs).tolist(), rows.tolist()))
        for track in tracker.active():
            if track.state != "confirmed" or track.id not in person:
                continue
            truth = data.world_xy[person[track.id]]
            e, cov = track.position - truth, track.position_cov
            u = (truth - camera_xy) / np.linalg.norm(truth - camera_xy)
            for axis, out in ((u, along), (np.array([-u[1], u[0]]), across)):
                out.append((e @ axis) ** 2 / (axis @ cov @ axis))
            d2.append(e @ np.linalg.solve(cov, e))
    d2 = np.array(d2)
    return float(np.mean(along)), float(np.mean(across)), float(d2.mean()), float(np.mean(d2 < CHI2_95))


def test_size_prior_tracks_keep_each_persons_height_error_on_real_people(scene):
    """A person's height is off the class's 1.7 m by the same share in every frame: the size prior's
    bias_cov, which a Tracker adds back to the track instead of averaging it away.

    When written, on the annotated boxes: the size prior's tracks have along-sight NEES 1.33 (17.1 with
    the height spread filtered as frame noise: 12 % inside the 95 % ellipse), the Fusion's 0.71 (1.29:
    the ground plane leads it). Across the line of sight both are 3.3-3.5 against the ground plane's
    1.3: the camera's 1.6 deg roll puts a person's mid-body about 2 px beside their feet in a 155 px
    box, so the box's centre column, which a size prior reads at mid-body, is 2 cm from the
    bottom-centre foot point the ground truth was made from (the size prior's rows are 2.2 cm off it on
    average); tracks average the bearing's noise below that. Mean 2-dof NEES 5.1
    with 60 % inside (size prior), 4.1 with 76 % (Fusion), 1.6 with 95 % (ground plane).
    """
    data, fit, _, _ = scene
    size_prior = track_errors(rf.SizePrior(), data, fit.camera)
    assert 0.7 < size_prior[0] < 2.0 and size_prior[1] < 5.0, size_prior
    assert track_errors(rf.SizePrior(), data, fit.camera, shared=False)[0] > 8.0
    fused = track_errors(rf.Fusion([rf.GroundPlane(), rf.SizePrior()]), data, fit.camera)
    assert 0.4 < fused[0] < 2.0 and fused[1] < 5.0, fused
    ground = track_errors(rf.GroundPlane(), data, fit.camera)
    assert ground[2] < 2.5 and ground[3] > 0.9, ground
