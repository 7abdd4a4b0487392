"""box_depth's kernel builds (portable, AVX2, AVX-512; rf.isa()) give the same answers.

Every build this CPU runs is compared with the portable one and with numpy on
seeded noisy maps large enough for the sampled selection, its refinement and
the compress-store partition passes, in every dtype and layout, on 1 and 2
threads.
"""

import os
import platform
import subprocess
import sys

import numpy as np
import pytest
from box_depth_reference import example_options

import rangefuse as rf

# every statistic, the 90th percentile for the numpy check below
STATS = {row.name: example_options(row) for row in rf.box_depth_statistics()} | {"percentile": {"q": 90.0}}


def cpu_flags() -> set[str]:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


@pytest.fixture(autouse=True)
def restore_isa():
    chosen = rf.isa()
    yield
    rf.set_isa(chosen)


def noisy_map(rng, dtype, shape=(600, 800)):
    """Depth-like: a slanted floor of gamma noise with 5 % holes (and NaN for floats)."""
    rows = np.arange(shape[0])[:, None]
    depth = 2.0 + rows / shape[0] * 8.0 + rng.gamma(4.0, 0.25, shape)
    if dtype == np.uint8:
        d = np.clip(depth * 20, 0, 255).astype(np.uint8)
    elif dtype == np.uint16:
        d = (depth * 1000).astype(np.uint16)
    else:
        d = depth.astype(dtype)
        d[rng.random(shape) < 0.01] = np.nan
    d[rng.random(shape) < 0.05] = 0
    return d


def random_boxes(rng, shape, n=40):
    h, w = shape
    x1 = rng.uniform(-20, w * 0.7, n)
    y1 = rng.uniform(-20, h * 0.7, n)
    bw = rng.uniform(2, w * 0.8, n)
    bh = rng.uniform(2, h * 0.8, n)
    boxes = np.column_stack([x1, y1, x1 + bw, y1 + bh])
    boxes[0] = [0, 0, w, h]  # the whole map: the refinement runs on it
    return boxes


def numpy_order(depth, boxes, reduce):
    out = np.full(len(boxes), np.nan)
    for i, (x1, y1, x2, y2) in enumerate(boxes):
        # pixel centres in [x1, x2): columns ceil(x1 - 0.5) .. ceil(x2 - 0.5)
        c1, c2 = (int(np.clip(np.ceil(v - 0.5), 0, depth.shape[1])) for v in (x1, x2))
        r1, r2 = (int(np.clip(np.ceil(v - 0.5), 0, depth.shape[0])) for v in (y1, y2))
        region = depth[r1:r2, c1:c2].astype(np.float64)
        valid = region[np.isfinite(region) & (region > 0)]
        if valid.size:
            out[i] = reduce(valid)
    return out


def test_the_module_builds_every_kernel_this_cpu_runs():
    isas = rf.available_isas()
    assert isas[0] == "baseline" and rf.isa() == isas[-1]
    if platform.machine() in ("x86_64", "AMD64"):
        flags = cpu_flags()
        if {"avx2", "fma", "bmi2"} <= flags:
            assert "avx2" in isas
        if {"avx512f", "avx512bw", "avx512vl", "avx512dq"} <= flags:
            assert "avx512" in isas


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32, np.float64])
def test_every_kernel_build_equals_the_portable_one_and_numpy(dtype):
    rng = np.random.default_rng(1234 + np.dtype(dtype).itemsize)
    depth = noisy_map(rng, dtype)
    boxes = random_boxes(rng, depth.shape)
    layouts = {"contiguous": depth, "flipped": depth[::-1], "strided": np.repeat(depth, 2, axis=1)[:, ::2]}
    for layout, d in layouts.items():
        rf.set_isa("baseline")
        stats = dict(STATS, mode={"bin_width": 0.05} if np.dtype(dtype).kind == "f" else {})
        portable = {stat: rf.box_depth(d, boxes, stat, return_counts=True, **kw) for stat, kw in stats.items()}
        assert np.array_equal(portable["median"][0], numpy_order(d, boxes, np.median), equal_nan=True), layout
        assert np.array_equal(
            portable["percentile"][0], numpy_order(d, boxes, lambda v: np.percentile(v, 90.0)), equal_nan=True
        ), layout
        for isa in rf.available_isas():
            rf.set_isa(isa)
            for stat, kw in stats.items():
                for threads in (1, 2):
                    values, counts = rf.box_depth(d, boxes, stat, return_counts=True, threads=threads, **kw)
                    np.testing.assert_array_equal(counts, portable[stat][1], err_msg=f"{isa} {stat} {layout}")
                    # bit for bit: the builds share the code and its rounding (no FMA contraction)
                    np.testing.assert_array_equal(values, portable[stat][0], err_msg=f"{isa} {stat} {layout}")


def test_set_isa_refuses_unknown_names():
    with pytest.raises(ValueError, match="isa must be one of 'baseline'"):
        rf.set_isa("neon")


def test_rangefuse_isa_pins_the_kernels_at_import():
    env = dict(os.environ, RANGEFUSE_ISA="baseline")
    code = "import rangefuse as rf; print(rf.isa())"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "baseline"
    env["RANGEFUSE_ISA"] = "vax"
    bad = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert bad.returncode != 0 and "isa must be one of" in bad.stderr


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_maps_of_few_distinct_values_select_exactly_in_every_build(dtype):
    # A flat scene (a wall, a person at one depth): the bracket around the median
    # holds two values and cannot narrow; the selection must still end, exactly.
    rng = np.random.default_rng(3)
    for levels in ([3.0, 5.0], [3.0, 4.0, 5.0]):
        depth = rng.choice(np.array(levels, dtype=dtype), size=(400, 500))
        boxes = np.array([[0, 0, 500, 400], [10, 20, 300, 390]], float)
        want = numpy_order(depth, boxes, np.median)
        for isa in rf.available_isas():
            rf.set_isa(isa)
            np.testing.assert_array_equal(rf.box_depth(depth, boxes, "median"), want, err_msg=isa)
