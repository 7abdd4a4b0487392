"""Range many frames on a dask.distributed cluster, with the same Pipeline a notebook uses.

The frames here are synthetic (people at known positions, their boxes and a
z-depth map), so the script runs anywhere; replace `make_frame` with reading your
dataset. Run it as a script for a LocalCluster on this machine:

    python examples/dask_dataset.py --frames 64 --workers 2

On several hosts, start a scheduler and workers with rangefuse installed
(`dask scheduler` on one host, `dask worker tcp://SCHEDULER:8786` on each) and
pass `--scheduler tcp://SCHEDULER:8786`: the code is unchanged, because a
Pipeline and its parts pickle and every task is a pure function of its frame.
"""

from __future__ import annotations

import argparse

import numpy as np

import rangefuse as rf

CAMERA = rf.PinholeCamera.from_fov(1280, 720, 70)


def make_frame(index: int):
    """Frame `index`: boxes of 1.7 m people, a z-depth map with them painted in, and their true ground positions."""
    rng = np.random.default_rng(index)
    ground = np.column_stack([rng.uniform(3, 20, 8), rng.uniform(-3, 3, 8)])
    z, right = ground[:, 0], -ground[:, 1]
    top = CAMERA.project(np.column_stack([right - 0.25, np.full(8, -0.3), z]))
    bottom = CAMERA.project(np.column_stack([right + 0.25, np.full(8, 1.4), z]))
    boxes = rf.clip_boxes(np.round(np.hstack([top, bottom])), 1280, 720)
    depth = np.full((720, 1280), 60.0, np.float32)
    for k in np.argsort(-z):
        x1, y1, x2, y2 = boxes[k].astype(int)
        depth[y1:y2, x1:x2] = z[k]
    return boxes, depth, ground


def range_frame(pipeline: rf.Pipeline, index: int) -> np.ndarray:
    """One task: rows (frame, depth, bearing, x, y) for the frame's detections."""
    boxes, depth, _ = make_frame(index)
    obs = pipeline.process(detections=boxes, depth=depth, t=float(index))
    return np.column_stack([np.full(len(obs), index), obs.depth, obs.bearing, obs.x, obs.y])


def run_serial(pipeline: rf.Pipeline, frames: int) -> np.ndarray:
    return np.vstack([range_frame(pipeline, i) for i in range(frames)])


def run_distributed(pipeline: rf.Pipeline, frames: int, client) -> np.ndarray:
    shared = client.scatter(pipeline, broadcast=True)
    futures = client.map(range_frame, [shared] * frames, range(frames))
    return np.vstack(client.gather(futures))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=64)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler", default=None, help="address of an existing cluster (default: a LocalCluster)")
    args = parser.parse_args(argv)
    from dask.distributed import Client, LocalCluster

    pipeline = rf.Pipeline(CAMERA, rf.DepthMap("median"))
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        client = Client(LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True))
    with client:
        distributed = run_distributed(pipeline, args.frames, client)
    serial = run_serial(pipeline, args.frames)
    identical = np.array_equal(distributed, serial, equal_nan=True)
    print(f"{args.frames} frames, {len(serial)} detections; distributed result identical to serial: {identical}")
    return 0 if identical else 1


if __name__ == "__main__":
    raise SystemExit(main())
