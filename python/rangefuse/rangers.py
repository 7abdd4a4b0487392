"""Rangers: each turns detections plus a frame's data into z-depth and bearing per box.

Every ranger follows the `Ranger` protocol: ``needs`` (the frame data it reads:
"depth", "scan") and ``measure(camera, detections, depth=None, scan=None)``,
which returns a `Measurement`: the forward z-depth of each box in the camera's
optical frame (not the range along the ray), the camera bearing in radians
(positive right), and, for rangers that locate the object themselves (a LIDAR
return, a ground-plane intersection), its base-frame ground position. Boxes are
raw pixels; a camera with distortion undistorts them. A camera with a mount
(rf.Mount) reports positions in the base frame.
"""

from __future__ import annotations

import copy
import math
from typing import Protocol, runtime_checkable

import numpy as np

from . import _core, uncertainty
from ._core import (
    MISSING_DEPTH,
    MISSING_SCAN,
    Mount,
    _focal_y,
    _ground_points,
    _measure,
    _RangerPlan,
    box_depth,
    box_depth_statistics,
)
from .calibration import calibration_cov, camera_calibration


class Measurement:
    """One ranger's result for a frame: per-box z-depth, bearing and (optionally) ground position.

    Unpacks (and indexes) as ``depth, bearing = measurement`` for code written
    against the two-column form.

    Attributes
    ----------
    depth : ndarray (N,)
        Forward z-depth in the camera's optical frame; NaN where the ranger has none.
    bearing : ndarray (N,)
        Camera bearing in radians, positive right.
    ground : ndarray (N, 2) or None
        Base-frame (x, y) where the ranger located the object itself; None means
        "on the ray through the box centre at z-depth `depth`".
    depth_sigma, bearing_sigma : ndarray (N,) or None
        Standard deviations of depth and bearing from the ranger's noise model
        (None: the ranger has none).
    ground_cov : ndarray (N, 2, 2) or None
        Covariance of `ground`, for rangers that locate the object themselves.
    ground_bias_cov : ndarray (N, 2, 2) or None
        The part of the covariance that is one error repeated in every frame,
        shared by every row (a fixed camera's calibration error,
        GroundPlane(calibration=)) or by one object's rows (its height against
        a SizePrior's): a Tracker filters on the rest and adds it back to its
        tracks.
    shares_bearing : bool
        Whether `ground` is read at the box's centre column (a foot point), so
        that its error across the ray through the box is the box's bearing
        error, the same error as every ranger on that ray: a Fusion then counts
        it once (fusion.hpp, on_the_ray). Default False: an error of its own (a
        LIDAR return).
    """

    def __init__(self, depth, bearing, ground=None, *, depth_sigma=None, bearing_sigma=None, ground_cov=None,
                 ray_cov=None, ground_bias_cov=None, shares_bearing=False):  # fmt: skip
        self.depth = np.asarray(depth, dtype=np.float64).reshape(-1)
        self.bearing = np.asarray(bearing, dtype=np.float64).reshape(self.depth.shape)
        self.ground = None if ground is None else np.asarray(ground, dtype=np.float64).reshape(-1, 2)
        n = len(self.depth)
        self.depth_sigma = None if depth_sigma is None else np.asarray(depth_sigma, dtype=np.float64).reshape(n)
        self.bearing_sigma = None if bearing_sigma is None else np.asarray(bearing_sigma, dtype=np.float64).reshape(n)
        self.ground_cov = None if ground_cov is None else np.asarray(ground_cov, dtype=np.float64).reshape(n, 2, 2)
        for name, sigma in (("depth_sigma", self.depth_sigma), ("bearing_sigma", self.bearing_sigma)):
            if sigma is not None and np.any(sigma < 0):
                raise ValueError(f"{name} must be >= 0 (a standard deviation; NaN: none for that row), got "
                                 f"{sigma[sigma < 0][0]!r}")  # fmt: skip
        self.ground_bias_cov = None
        if ground_bias_cov is not None:
            self.ground_bias_cov = np.asarray(ground_bias_cov, dtype=np.float64).reshape(n, 2, 2)
        self.shares_bearing = bool(shares_bearing)
        self._ray_cov = ray_cov  # a compiled ranger's covariance of its ray point (uncertainty.hpp)

    def cov(self, camera, boxes) -> np.ndarray | None:
        """(N, 2, 2) covariance of the ground position (None when the ranger has no noise model)."""
        if self.ground_cov is not None:
            return self.ground_cov
        if self._ray_cov is not None:
            return self._ray_cov
        if self.depth_sigma is None or self.bearing_sigma is None:
            return None
        return uncertainty.depth_bearing_cov(self.depth, self.bearing, self.depth_sigma, self.bearing_sigma,
                                             camera, boxes)  # fmt: skip

    def __iter__(self):
        return iter((self.depth, self.bearing))

    def __getitem__(self, index):
        return (self.depth, self.bearing)[index]

    def __len__(self) -> int:
        return len(self.depth)


def ground_positions(depth, bearing, boxes, camera, ground) -> np.ndarray:
    """(N, 2) ground positions: the ranger's own, or the box's ray at each z-depth through the camera's mount.

    The ray's point is the compiled rangers' (uncertainty.hpp, ray_point): the
    level ray at the bearing, or each box's ray through a mounted camera.
    """
    if ground is not None:
        return np.asarray(ground, dtype=np.float64).reshape(-1, 2)
    return _ground_points(camera, boxes, depth, bearing)


@runtime_checkable
class Ranger(Protocol):
    """What a Pipeline needs of a ranger: the frame data it reads, and a measure method."""

    @property
    def needs(self) -> tuple[str, ...]:
        """The frame data it reads: "depth", "scan" (or none: the boxes alone)."""
        ...

    def measure(self, camera, detections, depth=None, scan=None) -> Measurement: ...


def compiled_measure(plan, camera, detections, depth=None, scan=None) -> Measurement:
    """A built-in ranger's Measurement from the compiled rangers (bind_frame.cpp, uncertainty.hpp)."""
    z, bearing, depth_sigma, bearing_sigma, ground, cov, bias = _measure(plan, camera, detections.xyxy, depth, scan)
    if ground is not None:
        return Measurement(z, bearing, ground, ground_cov=cov, ground_bias_cov=bias)
    return Measurement(z, bearing, depth_sigma=depth_sigma, bearing_sigma=bearing_sigma, ray_cov=cov,
                       ground_bias_cov=bias)  # fmt: skip


def focal_y(camera) -> float:
    """fy in pixels; for a FovCamera, the pinhole fy with the same vertical FOV (rangers.hpp's focal_y)."""
    return _focal_y(camera)


def bearings(camera, boxes: np.ndarray) -> np.ndarray:
    return np.asarray(camera.box_bearing(boxes), dtype=np.float64).reshape(len(boxes))


def optical_depth(camera, points: np.ndarray) -> np.ndarray:
    """z-depth in the camera's optical frame of base-frame points (N, 3): the body frame's x."""
    return camera.mount.from_base(points)[:, 0] if len(points) else np.empty(0)


class SizePrior:
    """Triangle similarity on the box height (Trajectories paper, eqs. 1-3): Z = fy * H / h.

    An upright object of height H at z-depth Z spans fy * H / Z pixels wherever it is
    in the image, so this gives z-depth, not slant range. With lens distortion, h
    is the height of the undistorted box.

    Noise model: the class's heights spread by ``height_sigma`` = sigma_H / H
    (0.07 for adults: a standard deviation of about 12 cm on 1.7 m) and each
    box edge by sigma_e = hypot(``pixel_sigma``, ``box_sigma`` * h) pixels for
    a box h pixels high (detector jitter grows with the box; the defaults, 1 px
    and 0.02 of the height, were measured on real detections, see
    docs/conventions.md). The height reads the top and bottom edges, sigma_h =
    sqrt(2) sigma_e, so sigma_Z / Z = sqrt((sigma_H / H)^2 + (sigma_h / h)^2)
    (first-order propagation of Z = fy H / h); the bearing reads the centre
    column, sigma_e / sqrt(2), through the camera model. The height spread's
    part, Z sigma_H / H along the ray, is the rows' ``ground_bias_cov``: one
    object is off by the same share in every frame, so a Tracker keeps it
    instead of averaging it away.

    Its range comes from the box height (``range_from_box_height``), so its
    observations carry no physical height for a tracker's size cue.
    """

    needs: tuple[str, ...] = ()
    noise_parameters = ("height_sigma", "pixel_sigma", "box_sigma")  # what rf.fit_noise fits
    range_from_box_height = True  # its observations' height is its prior (Observations.height)

    def __init__(self, real_height: float = 1.7, *, height_sigma: float = 0.07,
                 pixel_sigma: float = uncertainty.DEFAULT_PIXEL_SIGMA,
                 box_sigma: float = uncertainty.DEFAULT_BOX_SIGMA):  # fmt: skip
        if not (math.isfinite(real_height) and real_height > 0):
            raise ValueError("real_height must be finite and > 0 (metres, or the unit you want out)")
        self.real_height = float(real_height)
        self.height_sigma = uncertainty.check_sigma("height_sigma", height_sigma)
        self.pixel_sigma = uncertainty.positive_sigma("pixel_sigma", pixel_sigma)
        self.box_sigma = uncertainty.check_sigma("box_sigma", box_sigma)

    def plan(self, camera=None, depth=None):
        """The parameters as the compiled frame path reads them."""
        return _RangerPlan.size_prior(self.real_height, self.height_sigma, self.pixel_sigma, self.box_sigma)

    def measure(self, camera, detections, depth=None, scan=None) -> Measurement:
        return compiled_measure(self.plan(), camera, detections)

    def __repr__(self) -> str:
        noise = f"height_sigma={self.height_sigma}, pixel_sigma={self.pixel_sigma}, box_sigma={self.box_sigma}"
        return f"SizePrior(real_height={self.real_height}, {noise})"


# DepthMap's shared per-object error without a sensor model (sigma_Z / Z).
DEFAULT_RELATIVE_SIGMA = 0.05
# The side ratio of the centred part of a box DepthMap reads (DepthAI's bounding-box
# scale factor): on real stereo (OpenCV's Aloe pair, 46 objects in detector-like boxes
# padded by 0-20 %) the median of the box's central half has a median relative error of
# 0.010 against 0.012-0.033 for the whole box (examples/which_box_statistic.ipynb).
DEFAULT_ROI = 0.5


class DepthMap:
    """One box_depth statistic of a depth map per box (z-depth maps: stereo, RealSense, Monodepth).

    Parameters
    ----------
    stat : str
        Any `box_depth` statistic; 'median' is the robust default.
    scale : float
        Multiplies the map's values (0.001 for millimetres).
    **options
        Other `box_depth` keywords (q, valid_min, valid_max, shrink, threads, ...).
        A map whose size differs from the camera image's is an error naming both
        sizes unless ``boxes_size=(width, height)`` says the boxes' image size
        (the boxes are then rescaled onto the map). The map is indexed with the
        raw boxes (a depth map registered to the raw image).
    sensor : callable, optional
        The sensor's depth noise, z-depth -> sigma_Z: ``rf.uncertainty.stereo(f,
        b, disparity_sigma)`` (sigma_Z = Z^2 sigma_d / (f b)) or
        ``rf.uncertainty.proportional(k)`` (sigma_Z = k Z^2).
    relative_sigma : float, optional
        An error shared by the whole object, sigma_Z = relative_sigma * Z: a
        depth net's or an uncalibrated source's per-object scale error, or a box
        that mixes surfaces. Pixel averaging does not reduce it. Default: 0.05
        without a ``sensor`` (an unknown or learned depth source), 0 with one
        (the sensor model then carries the shared error). Without a sensor it
        must be > 0: a box of one repeated value would otherwise claim a zero
        variance.
    pixel_sigma, box_sigma : float
        Box-edge noise, hypot(pixel_sigma, box_sigma * h) pixels for a box h
        pixels high, for the bearing (sigma / sqrt(2) on the centre); defaults
        as SizePrior's.
    roi : float, optional
        The side ratio, in (0, 1], of the centred part of each box that is read
        (``box_depth(..., roi=)``): a detector's box holds background around
        the object, mostly at its edges. Default 0.5 (DepthAI's default ROI),
        1 for 'weighted' (whose own inner box and ring are the whole box's).
        The bearing is always the whole box's.

    Noise model: the spread of the valid pixels the box's roi reads, 1.4826 *
    MAD (a normal sigma, from box_depth(stat='mad') on a grid of about 512 of
    those pixels: the roi on the map read every s-th row and column, s the power of two nearest
    sqrt(pixels / 512) from below), over sqrt(n) for n valid pixels and times
    the statistic's inefficiency (sqrt(pi / 2) for median and percentile, 1 for
    means; 'center' reads one pixel, n = 1), combined in quadrature with the
    sensor's sigma_Z and with relative_sigma * Z. The first term treats
    pixels as independent samples; the sensor and relative terms carry the error
    they share.
    """

    needs = ("depth",)
    noise_parameters = ("relative_sigma", "pixel_sigma", "box_sigma")  # what rf.fit_noise fits

    def __init__(self, stat: str = "median", scale: float = 1.0, *, sensor: uncertainty.SensorModel | None = None,
                 relative_sigma: float | None = None, pixel_sigma: float = uncertainty.DEFAULT_PIXEL_SIGMA,
                 box_sigma: float = uncertainty.DEFAULT_BOX_SIGMA, roi: float | None = None,
                 **options):  # fmt: skip
        self.stat, self.scale, self.options = stat, scale, options
        self.roi = default_roi(stat) if roi is None else roi
        if sensor is not None and not callable(sensor):
            raise TypeError(f"sensor must be a callable z-depth -> sigma_Z, e.g. rf.uncertainty.stereo(...), "
                            f"got {sensor!r}")  # fmt: skip
        self.sensor = sensor
        if relative_sigma is None:
            relative_sigma = DEFAULT_RELATIVE_SIGMA if sensor is None else 0.0
        self.relative_sigma = uncertainty.check_sigma("relative_sigma", relative_sigma)
        if sensor is None and self.relative_sigma == 0:
            raise ValueError("relative_sigma must be > 0 without a sensor model (a box of one repeated value would "
                             "claim a zero variance); give sensor= or a relative_sigma such as 0.05")  # fmt: skip
        self.pixel_sigma = uncertainty.positive_sigma("pixel_sigma", pixel_sigma)
        self.box_sigma = uncertainty.check_sigma("box_sigma", box_sigma)
        # A wrong statistic or option fails here, not at the first frame: box_depth checks them on a 1-pixel map.
        probe = {k: v for k, v in options.items() if k not in ("boxes_size", "threads")}
        try:
            box_depth(np.ones((1, 1), np.uint8), [0, 0, 1, 1], stat, scale=scale, roi=self.roi, **probe)
        except (TypeError, ValueError) as error:
            raise type(error)(f"DepthMap({stat!r}, ...): {error}") from None

    def plan(self, camera, depth):
        """The parameters as the compiled frame path reads them, with the boxes placed on this depth map."""
        options = {k: v for k, v in self.options.items() if k != "threads"}
        if "boxes_size" not in options:
            options["boxes_size"] = boxes_on(camera, depth)
        options["scale"], options["roi"] = self.scale, self.roi
        coefficient = getattr(self.sensor, "z2_coefficient", 0.0) if self.sensor is not None else 0.0
        return _RangerPlan.depth_map(self.stat, options, coefficient, self.relative_sigma, self.pixel_sigma,
                                     self.box_sigma, self.options.get("threads"))  # fmt: skip

    @property
    def compiled(self) -> bool:
        """Whether the whole noise model runs compiled (no sensor, or stereo() / proportional())."""
        return self.sensor is None or hasattr(self.sensor, "z2_coefficient")

    def measure(self, camera, detections, depth=None, scan=None) -> Measurement:
        if depth is None:
            raise ValueError(MISSING_DEPTH)
        depth = np.asanyarray(depth)  # a masked array keeps its mask: masked pixels are "no data"
        m = compiled_measure(self.plan(camera, depth), camera, detections, depth=depth)
        if not self.compiled:  # a sensor model of your own, in quadrature with the pixels' spread
            with np.errstate(invalid="ignore"):
                m.depth_sigma = np.where(np.isfinite(m.depth), np.hypot(m.depth_sigma, self.sensor(m.depth)), np.nan)
            m._ray_cov = None
        return m

    def __repr__(self) -> str:
        options = "".join(f", {key}={value!r}" for key, value in self.options.items())
        sensor = "" if self.sensor is None else f", sensor={self.sensor!r}"
        noise = f"{sensor}, relative_sigma={self.relative_sigma}"
        return f"DepthMap(stat={self.stat!r}, scale={self.scale}{noise}, roi={self.roi}{options})"


def default_roi(stat: str) -> float:
    """DepthMap's default region of a box for `stat`: the whole box for a statistic that weighs a
    region of its own (one that reads `shrink`, in box_depth_statistics()), else DEFAULT_ROI."""
    own_region = any(row.name == stat and "shrink" in row.options for row in box_depth_statistics())
    return 1.0 if own_region else DEFAULT_ROI


def boxes_on(camera, depth) -> tuple[float, float] | None:
    """The boxes' image size for box_depth: None when the map is the camera's size.

    A map of another size (a depth net's lower resolution, a transposed array)
    is an error naming both sizes, unless the DepthMap was told the boxes'
    image size (``boxes_size=``): never a silent rescale. A camera without a
    size cannot say where its boxes fall on the map either.
    """
    map_w, map_h = depth.shape[1], depth.shape[0]
    if camera.width is None or camera.height is None:
        raise ValueError(
            f"DepthMap cannot place the boxes on the {map_w}x{map_h} depth map: the camera has no "
            "image size. Give the camera width and height (e.g. PinholeCamera(..., width=W, height=H))"
        )
    if (map_h, map_w) == (camera.height, camera.width):
        return None
    raise ValueError(
        f"the depth map is {map_w}x{map_h} but the camera's images are {camera.width:g}x{camera.height:g}. If the "
        f"map is registered to the image at another resolution, say so: DepthMap(..., boxes_size=({camera.width:g}, "
        f"{camera.height:g})) rescales the boxes onto it; otherwise resize or transpose the map"
    )


def legacy_scanner_mount(mount_yaw: float, lateral_offset: float) -> Mount:
    """The scanner's Mount, in a base frame that is the camera's, from the old aliases.

    mount_yaw is the camera's yaw in the scan frame (the camera looks along scan
    angle mount_yaw) and lateral_offset the camera's position left of the scanner,
    along the scanner's y: so the scanner sits at yaw -mount_yaw, lateral_offset
    to the camera's right.
    """
    c, s = math.cos(-mount_yaw), math.sin(-mount_yaw)
    return Mount(x=s * lateral_offset, y=-c * lateral_offset, yaw=-mount_yaw)


class LaserSector:
    """The nearest 2D LIDAR return over each box's bearing span (Trajectories paper, camera + LIDAR).

    Parameters
    ----------
    mount : rf.Mount, optional
        The scanner's pose in the base frame (the camera's mount gives the
        camera's). Default: the scanner sits at the base frame's origin.
    mount_yaw, lateral_offset : float, optional
        Aliases from before mounts: the camera's yaw in the scan frame (radians,
        CCW) and the camera's position left of the scanner. They describe the
        scanner in the camera's frame and need a camera without a mount.

    The rays through each box's left and right edges (at the box's centre row)
    become scan angles in the scanner's frame; the sector between them may cross
    the scan's +-pi seam. The sector ignores the small parallax between camera
    and scanner; the nearest return's position is exact, in the base frame, and
    its z-depth is measured in the camera's optical frame. An inverted or NaN box
    has no sector: NaN.

    Noise model: ``range_sigma`` on the return's range (the UTM-30LX's datasheet
    gives +-30 mm up to 10 m) and the beam's angular quantisation,
    angle_increment / sqrt(12), each in quadrature with the spread of the
    object's returns: the population standard deviations of the ranges and of
    the angles of the sector's returns no farther than ``cluster_depth`` (0.3 m,
    a person's depth) behind the nearest one (zero for a single return). The
    nearest return can lie anywhere on the object. Propagated through (r cos a,
    r sin a) and the scanner's mount to the ground covariance.
    """

    needs = ("scan",)
    noise_parameters = ("range_sigma",)  # what rf.fit_noise fits

    def __init__(
        self,
        mount: Mount | None = None,
        *,
        mount_yaw: float | None = None,
        lateral_offset: float | None = None,
        range_sigma: float = 0.03,
        cluster_depth: float = 0.3,
    ):
        self.range_sigma = uncertainty.positive_sigma("range_sigma", range_sigma)
        self.cluster_depth = uncertainty.check_sigma("cluster_depth", cluster_depth)
        if mount is not None and (mount_yaw is not None or lateral_offset is not None):
            raise ValueError("give the scanner's mount, or the old mount_yaw/lateral_offset aliases, not both")
        self.legacy = mount is None and (mount_yaw is not None or lateral_offset is not None)
        if self.legacy:
            mount = legacy_scanner_mount(float(mount_yaw or 0.0), float(lateral_offset or 0.0))
        self.mount = mount if mount is not None else Mount()

    def plan(self, camera=None, depth=None):
        """The parameters as the compiled frame path reads them."""
        return _RangerPlan.laser_sector(self.mount, self.range_sigma, self.cluster_depth)

    def check(self, camera, scan) -> None:
        if scan is None:
            raise ValueError(MISSING_SCAN)
        if self.legacy and not camera.mount.is_identity:
            raise ValueError("mount_yaw/lateral_offset describe the scanner in the camera's frame; with a camera "
                             "mount, give the scanner's rf.Mount instead")  # fmt: skip

    def measure(self, camera, detections, depth=None, scan=None) -> Measurement:
        self.check(camera, scan)
        return compiled_measure(self.plan(), camera, detections, scan=scan)

    def __repr__(self) -> str:
        return f"LaserSector(mount={self.mount!r})"


# A mount set by hand: GroundPlane's pitch and height sigmas without a calibration.
HAND_SET_PITCH_SIGMA = math.radians(0.5)
HAND_SET_HEIGHT_SIGMA = 0.02


def mount_sigma(name: str, doc: str) -> property:
    """A GroundPlane sigma of the mount: checked when set, and no longer a hand-set default once set."""

    def get(self) -> float:
        return self.__dict__["_" + name]

    def set_(self, value: float) -> None:
        self.__dict__["_" + name] = uncertainty.check_sigma(name, value)
        self._hand_set = getattr(self, "_hand_set", frozenset()) - {name}

    return property(get, set_, doc=doc)


class GroundPlane:
    """Where each box's foot ray meets the ground (the geometric FPV-to-BEV inverse pixel projection).

    The foot point is the raw bottom-centre pixel ((x1 + x2)/2, y2), undistorted on
    its own; its ray, through the camera's mount, meets the base frame's plane
    z = 0. This is what the FPV-to-BEV paper's fitted K1-K3 approximate, from the
    camera's height and pitch instead of a fit.

    Parameters
    ----------
    mount : rf.Mount, optional
        The camera body's pose (height z > 0 above the ground, pitch > 0 looking
        down). Default: the camera's own mount, which must then be above the ground.
    max_range : float
        Ground units: a foot point farther than this from the camera (horizontally)
        is NaN, not a range. Default 100 (metres): beyond it a person's foot ray
        is within a fraction of a degree of the horizon, where a small pitch
        error moves the point by kilometres.
    min_depression : float
        Radians: a foot ray less than this far below the horizon (or above it) gives
        NaN, never a negative or unbounded range. Default 1e-3 (about 0.06 deg, a
        range of 1000 camera heights).
    calibration : rf.fit_camera's result, or its (7, 7) ``cov``, optional
        The calibration of this camera: the covariance of its (focal, x, y, z,
        roll, pitch, yaw). Each foot point then carries J C J^T, the error the
        calibration leaves, through the foot pixel's own Jacobian J (C++
        calibration_ground_cov), in place of pitch_sigma and height_sigma (both
        then default to 0). That error is one bias shared by every box of every
        frame, so rows of one frame are not independent in it. Default: the
        camera's own, when it is rf.fit_camera's (an rf.CalibratedCamera) and
        no ``mount`` replaces its mount; else none.
    pitch_sigma, height_sigma, pixel_sigma, box_sigma : float
        Noise model: the mount's pitch (radians, default 0.5 deg, for a mount
        set by hand; 0 with a calibration) and height (default 2 cm; 0 with a
        calibration) and the box edges
        (hypot(pixel_sigma, box_sigma * h) pixels, as SizePrior's). A foot ray
        at depression theta meets the ground at horizontal distance d = h /
        tan(theta), so sigma_d^2 = (d sigma_h / h)^2 + ((d^2 + h^2) / h)^2
        sigma_theta^2 with sigma_theta^2 = pitch_sigma^2 + (sigma_e / fy)^2 for
        the foot row's edge sigma sigma_e; across the line of sight, d times the
        bearing's sigma (the centre column). Both are the C++ core's
        (uncertainty.hpp, ground_plane_cov and calibration_ground_cov).
    """

    needs: tuple[str, ...] = ()
    noise_parameters = ("pitch_sigma", "height_sigma", "pixel_sigma", "box_sigma")  # what rf.fit_noise fits

    def __init__(
        self,
        mount: Mount | None = None,
        min_depression: float = 1e-3,
        *,
        calibration=None,
        pitch_sigma: float | None = None,
        height_sigma: float | None = None,
        pixel_sigma: float = uncertainty.DEFAULT_PIXEL_SIGMA,
        box_sigma: float = uncertainty.DEFAULT_BOX_SIGMA,
        max_range: float = 100.0,
    ):
        if not (isinstance(max_range, (int, float)) and max_range > 0):
            raise ValueError(f"max_range must be > 0 (ground units; math.inf for none), got {max_range!r}")
        self.max_range = float(max_range)
        if mount is not None and not isinstance(mount, Mount):
            raise TypeError(f"mount must be an rf.Mount (e.g. rf.Mount(z=1.5, pitch=0.1)) or None, got "
                            f"{type(mount).__name__} {mount!r:.60}")  # fmt: skip
        if mount is not None and not mount.z > 0:
            raise ValueError(f"GroundPlane needs the camera above the ground: mount.z must be > 0, got {mount.z}")
        self.mount, self.min_depression = mount, float(min_depression)
        self.calibration_cov = None if calibration is None else calibration_cov(calibration)
        calibrated = self.calibration_cov is not None
        self.pitch_sigma = (0.0 if calibrated else HAND_SET_PITCH_SIGMA) if pitch_sigma is None else pitch_sigma
        self.height_sigma = (0.0 if calibrated else HAND_SET_HEIGHT_SIGMA) if height_sigma is None else height_sigma
        # the sigmas left at a hand-set mount's defaults, which a camera's calibration zeroes (for_camera)
        self._hand_set = frozenset(
            name for name, v in (("pitch_sigma", pitch_sigma), ("height_sigma", height_sigma)) if v is None
        )
        self.pixel_sigma = uncertainty.positive_sigma("pixel_sigma", pixel_sigma)
        self.box_sigma = uncertainty.check_sigma("box_sigma", box_sigma)

    pitch_sigma = mount_sigma("pitch_sigma", "Radians: the mount's pitch error beyond its calibration.")
    height_sigma = mount_sigma("height_sigma", "Ground units: the mount's height error beyond its calibration.")

    def for_camera(self, camera) -> GroundPlane:
        """This ranger as it measures with `camera`: with the calibration of an rf.CalibratedCamera.

        Where neither ``calibration=`` nor ``mount=`` was given, the camera's
        calibration is taken and the hand-set pitch and height sigmas that were
        left at their defaults become 0. Otherwise the ranger itself.
        """
        calibration = camera_calibration(camera)
        if calibration is None or self.calibration_cov is not None or self.mount is not None:
            return self
        out = copy.copy(self)
        out.calibration_cov = calibration
        for name in self._hand_set:
            setattr(out, name, 0.0)
        return out

    def measure(self, camera, detections, depth=None, scan=None) -> Measurement:
        ranger = self.for_camera(camera)
        if ranger is not self:
            return ranger.measure(camera, detections, depth=depth, scan=scan)
        camera = camera.with_mount(self.mount) if self.mount is not None else camera
        if not camera.mount.z > 0:
            raise ValueError(
                "GroundPlane needs the camera's height: give GroundPlane(mount=rf.Mount(z=..., pitch=...)) "
                "or a camera with such a mount"
            )
        boxes = detections.xyxy
        points = np.asarray(
            camera.ground_points((boxes[:, 0] + boxes[:, 2]) / 2, boxes[:, 3], self.min_depression)
        ).reshape(len(boxes), 3)
        with np.errstate(invalid="ignore"):
            too_far = np.hypot(points[:, 0] - camera.mount.x, points[:, 1] - camera.mount.y) > self.max_range
        points[too_far] = np.nan
        noise, bias = self.ground_cov(camera, boxes, points), self.bias_cov(camera, boxes)
        return Measurement(optical_depth(camera, points), bearings(camera, boxes), ground=points[:, :2],
                           ground_cov=noise if bias is None else noise + bias, ground_bias_cov=bias,
                           shares_bearing=True)  # fmt: skip

    def ground_cov(self, camera, boxes, points) -> np.ndarray:
        """(N, 2, 2): the noise of each foot point from the box edges and the mount's pitch and height sigmas."""
        noise = (self.pitch_sigma, self.height_sigma, self.pixel_sigma, self.box_sigma)
        return _core._ground_plane_cov(camera, boxes, np.ascontiguousarray(points[:, :2]), *noise)

    def bias_cov(self, camera, boxes) -> np.ndarray | None:
        """(N, 2, 2): the calibration's error at each foot point, shared by every box (None without one)."""
        if self.calibration_cov is None:
            return None
        if not isinstance(camera, _core.PinholeCamera):
            raise TypeError(f"GroundPlane(calibration=...) needs the calibrated rf.PinholeCamera, got {camera!r}")
        u, v = (boxes[:, 0] + boxes[:, 2]) / 2, boxes[:, 3]
        return _core._calibration_cov(camera, self.calibration_cov, u, v, self.min_depression)

    def __repr__(self) -> str:
        return f"GroundPlane(mount={self.mount!r}, min_depression={self.min_depression}, max_range={self.max_range})"


class InversePixelProjection(_core.InversePixelProjection):
    """The FPV-to-BEV paper's inverse pixel projection (eqs. 1-4) as a Ranger.

    The compiled formulas (``diagonal``, ``forward``, ``lateral``, ``bearing``,
    ``locate``, ``fit``) with a noise model: its distance K2 / h is a size
    prior, so it takes SizePrior's (``height_sigma`` the relative spread of
    K2 over objects, ``pixel_sigma`` and ``box_sigma`` the box edges' noise),
    settable per instance, by keyword or attribute, and kept by pickle. As
    SizePrior's, its height spread's part is the rows' ``ground_bias_cov``. Its
    range comes from the box height (``range_from_box_height``), so its rows
    carry no measured height.
    """

    needs: tuple[str, ...] = ()
    noise_parameters = ("height_sigma", "pixel_sigma", "box_sigma")  # what rf.fit_noise fits
    range_from_box_height = True

    def __init__(self, k1: float = 800.0, k2: float = 7500.0, k3: float = 1300.0, *, height_sigma: float = 0.07,
                 pixel_sigma: float = uncertainty.DEFAULT_PIXEL_SIGMA,
                 box_sigma: float = uncertainty.DEFAULT_BOX_SIGMA):  # fmt: skip
        super().__init__(k1, k2, k3)
        self.height_sigma = uncertainty.check_sigma("height_sigma", height_sigma)
        self.pixel_sigma = uncertainty.positive_sigma("pixel_sigma", pixel_sigma)
        self.box_sigma = uncertainty.check_sigma("box_sigma", box_sigma)

    @classmethod
    def fit(cls, boxes, distances, lateral=None, k1: float = 800.0, k3: float = 1300.0) -> InversePixelProjection:
        """Least-squares constants from measured boxes (the compiled ``fit``), with the default noise model."""
        fitted = _core.InversePixelProjection.fit(boxes, distances, lateral, k1=k1, k3=k3)
        return cls(fitted.k1, fitted.k2, fitted.k3)

    def measure(self, camera, detections, depth=None, scan=None) -> Measurement:
        """Each box's forward distance, bearing and their noise.

        It brings its own bearing, atan(x / K3), and reads K2 / h as the slant distance,
        so its z-depth is the paper's forward distance and its ground position
        (forward, -lateral) in the camera's level frame; a camera mount then places
        that in the base frame (the camera's intrinsics are unused).
        """
        boxes = detections.xyxy
        n = len(boxes)
        forward, lateral = (np.asarray(v, dtype=np.float64).reshape(n) for v in self.locate(boxes))
        ground = None
        mount = getattr(camera, "mount", None)
        bearing = np.asarray(self.bearing(boxes), dtype=np.float64).reshape(n)
        # Noise model: like the size prior's (K2 / h is a size prior): top and bottom edges on the box height h.
        depth_sigma = _core._size_prior_sigma(forward, boxes, self.height_sigma, self.pixel_sigma, self.box_sigma)
        bearing_sigma = uncertainty.bearing_sigma(camera, boxes, self.pixel_sigma, bearing_of=self.bearing,
                                                  box_sigma=self.box_sigma)  # fmt: skip
        cov = uncertainty.depth_bearing_cov(forward, bearing, depth_sigma, bearing_sigma)
        # SizePrior's bias: the object's own K2 is off by the same share in every frame
        bias = uncertainty.depth_bearing_cov(forward, bearing, forward * self.height_sigma, 0.0)
        if mount is not None and not mount.is_identity and n:
            ground = mount.to_base(np.column_stack([forward, -lateral, np.zeros(n)]))[:, :2]
            turn = mount.rotation[:2, :2]
            cov, bias = turn @ cov @ turn.T, turn @ bias @ turn.T
        return Measurement(forward, bearing, ground=ground, depth_sigma=depth_sigma, bearing_sigma=bearing_sigma,
                           ground_cov=cov, ground_bias_cov=bias, shares_bearing=True)  # fmt: skip


def measure(ranger, camera, detections, depth=None, scan=None) -> Measurement:
    """A Measurement from any ranger (anything with ``measure``; kept for code that called this)."""
    return as_measurement(ranger.measure(camera, detections, depth=depth, scan=scan))


def as_measurement(result) -> Measurement:
    """A plug-in ranger may return a Measurement or a (depth, bearing) pair."""
    return result if isinstance(result, Measurement) else Measurement(*result)


def check_ranger(ranger, name: str = "ranger") -> None:
    """TypeError unless `ranger` is one: an object with a callable measure (and optionally needs)."""
    if not callable(getattr(ranger, "measure", None)):
        raise TypeError(f"{name} must be a ranger (SizePrior, DepthMap, LaserSector, GroundPlane, "
                        f"InversePixelProjection, a Fusion, or an object with needs and measure), "
                        f"got {type(ranger).__name__} {ranger!r:.60}")  # fmt: skip


def needs(ranger) -> tuple[str, ...]:
    return tuple(getattr(ranger, "needs", ()))
