"""``rangefuse video``: people on a real video, ranged by their height, tracked and smoothed."""

from __future__ import annotations

import contextlib
import csv
import importlib
import math
import os
import sys
from dataclasses import dataclass, field

import numpy as np

from . import plot
from ._core import FovCamera, Mount, PinholeCamera, smooth_trajectory
from .camera_files import load_camera
from .detections import Detections
from .pipeline import Pipeline
from .plot import require_cv2
from .rangers import GroundPlane, SizePrior
from .tracker import Tracker

# OpenCV's default people detector scores 64x128 windows whose person is about
# 96 px tall: the person fills ~3/4 of a HOG box's height.
HOG_PERSON_FRACTION = 0.75


class HogPeopleDetector:
    """OpenCV's built-in HOG + linear SVM people detector (no download needed).

    Its boxes are padded: the person fills ``person_fraction`` (0.75) of a box's
    height, which the size prior corrects for. A detector of your own with
    padded boxes declares the same attribute; tight boxes (YOLO and most
    others) need nothing.
    """

    person_fraction = HOG_PERSON_FRACTION

    def __init__(self, scale: float = 1.05, min_score: float = 0.3):
        import cv2

        if not hasattr(cv2, "HOGDescriptor"):
            raise RuntimeError("this OpenCV has no HOGDescriptor; pip install 'opencv-python-headless<5'")
        self.hog = cv2.HOGDescriptor()
        self.hog.setSVMDetector(cv2.HOGDescriptor_getDefaultPeopleDetector())
        self.scale, self.min_score = scale, min_score

    def __call__(self, frame) -> Detections:
        rects, weights = self.hog.detectMultiScale(frame, winStride=(8, 8), padding=(8, 8), scale=self.scale)
        scores = np.asarray(weights, dtype=float).reshape(-1)
        keep = scores >= self.min_score
        boxes = np.asarray(rects, dtype=float).reshape(-1, 4)[keep]
        return Detections.from_xywh(boxes, scores[keep], np.zeros(keep.sum(), np.int64))


def load_detector(name: str):
    """'hog', 'package.module:callable' or 'path/to/file.py:callable' (a factory returning frame -> detections).

    A module is looked for among the installed packages first, then in the
    working directory; a file's own folder is added, after the installed
    packages, to find it. Nothing else is put on sys.path, and never before
    the installed packages: a yaml.py or tqdm.py beside the detector is not
    imported in their place.
    """
    if name == "hog":
        return HogPeopleDetector()
    module, _, attribute = name.rpartition(":")
    if not module or not attribute:
        raise ValueError(f"--detector must be 'hog', 'module:callable' or 'file.py:callable', got {name!r}")
    folder = os.getcwd()
    if module.endswith(".py"):
        if not os.path.isfile(module):
            raise ValueError(f"--detector {name!r}: no such file {module}")
        folder, module = os.path.dirname(os.path.abspath(module)), os.path.basename(module)[:-3]
    if folder not in sys.path:
        sys.path.append(folder)
    try:
        factory = getattr(importlib.import_module(module), attribute)
    except (ImportError, AttributeError) as error:
        raise ValueError(f"--detector {name!r}: {error}") from None
    if not callable(factory):
        raise ValueError(f"--detector {name!r}: {module}.{attribute} is a {type(factory).__name__}, not a factory")
    try:
        detector = factory()
    except Exception as error:  # a plug-in's own failure: one line, not a traceback
        raise ValueError(f"--detector {name!r}: {module}.{attribute}() failed: {error}") from None
    if not callable(detector):
        raise ValueError(f"--detector {name!r}: {module}.{attribute}() returned a {type(detector).__name__}, "
                         "not a callable frame -> detections")  # fmt: skip
    return detector


@dataclass
class VideoResult:
    frames: int
    fps: float
    camera: PinholeCamera
    rows: list = field(default_factory=list)  # (frame, t, track_id, state, bearing, range, x, y)
    tracker: Tracker | None = None
    smoothed: dict = field(default_factory=dict)
    assumptions: list = field(default_factory=list)  # what the run assumed for want of a flag
    confirmed: set = field(default_factory=set)  # ids of the tracks that reached "confirmed"
    warnings: list = field(default_factory=list)  # what looks wrong in the results (printed to stderr)
    annotated: str | None = None  # the --annotate video, when written


def open_video(path: str):
    cv2 = require_cv2()
    if os.path.isdir(path):
        raise FileNotFoundError(f"{path} is a directory, not a video file")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no such file: {path}")
    capture = cv2.VideoCapture(path)
    if not capture.isOpened():
        raise OSError(f"cannot open {path} as a video")
    return capture


def camera_and_ranger(width, height, hfov_deg, person_height, camera_file, mount_height, pitch_deg,
                      person_fraction=1.0, max_range=100.0):  # fmt: skip
    """The camera (from --camera or the FOV), its mount and the ranger, and what was assumed.

    person_fraction is the share of a box's height the person fills (the
    detector's own ``person_fraction``: 0.75 for HOG's padded boxes, 1 for
    tight boxes).
    """
    assumptions = []
    if camera_file:
        camera = load_camera(camera_file, width, height)
    else:
        camera = PinholeCamera.from_fov(width, height, hfov_deg)
        assumptions.append(f"an ideal pinhole with a {hfov_deg:g} deg horizontal FOV (no --camera)")
    pitch = math.radians(pitch_deg) if pitch_deg is not None else 0.0
    if mount_height is not None:
        camera = camera.with_mount(Mount(z=mount_height, pitch=pitch))
        ranger = GroundPlane(max_range=max_range)
        if pitch_deg is None:
            assumptions.append("a level camera (no --pitch-deg)")
        return camera, ranger, assumptions
    if pitch_deg is not None:
        camera = camera.with_mount(Mount(pitch=pitch))
    else:
        assumptions.append("a level camera (no --pitch-deg)")
    assumptions.append(f"people {person_height:g} m tall, ranged by their box height (no --mount-height)")
    if person_fraction != 1.0:
        assumptions.append(f"the detector's boxes are padded: the person fills {person_fraction:g} of the height")
    return camera, SizePrior(person_height / person_fraction), assumptions


def run(path, frames=None, hfov_deg=60.0, person_height=1.7, detector="hog", progress=True, camera_file=None,
        mount_height=None, pitch_deg=None, annotate=None, max_range=100.0) -> VideoResult:  # fmt: skip
    cv2 = require_cv2()

    FovCamera(1, 1, hfov_deg)  # validates hfov_deg with a clear message
    capture = open_video(path)
    width, height = int(capture.get(cv2.CAP_PROP_FRAME_WIDTH)), int(capture.get(cv2.CAP_PROP_FRAME_HEIGHT))
    fps = capture.get(cv2.CAP_PROP_FPS) or 25.0
    total = int(capture.get(cv2.CAP_PROP_FRAME_COUNT)) or None
    count = min(frames, total) if frames and total else (frames or total)
    detect = load_detector(detector)
    fraction = float(getattr(detect, "person_fraction", 1.0))
    if not 0 < fraction <= 1:
        raise ValueError(f"--detector {detector!r}: person_fraction must be in (0, 1], got {fraction!r}")
    camera, ranger, assumptions = camera_and_ranger(width, height, hfov_deg, person_height, camera_file, mount_height,
                                                    pitch_deg, fraction, max_range)  # fmt: skip
    pipeline = Pipeline(camera, ranger, detector=detect)
    tracker = Tracker(max_distance=1.5, max_missed=5)
    result = VideoResult(frames=0, fps=fps, camera=camera, tracker=tracker, assumptions=assumptions)
    indices = range(count) if count else iter(int, 1)
    if progress:
        from tqdm import tqdm

        indices = tqdm(indices, total=count, unit="frame", desc="rangefuse video")
    writer, note = open_writer(annotate, fps, width, height)
    if note:
        result.warnings.append(note)
    for index in indices:
        ok, frame = capture.read()
        if not ok:
            break
        t = index / fps
        observations = pipeline.process(frame, t=t)
        ids = tracker.update(observations, t)
        states = {track.id: track.state for track in tracker.active()}
        result.confirmed.update(i for i, state in states.items() if state == "confirmed")
        if writer is not None:
            writer.write(plot.annotate(frame, observations, tracker, camera))
        for i in np.flatnonzero(observations.valid):
            result.rows.append((index, t, int(ids[i]), states.get(int(ids[i]), ""), observations.bearing[i],
                                observations.range[i], observations.x[i], observations.y[i]))  # fmt: skip
        result.frames = index + 1
    capture.release()
    if result.frames == 0:
        raise OSError(f"{path}: no frame could be decoded (a corrupt video, or one OpenCV cannot read)")
    if count and result.frames < count:
        read = f"only {result.frames} of {count} frames could be read"
        result.warnings.append(f"{path}: {read} (the file is truncated or damaged from frame {result.frames} on); "
                               "the results cover those")  # fmt: skip
    result.warnings += implausible_ranges(result, ranger, pitch_deg)
    if writer is not None:
        writer.release()
        result.annotated = annotate
    for track_id, (t, xy) in tracker.trajectories(min_length=4).items():
        # Short tracks get a line; longer ones a cross-validated degree of at most 3.
        degree = "auto" if len(t) >= 10 else 1
        result.smoothed[track_id] = smooth_trajectory(t, xy, degree=degree, max_degree=3).xy
    return result


def implausible_ranges(result: VideoResult, ranger, pitch_deg) -> list[str]:
    """A warning when ground-plane ranges look like a mount whose pitch is wrong: a median beyond 30 m."""
    if not isinstance(ranger, GroundPlane) or not result.rows:
        return []
    median = float(np.median([row[5] for row in result.rows]))
    if median <= 30.0:
        return []
    cause = "no --pitch-deg, so the camera is taken as level" if pitch_deg is None else f"--pitch-deg {pitch_deg:g}"
    return [f"ground-plane ranges have a median of {median:.0f} m ({cause}): a camera mounted "
            f"{result.camera.mount.z:g} m up usually looks down; give its --pitch-deg (ranges past --max-range "
            f"{ranger.max_range:g} m are dropped)"]  # fmt: skip


# Codecs to try per extension, best first: H.264 plays in browsers and editors;
# OpenCV's PyPI wheels have no H.264 encoder, so .mp4 falls back to mp4v.
CODECS = {".avi": ("MJPG",), ".mp4": ("avc1", "mp4v")}


@contextlib.contextmanager
def quiet_opencv(cv2):
    """OpenCV's own log silenced for the block (where the build has cv2.utils.logging)."""
    logging = getattr(getattr(cv2, "utils", None), "logging", None)
    if logging is None:
        yield
        return
    level = logging.getLogLevel()
    logging.setLogLevel(logging.LOG_LEVEL_SILENT)
    try:
        yield
    finally:
        logging.setLogLevel(level)


def open_writer(path, fps, width, height):
    """(an OpenCV VideoWriter for --annotate, a note or None): H.264 in .mp4 where OpenCV has it, MJPG in .avi."""
    if not path:
        return None, None
    cv2 = require_cv2()
    extension = os.path.splitext(path)[1].lower()
    if extension not in CODECS:
        raise ValueError(f"--annotate must name an .mp4 or .avi file, got {path!r}")
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    for codec in CODECS[extension]:
        with quiet_opencv(cv2):  # a missing encoder is expected: the note below says so
            writer = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*codec), fps, (width, height))
        if writer.isOpened():
            break
    else:
        raise OSError(f"cannot write the annotated video {path}")
    note = None
    if extension == ".mp4" and codec != "avc1":
        note = (f"{path} is MPEG-4 Part 2 (mp4v): this OpenCV has no H.264 encoder, so some browsers and editors "
                f"cannot play it; convert it with: ffmpeg -i {path} -c:v libx264 -pix_fmt yuv420p out.mp4")  # fmt: skip
    return writer, note


def write_outputs(result: VideoResult, out_dir: str) -> list[str]:
    os.makedirs(out_dir, exist_ok=True)
    observations = os.path.join(out_dir, "observations.csv")
    with open(observations, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["frame", "t", "track_id", "state", "bearing", "range", "x", "y"])
        writer.writerows(result.rows)
    trajectories = os.path.join(out_dir, "trajectories.csv")
    with open(trajectories, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["track_id", "t", "x_raw", "y_raw", "x_smooth", "y_smooth"])
        for track_id, (t, xy) in result.tracker.trajectories().items():
            smooth = result.smoothed.get(track_id, np.full_like(xy, np.nan))
            for k in range(len(t)):
                writer.writerow([track_id, t[k], xy[k, 0], xy[k, 1], smooth[k, 0], smooth[k, 1]])
    written = [observations, trajectories] + ([result.annotated] if result.annotated else [])
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return written
    fig, ax = plt.subplots(figsize=(7, 7))
    tracks = result.tracker.trajectories(min_length=4)
    plot.trajectories(tracks, smoothed=result.smoothed, hfov=result.camera.hfov, ax=ax,
                      title=f"{len(tracks)} tracks over {result.frames} frames (metres)")  # fmt: skip
    bev = os.path.join(out_dir, "bev.png")
    fig.tight_layout()
    fig.savefig(bev, dpi=110)
    plt.close(fig)
    return written + [bev]


def summary(result: VideoResult) -> str:
    ranges = np.array([row[5] for row in result.rows])
    every = result.tracker.trajectories()
    long = result.tracker.trajectories(min_length=4)
    text = (f"{result.frames} frames at {result.fps:g} fps, {len(result.rows)} ranged detections, {len(every)} tracks "
            f"(all in trajectories.csv; the {len(long)} with 4 or more samples are smoothed and plotted), "
            f"{len(result.confirmed)} confirmed by the Kalman tracker")  # fmt: skip
    if len(ranges):
        text += f"; range {np.min(ranges):.1f} to {np.max(ranges):.1f} m (median {np.median(ranges):.1f} m)"
    if result.assumptions:
        text += "; assuming " + ", ".join(result.assumptions)
    return text
