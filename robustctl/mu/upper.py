"""Fast μ upper bound: the mixed D,G-scaling bound, optimised for a stack of matrices at once.

The bound (Fan, Tits & Doyle 1991, in the LMI form of Young 1993): μ_Δ(M) ≤ β whenever

    Mᴴ D_c M + j (G M − Mᴴ Gᴴ) − β² D_r ≤ 0

for scalings D (Hermitian positive definite, commuting with Δ; ``D_c`` on M's rows, ``D_r`` on its
columns) and G (Hermitian, on the real blocks only). Writing ``D = L Lᴴ``, ``M̃ = L_cᴴ M L_r^{-ᴴ}``
and ``G̃ = L_r^{-1} G L_c^{-ᴴ}``, the smallest such β² is λ_max(H) with

    H = M̃ᴴ M̃ + j (G̃ M̃ − M̃ᴴ G̃ᴴ).

With no real block G vanishes and λ_max(H) = σ̄(D^{1/2} M D^{-1/2})²: the classical D-scaling bound.
The minimum of λ_max over (D, G) is a generalized-eigenvalue problem (quasi-convex), solved here by
BFGS on the soft maximum ``t·log Σ exp(λ_i/t)`` with the temperature t lowered in stages, every
matrix of the stack advancing in the same vectorised step. Starting point: Osborne balancing of
the block norms. Any (D, G) gives a valid bound, so the returned bound is λ_max at the final point.
With diagonal scalings (no repeated scalar block) the BFGS point is then polished by Newton steps
with the exact Hessian (:mod:`robustctl.mu.upper_newton`), kept only where the bound drops; with
``newton=True`` (the frequency sweep's schedule) BFGS runs at the first temperature only and
Newton path-following does the rest, which on bench/mu.py's 16-block problem is tighter than the
full BFGS schedule with the polish, at about 70 % of its cost.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._threads import map_chunks, stack_chunks
from ._smooth import _STEP_TIERS, _objective, _scaled, _value
from .layout import Layout

__all__ = [
    "UpperSolution",
    "osborne_start",
    "polish_upper",
    "start_value",
    "start_vectors",
    "upper_bound",
    "upper_bound_from",
]

# Temperatures of the soft maximum, relative to the current λ_max; the last one sets the optimality
# gap (≤ t·log n, i.e. a few 1e-6 relative on β).
_TEMPERATURES = (1e-2, 1e-4, 1e-6)
_WARM_TEMPERATURES = (1e-4, 1e-6)
# Diagonal scalings (every scalar block unrepeated): Newton polish at this temperature after BFGS,
# at most _NEWTON_ITER steps (on bench/mu.py's 16-block problem 10 steps give 3/4 of the gain of
# 40 steps and a second stage at 1e-7, for a third of the time).
_NEWTON = (1e-6,)
_NEWTON_ITER = 10
# ``upper_bound(..., newton=True)`` with diagonal scalings: BFGS at the first temperature only, then
# Newton path-following at these temperatures, at most _PATH_ITER steps each. On bench/mu.py's
# 16-block problem (300 frequencies), against the better of a cold and a warm BFGS solve with the
# polish: 7e-5 lower on average, at most 9.3e-5 higher. (1e-4, 1e-6) or 10 steps end 1e-4 higher
# at the peak's grid point; 40 or 30 BFGS steps before Newton up to 1.8e-3 or 3.6e-3 higher,
# Newton from the Osborne start up to 4.3e-3 higher.
_PATH = (1e-3, 1e-6)
_PATH_ITER = 15
# Box on the parameters: D ratios up to e^{±2·25} and |G̃| up to sinh(15) ≈ 1.6e6 σ̄(M). Optimal
# scalings at infinity (decoupled blocks) are approached to ~1e-6 relative inside it, and the
# eigenvalue problems stay well conditioned.
_LOG_BOUND = 25.0
_G_BOUND = 15.0


@dataclass(frozen=True)
class UpperSolution:
    """Upper bounds of a stack and the optimal scaling parameters (internal)."""

    upper: np.ndarray  # (N,)
    theta: np.ndarray  # (N, p): parameters in the units of :class:`Layout` (G̃ times g_scale)
    g_scale: np.ndarray  # (N,): G̃ = g_scale · unpack_g(theta)
    top: np.ndarray  # (N, nr): top eigenvector of H (in the scaled coordinates)


def osborne_start(layout: Layout, M: np.ndarray, sweeps: int = 12) -> np.ndarray:
    """Log-scalings balancing the block Frobenius norms (Osborne), stack (N, p) of parameters."""
    k = len(layout.blocks)
    N = M.shape[0]
    theta = np.zeros((N, layout.n_params))
    if k == 1:
        return theta
    nb = np.empty((N, k, k))
    for i, cs in enumerate(layout.csl):
        for j, rs in enumerate(layout.rsl):
            nb[:, i, j] = np.linalg.norm(M[:, cs, rs], axis=(1, 2))
    nb[:, np.arange(k), np.arange(k)] = 0.0
    sq = nb**2 + 1e-30 * (1.0 + np.max(nb**2, axis=(1, 2), keepdims=True))
    e = np.ones((N, k))  # e = d², scaled entries (d_i/d_j) m_ij
    for _ in range(sweeps):
        num = np.einsum("ni,nik->nk", e, sq)
        den = np.einsum("nkj,nj->nk", sq, 1.0 / e)
        e = np.sqrt(e * np.sqrt(num / den))  # damped Jacobi update of e_k² = num/den
        e = e / e[:, -1:]
    x = 0.5 * np.log(e)
    for i, idx in enumerate(layout.d_index):
        b = layout.blocks[i]
        diag_cols = [c for c in idx if np.any(layout.log_c[:, c])]
        for c in diag_cols[: b.repeats]:
            theta[:, c] = x[:, i]
    return theta


def _line_search(layout, M, theta, f, g, d, slope, consts, box):
    """Largest tier step meeting Armijo's condition, for each matrix of the stack."""
    n, p = theta.shape
    new_t, new_f, new_g = theta.copy(), f.copy(), g.copy()
    todo = np.arange(n)
    for tier, steps in enumerate(_STEP_TIERS):
        m = steps.size
        trial = theta[todo, None, :] + steps[None, :, None] * d[todo, None, :]
        trial = np.clip(trial, -box, box).reshape(-1, p)
        rep = [np.repeat(c[todo], m, axis=0) for c in consts]
        if tier == 0:  # the full step is usually taken: its gradient comes with its value
            ft, gt, _, _ = _objective(layout, np.repeat(M[todo], m, axis=0), trial, *rep)
        else:  # shorter steps: values only, the gradient at the accepted one below
            ft = _value(layout, np.repeat(M[todo], m, axis=0), trial, *rep)
        ft = ft.reshape(-1, m)
        ok = ft <= f[todo, None] + 1e-4 * steps[None, :] * slope[todo, None]
        ok &= np.isfinite(ft)
        hit = np.any(ok, axis=1)
        first = np.argmax(ok, axis=1)
        acc = todo[hit]
        pick = np.flatnonzero(hit) * m + first[hit]
        new_t[acc] = trial[pick]
        if tier == 0:
            new_f[acc], new_g[acc] = ft.reshape(-1)[pick], gt[pick]
        elif acc.size:
            new_f[acc], new_g[acc], _, _ = _objective(
                layout, M[acc], new_t[acc], *[c[acc] for c in consts]
            )
        todo = todo[~hit]
        if todo.size == 0:
            break
    failed = np.zeros(n, dtype=bool)
    failed[todo] = True
    return new_t, new_f, new_g, failed


def _bfgs_stage(layout, M, theta, g_scale, temp, scale, max_iter):
    """Batched damped BFGS (Powell) with backtracking on the soft maximum at fixed temperature.

    The Hessian model B is kept (not its inverse) so that Powell's damping can always update it:
    with backtracking only, many steps have sᵀy ≤ 0 and a skipped update stalls the descent.
    Parameters on the box with the gradient pushing outwards are held (projected steps).
    """
    N, p = theta.shape
    box = np.full(p, _LOG_BOUND)
    if layout.has_g:
        box[layout.g_columns] = _G_BOUND
    f, g, _, _ = _objective(layout, M, theta, g_scale, temp, scale)
    hess = np.broadcast_to(np.eye(p), (N, p, p)).copy()
    fresh = np.ones(N, dtype=bool)
    active = np.arange(N)
    for _ in range(max_iter):
        if active.size == 0:
            break
        a = active
        held = (np.abs(theta[a]) >= box - 1e-9) & (np.sign(theta[a]) * g[a] < 0)
        gf = np.where(held, 0.0, g[a])
        hb = np.where(held[:, :, None] | held[:, None, :], 0.0, hess[a])
        hb = hb + held[:, :, None] * np.eye(p)
        ridge = 1e-12 * np.abs(np.trace(hb, axis1=1, axis2=2)) / p + 1e-300
        d = -np.linalg.solve(hb + ridge[:, None, None] * np.eye(p), gf[..., None])[..., 0]
        slope = np.einsum("ni,ni->n", d, g[a])
        bad = ~(slope < 0)
        if np.any(bad):
            hess[a[bad]] = np.eye(p)
            d[bad] = -gf[bad]
            slope[bad] = -np.einsum("ni,ni->n", gf[bad], gf[bad])
        new_t, new_f, new_g, failed = _line_search(
            layout, M[a], theta[a], f[a], g[a], d, slope, (g_scale[a], temp[a], scale[a]), box
        )
        _damped_update(hess, a, fresh, new_t - theta[a], new_g - g[a])
        decrease = f[a] - new_f
        theta[a], f[a], g[a] = new_t, new_f, new_g
        done = (decrease <= 1e-12 * np.maximum(np.abs(new_f), 1e-12)) | (
            np.linalg.norm(np.where(held, 0.0, new_g), axis=1) <= 1e-10
        )
        done[failed] = True  # no acceptable step: at the minimum to working precision
        done |= new_f < 0  # soft max ≥ λ_max: λ_max < 0 proves μ = 0
        active = a[~done]
    return theta


def _damped_update(hess, a, fresh, s, y):
    """Powell-damped BFGS update of the Hessian models ``hess[a]`` in place."""
    ss = np.einsum("ni,ni->n", s, s)
    move = np.flatnonzero(ss > 1e-30)
    if move.size == 0:
        return
    s, y, rows = s[move], y[move], a[move]
    sy = np.einsum("ni,ni->n", s, y)
    first = fresh[rows] & (sy > 0)
    if np.any(first):  # scale the identity to the observed curvature (Shanno–Phua)
        yy = np.einsum("ni,ni->n", y[first], y[first])
        hess[rows[first]] = (yy / sy[first])[:, None, None] * np.eye(s.shape[1])
    fresh[rows] = False
    h = hess[rows]
    hs = np.einsum("nij,nj->ni", h, s)
    shs = np.maximum(np.einsum("ni,ni->n", s, hs), 1e-300)
    theta = np.where(sy < 0.2 * shs, 0.8 * shs / np.maximum(shs - sy, 1e-300), 1.0)
    r = theta[:, None] * y + (1.0 - theta)[:, None] * hs
    sr = np.maximum(np.einsum("ni,ni->n", s, r), 1e-300)
    h = (
        h
        - hs[:, :, None] * hs[:, None, :] / shs[:, None, None]
        + r[:, :, None] * r[:, None, :] / sr[:, None, None]
    )
    hess[rows] = 0.5 * (h + np.swapaxes(h, 1, 2))


def upper_bound(
    layout: Layout,
    M: np.ndarray,
    *,
    theta0: np.ndarray | None = None,
    warm: bool = False,
    max_iter: int = 60,
    polish: bool = True,
    newton: bool = False,
) -> UpperSolution:
    """Minimise the D,G bound for every matrix of the stack ``M`` (N, nc, nr).

    Each matrix is divided by its σ̄ first, so the computation for αM (α > 0) is that for M.
    With diagonal scalings the BFGS result is polished by Newton steps (:func:`polish_upper`)
    unless ``polish=False`` (a caller choosing between several solves polishes the chosen one).
    With diagonal scalings and ``newton=True``, BFGS runs at the first temperature only (none
    when ``warm``) and Newton path-following at the temperatures ``_PATH`` replaces the other
    stages and the polish (kept per matrix only where it lowers λ_max); without diagonal
    scalings ``newton`` has no effect. Either way the bound is λ_max at the returned scalings.

    A long stack of large matrices is solved in chunks on the threads of
    :func:`robustctl._threads.map_chunks` (:func:`robustctl._threads.stack_chunks`: the chunks
    depend on the stack's shape only).
    """
    theta0 = None if theta0 is None else np.asarray(theta0, dtype=float)
    chunks = stack_chunks(M.shape[0], max(M.shape[1:]))
    if len(chunks) == 1:
        return _upper_bound_stack(layout, M, theta0, warm, max_iter, polish, newton)
    parts = map_chunks(
        lambda c: _upper_bound_stack(layout, M[c], None if theta0 is None else theta0[c],
                                     warm, max_iter, polish, newton),
        chunks,
    )
    return UpperSolution(*(np.concatenate([getattr(s, f) for s in parts])
                           for f in ("upper", "theta", "g_scale", "top")))



def _upper_bound_stack(layout, M, theta0, warm, max_iter, polish, newton) -> UpperSolution:
    """:func:`upper_bound` on one stack, in this thread."""
    N = M.shape[0]
    sig = np.linalg.norm(M, ord=2, axis=(1, 2))
    zero = sig == 0.0
    unit = np.where(zero, 1.0, sig)
    M = M / unit[:, None, None]
    theta = osborne_start(layout, M) if theta0 is None else np.array(theta0, dtype=float)
    ones = np.ones(N)
    temps = _WARM_TEMPERATURES if warm else _TEMPERATURES
    path = newton and newton_polishes(layout)
    if path:
        temps = () if warm else temps[:1]
    for tau in temps if layout.n_params else ():
        _, _, lam, _ = _objective(layout, M, theta, ones, ones, ones)
        # μ = 0 is proved once λ_max(H) ≤ 0 (possible with real blocks): stop those matrices.
        live = np.flatnonzero((lam > 0) & ~zero)
        if live.size == 0:
            break
        theta[live] = _bfgs_stage(
            layout, M[live], theta[live], ones[live], np.full(live.size, tau), lam[live], max_iter
        )
    _, _, lam, top = _objective(layout, M, theta, ones, ones, ones)
    if path:
        theta, lam, top = _polish(layout, M, theta, lam, top, ~zero, _PATH, _PATH_ITER)
    elif polish and newton_polishes(layout):
        theta, lam, top = _polish(layout, M, theta, lam, top, ~zero)
    upper = unit * np.sqrt(np.maximum(lam, 0.0))
    return UpperSolution(upper=upper, theta=theta, g_scale=unit, top=top)


def polish_upper(layout: Layout, M: np.ndarray, sol: UpperSolution) -> UpperSolution:
    """``sol`` (from ``upper_bound(..., polish=False)`` on ``M``) with the Newton polish applied."""
    if not newton_polishes(layout):
        return sol
    unit = sol.g_scale
    Mn = M / unit[:, None, None]
    ones = np.ones(M.shape[0])
    _, _, lam, top = _objective(layout, Mn, sol.theta, ones, ones, ones)
    theta, lam, top = _polish(layout, Mn, sol.theta, lam, top, sol.upper > 0)
    upper = np.minimum(unit * np.sqrt(np.maximum(lam, 0.0)), sol.upper)
    return UpperSolution(upper=upper, theta=theta, g_scale=unit, top=top)


def _polish(layout, M, theta, lam, top, live, temps=_NEWTON, max_iter=_NEWTON_ITER):
    """Newton path-following from the BFGS end point; per matrix the smaller λ_max is kept.

    BFGS often ends at its iteration budget a few 1e-4 above the minimum; Newton steps with the
    exact Hessian (upper_newton) finish the descent where its model holds. Any scalings give a
    valid bound, so a matrix where Newton does not improve keeps the BFGS point.
    """
    from .upper_newton import newton_path

    live = np.flatnonzero(live & (lam > 0))
    if live.size == 0:
        return theta, lam, top
    box = np.full(layout.n_params, _LOG_BOUND)
    if layout.has_g:
        box[layout.g_columns] = _G_BOUND
    ones = np.ones(live.size)
    new = newton_path(layout, M[live], theta[live], temps, box, max_iter=max_iter)
    _, _, lam_n, top_n = _objective(layout, M[live], new, ones, ones, ones)
    better = lam_n < lam[live]
    sel = live[better]
    theta, lam, top = theta.copy(), lam.copy(), top.copy()
    theta[sel], lam[sel], top[sel] = new[better], lam_n[better], top_n[better]
    return theta, lam, top


def start_value(layout: Layout, M: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """λ_max(H) at the parameters ``theta`` (to choose between starting points)."""
    g_scale = np.maximum(np.linalg.norm(M, ord=2, axis=(1, 2)), 1e-300)
    ones = np.ones(M.shape[0])
    return _objective(layout, M, theta, g_scale, ones, ones)[2]


def newton_polishes(layout: Layout) -> bool:
    """Whether ``upper_bound`` polishes with Newton steps: diagonal scalings (upper_newton)."""
    return layout.low_c is None and layout.n_params > 0


def upper_bound_from(layout: Layout, M: np.ndarray, theta_prev: np.ndarray) -> UpperSolution:
    """The better of a cold solve (Osborne start) and a warm one from ``theta_prev``.

    Any scalings give a valid bound, so the smaller of the two is kept. Either run alone can stall
    on real blocks (G far out where μ vanished; a restart at a higher temperature from a good
    point can drift into such a valley), and rarely both do.
    """
    cold = upper_bound(layout, M, polish=False)
    warm = upper_bound(layout, M, theta0=theta_prev, warm=True, polish=False)
    pick = warm.upper < cold.upper
    best = UpperSolution(
        upper=np.where(pick, warm.upper, cold.upper),
        theta=np.where(pick[:, None], warm.theta, cold.theta),
        g_scale=cold.g_scale,
        top=np.where(pick[:, None], warm.top, cold.top),
    )
    return polish_upper(layout, M, best)


def start_vectors(
    layout: Layout, M: np.ndarray, sol: UpperSolution
) -> tuple[np.ndarray, np.ndarray]:
    """Power-iteration start (b, w) from the top eigenvector y of H at the optimal scalings.

    In the unscaled coordinates ``b = L_r^{-ᴴ} y`` and ``w = L_c M̃ y``: when σ̄ of the scaled matrix
    is simple at the optimum (the usual complex case) this pair is already the worst direction.
    """
    lc, _, lr_inv_h, mt, _ = _scaled(layout, M, sol.theta, sol.g_scale)
    y = sol.top
    b = np.einsum("nij,nj->ni", lr_inv_h, y)
    w = np.einsum("nij,nj->ni", lc, np.einsum("nij,nj->ni", mt, y))
    return b, w
