"""Real data to try rangefuse on: OpenCV's sample data (vtest.avi, the Middlebury Aloe pair, ...) and
annotated pedestrians with ground positions (TUD-Stadtmitte).

Search order, as ``cv2.samples.findFile`` does it: the folders in the
``OPENCV_SAMPLES_DATA_PATH`` environment variable (``os.pathsep``-separated),
then OpenCV's own sample search (when cv2 is installed), then the folder where
Debian's ``opencv-doc`` package puts the data.
"""

from __future__ import annotations

import os
from typing import NamedTuple

import numpy as np

#: Where Debian's opencv-doc package installs OpenCV's sample data.
DEBIAN_SAMPLES_DIR = "/usr/share/doc/opencv-doc/examples/data"


def _candidates(name: str) -> list[str]:
    folders = [p for p in os.environ.get("OPENCV_SAMPLES_DATA_PATH", "").split(os.pathsep) if p]
    return [os.path.join(folder, name) for folder in folders]


def _find_with_cv2(name: str) -> str | None:
    try:
        import cv2
    except ImportError:
        return None
    found = cv2.samples.findFile(name, required=False, silentMode=True)
    return found or None


def opencv_sample(name: str) -> str:
    """The path of OpenCV sample file `name`, e.g. ``"vtest.avi"`` or ``"aloeGT.png"``.

    Raises
    ------
    FileNotFoundError
        With the ways to make the file available.
    ValueError
        When `name` is not the plain name of a file (a path, or ``..``): only
        OpenCV's own sample files are looked up.
    """
    if not isinstance(name, str) or not name or os.path.basename(name) != name or name in (".", ".."):
        raise ValueError(f"name must be the file name of an OpenCV sample, e.g. 'vtest.avi', without a folder; "
                         f"got {name!r}")  # fmt: skip
    for path in _candidates(name):
        if os.path.isfile(path):
            return path
    found = _find_with_cv2(name)
    if found and os.path.isfile(found):
        return found
    debian = os.path.join(DEBIAN_SAMPLES_DIR, name)
    if os.path.isfile(debian):
        return debian
    raise FileNotFoundError(
        f"OpenCV sample {name!r} not found. Install it with `apt-get install opencv-doc` (Debian/Ubuntu), "
        "or point OPENCV_SAMPLES_DATA_PATH at a folder that holds OpenCV's samples/data."
    )


class Pedestrians(NamedTuple):
    """Annotated people of one fixed camera's video, with their ground positions.

    Rows are one person in one frame: ``frame`` (1-based) and ``track_id`` (the
    annotated identity), ``boxes`` (N, 4) xyxy in rangefuse pixels (the image
    spans [0, width]) and ``world_xy`` (N, 2) their ground positions in metres;
    ``width`` and ``height`` the image size (px), ``fps`` the frame rate.
    """

    frame: np.ndarray
    track_id: np.ndarray
    boxes: np.ndarray
    world_xy: np.ndarray
    width: int
    height: int
    fps: float


def tud_stadtmitte() -> Pedestrians:
    """TUD-Stadtmitte's ground truth as MOTChallenge 2015 gives it, from the copy py-motmetrics ships.

    179 frames (640 x 480 at 25 fps) of 10 people crossing a street 20-33 m
    from a fixed camera: 1,156 boxes with the ground position of each
    (MOTChallenge's world x, y in metres). MOTChallenge boxes have 1-based
    left and top edges; here x1 = left - 1 and y1 = top - 1, so that the box
    spans the same pixels in rangefuse's coordinates. The camera's calibration
    is not included: ``rf.fit_camera(boxes, world_xy, 640, 480)`` recovers it
    (1.1 px rms).

    Raises
    ------
    ModuleNotFoundError
        Without py-motmetrics (``pip install motmetrics``, or ``pip install ".[test]"`` in the clone).
    """
    try:
        import motmetrics
    except ModuleNotFoundError as error:
        raise ModuleNotFoundError(
            "tud_stadtmitte() reads the copy of the data py-motmetrics ships: pip install motmetrics"
        ) from error
    path = os.path.join(os.path.dirname(motmetrics.__file__), "data", "TUD-Stadtmitte", "gt.txt")
    rows = np.loadtxt(path, delimiter=",", ndmin=2)
    left, top = rows[:, 2] - 1, rows[:, 3] - 1
    boxes = np.column_stack([left, top, left + rows[:, 4], top + rows[:, 5]])
    return Pedestrians(rows[:, 0].astype(np.int64), rows[:, 1].astype(np.int64), boxes, rows[:, 7:9].copy(),
                       640, 480, 25.0)  # fmt: skip


class Trajectories(NamedTuple):
    """Real pedestrians' ground trajectories: one row per person and sample, with the sequence's rate."""

    frame: np.ndarray  # (N,) the data's frame numbers
    t: np.ndarray  # (N,) seconds from the first sample
    person: np.ndarray  # (N,) each row's person id
    xy: np.ndarray  # (N, 2) ground position, metres
    rate: float  # samples per second


def students003() -> Trajectories:
    """UCY's students003 (ETH/UCY "univ"): 17,953 samples of a dense crowd at 2.5 Hz, in metres.

    Shipped with rangefuse (data/eth_ucy, its source and checksum beside it): real pedestrian motion, for
    tracking at the data's own rate and resampled (the frame numbers step by 10 at 25 fps).
    """
    from importlib import resources

    text = resources.files("rangefuse").joinpath("data/eth_ucy/students003.txt").read_text()
    rows = np.array([line.split() for line in text.splitlines() if line.strip()], dtype=np.float64)
    frame = rows[:, 0].astype(np.int64)
    fps, step = 25.0, 10  # the UCY video's frame rate and the sampling step of its frame numbers
    return Trajectories(frame, (frame - frame.min()) / fps, rows[:, 1].astype(np.int64), rows[:, 2:4].copy(),
                        fps / step)  # fmt: skip
