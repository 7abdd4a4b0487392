"""Real cameras against OpenCV, ROS image_geometry's own tests, scipy's rotations and rendered scenes.

rangefuse pixels are OpenCV's plus 0.5 (pixel centres at j + 0.5), so every
comparison with OpenCV or ROS shifts by 0.5.
"""

import math
import re
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import require_module, require_or_skip
from scipy.spatial.transform import Rotation

import rangefuse as rf

RNG = np.random.default_rng(2026)
K = np.array([[812.0, 0, 641.3], [0, 806.5, 357.9], [0, 0, 1]])
MODELS = {
    "plumb_bob": lambda rng: np.array(
        [rng.uniform(-0.4, -0.1), rng.uniform(0.0, 0.2), *rng.uniform(-2e-3, 2e-3, 2), rng.uniform(-0.05, 0.05)]
    ),
    "rational_polynomial": lambda rng: np.array(
        [
            rng.uniform(-0.3, 0.3),
            rng.uniform(-0.2, 0.2),
            *rng.uniform(-2e-3, 2e-3, 2),
            rng.uniform(-0.05, 0.05),
            rng.uniform(0, 0.3),
            rng.uniform(-0.1, 0.1),
            rng.uniform(-0.05, 0.05),
        ]
    ),  # fmt: skip
    "equidistant": lambda rng: rng.uniform(-0.05, 0.05, 4),
}


def cv2_project(cv2, points, dist, model):
    zero = np.zeros(3)
    if model == "equidistant":
        out, _ = cv2.fisheye.projectPoints(points.reshape(-1, 1, 3), zero, zero, K, dist)
    else:
        out, _ = cv2.projectPoints(points, zero, zero, K, dist)
    return out.reshape(-1, 2)


def cv2_undistort(cv2, uv, dist, model):
    """OpenCV's undistortion iterated to convergence (its default stops after 5 steps)."""
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 500, 1e-16)
    if model == "equidistant":
        return cv2.fisheye.undistortPoints(uv.reshape(-1, 1, 2), K, dist, P=K, criteria=criteria).reshape(-1, 2)
    return cv2.undistortPointsIter(uv.reshape(-1, 1, 2), K, dist, None, K, criteria).reshape(-1, 2)


def radial_fold(dist, model):
    """The first radius (normalised, or tan(theta) for the fisheye) where the radial map stops increasing."""
    if model == "equidistant":
        theta = np.linspace(0, math.pi / 2, 200001)
        t2 = theta**2
        mapped = theta * (1 + dist[0] * t2 + dist[1] * t2**2 + dist[2] * t2**3 + dist[3] * t2**4)
        radius = np.tan(np.minimum(theta, math.pi / 2 - 1e-9))
    else:
        k = np.zeros(8)
        k[: len(dist)] = dist
        radius = np.linspace(0, 12, 200001)
        r2 = radius**2
        mapped = radius * (1 + k[0] * r2 + k[1] * r2**2 + k[4] * r2**3) / (1 + k[5] * r2 + k[6] * r2**2 + k[7] * r2**3)
    falling = np.flatnonzero(np.diff(mapped) <= 0)
    return radius[falling[0]] if falling.size else np.inf


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("seed", range(4))
def test_projection_and_undistortion_match_opencv_on_random_coefficients(model, seed):
    cv2 = require_module("cv2")
    rng = np.random.default_rng(seed)
    dist = MODELS[model](rng)
    camera = rf.PinholeCamera.from_opencv(K, 1280, 720, dist=dist, model=model)
    points = np.column_stack([rng.uniform(-0.75, 0.75, 400), rng.uniform(-0.45, 0.45, 400), rng.uniform(1, 30, 400)])
    points[:, :2] *= points[:, 2:]
    ours = camera.project(points) - 0.5
    inside = np.isfinite(ours).all(axis=1)
    np.testing.assert_allclose(ours[inside], cv2_project(cv2, points, dist, model)[inside], rtol=0, atol=1e-9)
    # NaN only past the radial fold, found here by brute force on the radial map.
    radius = np.hypot(points[:, 0], points[:, 1]) / points[:, 2]
    assert (radius[~inside] > radial_fold(dist, model) * (1 - 1e-6)).all()
    uv = np.column_stack([rng.uniform(0, 1280, 400), rng.uniform(0, 720, 400)])
    ours = camera.undistort_points(uv + 0.5) - 0.5
    theirs = cv2_undistort(cv2, uv, dist, model)
    # Where OpenCV's answer projects back onto the raw pixel it converged; there
    # rangefuse must agree. Elsewhere (beyond the fold) rangefuse gives NaN.
    # (to 1e-9 px: near the fold the map is nearly flat and a looser residual leaves the point loose too).
    normalised = np.column_stack([(theirs - K[:2, 2]) / K.diagonal()[:2], np.ones(len(uv))])
    converged = np.abs(cv2_project(cv2, normalised, dist, model) - uv).max(axis=1) < 1e-9
    assert converged.mean() > 0.5
    np.testing.assert_allclose(ours[converged], theirs[converged], rtol=0, atol=1e-6)
    assert np.isnan(ours[~np.isfinite(ours).all(axis=1)]).all()
    # The round trip is exact wherever rangefuse answers.
    ok = np.isfinite(ours).all(axis=1)
    np.testing.assert_allclose(camera.distort_points(ours[ok] + 0.5), uv[ok] + 0.5, rtol=0, atol=1e-8)


def test_undistortion_is_nan_beyond_the_fold_never_a_wrong_point():
    """k1 = -0.5 folds the radial map at r = 1/sqrt(1.5): beyond it no pixel has a preimage in the field."""
    camera = rf.PinholeCamera(500, 500, 500, 500, 1000, 1000, dist=[-0.5, 0, 0, 0, 0])
    r_fold = 1 / math.sqrt(1.5)
    peak = r_fold * (1 - 0.5 * r_fold**2)  # the largest distorted radius
    inside = camera.undistort_points([[500 + 500 * 0.99 * peak, 500.0]])
    assert np.isfinite(inside).all() and inside[0, 0] - 500 < 500 * r_fold
    assert np.isnan(camera.undistort_points([[500 + 500 * 1.01 * peak, 500.0]])).all()
    assert np.isnan(camera.project([[1.2, 0.0, 1.0]])).all()  # r = 1.2 is past the fold: no raw pixel
    assert math.isnan(camera.bearing(500 + 500 * 1.01 * peak, 500.0))


def brute_force_field(k, r_top=11.43, samples=400_000):
    """The valid field's radius by brute force: the first sample where the rational denominator is not
    positive or the radial map r * radial(r^2) stops increasing (numpy, dense sampling)."""
    k1, k2, _, _, k3, k4, k5, k6 = k
    r = np.linspace(0, r_top, samples)
    u = r * r
    den = 1 + u * (k4 + u * (k5 + u * k6))
    with np.errstate(divide="ignore", invalid="ignore"):
        mapped = r * (1 + u * (k1 + u * (k2 + u * k3))) / den
    bad = (den <= 0) | ~(np.diff(mapped, prepend=-1.0) > 0)
    return r[np.argmax(bad) - 1] if bad.any() else math.inf


def preimage_by_bisection(k, rd, r_max):
    """The r in [0, r_max) with r * radial(r^2) = rd, by bisection on the increasing map."""
    k1, k2, _, _, k3, k4, k5, k6 = k

    def mapped(r):
        u = r * r
        return r * (1 + u * (k1 + u * (k2 + u * k3))) / (1 + u * (k4 + u * (k5 + u * k6)))

    lo, hi = 0.0, r_max * (1 - 1e-12)
    if mapped(hi) < rd:
        return math.nan
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if mapped(mid) < rd else (lo, mid)
    return (lo + hi) / 2


def test_rational_undistortion_stops_at_the_pole_of_its_denominator():
    """Issue 22: the slope stays positive across a pole, so the old fold search missed it; 155 of 641 centre-row
    pixels came back past r = 0.698, and u = 1126 gave a 50.5 degree bearing. Checked against brute force."""
    k = [0, 0, 0, 0, -1.19, -1.93, 0, -0.52]
    camera = rf.PinholeCamera(500, 500, 640, 480, 1280, 960, dist=k, model="rational_polynomial")
    assert brute_force_field(k) == pytest.approx(0.698, abs=1e-3)
    # The pole itself: the least positive root of 1 + k4 u + k5 u^2 + k6 u^3 (numpy), u = r^2.
    roots = np.roots([k[7], k[6], k[5], 1.0])
    r_pole = math.sqrt(min(u.real for u in roots if abs(u.imag) < 1e-12 and u.real > 0))
    u = np.arange(640.0, 1281.0)
    ideal = camera.undistort_points(np.column_stack([u, np.full_like(u, 480.0)]))
    r = (ideal[:, 0] - 640) / 500
    expected = np.array([preimage_by_bisection(k, (x - 640) / 500, r_pole) for x in u])
    assert np.all(np.isfinite(r) == np.isfinite(expected))
    assert np.nanmax(r) < r_pole
    np.testing.assert_allclose(r, expected, rtol=0, atol=1e-9)
    assert abs(camera.bearing(1126.0, 480.0)) < math.atan(r_pole)


@pytest.mark.parametrize("seed", range(40))
def test_undistortion_never_answers_outside_the_brute_force_field(seed):
    """Random rational models, some with poles: every finite answer lies inside the brute-force valid field
    and distorts back to its pixel."""
    rng = np.random.default_rng(seed)
    k = [*rng.normal(0, 0.5, 2), 0.0, 0.0, rng.normal(0, 0.5), *rng.normal(0, 1.0, 3)]
    camera = rf.PinholeCamera(400, 400, 400, 300, 800, 600, dist=k, model="rational_polynomial")
    r_field = brute_force_field(k)
    uv = np.column_stack([np.linspace(0, 1600, 401), np.full(401, 300.0)])
    ideal = camera.undistort_points(uv)
    ok = np.isfinite(ideal).all(axis=1)
    r = np.abs(ideal[ok, 0] - 400) / 400
    assert np.all(r <= r_field * (1 + 1e-3) + 1e-9), (k, r.max(), r_field)
    np.testing.assert_allclose(camera.distort_points(ideal[ok]), uv[ok], rtol=0, atol=1e-6)


def box_edge_points(boxes, samples=9):
    """The corners and `samples` points per side of each box (x1, y1, x2, y2), as the bearing of a box reads them."""
    f = np.linspace(0, 1, samples)
    x1, y1, x2, y2 = (boxes[:, k : k + 1] for k in range(4))
    u, v = x1 + f * (x2 - x1), y1 + f * (y2 - y1)
    us = np.concatenate([u, u, np.broadcast_to(x1, u.shape), np.broadcast_to(x2, u.shape)], axis=1)
    vs = np.concatenate([np.broadcast_to(y1, u.shape), np.broadcast_to(y2, u.shape), v, v], axis=1)
    return np.stack([us, vs], axis=2)


def opencv_box_bearing(cv2, boxes, dist, model):
    """Each box's bearing as OpenCV gives it: the atan of the centre of its undistorted edge points' hull."""
    points = box_edge_points(boxes).reshape(-1, 2)
    ideal = cv2_undistort(cv2, points - 0.5, dist, model).reshape(len(boxes), -1, 2) + 0.5
    centre = (ideal[:, :, 0].min(axis=1) + ideal[:, :, 0].max(axis=1)) / 2
    return np.arctan((centre - 0.5 - K[0, 2]) / K[0, 0])


@pytest.mark.parametrize("threads", [1, 3])
def test_a_threaded_frame_undistorts_every_box_as_opencv(threads):
    """The frame undistorts its boxes on the DepthMap's threads (tasks of 8 boxes): each of 101 boxes,
    the last task short, gets OpenCV's bearing and a depth-map range along its own ray."""
    cv2 = require_module("cv2")
    rng = np.random.default_rng(7)
    dist = MODELS["plumb_bob"](rng)
    camera = rf.PinholeCamera.from_opencv(K, 1280, 720, dist=dist)
    x1, y1 = rng.uniform(0, 1100, 101), rng.uniform(0, 500, 101)
    boxes = np.column_stack([x1, y1, x1 + rng.uniform(8, 180, 101), y1 + rng.uniform(20, 220, 101)])
    depth = np.full((720, 1280), 6.0, np.float32)
    obs = rf.Pipeline(camera, rf.DepthMap(threads=threads)).process(detections=boxes, depth=depth)
    bearing = opencv_box_bearing(cv2, boxes, dist, "plumb_bob")
    np.testing.assert_allclose(obs.bearing, bearing, rtol=1e-9)
    np.testing.assert_allclose(obs.range, 6.0 / np.cos(bearing), rtol=1e-9)


@pytest.mark.parametrize("model", ["plumb_bob", "rational_polynomial"])
@pytest.mark.parametrize("seed", range(3))
def test_bearing_sigma_through_a_lens_is_opencvs_central_difference(model, seed):
    """A box's bearing sigma is the central difference of its bearing over a move of -0.5 and +0.5 px
    (times the edge sigma / sqrt 2): here each moved box's bearing comes from OpenCV's undistortion of its
    edge points, the atan of its hull's centre."""
    cv2 = require_module("cv2")
    rng = np.random.default_rng(100 + seed)
    dist = MODELS[model](rng)
    camera = rf.PinholeCamera.from_opencv(K, 1280, 720, dist=dist, model=model)
    x1, y1 = rng.uniform(0, 1100, 60), rng.uniform(0, 500, 60)
    boxes = np.column_stack([x1, y1, x1 + rng.uniform(8, 180, 60), y1 + rng.uniform(20, 220, 60)])

    shift = np.array([0.5, 0, 0.5, 0])
    right, left = (opencv_box_bearing(cv2, boxes + d, dist, model) for d in (shift, -shift))
    step = np.abs(right - left)
    pixel_sigma = 2.0
    obs = rf.Pipeline(camera, rf.SizePrior(1.7, pixel_sigma=pixel_sigma, box_sigma=0.0)).process(detections=boxes)
    np.testing.assert_allclose(obs.bearing_sigma, step * pixel_sigma / math.sqrt(2), rtol=1e-9)
    np.testing.assert_array_equal(obs.bearing, camera.box_bearing(boxes))


def test_bad_distortion_arguments():
    with pytest.raises(ValueError, match="plumb_bob takes 4 or 5"):
        rf.PinholeCamera(500, 500, 320, 240, dist=[0.1, 0.2, 0.0])
    with pytest.raises(ValueError, match="rational_polynomial 8"):
        rf.PinholeCamera(500, 500, 320, 240, dist=np.zeros(8) + 0.1)
    with pytest.raises(ValueError, match="model must be"):
        rf.PinholeCamera(500, 500, 320, 240, dist=[0.1] * 4, model="kannala")
    with pytest.raises(ValueError, match="finite"):
        rf.PinholeCamera(500, 500, 320, 240, dist=[np.nan, 0, 0, 0])
    with pytest.raises(TypeError, match="dist"):
        rf.PinholeCamera(500, 500, 320, 240, dist="abc")
    ideal = rf.PinholeCamera(500, 500, 320, 240, dist=[0, 0, 0, 0, 0])
    assert not ideal.has_distortion
    np.testing.assert_array_equal(ideal.undistort_points([[10.0, 20.0]]), [[10.0, 20.0]])


def test_distorted_camera_pickles_and_prints():
    import pickle

    camera = rf.PinholeCamera(500, 510, 320, 240, 640, 480, dist=[-0.1, 0.01, 0, 0], mount=rf.Mount(z=1.2, pitch=0.1))
    clone = pickle.loads(pickle.dumps(camera))
    np.testing.assert_array_equal(clone.dist, camera.dist)
    assert clone.model == "plumb_bob" and clone.mount == camera.mount
    assert "dist=" in repr(camera) and "mount=Mount(" in repr(camera)


# OpenCV's chessboard sample camera (Debian opencv-doc: left01..14.jpg) ---------------------


def chessboard_calibration():
    cv2 = require_module("cv2")
    pattern = (9, 6)
    board = np.zeros((pattern[0] * pattern[1], 3), np.float32)
    board[:, :2] = np.mgrid[0 : pattern[0], 0 : pattern[1]].T.reshape(-1, 2)  # one square = 1 unit
    images, corners = [], []
    try:
        rf.datasets.opencv_sample("left01.jpg")
    except FileNotFoundError as error:
        require_or_skip(False, str(error))
    for i in range(1, 15):
        try:
            path = rf.datasets.opencv_sample(f"left{i:02d}.jpg")
        except FileNotFoundError:
            continue  # OpenCV's samples have no left10.jpg
        gray = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
        found, c = cv2.findChessboardCorners(gray, pattern)
        if found:
            stop = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 30, 1e-3)
            c = cv2.cornerSubPix(gray, c, (11, 11), (-1, -1), stop)
            images.append(path)
            corners.append(c.reshape(-1, 2).astype(np.float64))
    size = gray.shape[::-1]
    _, k, dist, rvecs, tvecs = cv2.calibrateCamera([board] * len(corners), [c.astype(np.float32) for c in corners],
                                                  size, None, None)  # fmt: skip
    return cv2, board, corners, k, dist.reshape(-1), rvecs, tvecs, size


def test_chessboard_calibration_projects_and_undistorts_as_opencv():
    cv2, board, corners, k, dist, rvecs, tvecs, size = chessboard_calibration()
    assert len(corners) >= 10
    camera = rf.PinholeCamera.from_opencv(k, *size, dist=dist)
    worst_shift = 0.0
    for c, rvec, tvec in zip(corners, rvecs, tvecs):
        r, _ = cv2.Rodrigues(rvec)
        in_camera = board.astype(np.float64) @ r.T + tvec.reshape(1, 3)
        theirs, _ = cv2.projectPoints(board.astype(np.float64), rvec, tvec, k, dist)
        np.testing.assert_allclose(camera.project(in_camera) - 0.5, theirs.reshape(-1, 2), rtol=0, atol=1e-9)
        criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 500, 1e-16)
        ref = cv2.undistortPointsIter(c.reshape(-1, 1, 2), k, dist, None, k, criteria).reshape(-1, 2)
        ours = camera.undistort_points(c + 0.5) - 0.5
        np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-6)
        worst_shift = max(worst_shift, float(np.abs(ours - c).max()))
    assert worst_shift > 5  # the lens matters: corners move by several pixels (up to ~24 px)


def fronto_parallel_edges(cv2, board, rvec, tvec):
    """Board columns (5 squares tall) whose 3D direction is within 10 deg of the image plane."""
    r, _ = cv2.Rodrigues(rvec)
    cam = board.astype(np.float64) @ r.T + tvec.reshape(1, 3)
    for col in range(9):
        top, bottom = col, col + 9 * 5
        direction = cam[bottom] - cam[top]
        if abs(direction[2]) / np.linalg.norm(direction) < math.sin(math.radians(10)):
            yield top, bottom, (cam[top, 2] + cam[bottom, 2]) / 2, direction / np.linalg.norm(direction)


def test_triangle_similarity_on_the_chessboards_through_rangefuse_undistortion():
    """Z = f L / l on near-fronto-parallel board edges: within 2 % of solvePnP's depth only once undistorted."""
    cv2, board, corners, k, dist, _, _, size = chessboard_calibration()
    camera = rf.PinholeCamera.from_opencv(k, *size, dist=dist)
    raw_errors, ideal_errors = [], []
    for c in corners:
        _, rvec, tvec = cv2.solvePnP(board, c, k, dist)
        ideal = camera.undistort_points(c + 0.5) - 0.5
        for top, bottom, depth, d in fronto_parallel_edges(cv2, board, rvec, tvec):
            focal = math.hypot(k[0, 0] * d[0], k[1, 1] * d[1])
            for pixels, errors in ((c, raw_errors), (ideal, ideal_errors)):
                length = np.linalg.norm(pixels[bottom] - pixels[top])
                errors.append(abs(rf.distance_from_size(focal, 5.0, length) / depth - 1))
    assert len(ideal_errors) >= 10
    assert np.mean(ideal_errors) < 0.02, np.mean(ideal_errors)
    assert np.mean(raw_errors) > np.mean(ideal_errors)


# ROS image_geometry's own unit tests (vision_opencv image_geometry/test/utest.cpp, utest_equi.cpp) -----

PINHOLE_INFO = {
    "D": [-0.363528858080088, 0.16117037733986861, -8.1109585007538829e-05, -0.00044776712298447841, 0.0],
    "K": [430.15433020105519, 0.0, 311.71339830549732, 0.0, 430.60920415473657, 221.06824942698509, 0.0, 0.0, 1.0],
    "R": [0.99806560714807102, 0.0068562422224214027, 0.061790256276695904, -0.0067522959054715113,
          0.99997541519165112, -0.0018909025066874664, -0.061801701660692349, 0.0014700186639396652,
          0.99808736527268516],
    "P": [295.53402059708782, 0.0, 285.55760765075684, 0.0, 0.0, 295.53402059708782, 223.29617881774902, 0.0,
          0.0, 0.0, 1.0, 0.0],
    "width": 640, "height": 480, "distortion_model": "plumb_bob",
}  # fmt: skip
EQUI_INFO = {
    "d": [-0.08857683871674071, 0.0708113094372378, -0.09127623055964429, 0.04006922269778478],
    "k": [403.603063319358, 0.0, 306.15842863283063, 0.0, 403.7028851121003, 261.09715697592696, 0.0, 0.0, 1.0],
    "r": [0.999963944103842, -0.008484152966323483, 0.00036005656766869323, 0.008484153516269438,
          0.9999640089218772, 0.0, -0.0003600436088446379, 3.0547751946422504e-06, 0.999999935179632],
    "p": [347.2569964503485, 0.0, 350.5, 0.0, 0.0, 347.2569964503485, 256.0, 0.0, 0.0, 0.0, 1.0, 0.0],
    "width": 640, "height": 512, "distortion_model": "equidistant",
}  # fmt: skip
RAY_AT_100_100 = {"pinhole": (-0.62787224048135637, -0.41719792045817677), "equi": (-0.72136775518018115,
                  -0.449235009214005)}  # fmt: skip
RECTIFIED_100_100 = {"pinhole": (142.30311584472656, 132.061065673828), "equi": (135.45747375488281,
                     84.945091247558594)}  # fmt: skip


@pytest.mark.parametrize(("name", "info"), [("pinhole", PINHOLE_INFO), ("equi", EQUI_INFO)])
@pytest.mark.parametrize("as_object", [False, True])
def test_image_geometry_accessors_and_project_point(name, info, as_object):
    msg = SimpleNamespace(**info) if as_object else info
    p = info.get("P", info.get("p"))
    camera = rf.PinholeCamera.from_camera_info(msg, rectified=True)
    # accessorsCorrect: fx = P[0], fy = P[5], cx = P[2], cy = P[6] (+0.5 in rangefuse pixels).
    assert (camera.fx, camera.fy, camera.cx - 0.5, camera.cy - 0.5) == (p[0], p[5], p[2], p[6])
    assert not camera.has_distortion
    # projectPoint: the ray through ROS pixel (100, 100) with z = 1.
    ray = camera.ray(100.5, 100.5, normalize=False)
    np.testing.assert_allclose(ray[:2], RAY_AT_100_100[name], rtol=0, atol=1e-8)
    assert ray[2] == 1.0
    np.testing.assert_array_equal(camera.ray(camera.cx, camera.cy, normalize=False), [0.0, 0.0, 1.0])
    # ... and back over the entire image (image_geometry measures 1.14e-13).
    rows, cols = np.meshgrid(np.arange(0, info["height"] + 1, 10.0), np.arange(0, info["width"] + 1, 10.0))
    uv = np.column_stack([rows.ravel(), cols.ravel()]) + 0.5
    back = camera.project(camera.ray(uv[:, 0], uv[:, 1], normalize=False))
    np.testing.assert_allclose(back, uv, rtol=0, atol=1.14e-13)


@pytest.mark.parametrize(("name", "info"), [("pinhole", PINHOLE_INFO), ("equi", EQUI_INFO)])
def test_image_geometry_rectify_point_and_raw_round_trip(name, info):
    """rectifyPoint(100, 100): undistort with K and D, rotate by R, project with P.

    image_geometry runs cv2.undistortPoints in float32 with OpenCV's 5 default
    iterations; rangefuse iterates to convergence, so the two agree to 0.05 px here.
    """
    raw = rf.PinholeCamera.from_camera_info(info)
    n = (raw.undistort_points([[100.5, 100.5]])[0] - [raw.cx, raw.cy]) / [raw.fx, raw.fy]
    r = np.asarray(info.get("R", info.get("r"))).reshape(3, 3)
    p = np.asarray(info.get("P", info.get("p"))).reshape(3, 4)
    ray = r @ [n[0], n[1], 1.0]
    rect = p[:2, :3] @ ray / ray[2]
    np.testing.assert_allclose(rect, RECTIFIED_100_100[name], rtol=0, atol=0.05)
    # The raw model's own round trip: pixel -> ray -> pixel through the lens.
    uv = np.column_stack([RNG.uniform(0, info["width"], 300), RNG.uniform(0, info["height"], 300)])
    rays = raw.ray(uv[:, 0], uv[:, 1], normalize=False)
    ok = np.isfinite(rays).all(axis=1)
    assert ok.mean() > 0.95
    np.testing.assert_allclose(raw.project(rays[ok]), uv[ok], rtol=0, atol=1e-9)


def test_camera_info_binning_roi_and_bad_messages():
    """Binning and ROI as image_geometry's fromCameraInfo: K(0,2) -= x_offset, then fx, cx /= binning_x."""
    info = dict(PINHOLE_INFO, binning_x=2, binning_y=2,
                roi={"x_offset": 40, "y_offset": 20, "width": 320, "height": 240})  # fmt: skip
    camera = rf.PinholeCamera.from_camera_info(info)
    k = np.asarray(info["K"]).reshape(3, 3)
    assert camera.fx == pytest.approx(k[0, 0] / 2)
    assert camera.cx - 0.5 == pytest.approx((k[0, 2] - 40) / 2)
    assert camera.cy - 0.5 == pytest.approx((k[1, 2] - 20) / 2)
    assert (camera.width, camera.height) == (160, 120)
    rectified = rf.PinholeCamera.from_camera_info(SimpleNamespace(**info), rectified=True)
    assert rectified.cx - 0.5 == pytest.approx((info["P"][2] - 40) / 2)
    with pytest.raises(ValueError, match="K is all zero"):
        rf.PinholeCamera.from_camera_info(dict(PINHOLE_INFO, K=[0.0] * 9))
    with pytest.raises(ValueError, match="Tx, Ty"):
        rf.PinholeCamera.from_camera_info(dict(PINHOLE_INFO, P=[300.0, 0, 320, -30.0, 0, 300, 240, 0, 0, 0, 1, 0]),
                                          rectified=True)  # fmt: skip
    with pytest.raises(ValueError, match="distortion_model"):
        rf.PinholeCamera.from_camera_info(dict(PINHOLE_INFO, distortion_model="unknown"))


# Mounts ----------------------------------------------------------------------------------


@pytest.mark.parametrize("axis", ["roll", "pitch", "yaw"])
def test_mount_rotation_is_ros_fixed_axis_rpy(axis):
    """R = Rz(yaw) Ry(pitch) Rx(roll): scipy's extrinsic 'xyz' Euler angles."""
    angles = {"roll": 0.0, "pitch": 0.0, "yaw": 0.0}
    angles[axis] = 0.3
    mount = rf.Mount(x=1.0, y=-2.0, z=0.5, **angles)
    expected = Rotation.from_euler("xyz", [angles["roll"], angles["pitch"], angles["yaw"]]).as_matrix()
    np.testing.assert_allclose(mount.rotation, expected, rtol=0, atol=1e-15)
    p = RNG.normal(size=(5, 3))
    np.testing.assert_allclose(mount.to_base(p), p @ expected.T + [1.0, -2.0, 0.5], atol=1e-15)
    np.testing.assert_allclose(mount.from_base(mount.to_base(p)), p, atol=1e-14)
    full = rf.Mount(roll=0.1, pitch=-0.2, yaw=2.5)
    np.testing.assert_allclose(full.rotation, Rotation.from_euler("xyz", [0.1, -0.2, 2.5]).as_matrix(), atol=1e-15)


def test_mount_sign_conventions_on_a_camera():
    """Pitch > 0 looks down, yaw > 0 looks left, roll > 0 turns the image clockwise as the camera sees it."""
    base = rf.PinholeCamera.from_fov(640, 480, 60)
    axis = {name: base.with_mount(rf.Mount(**{name: 0.2})).to_base(320.0, 240.0, 1.0) for name in ("pitch", "yaw")}
    np.testing.assert_allclose(axis["pitch"], [math.cos(0.2), 0, -math.sin(0.2)], atol=1e-15)  # down
    np.testing.assert_allclose(axis["yaw"], [math.cos(0.2), math.sin(0.2), 0], atol=1e-15)  # left
    rolled = base.with_mount(rf.Mount(roll=0.2))
    right_of_centre = rolled.to_base(420.0, 240.0, 1.0) - rolled.to_base(320.0, 240.0, 1.0)
    assert right_of_centre[2] < 0  # the image's right side dips: clockwise
    np.testing.assert_allclose(base.to_base(320.0, 240.0, 2.0), [2.0, 0.0, 0.0])  # no mount: the camera's own frame


def test_the_documented_worked_example():
    """A camera 1.2 m up looking 10 deg down sees its principal point on the ground 1.2 / tan(10 deg) m ahead."""
    camera = rf.PinholeCamera.from_fov(1280, 720, 70, mount=rf.Mount(z=1.2, pitch=math.radians(10)))
    point = camera.ground_points(camera.cx, camera.cy)
    np.testing.assert_allclose(point, [1.2 / math.tan(math.radians(10)), 0.0, 0.0], rtol=1e-12, atol=1e-12)
    assert np.isnan(camera.ground_points(camera.cx, 0.0)).all()  # above the horizon: no ground point


# GroundPlane, fit_mount and the FPV-to-BEV K1-K3 on a rendered pitched, distorted camera ----------


def rendered_scene(n=40, seed=7, height=1.7):
    mount = rf.Mount(x=0.3, y=0.1, z=1.4, roll=0.01, pitch=math.radians(8), yaw=0.03)
    camera = rf.PinholeCamera.from_opencv(K, 1280, 720, dist=[-0.28, 0.09, 4e-4, -3e-4, -0.01], mount=mount)
    rng = np.random.default_rng(seed)
    ground = np.column_stack([rng.uniform(5, 25, n), rng.uniform(-5, 5, n)])
    feet = np.column_stack([ground, np.zeros(n)])
    heads = feet + [0, 0, height]

    def pixels(points):
        body = mount.from_base(points)
        return camera.project(np.column_stack([-body[:, 1], -body[:, 2], body[:, 0]]))

    foot, head = pixels(feet), pixels(heads)
    width = 0.4 * (foot[:, 1] - head[:, 1])
    boxes = np.column_stack([foot[:, 0] - width / 2, head[:, 1], foot[:, 0] + width / 2, foot[:, 1]])
    return camera, boxes, ground


def test_ground_plane_is_exact_on_a_pitched_distorted_render():
    camera, boxes, ground = rendered_scene()
    obs = rf.Pipeline(camera, rf.GroundPlane()).process(detections=boxes)
    assert obs.valid.all()
    np.testing.assert_allclose(obs.xy, ground, rtol=1e-6)
    # The same with the mount given to the ranger instead of the camera.
    bare = camera.with_mount(rf.Mount())
    again = rf.GroundPlane(camera.mount).measure(bare, rf.Detections(boxes))
    np.testing.assert_allclose(again.ground, ground, rtol=1e-6)
    with pytest.raises(ValueError, match="height"):
        rf.GroundPlane().measure(bare, rf.Detections(boxes))


def test_ground_plane_beside_the_fitted_k1_k3():
    """K1-K3 fitted to the same scene approximate what GroundPlane computes from the mount."""
    camera, boxes, ground = rendered_scene(n=60)
    origin = np.array([camera.mount.x, camera.mount.y])
    rel = ground - origin
    diagonal, lateral = np.hypot(rel[:, 0], rel[:, 1]), -rel[:, 1]  # K1-K3's lateral is positive right
    ipp = rf.InversePixelProjection.fit(boxes, diagonal, lateral)
    forward, right = ipp.locate(boxes)
    ipp_error = np.median(np.hypot(forward - rel[:, 0], -right - rel[:, 1]) / diagonal)
    plane = rf.GroundPlane().measure(camera, rf.Detections(boxes))
    plane_error = np.median(np.hypot(*(plane.ground - ground).T) / diagonal)
    assert plane_error < 1e-6 < ipp_error
    assert ipp_error < 0.1  # the fitted approximation is still a usable one


def test_fit_mount_recovers_height_and_pitch_and_degrades_gracefully():
    camera, boxes, ground = rendered_scene(n=30)
    truth = camera.mount
    start = rf.Mount(x=truth.x, y=truth.y)
    fit = rf.fit_mount(boxes, ground, camera.with_mount(rf.Mount()), start=start)
    assert fit.count == 30 and fit.rms < 1e-6
    assert fit.mount.z == pytest.approx(truth.z, rel=1e-6)
    assert fit.mount.pitch == pytest.approx(truth.pitch, abs=1e-6)
    assert fit.mount.roll == pytest.approx(truth.roll, abs=1e-6)
    assert fit.mount.yaw == pytest.approx(truth.yaw, abs=1e-6)
    # 1 px of foot-pixel noise: the height stays within 3 %, the pitch within 0.3 deg.
    noisy = boxes + np.random.default_rng(3).normal(0, 1.0, boxes.shape) * [0, 0, 0, 1]
    rough = rf.fit_mount(noisy, ground, camera, start=start)
    assert 0.3 < rough.rms < 3
    assert rough.mount.z == pytest.approx(truth.z, rel=0.03)
    assert abs(rough.mount.pitch - truth.pitch) < math.radians(0.3)
    with pytest.raises(ValueError, match="at least 3"):
        rf.fit_mount(boxes[:2], ground[:2], camera)
    line = np.column_stack([np.linspace(5, 20, 10), np.zeros(10)])
    with pytest.raises(ValueError, match="one line"):
        rf.fit_mount(boxes[:10], line, camera)


# Every ranger reports in the base frame through the camera's mount ------------------------


# fit_camera: a fixed camera from survey points, against a render and OpenCV's calibrateCamera / solvePnP -------

BODY_TO_OPTICAL = np.array([[0, -1, 0], [0, 0, -1], [1, 0, 0]], float)


def plaza_scene(n=40, seed=1, dist=(-0.2, 0.05, 0.0, 0.0, 0.0)):
    """A camera 6 m up a pole looking 20 deg down over a plaza; n survey points inside its image."""
    mount = rf.Mount(x=3.0, y=-2.0, z=6.0, roll=0.01, pitch=math.radians(20), yaw=0.6)
    camera = rf.PinholeCamera(1100.0, 1100.0, 640.0, 360.0, 1280, 720, dist=list(dist), mount=mount)
    rng = np.random.default_rng(seed)
    ground, foot = [], []
    while len(ground) < n:
        g = rng.uniform([-10, -10], [40, 40])
        body = mount.from_base(np.array([[g[0], g[1], 0.0]]))
        uv = camera.project(body @ BODY_TO_OPTICAL.T)[0]
        if np.isfinite(uv).all() and 0 < uv[0] < 1280 and 0 < uv[1] < 720:
            ground.append(g), foot.append(uv)
    foot = np.array(foot)
    boxes = np.column_stack([foot[:, 0] - 10, foot[:, 1] - 80, foot[:, 0] + 10, foot[:, 1]])
    return camera, boxes, np.array(ground)


def mount_values(mount):
    return np.array([mount.x, mount.y, mount.z, mount.roll, mount.pitch, mount.yaw])


def test_fit_camera_recovers_a_rendered_camera_exactly_and_places_people_in_the_survey_frame():
    truth, boxes, ground = plaza_scene()
    dist = truth.dist.tolist()
    for focal in (None, 1100.0):
        fit = rf.fit_camera(boxes, ground, 1280, 720, focal=focal, dist=dist)
        assert fit.count == 40 and fit.rms < 1e-9
        assert fit.camera.fx == pytest.approx(1100.0, rel=1e-12) and fit.camera.cx == 640.0
        np.testing.assert_allclose(mount_values(fit.camera.mount), mount_values(truth.mount), atol=1e-9)
        assert (fit.cov[0] == 0).all() if focal else fit.cov[0, 0] >= 0
        obs = rf.Pipeline(fit.camera, rf.GroundPlane()).process(detections=boxes)
        np.testing.assert_allclose(obs.xy, ground, atol=1e-6)  # GroundPlane answers in survey coordinates


def test_fit_camera_is_robust_to_a_wrong_survey_point_and_its_covariance_covers_the_error():
    """1 px foot noise, 20 seeds: mean z^2 1.10 of the 7 parameters; one point 40 px off: median focal error 1.2 px
    with Huber, 3.5 px without."""
    truth, boxes, ground = plaza_scene()
    z_scores, plain_focal_errors, robust_focal_errors = [], [], []
    for seed in range(20):
        rng = np.random.default_rng(seed)
        noisy = boxes.copy()
        noisy[:, [0, 2]] += rng.normal(0, 1, (len(boxes), 1))  # the foot pixel's column
        noisy[:, 3] += rng.normal(0, 1, len(boxes))  # and its row
        clean = rf.fit_camera(noisy, ground, 1280, 720, dist=truth.dist.tolist())
        params = np.array([clean.camera.fx, *mount_values(clean.camera.mount)])
        z_scores.append((params - [1100.0, *mount_values(truth.mount)]) / np.sqrt(np.diag(clean.cov)))
        noisy[3, [1, 3]] += 40  # one survey point paired with the wrong box
        plain = rf.fit_camera(noisy, ground, 1280, 720, dist=truth.dist.tolist(), robust=False)
        robust = rf.fit_camera(noisy, ground, 1280, 720, dist=truth.dist.tolist())
        plain_focal_errors.append(abs(plain.camera.fx - 1100))
        robust_focal_errors.append(abs(robust.camera.fx - 1100))
    z = np.array(z_scores)
    assert np.mean(z**2) < 2.0 and np.abs(z).max() < 4.5, np.mean(z**2, axis=0)
    assert np.median(robust_focal_errors) < 0.5 * np.median(plain_focal_errors), (
        np.median(robust_focal_errors), np.median(plain_focal_errors))  # fmt: skip


def test_fit_camera_refuses_inverted_boxes_and_flags_boxes_not_of_the_survey():
    """Before: inverted boxes were fitted (z 4.66 m instead of 6) and random boxes too (fx 0.023 px, rms 148 px),
    both without a word. The rendered plaza is the reference: its exact fit is trusted, rms 1e-9 px."""
    truth, boxes, ground = plaza_scene()
    exact = rf.fit_camera(boxes, ground, 1280, 720, dist=truth.dist.tolist())
    assert exact.trusted and exact.condition < exact.limits["condition"]
    inverted = boxes[:, [0, 3, 2, 1]]  # y1 and y2 swapped: the foot row becomes the head's
    with pytest.raises(ValueError, match=r"boxes\[0\] is inverted"):
        rf.fit_camera(inverted, ground, 1280, 720)
    flagged = refused = 0
    for seed in range(6):  # random boxes, and the right boxes paired with the wrong points: refused or flagged
        rng = np.random.default_rng(seed)
        corner = rng.uniform([0, 0], [1260, 640], (len(boxes), 2))
        random_boxes = np.column_stack([corner, corner + rng.uniform([5, 20], [20, 80], (len(boxes), 2))])
        for wrong in (random_boxes, boxes[rng.permutation(len(boxes))]):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                try:
                    fit = rf.fit_camera(wrong, ground, 1280, 720)
                except ValueError as error:
                    assert re.search("one line|does not pin the camera down", str(error)), error
                    refused += 1
                    continue
            assert not fit.trusted and fit.rms > 100
            assert any("not to be trusted" in str(w.message) for w in caught)
            flagged += 1
    assert flagged >= 2 and flagged + refused == 12, (flagged, refused)


def opencv_pixels(corners):
    """Chessboard corners (OpenCV pixels) as the foot pixels of boxes (rangefuse pixels, +0.5)."""
    u, v = corners[:, 0] + 0.5, corners[:, 1] + 0.5
    return np.column_stack([u - 2, v - 10, u + 2, v])


def test_fit_camera_matches_opencv_calibrate_camera_on_real_chessboards():
    """Each real view alone: focal, pose and rms equal OpenCV's one-view calibrateCamera under the same model.

    The same model: square pixels, principal point at the image centre, the
    lens of the 13-view calibration held fixed. Measured: focal within 5e-9
    relative, camera centre within 5e-8 squares, rms equal to 1e-12 px.
    """
    cv2, board, corners, _, dist, _, _, size = chessboard_calibration()
    width, height = size
    flags = (cv2.CALIB_USE_INTRINSIC_GUESS | cv2.CALIB_FIX_PRINCIPAL_POINT | cv2.CALIB_FIX_ASPECT_RATIO
             | cv2.CALIB_FIX_K1 | cv2.CALIB_FIX_K2 | cv2.CALIB_FIX_K3 | cv2.CALIB_FIX_TANGENT_DIST)  # fmt: skip
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 1000, 1e-16)
    for c in corners:
        ours = rf.fit_camera(opencv_pixels(c), board[:, :2], width, height, dist=dist, robust=False)
        start = ours.camera.fx * 1.05
        k0 = np.array([[start, 0, width / 2 - 0.5], [0, start, height / 2 - 0.5], [0, 0, 1]])
        rms, k, _, rvecs, tvecs = cv2.calibrateCamera([board], [c.astype(np.float32)], size, k0, dist.copy(),
                                                      flags=flags, criteria=criteria)  # fmt: skip
        rotation, _ = cv2.Rodrigues(rvecs[0])
        centre = -rotation.T @ tvecs[0].ravel()
        mount = ours.camera.mount
        assert ours.camera.fx == pytest.approx(k[0, 0], rel=2e-8)
        np.testing.assert_allclose([mount.x, mount.y, mount.z], centre, atol=2e-7)
        np.testing.assert_allclose(BODY_TO_OPTICAL @ mount.rotation.T, rotation, atol=1e-8)
        assert ours.rms == pytest.approx(rms / math.sqrt(2), rel=1e-9)  # OpenCV's rms is per point


def test_fit_camera_with_a_known_focal_matches_opencv_solve_pnp_on_real_chessboards():
    cv2, board, corners, k, dist, _, _, size = chessboard_calibration()
    width, height = size
    focal = float(k[0, 0])
    k_centred = np.array([[focal, 0, width / 2 - 0.5], [0, focal, height / 2 - 0.5], [0, 0, 1]])
    for c in corners:
        ours = rf.fit_camera(opencv_pixels(c), board[:, :2], width, height, focal=focal, dist=dist, robust=False)
        _, rvec, tvec = cv2.solvePnP(board.astype(np.float64), c, k_centred, dist)
        criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 1000, 1e-16)
        rvec, tvec = cv2.solvePnPRefineLM(board.astype(np.float64), c, k_centred, dist, rvec, tvec, criteria)
        rotation, _ = cv2.Rodrigues(rvec)
        mount = ours.camera.mount
        np.testing.assert_allclose([mount.x, mount.y, mount.z], -rotation.T @ tvec.ravel(), atol=2e-7)
        np.testing.assert_allclose(BODY_TO_OPTICAL @ mount.rotation.T, rotation, atol=1e-8)
        assert ours.camera.fx == focal and (ours.cov[0] == 0).all()


def test_fit_camera_refuses_too_few_collinear_or_malformed_points():
    _, boxes, ground = plaza_scene()
    with pytest.raises(ValueError, match="at least 6"):
        rf.fit_camera(boxes[:5], ground[:5], 1280, 720)
    line = np.column_stack([np.linspace(0, 20, 10), np.full(10, 3.0)])
    with pytest.raises(ValueError, match="one line"):
        rf.fit_camera(boxes[:10], line, 1280, 720)
    with pytest.raises(ValueError, match="one row each"):
        rf.fit_camera(boxes, ground[:-1], 1280, 720)
    with pytest.raises(ValueError, match="width and height"):
        rf.fit_camera(boxes, ground, 0, 720)
    with pytest.raises(ValueError, match="focal"):
        rf.fit_camera(boxes, ground, 1280, 720, focal=-5.0)
    with pytest.raises(TypeError, match="focal"):
        rf.fit_camera(boxes, ground, 1280, 720, focal="wide")
    with_nan = ground.copy()
    with_nan[:36] = np.nan  # NaN survey points are left out, and counted
    with pytest.raises(ValueError, match="at least 6"):
        rf.fit_camera(boxes, with_nan, 1280, 720)


def test_every_ranger_reports_in_the_base_frame():
    """A yawed, offset, level camera: SizePrior, DepthMap, LaserSector and GroundPlane all land on the truth."""
    mount = rf.Mount(x=1.0, y=0.5, z=1.0, yaw=0.4)
    camera = rf.PinholeCamera.from_fov(1280, 720, 80, mount=mount)
    truth = np.array([[8.0, 3.0], [12.0, 6.0], [6.0, 4.0]])
    body = mount.from_base(np.column_stack([truth, np.zeros(3)]))
    z = body[:, 0]
    u = camera.cx - camera.fx * body[:, 1] / z
    v_foot = camera.cy - camera.fy * body[:, 2] / z  # optical y = -body z (image rows grow downwards)
    h = camera.fy * 1.7 / z
    boxes = np.column_stack([u - h / 5, v_foot - h, u + h / 5, v_foot])
    depth = np.full((720, 1280), 100.0, np.float32)
    for (x1, y1, x2, y2), zi in zip(boxes.round().astype(int), z):
        depth[y1:y2, x1:x2] = zi
    in_scanner = rf.Mount(x=0.2, yaw=0.3)  # the LIDAR elsewhere on the vehicle
    angles = np.radians(np.arange(-180, 180, 0.25))
    points = in_scanner.from_base(np.column_stack([truth, np.zeros(3)]))
    ranges = np.full(angles.size, np.inf)
    for p in points:
        ranges[np.argmin(np.abs(np.angle(np.exp(1j * (angles - math.atan2(p[1], p[0]))))))] = math.hypot(p[0], p[1])
    scan = rf.LaserScan(ranges, angles[0], angles[1] - angles[0])
    for ranger, atol in ((rf.SizePrior(1.7), 0.02), (rf.DepthMap("median"), 0.05), (rf.LaserSector(in_scanner), 0.05),
                         (rf.GroundPlane(), 1e-9)):  # fmt: skip
        obs = rf.Pipeline(camera, ranger).process(detections=boxes, depth=depth, scan=scan)
        np.testing.assert_allclose(obs.xy, truth, rtol=0, atol=atol * truth.max(), err_msg=repr(ranger))


def test_laser_sector_aliases_equal_the_scanner_mount():
    camera = rf.PinholeCamera.from_fov(640, 480, 60)
    boxes = rf.Detections([[200, 100, 260, 300], [400, 120, 440, 260]])
    ranges = np.linspace(3.0, 9.0, 1081)
    scan = rf.LaserScan(ranges, -math.pi * 0.75, math.radians(0.25))
    old = rf.LaserSector(mount_yaw=0.3, lateral_offset=0.4).measure(camera, boxes, scan=scan)
    c, s = math.cos(0.3), math.sin(0.3)
    new = rf.LaserSector(rf.Mount(x=-0.4 * s, y=-0.4 * c, yaw=-0.3)).measure(camera, boxes, scan=scan)
    np.testing.assert_allclose(old.depth, new.depth, rtol=1e-12)
    with pytest.raises(ValueError, match="not both"):
        rf.LaserSector(rf.Mount(), mount_yaw=0.1)


def test_rangers_follow_the_protocol():
    for ranger in (rf.SizePrior(), rf.DepthMap(), rf.LaserSector(), rf.GroundPlane(), rf.InversePixelProjection()):
        assert isinstance(ranger, rf.Ranger), ranger
    ipp = rf.InversePixelProjection()
    m = ipp.measure(None, rf.Detections([[600, 100, 700, 400]]))
    assert m.depth[0] == pytest.approx(ipp.forward([600, 100, 700, 400]))


def test_inverse_pixel_projection_reports_through_the_mount():
    """Without a mount its ground position is (forward, -lateral); with one, that point moved into the base frame."""
    ipp = rf.InversePixelProjection()
    boxes = np.array([[1100.0, 300.0, 1300.0, 982.0], [500.0, 200.0, 600.0, 500.0]])
    forward, lateral = ipp.locate(boxes)
    level = rf.Pipeline(rf.PinholeCamera.from_fov(1600, 1200, 70), ipp).process(detections=boxes)
    np.testing.assert_allclose(level.xy, np.column_stack([forward, -lateral]), rtol=1e-12)
    mount = rf.Mount(x=2.0, y=-1.0, z=1.5, yaw=0.5)
    moved = rf.Pipeline(rf.PinholeCamera.from_fov(1600, 1200, 70, mount=mount), ipp).process(detections=boxes)
    c, s = math.cos(0.5), math.sin(0.5)
    expected = np.column_stack([2.0 + c * forward + s * lateral, -1.0 + s * forward - c * lateral])
    np.testing.assert_allclose(moved.xy, expected, rtol=1e-12)
