"""Cameras against closed forms, ROS image_geometry's formulas and each other."""

import math
import pickle
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import NOT_NUMBERS, RAGGED
from hypothesis import given, settings
from hypothesis import strategies as st

import rangefuse as rf

RNG = np.random.default_rng(20261212)


def ros_pixel_to_ray(k, u_ros, v_ros):
    """image_geometry.PinholeCameraModel.projectPixelTo3dRay (ROS, integer pixel centres)."""
    x = (u_ros - k[0, 2]) / k[0, 0]
    y = (v_ros - k[1, 2]) / k[1, 1]
    norm = np.sqrt(x * x + y * y + 1)
    return np.stack([x / norm, y / norm, 1 / norm], axis=-1)


def ros_project(k, points):
    """image_geometry.PinholeCameraModel.project3dToPixel with P = [K | 0]."""
    return np.column_stack(
        [k[0, 0] * points[:, 0] / points[:, 2] + k[0, 2], k[1, 1] * points[:, 1] / points[:, 2] + k[1, 2]]
    )


def random_k():
    fx, fy = RNG.uniform(300, 2000, 2)
    cx, cy = RNG.uniform(200, 900, 2)
    return np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]])


@pytest.mark.parametrize("trial", range(5))
def test_from_opencv_matches_ros_image_geometry(trial):
    k = random_k()
    camera = rf.PinholeCamera.from_opencv(k)
    u_ros, v_ros = RNG.uniform(-100, 1500, (2, 200))
    # ROS pixel u sits at rangefuse u + 0.5 (docs/conventions.md: OpenCV pixel centres are integers).
    np.testing.assert_allclose(camera.ray(u_ros + 0.5, v_ros + 0.5), ros_pixel_to_ray(k, u_ros, v_ros), rtol=1e-12)
    points = np.column_stack([RNG.uniform(-5, 5, (200, 2)), RNG.uniform(0.5, 30, 200)])
    np.testing.assert_allclose(camera.project(points) - 0.5, ros_project(k, points), rtol=1e-12)


def test_from_opencv_is_the_half_pixel_shift_of_from_matrix():
    k = random_k()
    a = rf.PinholeCamera.from_opencv(k, width=1280, height=720)
    b = rf.PinholeCamera.from_matrix(k, width=1280, height=720)
    assert a.cx == b.cx + 0.5 and a.cy == b.cy + 0.5
    assert (a.fx, a.fy) == (b.fx, b.fy)
    np.testing.assert_array_equal(b.K, k)


def test_ray_z1_and_unit_forms():
    camera = rf.PinholeCamera(600, 610, 320, 240)
    u, v = RNG.uniform(0, 640, 50), RNG.uniform(0, 480, 50)
    z1 = camera.ray(u, v, normalize=False)
    np.testing.assert_array_equal(z1[:, 2], 1.0)
    np.testing.assert_allclose(z1[:, 0], (u - 320) / 600, rtol=1e-15)
    unit = camera.ray(u, v)
    np.testing.assert_allclose(np.linalg.norm(unit, axis=1), 1.0, rtol=1e-15)
    np.testing.assert_allclose(unit, z1 / np.linalg.norm(z1, axis=1, keepdims=True), rtol=1e-15)


def test_project_deproject_round_trip_and_invalid_depth():
    camera = rf.PinholeCamera.from_fov(1280, 720, 70)
    u, v = RNG.uniform(0, 1280, 100), RNG.uniform(0, 720, 100)
    depth = RNG.uniform(0.1, 50, 100)
    points = camera.deproject(u, v, depth)
    np.testing.assert_array_equal(points[:, 2], depth)  # z-depth, not range
    np.testing.assert_allclose(camera.project(points), np.column_stack([u, v]), rtol=1e-12)
    bad = camera.deproject([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [0.0, -1.0, np.nan])
    assert np.isnan(bad).all()
    assert np.isnan(camera.project([[1.0, 1.0, 0.0], [1.0, 1.0, -3.0], [np.nan, 0, 1]])).all()


def test_pinhole_bearing_is_atan_and_positive_right():
    camera = rf.PinholeCamera(800, 800, 640.5, 360)
    u = RNG.uniform(0, 1280, 100)
    np.testing.assert_allclose(camera.bearing(u), np.arctan((u - 640.5) / 800), rtol=1e-14)
    assert camera.bearing(1000) > 0 and camera.bearing(100) < 0
    assert camera.elevation(700) > 0  # positive down
    boxes = np.column_stack([u - 10, np.zeros(100), u + 10, np.full(100, 50.0)])
    np.testing.assert_allclose(camera.box_bearing(boxes), np.arctan((u - 640.5) / 800), rtol=1e-12)


@settings(max_examples=200, deadline=None)
@given(
    width=st.floats(16, 8000),
    aspect=st.floats(0.2, 2.0),
    hfov_deg=st.floats(1.0, 179.0),
)
@pytest.mark.filterwarnings("ignore:hfov_deg=.* below 5")  # telephoto fields of view are valid, and hinted at
def test_fov_and_pinhole_agree_at_centre_and_edges(width, aspect, hfov_deg):
    height = width * aspect
    fov = rf.FovCamera(width, height, hfov_deg)
    pin = rf.PinholeCamera.from_fov(width, height, hfov_deg)
    u = np.array([0.0, width / 2, width])
    np.testing.assert_allclose(pin.bearing(u), fov.bearing(u), rtol=1e-12, atol=1e-15)
    assert pin.hfov == pytest.approx(math.radians(hfov_deg), rel=1e-12)
    assert pin.vfov == pytest.approx(fov.vfov, rel=1e-12)
    v = np.array([0.0, height / 2, height])
    np.testing.assert_allclose(pin.elevation(v), fov.elevation(v), rtol=1e-12, atol=1e-15)


def test_fov_camera_is_linear_in_between():
    fov = rf.FovCamera(1000, 500, 90)
    u = RNG.uniform(0, 1000, 100)
    np.testing.assert_allclose(fov.bearing(u), math.radians(45) * (u - 500) / 500, rtol=1e-14)
    pin = rf.PinholeCamera.from_fov(1000, 500, 90)
    assert abs(pin.bearing(750) - fov.bearing(750)) > 0.01  # the models differ off centre and edges


def test_from_fov_with_vfov_sets_fy():
    pin = rf.PinholeCamera.from_fov(1280, 720, 70, vfov_deg=50)
    assert pin.fy == pytest.approx(360 / math.tan(math.radians(25)), rel=1e-14)
    assert pin.vfov == pytest.approx(math.radians(50), rel=1e-12)


def test_hfov_of_off_centre_principal_point():
    pin = rf.PinholeCamera(500, 500, 200, 240, width=640, height=480)
    assert pin.hfov == pytest.approx(math.atan(200 / 500) + math.atan(440 / 500), rel=1e-14)


def test_cameras_pickle_and_repr():
    for camera in (rf.FovCamera(640, 480, 60), rf.PinholeCamera.from_fov(640, 480, 60)):
        clone = pickle.loads(pickle.dumps(camera))
        assert clone.bearing(100.0) == camera.bearing(100.0)
        assert type(camera).__name__ in repr(camera)


def test_strided_and_integer_inputs_are_read_without_surprises():
    camera = rf.PinholeCamera(700, 700, 320, 240)
    grid = np.arange(0, 640 * 3, dtype=np.float64).reshape(3, 640)
    strided = grid[:, ::7]  # non-contiguous
    np.testing.assert_allclose(camera.bearing(strided), np.arctan((strided - 320) / 700), rtol=1e-14)
    ints = np.arange(0, 640, dtype=np.int32)
    np.testing.assert_allclose(camera.bearing(ints), np.arctan((ints - 320) / 700), rtol=1e-14)
    assert isinstance(camera.bearing(3), float)
    assert camera.bearing(np.float32(320)) == 0.0
    fortran = np.asfortranarray(RNG.uniform(0, 640, (4, 5)))
    np.testing.assert_allclose(camera.bearing(fortran), np.arctan((fortran - 320) / 700), rtol=1e-14)


# Found by probing from outside (formerly test_regressions.py, items 11 and 12, and the new user's paper cuts)


def test_a_point_at_vanishing_depth_projects_to_nan_not_inf():
    camera = rf.PinholeCamera(500, 500, 320, 240, 640, 480)
    assert np.isnan(camera.project(np.array([[1.0, 1.0, 1e-320]]))).all()
    np.testing.assert_allclose(camera.project(np.array([[1.0, 1.0, 2.0]])), [[570.0, 490.0]])


def test_camera_info_as_a_dict_and_a_clear_error():
    k = [500.0, 0, 319.5, 0, 510.0, 239.5, 0, 0, 1]
    camera = rf.PinholeCamera.from_camera_info({"k": k, "width": 640, "height": 480})
    assert (camera.fx, camera.cx, camera.cy, camera.width) == (500.0, 320.0, 240.0, 640)
    with pytest.raises(ValueError, match="none of the fields"):
        rf.PinholeCamera.from_camera_info({"width": 640, "height": 480})
    with pytest.raises(ValueError, match="none of the fields"):
        rf.PinholeCamera.from_camera_info(SimpleNamespace(width=640))


def test_the_fov_cameras_message_names_the_python_default():
    # The core's messages are neutral; the binding says "None" where Python users pass None.
    with pytest.raises(ValueError, match="or None to derive it"):
        rf.FovCamera(640, 480, 60, vfov_deg=200)


# Bad input: a ValueError or TypeError naming the argument, or NaN (formerly test_bad_input.py)

NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize("hfov", [0.0, -30.0, 180.0, 200.0, NAN, INF])
def test_bad_fov(hfov):
    for make in (rf.FovCamera, rf.PinholeCamera.from_fov):
        with pytest.raises(ValueError, match="hfov_deg"):
            make(640, 480, hfov)


@pytest.mark.parametrize("vfov", [0.0, -1.0, 180.0, INF])
def test_bad_vfov(vfov):
    with pytest.raises(ValueError, match="vfov_deg"):
        rf.FovCamera(640, 480, 60, vfov)


@pytest.mark.parametrize("size", [0.0, -640.0, NAN, INF])
def test_bad_image_size(size):
    with pytest.raises(ValueError, match="width"):
        rf.FovCamera(size, 480, 60)
    with pytest.raises(ValueError, match="height"):
        rf.PinholeCamera.from_fov(640, size, 60)
    with pytest.raises(ValueError, match="width"):
        rf.clip_boxes([0, 0, 1, 1], size, 10)


@pytest.mark.parametrize("focal", [0.0, -500.0, NAN, INF])
def test_bad_focal_length(focal):
    with pytest.raises(ValueError, match="fx"):
        rf.PinholeCamera(focal, 500, 320, 240)
    with pytest.raises(ValueError, match="fy"):
        rf.PinholeCamera(500, focal, 320, 240)
    with pytest.raises(ValueError, match="focal_px"):
        rf.depth_from_disparity([1.0], focal, 0.1)
    with pytest.raises(ValueError, match="fx"):
        rf.PinholeCamera.from_matrix([[focal, 0, 1], [0, 1, 1], [0, 0, 1]])


def test_bad_matrices():
    with pytest.raises(ValueError, match="K"):
        rf.PinholeCamera.from_opencv(np.eye(4))
    with pytest.raises(ValueError, match="K"):
        rf.PinholeCamera.from_matrix([[500, 2, 320], [0, 500, 240], [0, 0, 1]])  # skew
    with pytest.raises(ValueError, match="K"):
        rf.PinholeCamera.from_matrix([500, 0, 320])


def test_bad_principal_point():
    with pytest.raises(ValueError, match="cx"):
        rf.PinholeCamera(500, 500, NAN, 240)


def test_unknown_image_size_for_fov():
    camera = rf.PinholeCamera(500, 500, 320, 240)
    assert camera.width is None
    with pytest.raises(ValueError, match="width="):
        _ = camera.hfov


def test_ideal_camera_pixel_maps_give_nan_for_non_finite_input():
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    for method in (camera.undistort_points, camera.distort_points):
        out = method([[INF, 10.0], [10.0, -INF], [NAN, 1.0]])
        assert np.isnan(out).all(), method
    assert np.isnan(camera.undistort_boxes([[0, 0, INF, 10]])).all()
    assert np.isnan(camera.box_bearing([[0, 0, INF, 10]])).all()


def test_an_inverted_box_has_no_bearing_on_any_camera():
    inverted = [[40.0, 10, 20, 30]]
    ideal = rf.PinholeCamera.from_fov(640, 480, 70)
    distorted = rf.PinholeCamera(500, 500, 320, 240, 640, 480, dist=[0.1, 0.01, 0, 0])
    for camera in (ideal, distorted, rf.FovCamera(640, 480, 70)):
        assert np.isnan(camera.box_bearing(inverted)).all(), camera


def test_an_fov_cameras_focal_length_in_y_is_the_pinholes_of_its_vertical_fov():
    """The rangers read fy through the compiled focal_y: for a FovCamera, (height / 2) / tan(vfov / 2)."""
    from rangefuse import rangers

    for camera in (rf.FovCamera(640, 480, 60), rf.FovCamera(1280, 720, 90, vfov_deg=50)):
        assert rangers.focal_y(camera) == pytest.approx((camera.height / 2) / math.tan(camera.vfov / 2), rel=1e-15)
    pinhole = rf.PinholeCamera(500.0, 510.0, 320, 240, 640, 480)
    assert rangers.focal_y(pinhole) == 510.0


# The papers' worked examples (docs/methods.md; formerly test_papers.py): expected values are the papers'
# printed digits, or docs/methods.md's resolution of a misprint, never values computed by rangefuse.


def test_fpv_to_bev_angle_equation_worked_checks():
    """FPV to BEV, "Angle" equation: W/2 -> 0, W -> +FOV/2, 3W/4 -> +FOV/4."""
    width, fov_deg = 1920, 69.0
    camera = rf.FovCamera(width, 1080, fov_deg)
    half = math.radians(fov_deg) / 2
    assert camera.bearing(width / 2) == 0.0
    assert camera.bearing(width) == pytest.approx(half, rel=1e-12)
    assert camera.bearing(3 * width / 4) == pytest.approx(half / 2, rel=1e-12)


# The input contract (formerly test_bad_input.py): a ValueError or TypeError naming the argument, or NaN.


@pytest.mark.parametrize("bad", NOT_NUMBERS)
def test_cameras_refuse_non_numbers_naming_the_argument(bad):
    with pytest.raises(TypeError, match="hfov_deg"):
        rf.FovCamera(640, 480, bad)
    with pytest.raises(TypeError, match="u must be a real number"):
        rf.PinholeCamera(500, 500, 320, 240).bearing(bad)
    with pytest.raises(ValueError, match="u must be a rectangular array"):
        rf.PinholeCamera(500, 500, 320, 240).bearing(RAGGED)


def test_cameras_refuse_arrays_where_scalars_belong_and_unbroadcastable_shapes():
    with pytest.raises(TypeError, match="width must be a single real number"):
        rf.FovCamera([640, 320], 480, 60)
    with pytest.raises(ValueError, match="cannot be broadcast"):
        rf.PinholeCamera(500, 500, 320, 240).deproject(np.ones(3), np.ones(2), 1.0)
    with pytest.raises(TypeError, match="mount"):
        rf.PinholeCamera.from_fov(640, 480, 70).with_mount("x")


def test_cameras_take_empty_inputs():
    camera = rf.FovCamera(640, 480, 60)
    assert camera.bearing(np.array([])).shape == (0,)
    assert camera.box_bearing(np.empty((0, 4))).shape == (0,)
    assert rf.PinholeCamera(1, 1, 0, 0).project(np.empty((0, 3))).shape == (0, 2)


@pytest.mark.parametrize("make", [lambda fov: rf.PinholeCamera.from_fov(1280, 720, hfov_deg=fov),
                                  lambda fov: rf.FovCamera(1280, 720, fov),
                                  lambda fov: rf.PinholeCamera.from_fov(1280, 720, 60, vfov_deg=fov)],
                         ids=["from_fov", "FovCamera", "vfov_deg"])  # fmt: skip
def test_a_field_of_view_below_5_degrees_hints_at_radians(make):
    """Before: from_fov(..., hfov_deg=1.2), radians by mistake, silently gave fx = 61113 px."""
    with pytest.warns(UserWarning, match=r"math.degrees\(1.2\) = 68.75"):
        camera = make(1.2)
    assert camera.width == 1280  # the value is kept: a 1.2 deg telephoto lens is possible
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        make(60.0)
