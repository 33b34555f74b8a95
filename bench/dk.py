"""D-K iteration benchmarks: S&P's distillation column and the SCARA joint 1; dkpy beside them.

Run: python bench/dk.py [--points N] [--iterations K] [--dv-iterations K]

0. Distillation column (S&P 2nd ed. §8.12.4; Table 8.2: peak μ 1.1818 → 1.0238 → 1.0190),
   on the grid of the book's script (61 points on [1e-3, 1e3] rad/s): robustctl's ``musyn``
   (automatic fit orders) and dkpy's ``DkIterAutoOrder`` (SB10AD synthesis, LMI-bisection μ,
   SB10YD fits, orders up to 5 like ours) with the same number of iterations, in the same run:
   best peak μ, iterations, controller order and time; dkpy's controller re-analysed by our
   ``mussv`` on the same grid. dkpy is the ``bench`` extra; without it the row says so.
0b. dkpy's aircraft lateral-dynamics example (Mackenroth 2004 §14.1, p. 430; dkpy's
   ``example_mackenroth2004_p430`` and its examples/6 script: one 2 × 2 full complex actuator
   uncertainty, a 7 × 8 performance block, 100 frequencies 2π·[0.01, 100] rad/s): robustctl's
   ``musyn`` and dkpy's ``DkIterAutoOrder`` (SB10AD, LMI-bisection μ, SB10YD, orders ≤ 5), the same
   number of iterations, in the same run; dkpy's controller re-analysed by our ``mussv``.
1. robustctl's ``musyn`` on the problem as posed (real δ_J, δ_F; complex D-K steps, mixed-μ
   analysis of every iterate), the settings of the ``mu_synthesis`` section: total wall time
   (target < 60 s on the 2-core machine) and its split into H∞ synthesis, μ analysis and D-scale
   fitting; complex D-K (``method="dk"``, the section's μ controller) and D,G-K
   (``method="dgk"``, mixed-μ synthesis,
   :func:`robustctl_plants.bosch_scara.designs.dgk_controller`).
2. The complex version of the same problem (δ_J, δ_F complex), ``K`` D-K steps with the same
   grid, by robustctl and by dkpy (``DkIterFixedOrder``: SLICOT SB10AD synthesis, LMI-bisection
   μ, SB10YD fits), in the same run: final peak μ, time and the ratio. dkpy runs in a child
   process with a time limit (SB10AD has been seen to stall on D-scaled versions of this plant).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import time

import numpy as np

from robustctl.dk import musyn
from robustctl.dk.examples import distillation_problem
from robustctl.lft import lft_lower
from robustctl.mu import mussv
from robustctl_plants.bosch_scara.designs import DGK_MAX_ITER
from robustctl_plants.bosch_scara.problems import robust_problem

DKPY_TIME_LIMIT = 600.0  # s
DV_OMEGA = np.logspace(-3, 3, 61)  # the grid of S&P's D-K script (Table 8.3)


def _ours(blocks, omega, max_iter: int, **kw):
    prob = robust_problem(1)
    t0 = time.perf_counter()
    res = musyn(
        prob.P, blocks, prob.nmeas, prob.ncon, omega=omega, max_iter=max_iter, verbose=False, **kw
    )
    return res, time.perf_counter() - t0


def _dkpy_worker(points: int, iterations: int, fit_order: int, queue) -> None:
    import dkpy

    prob = robust_problem(1)
    omega = np.logspace(-2, 4, points)
    nw, nz = prob.perf_shape
    structure = [
        dkpy.ComplexFullBlock(1, 1),
        dkpy.ComplexFullBlock(1, 1),
        dkpy.ComplexFullBlock(nw, nz),
    ]
    dk = dkpy.DkIterFixedOrder(
        controller_synthesis=dkpy.HinfSynSlicot(),
        structured_singular_value=dkpy.SsvLmiBisection(n_jobs=None),
        d_scale_fit=dkpy.DScaleFitSlicot(),
        n_iterations=iterations,
        fit_order=fit_order,
    )
    _dkpy_run(dk, prob, omega, structure, queue)


def _dkpy_distillation_worker(iterations: int, queue) -> None:
    import dkpy

    prob = distillation_problem()
    structure = [dkpy.ComplexFullBlock(1, 1), dkpy.ComplexFullBlock(1, 1),
                 dkpy.ComplexFullBlock(*prob.perf_shape)]
    dk = dkpy.DkIterAutoOrder(
        controller_synthesis=dkpy.HinfSynSlicot(),
        structured_singular_value=dkpy.SsvLmiBisection(n_jobs=None),
        d_scale_fit=dkpy.DScaleFitSlicot(),
        max_mu=1e-6,  # no early stop at μ < 1: the same number of iterations as ours
        max_iterations=iterations,
        max_fit_order=5,
    )
    _dkpy_run(dk, prob, DV_OMEGA, structure, queue)


AIRCRAFT_OMEGA = 2 * np.pi * np.logspace(-2, 2, 100)  # dkpy examples/6


def _aircraft():
    """dkpy's Mackenroth (2004) p. 430 generalized plant as a robustctl GeneralizedPlant."""
    import dkpy

    from robustctl.plant import GeneralizedPlant
    from robustctl.uncertain import BlockStructure

    eg = dkpy.utilities.example_mackenroth2004_p430()
    blocks = BlockStructure([("full", eg["n_u_delta"], eg["n_y_delta"])])
    return eg, GeneralizedPlant(eg["P"], nmeas=eg["n_y"], ncon=eg["n_u"], blocks=blocks)


def _dkpy_aircraft_worker(iterations: int, queue) -> None:
    import dkpy

    eg, _ = _aircraft()
    structure = [dkpy.ComplexFullBlock(eg["n_y_delta"], eg["n_u_delta"]),
                 dkpy.ComplexFullBlock(eg["n_w"], eg["n_z"])]
    dk = dkpy.DkIterAutoOrder(
        controller_synthesis=dkpy.HinfSynSlicot(),
        structured_singular_value=dkpy.SsvLmiBisection(n_jobs=None),
        d_scale_fit=dkpy.DScaleFitSlicot(),
        max_mu=1e-6,
        max_iterations=iterations,
        max_fit_order=5,
    )

    class _Prob:
        P, nmeas, ncon = eg["P"], eg["n_y"], eg["n_u"]

    _dkpy_run(dk, _Prob, AIRCRAFT_OMEGA, structure, queue)


def _aircraft_row(iterations: int) -> None:
    try:
        _, prob = _aircraft()
    except ImportError:
        print("0b. aircraft (Mackenroth 2004): dkpy not installed, its example plant unavailable\n")
        return
    print(f"0b. aircraft lateral dynamics (Mackenroth 2004 p. 430, dkpy examples/6), "
          f"{AIRCRAFT_OMEGA.size} frequencies, at most {iterations} D-K steps")
    t0 = time.perf_counter()
    res = musyn(prob, omega=AIRCRAFT_OMEGA, max_iter=iterations, verbose=False)
    ours = time.perf_counter() - t0
    print(res.summary())
    print(f"   robustctl: best peak mu {res.best.peak_mu_upper:.4f}, iterate {res.best_index} of "
          f"{len(res.iterations) - 1} K steps, K order {res.K.nstates}, {ours:.2f} s")
    theirs = _in_child(_dkpy_aircraft_worker, (iterations,))
    if "error" in theirs:
        print(f"   dkpy DkIterAutoOrder: unavailable ({theirs['error']})\n")
        return
    import control as ct

    K = ct.ss(*theirs["K"])
    check = mussv(lft_lower(prob.P, K), prob.rp_blocks, AIRCRAFT_OMEGA)
    print(
        f"   dkpy DkIterAutoOrder: peak mu {theirs['mu']:.4f} (its LMI bisection), our mussv on "
        f"its controller {check.peak_upper:.4f}, {theirs['iterations']} iterations, K order "
        f"{K.nstates}, {theirs['seconds']:.2f} s"
    )
    print(f"   ratio ours / dkpy: mu {res.best.peak_mu_upper / check.peak_upper:.4f}, "
          f"time {ours / theirs['seconds']:.2f}\n")


def _dkpy_run(dk, prob, omega, structure, queue) -> None:
    """dkpy's synthesis on ``prob``; its outcome (or its failure, named) goes on ``queue``."""
    t0 = time.perf_counter()
    try:
        K, _, mu, fits, _ = dk.synthesize(prob.P, prob.nmeas, prob.ncon, omega, structure)
    except Exception as exc:  # report any dkpy failure instead of dying silently
        queue.put(
            {"error": f"{type(exc).__name__}: {exc}"[:300], "seconds": time.perf_counter() - t0}
        )
        return
    seconds = time.perf_counter() - t0
    if K is None:
        queue.put({"error": "dkpy returned no controller", "seconds": seconds})
        return
    queue.put({"mu": float(mu), "iterations": len(fits), "seconds": seconds,
               "K": (K.A, K.B, K.C, K.D)})


def _dkpy(points: int, iterations: int, fit_order: int) -> dict:
    return _in_child(_dkpy_worker, (points, iterations, fit_order))


def _in_child(worker, args: tuple) -> dict:
    """``worker(*args, queue)`` in a spawned process, stopped after ``DKPY_TIME_LIMIT``."""
    try:
        import dkpy  # noqa: F401  (only whether the bench extra is installed)
    except ImportError:
        return {"error": "dkpy not installed (pip install 'dkpy>=0.1.9')", "seconds": 0.0}
    queue = mp.get_context("spawn").Queue()
    proc = mp.get_context("spawn").Process(target=worker, args=(*args, queue))
    proc.start()
    proc.join(DKPY_TIME_LIMIT)
    if proc.is_alive():
        proc.terminate()
        proc.join()
        return {
            "error": f"no result within {DKPY_TIME_LIMIT:.0f} s (stopped)",
            "seconds": DKPY_TIME_LIMIT,
        }
    return queue.get() if not queue.empty() else {"error": "dkpy process died", "seconds": 0.0}


def _complex_peak(K_mats, omega) -> tuple[float, float]:
    """Our complex-μ peak of F_l(P, K) for dkpy's controller: grid maximum, refined peak."""
    import control as ct

    prob = robust_problem(1)
    N = lft_lower(prob.P, ct.ss(*K_mats))
    if np.max(np.linalg.eigvals(N.A).real) >= 0:
        return float("inf"), float("inf")
    blocks = prob.blocks.complexified().with_performance(*prob.perf_shape)
    r = mussv(N, blocks, omega)
    return float(np.max(r.upper)), r.peak_upper


def _distillation(iterations: int) -> None:
    prob = distillation_problem()
    print(f"0. distillation column (S&P §8.12.4), {DV_OMEGA.size} frequencies, at most "
          f"{iterations} D-K steps; S&P Table 8.2: 1.1818 -> 1.0238 -> 1.0190")
    t0 = time.perf_counter()
    res = musyn(prob, omega=DV_OMEGA, max_iter=iterations, verbose=False)
    ours = time.perf_counter() - t0
    print(res.summary())
    print(
        f"   robustctl: best peak mu {res.best.peak_mu_upper:.4f} (grid max "
        f"{np.max(res.best.mu_upper):.4f}), iterate {res.best_index} of "
        f"{len(res.iterations) - 1} K steps, K order {res.K.nstates}, {ours:.2f} s"
    )
    theirs = _in_child(_dkpy_distillation_worker, (iterations,))
    if "error" in theirs:
        print(f"   dkpy DkIterAutoOrder: unavailable ({theirs['error']})")
        return
    import control as ct

    K = ct.ss(*theirs["K"])
    check = mussv(lft_lower(prob.P, K), prob.rp_blocks, DV_OMEGA)
    print(
        f"   dkpy DkIterAutoOrder: peak mu {theirs['mu']:.4f} (its LMI bisection), our mussv on "
        f"its controller {check.peak_upper:.4f} (grid max {np.max(check.upper):.4f}), "
        f"{theirs['iterations']} iterations, K order {K.nstates}, {theirs['seconds']:.2f} s"
    )
    print(
        f"   ratio ours / dkpy: mu {res.best.peak_mu_upper / check.peak_upper:.4f}, "
        f"time {ours / theirs['seconds']:.2f}\n"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=60, help="grid points of the comparison")
    parser.add_argument("--iterations", type=int, default=3, help="D-K steps of the comparison")
    parser.add_argument("--dv-iterations", type=int, default=3,
                        help="D-K steps on the distillation column")
    args = parser.parse_args()
    _distillation(args.dv_iterations)
    _aircraft_row(args.dv_iterations)
    prob = robust_problem(1)

    results = {}
    for method, iters in (("dk", 10), ("dgk", DGK_MAX_ITER)):
        print(f"1{'a' if method == 'dk' else 'b'}. robustctl musyn(method={method!r}), SCARA "
              "joint 1 as posed (mu_synthesis section settings)")
        res, secs = _ours(prob.blocks, np.logspace(-2, 4, 90), iters, method=method)
        results[method] = res
        steps = res.timings()
        print(res.summary())
        print(
            f"   wall time {secs:.2f} s (target < 60 s): synthesis {steps['synthesis']:.2f} s, "
            f"mu {steps['mu']:.2f} s, fitting {steps['fit']:.2f} s, other "
            f"{secs - sum(steps.values()):.2f} s\n"
        )
    res = results["dk"]

    omega = np.logspace(-2, 4, args.points)
    order = max(max(it.dscale_orders, default=0) for it in res.iterations)
    print(
        f"\n2. complex version, {args.points} frequencies, {args.iterations} D-K steps, "
        f"D-scale order {order}"
    )
    cres, csecs = _ours(
        prob.blocks.complexified(), omega, args.iterations, fit_order=order, tol=1e-12
    )
    print(
        f"   robustctl: final peak complex mu {np.max(cres.best.mu_upper):.4f} on the grid, "
        f"{cres.best.peak_mu_upper:.4f} refined between grid points (iterate "
        f"{cres.best_index}), {csecs:.2f} s"
    )
    theirs = _dkpy(args.points, args.iterations, order)
    if "error" in theirs:
        print(f"   dkpy: failed after {theirs['seconds']:.1f} s: {theirs['error']}")
        return
    grid_peak, refined = _complex_peak(theirs["K"], omega)
    print(
        f"   dkpy:      final peak complex mu {theirs['mu']:.4f} on the grid (its LMI "
        f"bisection); our mussv on its controller: {grid_peak:.4f} on the grid, "
        f"{refined:.4f} refined; {theirs['seconds']:.2f} s"
    )
    print(f"   time ratio dkpy / robustctl = {theirs['seconds'] / csecs:.1f}")


if __name__ == "__main__":
    main()
