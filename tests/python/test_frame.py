"""The one-call frame path: Pipeline(camera, ranger, tracker=Tracker()) with built-in parts.

A frame of SizePrior, DepthMap, LaserSector or a Fusion of them, and the
tracker update, runs in one compiled call. These tests check it against the
Python path (the same rangers behind a plug-in wrapper, Python Observations and
Tracker.update), and its noise model and fusion against numpy and scipy
references written here from the documented formulas.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import require_module

import rangefuse as rf

WIDTH, HEIGHT = 640, 480
MOUNT = rf.Mount(x=0.3, y=-0.1, z=1.2, pitch=math.radians(4), yaw=math.radians(3))
PLAIN = rf.PinholeCamera.from_fov(WIDTH, HEIGHT, 70)
MOUNTED = PLAIN.with_mount(MOUNT)
DISTORTED = rf.PinholeCamera(520.0, 520.0, 322.0, 238.0, width=WIDTH, height=HEIGHT,
                             dist=[-0.25, 0.08, 0.001, -0.0005], model="plumb_bob").with_mount(MOUNT)  # fmt: skip
FOV = rf.FovCamera(WIDTH, HEIGHT, 70)


class Plugin:
    """A built-in ranger seen as a plug-in: the Pipeline takes its Python path."""

    def __init__(self, ranger):
        self.ranger, self.needs = ranger, ranger.needs
        self.range_from_box_height = getattr(ranger, "range_from_box_height", False)

    def measure(self, camera, detections, depth=None, scan=None):
        return self.ranger.measure(camera, detections, depth=depth, scan=scan)


def frame(rng, n=12):
    """Boxes of people 3-15 m away (some off the map, one inverted, one NaN), a noisy depth map and a scan."""
    z = rng.uniform(3, 15, n)
    u = rng.uniform(20, WIDTH - 20, n)
    h = PLAIN.fy * 1.7 / z
    boxes = np.column_stack([u - 0.2 * h, 240 - 0.6 * h, u + 0.2 * h, 240 + 0.4 * h]) + rng.normal(0, 1, (n, 4))
    boxes[0] = [700, 10, 760, 90]  # off the map
    boxes[1] = [300, 100, 280, 200]  # inverted
    boxes[2] = [np.nan, 0, 10, 10]
    depth = (rng.uniform(20, 40) * (1 + 0.05 * rng.standard_normal((HEIGHT, WIDTH)))).astype(np.float32)
    for k in np.argsort(-z[3:]) + 3:
        x1, y1, x2, y2 = np.clip(np.round(boxes[k]), 0, [WIDTH, HEIGHT, WIDTH, HEIGHT]).astype(int)
        if x2 > x1 and y2 > y1:
            depth[y1:y2, x1:x2] = z[k] * (1 + 0.02 * rng.standard_normal((y2 - y1, x2 - x1)))
    depth[rng.random(depth.shape) < 0.05] = 0
    angles = np.linspace(-math.pi, math.pi, 1440, endpoint=False)
    ranges = np.full(1440, 28.0)
    for zi, ui in zip(z, u):
        bearing = math.atan((ui - PLAIN.cx) / PLAIN.fx)
        beam = int(np.argmin(np.abs(angles + bearing)))
        ranges[beam - 1 : beam + 2] = zi / math.cos(bearing) + rng.normal(0, 0.03)
    scan = rf.LaserScan(ranges, -math.pi, 2 * math.pi / 1440, 0.1, 30.0)
    return boxes, depth, scan


def rangers_under_test():
    size = rf.SizePrior(1.7, height_sigma=0.06, pixel_sigma=1.5)
    stereo = rf.DepthMap("median", sensor=rf.uncertainty.stereo(500.0, 0.12, 0.3), threads=2)
    laser = rf.LaserSector(rf.Mount(x=0.1, y=0.05, yaw=math.radians(-2)), range_sigma=0.04)
    return {
        "size": (size, lambda p: p),
        "depth": (stereo, lambda p: p),
        "laser": (laser, lambda p: p),
        "fusion": (rf.Fusion([size, stereo, laser]), lambda f: rf.Fusion([Plugin(r) for r in f.rangers])),
    }


COLUMNS = ("depth", "bearing", "range", "x", "y", "valid", "cov", "depth_sigma", "bearing_sigma", "sources", "height",
           "height_sigma")  # fmt: skip


@pytest.mark.parametrize("camera", [PLAIN, MOUNTED, DISTORTED, FOV], ids=["plain", "mounted", "distorted", "fov"])
@pytest.mark.parametrize("name", ["size", "depth", "laser", "fusion"])
def test_one_call_equals_the_python_path(camera, name):
    if name == "laser" and camera is FOV:
        camera = FOV.with_mount(MOUNT)
    ranger, as_plugin = rangers_under_test()[name]
    python_ranger = as_plugin(ranger) if name == "fusion" else Plugin(ranger)
    compiled = rf.Pipeline(camera, ranger, tracker=rf.Tracker(n_init=2))
    python = rf.Pipeline(camera, python_ranger)
    python_tracker = rf.Tracker(n_init=2)
    rng = np.random.default_rng(5)
    for f in range(8):
        boxes, depth, scan = frame(rng)
        ours = compiled.process(detections=boxes, depth=depth, scan=scan, t=0.1 * f)
        theirs = python.process(detections=boxes, depth=depth, scan=scan, t=0.1 * f)
        python_tracker.update(theirs, 0.1 * f)
        for column in COLUMNS:
            a, b = getattr(ours, column), getattr(theirs, column)
            assert (a is None) == (b is None), column
            if a is not None:
                np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12, err_msg=column)
        np.testing.assert_array_equal(ours.track_id, theirs.track_id)
        assert ours.valid.sum() >= 6
    assert [t.id for t in compiled.tracker.active()] == [t.id for t in python_tracker.active()]
    assert compiled.tracker.trajectories().keys() == python_tracker.trajectories().keys()


def test_depth_map_noise_model_matches_numpy_and_scipy():
    """sigma_Z = sqrt(pi / 2) 1.4826 MAD / sqrt(n), MAD of the box's roi on the map read every s-th pixel, with
    the stereo c Z^2."""
    stats = require_module("scipy.stats")
    rng = np.random.default_rng(6)
    depth = (8 * (1 + 0.05 * rng.standard_normal((HEIGHT, WIDTH)))).astype(np.float32)
    depth[rng.random(depth.shape) < 0.1] = 0
    corners = rng.integers(0, 40, (30, 2)) * 8
    sizes = rng.integers(1, 40, (30, 2)) * 8
    boxes = np.column_stack([corners, np.minimum(corners + sizes, [WIDTH, HEIGHT])]).astype(float)
    boxes = boxes[(boxes[:, 2] > boxes[:, 0]) & (boxes[:, 3] > boxes[:, 1])]
    f, b, sd = 500.0, 0.12, 0.3
    pipeline = rf.Pipeline(PLAIN, rf.DepthMap("median", sensor=rf.uncertainty.stereo(f, b, sd)))
    obs = pipeline.process(detections=boxes, depth=depth)
    # DepthMap reads each box's centred roi; these boxes' sides are multiples of 8, so its edges are whole pixels.
    roi = rf.DepthMap().roi
    centre, half = (boxes[:, :2] + boxes[:, 2:]) / 2, (boxes[:, 2:] - boxes[:, :2]) * roi / 2
    read = np.hstack([centre - half, centre + half])
    assert roi == 0.5 and np.array_equal(read, np.round(read))
    for i, (x1, y1, x2, y2) in enumerate(read.astype(int)):
        region = depth[y1:y2, x1:x2]
        valid = region[region > 0]
        z = float(np.median(valid))
        step = max(1, 2 ** math.floor(math.log2(math.sqrt(max(region.size, 1) / 512))))
        # The map read every step-th row and column (depth[::step, ::step]), and the pixels of that grid
        # whose centres, (j + 0.5) * step in the map's pixels, lie in the roi.
        rows, cols = (np.arange(0, n, step) for n in (HEIGHT, WIDTH))
        inside_rows = rows[(rows + step / 2 >= y1) & (rows + step / 2 < y2)]
        inside_cols = cols[(cols + step / 2 >= x1) & (cols + step / 2 < x2)]
        grid = depth[np.ix_(inside_rows, inside_cols)]
        mad = stats.median_abs_deviation(grid[grid > 0])
        sigma = math.hypot(math.sqrt(math.pi / 2) * 1.4826 * mad / math.sqrt(valid.size), z**2 * sd / (f * b))
        assert obs.depth[i] == pytest.approx(z, rel=1e-6)
        assert obs.depth_sigma[i] == pytest.approx(sigma, rel=1e-6), (i, step)


def test_ray_covariance_is_the_jacobian_of_the_ground_point():
    """cov = J diag(sigma_Z^2, sigma_b^2) J^T, J the numerical derivative of camera.box_to_base in (Z, bearing)."""
    rng = np.random.default_rng(7)
    boxes, _, _ = frame(rng)
    obs = rf.Pipeline(MOUNTED, rf.SizePrior(1.7)).process(detections=boxes)
    for i in np.flatnonzero(obs.valid):
        z, box = obs.depth[i], boxes[i]
        dz = MOUNTED.box_to_base(box[None], [z * 1.001])[0, :2] - MOUNTED.box_to_base(box[None], [z * 0.999])[0, :2]
        dz /= 0.002 * z
        # a bearing change of db moves the centre by du = db * fx / d(tan b)/du...: shift the box by one pixel
        shift = np.array([0.5, 0, 0.5, 0])
        b_plus, b_minus = MOUNTED.box_bearing(box + shift), MOUNTED.box_bearing(box - shift)
        p_plus = MOUNTED.box_to_base((box + shift)[None], [z])[0, :2]
        p_minus = MOUNTED.box_to_base((box - shift)[None], [z])[0, :2]
        db = (p_plus - p_minus) / (b_plus - b_minus)
        jac = np.column_stack([dz, db])
        ref = jac @ np.diag([obs.depth_sigma[i] ** 2, obs.bearing_sigma[i] ** 2]) @ jac.T
        np.testing.assert_allclose(obs.cov[i], ref, rtol=2e-3, atol=1e-9)


def reference_combine(estimates, members, ray):
    """(z, xy, cov, statistic, dof) of the members: ray estimates in z-depth first, then all in the plane."""
    on_ray = [estimates[k] for k in members if estimates[k][0]]
    plane = [estimates[k] for k in members if not estimates[k][0]]
    points, covs, statistic, dof, z = [e[4] for e in plane], [e[5] for e in plane], 0.0, 0, None
    if on_ray:
        w = np.array([1 / e[2] ** 2 for e in on_ray])
        zs = np.array([e[1] for e in on_ray])
        z = float(np.sum(w * zs) / np.sum(w))
        statistic, dof = float(np.sum(w * (zs - z) ** 2)), len(on_ray) - 1
        points.append(ray.point(z))
        covs.append(ray.cov(z, math.sqrt(1 / np.sum(w)), on_ray[0][3]))
    info = [np.linalg.inv(c) for c in covs]
    cov = np.linalg.inv(sum(info))
    xy = cov @ sum(i @ p for i, p in zip(info, points))
    statistic += sum(float((p - xy) @ i @ (p - xy)) for i, p in zip(info, points))
    dof += 2 * (len(points) - 1)
    return (ray.depth_of(xy, cov) if plane else z), xy, cov, statistic, dof


def wilson_hilferty(statistic, dof):
    return ((statistic / dof) ** (1 / 3) - (1 - 2 / (9 * dof))) / math.sqrt(2 / (9 * dof))


def reference_fusion(estimates, ray, gate):
    """The documented fusion of one detection: estimates are (on_ray, z, sz, sb, xy, cov), None when unusable."""
    stats = require_module("scipy.stats")
    members = [k for k, e in enumerate(estimates) if e is not None]
    while len(members) > 1:
        z, xy, cov, statistic, dof = reference_combine(estimates, members, ray)
        if statistic <= stats.chi2.ppf(gate, dof):
            return z, xy, cov, members
        if len(members) == 2:  # a failing pair keeps the wider claim (larger det), the first listed on a tie
            dets = [np.linalg.det(estimates[k][5]) for k in members]
            members = [members[1] if dets[1] > dets[0] else members[0]]
            break
        scores = [wilson_hilferty(*reference_combine(estimates, [k for k in members if k != drop], ray)[3:])
                  for drop in members]  # fmt: skip
        members.pop(int(np.argmin(scores)))
    e = estimates[members[0]]
    return e[1], e[4], e[5], members


class BoxRay:
    """A box's ray through camera.box_to_base: its point at z-depth z, the covariance of (z, bearing), depth_of."""

    def __init__(self, camera, box):
        self.camera, self.box = camera, box[None]
        self.origin = np.array([camera.mount.x, camera.mount.y])
        self.unit = camera.box_to_base(self.box, [1.0])[0, :2] - self.origin

    def point(self, z):
        return self.camera.box_to_base(self.box, [z])[0, :2]

    def cov(self, z, sz, sb):
        shift = np.array([0.5, 0, 0.5, 0])
        moved = self.camera.box_to_base(self.box + shift, [z]) - self.camera.box_to_base(self.box - shift, [z])
        turned = self.camera.box_bearing(self.box + shift)[0] - self.camera.box_bearing(self.box - shift)[0]
        jac = np.column_stack([self.unit, moved[0, :2] / turned])
        return jac @ np.diag([sz**2, sb**2]) @ jac.T

    def depth_of(self, xy, cov):
        w = np.linalg.inv(cov)
        return float(self.unit @ w @ (xy - self.origin) / (self.unit @ w @ self.unit))


def test_fusion_matches_a_numpy_reference_of_the_documented_rule():
    rng = np.random.default_rng(8)
    size, depth_map = rf.SizePrior(1.7), rf.DepthMap("median", sensor=rf.uncertainty.proportional(0.01))
    laser = rf.LaserSector(range_sigma=0.05)
    fusion = rf.Fusion([size, depth_map, laser])
    camera = MOUNTED
    for _ in range(4):
        boxes, depth, scan = frame(rng)
        fused = rf.Pipeline(camera, fusion).process(detections=boxes, depth=depth, scan=scan)
        single = [rf.Pipeline(camera, r).process(detections=boxes, depth=depth, scan=scan) for r in fusion.rangers]
        for i in range(len(boxes)):
            if not fused.valid[i]:
                continue
            estimates = []
            for k, obs in enumerate(single):
                if not obs.valid[i]:
                    estimates.append(None)
                    continue
                on_ray = k < 2
                sz = obs.depth_sigma[i] if on_ray else None
                sb = obs.bearing_sigma[i] if on_ray else None
                estimates.append((on_ray, obs.depth[i], sz, sb, obs.xy[i], obs.cov[i]))
            z, xy, cov, members = reference_fusion(estimates, BoxRay(camera, boxes[i]), fusion.gate)
            assert fused.sources[i] == sum(1 << k for k in members), i
            np.testing.assert_allclose(fused.xy[i], xy, rtol=1e-4, atol=1e-5)
            np.testing.assert_allclose(fused.cov[i], cov, rtol=5e-3, atol=1e-7)
            assert fused.depth[i] == pytest.approx(z, rel=1e-4)


def test_frame_path_bad_input_is_a_clear_error():
    pipeline = rf.Pipeline(PLAIN, rf.DepthMap("median"), tracker=rf.Tracker(capacity=64))
    boxes = np.array([[10, 10, 50, 90]], float)
    with pytest.raises(ValueError, match="DepthMap needs a depth map"):
        pipeline.process(detections=boxes)
    with pytest.raises(TypeError, match="dtype"):
        pipeline.process(detections=boxes, depth=np.ones((HEIGHT, WIDTH), np.complex64), t=0.0)
    with pytest.raises(ValueError, match="capacity"):
        pipeline.process(detections=np.tile(boxes, (65, 1)), depth=np.ones((HEIGHT, WIDTH), np.float32), t=0.0)
    with pytest.raises(ValueError, match="no time: pass t="):  # never a frame index taken for seconds
        pipeline.process(detections=boxes, depth=np.ones((HEIGHT, WIDTH), np.float32))
    with pytest.raises(ValueError, match="LaserSector needs a scan"):
        rf.Pipeline(PLAIN, rf.LaserSector()).process(detections=boxes)
    with pytest.raises(ValueError, match="t must be finite"):
        pipeline.process(detections=boxes, depth=np.ones((HEIGHT, WIDTH), np.float32), t=float("nan"))
    empty = pipeline.process(detections=np.empty((0, 4)), depth=np.ones((HEIGHT, WIDTH), np.float32), t=5.0)
    assert len(empty) == 0 and empty.cov.shape == (0, 2, 2)


def test_threads_give_the_same_frame():
    boxes, depth, scan = frame(np.random.default_rng(9), n=60)
    one = rf.Pipeline(PLAIN, rf.DepthMap("median", threads=1)).process(detections=boxes, depth=depth)
    two = rf.Pipeline(PLAIN, rf.DepthMap("median", threads=2)).process(detections=boxes, depth=depth)
    for column in ("depth", "x", "y", "cov", "depth_sigma"):
        np.testing.assert_array_equal(getattr(one, column), getattr(two, column))


def test_a_tracker_of_another_kind_is_updated_through_its_python_update():
    boxes, depth, _ = frame(np.random.default_rng(10))
    for tracker in (rf.NearestNeighbourTracker(max_distance=1.0), type("Mine", (rf.Tracker,), {})()):
        pipeline = rf.Pipeline(PLAIN, rf.DepthMap("median"), tracker=tracker)
        first = pipeline.process(detections=boxes, depth=depth, t=0.0)
        second = pipeline.process(detections=boxes, depth=depth, t=0.1)
        assert (first.track_id[first.valid] >= 0).all()
        np.testing.assert_array_equal(second.track_id, first.track_id)
