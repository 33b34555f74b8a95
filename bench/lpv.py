"""SCARA joint-1 polytopic LPV synthesis (4 vertices): Clarabel vs SCS through cvxpy.

Run: python bench/lpv.py

Same problem, same code path (:func:`robustctl.lpv.lpv_hinfsyn`), two conic solvers: prints each
solver's wall time for the whole synthesis (γ-optimal SDP, two back-off SDPs, four vertex-
controller SDPs), their ratio, the γ* and achieved γ of each and their relative difference, and
the a-posteriori quadratic H∞ bound of each closed loop checked with Clarabel. The design box is
the reduced box of the ``lpv`` study section (full-box synthesis is not well posed, see there);
the γ* of the full box is compared too (one SDP each). A seeded random 3-state, 4-vertex family
(well conditioned) is run the same way, to separate solver speed from the SCARA conditioning.
"""

from __future__ import annotations

import sys
import time

import control as ct
import numpy as np
from threadpoolctl import threadpool_limits

from plants.bosch_scara.designs import lpv_box_plants
from robustctl.errors import RobustCtlError
from robustctl.lpv import PolytopicSystem, lpv_gamma_opt, lpv_hinfsyn, quadratic_hinf

SCALE = 0.35  # the reduced box the lpv section selects (largest with γ* <= 1.25 × centre)


def _timed(fn):
    t0 = time.perf_counter()
    try:
        out = fn()
    except RobustCtlError as exc:
        return None, time.perf_counter() - t0, f"{type(exc).__name__}: {exc}"
    return out, time.perf_counter() - t0, ""


def random_family(seed: int = 0, n: int = 3) -> PolytopicSystem:
    """Affine family on [-1, 1]^2 with B2, C2, D12, D21 fixed (as in tests/test_lpv_synthesis)."""
    rng = np.random.default_rng(seed)
    A0 = rng.standard_normal((n, n))
    A0 -= (np.max(np.linalg.eigvals(A0).real) + 0.5) * np.eye(n)
    B, C = rng.standard_normal((n, 2)), rng.standard_normal((3, n))
    C[1] = 0.0
    dA = [0.3 * rng.standard_normal((n, n)) for _ in range(2)]
    D = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    return PolytopicSystem.from_box(
        lambda p: ct.ss(A0 + p[0] * dA[0] + p[1] * dA[1], B, C, D), [-1.0, -1.0], [1.0, 1.0])


def benign() -> None:
    fam, out = random_family(), {}
    with threadpool_limits(1):
        for solver in ("CLARABEL", "SCS"):
            res, sec, err = _timed(lambda s=solver: lpv_hinfsyn(fam, 1, 1, solver=s))
            out[solver] = (res, sec)
            print(f"{solver:8s} random 4-vertex family: {sec:7.2f} s  "
                  f"{err or f'gamma* = {res.gamma_opt:.6g}, gamma = {res.gamma:.6g}'}")
    (rc, tc), (rs, ts) = out["CLARABEL"], out["SCS"]
    if rc is not None and rs is not None:
        print(f"random family: time ratio SCS/Clarabel {ts / tc:.2f}x, relative gamma* "
              f"difference {abs(rs.gamma_opt - rc.gamma_opt) / rc.gamma_opt:.2e}")


def main() -> int:
    benign()
    _, gen = lpv_box_plants(SCALE)
    _, full = lpv_box_plants(1.0)
    rows = {}
    with threadpool_limits(1):
        for solver in ("CLARABEL", "SCS"):
            res, sec, err = _timed(lambda s=solver: lpv_hinfsyn(gen, 1, 1, solver=s))
            gfull, sec_full, err_full = _timed(lambda s=solver: lpv_gamma_opt(full, 1, 1, solver=s))
            rows[solver] = (res, sec, err, gfull, sec_full, err_full)
            status = err or f"gamma* = {res.gamma_opt:.6g}, gamma = {res.gamma:.6g}"
            print(f"{solver:8s} reduced box synthesis: {sec:7.2f} s  {status}")
            print(f"{'':8s} full box gamma* only:  {sec_full:7.2f} s  "
                  f"{err_full or f'gamma* = {gfull:.6g}'}")
            if res is not None:
                gq = quadratic_hinf(res.closed_loop_polytope())[0]
                print(f"{'':8s} a-posteriori quadratic H-inf of the closed loop: {gq:.6g}")
    (rc, tc, _, gc, tcf, _), (rs, ts, _, gs, tsf, _) = rows["CLARABEL"], rows["SCS"]
    print(f"time ratio SCS/Clarabel: synthesis {ts / tc:.2f}x, full-box gamma* {tsf / tcf:.2f}x")
    if rc is not None and rs is not None:
        d_opt = abs(rs.gamma_opt - rc.gamma_opt) / rc.gamma_opt
        d_ach = abs(rs.gamma - rc.gamma) / rc.gamma
        print(f"relative gamma difference: gamma* {d_opt:.2e}, achieved gamma {d_ach:.2e} "
              f"(target 1e-3); Clarabel under 5 s: {tc < 5.0}")
    if gc is not None and gs is not None:
        print(f"full-box gamma* difference: {abs(gs - gc) / gc:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
