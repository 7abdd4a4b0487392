"""Camera calibration files: OpenCV FileStorage (YAML or JSON) and ROS camera_info YAML."""

from __future__ import annotations

import os

import numpy as np

from ._core import PinholeCamera
from .ros import camera_from_camera_info

# A camera file holds a 3x3 matrix, a few coefficients and a size: kilobytes.
# Larger files are refused before they are read, and a YAML document with
# more aliases than this before it is built.
MAX_CAMERA_FILE_BYTES = 1 << 20
MAX_YAML_ALIASES = 16


def load_camera(path: str, width: float | None = None, height: float | None = None) -> PinholeCamera:
    """A PinholeCamera (with its distortion) from a calibration file.

    Reads an OpenCV FileStorage file (YAML or JSON, as cv2.calibrateCamera
    samples write it: ``camera_matrix``, ``distortion_coefficients`` and
    optionally ``image_width``, ``image_height``, ``distortion_model``), or a
    ROS camera_info YAML (``camera_matrix: {data: [...]}``, ``distortion_model``,
    ``distortion_coefficients``, ``rectification_matrix``, ``projection_matrix``),
    read as image_geometry reads a CameraInfo. Pixel centres sit at integers in
    both, so the principal point gains 0.5. ``width``/``height`` fill in a size
    the file does not give.

    When the file's image size differs from ``width`` x ``height`` (a
    calibration made at another resolution), the intrinsics are rescaled to the
    new size if the aspect ratio is the same (as image_geometry does for
    binning: fx, fy, cx, cy in rangefuse's pixel coordinates scale with the
    image), and a ValueError naming both sizes is raised if it is not.
    """
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no such camera file: {path}")
    size = os.path.getsize(path)
    if size > MAX_CAMERA_FILE_BYTES:
        raise ValueError(f"{path} is {size} bytes: no camera file is that large (at most {MAX_CAMERA_FILE_BYTES})")
    with open(path, encoding="utf-8", errors="replace") as handle:
        text = handle.read(MAX_CAMERA_FILE_BYTES + 1)
    if text.lstrip().startswith("%YAML") or "!!opencv-matrix" in text or path.endswith(".json"):
        camera = _from_opencv_storage(path, width, height)
    else:
        camera = _from_ros_yaml(path, text, width, height)
    return resized(camera, width, height, path)


def resized(camera: PinholeCamera, width, height, source) -> PinholeCamera:
    """camera at width x height: rescaled when only the resolution differs (as image_geometry does for binning),
    a ValueError naming `source` (a calibration file, a CameraInfo) when the aspect ratio does."""
    if width is None or height is None or camera.width is None or camera.height is None:
        return camera
    if (camera.width, camera.height) == (width, height):
        return camera
    sx, sy = width / camera.width, height / camera.height
    if abs(sx - sy) > 1e-3 * max(sx, sy):
        raise ValueError(f"{source} was calibrated at {camera.width:g}x{camera.height:g} but the images are "
                         f"{width:g}x{height:g}: another aspect ratio (a crop?), so it cannot be rescaled; "
                         "calibrate at this size")  # fmt: skip
    dist = camera.dist if camera.has_distortion else None
    scaled = PinholeCamera(camera.fx * sx, camera.fy * sy, camera.cx * sx, camera.cy * sy, width, height, dist=dist,
                           model=camera.model)  # fmt: skip
    return scaled.with_mount(camera.mount)


def _from_opencv_storage(path, width, height) -> PinholeCamera:
    try:
        import cv2
    except ImportError as error:
        raise ImportError(
            "reading an OpenCV calibration file needs OpenCV: pip install opencv-python-headless, "
            "or pip install '.[cv]' in rangefuse's clone"
        ) from error
    storage = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    if not storage.isOpened():
        raise ValueError(f"cannot read {path} as an OpenCV FileStorage (YAML or JSON) file")
    try:
        k = _first_matrix(storage, CAMERA_MATRIX_KEYS)
        if k is None:
            raise ValueError(f"{path} has no camera matrix (looked for {', '.join(CAMERA_MATRIX_KEYS)})")
        dist = _first_matrix(storage, DISTORTION_KEYS)
        model_node = storage.getNode("distortion_model")
        model = model_node.string() if not model_node.empty() else None
        size = [storage.getNode(key).real() or None for key in ("image_width", "image_height")]
    finally:
        storage.release()
    dist = None if dist is None else np.asarray(dist, dtype=np.float64).reshape(-1)
    return _camera(k, dist, model, size[0] or width, size[1] or height)


# The names calibration tools give the matrix and the coefficients (OpenCV's samples, its
# calibration app, and others), first match wins.
CAMERA_MATRIX_KEYS = ("camera_matrix", "cameraMatrix", "K")
DISTORTION_KEYS = ("distortion_coefficients", "dist_coeffs", "distCoeffs", "D")


def _first_matrix(storage, keys):
    for key in keys:
        node = storage.getNode(key)
        if not node.empty():
            matrix = node.mat()
            if matrix is not None:
                return matrix
    return None


def _camera(k, dist, model, width, height) -> PinholeCamera:
    if dist is not None and dist.size > 8 and not np.any(dist[8:]):
        dist = dist[:8]  # OpenCV's 12- and 14-vectors with the thin-prism and tilt terms unused
    if model is None:
        model = "rational_polynomial" if dist is not None and dist.size == 8 else "plumb_bob"
    return PinholeCamera.from_opencv(np.asarray(k, dtype=np.float64), width=width, height=height, dist=dist,
                                     model=model)  # fmt: skip


def _limited_loader(yaml):
    """PyYAML's SafeLoader that refuses a document of more than MAX_YAML_ALIASES aliases (an alias bomb)."""

    class LimitedLoader(yaml.SafeLoader):
        aliases = 0

        def compose_node(self, parent, index):
            if self.check_event(yaml.AliasEvent):
                self.aliases += 1
                if self.aliases > MAX_YAML_ALIASES:
                    raise yaml.YAMLError(f"more than {MAX_YAML_ALIASES} aliases: refused (a camera_info YAML "
                                         f"has none; many are an alias bomb)")  # fmt: skip
            return super().compose_node(parent, index)

    return LimitedLoader


def _from_ros_yaml(path, text, width, height) -> PinholeCamera:
    try:
        import yaml
    except ImportError as error:
        raise ImportError(
            "reading a ROS camera_info YAML needs PyYAML: pip install pyyaml, or pip install '.[cv]' "
            "in rangefuse's clone"
        ) from error
    try:
        data = yaml.load(text, Loader=_limited_loader(yaml))  # noqa: S506 (a SafeLoader, with an alias limit)
    except yaml.YAMLError as error:
        raise ValueError(f"{path} is not YAML: {error}") from None
    if not isinstance(data, dict) or "camera_matrix" not in data:
        raise ValueError(f"{path} is neither an OpenCV calibration file nor a ROS camera_info YAML (no camera_matrix)")

    def data_of(key, default=()):
        node = data.get(key) or {}
        return node.get("data", default) if isinstance(node, dict) else node

    msg = {
        "K": data_of("camera_matrix"),
        "D": data_of("distortion_coefficients"),
        "distortion_model": data.get("distortion_model", "plumb_bob"),
        "R": data_of("rectification_matrix", [1, 0, 0, 0, 1, 0, 0, 0, 1]),
        "P": data_of("projection_matrix", [0] * 12),
        "width": data.get("image_width") or width or 0,
        "height": data.get("image_height") or height or 0,
    }
    return camera_from_camera_info(msg)
