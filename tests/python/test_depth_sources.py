"""Depth sources: stereo, scaled raw depth, Monodepth2 and relative depth aligned to anchors."""

import math

import numpy as np
import pytest
from conftest import require_module, require_or_skip

import rangefuse as rf
from rangefuse import depth_sources as ds

CAMERA = rf.PinholeCamera.from_fov(640, 480, 70)


def test_scaled_depth_realsense():
    raw = np.array([[0, 1500], [65535, 800]], np.uint16)
    np.testing.assert_allclose(ds.scaled_depth(raw, 0.001), [[0, 1.5], [65.535, 0.8]], rtol=1e-6)
    with pytest.raises(ValueError, match="depth_scale"):
        ds.scaled_depth(raw, 0)


def test_monodepth2_source():
    source = ds.Monodepth2(lambda image: np.full((1, 4, 6), 0.5))
    depth = source(None)
    assert depth.shape == (4, 6)
    np.testing.assert_allclose(depth, 0.1998, atol=5e-5)  # Monodepth thesis eq. 3.7 check


def test_stereo_sgbm_source_on_aloe():
    try:
        import cv2

        left = cv2.imread(rf.datasets.opencv_sample("aloeL.jpg"))
        right = cv2.imread(rf.datasets.opencv_sample("aloeR.jpg"))
    except (ImportError, FileNotFoundError) as error:
        require_or_skip(False, str(error))
    source = ds.StereoSGBM(3740.0, 0.160, num_disparities=224)
    depth = source((left, right))
    expected = rf.depth_from_disparity(source.disparity((left, right)), 3740.0, 0.160)
    np.testing.assert_array_equal(np.isnan(depth), np.isnan(expected))
    np.testing.assert_allclose(depth, expected, rtol=1e-6)
    with pytest.raises(ValueError, match="multiple of 16"):
        ds.StereoSGBM(3740.0, 0.160, num_disparities=100)


def test_relative_depth_aligned_to_lidar_anchors():
    """A MiDaS-like inverse depth of a slanted wall, aligned with a 2D LIDAR's returns, recovers metric depth."""
    cols = np.arange(640) + 0.5
    true_depth = np.tile(3.0 + 10.0 * cols / 640, (480, 1))  # the wall's z-depth by image column
    relative = 0.4 / true_depth + 0.02  # a network's output: scale 0.4 and shift 0.02 in inverse space
    angles = np.radians(-134.75 + 0.25 * np.arange(1080))
    u = -CAMERA.fx * np.tan(angles) + CAMERA.cx  # the pixel column of each beam's ray
    seen = (np.abs(angles) < np.radians(34)) & (u > 0) & (u < 640)
    ranges = np.where(seen, (3.0 + 10.0 * u / 640) / np.cos(angles), np.nan)
    scan = rf.LaserScan.hokuyo_utm30lx(ranges, 0.1, 30.0)
    uv, z = ds.anchors_from_scan(CAMERA, scan, lidar_height=0.3)
    assert len(uv) > 100
    np.testing.assert_allclose(z, 3.0 + 10.0 * uv[:, 0] / 640, rtol=1e-9)  # on the wall
    np.testing.assert_allclose(uv[:, 1], CAMERA.fy * 0.3 / z + CAMERA.cy, rtol=1e-9)  # 0.3 m below the camera
    metric = ds.RelativeDepth(space="inverse").align(relative, uv, z)
    np.testing.assert_allclose(metric, true_depth, rtol=2e-3)  # anchors snap to whole pixels


def test_relative_depth_aligned_to_size_prior_anchors():
    truth = np.array([[4.0, 1.0], [8.0, -1.0], [12.0, 2.0], [6.0, 0.0]])
    from rangefuse import demo

    boxes = demo.render_boxes(rf.PinholeCamera.from_fov(1280, 720, 70), truth)
    camera = rf.PinholeCamera.from_fov(1280, 720, 70)
    obs = rf.Pipeline(camera, rf.SizePrior(1.7)).process(detections=boxes)
    uv, z = ds.anchors_from_sizes(obs)
    relative = np.full((720, 1280), 0.5)
    for (x1, y1, x2, y2), depth in zip(boxes.astype(int), truth[:, 0]):
        relative[y1:y2, x1:x2] = 2.0 / depth + 0.1
    metric = ds.RelativeDepth(space="inverse", robust=False).align(relative, uv, z)
    for (x1, y1, x2, y2), depth in zip(boxes.astype(int), truth[:, 0]):
        assert math.isclose(float(np.median(metric[y1:y2, x1:x2])), depth, rel_tol=0.03)


# --- stereo with a disparity offset (Middlebury doffs) -------------------------


def test_depth_from_disparity_with_doffs_matches_numpy_and_masks_before_the_offset():
    rng = np.random.default_rng(5)
    d = rng.uniform(-5, 200, 1000)
    d[:50] = -1.0  # SGBM's invalid value
    d[50:60] = 0.0
    f, b, doffs = 3979.911, 0.193001, 124.343
    expected = np.where(d > 0, f * b / (d + doffs), np.nan)  # numpy reference of the documented rule
    np.testing.assert_allclose(rf.depth_from_disparity(d, f, b, doffs), expected, rtol=1e-15)
    assert np.isnan(rf.depth_from_disparity(d[:60], f, b, doffs)).all()  # before: -1 + doffs was a valid depth
    assert np.isnan(rf.depth_from_disparity(10.0, f, b, -20.0))  # d + doffs <= 0: no depth, never negative
    with pytest.raises(ValueError, match="doffs"):
        rf.depth_from_disparity(1.0, f, b, math.inf)


def rendered_pair(z, focal, baseline, doffs, shape=(240, 320), seed=0):
    """A textured fronto-parallel plane at depth z: right[x] = left[x + d] with d = f b / z - doffs (Middlebury)."""
    rng = np.random.default_rng(seed)
    d = focal * baseline / z - doffs
    assert float(d).is_integer()
    wide = (rng.uniform(0, 255, (shape[0], shape[1] + int(d))) // 1).astype(np.uint8)
    left = wide[:, : shape[1]]
    right = wide[:, int(d) : int(d) + shape[1]]
    return np.ascontiguousarray(left), np.ascontiguousarray(right), d


def test_stereo_sgbm_applies_doffs_and_keeps_invalid_pixels_invalid():
    cv2 = require_module("cv2")
    focal, baseline, doffs, z = 500.0, 0.2, 20.0, 2.0
    left, right, d = rendered_pair(z, focal, baseline, doffs)
    source = ds.StereoSGBM(focal, baseline, doffs=doffs, num_disparities=64, block_size=5)
    depth = source((left, right))
    disparity = source.disparity((left, right))
    matched = np.isfinite(disparity)
    assert 0.6 < matched.mean() < 0.95  # the left border (no match) stays invalid
    assert np.isnan(depth[:, :20]).mean() > 0.9  # left border: SGBM's -1, never f b / (-1 + doffs)
    np.testing.assert_array_equal(np.isfinite(depth), matched)
    assert np.median(np.abs(depth[matched] - z) / z) < 0.003
    without = ds.StereoSGBM(focal, baseline, num_disparities=64, block_size=5)((left, right))
    assert np.nanmedian(without) == pytest.approx(focal * baseline / d, rel=0.01)  # 67 % too far without doffs
    assert cv2 is not None and "doffs=20.0" in repr(source)


def test_read_middlebury_calib(tmp_path):
    text = """cam0=[3979.911 0 1244.772; 0 3979.911 1019.507; 0 0 1]
cam1=[3979.911 0 1369.115; 0 3979.911 1019.507; 0 0 1]
doffs=124.343
baseline=193.001
width=2964
height=1988
ndisp=270
isint=0
vmin=23
vmax=245
dyavg=0
dymax=0
"""
    path = tmp_path / "calib.txt"
    path.write_text(text)
    calib = ds.read_middlebury_calib(path)
    assert calib.focal == 3979.911 and calib.cx == 1244.772 and calib.cy == 1019.507
    assert calib.baseline == pytest.approx(0.193001) and calib.doffs == 124.343
    assert calib.doffs == pytest.approx(1369.115 - 1244.772)  # doffs is cx1 - cx0, as Middlebury defines it
    assert (calib.width, calib.height, calib.ndisp) == (2964, 1988, 270)
    camera = calib.camera()
    assert camera.cx == pytest.approx(1244.772 + 0.5) and camera.width == 2964
    path.write_text("doffs=1\nbaseline=2\n")
    with pytest.raises(ValueError, match="cam0"):
        ds.read_middlebury_calib(path)


# The papers' worked examples (docs/methods.md; formerly test_papers.py): expected values are the papers'
# printed digits, or docs/methods.md's resolution of a misprint, never values computed by rangefuse.


def test_ugv_thesis_stereo_depth():
    """UGV thesis 2.4: d = f b / z; z <= 0 has no depth."""
    out = rf.depth_from_disparity(np.array([64.0, 0.0, -2.0, 8.0]), 700.0, 0.12)
    np.testing.assert_allclose(out[[0, 3]], [700 * 0.12 / 64, 700 * 0.12 / 8], rtol=1e-15)
    assert np.isnan(out[1]) and np.isnan(out[2])


def test_monodepth_disp_to_depth_eq_3_7():
    """Monodepth thesis eq. 3.7 (Monodepth2's disp_to_depth): 0 -> 100, 1 -> 0.1, 0.5 -> 0.1998."""
    out = rf.disp_to_depth(np.array([0.0, 1.0, 0.5]))
    assert out[0] == pytest.approx(100.0, rel=1e-12)
    assert out[1] == pytest.approx(0.1, rel=1e-12)
    assert out[2] == pytest.approx(0.1998, abs=5e-5)
    # Monodepth2's own code: scaled_disp = min_disp + (max_disp - min_disp) * disp.
    min_disp, max_disp = 1 / 100, 1 / 0.1
    assert out[2] == pytest.approx(1 / (min_disp + (max_disp - min_disp) * 0.5), rel=1e-15)
