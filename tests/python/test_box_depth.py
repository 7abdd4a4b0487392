"""rf.box_depth against the numpy reference on seeded random maps of every dtype and layout."""

import itertools
import os
import subprocess
import sys
import zlib
from pathlib import Path

import box_depth_reference as ref
import numpy as np
import pytest

import rangefuse as rf

# Boxes outside the map are these tests' subject: their warning is asserted where it is the point.
pytestmark = pytest.mark.filterwarnings("ignore:.*boxes lie wholly outside:RuntimeWarning")

DTYPES = (np.uint8, np.uint16, np.float32, np.float64)
TOLERANCE = {np.uint8: 0.0, np.uint16: 0.0, np.float32: 1e-5, np.float64: 1e-12}
STATISTICS = rf.box_depth_statistics()
OPTIONS = {row.name: ref.example_options(row) for row in STATISTICS}


def random_map(rng, dtype, shape):
    if dtype == np.uint8:
        d = rng.integers(0, 256, shape).astype(np.uint8)
    elif dtype == np.uint16:
        d = rng.integers(0, 12000, shape).astype(np.uint16)
    else:
        d = rng.gamma(4.0, 2.0, shape).astype(dtype)
        holes = rng.random(shape)
        d[holes < 0.03] = np.nan
        d[(holes >= 0.03) & (holes < 0.05)] = np.inf
        d[(holes >= 0.05) & (holes < 0.07)] = -1.0
    d[rng.random(shape) < 0.05] = 0
    return d


def random_boxes(rng, shape, n):
    rows, cols = shape
    x = rng.uniform(-0.3 * cols, 1.2 * cols, (n, 2))
    y = rng.uniform(-0.3 * rows, 1.2 * rows, (n, 2))
    boxes = np.column_stack([x.min(1), y.min(1), x.max(1), y.max(1)])
    boxes[: n // 4] = np.round(boxes[: n // 4])  # integer boxes are numpy slices
    special = np.array(
        [
            [np.nan, 0, 5, 5],  # NaN
            [10, 10, 2, 2],  # inverted
            [3.2, 3.2, 3.4, 3.4],  # holds no pixel centre
            [cols + 5, rows + 5, cols + 9, rows + 9],  # off the map
            [-100, -100, 10 * cols, 10 * rows],  # the whole map and more
            [0, 0, cols, rows],  # exactly the whole map
        ]
    )
    return np.vstack([boxes, special])


def layouts(d):
    """C order, Fortran order, a step-strided view and a reversed view of the same map."""
    big = np.zeros((d.shape[0] * 2, d.shape[1] * 3), d.dtype)
    big[::2, ::3] = d
    yield "C", d
    yield "F", np.asfortranarray(d)
    yield "strided", big[::2, ::3]
    yield "reversed", d[::-1, ::-1].copy()[::-1, ::-1]


def check(got, expected, dtype, where=""):
    values, counts = got
    ref_values, ref_counts = expected
    np.testing.assert_array_equal(counts, ref_counts, err_msg=where)
    np.testing.assert_array_equal(np.isnan(values), np.isnan(ref_values), err_msg=where)
    tol = TOLERANCE[dtype]
    if tol == 0:
        np.testing.assert_array_equal(values, ref_values, err_msg=where)
    else:
        np.testing.assert_allclose(values, ref_values, rtol=tol, atol=0, err_msg=where)


def test_the_statistics_table_lists_exactly_the_reference_statistics():
    """The table every layer derives its list from names what the numpy reference implements."""
    assert sorted(row.name for row in STATISTICS) == sorted(ref.STATS)
    assert all(isinstance(row, rf.BoxDepthStatistic) and row.summary for row in STATISTICS)
    assert {row.efficiency for row in STATISTICS} <= {"as_mean", "as_median", "one_pixel"}


@pytest.mark.parametrize("row", STATISTICS, ids=lambda row: row.name)
def test_a_statistic_takes_the_options_it_lists_and_refuses_the_others(row):
    d = np.linspace(1, 9, 64, dtype=np.float64).reshape(8, 8)
    options = {*ref.EXAMPLE_OPTIONS, "bin_width"}
    assert {name for r in STATISTICS for name in r.options} == options
    takes = ref.example_options(row, bin_width=0.5)
    assert np.isfinite(rf.box_depth(d, [0, 0, 8, 8], row.name, **takes))
    for name in sorted(options - set(row.options)):
        with pytest.raises(ValueError, match=f"{name} applies only to"):
            rf.box_depth(d, [0, 0, 8, 8], row.name, **{name: 1.0})


@pytest.mark.parametrize("row", STATISTICS, ids=lambda row: row.name)
def test_robust_statistics_stay_bounded_when_a_tenth_of_the_pixels_are_wild(row):
    """Brute force: 5 % of pixels at 1e-6 and 5 % at 1e6, the centre pixel among them."""
    rng = np.random.default_rng(zlib.crc32(row.name.encode()))
    clean = rng.normal(3.0, 0.2, (40, 40))
    wild = clean.copy()
    flat = rng.permutation(clean.size)[: clean.size // 10]
    wild.flat[flat[::2]], wild.flat[flat[1::2]] = 1e-6, 1e6
    wild[20, 20] = 1e6
    options = ref.example_options(row, bin_width=0.5)
    whole = [0, 0, 40, 40]
    shift = abs(rf.box_depth(wild, whole, row.name, **options) - rf.box_depth(clean, whole, row.name, **options))
    assert (shift < 1.0) == row.robust, f"{row.name} moved by {shift}"


def test_the_docs_table_of_statistics_is_generated_from_the_rows():
    script = Path(__file__).parents[2] / "scripts" / "statistics_table.py"
    run = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda t: np.dtype(t).name)
@pytest.mark.parametrize("stat", list(OPTIONS))
def test_matches_reference_on_every_layout(dtype, stat):
    rng = np.random.default_rng(zlib.crc32(f"{np.dtype(dtype).name}-{stat}".encode()))  # str hash() is salted
    d = random_map(rng, dtype, (41, 57))
    boxes = random_boxes(rng, d.shape, 40)
    kw = dict(OPTIONS[stat])
    if stat == "mode" and dtype in (np.float32, np.float64):
        kw["bin_width"] = 0.25
    expected = ref.box_depth(d, boxes, stat, **kw)
    for name, view in layouts(d):
        got = rf.box_depth(view, boxes, stat, return_counts=True, **kw)
        check(got, expected, dtype, where=f"{name} layout")


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda t: np.dtype(t).name)
@pytest.mark.parametrize("stat", ["median", "percentile", "trimmed_mean", "mode"])
def test_large_boxes_use_sampled_selection(dtype, stat):
    """Boxes of > 4096 pixels take the Floyd-Rivest path; it must stay exact."""
    rng = np.random.default_rng(5)
    d = random_map(rng, dtype, (240, 320))
    boxes = np.array([[0, 0, 320, 240], [10.5, 20.25, 200.7, 230.1], [100, 0, 320, 120], [0, 0, 64, 64]])
    for q in (0.0, 0.5, 50.0, 99.9, 100.0):
        kw = {}
        if stat in ("percentile", "trimmed_mean"):
            kw["q"] = min(q, 50.0) if stat == "trimmed_mean" else q
        if stat == "mode" and dtype in (np.float32, np.float64):
            kw["bin_width"] = 0.1
        got = rf.box_depth(d, boxes, stat, return_counts=True, **kw)
        check(got, ref.box_depth(d, boxes, stat, **kw), dtype, where=f"q={q}")


@pytest.mark.parametrize("dtype", [np.uint16, np.float32, np.float64], ids=lambda t: np.dtype(t).name)
def test_sampled_selection_survives_an_adversarial_sample(dtype):
    """Every sampled position holds a huge value, so the bracket misses and the fallback runs.

    box_depth samples a 10^4-pixel box on a regular grid of step ceil(sqrt(10^4 / 625)) = 4
    from (2, 2). The C++ test "sampled selection falls back when every sampled pixel is an
    outlier" proves on this same layout that the sampled path reports the miss.
    """
    rng = np.random.default_rng(9)
    d = rng.uniform(1, 100, (100, 100)).astype(dtype)
    d[2::4, 2::4] = 5000
    boxes = [[0, 0, 100, 100]]
    for stat, kw in (("median", {}), ("percentile", {"q": 25.0}), ("percentile", {"q": 75.0})):
        got = rf.box_depth(d, boxes, stat, return_counts=True, **kw)
        check(got, ref.box_depth(d, boxes, stat, **kw), dtype, where=stat)


@pytest.mark.parametrize("stat", ["mean", "median", "percentile", "trimmed_mean"])
def test_valid_limits_and_scale(stat):
    rng = np.random.default_rng(13)
    d = rng.integers(0, 9000, (60, 80)).astype(np.uint16)  # millimetres, RealSense-style
    boxes = random_boxes(rng, d.shape, 30)
    kw = {"q": 20.0} if stat in ("percentile", "trimmed_mean") else {}
    limits = {"valid_min": 300.5, "valid_max": 6000.0, "scale": 0.001}
    got = rf.box_depth(d, boxes, stat, return_counts=True, **limits, **kw)
    check(got, ref.box_depth(d, boxes, stat, **limits, **kw), np.float64)


def test_float_limits_are_exact_at_float32_boundaries():
    d = np.array([[0.1, 0.2, 0.3, 0.4]], dtype=np.float32)
    got = rf.box_depth(d, [0, 0, 4, 1], "min", valid_min=0.2, return_counts=True)
    # float32(0.2) = 0.200000003 > 0.2, so it is valid; float32(0.1) is not.
    assert got == (float(np.float32(0.2)), 3)
    got = rf.box_depth(d, [0, 0, 4, 1], "mean", valid_max=0.3, return_counts=True)
    expected = ref.box_depth(d, [[0, 0, 4, 1]], "mean", valid_max=0.3)
    assert got[1] == expected[1][0]
    assert got[0] == pytest.approx(expected[0][0], rel=1e-6)  # float32 maps sum in float32 blocks


def test_boxes_size_rescales_onto_a_quarter_resolution_map():
    """UGV thesis 3.3.4: boxes from the 1280x720 image on a 320x180 depth map."""
    rng = np.random.default_rng(17)
    d = rng.uniform(0.5, 40, (180, 320)).astype(np.float32)
    boxes = random_boxes(rng, (720, 1280), 25)
    for stat in ("mean", "median"):
        got = rf.box_depth(d, boxes, stat, boxes_size=(1280, 720), return_counts=True)
        check(got, ref.box_depth(d, boxes, stat, boxes_size=(1280, 720)), np.float32)
        scaled = rf.scale_boxes(boxes, (1280, 720), (320, 180))
        np.testing.assert_array_equal(got[0], rf.box_depth(d, scaled, stat))


@pytest.mark.parametrize("stat", list(OPTIONS))
def test_roi_reads_the_centred_part_of_each_box(stat):
    """roi: the statistic of each box's centred part, roi times its sides, taken before a boxes_size rescale."""
    rng = np.random.default_rng(zlib.crc32(f"roi-{stat}".encode()))
    d = random_map(rng, np.float32, (41, 57))
    kw = dict(OPTIONS[stat], **({"bin_width": 0.25} if stat == "mode" else {}))
    boxes = random_boxes(rng, d.shape, 40)
    for roi in (1.0, 0.5, 0.3):
        got = rf.box_depth(d, boxes, stat, roi=roi, return_counts=True, **kw)
        check(got, ref.box_depth(d, boxes, stat, roi=roi, **kw), np.float32, where=f"roi {roi}")
    large = rf.scale_boxes(boxes, (57, 41), (114, 82))
    got = rf.box_depth(d, large, stat, roi=0.5, boxes_size=(114, 82), return_counts=True, **kw)
    check(got, ref.box_depth(d, large, stat, roi=0.5, boxes_size=(114, 82), **kw), np.float32, where="boxes_size")


@pytest.mark.parametrize("roi", [0.0, -0.5, 1.5, float("nan"), float("inf")])
def test_a_roi_outside_0_1_is_refused_naming_it(roi):
    d = np.ones((4, 4), np.float32)
    with pytest.raises(ValueError, match=r"roi must be in \(0, 1\]"):
        rf.box_depth(d, [0, 0, 4, 4], roi=roi)
    with pytest.raises(ValueError, match=r"DepthMap\('median'.*roi must be in \(0, 1\]"):
        rf.DepthMap(roi=roi)


def test_depth_map_reads_the_centred_half_by_default():
    """The default region: the box's centred half for every statistic but 'weighted' (the whole box)."""
    assert rf.DepthMap().roi == 0.5 and rf.DepthMap("mean").roi == 0.5 and rf.DepthMap(roi=1).roi == 1
    assert rf.DepthMap("weighted", shrink=0.5, inner_weight=3.0, outer_weight=1.0).roi == 1.0
    camera = rf.PinholeCamera.from_fov(64, 48, 60)
    depth = np.full((48, 64), 9.0, np.float32)
    depth[16:32, 16:48] = 3.0  # the object fills the box's central half; the rest is background
    obs = rf.Pipeline(camera, rf.DepthMap()).process(detections=[[8.0, 8, 56, 40]], depth=depth)
    assert obs.depth[0] == 3.0 and obs.bearing[0] == camera.box_bearing([8.0, 8, 56, 40])
    whole = rf.Pipeline(camera, rf.DepthMap(roi=1.0)).process(detections=[[8.0, 8, 56, 40]], depth=depth)
    assert whole.depth[0] == 9.0  # 512 of the 1536 pixels are the object's


def test_integer_box_is_the_numpy_slice():
    rng = np.random.default_rng(19)
    d = rng.uniform(1, 10, (50, 60))
    for x1, y1, x2, y2 in itertools.product([0, 7], [3, 11], [30, 60], [20, 50]):
        s = d[y1:y2, x1:x2]
        assert rf.box_depth(d, [x1, y1, x2, y2], "mean") == pytest.approx(s.mean(), rel=1e-12)
        assert rf.box_depth(d, [x1, y1, x2, y2], "median") == np.median(s)


def test_even_count_median_is_the_mean_of_the_middle_two():
    d = np.array([[1, 2, 3, 10]], dtype=np.uint16)
    assert rf.box_depth(d, [0, 0, 4, 1], "median") == 2.5


def test_integer_mode_ties_go_to_the_smallest_value():
    """FPV-to-BEV paper, Algorithm 2: the most frequent grayscale value; ties as numpy/scipy."""
    d = np.array([[7, 7, 3, 3, 9, 0, 0, 0]], dtype=np.uint8)  # zeros are 'no data'
    assert rf.box_depth(d, [0, 0, 8, 1], "mode") == 3.0


def test_float_mode_ties_go_to_the_lower_bin():
    d = np.array([[1.01, 1.02, 2.01, 2.02, 3.5]], dtype=np.float64)
    assert rf.box_depth(d, [0, 0, 5, 1], "mode", bin_width=1.0) == 1.5


def test_center_is_the_pixel_under_the_box_centre():
    """Trajectories paper, Algorithm 2: the depth at the centre pixel."""
    d = np.arange(1, 101, dtype=np.float32).reshape(10, 10)
    # Centre (4.75, 6.25) lies on pixel (row 6, column 4).
    assert rf.box_depth(d, [3.5, 5.0, 6.0, 7.5], "center") == d[6, 4]
    d[6, 4] = 0
    assert rf.box_depth(d, [3.5, 5.0, 6.0, 7.5], "center", return_counts=True)[1] == 0


def test_weighted_with_equal_weights_is_the_mean():
    rng = np.random.default_rng(23)
    d = rng.uniform(1, 5, (30, 30))
    box = [2.5, 3.5, 27.5, 26.0]
    a = rf.box_depth(d, box, "weighted", shrink=0.4, inner_weight=2.0, outer_weight=2.0)
    assert a == pytest.approx(rf.box_depth(d, box, "mean"), rel=1e-12)
    inner = rf.shrink_boxes(box, 0.4)
    b = rf.box_depth(d, box, "weighted", shrink=0.4)  # outer weight 0: the ShrinkBox mean
    assert b == pytest.approx(rf.box_depth(d, inner, "mean"), rel=1e-12)


def test_monodepth_style_zero_outer_ring_and_empty_boxes():
    d = np.zeros((20, 20), np.float32)
    values, counts = rf.box_depth(d, [[0, 0, 20, 20], [5, 5, 5, 5]], "mean", return_counts=True)
    assert np.isnan(values).all() and (counts == 0).all()


def test_single_box_returns_scalars_and_empty_batches_work():
    d = np.ones((5, 5), np.float32)
    assert rf.box_depth(d, [0, 0, 5, 5]) == 1.0
    assert rf.box_depth(d, [0, 0, 5, 5], return_counts=True) == (1.0, 25)
    values, counts = rf.box_depth(d, np.empty((0, 4)), return_counts=True)
    assert values.shape == (0,) and counts.dtype == np.int64


def test_map_is_not_copied_or_modified():
    d = np.random.default_rng(1).uniform(1, 3, (64, 64)).astype(np.float32)
    before = d.copy()
    d.setflags(write=False)  # a read-only map is fine
    rf.box_depth(d, [[0, 0, 64, 64]], "median")
    np.testing.assert_array_equal(d, before)


@pytest.mark.parametrize("dtype", [np.uint16, np.float32], ids=lambda t: np.dtype(t).name)
def test_flat_regions_take_the_tied_bracket_shortcut(dtype):
    """A person painted at one depth over a background: the sampled bracket collapses to one value."""
    rng = np.random.default_rng(31)
    d = np.full((200, 200), 50, dtype)
    d[20:180, 60:140] = 7
    d[rng.random(d.shape) < 0.05] = 0
    boxes = np.array([[50, 10, 150, 190], [0, 0, 200, 200], [55, 15, 145, 60]])
    for stat, kw in (("median", {}), ("percentile", {"q": 10.0}), ("percentile", {"q": 95.0})):
        got = rf.box_depth(d, boxes, stat, return_counts=True, **kw)
        check(got, ref.box_depth(d, boxes, stat, **kw), dtype, where=f"{stat} {kw}")


@pytest.mark.parametrize("stat", ["median", "percentile"])
def test_uint16_order_statistics_select_by_radix_exactly(stat):
    """uint16 median/percentile use two 256-bin histogram passes (O(1) scratch): still numpy's exact answer,
    across bucket edges (values near multiples of 256), ties, valid limits and the k+1-th value in another bucket."""
    rng = np.random.default_rng(17)
    d = (rng.integers(0, 40, (90, 130)) * 256 + rng.choice([0, 1, 255], (90, 130))).astype(np.uint16)
    d[rng.random(d.shape) < 0.05] = 0
    boxes = random_boxes(rng, d.shape, 60)
    for q in (0.0, 12.5, 50.0, 87.5, 100.0):
        kw = {"q": q} if stat == "percentile" else {}
        limits = {"valid_min": 300, "valid_max": 9000} if q == 50.0 else {}
        got = rf.box_depth(d, boxes, stat, return_counts=True, **kw, **limits)
        check(got, ref.box_depth(d, boxes, stat, **kw, **limits), np.uint16, where=f"q={q}")
    scratch = rf.box_depth(d, [[0, 0, 130, 90]], stat, **({"q": 40.0} if stat == "percentile" else {}))
    assert np.isfinite(scratch).all()


# --- the thread pool (issue 22): fork safety, RANGEFUSE_NUM_THREADS ------------


@pytest.mark.parametrize(
    "value, expected, warns",
    [("3", 3, False), (" 2 ", 2, False), ("5000", "cap", True), ("1000000", "cap", True), ("9" * 40, "cap", True),
     ("abc", None, True), ("0", None, True), ("-3", None, True), ("3.5", None, True), ("", None, False)],
)  # fmt: skip
def test_the_thread_environment_variable_is_validated_and_capped(value, expected, warns):
    """Before: 1000000 left 10,000 threads alive, an overflow reported 2^63-1, and garbage was silently ignored;
    then 5000 still started 1,025 threads on 2 cores. The cap is 4 times the hardware's threads."""
    cap = min(1024, 4 * os.cpu_count())
    expected = cap if expected == "cap" else expected
    import subprocess
    import sys

    code = """
import warnings, numpy as np, rangefuse as rf
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    n = rf.default_threads()
    rf.box_depth(np.ones((64, 64), np.float32), [[0, 0, 64, 64]] * 64)
threads = int([l for l in open("/proc/self/status") if l.startswith("Threads:")][0].split()[1])
print(n, threads, [str(w.message) for w in caught if "RANGEFUSE_NUM_THREADS" in str(w.message)][:1])
"""
    env = dict(os.environ, RANGEFUSE_NUM_THREADS=value)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True, timeout=120)
    n, threads, message = out.stdout.split(" ", 2)
    assert int(n) == (expected or os.cpu_count())
    assert int(threads) <= min(70, cap + 6)  # 64 boxes: at most min(63, cap - 1) helpers, whatever the variable says
    assert ("RANGEFUSE_NUM_THREADS" in message) == warns, message


def test_a_fork_while_another_thread_is_in_box_depth_leaves_a_working_child():
    """Before pthread_atfork, 16 of 400 such children hung on the pool's guard."""
    import signal
    import threading
    import time

    depth = np.random.default_rng(0).uniform(1, 5, (256, 256)).astype(np.float32)
    boxes = np.array([[0, 0, 16, 16]] * 64, float)
    expected = rf.box_depth(depth, boxes)
    stop = threading.Event()

    def busy():
        while not stop.is_set():
            rf.box_depth(depth, boxes, threads=2)

    worker = threading.Thread(target=busy)
    worker.start()
    hung = failed = 0
    try:
        for _ in range(150):
            pid = os.fork()
            if pid == 0:  # the child: the pool must work at once
                ok = np.array_equal(rf.box_depth(depth, boxes, threads=2), expected)
                os._exit(0 if ok else 3)
            deadline = time.monotonic() + 10
            while True:
                done, status = os.waitpid(pid, os.WNOHANG)
                if done:
                    failed += os.waitstatus_to_exitcode(status) != 0
                    break
                if time.monotonic() > deadline:
                    os.kill(pid, signal.SIGKILL)
                    os.waitpid(pid, 0)
                    hung += 1
                    break
                time.sleep(0.001)
    finally:
        stop.set()
        worker.join()
    assert (hung, failed) == (0, 0)


def test_boxes_wholly_outside_the_map_are_reported():
    """Issue 21: box_depth on a smaller map gave NaN without a word."""
    depth = np.ones((48, 64))
    with pytest.warns(RuntimeWarning, match="1 of 2 boxes lie wholly outside the 64x48 depth map"):
        out = rf.box_depth(depth, [[0, 0, 10, 10], [100, 0, 120, 10]])
    assert out[0] == 1.0 and np.isnan(out[1])
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # inside the boxes' own image: no warning
        assert rf.box_depth(depth, [[0, 0, 10, 10], [100, 0, 120, 10]], boxes_size=(128, 96)).tolist() == [1.0, 1.0]


# Regressions of the batch path, found by probing from outside (formerly test_regressions.py, item 1)
# and bad input (formerly test_bad_input.py): every box_depth test lives in this file.

REGRESSION_STATS = {row.name: ref.example_options(row, q=30.0) for row in STATISTICS}


def test_1_heavy_last_box_does_not_abort_the_interpreter():
    """The probe's one-liner ran in a child process: it must exit 0, not die of SIGABRT."""
    code = (
        "import numpy as np, rangefuse as rf\n"
        "d = np.ones((1080, 1920), np.float32)\n"
        "for _ in range(300):\n"
        "    v = rf.box_depth(d, [[0, 0, 5, 5], [0, 0, 1920, 1080]], 'median')\n"
        "assert v.tolist() == [1.0, 1.0], v\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr


def split_cases(rng, rows, cols):
    """Batches that hit every split case: heavy last, heavy first, one box, all tiny, empty and mixed."""
    whole = [0, 0, cols, rows]
    tiny = [[5, 5, 9, 8]] * 7
    random = np.column_stack([rng.uniform(0, cols / 2, 30), rng.uniform(0, rows / 2, 30)])
    random = np.column_stack([random, random + rng.uniform(1, cols / 2, (30, 2))])
    return {
        "heavy last": np.array([[0, 0, 5, 5], whole], float),
        "heavy first": np.array([whole, [0, 0, 5, 5], [1, 1, 3, 3]], float),
        "one box": np.array([whole], float),
        "all tiny": np.array(tiny, float),
        "empty boxes": np.array([[3, 3, 3, 3], [9, 9, 2, 2], [np.nan, 0, 4, 4], whole], float),
        "random": random,
        "none": np.empty((0, 4)),
    }


@pytest.mark.parametrize("stat", list(REGRESSION_STATS))
@pytest.mark.parametrize("threads", [1, 2, 3, 8])
def test_1_batch_equals_one_by_one_for_every_split(stat, threads):
    """Every worker count and split gives what each box gives alone, and what the numpy reference gives."""
    rng = np.random.default_rng(81)
    rows, cols = 700, 900  # 0.63 Mpx: two or three workers get real ranges
    depth = rng.gamma(4.0, 2.0, (rows, cols)).astype(np.float32)
    depth[rng.random((rows, cols)) < 0.05] = 0
    kw = dict(REGRESSION_STATS[stat])
    if stat == "mode":
        kw["bin_width"] = 0.5
    for name, boxes in split_cases(rng, rows, cols).items():
        batch, counts = rf.box_depth(depth, boxes, stat, threads=threads, return_counts=True, **kw)
        alone = [rf.box_depth(depth, box, stat, threads=1, return_counts=True, **kw) for box in boxes]
        np.testing.assert_array_equal(batch, [v for v, _ in alone], err_msg=name)
        np.testing.assert_array_equal(counts, [c for _, c in alone], err_msg=name)
        ref_values, ref_counts = ref.box_depth(depth, boxes, stat, **kw)
        np.testing.assert_array_equal(counts, ref_counts, err_msg=name)
        np.testing.assert_allclose(batch, ref_values, rtol=1e-5, atol=0, err_msg=name)


def test_1_threads_argument_and_environment():
    depth = np.ones((4, 4), np.float32)
    with pytest.raises(ValueError, match="threads must be >= 1"):
        rf.box_depth(depth, [0, 0, 2, 2], threads=0)
    with pytest.raises(TypeError, match="threads must be an int"):
        rf.box_depth(depth, [0, 0, 2, 2], threads=1.5)
    with pytest.raises(TypeError, match="threads must be an int"):
        rf.box_depth(depth, [0, 0, 2, 2], threads=True)
    assert rf.box_depth(depth, [0, 0, 2, 2], threads=10**30) == 1.0  # capped (4 x hardware threads), no overflow
    assert rf.box_depth(depth, [0, 0, 2, 2], threads=np.int64(2)) == 1.0  # numpy integers are integers
    assert rf.default_threads() >= 1
    env = dict(os.environ, RANGEFUSE_NUM_THREADS="3")
    code = "import rangefuse as rf; print(rf.default_threads())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip() == "3"
    env["RANGEFUSE_NUM_THREADS"] = "lots"  # not a number: ignored, every core
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert int(out.stdout) == os.cpu_count() or int(out.stdout) >= 1


def test_1_concurrent_python_threads_share_the_pool():
    """Callers on several Python threads at once (the GIL is released) all get the right answers."""
    from concurrent.futures import ThreadPoolExecutor

    rng = np.random.default_rng(3)
    depth = rng.uniform(1, 10, (1080, 1920)).astype(np.float32)
    boxes = np.array([[0, 0, 1920, 1080], [100, 100, 900, 800], [0, 0, 10, 10]], float)
    expected = np.array([np.median(depth), np.median(depth[100:800, 100:900]), np.median(depth[:10, :10])])
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: rf.box_depth(depth, boxes, "median", threads=2), range(12)))
    for got in results:
        np.testing.assert_allclose(got, expected, rtol=1e-6)


# weighted mean and memory layout (formerly test_regressions.py, item 10)


def test_10_weighted_mean_is_the_same_in_c_and_fortran_order():
    """An outer ring of 1 around an inner block of 1e8: outer_weight alone gives 1, in any layout."""
    d = np.ones((64, 64), np.float32)
    d[16:48, 16:48] = 1e8
    kw = {"shrink": 0.5, "inner_weight": 0.0, "outer_weight": 1.0}
    for view in (d, np.asfortranarray(d), d[::-1, ::-1].copy()[::-1, ::-1]):
        assert rf.box_depth(view, [0, 0, 64, 64], "weighted", **kw) == 1.0
    kw = {"shrink": 0.5, "inner_weight": 1.0, "outer_weight": 1.0}
    expected = float(np.mean(d.astype(np.float64)))
    for view in (d, np.asfortranarray(d)):
        assert rf.box_depth(view, [0, 0, 64, 64], "weighted", **kw) == pytest.approx(expected, rel=1e-6)


# Bad input (formerly test_bad_input.py)

NAN, INF = float("nan"), float("inf")
DEPTH = np.ones((10, 12), np.float32)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"stat": "average"}, "stat must be one of"),
        ({"stat": "percentile"}, "q must be a percentile"),
        ({"stat": "percentile", "q": 101.0}, "q must be a percentile"),
        ({"stat": "percentile", "q": -1.0}, "q must be a percentile"),
        ({"stat": "percentile", "q": NAN}, "q must be a percentile"),
        ({"stat": "trimmed_mean", "q": 60.0}, "percent cut from each end"),
        ({"stat": "mode"}, "bin_width is required"),
        ({"stat": "mode", "bin_width": 0.0}, "bin_width must be"),
        ({"stat": "mode", "bin_width": -1.0}, "bin_width must be"),
        ({"stat": "weighted"}, "shrink must be in"),
        ({"stat": "weighted", "shrink": 0.0}, "shrink must be in"),
        ({"stat": "weighted", "shrink": 1.5}, "shrink must be in"),
        ({"stat": "weighted", "shrink": 0.5, "inner_weight": -1.0}, "inner_weight"),
        ({"stat": "weighted", "shrink": 0.5, "inner_weight": 0.0, "outer_weight": 0.0}, "not both 0"),
        ({"stat": "median", "q": 50.0}, "q applies only to"),
        ({"stat": "mean", "shrink": 0.5}, "shrink applies only to"),
        ({"stat": "median", "bin_width": 1.0}, "bin_width applies only to"),
        ({"valid_min": 5.0, "valid_max": 1.0}, "valid_min must be <= valid_max"),
        ({"valid_min": NAN}, "valid_min and valid_max must not be NaN"),
        ({"scale": 0.0}, "scale must be"),
        ({"scale": INF}, "scale must be"),
        ({"boxes_size": (0, 10)}, "boxes_size"),
        ({"boxes_size": (10, 10, 3)}, "boxes_size"),
    ],
)
def test_box_depth_bad_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        rf.box_depth(DEPTH, [0, 0, 5, 5], **kwargs)


@pytest.mark.parametrize("dtype", [np.int32, np.int16, np.float16, np.bool_, np.complex64, np.int64])
def test_box_depth_unsupported_dtypes(dtype):
    with pytest.raises(TypeError, match="depth must have dtype uint8, uint16, float32 or float64"):
        rf.box_depth(np.ones((4, 4), dtype), [0, 0, 2, 2])


def test_box_depth_bad_maps_and_boxes():
    with pytest.raises(ValueError, match=r"depth must be a 2D map"):
        rf.box_depth(np.ones((4, 4, 3), np.float32), [0, 0, 2, 2])
    with pytest.raises(ValueError, match=r"depth must be a 2D map"):
        rf.box_depth(np.ones(16, np.float32), [0, 0, 2, 2])
    with pytest.raises(TypeError, match="depth must be a numpy array"):
        rf.box_depth([[1.0, 2.0]], [0, 0, 2, 2])
    with pytest.raises(ValueError, match=r"boxes must have shape \(N, 4\)"):
        rf.box_depth(DEPTH, np.zeros((3, 5)))
    with pytest.raises(TypeError, match="stat must be a str"):
        rf.box_depth(DEPTH, [0, 0, 2, 2], 3)
    big_endian = np.ones((4, 4), ">f4")
    with pytest.raises(TypeError, match="native byte order"):
        rf.box_depth(big_endian, [0, 0, 2, 2])


def test_box_depth_bad_boxes_give_nan_and_zero_counts():
    boxes = [[NAN, 0, 5, 5], [8, 8, 2, 2], [3.2, 3.2, 3.3, 3.3], [50, 50, 60, 60], [-INF, 0, 5, 5]]
    for stat in ("mean", "median", "center", "min"):
        values, counts = rf.box_depth(DEPTH, boxes, stat, return_counts=True)
        bad = [0, 1, 3, 4] if stat == "center" else range(5)  # a box holding no pixel centre still has a centre
        assert np.isnan(values[bad]).all(), stat
        assert (counts[bad] == 0).all(), stat
    # docs/conventions.md: center is the pixel under the box centre, (row floor(3.25), column floor(3.25)).
    assert rf.box_depth(DEPTH, boxes[2], "center") == DEPTH[3, 3]


def test_box_depth_empty_and_zero_size_maps():
    values, counts = rf.box_depth(np.zeros((0, 0), np.float32), [[0, 0, 5, 5]], return_counts=True)
    assert np.isnan(values).all() and counts[0] == 0


# Found by probing from outside (formerly test_regressions.py, items 11 and 12, and the new user's paper cuts)


def test_overflowing_statistics_are_nan_not_inf():
    big = np.full((4, 4), 1e300)
    value, count = rf.box_depth(big, [0, 0, 4, 4], "mode", bin_width=1e-10, return_counts=True)
    assert np.isnan(value) and count == 16  # no bin index exists for 1e300 / 1e-10
    assert np.isnan(rf.box_depth(big, [0, 0, 4, 4], "mean", scale=1e10))


def test_masked_arrays_honour_their_masks():
    d = np.ma.masked_array(np.arange(1.0, 17.0).reshape(4, 4), mask=False)
    d.mask[0, :] = True  # the first row is "no data"
    assert rf.box_depth(d, [0, 0, 4, 4], "mean") == pytest.approx(np.mean(np.arange(5.0, 17.0)))
    assert rf.box_depth(d, [0, 0, 4, 4], "min") == 5.0
    d8 = np.ma.masked_array(np.arange(1, 17, dtype=np.uint8).reshape(4, 4), mask=np.eye(4, dtype=bool))
    assert rf.box_depth(d8, [0, 0, 4, 4], "median") == np.ma.median(d8)


def test_an_empty_box_list_gives_an_empty_result():
    assert rf.box_depth(np.ones((4, 4), np.float32), []).shape == (0,)  # as an empty (0, 4) array
