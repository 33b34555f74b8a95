"""Balanced truncation of a 60-state system: robustctl vs python-control balred (AB09AD/MD).

Run: python bench/reduction.py

Prints our time, python-control's time and their ratio (same run, best of several repeats), for a
stable system and for one with unstable modes (kept by both), and checks that both give the same
reduced model: realizations differ by a state transformation, so the comparison uses frequency
responses, poles and the Hankel singular values of the reduced models.
"""

from __future__ import annotations

import sys

import control as ct
import numpy as np
from threadpoolctl import threadpool_limits
from timing import best_time as best_of

from robustctl.reduction import balanced_truncation, hankel_norm_approx, hankel_singular_values
from robustctl.testing import random_stable

N, M, P, ORDER = 60, 2, 2, 20
OMEGA = np.logspace(-3, 3, 400)


def with_unstable(rng: np.random.Generator, G: ct.StateSpace) -> ct.StateSpace:
    """G plus an unstable real pole and an unstable complex pair."""
    Au = np.array([[0.3, 0.0, 0.0], [0.0, 0.1, 2.0], [0.0, -2.0, 0.1]])
    Gu = ct.ss(Au, rng.standard_normal((3, M)), rng.standard_normal((P, 3)), np.zeros((P, M)))
    return G + Gu


def best_time(func, repeat: int = 7) -> float:
    return best_of(func, repeat)


def freqresp(sys: ct.StateSpace) -> np.ndarray:
    return np.asarray(sys(1j * OMEGA)).reshape(sys.noutputs, sys.ninputs, -1)


def compare(ours: ct.StateSpace, ref: ct.StateSpace) -> dict[str, float]:
    """Realization-free differences between two reduced models."""
    R0, R1 = freqresp(ours), freqresp(ref)
    p0 = np.sort_complex(np.linalg.eigvals(ours.A))
    p1 = np.sort_complex(np.linalg.eigvals(ref.A))
    h0, h1 = hankel_singular_values(ours), hankel_singular_values(ref)
    fin = np.isfinite(h0)
    return {
        "freqresp": float(np.max(np.abs(R0 - R1)) / np.max(np.abs(R1))),
        "poles": float(np.max(np.abs(p0 - p1)) / np.max(np.abs(p1))),
        "hsv": float(np.max(np.abs(h0[fin] - h1[fin])) / h1[fin][0]),
    }


def run_case(name: str, G: ct.StateSpace) -> bool:
    t_ours = best_time(lambda: balanced_truncation(G, ORDER, measure=False))
    t_meas = best_time(lambda: balanced_truncation(G, ORDER))
    t_ref = best_time(lambda: ct.balred(G, ORDER, method="truncate"))
    t_hank = best_time(lambda: hankel_norm_approx(G, ORDER, measure=False))
    red = balanced_truncation(G, ORDER)
    diff = compare(red.reduced, ct.balred(G, ORDER, method="truncate"))
    ok = all(v <= 1e-8 for v in diff.values())
    print(f"\n{name}: n = {G.nstates}, order {ORDER}, n_unstable = {red.n_unstable}")
    print(f"  robustctl balanced_truncation   {t_ours * 1e3:8.2f} ms")
    print(f"  control.balred('truncate')      {t_ref * 1e3:8.2f} ms")
    print(f"  ratio ours / python-control     {t_ours / t_ref:8.2f}")
    print(f"  with the AB13DD error measure   {t_meas * 1e3:8.2f} ms (ratio {t_meas / t_ref:.2f})")
    print(f"  hankel_norm_approx (no measure) {t_hank * 1e3:8.2f} ms")
    print(
        f"  ‖G−Gr‖∞ = {red.error_hinf:.6g} in [{red.error_lower_bound:.6g}, "
        f"{red.error_upper_bound:.6g}]"
    )
    print(
        "  same reduced model (rel. diff): "
        + ", ".join(f"{k} {v:.1e}" for k, v in diff.items())
        + ("  OK (<= 1e-8)" if ok else "  MISMATCH")
    )
    return ok


def main() -> int:
    rng = np.random.default_rng(2026)
    G = random_stable(rng, N, M, P, strictly_proper=True)
    with threadpool_limits(limits=1, user_api="blas"):  # same BLAS setting for both codes
        ok = run_case("stable", G)
        ok &= run_case("with 3 unstable modes", with_unstable(rng, G))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
