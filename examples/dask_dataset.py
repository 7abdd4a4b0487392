"""Track many sequences on a dask.distributed cluster: one Pipeline and one Tracker per sequence.

A sequence's frames depend on each other through its tracker, so the task is
the sequence, not the frame (a frame's ranging alone, a few milliseconds, is
smaller than dask's own cost per task). Each sequence here is synthetic
(rf.batch.SyntheticJob: walkers, their boxes and a rendered 1280x720 z-depth
map per frame, DepthMap and a Tracker), so the script runs anywhere; videos
are rf.batch.VideoJob (or `rangefuse batch VIDEO ...`). It runs the sequences
serially in this process, then on a LocalCluster of 1, 2, ... worker
processes, checks that every run gives the same rows, and prints the times:

    python examples/dask_dataset.py --sequences 8 --frames 100

On several hosts, start a scheduler and workers with rangefuse installed
(`dask scheduler` on one host, `dask worker tcp://SCHEDULER:8786` on each) and
pass `--scheduler tcp://SCHEDULER:8786`: the code is unchanged, because every
task is a pure function of its job.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import rangefuse as rf


def same_rows(a: list, b: list) -> bool:
    return all(np.array_equal(x.rows, y.rows, equal_nan=True) for x, y in zip(a, b))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sequences", type=int, default=8)
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="the most workers to try")
    parser.add_argument("--scheduler", default=None, help="address of an existing cluster (default: a LocalCluster)")
    args = parser.parse_args(argv)
    jobs = [rf.batch.SyntheticJob(seed, frames=args.frames) for seed in range(args.sequences)]
    serial, serial_seconds = rf.batch.run(jobs, workers=0)
    rows = sum(len(r.rows) for r in serial)
    print(f"{args.sequences} sequences of {args.frames} frames ({rows} ranged detections)")
    print(f"serial, in this process: {serial_seconds:.2f} s")
    identical = True
    runs: list[tuple[int | None, str | None]] = [(n, None) for n in range(1, args.workers + 1)]
    if args.scheduler:
        runs = [(None, args.scheduler)]
    for workers, scheduler in runs:
        results, seconds = rf.batch.run(jobs, workers=workers, scheduler=scheduler)
        identical = identical and same_rows(results, serial)
        where = scheduler or f"{workers} worker process{'es' if workers != 1 else ''}"
        print(f"distributed, {where}: {seconds:.2f} s, speed-up {serial_seconds / seconds:.2f}x")
    print(f"every distributed result identical to the serial one: {identical}")
    return 0 if identical else 1


if __name__ == "__main__":
    raise SystemExit(main())
