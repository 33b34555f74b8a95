"""Quadratic H∞ performance of a polytopic system (thesis Eq. 101-102).

The polytope ``Co{S_1..S_r}`` has quadratic H∞ performance γ when one ``X > 0`` satisfies the
bounded real lemma at every vertex::

    [A_iᵀX + XA_i   XB_i   C_iᵀ ]
    [B_iᵀX          -γI    D_iᵀ ]  ≤ 0,   i = 1..r.
    [C_i            D_i    -γI  ]

By convexity the same X then works at every point of the polytope and bounds the L2 gain along
*every* parameter trajectory, however fast. γ enters linearly, so it is minimised directly in one
SDP (no bisection). For one vertex the optimum is the H∞ norm of that system.
"""

from __future__ import annotations

import numpy as np

from ..errors import DimensionError, InfeasibleError, SolverError
from ..stability import pole_stability
from ._lmi import check_polytope, common_scaling, cvx, solve, sym
from .polytope import PolytopicSystem

__all__ = ["quadratic_hinf"]

# Relative residual allowed when the returned X is checked against the vertex LMIs.
_VERIFY_RTOL = 1e-6


def _check_vertices_stable(psys: PolytopicSystem) -> None:
    for i, v in enumerate(psys.vertices):
        if v.nstates == 0:
            continue
        verdict = pole_stability(v.A)
        if not verdict.stable:
            raise InfeasibleError(
                f"vertex {i} (p = {psys.params[i].tolist()}) is not stable "
                f"({verdict.describe()}), so no quadratic H-infinity performance exists; "
                "stabilise the system first (close a loop) or check the vertex models",
                status=f"vertex {i} unstable",
            )


def _scaled(psys: PolytopicSystem) -> tuple[list[tuple[np.ndarray, ...]], np.ndarray]:
    t = common_scaling(
        [
            (
                np.asarray(v.A, dtype=float),
                np.asarray(v.B, dtype=float),
                np.asarray(v.C, dtype=float),
            )
            for v in psys.vertices
        ]
    )
    out = []
    for v in psys.vertices:
        A, B, C, D = (np.asarray(x, dtype=float) for x in (v.A, v.B, v.C, v.D))
        out.append(((A * t[None, :]) / t[:, None], B / t[:, None], C * t[None, :], D))
    return out, t


def quadratic_hinf(psys: PolytopicSystem, *, solver: str = "CLARABEL") -> tuple[float, np.ndarray]:
    """Quadratic H∞ performance γ of a polytopic system and its Lyapunov matrix X (Eq. 102).

    Parameters
    ----------
    psys : PolytopicSystem
        The polytope; every vertex must be stable.
    solver : str
        cvxpy conic solver with SDP support (``"CLARABEL"``, ``"SCS"``).

    Returns
    -------
    gamma : float
        The smallest γ for which one ``X ≥ 0`` satisfies the vertex LMIs; an upper bound on the
        L2 gain along every parameter trajectory and ``≥`` every frozen H∞ norm.
    X : ndarray
        The common Lyapunov matrix in the vertices' state coordinates.

    Raises
    ------
    InfeasibleError
        A vertex is unstable (named), or the vertices share no quadratic Lyapunov function.
    BackendMissing
        cvxpy or the solver is not installed (the message gives the ``pip`` command).
    InvalidOptionError
        ``solver`` is not a cvxpy solver name (the message lists the installed solvers).

    Examples
    --------
    >>> import control as ct
    >>> from robustctl.lpv import PolytopicSystem
    >>> g, X = quadratic_hinf(PolytopicSystem([ct.ss(-2.0, 1, 3, 0)], [[0.0]]))
    >>> round(g, 4)  # the H-infinity norm of 3/(s + 2)
    1.5
    """
    psys = check_polytope(psys)
    cp, name = cvx(solver)
    if psys.ninputs == 0 or psys.noutputs == 0:
        raise DimensionError(
            f"psys has {psys.ninputs} inputs and {psys.noutputs} outputs; the L2 gain needs both"
        )
    _check_vertices_stable(psys)
    mats, t = _scaled(psys)
    n, m, p = psys.nstates, psys.ninputs, psys.noutputs
    if n == 0:
        return max(float(np.linalg.norm(D, 2)) for *_, D in mats), np.zeros((0, 0))
    X = cp.Variable((n, n), symmetric=True)
    g = cp.Variable()
    cons = [X >> 0]
    for A, B, C, D in mats:
        M = cp.bmat([
            [A.T @ X + X @ A, X @ B, C.T],
            [B.T @ X, -g * np.eye(m), D.T],
            [C, D, -g * np.eye(p)],
        ])
        cons.append(sym(M) << 0)
    prob = cp.Problem(cp.Minimize(g), cons)
    try:
        solve(prob, name, "quadratic H-infinity performance")
    except (InfeasibleError, SolverError) as exc:
        # Without quadratic stability the γ-free SDP is only weakly infeasible (γ → ∞, X → 0)
        # and solvers stall; the homogeneous test below tells the two failures apart.
        if _quadratically_stable(cp, name, [A for A, *_ in mats]):
            raise
        raise InfeasibleError(
            f"the {psys.nvertices} vertices are each stable but share no quadratic Lyapunov "
            "function (no X >= I with A_i'X + X A_i <= -I); the polytope is not quadratically "
            "stable, so no bound holds for arbitrarily fast parameter variation",
            status=f"{getattr(exc, 'status', 'solver failure')}; not quadratically stable",
        ) from exc
    Xs, gamma = np.asarray(X.value), float(g.value)
    _verify(mats, Xs, gamma, name)
    return gamma, (Xs / t[:, None]) / t[None, :]


def _verify(mats, X: np.ndarray, gamma: float, name: str) -> None:
    """Reject a solver point that violates the vertex LMIs (it would misstate γ)."""
    for i, (A, B, C, D) in enumerate(mats):
        M = np.block([[A.T @ X + X @ A, X @ B, C.T],
                      [B.T @ X, -gamma * np.eye(B.shape[1]), D.T],
                      [C, D, -gamma * np.eye(C.shape[0])]])
        resid = float(np.linalg.eigvalsh((M + M.T) / 2)[-1]) / max(1.0, float(np.abs(M).max()))
        if resid > _VERIFY_RTOL or np.linalg.eigvalsh((X + X.T) / 2)[0] < 0:
            raise SolverError(
                f"{name}'s solution fails the a-posteriori check at vertex {i} (relative LMI "
                f"residual {resid:.3g}, allowed {_VERIFY_RTOL:g}); use solver='CLARABEL'"
            )


def _quadratically_stable(cp, name: str, As: list[np.ndarray]) -> bool:
    """Whether one ``X ≥ I`` has ``A_iᵀX + XA_i ≤ −I`` at all vertices (homogeneous: w.l.o.g.)."""
    n = As[0].shape[0]
    X = cp.Variable((n, n), symmetric=True)
    cons = [X >> np.eye(n)] + [sym(A.T @ X + X @ A) << -np.eye(n) for A in As]
    try:
        solve(cp.Problem(cp.Minimize(0), cons), name, "quadratic stability")
    except InfeasibleError:
        return False
    return True
