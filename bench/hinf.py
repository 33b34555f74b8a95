"""Benchmark: robustctl.mixsyn against control.mixsyn (SLICOT SB10AD search from γ = 1e100).

Problems: Skogestad & Postlethwaite Example 2.11 and the Bosch SCARA §4.6.1 design 1 (on the
design model with the integrator shifted to -1e-4, which control.mixsyn also needs: A4). Ours
includes the A1–A4 checks, the Riccati γ bisection to rtol = 1e-4, SB10FD and the verification
(closed-loop poles and AB13DD norm). Baseline timed as users run it (default BLAS threads) and,
for reference, inside one BLAS thread. Run: python bench/hinf.py [--repeat N]
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

import control as ct
from threadpoolctl import threadpool_limits

from robustctl.hinf import mixsyn, performance_weight


def _median_time(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def _problems():
    s = ct.tf("s")
    yield ("S&P Example 2.11", 200 / ((10 * s + 1) * (0.05 * s + 1) ** 2),
           performance_weight(1.5, 10.0, 1e-4))
    from robustctl_plants.bosch_scara.problems import mixsyn_problem

    prob = mixsyn_problem(1)
    yield "SCARA §4.6.1 design 1", prob.G_design, prob.weight


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=30)
    args = parser.parse_args(argv)
    wu = ct.tf([1.0], [1.0])
    print(f"{'problem':24s} {'gamma ours':>12s} {'gamma ctrl':>12s} {'rel diff':>9s} "
          f"{'ours [ms]':>10s} {'ctrl [ms]':>10s} {'ratio':>6s} {'ctrl 1thr':>10s} {'ratio':>6s}")
    for name, G, W1 in _problems():
        with warnings.catch_warnings():  # control.augw uses its own deprecated connect()
            warnings.filterwarnings("ignore", category=FutureWarning)
            t_ours, ours = _median_time(lambda G=G, W1=W1: mixsyn(G, W1, 1.0), args.repeat)
            t_base, base = _median_time(lambda G=G, W1=W1: ct.mixsyn(G, W1, wu), args.repeat)
            with threadpool_limits(limits=1, user_api="blas"):
                t_one, _ = _median_time(lambda G=G, W1=W1: ct.mixsyn(G, W1, wu), args.repeat)
        g_ours, g_base = ours.gamma, base[2][0]
        print(f"{name:24s} {g_ours:12.6f} {g_base:12.6f} {abs(g_ours - g_base) / g_base:9.1e} "
              f"{1e3 * t_ours:10.2f} {1e3 * t_base:10.2f} {t_ours / t_base:6.2f} "
              f"{1e3 * t_one:10.2f} {t_ours / t_one:6.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
