"""Timing helpers: medians of repeats, ratios measured side by side in one run."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_time(fn: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``fn()`` over ``repeats`` calls (after one warm-up call)."""
    fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def interleaved_ratio(
    ours: Callable[[], object], ref: Callable[[], object], repeats: int
) -> tuple[float, float, float]:
    """(median ours, median ref, median of per-repeat ratios ours/ref), alternating the two so that
    a slow moment of the machine hits both."""
    ours()
    ref()
    a, b, r = [], [], []
    for _ in range(repeats):
        t = time.perf_counter()
        ours()
        ta = time.perf_counter() - t
        t = time.perf_counter()
        ref()
        tb = time.perf_counter() - t
        a.append(ta)
        b.append(tb)
        r.append(ta / tb)
    return statistics.median(a), statistics.median(b), statistics.median(r)
