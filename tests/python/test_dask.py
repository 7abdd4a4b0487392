"""rf.batch and examples/dask_dataset.py: many sequences, one tracker each, the same rows however they run."""

import pathlib
import runpy
import subprocess
import sys

import numpy as np
import pytest
from conftest import require_module, require_or_skip

import rangefuse as rf

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "dask_dataset.py"
JOBS = [rf.batch.SyntheticJob(seed, frames=12, people=4) for seed in range(3)]


def test_a_synthetic_sequence_is_ranged_and_tracked_against_its_truth():
    """The reference is the job's own walkers: DepthMap's median on the rendered map recovers their depth."""
    result = rf.batch.run_job(JOBS[0])
    truth = rf.batch.walkers(JOBS[0])
    assert result.frames == 12 and result.rows.shape == (12 * 4, 5) and result.error is None
    frame, track = result.rows[:, 0].astype(int), result.rows[:, 2]
    ground = truth[frame, np.arange(len(frame)) % 4]
    x_error = np.abs(result.rows[:, 3] - ground[:, 0]) / ground[:, 0]
    assert np.nanmedian(x_error) < 0.02  # 2 % depth noise, median over the box's centred half
    assert (track[frame >= 3] >= 0).mean() > 0.9  # tracked after n_init frames


def test_a_local_cluster_gives_exactly_the_serial_rows():
    require_module("dask.distributed")
    serial, _ = rf.batch.run(JOBS, workers=0)
    distributed, _ = rf.batch.run(JOBS, workers=2)
    assert [r.name for r in distributed] == [r.name for r in serial]
    for a, b in zip(distributed, serial):
        np.testing.assert_array_equal(a.rows, b.rows)
        assert a.tracks == b.tracks


def test_bad_workers_and_jobs_are_clear_errors():
    with pytest.raises(ValueError, match="workers must be"):
        rf.batch.run(JOBS, workers=-1)
    with pytest.raises(TypeError, match="VideoJob or SyntheticJob"):
        rf.batch.run_job("video.avi")


def test_a_video_that_fails_costs_its_own_result_only(tmp_path):
    (tmp_path / "empty.avi").write_bytes(b"")
    results, _ = rf.batch.run([rf.batch.VideoJob(str(tmp_path / "empty.avi")), JOBS[0]], workers=0)
    assert results[0].error and results[1].error is None and results[1].frames == 12


def test_the_batch_command_runs_videos_and_compares_with_serial(tmp_path):
    require_module("dask.distributed")
    require_module("cv2")
    try:
        vtest = rf.datasets.opencv_sample("vtest.avi")
    except FileNotFoundError as error:
        require_or_skip(False, str(error))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "rangefuse", "batch", vtest, "--synthetic", "1", "--frames", "6",
                           "--workers", "2", "--serial", "--out", str(out)], capture_output=True, text=True,
                          timeout=600)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "vtest.avi: 6 frames" in proc.stdout and "the same rows: True" in proc.stdout, proc.stdout
    assert (out / "vtest" / "observations.csv").exists()


def test_the_example_prints_serial_and_distributed_times():
    require_module("dask.distributed")
    example = runpy.run_path(str(EXAMPLE))
    assert example["main"](["--sequences", "2", "--frames", "8", "--workers", "2"]) == 0
