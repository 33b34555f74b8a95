"""Shared LMI plumbing: common state scaling, symmetric blocks, solving and status handling."""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .._backends import cvxpy_solver, require
from ..errors import DimensionError, InfeasibleError, SolverError
from .polytope import PolytopicSystem

__all__ = ["SolveInfo", "check_polytope", "common_scaling", "cvx", "max_eig", "solve", "sym"]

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


def check_polytope(psys, argname: str = "psys") -> PolytopicSystem:
    if not isinstance(psys, PolytopicSystem):
        raise DimensionError(
            f"{argname} must be a robustctl.lpv.PolytopicSystem, got {type(psys).__name__}; "
            "build one with PolytopicSystem(vertices, params, names)"
        )
    return psys


def common_scaling(mats: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> np.ndarray:
    """Diagonal state scaling ``t`` (``x = diag(t) x_scaled``) shared by all vertices.

    The SCARA loop's matrices span ~1e-3 .. 6e4; SLICOT TB01ID balances the system matrix
    ``[[A, B], [C, 0]]`` of the entrywise maxima of the vertices' ``|A_i|, |B_i|, |C_i|`` (one
    similarity for all vertices, so the polytope stays affine; γ is unchanged), which evens the
    LMI entries that interior-point solvers are sensitive to.
    """
    if not mats or mats[0][0].size == 0:
        return np.ones(0 if not mats else mats[0][0].shape[0])
    A, B, C = (np.max(np.abs(np.stack([m[k] for m in mats])), axis=0) for k in range(3))
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    if m == 0 or p == 0:
        _, (scale, _) = sla.matrix_balance(A, permute=False, separate=True)
        return scale
    slycot = require("slycot", "balancing the LMI data (TB01ID)")
    *_, scale = slycot.tb01id(n, m, p, 10.0, A.copy(), B.copy(), C.copy(), job="A")
    return np.asarray(scale, dtype=float)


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
