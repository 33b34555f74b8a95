"""Benchmark: robust-performance μ of the Bosch SCARA H∞ loop over 500 frequencies.

Ours: ``robustctl.mu.mussv`` (vectorised D,G upper bound, lower bound, peak refinement).
Baseline (written here): at each frequency, the mixed D,G upper bound as an LMI in cvxpy + Clarabel,
``Mᴴ D M + j(G M − Mᴴ G) − β² D ≼ s I`` minimised in s, with bisection on β² (compiled once per
frequency, β² a parameter). If dkpy is installed, its LMI μ bound (``SsvLmiBisection``, one
thread) is timed on the complex version of the same problem, beside ours on that version.

Run: python bench/mu.py [--points 500] [--baseline-points 500]
"""

from __future__ import annotations

import argparse
import time

import cvxpy as cp
import numpy as np

from robustctl import system_response
from robustctl.mu import mussv
from robustctl.uncertain import BlockStructure


def problem():
    """(N, RP block structure, description): the SCARA H∞ closed loop, or a stand-in."""
    try:
        from plants.bosch_scara.problems import robust_hinf_design, robust_problem
        from robustctl.lft import lft_lower
    except ImportError as exc:  # pragma: no cover - only without the SCARA problem
        import control

        rng = np.random.default_rng(0)
        A = -np.diag(np.linspace(0.5, 50, 8)) + 0.5 * rng.normal(size=(8, 8))
        N = control.ss(
            A, rng.normal(size=(8, 4)), rng.normal(size=(4, 8)), 0.1 * rng.normal(size=(4, 4))
        )
        blocks = BlockStructure([("real", 1), ("real", 1), ("full", 2, 2)])
        return N, blocks, f"random 4×4 mixed problem (SCARA problem unavailable: {exc})"
    prob = robust_problem(1)
    N = lft_lower(prob.P, robust_hinf_design(1).K)
    blocks = prob.blocks.with_performance(*prob.perf_shape)
    return N, blocks, "Bosch SCARA joint 1, H∞ design of thesis §4.6.2: Δe = diag(δ_J, δ_F, Δp 2×2)"


def lmi_bound(M: np.ndarray, blocks: BlockStructure, rtol: float = 1e-5) -> float:
    """Baseline: the mixed D,G μ upper bound of one matrix by LMI bisection (unrepeated scalars)."""
    if any(b.is_scalar and b.rows > 1 for b in blocks):
        raise ValueError("the baseline handles unrepeated scalar blocks and full blocks only")
    M = M / np.linalg.norm(M, 2)
    nr = blocks.delta_shape[0]
    d_parts, g_parts, cons = [], [], []
    for i, b in enumerate(blocks):
        last = i == len(blocks) - 1
        d = cp.Constant(1.0) if last else cp.Variable(nonneg=True)
        d_parts.append((d, b))
        if b.kind == "real":
            g = cp.Variable()
            g_parts.append((g, b))
            cons += [cp.abs(g) <= 1e4]
        else:
            g_parts.append((None, b))
        if not last:
            cons += [d <= 1e4]

    def diag(parts, rows_of, cols_of):
        out = []
        for i, (x, b) in enumerate(parts):
            row = []
            for j, (_, bj) in enumerate(parts):
                r, c = rows_of(b), cols_of(bj)
                row.append(x * np.eye(r) if i == j and x is not None else np.zeros((r, c)))
            out.append(row)
        return cp.bmat(out)

    def cols(b):
        return b.cols

    def rows(b):
        return b.rows

    dc, dr = diag(d_parts, cols, cols), diag(d_parts, rows, rows)
    beta2 = cp.Parameter(nonneg=True)
    s = cp.Variable()
    lhs = M.conj().T @ dc @ M - beta2 * dr
    if blocks.has_real:
        g = diag(g_parts, rows, cols)  # Σrows × Σcols, nonzero on the (scalar) real blocks
        lhs = lhs + 1j * (g @ M - M.conj().T @ g)
    lhs = 0.5 * (lhs + lhs.H)
    prob = cp.Problem(cp.Minimize(s), [*cons, lhs << s * np.eye(nr), s >= -1.0])
    lo, hi = 0.0, 1.0 + 1e-9

    def feasible(level):
        beta2.value = level
        try:
            prob.solve(solver="CLARABEL")
        except cp.error.SolverError:
            prob.solve(solver="CLARABEL", equilibrate_enable=False)
        return s.value <= 1e-9

    if blocks.has_real and feasible(0.0):
        return 0.0
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if feasible(mid):
            hi = mid
        else:
            lo = mid
    return float(np.sqrt(hi))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=500)
    ap.add_argument("--baseline-points", type=int, default=None, help="baseline on a subset")
    args = ap.parse_args(argv)
    N, blocks, what = problem()
    omega = np.logspace(-2, 3, args.points)
    print(f"problem: {what}; {args.points} frequencies, blocks {blocks!r}")

    mussv(N, blocks, omega[:8])  # warm-up: imports, BLAS thread controller
    t0 = time.perf_counter()
    ours = mussv(N, blocks, omega)
    t_ours = time.perf_counter() - t0
    print(
        f"ours (mussv, upper + lower + peak refinement): {t_ours:.3f} s; peak μ ∈ "
        f"[{ours.peak_lower:.6g}, {ours.peak_upper:.6g}] at {ours.omega_peak:.4g} rad/s"
    )

    n_base = args.points if args.baseline_points is None else args.baseline_points
    idx = np.unique(np.linspace(0, args.points - 1, n_base).round().astype(int))
    resp = system_response(N, omega[idx])
    t0 = time.perf_counter()
    base = np.array([lmi_bound(M, blocks) * np.linalg.norm(M, 2) for M in resp])
    t_base = (time.perf_counter() - t0) * args.points / idx.size
    rel = np.abs(ours.upper[idx] - base) / np.maximum(base, 1e-12)
    note = "" if idx.size == args.points else f" (timed on {idx.size} points, scaled)"
    print(f"baseline (cvxpy + Clarabel LMI per frequency): {t_base:.2f} s{note}")
    print(
        f"ratio baseline/ours: {t_base / t_ours:.1f}x; largest relative difference of the upper "
        f"bounds: {rel.max():.2e} (ours - baseline, max {np.max(ours.upper[idx] - base):+.2e})"
    )

    try:
        import dkpy
    except ImportError:
        print("dkpy not installed: skipped")
        return
    cblocks = BlockStructure([b.spec() for b in blocks]).complexified()
    t0 = time.perf_counter()
    ours_c = mussv(N, cblocks, omega)
    t_oc = time.perf_counter() - t0
    dk_blocks = [dkpy.ComplexFullBlock(b.rows, b.cols) for b in cblocks]
    N_omega = np.moveaxis(system_response(N, omega), 0, -1)
    t0 = time.perf_counter()
    mu_dk, *_ = dkpy.SsvLmiBisection(n_jobs=None).compute_ssv(N_omega, dk_blocks)
    t_dk = time.perf_counter() - t0
    rel_c = np.abs(ours_c.upper - mu_dk) / np.maximum(mu_dk, 1e-12)
    print(
        f"complex version: ours {t_oc:.3f} s, dkpy SsvLmiBisection {t_dk:.2f} s "
        f"(ratio {t_dk / t_oc:.1f}x); peaks ours {ours_c.peak_upper:.6g}, "
        f"dkpy {np.max(mu_dk):.6g}; "
        f"largest relative difference {rel_c.max():.2e}"
    )


if __name__ == "__main__":
    main()
