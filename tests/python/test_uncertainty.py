"""The rangers' covariances are honest: NEES on simulated scenes whose noise follows each model.

For each ranger, seeded scenes with known truth are rendered with exactly the
noise its documented model describes; the normalized estimation error squared
e^T cov^-1 e of the ground positions (2 degrees of freedom) is averaged over
independent detections and must lie inside its two-sided 95 % chi-square
bounds. A second check per ranger scales the covariance by 2 and expects the
test to notice (the bounds are tight enough to catch a wrong model).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import require_module

import rangefuse as rf

CAMERA = rf.PinholeCamera.from_fov(640, 480, 70)


def nees_bounds(samples: int) -> tuple[float, float]:
    stats = require_module("scipy.stats")
    lo, hi = stats.chi2.ppf([0.025, 0.975], 2 * samples) / samples
    return float(lo), float(hi)


def mean_nees(errors: np.ndarray, cov: np.ndarray) -> float:
    return float(np.mean(np.einsum("ni,nij,nj->n", errors, np.linalg.inv(cov), errors)))


def check_consistent(errors, cov):
    lo, hi = nees_bounds(len(errors))
    nees = mean_nees(errors, cov)
    assert lo <= nees <= hi, (nees, lo, hi)
    assert not lo <= mean_nees(errors, 2 * cov) <= hi  # a covariance twice too large is caught
    return nees


def people(rng, n, near=4.0, far=15.0):
    """Ground truth: REP-103 positions in the camera's view."""
    z = rng.uniform(near, far, n)
    bearing = rng.uniform(-0.45, 0.45, n)
    return np.column_stack([z, -z * np.tan(bearing)])


def noisy_boxes(rng, ground, heights, pixel_sigma, camera=CAMERA, width=0.5, camera_height=1.4):
    """Pinhole boxes of upright people, each edge moved by N(0, pixel_sigma) pixels."""
    z, right = ground[:, 0], -ground[:, 1]
    top = np.column_stack([right - width / 2, camera_height - heights, z])
    bottom = np.column_stack([right + width / 2, np.full_like(z, camera_height), z])
    boxes = np.hstack([camera.project(top), camera.project(bottom)])
    return boxes + rng.normal(0, pixel_sigma, boxes.shape)


def test_size_prior_covariance_is_consistent():
    rng = np.random.default_rng(1)
    n = 2000
    truth = people(rng, n)
    ranger = rf.SizePrior(1.7, height_sigma=0.07, pixel_sigma=1.0, box_sigma=0.0)
    heights = 1.7 * (1 + rng.normal(0, 0.07, n))  # the class's height spread
    boxes = noisy_boxes(rng, truth, heights, 1.0)  # the model's pixel_sigma: 1 px on every edge
    obs = rf.Pipeline(CAMERA, ranger).process(detections=boxes)
    assert obs.cov.shape == (n, 2, 2) and obs.depth_sigma.shape == (n,)
    check_consistent(obs.xy - truth, obs.cov)


def test_depth_map_covariance_is_consistent_with_a_proportional_sensor():
    rng = np.random.default_rng(2)
    k, pixel_noise, frames, per_frame = 0.004, 0.05, 250, 4
    ranger = rf.DepthMap("median", sensor=rf.uncertainty.proportional(k), pixel_sigma=1.0, box_sigma=0.0)
    errors, covs = [], []
    for _ in range(frames):
        truth = np.column_stack([rng.uniform(4, 12, per_frame), np.linspace(-3, 3, per_frame)])
        truth[:, 1] *= truth[:, 0] / 12  # spread across the view, never overlapping
        boxes = noisy_boxes(rng, truth, np.full(per_frame, 1.7), 0.0)
        depth = np.full((480, 640), 40.0, np.float32)
        for (x1, y1, x2, y2), z in zip(boxes, truth[:, 0]):
            rows = slice(max(0, int(y1) - 3), int(y2) + 4)
            cols = slice(max(0, int(x1) - 3), int(x2) + 4)
            common = rng.normal(0, k * z**2)  # the sensor's error, shared by the box
            patch = depth[rows, cols]
            depth[rows, cols] = z + common + rng.normal(0, pixel_noise, patch.shape)
        edges = np.zeros((per_frame, 4))
        edges[:, [0, 2]] = rng.normal(0, 1.0, (per_frame, 2))
        detections = boxes + edges
        obs = rf.Pipeline(CAMERA, ranger).process(detections=detections, depth=depth)
        errors.append(obs.xy - truth)
        covs.append(obs.cov)
    check_consistent(np.vstack(errors), np.vstack(covs))


def test_stereo_sensor_model_is_z_squared_over_f_b():
    sigma = rf.uncertainty.stereo(focal_px=700.0, baseline=0.12, disparity_sigma=0.25)
    z = np.array([1.0, 5.0, 20.0])
    # a disparity d = f b / Z off by 0.25 px moves Z by about Z^2 * 0.25 / (f b)
    exact = np.abs(700 * 0.12 / (700 * 0.12 / z - 0.25) - z)
    np.testing.assert_allclose(sigma(z), z**2 * 0.25 / 84.0)
    np.testing.assert_allclose(sigma(z)[:2], exact[:2], rtol=0.07)
    with pytest.raises(ValueError, match="baseline"):
        rf.uncertainty.stereo(700.0, 0.0)


def test_laser_sector_covariance_is_consistent():
    rng = np.random.default_rng(3)
    n = 1500
    ranger = rf.LaserSector(range_sigma=0.03)
    errors, covs = [], []
    increment = math.radians(0.25)
    for _ in range(n):
        truth = people(rng, 1, near=3.0, far=12.0)
        r, a = math.hypot(*truth[0]), math.atan2(truth[0, 1], truth[0, 0])
        ranges = np.full(1081, 25.0)
        beam = int(round((a - math.radians(-135.0)) / increment))
        ranges[beam] = r + rng.normal(0, 0.03)  # a thin object: one beam, at its quantised angle
        scan = rf.LaserScan(ranges, math.radians(-135.0), increment, 0.1, 30.0)
        obs = rf.Pipeline(CAMERA, ranger).process(detections=noisy_boxes(rng, truth, np.array([1.7]), 0.0), scan=scan)
        errors.append(obs.xy - truth)
        covs.append(obs.cov)
    check_consistent(np.vstack(errors), np.vstack(covs))


INCREMENT = math.radians(0.25)


def plank_scan(rng, truth, width, increment=INCREMENT, noise=0.03):
    """A UTM-30LX-like scan of a flat object `width` wide facing the scanner, centred on truth (one beam at least)."""
    d, a0 = math.hypot(*truth), math.atan2(truth[1], truth[0])
    angles = math.radians(-135.0) + increment * np.arange(1081)
    ranges = np.full(1081, 25.0)
    hit = np.abs(angles - a0) <= math.atan2(width / 2, d)
    if not hit.any():
        hit[int(round((a0 - math.radians(-135.0)) / increment))] = True
    ranges[hit] = d / np.cos(angles[hit] - a0) + rng.normal(0, noise, hit.sum())
    return rf.LaserScan(ranges, math.radians(-135.0), increment, 0.1, 30.0), angles, ranges, hit


def test_laser_sector_covariance_is_consistent_on_objects_of_several_returns():
    """Legs at a 2D LIDAR's knee height, about 15 cm wide: about five returns each; the nearest may be any of them."""
    rng = np.random.default_rng(14)
    ranger = rf.LaserSector(range_sigma=0.03)
    errors, covs = [], []
    for _ in range(1500):
        truth = people(rng, 1, near=3.0, far=12.0)
        scan, *_ = plank_scan(rng, truth[0], 0.15)
        obs = rf.Pipeline(CAMERA, ranger).process(detections=noisy_boxes(rng, truth, np.array([1.7]), 0.0), scan=scan)
        errors.append(obs.xy - truth)
        covs.append(obs.cov)
    check_consistent(np.vstack(errors), np.vstack(covs))


def test_laser_sector_spread_follows_its_formula():
    """sigma_r = hypot(range_sigma / sqrt(k), mean - nearest), sigma_a = hypot(increment / sqrt(12), std of angles)."""
    rng = np.random.default_rng(15)
    truth = np.array([6.0, 0.8])
    scan, angles, ranges, hit = plank_scan(rng, truth, 0.5)
    ranges[np.flatnonzero(hit)[0] - 1] = 6.9  # a return 0.9 m behind: outside cluster_depth, not the object's
    scan = rf.LaserScan(ranges, math.radians(-135.0), math.radians(0.25), 0.1, 30.0)
    box = noisy_boxes(rng, truth[None], np.array([1.7]), 0.0)
    box[0, [0, 2]] += [-15, 15]  # the sector covers the object and the return behind it
    obs = rf.Pipeline(CAMERA, rf.LaserSector(range_sigma=0.03, cluster_depth=0.3)).process(detections=box, scan=scan)
    r, a = ranges[hit].min(), angles[hit][np.argmin(ranges[hit])]
    k = hit.sum()
    sigma_r = math.hypot(0.03 / math.sqrt(k), ranges[hit].mean() - r)
    sigma_a = math.hypot(math.radians(0.25) / math.sqrt(12), np.std(angles[hit]))
    jac = np.array([[math.cos(a), -r * math.sin(a)], [math.sin(a), r * math.cos(a)]])
    np.testing.assert_allclose(obs.cov[0], jac @ np.diag([sigma_r**2, sigma_a**2]) @ jac.T, rtol=1e-9)


def test_ground_plane_covariance_is_consistent():
    rng = np.random.default_rng(4)
    n = 2000
    nominal = rf.Mount(z=1.5, pitch=0.12)
    ranger = rf.GroundPlane(nominal, pitch_sigma=math.radians(0.5), height_sigma=0.02, pixel_sigma=1.0, box_sigma=0.0)
    truth = people(rng, n, near=4.0, far=14.0)
    boxes = np.empty((n, 4))
    for i in range(n):
        # each frame's real mount differs from the nominal one by the model's sigmas
        real = CAMERA.with_mount(rf.Mount(z=1.5 + rng.normal(0, 0.02), pitch=0.12 + rng.normal(0, math.radians(0.5))))
        foot = real.mount.from_base(np.array([[truth[i, 0], truth[i, 1], 0.0]]))  # body frame
        optical = np.column_stack([-foot[:, 1], -foot[:, 2], foot[:, 0]])
        u, v = real.project(optical)[0]
        w = 0.5 * CAMERA.fx / optical[0, 2]
        boxes[i] = [u - w / 2, v - 100, u + w / 2, v]
    boxes[:, 3] += rng.normal(0, 1.0, n)
    boxes[:, [0, 2]] += rng.normal(0, 1.0, (n, 2))
    obs = rf.Pipeline(CAMERA, ranger).process(detections=boxes)
    check_consistent(obs.xy - truth, obs.cov)


# A fixed camera calibrated by rf.fit_camera: its calibration error is one bias
# shared by every box (issue 17: "a mount's pitch/roll error is a bias shared by
# every box in a frame, not independent noise").
CALIBRATED_TRUTH = rf.PinholeCamera(
    1000.0, 1000.0, 640.0, 360.0, 1280.0, 720.0,
    mount=rf.Mount(0.0, 0.0, 6.0, math.radians(0.3), math.radians(10), math.radians(2)),
)  # fmt: skip
# The same 3 m up and level: an upright person's box is upright too, so its
# centre column is its foot's, as both a GroundPlane and a SizePrior assume.
LEVEL_TRUTH = rf.PinholeCamera(
    1000.0, 1000.0, 640.0, 360.0, 1280.0, 720.0, mount=rf.Mount(0.0, 0.0, 3.0, 0.0, 0.0, math.radians(2))
)


def people_boxes(rng, xy, truth=CALIBRATED_TRUTH, heights=1.7):
    """Boxes of people `heights` m tall (1.7, or one per point) standing at ground points xy, each edge
    off by hypot(1, 0.02 h) px.

    The foot and the head are projected; the box is h = their rows' difference tall and 0.4 h wide,
    centred on the foot's column.
    """

    def pixels(z):
        body = truth.mount.from_base(np.column_stack([xy, np.broadcast_to(z, len(xy))]))
        return truth.project(np.column_stack([-body[:, 1], -body[:, 2], body[:, 0]])).T

    u, v = pixels(0.0)
    h = v - pixels(heights)[1]
    edges = rng.normal(0.0, 1.0, (len(xy), 4)) * np.hypot(1.0, 0.02 * h)[:, None]
    return np.column_stack([u - 0.2 * h, v - h, u + 0.2 * h, v]) + edges


def in_view(boxes, xy, truth=CALIBRATED_TRUTH):
    """Which of the people at xy the camera sees whole (in front of it, the box inside its 1280 x 720 image)."""
    ahead = truth.mount.from_base(np.column_stack([xy, np.zeros(len(xy))]))[:, 0] > 1.0
    inside = (boxes[:, 0] >= 0) & (boxes[:, 1] >= 0) & (boxes[:, 2] <= 1280) & (boxes[:, 3] <= 720)
    return ahead & inside


def ground_spots(rng, n):
    d, a = rng.uniform(10, 40, n), rng.uniform(-0.3, 0.3, n)
    return np.column_stack([d * np.cos(a), d * np.sin(a)])


def calibrated(rng, truth=CALIBRATED_TRUTH):
    """rf.fit_camera's calibration of the truth camera from 10 survey points seen through people_boxes."""
    survey = ground_spots(rng, 10)
    return rf.fit_camera(people_boxes(rng, survey, truth), survey, 1280, 720)


def per_axis_nees(errors, cov, xy):
    """(NEES, its share inside the 95 % ellipse, along-sight and across-sight NEES of 1 dof) of rows."""
    d2 = np.einsum("ni,nij,nj->n", errors, np.linalg.inv(cov), errors)
    along = xy / np.linalg.norm(xy, axis=1)[:, None]
    across = np.column_stack([-along[:, 1], along[:, 0]])
    axis = [np.mean((errors * a).sum(1) ** 2 / np.einsum("ni,nij,nj->n", a, cov, a)) for a in (along, across)]
    return float(d2.mean()), float(np.mean(d2 < 5.991)), *axis


def test_calibration_covariance_matches_cameras_drawn_from_it():
    """J C J^T of a foot pixel against the ground points of 8000 cameras drawn from N(calibration, C)."""
    rng = np.random.default_rng(11)
    fit = calibrated(rng)
    camera = fit.camera
    q = np.array([camera.fx, *(getattr(camera.mount, k) for k in ("x", "y", "z", "roll", "pitch", "yaw"))])
    u, v = np.array([200.0, 640.0, 1100.0]), np.array([420.0, 500.0, 650.0])
    cov = rf._core._calibration_cov(camera, fit.cov, u, v, 1e-3)
    drawn = rng.multivariate_normal(q, fit.cov, size=8000)
    points = np.array([
        rf.PinholeCamera(f, f, camera.cx, camera.cy, 1280.0, 720.0, mount=rf.Mount(*p)).ground_points(u, v)[:, :2]
        for f, *p in drawn
    ])  # fmt: skip
    for i in range(3):
        sample = np.cov(points[:, i].T)
        scale = np.sqrt(np.outer(np.diag(sample), np.diag(sample)))
        np.testing.assert_allclose(cov[i] / scale, sample / scale, atol=0.06)  # 8000 draws: about 2 % each


def test_ground_plane_with_its_calibration_is_honest_where_the_defaults_are_not():
    """40 cameras calibrated from 10 noisy survey points each, then 100 people per camera.

    On the fitted camera as a plain PinholeCamera, the defaults assume a mount
    set by hand (0.5 deg of pitch, no yaw or focal error): the along-sight
    sigma is about 4 times the real error and the across-sight one too small;
    without any mount error the calibration's own error is missed. With
    calibration=, or at the defaults on fit_camera's own CalibratedCamera, both
    axes are honest. Seeds 0-39 give NEES 2.04, 94.5 % inside, along 1.11 and
    across 0.94; seeds 100-139 2.08, 94.4 %.
    """
    rows = {"hand-set": [], "none": [], "calibrated": [], "camera's own": []}
    rangers = {  # (ranger, camera) of a fit
        "hand-set": lambda fit: (rf.GroundPlane(), fit.camera.uncalibrated()),
        "none": lambda fit: (rf.GroundPlane(pitch_sigma=0, height_sigma=0), fit.camera.uncalibrated()),
        "calibrated": lambda fit: (rf.GroundPlane(calibration=fit), fit.camera.uncalibrated()),
        "camera's own": lambda fit: (rf.GroundPlane(), fit.camera),
    }
    for seed in range(40):
        rng = np.random.default_rng(seed)
        fit = calibrated(rng)
        xy = ground_spots(rng, 100)
        boxes = people_boxes(rng, xy)
        for name, make in rangers.items():
            ranger, camera = make(fit)
            m = ranger.measure(camera, rf.Detections(boxes))
            rows[name].append((m.ground - xy, m.ground_cov, xy))
    stats = {k: per_axis_nees(*(np.concatenate(c) for c in zip(*v))) for k, v in rows.items()}
    assert stats["camera's own"] == stats["calibrated"]
    nees, inside, along, across = stats["calibrated"]
    assert 1.7 < nees < 2.4 and 0.93 < inside < 0.97, stats
    assert 0.8 < along < 1.3 and 0.8 < across < 1.2, stats
    assert stats["hand-set"][2] < 0.15 and stats["hand-set"][3] > 1.5, stats  # the 50x-pessimistic along-sight
    assert stats["none"][0] > 3.0, stats


@pytest.mark.parametrize("fused", [False, True], ids=["ground plane", "fused with a size prior"])
def test_a_tracker_keeps_a_calibration_error_it_cannot_average_out(fused):
    """10 calibrated cameras, 8 people walking 20 s at 10 Hz each; confirmed tracks against the truth.

    Only the people in view are detected. A track averages its rows'
    independent noise but not the calibration's error, which every row
    shares: filtering on the whole covariance makes tracks too confident (mean
    NEES 4.1, 77 % inside the 95 % ellipse when written); filtering on cov -
    bias_cov and adding bias_cov back gives 2.4 and 91 %. Fused with a size
    prior (Fusion([GroundPlane(), SizePrior()]) on fit_camera's camera, here
    a level one: the size prior's ray is the box centre's), the fusion carries
    the calibration's share through its gains: 91 % inside (mean 4.2, from a
    few tracks that swap people) against 76 % (7.7). A pickled tracker keeps
    what it holds.
    """
    import copy
    import pickle

    d2 = {"shared": [], "as independent": []}
    truth = LEVEL_TRUTH if fused else CALIBRATED_TRUTH
    for seed in range(10):
        rng = np.random.default_rng(seed)
        fit = calibrated(rng, truth)
        start = np.column_stack([rng.uniform(12, 35, 8), rng.uniform(-8, 8, 8)])
        heading = rng.uniform(0, 2 * math.pi, 8)
        velocity = 1.4 * np.column_stack([np.cos(heading), np.sin(heading)])
        ranger = rf.Fusion([rf.GroundPlane(), rf.SizePrior()]) if fused else rf.GroundPlane(calibration=fit)
        pipeline = rf.Pipeline(fit.camera, ranger)
        trackers = {"shared": rf.Tracker(), "as independent": rf.Tracker()}
        for k in range(200):
            xy = start + velocity * 0.1 * k
            boxes = people_boxes(rng, xy, truth)
            obs = pipeline.process(detections=boxes[in_view(boxes, xy, truth)], t=0.1 * k)
            with_ground = obs.valid & (obs.sources % 2 == 1) if fused else obs.valid  # a size prior alone has none
            assert obs.bias_cov is not None and np.all(obs.bias_cov[with_ground, 0, 0] > 0)
            trackers["shared"].update(obs)
            independent = copy.copy(obs)
            independent.bias_cov = None
            trackers["as independent"].update(independent)
            if k == 100:
                trackers["shared"] = pickle.loads(pickle.dumps(trackers["shared"]))
            for name, tracker in trackers.items():
                for track in tracker.active():
                    if k >= 20 and track.state == "confirmed":
                        e = track.position - xy[np.argmin(np.linalg.norm(xy - track.position, axis=1))]
                        d2[name].append(e @ np.linalg.solve(track.position_cov, e))
    shared, independent = np.array(d2["shared"]), np.array(d2["as independent"])
    assert 0.88 < np.mean(shared < 5.991) < 0.97 and np.median(shared) < 2.0, (shared.mean(), np.median(shared))
    inside_as_independent = np.mean(independent < 5.991)
    assert inside_as_independent < 0.85 and np.mean(independent) > 3.5, (independent.mean(), inside_as_independent)


@pytest.mark.parametrize("ranger", ["size prior", "inverse pixel projection"])
def test_a_size_priors_bias_is_the_spread_of_its_points_over_the_class_heights(ranger):
    """Brute force: the ground points of SizePrior(H) for 4000 heights H ~ N(1.7, 0.07 x 1.7) (of
    InversePixelProjection(k2=K) for K ~ N(7500, 0.07 x 7500)) have the covariance bias_cov (exactly:
    the point is linear in Z = fy H / h, in K2 / h), through a mounted camera."""
    rng = np.random.default_rng(3)
    xy = ground_spots(rng, 4)
    boxes = people_boxes(rng, xy)
    make = rf.SizePrior if ranger == "size prior" else lambda k: rf.InversePixelProjection(k2=k)
    nominal = 1.7 if ranger == "size prior" else 7500.0
    m = make(nominal).measure(CALIBRATED_TRUTH, rf.Detections(boxes))
    drawn = rng.normal(nominal, 0.07 * nominal, 4000)
    points = np.array([rf.Pipeline(CALIBRATED_TRUTH, make(k)).process(detections=boxes).xy for k in drawn])
    for i in range(len(boxes)):
        sample = np.cov(points[:, i].T)
        np.testing.assert_allclose(m.ground_bias_cov[i], sample, rtol=0.06, atol=0.06 * sample[0, 0])
    assert np.all(np.linalg.eigvalsh(m.cov(CALIBRATED_TRUTH, boxes) - m.ground_bias_cov) > 0)  # the edges' rest


def test_a_size_prior_track_keeps_each_persons_height_error():
    """10 scenes of 8 people walking 20 s at 10 Hz on the level camera, each person of a height of their
    own (N(1.7, 0.07 x 1.7), as SizePrior's height_sigma says), drawn once; confirmed tracks against
    the truth.

    A person's height is off by the same share in every frame, so a track cannot average it out.
    Filtered as frame noise it makes tracks too confident along the line of sight (mean NEES 8.0,
    59 % inside the 95 % ellipse when written); kept as each track's own bias (the size prior's
    bias_cov) it gives 2.0 and 95 %. Each track is scored against the person of its row. The one-call
    Pipeline (compiled frame and update) and a Tracker updated with a Pipeline's observations agree
    to the last digit.
    """
    import copy

    d2 = {"shared": [], "as independent": []}
    for seed in range(10):
        rng = np.random.default_rng(seed)
        start = np.column_stack([rng.uniform(12, 35, 8), rng.uniform(-8, 8, 8)])
        heading = rng.uniform(0, 2 * math.pi, 8)
        velocity = 1.4 * np.column_stack([np.cos(heading), np.sin(heading)])
        heights = rng.normal(1.7, 0.07 * 1.7, 8)
        one_call = rf.Pipeline(LEVEL_TRUTH, rf.SizePrior(), tracker=rf.Tracker())
        pipeline = rf.Pipeline(LEVEL_TRUTH, rf.SizePrior())
        trackers = {"shared": rf.Tracker(), "as independent": rf.Tracker()}
        for k in range(200):
            xy = start + velocity * 0.1 * k
            boxes = people_boxes(rng, xy, LEVEL_TRUTH, heights)
            who = np.flatnonzero(in_view(boxes, xy, LEVEL_TRUTH))
            obs = pipeline.process(detections=boxes[who], t=0.1 * k)
            assert obs.bias_cov is not None
            independent = copy.copy(obs)
            independent.bias_cov = None
            ids = {"shared": trackers["shared"].update(obs)}
            ids["as independent"] = trackers["as independent"].update(independent)
            np.testing.assert_array_equal(one_call.process(detections=boxes[who], t=0.1 * k).track_id, ids["shared"])
            compiled = {t.id: t.position_cov for t in one_call.tracker.active()}
            for name, tracker in trackers.items():
                person = dict(zip(ids[name].tolist(), who.tolist()))  # each track's person: its row's
                for track in tracker.active():
                    if name == "shared":
                        np.testing.assert_allclose(compiled[track.id], track.position_cov, rtol=1e-12, atol=0)
                    if k >= 20 and track.state == "confirmed" and track.id in person:
                        e = track.position - xy[person[track.id]]
                        d2[name].append(e @ np.linalg.solve(track.position_cov, e))
    shared, independent = np.array(d2["shared"]), np.array(d2["as independent"])
    assert 0.9 < np.mean(shared < 5.991) < 0.98 and 1.5 < shared.mean() < 2.6, (shared.mean(), np.mean(shared < 5.991))
    assert np.mean(independent < 5.991) < 0.7 and independent.mean() > 5, (independent.mean(),)


@pytest.mark.parametrize("ranger", ["ground plane", "size prior"])
@pytest.mark.parametrize("planar", [True, False], ids=["Pose2D", "Pose3D"])
def test_the_shared_error_turns_with_the_base_frame_into_the_world(ranger, planar):
    """In the world frame bias_cov is A B A^T, A the top-left 2x2 of the pose's rotation (scipy's, from
    its roll, pitch and yaw): the pose's own covariance goes to cov, not to the shared part. The ground
    plane runs in Python, the size prior compiled."""
    rotation = require_module("scipy.spatial.transform").Rotation
    rng = np.random.default_rng(5)
    fit = calibrated(rng)
    boxes = people_boxes(rng, ground_spots(rng, 5))
    pipeline = rf.Pipeline(fit.camera, rf.GroundPlane(calibration=fit) if ranger == "ground plane" else rf.SizePrior())
    base = pipeline.process(detections=boxes)
    angles = (0.0, 0.0, 0.6) if planar else (0.05, -0.08, 0.6)
    if planar:
        pose = rf.Pose2D(3.0, -1.0, 0.6, cov=np.diag([0.01, 0.02, 0.003]))
    else:
        pose = rf.Pose3D(3.0, -1.0, 0.2, *angles, cov=np.diag([0.01, 0.02, 0.01, 0.001, 0.002, 0.003]))
    world = pipeline.process(detections=boxes, pose=pose)
    turn = rotation.from_euler("xyz", angles).as_matrix()[:2, :2]
    np.testing.assert_allclose(world.bias_cov, turn @ base.bias_cov @ turn.T, rtol=1e-12, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(world.cov - world.bias_cov) > 0)  # the rest stays a covariance


def test_ground_plane_calibration_argument_is_checked():
    with pytest.raises(ValueError, match="7, 7"):
        rf.GroundPlane(calibration=np.eye(6))
    with pytest.raises(ValueError, match="finite"):
        rf.GroundPlane(calibration=np.full((7, 7), np.nan))
    calibrated = rf.GroundPlane(calibration=np.eye(7) * 1e-6)
    assert calibrated.pitch_sigma == 0 and calibrated.height_sigma == 0
    assert rf.GroundPlane(calibration=np.eye(7), pitch_sigma=0.01).pitch_sigma == 0.01
    assert rf.GroundPlane().pitch_sigma == pytest.approx(math.radians(0.5))
    fov = rf.FovCamera(640, 480, 60, mount=rf.Mount(z=1.5, pitch=0.1))
    with pytest.raises(TypeError, match="PinholeCamera"):
        calibrated.measure(fov, rf.Detections(np.array([[300.0, 200.0, 340.0, 400.0]])))


def test_fit_camera_s_camera_keeps_its_calibration_through_pickles_copies_and_processes():
    """rf.fit_camera's camera is a CalibratedCamera; a GroundPlane at its defaults uses the calibration.

    Explicit sigmas, set at construction or later (as rf.fit_noise sets them),
    add to it; a GroundPlane(mount=) or a camera with another mount has none.
    """
    import copy
    import multiprocessing
    import pickle

    fit = calibrated(np.random.default_rng(3))
    camera = fit.camera
    assert isinstance(camera, rf.CalibratedCamera) and isinstance(camera, rf.PinholeCamera)
    np.testing.assert_array_equal(camera.calibration, fit.cov)
    assert "pitch sigma" in repr(camera) and "CalibratedCamera" in rf.fit_camera.__doc__
    with pytest.raises(AttributeError):
        camera.calibrtion = fit.cov  # a typo is an error, not a new attribute
    with pytest.raises(ValueError, match="read-only"):
        camera.calibration[0, 0] = 1.0
    boxes = rf.Detections(people_boxes(np.random.default_rng(4), ground_spots(np.random.default_rng(5), 6)))
    expected = rf.GroundPlane(calibration=fit).measure(camera.uncalibrated(), boxes)
    for other in (pickle.loads(pickle.dumps(camera)), copy.deepcopy(camera), copy.copy(camera)):
        assert type(other) is rf.CalibratedCamera and other.fx == camera.fx
        got = rf.GroundPlane().measure(other, boxes)
        np.testing.assert_array_equal(got.ground_cov, expected.ground_cov)
        np.testing.assert_array_equal(got.ground_bias_cov, expected.ground_bias_cov)
    with multiprocessing.get_context("fork").Pool(1) as pool:  # a process pool pickles the camera both ways
        sent = pool.apply(pickle.loads, (pickle.dumps(camera),))
    np.testing.assert_array_equal(sent.calibration, fit.cov)
    # explicit sigmas add to the calibration, including ones set after construction
    later = rf.GroundPlane()
    later.pitch_sigma = 0.01
    for ranger in (rf.GroundPlane(pitch_sigma=0.01), later):
        wider = ranger.measure(camera, boxes)
        assert np.all(wider.ground_cov[:, 0, 0] + wider.ground_cov[:, 1, 1] >
                      expected.ground_cov[:, 0, 0] + expected.ground_cov[:, 1, 1])  # fmt: skip
        np.testing.assert_array_equal(wider.ground_bias_cov, expected.ground_bias_cov)
    # another mount is another camera: no calibration
    moved = camera.with_mount(camera.mount)
    assert type(moved) is rf.PinholeCamera
    for ranger, cam in ((rf.GroundPlane(mount=camera.mount), camera), (rf.GroundPlane(), moved)):
        assert ranger.measure(cam, boxes).ground_bias_cov is None
    with pytest.raises(TypeError, match="PinholeCamera"):
        rf.CalibratedCamera(rf.FovCamera(640, 480, 60), fit.cov)
    with pytest.raises(ValueError, match="7, 7"):
        rf.CalibratedCamera(camera.uncalibrated(), np.eye(3))


def test_pixel_projection_noise_is_a_size_prior_set_per_instance():
    """sigma_Z = forward * hypot(height_sigma, sqrt(2) sigma_e / h), like SizePrior's; the settings survive pickle."""
    import pickle

    ipp = rf.InversePixelProjection(800.0, 7500.0, 1300.0)
    ipp.height_sigma, ipp.pixel_sigma = 0.05, 2.0
    boxes = np.array([[300.0, 100.0, 340.0, 300.0], [500.0, 200.0, 520.0, 260.0]])
    for ranger in (ipp, pickle.loads(pickle.dumps(ipp))):
        m = ranger.measure(CAMERA, rf.Detections(boxes))
        h = boxes[:, 3] - boxes[:, 1]
        edge = np.hypot(2.0, 0.02 * h)  # pixel_sigma 2 and the default box_sigma 0.02 on each edge
        np.testing.assert_allclose(m.depth_sigma, m.depth * np.hypot(0.05, math.sqrt(2) * edge / h), rtol=1e-12)
    assert rf.InversePixelProjection(800.0, 7500.0, 1300.0).height_sigma == 0.07
    by_keyword = rf.InversePixelProjection(height_sigma=0.05, pixel_sigma=2.0)
    np.testing.assert_allclose(by_keyword.measure(CAMERA, rf.Detections(boxes)).depth_sigma, m.depth_sigma, rtol=1e-12)
    # A ranger in Python over the compiled formulas; the compiled class itself is left as it was bound.
    assert "measure" not in vars(rf._core.InversePixelProjection)
    fitted = rf.InversePixelProjection.fit(boxes, ipp.diagonal(boxes))
    assert isinstance(fitted, rf.InversePixelProjection) and fitted.k2 == pytest.approx(7500.0, rel=1e-12)
    # Its K2 / h is a size prior: the rows' range comes from the box height, so they carry no measured height.
    obs = rf.Pipeline(CAMERA, ipp).process(detections=boxes)
    assert obs.valid.all() and np.isnan(obs.height).all()


# --- box noise that grows with the box, on data that does not follow the model --------


def heavy_tailed_boxes(rng, truth, n, edge_sd_fraction):
    """People of a two-sex height mixture, each box edge off by Student-t(4) noise of SD hypot(1 px, fraction * h)."""
    tall = rng.random(n) < 0.5
    heights = np.where(tall, rng.normal(1.76, 0.07, n), rng.normal(1.63, 0.065, n))
    boxes = noisy_boxes(rng, truth, heights, 0.0)
    h = boxes[:, 3] - boxes[:, 1]
    sd = np.hypot(1.0, edge_sd_fraction * h)
    t = rng.standard_t(4, (n, 4)) / math.sqrt(2)  # Student-t(4) has variance 2
    return boxes + sd[:, None] * t


@pytest.mark.parametrize("fraction", [0.01, 0.02, 0.03])
def test_size_prior_is_honest_at_the_defaults_on_box_noise_that_grows_with_the_box(fraction):
    """Per-object height bias (a mixture, not the model's normal), heavy-tailed edge noise proportional to the box
    (1-3 % of the height: HOG on vtest.avi measures about 2 %): mean NEES <= 4 and >= 80 % inside the 95 % ellipse
    at the defaults, where the model without box_sigma (pixel noise alone) is over-confident."""
    rng = np.random.default_rng(11)
    n = 3000
    truth = people(rng, n, near=3.0, far=12.0)
    boxes = heavy_tailed_boxes(rng, truth, n, fraction)
    obs = rf.Pipeline(CAMERA, rf.SizePrior(1.685)).process(detections=boxes)
    ok = obs.valid  # a heavy tail can flip a box: that row is invalid, never a wrong answer
    assert ok.mean() > 0.99
    e = obs.xy[ok] - truth[ok]
    nees = np.einsum("ni,nij,nj->n", e, np.linalg.inv(obs.cov[ok]), e)
    inside = np.mean(nees <= 5.991)
    assert nees.mean() <= 4 and inside >= 0.8, (nees.mean(), inside)
    old = rf.Pipeline(CAMERA, rf.SizePrior(1.685, box_sigma=0.0)).process(detections=boxes)
    old_nees = np.einsum("ni,nij,nj->n", e, np.linalg.inv(old.cov[ok]), e)
    assert old_nees.mean() > nees.mean()


def test_the_box_noise_measurement_recovers_a_known_jitter():
    """examples/box_noise.py's method (tracklets by IoU, residuals about a 5-frame line) on walkers whose boxes
    jitter by a known 2 % of their height per edge: it measures that, to 10 %."""
    import pathlib
    import runpy

    example = runpy.run_path(str(pathlib.Path(__file__).resolve().parents[2] / "examples" / "box_noise.py"))
    rng = np.random.default_rng(12)
    frames = []
    for k in range(200):
        x = 50.0 + np.array([0, 250, 500]) + 1.5 * k
        h = np.array([120.0, 180.0, 260.0]) + 0.2 * k
        boxes = np.column_stack([x, 300 - h, x + 0.4 * h, np.full(3, 300.0)])
        frames.append(boxes + rng.normal(0, 1, (3, 4)) * (0.02 * h)[:, None])
    residuals, heights = example["edge_residuals"](example["tracklets"](frames))
    assert len(residuals) > 2000
    assert np.std(residuals / heights) == pytest.approx(0.02, rel=0.1)


# Bad input: a ValueError or TypeError naming the argument, or NaN (formerly test_bad_input.py)


@pytest.mark.parametrize("args", [(5e-324, 0.1), (500.0, 5e-324), (1e300, 1e300, 1e-300)])
def test_sensor_models_refuse_parameters_that_underflow_or_overflow(args):
    with pytest.raises(ValueError, match="stereo"):
        rf.uncertainty.stereo(*args)


# A ranger's (depth, bearing, sigmas) through the compiled propagation ------------------------


def numpy_ray_cov(z, b, sz, sb, camera=None, boxes=None):
    """J diag(sz^2, sb^2) J^T for the ground point on the ray, written out in numpy: in the level frame
    x = Z, y = -Z tan b; through a mount the box centre's ray at unit depth and the rotated d/db."""
    n = len(z)
    d_depth = np.column_stack([np.ones(n), -np.tan(b), np.zeros(n)])
    d_bearing = np.column_stack([np.zeros(n), -z / np.cos(b) ** 2, np.zeros(n)])
    if camera is not None and not camera.mount.is_identity:
        m = camera.mount
        d_depth = np.asarray(camera.box_to_base(boxes, np.ones(n))).reshape(n, 3) - [m.x, m.y, m.z]
        d_bearing = d_bearing @ m.rotation.T
    jac = np.stack([d_depth[:, :2], d_bearing[:, :2]], axis=2)
    return jac @ (np.eye(2) * np.stack([sz**2, sb**2], axis=1)[:, None, :]) @ jac.transpose(0, 2, 1)


@pytest.mark.parametrize("mounted", [False, True])
def test_depth_bearing_cov_is_the_jacobian_propagation(mounted):
    rng = np.random.default_rng(5)
    n = 50
    z, b = rng.uniform(2, 30, n), rng.uniform(-0.5, 0.5, n)
    sz, sb = rng.uniform(0.01, 1, n), rng.uniform(1e-4, 1e-2, n)
    camera = rf.PinholeCamera.from_fov(1280, 720, 70)
    if mounted:
        camera = camera.with_mount(rf.Mount(x=0.3, y=-0.1, z=1.4, pitch=0.1, yaw=0.05))
    u = camera.cx + camera.fx * np.tan(b)
    boxes = np.column_stack([u - 20, np.full(n, 200.0), u + 20, np.full(n, 500.0)])
    b = camera.box_bearing(boxes)
    ours = rf.uncertainty.depth_bearing_cov(z, b, sz, sb, camera, boxes)
    np.testing.assert_allclose(ours, numpy_ray_cov(z, b, sz, sb, camera, boxes), rtol=1e-12, atol=1e-18)
    with pytest.raises(ValueError, match="one value per row"):
        rf.uncertainty.depth_bearing_cov(z, b[:3], sz, sb)


class PluginSizePrior:
    """A user's ranger: the size prior's depth, bearing and sigmas, with no covariance of its own."""

    needs = ()

    def measure(self, camera, detections, depth=None, scan=None):
        m = rf.SizePrior(1.7).measure(camera, detections)
        return rf.rangers.Measurement(m.depth, m.bearing, depth_sigma=m.depth_sigma, bearing_sigma=m.bearing_sigma)


def test_a_plug_in_rangers_sigmas_go_through_the_built_in_propagation_and_fusion():
    """Issue 20: a plug-in ranger's (depth, bearing, sigmas) take the compiled ray covariance, alone and fused with
    a built-in ranger, so its rows equal the built-in SizePrior's."""
    camera = rf.PinholeCamera.from_fov(1280, 720, 70).with_mount(rf.Mount(z=1.4, pitch=0.12))
    rng = np.random.default_rng(8)
    x1, y1 = rng.uniform(0, 1100, 20), rng.uniform(100, 300, 20)
    boxes = np.column_stack([x1, y1, x1 + rng.uniform(30, 80, 20), y1 + rng.uniform(120, 300, 20)])
    depth = np.full((720, 1280), 6.0, np.float32) * rng.uniform(0.9, 1.1, (720, 1280)).astype(np.float32)
    for ours, builtin in (
        (PluginSizePrior(), rf.SizePrior(1.7)),
        (rf.Fusion([PluginSizePrior(), rf.DepthMap()]), rf.Fusion([rf.SizePrior(1.7), rf.DepthMap()])),
    ):
        a = rf.Pipeline(camera, ours).process(detections=boxes, depth=depth)
        b = rf.Pipeline(camera, builtin).process(detections=boxes, depth=depth)
        np.testing.assert_array_equal(a.valid, b.valid)
        np.testing.assert_allclose(a.xy, b.xy, rtol=1e-12)
        np.testing.assert_allclose(a.cov, b.cov, rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("dist", [None, [-0.28, 0.07, 1e-4, -2e-4, 0.0]])
def test_bearing_sigma_is_the_central_difference_of_the_box_bearing(dist):
    """The default bearing sigma is the compiled rangers' (ray_bearing_sigma); here the central difference of
    camera.box_bearing over a 1 px shift, times the edge sigma hypot(pixel_sigma, box_sigma h) over sqrt(2)."""
    camera = rf.PinholeCamera(900.0, 900.0, 640.0, 360.0, 1280, 720, dist=dist)
    rng = np.random.default_rng(13)
    x1, y1 = rng.uniform(0, 1100, 40), rng.uniform(0, 400, 40)
    boxes = np.column_stack([x1, y1, x1 + rng.uniform(10, 150, 40), y1 + rng.uniform(30, 300, 40)])
    shift = np.array([0.5, 0.0, 0.5, 0.0])
    step = np.abs(camera.box_bearing(boxes + shift) - camera.box_bearing(boxes - shift))
    edge = np.hypot(2.0, 0.01 * (boxes[:, 3] - boxes[:, 1]))
    ours = rf.uncertainty.bearing_sigma(camera, boxes, 2.0, box_sigma=0.01)
    np.testing.assert_allclose(ours, step * edge / math.sqrt(2), rtol=1e-9)
    custom = rf.uncertainty.bearing_sigma(camera, boxes, 2.0, bearing_of=lambda b: 2 * camera.box_bearing(b))
    np.testing.assert_allclose(custom, 2 * step * 2.0 / math.sqrt(2), rtol=1e-12)


def test_the_stereo_model_refuses_a_string_focal_length():
    with pytest.raises(TypeError, match="focal_px"):
        rf.uncertainty.stereo("500", 0.1)
