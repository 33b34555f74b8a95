"""Benchmark: the θ2 × payload μ-margin sweep of the Bosch SCARA on three executors.

The sweep (``robustctl_plants.bosch_scara.sweeps.MU_MARGINS``): at each pose θ2 and payload,
RS/NP/RP μ of
the joint-1 H∞ and μ controllers with δ_J frozen at that pose's inertia. Baseline: the serial
run. Timed in one run: serial, a two-process ``ProcessPoolExecutor`` and a two-worker
``LocalCluster`` (one thread per worker process), speed-up against serial, the dispatch overhead
per task (wall time x workers minus the time spent inside the tasks, per task) and the slow-down
of the tasks themselves (mean task time in the workers over the serial one: shared cores, a
loaded machine). Then the projection to N workers from the serial per-task cost and the measured
dispatch overhead, and the per-task time of one D-K design (the μ controller, thesis §4.6.3),
which is what a per-configuration robust design would cost per task.

Run: python bench/sweep.py [--quick] [--workers 2]
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from robustctl.sweep import sweep
from robustctl_plants.bosch_scara.designs import mu_controller
from robustctl_plants.bosch_scara.sweeps import MU_MARGINS


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return all(np.array_equal(a[k], b[k]) for k in a.dtype.names if k != "seconds")


def _projection(n_tasks: int, per_task: float, overhead: float, workers: int) -> float:
    """Wall time of ``n_tasks`` on ``workers`` workers: whole rounds of tasks plus overhead."""
    return math.ceil(n_tasks / workers) * per_task + overhead * n_tasks / workers


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="12-task grid, quick μ controller")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    t0 = time.perf_counter()
    fn, inputs = MU_MARGINS.prepare(args.quick)
    prepare = time.perf_counter() - t0
    n = len(inputs)
    print(f"sweep {MU_MARGINS.name}: {n} tasks (θ2 × payload); controllers designed in "
          f"{prepare:.1f} s (not part of the timings); {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.1f} at start")

    serial = sweep(fn, inputs, verbose=False)
    per_task = float(np.mean(serial.table["seconds"]))
    print(f"serial (baseline):        {serial.wall:7.2f} s   {per_task:.3f} s/task")
    runs = {}
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        runs["processes"] = sweep(fn, inputs, executor=pool, verbose=False)
    if importlib.util.find_spec("distributed") is not None:  # the optional extra robustctl[dask]
        from distributed import Client, LocalCluster

        t1 = time.perf_counter()
        with (
            LocalCluster(n_workers=args.workers, threads_per_worker=1,
                         dashboard_address=None) as cluster,
            Client(cluster) as client,
        ):
            start = time.perf_counter() - t1
            runs["dask"] = sweep(fn, inputs, executor=client, verbose=False)
        print(f"(LocalCluster start-up {start:.1f} s, not counted)")
    overheads = []
    for name, res in runs.items():
        inside = float(np.sum(res.table["seconds"]))
        overhead = max(0.0, (res.wall * args.workers - inside) / n)
        overheads.append(overhead)
        slow = float(np.mean(res.table["seconds"])) / per_task
        print(f"{name:9s} x{args.workers}:           {res.wall:7.2f} s   speed-up "
              f"{serial.wall / res.wall:4.2f}   dispatch {overhead * 1e3:6.1f} ms/task   "
              f"task slow-down {slow:4.2f}   identical table: {_same(serial.table, res.table)}")
    overhead = max(overheads)
    print(f"\nprojection of this sweep from {per_task:.3f} s/task (serial) + "
          f"{overhead * 1e3:.0f} ms dispatch, one free core per worker:")
    for workers in (1, 2, 8, 32, 100):
        print(f"  {workers:4d} workers: {_projection(n, per_task, overhead, workers):8.2f} s")

    t1 = time.perf_counter()
    mu_controller(quick=True)
    dk = time.perf_counter() - t1
    print(f"\none D-K design (μ controller §4.6.3, quick: 40 frequencies, ≤ 4 D-K steps): "
          f"{dk:.1f} s per configuration")
    configs = 8 * 9 * 5  # 8 structures × 9 D-H values × 5 payloads
    for workers in (1, 2, 100):
        total = _projection(configs, dk, overhead, workers)
        print(f"  {configs} per-configuration D-K designs on {workers:3d} workers: "
              f"{total / 60:7.1f} min")


if __name__ == "__main__":
    main()
