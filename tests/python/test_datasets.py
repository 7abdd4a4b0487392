"""rf.datasets.opencv_sample finds files the way cv2.samples.findFile does."""

import pytest
from conftest import require_or_skip

import rangefuse as rf


def test_env_path_comes_first(tmp_path, monkeypatch):
    (tmp_path / "vtest.avi").write_bytes(b"not really a video")
    monkeypatch.setenv("OPENCV_SAMPLES_DATA_PATH", str(tmp_path))
    assert rf.datasets.opencv_sample("vtest.avi") == str(tmp_path / "vtest.avi")


def test_missing_sample_says_how_to_install(monkeypatch, tmp_path):
    monkeypatch.setenv("OPENCV_SAMPLES_DATA_PATH", str(tmp_path))
    with pytest.raises(FileNotFoundError, match="apt-get install opencv-doc"):
        rf.datasets.opencv_sample("no_such_sample_file.png")


def test_debian_location(monkeypatch):
    monkeypatch.delenv("OPENCV_SAMPLES_DATA_PATH", raising=False)
    try:
        path = rf.datasets.opencv_sample("aloeGT.png")
    except FileNotFoundError:
        require_or_skip(False, "opencv-doc is not installed")
    assert path.endswith("aloeGT.png")


@pytest.mark.parametrize("name", ["/etc/passwd", "../../../../etc/passwd", "data/vtest.avi", "..", "", 5])
def test_a_sample_name_that_is_a_path_is_refused(name, monkeypatch, tmp_path):
    """Before: rf.datasets.opencv_sample('/etc/passwd') returned '/etc/passwd' (os.path.join drops the folder)."""
    monkeypatch.setenv("OPENCV_SAMPLES_DATA_PATH", str(tmp_path))
    with pytest.raises(ValueError, match="file name of an OpenCV sample"):
        rf.datasets.opencv_sample(name)


def test_students003_is_the_checksummed_ucy_file_at_2_5_hz():
    """The reference is the file's SHA256 shipped beside it and the source's description (17,953 rows, frames
    stepping by 10 at 25 fps)."""
    import hashlib
    from importlib import resources

    import numpy as np

    folder = resources.files("rangefuse").joinpath("data/eth_ucy")
    digest = hashlib.sha256(folder.joinpath("students003.txt").read_bytes()).hexdigest()
    assert digest == folder.joinpath("SHA256").read_text().split()[0]
    data = rf.datasets.students003()
    assert len(data.frame) == 17_953 and data.rate == 2.5
    steps = np.diff(np.unique(data.frame))
    assert (steps % 10 == 0).all() and np.median(steps) == 10
    one = data.person == data.person[0]
    speeds = np.hypot(*np.diff(data.xy[one], axis=0).T) * data.rate
    assert 0.2 < np.median(speeds) < 2.5  # a walking pace, m/s
