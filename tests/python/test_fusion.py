"""rf.Fusion: inverse-covariance weighting behind a chi-square gate, on scenes with known truth."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import require_module
from test_uncertainty import CAMERA, nees_bounds, noisy_boxes, per_axis_nees

import rangefuse as rf


def frame_of(rng, per_frame, occluded):
    """One frame: people across the view (never overlapping), boxes, a depth map and who is occluded.

    The size prior sees the class's height spread and box-edge noise; the depth
    map has a proportional sensor (0.004 Z^2) and pixel noise. An occluded
    person has someone nearer (at 0.6 of the depth) over 80 % of the box: the
    median reads the occluder.
    """
    truth = np.column_stack([rng.uniform(4, 12, per_frame), np.linspace(-3, 3, per_frame)])
    truth[:, 1] *= truth[:, 0] / 12
    heights = 1.7 * (1 + rng.normal(0, 0.07, per_frame))
    boxes = noisy_boxes(rng, truth, heights, 1.0)  # 1 px on each edge, as the rangers below assume
    depth = np.full((480, 640), 40.0)
    hidden = rng.random(per_frame) < occluded
    for i in range(per_frame):
        x1, y1, x2, y2 = np.round(boxes[i]).astype(int)
        rows, cols = slice(max(0, y1 - 3), max(0, y2 + 4)), slice(max(0, x1 - 3), max(0, x2 + 4))
        z = truth[i, 0] + rng.normal(0, 0.004 * truth[i, 0] ** 2)
        depth[rows, cols] = z + rng.normal(0, 0.05, depth[rows, cols].shape)
        if hidden[i]:
            cover = slice(max(0, x1 - 3), max(0, int(x1 + 0.8 * (x2 - x1))))
            depth[rows, cover] = 0.6 * truth[i, 0]
    return truth, boxes, depth, hidden


def scene(rng, frames, occluded=0.0, per_frame=4):
    return [frame_of(rng, per_frame, occluded) for _ in range(frames)]


# The scenes' own noise: 1 px per edge, nothing proportional to the box.
SIZE = rf.SizePrior(1.7, box_sigma=0.0)
DEPTH = rf.DepthMap("median", sensor=rf.uncertainty.proportional(0.004), box_sigma=0.0)


def observe(ranger, frames, scan_of=None):
    out = []
    for truth, boxes, depth, _ in frames:
        scan = scan_of(truth) if scan_of else None
        out.append(rf.Pipeline(CAMERA, ranger).process(detections=boxes, depth=depth, scan=scan))
    cols = {name: np.concatenate([getattr(o, name) for o in out]) for name in ("x", "y", "cov", "depth", "valid")}
    sources = [o.sources for o in out]
    cols["sources"] = None if sources[0] is None else np.concatenate(sources)
    cols["xy"] = np.column_stack([cols["x"], cols["y"]])
    return cols, out


def truth_of(frames):
    return np.vstack([f[0] for f in frames]), np.concatenate([f[3] for f in frames])


def test_one_ranger_alone_gives_exactly_that_ranger():
    frames = scene(np.random.default_rng(7), 20)
    for ranger in (SIZE, DEPTH):
        (alone, _), (fused, raw) = observe(ranger, frames), observe(rf.Fusion([ranger]), frames)
        for name in ("depth", "x", "y", "cov", "valid"):
            np.testing.assert_array_equal(fused[name], alone[name], err_msg=name)
        assert (fused["sources"] == 1).all() and raw[0].source_names == [type(ranger).__name__]


def test_fusion_beats_the_better_ranger_and_shrinks_the_covariance():
    frames = scene(np.random.default_rng(8), 400)
    truth, _ = truth_of(frames)
    (size, _), (dmap, _) = observe(SIZE, frames), observe(DEPTH, frames)
    fused, _ = observe(rf.Fusion([SIZE, DEPTH]), frames)

    def rms(obs):
        return float(np.sqrt(np.mean(np.sum((obs["xy"] - truth) ** 2, axis=1))))

    assert rms(fused) <= min(rms(size), rms(dmap)), (rms(fused), rms(size), rms(dmap))
    both = fused["sources"] == 3
    assert both.mean() > 0.95  # consistent estimates pass the gate
    for single in (size, dmap):  # a smaller covariance (its lateral part grows with the fused depth)
        assert (np.linalg.det(fused["cov"][both]) < np.linalg.det(single["cov"][both])).mean() > 0.99
    stats = require_module("scipy.stats")
    m = int(both.sum())
    e = fused["xy"][both] - truth[both]
    nees = np.mean(np.einsum("ni,nij,nj->n", e, np.linalg.inv(fused["cov"][both]), e))
    lo, hi = stats.chi2.ppf([0.025, 0.975], 2 * m) / m
    # First-order models: Z = fy H / h is skewed (a bias near sigma^2 Z), which the
    # tighter fused covariance shows as a few per cent of excess NEES (2.11 here).
    assert lo <= nees <= 1.1 * hi, (nees, lo, hi)


def test_an_occluded_depth_map_box_follows_the_size_prior():
    frames = scene(np.random.default_rng(9), 100, occluded=0.3)
    truth, hidden = truth_of(frames)
    (size, _), (fused, _) = observe(SIZE, frames), observe(rf.Fusion([SIZE, DEPTH]), frames)
    # the median reads the nearer occluder: the gate drops the depth map, the size prior stays
    alone = fused["sources"] == 1
    assert alone[hidden].mean() > 0.95
    np.testing.assert_array_equal(fused["x"][hidden & alone], size["x"][hidden & alone])
    assert np.median(np.hypot(*(fused["xy"][hidden] - truth[hidden]).T)) < 1.0


def laser_scan(rng):
    def scan_of(truth):
        ranges = np.full(1081, 25.0)
        inc = math.radians(0.25)
        for x, y in truth:
            beam = int(round((math.atan2(y, x) - math.radians(-135)) / inc))
            ranges[beam] = min(ranges[beam], math.hypot(x, y) + rng.normal(0, 0.03))
        return rf.LaserScan(ranges, math.radians(-135), inc, 0.1, 30.0)

    return scan_of


def test_three_rangers_drop_the_inconsistent_one():
    rng = np.random.default_rng(10)
    frames = scene(rng, 50, occluded=1.0)  # every depth-map box reads the occluder
    fusion = rf.Fusion([DEPTH, SIZE, rf.LaserSector()])  # the depth map listed first, and still dropped
    fused, _ = observe(fusion, frames, scan_of=laser_scan(rng))
    assert ((fused["sources"] & 1) == 0).mean() > 0.95, fused["sources"]
    assert ((fused["sources"] & 6) == 6).mean() > 0.9  # the size prior and the scan agree


def test_fusion_arguments():
    with pytest.raises(ValueError, match="at least one"):
        rf.Fusion([])
    with pytest.raises(ValueError, match="gate"):
        rf.Fusion([SIZE], gate=1.5)
    assert rf.Fusion([SIZE, DEPTH, rf.LaserSector()]).needs == ("depth", "scan")


def test_the_gate_quantiles_are_scipys():
    stats = require_module("scipy.stats")
    from rangefuse.fusion import chi2_cdf, chi2_quantile, chi2_z

    for dof in range(1, 9):
        for p in (0.5, 0.95, 0.997):
            assert chi2_quantile(p, dof) == pytest.approx(stats.chi2.ppf(p, dof), rel=1e-9)
        for x in (0.1, 2.0, 11.0, 40.0):
            assert chi2_cdf(x, dof) == pytest.approx(stats.chi2.cdf(x, dof), rel=1e-12, abs=1e-15)
        # the Wilson-Hilferty normal score orders statistics as their tail probabilities do
        x = np.array([0.5, 3.0, 9.0, 30.0])
        z = chi2_z(x, dof)
        assert np.all(np.diff(z) > 0)
        np.testing.assert_allclose(z[1:3], stats.norm.ppf(stats.chi2.cdf(x[1:3], dof)), atol=0.08)


# --- zero variances (issue 22, defect 3) ---------------------------------------


def test_a_depth_map_box_of_one_repeated_value_is_fused_not_dropped():
    """MAD 0 gave sigma 0: Fusion([DepthMap()]) returned NaN and the pair reported only the size prior."""
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    boxes = np.array([[300.0, 100, 340, 380]])
    z = rf.distance_from_size(camera.fy, 1.7, 280.0)
    depth = np.full((480, 640), z, np.float32)  # every pixel the same: MAD 0
    alone = rf.Pipeline(camera, rf.DepthMap()).process(detections=boxes, depth=depth)
    assert alone.valid.all() and alone.depth_sigma[0] == pytest.approx(0.05 * alone.depth[0], rel=1e-6)
    fused = rf.Pipeline(camera, rf.Fusion([rf.DepthMap()])).process(detections=boxes, depth=depth)
    assert fused.valid.all() and fused.depth[0] == pytest.approx(alone.depth[0])
    pair = rf.Pipeline(camera, rf.Fusion([rf.SizePrior(), rf.DepthMap()])).process(detections=boxes, depth=depth)
    assert pair.sources.tolist() == [0b11]
    assert np.all(np.linalg.eigvalsh(pair.cov[0]) > 0)


@pytest.mark.parametrize(
    "make, name",
    [(lambda: rf.SizePrior(pixel_sigma=0), "pixel_sigma"), (lambda: rf.LaserSector(range_sigma=0), "range_sigma"),
     (lambda: rf.DepthMap(pixel_sigma=0), "pixel_sigma"), (lambda: rf.DepthMap(relative_sigma=0), "relative_sigma"),
     (lambda: rf.GroundPlane(pixel_sigma=0), "pixel_sigma")],
)  # fmt: skip
def test_a_zero_sigma_that_would_give_a_singular_covariance_is_refused(make, name):
    with pytest.raises(ValueError, match=name):
        make()


def test_a_depth_map_with_a_sensor_model_may_drop_the_relative_term():
    sensor = rf.uncertainty.proportional(0.002)
    ranger = rf.DepthMap(sensor=sensor)
    assert ranger.relative_sigma == 0 and "proportional(k=0.002)" in repr(ranger)
    assert rf.DepthMap().relative_sigma == 0.05


# --- data that follows no model: the fusion is never worse than its better ranger --------


def unmodelled_frame(rng, per=4, occluded=0.2, bias=0.05, cover=0.8):
    """People of a height mixture; Student-t box noise of 2 % of the height; a depth map off by 5 % per object
    (shared by the box), with 1 % pixel noise, and 20 % of the boxes 80 % (`cover`) covered by a nearer occluder."""
    truth = np.column_stack([rng.uniform(4, 12, per), np.linspace(-3, 3, per)])
    truth[:, 1] *= truth[:, 0] / 12
    tall = rng.random(per) < 0.5
    heights = np.where(tall, rng.normal(1.76, 0.07, per), rng.normal(1.63, 0.065, per))
    boxes = noisy_boxes(rng, truth, heights, 0.0)
    h = boxes[:, 3] - boxes[:, 1]
    boxes += np.hypot(1, 0.02 * h)[:, None] * rng.standard_t(4, (per, 4)) / math.sqrt(2)
    depth = np.full((480, 640), 40.0)
    for i in range(per):
        x1, y1, x2, y2 = np.round(boxes[i]).astype(int)
        rows, cols = slice(max(0, y1), max(0, y2)), slice(max(0, x1), max(0, x2))
        z = truth[i, 0] * (1 + rng.normal(0, bias))
        depth[rows, cols] = z * (1 + rng.normal(0, 0.01, depth[rows, cols].shape))
        if rng.random() < occluded:
            depth[rows, slice(max(0, x1), max(0, int(x1 + cover * (x2 - x1))))] = 0.6 * truth[i, 0]
    return truth, boxes, depth


@pytest.mark.parametrize("cover", [0.0, 0.4, 0.8])
def test_a_depth_map_at_the_defaults_is_honest_until_an_occluder_fills_the_region_it_reads(cover):
    """A depth source off by 5 % per object, 20 % of the boxes partly covered by someone at 0.6 of the depth.

    Measured at the defaults (relative_sigma 0.05, the median of the centred
    half): NEES 2.22 with 94 % inside with no occluder and with occluders over
    40 % of the box's width; from half the width on the occluder fills the
    centred half, the median reads it and no statistic of the box can tell
    (NEES 37, 75 % inside at 80 %). A Fusion with a size prior drops those
    boxes (test below).
    """
    rng = np.random.default_rng(21)
    errors, covs = [], []
    for _ in range(150):
        truth, boxes, depth = unmodelled_frame(rng, cover=cover)
        obs = rf.Pipeline(CAMERA, rf.DepthMap()).process(detections=boxes, depth=depth)
        errors.append(obs.xy - truth)
        covs.append(obs.cov)
    e, c = np.vstack(errors), np.vstack(covs)
    ok = np.isfinite(e).all(axis=1)
    d2 = np.einsum("ni,nij,nj->n", e[ok], np.linalg.inv(c[ok]), e[ok])
    if cover < 0.5:
        assert ok.mean() > 0.99 and 1.5 < d2.mean() <= 4 and np.mean(d2 < 5.991) > 0.9, (d2.mean(), np.mean(d2 < 5.991))
    else:
        assert d2.mean() > 10, d2.mean()


def test_the_fusion_at_the_defaults_is_never_worse_than_its_better_ranger_on_unmodelled_data():
    """Issue 17: Fusion([GroundPlane(), SizePrior()]) was 21x worse than its better ranger on real data, and a
    depth map claiming 1 cm led the fusion astray. Here, at the defaults: SizePrior 0.33 m median error (NEES 1.7),
    DepthMap 0.34 m (NEES 38: it reads the occluders), their fusion 0.22 m with NEES 1.9, in either order."""
    rng = np.random.default_rng(21)
    frames = [unmodelled_frame(rng) for _ in range(150)]

    def run(ranger):
        errors, covs = [], []
        for truth, boxes, depth in frames:
            obs = rf.Pipeline(CAMERA, ranger).process(detections=boxes, depth=depth)
            errors.append(obs.xy - truth)
            covs.append(obs.cov)
        e, c = np.vstack(errors), np.vstack(covs)
        ok = np.isfinite(e).all(axis=1)
        nees = np.einsum("ni,nij,nj->n", e[ok], np.linalg.inv(c[ok]), e[ok])
        return float(np.median(np.hypot(*e[ok].T))), float(nees.mean()), float(np.mean(nees <= 5.991))

    size, dmap = run(rf.SizePrior(1.69)), run(rf.DepthMap())
    for order in ([rf.DepthMap(), rf.SizePrior(1.69)], [rf.SizePrior(1.69), rf.DepthMap()]):
        fused = run(rf.Fusion(order))
        assert fused[0] <= 1.2 * min(size[0], dmap[0]), (fused, size, dmap)
        assert 1.0 <= fused[1] <= 3.5 and fused[2] >= 0.8, fused


def test_a_fusion_takes_at_most_eight_rangers_as_documented():
    """The cap is the compiled fusion's (fusion.hpp max_fusion_sources), read by Python, not written again."""
    boxes = rf.Detections([[600.0, 200, 680, 500]])
    camera = rf.PinholeCamera.from_fov(1280, 720, 70)
    eight = rf.Pipeline(camera, rf.Fusion([rf.SizePrior(1.6 + 0.02 * k) for k in range(8)])).process(detections=boxes)
    assert eight.valid.all() and eight.source_names == ["SizePrior"] * 8
    with pytest.raises(ValueError, match="at most 8 rangers, got 9"):
        rf.Fusion([rf.SizePrior()] * 9)


# A camera 3 m up, level (an upright person's box is then upright too), turned 2 deg left.
LEVEL_MOUNTED = rf.PinholeCamera(1000.0, 1000.0, 640.0, 360.0, 1280.0, 720.0, mount=rf.Mount(0, 0, 3.0, 0, 0, 0.035))


def standing_people(rng, n):
    """(truth, boxes) of people 1.7 m +- 7 % tall, 8-30 m from LEVEL_MOUNTED, each edge off by hypot(1, 0.02 h).

    Both rangers below read the box's centre column, so its error is one error of both.
    """
    d, a = rng.uniform(8, 30, n), rng.uniform(-0.3, 0.3, n)
    truth = np.column_stack([d * np.cos(a), d * np.sin(a)])
    body = LEVEL_MOUNTED.mount.from_base(np.column_stack([truth, np.zeros(n)]))
    u, v = LEVEL_MOUNTED.project(np.column_stack([-body[:, 1], -body[:, 2], body[:, 0]])).T
    h = LEVEL_MOUNTED.fx * 1.7 * (1 + rng.normal(0, 0.07, n)) / body[:, 0]
    edges = rng.normal(0.0, 1.0, (n, 4)) * np.hypot(1.0, 0.02 * h)[:, None]
    return truth, np.column_stack([u - 0.2 * h, v - h, u + 0.2 * h, v]) + edges


def test_a_foot_point_and_a_size_prior_count_their_one_bearing_error_once():
    """GroundPlane and SizePrior both take the bearing from the box's centre column.

    Fused as independent positions, the across-sight variance was halved: a
    NEES of 1.9 across the line of sight on data drawn from both models (0.018 m
    claimed against 0.021 m on real pedestrians). Counted once, each axis of the
    fusion's NEES is 1 and the total is inside chi-square's 95 % bounds for 2,000 rows.
    """
    rng = np.random.default_rng(17)
    truth, boxes = standing_people(rng, 2000)
    ground = rf.GroundPlane(pitch_sigma=0.0, height_sigma=0.0)  # the camera is exact
    fused = rf.Pipeline(LEVEL_MOUNTED, rf.Fusion([ground, rf.SizePrior(1.7)])).process(detections=boxes)
    alone = rf.Pipeline(LEVEL_MOUNTED, ground).process(detections=boxes)
    assert fused.valid.all() and np.mean(fused.sources == 3) > 0.99  # the gate drops 0.3 % of honest pairs
    base = truth
    nees, inside, along, across = per_axis_nees(fused.xy - truth, fused.cov, base)
    assert 0.85 < along < 1.15 and 0.85 < across < 1.15, (along, across)
    lo, hi = nees_bounds(len(truth))
    assert lo <= nees <= hi and inside > 0.93, (nees, inside)
    # the size prior adds along the line of sight only: across it, the fusion is the foot point's
    across = np.column_stack([-base[:, 1], base[:, 0]]) / np.linalg.norm(base, axis=1)[:, None]
    across_sd = [np.std(np.sum((o.xy - truth) * across, axis=1)) for o in (fused, alone)]
    assert across_sd[0] == pytest.approx(across_sd[1], rel=0.05), across_sd
