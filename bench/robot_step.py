"""Benchmark: one simulator step's M(q) and C q̇ + G for the Bosch SCARA, stacked kernel vs rne_core.

The simulator evaluates the RNE one pose at a time (K = n + 2 motions, ``nonlinear._kernel.
mass_bias``); both kernels get the same calls.
Run: python bench/robot_step.py [--calls N]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from threadpoolctl import threadpool_limits

from robustctl.robot import presets
from robustctl.robot.dynamics import rne_core
from robustctl.robot.stacked import rne_stacked


def _time(kernel, p, poses, vel, acc, vd0) -> tuple[float, np.ndarray]:
    kernel(p, poses[:1], vel, acc, vd0)  # warm-up
    t0 = time.perf_counter()
    out = np.array([kernel(p, q[None], vel, acc, vd0) for q in poses])
    return time.perf_counter() - t0, out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=5_000)
    args = parser.parse_args(argv)
    robot = presets.bosch_scara()
    p, n = robot._p, robot.n
    rng = np.random.default_rng(0)
    poses = rng.uniform(-1.0, 1.0, size=(args.calls, n))
    acc = np.zeros((1, n + 2, n))
    acc[0, :n] = np.eye(n)
    vel = np.zeros((1, n + 2, n))
    vel[0, n + 1] = rng.standard_normal(n)
    with threadpool_limits(limits=1, user_api="blas"):
        t_core, ref = _time(rne_core, p, poses, vel, acc, -robot.gravity)
        t_fast, out = _time(rne_stacked, p, poses, vel, acc, -robot.gravity)
    err = float(np.abs(out - ref).max() / np.abs(ref).max())
    print(f"Bosch SCARA, {args.calls} one-pose calls with K = {n + 2} motions")
    print(f"  rne_stacked (ours)   : {t_fast / args.calls * 1e6:8.1f} µs per call")
    print(f"  rne_core (baseline)  : {t_core / args.calls * 1e6:8.1f} µs per call")
    print(f"  ratio core / stacked : {t_core / t_fast:8.1f} x   (max rel. difference {err:.1e})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
