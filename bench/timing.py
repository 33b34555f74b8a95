"""The best-of-N wall time the micro-benchmarks of bench/ print (imported as ``timing`` when a
script runs as ``python bench/<name>.py``: its folder is then first on ``sys.path``)."""

from __future__ import annotations

import time


def best_time(func, repeat: int) -> float:
    """Smallest wall time [s] of ``repeat`` calls of ``func()`` (the least disturbed run)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        times.append(time.perf_counter() - t0)
    return min(times)
