"""rangefuse video on the first 40 frames of OpenCV's vtest.avi (Debian opencv-doc)."""

import csv
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest
from conftest import require_module, require_or_skip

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
    assert rows and set(rows[0]) == {"frame", "t", "track_id", "state", "bearing", "range", "x", "y"}
    states = {r["state"] for r in rows}
    assert "confirmed" in states and states <= {"tentative", "confirmed", "coasting"}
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


def test_video_with_a_camera_file_and_a_mount(vtest, tmp_path):
    """--camera reads a calibration; --mount-height ranges by the ground plane; the summary says what it assumed."""
    ros_yaml = tmp_path / "camera.yaml"
    ros_yaml.write_text(
        "image_width: 768\nimage_height: 576\ncamera_name: vtest\n"
        "camera_matrix: {rows: 3, cols: 3, data: [600.0, 0, 383.5, 0, 600.0, 287.5, 0, 0, 1]}\n"
        "distortion_model: plumb_bob\ndistortion_coefficients: {rows: 1, cols: 5, data: [-0.05, 0.01, 0, 0, 0]}\n"
    )
    proc = run("video", vtest, "--frames", "10", "--camera", str(ros_yaml), "--mount-height", "6",
               "--pitch-deg", "30", "--out", str(tmp_path / "out"), "--quiet")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "assuming" not in proc.stdout  # every assumption was given
    plain = run("video", vtest, "--frames", "3", "--out", str(tmp_path / "plain"), "--quiet")
    assert "ideal pinhole with a 60 deg horizontal FOV (no --camera)" in plain.stdout
    assert "a level camera (no --pitch-deg)" in plain.stdout
    bad = run("video", vtest, "--camera", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "x"))
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "no such camera file" in bad.stderr
    steep = run("video", vtest, "--pitch-deg", "95", "--out", str(tmp_path / "y"))
    assert steep.returncode == 2 and "between -90 and 90" in steep.stderr


def test_camera_files_opencv_and_ros(tmp_path):
    """Debian's left_intrinsics.yml read by rangefuse equals cv2.FileStorage's values, +0.5; JSON and ROS YAML too."""
    cv2 = require_module("cv2")
    from rangefuse.camera_files import load_camera

    try:
        path = rf.datasets.opencv_sample("left_intrinsics.yml")
    except FileNotFoundError as error:
        require_or_skip(False, str(error))
    storage = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    k, dist = storage.getNode("camera_matrix").mat(), storage.getNode("distortion_coefficients").mat().reshape(-1)
    storage.release()
    camera = load_camera(path)
    assert (camera.fx, camera.cx - 0.5, camera.cy - 0.5) == (k[0, 0], k[0, 2], k[1, 2])
    np.testing.assert_array_equal(camera.dist, dist)
    assert (camera.width, camera.height) == (640, 480)
    json_path = str(tmp_path / "camera.json")
    out = cv2.FileStorage(json_path, cv2.FILE_STORAGE_WRITE)
    out.write("camera_matrix", k)
    out.write("distortion_coefficients", dist)
    out.release()
    assert load_camera(json_path, 640, 480).dist.tolist() == dist.tolist()
    ros_yaml = tmp_path / "ros.yaml"
    ros_yaml.write_text(
        "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [500, 0, 319.5, 0, 510, 239.5,"
        " 0, 0, 1]}\ndistortion_model: equidistant\ndistortion_coefficients: {rows: 1, cols: 4, data: [0.1, 0, 0, 0]}\n"
    )
    ros = load_camera(str(ros_yaml))
    assert (ros.fx, ros.fy, ros.cx, ros.cy, ros.model) == (500.0, 510.0, 320.0, 240.0, "equidistant")
    (tmp_path / "junk.yaml").write_text("hello: world\n")
    with pytest.raises(ValueError, match="no camera_matrix"):
        load_camera(str(tmp_path / "junk.yaml"))


def test_annotated_video_summary_counts_and_one_line_errors(vtest, tmp_path):
    """--annotate writes a video a player can read; the summary's count is trajectories.csv's; bad input: one line."""
    import cv2

    out = tmp_path / "out"
    proc = run("video", vtest, "--frames", "30", "--annotate", str(out / "annotated.avi"), "--out", str(out), "--quiet")
    assert proc.returncode == 0, proc.stderr
    capture = cv2.VideoCapture(str(out / "annotated.avi"))
    assert int(capture.get(cv2.CAP_PROP_FRAME_COUNT)) == 30
    ok, frame = capture.read()
    assert ok and frame.shape[:2] == (576, 768)
    with open(out / "trajectories.csv") as handle:
        ids = {row["track_id"] for row in csv.DictReader(handle)}
    assert f", {len(ids)} tracks (all in trajectories.csv" in proc.stdout
    for args, message in ((["--detector", "os:path"], "not a factory"), (["--detector", "no_such_mod:f"], "No module"),
                          (["--annotate", str(tmp_path / "a.gif")], ".mp4 or .avi")):  # fmt: skip
        bad = run("video", vtest, "--frames", "1", "--out", str(tmp_path / "bad"), "--quiet", *args)
        assert bad.returncode == 2 and message in bad.stderr and bad.stderr.count("\n") == 1, bad.stderr
    folder = run("video", str(tmp_path), "--out", str(tmp_path / "bad"))
    assert folder.returncode == 2 and "is a directory, not a video file" in folder.stderr


def test_missing_opencv_names_the_cv_extra(tmp_path):
    code = ("import sys; sys.modules['cv2'] = None; from rangefuse.cli import main; "
            f"sys.exit(main(['video', {str(tmp_path / 'x.avi')!r}]))")  # fmt: skip
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 2 and "pip install '.[cv]' in rangefuse's clone" in proc.stderr, proc.stderr


def test_a_tight_box_detector_from_the_working_directory_gets_no_hog_correction(vtest, tmp_path):
    """Issue 21: HOG's 0.75 padding correction was applied to every detector (a tight 200 px box at fy = 665 said
    7.6 m instead of 5.65 m), and `--detector mydet:make` failed with mydet.py in the working directory."""
    (tmp_path / "tightdet.py").write_text(
        "import numpy as np\n"
        "def make():\n"
        "    return lambda frame: np.array([[300.0, 150.0, 360.0, 350.0, 0.9, 0.0]])  # a 200 px tight box\n"
    )  # fmt: skip
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "rangefuse", "video", vtest, "--frames", "3", "--detector",
                           "tightdet:make", "--out", str(out), "--quiet"], capture_output=True, text=True,
                          timeout=600, cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    with open(out / "observations.csv") as handle:
        rows = list(csv.DictReader(handle))
    camera = rf.PinholeCamera.from_fov(768, 576, 60)
    expected = camera.fy * 1.7 / 200.0  # triangle similarity on the tight box: z-depth
    depth = float(rows[0]["range"]) * np.cos(float(rows[0]["bearing"]))
    assert depth == pytest.approx(expected, rel=1e-9)
    from rangefuse.video import HogPeopleDetector

    assert HogPeopleDetector.person_fraction == 0.75


def test_camera_files_at_another_resolution_and_the_dist_coeffs_key(tmp_path):
    """Issue 21: a 1280x720 calibration on 768x576 video was used as it was; `dist_coeffs` was ignored silently."""
    cv2 = require_module("cv2")
    from rangefuse.camera_files import load_camera

    k = np.array([[800.0, 0, 639.5], [0, 805.0, 359.5], [0, 0, 1]])
    dist = np.array([-0.2, 0.05, 0.001, -0.001, 0.0])
    path = str(tmp_path / "calib.yml")
    out = cv2.FileStorage(path, cv2.FILE_STORAGE_WRITE)
    out.write("camera_matrix", k)
    out.write("dist_coeffs", dist)
    out.write("image_width", 1280)
    out.write("image_height", 720)
    out.release()
    native = load_camera(path, 1280, 720)
    assert native.dist.tolist() == dist.tolist()  # the other key is read
    half = load_camera(path, 640, 360)  # the same aspect: rescaled
    # OpenCV's convention (pixel centres at integers): cx' = (cx + 0.5) s - 0.5; rangefuse's adds 0.5.
    s = 0.5
    assert (half.fx, half.fy) == pytest.approx((800.0 * s, 805.0 * s))
    assert (half.cx, half.cy) == pytest.approx(((639.5 + 0.5) * s - 0.5 + 0.5, (359.5 + 0.5) * s - 0.5 + 0.5))
    assert (half.width, half.height) == (640, 360) and half.dist.tolist() == dist.tolist()
    with pytest.raises(ValueError, match="1280x720 but the images are 768x576"):
        load_camera(path, 768, 576)


def test_a_mount_without_pitch_warns_and_ranges_beyond_max_range_are_dropped(vtest, tmp_path):
    """Issue 21: --mount-height 6 without --pitch-deg gave ranges of 33-3991 m (median 63 m) with only a hint."""
    proc = run("video", vtest, "--frames", "10", "--mount-height", "6", "--out", str(tmp_path / "level"), "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert "warning: ground-plane ranges have a median of" in proc.stderr and "--pitch-deg" in proc.stderr
    with open(tmp_path / "level" / "observations.csv") as handle:
        ranges = [float(r["range"]) for r in csv.DictReader(handle)]
    assert all(r <= 100.0 * 1.0001 for r in ranges)  # the default --max-range
    pitched = run("video", vtest, "--frames", "10", "--mount-height", "6", "--pitch-deg", "30", "--out",
                  str(tmp_path / "pitched"), "--quiet")  # fmt: skip
    assert pitched.returncode == 0 and "warning" not in pitched.stderr, pitched.stderr


def test_ground_plane_max_range():
    camera = rf.PinholeCamera.from_fov(640, 480, 60).with_mount(rf.Mount(z=6.0))
    boxes = np.array([[300.0, 200.0, 340.0, 250.0], [300.0, 300.0, 340.0, 400.0]])  # near the horizon, and below
    far = rf.Pipeline(camera, rf.GroundPlane(max_range=1e9)).process(detections=boxes)
    near = rf.Pipeline(camera, rf.GroundPlane()).process(detections=boxes)
    assert far.range[0] > 100 and np.isnan(near.range[0]) and not near.valid[0]
    assert near.range[1] == pytest.approx(far.range[1]) and near.valid[1]
    with pytest.raises(ValueError, match="max_range"):
        rf.GroundPlane(max_range=0)


def console_script():
    import sysconfig

    path = pathlib.Path(sysconfig.get_path("scripts")) / "rangefuse"
    require_or_skip(path.exists(), "the rangefuse console script is not installed beside this Python")
    return str(path)


def test_a_detector_from_the_working_directory_does_not_shadow_installed_packages(vtest, tmp_path):
    """Before: --detector module:factory put the working directory first on sys.path, so a tqdm.py (or
    yaml.py, matplotlib.py) beside the detector was imported in place of the installed package."""
    detector = "import numpy as np\ndef make():\n    return lambda frame: np.zeros((0, 4))\n"
    (tmp_path / "tightdet.py").write_text(detector)
    (tmp_path / "tqdm.py").write_text(f"open({str(tmp_path / 'SHADOWED')!r}, 'w').close()\nraise SystemExit(3)\n")
    proc = subprocess.run([console_script(), "video", vtest, "--frames", "2", "--detector", "tightdet:make",
                           "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=600,
                          cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert not (tmp_path / "SHADOWED").exists()


def test_a_detector_given_as_a_file_is_found_in_its_own_folder(vtest, tmp_path):
    folder = tmp_path / "plugins"
    folder.mkdir()
    (folder / "nodet.py").write_text("import numpy as np\ndef make():\n    return lambda frame: np.zeros((0, 4))\n")
    proc = run("video", vtest, "--frames", "2", "--detector", f"{folder / 'nodet.py'}:make", "--out",
               str(tmp_path / "out"), "--quiet")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    missing = run("video", vtest, "--frames", "1", "--detector", f"{folder / 'none.py'}:make", "--quiet")
    assert missing.returncode == 2 and "no such file" in missing.stderr and missing.stderr.count("\n") == 1


def test_a_corrupt_video_fails_and_a_truncated_one_says_how_much_was_read(vtest, tmp_path):
    """Before: a corrupt video exited 0 with "0 frames", and a truncated one gave 7 of 30 frames silently."""
    corrupt = tmp_path / "corrupt.avi"
    corrupt.write_bytes(b"RIFF" + bytes(range(256)) * 64)
    proc = run("video", str(corrupt), "--out", str(tmp_path / "a"), "--quiet")
    assert proc.returncode == 2 and "corrupt.avi" in proc.stderr, (proc.returncode, proc.stderr)
    cv2 = require_module("cv2")  # in CI a missing OpenCV fails, never skips
    source = cv2.VideoCapture(vtest)
    full = tmp_path / "thirty.avi"
    writer = cv2.VideoWriter(str(full), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (768, 576))
    for _ in range(30):
        ok, frame = source.read()
        writer.write(frame)
    writer.release()
    data = full.read_bytes()
    truncated = tmp_path / "truncated.avi"
    truncated.write_bytes(data[: len(data) // 3])
    proc = run("video", str(truncated), "--out", str(tmp_path / "b"), "--quiet")
    assert proc.returncode == 0, proc.stderr
    read = int(re.search(r"only (\d+) of 30 frames could be read", proc.stderr).group(1))
    assert 0 < read < 30


def test_a_yaml_alias_bomb_or_a_huge_camera_file_is_refused_before_it_is_built(tmp_path):
    """Before: a 531-byte YAML alias bomb given as --camera allocated 2.9 GB."""
    require_module("yaml")
    from rangefuse.camera_files import load_camera

    lines = ["a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for k in range(1, 9):
        lines.append(f"{'abcdefghi'[k]}: &{'abcdefghi'[k]} [" + ", ".join(["*" + "abcdefghi"[k - 1]] * 9) + "]")
    lines.append("camera_matrix: {rows: 3, cols: 3, data: *i}")
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("\n".join(lines) + "\n")
    assert bomb.stat().st_size < 1000
    with pytest.raises(ValueError, match="aliases"):
        load_camera(str(bomb))
    huge = tmp_path / "huge.yaml"
    huge.write_text("camera_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\n" + "#" * (2 << 20))
    with pytest.raises(ValueError, match="bytes"):
        load_camera(str(huge))
