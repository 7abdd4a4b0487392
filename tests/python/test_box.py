"""Box conversions and IoU against numpy references."""

import numpy as np
import pytest
from conftest import NOT_NUMBERS, RAGGED

import rangefuse as rf

RNG = np.random.default_rng(7)


def random_boxes(n, size=100.0):
    corners = RNG.uniform(0, size, (n, 2, 2))
    lo, hi = corners.min(axis=1), corners.max(axis=1)
    return np.column_stack([lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1]])


def numpy_iou(a, b):
    """The usual vectorised numpy IoU (torchvision.ops.box_iou's formula)."""
    area_a = (a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1])
    area_b = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    lt = np.maximum(a[:, None, :2], b[None, :, :2])
    rb = np.minimum(a[:, None, 2:], b[None, :, 2:])
    wh = np.clip(rb - lt, 0, None)
    inter = wh[..., 0] * wh[..., 1]
    return inter / (area_a[:, None] + area_b[None, :] - inter)


def test_iou_matches_numpy_reference():
    a, b = random_boxes(40), random_boxes(30)
    np.testing.assert_allclose(rf.iou(a, b), numpy_iou(a, b), rtol=1e-12, atol=1e-15)


def test_iou_shapes_and_invalid_boxes():
    a = random_boxes(3)
    assert rf.iou(a, a[0]).shape == (3,)
    assert rf.iou(a[0], a).shape == (3,)
    assert rf.iou(a[0], a[0]) == pytest.approx(1.0)
    out = rf.iou([[np.nan, 0, 1, 1], [5, 5, 1, 1], [0, 0, 0, 0]], [[0, 0, 1, 1], [0, 0, 0, 0]])
    assert np.isnan(out[0]).all() and np.isnan(out[1]).all()
    assert out[2, 0] == 0.0 and np.isnan(out[2, 1])


def test_formats_against_numpy():
    xywh = np.column_stack([RNG.uniform(0, 100, (20, 2)), RNG.uniform(0, 50, (20, 2))])
    expected = np.column_stack([xywh[:, :2], xywh[:, :2] + xywh[:, 2:]])
    np.testing.assert_allclose(rf.xywh_to_xyxy(xywh), expected, rtol=1e-15)
    cxcywh = xywh
    expected = np.column_stack([cxcywh[:, :2] - cxcywh[:, 2:] / 2, cxcywh[:, :2] + cxcywh[:, 2:] / 2])
    np.testing.assert_allclose(rf.cxcywh_to_xyxy(cxcywh), expected, rtol=1e-15)
    assert np.isnan(rf.xywh_to_xyxy([1, 1, -2, 3])).all()


def test_yolo_normalised_round_trip():
    """YOLO normalised cxcywh -> pixels: normalise, convert, scale back."""
    boxes = random_boxes(25, 1.0)
    px = rf.normalized_to_pixels(boxes, 640, 480)
    np.testing.assert_allclose(px, boxes * [640, 480, 640, 480], rtol=1e-15)


def test_scale_clip_shrink():
    boxes = random_boxes(20, 1280)
    np.testing.assert_allclose(
        rf.scale_boxes(boxes, (1280, 720), (640, 480)), boxes * [0.5, 480 / 720, 0.5, 480 / 720], rtol=1e-15
    )
    wild = boxes * 2 - 300
    np.testing.assert_array_equal(rf.clip_boxes(wild, 1280, 720), np.clip(wild, 0, [1280, 720, 1280, 720]))
    shrunk = rf.shrink_boxes(boxes, 0.3)
    centre = (boxes[:, :2] + boxes[:, 2:]) / 2
    size = boxes[:, 2:] - boxes[:, :2]
    np.testing.assert_allclose(shrunk, np.hstack([centre - 0.15 * size, centre + 0.15 * size]), rtol=1e-12)
    assert np.isnan(rf.shrink_boxes([[5, 5, 1, 1]], 0.5)).all()
    assert np.isnan(rf.clip_boxes([np.nan, 1, 2, 3], 10, 10)[0])


def test_box_inputs_of_any_layout():
    boxes = random_boxes(30)
    fortran = np.asfortranarray(boxes)
    strided = np.repeat(boxes, 2, axis=0)[::2]
    as_float32 = boxes.astype(np.float32)
    for variant in (fortran, strided):
        np.testing.assert_array_equal(rf.shrink_boxes(variant, 0.5), rf.shrink_boxes(boxes, 0.5))
    np.testing.assert_allclose(rf.shrink_boxes(as_float32, 0.5), rf.shrink_boxes(as_float32.astype(float), 0.5))
    assert rf.shrink_boxes(np.empty((0, 4)), 0.5).shape == (0, 4)


# Bad input: a ValueError or TypeError naming the argument, or NaN (formerly test_bad_input.py)

NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize("shape", [(3,), (5,), (2, 3), (2, 5), (2, 2, 4), ()])
def test_boxes_of_the_wrong_shape(shape):
    boxes = np.zeros(shape)
    with pytest.raises(ValueError, match=r"boxes must have shape \(N, 4\)"):
        rf.shrink_boxes(boxes, 0.5)
    with pytest.raises(ValueError, match="boxes"):
        rf.InversePixelProjection().diagonal(boxes)
    with pytest.raises(ValueError, match="boxes"):
        rf.FovCamera(640, 480, 60).box_bearing(boxes)


def test_nan_and_inverted_boxes_give_nan_not_errors():
    boxes = [[NAN, 0, 10, 10], [10, 10, 0, 0], [0, 0, INF, 10]]
    assert np.isnan(rf.InversePixelProjection().forward(boxes)).all()
    assert np.isnan(rf.shrink_boxes(boxes, 0.5)).all()
    assert np.isnan(rf.iou(boxes, [0, 0, 10, 10])).all()


@pytest.mark.parametrize("factor", [0.0, -0.5, NAN, INF])
def test_bad_shrink_factor(factor):
    with pytest.raises(ValueError, match="factor"):
        rf.shrink_boxes([0, 0, 10, 10], factor)


def test_bad_sizes_for_scale_boxes():
    with pytest.raises(ValueError, match="from_size"):
        rf.scale_boxes([0, 0, 1, 1], (0, 10), (5, 5))
    with pytest.raises(ValueError, match="to_size"):
        rf.scale_boxes([0, 0, 1, 1], (10, 10), (5, -5))
    with pytest.raises(ValueError, match="from_size"):
        rf.scale_boxes([0, 0, 1, 1], (10, 10, 3), (5, 5))


# The papers' worked examples (docs/methods.md; formerly test_papers.py): expected values are the papers'
# printed digits, or docs/methods.md's resolution of a misprint, never values computed by rangefuse.


def test_ugv_thesis_box_rescaled_to_quarter_resolution_depth():
    """UGV thesis 3.3.4: the depth net predicts at 1/4 resolution; boxes move with it."""
    out = rf.scale_boxes([[100, 40, 500, 480]], (1280, 720), (320, 180))
    np.testing.assert_array_equal(out, [[25, 10, 125, 120]])


# The input contract (formerly test_bad_input.py): a ValueError or TypeError naming the argument, or NaN.


@pytest.mark.parametrize("bad", NOT_NUMBERS)
def test_box_functions_refuse_non_numbers_naming_the_argument(bad):
    with pytest.raises(TypeError, match="boxes"):
        rf.shrink_boxes(bad, 0.5)


def test_ragged_boxes_are_a_value_error_naming_them():
    """Before: box_bearing and box_depth said only "must be a real number" of ragged boxes."""
    for call in (lambda b: rf.shrink_boxes(b, 0.5), lambda b: rf.box_depth(np.ones((4, 4)), b),
                 lambda b: rf.PinholeCamera.from_fov(640, 480, 60).box_bearing(b)):  # fmt: skip
        with pytest.raises(ValueError, match="boxes must be a rectangular array"):
            call(RAGGED)


def test_iou_takes_empty_inputs():
    assert rf.iou(np.empty((0, 4)), np.empty((3, 4))).shape == (0, 3)
