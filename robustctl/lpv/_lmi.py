"""Shared LMI plumbing: common state scaling, symmetric blocks, solving and status handling."""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .._backends import cvxpy_solver, require
from ..errors import DimensionError, InfeasibleError, SolverError
from .gridded import GriddedSystem
from .polytope import PolytopicSystem

__all__ = [
    "SolveInfo", "brl_residual", "check_polytope", "common_scaling", "cvx", "max_eig", "solve",
    "sym",
]

_OK = ("optimal", "optimal_inaccurate")
_INFEASIBLE = ("infeasible", "infeasible_inaccurate")


@dataclass(frozen=True)
class SolveInfo:
    """Status and timing of one SDP solve."""

    status: str
    value: float
    seconds: float


def cvx(solver: str):
    """The cvxpy module and the checked solver name (:func:`robustctl._backends.cvxpy_solver`:
    ``InvalidOptionError`` for a name cvxpy does not know, ``BackendMissing`` when absent)."""
    name = cvxpy_solver(solver)
    return require("cvxpy", "LPV LMIs"), name


def check_polytope(psys, argname: str = "psys") -> PolytopicSystem | GriddedSystem:
    """``psys`` if it is an LPV model (a PolytopicSystem or a GriddedSystem), else a typed error."""
    if not isinstance(psys, PolytopicSystem | GriddedSystem):
        raise DimensionError(
            f"{argname} must be a robustctl.lpv.PolytopicSystem or GriddedSystem, got "
            f"{type(psys).__name__}; build one with PolytopicSystem(vertices, params, names) "
            "or GriddedSystem(axes, systems)"
        )
    return psys


# Sweeps of the balancing iteration, and the per-sweep change (factor) that counts as converged.
_BALANCE_SWEEPS = 200
_BALANCE_TOL = 1e-3


def common_scaling(mats: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> np.ndarray:
    """Diagonal state scaling ``t`` (``x = diag(t) x_scaled``) shared by all vertices.

    Balances the system matrix ``[[A, B], [C, 0]]`` of the entrywise maxima of the vertices'
    ``|A_i|, |B_i|, |C_i|`` (one similarity for all vertices, so the polytope stays affine; γ is
    unchanged): state i gets ``t_i`` making the 2-norm of its row ``(A_i,≠i, B_i)`` equal to that
    of its column ``(A_≠i,i, C_i)``, iterated to convergence (Osborne's balancing, extended to
    B and C) and rounded to powers of 2 (exact in floating point). SLICOT TB01ID, used before,
    stops far from balance on sparse plants whose states carry scalings of 1e±4 (mixed units),
    and the SDPs then stall or return a wrong γ.
    """
    if not mats or mats[0][0].size == 0:
        return np.ones(0 if not mats else mats[0][0].shape[0])
    A, B, C = (np.max(np.abs(np.stack([m[k] for m in mats])), axis=0) for k in range(3))
    off = A - np.diag(np.diag(A))
    logt = np.zeros(A.shape[0])
    for _ in range(_BALANCE_SWEEPS):
        t = np.exp(logt)
        row = np.hypot(np.linalg.norm(off * t[None, :] / t[:, None], axis=1),
                       np.linalg.norm(B / t[:, None], axis=1))
        col = np.hypot(np.linalg.norm(off * t[None, :] / t[:, None], axis=0),
                       np.linalg.norm(C * t[None, :], axis=0))
        step = np.where((row > 0) & (col > 0), 0.5 * np.log(np.where(row > 0, row, 1.0)
                                                         / np.where(col > 0, col, 1.0)), 0.0)
        logt += step
        if np.max(np.abs(step)) < _BALANCE_TOL:
            break
    return 2.0 ** np.round(logt / np.log(2.0))


def sym(expr):
    """Symmetrised cvxpy expression (cvxpy's PSD constraints need structural symmetry)."""
    return (expr + expr.T) / 2


# Solver settings tried in turn. Near the γ optimum the SDPs are ill-conditioned (the SCARA loop
# spans 1e-3 .. 2e3 rad/s); when an interior-point solver stalls at its default 1e-8 tolerances
# the solve is repeated with a larger KKT regularisation (the SCARA vertex LMIs are nearly
# duplicates of each other, which makes Clarabel's first factorisation fail at the default 1e-8)
# and then looser tolerances, still far below the 1e-3 that γ is quoted to.
_SETTINGS = {
    "CLARABEL": (
        {},
        {"static_regularization_constant": 1e-7},
        {"static_regularization_constant": 1e-6, "tol_gap_abs": 1e-7, "tol_gap_rel": 1e-7,
         "tol_feas": 1e-7},
    ),
    "SCS": ({"eps_abs": 1e-7, "eps_rel": 1e-7, "max_iters": 200_000},),
}


def solve(problem, solver: str, what: str) -> SolveInfo:
    """Solve a cvxpy problem; raise ``InfeasibleError``/``SolverError`` on bad statuses."""
    cp = require("cvxpy", "LPV LMIs")
    t0 = time.perf_counter()
    for k, opts in enumerate(_SETTINGS.get(solver, ({},))):
        try:
            with warnings.catch_warnings():
                # cvxpy warns "Solution may be inaccurate" for an *_inaccurate status; the status
                # is checked below (accepted or raised as SolverError), so the warning would only
                # repeat it to the user's terminal.
                warnings.filterwarnings("ignore", message="Solution may be inaccurate",
                                        category=UserWarning)
                problem.solve(solver=solver, **opts)
            break
        except cp.error.SolverError as exc:
            if k + 1 == len(_SETTINGS.get(solver, ({},))):
                raise SolverError(f"{solver} failed on the {what} SDP: {exc}") from exc
    dt = time.perf_counter() - t0
    status = str(problem.status)
    if status in _INFEASIBLE:
        raise InfeasibleError(f"the {what} LMIs are infeasible ({solver} status {status!r})",
                              status=status)
    if status not in _OK:
        raise SolverError(f"{solver} returned status {status!r} on the {what} SDP; try another "
                          "solver (solver='SCS') or rescale the plant")
    value = problem.value if problem.value is not None else float("nan")
    return SolveInfo(status, float(value), dt)


def max_eig(M: np.ndarray) -> float:
    """Largest eigenvalue of the symmetric part of ``M`` (``-inf`` for an empty matrix)."""
    if M.size == 0:
        return -np.inf
    return float(np.linalg.eigvalsh((M + M.T) / 2)[-1])


def brl_residual(A, B, C, D, X: np.ndarray, gamma: float, dX: np.ndarray | None = None) -> float:
    """Largest eigenvalue of the bounded-real LMI of ``(A, B, C, D)`` at ``X`` and γ, relative to γ.

    The BRL is evaluated in the coordinates where the Lyapunov matrix is I (``X = L Lᵀ``, system
    ``(Lᵀ A L⁻ᵀ, Lᵀ B, C L⁻ᵀ, D)``), an exact congruence; there every direction is on the scale
    of γ, and a positive eigenvalue δ means γ is violated by about δ. A residual relative to the
    largest entry of the raw matrix (1e4 times γ with fast actuator poles, slow weight poles)
    hid violations of a few percent. ``inf`` when ``X`` is not positive definite. ``dX`` adds
    the derivative term ``Ẋ`` of a parameter-dependent X to the (1, 1) block.
    """
    try:
        L = np.linalg.cholesky((X + X.T) / 2)
    except np.linalg.LinAlgError:
        return np.inf
    A = L.T @ sla.solve_triangular(L, A.T, lower=True).T
    B, C = L.T @ B, sla.solve_triangular(L, C.T, lower=True).T
    dXt = 0.0 if dX is None else sla.solve_triangular(
        L, sla.solve_triangular(L, (dX + dX.T) / 2, lower=True).T, lower=True)
    M = np.block([[A + A.T + dXt, B, C.T],
                  [B.T, -gamma * np.eye(B.shape[1]), D.T],
                  [C, D, -gamma * np.eye(C.shape[0])]])
    return float(np.linalg.eigvalsh((M + M.T) / 2)[-1]) / gamma
