"""Reference μ upper bound: the same D,G bound solved as LMIs through cvxpy (``method="lmi"``).

For a trial level β² the bound holds when there are D (commuting with Δ, positive semidefinite,
the last block's scale normalised to trace = its size) and G (Hermitian on the real blocks) with

    Mᴴ D_c M + j (G M − Mᴴ Gᴴ) − β² D_r ≼ s I,   s ≤ 0.

``s*(β²)`` (minimised) is non-increasing in β², so the least feasible β² is found by bisection; the
problem is compiled once with β² as a cvxpy parameter and re-solved at each level.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .._backends import cvxpy_solver, require
from ..errors import SolverError
from ..uncertain import BlockStructure

__all__ = ["LmiUpper", "lmi_upper_bound"]

# Box on the scalings of a normalised M (σ̄ = 1): keeps the conic problems well scaled.
_BOUND = 1e4


@dataclass(frozen=True)
class LmiUpper:
    """μ upper bound from the LMI route with its certificate ``D_c``, ``D_r``, ``G``."""

    upper: float
    D: np.ndarray  # D_c, on M's rows
    D_right: np.ndarray  # D_r, on M's columns
    G: np.ndarray  # (Σrows × Σcols), zero outside the real blocks
    solves: int


def _problem(cp, M: np.ndarray, blocks: BlockStructure):
    nr, nc = blocks.delta_shape
    rows_c, rows_r, g_parts = [], [], []
    last_trace = None
    for i, b in enumerate(blocks):
        if b.is_scalar:
            d = _hermitian_var(cp, b.rows)
            dc = dr = d
            cons = [d >> 0] if b.rows > 1 else [d >= 0]
        else:
            d = cp.Variable(nonneg=True)
            dc, dr = d * np.eye(b.cols), d * np.eye(b.rows)
            cons = []
        if i == len(blocks) - 1:
            last_trace = cp.real(cp.trace(dc)) == b.cols
        rows_c.append((dc, b.cols, cons))
        rows_r.append((dr, b.rows))
        g_parts.append(_hermitian_var(cp, b.rows) if b.kind == "real" else None)
    dc_full = _blockdiag(cp, [(x, n, n) for x, n, _ in rows_c])
    dr_full = _blockdiag(cp, [(x, n, n) for x, n in rows_r])
    constraints = [c for _, _, cs in rows_c for c in cs] + [last_trace]
    beta2 = cp.Parameter(nonneg=True)
    s = cp.Variable()
    lhs = M.conj().T @ dc_full @ M - beta2 * dr_full
    if blocks.has_real:
        parts = []
        for b, g in zip(blocks, g_parts, strict=True):
            parts.append(
                (g if g is not None else cp.Constant(np.zeros((b.rows, b.cols))), b.rows, b.cols)
            )
        g_full = _blockdiag(cp, parts)
        lhs = lhs + 1j * (g_full @ M - M.conj().T @ g_full.H)
    else:
        g_full = None
    lhs = 0.5 * (lhs + lhs.H)
    constraints.append(lhs << s * np.eye(nr))
    # Bounding the scalings keeps the problem bounded when the level is strictly feasible.
    for x, n, _ in rows_c:
        constraints.append(cp.real(cp.trace(x)) <= _BOUND * n)
    for g in g_parts:
        if g is not None:
            n = g.shape[0]
            constraints += (
                [g << _BOUND * np.eye(n), g >> -_BOUND * np.eye(n)]
                if n > 1
                else [cp.abs(g) <= _BOUND]
            )
    # Clipping s keeps the problem bounded when the level is strictly feasible (only the sign of s
    # matters).
    s_floor = float(np.linalg.norm(M, 2)) ** 2 + 1e-300
    constraints.append(s >= -s_floor)
    prob = cp.Problem(cp.Minimize(s), constraints)
    return prob, beta2, s, (dc_full, dr_full, g_full), nc


def _hermitian_var(cp, n: int):
    # A 1 × 1 Hermitian matrix is real, and cvxpy's complex canonicalisation of one warns.
    return cp.Variable((n, n), hermitian=True) if n > 1 else cp.Variable((1, 1))


def _blockdiag(cp, parts):
    k = len(parts)
    rows = []
    for i, (x, r, _) in enumerate(parts):
        row = []
        for j, (_, _, cj) in enumerate(parts):
            row.append(x if i == j else cp.Constant(np.zeros((r, cj))))
        rows.append(row)
    return cp.bmat(rows) if k > 1 else parts[0][0]


# Clarabel sometimes stops with "insufficient progress" on these small SDPs when the optimal
# scalings sit on their box (a decoupled block); without equilibration, or with more
# regularisation, it finishes. Only the sign of s is used, so an "inaccurate" finish is acceptable.
_RETRIES = {
    "CLARABEL": ({"equilibrate_enable": False}, {"static_regularization_constant": 1e-7}),
}


def _solve(cp, prob, name: str, level: float) -> None:
    errors = []
    attempts = [(name, {})] + [(name, o) for o in _RETRIES.get(name, ())]
    if name != "SCS" and "SCS" in cp.installed_solvers():
        # last resort: SCS at tight tolerances (only the sign of s is used)
        attempts.append(("SCS", {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iters": 200000}))
    for solver, opts in attempts:
        try:
            with warnings.catch_warnings():
                # an *_inaccurate finish is acceptable here (see above); cvxpy's warning about it
                # would only reach the user's terminal
                warnings.filterwarnings("ignore", message="Solution may be inaccurate",
                                        category=UserWarning)
                prob.solve(solver=solver, **opts)
            return
        except cp.error.SolverError as exc:
            errors.append(f"{solver} {opts or 'defaults'}: {exc}")
    raise SolverError(
        f"LMI μ bound failed at β²={level:g} ({'; '.join(errors)}); try method='fast'"
    )


def lmi_upper_bound(
    M: np.ndarray,
    blocks: BlockStructure,
    *,
    solver: str = "CLARABEL",
    rtol: float = 1e-7,
) -> LmiUpper:
    """μ upper bound of one matrix by bisection on LMIs (the reference for the fast route).

    Examples
    --------
    >>> import numpy as np
    >>> from robustctl.uncertain import BlockStructure
    >>> r = lmi_upper_bound(np.array([[2, 2], [-1, -1]]), BlockStructure([("complex", 1)] * 2))
    >>> round(r.upper, 4)
    3.0
    """
    cp = require("cvxpy", "the LMI μ upper bound")
    name = cvxpy_solver(solver)
    M = np.asarray(M, dtype=complex)
    norm = float(np.linalg.norm(M, 2))
    if norm == 0.0:
        zero = np.zeros(blocks.delta_shape, complex)
        return LmiUpper(0.0, np.eye(blocks.m_shape[0]), np.eye(blocks.m_shape[1]), zero, 0)
    M = M / norm
    prob, beta2, s, (dc, dr, g), _ = _problem(cp, M, blocks)
    hi = float(np.linalg.norm(M, 2)) ** 2 * (1.0 + 1e-9) + 1e-300
    lo, solves, best = 0.0, 0, None

    def feasible(level: float) -> bool:
        nonlocal solves, best
        beta2.value = level
        _solve(cp, prob, name, level)
        solves += 1
        if prob.status not in ("optimal", "optimal_inaccurate"):
            raise SolverError(
                f"LMI μ bound: solver {name} returned status {prob.status!r} at β²={level:g}"
            )
        ok = s.value <= 1e-9 * max(level, 1e-300)
        if ok:
            best = (level, dc.value, dr.value, None if g is None else g.value)
        return ok

    if not feasible(hi):
        raise SolverError(f"LMI μ bound: the level σ̄(M)² = {hi:g} is not feasible (solver {name})")
    if blocks.has_real and feasible(0.0):
        hi = 0.0
    while hi - lo > rtol * hi and hi > 0:
        mid = 0.5 * (lo + hi)
        if feasible(mid):
            hi = mid
        else:
            lo = mid
    _, dcv, drv, gv = best
    gv = np.zeros((blocks.delta_shape[0], blocks.delta_shape[1]), complex) if gv is None else gv
    return LmiUpper(
        upper=norm * float(np.sqrt(hi)),
        D=np.asarray(dcv),
        D_right=np.asarray(drv),
        G=gv * norm,
        solves=solves,
    )
