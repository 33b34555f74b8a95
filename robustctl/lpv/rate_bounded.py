"""Rate-bounded gain-scheduled H∞ synthesis with parameter-dependent Lyapunov matrices.

Wu (1995), Wu, Yang, Packard & Becker (1996), Apkarian & Adams (1998): for a plant whose
B2, C2, D12, D21 do not depend on p, and parameter trajectories in the box with
``|ṗ_i| ≤ ν_i``, a scheduled controller with L2 gain below γ exists when symmetric
``R(p) = Σ f_k(p) R_k`` and ``S(p) = Σ f_k(p) S_k`` satisfy, for every p and ṗ,

    N_Rᵀ [A R + R Aᵀ − Ṙ, R C1ᵀ, B1; C1 R, −γI, D11; B1ᵀ, D11ᵀ, −γI] N_R ≤ 0,
    N_Sᵀ [Aᵀ S + S A + Ṡ, S B1, C1ᵀ; B1ᵀ S, −γI, D11ᵀ; C1, D11, −γI] N_S ≤ 0,
    [R I; I S] ≥ 0,

with ``Ṙ = Σ (∇f_k · ṗ) R_k``. The conditions are affine in ṗ, so the corners of the rate box
are exact. In p they are not (``A(p) R(p)`` is quadratic in p). **Vertex-plus-grid**, not
multi-convexity, makes them finite here: they are imposed on a grid over the box that contains
its corners, and then checked a posteriori on a denser grid; points that fail are added and the
SDP re-solved (a cutting-plane loop). Multi-convexity (Apkarian & Tuan 2000) would need
``∂²/∂p_i²`` of every LMI to be positive semidefinite, and the ``S B1(p)`` products of a plant
whose disturbance input depends on p (the SCARA load torque enters through 1/J_L) make that
block indefinite unless ``S_i B1_i = 0``, which is far more conservative than the grid; the
grid is also the only finite form that applies to user basis functions. The guarantee is thus
on the check grid (``RateBoundedResult.check_points``), as in LPVTools' gridded designs. A
plant known only on a grid (:class:`~robustctl.lpv.GriddedSystem`, Wu 1995's gridded
formulation) has the LMIs imposed at its grid points and checked at them and at the cell
midpoints, where the plant is the multilinear interpolation of its grid neighbours.

The controller at ``(p, ṗ)`` is rebuilt from the explicit formulas of :mod:`._reconstruct`
with ``M = I``, ``N = I − S R`` (so ``Ṁ = 0``): the transformed data solve the basic LMI with
``Ψ + diag(−Ṙ, Ṡ, 0, 0)`` and the change of variables gets ``Â = Â' + S Ṙ`` (the Ẋ-term,
from ``Π1ᵀ Ẋcl Π1 = [[−Ṙ, −(SṘ)ᵀ], [−SṘ, Ṡ]]`` with ``Π1 = [[R, I], [I, 0]]``, see
:func:`.rate_result.controller_data`). The closed-loop Lyapunov matrix is
``Xcl = [[S, I − S R], [I − R S, R S R − R]]``.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import scipy.linalg as sla

from ..errors import DimensionError, InfeasibleError, InvalidOptionError, SolverError
from ..plant import Partition
from ..progress import log_progress
from ._lmi import check_polytope, common_scaling, cvx, solve, sym
from ._pdl import (
    check_grid,
    check_rate_bounds,
    grid_points,
    lyapunov_form,
    model_grid,
    rate_vertices,
)
from ._plant import partition, require_constant
from .rate_result import RateBoundedResult, controller_data, lyapunov_pair, rate_residual

__all__ = ["rate_bounded_hinfsyn"]

# Bounds on R(p), S(p) at the grid points tried when the γ-optimal SDP stalls.
_BOUNDS = (None, 1e6, 1e5, 1e4)
# Cutting-plane rounds (points of the check grid added where the a-posteriori check fails).
_ROUNDS = 3
# Residual (relative to γ, where Xcl = I) allowed by the a-posteriori check.
_VERIFY_RTOL = 1e-6
# Largest back-off tried (×4 per step) while the controllers fail the check.
_MAX_BACKOFF = 0.2


_LOGGER = logging.getLogger("robustctl.lpv")


def _log(verbose: bool, msg: str) -> None:
    log_progress(_LOGGER, f"lpv_hinfsyn: {msg}", verbose=verbose)


def _parts_at(psys, verts: list[Partition], pts: np.ndarray, t: np.ndarray) -> list[Partition]:
    return [Partition.combine(verts, psys.coordinates(p)).scaled(t) for p in pts]


def _mix(coef: np.ndarray, mats):
    """``Σ_k coef_k mats[..., k, :, :]`` over the basis axis (batched over leading axes)."""
    return np.einsum("k,...kab->...ab", coef, mats)


def _blocks(rows) -> np.ndarray:
    """``np.block`` for arrays batched over a leading axis (2-D blocks are broadcast)."""
    b = max(x.shape[0] for row in rows for x in row if x.ndim == 3)
    return np.concatenate([np.concatenate([np.broadcast_to(x, (b, *x.shape[-2:])) for x in row],
                                          axis=2) for row in rows], axis=1)


def _symm(M: np.ndarray) -> np.ndarray:
    return (M + np.swapaxes(M, -1, -2)) / 2


class _Vars:
    """The SDP's variables as one vector ``z = (vech R_k, vech S_k, γ, t)``.

    Every LMI is affine in z; its coefficients are found by evaluating the (numpy, batched)
    LMI at ``z = 0`` and at the unit vectors, and the constraint is ``Σ z_j F_j + F_0 ≽ 0``:
    one matrix-vector product for cvxpy to canonicalise instead of an expression tree of
    block matrices (which cost seconds per SDP on the SCARA box).
    """

    def __init__(self, n: int, K: int):
        self.n, self.K = n, K
        self.iu = np.triu_indices(n)
        self.m = len(self.iu[0])
        self.nv = 2 * K * self.m + 2
        Z = np.vstack([np.zeros(self.nv), np.eye(self.nv)])
        self.R, self.S, self.g, self.t = self.unpack(Z)

    def unpack(self, Z: np.ndarray):
        n, K, m = self.n, self.K, self.m
        b = Z.shape[0]
        out = []
        for j in range(2):
            M = np.zeros((b, K, n, n))
            block = Z[:, j * K * m:(j + 1) * K * m].reshape(b, K, m)
            M[:, :, self.iu[0], self.iu[1]] = block
            M[:, :, self.iu[1], self.iu[0]] = block
            out.append(M)
        return out[0], out[1], Z[:, -2], Z[:, -1]

    def lmi(self, cp, z, M: np.ndarray, sign: float):
        """``sign · M(z) ≽ 0`` from the batched values ``M`` at 0 and the unit vectors."""
        d = M.shape[-1]
        F0, F = M[0], M[1:] - M[0][None]
        expr = cp.reshape(F.reshape(self.nv, d * d).T @ z + F0.reshape(-1), (d, d), order="C")
        return sign * sym(expr) >> 0


def _lmis(cp, z, V: _Vars, parts, pts, form, pdots, NR, NS, gamma=None):
    cons = []
    n = V.n
    g = V.g[:, None, None] if gamma is None else np.full((V.nv + 1, 1, 1), float(gamma))
    I = np.eye(n)
    for v, p in zip(parts, pts, strict=True):
        f = form.values(p)
        R, S = _mix(f, V.R), _mix(f, V.S)
        cons.append(V.lmi(cp, z, _blocks([[R, I], [I, S]]), 1.0))
        p1, m1 = v.D11.shape
        WR = sla.block_diag(NR, np.eye(m1))
        WS = sla.block_diag(NS, np.eye(p1))
        for q in form.rates(p, pdots):
            dR, dS = _mix(q, V.R), _mix(q, V.S)
            LR = _blocks([[v.A @ R + R @ v.A.T - dR, R @ v.C1.T, v.B1],
                          [v.C1 @ R, -g * np.eye(p1), v.D11],
                          [v.B1.T, v.D11.T, -g * np.eye(m1)]])
            SB = S @ v.B1
            LS = _blocks([[v.A.T @ S + S @ v.A + dS, SB, v.C1.T],
                          [np.swapaxes(SB, 1, 2), -g * np.eye(m1), v.D11.T],
                          [v.C1, v.D11, -g * np.eye(p1)]])
            cons.append(V.lmi(cp, z, _symm(WR.T @ LR @ WR), -1.0))
            cons.append(V.lmi(cp, z, _symm(WS.T @ LS @ WS), -1.0))
    return cons


class _Problem:
    """The data of one rate-bounded synthesis: grid, rate corners, scaled plants at the grid."""

    def __init__(self, cp, name, psys, verts, form, nu, pts, t):
        self.cp, self.name, self.psys, self.verts, self.form = cp, name, psys, verts, form
        self.pdots, self.t = rate_vertices(nu), t
        self.pts = pts
        self.parts = _parts_at(psys, verts, pts, t)
        v0 = self.parts[0]
        self.NR = sla.null_space(np.hstack([v0.B2.T, v0.D12.T]))
        self.NS = sla.null_space(np.hstack([v0.C2, v0.D21]))
        self.V = _Vars(v0.A.shape[0], form.nbasis)

    def add_points(self, extra: np.ndarray) -> None:
        self.pts = np.vstack([self.pts, extra])
        self.parts += _parts_at(self.psys, self.verts, extra, self.t)

    def solve(self, gamma=None, bound=None, objective=None):
        """``(R_k, S_k, γ)`` minimising γ (or the bound t on R(p), S(p)) at fixed or free γ."""
        cp, V = self.cp, self.V
        z = cp.Variable(V.nv)
        cons = _lmis(cp, z, V, self.parts, self.pts, self.form, self.pdots, self.NR, self.NS,
                     gamma)
        if bound is not None or objective == "bound":
            tI = (V.t if bound is None else np.full(V.nv + 1, float(bound)))[:, None, None] \
                * np.eye(V.n)
            for p in self.pts:
                f = self.form.values(p)
                cons += [V.lmi(cp, z, tI - _mix(f, V.R), 1.0),
                         V.lmi(cp, z, tI - _mix(f, V.S), 1.0)]
        obj = cp.Minimize(z[-1]) if objective == "bound" else cp.Minimize(z[-2])
        if gamma is not None and objective is None:
            obj = cp.Minimize(0)
        solve(cp.Problem(obj, cons), self.name, "rate-bounded synthesis (R, S)")
        Rk, Sk, g, t = V.unpack(np.asarray(z.value)[None, :])
        self.tvalue = float(t[0])
        return list(Rk[0]), list(Sk[0]), float(g[0]) if gamma is None else float(gamma)


def _optimum(prob: _Problem, verbose: bool):
    last = None
    for rho in _BOUNDS:
        try:
            Rk, Sk, g = prob.solve(bound=rho)
        except (SolverError, InfeasibleError) as exc:
            last = exc
            _log(verbose, f"gamma-optimal SDP failed (bound {rho}): {type(exc).__name__}")
            continue
        return Rk, Sk, g, rho
    raise last


def _balance(prob: _Problem, Rk, Sk):
    """Diagonal state correction ``(R_ii/S_ii)^(1/4)`` at the box centre, powers of 2."""
    f = prob.form.values((prob.form.lower + prob.form.upper) / 2)
    r, q = np.diag(_mix(f, Rk)), np.diag(_mix(f, Sk))
    if not (np.all(r > 0) and np.all(q > 0)):
        return np.ones(r.size)
    return 2.0 ** np.round(np.log2((r / q) ** 0.25))


def _conditioned(prob: _Problem, g1: float, bounded: bool):
    """(R_k, S_k) at γ1: a feasible point, or the one with the smallest bound on R(p), S(p).

    γ-optimal (R, S) sit on the boundary of the LMIs (nearly singular, or huge), and so do the
    controllers built from them. At γ1 a feasibility problem has a wide feasible set and the
    interior-point solver returns a point well inside it (that is tried first); the
    smallest-bound point (``bounded``) is the fallback when its controllers fail the check.
    (Maximising the spread of ``S − R⁻¹`` as well, as the quadratic design does, made Clarabel
    fail on the SCARA box.)
    """
    if bounded:
        Rk, Sk, _ = prob.solve(gamma=g1, objective="bound")
        return Rk, Sk, (f"min t with R(p), S(p) <= tI at gamma = {g1:.6g} "
                        f"(t = {prob.tvalue:.3g})")
    Rk, Sk, _ = prob.solve(gamma=g1)
    return Rk, Sk, f"a feasible (R, S) at gamma = {g1:.6g} (interior-point solution)"


def _check(prob: _Problem, Rk, Sk, g2: float, pts: np.ndarray):
    """Worst rate-bounded BRL residual of the rebuilt controllers over ``pts`` × rate corners.

    Returns ``(worst residual, its point, γ certified)``; γ is raised by bisection (≤ 4γ2) to
    the smallest value whose residual is within ``_VERIFY_RTOL`` at every checked point.
    """
    checks, hint = [], None
    for p in pts:
        v = Partition.combine(prob.verts, prob.psys.coordinates(p)).scaled(prob.t)
        for pd in prob.pdots:
            R, S, dR, dS = lyapunov_pair(prob.form, Rk, Sk, p, pd)
            data = controller_data(v, R, S, dR, dS, g2, hint)
            if data is None or data[0] is None:
                checks.append((np.inf, p, None))
                continue
            hint = data[1]
            checks.append((rate_residual(v, data, R, S, dR, dS, g2), p, (v, data, R, S, dR, dS)))
    worst = max(checks, key=lambda c: c[0])
    if not np.isfinite(worst[0]):
        return worst[0], worst[1], np.inf
    g = g2
    for res, _, d in checks:
        if res > _VERIFY_RTOL:
            lo, hi = g, 4 * g2
            if rate_residual(d[0], d[1], *d[2:], hi) > _VERIFY_RTOL:
                return res, worst[1], np.inf
            for _ in range(40):
                mid = (lo + hi) / 2
                lo, hi = (mid, hi) if rate_residual(d[0], d[1], *d[2:], mid) > _VERIFY_RTOL \
                    else (lo, mid)
            g = max(g, hi)
    return worst[0], worst[1], g


def _check_options(backoff: float, prefilter) -> None:
    if not (np.isfinite(backoff) and 0 < backoff < 1):
        raise DimensionError(f"backoff={backoff!r} must be in (0, 1) for a rate-bounded design "
                             "(e.g. 1e-2)")
    if prefilter is not None:
        raise InvalidOptionError(
            "prefilter is not supported with a parameter-dependent Lyapunov function; append "
            "it first with robustctl.lpv.add_prefilter(psys, W, ncon)"
        )


def rate_bounded_hinfsyn(psys, nmeas: int, ncon: int, *, lyapunov: str, rate_bounds, grid,
                         basis, solver: str, backoff: float, prefilter=None,
                         verbose: bool = False) -> RateBoundedResult:
    """The rate-bounded design behind ``lpv_hinfsyn(..., lyapunov="affine" | "basis")``."""
    psys = check_polytope(psys, "psys_generalized")
    _check_options(backoff, prefilter)
    form = lyapunov_form(psys, lyapunov, basis)
    nu = check_rate_bounds(rate_bounds, psys.nparams, lyapunov)
    pts = model_grid(psys, form, grid)
    cp, name = cvx(solver)
    t0 = time.perf_counter()
    verts = partition(psys, nmeas, ncon)
    require_constant(verts, psys)
    scale_pts = grid_points(form.lower, form.upper, 2)
    t = common_scaling([(v.A, np.hstack([v.B1, v.B2]), np.vstack([v.C1, v.C2]))
                        for v in _parts_at(psys, verts, scale_pts, np.ones(psys.nstates))])
    prob = _Problem(cp, name, psys, verts, form, nu, pts, t)
    Rk, Sk, gopt, rho = _optimum(prob, verbose)
    step = _balance(prob, Rk, Sk)
    if np.any(step != 1):
        prob = _Problem(cp, name, psys, verts, form, nu, pts, t * step)
        try:
            Rk, Sk, gopt, rho = _optimum(prob, verbose)
        except (SolverError, InfeasibleError):
            prob = _Problem(cp, name, psys, verts, form, nu, pts, t)
    _log(verbose, f"rate-bounded gamma* = {gopt:.6g} on {len(prob.pts)} grid points")
    check_pts = check_grid(psys, form)
    eps, rounds = backoff, 0
    for _ in range(_ROUNDS + 8):
        g1, g2 = (1 + eps / 2) * gopt, (1 + eps) * gopt
        for bounded in (False, True):
            try:
                Rk, Sk, how = _conditioned(prob, g1, bounded)
            except (SolverError, InfeasibleError):
                worst, where, gcert = np.inf, prob.pts[0], np.inf
                continue
            worst, where, gcert = _check(prob, Rk, Sk, g2, check_pts)
            if np.isfinite(gcert) and gcert <= g2 * (1 + 1e-3):
                break
        if np.isfinite(gcert) and gcert <= g2 * (1 + 1e-3):
            break
        new = not np.any(np.all(np.isclose(prob.pts, where, rtol=1e-12, atol=0), axis=1))
        if new and rounds < _ROUNDS:
            rounds += 1
            _log(verbose, f"check failed at p = {np.round(where, 6).tolist()} (residual "
                          f"{worst:.3g}); adding it to the grid")
            prob.add_points(np.atleast_2d(where))
            Rk, Sk, gopt, rho = _optimum(prob, verbose)
            continue
        if 4 * eps > _MAX_BACKOFF:
            raise SolverError(
                f"no certified controller up to backoff = {eps:g} (worst residual {worst:.3g} "
                f"at p = {np.asarray(where).tolist()}); try a finer grid or another basis"
            )
        eps *= 4
    else:
        raise SolverError("the cutting-plane loop did not converge; give a finer grid")
    how = (f"eps = {eps:g}: {how}; checked on {len(check_pts)} points x {len(prob.pdots)} rate "
           f"corners" + ("" if rho is None else f"; gamma* with R, S <= {rho:g} I"))
    return RateBoundedResult(
        gamma=float(gcert), gamma_opt=float(gopt), lyapunov=lyapunov, form=form,
        rate_bounds=nu, grid=prob.pts.copy(), check_points=check_pts, R_coeffs=np.stack(Rk),
        S_coeffs=np.stack(Sk), scaling=prob.t, backoff=eps, conditioning=how, plant=psys,
        nmeas=nmeas, ncon=ncon, D22=verts[0].D22.copy(), solver=name,
        seconds=time.perf_counter() - t0,
    )
