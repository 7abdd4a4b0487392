"""The demo recovers the synthetic truth; the CLI and the package metadata are sound."""

import csv
import importlib.metadata
import subprocess
import sys

import numpy as np
from conftest import require_module

import rangefuse as rf
from rangefuse import demo


def test_version_has_one_source():
    assert rf.__version__ == importlib.metadata.version("rangefuse")
    assert rf.__version__ == rf._core.__version__


def test_demo_recovers_truth_from_whole_pixel_boxes():
    result = demo.run()
    # Boxes are rounded to whole pixels, so the height error is at most 1 px in ~60+ px.
    rel = np.abs(result.range - result.true_range) / result.true_range
    assert rel.max() < 0.02
    assert np.abs(result.bearing - result.true_bearing).max() < np.radians(0.1)
    # The linear FOV model is exact only at the centre and edges.
    assert np.abs(result.bearing_fov - result.true_bearing).max() > np.radians(0.5)
    np.testing.assert_allclose(result.xy, result.true_xy, rtol=0.02, atol=0.05)
    # docs/conventions.md, "Depth, not range": an upright object's ground x is its z-depth.
    np.testing.assert_allclose(result.xy[:, 0], result.depth, rtol=1e-12)


def test_demo_boxes_are_the_pinhole_projection():
    camera = rf.PinholeCamera.from_fov(1280, 720, 70)
    boxes = demo.render_boxes(camera, [[10.0, 0.0]])
    fy = 640 / np.tan(np.radians(35))
    expected_height = fy * demo.PERSON_HEIGHT_M / 10.0
    assert abs((boxes[0, 3] - boxes[0, 1]) - expected_height) <= 1.0


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "rangefuse", *args], capture_output=True, text=True, timeout=120)


def test_cli_demo_writes_outputs(tmp_path):
    out = tmp_path / "demo"
    proc = run_cli("demo", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "mean |range error|" in proc.stdout
    with open(out / "observations.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(demo.TRUE_GROUND_XY)
    truth = np.array([[float(r["true_x"]), float(r["true_y"])] for r in rows])
    np.testing.assert_array_equal(truth, demo.TRUE_GROUND_XY)
    require_module("matplotlib")
    assert (out / "bev.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_bad_arguments_exit_2(tmp_path):
    assert run_cli("nonsense").returncode == 2
    blocker = tmp_path / "file"
    blocker.write_text("x")
    proc = run_cli("demo", "--out", str(blocker / "sub"))
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert "--out" in proc.stderr


def test_demo_tour_ranges_with_every_ranger_and_tracks_the_walker():
    tour = demo.tour()
    truth = tour["true_range"]
    results = tour["results"]
    assert set(results) == {"inverse pixel projection (fitted)", "triangle similarity", "depth map, median",
                            "depth map, mean", "LIDAR sector", demo.FUSION_NAME}  # fmt: skip
    visible = np.array([0, 1, 4, 5, 6])  # persons 2 and 3 are behind 0 and 1 in bearing
    for name in ("triangle similarity", "depth map, median", "LIDAR sector", demo.FUSION_NAME):
        np.testing.assert_allclose(results[name].range[visible], truth[visible], rtol=0.03, err_msg=name)
    fused = results[demo.FUSION_NAME]
    # where everyone is seen, the size prior and a sensor contribute (a depth-map box's median is pulled
    # up by the background in its margins; beyond the gate against the scan it is dropped, as it should be)
    assert (fused.sources[visible] & 1).all() and ((fused.sources[visible] & 6) > 0).all()
    assert ((fused.sources[visible] & 2) > 0).sum() >= 3
    smoothed = tour["smoothed"]
    np.testing.assert_allclose(smoothed.xy, tour["walk"], atol=0.15)
    np.testing.assert_allclose(smoothed.velocity()[-1], [-1.5, -1.5], atol=0.05)


def test_cli_demo_prints_the_tour(tmp_path):
    proc = run_cli("demo", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    assert "LIDAR sector" in proc.stdout and "walking person" in proc.stdout


def test_demo_pitched_camera_ground_plane_beside_size_prior():
    """The pitched, distorted camera: GroundPlane recovers the truth up to whole-pixel rounding of the boxes."""
    scene = demo.pitched_scene()
    truth = demo.TRUE_GROUND_XY
    plane = scene["results"]["ground plane (mount)"]
    assert plane.valid.all()
    # One pixel of foot rounding at range d and camera height h moves the ground point by about d^2 / (f h)
    # along the view and d / f across it; the boxes' bottom is their feet's corner, 2 cm from the middle.
    fy = scene["camera"].fy
    bound = truth[:, 0] ** 2 / (fy * demo.CAMERA_HEIGHT_M) + truth[:, 0] / fy + 0.02
    assert (np.hypot(*(plane.xy - truth).T) < bound).all()
    assert "ground plane (mount)" in demo.format_tour(demo.tour())
