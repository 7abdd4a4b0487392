# Generated from the compiled module by scripts/make_stubs.py (make stubs): edit the bindings, not this.
"""
Compiled core of rangefuse: cameras, boxes, ranging, polar, LIDAR scans, box depth, fits and metrics.
"""

from __future__ import annotations

import collections.abc
import types
import typing

import numpy
import numpy.typing

from . import metrics

__all__: list[str] = [
    "BoxDepthStatistic",
    "DEFAULT_BOX_SIGMA",
    "DEFAULT_PIXEL_SIGMA",
    "FovCamera",
    "InversePixelProjection",
    "LaserScan",
    "LinearModel",
    "MAX_FUSION_SOURCES",
    "MISSING_DEPTH",
    "MISSING_SCAN",
    "Mount",
    "PinholeCamera",
    "Polynomial",
    "Pose2D",
    "Pose3D",
    "Trajectory",
    "available_isas",
    "bev_from_camera",
    "box_depth",
    "box_depth_statistics",
    "cartesian_to_polar",
    "chi2_cdf",
    "chi2_quantile",
    "chi2_z",
    "clip_boxes",
    "cxcywh_to_xyxy",
    "default_threads",
    "depth_from_disparity",
    "disp_to_depth",
    "distance_from_size",
    "fit_camera",
    "fit_linear",
    "fit_mount",
    "fit_polynomial",
    "fit_scale_shift",
    "focal_from_reference",
    "iou",
    "isa",
    "linear_sum_assignment",
    "metrics",
    "normalized_to_pixels",
    "polar_to_cartesian",
    "rpy_from_quaternion",
    "scale_boxes",
    "select_degree",
    "set_isa",
    "shrink_boxes",
    "smooth_trajectory",
    "xywh_to_xyxy",
    "yaw_from_quaternion",
]
_Scalar: typing.TypeAlias = float | numpy.floating[typing.Any] | numpy.integer[typing.Any]

class Pose3D:
    """
    The base frame's full pose in the world (odom) frame: a platform that rolls and pitches.

    Pose3D(x=0, y=0, z=0, roll=0, pitch=0, yaw=0, cov=None): position and
    orientation R = Rz(yaw) Ry(pitch) Rx(roll) (radians, REP-103's fixed axes, as
    Mount's), as ROS's odom -> base_link; cov is the 6x6 covariance of (x, y, z,
    roll, pitch, yaw) in PoseWithCovariance's order (None: exactly known). A
    base-frame ground point (a, b) (on the base's z = 0 plane) is R (a, b, 0) + (x,
    y, z) in the world, whose (x, y) is its world ground position; its covariance
    A C A^T + J P J^T (uncertainty.hpp). With roll = pitch = 0 it equals the Pose2D
    of (x, y, yaw), to rounding. Pipeline.process(..., pose=...) takes either.
    """

    __hash__: typing.ClassVar[None] = None
    @staticmethod
    def from_odometry(msg: typing.Any) -> Pose3D:
        """
        From nav_msgs/Odometry or geometry_msgs/PoseWithCovariance[Stamped] (a message or a dict): the position, the roll, pitch and yaw of the orientation (rpy_from_quaternion) and the whole 6x6 covariance, as rangefuse.ros.pose3d_from_odometry.
        """
    def __eq__(self, arg0: Pose3D) -> bool: ...
    def __getstate__(self) -> tuple[float, float, float, float, float, float, numpy.typing.NDArray[numpy.float64]]: ...
    def __init__(
        self,
        x: float = 0.0,
        y: float = 0.0,
        z: float = 0.0,
        roll: float = 0.0,
        pitch: float = 0.0,
        yaw: float = 0.0,
        cov: numpy.typing.ArrayLike | None = None,
    ) -> None: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    def to_world(
        self, xy: numpy.typing.ArrayLike, cov: numpy.typing.ArrayLike | None = None
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64] | None]:
        """
        (xy (N, 2), cov (N, 2, 2) or None) of base-frame ground points in the world frame.
        """
    @property
    def cov(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The 6x6 covariance of (x, y, z, roll, pitch, yaw).
        """
    @property
    def pitch(self) -> float:
        """
        Radians.
        """
    @property
    def roll(self) -> float:
        """
        Radians.
        """
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def yaw(self) -> float:
        """
        Radians.
        """
    @property
    def z(self) -> float: ...

class Pose2D:
    """
    The base frame's pose in the world (odom) frame, for a moving platform.

    Pose2D(x=0, y=0, yaw=0, cov=None): position (x, y) in the world frame's units
    and heading yaw in radians (counter-clockwise from the world's x axis), as
    ROS's odom -> base_link; cov is the 3x3 covariance of (x, y, yaw) (None:
    exactly known). Pipeline.process(..., pose=pose) reports observations in the
    world frame, their covariance including the pose's: R C R^T + J P J^T with J
    the sensitivity of a world point to (x, y, yaw) (uncertainty.hpp).
    """

    __hash__: typing.ClassVar[None] = None
    @staticmethod
    def from_odometry(msg: typing.Any) -> Pose2D:
        """
        From nav_msgs/Odometry or geometry_msgs/PoseWithCovariance[Stamped] (a message or a dict): x, y, the yaw of the orientation and the (x, y, yaw) block of the covariance, as rangefuse.ros.pose_from_odometry.
        """
    @staticmethod
    def interpolate(a: Pose2D, b: Pose2D, fraction: float) -> Pose2D:
        """
        The pose `fraction` of the way from a to b: x, y and the covariance linearly, the yaw along the shorter turn. Between odometry at t_a and t_b, fraction = (t - t_a) / (t_b - t_a).
        """
    def __eq__(self, arg0: Pose2D) -> bool: ...
    def __getstate__(self) -> tuple[float, float, float, numpy.typing.NDArray[numpy.float64]]: ...
    def __init__(
        self, x: float = 0.0, y: float = 0.0, yaw: float = 0.0, cov: numpy.typing.ArrayLike | None = None
    ) -> None: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    def to_world(
        self, xy: numpy.typing.ArrayLike, cov: numpy.typing.ArrayLike | None = None
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64] | None]:
        """
        (xy (N, 2), cov (N, 2, 2) or None) of base-frame ground points in the world frame.
        """
    @property
    def cov(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The 3x3 covariance of (x, y, yaw).
        """
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def yaw(self) -> float:
        """
        Radians, counter-clockwise from the world's x axis.
        """

class Mount:
    """
    A sensor's pose in the vehicle's base frame (ROS REP-103 base_link).

    The base frame has x forward, y left, z up. (x, y, z) is the sensor's position
    and (roll, pitch, yaw) its orientation as ROS's fixed-axis RPY in radians:
    R = Rz(yaw) @ Ry(pitch) @ Rx(roll), and a point p in the sensor's frame sits at
    R @ p + (x, y, z).

    For a camera this is the pose of its body frame (ROS camera_link: x along the
    optical axis, y to the image's left, z to the image's top). Positive pitch
    tilts the optical axis down, positive yaw turns it left, positive roll turns
    the image clockwise as the camera sees it. A camera 1.2 m up, looking 10 deg
    down: Mount(z=1.2, pitch=math.radians(10)). For a 2D LIDAR it is the pose of
    its scan frame.

    Parameters
    ----------
    x, y, z : float
        Position in the base frame (the caller's length unit).
    roll, pitch, yaw : float
        Radians.
    """

    __hash__: typing.ClassVar[None] = None
    def __eq__(self, arg0: Mount) -> bool: ...
    def __getstate__(self) -> tuple[float, float, float, float, float, float]: ...
    def __init__(
        self, x: float = 0.0, y: float = 0.0, z: float = 0.0, roll: float = 0.0, pitch: float = 0.0, yaw: float = 0.0
    ) -> None: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    def from_base(self, points: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        Base-frame points (N, 3) in the sensor's frame: R.T @ (p - (x, y, z)).
        """
    def to_base(self, points: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        Sensor-frame points (N, 3) in the base frame: R @ p + (x, y, z).
        """
    @property
    def is_identity(self) -> bool:
        """
        True for the default pose (the sensor's own frame).
        """
    @property
    def pitch(self) -> float:
        """
        Radians; positive tilts a camera's optical axis down.
        """
    @property
    def roll(self) -> float:
        """
        Radians.
        """
    @property
    def rotation(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        R = Rz(yaw) @ Ry(pitch) @ Rx(roll), shape (3, 3): sensor-frame directions to base-frame ones.
        """
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def yaw(self) -> float:
        """
        Radians; positive turns left (counter-clockwise seen from above).
        """
    @property
    def z(self) -> float: ...

class FovCamera:
    """
    The FPV-to-BEV paper's linear bearing model.

    bearing(u) = hfov/2 * (u - width/2) / (width/2): linear in the pixel column,
    exact at the centre and the edges. A pinhole camera (`PinholeCamera`) gives
    atan((u - cx)/fx) instead; the two agree at the centre and the edges only.

    Parameters
    ----------
    width, height : float
        Image size in pixels, > 0.
    hfov_deg : float
        Horizontal field of view in degrees, in (0, 180).
    vfov_deg : float, optional
        Vertical field of view in degrees, in (0, 180). By default it is derived
        for square pixels: tan(vfov/2) = tan(hfov/2) * height / width.
    mount : rf.Mount, optional
        The camera body's pose in the base frame; observations are then reported
        in the base frame.
    """
    def __getstate__(self) -> tuple[float, float, float, float, Mount]: ...
    def __init__(
        self, width: float, height: float, hfov_deg: float, vfov_deg: float | None = None, *, mount: Mount | None = None
    ) -> None: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    @typing.overload
    def bearing(self, u: float, v: float | None = None) -> float:
        """
        Bearing in radians (positive right of centre) of pixel column(s) `u` (px, continuous); v is unused.
        """
    @typing.overload
    def bearing(
        self, u: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike | None = None
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def box_bearing(self, boxes: tuple[float, float, float, float]) -> float:
        """
        Bearing in radians of each xyxy box centre; shape (N,) for (N, 4) boxes.
        """
    @typing.overload
    def box_bearing(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    def box_to_base(
        self, boxes: numpy.typing.ArrayLike, depth: numpy.typing.ArrayLike
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        Base-frame points (N, 3) at z-depth depth[i] on the ray through the centre of box i.
        """
    @typing.overload
    def elevation(self, v: float, u: float | None = None) -> float:
        """
        Elevation in radians (positive below centre) of pixel row(s) `v` (px, continuous); u is unused.
        """
    @typing.overload
    def elevation(
        self, v: numpy.typing.ArrayLike, u: numpy.typing.ArrayLike | None = None
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    def ground_points(
        self,
        u: numpy.typing.ArrayLike,
        v: numpy.typing.ArrayLike,
        min_depression: typing.SupportsFloat | typing.SupportsIndex = 0.001,
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        Where the rays through pixels (u, v) meet the ground plane z = 0 of the base frame, (..., 3).

        NaN unless the camera is above the ground (mount.z > 0) and the ray points at
        least `min_depression` radians below the horizon: a ray at or above the
        horizon has no ground point.
        """
    def to_base(
        self, u: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike, depth: numpy.typing.ArrayLike
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        Base-frame points (..., 3) at z-depth `depth` on the rays through pixels (u, v).

        Optical frame -> camera body (x forward, y left, z up) -> the mount's pose.
        NaN where depth is not finite and > 0.
        """
    def with_mount(self, mount: Mount | None) -> FovCamera:
        """
        A copy of this camera with its body at `mount` (rf.Mount) in the base frame.
        """
    @property
    def height(self) -> float:
        """
        Image height in pixels.
        """
    @property
    def hfov(self) -> float:
        """
        Horizontal field of view in radians.
        """
    @property
    def mount(self) -> Mount:
        """
        The camera body's pose in the base frame (rf.Mount).
        """
    @property
    def vfov(self) -> float:
        """
        Vertical field of view in radians.
        """
    @property
    def width(self) -> float:
        """
        Image width in pixels.
        """

class PinholeCamera:
    """
    Pinhole intrinsics in rangefuse pixel coordinates, with optional lens distortion.

    Pixel centres sit at j + 0.5 (the image spans [0, width]); OpenCV and ROS put
    them at integers, so use `from_opencv` for their K. The camera frame is the
    optical frame: x right, y down, z forward. With distortion, every method that
    takes pixels takes raw pixels (as a detector sees them) and undistorts first;
    `project` distorts.

    Parameters
    ----------
    fx, fy : float
        Focal lengths in pixels, > 0.
    cx, cy : float
        Principal point in rangefuse pixel coordinates.
    width, height : float, optional
        Image size in pixels; needed by `hfov`, `vfov` and rangers that rescale boxes.
    dist : array_like, optional
        Distortion coefficients in OpenCV's order: plumb_bob (k1, k2, p1, p2[, k3]),
        rational_polynomial (k1, k2, p1, p2, k3, k4, k5, k6), equidistant (k1..k4,
        as cv2.fisheye). None or all zeros: an ideal pinhole.
    model : str
        'plumb_bob' (default), 'rational_polynomial' or 'equidistant' ('fisheye').
    mount : rf.Mount, optional
        The camera body's pose in the base frame; observations are then reported
        in the base frame.
    """
    @staticmethod
    def from_camera_info(msg: typing.Any, rectified: bool = False) -> PinholeCamera:
        """
        From sensor_msgs/CameraInfo (a message or a dict), as ROS image_geometry's PinholeCameraModel reads it.

        See rangefuse.ros.camera_from_camera_info: K, D, distortion_model, R, P,
        binning and roi; rectified=True gives the camera of the rectified image (P).
        """
    @staticmethod
    def from_fov(
        width: float, height: float, hfov_deg: float, vfov_deg: float | None = None, *, mount: Mount | None = None
    ) -> PinholeCamera:
        """
        A centred ideal pinhole camera with the given field of view.

        fx = (width/2) / tan(hfov/2), principal point (width/2, height/2). Without
        `vfov_deg` the pixels are square (fy = fx).

        Parameters
        ----------
        width, height : float
            Image size in pixels, > 0.
        hfov_deg : float
            Horizontal field of view in degrees, in (0, 180).
        vfov_deg : float, optional
            Vertical field of view in degrees, in (0, 180).
        mount : rf.Mount, optional
            The camera body's pose in the base frame.
        """
    @staticmethod
    def from_matrix(
        K: numpy.typing.ArrayLike,
        width: float | None = None,
        height: float | None = None,
        dist: numpy.typing.ArrayLike | None = None,
        model: str = "plumb_bob",
        mount: Mount | None = None,
    ) -> PinholeCamera:
        """
        From a 3x3 K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] already in rangefuse coordinates.

        Parameters
        ----------
        K : array_like, shape (3, 3)
            Intrinsic matrix with zero skew.
        width, height : float, optional
            Image size in pixels.
        dist, model, mount
            As for the constructor.
        """
    @staticmethod
    def from_opencv(
        K: numpy.typing.ArrayLike,
        width: float | None = None,
        height: float | None = None,
        dist: numpy.typing.ArrayLike | None = None,
        model: str = "plumb_bob",
        mount: Mount | None = None,
    ) -> PinholeCamera:
        """
        From an OpenCV / ROS K and distortion, whose pixel centres sit at integers: cx and cy gain 0.5.

        The result matches cv2.projectPoints / cv2.undistortPoints(P=K) (and
        cv2.fisheye for model='equidistant') with every pixel 0.5 larger.

        Parameters
        ----------
        K : array_like, shape (3, 3)
            OpenCV camera matrix (sensor_msgs/CameraInfo ``K`` reshaped to 3x3).
        width, height : float, optional
            Image size in pixels.
        dist : array_like, optional
            cv2.calibrateCamera's distortion coefficients (or CameraInfo ``D``).
        model : str
            'plumb_bob', 'rational_polynomial' or 'equidistant' ('fisheye').
        mount : rf.Mount, optional
            The camera body's pose in the base frame.
        """
    def __getstate__(
        self,
    ) -> tuple[float, float, float, float, float, float, numpy.typing.NDArray[numpy.float64], str, Mount]: ...
    def __init__(
        self,
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        width: float | None = None,
        height: float | None = None,
        dist: numpy.typing.ArrayLike | None = None,
        model: str = "plumb_bob",
        mount: Mount | None = None,
    ) -> None: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    @typing.overload
    def bearing(self, u: float, v: float | None = None) -> float:
        """
        Bearing atan(X/Z) in radians, positive right, of raw pixel(s) (u, v).

        Without distortion it is atan((u - cx) / fx) for any v; with it the pixel is
        undistorted first, so the row matters: v defaults to the principal row cy.
        NaN outside the lens model's valid field.
        """
    @typing.overload
    def bearing(
        self, u: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike | None = None
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def box_bearing(self, boxes: tuple[float, float, float, float]) -> float:
        """
        Bearing in radians of each raw xyxy box's centre (of the undistorted box); shape (N,) for (N, 4) boxes.
        """
    @typing.overload
    def box_bearing(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    def box_to_base(
        self, boxes: numpy.typing.ArrayLike, depth: numpy.typing.ArrayLike
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        Base-frame points (N, 3) at z-depth depth[i] on the ray through the centre of box i.
        """
    def deproject(
        self, u: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike, depth: numpy.typing.ArrayLike
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        Camera-frame points (..., 3) at z-depth `depth` (not range) through pixels (u, v).

        NaN where depth is not finite and > 0.
        """
    def distort_points(self, uv: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        Ideal pixels (N, 2) to the raw pixels the lens images them at; the inverse of undistort_points.
        """
    @typing.overload
    def elevation(self, v: float, u: float | None = None) -> float:
        """
        Elevation atan(Y/Z) in radians, positive down, of raw pixel(s) (u, v); u defaults to cx.
        """
    @typing.overload
    def elevation(
        self, v: numpy.typing.ArrayLike, u: numpy.typing.ArrayLike | None = None
    ) -> numpy.typing.NDArray[numpy.float64]: ...
    def foot_points(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        Each raw box's bottom-centre pixel ((x1 + x2)/2, y2), undistorted on its own: (N, 2).
        """
    def ground_points(
        self,
        u: numpy.typing.ArrayLike,
        v: numpy.typing.ArrayLike,
        min_depression: typing.SupportsFloat | typing.SupportsIndex = 0.001,
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        Where the rays through pixels (u, v) meet the ground plane z = 0 of the base frame, (..., 3).

        NaN unless the camera is above the ground (mount.z > 0) and the ray points at
        least `min_depression` radians below the horizon: a ray at or above the
        horizon has no ground point.
        """
    def project(self, points: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        Project camera-frame points, shape (N, 3), to raw pixels (N, 2) through the lens.

        Matches cv2.projectPoints (cv2.fisheye.projectPoints) plus 0.5. NaN where
        z <= 0 or the point is outside the lens model's valid field.
        """
    def ray(
        self, u: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike, normalize: bool = True
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        Rays through pixels (u, v), shape (..., 3) in the camera frame.

        With normalize=True (default) the rays have unit length, as ROS Python's
        image_geometry returns them; with normalize=False they have z = 1, as ROS C++'s
        projectPixelTo3dRay does.
        """
    def to_base(
        self, u: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike, depth: numpy.typing.ArrayLike
    ) -> numpy.typing.NDArray[numpy.float64]:
        """
        Base-frame points (..., 3) at z-depth `depth` on the rays through pixels (u, v).

        Optical frame -> camera body (x forward, y left, z up) -> the mount's pose.
        NaN where depth is not finite and > 0.
        """
    def undistort_boxes(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        Raw xyxy boxes (N, 4) to ideal-pixel boxes: the axis-aligned hull of each box's undistorted edge points.

        Corners and 9 points per side are undistorted; NaN rows where any of them is
        outside the valid field. Triangle similarity uses this box's height.
        """
    def undistort_points(self, uv: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        Raw pixels (N, 2) to ideal (undistorted) pixels of the same K.

        Matches cv2.undistortPoints(..., P=K) (cv2.fisheye.undistortPoints) iterated
        to convergence, in rangefuse coordinates. NaN where the pixel lies beyond the
        model's valid field (where the lens map folds over) or the iteration fails.
        """
    def with_mount(self, mount: Mount | None) -> PinholeCamera:
        """
        A copy of this camera with its body at `mount` (rf.Mount) in the base frame.
        """
    @property
    def K(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The 3x3 intrinsic matrix in rangefuse coordinates.
        """
    @property
    def cx(self) -> float:
        """
        Principal point column, rangefuse coordinates (px).
        """
    @property
    def cy(self) -> float:
        """
        Principal point row, rangefuse coordinates (px).
        """
    @property
    def dist(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The distortion coefficients in OpenCV's order (empty for an ideal pinhole).
        """
    @property
    def fx(self) -> float:
        """
        Horizontal focal length in pixels.
        """
    @property
    def fy(self) -> float:
        """
        Vertical focal length in pixels.
        """
    @property
    def has_distortion(self) -> bool:
        """
        False for an ideal pinhole (no or all-zero coefficients).
        """
    @property
    def height(self) -> float | None:
        """
        Image height (px) or None.
        """
    @property
    def hfov(self) -> float:
        """
        Horizontal field of view in radians over [0, width].
        """
    @property
    def model(self) -> str:
        """
        The distortion model: 'plumb_bob', 'rational_polynomial' or 'equidistant'.
        """
    @property
    def mount(self) -> Mount:
        """
        The camera body's pose in the base frame (rf.Mount).
        """
    @property
    def vfov(self) -> float:
        """
        Vertical field of view in radians over [0, height].
        """
    @property
    def width(self) -> float | None:
        """
        Image width (px) or None.
        """

class InversePixelProjection:
    """
    Inverse pixel projection (FPV-to-BEV paper, eqs. 1-4).

    x = (x1 + x2)/2 - k1 (eq. 1); diagonal = k2 / (y2 - y1) (eq. 2);
    forward = diagonal / sqrt(1 + (x/k3)^2) (eq. 3); lateral = forward * x / k3
    (eq. 4, whose printed form is a typesetting error; see docs/methods.md). Hence
    diagonal^2 = forward^2 + lateral^2 and bearing = atan(x / k3).

    The defaults are the paper's Pixel 3a constants; with them distances are in
    feet. The paper treats k2/h as the slant distance, which holds only near the
    optical axis. Lateral is positive to the right, like camera bearing.

    Parameters
    ----------
    k1 : float
        Image centre column in pixels.
    k2 : float
        Distance times box height (distance unit x px), > 0.
    k3 : float
        Focal length in pixels, > 0.
    """
    @staticmethod
    def fit(
        boxes: numpy.typing.ArrayLike,
        distances: numpy.typing.ArrayLike,
        lateral: numpy.typing.ArrayLike | None = None,
        k1: float = 800.0,
        k3: float = 1300.0,
    ) -> InversePixelProjection:
        """
        Least-squares calibration of the constants from measured boxes.

        The FPV-to-BEV paper's "statistical estimation of the homogeneity matrix
        constants": k2 minimises sum (d - k2/h)^2 over the boxes; with lateral truths,
        tan(bearing) = lateral / forward = (cx - k1) / k3 is fitted as a line in the box
        centre cx for k1 and k3. Without them k1 and k3 keep the given values.

        Parameters
        ----------
        boxes : array_like, shape (N, 4)
        distances : array_like, shape (N,)
            Measured straight-line (diagonal) distances.
        lateral : array_like, shape (N,), optional
            Measured lateral offsets, positive right, same unit.
        """
    def __getstate__(self) -> tuple[float, float, float, dict]: ...
    def __init__(self, k1: float = 800.0, k2: float = 7500.0, k3: float = 1300.0) -> None: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    @typing.overload
    def bearing(self, boxes: tuple[float, float, float, float]) -> float:
        """
        Bearing atan(x / k3) in radians, positive right.
        """
    @typing.overload
    def bearing(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def diagonal(self, boxes: tuple[float, float, float, float]) -> float:
        """
        Straight-line distance k2 / (y2 - y1) per xyxy box (eq. 2); NaN where y2 <= y1.
        """
    @typing.overload
    def diagonal(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def forward(self, boxes: tuple[float, float, float, float]) -> float:
        """
        Forward distance per box (eq. 3).
        """
    @typing.overload
    def forward(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def lateral(self, boxes: tuple[float, float, float, float]) -> float:
        """
        Lateral distance per box, positive right (eq. 4 read as forward * x / k3).
        """
    @typing.overload
    def lateral(self, boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    @typing.overload
    def locate(self, boxes: tuple[float, float, float, float]) -> tuple[float, float]:
        """
        (forward, lateral) per box, as two arrays.
        """
    @typing.overload
    def locate(
        self, boxes: numpy.typing.ArrayLike
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]: ...
    @property
    def k1(self) -> float: ...
    @property
    def k2(self) -> float: ...
    @property
    def k3(self) -> float: ...

class LaserScan:
    """
    A 2D LIDAR scan with the meaning of ROS sensor_msgs/LaserScan.

    Beam i points at angle_min + i * angle_increment (radians, counter-clockwise,
    0 = forward; a negative increment is a clockwise scan). A beam is valid when
    its range is finite and range_min <= r < range_max, as ROS laser_geometry's
    projectLaser keeps it (REP-117: r = range_max means "no return"); NaN, inf,
    negative and out-of-limit ranges are invalid beams, not errors. The ranges
    are copied.

    Parameters
    ----------
    ranges : array_like, shape (N,)
        Ranges (any unit).
    angle_min : float
        Angle of beam 0 in radians.
    angle_increment : float
        Angle between beams in radians, non-zero (< 0 for a clockwise scan).
    range_min, range_max : float
        Valid range limits, 0 <= range_min < range_max (range_max may be inf).
    """
    @staticmethod
    def from_ros(msg: typing.Any) -> LaserScan:
        """
        From sensor_msgs/LaserScan (ROS 1 or 2; a message or a dict): ranges, angle_min, angle_increment, range_min and range_max, as rangefuse.ros.scan_from_ros reads them.
        """
    @staticmethod
    def hokuyo_utm30lx(ranges: numpy.typing.ArrayLike, range_min: float = 0.0, range_max: float = ...) -> LaserScan:
        """
        The Hokuyo UTM-30LX layout of the Trajectories paper (eq. 9).

        1080 beams of 0.25 deg over 270 deg: alpha(value) = (-135 + value/1080 * 270) deg
        for value = 1..1080, so beam i sits at -134.75 + 0.25 i degrees and beam 539
        (value 540) points forward. The datasheet range is 0.1-30 m; pass range_min and
        range_max in the ranges' unit to apply it.

        Parameters
        ----------
        ranges : array_like, shape (1080,)
        range_min, range_max : float
        """
    def __getstate__(self) -> tuple[numpy.typing.NDArray[numpy.float64], float, float, float, float]: ...
    def __init__(
        self,
        ranges: numpy.typing.ArrayLike,
        angle_min: float,
        angle_increment: float,
        range_min: float = 0.0,
        range_max: float = ...,
    ) -> None: ...
    def __len__(self) -> int: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    def angles(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Beam angles in radians, shape (N,).
        """
    @typing.overload
    def beam_index(self, angle: float) -> int:
        """
        Index of the beam nearest to `angle` (radians, modulo 2 pi); -1 outside the scan or for NaN.
        """
    @typing.overload
    def beam_index(self, angle: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.int64]: ...
    @typing.overload
    def nearest_in_sector(self, angle_lo: float, angle_hi: float) -> tuple[float, float]:
        """
        Minimum valid range over the sector swept counter-clockwise from angle_lo to angle_hi.

        Angles are taken modulo 2 pi, so a sector may cross the +-pi seam:
        (3.0, -3.0) is the 0.28 rad sector through pi (angle_lo > angle_hi always
        means such a wrap). Broadcasts over arrays of sectors; NaN bounds give NaN.
        Ties keep the beam nearest to angle_lo.

        Returns
        -------
        (range, angle) : NaN for both where the sector holds no valid beam; the angle
            is the beam's own angle.
        """
    @typing.overload
    def nearest_in_sector(
        self, angle_lo: numpy.typing.ArrayLike, angle_hi: numpy.typing.ArrayLike
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]: ...
    def to_cartesian(self) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.bool]]:
        """
        Beam end points in the scan frame and the validity mask.

        Returns
        -------
        points : ndarray, shape (N, 2)
            x = r cos(angle), y = r sin(angle); NaN rows for invalid beams.
        valid : ndarray of bool, shape (N,)
        """
    @property
    def angle_increment(self) -> float:
        """
        Radians.
        """
    @property
    def angle_max(self) -> float:
        """
        Angle of the last beam in radians.
        """
    @property
    def angle_min(self) -> float:
        """
        Radians.
        """
    @property
    def range_max(self) -> float: ...
    @property
    def range_min(self) -> float: ...
    @property
    def ranges(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The ranges (read-only copy).
        """

class BoxDepthStatistic(typing.NamedTuple):
    name: str
    options: tuple[str, ...]
    robust: bool
    efficiency: typing.Literal["as_mean", "as_median", "one_pixel"]
    summary: str

class Polynomial:
    """
    A polynomial, fitted by `fit_polynomial` or built from coefficients.

    Evaluation works in the scaled variable u = (x - mid) * 2 / (hi - lo) of the
    fit's `domain` (numpy's Polynomial.fit convention), which keeps high degrees on
    large x (timestamps) exact.

    Parameters
    ----------
    coef : array_like
        Ascending coefficients in powers of x: coef[0] + coef[1] x + ...
    """
    @typing.overload
    def __call__(self, x: float) -> float:
        """
        Evaluate at x (scalar or array, broadcast).
        """
    @typing.overload
    def __call__(self, x: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
    def __getstate__(self) -> tuple[numpy.typing.NDArray[numpy.float64], float, float, float, float, int]: ...
    def __init__(self, coef: numpy.typing.ArrayLike) -> None: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    def derivative(self) -> Polynomial:
        """
        d/dx of the polynomial, e.g. velocity along a track.
        """
    @property
    def coef(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Ascending coefficients in powers of the original x (ill-conditioned far from 0).
        """
    @property
    def count(self) -> int:
        """
        Number of points the fit used.
        """
    @property
    def degree(self) -> int: ...
    @property
    def domain(self) -> tuple[float, float]:
        """
        (lo, hi): the x interval mapped onto u in [-1, 1].
        """
    @property
    def r2(self) -> float:
        """
        Coefficient of determination of the fit; NaN if not fitted.
        """
    @property
    def rmse(self) -> float:
        """
        Root mean squared residual of the fit (unweighted); NaN if not fitted.
        """
    @property
    def window_coef(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Ascending coefficients in the scaled variable u of `domain` (numpy's .coef).
        """

class LinearModel:
    """
    y = intercept + X @ coef (Monodepth thesis eq. 3.11).

    Parameters
    ----------
    coef : array_like, shape (P,)
    intercept : float
    """
    def __call__(self, X: numpy.typing.ArrayLike) -> float | numpy.typing.NDArray[numpy.float64]:
        """
        Predictions for X of shape (N, P) or (P,).
        """
    def __init__(self, coef: numpy.typing.ArrayLike, intercept: float) -> None: ...
    def __repr__(self) -> str: ...
    @property
    def coef(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def intercept(self) -> float: ...

class Trajectory:
    """
    A smoothed trajectory; see `smooth_trajectory`.
    """
    def __getstate__(
        self,
    ) -> tuple[
        numpy.typing.NDArray[numpy.float64],
        numpy.typing.NDArray[numpy.float64],
        numpy.typing.NDArray[numpy.float64],
        str,
        typing.Any,
    ]: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    def velocity(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (dx/dt, dy/dt) of the fitted track at each t, shape (N, 2).
        """
    @property
    def degree(self) -> tuple[int, ...]: ...
    @property
    def fits(self) -> tuple[Polynomial, ...]:
        """
        (x(t), y(t)) in parametric mode, (y(x),) in y_of_x mode.
        """
    @property
    def mode(self) -> str: ...
    @property
    def r2(self) -> tuple[float, ...]: ...
    @property
    def raw(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Observed points, shape (N, 2); NaN rows are missed detections.
        """
    @property
    def rmse(self) -> tuple[float, ...]: ...
    @property
    def t(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Sample times, shape (N,).
        """
    @property
    def xy(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Smoothed points, shape (N, 2); gaps in t are filled in parametric mode.
        """

class _KalmanTracker:
    """
    The C++ IMM Kalman tracker behind rangefuse.Tracker (tracker.hpp).
    """
    def __getstate__(self) -> tuple: ...
    def __init__(
        self,
        accel_sigma: typing.SupportsFloat | typing.SupportsIndex,
        gate: typing.SupportsFloat | typing.SupportsIndex,
        max_distance: typing.SupportsFloat | typing.SupportsIndex,
        n_init: typing.SupportsInt | typing.SupportsIndex,
        max_missed: typing.SupportsInt | typing.SupportsIndex,
        initial_speed_sigma: typing.SupportsFloat | typing.SupportsIndex,
        capacity: typing.SupportsInt | typing.SupportsIndex,
        keep_history: typing.SupportsInt | typing.SupportsIndex,
        tentative_misses: typing.SupportsInt | typing.SupportsIndex,
        adapt_noise: bool,
        noise_window: typing.SupportsInt | typing.SupportsIndex,
        manoeuvre_sigma: typing.SupportsFloat | typing.SupportsIndex,
        manoeuvre_rate: typing.SupportsFloat | typing.SupportsIndex,
        size_cue: bool = True,
        max_delay: typing.SupportsFloat | typing.SupportsIndex = 0.0,
        iou_weight: typing.SupportsFloat | typing.SupportsIndex = 0.0,
    ) -> None: ...
    def __setstate__(self, arg0: tuple) -> None: ...
    def consistency(self) -> list[tuple[int, int, float, tuple[float, float]]]: ...
    def histories(
        self, min_length: typing.SupportsInt | typing.SupportsIndex = 1
    ) -> dict[int, tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]]: ...
    def row_states(self, ids: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.uint8]: ...
    def take_finished(
        self,
    ) -> list[tuple[int, int, numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]]: ...
    def tracks(
        self,
    ) -> tuple[
        numpy.typing.NDArray[numpy.int64],
        numpy.typing.NDArray[numpy.uint8],
        numpy.typing.NDArray[numpy.float64],
        numpy.typing.NDArray[numpy.float64],
        numpy.typing.NDArray[numpy.float64],
        numpy.typing.NDArray[numpy.float64],
        numpy.typing.NDArray[numpy.float64],
        numpy.typing.NDArray[numpy.float64],
    ]: ...
    def update(
        self,
        xy: numpy.typing.ArrayLike,
        cov: numpy.typing.ArrayLike | None,
        t: typing.SupportsFloat | typing.SupportsIndex,
        fallback_variance: typing.SupportsFloat | typing.SupportsIndex,
        sources: numpy.typing.ArrayLike | None = None,
        second_pass: numpy.typing.ArrayLike | None = None,
        height: numpy.typing.ArrayLike | None = None,
        height_sigma: numpy.typing.ArrayLike | None = None,
        boxes: numpy.typing.ArrayLike | None = None,
        bias: numpy.typing.ArrayLike | None = None,
    ) -> numpy.typing.NDArray[numpy.int64]: ...
    @property
    def capacity(self) -> int: ...
    @property
    def gate_d2(self) -> float: ...
    @property
    def keep_history(self) -> int: ...
    @property
    def late(self) -> int: ...
    @property
    def max_delay(self) -> float: ...
    @property
    def refused(self) -> int: ...

class _RangerPlan:
    """
    A built-in ranger's parameters, as the C++ frame path reads them.
    """
    @staticmethod
    def depth_map(
        stat: str,
        options: dict[str, typing.Any],
        z2_coefficient: typing.SupportsFloat | typing.SupportsIndex,
        relative_sigma: typing.SupportsFloat | typing.SupportsIndex,
        pixel_sigma: typing.SupportsFloat | typing.SupportsIndex,
        box_sigma: typing.SupportsFloat | typing.SupportsIndex,
        threads: int | None,
    ) -> _RangerPlan: ...
    @staticmethod
    def laser_sector(
        mount: Mount,
        range_sigma: typing.SupportsFloat | typing.SupportsIndex,
        cluster_depth: typing.SupportsFloat | typing.SupportsIndex,
    ) -> _RangerPlan: ...
    @staticmethod
    def size_prior(
        real_height: typing.SupportsFloat | typing.SupportsIndex,
        height_sigma: typing.SupportsFloat | typing.SupportsIndex,
        pixel_sigma: typing.SupportsFloat | typing.SupportsIndex,
        box_sigma: typing.SupportsFloat | typing.SupportsIndex,
    ) -> _RangerPlan: ...

class _FusionGate:
    """
    A fusion's chi-square thresholds for every degree of freedom.
    """
    def __init__(self, probability: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    def threshold(self, dof: typing.SupportsInt | typing.SupportsIndex) -> float: ...
    @property
    def probability(self) -> float: ...

def _box_bearing_sigma(
    camera: PinholeCamera | FovCamera,
    boxes: numpy.typing.ArrayLike,
    pixel_sigma: typing.SupportsFloat | typing.SupportsIndex,
    box_sigma: typing.SupportsFloat | typing.SupportsIndex,
) -> numpy.typing.NDArray[numpy.float64]: ...
def _box_edge_sigma(
    boxes: numpy.typing.ArrayLike,
    pixel_sigma: typing.SupportsFloat | typing.SupportsIndex,
    box_sigma: typing.SupportsFloat | typing.SupportsIndex,
) -> numpy.typing.NDArray[numpy.float64]: ...
def _calibration_cov(
    camera: PinholeCamera,
    cov: numpy.typing.ArrayLike,
    u: numpy.typing.ArrayLike,
    v: numpy.typing.ArrayLike,
    min_depression: typing.SupportsFloat | typing.SupportsIndex,
) -> numpy.typing.NDArray[numpy.float64]: ...
def _focal_y(camera: PinholeCamera | FovCamera) -> float:
    """
    fy in pixels; for a FovCamera, the pinhole fy of the same vertical FOV (rangers.hpp).
    """

def _frame_sources(
    mask: numpy.typing.ArrayLike, positions: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]
) -> numpy.typing.NDArray[numpy.int64]: ...
def _fuse(
    gate: _FusionGate,
    camera: PinholeCamera | FovCamera,
    boxes: numpy.typing.ArrayLike,
    sources: list[tuple[typing.Any, ...]],
) -> tuple[typing.Any, ...]: ...
def _ground_plane_cov(
    camera: PinholeCamera | FovCamera,
    boxes: numpy.typing.ArrayLike,
    points: numpy.typing.ArrayLike,
    pitch_sigma: typing.SupportsFloat | typing.SupportsIndex,
    height_sigma: typing.SupportsFloat | typing.SupportsIndex,
    pixel_sigma: typing.SupportsFloat | typing.SupportsIndex,
    box_sigma: typing.SupportsFloat | typing.SupportsIndex,
) -> numpy.typing.NDArray[numpy.float64]: ...
def _ground_points(
    camera: PinholeCamera | FovCamera | None,
    boxes: numpy.typing.ArrayLike,
    depth: numpy.typing.ArrayLike,
    bearing: numpy.typing.ArrayLike,
) -> numpy.typing.NDArray[numpy.float64]: ...
def _measure(
    plan: _RangerPlan,
    camera: PinholeCamera | FovCamera,
    boxes: numpy.typing.ArrayLike,
    depth: numpy.typing.NDArray[numpy.uint8]
    | numpy.typing.NDArray[numpy.uint16]
    | numpy.typing.NDArray[numpy.float32]
    | numpy.typing.NDArray[numpy.float64]
    | None,
    scan: LaserScan | None,
) -> tuple[typing.Any, ...]: ...
def _object_heights(
    camera: PinholeCamera | FovCamera,
    boxes: numpy.typing.ArrayLike,
    depth: numpy.typing.ArrayLike,
    range: numpy.typing.ArrayLike,
    cov: numpy.typing.ArrayLike,
    sources: numpy.typing.ArrayLike | None,
    box_height_bits: typing.SupportsInt | typing.SupportsIndex,
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]: ...
def _observation_rows(
    depth: numpy.typing.ArrayLike,
    bearing: numpy.typing.ArrayLike,
    xy: numpy.typing.ArrayLike,
    cov: numpy.typing.ArrayLike | None,
) -> tuple[
    numpy.typing.NDArray[numpy.bool],
    numpy.typing.NDArray[numpy.float64],
    numpy.typing.NDArray[numpy.float64],
    numpy.typing.NDArray[numpy.float64],
    numpy.typing.NDArray[numpy.float64] | None,
]: ...
def _process_frame(
    rangers: list[_RangerPlan],
    positions: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex],
    gate: _FusionGate | None,
    camera: PinholeCamera | FovCamera,
    boxes: numpy.typing.ArrayLike,
    depth: numpy.typing.NDArray[numpy.uint8]
    | numpy.typing.NDArray[numpy.uint16]
    | numpy.typing.NDArray[numpy.float32]
    | numpy.typing.NDArray[numpy.float64]
    | None,
    scan: LaserScan | None,
    pose: Pose2D | Pose3D | None,
    tracker: _KalmanTracker | None,
    t: typing.SupportsFloat | typing.SupportsIndex,
    fallback_variance: typing.SupportsFloat | typing.SupportsIndex,
    second_pass: numpy.typing.ArrayLike | None,
    box_height_bits: typing.SupportsInt | typing.SupportsIndex,
) -> dict[str, typing.Any]: ...
def _ray_cov(
    camera: PinholeCamera | FovCamera | None,
    boxes: numpy.typing.ArrayLike | None,
    depth: numpy.typing.ArrayLike,
    bearing: numpy.typing.ArrayLike,
    depth_sigma: numpy.typing.ArrayLike,
    bearing_sigma: numpy.typing.ArrayLike,
) -> numpy.typing.NDArray[numpy.float64]: ...
def _size_prior_sigma(
    depth: numpy.typing.ArrayLike,
    boxes: numpy.typing.ArrayLike,
    height_sigma: typing.SupportsFloat | typing.SupportsIndex,
    pixel_sigma: typing.SupportsFloat | typing.SupportsIndex,
    box_sigma: typing.SupportsFloat | typing.SupportsIndex,
) -> numpy.typing.NDArray[numpy.float64]: ...
def available_isas() -> list[str]:
    """
    The instruction sets of box_depth's kernels built into this module that this CPU runs, narrowest first.
    """

@typing.overload
def bev_from_camera(
    range: _Scalar,
    bearing: _Scalar,
) -> tuple[float, float]:
    """
    Ground-frame (REP-103) position of an object seen by the camera.

    x = range * cos(bearing) (forward), y = -range * sin(bearing) (left), for a
    camera bearing that is positive to the right.

    Parameters
    ----------
    range : float or array_like
        Distance along the ray (any unit). For a z-depth Z, range = Z / cos(bearing).
    bearing : float or array_like
        Camera bearing in radians, positive right.

    Returns
    -------
    (x, y) : tuple of float or ndarray, broadcast together
    """

@typing.overload
def bev_from_camera(
    range: numpy.typing.ArrayLike, bearing: numpy.typing.ArrayLike
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]: ...
@typing.overload
def box_depth(
    depth: numpy.typing.NDArray[numpy.uint8]
    | numpy.typing.NDArray[numpy.uint16]
    | numpy.typing.NDArray[numpy.float32]
    | numpy.typing.NDArray[numpy.float64],
    boxes: numpy.typing.ArrayLike,
    stat: str = "median",
    *,
    q: float | None = None,
    shrink: float | None = None,
    inner_weight: float | None = None,
    outer_weight: float | None = None,
    bin_width: float | None = None,
    valid_min: float | None = None,
    valid_max: float | None = None,
    scale: float = 1.0,
    boxes_size: tuple[float, float] | None = None,
    roi: float | None = None,
    return_counts: typing.Literal[False] = False,
    threads: int | None = None,
    return_count: typing.Literal[False] | None = None,
) -> numpy.typing.NDArray[numpy.float64]:
    """
    The depth of the object inside each box: one statistic of its valid pixels.

    A box [x1, y1, x2, y2] holds the pixels whose centres lie in [x1, x2) x [y1, y2),
    clipped to the map, so the integer box [10, 20, 30, 40] is depth[20:40, 10:30].
    A pixel is valid when it is finite, > 0 and inside [valid_min, valid_max]; zero
    means "no data". The map is read in place, whatever its strides.

    Parameters
    ----------
    depth : ndarray, shape (rows, cols), dtype uint8, uint16, float32 or float64
        Depth (or disparity, or grayscale) map, any strides.
    boxes : array_like, shape (N, 4) or (4,)
        xyxy boxes in pixels of the map, or of an image of `boxes_size`.
    stat : str
        'mean': UGV thesis 3.3.4.
        'median': Monodepth thesis; the mean of the middle two for even counts, as numpy.
        'mode': FPV-to-BEV paper, Algorithm 2: the most frequent value for integer maps, ties to the smallest; for floats the centre of the fullest bin [k*bin_width, (k+1)*bin_width), ties to the lower bin.
        'center': Trajectories paper, Algorithm 2: the pixel under the box centre.
        'percentile': numpy's linear method.
        'min': the nearest surface.
        'trimmed_mean': scipy.stats.trim_mean(valid, q / 100).
        'weighted': Monodepth thesis eqs. 3.8-3.10 as the weighted mean (outer_weight * sum_outer + inner_weight * sum_inner) / (outer_weight * n_outer + inner_weight * n_inner) of the ShrinkBox and the outer ring.
        'mad': scipy.stats.median_abs_deviation: median(|v - median(v)|), a robust spread; x1.4826 estimates a normal sigma.
    q : float, optional
        Percentile in [0, 100] for 'percentile'; percent cut from each end, in
        [0, 50], for 'trimmed_mean'.
    shrink : float, optional
        'weighted': side ratio in (0, 1] of the inner box (`shrink_boxes`).
    inner_weight, outer_weight : float, optional
        'weighted': weights of inner-box and outer-ring pixels (defaults 1 and 0).
    bin_width : float, optional
        'mode': bin width in map units; required for float maps, optional for
        integer maps (which then bin too).
    valid_min, valid_max : float, optional
        Inclusive validity limits in map units (before `scale`).
    scale : float
        Multiplies every result, e.g. 0.001 for a map in millimetres. > 0.
    boxes_size : (width, height), optional
        Size of the image the boxes refer to; they are rescaled onto the map
        (UGV thesis 3.3.4: boxes from the camera image on a 1/4-resolution map).
    roi : float, optional
        Side ratio in (0, 1] of the centred part of each box that is read
        (`shrink_boxes(boxes, roi)`, before any `boxes_size` rescale). Default 1:
        the whole box.
    return_counts : bool
        Also return the number of valid pixels per box (``return_count``, the
        metrics' old spelling, is an alias).
    threads : int, optional
        Worker threads for the batch (the calling thread included), from one
        persistent pool. Default: the RANGEFUSE_NUM_THREADS environment variable,
        else every core. Small batches (under a quarter megapixel of boxes per
        worker) run on fewer threads.

    Returns
    -------
    values : ndarray of float64, shape (N,)
        NaN where a box has no valid pixel (NaN, inverted, empty or off-map boxes).
    counts : ndarray of int64, shape (N,)
        Only with return_counts.
    """

@typing.overload
def box_depth(
    depth: numpy.typing.NDArray[numpy.uint8]
    | numpy.typing.NDArray[numpy.uint16]
    | numpy.typing.NDArray[numpy.float32]
    | numpy.typing.NDArray[numpy.float64],
    boxes: numpy.typing.ArrayLike,
    stat: str = "median",
    *,
    q: float | None = None,
    shrink: float | None = None,
    inner_weight: float | None = None,
    outer_weight: float | None = None,
    bin_width: float | None = None,
    valid_min: float | None = None,
    valid_max: float | None = None,
    scale: float = 1.0,
    boxes_size: tuple[float, float] | None = None,
    roi: float | None = None,
    return_counts: typing.Literal[True],
    threads: int | None = None,
    return_count: bool | None = None,
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int64]]: ...
@typing.overload
def box_depth(
    depth: numpy.typing.NDArray[numpy.uint8]
    | numpy.typing.NDArray[numpy.uint16]
    | numpy.typing.NDArray[numpy.float32]
    | numpy.typing.NDArray[numpy.float64],
    boxes: numpy.typing.ArrayLike,
    stat: str = "median",
    *,
    q: float | None = None,
    shrink: float | None = None,
    inner_weight: float | None = None,
    outer_weight: float | None = None,
    bin_width: float | None = None,
    valid_min: float | None = None,
    valid_max: float | None = None,
    scale: float = 1.0,
    boxes_size: tuple[float, float] | None = None,
    roi: float | None = None,
    return_counts: bool = False,
    threads: int | None = None,
    return_count: typing.Literal[True],
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int64]]: ...
def box_depth_statistics() -> tuple[BoxDepthStatistic, ...]:
    """
    The statistics of box_depth, one row each, from the C++ table statistic_rows.

    Returns
    -------
    tuple of BoxDepthStatistic
        Named tuples (name, options, robust, efficiency, summary): the stat= name;
        the keyword options it reads (any other is refused); whether a few wrong
        pixels move it only a bounded amount; how DepthMap's sigma scales with the
        n valid pixels ('as_mean': sigma/sqrt(n), 'as_median': sqrt(pi/2)
        sigma/sqrt(n), 'one_pixel': n = 1); and its definition and source.
    """

@typing.overload
def cartesian_to_polar(
    x: _Scalar,
    y: _Scalar,
) -> tuple[float, float]:
    """
    r = hypot(x, y), angle = atan2(y, x) in (-pi, pi].

    Returns
    -------
    (r, angle) : tuple of float or ndarray, broadcast together
    """

@typing.overload
def cartesian_to_polar(
    x: numpy.typing.ArrayLike, y: numpy.typing.ArrayLike
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]: ...
@typing.overload
def chi2_cdf(x: float, dof: int) -> float:
    """
    P(X <= x) for a chi-square X with dof degrees of freedom (fusion.hpp).
    """

@typing.overload
def chi2_cdf(x: numpy.typing.ArrayLike, dof: numpy.typing.ArrayLike) -> float | numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def chi2_quantile(probability: float, dof: int) -> float:
    """
    x with chi2_cdf(x, dof) = probability (fusion.hpp).
    """

@typing.overload
def chi2_quantile(
    probability: numpy.typing.ArrayLike, dof: numpy.typing.ArrayLike
) -> float | numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def chi2_z(statistic: float, dof: int) -> float:
    """
    The Wilson-Hilferty normal score of a chi-square statistic (fusion.hpp).
    """

@typing.overload
def chi2_z(
    statistic: numpy.typing.ArrayLike, dof: numpy.typing.ArrayLike
) -> float | numpy.typing.NDArray[numpy.float64]: ...
def clip_boxes(boxes: numpy.typing.ArrayLike, width: float, height: float) -> numpy.typing.NDArray[numpy.float64]:
    """
    Clamp xyxy boxes into the image [0, width] x [0, height]; NaN stays NaN.

    Parameters
    ----------
    boxes : array_like, shape (N, 4) or (4,)
    width, height : float
        Image size in pixels, > 0.

    Returns
    -------
    ndarray, float64, same shape as `boxes`
    """

def cxcywh_to_xyxy(boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
    """
    Convert [cx, cy, w, h] boxes (centre and size, the YOLO format) to [x1, y1, x2, y2].

    Parameters
    ----------
    boxes : array_like, shape (N, 4) or (4,)
        Rows [cx, cy, w, h], in pixels or normalised units. A negative size gives NaN.

    Returns
    -------
    ndarray, float64, same shape as `boxes`
    """

def default_threads() -> int:
    """
    Threads a batch call uses when its threads= is None: RANGEFUSE_NUM_THREADS if set, else every core.
    """

@typing.overload
def depth_from_disparity(
    disparity: _Scalar,
    focal_px: float,
    baseline: float,
    doffs: float = 0.0,
) -> float:
    """
    Stereo depth Z = focal_px * baseline / (disparity + doffs) (UGV thesis, 2.4).

    Parameters
    ----------
    disparity : float or array_like
        Disparity in pixels. Values <= 0 or not finite give NaN (no depth), before
        the offset is added: a matcher's "invalid" value (SGBM's -1) never becomes
        a depth. So does a non-positive disparity + doffs.
    focal_px : float
        Focal length in pixels, > 0.
    baseline : float
        Stereo baseline, > 0; its unit is the depth's.
    doffs : float
        The disparity offset between the two principal points, cx_right - cx_left
        (Middlebury calib.txt's doffs), in pixels; 0 (default) for rectified pairs
        that share their principal point.

    Returns
    -------
    float or ndarray of float64, shaped like `disparity`
    """

@typing.overload
def depth_from_disparity(
    disparity: numpy.typing.ArrayLike, focal_px: float, baseline: float, doffs: float = 0.0
) -> numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def disp_to_depth(
    sigmoid: _Scalar,
    min_depth: float = 0.1,
    max_depth: float = 100.0,
) -> float:
    """
    Monodepth2's sigmoid output to depth (Monodepth thesis, eq. 3.7).

    depth = 1 / (1/max_depth + (1/min_depth - 1/max_depth) * sigmoid), so 0 maps to
    max_depth and 1 to min_depth. Sigmoid values outside [0, 1] give NaN.

    Parameters
    ----------
    sigmoid : float or array_like
        Network output in [0, 1].
    min_depth, max_depth : float
        Depth range, 0 < min_depth < max_depth (Monodepth2: 0.1 and 100 m).
    """

@typing.overload
def disp_to_depth(
    sigmoid: numpy.typing.ArrayLike, min_depth: float = 0.1, max_depth: float = 100.0
) -> numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def distance_from_size(
    focal_px: _Scalar,
    real_size: _Scalar,
    pixel_size: _Scalar,
) -> float:
    """
    Triangle similarity d = focal_px * real_size / pixel_size (Trajectories paper, eqs. 1, 3).

    With an upright object's height and fy, this is the forward z-depth, not the
    range along the ray. Broadcasts; NaN unless all inputs are finite and > 0.

    Parameters
    ----------
    focal_px : float or array_like
        Focal length in pixels.
    real_size : float or array_like
        Real size of the object (its unit is the result's).
    pixel_size : float or array_like
        Size of the object in the image (px).
    """

@typing.overload
def distance_from_size(
    focal_px: numpy.typing.ArrayLike, real_size: numpy.typing.ArrayLike, pixel_size: numpy.typing.ArrayLike
) -> numpy.typing.NDArray[numpy.float64]: ...
def fit_camera(
    boxes: numpy.typing.ArrayLike,
    world_xy: numpy.typing.ArrayLike,
    width: typing.SupportsFloat | typing.SupportsIndex,
    height: typing.SupportsFloat | typing.SupportsIndex,
    *,
    focal: float | None = None,
    dist: numpy.typing.ArrayLike | None = None,
    model: str = "plumb_bob",
    robust: bool = True,
) -> types.SimpleNamespace:
    """
    Calibrates a fixed camera from boxes of objects standing at surveyed ground points.

    Fits the focal length (square pixels, principal point at the image centre;
    unless `focal` is given) and the camera's pose x, y, z, roll, pitch, yaw in the
    survey's frame (ground z = 0), so that each survey point projects onto its
    box's raw foot pixel ((x1 + x2)/2, y2). The start comes from the ground-to-image
    homography (Zhang's planar constraints give the focal length), then
    Levenberg-Marquardt refines all parameters, with Huber weights when `robust`
    (a few wrong survey points do not pull the fit). The lens distortion `dist`
    (OpenCV coefficients of `model`) is held fixed.

    Parameters
    ----------
    boxes : (N, 4) boxes [x1, y1, x2, y2], N >= 6
    world_xy : (N, 2) survey ground points [x, y] (the survey's own frame and units)
    width, height : image size in pixels

    Returns
    -------
    SimpleNamespace with ``camera`` (a PinholeCamera whose Mount is in the survey's
    frame: GroundPlane then gives survey coordinates), ``rms`` (residual, pixels
    per coordinate), ``count`` (points used), ``cov`` (7x7 covariance of
    ``parameters`` = (focal, x, y, z, roll, pitch, yaw); focal's row and column are
    zero when it was given), ``condition`` (of J^T J scaled to unit diagonal: how
    nearly the parameters trade off), ``trusted`` and its ``limits``: False, with
    a RuntimeWarning, when the rms exceeds 2 % of the image's larger side, the
    focal length lies outside 0.05-10 times the width, or the condition exceeds
    1e12 (the boxes are not of these points, or the survey cannot pin the camera).

    Raises ValueError for fewer than 6 usable points, points on one line, or an
    inverted box.
    """

def fit_linear(X: numpy.typing.ArrayLike, y: numpy.typing.ArrayLike) -> LinearModel:
    """
    Least-squares linear model with intercept (Monodepth thesis eq. 3.11: median RGB to distance).

    Rows with a NaN are skipped; more rows than features are needed.
    """

def fit_mount(
    boxes: numpy.typing.ArrayLike, ground_xy: numpy.typing.ArrayLike, camera: PinholeCamera, start: Mount | None = None
) -> types.SimpleNamespace:
    """
    Least-squares camera mount from boxes of objects at surveyed ground points.

    Fits the height z and roll, pitch, yaw (x and y stay the start's) so that each
    ground point (x, y, 0) of the base frame projects, through the mount and the
    lens, onto its box's raw foot pixel ((x1 + x2)/2, y2): the geometric
    counterpart of InversePixelProjection.fit. Levenberg-Marquardt from several
    starts.

    Parameters
    ----------
    boxes : array_like, shape (N, 4)
        Raw xyxy boxes, N >= 3.
    ground_xy : array_like, shape (N, 2)
        Where each object stands, in the base frame; not all on one line.
    camera : PinholeCamera
        Intrinsics and distortion (its mount is the default start).
    start : Mount, optional
        Start and fixed x, y; default the camera's mount.

    Returns
    -------
    types.SimpleNamespace
        ``mount`` (rf.Mount), ``rms`` (pixels) and ``count`` (points used).
    """

def fit_polynomial(
    x: numpy.typing.ArrayLike, y: numpy.typing.ArrayLike, degree: int, weights: numpy.typing.ArrayLike | None = None
) -> Polynomial:
    """
    Least-squares polynomial of `degree` through (x, y), domain-scaled and solved by QR.

    Parameters
    ----------
    x, y : array_like, shape (N,)
        Points; pairs with a NaN are skipped.
    degree : int
        >= 0 and smaller than the number of distinct finite x.
    weights : array_like, shape (N,), optional
        Non-negative weights on the unsquared residuals, as numpy's `w` (1/sigma).

    Returns
    -------
    Polynomial
        With `rmse`, `r2` and `count` of the fit.
    """

def fit_scale_shift(
    relative: numpy.typing.ArrayLike,
    metric: numpy.typing.ArrayLike,
    mask: numpy.typing.ArrayLike | None = None,
    space: str = "inverse",
    robust: bool = False,
) -> tuple[float, float]:
    """
    Align a relative depth map (MiDaS, Depth Anything) to metric points: (scale, shift).

    In space='inverse', 1/metric ~ scale * relative + shift (relative is an inverse
    depth, as those networks output); in space='depth', metric ~ scale * relative +
    shift. Least squares over the points where both are finite, metric > 0 and mask
    is set (e.g. LIDAR returns projected into the image, NaN elsewhere).

    Parameters
    ----------
    relative, metric : array_like, same shape
    mask : array of bool, optional
    space : {'inverse', 'depth'}
    robust : bool
        Huber IRLS (k = 1.345 robust sigmas) after the least-squares start, for
        anchors with outliers.
    """

@typing.overload
def focal_from_reference(
    distance: _Scalar,
    real_size: _Scalar,
    pixel_size: _Scalar,
) -> float:
    """
    Focal length in pixels from one reference shot (Trajectories paper, eq. 2).

    f = distance * pixel_size / real_size. Broadcasts; NaN unless all inputs are finite and > 0.

    Parameters
    ----------
    distance : float or array_like
        Distance of the reference object (any unit).
    real_size : float or array_like
        Its real width or height (same unit as `distance`).
    pixel_size : float or array_like
        Its width or height in the image (px).
    """

@typing.overload
def focal_from_reference(
    distance: numpy.typing.ArrayLike, real_size: numpy.typing.ArrayLike, pixel_size: numpy.typing.ArrayLike
) -> numpy.typing.NDArray[numpy.float64]: ...
@typing.overload
def iou(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float:
    """
    Pairwise intersection over union of two sets of xyxy boxes.

    Parameters
    ----------
    a : array_like, shape (N, 4) or (4,)
    b : array_like, shape (M, 4) or (4,)

    Returns
    -------
    ndarray, shape (N, M)
        IoU in [0, 1]; NaN where a box is NaN or inverted, or both have zero area.
        A (4,) input drops its axis; two (4,) inputs give a float.
    """

@typing.overload
def iou(a: numpy.typing.ArrayLike, b: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]: ...
def isa() -> str:
    """
    The instruction set of box_depth's pixel kernels in use: 'baseline' (portable), 'avx2' or 'avx512'. At import it is the widest this CPU runs; RANGEFUSE_ISA or set_isa() chooses another.
    """

def linear_sum_assignment(
    cost_matrix: numpy.typing.ArrayLike, maximize: bool = False
) -> tuple[numpy.typing.NDArray[numpy.int64], numpy.typing.NDArray[numpy.int64]]:
    """
    The optimal assignment of rows to columns, as scipy.optimize.linear_sum_assignment.

    Each row takes a distinct column, min(N, M) pairs in all, at the least total
    cost (the largest with maximize=True). Shortest augmenting paths with dual
    potentials (Jonker-Volgenant, in Crouse's rectangular form), heap-free in the
    C++ core (rangefuse/detail/assignment.hpp) for trackers on firmware.

    Parameters
    ----------
    cost_matrix : array_like, shape (N, M)
        Real costs; +inf forbids a pair (-inf when maximising). NaN is an error.
    maximize : bool

    Returns
    -------
    row_ind, col_ind : ndarray of int64
        The pairs, rows in increasing order: cost_matrix[row_ind, col_ind].sum() is optimal.

    Raises
    ------
    ValueError
        For NaN entries, or when the allowed pairs cannot pair every row of the
        shorter side ("cost is infeasible").
    """

def normalized_to_pixels(
    boxes: numpy.typing.ArrayLike, width: float, height: float
) -> numpy.typing.NDArray[numpy.float64]:
    """
    Scale normalised [0, 1] xyxy boxes to pixels of a width x height image.

    Parameters
    ----------
    boxes : array_like, shape (N, 4) or (4,)
        Normalised [x1, y1, x2, y2]. For YOLO's normalised cxcywh, apply
        `cxcywh_to_xyxy` first.
    width, height : float
        Image size in pixels, > 0.

    Returns
    -------
    ndarray, float64, same shape as `boxes`, in pixels
    """

@typing.overload
def polar_to_cartesian(
    r: _Scalar,
    angle: _Scalar,
) -> tuple[float, float]:
    """
    x = r cos(angle), y = r sin(angle) (Trajectories paper, eqs. 5-6).

    Parameters
    ----------
    r : float or array_like
        Range (any unit).
    angle : float or array_like
        Angle in radians, counter-clockwise from the x axis.

    Returns
    -------
    (x, y) : tuple of float or ndarray, broadcast together
    """

@typing.overload
def polar_to_cartesian(
    r: numpy.typing.ArrayLike, angle: numpy.typing.ArrayLike
) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]: ...
def rpy_from_quaternion(
    x: typing.SupportsFloat | typing.SupportsIndex,
    y: typing.SupportsFloat | typing.SupportsIndex,
    z: typing.SupportsFloat | typing.SupportsIndex,
    w: typing.SupportsFloat | typing.SupportsIndex,
) -> tuple[float, float, float]:
    """
    (roll, pitch, yaw) in radians of a unit quaternion (x, y, z, w), as tf2's Matrix3x3::getRPY: R = Rz(yaw) Ry(pitch) Rx(roll). At pitch +-pi/2 yaw is 0 and roll carries the rotation about the vertical.
    """

def scale_boxes(
    boxes: numpy.typing.ArrayLike, from_size: tuple[float, float], to_size: tuple[float, float]
) -> numpy.typing.NDArray[numpy.float64]:
    """
    Rescale boxes from one image size to another (UGV thesis 3.3.4).

    Edge coordinates scale exactly: the box [0, 0, W, H] of the first image maps to
    [0, 0, W', H'] of the second.

    Parameters
    ----------
    boxes : array_like, shape (N, 4) or (4,)
        xyxy boxes in pixels of the `from_size` image.
    from_size, to_size : (width, height)
        Image sizes in pixels, > 0; e.g. the detector image and a depth map.

    Returns
    -------
    ndarray, float64, same shape as `boxes`
    """

def select_degree(
    x: numpy.typing.ArrayLike,
    y: numpy.typing.ArrayLike,
    max_degree: int = 10,
    method: str = "cv",
    folds: typing.SupportsInt | typing.SupportsIndex = 5,
) -> int:
    """
    The polynomial degree in [0, max_degree] that best explains (x, y).

    method 'cv' minimises the k-fold cross-validated MSE (fold of the j-th point is
    j % folds, deterministic) with the one-standard-error rule. 'aic' and 'bic'
    minimise, over k = d + 1 coefficients and n points,
    AICc = n ln(RSS/n) + 2k + 2k(k+1)/(n-k-1) (Hurvich and Tsai, 1989) and
    BIC = n ln(RSS/n) + k ln(n) + 2k(k+1)/(n-k-1) (with the same small-sample term),
    among the degrees that leave n - k - 1 >= 1: the interpolating polynomial is
    never a candidate, and 'aic'/'bic' need at least 3 points. Ties go to the lower
    degree; degrees the points cannot support are skipped.
    """

def set_isa(name: str) -> None:
    """
    Selects box_depth's kernels by instruction set (one of available_isas()). Results are the same for every set; only the speed differs. ValueError when the name is unknown or this CPU lacks it.
    """

def shrink_boxes(boxes: numpy.typing.ArrayLike, factor: float) -> numpy.typing.NDArray[numpy.float64]:
    """
    The centred boxes whose sides are `factor` times the originals (Monodepth thesis, the ShrinkBox).

    Parameters
    ----------
    boxes : array_like, shape (N, 4) or (4,)
        xyxy boxes. NaN or inverted boxes give rows of NaN.
    factor : float
        Side-length ratio, > 0 (0.5 keeps the central quarter of the area; > 1 grows).

    Returns
    -------
    ndarray, float64, same shape as `boxes`
    """

def smooth_trajectory(
    t: numpy.typing.ArrayLike,
    xy: numpy.typing.ArrayLike,
    degree: int | str = "auto",
    mode: str = "parametric",
    max_degree: typing.SupportsInt | typing.SupportsIndex = 10,
    method: str = "cv",
) -> Trajectory:
    """
    Smooth a track by polynomial regression (Trajectories paper, section 6.3, Table 3).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times (any unit; timestamps near 1.7e9 are fine).
    xy : array_like, shape (N, 2)
        Ground positions; rows with a NaN (missed detections) are skipped.
    degree : int or 'auto'
        'auto' picks each axis's degree with `select_degree(max_degree, method)`,
        with min(5, N) cross-validation folds, from 3 valid samples on. When that
        cannot choose (fewer points than the method needs), a track with two or
        more distinct times gets a line and a single sample a constant.
    mode : {'parametric', 'y_of_x'}
        Fit x(t) and y(t), or y(x) as the paper does.

    Returns
    -------
    Trajectory
        `xy` (smoothed), `fits`, `degree`, `rmse`, `r2`, and `velocity()`.
    """

def xywh_to_xyxy(boxes: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
    """
    Convert [x, y, w, h] boxes (top-left corner and size, px) to [x1, y1, x2, y2].

    Parameters
    ----------
    boxes : array_like, shape (N, 4) or (4,)
        Rows [x, y, w, h] in pixels. A negative w or h gives a row of NaN.

    Returns
    -------
    ndarray, float64, same shape as `boxes`
    """

def yaw_from_quaternion(
    x: typing.SupportsFloat | typing.SupportsIndex,
    y: typing.SupportsFloat | typing.SupportsIndex,
    z: typing.SupportsFloat | typing.SupportsIndex,
    w: typing.SupportsFloat | typing.SupportsIndex,
) -> float:
    """
    The yaw (radians) of a unit quaternion (x, y, z, w), as tf2's getYaw: atan2(2(wz + xy), 1 - 2(y^2 + z^2)).
    """

DEFAULT_BOX_SIGMA: float = 0.02
DEFAULT_PIXEL_SIGMA: float = 1.0
MAX_FUSION_SOURCES: int = 8
MISSING_DEPTH: str = "DepthMap needs a depth map: pass depth= to process() or a depth source to Pipeline"
MISSING_SCAN: str = "LaserSector needs a scan: pass scan= (an rf.LaserScan) to process()"
__version__: str = "0.1.0"
