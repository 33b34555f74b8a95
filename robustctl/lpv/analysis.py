"""Quadratic H∞ performance of a polytopic system (thesis Eq. 101-102).

The polytope ``Co{S_1..S_r}`` has quadratic H∞ performance γ when one ``X > 0`` satisfies the
bounded real lemma at every vertex::

    [A_iᵀX + XA_i   XB_i   C_iᵀ ]
    [B_iᵀX          -γI    D_iᵀ ]  ≤ 0,   i = 1..r.
    [C_i            D_i    -γI  ]

By convexity the same X then works at every point of the polytope and bounds the L2 gain along
*every* parameter trajectory, however fast. γ enters linearly, so it is minimised directly in one
SDP (no bisection). For one vertex the optimum is the H∞ norm of that system. The SDP is solved
in the mean vertex's modal coordinates (when well conditioned) with a common diagonal scaling,
and its answer is accepted only after an a-posteriori check where X = I.
"""

from __future__ import annotations

import numpy as np

from ..errors import DimensionError, InfeasibleError, InvalidOptionError, SolverError
from ..stability import pole_stability
from ._lmi import brl_residual, check_polytope, common_scaling, cvx, solve, sym
from ._pdl import check_rate_bounds, lyapunov_form
from .gridded import GriddedSystem
from .polytope import PolytopicSystem
from .rate_analysis import rate_bounded_hinf

__all__ = ["quadratic_hinf"]

# Residual allowed when the returned X is checked against the vertex LMIs (largest BRL
# eigenvalue where X = I, relative to γ: a violation of γ by about 1e-6 γ).
_VERIFY_RTOL = 1e-6
# Largest relative raise of the solver's γ that the check may apply (γ is quoted to 1e-3).
_RAISE_RTOL = 1e-4
# A dual (Farkas) certificate of "not quadratically stable" is accepted when
# Σ A_i Z_i + Z_i A_iᵀ is PSD up to this fraction of Σ ‖A_i‖ tr Z_i: a few hundred times the
# rounding of the products (n eps). A looser, solver-tolerance level would not do: a defect of
# δ ‖A‖ is a move of the vertices by δ ‖A‖, which on the SCARA loop (‖A‖ = 2e4, slowest pole
# 1e-3 rad/s) passes the slowest pole at δ = 1e-7 and "certified" a stable polytope.
_FARKAS_RTOL = 1e-12


def _check_vertices_stable(psys: PolytopicSystem | GriddedSystem) -> None:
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


# Largest condition number of the mean vertex's real modal basis that is used as coordinates.
_MODAL_COND = 1e4


def _modal_basis(A: np.ndarray) -> np.ndarray:
    """Real modal basis of ``A`` (a 2-column block per complex pair), slowest mode first.

    A diagonal state scaling cannot undo a similarity that mixes a 1e-3 rad/s mode into states
    whose entries are 1e4: the slow mode's Lyapunov weight then sits below the solver's
    tolerances. Modal coordinates separate the time scales again; the identity is returned when
    the basis is worse conditioned than ``_MODAL_COND`` (near-repeated poles), where it would
    lose more accuracy than it wins.
    """
    if A.shape[0] == 0:  # a static polytope (n = 0) has no modes
        return np.eye(0)
    w, V = np.linalg.eig(A)
    cols = []
    for i in np.argsort(np.abs(w), kind="stable"):
        if w[i].imag > 0:
            cols += [V[:, i].real, V[:, i].imag]
        elif w[i].imag == 0:
            cols.append(V[:, i].real)
    T = np.column_stack(cols)
    if not np.linalg.cond(T) <= _MODAL_COND:
        return np.eye(A.shape[0])
    return T / np.linalg.norm(T, axis=0)[None, :]


def _scaled(
    psys: PolytopicSystem | GriddedSystem,
) -> tuple[list[tuple[np.ndarray, ...]], np.ndarray]:
    """The vertices in the coordinates the SDP is solved in, and ``S`` with ``x = S x_scaled``.

    Modal coordinates of the mean vertex (:func:`_modal_basis`), then the common diagonal
    scaling; one similarity for all vertices, so the polytope stays affine and γ unchanged.
    """
    quads = [tuple(np.asarray(x, dtype=float) for x in (v.A, v.B, v.C, v.D))
             for v in psys.vertices]
    T = _modal_basis(sum(A for A, *_ in quads) / len(quads))
    quads = [(np.linalg.solve(T, A @ T), np.linalg.solve(T, B), C @ T, D)
             for A, B, C, D in quads]
    t = common_scaling([(A, B, C) for A, B, C, _ in quads])
    out = [((A * t[None, :]) / t[:, None], B / t[:, None], C * t[None, :], D)
           for A, B, C, D in quads]
    return out, T * t[None, :]


def quadratic_hinf(
    psys: PolytopicSystem | GriddedSystem,
    *,
    solver: str = "CLARABEL",
    lyapunov: str = "quadratic",
    rate_bounds=None,
    grid=None,
    basis=None,
) -> tuple[float, np.ndarray]:
    """Quadratic H∞ performance γ of a polytopic system and its Lyapunov matrix X (Eq. 102).

    With ``lyapunov="affine"`` or ``"basis"`` the Lyapunov matrix depends on p and the bound
    holds for trajectories with ``|ṗ_i| ≤ rate_bounds[i]`` (:mod:`.rate_analysis`).

    Parameters
    ----------
    psys : PolytopicSystem or GriddedSystem
        The polytope; every vertex must be stable. For a GriddedSystem the vertices are its grid
        points (the quadratic bound then holds for the interpolated model in the whole box);
        the parameter-dependent forms impose the LMIs at the grid points and check them on the
        grid refined by its cell midpoints.
    solver : str
        cvxpy conic solver with SDP support (``"CLARABEL"``, ``"SCS"``).
    lyapunov : {"quadratic", "affine", "basis"}
        One X for every rate (default); ``X(p) = X_0 + Σ θ_i X_i`` affine in the box-normalised
        parameter ``θ = (p − centre)/halfwidth``; or ``X(p) = Σ basis[k](p) X_k``.
    rate_bounds : array_like, optional
        ``ν``, one bound ``|ṗ_i| ≤ ν_i`` per parameter (required unless quadratic).
    grid : int or array_like, optional
        Points per axis (default 3) or ``(m, k)`` points of the box where the parameter-dependent
        LMIs are imposed; they are then checked on a 7-per-axis grid.
    basis : sequence of callable, optional
        ``f_k(p) -> float`` for ``lyapunov="basis"`` (gradients by central differences).

    Returns
    -------
    gamma : float
        The smallest γ for which the Lyapunov LMIs hold: an upper bound on the L2 gain along
        every parameter trajectory (with the rate bounds, if given) and ``≥`` every frozen
        H∞ norm.
    X : ndarray
        The common Lyapunov matrix in the vertices' state coordinates; for a parameter-dependent
        form the ``(K, n, n)`` coefficients ``X_k``.

    Raises
    ------
    InfeasibleError
        A vertex is unstable (named), or the vertices share no quadratic Lyapunov function
        (only with a checked dual certificate).
    SolverError
        No solver point passes the a-posteriori check (every vertex BRL at the returned X and
        γ, where X = I, to 1e-6 γ) and no certificate decides quadratic stability; the
        message says which of the two is known.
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
    form = lyapunov_form(psys, lyapunov, basis)
    nu = check_rate_bounds(rate_bounds, psys.nparams, lyapunov)
    mats, S = _scaled(psys)
    if lyapunov != "quadratic":
        gamma, Xk = rate_bounded_hinf(cp, name, psys, mats, form, nu, grid)
        Si = np.linalg.inv(S)
        return gamma, np.stack([Si.T @ X @ Si for X in Xk])
    if grid is not None:
        raise InvalidOptionError("grid= is used only by lyapunov='affine' or 'basis'; a "
                                 "quadratic bound imposes its LMIs at the vertices")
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
        Xs = np.asarray(X.value)
        gamma = _verify(mats, Xs, float(g.value), name)
    except (InfeasibleError, SolverError) as exc:
        raise _failure(cp, name, psys, [A for A, *_ in mats], exc) from exc
    Si = np.linalg.inv(S)
    return gamma, Si.T @ Xs @ Si


def _failure(cp, name: str, psys: PolytopicSystem | GriddedSystem, As: list[np.ndarray],
             exc: Exception):
    """The error to raise when the γ SDP gives no certified γ.

    Without quadratic stability the γ SDP is only weakly infeasible (γ → ∞, X → 0) and solvers
    stall, so a failure alone proves nothing. "Not quadratically stable" is claimed only when
    the homogeneous test comes with a dual certificate that is checked here; otherwise the
    failure is the solver's (``SolverError``), never a verdict on the polytope.
    """
    status = getattr(exc, "status", None) or "solver failure"
    verdict = _quadratic_stability(cp, name, As)
    if verdict is False:
        return InfeasibleError(
            f"the {psys.nvertices} vertices are each stable but share no quadratic Lyapunov "
            "function (a checked dual certificate: Z_i >= 0 with sum A_i Z_i + Z_i A_i' >= 0); "
            "the polytope is not quadratically stable, so no bound holds for arbitrarily fast "
            "parameter variation",
            status=f"{status}; not quadratically stable",
        )
    known = ("the polytope is quadratically stable (checked X)" if verdict
             else "its quadratic stability is undecided (no checked certificate either way)")
    # The solver's own message (its status, the residual it missed by) varies with the BLAS
    # kernel on such problems, so it comes last, after the kernel-independent diagnosis.
    return SolverError(
        f"{name} found no gamma that passes the a-posteriori check; {known}; the vertex LMIs "
        "are beyond the solver's accuracy here (rescale the plant's states or time units, or "
        f"reduce the spread of its poles); last attempt: {exc}"
    )


def _verify(mats, X: np.ndarray, gamma: float, name: str) -> float:
    """The γ that the solver's X certifies: its own γ, or raised by at most ``_RAISE_RTOL``.

    An optimal point sits on the boundary of the LMIs, so the solver's 1e-8 tolerances can miss
    the check where X = I by a little (1.5e-6 γ on the SCARA LPV loop under one BLAS kernel);
    γ is then raised, by bisection, to the smallest value X certifies. A point that needs more
    is no optimum (it would misstate γ) and is rejected.
    """
    def resid(g: float) -> list[float]:
        return [brl_residual(A, B, C, D, X, g) for A, B, C, D in mats]

    if max(resid(gamma)) <= _VERIFY_RTOL:
        return gamma
    lo, hi = gamma, gamma * (1 + _RAISE_RTOL)
    worst = resid(hi)
    if not max(worst) <= _VERIFY_RTOL:
        i = int(np.argmax(worst))
        raise SolverError(
            f"{name}'s solution fails the a-posteriori check at vertex {i} (bounded-real LMI "
            f"residual {worst[i]:.3g} where X = I, relative to gamma, allowed "
            f"{_VERIFY_RTOL:g}, even with gamma raised by {_RAISE_RTOL:g})"
        )
    for _ in range(30):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if max(resid(mid)) > _VERIFY_RTOL else (lo, mid)
    return hi


def _quadratic_stability(cp, name: str, As: list[np.ndarray]) -> bool | None:
    """Checked verdict on one ``X ≥ I`` with ``A_iᵀX + XA_i ≤ −I`` at all vertices.

    The test is homogeneous (any strict common Lyapunov function scales to these margins), so
    its answer is exact, but the solver's is not on badly scaled vertices: ``True`` only for an
    X whose Lyapunov inequalities hold where X = I, ``False`` only for a Farkas certificate
    ``Z_i ≥ 0`` (the duals) with ``Σ A_i Z_i + Z_i A_iᵀ ≥ 0``, ``None`` otherwise.
    """
    n = As[0].shape[0]
    X = cp.Variable((n, n), symmetric=True)
    lyap = [sym(A.T @ X + X @ A) << -np.eye(n) for A in As]
    try:
        solve(cp.Problem(cp.Minimize(0), [X >> np.eye(n), *lyap]), name, "quadratic stability")
    except InfeasibleError:
        return False if _farkas(As, [c.dual_value for c in lyap]) else None
    except SolverError:
        return None
    try:
        L = np.linalg.cholesky((X.value + X.value.T) / 2)
    except np.linalg.LinAlgError:
        return None
    for A in As:
        At = L.T @ np.linalg.solve(L, A.T).T  # A in the coordinates where X = I
        if not np.linalg.eigvalsh(At + At.T)[-1] < 0:
            return None
    return True


def _farkas(As: list[np.ndarray], duals) -> bool:
    """Whether the duals prove infeasibility: ``Z_i ≥ 0``, not all 0,
    ``Σ A_i Z_i + Z_i A_iᵀ ≥ 0``.
    """
    if any(Z is None for Z in duals):
        return False
    Zs = []
    for Z in duals:  # the PSD part: the solver's duals are PSD only to its tolerance
        w, V = np.linalg.eigh((np.asarray(Z) + np.asarray(Z).T) / 2)
        Zs.append((V * np.maximum(w, 0.0)) @ V.T)
    scale = sum(np.linalg.norm(A, 2) * np.trace(Z) for A, Z in zip(As, Zs, strict=True))
    P = sum(A @ Z + Z @ A.T for A, Z in zip(As, Zs, strict=True))
    return bool(scale > 0 and np.linalg.eigvalsh(P)[0] >= -_FARKAS_RTOL * scale)
