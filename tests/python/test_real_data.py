"""box_depth on the Middlebury Aloe pair from OpenCV's samples, against the numpy reference."""

import box_depth_reference as ref
import numpy as np
import pytest
from conftest import require_or_skip
from test_box_depth import OPTIONS, check

import rangefuse as rf

try:
    import cv2
except ImportError:  # the 'cv' extra
    cv2 = None


@pytest.fixture(autouse=True)
def _needs_opencv():
    require_or_skip(cv2 is not None, "opencv-python-headless is not installed")


def sample(name):
    try:
        return rf.datasets.opencv_sample(name)
    except FileNotFoundError as error:
        require_or_skip(False, str(error))


@pytest.fixture(scope="module")
def aloe():
    left = cv2.imread(sample("aloeL.jpg"), cv2.IMREAD_GRAYSCALE)
    right = cv2.imread(sample("aloeR.jpg"), cv2.IMREAD_GRAYSCALE)
    gt = cv2.imread(sample("aloeGT.png"), cv2.IMREAD_UNCHANGED)
    sgbm = cv2.StereoSGBM_create(minDisparity=0, numDisparities=224, blockSize=5, P1=200, P2=800)
    disparity = sgbm.compute(left, right).astype(np.float32) / 16
    return gt, disparity


def boxes_for(shape, n=60, seed=0):
    rng = np.random.default_rng(seed)
    rows, cols = shape
    x = np.sort(rng.uniform(-50, cols + 50, (n, 2)), axis=1)
    y = np.sort(rng.uniform(-50, rows + 50, (n, 2)), axis=1)
    return np.column_stack([x[:, 0], y[:, 0], x[:, 1], y[:, 1]])


def test_ground_truth_is_what_the_data_says():
    gt = cv2.imread(sample("aloeGT.png"), cv2.IMREAD_UNCHANGED)
    assert gt.dtype == np.uint8 and gt.ndim == 2
    assert 0 < (gt == 0).mean() < 0.1  # zero is "unknown" and must be excluded


@pytest.mark.parametrize("stat", list(OPTIONS))
def test_every_statistic_on_the_ground_truth_disparity(aloe, stat):
    gt, _ = aloe
    boxes = boxes_for(gt.shape)
    kw = OPTIONS[stat]
    got = rf.box_depth(gt, boxes, stat, return_counts=True, **kw)
    check(got, ref.box_depth(gt, boxes, stat, **kw), np.uint8)


@pytest.mark.parametrize("stat", list(OPTIONS))
def test_every_statistic_on_sgbm_disparity(aloe, stat):
    _, disparity = aloe
    boxes = boxes_for(disparity.shape, seed=1)
    kw = dict(OPTIONS[stat])
    if stat == "mode":
        kw["bin_width"] = 1.0
    got = rf.box_depth(disparity, boxes, stat, return_counts=True, **kw)
    check(got, ref.box_depth(disparity, boxes, stat, **kw), np.float32)


def test_sgbm_depth_is_close_to_ground_truth_inside_boxes(aloe):
    """SGBM's median disparity inside a box agrees with the ground truth's on most boxes."""
    gt, disparity = aloe
    boxes = boxes_for(gt.shape, n=200, seed=2)
    truth = rf.box_depth(gt, boxes, "median")
    estimate = rf.box_depth(disparity, boxes, "median")
    both = np.isfinite(truth) & np.isfinite(estimate)
    assert both.mean() > 0.8
    assert np.median(np.abs(estimate[both] - truth[both])) < 2.0  # pixels of disparity


def test_depth_limits_add_little_to_the_default_region_on_real_stereo(aloe):
    """DepthMap's default (the median of each box's centred half) on SGBM depth, against the ground truth's.

    DepthAI's own default thresholds are 0-65,535 mm (none); its example sets
    0.1-10 m. On 2,000 boxes of Aloe (a nominal f = 700 px, B = 0.16 m: the
    scene is 0.75-2.5 m) those limits moved the mean relative error from
    0.047 to 0.044 and the median (0.004) not at all when written, so no
    limits are the default: a sensor's range is the user's to give
    (valid_min=, valid_max=).
    """
    gt, disparity = aloe
    depth = rf.depth_from_disparity(disparity, 700.0, 0.16)
    truth_depth = rf.depth_from_disparity(gt.astype(np.float32), 700.0, 0.16)
    rows, cols = depth.shape
    rng = np.random.default_rng(0)
    centre = rng.uniform([60, 60], [cols - 60, rows - 60], (2000, 2))
    size = rng.uniform(30, 120, (2000, 2))
    boxes = np.hstack([centre - size / 2, centre + size / 2])
    roi = rf.DepthMap().roi
    truth = rf.box_depth(truth_depth, boxes, "median", roi=roi)

    def relative_errors(**limits):
        z = rf.box_depth(depth, boxes, "median", roi=roi, **limits)
        ok = np.isfinite(z) & np.isfinite(truth)
        return np.abs(z[ok] - truth[ok]) / truth[ok]

    default, limited = relative_errors(), relative_errors(valid_min=0.1, valid_max=10.0)
    assert np.median(default) < 0.01 and default.mean() < 0.06, (np.median(default), default.mean())
    assert abs(limited.mean() - default.mean()) < 0.1 * default.mean()
    assert abs(np.median(limited) - np.median(default)) < 0.001
    whole = rf.box_depth(depth, boxes, "median")
    ok = np.isfinite(whole) & np.isfinite(truth)
    assert np.median(np.abs(whole[ok] - truth[ok]) / truth[ok]) > 1.3 * np.median(default)  # the region matters
