"""Timing helper shared by the benchmark scripts (run as ``python benchmarks/NAME.py``: this
folder is then on the import path)."""

from __future__ import annotations

import time


def best_of(repeat: int, action):
    """(best wall time [s] of ``repeat`` calls of ``action``, the last call's result): the best run
    is the one least disturbed on a shared machine."""
    times, value = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        value = action()
        times.append(time.perf_counter() - start)
    return min(times), value
