"""Many sequences at once: one Pipeline and one Tracker per sequence, each sequence one task.

Frames of one sequence depend on each other through its tracker, so the unit
of parallel work is the sequence: a video file (processed as ``rangefuse
video`` processes it) or a synthetic walk (``SyntheticJob``, known truth). Each
task is a pure function of its job, so the same jobs run in this process
(``workers=0``), on a dask ``LocalCluster`` of worker processes, or on any
dask cluster (``scheduler=``), and give the same rows. ``rangefuse batch``
is the command line.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from . import synthetic
from .pipeline import Pipeline
from .rangers import DepthMap
from .tracker import Tracker


@dataclass(frozen=True)
class VideoJob:
    """A video to range and track as ``rangefuse video`` does, its outputs written to ``out`` (None: not written).

    ``options`` are video.run's keyword arguments (hfov_deg, detector, camera_file, mount_height, ...).
    """

    path: str
    out: str | None = None
    options: dict = field(default_factory=dict)


@dataclass(frozen=True)
class SyntheticJob:
    """A synthetic sequence: `people` walkers in front of synthetic.camera(), `frames` frames at `rate` Hz.

    Each frame is ranged by DepthMap on a rendered 1280x720 z-depth map and tracked; the walkers' paths come
    from `seed`.
    """

    seed: int
    frames: int = 100
    people: int = 8
    rate: float = 10.0


@dataclass
class JobResult:
    """One sequence's outcome: its rows (frame, t, track id, x, y), its track count and its seconds; or its error."""

    name: str
    frames: int = 0
    rows: np.ndarray = field(default_factory=lambda: np.empty((0, 5)))
    tracks: int = 0
    seconds: float = 0.0
    error: str | None = None
    written: list = field(default_factory=list)


def walkers(job: SyntheticJob) -> np.ndarray:
    """(frames, people, 2) REP-103 ground positions: straight walks at 0.5-1.8 m/s inside the camera's view."""
    rng = np.random.default_rng(job.seed)
    start = np.column_stack([rng.uniform(5, 18, job.people), rng.uniform(-4, 4, job.people)])
    speed = rng.uniform(0.5, 1.8, job.people)
    heading = rng.uniform(-np.pi, np.pi, job.people)
    velocity = speed[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])
    t = np.arange(job.frames)[:, None, None] / job.rate
    xy = start[None] + velocity[None] * t
    xy[..., 0] = 4 + np.abs((xy[..., 0] - 4) % 28 - 14)  # bounce between 4 and 18 m ahead
    xy[..., 1] = np.clip(xy[..., 1], -0.45 * xy[..., 0], 0.45 * xy[..., 0])  # inside the 70 deg view
    return xy


def run_synthetic(job: SyntheticJob) -> JobResult:
    """Ranges and tracks a synthetic sequence: DepthMap on each frame's rendered map, one Tracker."""
    start = time.perf_counter()
    camera = synthetic.camera()
    tracker = Tracker()
    pipeline = Pipeline(camera, DepthMap("median"), tracker=tracker)
    rows = []
    for index, ground in enumerate(walkers(job)):
        boxes = synthetic.people_boxes(camera, ground)
        depth = synthetic.depth_map(camera, ground, boxes, seed=job.seed * 100_003 + index)
        t = index / job.rate
        obs = pipeline.process(detections=boxes, depth=depth, t=t)
        ids = obs.track_id.astype(np.float64)
        rows.append(np.column_stack([np.full(len(obs), index), np.full(len(obs), t), ids, obs.x, obs.y]))
    tracks = len(tracker.trajectories())
    return JobResult(f"synthetic seed {job.seed}", job.frames, np.vstack(rows), tracks, time.perf_counter() - start)


def _opencv():
    try:
        import cv2
    except ImportError:
        return None
    return cv2


def run_video(job: VideoJob) -> JobResult:
    """Ranges and tracks a video as ``rangefuse video`` does; an error is the result's, not the batch's."""
    from . import video

    start = time.perf_counter()
    cv2 = _opencv()
    threads = cv2.getNumThreads() if cv2 else None
    try:
        if cv2:
            # One thread: the sequences are the parallel work, and OpenCV's HOG merges its threads' detections
            # in the order they finish, so that its boxes (and every row after them) would vary from run to run.
            cv2.setNumThreads(1)
        result = video.run(job.path, progress=False, **job.options)
        written = video.write_outputs(result, job.out) if job.out else []
    except (OSError, ValueError, RuntimeError, ImportError) as error:
        return JobResult(job.path, error=str(error), seconds=time.perf_counter() - start)
    finally:
        if cv2:
            cv2.setNumThreads(threads)
    rows = np.array([(r[0], r[1], r[2], r[6], r[7]) for r in result.rows], dtype=np.float64).reshape(-1, 5)
    tracks = len(result.tracker.trajectories())
    return JobResult(job.path, result.frames, rows, tracks, time.perf_counter() - start, written=written)


def run_job(job) -> JobResult:
    """One task: the job's sequence through its own Pipeline and Tracker."""
    if isinstance(job, SyntheticJob):
        return run_synthetic(job)
    if isinstance(job, VideoJob):
        return run_video(job)
    raise TypeError(f"a job is an rf.batch.VideoJob or SyntheticJob, got {type(job).__name__}")


def run(jobs: Sequence, workers: int | None = None, scheduler: str | None = None) -> tuple[list[JobResult], float]:
    """(each job's result in the jobs' order, wall-clock seconds) on `workers` processes.

    ``workers=0`` runs the jobs one after another in this process; ``None`` starts one worker process per core
    (at most one per job) on a dask LocalCluster, each with one thread and RANGEFUSE_NUM_THREADS=1, so that
    the workers do not fight over the cores; ``scheduler`` (an address such as ``tcp://host:8786``) uses
    that cluster instead. The results are equal whichever runs them: each task depends on its job alone.
    """
    jobs = list(jobs)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
        raise ValueError(f"workers must be an integer >= 0 (0: in this process) or None (one per core), "
                         f"got {workers!r}")  # fmt: skip
    start = time.perf_counter()
    if workers == 0 and scheduler is None:
        return [run_job(job) for job in jobs], time.perf_counter() - start
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as error:
        raise ImportError(
            "rangefuse batch with workers needs dask.distributed: pip install 'dask[distributed]', "
            "or pip install '.[dask]' in rangefuse's clone; workers=0 runs without it"
        ) from error
    if scheduler is not None:
        with Client(scheduler) as client:
            results = client.gather(client.map(run_job, jobs, pure=False))
        return results, time.perf_counter() - start
    count = min(workers or os.cpu_count() or 1, max(len(jobs), 1))
    # dask trims each worker's heap back to the OS at 64 KiB (MALLOC_TRIM_THRESHOLD_): every frame's map
    # then faults its pages in anew, 35 % of a sequence's time here; 256 MiB keeps them.
    env = {"RANGEFUSE_NUM_THREADS": "1", "MALLOC_TRIM_THRESHOLD_": str(256 << 20)}
    with LocalCluster(n_workers=count, threads_per_worker=1, processes=True, dashboard_address=None,
                      env=env) as cluster, Client(cluster) as client:  # fmt: skip
        start = time.perf_counter()  # the cluster's start-up is not the jobs' time
        results = client.gather(client.map(run_job, jobs, pure=False))
    return results, time.perf_counter() - start
