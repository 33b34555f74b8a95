"""Polytopic gain-scheduled H∞ synthesis (Apkarian & Gahinet 1995; thesis §4.5.2, Eq. 103-107).

For a polytopic generalized plant with B2, C2, D12, D21 (and D22) parameter independent, a
scheduled controller ``K(p) = Σ α_i(p) Ω_i`` with quadratic H∞ performance γ exists iff symmetric
``R, S`` satisfy, at every vertex i,

    N_Rᵀ [A_i R + R A_iᵀ, R C1iᵀ; C1i R, -γI] N_R  (bordered by B1i, D11i, -γI)  ≤ 0,
    N_Sᵀ [A_iᵀ S + S A_i, S B1i; B1iᵀ S, -γI] N_S  (bordered by C1i, D11i, -γI)  ≤ 0,
    [R I; I S] ≥ 0,

with N_R, N_S bases of the null spaces of ``(B2ᵀ, D12ᵀ)`` and ``(C2, D21)`` (Apkarian, Gahinet &
Becker, Automatica 31(9), 1995, Thm. 4.2; Gahinet & Apkarian 1994 for the LTI case). γ enters
linearly and is minimised in one SDP. The vertex controllers Ω_i are then built from R, S by
the explicit formulas of :mod:`._reconstruct` (Gahinet & Apkarian 1994, Gahinet 1996: a closed
form for the transformed controller data, then the change of variables with ``M Nᵀ = I − RS``);
the closed-loop Lyapunov matrix ``Xcl`` is the one those formulas imply. Only if that fails in
floating point is each Ω_i found by an SDP with ``Xcl = [[S, E], [E, E]]``, ``E = S − R⁻¹``,
fixed (the closed-loop bounded real lemma, affine in Ω_i). By convexity the interpolated
controller keeps the bound everywhere in the polytope.

Near γ* the optimal (R, S) are nearly singular (``I − RS`` loses rank) or large, and controllers
built from them have huge gains. The back-off builds the (R, S) at ``γ1 = (1 + ε/2) γ*`` without
an SDP near γ*: one central point (R_c, S_c) is solved at ``γ_c = 2γ*`` (first the smallest
bound t with ``R, S ≤ tI``, then, within ``R, S ≤ 2tI``, the largest η with ``S − R⁻¹ ≥ ηI``),
and since the LMIs are jointly affine in (R, S, γ) the point ``(1 − λ)(R*, S*) + λ(R_c, S_c)``
with ``λ = (γ1 − γ*)/(γ_c − γ*)`` is feasible at γ1 with at least λ times the central margins.
The vertex controllers are built at ``(1 + ε) γ*``. If the reconstruction fails, ε is raised ×4
(up to 0.2) and the result says which ε was used. (Solving the back-off SDPs at γ1 itself, as
before, made the interior-point solver fail or succeed by the BLAS kernel's rounding, and with
it the ε chosen: 0.032 under one kernel, 0.128 under three, on the SCARA loop.)

Numerical safeguards: the states are balanced twice, by one diagonal similarity shared by all
vertices: first the entries of ``[[A, B], [C, 0]]`` (:func:`._lmi.common_scaling`), then the
LMI solution itself (``d_i = (R_ii / S_ii)^(1/4)``, re-solving γ*; slow weight poles make R and
S span ten decades otherwise); a stalled γ-optimal SDP is first diagnosed (quadratic
stabilisability R and detectability S, per vertex and jointly, so an infeasible problem is
reported as such) and then re-solved with ``R, S ≤ ρI``; the final certificate (``Xcl > 0``,
stable vertex loops, every closed-loop BRL ≤ 0 at the reported γ, checked where ``Xcl = I``
relative to γ) is checked in floating point before it is returned.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import scipy.linalg as sla

from ..errors import DimensionError, InfeasibleError, InvalidOptionError, SolverError
from ..plant import Partition
from ..progress import log_progress
from ._lmi import brl_residual, check_polytope, common_scaling, cvx, solve, sym
from ._pdl import check_rate_bounds, lyapunov_form
from ._plant import add_prefilter, closed_loop, partition, require_constant
from ._reconstruct import explicit_controllers
from .rate_bounded import rate_bounded_hinfsyn
from .rate_result import RateBoundedResult
from .result import LPVOptimum, LPVResult

__all__ = ["lpv_gamma_opt", "lpv_hinfsyn", "lpv_optimum"]

# R, S may grow to this multiple of their smallest achievable bound in the conditioning step.
_BOUND_SLACK = 2.0
# Default back-off of the rate-bounded designs (their controllers use M = I, which needs more
# room from the γ-optimal (R, S) than the balanced factors of the quadratic design).
_RATE_BACKOFF = 1e-2
# Largest back-off the automatic escalation tries before giving up.
_MAX_BACKOFF = 0.2
# Residual (largest BRL eigenvalue where Xcl = I, relative to γ) allowed in the a-posteriori check.
_VERIFY_RTOL = 1e-6
# Bounds on R, S (in the balanced state coordinates) tried when the γ-optimal SDP stalls.
_BOUNDS = (None, 1e6, 1e5, 1e4)
# Balancing passes of the γ-optimal SDP, and the residual imbalance (diag R vs diag S) accepted.
_PASSES = 4
_BALANCED = 3.0
# LMI violation (relative to the size of its terms) below which a γ-optimal (R, S) counts as solved.
_SOLVED_RTOL = 1e-6
# The central point of the back-off is solved at (1 + _CENTRE) γ*.
_CENTRE = 1.0
# Explicit vertex controllers with a pole faster than _SPEED x the plant's fastest are replaced by
# the least-norm SDP ones when those are slower and certified within _SDP_RTOL of the same γ.
_SPEED = 100.0
_SDP_RTOL = 1e-3
# Bounded near-optimal ends of the back-off segment: R, S <= K x the central point's bound.
_END_BOUNDS = (10.0, 100.0)


_LOGGER = logging.getLogger("robustctl.lpv")
#: Default relative back-off from γ* of the quadratic design (the rate-bounded forms use
#: ``_RATE_BACKOFF``).
_QUADRATIC_BACKOFF = 5e-4


def _log(verbose: bool, msg: str) -> None:
    log_progress(_LOGGER, f"lpv_hinfsyn: {msg}", verbose=verbose)


def _bases(v: Partition) -> tuple[np.ndarray, np.ndarray]:
    NR = sla.null_space(np.hstack([v.B2.T, v.D12.T]))
    NS = sla.null_space(np.hstack([v.C2, v.D21]))
    return NR, NS


def _r_lmi(cp, v: Partition, R, g, NR: np.ndarray):
    p1, m1 = v.D11.shape
    L = cp.bmat([
        [v.A @ R + R @ v.A.T, R @ v.C1.T, v.B1],
        [v.C1 @ R, -g * np.eye(p1), v.D11],
        [v.B1.T, v.D11.T, -g * np.eye(m1)],
    ])
    W = sla.block_diag(NR, np.eye(m1))
    return sym(W.T @ L @ W)


def _s_lmi(cp, v: Partition, S, g, NS: np.ndarray):
    p1, m1 = v.D11.shape
    L = cp.bmat([
        [v.A.T @ S + S @ v.A, S @ v.B1, v.C1.T],
        [v.B1.T @ S, -g * np.eye(m1), v.D11.T],
        [v.C1, v.D11, -g * np.eye(p1)],
    ])
    W = sla.block_diag(NS, np.eye(p1))
    return sym(W.T @ L @ W)


def _coupling(cp, R, S, eta=0.0):
    n = R.shape[0]
    return sym(cp.bmat([[R, np.eye(n)], [np.eye(n), S - eta * np.eye(n)]]))


def _constraints(cp, verts, R, S, g, which=("R", "S", "coupling")):
    NR, NS = _bases(verts[0])
    cons = []
    if "R" in which:
        cons += [_r_lmi(cp, v, R, g, NR) << 0 for v in verts]
    if "S" in which:
        cons += [_s_lmi(cp, v, S, g, NS) << 0 for v in verts]
    if "coupling" in which:
        cons.append(_coupling(cp, R, S) >> 0)
    return cons


def _stabilisability(cp, name: str, verts, what: str) -> bool:
    """Quadratic stabilisability (R) or detectability (S) LMIs of ``verts``: the γ → ∞ limit.

    R: ``R ≥ I``, ``N_xᵀ(A_i R + R A_iᵀ)N_x ≤ −I`` on the null space of B2ᵀ; S likewise with C2.
    Both are homogeneous, so the normalisations are without loss of generality.
    """
    n = verts[0].A.shape[0]
    N = sla.null_space(verts[0].B2.T if what == "R" else verts[0].C2)
    if N.shape[1] == 0:
        return True
    Z = cp.Variable((n, n), symmetric=True)
    lhs = [v.A @ Z + Z @ v.A.T if what == "R" else v.A.T @ Z + Z @ v.A for v in verts]
    cons = [Z >> np.eye(n)] + [sym(N.T @ L @ N) << -np.eye(N.shape[1]) for L in lhs]
    try:
        solve(cp.Problem(cp.Minimize(0), cons), name, f"{what} stabilisability")
    except InfeasibleError:
        return False
    return True


def _diagnose(cp, name: str, verts, gamma, params, exc: Exception) -> Exception:
    """Name the vertex (and the R or S block) whose LMIs fail on their own, where one does.

    Returns the exception to raise: an ``InfeasibleError`` naming the culprit, or ``exc`` itself
    when ``exc`` is a numerical failure and the diagnosis finds the LMIs feasible.
    """
    status = getattr(exc, "status", "solver failure")
    at = "" if gamma is None else f" at gamma={gamma:.6g}"
    for i, v in enumerate(verts):
        # stabilisability (R) and detectability (S) are necessary at every γ: a vertex that
        # fails them is named as such even when γ is given ("raise gamma" would not help)
        for block in ("R", "S") if gamma is None else ("R", "S", "R, S and coupling"):
            if block in ("R", "S"):
                ok = _stabilisability(cp, name, [v], block)
            else:
                R = cp.Variable(v.A.shape, symmetric=True)
                S = cp.Variable(v.A.shape, symmetric=True)
                try:
                    solve(cp.Problem(cp.Minimize(0), _constraints(cp, [v], R, S, gamma)), name,
                          f"vertex {i}")
                    ok = True
                except InfeasibleError:
                    ok = False
            if not ok:
                return InfeasibleError(
                    f"LPV synthesis LMIs are infeasible{at}: vertex {i} (p = {params[i].tolist()}) "
                    f"fails on its own in the {block} LMI(s) ({name} status {status!r}). "
                    f"{_HINT[block]}",
                    status=f"{status}; vertex {i}; block {block}",
                )
    if gamma is None:
        for block in ("R", "S"):
            if not _stabilisability(cp, name, verts, block):
                return InfeasibleError(
                    f"LPV synthesis LMIs are infeasible ({name} status {status!r}): every vertex "
                    f"passes the {block} test alone, but no common {block} serves all vertices "
                    f"({_JOINT[block]}); shrink the parameter box",
                    status=f"{status}; all vertices jointly; block {block}",
                )
    if not isinstance(exc, InfeasibleError):
        return exc
    return InfeasibleError(
        f"LPV synthesis LMIs are infeasible{at} ({name} status {status!r}); every vertex is "
        "feasible alone, but no common (R, S) serves all vertices: the polytope is too wide for a "
        "quadratic (parameter-independent Lyapunov) design; shrink the parameter box"
        + ("" if gamma is None else " or raise gamma"),
        status=f"{status}; all vertices jointly",
    )


_JOINT = {
    "R": "no quadratically stabilising state feedback exists for the polytope",
    "S": "no quadratically stable output injection exists for the polytope",
}

_HINT = {
    "R": "(A, B2) is not stabilisable there (control-side condition); check the control input",
    "S": "(C2, A) is not detectable there (measurement-side condition); check the measurement",
    "R, S and coupling": "that vertex's own H-infinity optimum exceeds gamma; raise gamma",
}


def _solve_rs(cp, name, verts, params, gamma, objective=None, bound=None, diagnose=True):
    n = verts[0].A.shape[0]
    R = cp.Variable((n, n), symmetric=True)
    S = cp.Variable((n, n), symmetric=True)
    g = cp.Variable() if gamma is None else gamma
    cons = _constraints(cp, verts, R, S, g)
    if bound is not None:
        cons += [R << bound * np.eye(n), S << bound * np.eye(n)]
    more, obj = ([], cp.Minimize(g)) if objective is None else objective(R, S)
    try:
        info = solve(cp.Problem(obj, cons + more), name, "LPV synthesis (R, S)")
    except (InfeasibleError, SolverError) as exc:
        err = _diagnose(cp, name, verts, gamma, params, exc) if diagnose else exc
        if err is exc:
            raise
        raise err from exc
    gval = float(g.value) if gamma is None else float(gamma)
    return np.asarray(R.value), np.asarray(S.value), gval, info.seconds


def _optimal_rs(cp, name, verts, params, verbose):
    """γ* and its (R, S); when the solver stalls, retry with ``R, S ≤ ρI`` for ρ in _BOUNDS.

    A γ-optimal (R, S) can be unbounded (a weight state that the measurement reveals exactly
    has ``S → ∞``, as in the SCARA loop); bounding them makes the SDP compact at the price of a
    γ* slightly above the infimum. Returns ``(R, S, γ*, ρ or None)``.
    """
    for rho in _BOUNDS:
        try:
            R, S, g, sec = _solve_rs(cp, name, verts, params, None, bound=rho, diagnose=False)
        except SolverError as exc:
            if rho is None:  # a stall can hide an infeasibility that a bound would mask
                err = _diagnose(cp, name, verts, None, params, exc)
                if err is not exc:
                    raise err from exc
            _log(verbose, f"gamma-optimal SDP stalled (bound {rho}); retrying with a bound")
            continue
        except InfeasibleError as exc:
            if rho is None:
                raise _diagnose(cp, name, verts, None, params, exc) from exc
            continue
        _log(verbose, f"gamma* = {g:.6g} ({sec:.2f} s, bound on R, S: {rho})")
        return R, S, g, rho
    return (*_solve_rs(cp, name, verts, params, None)[:3], None)  # diagnoses or raises


def _balanced_optimum(cp, name, verts, params, verbose):
    """State scaling, γ* and its (R, S) after balancing the states by the LMI solution itself.

    The entry balancing evens the matrix entries, not the solution: a weight pole at 1e-5 rad/s
    makes S ~ 1e6 along the weight state and R ~ 1e-5 there, ten decades that the interior-point
    solver cannot resolve (it stops at a γ several times the optimum, or below it). With
    ``x = diag(d) x'`` the LMI variables become ``R' = D⁻¹RD⁻¹``, ``S' = DSD``, so
    ``d_i = (R_ii / S_ii)^(1/4)`` equalises their diagonals (balanced, as in balanced
    truncation); the γ-optimal SDP is re-solved in those coordinates until the correction is
    below a factor ``_BALANCED`` (at most ``_PASSES`` passes). Returns ``(t, R, S, γ*, ρ)``.
    """
    t = common_scaling([(v.A, np.hstack([v.B1, v.B2]), np.vstack([v.C1, v.C2])) for v in verts])
    R, S, g, rho = _optimal_rs(cp, name, [v.scaled(t) for v in verts], params, verbose)
    solved = [(t, R, S, g, rho)]
    for k in range(1, _PASSES):
        r, q = np.diag(R), np.diag(S)
        if not (np.all(r > 0) and np.all(q > 0)):
            break
        d = (r / q) ** 0.25
        if np.all(np.abs(np.log(d)) <= np.log(_BALANCED)):
            break
        # a poor first solution can suggest a scaling the solver stalls in: then half the step
        # (in log scale), then keep the last coordinates that solved
        # steps rounded to powers of 2, like common_scaling: exact, and the coordinates do not
        # follow the kernel-dependent last digits of the solution
        for step in (2.0 ** np.round(np.log2(d)), 2.0 ** np.round(np.log2(d) / 2)):
            try:
                out = _optimal_rs(cp, name, [v.scaled(t * step) for v in verts], params, verbose)
            except SolverError:
                continue
            _log(verbose, f"balancing pass {k}: state scaling corrected by up to "
                          f"{np.max(np.maximum(step, 1 / step)):.3g}")
            t, (R, S, g, rho) = t * step, out
            solved.append((t, R, S, g, rho))
            break
        else:
            break
    return _best_solved(verts, solved, verbose)


def _lmi_violation(verts, t, R, S, g) -> float:
    """Largest violation of the synthesis LMIs by ``(R, S, γ)`` in the coordinates ``t``.

    Relative to the size of the terms of each LMI (so that it can be compared across state
    scalings): positive values are violations, ``≤ _SOLVED_RTOL`` counts as solved.
    """
    worst = -np.inf
    for v in (u.scaled(t) for u in verts):
        NR, NS = _bases(v)
        p1, m1 = v.D11.shape
        for X, A, B, C, D, N, k in ((R, v.A, v.B1, v.C1, v.D11, NR, m1),
                                    (S, v.A.T, v.C1.T, v.B1.T, v.D11.T, NS, p1)):
            q = C.shape[0]
            terms = [A @ X, X @ C.T, B, D, g * np.eye(max(q, k))]
            L = np.block([[A @ X + X @ A.T, X @ C.T, B],
                          [C @ X, -g * np.eye(q), D],
                          [B.T, D.T, -g * np.eye(k)]])
            W = sla.block_diag(N, np.eye(k))
            M = W.T @ L @ W
            size = max(np.abs(T).max() for T in terms)
            worst = max(worst, np.linalg.eigvalsh((M + M.T) / 2)[-1] / size)
    n = R.shape[0]
    C = np.block([[R, np.eye(n)], [np.eye(n), S]])
    return max(worst, -np.linalg.eigvalsh((C + C.T) / 2)[0] / max(np.abs(C).max(), 1.0))


def _best_solved(verts, solved, verbose):
    """The smallest γ* among the balancing passes whose (R, S) satisfy the LMIs.

    γ* does not depend on the state coordinates, so passes that disagree were not all solved to
    the optimum: near an unbounded optimum (``S → ∞`` along a weight state) a balancing step can
    end the solver at a γ* 15 % above the one it had (a first-order mixed-sensitivity plant with
    ``W_u = 0.1``: 0.2759 → 0.3166), and a stalled solve can end below it at an infeasible
    point. The last pass is kept when none satisfies the LMIs (the back-off and the
    a-posteriori check then decide).
    """
    ok = [c for c in solved if _lmi_violation(verts, *c[:4]) <= _SOLVED_RTOL]
    if not ok:
        return solved[-1]
    best = min(ok, key=lambda c: c[3])
    if best is not solved[-1]:
        _log(verbose, f"gamma* = {best[3]:.6g} of an earlier balancing pass kept (the last "
                      f"pass ended at {solved[-1][3]:.6g})")
    return best


def _backoff(cp, name, verts, params, gamma1: float) -> tuple[np.ndarray, np.ndarray, float, str]:
    """(R, S) at γ1 with bounded norms and ``S − R⁻¹`` as far from singular as possible."""
    n = verts[0].A.shape[0]
    t = cp.Variable()

    def bound(R, S):
        return [R << t * np.eye(n), S << t * np.eye(n)], cp.Minimize(t)

    *_, sec1 = _solve_rs(cp, name, verts, params, gamma1, objective=bound)
    tmax = _BOUND_SLACK * float(t.value)
    eta = cp.Variable()

    def spread(R, S):
        return ([R << tmax * np.eye(n), S << tmax * np.eye(n), _coupling(cp, R, S, eta) >> 0],
                cp.Maximize(eta))

    R, S, _, sec2 = _solve_rs(cp, name, verts, params, gamma1, objective=spread)
    how = (f"min t with R, S <= tI (t = {tmax / _BOUND_SLACK:.3g}), "
           f"then max eta with S - R^-1 >= eta I within R, S <= {_BOUND_SLACK:g}tI "
           f"(eta = {float(eta.value):.3g})")
    return R, S, sec1 + sec2, how


def _lyapunov(R: np.ndarray, S: np.ndarray) -> np.ndarray:
    """Closed-loop Lyapunov matrix ``[[S, E], [E, E]]``, ``E = S − R⁻¹`` (full-order controller)."""
    R, S = (R + R.T) / 2, (S + S.T) / 2
    E = S - np.linalg.inv(R)
    E = (E + E.T) / 2
    lo = np.linalg.eigvalsh(E)[0] if E.size else 1.0
    if not lo > 0 or not np.all(np.linalg.eigvalsh(R) > 0):
        raise SolverError(
            f"the (R, S) solution has [R I; I S] singular (min eig of S - R^-1 = {lo:.3g}); the "
            "closed-loop Lyapunov matrix cannot be formed: use backoff > 0 (e.g. 1e-3)"
        )
    return np.block([[S, E], [E, E]])


def _vertex_lmi(cp, v: Partition, Xcl: np.ndarray, Om, g):
    """Closed-loop bounded real lemma at vertex v: affine in Ω for the fixed Lyapunov ``Xcl``."""
    n, (p1, m1) = v.A.shape[0], v.D11.shape
    m2, p2 = v.B2.shape[1], v.C2.shape[0]
    Bt = np.block([[np.zeros((n, n)), v.B2], [np.eye(n), np.zeros((n, m2))]])
    Ct = np.block([[np.zeros((n, n)), np.eye(n)], [v.C2, np.zeros((p2, n))]])
    D12t = np.hstack([np.zeros((p1, n)), v.D12])
    D21t = np.vstack([np.zeros((n, m1)), v.D21])
    Acl = sla.block_diag(v.A, np.zeros((n, n))) + Bt @ Om @ Ct
    Bcl = np.vstack([v.B1, np.zeros((n, m1))]) + Bt @ Om @ D21t
    Ccl = np.hstack([v.C1, np.zeros((p1, n))]) + D12t @ Om @ Ct
    Dcl = v.D11 + D12t @ Om @ D21t
    M = cp.bmat([
        [Acl.T @ Xcl + Xcl @ Acl, Xcl @ Bcl, Ccl.T],
        [Bcl.T @ Xcl, -g * np.eye(m1), Dcl.T],
        [Ccl, Dcl, -g * np.eye(p1)],
    ])
    return sym(M)


def _vertex_controller(cp, name, v: Partition, Xcl: np.ndarray, i: int, gamma2: float):
    """Ω_i of least spectral norm meeting the closed-loop BRL at ``gamma2`` with ``Xcl`` fixed.

    Any Ω_i meeting the LMI keeps the quadratic bound; the least-norm one keeps the gains sane.
    If ``gamma2`` is numerically out of reach, the smallest γ with ``‖Ω_i‖ ≤ 1e3·scale`` is used.
    """
    n, m2, p2 = v.A.shape[0], v.B2.shape[1], v.C2.shape[0]
    Om = cp.Variable((n + m2, n + p2))
    t = cp.Variable()
    norm_cons = [cp.bmat([[t * np.eye(n + m2), Om], [Om.T, t * np.eye(n + p2)]]) >> 0]
    try:
        solve(cp.Problem(cp.Minimize(t), [_vertex_lmi(cp, v, Xcl, Om, gamma2) << 0, *norm_cons]),
              name, f"vertex {i} controller")
        return np.asarray(Om.value), gamma2
    except (InfeasibleError, SolverError):
        pass
    g = cp.Variable()
    scale = max(1.0, float(np.max(np.abs(v.A))))
    cons = [_vertex_lmi(cp, v, Xcl, Om, g) << 0, *norm_cons, t <= 1e3 * scale]
    try:
        solve(cp.Problem(cp.Minimize(g), cons), name, f"vertex {i} controller")
    except InfeasibleError as exc:
        raise SolverError(
            f"vertex {i}: no controller meets the closed-loop LMI with the reconstructed "
            f"Lyapunov matrix ({exc.status}); raise backoff (e.g. 1e-2)"
        ) from exc
    return np.asarray(Om.value), float(g.value)


def _attempt(cp, name, verts, params, levels, rs=None, rs_how=None):
    """(R, S) at γ1 (conditioned, unless given), Xcl, the vertex controllers at γ2, certified.

    The controllers come from the explicit formulas (:mod:`._reconstruct`); the per-vertex
    least-norm SDPs with ``Xcl`` fixed are the fallback when those fail in floating point, and
    are preferred when the explicit controllers have a pole more than ``_SPEED`` times faster
    than the plant's fastest (the closed form does not minimise the controller's gains) and the
    SDP controllers are slower and certified within ``_SDP_RTOL`` of the same γ.
    """
    g1, g2 = levels
    if rs is None:
        R, S, _, how = _backoff(cp, name, verts, params, g1)
    else:
        (R, S), how = rs, rs_how or "none: the (R, S) of the gamma-optimal solve were used"
    made = explicit_controllers(verts, R, S, g2)
    if made is not None:
        try:
            cert = _certify(verts, made.Xcl, made.omegas, [g2] * len(verts), name)
        except SolverError:
            made = None
    if made is None:
        Xcl, oms, gams, cert = _sdp_controllers(cp, name, verts, R, S, g2)
        how += "; vertex controllers by least-norm SDPs (the explicit formulas failed)"
        return R, S, Xcl, oms, gams, cert, how
    explicit = (R, S, made.Xcl, made.omegas, [g2] * len(verts), cert,
                how + "; vertex controllers by the explicit formulas")
    fast = _speed(verts, made.omegas)
    if fast <= _SPEED:
        return explicit
    try:
        Xcl, oms, gams, cert2 = _sdp_controllers(cp, name, verts, R, S, g2)
    except (SolverError, InfeasibleError):
        return explicit
    if not (_speed(verts, oms) < fast and max(cert2) <= g2 * (1 + _SDP_RTOL)):
        return explicit
    how += (f"; vertex controllers by least-norm SDPs (the explicit formulas' had a pole "
            f"{fast:.3g}x faster than the plant's fastest)")
    return R, S, Xcl, oms, gams, cert2, how


def _sdp_controllers(cp, name, verts, R, S, g2):
    """Least-norm vertex controllers (one SDP each, ``Xcl`` from R, S fixed), certified."""
    Xcl = _lyapunov(R, S)
    oms, gams = zip(*(_vertex_controller(cp, name, v, Xcl, i, g2) for i, v in enumerate(verts)),
                    strict=True)
    return Xcl, list(oms), list(gams), _certify(verts, Xcl, oms, gams, name)


def _speed(verts, oms) -> float:
    """Fastest vertex-controller pole over the fastest open-loop plant pole (moduli)."""
    n = verts[0].A.shape[0]
    if n == 0:
        return 0.0
    plant = max(float(np.max(np.abs(np.linalg.eigvals(v.A)))) for v in verts)
    ctrl = max(float(np.max(np.abs(np.linalg.eigvals(Om[:n, :n])))) for Om in oms)
    return ctrl / max(plant, np.finfo(float).tiny)


def _interpolated(end, centre, gamma1: float):
    """(R, S) at γ1 on the segment from a near-optimal point ``end`` to the central point.

    The LMIs are jointly affine in (R, S, γ), so ``(1 − λ)(R_e, S_e, γ_e) + λ(R_c, S_c, γ_c)`` is
    feasible at ``γ1 = (1 − λ)γ_e + λγ_c``, with margins at least λ times the central point's
    plus (1 − λ) times the end's (which the solver meets only to its accuracy, so at small λ the
    mix may miss strict feasibility by round-off; the a-posteriori certificate decides): no SDP
    is solved at a fixed γ near γ*, where the solver's success depends on the BLAS kernel's
    rounding. Returns ``(R, S, λ)``.
    """
    (Re, Se, ge), (Rc, Sc, gc, _) = end, centre
    lam = (gamma1 - ge) / (gc - ge)
    return (1 - lam) * Re + lam * Rc, (1 - lam) * Se + lam * Sc, lam


def _endpoints(cp, name, verts, params, optimum, centre):
    """Near-optimal ends of the back-off segment, the better-conditioned first.

    ``R, S ≤ ρI`` with ρ = K × the central point's bound for K in ``_END_BOUNDS``, minimising γ
    (SDPs of the γ-optimal kind, which converge on every kernel; their γ is a little above γ*),
    then the γ-optimal (R, S) themselves, which can be unbounded (a weight state the measurement
    reveals exactly: S ~ 1e5 against 4e2 at the centre) and so need a larger λ.
    """
    R0, S0, gopt, _ = optimum
    ends = []
    for k in _END_BOUNDS:
        try:
            R, S, g, _ = _solve_rs(cp, name, verts, params, None, bound=k * centre[3],
                                   diagnose=False)
        except (SolverError, InfeasibleError):
            continue
        ends.append(((R, S, max(g, gopt)), f"the gamma-optimal (R, S) with R, S <= "
                                           f"{k * centre[3]:.3g} I"))
    ends.append(((R0, S0, gopt), "the gamma-optimal (R, S)"))
    return ends


def _central_point(cp, name, verts, params, gopt: float, verbose: bool):
    """(R_c, S_c, γ_c) at ``γ_c = (1 + _CENTRE) γ*``, strictly inside every LMI.

    First the smallest t with ``R, S ≤ tI`` at γ_c, then, within ``R, S ≤ 2tI``, the largest
    common margin η of all the LMIs (each R and S LMI ≤ −ηI, ``[R I; I S] ≥ ηI``), so that the
    interpolated point has a margin in every direction, not only where γ enters. Both SDPs have
    a wide feasible set, where the interior-point solver converges on every kernel. Returns
    ``(None, reason)`` if they fail.
    """
    n = verts[0].A.shape[0]
    gc = (1 + _CENTRE) * gopt
    t, eta = cp.Variable(), cp.Variable()

    def bound(R, S):
        return [R << t * np.eye(n), S << t * np.eye(n)], cp.Minimize(t)

    def margin(R, S):
        NR, NS = _bases(verts[0])
        cons = [R << tmax * np.eye(n), S << tmax * np.eye(n),
                _coupling(cp, R, S) >> eta * np.eye(2 * n)]
        for v in verts:
            for L in (_r_lmi(cp, v, R, gc, NR), _s_lmi(cp, v, S, gc, NS)):
                cons.append(L << -eta * np.eye(L.shape[0]))
        return cons, cp.Maximize(eta)

    try:
        _solve_rs(cp, name, verts, params, gc, objective=bound)
        tmax = _BOUND_SLACK * float(t.value)
        Rc, Sc, *_ = _solve_rs(cp, name, verts, params, gc, objective=margin)
    except (SolverError, InfeasibleError) as exc:
        _log(verbose, f"central point at {gc:.6g} failed ({exc}); back-off SDPs per level")
        return None, ""
    return (Rc, Sc, gc, tmax), (f"R, S <= {tmax:.3g} I, every LMI with margin "
                                f"{float(eta.value):.3g}")


def _design(cp, name, verts, params, gamma, backoff, optimum, verbose):
    """γ*, the bound ρ on R, S (or None), the back-off used and the attempt's data.

    ``optimum`` is ``(R, S, γ*, ρ)`` of the γ-optimal SDP. The (R, S) at ``(1 + ε/2)γ*`` are
    interpolated between a near-optimal point (:func:`_endpoints`) and one central point
    (:func:`_interpolated`), and ε grows
    ×4 (to ≤ 0.2) along a fixed ladder while the controller reconstruction fails; only if the
    central point cannot be found is the back-off SDP solved at each level.
    """
    if gamma is not None:
        return float(gamma), None, 0.0, _attempt(cp, name, verts, params, (gamma, gamma))
    R0, S0, gopt, rho = optimum
    centre, chow = (None, "") if backoff == 0 else _central_point(cp, name, verts, params, gopt,
                                                                  verbose)
    ends = [] if centre is None else _endpoints(cp, name, verts, params, optimum, centre)
    eps = backoff
    while True:
        try:
            if eps == 0:
                return gopt, rho, eps, _attempt(cp, name, verts, params, (gopt, gopt), (R0, S0))
            levels = ((1 + eps / 2) * gopt, (1 + eps) * gopt)
            if centre is None:
                return gopt, rho, eps, _attempt(cp, name, verts, params, levels)
            return gopt, rho, eps, _along_segment(cp, name, verts, params, levels, ends, centre,
                                                  chow)
        except (SolverError, InfeasibleError) as exc:
            if isinstance(exc, InfeasibleError) and exc.status.endswith(("block R", "block S")):
                raise  # a vertex that is not stabilisable or detectable: no backoff helps
            nxt = max(4 * eps, 1e-3)
            if nxt > _MAX_BACKOFF:
                raise SolverError(
                    f"no well-posed controller could be rebuilt up to backoff = {eps:g} ({exc}); "
                    "the LMIs are too ill-conditioned here: rescale the plant's signals or shrink "
                    "the parameter box"
                ) from exc
            _log(verbose, f"controller reconstruction failed at backoff {eps:g}; trying {nxt:g}")
            eps = nxt


def _along_segment(cp, name, verts, params, levels, ends, centre, chow):
    """:func:`_attempt` with (R, S) interpolated from each end in turn; the first that works."""
    err = None
    for end, what in ends:
        if end[2] >= levels[0]:
            continue
        R, S, lam = _interpolated(end, centre, levels[0])
        how = (f"interpolated (weight {lam:.3g} on the central point) between {what} and the "
               f"central point at {centre[2]:.6g} ({chow})")
        try:
            return _attempt(cp, name, verts, params, levels, (R, S), how)
        except (SolverError, InfeasibleError) as exc:
            err = exc
    raise err if err is not None else SolverError("no near-optimal point below this level")


def _brl_residual(v: Partition, Xcl: np.ndarray, Om: np.ndarray, gamma: float) -> float:
    """Closed-loop BRL residual at γ (:func:`._lmi.brl_residual`, relative to γ where Xcl = I)."""
    return brl_residual(*closed_loop(v, Om, v.A.shape[0]), Xcl, gamma)


def _certify(verts, Xcl: np.ndarray, oms, gams, name: str) -> list[float]:
    """The γ_i that ``Xcl`` certifies in floating point at each vertex (≥ the solver's γ_i).

    Solvers can return an "optimal (inaccurate)" point that slightly violates the LMIs (SCS near
    γ* does); γ_i is then raised, by bisection, to the smallest value whose closed-loop BRL holds
    to a relative residual ``_VERIFY_RTOL``. Unstable loops, an indefinite ``Xcl`` or a BRL that
    no γ ≤ 4γ_i satisfies raise ``SolverError``.
    """
    lam = np.linalg.eigvalsh(Xcl)
    if not lam[0] > 1e-12 * lam[-1]:
        raise SolverError(f"{name}'s solution gives a closed-loop Lyapunov matrix that is not "
                          f"positive definite (eigenvalues {lam[0]:.3g} .. {lam[-1]:.3g})")
    out = []
    for i, (v, Om, g) in enumerate(zip(verts, oms, gams, strict=True)):
        worst = float(np.max(np.linalg.eigvals(closed_loop(v, Om, v.A.shape[0])[0]).real))
        if worst >= 0 or _brl_residual(v, Xcl, Om, 4 * g) > _VERIFY_RTOL:
            raise SolverError(
                f"{name}'s solution fails the a-posteriori check at vertex {i}: closed-loop "
                f"spectral abscissa {worst:.3g}, bounded-real LMI residual at 4x gamma "
                f"{_brl_residual(v, Xcl, Om, 4 * g):.3g} (relative, allowed {_VERIFY_RTOL:g}); "
                "the solver's accuracy is not enough here: use solver='CLARABEL'"
            )
        lo, hi = g, g
        if _brl_residual(v, Xcl, Om, g) > _VERIFY_RTOL:
            hi = 4 * g
            for _ in range(50):
                mid = (lo + hi) / 2
                lo, hi = (mid, hi) if _brl_residual(v, Xcl, Om, mid) > _VERIFY_RTOL else (lo, mid)
        out.append(hi)
    return out


def _check_options(backoff: float, gamma: float | None) -> None:
    if not (np.isfinite(backoff) and 0 <= backoff < 1):
        raise DimensionError(f"backoff={backoff!r} must be in [0, 1) (e.g. 1e-3)")
    if gamma is not None and not (np.isfinite(gamma) and gamma > 0):
        raise DimensionError(f"gamma={gamma!r} must be a positive finite number or None")


def lpv_hinfsyn(
    psys_generalized,
    nmeas: int,
    ncon: int,
    *,
    solver: str = "CLARABEL",
    backoff: float | None = None,
    gamma: float | None = None,
    prefilter=None,
    lyapunov: str = "quadratic",
    rate_bounds=None,
    grid=None,
    basis=None,
    optimum: LPVOptimum | None = None,
    verbose: bool = False,
) -> LPVResult | RateBoundedResult:
    """Polytopic gain-scheduled H∞ synthesis (Apkarian & Gahinet 1995).

    Parameters
    ----------
    psys_generalized : PolytopicSystem or GriddedSystem
        Generalized plant with inputs ``(w, u)`` and outputs ``(z, y)``; ``u`` are the last
        ``ncon`` inputs and ``y`` the last ``nmeas`` outputs. B2, C2, D12, D21, D22 must be the
        same at every vertex (after the prefilter, if given). A :class:`GriddedSystem` (a model
        known on a tensor grid) is treated as the polytope of its grid points with its
        multilinear interpolation weights: the quadratic design then has one controller per
        grid point, and the rate-bounded forms impose their LMIs at the grid points (``grid``
        may select a subset) and check them at the grid points and the cell midpoints through
        the interpolated model, which is what the scheduled controller meets between them.
    nmeas, ncon : int
        Number of measurements and controls.
    solver : str
        cvxpy SDP solver (``"CLARABEL"``, ``"SCS"``).
    backoff : float, optional
        Default 5e-4 for the quadratic design, 1e-2 for the rate-bounded forms.
        ε of the back-off step: (R, S) at ``(1 + ε/2) γ*`` are interpolated towards a central
        point at 2γ* for conditioning and the vertex controllers built at ``(1 + ε) γ*`` (module
        docstring); raised ×4 along a fixed ladder
        when the reconstruction fails (``LPVResult.backoff`` is the ε used). 0 uses the
        γ-optimal (R, S) directly (often ill-conditioned).
    gamma : float, optional
        Design at this γ instead of minimising it (conditioning step at ``gamma``).
    prefilter : control.StateSpace or TransferFunction, optional
        ``ncon × ncon`` filter W_f placed in front of the control inputs (``u_plant = W_f u``),
        the remedy for a parameter-dependent B2 / D12 when W_f is strictly proper (quadratic
        form only; append it with :func:`add_prefilter` for the others).
    lyapunov : {"quadratic", "affine", "basis"}
        ``"quadratic"``: one (R, S) for every rate (the Apkarian–Gahinet design above).
        ``"affine"``: ``R(p) = R_0 + Σ θ_i R_i`` (likewise S) in the box-normalised parameter
        θ, ``"basis"``: ``R(p) = Σ basis[k](p) R_k``; both need ``rate_bounds`` and a box, and
        return a :class:`RateBoundedResult` whose controller ``K(p, ṗ)`` is rebuilt per point
        (:mod:`robustctl.lpv.rate_bounded`: vertex-plus-grid conditions and why).
    rate_bounds : array_like, optional
        ``ν``: ``|ṗ_i| ≤ ν_i`` (finite, ≥ 0, one per parameter).
    grid : int or array_like, optional
        Points per axis (default 3, box corners included) or ``(m, k)`` points in the box where
        the parameter-dependent LMIs are imposed; checked afterwards on a 7-per-axis grid. For a
        GriddedSystem: ``None`` (all grid points, the default) or ``(m, k)`` rows of its
        ``points`` (the box corners are added).
    basis : sequence of callable, optional
        ``f_k(p) -> float`` for ``lyapunov="basis"`` (Wu 1995; gradients by central differences).
    optimum : LPVOptimum, optional
        :func:`lpv_optimum` of this very plant object (same ``nmeas``, ``ncon``, ``solver``;
        quadratic form, no prefilter): the design starts from its coordinates and (R, S)
        instead of solving the γ-optimal SDPs again (the same numbers).
    verbose : bool
        One progress line per stage (SDP solve, balancing pass) on stderr (logger
        ``robustctl.lpv``).

    Returns
    -------
    LPVResult or RateBoundedResult
        ``gamma`` (guaranteed), ``gamma_opt`` (γ*), ``controller_at(p)`` (and ``(p, ṗ)`` for a
        rate-bounded design). With ``lyapunov != "quadratic"`` the default ``backoff`` is 1e-2.

    Raises
    ------
    AssumptionError
        B2, C2, D12, D21 or D22 depends on the parameters (names the matrix, vertex, remedy).
    InfeasibleError
        The LMIs are infeasible; the message and ``status`` name the vertex and block when one
        fails on its own.
    SolverError
        The SDP solver fails, or its solution fails the a-posteriori certificate check.
    BackendMissing
        cvxpy or the solver is not installed (the message gives the ``pip`` command).
    InvalidOptionError
        ``solver`` is not a cvxpy solver name (the message lists the installed solvers).

    Examples
    --------
    >>> import control as ct
    >>> from robustctl.lpv import PolytopicSystem
    >>> P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0, 0], [0, 1], [1, 0]])
    >>> res = lpv_hinfsyn(PolytopicSystem([P], [[0.0]]), 1, 1)
    >>> round(res.gamma_opt, 3), res.gamma <= res.gamma_opt * (1 + 1e-3)
    (0.707, True)
    """
    psys = check_polytope(psys_generalized, "psys_generalized")
    if optimum is not None:
        _check_optimum(optimum, psys, nmeas, ncon, solver, lyapunov, prefilter)
    if lyapunov != "quadratic":
        if gamma is not None:
            raise InvalidOptionError(f"gamma= is not supported with lyapunov={lyapunov!r}; "
                                     "leave it None (gamma is minimised)")
        return rate_bounded_hinfsyn(
            psys, nmeas, ncon, lyapunov=lyapunov, rate_bounds=rate_bounds, grid=grid,
            basis=basis, solver=solver, backoff=_RATE_BACKOFF if backoff is None else backoff,
            prefilter=prefilter, verbose=verbose)
    backoff = _QUADRATIC_BACKOFF if backoff is None else backoff
    lyapunov_form(psys, lyapunov, basis)
    check_rate_bounds(rate_bounds, psys.nparams, lyapunov)
    if grid is not None:
        raise InvalidOptionError("grid= is used only by lyapunov='affine' or 'basis'; a "
                                 "quadratic design imposes its LMIs at the vertices")
    _check_options(backoff, gamma)
    cp, name = cvx(solver)
    t0 = time.perf_counter()
    plant = psys if prefilter is None else add_prefilter(psys, prefilter, ncon)
    verts = partition(plant, nmeas, ncon)
    require_constant(verts, plant)
    if optimum is None:
        tsc, *solved = _balanced_optimum(cp, name, verts, plant.params, verbose)
    else:
        tsc, *solved = optimum.solution
        _log(verbose, f"gamma* = {optimum.gamma:.6g} (given)")
    sverts = [v.scaled(tsc) for v in verts]
    gopt, rho, eps, (R, S, Xcl, oms, gams, cert, how) = _design(
        cp, name, sverts, plant.params, gamma, backoff, solved, verbose)
    if gamma is not None:
        how = f"at the given gamma = {gamma:.6g}: {how}"
    elif eps > 0:
        raised = f" (raised from the requested {backoff:g})" if eps != backoff else ""
        how = (f"eps = {eps:g}{raised}: (R, S) re-solved at (1+eps/2)gamma*: {how}, at "
               "(1+eps)gamma*")
    if rho is not None:
        how = (f"gamma* from the SDP with R, S <= {rho:g} I in balanced coordinates (the "
               f"unbounded one stalled: gamma* may exceed the infimum); {how}")
    if max(cert) > max(gams) * (1 + 1e-12):
        how += (f"; the a-posteriori check raised gamma from {max(gams):.6g} to {max(cert):.6g} "
                "(the controllers met the LMIs only to a lower accuracy)")
    gams = cert
    _log(verbose, f"vertex controllers: gamma = {max(gams):.6g}")
    return _result(plant, verts, tsc, R, S, Xcl, oms, gams, gopt, eps, how, nmeas, ncon,
                   prefilter, name, time.perf_counter() - t0)


def _result(plant, verts, tsc, R, S, Xcl, oms, gams, gopt, backoff, how, nmeas, ncon, prefilter,
            name, seconds) -> LPVResult:
    import control as ct

    n = tsc.size
    Ti = np.concatenate([1 / tsc, np.ones(n)])
    ks = tuple(ct.ss(Om[:n, :n], Om[:n, n:], Om[n:, :n], Om[n:, n:]) for Om in oms)
    if prefilter is not None and isinstance(prefilter, ct.TransferFunction):
        prefilter = ct.tf2ss(prefilter)
    return LPVResult(
        gamma=float(max(gams)), gamma_opt=float(gopt), vertex_controllers=ks,
        X=(R * tsc[:, None]) * tsc[None, :], Y=(S / tsc[:, None]) / tsc[None, :],
        Xcl=(Xcl * Ti[:, None]) * Ti[None, :], vertex_gammas=np.array(gams),
        backoff=float(backoff), conditioning=how, plant=plant, nmeas=nmeas, ncon=ncon,
        D22=verts[0].D22.copy(), prefilter=prefilter, solver=name, seconds=seconds,
    )


def _check_optimum(optimum, psys, nmeas, ncon, solver, lyapunov, prefilter) -> None:
    if not isinstance(optimum, LPVOptimum):
        raise InvalidOptionError(f"optimum must be an LPVOptimum (lpv_optimum), got "
                                 f"{type(optimum).__name__}")
    if lyapunov != "quadratic" or prefilter is not None:
        raise InvalidOptionError("optimum= is used only by the quadratic design without a "
                                 "prefilter (it holds the quadratic gamma* of the plant itself)")
    if (optimum.plant is not psys or (optimum.nmeas, optimum.ncon) != (nmeas, ncon)
            or optimum.solver != cvx(solver)[1]):
        raise InvalidOptionError(
            "optimum= was computed for another problem: give lpv_optimum(psys, nmeas, ncon, "
            "solver=...) of this plant object with the same nmeas, ncon and solver"
        )


def lpv_optimum(psys_generalized, nmeas: int, ncon: int, *,
                solver: str = "CLARABEL") -> LPVOptimum:
    """γ* of the polytopic synthesis LMIs, kept with the coordinates and (R, S) it was found in.

    :func:`lpv_gamma_opt` is its ``gamma``; passing it to :func:`lpv_hinfsyn` (``optimum=``)
    spares the design the same SDPs when γ* was needed first (to choose a box, say).

    Examples
    --------
    >>> import control as ct
    >>> from robustctl.lpv import PolytopicSystem
    >>> P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0, 0], [0, 1], [1, 0]])
    >>> psys = PolytopicSystem([P], [[0.0]])
    >>> opt = lpv_optimum(psys, 1, 1)
    >>> lpv_hinfsyn(psys, 1, 1, optimum=opt).gamma_opt == opt.gamma
    True
    """
    psys = check_polytope(psys_generalized, "psys_generalized")
    cp, name = cvx(solver)
    verts = partition(psys, nmeas, ncon)
    require_constant(verts, psys)
    solution = _balanced_optimum(cp, name, verts, psys.params, False)
    return LPVOptimum(float(solution[3]), psys, nmeas, ncon, name, solution)


def lpv_gamma_opt(psys_generalized, nmeas: int, ncon: int, *, solver: str = "CLARABEL") -> float:
    """γ* of the polytopic synthesis LMIs alone (no controller is built).

    The smallest quadratic H∞ performance any scheduled controller ``K(p) = Σ α_i Ω_i`` can
    certify: :func:`lpv_hinfsyn`'s ``gamma_opt``, at the cost of one SDP. Same arguments and
    errors as :func:`lpv_hinfsyn` (no prefilter).

    Examples
    --------
    >>> import control as ct
    >>> from robustctl.lpv import PolytopicSystem
    >>> P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0, 0], [0, 1], [1, 0]])
    >>> round(lpv_gamma_opt(PolytopicSystem([P], [[0.0]]), 1, 1), 4)  # 1/sqrt(2)
    0.7071
    """
    return lpv_optimum(psys_generalized, nmeas, ncon, solver=solver).solution[3]
