"""Benchmark: μ sweeps of the Bosch SCARA H∞ loop and of a 16-block mixed structure.

SCARA (``--case scara``). Ours: ``robustctl.mu.mussv`` (vectorised D,G upper bound, lower bound,
peak refinement). Baseline (written here): at each frequency, the mixed D,G upper bound as an LMI
in cvxpy + Clarabel, ``Mᴴ D M + j(G M − Mᴴ G) − β² D ≼ s I`` minimised in s, with bisection on β²
(compiled once per frequency, β² a parameter). If dkpy is installed, its LMI μ bound
(``SsvLmiBisection``, one thread) is timed on the complex version of the same problem, beside ours
on that version.

Many blocks (``--case many``): 14 real scalars + 2 complex 2×2 full blocks (see
:func:`many_block_problem`) over 300 frequencies. Ours against the code of the base commit
(``--base``, run from ``git archive`` in a subprocess, same machine, same moment); the gap at the
peak before and after :func:`robustctl.mu.mu_branch_and_bound`, for this structure and for its
real-only part (the 14 real scalars alone); dkpy's complex-only LMI bound on the complexified
structure (real scalars as complex ones: a different, larger quantity) on a subset of frequencies.

Run: python bench/mu.py [--case all|scara|many] [--points 500] [--baseline-points 500]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cvxpy as cp
import numpy as np

from robustctl import system_response
from robustctl.mu import mussv
from robustctl.uncertain import BlockStructure


def problem():
    """(N, RP block structure, description): the SCARA H∞ closed loop, or a stand-in."""
    try:
        from robustctl.lft import lft_lower
        from robustctl_plants.bosch_scara.problems import robust_hinf_design, robust_problem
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


def many_block_problem(seed: int = 0):
    """(M(s), blocks): 16 blocks, 14 real scalars + 2 complex 2×2 full blocks, 18×18 M.

    A documented construction of aircraft size (not a published model): eight states in four
    modes of a rigid aircraft (phugoid 0.08 rad/s ζ 0.06, short period 3 rad/s ζ 0.5, Dutch roll
    2.2 rad/s ζ 0.12, a roll/spiral pair 1.5 rad/s ζ 0.7) mixed by a seeded random similarity;
    14 real parameters enter A through rank-one terms (uncertain stability derivatives,
    ``A + Σ δ_i b_i c_iᵀ``); the two full blocks are an input-multiplicative uncertainty on two
    actuators and an output one on two sensors. M is scaled so that max σ̄(M(jω)) = 1 on the
    bench grid.
    """
    import control

    rng = np.random.default_rng(seed)
    modes = [(0.08, 0.06), (3.0, 0.5), (2.2, 0.12), (1.5, 0.7)]
    A0 = np.zeros((8, 8))
    for i, (wn, zeta) in enumerate(modes):
        A0[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[0.0, 1.0], [-(wn**2), -2 * zeta * wn]]
    T = np.eye(8) + 0.3 * rng.normal(size=(8, 8))
    A = T @ A0 @ np.linalg.inv(T)
    Bd, Cd = 0.4 * rng.normal(size=(8, 14)), rng.normal(size=(14, 8))
    Bu, Cy = rng.normal(size=(8, 2)), rng.normal(size=(2, 8))
    B = np.hstack([Bd, Bu, 0.5 * Bu])
    C = np.vstack([Cd, 0.5 * Cy, Cy])
    D = np.zeros((18, 18))
    D[14:16, 16:18] = 0.3 * np.eye(2)
    sys_ = control.ss(A, B, C, D)
    peak = np.linalg.norm(system_response(sys_, many_block_grid()), ord=2, axis=(1, 2)).max()
    blocks = BlockStructure([("real", 1)] * 14 + [("full", 2, 2), ("full", 2, 2)])
    return sys_ * (1.0 / peak), blocks


def many_block_grid(points: int = 300) -> np.ndarray:
    return np.logspace(-2, 2, points)


def _time_sweep(points: int) -> dict:
    """The 16-block sweep with the robustctl on the path (this one, or the base commit's)."""
    N, blocks = many_block_problem()
    omega = many_block_grid(points)
    mussv(N, blocks, omega[:4])  # warm-up
    t0 = time.perf_counter()
    r = mussv(N, blocks, omega)
    return {
        "time": time.perf_counter() - t0,
        "peak_upper": r.peak_upper,
        "peak_lower": r.peak_lower,
        "omega_peak": r.omega_peak,
        "upper": r.upper.tolist(),
    }


def _base_sweep(base: str, points: int) -> dict:
    """:func:`_time_sweep` with the robustctl of commit ``base`` (git archive, subprocess)."""
    root = Path(__file__).resolve().parent.parent
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(
            ["git", "-C", str(root), "archive", base, "robustctl"], capture_output=True, check=True
        )
        subprocess.run(["tar", "-x", "-C", tmp], input=archive.stdout, check=True)
        out = subprocess.run(
            [sys.executable, __file__, "--sweep-json", str(points)],
            capture_output=True,
            text=True,
            check=True,
            env=os.environ | {"PYTHONPATH": tmp, "OPENBLAS_NUM_THREADS": "1"},
        )
    return json.loads(out.stdout.strip().splitlines()[-1])


def _bnb_row(label, M, blocks, max_boxes):
    from robustctl.mu import mu_branch_and_bound  # not in the base commit's robustctl

    t0 = time.perf_counter()
    r = mu_branch_and_bound(M, blocks, tol=1e-3, max_boxes=max_boxes)
    dt = time.perf_counter() - t0
    print(
        f"  {label}: before [{r.initial_lower:.6g}, {r.initial_upper:.6g}] gap "
        f"{100 * r.initial_gap:.3g} %; after BnB [{r.lower:.6g}, {r.upper:.6g}] gap "
        f"{100 * r.gap:.3g} % ({r.boxes} boxes, {r.levels} levels, {r.stop_reason}, {dt:.1f} s)"
    )


def many_blocks(points: int, base: str, dkpy_points: int, max_boxes: int) -> None:
    N, blocks = many_block_problem()
    print(f"\n16-block problem (14 real scalars, 2 full 2×2): {points} frequencies")
    ours = _time_sweep(points)
    old = _base_sweep(base, points)
    rel = (np.array(ours["upper"]) - old["upper"]) / np.array(old["upper"])
    peak_rel = ours["peak_upper"] / old["peak_upper"] - 1
    print(
        f"  sweep: ours {ours['time']:.2f} s, base {base} {old['time']:.2f} s "
        f"(ratio {old['time'] / ours['time']:.2f}x); peak upper ours {ours['peak_upper']:.6g} "
        f"base {old['peak_upper']:.6g} (ours/base − 1: {peak_rel:+.2e});"
        f" pointwise upper (ours − base)/base: max {rel.max():+.2e}, min {rel.min():+.2e}, "
        f"mean {rel.mean():+.2e}"
    )
    w_peak = ours["omega_peak"]
    gap = (ours["peak_upper"] - ours["peak_lower"]) / ours["peak_upper"]
    print(
        f"  peak: μ ∈ [{ours['peak_lower']:.6g}, {ours['peak_upper']:.6g}] "
        f"(gap {100 * gap:.3g} %) at {w_peak:.4g} rad/s"
    )
    Mp = system_response(N, np.array([w_peak]))[0]
    _bnb_row("16 blocks at the peak", Mp, blocks, max_boxes)
    real = BlockStructure([("real", 1)] * 14)
    sub = N[:14, :14]
    rr = mussv(sub, real, many_block_grid(points))
    print(f"  real-only part (14 real scalars, M[:14, :14]): sweep {rr.summary()}")
    _bnb_row(
        "real-only at its peak",
        system_response(sub, np.array([rr.omega_peak]))[0],
        real,
        max_boxes,
    )
    gaps = (rr.upper - rr.lower) / np.maximum(rr.upper, 1e-300)
    k = int(np.argmax(gaps))
    print(
        f"  real-only part: largest pointwise sweep gap {100 * gaps[k]:.3g} % at "
        f"{rr.omega[k]:.4g} rad/s (the sweep's lower bound is not polished off the peak)"
    )
    _bnb_row(
        "real-only there",
        system_response(sub, rr.omega[k : k + 1])[0],
        real,
        max_boxes,
    )
    if dkpy_points < 1:
        print("  dkpy comparison: skipped (--dkpy-points 0)")
        return
    try:
        import dkpy
    except ImportError:
        print("  dkpy not installed: skipped")
        return
    cblocks = blocks.complexified()
    omega = many_block_grid(points)
    idx = np.unique(np.linspace(0, points - 1, dkpy_points).round().astype(int))
    t0 = time.perf_counter()
    oc = mussv(N, cblocks, omega[idx], refine=False)
    t_oc = time.perf_counter() - t0
    dk_blocks = [dkpy.ComplexFullBlock(b.rows, b.cols) for b in cblocks]
    t0 = time.perf_counter()
    mu_dk, *_ = dkpy.SsvLmiBisection(n_jobs=None).compute_ssv(
        np.moveaxis(system_response(N, omega[idx]), 0, -1), dk_blocks
    )
    t_dk = time.perf_counter() - t0
    relc = np.abs(oc.upper - mu_dk) / np.maximum(mu_dk, 1e-12)
    print(
        f"  complexified (dkpy has complex blocks only), {idx.size} frequencies: ours "
        f"{t_oc:.2f} s, dkpy SsvLmiBisection {t_dk:.2f} s (ratio {t_dk / t_oc:.1f}x); largest "
        f"ours {oc.upper.max():.6g} (lower bound {oc.lower.max():.6g}), dkpy {np.max(mu_dk):.6g};"
        f" largest relative difference of the upper bounds {relc.max():.2e}"
    )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=("all", "scara", "many"), default="all")
    ap.add_argument("--points", type=int, default=None, help="500 (SCARA), 300 (many blocks)")
    ap.add_argument("--baseline-points", type=int, default=None, help="baseline on a subset")
    ap.add_argument("--base", default="d8609fd", help="commit of the old code (many blocks)")
    ap.add_argument("--dkpy-points", type=int, default=3, help="dkpy: ~30 s per frequency here")
    ap.add_argument("--max-boxes", type=int, default=256)
    ap.add_argument("--sweep-json", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.sweep_json is not None:
        print(json.dumps(_time_sweep(args.sweep_json)))
        return
    if args.case in ("all", "scara"):
        scara(args.points or 500, args.baseline_points)
    if args.case in ("all", "many"):
        many_blocks(args.points or 300, args.base, args.dkpy_points, args.max_boxes)


def scara(points: int, baseline_points: int | None) -> None:
    N, blocks, what = problem()
    omega = np.logspace(-2, 3, points)
    print(f"problem: {what}; {points} frequencies, blocks {blocks!r}")

    mussv(N, blocks, omega[:8])  # warm-up: imports, BLAS thread controller
    t0 = time.perf_counter()
    ours = mussv(N, blocks, omega)
    t_ours = time.perf_counter() - t0
    print(
        f"ours (mussv, upper + lower + peak refinement): {t_ours:.3f} s; peak μ ∈ "
        f"[{ours.peak_lower:.6g}, {ours.peak_upper:.6g}] at {ours.omega_peak:.4g} rad/s"
    )

    n_base = points if baseline_points is None else baseline_points
    idx = np.unique(np.linspace(0, points - 1, n_base).round().astype(int))
    resp = system_response(N, omega[idx])
    t0 = time.perf_counter()
    base = np.array([lmi_bound(M, blocks) * np.linalg.norm(M, 2) for M in resp])
    t_base = (time.perf_counter() - t0) * points / idx.size
    rel = np.abs(ours.upper[idx] - base) / np.maximum(base, 1e-12)
    note = "" if idx.size == points else f" (timed on {idx.size} points, scaled)"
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
