"""μ-synthesis by D-K iteration (thesis Eq. 129–132; Skogestad & Postlethwaite §8.12).

``min_K min_D ‖D_L F_l(P, K) D_R⁻¹‖∞`` is approached by alternating two convex-in-one-variable
steps, starting from the H∞ controller of the unscaled plant:

1. **D step.** For the closed loop ``N = F_l(P, K)`` compute the complex-μ upper bound on the
   frequency grid and its optimal point-wise D-scales (per uncertainty block; the appended full
   performance block keeps ``d = 1``). Real parametric blocks are treated as complex here
   (complex D-K); the analysis below still uses the mixed (real) μ bounds.
2. **Fit.** Fit each point-wise scaling by a stable, minimum-phase ``d(s)``
   (:mod:`robustctl.dk.fit`). Orders are chosen per scaling by the fitted scaled bound's excess
   over the point-wise μ bound near its peak (:func:`robustctl.dk.scaling.fit_excess`), at most
   ``max_fit_order`` each, and never below the previous step's orders, so that the controller
   order does not swing from one iterate to the next; ``fit_order`` fixes them instead.
3. **K step.** H∞ synthesis on the scaled plant ``diag(D_L, I) P diag(D_R⁻¹, I)``.
4. **Analysis.** Mixed-μ upper and lower bounds of robust performance for the new closed loop.

Every D step fits the D-scales of the best iterate so far (smallest peak mixed-μ upper bound
among the stable ones), which is returned; the initial H∞ design is an iterate, so the result is
never worse than it. A step whose iterate is not better is refitted once with every order at the
cap; if that is not better either, the best iterate's D-scales are kept and the loop stops with
``"no improvement"``. It stops with ``"converged"`` after two improving iterates in a row that
each gained less than ``tol`` (relative; the second with orders raised as far as that tightens
the fit), with ``"target"`` when the best peak reaches ``target``, with ``"fit failed"`` when the
K step fails even with constant scalings, and with ``"max_iter"`` after ``max_iter`` K steps.

Limitation of complex D-K (``method="dk"``): where the complex relaxation of a real block is
loose at a frequency the controller cannot influence, the complex-μ peak there bounds every K
step's γ from below, and the iteration cannot trade it against the other frequencies. The SCARA
joint model shows this at its lightly damped torsional mode (complex μ 2.27, mixed μ about 1
there).

D,G-K (``method="dgk"``, the default when there are real blocks; Young 1996): steps 1–3 use the
mixed-μ upper bound's D- and G-scalings instead. The D step takes them from the mixed bound of
the best iterate, the fit adds per real channel a right scaling ``f(s)`` and an offset ``o(s)``
(:mod:`robustctl.dk.gscaling`), and the K step is H∞ synthesis on
:func:`~robustctl.dk.gscaling.dg_scaled_plant`, whose closed loop is the fitted D,G-scaled bound
divided by the level ``β`` (the best iterate's peak mixed bound on the grid); the iteration table
records ``β γ`` as the iterate's γ. Everything else (order selection, refits, stop reasons, the
best iterate) is the same as for D-K.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from dataclasses import dataclass

import control as ct
import numpy as np

from .._names import controller_named
from .._validate import choice
from ..errors import (
    AssumptionError,
    DimensionError,
    InfeasibleError,
    InvalidOptionError,
    SolverError,
)
from ..frequency import log_grid, system_response
from ..hinf import hinfsyn
from ..lft import as_statespace, lft_lower
from ..mu import mussv, robust_analysis
from ..plant import GeneralizedPlant, as_generalized_plant
from ..progress import Progress
from ..stability import pole_stability
from ..uncertain import BlockStructure
from .gscaling import DGData, DGFit, dg_data, dg_scaled_plant, fit_dgscales
from .result import DKIteration, DKResult
from .scaling import ScalingFit, augmented_scalings, channel_groups, fit_dscales, scaled_plant

_log = logging.getLogger("robustctl.dk")

__all__ = ["musyn"]

# γ tolerance of each K step: a γ-suboptimal controller fills its closed loop up to γ, so this
# bounds how much of the scaled optimum a step leaves on the table
_GAMMA_RTOL = 2e-3


@dataclass(frozen=True)
class _Problem:
    plant: GeneralizedPlant
    blocks: BlockStructure  # uncertainty blocks + performance block (mixed, for analysis)
    complex_blocks: BlockStructure  # the same, complexified (for the D-scales)
    omega: np.ndarray
    method: str = "dk"  # "dk": complex D-scales; "dgk": mixed D,G-scales


@dataclass(frozen=True)
class _Options:
    max_iter: int
    fit_order: int | tuple[int, ...] | None
    max_fit_order: int
    fit_tol: float
    tol: float
    target: float | None
    verbose: bool
    progress: Progress | None = None  # the iteration's progress while it runs


@dataclass(frozen=True)
class _Analysis:
    stable: bool
    upper: np.ndarray  # mixed μ bounds on the grid
    lower: np.ndarray
    complex_upper: np.ndarray  # complex-μ upper bound whose D-scales the next step fits
    peak_upper: float  # peaks refined between grid points by mussv
    peak_lower: float
    peak_complex: float
    magnitudes: np.ndarray  # point-wise D-scales per channel group (G, K)
    response: np.ndarray  # N(jω), (K, p, m)
    dg: DGData | None = None  # mixed D,G-scalings (method "dgk")


def musyn(
    P,
    blocks=None,
    nmeas: int | None = None,
    ncon: int | None = None,
    *,
    omega: np.ndarray | None = None,
    max_iter: int = 10,
    fit_order: int | tuple[int, ...] | None = None,
    max_fit_order: int = 5,
    fit_tol: float = 0.03,
    tol: float = 5e-3,
    target: float | None = None,
    method: str | None = None,
    verbose: bool = False,
) -> DKResult:
    """μ-synthesis by D-K iteration (complex D-scales) or D,G-K iteration (mixed D,G-scales).

    Parameters
    ----------
    P : GeneralizedPlant or control.StateSpace
        Continuous-time generalized plant with inputs ``(u_Δ, w, u)`` and outputs ``(y_Δ, z, y)``;
        a :class:`~robustctl.plant.GeneralizedPlant` brings its blocks and channel counts.
    blocks : BlockStructure or sequence of block tuples, optional
        The uncertainty blocks only; their sizes fix the Δ channels. The full complex performance
        block ``w ← z`` (``dim w × dim z``) is appended automatically. Needed with a StateSpace.
    nmeas, ncon : int, optional
        Number of measurements ``y`` (last outputs) and controls ``u`` (last inputs); needed with
        a StateSpace.
    omega : (K,) array_like, optional
        Frequency grid [rad/s] for μ and the D-scale fits (default: 60 log-spaced points spanning
        the plant's poles, one decade either side).
    max_iter : int
        Maximum number of K steps after the initial H∞ design.
    fit_order : int or tuple of int, optional
        Fixed order of every D-scale fit (or one per scaled channel); default: automatic.
    max_fit_order : int
        Cap on each scaling's order in automatic selection (5, as MATLAB's ``musyn``).
    fit_tol : float
        Automatic order selection stops when the fit excess
        (:func:`~robustctl.dk.scaling.fit_excess`) is at most ``fit_tol``.
    tol : float
        Stop (``"converged"``) when two improving iterates in a row each lower the best peak μ
        by less than this fraction.
    target : float, optional
        Stop as soon as the peak mixed-μ upper bound is at or below ``target``.
    method : {"dk", "dgk"}, optional
        ``"dk"``: real blocks are treated as complex in the D and K steps (complex D-K);
        ``"dgk"``: the K step sees the mixed-μ D,G-scaled bound (D,G-K, Young 1996; needs a real
        block). Default: ``"dgk"`` when the uncertainty blocks include a real one, else ``"dk"``.
        Either way every iterate is analysed with the mixed-μ bounds.
    verbose : bool
        One progress line per iterate on stderr (a bar on a terminal); logger ``robustctl.dk``.

    Returns
    -------
    DKResult

    Raises
    ------
    DimensionError
        If the channel counts of ``P`` do not match ``blocks``, ``nmeas`` and ``ncon``.
    InvalidOptionError
        If ``method`` is not one of the above, or ``"dgk"`` is asked for without a real block.
    InfeasibleError
        If the initial H∞ closed loop is unstable.

    Examples
    --------
    ``G = 1/(s + 1)`` with a complex input uncertainty of weight 0.5 and the performance output
    ``z = 0.5 (G (u + u_Δ) + w)``; inputs ``(u_Δ, w, u)``, outputs ``(y_Δ, z, y)``:

    >>> import control as ct, numpy as np
    >>> P = ct.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[0.0], [0.5], [-1.0]],
    ...           [[0.0, 0.0, 0.5], [0.0, 0.5, 0.0], [0.0, -1.0, 0.0]])
    >>> res = musyn(P, [("complex", 1)], 1, 1, omega=np.logspace(-2, 2, 20), max_iter=2,
    ...             verbose=False)
    >>> res.best.peak_mu_upper <= res.iterations[0].peak_mu_upper
    True
    """
    problem = _with_method(_problem(P, blocks, nmeas, ncon, omega), method)
    options = _options(max_iter, fit_order, max_fit_order, fit_tol, tol, target, verbose)
    return _iterate(problem, options)


def _options(max_iter, fit_order, max_fit_order, fit_tol, tol, target, verbose) -> _Options:
    for name, value, low in (("max_iter", max_iter, 0), ("max_fit_order", max_fit_order, 0)):
        if not isinstance(value, int | np.integer) or isinstance(value, bool) or value < low:
            raise DimensionError(f"musyn: {name} must be an integer >= {low}, got {value!r}")
    for name, value in (("fit_tol", fit_tol), ("tol", tol)) + (
        (("target", target),) if target is not None else ()
    ):
        if not isinstance(value, int | float) or not np.isfinite(value) or value <= 0:
            raise DimensionError(f"musyn: {name} must be a positive finite number, got {value!r}")
    if fit_order is not None:
        orders = np.atleast_1d(fit_order)
        if orders.ndim != 1 or not all(isinstance(o, int | np.integer) and o >= 0 for o in orders):
            raise DimensionError(
                f"musyn: fit_order must be None (automatic), an integer >= 0 or a tuple of them; "
                f"got {fit_order!r}"
            )
    target = None if target is None else float(target)
    return _Options(
        max_iter, fit_order, max_fit_order, float(fit_tol), float(tol), target, bool(verbose)
    )


def _with_method(problem: _Problem, method: str | None) -> _Problem:
    real = problem.blocks.has_real
    if method is None:
        return dataclasses.replace(problem, method="dgk" if real else "dk")
    choice("method", method, ("dk", "dgk"))
    if method == "dgk" and not real:
        raise InvalidOptionError(
            f"musyn: method='dgk' needs a real parametric block, but the blocks "
            f"{problem.plant.blocks!r} are all complex; D,G-K would be D-K here: use method='dk' "
            "(or leave method unset)"
        )
    return dataclasses.replace(problem, method=method)


def _problem(P, blocks, nmeas, ncon, omega) -> _Problem:
    if not isinstance(P, GeneralizedPlant):
        P = as_statespace(P, "P")
        if blocks is None:
            raise DimensionError("musyn: blocks missing: pass a GeneralizedPlant with blocks, or "
                                 "P with blocks, nmeas and ncon")
    plant = as_generalized_plant(P, nmeas, ncon, blocks, caller="musyn")
    P = plant.P
    if not ct.isctime(P, strict=False):
        raise DimensionError(f"musyn needs a continuous-time plant P; got dt = {P.dt!r}")
    if plant.blocks is None:
        raise DimensionError("musyn: the GeneralizedPlant has no uncertainty blocks; give "
                             "GeneralizedPlant(..., blocks=...)")
    nw, nz = plant.perf_shape
    if nz < 1 or nw < 1:
        n_ydelta, n_udelta = plant.blocks.m_shape
        raise DimensionError(
            f"P has {P.noutputs} outputs and {P.ninputs} inputs, but the blocks {plant.blocks!r} "
            f"take {n_ydelta} outputs and {n_udelta} inputs and nmeas = {plant.nmeas}, ncon = "
            f"{plant.ncon} take the last ones: no performance channels z, w are left; check the "
            "blocks and counts"
        )
    full = plant.rp_blocks
    # one decade beyond the slowest and fastest poles: further out μ is flat, and D-scales fitted
    # on a wider band add very slow or very fast poles that make the K step ill-conditioned
    omega = (
        log_grid(np.abs(np.linalg.eigvals(P.A)), margin=1, points=60, whole_decades=True,
                 tiny=1e-8)
        if omega is None
        else np.asarray(omega, dtype=float).ravel()
    )
    if omega.size < 5 or not (np.all(omega > 0) and np.all(np.diff(omega) > 0)):
        raise DimensionError("omega must hold at least 5 positive, strictly increasing frequencies")
    return _Problem(plant, full, full.complexified(), omega)


def _iterate(problem: _Problem, options: _Options) -> DKResult:
    with Progress(_log, options.max_iter + 1, verbose=options.verbose, label="musyn",
                  unit="iterates") as progress:
        return _run(problem, dataclasses.replace(options, progress=progress))


def _run(problem: _Problem, options: _Options) -> DKResult:
    t0 = time.perf_counter()
    first = _synthesize(problem.plant.P, problem)
    iterate, analysis = _record(
        0, problem, first.K, first.gamma, None, time.perf_counter() - t0, 0.0, -1
    )
    if not iterate.stable:
        raise InfeasibleError(
            "musyn: the initial H∞ controller does not stabilise F_l(P, K); check that P is "
            "stabilisable and detectable through u and y",
            status="unstable initial closed loop",
        )
    history = [iterate]
    _progress(options, iterate)
    state = _State(best=0, analysis=analysis, orders=None, small_steps=0)
    reason = "max_iter"
    while len(history) <= options.max_iter:  # len(history) - 1 K steps so far
        if options.target is not None and history[state.best].peak_mu_upper <= options.target:
            reason = "target"
            break
        stop, state = _advance(problem, options, history, state)
        if stop:
            reason = stop
            break
    else:
        if options.target is not None and history[state.best].peak_mu_upper <= options.target:
            reason = "target"
    return _result(problem, history, state, reason)


@dataclass(frozen=True)
class _State:
    best: int  # index of the best iterate: every D step fits its D-scales
    analysis: _Analysis  # of the best iterate
    orders: tuple[int, ...] | None  # its D-scale orders, where the automatic search starts
    small_steps: int  # consecutive improvements smaller than tol
    failure: str = ""  # why the last K step failed, if it did


def _advance(problem: _Problem, options: _Options, history: list, state: _State):
    """One K step from the best iterate's D-scales (two if the first is worse); ``(reason, state)``.

    Every D step starts from the best iterate, so a worse iterate never becomes the point the
    iteration continues from. A worse one is refitted once with every order at the cap (the fit,
    not the iteration, is then the likely culprit); if that is worse too, or the orders were
    fixed, repeating the step would give the same controller: the best D-scales are kept and the
    iteration stops with ``"no improvement"``.
    """
    k, best = len(history), history[state.best]
    step = _dk_step(k, problem, options, state, None)
    if isinstance(step, str):
        return "fit failed", dataclasses.replace(state, failure=step)
    iterate, analysis = step
    if _improves(iterate, best):
        return _accept(options, history, state, iterate, analysis)
    capped = (options.max_fit_order,) * len(iterate.dscale_orders)
    if options.fit_order is None and iterate.dscale_orders != capped:
        if k == options.max_iter:
            _append(options, history, _noted(
                iterate, f"worse than iterate {best.index}; no K step left to refit"
            ))
            return "max_iter", state
        iterate = _noted(iterate, f"worse than iterate {best.index}: refit at orders {capped}")
        _append(options, history, iterate)
        step = _dk_step(k + 1, problem, options, state, capped)
        if isinstance(step, str):
            return "fit failed", dataclasses.replace(state, failure=step)
        iterate, analysis = step
        if _improves(iterate, best):
            return _accept(options, history, state, iterate, analysis)
    _append(options, history, _noted(
        iterate, f"worse than iterate {best.index}: its D-scales kept, iteration stopped"
    ))
    return "no improvement", state


def _improves(iterate: DKIteration, best: DKIteration) -> bool:
    return iterate.stable and iterate.peak_mu_upper < best.peak_mu_upper


def _noted(iterate: DKIteration, note: str) -> DKIteration:
    return dataclasses.replace(iterate, note=note)


def _append(options: _Options, history: list, iterate: DKIteration) -> None:
    history.append(iterate)
    _progress(options, iterate)


def _accept(options, history, state: _State, iterate: DKIteration, analysis: _Analysis):
    previous = history[state.best].peak_mu_upper
    _append(options, history, iterate)
    gain = previous - iterate.peak_mu_upper
    small = state.small_steps + 1 if gain < options.tol * previous else 0
    new = _State(len(history) - 1, analysis, iterate.dscale_orders, small)
    # D-K is not monotone: one small gain can precede a larger one
    return ("converged" if small >= 2 else ""), new


def _dk_step(k: int, problem: _Problem, options: _Options, state: _State, orders):
    """One D step + fit + K step from the analysis of the best iterate.

    ``orders`` fixes the fit orders (else ``options.fit_order`` or the automatic search, which
    starts from the best iterate's orders). When the H∞ synthesis on the scaled plant fails (a
    high-order fit can nearly cancel a pole with a zero, which leaves a nearly uncontrollable
    mode), the step is retried with the scalings' orders capped at 1 and then with constant
    scalings, which never add dynamics.
    """
    t0 = time.perf_counter()
    fits = [_fit(problem, options, state, orders or options.fit_order)]
    t_fit = time.perf_counter() - t0
    t_syn, failure = 0.0, ""
    for cap in (None, 1, 0):
        if cap is not None:
            t0 = time.perf_counter()
            capped = tuple(min(o, cap) for o in fits[0].orders)
            if capped == fits[-1].orders:
                continue
            fits.append(_fit(problem, options, state, capped))
            t_fit += time.perf_counter() - t0
        t0 = time.perf_counter()
        try:
            res = _synthesize(_scaled(problem, fits[-1]), problem)
        except (InfeasibleError, SolverError, AssumptionError) as exc:
            failure = f"synthesis failed at iteration {k}: {exc}"
            t_syn += time.perf_counter() - t0
            continue
        t_syn += time.perf_counter() - t0
        # D,G-K's scaled plant is divided by β: β γ is the fitted scaled bound's peak
        gamma = res.gamma * fits[-1].beta if problem.method == "dgk" else res.gamma
        return _record(k, problem, res.K, gamma, fits[-1], t_syn, t_fit, state.best)
    return failure


def _fit(problem: _Problem, options: _Options, state: _State, order) -> ScalingFit | DGFit:
    current = state.analysis
    # after a small gain the fit may be what limits the next one: before the iteration may be
    # called converged, raise the orders for as long as that tightens the fitted bound
    tol = options.fit_tol if state.small_steps == 0 else 0.0
    if problem.method == "dgk":
        return fit_dgscales(
            problem.omega,
            current.response,
            problem.blocks,
            current.dg,
            order=order,
            max_order=options.max_fit_order,
            tol=tol,
            start=state.orders,
        )
    return fit_dscales(
        problem.omega,
        current.response,
        problem.complex_blocks,
        current.magnitudes,
        current.complex_upper,
        order=order,
        max_order=options.max_fit_order,
        tol=tol,
        start=state.orders,
    )


def _scaled(problem: _Problem, fit: ScalingFit | DGFit) -> ct.StateSpace:
    """The plant of a K step for the fitted scalings."""
    plant = problem.plant
    if problem.method == "dgk":
        return dg_scaled_plant(plant.P, fit, problem.blocks, plant.nmeas, plant.ncon)
    DL, DRinv = augmented_scalings(fit, problem.complex_blocks, plant.nmeas, plant.ncon)
    return scaled_plant(plant.P, DL, DRinv)


def _synthesize(P: ct.StateSpace, problem: _Problem):
    """H∞ synthesis of one K step (γ-optimal to ``_GAMMA_RTOL``).

    ``hinfsyn`` cross-checks its Riccati test by the closed loop of SLICOT's controller and
    decides A1–A4 relative to the local scale of the dynamics, so the D-scaled plants' slow
    poles (D-scale fits near 1e-3 rad/s beside the SCARA integrator) need no workaround here;
    a failure is left to :func:`_dk_step`, which retries with lower D-scale orders.
    """
    return hinfsyn(P, problem.plant.nmeas, problem.plant.ncon, rtol=_GAMMA_RTOL)


def _record(k, problem, K, gamma, scaling: ScalingFit | DGFit | None, t_syn, t_fit, start: int):
    t0 = time.perf_counter()
    K = controller_named(K, problem.plant.P, problem.plant.nmeas, problem.plant.ncon)
    N = lft_lower(problem.plant.P, K)
    analysis = _analyse(N, problem)
    seconds_mu = time.perf_counter() - t0
    iterate = DKIteration(
        index=k,
        controller_order=int(K.nstates),
        dscale_order=0 if scaling is None else scaling.total_order,
        dscale_orders=() if scaling is None else scaling.orders,
        gamma=float(gamma),
        peak_mu_upper=analysis.peak_upper if analysis.stable else float("inf"),
        peak_mu_lower=analysis.peak_lower,
        peak_mu_complex=analysis.peak_complex if analysis.stable else float("inf"),
        fit_excess=0.0 if scaling is None else scaling.excess,
        start_index=start,
        stable=analysis.stable,
        K=K,
        mu_upper=analysis.upper,
        mu_lower=analysis.lower,
        seconds_synthesis=float(t_syn),
        seconds_mu=seconds_mu,
        seconds_fit=float(t_fit),
        gscale_orders=scaling.gscale_orders if isinstance(scaling, DGFit) else (),
    )
    return iterate, analysis


def _analyse(N: ct.StateSpace, problem: _Problem) -> _Analysis:
    """Mixed-μ bounds of the closed loop and the complex-μ D-scales for the next step."""
    # A pole on the axis to working precision counts as unstable: no μ of such a loop is finite.
    if not pole_stability(N.A).stable:
        nan = np.full(problem.omega.size, np.nan)
        return _Analysis(
            False, nan, nan, nan, np.nan, np.nan, np.nan, np.zeros((0, 0)), np.zeros((0, 0, 0))
        )
    response = system_response(N, problem.omega, method="control")
    mixed, mags = _mu(N, problem.blocks, problem.omega)
    if problem.method == "dgk":
        # the next D step fits the mixed bound's own D,G-scalings; no complex bound is needed
        nan = float("nan")
        return _Analysis(
            True, np.asarray(mixed.upper), np.asarray(mixed.lower),
            np.full(problem.omega.size, nan), float(mixed.peak_upper), float(mixed.peak_lower),
            nan, mags, response, dg_data(response, problem.blocks),
        )
    cplx = mixed
    if problem.blocks.has_real:
        cplx, mags = _mu(N, problem.complex_blocks, problem.omega)
    return _Analysis(
        True,
        np.asarray(mixed.upper),
        np.asarray(mixed.lower),
        np.asarray(cplx.upper),
        float(mixed.peak_upper),
        float(mixed.peak_lower),
        float(cplx.peak_upper),
        mags,
        response,
    )


def _mu(N: ct.StateSpace, blocks: BlockStructure, omega: np.ndarray):
    """μ bounds of ``N`` on the grid, their (refined) peaks and the D-scales per channel group."""
    res = mussv(N, blocks, omega)
    return res, _group_magnitudes(res.dscales, blocks)


def _group_magnitudes(dscales: list, blocks: BlockStructure) -> np.ndarray:
    """(groups, K) scalings from mussv's per-frequency, per-block similarity scalings ``D̂_i``.

    A full block's ``D̂_i`` is a positive float; a scalar block repeated ``n`` times has an
    ``n × n`` Hermitian ``D̂_i``, of which each channel keeps ``sqrt((D̂_i²)_jj)`` (the diagonal
    restriction of :mod:`robustctl.dk.scaling`).
    """
    columns = []
    for per_block in dscales:
        col = []
        for b, d in zip(blocks[:-1] if len(blocks) > 1 else [], per_block, strict=False):
            if b.is_scalar:
                col.extend(np.linalg.norm(np.atleast_2d(d), axis=1))
            else:
                col.append(float(d))
        columns.append(col)
    mags = np.array(columns, dtype=float).T.reshape(len(channel_groups(blocks)), len(dscales))
    # a zero scaling means the bound does not depend on that channel: any positive value is valid
    return np.maximum(mags, 1e-8 * np.maximum(mags.max(axis=1, keepdims=True), 1.0))


def _progress(options: _Options, it: DKIteration) -> None:
    secs = it.seconds_synthesis + it.seconds_mu + it.seconds_fit
    note = f"; {it.note}" if it.note else ""
    options.progress.step(
        f"iteration {it.index}/{options.max_iter}: K order {it.controller_order}, D-scale order "
        f"{it.dscale_order}, gamma {it.gamma:.4f}, peak μ upper {it.peak_mu_upper:.4f}, "
        f"lower {it.peak_mu_lower:.4f} ({secs:.1f} s){note}"
    )


def _result(problem: _Problem, history: list[DKIteration], state: _State, reason: str) -> DKResult:
    K = history[state.best].K
    analysis = robust_analysis(
        lft_lower(problem.plant.P, K), problem.plant.blocks, problem.plant.perf_shape, problem.omega
    )
    return DKResult(
        K=K,
        iterations=history,
        analysis=analysis,
        best_index=state.best,
        omega=problem.omega,
        stop_reason=reason,
        stop_detail=state.failure,
        method=problem.method,
    )
