"""The per-frame pipeline: any detector, any depth source, one ranger, Observations out."""

from __future__ import annotations

import numpy as np

from . import rangers
from .detections import Detections

COLUMNS = ("bearing", "range", "depth", "x", "y", "valid", "class_id", "score", "xyxy")


class Observations:
    """Per-detection results of one frame, as columns of equal length.

    ``depth`` is the forward z-depth; ``range = depth / cos(bearing)`` is the
    distance along the ray; ``x = depth`` and ``y = -depth * tan(bearing)`` are
    the REP-103 ground position (x forward, y left) in the camera's frame.
    ``valid`` marks rows with a finite, positive depth. ``track_id`` is -1 until
    a Tracker assigns one.
    """

    def __init__(self, depth, bearing, detections: Detections, t=None):
        self.depth = np.asarray(depth, dtype=np.float64).reshape(len(detections))
        self.bearing = np.asarray(bearing, dtype=np.float64).reshape(len(detections))
        self.valid = np.isfinite(self.depth) & (self.depth > 0) & np.isfinite(self.bearing)
        with np.errstate(invalid="ignore"):
            self.range = np.where(self.valid, self.depth / np.cos(self.bearing), np.nan)
            self.x = np.where(self.valid, self.depth, np.nan)
            self.y = np.where(self.valid, -self.depth * np.tan(self.bearing), np.nan)
        self.class_id = detections.class_ids
        self.score = detections.scores
        self.xyxy = detections.xyxy
        self.t = t
        self.track_id = np.full(len(detections), -1, np.int64)

    def __len__(self) -> int:
        return len(self.depth)

    def __repr__(self) -> str:
        return f"Observations({len(self)} detections, {int(self.valid.sum())} valid, t={self.t})"

    @property
    def xy(self) -> np.ndarray:
        """Ground positions, shape (N, 2)."""
        return np.column_stack([self.x, self.y])

    def to_records(self) -> list[dict]:
        """One dict per detection (xyxy as x1, y1, x2, y2)."""
        records = []
        for i in range(len(self)):
            row = {name: getattr(self, name)[i].item() for name in COLUMNS if name != "xyxy"}
            row.update(zip(("x1", "y1", "x2", "y2"), self.xyxy[i].tolist()))
            row.update(t=self.t, track_id=int(self.track_id[i]))
            records.append(row)
        return records

    def to_pandas(self):
        """A pandas DataFrame of to_records() (pandas is optional)."""
        try:
            import pandas as pd
        except ImportError as error:
            raise ImportError("to_pandas() needs pandas: pip install pandas") from error
        return pd.DataFrame.from_records(self.to_records())


class Pipeline:
    """camera + ranger (+ optional detector and depth source) -> Observations per frame.

    Parameters
    ----------
    camera : PinholeCamera or FovCamera
    ranger : SizePrior, DepthMap, LaserSector or InversePixelProjection
    detector : callable, optional
        image -> anything Detections.coerce accepts (ultralytics, supervision,
        (N, 4|5|6) arrays), so any detector plugs in.
    depth : callable, optional
        image -> depth map, for rangers that need one (any depth net).
    """

    def __init__(self, camera, ranger, detector=None, depth=None):
        self.camera, self.ranger, self.detector, self.depth = camera, ranger, detector, depth

    def process(self, image=None, *, detections=None, depth=None, scan=None, t=None) -> Observations:
        if detections is None:
            if self.detector is None:
                raise ValueError("pass detections= or build the Pipeline with a detector")
            detections = self.detector(image)
        detections = Detections.coerce(detections)
        if "depth" in rangers.needs(self.ranger) and depth is None and self.depth is not None:
            depth = self.depth(image)
        z, bearing = rangers.measure(self.ranger, self.camera, detections, depth=depth, scan=scan)
        return Observations(z, bearing, detections, t=t)

    def __repr__(self) -> str:
        return f"Pipeline(camera={self.camera!r}, ranger={self.ranger!r})"
