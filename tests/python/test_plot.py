"""The plots draw REP-103 ground positions forward-up (the FPV-to-BEV paper's map): (x, y) at (-y, x)."""

import math

import numpy as np
import pytest
from conftest import require_module

import rangefuse as rf

matplotlib = require_module("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def test_bev_draws_forward_up_right_to_the_right():
    xy = np.array([[10.0, 2.0], [5.0, -1.0]])  # 2 m left, then 1 m right
    ax = rf.plot.bev(xy, truth=xy, hfov=math.radians(60))
    estimate = next(c for c in ax.collections if c.get_label() == "estimate")
    np.testing.assert_allclose(estimate.get_offsets(), [[-2.0, 10.0], [1.0, 5.0]])
    wedge = next(line for line in ax.lines if line.get_label() == "field of view")
    x, y = wedge.get_data()
    assert x[0] < 0 < x[2] and y[1] == 0  # the camera at the origin, the wedge opening upwards
    assert math.isclose(math.atan2(x[2], y[2]), math.radians(30))
    plt.close("all")


def test_trajectories_and_covariance_plots():
    t = np.linspace(0, 1, 10)
    xy = np.column_stack([5 + t, t])
    ax = rf.plot.trajectories({3: (t, xy)}, smoothed={3: xy})
    raw = next(line for line in ax.lines if line.get_label() == "track 3 raw")
    np.testing.assert_allclose(raw.get_xydata(), np.column_stack([-xy[:, 1], xy[:, 0]]))
    rng = np.random.default_rng(0)
    truth = rng.uniform(2, 20, 50)
    estimate = truth + rng.normal(0, 0.5, 50)
    ax = rf.plot.covariance(truth, estimate)
    ellipse = ax.patches[0]
    cx, cy, width, height, angle = rf.metrics.covariance_ellipse(truth, estimate)
    assert ellipse.center == pytest.approx((cx, cy))
    assert (ellipse.width, ellipse.height) == pytest.approx((width, height))
    assert ellipse.angle == pytest.approx(math.degrees(angle))
    plt.close("all")


def test_trajectories_plot_is_readable_with_many_tracks():
    """Neighbouring tracks get different colours, each is labelled by id, and the axes fit the data."""
    t = np.linspace(0, 1, 6)
    tracks = {k: (t, np.column_stack([10 + k + t, -2 + 0.3 * k + t])) for k in range(12)}
    ax = rf.plot.trajectories(tracks, hfov=math.radians(60))
    colours = [line.get_color() for line in ax.lines if line.get_label().endswith(" raw")]
    assert len(colours) == 12 and all(a != b for a, b in zip(colours, colours[1:]))
    assert {text.get_text() for text in ax.texts} == {str(k) for k in range(12)}
    assert ax.get_legend() is not None
    top = ax.get_ylim()[1]
    assert 21 < top < 25  # the data reach 22 m forward; the axes are not stretched to the FOV wedge's reach
    plt.close("all")


# --- annotated frames -------------------------------------------------------------


def annotated_run(frames=4):
    """A mounted camera, a person walking and a second one at the frame's top-right corner, tracked."""
    camera = rf.PinholeCamera.from_fov(640, 480, 70).with_mount(rf.Mount(z=0.85))  # 1.7 m tall boxes stand on 0
    tracker = rf.Tracker(n_init=3)
    pipeline = rf.Pipeline(camera, rf.SizePrior(), tracker=tracker)
    blank = np.zeros((480, 640, 3), np.uint8)
    person, corner = np.array([200.0, 150, 260, 330]), np.array([590.0, 0, 640, 120])
    out = []
    for k in range(frames):
        obs = pipeline.process(detections=np.array([person + [4 * k, 0, 4 * k, 0], corner]), t=0.1 * k)
        out.append((obs, rf.plot.annotate(blank, obs, tracker, camera)))
    return camera, tracker, pipeline, blank, out


def edge_coverage(image, row, x1, x2):
    """The share of pixels drawn (not black) along one row between two columns."""
    return float((image[row, x1:x2].max(axis=1) > 0).mean())


def test_annotate_styles_tentative_dashed_confirmed_solid_and_labels_stay_inside():
    require_module("cv2")
    _, _, _, blank, out = annotated_run()
    (first, tentative), (last, confirmed) = out[0], out[-1]
    assert first.track_state.tolist() == ["tentative", "tentative"]
    assert last.track_state.tolist() == ["confirmed", "confirmed"]
    # the walker's bottom edge (row 330): dashed while tentative, solid once confirmed
    assert 0.35 < edge_coverage(tentative, 330, 205, 255) < 0.8
    assert edge_coverage(confirmed, 330, 217, 267) > 0.95
    # the corner person's label: on a filled background, inside the frame (it would start at y < 0, x > 590)
    label = confirmed[0:22, 560:640]
    assert (label.max(axis=2) > 0).mean() > 0.5
    assert not np.array_equal(blank, confirmed) and blank.max() == 0  # a copy: the input is untouched


def test_annotate_draws_coasting_tracks_where_the_camera_sees_their_prediction():
    require_module("cv2")
    camera, tracker, pipeline, blank, _ = annotated_run()
    obs = pipeline.process(detections=np.zeros((0, 4)), t=0.4)  # nobody detected: both tracks coast
    assert [t.state for t in tracker.active()] == ["coasting", "coasting"]
    image = rf.plot.annotate(blank, obs, tracker, camera)
    walker = next(t for t in tracker.active() if t.position[1] > -1)
    body = camera.mount.from_base([[walker.position[0], walker.position[1], 0.0]])[0]
    u, v = camera.project([[-body[1], -body[2], body[0]]])[0]
    assert abs(u - 246) < 6 and abs(v - 330) < 6  # the bottom centre of the box the next frame would have
    ring = image[int(v) - 14 : int(v) + 15, int(u) - 14 : int(u) + 15]
    assert (ring.max(axis=2) > 0).sum() > 40
    assert np.array_equal(rf.plot.annotate(blank, obs), blank)  # without the tracker: nothing to draw


def test_the_annotated_mp4_is_h264_where_opencv_has_it_and_says_so_where_not(tmp_path):
    cv2 = require_module("cv2")
    from rangefuse.video import open_writer

    path = str(tmp_path / "a.mp4")
    writer, note = open_writer(path, 10.0, 64, 48)
    for k in range(5):
        writer.write(np.full((48, 64, 3), 40 * k, np.uint8))
    writer.release()
    capture = cv2.VideoCapture(path)
    fourcc = int(capture.get(cv2.CAP_PROP_FOURCC)).to_bytes(4, "little").decode("latin-1").lower()
    frames = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
    capture.release()
    assert frames == 5
    if note is None:
        assert fourcc in ("avc1", "h264")
    else:
        assert fourcc in ("mp4v", "fmp4") and "H.264" in note and "ffmpeg" in note  # FFmpeg reads mp4v as fmp4


def test_neighbouring_labels_do_not_overlap():
    """Before: the labels of two people side by side were drawn over each other."""
    cv2 = require_module("cv2")
    image = np.zeros((480, 640, 3), np.uint8)
    placed: list = []
    for x in (200, 215, 230):  # three boxes 15 px apart, their tops on one row
        rf.plot.draw_label(cv2, image, "#3 12.4 m", x, 150, (0, 200, 255), placed)
    for k, (l1, t1, r1, b1) in enumerate(placed):
        assert 0 <= l1 and r1 <= 640 and 0 <= t1 and b1 <= 480
        for l2, t2, r2, b2 in placed[k + 1 :]:
            assert not (l1 < r2 and l2 < r1 and t1 < b2 and t2 < b1)  # no two rectangles intersect
    assert placed[0][3] == 150  # the first sits just above its box, as before
    # in annotate: two neighbours' labels fill twice the rows of one
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    neighbours = np.array([[200.0, 150, 260, 330], [215, 150, 275, 330]])
    obs = rf.Pipeline(camera, rf.SizePrior()).process(detections=neighbours)
    drawn = rf.plot.annotate(np.zeros((480, 640, 3), np.uint8), obs)
    label_rows = np.flatnonzero(drawn[:, 230:255].max(axis=(1, 2)) > 0)
    height = placed[0][3] - placed[0][1]
    assert (label_rows < 150).sum() == height and ((label_rows > 150) & (label_rows < 150 + height)).sum() >= height - 2
