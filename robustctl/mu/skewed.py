"""The skewed μ test for a gain level: how far the uncertainty may grow before ‖F_u‖ reaches γ.

For a frequency-response matrix ``R = N(jω)`` with inputs ``(u_Δ, w)`` and outputs ``(y_Δ, z)``,
``σ̄(F_u(R, Δ)) < γ`` for every Δ of the structure with block norms ≤ α iff
``μ_Δe(R diag(α I, I/γ)) < 1`` with ``Δe = diag(Δ, Δp)`` (Packard & Doyle 1993: the main
loop theorem with only the uncertainty scaled). The μ upper bound of that matrix does not
decrease as α grows, so the largest α passing the test is found by bisection, every matrix of a
stack at once; a concrete perturbation reaching γ comes from the μ lower bound's direction,
scaled until the gain (evaluated exactly) reaches γ.
"""

from __future__ import annotations

import numpy as np

from ..uncertain import BlockStructure
from . import lower as _lower
from . import upper as _upper
from .layout import layout_of

__all__ = ["level_margins", "perturbation_reaching"]

_CAP = 1e4  # uncertainty factors beyond this count as unbounded


class _Test:
    """The upper-bound test ``μ̄(R diag(α I, I/γ)) ≤ 1`` on a stack, each matrix's D,G scalings
    kept to warm-start its next α (taken only where they start better than Osborne's)."""

    def __init__(self, layout, R, n_u, level):
        self.layout, self.R, self.n_u, self.level = layout, R, n_u, level
        self.theta = None

    def passes(self, idx, alpha):
        R = self.R[idx]
        col = np.concatenate([np.repeat(alpha[:, None], self.n_u, 1),
                              np.full((R.shape[0], R.shape[2] - self.n_u), 1.0 / self.level)], 1)
        M = R * col[:, None, :]
        cold = _upper.osborne_start(self.layout, M)
        if self.theta is None:
            sol = _upper.upper_bound(self.layout, M, theta0=cold)
            self.theta = np.zeros((self.R.shape[0], cold.shape[1]))
        else:
            prev = self.theta[idx]
            better = (_upper.start_value(self.layout, M, prev)
                      < _upper.start_value(self.layout, M, cold))
            start = np.where(better[:, None], prev, cold)
            sol = _upper.upper_bound(self.layout, M, theta0=start, warm=True)
        self.theta[idx] = sol.theta
        return sol.upper <= 1.0


def level_margins(R: np.ndarray, blocks: BlockStructure, level: float, rtol: float):
    """Brackets ``[lo, hi]`` of the largest α passing the μ upper-bound test for ``level``, per
    matrix of the stack ``R`` (K, y_Δ + z, u_Δ + w), to ``rtol`` where the least of them can
    be; elsewhere ``lo`` is only a lower bound (``hi`` may be ``inf``). Both 0 where the
    nominal gain reaches the level; ``inf`` when every matrix passes at α = 1e4."""
    n_u = blocks.m_shape[1]
    rows, cols = R.shape[2] - n_u, R.shape[1] - blocks.m_shape[0]
    test = _Test(layout_of(blocks.with_performance(rows, cols)), R, n_u, level)
    K = R.shape[0]
    every = np.arange(K)
    lo, hi = np.zeros(K), np.ones(K)
    ok = test.passes(every, hi)
    while ok.all() and hi[0] < _CAP:  # grow until some matrix fails: only those can be least
        lo[:], hi[:] = hi, 4.0 * hi
        ok = test.passes(every, hi)
    if ok.all():
        return np.full(K, np.inf), np.full(K, np.inf)
    lo[ok], hi[ok] = hi[ok], np.inf  # pass where another fails: not the least, not bracketed
    zero = ~ok & (lo == 0)
    if zero.any():  # an empty stack would reach the upper-bound kernel with no matrix
        zero[zero] = ~test.passes(np.flatnonzero(zero), np.zeros(int(zero.sum())))
    lo[zero], hi[zero] = 0.0, 0.0  # the nominal gain already reaches the level
    # coarse brackets where a matrix fails, then fine ones only where the least can be
    _bisect(test, lo, hi, max(rtol, 0.05), ~ok)
    _bisect(test, lo, hi, rtol, lo <= hi.min())
    return lo, hi


def _bisect(test, lo, hi, rtol, where):
    """Halve the brackets [lo, hi] in place where ``where``, to ``hi − lo <= rtol · hi``."""
    while True:
        act = np.flatnonzero(where & np.isfinite(hi) & (hi - lo > rtol * hi))
        if act.size == 0:
            return
        mid = 0.5 * (lo[act] + hi[act])
        good = test.passes(act, mid)
        lo[act[good]], hi[act[~good]] = mid[good], mid[~good]


def _gain(Rk, n_y, n_u, delta):
    n11, n12, n21, n22 = Rk[:n_y, :n_u], Rk[:n_y, n_u:], Rk[n_y:, :n_u], Rk[n_y:, n_u:]
    loop = np.eye(n_y) - n11 @ delta
    if np.linalg.cond(loop) > 1e12:
        return np.inf
    return float(np.linalg.norm(n22 + n21 @ delta @ np.linalg.solve(loop, n12), 2))


def perturbation_reaching(Rk: np.ndarray, bs: BlockStructure, level: float, alpha_fail: float,
                          seed: int):
    """(size, Δ): a perturbation (Σrows × Σcols) of least block-norm size found with
    ``σ̄(F_u(Rk, Δ)) ≥ level``, searched along the μ lower bound's directions at
    ``alpha_fail`` × (1, 1.25, 2); ``(inf, None)`` when none is found."""
    n_y, n_u = bs.m_shape
    layout = layout_of(bs.with_performance(Rk.shape[1] - n_u, Rk.shape[0] - n_y))
    rng = np.random.default_rng(seed)
    nr, nc = bs.delta_shape
    best = (np.inf, None)
    for scale in (1.0, 1.25, 2.0):
        a = alpha_fail * scale
        col = np.r_[np.full(n_u, a), np.full(Rk.shape[1] - n_u, 1.0 / level)]
        low = _lower.lower_bound(layout, (Rk * col[None, :])[None], rng=rng, restarts=6,
                                 samples=16)
        norm = _lower.block_norms(layout, low.delta)[0][: len(bs)].max(initial=0.0)
        if low.lower[0] == 0 or norm == 0:
            continue
        direction = low.delta[0][:nr, :nc] / norm  # unit size in the block norm
        ts = np.linspace(0.0, 2.0 * a, 201)[1:]
        hit = next((t for t in ts if _gain(Rk, n_y, n_u, t * direction) >= level), None)
        if hit is None:
            continue
        lo, hi = hit - ts[0], hit
        while hi - lo > 1e-10 * hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if _gain(Rk, n_y, n_u, mid * direction) >= level else (mid, hi)
        if hi < best[0]:
            best = (hi, hi * direction)
    return best
