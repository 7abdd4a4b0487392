"""The README's Python snippets run, each with realistic inputs for the names it takes as given.

scripts/check_types.py has mypy check the same snippets; this runs them, so a
renamed argument or a changed return in the README fails here.
"""

from __future__ import annotations

import math
import pathlib
import re

import numpy as np
import pytest
from conftest import require_module

import rangefuse as rf

ROOT = pathlib.Path(__file__).resolve().parents[2]
K = np.array([[812.0, 0.0, 641.3], [0.0, 806.5, 357.9], [0.0, 0.0, 1.0]])


def snippets() -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def survey():
    """Boxes of people at surveyed ground points, rendered through a camera 1.2 m up looking 10 deg down."""
    mount = rf.Mount(z=1.2, pitch=math.radians(10))
    camera = rf.PinholeCamera.from_opencv(K, 1280, 720)
    ground = np.array([[6.0, 1.0], [8.0, -1.5], [10.0, 0.5], [12.0, 2.0], [7.0, -0.5]])
    body = mount.from_base(np.column_stack([ground, np.zeros(len(ground))]))
    foot = camera.project(np.column_stack([-body[:, 1], -body[:, 2], body[:, 0]]))
    return np.column_stack([foot[:, 0] - 20, foot[:, 1] - 150, foot[:, 0] + 20, foot[:, 1]]), ground


def inputs() -> dict:
    """The snippets' inputs: what a user has at hand (arrays, a CameraInfo message, models)."""
    rng = np.random.default_rng(0)
    boxes = np.array([[560.0, 200, 640, 480], [900, 260, 950, 415], [100, 300, 140, 400]])
    survey_boxes, surveyed = survey()
    t = np.linspace(0.0, 5.0, 50)
    x = 2.0 + 0.8 * t + rng.normal(0, 0.05, 50)
    y = -1.0 + 0.3 * t + rng.normal(0, 0.05, 50)
    depth = rng.uniform(2.0, 9.0, (720, 1280)).astype(np.float32)
    ros_msg = {"width": 1280, "height": 720, "distortion_model": "plumb_bob", "K": K.ravel().tolist(),
               "D": [-0.28, 0.09, 4e-4, -3e-4, -0.01], "R": np.eye(3).ravel().tolist(),
               "P": np.column_stack([K, np.zeros(3)]).ravel().tolist()}  # fmt: skip
    distances = rf.InversePixelProjection().forward(boxes)
    return {
        "np": np, "rf": rf, "math": math, "boxes": boxes, "raw_boxes": boxes, "survey_boxes": survey_boxes,
        "surveyed_ground_xy": surveyed, "disparity": rng.uniform(5, 60, (720, 1280)).astype(np.float32),
        "sigmoid": rng.uniform(0.01, 0.99, (192, 640)), "ranges": rng.uniform(0.5, 20, 361),
        "ranges_1080": rng.uniform(0.5, 20, 1080), "K": K, "dist": ros_msg["D"], "ros_msg": ros_msg,
        "raw_uv": np.array([[100.0, 80.0], [640.0, 360.0]]), "ideal_uv": np.array([[120.0, 90.0]]),
        "u": 700.0, "v": 400.0, "yolo_model": lambda image: boxes, "depth_net": lambda image: depth,
        "image": np.zeros((720, 1280, 3), np.uint8), "timestamp": 12.5, "depth_map": depth, "depth": depth,
        "depth_mm": (depth * 1000).astype(np.uint16), "gray": rng.integers(0, 255, (720, 1280), np.uint8),
        "t": t, "x": x, "y": y, "xy": np.column_stack([x, y]), "midas": 1.0 / depth[::8, ::8].ravel(),
        "lidar_depth": depth[::8, ::8].ravel() * 1.1, "median_rgb": rng.uniform(0, 255, (40, 3)),
        "distance": rng.uniform(2, 20, 40), "distances": distances, "lateral": None,
        "truth": x, "est": x + rng.normal(0, 0.1, 50),
    }  # fmt: skip


@pytest.mark.parametrize("index", range(len(snippets())))
def test_the_readme_snippet_runs(index, monkeypatch, tmp_path):
    require_module("matplotlib").use("Agg")
    monkeypatch.chdir(tmp_path)
    namespace = inputs()
    exec(compile(snippets()[index], f"README.md python snippet {index}", "exec"), namespace)
