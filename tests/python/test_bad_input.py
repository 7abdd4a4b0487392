"""The input contract across the API: bad arguments raise ValueError/TypeError naming the argument, bad values
give NaN rows, never inf. Each test here checks several areas at once; the checks of one area's arguments sit in
that area's file (test_camera.py, test_box.py, test_scan.py, ...)."""

import numpy as np
import pytest

import rangefuse as rf

# Boxes outside the map are these tests' subject: their warning is asserted where it is the point.
pytestmark = pytest.mark.filterwarnings("ignore:.*boxes lie wholly outside:RuntimeWarning")

NAN, INF = float("nan"), float("inf")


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
