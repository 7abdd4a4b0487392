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
