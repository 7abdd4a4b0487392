"""rf.fit_noise: noise parameters by maximum likelihood, checked on held-out data that follows no model.

References: the truth the data was drawn with (where it follows a model), and
on data that follows none (height mixtures, Student-t box noise growing with
the box, a per-object depth bias, occluders, a mount whose pitch is off per
frame) the held-out NEES, which an honest covariance puts at 2 with 95 %
of the errors inside the 95 % ellipse.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import require_module, require_or_skip
from test_fusion import CAMERA as FUSION_CAMERA
from test_fusion import unmodelled_frame
from test_uncertainty import CAMERA, heavy_tailed_boxes, noisy_boxes, people

import rangefuse as rf


def test_a_size_prior_fitted_on_half_the_people_is_honest_on_the_other_half():
    """Height mixture (SD 5.5 % of 1.695 m), Student-t edges of 3 % of the box: held-out NEES at the defaults
    2.8; fitted 2.1 (2.4 robust), from the defaults or from a start far too confident."""
    rng = np.random.default_rng(5)
    truth = people(rng, 4000, near=3.0, far=12.0)
    boxes = heavy_tailed_boxes(rng, truth, 4000, 0.03)
    train, test = slice(0, 2000), slice(2000, None)
    for start in (rf.SizePrior(1.685), rf.SizePrior(1.685, height_sigma=0.01, pixel_sigma=0.2, box_sigma=0.0)):
        fitted = rf.fit_noise(start, CAMERA, boxes[train], truth[train])
        assert isinstance(fitted, rf.SizePrior) and fitted.real_height == 1.685
        assert fitted.report.count == 2000 and fitted.report.nees_after < fitted.report.nees_before
        assert fitted.height_sigma == pytest.approx(0.055, abs=0.01)
        assert fitted.box_sigma == pytest.approx(0.03, abs=0.006)
        held = rf.fit_noise(fitted, CAMERA, boxes[test], truth[test], parameters=()).report
        assert 1.7 <= held.nees_after <= 2.3 and held.inside_after >= 0.92, held
        robust = rf.fit_noise(start, CAMERA, boxes[train], truth[train], robust=True)
        held = rf.fit_noise(robust, CAMERA, boxes[test], truth[test], parameters=()).report
        assert 1.7 <= held.nees_after <= 2.6 and held.inside_after >= 0.9, held  # trimmed tails: a little confident
    assert rf.fit_noise(rf.SizePrior(1.685), CAMERA, boxes[test], truth[test], parameters=()).report.nees_after > 2.5


def test_on_data_drawn_from_the_model_the_fit_recovers_the_parameter():
    rng = np.random.default_rng(9)
    truth = people(rng, 3000)
    heights = 1.7 * rng.normal(1.0, 0.09, 3000)
    boxes = noisy_boxes(rng, truth, heights, 1.0)
    fitted = rf.fit_noise(rf.SizePrior(1.7, box_sigma=0.0), CAMERA, boxes, truth, parameters=["height_sigma"])
    assert fitted.height_sigma == pytest.approx(0.09, rel=0.04)
    assert list(fitted.report.parameters) == ["height_sigma"] and fitted.pixel_sigma == 1.0


def test_a_fusion_fits_each_ranger_and_stays_honest_and_better_than_either_on_held_out_frames():
    """Per-object 5 % depth bias, 20 % of boxes mostly occluded, box noise 2 % of the height (100 + 100 frames).

    Measured, held out: fused median error 0.199 m against 0.312 m for the better ranger, NEES 2.05, 93.5 %
    inside the 95 % ellipse. Without the robust fit the depth map's sigma stretched over its occluders (relative
    0.30) and the fusion followed them: 0.330 m.
    """
    rng = np.random.default_rng(21)
    frames = [unmodelled_frame(rng) for _ in range(200)]
    train, test = frames[:100], frames[100:]

    def lists(part):
        truth, boxes, depth = zip(*part)
        return list(boxes), list(truth), {"depth": list(depth)}

    boxes, truth, data = lists(train)
    fitted = rf.fit_noise(rf.Fusion([rf.SizePrior(1.69), rf.DepthMap()]), FUSION_CAMERA, boxes, truth, **data)
    assert isinstance(fitted, rf.Fusion) and len(fitted.report.members) == 2
    assert set(fitted.report.members[1].parameters) == {"relative_sigma", "pixel_sigma", "box_sigma"}
    boxes, truth, data = lists(test)
    held = rf.fit_noise(fitted, FUSION_CAMERA, boxes, truth, parameters=(), **data).report  # scored, not refitted
    scored = held.members

    def median_error(ranger):
        errors = []
        for b, t, d in zip(boxes, truth, data["depth"]):
            obs = rf.Pipeline(FUSION_CAMERA, ranger).process(detections=b, depth=d)
            errors.append(np.hypot(*(obs.xy - t).T))
        e = np.concatenate(errors)
        return float(np.median(e[np.isfinite(e)]))

    best = min(median_error(r) for r in fitted.rangers)
    print(f"\nheld out: fused median {median_error(fitted):.3f} m against {best:.3f} m; {held}")
    assert median_error(fitted) <= 1.2 * best
    assert 1.0 <= held.nees_after <= 3.5 and held.inside_after >= 0.85, held
    # The size prior alone is honest; the depth map is honest but for its occluders (20 % of boxes, 40 % off),
    # which the fit leaves to the gate: alone its NEES stays high.
    assert 1.6 <= scored[0].nees_after <= 2.6 and scored[1].nees_after > 10, scored


def pole_frames(rng, frames, pitch_error_deg=0.3, per=6):
    """A camera 3 m up pitched 12 deg down whose real pitch is off by N(0, 0.3 deg) per frame (a mount that
    shakes): feet rendered through the real mount, 1 px edge noise; GroundPlane reads the nominal one."""
    nominal = rf.Mount(z=3.0, pitch=math.radians(12))
    base = rf.PinholeCamera.from_fov(1280, 720, 70)
    out = []
    for _ in range(frames):
        pitch = nominal.pitch + math.radians(rng.normal(0, pitch_error_deg))
        real = rf.Mount(z=3.0, pitch=pitch)
        ground = np.column_stack([rng.uniform(6, 30, per), rng.uniform(-6, 6, per)])
        body = real.from_base(np.column_stack([ground, np.zeros(per)]))
        foot = base.project(np.column_stack([-body[:, 1], -body[:, 2], body[:, 0]]))
        boxes = np.column_stack([foot[:, 0] - 15, foot[:, 1] - 120, foot[:, 0] + 15, foot[:, 1]])
        boxes += rng.normal(0, 1.0, boxes.shape)  # every edge
        out.append((boxes, ground))
    return base.with_mount(nominal), out


def test_a_ground_plane_fits_the_pitch_error_of_a_shaking_mount():
    rng = np.random.default_rng(4)
    camera, frames = pole_frames(rng, 300)
    boxes, ground = (list(v) for v in zip(*frames))
    start = rf.GroundPlane(pitch_sigma=math.radians(0.02), box_sigma=0.0)  # claims a rigid mount
    fitted = rf.fit_noise(start, camera, boxes[:150], ground[:150], parameters=["pitch_sigma", "pixel_sigma"])
    assert math.degrees(fitted.pitch_sigma) == pytest.approx(0.3, rel=0.15)
    assert fitted.pixel_sigma == pytest.approx(1.0, rel=0.3)
    held = rf.fit_noise(fitted, camera, boxes[150:], ground[150:], parameters=()).report
    before = rf.fit_noise(start, camera, boxes[150:], ground[150:], parameters=()).report
    assert before.nees_after > 5 and 1.5 <= held.nees_after <= 2.6 and held.inside_after >= 0.9, (before, held)


def test_the_inverse_pixel_projection_and_plug_in_rangers_take_part():
    rng = np.random.default_rng(2)
    truth = people(rng, 600)
    boxes = noisy_boxes(rng, truth, 1.7 * rng.normal(1, 0.08, 600), 1.0)
    ipp = rf.InversePixelProjection(800.0, 7500.0, 1300.0)
    fitted = rf.fit_noise(ipp, CAMERA, boxes, truth, parameters=["height_sigma"])
    assert isinstance(fitted, rf.InversePixelProjection) and (fitted.k1, fitted.k2) == (800.0, 7500.0)
    assert ipp.height_sigma == 0.07 and fitted.height_sigma != 0.07  # the original is left as it was

    class Plain:
        needs = ()

        def measure(self, camera, detections, depth=None, scan=None):
            return rf.SizePrior().measure(camera, detections)

    with pytest.raises(TypeError, match="noise_parameters"):
        rf.fit_noise(Plain(), CAMERA, boxes, truth)
    Plain.noise_parameters = ("missing",)
    with pytest.raises(TypeError, match="must name attributes"):
        rf.fit_noise(Plain(), CAMERA, boxes, truth)


def test_bad_arguments_name_what_to_fix():
    rng = np.random.default_rng(1)
    truth = people(rng, 20)
    boxes = noisy_boxes(rng, truth, np.full(20, 1.7), 1.0)
    with pytest.raises(ValueError, match="no noise parameter 'sigma'"):
        rf.fit_noise(rf.SizePrior(), CAMERA, boxes, truth, parameters=["sigma"])
    with pytest.raises(ValueError, match=r"shape \(20, 2\)"):
        rf.fit_noise(rf.SizePrior(), CAMERA, boxes, truth[:5])
    with pytest.raises(ValueError, match="one value per frame"):
        rf.fit_noise(rf.DepthMap(), CAMERA, [boxes, boxes], [truth, truth], depth=np.ones((480, 640)))
    with pytest.raises(ValueError, match="more valid observations"):
        rf.fit_noise(rf.SizePrior(), CAMERA, boxes[:2], truth[:2])
    with pytest.raises(ValueError, match="parameters= names one ranger"):
        rf.fit_noise(rf.Fusion([rf.SizePrior()]), CAMERA, boxes, truth, parameters=["height_sigma"])
    with pytest.raises(TypeError, match="'height_sigma': its data are depth=, scan= and t="):
        rf.fit_noise(rf.SizePrior(), CAMERA, boxes, truth, height_sigma=0.1)


def test_a_depth_map_on_real_stereo_is_fitted_to_cover_its_errors():
    """Middlebury Aloe (OpenCV's sample): SGBM depth in 600 random boxes against the ground-truth disparity's,
    each over the part of the box DepthMap reads (its centred half).

    The errors are heavy-tailed (most boxes within 1 %, one in ten off by more than 10 %). Held out, the
    defaults (relative_sigma 0.05) cover 90 % with NEES 23; the fit (about 0.30) covers 97 %, NEES 0.7: honest
    in coverage, pessimistic for the many good boxes, which no single Gaussian can avoid. Only relative_sigma is
    fitted: the truth shares each box's bearing, so the bearing's noise is not observed.
    """
    cv2 = require_module("cv2")
    try:
        paths = [rf.datasets.opencv_sample(name) for name in ("aloeL.jpg", "aloeR.jpg", "aloeGT.png")]
    except FileNotFoundError as error:
        require_or_skip(False, str(error))
    left, right = (cv2.imread(p, cv2.IMREAD_GRAYSCALE) for p in paths[:2])
    truth_disparity = cv2.imread(paths[2], cv2.IMREAD_UNCHANGED).astype(np.float32)
    sgbm = cv2.StereoSGBM_create(minDisparity=0, numDisparities=224, blockSize=5, P1=200, P2=800)
    disparity = sgbm.compute(left, right).astype(np.float32) / 16
    rows, cols = disparity.shape
    focal, baseline = 700.0, 0.16  # nominal: relative errors do not depend on them
    depth = rf.depth_from_disparity(disparity, focal, baseline)
    camera = rf.PinholeCamera(focal, focal, cols / 2, rows / 2, cols, rows)
    rng = np.random.default_rng(0)
    centre = rng.uniform([60, 60], [cols - 60, rows - 60], (600, 2))
    size = rng.uniform(30, 120, (600, 2))
    boxes = np.hstack([centre - size / 2, centre + size / 2])
    truth_depth = rf.depth_from_disparity(truth_disparity, focal, baseline)
    z = rf.box_depth(truth_depth, boxes, "median", roi=rf.DepthMap().roi)  # the truth of the region DepthMap reads
    truth = np.column_stack([z, -z * np.tan(camera.box_bearing(boxes))])
    keep = np.isfinite(truth).all(axis=1)
    boxes, truth = boxes[keep], truth[keep]
    half = len(boxes) // 2
    fitted = rf.fit_noise(rf.DepthMap(), camera, boxes[:half], truth[:half], parameters=["relative_sigma"],
                          depth=depth)  # fmt: skip
    held = rf.fit_noise(fitted, camera, boxes[half:], truth[half:], parameters=(), depth=depth).report
    defaults = rf.fit_noise(rf.DepthMap(), camera, boxes[half:], truth[half:], parameters=(), depth=depth).report
    assert 0.1 < fitted.relative_sigma < 0.4
    assert defaults.nees_after > 5 and held.nees_after < 1.5 and held.inside_after >= 0.94, (defaults, held)
