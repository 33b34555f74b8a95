"""Worst-case performance versus uncertainty size (thesis Fig. 4.38).

For an uncertainty level α (a fraction of the modelled uncertainty: every block norm ≤ α), the
worst-case gain ``γ(α) = max ‖F_u(N, Δ)‖∞`` over such Δ is bounded through the skewed μ test:
``‖F_u(N(jω), Δ)‖ < γ`` for all those Δ iff ``μ_Δe(N(jω) diag(α I, I/γ)) < 1`` (Δ scaled to the
unit ball, the performance block to 1/γ). Per frequency and level, the least γ passing the test
with the μ upper bound is found by bisection in log γ — every (level, frequency) pair of the grid
advancing together, each step started from the previous one's scalings where they beat
Osborne's (with the full soft-max schedule: a cold-tempered restart far away can stall) — and
the curve is the maximum over frequency. A lower curve comes from concrete perturbations: the μ
lower bound's Δ at the worst frequency, scaled to the level, gives ``σ̄(F_u(N(jω), Δ))`` exactly.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from .._summary import Summarized, Summary, num
from .._threads import single_blas_thread
from .._validate import frequencies
from ..progress import log_progress
from ..uncertain import BlockStructure
from . import lower as _lower
from . import upper as _upper
from .layout import layout_of
from .robust import _perf, _sub, analysis_model, check_stable, split_channels
from .sweep import _data, mussv

_log = logging.getLogger("robustctl.mu")

__all__ = ["WorstCaseGainCurve", "worst_case_gain_curve"]


@dataclass(frozen=True, repr=False)
class WorstCaseGainCurve(Summarized):
    """Worst-case weighted performance gain against the uncertainty level.

    Attributes
    ----------
    levels : ndarray
        Uncertainty levels α, as fractions of the modelled uncertainty (1 = the modelled set).
    upper : ndarray
        Guaranteed worst-case gain at each level (μ upper bound, max over the grid); ``inf`` where
        the level reaches the robust-stability limit at some grid frequency.
    lower : ndarray
        Gain reached by a concrete perturbation of that level (at ``omega_worst``).
    omega_worst : ndarray
        Grid frequency of the worst upper bound at each level [rad/s].
    rs_limit : float
        1/peak μ_RS (upper bound): the level up to which stability is guaranteed.
    perturbations : list
        Per level, the uncertainty part of the concrete perturbation (Σrows × Σcols), or None.
    """

    levels: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    omega_worst: np.ndarray
    rs_limit: float
    perturbations: list

    def _summary(self) -> Summary:
        lv = np.asarray(self.levels, dtype=float)
        rows = [("levels", f"{lv.size} levels, {num(lv.min(), 3)} … {num(lv.max(), 3)}"
                           if lv.size else "none"),
                ("RS limit", f"level {num(self.rs_limit)} (stability guaranteed below)")]
        head = f"{lv.size} levels, RS limit {num(self.rs_limit)}"
        at_one = np.flatnonzero(np.isclose(lv, 1.0))
        if at_one.size:
            i = int(at_one[0])
            gain = f"∈ [{num(self.lower[i])}, {num(self.upper[i])}]"
            rows.insert(0, ("at level 1", f"worst-case gain {gain} at "
                                          f"{num(self.omega_worst[i], 4)} rad/s"))
            head = f"worst-case gain at level 1 {gain}, RS limit {num(self.rs_limit)}"
        return Summary("worst-case gain curve", head, tuple(rows),
                       ("levels", "upper", "lower", "omega_worst", "perturbations"))


def _bisect(layout, R, alpha, n_u, lo, rtol, cap):
    """Least γ with μ̄(R diag(α, 1/γ)) ≤ 1 for each matrix of the stack (vectorised log-bisection).

    Returns (γ passing the test, γ failing it), ``inf`` where the cap is reached (beyond RS).
    """
    n_w = R.shape[2] - n_u

    def mu(idx, gamma, theta):
        col = np.concatenate(
            [np.repeat(alpha[idx, None], n_u, 1), np.repeat(1 / gamma[:, None], n_w, 1)], 1
        )
        Mi = R[idx] * col[:, None, :]
        if theta is not None:  # the previous trial's scalings, where they beat Osborne's
            cold = _upper.osborne_start(layout, Mi)
            better = _upper.start_value(layout, Mi, theta) < _upper.start_value(layout, Mi, cold)
            theta = np.where(better[:, None], theta, cold)
        sol = _upper.upper_bound(layout, Mi, theta0=theta)  # full schedule: γ steps are large
        return sol.upper, sol.theta

    everyone = np.arange(R.shape[0])
    hi = 2.0 * lo
    val, theta = mu(everyone, hi, None)
    for _ in range(40):  # bracket: grow hi until the test passes (or the cap: beyond RS there)
        grow = np.flatnonzero((val > 1.0) & (hi < cap))
        if grow.size == 0:
            break
        lo[grow] = hi[grow]
        hi[grow] *= 4.0
        val[grow], theta[grow] = mu(grow, hi[grow], theta[grow])
    finite = val <= 1.0
    while True:
        act = np.flatnonzero(finite & (hi > lo * (1 + rtol)))
        if act.size == 0:
            break
        mid = np.sqrt(lo[act] * hi[act])
        v, th = mu(act, mid, theta[act])
        ok = v <= 1.0
        hi[act[ok]], theta[act[ok]] = mid[ok], th[ok]
        lo[act[~ok]] = mid[~ok]
    return np.where(finite, hi, np.inf), lo


def worst_case_gain_curve(
    N,
    blocks=None,
    perf_shape=None,
    omega=None,
    *,
    levels=None,
    n_levels: int = 12,
    rtol: float = 1e-3,
    seed: int = 0,
    verbose: bool = False,
) -> WorstCaseGainCurve:
    """Worst-case performance gain as the uncertainty is scaled from 0 to the RS limit.

    Parameters
    ----------
    N : GeneralizedPlant or StateSpace
        Stable closed loop, inputs ``(u_Δ, w)``, outputs ``(y_Δ, z)`` (as :func:`robust_analysis`;
        a GeneralizedPlant brings the blocks and performance shape).
    blocks : BlockStructure or list of block tuples, optional
        The uncertainty blocks only (needed with a StateSpace).
    perf_shape : (rows, cols), optional
        The performance block (dim w, dim z) (needed with a StateSpace).
    omega : array_like, optional
        Frequency grid [rad/s]: a non-empty 1-D array of finite values ``>= 0``.
    levels : array_like, optional
        Uncertainty levels (fractions of the modelled uncertainty). Default: ``n_levels`` points
        from 0 to 0.97 × the RS limit.
    rtol : float
        Relative accuracy of the bisection on the gain.
    seed : int
        Seed of the lower-bound searches.
    verbose : bool
        Print a line with the sizes and the time on stderr (logger ``robustctl.mu``).

    Returns
    -------
    WorstCaseGainCurve

    Raises
    ------
    DimensionError
        Channel counts that do not match ``blocks`` and ``perf_shape``, NaN/inf coefficients in
        N, or a bad ``omega`` (see :func:`robust_analysis`).
    AssumptionError
        N is not stable (unstable or marginal).

    Examples
    --------
    >>> import control
    >>> N = control.ss([[-1.0]], [[1.0, 1.0]], [[0.5], [0.2]], [[0.0, 0.0], [0.0, 0.0]])
    >>> c = worst_case_gain_curve(
    ...     N, [("real", 1)], (1, 1), [0.0, 1.0], levels=[0.0, 1.0], verbose=False
    ... )
    >>> [round(float(g), 3) for g in c.upper]  # 0.2/(1 − 0.5 α) at ω = 0
    [0.2, 0.4]
    >>> [round(float(g), 3) for g in c.lower]  # reached by δ = α
    [0.2, 0.4]
    """
    start = time.perf_counter()
    N, bs, perf_shape = analysis_model(N, blocks, perf_shape, "worst_case_gain_curve")
    omega = None if omega is None else frequencies("omega", omega)
    n_y, n_u = split_channels(N, bs, perf_shape)
    rows, cols = _perf(perf_shape)
    check_stable(N)
    rs = mussv(_sub(N, slice(0, n_y), slice(0, n_u)), bs, omega, refine=True, seed=seed)
    w = rs.omega
    rs_limit = np.inf if rs.peak_upper == 0 else 1.0 / rs.peak_upper
    if levels is None:
        top = 0.97 * rs_limit if np.isfinite(rs_limit) else 1.0
        levels = np.linspace(0.0, top, n_levels)
    levels = np.asarray(levels, dtype=float)
    _, resp, _ = _data(N, w)
    full = bs.with_performance(rows, cols)
    layout = layout_of(full)
    J, K = levels.size, w.size
    R = np.tile(resp, (J, 1, 1))
    alpha = np.repeat(levels, K)
    nominal = np.linalg.norm(resp[:, n_y:, n_u:], ord=2, axis=(1, 2))
    lo0 = np.tile(np.maximum(nominal, 1e-12 * (1 + nominal.max())), J)
    with single_blas_thread():
        gam, gam_lo = _bisect(layout, R, alpha, n_u, lo0.copy(), rtol, 1e8 * lo0.max())
        gam, gam_lo = gam.reshape(J, K), gam_lo.reshape(J, K)
        upper = gam.max(axis=1)
        worst = np.argmax(gam, axis=1)
        lower, perts = _concrete(layout, bs, resp, levels, worst, gam_lo, n_y, n_u, seed)
    log_progress(_log, f"worst_case_gain_curve: {J} levels × {K} frequencies, RS limit "
                 f"{rs_limit:.4g} ({time.perf_counter() - start:.2f} s)", verbose=verbose)
    return WorstCaseGainCurve(levels, upper, lower, w[worst], float(rs_limit), perts)


def _concrete(layout, bs: BlockStructure, resp, levels, worst, gam_lo, n_y, n_u, seed):
    """Gains of concrete perturbations: the μ lower bound's Δ at (level, worst ω), scaled to α."""
    rng = np.random.default_rng(seed)
    lower, perts = np.zeros(levels.size), []
    nr, nc = bs.delta_shape
    for j, (alpha, k) in enumerate(zip(levels, worst, strict=True)):
        Rk = resp[k]
        g = gam_lo[j, k]
        Mk = Rk * np.r_[np.full(n_u, alpha), np.full(Rk.shape[1] - n_u, 1 / g)][None, :]
        low = _lower.lower_bound(layout, Mk[None], rng=rng, restarts=4, samples=16)
        d = low.delta[0][:nr, :nc]
        scale = _lower.block_norms(layout, low.delta)[0][: len(bs)].max(initial=0.0)
        if alpha == 0 or low.lower[0] == 0 or scale == 0:
            delta = np.zeros((nr, nc), complex)
        else:
            delta = alpha * d / scale
        n11, n12, n21, n22 = Rk[:n_y, :n_u], Rk[:n_y, n_u:], Rk[n_y:, :n_u], Rk[n_y:, n_u:]
        fu = n22 + n21 @ delta @ np.linalg.solve(np.eye(n_y) - n11 @ delta, n12)
        lower[j] = np.linalg.norm(fu, 2)
        perts.append(delta)
    return lower, perts
