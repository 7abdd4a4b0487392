"""Detections from any detector, duck-typed: rangefuse depends on none of them."""

from __future__ import annotations

from typing import Any

import numpy as np

from ._core import cxcywh_to_xyxy, normalized_to_pixels, xywh_to_xyxy


def to_numpy(values: Any, name: str = "boxes") -> np.ndarray:
    """A numpy array from a numpy array, a list, or a torch / TF tensor (on any device).

    A ragged list (rows of different lengths) is a ValueError naming `name`.
    """
    for step in ("detach", "cpu", "numpy"):
        if hasattr(values, step) and not isinstance(values, np.ndarray):
            values = getattr(values, step)()
    try:
        return np.asarray(values)
    except ValueError as error:
        if "inhomogeneous" not in str(error) and "sequence" not in str(error):
            raise
        raise ValueError(f"{name} must be rows of equal length (one [x1, y1, x2, y2] box per row); some rows "
                         "differ in length") from None  # fmt: skip


def _boxes(xyxy) -> np.ndarray:
    """(N, 4) float64 boxes from (N, 4) or (4,) input; anything else is refused, never reshaped."""
    array = to_numpy(xyxy, "xyxy")
    if array.size == 0:
        return np.empty((0, 4))
    if array.dtype.kind not in "biuf":
        raise TypeError(f"xyxy must hold real numbers, got dtype {array.dtype}")
    if array.shape == (4,):
        array = array.reshape(1, 4)
    if array.ndim != 2 or array.shape[1] != 4:
        hint = (
            "; for a detector array with score and class columns use rf.Detections.coerce(array)"
            if array.ndim == 2 and array.shape[1] in (5, 6)
            else ""
        )
        shape = array.shape
        raise ValueError(f"xyxy must have shape (N, 4) or (4,), one [x1, y1, x2, y2] box per row; got {shape}{hint}")
    return array.astype(np.float64, copy=False)


def _column(values, n: int, name: str) -> np.ndarray:
    array = to_numpy(values, name)
    if array.size != n:
        raise ValueError(f"{name} must hold one value per box ({n}), got shape {array.shape}")
    return array.reshape(n)


def _class_ids(values, n: int) -> np.ndarray:
    """int64 class ids; NaN or inf (a detector's unknown class) becomes -1, as "not given"."""
    array = _column(values, n, "class_ids")
    if array.dtype.kind in "iub":
        return array.astype(np.int64)
    array = array.astype(np.float64)
    finite = np.isfinite(array)
    if np.any(array[finite] != np.round(array[finite])):
        raise ValueError("class_ids must be whole numbers (NaN for an unknown class)")
    out = np.full(n, -1, np.int64)
    out[finite] = array[finite].astype(np.int64)
    return out


class Detections:
    """Boxes (xyxy pixels, continuous coordinates) with optional scores and class ids.

    Parameters
    ----------
    xyxy : array_like, shape (N, 4) or (4,)
        Boxes only; an (N, 5) or (N, 6) detector array (with score and class
        columns) goes through `Detections.coerce`.
    scores : array_like, shape (N,), optional
        Confidences; NaN when not given.
    class_ids : array_like, shape (N,), optional
        Integer classes; -1 when not given or not finite (NaN: an unknown class).
    """

    def __init__(self, xyxy, scores=None, class_ids=None):
        boxes = _boxes(xyxy)
        n = len(boxes)
        self.xyxy = np.ascontiguousarray(boxes)
        self.scores = np.full(n, np.nan) if scores is None else _column(scores, n, "scores").astype(np.float64)
        self.class_ids = np.full(n, -1, np.int64) if class_ids is None else _class_ids(class_ids, n)

    def __len__(self) -> int:
        return len(self.xyxy)

    def __getitem__(self, index) -> Detections:
        return Detections(self.xyxy[index], self.scores[index], self.class_ids[index])

    def __repr__(self) -> str:
        n = len(self)
        return f"Detections({n} box{'' if n == 1 else 'es'})"

    @classmethod
    def from_ultralytics(cls, result) -> Detections:
        """From an ultralytics ``Results``: ``result.boxes.xyxy``, ``.conf`` and ``.cls`` (tensors or arrays)."""
        boxes = result.boxes
        return cls(boxes.xyxy, getattr(boxes, "conf", None), getattr(boxes, "cls", None))

    @classmethod
    def from_supervision(cls, detections) -> Detections:
        """From ``supervision.Detections``: ``.xyxy``, ``.confidence`` and ``.class_id``."""
        return cls(detections.xyxy, getattr(detections, "confidence", None), getattr(detections, "class_id", None))

    @classmethod
    def from_xywh(cls, boxes, scores=None, class_ids=None, *, center=False, image_size=None) -> Detections:
        """From [x, y, w, h] boxes, or [cx, cy, w, h] with ``center=True`` (YOLO).

        With ``image_size=(width, height)`` the boxes are normalised to [0, 1] and scaled to pixels.
        """
        boxes = to_numpy(boxes).astype(np.float64).reshape(-1, 4)
        xyxy = cxcywh_to_xyxy(boxes) if center else xywh_to_xyxy(boxes)
        if image_size is not None:
            xyxy = normalized_to_pixels(xyxy, *image_size)
        return cls(xyxy, scores, class_ids)

    @classmethod
    def coerce(cls, value) -> Detections:
        """Detections from whatever a detector returned.

        Accepts Detections, an ultralytics result (or a one-element list of them),
        supervision Detections, or an array of shape (N, 4), (N, 5) [+ score] or
        (N, 6) [+ score, class] (one such row alone is one detection).
        """
        if isinstance(value, Detections):
            return value
        if isinstance(value, (list, tuple)) and len(value) == 1 and hasattr(value[0], "boxes"):
            value = value[0]
        if hasattr(value, "boxes") and hasattr(value.boxes, "xyxy"):
            return cls.from_ultralytics(value)
        if hasattr(value, "xyxy"):
            return cls.from_supervision(value)
        array = to_numpy(value).astype(np.float64)
        if array.size == 0:
            return cls(np.empty((0, 4)))
        if array.ndim == 1 and array.shape[0] in (4, 5, 6):
            array = array.reshape(1, -1)  # one detection, as Detections([x1, y1, x2, y2]) takes it
        if array.ndim != 2 or array.shape[1] not in (4, 5, 6):
            raise ValueError(
                f"detections must be Detections, an ultralytics or supervision result, or an (N, 4|5|6) array; "
                f"got shape {array.shape}"
            )
        scores = array[:, 4] if array.shape[1] >= 5 else None
        classes = array[:, 5] if array.shape[1] == 6 else None
        return cls(array[:, :4], scores, classes)
