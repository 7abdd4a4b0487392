"""The timer and the report line every benchmark shares.

Each rangefuse call is timed on one thread and on all of them (rf.default_threads(),
which RANGEFUSE_NUM_THREADS sets), against the baseline in the same run.
"""

from __future__ import annotations

import time

import rangefuse as rf


def best_time(fn, repeats: int = 7) -> float:
    """Seconds of the fastest of `repeats` calls of fn()."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def all_threads() -> int:
    return rf.default_threads()


def header() -> str:
    return f"threads: 1 and {all_threads()} (all cores; RANGEFUSE_NUM_THREADS overrides)"


def compare(name: str, ours, baseline, baseline_name: str, repeats: int = 7, width: int = 38) -> dict:
    """Times ours(threads) at 1 and all threads and baseline(); prints one line with both ratios.

    `ours` takes the thread count; a rangefuse path with no threading ignores it.
    """
    many = all_threads()
    t1 = best_time(lambda: ours(1), repeats)
    tn = best_time(lambda: ours(many), repeats) if many > 1 else t1
    tb = best_time(baseline, repeats)
    print(
        f"{name:<{width}} 1 thread {t1 * 1e3:8.2f} ms ({tb / t1:5.1f}x) | {many} threads {tn * 1e3:8.2f} ms "
        f"({tb / tn:5.1f}x) | {baseline_name} {tb * 1e3:8.2f} ms"
    )
    return {"one": t1, "all": tn, "baseline": tb}
