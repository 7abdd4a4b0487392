"""Bad arguments raise ValueError/TypeError naming the argument; bad values give NaN."""

from types import SimpleNamespace

import numpy as np
import pytest

import rangefuse as rf

# Boxes outside the map are these tests' subject: their warning is asserted where it is the point.
pytestmark = pytest.mark.filterwarnings("ignore:.*boxes lie wholly outside:RuntimeWarning")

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


@pytest.mark.parametrize("shape", [(3,), (5,), (2, 3), (2, 5), (2, 2, 4), ()])
def test_boxes_of_the_wrong_shape(shape):
    boxes = np.zeros(shape)
    with pytest.raises(ValueError, match=r"boxes must have shape \(N, 4\)"):
        rf.shrink_boxes(boxes, 0.5)
    with pytest.raises(ValueError, match="boxes"):
        rf.InversePixelProjection().diagonal(boxes)
    with pytest.raises(ValueError, match="boxes"):
        rf.FovCamera(640, 480, 60).box_bearing(boxes)


def test_nan_and_inverted_boxes_give_nan_not_errors():
    boxes = [[NAN, 0, 10, 10], [10, 10, 0, 0], [0, 0, INF, 10]]
    assert np.isnan(rf.InversePixelProjection().forward(boxes)).all()
    assert np.isnan(rf.shrink_boxes(boxes, 0.5)).all()
    assert np.isnan(rf.iou(boxes, [0, 0, 10, 10])).all()


@pytest.mark.parametrize("factor", [0.0, -0.5, NAN, INF])
def test_bad_shrink_factor(factor):
    with pytest.raises(ValueError, match="factor"):
        rf.shrink_boxes([0, 0, 10, 10], factor)


def test_bad_sizes_for_scale_boxes():
    with pytest.raises(ValueError, match="from_size"):
        rf.scale_boxes([0, 0, 1, 1], (0, 10), (5, 5))
    with pytest.raises(ValueError, match="to_size"):
        rf.scale_boxes([0, 0, 1, 1], (10, 10), (5, -5))
    with pytest.raises(ValueError, match="from_size"):
        rf.scale_boxes([0, 0, 1, 1], (10, 10, 3), (5, 5))


def test_bad_ipp_constants():
    with pytest.raises(ValueError, match="k2"):
        rf.InversePixelProjection(800, 0, 1300)
    with pytest.raises(ValueError, match="k3"):
        rf.InversePixelProjection(800, 7500, -1)
    with pytest.raises(ValueError, match="k1"):
        rf.InversePixelProjection(NAN, 7500, 1300)


def test_bad_depth_ranges():
    with pytest.raises(ValueError, match="baseline"):
        rf.depth_from_disparity(1.0, 700.0, 0.0)
    with pytest.raises(ValueError, match="min_depth"):
        rf.disp_to_depth(0.5, min_depth=0.0)
    with pytest.raises(ValueError, match="min_depth must be smaller"):
        rf.disp_to_depth(0.5, min_depth=10.0, max_depth=1.0)


@pytest.mark.parametrize("increment", [0.0, NAN, INF, -INF])
def test_bad_scan_increment(increment):
    with pytest.raises(ValueError, match="angle_increment"):
        rf.LaserScan([1.0, 2.0], 0.0, increment)


def test_bad_scan_limits_and_shapes():
    with pytest.raises(ValueError, match="range_min must be smaller"):
        rf.LaserScan([1.0], 0.0, 0.1, range_min=5.0, range_max=1.0)
    with pytest.raises(ValueError, match="range_min"):
        rf.LaserScan([1.0], 0.0, 0.1, range_min=-1.0)
    with pytest.raises(ValueError, match="range_max"):
        rf.LaserScan([1.0], 0.0, 0.1, range_max=NAN)
    with pytest.raises(ValueError, match="ranges must be one-dimensional"):
        rf.LaserScan(np.ones((2, 3)), 0.0, 0.1)
    with pytest.raises(ValueError, match="1080"):
        rf.LaserScan.hokuyo_utm30lx(np.ones(1000))
    scan = rf.LaserScan([1.0, 2.0, 3.0], 0.0, 0.1)
    with pytest.raises(TypeError, match="angle_lo"):
        scan.nearest_in_sector("a", 0.1)


def test_nan_inf_negative_scan_ranges_are_invalid_beams():
    scan = rf.LaserScan([NAN, INF, -INF, -1.0, 2.0], 0.0, 0.1)
    points, valid = scan.to_cartesian()
    np.testing.assert_array_equal(valid, [False, False, False, False, True])
    assert np.isfinite(points[4]).all() and np.isnan(points[:4]).all()


@pytest.mark.parametrize("bad", ["abc", b"12", None, [1, "a"], {"a": 1}, 1 + 2j, [[1, 2], [3]]])
def test_non_numbers_raise_type_error_naming_the_argument(bad):
    with pytest.raises(TypeError, match="hfov_deg"):
        rf.FovCamera(640, 480, bad)
    with pytest.raises(TypeError, match="u must be a real number"):
        rf.PinholeCamera(500, 500, 320, 240).bearing(bad)
    with pytest.raises(TypeError, match="boxes"):
        rf.shrink_boxes(bad, 0.5)
    with pytest.raises(TypeError, match="ranges"):
        rf.LaserScan(bad, 0.0, 0.1)


def test_arrays_where_scalars_belong():
    with pytest.raises(TypeError, match="width must be a single real number"):
        rf.FovCamera([640, 320], 480, 60)


def test_mismatched_shapes_raise_value_error():
    with pytest.raises(ValueError, match="r with shape .* and angle with shape .* cannot be broadcast"):
        rf.polar_to_cartesian(np.ones(3), np.ones(4))
    with pytest.raises(ValueError, match="cannot be broadcast"):
        rf.PinholeCamera(500, 500, 320, 240).deproject(np.ones(3), np.ones(2), 1.0)


def test_empty_inputs():
    camera = rf.FovCamera(640, 480, 60)
    assert camera.bearing(np.array([])).shape == (0,)
    assert camera.box_bearing(np.empty((0, 4))).shape == (0,)
    assert rf.iou(np.empty((0, 4)), np.empty((3, 4))).shape == (0, 3)
    assert rf.PinholeCamera(1, 1, 0, 0).project(np.empty((0, 3))).shape == (0, 2)


def test_fit_bad_input():
    x = np.linspace(0, 1, 5)
    with pytest.raises(ValueError, match="degree must be smaller"):
        rf.fit_polynomial(x, x, 5)
    with pytest.raises(ValueError, match="degree must be smaller"):
        rf.fit_polynomial(np.ones(10), np.arange(10.0), 1)  # one distinct x
    with pytest.raises(ValueError, match="degree must be >= 0"):
        rf.fit_polynomial(x, x, -1)
    with pytest.raises(ValueError, match="same length"):
        rf.fit_polynomial(x, x[:4], 1)
    with pytest.raises(ValueError, match="weights must be finite and >= 0"):
        rf.fit_polynomial(x, x, 1, weights=[1, 1, -1, 1, 1])
    with pytest.raises(ValueError, match="too few"):
        rf.fit_polynomial([], [], 0)
    with pytest.raises(ValueError, match="too few"):
        rf.fit_polynomial([np.nan, np.nan], [1.0, 2.0], 0)
    with pytest.raises(TypeError, match="degree must be an int"):
        rf.fit_polynomial(x, x, 1.5)
    with pytest.raises(ValueError, match="method"):
        rf.select_degree(x, x, method="loo")
    with pytest.raises(ValueError, match="more rows|too few"):
        rf.fit_linear(np.ones((2, 3)), np.ones(2))
    with pytest.raises(ValueError, match="degenerate"):
        rf.fit_linear(np.ones((10, 2)), np.arange(10.0))
    with pytest.raises(ValueError, match="at least 2 points"):
        rf.fit_scale_shift(np.ones(3), np.full(3, np.nan))
    with pytest.raises(ValueError, match="constant"):
        rf.fit_scale_shift(np.ones(5), np.arange(1.0, 6.0))
    with pytest.raises(ValueError, match="same shape"):
        rf.fit_scale_shift(np.ones(5), np.ones(4))
    with pytest.raises(ValueError, match="space"):
        rf.fit_scale_shift(np.arange(5.0), np.arange(1.0, 6.0), space="log")


# --- never inf, and errors of the right kind (issue 22, defects 10-12) ---------


def assert_no_inf(obs):
    for name in ("depth", "bearing", "range", "x", "y", "depth_sigma", "bearing_sigma", "cov"):
        values = getattr(obs, name)
        if values is not None:
            assert not np.isinf(values).any(), name
    assert not np.isfinite(obs.x[~obs.valid]).any()


def test_huge_values_give_nan_rows_never_inf():
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    boxes = np.array([[300.0, 100, 340, 380], [10, 10, 20, 30]])
    huge = np.full((480, 640), 1e308)
    cases = [
        (rf.SizePrior(1e306), {}),
        (rf.SizePrior(1.7, height_sigma=1e306), {}),
        (rf.DepthMap(), {"depth": huge}),
        (rf.DepthMap(sensor=rf.uncertainty.proportional(1e300)), {"depth": np.full((480, 640), 5.0)}),
        (rf.LaserSector(), {"scan": rf.LaserScan(np.full(360, 1e308), -np.pi, np.radians(1))}),
        (rf.Fusion([rf.SizePrior(1e306), rf.DepthMap()]), {"depth": huge}),
    ]
    for ranger, data in cases:
        obs = rf.Pipeline(camera, ranger).process(detections=boxes, **data)
        assert_no_inf(obs)
        assert not obs.valid.any(), ranger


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


def test_wrong_types_raise_type_errors_naming_the_argument():
    camera = rf.PinholeCamera.from_fov(640, 480, 70)
    with pytest.raises(TypeError, match="mount"):
        camera.with_mount("x")
    with pytest.raises(TypeError, match="start"):
        rf.fit_mount([[0, 0, 10, 10]] * 3, [[1, 0], [2, 0], [3, 1]], camera, start="x")
    with pytest.raises(TypeError, match="camera"):
        rf.Pipeline(None, rf.DepthMap())
    with pytest.raises(TypeError, match="ranger"):
        rf.Pipeline(camera, None)
    with pytest.raises(TypeError, match="n_init"):
        rf.Tracker(n_init=INF)
    with pytest.raises(TypeError, match="focal_px"):
        rf.uncertainty.stereo("500", 0.1)


@pytest.mark.parametrize("args", [(5e-324, 0.1), (500.0, 5e-324), (1e300, 1e300, 1e-300)])
def test_sensor_models_refuse_parameters_that_underflow_or_overflow(args):
    with pytest.raises(ValueError, match="stereo"):
        rf.uncertainty.stereo(*args)


@pytest.mark.parametrize("stamp", [INF, -INF, NAN, 1e20, 2.0**31, -(2.0**31) - 1])
def test_ros_stamps_outside_int32_seconds_are_refused(stamp):
    tracker = rf.Tracker()
    tracker.update(SimpleNamespace(xy=np.array([[1.0, 2.0]]), valid=np.array([True]), cov=None, t=0.0, track_id=None))
    with pytest.raises(ValueError, match="stamp"):
        tracker.to_ros(stamp=stamp)
    with pytest.raises(TypeError, match="stamp"):
        tracker.to_ros(stamp="now")
    assert tracker.to_ros(stamp=2.0**31 - 1)[0]["header"]["stamp"]["sec"] == 2**31 - 1


def test_ragged_boxes_get_a_rangefuse_message():
    camera = rf.PinholeCamera.from_fov(64, 48, 60)
    with pytest.raises(ValueError, match="rows of equal length"):
        rf.Pipeline(camera, rf.SizePrior()).process(detections=[[0, 0, 1, 1], [0, 0, 1]])
    with pytest.raises(ValueError, match="xyxy must be rows of equal length"):
        rf.Detections([[0, 0, 1, 1], [0, 0, 1]])
