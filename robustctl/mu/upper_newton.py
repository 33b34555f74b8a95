"""Newton polish of the D,G upper bound with diagonal scalings (every scalar block unrepeated).

The soft maximum ``f = t·log Σ exp(λ_i(H)/t)`` of :mod:`robustctl.mu.upper` is minimised by Newton
steps with its exact Hessian, at each temperature of a short decreasing schedule in turn (as a
barrier method follows its central path). The second derivative of the spectral function
(Daleckii–Krein; Lewis & Sendov 2001) is

    d²f[A, B] = Σ_ij Γ_ij Re(conj(Ã_ij) B̃_ij) − (1/t)·tr(W A)·tr(W B) + tr(W ∂²H),

with ``Ã = Vᴴ A V`` in H's eigenvectors V, ``π = softmax(λ/t)``, ``W = V diag(π) Vᴴ`` and the
divided differences ``Γ_ij = (π_i − π_j)/(λ_i − λ_j)`` (``π_i/t`` on ties). Only the rows of the
eigenvalues with π_i > 1e-10 enter. The derivatives are taken in (log D, G̃), where f is convex
in G̃ for fixed D. An indefinite Hessian (f is not convex jointly) has its eigenvalues replaced by
their moduli, floored, so every step descends; the steps are limited by a trust radius in the max
norm that follows the accepted steps, with Armijo backtracking.

Measured on bench/mu.py's 16-block problem: from the BFGS end point Newton lowers the bound by up
to 0.9 % (BFGS stops at its iteration budget); from a cold (Osborne) start or after a large drop in
temperature its quadratic model is poor near the nonsmooth optimum and many steps are rejected, so
per matrix it costs more than BFGS there. Hence its use: a polish after BFGS, whose result is kept
only where it is lower (:func:`robustctl.mu.upper.polish_upper`), or, in frequency sweeps, the
path from the end of the first BFGS stage (temperature 1e-2) on (``upper_bound(...,
newton=True)``), where its model already holds.
"""

from __future__ import annotations

import numpy as np

from ._smooth import _STEP_TIERS, _g_linear, _objective, _value
from .layout import Layout

__all__ = ["newton_path"]

# π_i below _ACTIVE leaves eigenvector i out of the Hessian (an error of that order); at most _K_MAX
# eigenvectors enter it (an approximate Hessian at high temperatures, where many are active).
_ACTIVE = 1e-10
_K_MAX = 6
_STOP = 1e-2  # a stage ends at a Newton decrement below _STOP·t (or _STOP_ABS: f ≈ 1)
_STOP_ABS = 1e-10
_FLOOR = 1e-9  # Hessian eigenvalues floored at this fraction of the largest modulus


def _conj_t(x):
    return np.conj(np.swapaxes(x, -1, -2))


def second_order(layout: Layout, M, theta, temp, scale):
    """Soft maximum f, its gradient and Hessian in the linear coordinates (log D, G̃), stack.

    ``theta`` is in the units of :class:`Layout` (G̃ entries as asinh); the derivatives are with
    respect to the G̃ entries themselves, in which f is convex for fixed D (H is affine in G̃):
    Newton's model is far better there than in the asinh coordinates, where G̃ grows
    exponentially.

    Only the k active eigenvectors enter (``W ≈ V_k diag(π_k) V_kᴴ`` up to 1e-10): every
    parameter costs O(k·n²), not O(n³).
    """
    lin, _ = _g_linear(layout, theta)
    N, p = theta.shape
    ec = np.exp(lin @ layout.log_c.T)
    er = np.exp(lin @ layout.log_r.T)
    mt = ec[:, :, None] * M / er[:, None, :]
    if layout.has_g:
        gt = layout.unpack_g(lin)
        e_h = np.conj(np.swapaxes(layout.g.T.reshape(p, layout.nr, layout.nc), 1, 2))
    else:
        gt = np.zeros((N, layout.nr, layout.nc), complex)
        e_h = np.zeros((p, layout.nc, layout.nr))
    h = _conj_t(mt) @ mt
    gm = gt @ mt
    h = h + 1j * (gm - _conj_t(gm))
    h = 0.5 * (h + _conj_t(h)) / scale[:, None, None]
    lam, vec = np.linalg.eigh(h)
    t = temp[:, None]
    w = np.exp((lam - lam[:, -1:]) / t)
    pi = w / w.sum(axis=1, keepdims=True)
    f = lam[:, -1] + temp * np.log(w.sum(axis=1))
    k = min(max(int(np.max(np.sum(pi > _ACTIVE, axis=1))), 1), _K_MAX)
    va, pa = vec[:, :, -k:], pi[:, -k:]
    kmat = mt - 1j * _conj_t(gt)
    mv, kv = mt @ vec, kmat @ vec
    mva, kva = mv[..., -k:], kv[..., -k:]
    ct = layout.log_c.T[None, :, :, None]  # (1, p, nc, 1)
    rt = layout.log_r.T[None, :, :, None]
    # B_a = ∂M̃/∂θ_a · V_k, with ∂M̃/∂θ_a = diag(c_a) M̃ − M̃ diag(r_a)
    b_a = ct * mva[:, None] - mt[:, None] @ (rt * va[:, None])
    x = _conj_t(kva) @ mt  # (N, k, nr)
    ve = _conj_t(e_h[None] @ va[:, None])  # V_kᴴ E_a, (N, p, k, nc)
    a_t = _conj_t(b_a) @ kv[:, None]  # V_kᴴ (∂M̃ᴴ K + Kᴴ ∂M̃ + j(E M̃ − M̃ᴴ Eᴴ)) V
    a_t += _conj_t(ct * kva[:, None]) @ mv[:, None]
    a_t -= (x[:, None] * np.swapaxes(rt, 2, 3)) @ vec[:, None]
    a_t += 1j * (ve @ mv[:, None] - (_conj_t(mva)[:, None] @ e_h[None]) @ vec[:, None])
    a_t /= scale[:, None, None, None]
    n = lam.shape[1]
    diag = a_t[:, :, np.arange(k), n - k + np.arange(k)].real  # (N, p, k)
    grad_k = np.einsum("npk,nk->np", diag, pa)  # the gradient from the k eigenvectors
    wmat = (vec * pi[:, None, :]) @ _conj_t(vec)
    prod = np.real(mt * np.conj(2.0 * kmat @ wmat))
    grad = prod.sum(axis=2) @ layout.log_c - prod.sum(axis=1) @ layout.log_r
    if layout.has_g:
        grad_g = -2j * wmat @ _conj_t(mt)
        grad += np.real(grad_g.reshape(N, -1) @ layout.g.conj())
    grad /= scale[:, None]
    gam = _divided(lam[:, -k:, None], lam[:, None, :], pa[:, :, None], pi[:, None, :], t)
    weight = np.full((1, k, n), 2.0)
    weight[0, :, -k:] = 1.0  # pairs inside the active set are met twice in the full sum
    gw = gam * weight
    ar = np.concatenate([a_t.real, a_t.imag], axis=-1).reshape(N, p, -1)
    gw2 = np.concatenate([gw, gw], axis=-1).reshape(N, 1, -1)
    hess = (ar * gw2) @ np.swapaxes(ar, 1, 2)
    hess -= grad_k[:, :, None] * grad_k[:, None, :] / temp[:, None, None]
    wk = (kva * pa[:, None, :]) @ _conj_t(va)  # K W
    hess += _curvature(layout, mt, b_a, wk, ve, pa) / scale[:, None, None]
    return f, grad, 0.5 * (hess + np.swapaxes(hess, 1, 2))


def _divided(li, lj, pi_i, pi_j, t):
    """(π_i − π_j)/(λ_i − λ_j) evaluated stably (π_i/t at λ_i = λ_j)."""
    t = t[:, :, None]
    delta = np.abs(li - lj) / t
    hi = np.where(li >= lj, pi_i, pi_j)
    small = delta < 1e-8
    safe = np.where(small, 1.0, delta)
    return hi / t * np.where(small, 1.0 - 0.5 * delta, -np.expm1(-safe) / safe)


def _curvature(layout, mt, b_a, kw, ve, pa):
    """tr(W ∂²H/∂θ_a∂θ_b) in the linear coordinates (G̃ entries themselves), W of rank k."""
    N, p = b_a.shape[:2]
    c, r = layout.log_c, layout.log_r
    prod = np.real(mt * np.conj(2.0 * kw))  # (N, nc, nr)
    # Σ_kl u^a_kl u^b_kl P_kl with u^a_kl = c_ka − r_la
    cpr = c.T @ prod @ r
    out = (c.T * prod.sum(axis=2)[:, None, :]) @ c + (r.T * prod.sum(axis=1)[:, None, :]) @ r
    out -= cpr + np.swapaxes(cpr, 1, 2)
    # 2 Re tr(W ∂M̃_aᴴ ∂M̃_b) = 2 Σ_i π_i Re⟨B_a e_i, B_b e_i⟩
    bw = (b_a * np.sqrt(pa)[:, None, None, :]).reshape(N, p, -1)
    out += 2.0 * (bw.real @ np.swapaxes(bw.real, 1, 2) + bw.imag @ np.swapaxes(bw.imag, 1, 2))
    if layout.has_g:
        # tr(W j(E_b ∂M̃_a − ∂M̃_aᴴ E_bᴴ)) = −2 Im Σ_i π_i (V_kᴴ E_b)_i· (B_a)_·i
        bt = (np.swapaxes(b_a, 2, 3) * pa[:, None, :, None]).reshape(N, p, -1)
        cross = -2.0 * np.imag(bt @ np.swapaxes(ve.reshape(N, p, -1), 1, 2))
        out += cross + np.swapaxes(cross, 1, 2)
    return out


def _step(hess, grad, held, radius):
    """Newton direction with the Hessian made positive definite; held parameters stay fixed."""
    hb = np.where(held[:, :, None] | held[:, None, :], 0.0, hess)
    gf = np.where(held, 0.0, grad)
    ev, evec = np.linalg.eigh(hb)
    mod = np.abs(ev)
    floor = _FLOOR * np.max(mod, axis=1, keepdims=True) + 1e-300
    mod = np.maximum(mod, floor)
    coef = np.einsum("npi,np->ni", evec, gf) / mod
    d = -np.einsum("npi,ni->np", evec, coef)
    d = np.where(held, 0.0, d)
    # a step longer than the radius in some parameter is shortened (a trust region, max norm)
    d *= np.minimum(1.0, radius / np.maximum(np.max(np.abs(d), axis=1), 1e-300))[:, None]
    decrement = -np.einsum("np,np->n", d, gf)
    return d, decrement


def _to_theta(layout, y):
    theta = y.copy()
    if layout.has_g:
        theta[:, layout.g_columns] = np.arcsinh(y[:, layout.g_columns])
    return theta


def _backtrack(layout, M, y, f, d, slope, temp, scale, box):
    """Armijo backtracking along y + s·d over the tiers of shorter steps (the full one failed)."""
    n, p = y.shape
    new_y, failed = y.copy(), np.ones(n, dtype=bool)
    todo = np.arange(n)
    for steps in _STEP_TIERS[1:]:
        m = steps.size
        trial = np.clip(y[todo, None, :] + steps[None, :, None] * d[todo, None, :], -box, box)
        trial = trial.reshape(-1, p)
        rep = [np.repeat(c[todo], m, axis=0) for c in (np.ones(n), temp, scale)]
        ft = _value(layout, np.repeat(M[todo], m, axis=0), _to_theta(layout, trial), *rep)
        ft = ft.reshape(-1, m)
        ok = (ft <= f[todo, None] + 1e-4 * steps[None, :] * slope[todo, None]) & np.isfinite(ft)
        hit = np.any(ok, axis=1)
        pick = np.flatnonzero(hit) * m + np.argmax(ok, axis=1)[hit]
        new_y[todo[hit]] = trial[pick]
        failed[todo[hit]] = False
        todo = todo[~hit]
        if todo.size == 0:
            break
    return new_y, failed


def newton_path(
    layout: Layout,
    M: np.ndarray,
    theta: np.ndarray,
    temps: tuple,
    box: np.ndarray,
    *,
    max_iter: int = 40,
) -> np.ndarray:
    """Minimise the soft maximum at each temperature of ``temps`` in turn by damped Newton steps.

    At the start of each stage H is divided by its current λ_max (so f ≈ 1 and the temperatures
    are relative); a matrix with λ_max ≤ 0 has μ = 0 proved and is left alone. A stage ends for a
    matrix when the Newton decrement is below _STOP·t (f is then within about that of the stage's
    minimum) or no step decreases f. ``box`` bounds θ (G̃ in asinh units, as in upper.py).
    """
    N, p = theta.shape
    ones = np.ones(N)
    ybox = box.astype(float).copy()
    if layout.has_g:
        ybox[layout.g_columns] = np.sinh(box[layout.g_columns])
    y = theta.copy()
    if layout.has_g:
        y[:, layout.g_columns] = np.sinh(theta[:, layout.g_columns])
    for tau in temps:
        lam = _objective(layout, M, _to_theta(layout, y), ones, ones, ones)[2]
        scale = np.where(lam > 0, lam, 1.0)
        temp = np.full(N, tau)
        active = np.flatnonzero(lam > 0)
        f, g, hess = np.zeros(N), np.zeros((N, p)), np.zeros((N, p, p))
        radius = np.ones(N)
        if active.size:
            f[active], g[active], hess[active] = second_order(
                layout, M[active], _to_theta(layout, y[active]), temp[active], scale[active]
            )
        for _ in range(max_iter):
            if active.size == 0:
                break
            a = active
            held = (np.abs(y[a]) >= ybox * (1 - 1e-12)) & (np.sign(y[a]) * g[a] < 0)
            d, dec = _step(hess[a], g[a], held, radius[a])
            move = dec > max(_STOP * tau, _STOP_ABS)
            a, d, dec = a[move], d[move], dec[move]
            if a.size == 0:
                break
            # the full step first, with the derivatives the next step needs
            trial = np.clip(y[a] + d, -ybox, ybox)
            ft, gt, ht = second_order(layout, M[a], _to_theta(layout, trial), temp[a], scale[a])
            ok = np.isfinite(ft) & (ft <= f[a] - 1e-4 * dec)
            old_f = f[a]
            acc = a[ok]
            size = np.max(np.abs(d), axis=1)
            # the radius follows the steps: doubled after a full step, a quarter of a failed one
            radius[a] = np.where(ok, np.minimum(np.maximum(2 * size, radius[a]), 1e3), size / 4)
            y[acc], f[acc], g[acc], hess[acc] = trial[ok], ft[ok], gt[ok], ht[ok]
            failed = np.zeros(a.size, dtype=bool)
            rej = a[~ok]
            if rej.size:
                new_y, fail = _backtrack(
                    layout, M[rej], y[rej], f[rej], d[~ok], -dec[~ok], temp[rej], scale[rej], ybox
                )
                y[rej] = new_y
                f[rej], g[rej], hess[rej] = second_order(
                    layout, M[rej], _to_theta(layout, new_y), temp[rej], scale[rej]
                )
                failed[~ok] = fail
            stalled = old_f - f[a] <= 1e-15 * np.abs(old_f)
            active = a[~(failed | stalled | (f[a] < 0))]
    return _to_theta(layout, y)
