"""Calls the docs show, type-checked by mypy in the tests (tests/python/test_types.py)."""

import numpy as np

import rangefuse as rf

depth = np.ones((480, 640), np.float32)
boxes = np.array([[10.0, 20.0, 30.0, 40.0], [50.0, 60.0, 80.0, 120.0]])

vals, counts = rf.box_depth(depth, boxes, return_counts=True)
mean_depth: float = float(rf.box_depth(depth, boxes).mean())
total = int(counts.sum()) + int(vals.size)
camera = rf.PinholeCamera.from_fov(640, 480, 60)
shape: tuple[int, ...] = camera.box_bearing(boxes).shape
score: float = rf.metrics.mae([1.0, 2.0], [1.5, 2.5]) + 1.0
value, n = rf.metrics.delta_ratio([1.0, 1.0], [1.0, -5.0], return_counts=True)
alias_value, alias_n = rf.metrics.mae([1.0], [2.0], return_count=True)
z: float = rf.distance_from_size(camera.fy, 1.7, 120.0) * 2.0
zs = rf.distance_from_size(camera.fy, 1.7, np.array([100.0, 120.0])).mean()
x, y = rf.bev_from_camera(10.0, 0.1)
ground = camera.with_mount(rf.Mount(z=1.2, pitch=0.17)).ground_points(320.0, 400.0)
print(mean_depth, total, shape, score, value, n, alias_value, alias_n, z, zs, x + y, ground.shape)
