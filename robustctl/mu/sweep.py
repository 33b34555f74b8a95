"""μ over frequency: :func:`mussv` and its result :class:`MuResult`.

With diagonal scalings (no repeated scalar block) the upper bound of every grid point is one cold
solve, BFGS at the first soft-max temperature then Newton path-following
(``upper_bound(..., newton=True)``), all points advancing together in one vectorised optimisation.
Otherwise it is solved on every ``stride``-th grid point first and the points in between keep the
better of a cold solve and one started from the scalings of their nearest solved neighbour (warm
start, fewer soft-max stages). :attr:`MuResult.peak_gap` tells how far
apart the peak's bounds are; :func:`robustctl.mu.mu_branch_and_bound` tightens them at one
frequency. Lower bounds start from the upper bound's
worst direction at each frequency plus seeded random starts. For a system, the peak of the upper
bound is then refined between grid points (three 33-point zooms), and the
lower bound at its peak gets the local ascent of :func:`robustctl.mu.lower.polish`.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from .._summary import Summarized, Summary, num, structure
from .._threads import single_blas_thread
from .._validate import finite_lti, frequencies
from ..errors import DimensionError
from ..frequency import log_grid, system_response
from ..progress import log_progress
from . import lower as _lower
from . import upper as _upper
from .bounds import as_structure, check_matrices, scalings
from .layout import layout_of

_log = logging.getLogger("robustctl.mu")

__all__ = ["MuResult", "mussv"]

_NEAR = 0.25  # relative distance of a neighbour's matrix below which its scalings are reused
_POLISH_NEAR_PEAK = 0.8  # grid points whose bound is above this fraction of the peak get polished


@dataclass(frozen=True, repr=False)
class MuResult(Summarized):
    """μ bounds over frequency.

    Attributes
    ----------
    omega : ndarray
        Frequencies [rad/s] of the grid.
    upper, lower : ndarray
        Bounds at each grid frequency.
    peak_upper, omega_peak : float
        Largest upper bound (grid and refinement) and its frequency.
    peak_lower, omega_peak_lower : float
        Largest lower bound and its frequency.
    delta_peak : ndarray or None
        Destabilising Δ at ``omega_peak_lower``: ``det(I − M(jω) delta_peak) = 0``,
        ``σ̄(delta_peak) = 1/peak_lower``.
    dscales, gscales : list
        Per grid frequency, the per-block scalings (see :class:`robustctl.mu.MuBounds`).
    delta : ndarray
        (len(omega), Σrows, Σcols): the lower-bound Δ at each frequency (zeros where lower = 0).
    blocks : BlockStructure
    """

    omega: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    peak_upper: float
    peak_lower: float
    omega_peak: float
    omega_peak_lower: float
    delta_peak: np.ndarray | None
    dscales: list
    gscales: list
    delta: np.ndarray
    blocks: object

    @property
    def margin(self) -> float:
        """Stability margin 1/peak μ (upper bound: the guaranteed one)."""
        return np.inf if self.peak_upper == 0 else 1.0 / self.peak_upper

    @property
    def peak_gap(self) -> float:
        """Relative gap of the peak, ``(peak_upper − peak_lower)/peak_upper`` (0 when μ ≡ 0).

        ``sup_ω μ`` lies in ``[peak_lower, peak_upper]``; a large gap says the upper bound (the
        guaranteed margin) may be conservative there, see :func:`mu_branch_and_bound`.
        """
        u, lo = self.peak_upper, self.peak_lower
        return 0.0 if u == 0 else (u - lo) / u

    def summary(self) -> str:
        """One line: the peak's bounds, their relative gap and frequencies."""
        return (
            f"peak μ ∈ [{self.peak_lower:.5g}, {self.peak_upper:.5g}] "
            f"(gap {100 * self.peak_gap:.2g} %)"
            f" at {self.omega_peak:.4g} rad/s (lower bound's peak at {self.omega_peak_lower:.4g}"
            f" rad/s), {self.omega.size} frequencies"
        )

    def _summary(self) -> Summary:
        w = self.omega
        grid = (f"{w.size} frequencies, {num(w.min(), 3)} … {num(w.max(), 3)} rad/s" if w.size
                else "empty")
        return Summary(
            "μ sweep",
            f"peak μ ∈ [{num(self.peak_lower)}, {num(self.peak_upper)}] at "
            f"{num(self.omega_peak, 4)} rad/s",
            (("peak upper bound", f"{num(self.peak_upper)} at {num(self.omega_peak, 4)} rad/s"),
             ("peak lower bound", f"{num(self.peak_lower)} at "
                                  f"{num(self.omega_peak_lower, 4)} rad/s"),
             ("peak gap", f"{num(100 * self.peak_gap, 2)} %"),
             ("margin 1/peak μ", num(self.margin)),
             ("grid", grid), ("blocks", structure(self.blocks))),
            ("omega", "upper", "lower", "delta", "delta_peak", "dscales", "gscales"))

    def table(self) -> np.ndarray:
        """The bounds per grid frequency: a structured array ``omega, upper, lower``."""
        out = np.empty(self.omega.size, dtype=[("omega", float), ("upper", float),
                                               ("lower", float)])
        out["omega"], out["upper"], out["lower"] = self.omega, self.upper, self.lower
        return out


def _data(sys_or_frd, omega):
    """(omega, M stack, evaluator or None) from a system, FRD or an array stack."""
    import control

    if omega is not None:
        omega = frequencies("omega", omega)
    if isinstance(sys_or_frd, control.FrequencyResponseData):
        w = np.asarray(sys_or_frd.omega, dtype=float)
        data = getattr(sys_or_frd, "frdata", None)
        resp = np.moveaxis(np.asarray(sys_or_frd.fresp if data is None else data), -1, 0)
        if omega is not None:
            omega = np.asarray(omega, dtype=float)
            idx = [int(np.argmin(np.abs(w - x))) for x in omega]
            if not np.allclose(w[idx], omega, rtol=1e-12, atol=0):
                raise DimensionError(
                    "omega must be a subset of the FRD's frequencies (or None to use them all)"
                )
            w, resp = omega, resp[idx]
        return w, resp, None
    if isinstance(sys_or_frd, control.LTI):
        finite_lti("sys_or_frd", sys_or_frd)  # before control.ss (TD04AD hangs on NaN data)
        ss = control.ss(sys_or_frd)
        if ss.dt:
            w = _discrete_grid(ss) if omega is None else _below_nyquist(omega, ss.dt)
        elif omega is None:
            w = log_grid(np.abs(np.linalg.eigvals(ss.A)), margin=1, points=200,
                         whole_decades=True)
        else:
            w = np.asarray(omega, dtype=float)
        return w, system_response(ss, w), (lambda x: system_response(ss, x))
    arr = np.asarray(sys_or_frd)
    if arr.ndim != 3 or omega is None:
        raise DimensionError(
            "sys_or_frd must be a StateSpace/TransferFunction, a FrequencyResponseData, or an "
            "array (len(omega), p, m) together with omega; got "
            f"{type(sys_or_frd).__name__} of shape {arr.shape}"
        )
    w = np.asarray(omega, dtype=float)
    if arr.shape[0] != w.size:
        raise DimensionError(
            f"the response stack has {arr.shape[0]} matrices for {w.size} frequencies"
        )
    return w, arr, None


def _nyquist(dt) -> float:
    return np.pi / (1.0 if dt is True else float(dt))


def _discrete_grid(ss) -> np.ndarray:
    """200 log-spaced frequencies up to the Nyquist frequency ``π/dt`` (the last point).

    The lower end is a decade below the smallest pole frequency ``|ln z| / dt`` (the continuous
    frequency a pole ``z`` stands for; poles at ``z = 0`` have none), and at least two decades
    below ``π/dt``: on ``(0, π/dt]`` the whole unit circle is covered, as the response at
    ``e^{−jθ}`` is the conjugate of that at ``e^{jθ}``.
    """
    T = 1.0 if ss.dt is True else float(ss.dt)
    z = np.linalg.eigvals(np.asarray(ss.A, dtype=float)) if ss.nstates else np.zeros(0)
    z = z[np.abs(z) > 0]
    mags = np.abs(np.log(z.astype(complex))) / T
    mags = mags[mags > 0]
    top = np.log10(_nyquist(ss.dt))
    low = (np.floor(np.log10(mags.min())) - 1.0) if mags.size else top - 3.0
    return np.logspace(min(low, top - 2.0), top, 200)


def _below_nyquist(omega: np.ndarray, dt) -> np.ndarray:
    """A discrete system's grid must stay on ``[0, π/dt]``: beyond it the response aliases."""
    w = np.asarray(omega, dtype=float)
    nyq = _nyquist(dt)
    over = np.flatnonzero(w > nyq * (1.0 + 1e-12))
    if over.size:
        k = int(over[0])
        raise DimensionError(
            f"omega[{k}] = {w[k]!r} is above the Nyquist frequency π/dt = {nyq:.6g} rad/s of "
            f"the discrete-time system (dt = {dt!r}): the response there repeats that at a "
            "lower frequency; give frequencies in [0, π/dt] (or None for the default grid)"
        )
    return w


def _solve(layout, M, theta_prev):
    """Upper bounds of a stack near solved points with parameters ``theta_prev``.

    With diagonal scalings, one cold solve ending in Newton path-following
    (``upper_bound(..., newton=True)``): on bench/mu.py's 16-block problem it is tighter than
    the better of a BFGS cold and warm solve, and a warm start from a neighbour's optimum stalls
    there (up to 1 % above the cold bound at the peak), so ``theta_prev`` is not used. Otherwise
    the better of a BFGS cold and warm solve (:func:`robustctl.mu.upper.upper_bound_from`).
    """
    if _upper.newton_polishes(layout):
        return _upper.upper_bound(layout, M, newton=True)
    return _upper.upper_bound_from(layout, M, theta_prev)


def _solve_tight(layout, M, theta_prev):
    """The smaller bound of :func:`_solve` and of a BFGS cold and warm solve, point by point.

    For the peak when its bounds disagree by more than ``_GAP``: on real blocks the Newton
    schedule alone can end above the BFGS pair (the SCARA RS peak with two real scalars: 6e-5
    above its lower bound, where the pair meets it to 1e-8), and any scalings give a valid
    bound. It costs about twice the Newton schedule alone, hence not used everywhere.
    """
    if not _upper.newton_polishes(layout):
        return _upper.upper_bound_from(layout, M, theta_prev).upper
    fast = _upper.upper_bound(layout, M, newton=True)
    pair = _upper.upper_bound_from(layout, M, theta_prev)
    return np.minimum(fast.upper, pair.upper)


# Relative gap between the peak's bounds above which the peak is refined again with _solve_tight.
_GAP = 1e-6


def _warm_upper(layout, M, stride):
    """Upper bounds over the stack: every ``stride``-th point cold, the rest warm-started.

    With diagonal scalings every point is solved cold instead, see :func:`_solve`.
    """
    N = M.shape[0]
    if _upper.newton_polishes(layout):
        return _upper.upper_bound(layout, M, newton=True)
    coarse = np.unique(np.r_[np.arange(0, N, stride), N - 1])
    first = _upper.upper_bound(layout, M[coarse], polish=False)
    theta = np.empty((N, layout.n_params))
    pos = np.abs(coarse[None, :] - np.arange(N)[:, None]).argmin(axis=1)  # nearest solved point
    theta[:] = first.theta[pos]
    theta_nb = theta.copy()
    rest = np.setdiff1d(np.arange(N), coarse)
    upper = np.empty(N)
    top = np.empty((N, layout.nr), complex)
    gsc = np.empty(N)
    upper[coarse], theta[coarse], top[coarse] = first.upper, first.theta, first.top
    gsc[coarse] = first.g_scale
    if rest.size:
        # Each remaining point keeps the better of a cold solve and a short-schedule solve from
        # its nearest solved neighbour (where the neighbour's matrix is close): on real blocks
        # either alone can stall, and any scalings give a valid bound.
        near = np.linalg.norm(M[rest] - M[coarse[pos[rest]]], axis=(1, 2))
        near = near <= _NEAR * np.linalg.norm(M[rest], axis=(1, 2))
        cold = _upper.upper_bound(layout, M[rest], polish=False)
        upper[rest], theta[rest], top[rest], gsc[rest] = (
            cold.upper,
            cold.theta,
            cold.top,
            cold.g_scale,
        )
        idx = rest[near]
        if idx.size:
            warm = _upper.upper_bound(
                layout, M[idx], theta0=theta_nb[idx], warm=True, polish=False
            )
            better = warm.upper < upper[idx]
            sel = idx[better]
            upper[sel], theta[sel], top[sel] = (
                warm.upper[better],
                warm.theta[better],
                warm.top[better],
            )
    # one Newton polish of the chosen point (diagonal scalings only), where the bound is near its
    # peak: the margin depends on those points, and polishing all costs ~40 % more time
    near_peak = np.flatnonzero(upper >= _POLISH_NEAR_PEAK * upper.max())
    part = _upper.polish_upper(
        layout,
        M[near_peak],
        _upper.UpperSolution(
            upper=upper[near_peak], theta=theta[near_peak], g_scale=gsc[near_peak],
            top=top[near_peak],
        ),
    )
    upper[near_peak], theta[near_peak], top[near_peak] = part.upper, part.theta, part.top
    return _upper.UpperSolution(upper=upper, theta=theta, g_scale=gsc, top=top)


def _solve_upper(layout, M, theta_prev):
    """:func:`_solve`'s bounds alone."""
    return _solve(layout, M, theta_prev).upper


def _refine_peak(layout, evaluate, omega, sol, k, solve, rounds=3, points=33):
    """Zoom on the interval between the neighbours of grid point k; returns (peak, ω).

    Each round samples ``points`` frequencies and keeps the two spacings around its best, so
    three rounds of 33 points end at a spacing of 1/8192 of the first interval. The rounds are
    sequential and each solve of a few small matrices costs mostly its per-iteration overhead,
    so few wide rounds cost less than many narrow ones of the same final spacing (six rounds
    of 9 points: SCARA's sweeps spent half their time in the zoom). Each round's ends and middle
    are points of the round before (the first round's ends are grid points): their bounds are
    reused, not solved again. ``solve(layout, M, theta_prev)`` gives the new points' bounds
    (:func:`_solve_upper`, or :func:`_solve_tight` when the bounds disagree at the peak found
    with it).
    """
    lo = edge_lo = omega[max(k - 1, 0)]
    hi = edge_hi = omega[min(k + 1, omega.size - 1)]
    best = (float(sol.upper[k]), float(omega[k]))
    seen_w = omega[max(k - 1, 0) : k + 2]
    seen_u = sol.upper[max(k - 1, 0) : k + 2]
    for _ in range(rounds):
        w = np.linspace(lo, hi, points)
        dist = np.abs(w[:, None] - seen_w[None, :])
        known = np.min(dist, axis=1) <= 1e-12 * w
        u = np.where(known, seen_u[np.argmin(dist, axis=1)], 0.0)
        new = np.flatnonzero(~known)
        if new.size:
            u[new] = solve(
                layout, evaluate(w[new]), np.repeat(sol.theta[k : k + 1], new.size, axis=0)
            )
            seen_w, seen_u = np.r_[seen_w, w[new]], np.r_[seen_u, u[new]]
        j = int(np.argmax(u))
        if u[j] > best[0]:
            best = (float(u[j]), float(w[j]))
        step = (hi - lo) / (points - 1)
        lo, hi = max(w[j] - step, edge_lo), min(w[j] + step, edge_hi)
    return best


def mussv(
    sys_or_frd,
    blocks,
    omega=None,
    *,
    refine: bool = True,
    restarts: int = 3,
    stride: int = 4,
    seed: int = 0,
    verbose: bool = False,
) -> MuResult:
    """Bounds of μ_Δ(M(jω)) over a frequency grid.

    Parameters
    ----------
    sys_or_frd : StateSpace, TransferFunction, FrequencyResponseData or ndarray (N, p, m)
        The system M (its Δ channels are all of its inputs/outputs), its frequency-response data,
        or a stack of matrices (then ``omega`` is required).
    blocks : BlockStructure or list of block tuples
    omega : array_like, optional
        Frequencies [rad/s]: a non-empty 1-D array of finite values ``>= 0``. Default: the FRD's
        grid, or 200 log-spaced points around the poles. A discrete-time system is evaluated
        on the unit circle, ``z = e^{jω dt}``: its frequencies must lie in ``[0, π/dt]``, and
        its default grid ends at ``π/dt`` (the peak refinement stays inside it).
    refine : bool
        Refine the peak between grid points (systems only) and run the local ascent there.
    restarts, seed : int
        Random starts of the lower-bound power iteration and their seed.
    stride : int
        With a repeated scalar block: spacing of the points solved first; the others are also
        warm-started from them. (With diagonal scalings every point is solved cold: warm starts
        stall there on real blocks.)
    verbose : bool
        Print the result's summary and time on stderr (logger ``robustctl.mu``).

    Returns
    -------
    MuResult

    Raises
    ------
    DimensionError
        The response does not match ``blocks``, has NaN/inf entries (a system: coefficients),
        or ``omega`` is empty, not 1-D, or has a negative, NaN or infinite frequency (or, for
        a discrete-time system, one above ``π/dt``).

    Examples
    --------
    >>> import control
    >>> G = control.ss([[-1.0]], [[1.0]], [[2.0]], [[0.0]])
    >>> r = mussv(G, [("complex", 1)], [0.0, 1.0, 10.0])
    >>> round(r.peak_upper, 3), round(r.peak_lower, 3)
    (2.0, 2.0)
    >>> Gd = control.ss([[-0.5]], [[1.0]], [[1.0]], [[0.0]], 0.1)  # 1/(z + 0.5): 2 at z = −1
    >>> rd = mussv(Gd, [("complex", 1)])
    >>> round(rd.peak_upper, 6), round(rd.omega_peak, 6)  # at ω = π/dt
    (2.0, 31.415927)
    """
    start = time.perf_counter()
    bs = as_structure(blocks)
    w, M, evaluate = _data(sys_or_frd, omega)
    M = check_matrices(M, bs, argname="the frequency response")
    layout = layout_of(bs)
    rng = np.random.default_rng(seed)
    with single_blas_thread():
        sol = _warm_upper(layout, M, max(int(stride), 1))
        starts = _upper.start_vectors(layout, M, sol)
        low = _lower.lower_bound(layout, M, rng=rng, starts=starts, restarts=restarts, extra=1)
        k = int(np.argmax(sol.upper))
        peak_u, w_peak = float(sol.upper[k]), float(w[k])
        refining = refine and evaluate is not None and w.size > 1
        if refining:
            peak_u, w_peak = _refine_peak(layout, evaluate, w, sol, k, _solve_upper)
        peak = _peak_lower(layout, M, w, low, evaluate if refine else None, w_peak, rng)
        if refining and _upper.newton_polishes(layout) and peak_u - peak[0] > _GAP * peak_u:
            # the bounds disagree at the peak: zoom again with the tighter schedule (on real
            # blocks the sweep's can stall above the optimum and lead the zoom astray)
            peak_u, w_peak = _refine_peak(layout, evaluate, w, sol, k, _solve_tight)
            peak = _peak_lower(layout, M, w, low, evaluate, w_peak, rng)
    dsc, gsc = [], []
    for n in range(w.size):
        _, _, _, d, g = scalings(layout, sol, n)
        dsc.append(d)
        gsc.append(g)
    result = MuResult(
        omega=w,
        upper=sol.upper,
        lower=low.lower,
        peak_upper=float(peak_u),
        peak_lower=float(peak[0]),
        omega_peak=float(w_peak),
        omega_peak_lower=float(peak[1]),
        delta_peak=peak[2],
        dscales=dsc,
        gscales=gsc,
        delta=low.delta,
        blocks=bs,
    )
    log_progress(_log, f"mussv: {w.size} frequencies in {time.perf_counter() - start:.2f} s: "
                 f"{result.summary()}", verbose=verbose)
    return result


def _peak_lower(layout, M, w, low, evaluate, w_peak, rng):
    """(peak lower, its ω, its Δ): the grid's best, improved by the local ascent and at w_peak."""
    j = int(np.argmax(low.lower))
    cands = [(float(low.lower[j]), float(w[j]), low.delta[j] if low.lower[j] > 0 else None)]
    if evaluate is None:
        return cands[0]
    if low.lower[j] > 0:
        val, d = _lower.polish(layout, M[j], low.delta[j])
        cands.append((val, float(w[j]), d))
    Mp = evaluate(np.array([w_peak]))
    sol = _upper.upper_bound(layout, Mp, newton=True)
    lp = _lower.lower_bound(
        layout, Mp, rng=rng, starts=_upper.start_vectors(layout, Mp, sol), restarts=6
    )
    if lp.lower[0] > 0:
        val, d = _lower.polish(layout, Mp[0], lp.delta[0])
        cands.append((val, float(w_peak), d))
    return max(cands, key=lambda c: c[0])
