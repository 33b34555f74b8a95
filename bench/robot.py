"""Benchmark: PUMA 560 inertia M(q) for 10,000 random poses, batched vs a per-pose Python loop.

Both runs use the same RNE core (`Robot.inertia`); the loop calls it once per pose.
Run: python bench/robot.py [--poses N]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from threadpoolctl import threadpool_limits

from robustctl.robot import presets


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=10_000)
    args = parser.parse_args(argv)
    robot = presets.puma560()
    lo, hi = robot.joint_limits()
    Q = np.random.default_rng(0).uniform(lo, hi, size=(args.poses, robot.n))
    with threadpool_limits(limits=1, user_api="blas"):
        robot.inertia(Q[:10])  # warm-up
        t0 = time.perf_counter()
        batched = robot.inertia(Q)
        t_batch = time.perf_counter() - t0
        t0 = time.perf_counter()
        looped = np.array([robot.inertia(q) for q in Q])
        t_loop = time.perf_counter() - t0
    err = float(np.abs(batched - looped).max())
    print(f"PUMA 560 inertia, {args.poses} poses")
    print(f"  batched (ours)        : {t_batch:8.3f} s")
    print(f"  per-pose loop (base)  : {t_loop:8.3f} s")
    print(f"  ratio loop / batched  : {t_loop / t_batch:8.1f} x   (max |difference| {err:.1e})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
