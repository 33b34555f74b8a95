"""Discrete-time norms, reduction and H∞ synthesis: robustctl against a baseline, same run.

Run: python bench/discrete.py

- hinf_norm of a 40-state 3x3 discrete system vs python-control's ``norm(sys, 'inf')``;
- balanced_truncation of a 60-state discrete system to 20 states vs a direct call of SLICOT
  AB09AD with DICO = 'D' (python-control 0.10's ``balred`` calls it with DICO = 'C' whatever
  the system's dt, and returns a continuous-time model, so it is no baseline here), compared on
  the unit circle;
- hinfsyn on a discrete mixed-sensitivity plant vs a γ bisection on SLICOT SB10DD (each step a
  controller whose closed loop is measured).

Prints our time, the baseline's, their ratio (best of several repeats) and the agreement.
"""

from __future__ import annotations

import math
import sys

import control as ct
import numpy as np
from threadpoolctl import threadpool_limits
from timing import best_time as best_of

from robustctl import augw, balanced_truncation, hinf_norm, hinfsyn, makeweight
from robustctl.frequency import response_stack
from robustctl.lft import lft_lower
from robustctl.testing import random_stable

T = 0.01


def best_time(func, repeat: int = 5) -> float:
    return best_of(func, repeat)


def sb10dd_bisection(P: ct.StateSpace, lo: float, hi: float, rtol: float = 1e-4) -> float:
    import slycot

    A, B, C, D = (np.asarray(x, dtype=float) for x in (P.A, P.B, P.C, P.D))

    def ok(g: float) -> bool:
        try:
            out = slycot.sb10dd(A.shape[0], B.shape[1], C.shape[0], 1, 1, g, A, B, C, D)
        except Exception:  # no admissible controller at this γ
            return False
        return hinf_norm(lft_lower(P, ct.ss(*out[1:5], P.dt))).value <= g * (1 + 1e-6)

    while hi / lo - 1 > rtol:
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def ab09ad_discrete(G: ct.StateSpace, order: int) -> ct.StateSpace:
    import slycot

    n, m, p = G.nstates, G.ninputs, G.noutputs
    nr, Ar, Br, Cr, _ = slycot.ab09ad("D", "B", "N", n, m, p, G.A, G.B, G.C, nr=order, tol=0.0)
    return ct.ss(Ar[:nr, :nr], Br[:nr], Cr[:, :nr], G.D, G.dt)


def main() -> int:
    rng = np.random.default_rng(0)
    G = ct.c2d(random_stable(rng, 40, 3, 3), T)
    ours = best_time(lambda: hinf_norm(G))
    base = best_time(lambda: ct.norm(G, "inf"))
    print(f"hinf_norm (40 states, dt = {T}): ours {ours * 1e3:.2f} ms, python-control "
          f"{base * 1e3:.2f} ms, ratio {ours / base:.2f}; values {hinf_norm(G).value:.10g} vs "
          f"{ct.norm(G, 'inf'):.10g}")

    G60 = ct.c2d(random_stable(rng, 60, 2, 2), T)
    ours = best_time(lambda: balanced_truncation(G60, 20, measure=False))
    base = best_time(lambda: ab09ad_discrete(G60, 20))
    a, b = balanced_truncation(G60, 20).reduced, ab09ad_discrete(G60, 20)
    w = np.linspace(0.0, math.pi / T, 400)
    Ra, Rb = (response_stack(s.A, s.B, s.C, s.D, w, dt=T) for s in (a, b))
    print(f"balanced_truncation (60 -> 20 states): ours {ours * 1e3:.2f} ms, AB09AD "
          f"{base * 1e3:.2f} ms, ratio {ours / base:.2f}; unit-circle response difference "
          f"{np.abs(Ra - Rb).max() / np.abs(Rb).max():.2e} (relative)")

    Gm = ct.c2d(ct.ss(ct.tf([4.0], [1.0, 0.4, 4.0])), 0.05)
    P = augw(Gm, ct.c2d(ct.ss(makeweight(100.0, (1.0, 1.0), 0.5)), 0.05), 0.1)
    res = hinfsyn(P, 1, 1)
    ours = best_time(lambda: hinfsyn(P, 1, 1), repeat=3)
    g_dd = sb10dd_bisection(P, 0.5 * res.gamma, 2.0 * res.gamma)
    base = best_time(lambda: sb10dd_bisection(P, 0.5 * res.gamma, 2.0 * res.gamma), repeat=3)
    print(f"hinfsyn (discrete, 3 states): ours {ours * 1e3:.1f} ms (gamma {res.gamma:.6g}, "
          f"verified {res.verified_norm:.6g}), SB10DD bisection {base * 1e3:.1f} ms (gamma "
          f"{g_dd:.6g}), ratio {ours / base:.2f}")
    return 0


if __name__ == "__main__":
    with threadpool_limits(1):
        sys.exit(main())
