"""Locating OpenCV's sample data (vtest.avi, the Middlebury Aloe pair, ...).

Search order, as ``cv2.samples.findFile`` does it: the folders in the
``OPENCV_SAMPLES_DATA_PATH`` environment variable (``os.pathsep``-separated),
then OpenCV's own sample search (when cv2 is installed), then the folder where
Debian's ``opencv-doc`` package puts the data.
"""

from __future__ import annotations

import os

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
    """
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
