"""The per-frame pipeline: any detector, any depth source, one ranger, Observations out."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable

import numpy as np
from numpy.typing import NDArray

from . import rangers
from ._core import (
    FovCamera,
    LaserScan,
    PinholeCamera,
    Pose2D,
    Pose3D,
    _object_heights,
    _observation_rows,
    _process_frame,
)
from .detections import Detections
from .fusion import Fusion
from .ros import OBJECT_DETECTED, object_message
from .tracker import Tracker

if TYPE_CHECKING:
    import pandas

COLUMNS = ("bearing", "range", "depth", "x", "y", "valid", "class_id", "score", "xyxy")
POSE_FIELDS = {Pose2D: ("x", "y", "yaw"), Pose3D: ("x", "y", "z", "roll", "pitch", "yaw")}  # a pose without its cov


# Rows an Observations shows when printed.
REPR_ROWS = 10


class Observations:
    """Per-detection results of one frame, as columns of equal length.

    ``depth`` is the forward z-depth in the camera's optical frame;
    ``range = depth / cos(bearing)`` is the distance from the camera along the
    ray's horizontal direction. ``x`` and ``y`` are the REP-103 ground position
    (x forward, y left): in the base frame when the camera has a mount (and where
    a ranger located the object itself, its own position), otherwise in the
    camera's frame, where ``x = depth`` and ``y = -depth * tan(bearing)``.
    ``valid`` marks rows with a finite, positive depth. ``track_id`` is -1 until
    a Tracker assigns one; ``track_state`` is that track's state after the
    update ("tentative", "confirmed" or "coasting"; None for rows not
    tracked). ``cov`` is the (N, 2, 2) covariance of (x, y) from the
    ranger's noise model (None when it has none), ``depth_sigma`` and
    ``bearing_sigma`` the standard deviations it gave; ``sources`` says which
    rangers contributed (a bit per ranger of a Fusion, named in ``source_names``).
    ``height`` and ``height_sigma`` are each object's physical height and its
    sigma (m): the box height times the depth over fy, with the box's default
    edge noise and the range's variance (the covariance's major axis). They
    are NaN where the range came from the box height itself (a SizePrior
    alone, or a fused row only the size prior measured), and None for
    Observations built by hand; a Tracker associates on them (its size cue).
    ``frame`` is "base", or "world" when Pipeline.process was given a pose:
    x, y and cov are then in the world (odom) frame, depth, bearing and range
    still relative to the camera. ``bias_cov`` (N, 2, 2), or None, is the part
    of ``cov`` that is one error repeated in every frame, shared by every row
    (a fixed camera's calibration error, GroundPlane(calibration=)) or by one
    object's rows (its height against a SizePrior's): a Tracker filters on
    ``cov - bias_cov`` and adds ``bias_cov`` back to its tracks' covariance.
    """

    depth: NDArray[np.float64]
    bearing: NDArray[np.float64]
    range: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    valid: NDArray[np.bool_]
    class_id: NDArray[np.int64]
    score: NDArray[np.float64]
    xyxy: NDArray[np.float64]
    t: float | None
    track_id: NDArray[np.int64]
    track_state: NDArray[np.object_]
    cov: NDArray[np.float64] | None
    bias_cov: NDArray[np.float64] | None
    depth_sigma: NDArray[np.float64] | None
    bearing_sigma: NDArray[np.float64] | None
    sources: NDArray[np.int64] | None
    source_names: list[str] | None
    height: NDArray[np.float64] | None
    height_sigma: NDArray[np.float64] | None
    frame: str

    def __init__(self, depth, bearing, detections: Detections, t=None, *, camera=None, ground=None, cov=None,
                 depth_sigma=None, bearing_sigma=None, sources=None, source_names=None, height=None,
                 height_sigma=None, bias_cov=None):  # fmt: skip
        n = len(detections)
        self.depth = np.asarray(depth, dtype=np.float64).reshape(n)
        self.bearing = np.asarray(bearing, dtype=np.float64).reshape(n)
        xy = rangers.ground_positions(self.depth, self.bearing, detections.xyxy, camera, ground)
        if cov is not None:
            cov = np.asarray(cov, dtype=np.float64).reshape(n, 2, 2)
        # The compiled frame's rows (frame.hpp, observation_row): valid when every value, the range and the
        # covariance included, is finite and the depth positive; NaN otherwise, never inf.
        self.valid, self.range, self.x, self.y, cov = _observation_rows(self.depth, self.bearing, xy, cov)
        self.class_id = detections.class_ids
        self.score = detections.scores
        self.xyxy = detections.xyxy
        self.t = t
        self.track_id = np.full(n, -1, np.int64)
        self.track_state = np.full(n, None, object)
        self.cov = cov
        self.bias_cov = None
        if bias_cov is not None and cov is not None:
            bias = np.asarray(bias_cov, dtype=np.float64).reshape(n, 2, 2)
            self.bias_cov = np.where(self.valid[:, None, None], bias, np.nan)
        self.depth_sigma = None if depth_sigma is None else finite_or_nan(depth_sigma, n)
        self.bearing_sigma = None if bearing_sigma is None else finite_or_nan(bearing_sigma, n)
        self.sources = None if sources is None else np.asarray(sources, dtype=np.int64).reshape(n)
        self.source_names = source_names
        self.height = None if height is None else finite_or_nan(height, n)
        self.height_sigma = None if height_sigma is None else finite_or_nan(height_sigma, n)
        self.frame = "base"

    def move_to_world(self, pose) -> None:
        """x, y and cov from the base frame to the world frame of `pose` (rf.Pose2D), in place."""
        if self.frame != "base":
            raise ValueError(f"these observations are in the {self.frame} frame already")
        xy, cov = pose.to_world(np.where(self.valid[:, None], self.xy, np.nan), self.cov)
        if getattr(self, "bias_cov", None) is not None:  # turned with the base frame, without the pose's own cov
            exact = type(pose)(**{k: getattr(pose, k) for k in POSE_FIELDS[type(pose)]})
            self.bias_cov = exact.to_world(np.where(self.valid[:, None], self.xy, np.nan), self.bias_cov)[1]
        # checked again in the world frame (frame.hpp, row_to_world): a pose far away or of a huge
        # covariance makes a row invalid, never valid with an inf covariance
        self.valid, self.range, self.x, self.y, self.cov = _observation_rows(self.depth, self.bearing, xy, cov)
        self.frame = "world"

    @classmethod
    def from_columns(cls, columns: dict, detections: Detections, t=None, source_names=None) -> Observations:
        """Observations from the compiled frame path's columns (bind_frame.cpp), computed as __init__ would."""
        obs = cls.__new__(cls)
        obs.__dict__.update(columns)
        obs.class_id, obs.score, obs.xyxy = detections.class_ids, detections.scores, detections.xyxy
        obs.t, obs.source_names = t, source_names
        obs.track_state = np.full(len(obs.depth), None, object)
        return obs

    def __len__(self) -> int:
        return len(self.depth)

    def __repr__(self) -> str:
        head = f"Observations({len(self)} detections, {int(self.valid.sum())} valid, t={self.t}, {self.frame} frame)"
        if not len(self):
            return head
        lines = [head, "   row  valid  range m  bearing deg       x m       y m  sigma_x m  sigma_y m  track"]
        for i in range(min(len(self), REPR_ROWS)):
            sx, sy = (np.sqrt(self.cov[i, 0, 0]), np.sqrt(self.cov[i, 1, 1])) if self.cov is not None else (np.nan,) * 2
            lines.append(f"{i:6d}  {'yes' if self.valid[i] else 'no':>5}  {self.range[i]:7.2f}  "
                         f"{np.degrees(self.bearing[i]):11.2f}  {self.x[i]:8.2f}  {self.y[i]:8.2f}  {sx:9.3f}  "
                         f"{sy:9.3f}  {self.track_id[i]:5d}")  # fmt: skip
        if len(self) > REPR_ROWS:
            lines.append(f"   ... {len(self) - REPR_ROWS} more rows (obs.to_pandas() has them all)")
        return "\n".join(lines)

    @property
    def xy(self) -> np.ndarray:
        """Ground positions, shape (N, 2)."""
        return np.column_stack([self.x, self.y])

    # supervision's names for the same columns
    @property
    def confidence(self) -> np.ndarray:
        """The detector's scores (``score``), as supervision.Detections names them."""
        return self.score

    @property
    def tracker_id(self) -> np.ndarray:
        """The track ids (``track_id``), as supervision.Detections names them."""
        return self.track_id

    def to_records(self) -> list[dict[str, object]]:
        """One dict per detection (xyxy as x1, y1, x2, y2)."""
        records = []
        for i in range(len(self)):
            row = {name: getattr(self, name)[i].item() for name in COLUMNS if name != "xyxy"}
            row.update(zip(("x1", "y1", "x2", "y2"), self.xyxy[i].tolist()))
            row.update(t=self.t, track_id=int(self.track_id[i]), track_state=self.track_state[i])
            records.append(row)
        return records

    def to_ros(self, frame_id: str | None = None, stamp: float | None = None) -> list[dict[str, object]]:
        """The valid detections as dicts shaped like derived_object_msgs/ObjectWithCovariance.

        ``detection_level`` is OBJECT_DETECTED, ``id`` the track id where a
        Tracker assigned one (else the row), ``pose.covariance`` the 36 row-major
        entries with ``cov`` in the (x, y) block (zero without a noise model).
        ``frame_id`` defaults to "odom" for observations in the world frame
        (Pipeline.process with pose=) and "base_link" otherwise; ``stamp`` to
        the frame's time ``t``. No ROS import.
        """
        if frame_id is None:
            frame_id = "odom" if self.frame == "world" else "base_link"
        stamp = self.t if stamp is None else stamp
        cov = np.zeros((len(self), 2, 2)) if self.cov is None else self.cov
        return [
            object_message(
                self.track_id[i] if self.track_id[i] >= 0 else i,
                OBJECT_DETECTED,
                (self.x[i], self.y[i]),
                cov[i],
                frame_id,
                stamp,
            )  # fmt: skip
            for i in np.flatnonzero(self.valid)
        ]

    def to_pandas(self) -> pandas.DataFrame:
        """A pandas DataFrame of to_records() (pandas is optional)."""
        try:
            import pandas as pd
        except ImportError as error:
            raise ImportError("to_pandas() needs pandas: pip install pandas") from error
        return pd.DataFrame.from_records(self.to_records())


def finite_or_nan(values, n: int) -> np.ndarray:
    values = np.asarray(values, dtype=np.float64).reshape(n)
    return np.where(np.isfinite(values), values, np.nan)


class Pipeline:
    """camera + ranger (+ optional detector, depth source and tracker) -> Observations per frame.

    Parameters
    ----------
    camera : PinholeCamera or FovCamera
    ranger : any rangers.Ranger
        SizePrior, DepthMap, LaserSector, GroundPlane, InversePixelProjection, a
        Fusion of them, or your own object with ``needs`` and ``measure``.
    detector : callable, optional
        image -> anything Detections.coerce accepts (ultralytics, supervision,
        (N, 4|5|6) arrays), so any detector plugs in.
    depth : callable, optional
        image -> depth map, for rangers that need one (any depth net).
    tracker : Tracker, optional
        Updated with every frame's Observations (their ``track_id``), at the
        frame's ``t``.

    With built-in parts only (SizePrior, DepthMap with no sensor model or
    ``stereo()`` / ``proportional()``, LaserSector, a Fusion of these, and a
    ``Tracker``), a frame runs in one compiled call with the GIL released:
    every ranger, the fusion and the tracker update. Other parts run through
    their Python ``measure`` / ``update``, with the same results.
    """

    def __init__(self, camera: PinholeCamera | FovCamera, ranger: rangers.Ranger,
                 detector: Callable[[Any], Any] | None = None, depth: Callable[[Any], Any] | None = None,
                 tracker: Tracker | None = None) -> None:  # fmt: skip
        if not hasattr(camera, "box_bearing"):
            raise TypeError(f"camera must be an rf.PinholeCamera or rf.FovCamera, got {type(camera).__name__}")
        rangers.check_ranger(ranger)
        for name, value in (("detector", detector), ("depth", depth)):
            if value is not None and not callable(value):
                raise TypeError(f"{name} must be a callable image -> ..., got {type(value).__name__}")
        if tracker is not None and not hasattr(tracker, "update"):
            raise TypeError(f"tracker must be an rf.Tracker (or have update), got {type(tracker).__name__}")
        self.camera, self.ranger, self.detector, self.depth = camera, ranger, detector, depth
        self.tracker = tracker

    def process(self, image: Any = None, *, detections: Any = None, depth: Any = None, scan: LaserScan | None = None,
                t: float | None = None, pose: Pose2D | Pose3D | None = None, scan_t: float | None = None,
                scan_pose: Pose2D | Pose3D | None = None) -> Observations:  # fmt: skip
        """Observations of one frame: detect (or take detections), range, fuse, and track.

        ``pose`` (an rf.Pose2D, or an rf.Pose3D for a platform that rolls and
        pitches: the base frame in the world, e.g. from odometry)
        puts the observations in the world frame, their covariance including
        the pose's, so that a tracker tracks in the world frame while the
        platform moves; ``obs.frame`` then says "world" (else "base").

        ``scan_t``: the scan's own time, when it differs from the camera's
        ``t`` (sensors do not fire together; a walker moves 7.5 cm in 50 ms).
        Estimates are fused only at one time, so the rangers that read the scan
        (LaserSector) then measure on their own at ``scan_t`` and the others at
        ``t``: the returned Observations are the camera rangers' at ``t``, and
        ``obs.scan_observations`` the scan's at ``scan_t``. The tracker takes
        both, each at its time (a later one first is re-filtered in, see
        Tracker's max_delay). With ``pose``, ``scan_pose`` is the base frame's
        pose at ``scan_t``.
        """
        for name, value in (("pose", pose), ("scan_pose", scan_pose)):
            if value is not None and not isinstance(value, (Pose2D, Pose3D)):
                raise TypeError(f"{name} must be an rf.Pose2D or rf.Pose3D (the base frame in the world) or "
                                f"None, got {type(value).__name__}; from ROS odometry: "
                                f"rf.Pose2D.from_odometry(msg)")  # fmt: skip
        if scan_t is not None and scan is not None and scan_t != t:
            return self.process_scan_apart(image, detections, depth, scan, t, pose, scan_t, scan_pose)
        if detections is None:
            if self.detector is None:
                raise ValueError("pass detections= or build the Pipeline with a detector")
            detections = self.detector(image)
        detections = Detections.coerce(detections)
        if "depth" in rangers.needs(self.ranger) and depth is None and self.depth is not None:
            depth = self.depth(image)
        if depth is not None:
            depth = np.asanyarray(depth)
            if depth.ndim != 2:
                raise ValueError(f"depth must be a 2-D (H, W) z-depth map, got shape {depth.shape}; one value for "
                                 f"every box is not a map (an (H, W, 1) map: depth[..., 0])")  # fmt: skip
        plans = compiled_plans(self.ranger, self.camera, depth, scan)
        tracker = self.tracker
        if plans is not None and (tracker is None or type(tracker) is Tracker):
            return self.compiled_frame(plans, detections, depth, scan, t, pose)
        observations = self.python_frame(detections, depth, scan, t)
        if pose is not None:
            observations.move_to_world(pose)
        if tracker is not None:
            tracker.update(observations, t)
        return observations

    def process_scan_apart(self, image, detections, depth, scan, t, pose, scan_t, scan_pose) -> Observations:
        """process() with the scan at its own time: the camera rangers at t, the scan's at scan_t."""
        if t is None:
            raise ValueError("scan_t is the scan's time apart from the camera's: pass the camera's t= too")
        if not (isinstance(scan_t, (int, float)) and math.isfinite(scan_t)):
            raise ValueError(f"scan_t must be a finite time in seconds, got {scan_t!r}")
        if pose is not None and scan_pose is None:
            raise ValueError("with pose= and scan_t=, pass scan_pose= too: the base frame's pose at scan_t")
        camera_part, scan_part = self.split_by_time()
        if detections is None:
            if self.detector is None:
                raise ValueError("pass detections= or build the Pipeline with a detector")
            detections = self.detector(image)

        def at_camera_time() -> Observations:
            return camera_part.process(image, detections=detections, depth=depth, t=t, pose=pose)

        def at_scan_time() -> Observations:
            return scan_part.process(detections=detections, scan=scan, t=scan_t, pose=scan_pose)

        if scan_part is None:  # no ranger reads the scan: one time
            return at_camera_time()
        if camera_part is None:
            return at_scan_time()
        if scan_t < t:  # in time order
            scan_observations, observations = at_scan_time(), at_camera_time()
        else:
            observations, scan_observations = at_camera_time(), at_scan_time()
        observations.scan_observations = scan_observations
        return observations

    def split_by_time(self):
        """(Pipeline of the rangers that do not read the scan, Pipeline of those that do), either None
        when empty; the same tracker, camera, detector and depth source."""
        members = self.ranger.rangers if isinstance(self.ranger, Fusion) else [self.ranger]
        key = [self.ranger, self.tracker, self.camera, *members]
        cached = getattr(self, "_split", None)
        if cached is None or len(cached[0]) != len(key) or any(a is not b for a, b in zip(cached[0], key)):
            gate = getattr(self.ranger, "gate", 0.997)
            parts = []
            for group in ([r for r in members if "scan" not in rangers.needs(r)],
                          [r for r in members if "scan" in rangers.needs(r)]):  # fmt: skip
                ranger = None if not group else group[0] if len(group) == 1 else Fusion(group, gate=gate)
                parts.append(None if ranger is None else Pipeline(self.camera, ranger, self.detector, self.depth,
                                                                  self.tracker))  # fmt: skip
            self._split = (key, parts[0], parts[1])
        return self._split[1], self._split[2]

    def compiled_frame(self, plans, detections: Detections, depth, scan, t, pose=None) -> Observations:
        """The frame in one compiled call (bind_frame.cpp)."""
        positions, plan_list, gate = plans
        tracker = self.tracker
        names = getattr(self.ranger, "source_names", None) if gate is not None else None
        height_bits = box_height_bits(self.ranger)

        def run(frame_t: float, core=None, fallback_variance: float = 0.0) -> Observations:
            second_pass = None if tracker is None else tracker.second_pass(detections.scores)
            columns = _process_frame(plan_list, positions, gate, self.camera, detections.xyxy, depth, scan, pose,
                                     core, frame_t, fallback_variance, second_pass, height_bits)  # fmt: skip
            obs = Observations.from_columns(columns, detections, t=t, source_names=names)
            obs.frame = "base" if pose is None else "world"
            return obs

        if tracker is None:
            return run(0.0)
        return tracker.tracked(None, lambda frame_t: run(frame_t, tracker._core, tracker.measurement_sigma**2), t)

    def python_frame(self, detections: Detections, depth, scan, t) -> Observations:
        m = rangers.measure(self.ranger, self.camera, detections, depth=depth, scan=scan)
        obs = Observations(m.depth, m.bearing, detections, t=t, camera=self.camera, ground=m.ground,
                           cov=m.cov(self.camera, detections.xyxy), depth_sigma=m.depth_sigma,
                           bearing_sigma=m.bearing_sigma, sources=getattr(m, "sources", None),
                           source_names=getattr(m, "source_names", None),
                           bias_cov=getattr(m, "ground_bias_cov", None))  # fmt: skip
        if obs.cov is not None:
            sources = obs.sources if isinstance(self.ranger, Fusion) else None
            obs.height, obs.height_sigma = _object_heights(self.camera, detections.xyxy, obs.depth, obs.range,
                                                           obs.cov, sources, box_height_bits(self.ranger))  # fmt: skip
        return obs

    def __repr__(self) -> str:
        return f"Pipeline(camera={self.camera!r}, ranger={self.ranger!r})"


def box_height_bits(ranger) -> int:
    """The sources-mask bits of the rangers whose range comes from the box height (1: such a lone ranger).

    A ranger declares that with ``range_from_box_height = True`` (SizePrior and
    InversePixelProjection do); its rows then give no object height
    (rangers.hpp, range_beyond_box_height, applies the rule on both paths).
    """
    members = ranger.rangers if isinstance(ranger, Fusion) else [ranger]
    return sum(1 << k for k, r in enumerate(members) if getattr(r, "range_from_box_height", False))


def compiled_plans(ranger, camera, depth, scan):
    """(bit positions, plans, gate or None) when every part runs compiled, else None.

    Raises the ranger's own error when a lone ranger lacks its frame data.
    """
    if isinstance(ranger, Fusion):
        present = ranger.present(depth, scan)
        parts = [ranger.rangers[k] for k in present]
        gate = ranger.compiled_gate()
    else:
        present, parts, gate = [0], [ranger], None
    if not all(is_compiled(r) for r in parts):
        return None
    frame = {"depth": depth, "scan": scan}
    for r in parts:
        if gate is None and any(frame.get(need) is None for need in rangers.needs(r)):
            return None  # the ranger's measure says what is missing
        if isinstance(r, rangers.LaserSector):
            r.check(camera, scan)
    return present, [r.plan(camera, depth) for r in parts], gate


def is_compiled(ranger) -> bool:
    if type(ranger) in (rangers.SizePrior, rangers.LaserSector):
        return True
    return type(ranger) is rangers.DepthMap and ranger.compiled
