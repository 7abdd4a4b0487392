"""Polynomial fits and Spearman correlation against numpy and scipy, in the same run.

Workloads (issue 4): 1e6 points at degree 5 against np.polyfit and
numpy.polynomial.Polynomial.fit, with predictions checked against
Polynomial.fit to 1e-8; a 1e6-pair Spearman correlation against
scipy.stats.spearmanr. Prints the best of several repeats and the ratios.
"""

from __future__ import annotations

import numpy as np
import scipy.stats
from numpy.polynomial import Polynomial
from timing import best_time, header

import rangefuse as rf

RNG = np.random.default_rng(7)


def bench_polyfit(n=1_000_000, degree=5):
    x = RNG.uniform(0, 100, n)
    y = np.sin(x / 10) + 0.01 * x + RNG.normal(0, 0.1, n)
    ours = rf.fit_polynomial(x, y, degree)
    reference = Polynomial.fit(x, y, degree)
    grid = np.linspace(0, 100, 1001)
    worst = np.max(np.abs(ours(grid) - reference(grid)) / np.maximum(1, np.abs(reference(grid))))
    assert worst < 1e-8, worst
    t_rf = best_time(lambda: rf.fit_polynomial(x, y, degree))
    t_fit = best_time(lambda: Polynomial.fit(x, y, degree))
    t_polyfit = best_time(lambda: np.polyfit(x, y, degree))
    print(f"fit_polynomial ({n:.0e} points, degree {degree}): rangefuse {t_rf * 1e3:7.1f} ms | "
          f"Polynomial.fit {t_fit * 1e3:7.1f} ms ratio {t_fit / t_rf:5.1f}x | "
          f"np.polyfit {t_polyfit * 1e3:7.1f} ms ratio {t_polyfit / t_rf:5.1f}x | "
          f"max |difference| vs Polynomial.fit {worst:.1e}")  # fmt: skip


def bench_spearman(n=1_000_000):
    a = RNG.normal(size=n)
    b = a + RNG.normal(size=n)
    ours = rf.metrics.spearman(a, b)
    theirs = scipy.stats.spearmanr(a, b).statistic
    assert abs(ours - theirs) < 1e-12, (ours, theirs)
    t_rf = best_time(lambda: rf.metrics.spearman(a, b))
    t_sp = best_time(lambda: scipy.stats.spearmanr(a, b), repeats=3)
    print(f"spearman ({n:.0e} pairs): rangefuse {t_rf * 1e3:7.1f} ms | "
          f"scipy.stats.spearmanr {t_sp * 1e3:7.1f} ms "
          f"ratio {t_sp / t_rf:5.1f}x")  # fmt: skip


if __name__ == "__main__":
    print(f"rangefuse {rf.__version__}, numpy {np.__version__}, scipy {scipy.__version__}; {header()}")
    print("fits and spearman run on the calling thread: their 1-thread and all-thread ratios are the same")
    bench_polyfit()
    bench_spearman()
