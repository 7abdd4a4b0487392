"""A plain numpy reference for rf.box_depth, written from docs/conventions.md "Depth inside boxes".

Pixels are chosen by brute force over pixel centres, so it shares no code or
formula with the C++ pixel ranges.
"""

import math

import numpy as np
import scipy.stats

# The statistics this reference implements, written from the docs; test_box_depth checks that
# rf.box_depth_statistics() lists exactly these.
STATS = ("mean", "median", "mode", "center", "percentile", "min", "trimmed_mean", "weighted", "mad")

# A value for each option a statistic may read (rf.box_depth_statistics() names them); bin_width is
# left out, as integer maps need none.
EXAMPLE_OPTIONS = {"q": 37.5, "shrink": 0.5, "inner_weight": 3.0, "outer_weight": 1.0}


def example_options(row, **values):
    """Options for the statistic `row` of rf.box_depth_statistics(): the ones it reads, by example or `values`."""
    chosen = {**EXAMPLE_OPTIONS, **values}
    return {name: chosen[name] for name in row.options if name in chosen}


def covered(lo, hi, size):
    centres = np.arange(size) + 0.5
    return (lo <= centres) & (centres < hi)


def well_formed(box):
    return all(math.isfinite(v) for v in box) and box[2] >= box[0] and box[3] >= box[1]


def region_mask(shape, box):
    rows, cols = shape
    if not well_formed(box):
        return np.zeros(shape, bool)
    return covered(box[1], box[3], rows)[:, None] & covered(box[0], box[2], cols)[None, :]


def valid_mask(depth, valid_min, valid_max):
    d = depth.astype(np.float64)
    ok = np.isfinite(d) & (d > 0)
    if valid_min is not None:
        ok &= d >= valid_min
    if valid_max is not None:
        ok &= d <= valid_max
    return ok


def shrink(box, factor):
    cx, cy = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
    hw, hh = (box[2] - box[0]) * factor / 2, (box[3] - box[1]) * factor / 2
    return [cx - hw, cy - hh, cx + hw, cy + hh]


centred_part = shrink  # box_depth's `shrink` argument hides the function there


def mode(values, bin_width, integer):
    if integer and bin_width is None:
        uniq, counts = np.unique(values, return_counts=True)
        return float(uniq[np.argmax(counts)])
    bins = np.floor(values / bin_width)
    uniq, counts = np.unique(bins, return_counts=True)
    return float((uniq[np.argmax(counts)] + 0.5) * bin_width)


def one_box(depth, box, stat, q, shrink_factor, inner_weight, outer_weight, bin_width, ok):
    d = depth.astype(np.float64)
    if stat == "center":
        # docs/conventions.md: "the pixel under the box centre ((x1+x2)/2, (y1+y2)/2)", and "the
        # pixel under (u, v) is (row floor(v), column floor(u))"; a NaN or inverted
        # box is an invalid value. Nothing here asks whether the box holds a pixel centre.
        if not well_formed(box):
            return math.nan, 0
        col, row = math.floor((box[0] + box[2]) / 2), math.floor((box[1] + box[3]) / 2)
        if not (0 <= row < depth.shape[0] and 0 <= col < depth.shape[1]) or not ok[row, col]:
            return math.nan, 0
        return float(d[row, col]), 1
    region = region_mask(depth.shape, box) & ok
    values = d[region]
    n = values.size
    if n == 0:
        return math.nan, 0
    if stat == "mean":
        return float(values.mean()), n
    if stat == "median":
        return float(np.median(values)), n
    if stat == "percentile":
        return float(np.percentile(values, q)), n
    if stat == "min":
        return float(values.min()), n
    if stat == "trimmed_mean":
        cut = int(q / 100 * n)
        if cut >= n - cut:
            return math.nan, n
        return float(scipy.stats.trim_mean(values, q / 100)), n
    if stat == "mode":
        return mode(values, bin_width, np.issubdtype(depth.dtype, np.integer)), n
    if stat == "mad":
        return float(scipy.stats.median_abs_deviation(values)), n
    inner = region & region_mask(depth.shape, shrink(box, shrink_factor))
    outer = region & ~inner
    wi = 1.0 if inner_weight is None else inner_weight
    wo = 0.0 if outer_weight is None else outer_weight
    denominator = wo * outer.sum() + wi * inner.sum()
    if denominator == 0:
        return math.nan, n
    return float((wo * d[outer].sum() + wi * d[inner].sum()) / denominator), n


def box_depth(depth, boxes, stat="median", *, q=None, shrink=None, inner_weight=None, outer_weight=None,
              bin_width=None, valid_min=None, valid_max=None, scale=1.0, boxes_size=None, roi=None):  # fmt: skip
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    if roi is not None:  # the centred part of each box, before any rescale; an ill-formed box stays ill-formed
        boxes = np.array([centred_part(b, roi) if well_formed(b) else b for b in boxes]).reshape(-1, 4)
    if boxes_size is not None:
        sx, sy = depth.shape[1] / boxes_size[0], depth.shape[0] / boxes_size[1]
        boxes = boxes * [sx, sy, sx, sy]
    ok = valid_mask(depth, valid_min, valid_max)
    out = [one_box(depth, list(b), stat, q, shrink, inner_weight, outer_weight, bin_width, ok) for b in boxes]
    values = np.array([v for v, _ in out], dtype=np.float64) * scale
    counts = np.array([c for _, c in out], dtype=np.int64)
    return values, counts
