"""rangefuse video on the first 40 frames of OpenCV's vtest.avi (Debian opencv-doc)."""

import csv
import subprocess
import sys

import numpy as np
import pytest
from conftest import require_or_skip

import rangefuse as rf


@pytest.fixture(scope="module")
def vtest():
    try:
        import cv2

        has_hog = hasattr(cv2, "HOGDescriptor")
    except ImportError:
        has_hog = False
    require_or_skip(has_hog, "opencv-python-headless < 5 (with the HOG detector) is not installed")
    try:
        return rf.datasets.opencv_sample("vtest.avi")
    except FileNotFoundError as error:
        require_or_skip(False, str(error))


def run(*args):
    return subprocess.run([sys.executable, "-m", "rangefuse", *args], capture_output=True, text=True, timeout=600)


def test_video_on_vtest(vtest, tmp_path):
    proc = run("video", vtest, "--frames", "40", "--hfov-deg", "60", "--person-height", "1.7",
               "--out", str(tmp_path), "--quiet")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    with open(tmp_path / "observations.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert rows and set(rows[0]) == {"frame", "t", "track_id", "bearing", "range", "x", "y"}
    frames = {int(r["frame"]) for r in rows}
    assert frames <= set(range(40)) and len(frames) > 30
    ranges = np.array([float(r["range"]) for r in rows])
    # vtest.avi is 768x576; a 1.7 m person filling 130-380 px of a 60 deg view is 3-15 m away.
    assert np.all((ranges > 2) & (ranges < 25))
    bearings = np.array([float(r["bearing"]) for r in rows])
    assert np.all(np.abs(bearings) <= np.radians(30) + 1e-9)
    with open(tmp_path / "trajectories.csv") as handle:
        trajectories = list(csv.DictReader(handle))
    track_ids = {int(r["track_id"]) for r in trajectories}
    assert len(track_ids) >= 3  # several pedestrians are tracked
    assert any(r["x_smooth"] != "nan" for r in trajectories)
    assert (tmp_path / "bev.png").read_bytes()[:4] == b"\x89PNG"


def test_video_bad_input_exits_2(tmp_path):
    for args, message in (
        (("video", str(tmp_path / "missing.avi")), "no such file"),
        (("video", __file__), "cannot open"),
        (("video", __file__, "--hfov-deg", "180"), "--hfov-deg"),
        (("video", __file__, "--hfov-deg", "abc"), "--hfov-deg"),
        (("video", __file__, "--frames", "0"), "--frames"),
    ):
        proc = run(*args)
        assert proc.returncode == 2, args
        assert message in proc.stderr and "Traceback" not in proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1
