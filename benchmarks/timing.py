"""The timer every benchmark shares: best wall time of several runs."""

from __future__ import annotations

import time


def best_time(fn, repeats: int = 7) -> float:
    """Seconds of the fastest of `repeats` calls of fn()."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best
