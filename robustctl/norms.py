"""System norms: H-infinity (stable systems) and L-infinity, in continuous and discrete time.

Continuous time: the peak of ``σ̄(G(jω))`` over ``ω >= 0``; discrete time (``sys.dt`` a sampling
time ``T``, or ``True`` for ``T = 1``): the peak of ``σ̄(G(e^{jθ}))`` over ``θ = ωT ∈ [0, π]``,
reported at ``ω = θ / T`` [rad/s]. Both by SLICOT AB13DD (``DICO = 'C'`` or ``'D'``), whose peak
is then checked against a direct solve of the frequency response (see :func:`_checked_peak`).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import control as ct
import numpy as np

from ._backends import require
from ._balance import balance_matrices
from ._threads import single_blas_thread
from ._validate import finite_lti
from .errors import DimensionError, SolverError
from .frequency import log_grid, response_stack
from .stability import pole_stability

__all__ = ["HinfNorm", "hinf_norm", "linf_norm"]

_log = logging.getLogger(__name__)

# AB13DD's value and a direct solve of the frequency response differ by rounding: measured up to
# 3e-8 relative on a 22-state D-K controller (cond(A) ~ 1e13). Only differences above 1e-6 are
# taken as AB13DD's errors (the two measured were 4e-4 and 1.4e-3).
_ATTAINED_RTOL = 1e-6

_AXIS_RTOL = 1e-12  # |Re λ| <= _AXIS_RTOL·max(1, ‖A_b‖₁): on the axis, where AB13DD cannot work


@dataclass(frozen=True)
class HinfNorm:
    """A system norm ``value`` and the frequency ``omega`` [rad/s] of its peak.

    Attributes
    ----------
    value : float
        The norm: H-infinity (:func:`hinf_norm`, ``inf`` for a system that is not stable) or
        L-infinity (:func:`linf_norm`, ``inf`` for a pole on the imaginary axis).
    omega : float
        Peak frequency [rad/s] (discrete time: in ``[0, π/dt]``); ``inf`` for a peak at
        infinite frequency (continuous time only); ``nan`` when
        :func:`hinf_norm` is ``inf`` because the system is unstable or marginal; the pole's
        frequency when the value is ``inf`` because of a pole on the axis.
    stable : bool
        Every pole of the realization is stable (:func:`robustctl.stability.stability`).
    reason : str
        Why ``value`` is ``inf`` when the poles make it so (the stability verdict), else empty.
    """

    value: float
    omega: float
    stable: bool = True
    reason: str = ""

    def __float__(self) -> float:
        return self.value


def _checked(func: str, sys) -> ct.StateSpace:
    """``sys`` as a StateSpace with finite data (checked before any SLICOT call)."""
    if not isinstance(sys, ct.StateSpace | ct.TransferFunction):
        raise DimensionError(
            f"{func}: sys must be a control.StateSpace or TransferFunction, got "
            f"{type(sys).__name__}; build one with control.ss or control.tf"
        )
    finite_lti("sys", sys)  # a tf with NaN coefficients would hang in tf2ss (SLICOT TD04AD)
    return sys if isinstance(sys, ct.StateSpace) else ct.tf2ss(sys)


def _matrices(sys: ct.StateSpace) -> tuple[np.ndarray, ...]:
    return tuple(np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C, sys.D))


def _sampling_time(dt) -> float:
    """``T`` of a discrete system (``dt = True``: 1), ``0.0`` for a continuous one."""
    if not dt:
        return 0.0
    return 1.0 if dt is True else float(dt)


def _peak(A, B, C, D, tol: float, *, stable: bool, dt: float = 0.0) -> HinfNorm:
    """``sup_ω σ̄(G(jω))`` by AB13DD; ``inf`` for a pole on the axis, where AB13DD cannot work.

    ``dt > 0``: the discrete peak ``sup_θ σ̄(G(e^{jθ}))``, at ``ω = θ / dt``; ``inf`` for a
    pole on the unit circle.
    """
    n, m, p = A.shape[0], D.shape[1], D.shape[0]
    if m == 0 or p == 0:
        return HinfNorm(0.0, 0.0, stable=stable)
    if n == 0:
        return HinfNorm(float(np.linalg.norm(D, 2)), 0.0 if dt else math.inf, stable=stable)
    if dt:
        return _peak_discrete(A, B, C, D, tol, stable=stable, dt=dt)
    slycot = require("slycot", "the H-infinity norm (AB13DD)")
    with single_blas_thread():
        # Balance first: with states in very different units (the SCARA joint: time constants
        # 1e-4 .. 2e3 s⁻¹) an axis test relative to the unbalanced ‖A‖ would swallow slow poles.
        A, B, C = balance_matrices(A, B, C)
        poles = np.linalg.eigvals(A)
        on_axis = np.abs(poles.real) <= _AXIS_RTOL * max(1.0, np.linalg.norm(A, 1))
        if np.any(on_axis):
            pole = complex(poles[on_axis][np.argmin(np.abs(poles[on_axis].imag))])
            return HinfNorm(math.inf, abs(pole.imag), stable=False,
                            reason=f"pole {pole:.6g} is on the imaginary axis: the gain is "
                                   "unbounded there")
        try:
            gpeak, fpeak = slycot.ab13dd("C", "I", "S", "D", n, m, p, A, np.eye(n), B, C, D, tol)
        except Exception as exc:  # slycot raises its own SlycotError subclasses
            raise SolverError(f"SLICOT AB13DD failed: {exc}") from exc
        gpeak, fpeak = _checked_peak(A, B, C, D, float(gpeak), float(fpeak), poles)
    return HinfNorm(gpeak, fpeak, stable=stable)


def _gains(A, B, C, D, w: np.ndarray) -> np.ndarray:
    """``σ̄(G(jω))`` for every ``ω`` in ``w`` (one batched solve)."""
    return np.linalg.svd(response_stack(A, B, C, D, w), compute_uv=False)[:, 0]


def _checked_peak(A, B, C, D, gpeak: float, fpeak: float,
                  poles: np.ndarray | None = None) -> tuple[float, float]:
    """AB13DD's peak checked against the gains its frequency and a grid actually attain.

    AB13DD (Bruinsma–Steinbuch) is global in exact arithmetic, but its frequency-response
    evaluations go through a Hessenberg/Schur form, which on badly conditioned realizations is
    far less accurate than a direct solve. Measured: on the error of a Hankel-norm reduction of
    a 22-state D-K controller it returned 0.0247306 at 4.0 rad/s where the gain is 0.0247413 at
    1.78 rad/s (a missed peak); on the SCARA S/KS closed loop near γ_opt (cond(A) ≈ 1e15) it
    returned 50.3639 at ω = 0, where the gain is 50.29303 (40-digit evaluation; a direct solve
    gives 50.2930308), so the H∞ controller's verification failed on some BLAS kernels. Hence:

    1. the gain at AB13DD's frequency is re-evaluated by a direct solve; a reported value more
       than 1e-6 above it is not attained and is replaced by a local search around it;
    2. the gain on a grid through the poles' frequencies is evaluated; a grid point above the
       value proves it low, and the best such point is refined by a bounded search in ``log ω``;
       so is a grid maximum away from AB13DD's frequency within 0.1 % of its value (a
       competing peak), which is kept if it ends higher.

    The result is the largest gain attained by either search (a direct solve at one frequency).
    ``poles`` are the eigenvalues of ``A`` when the caller has them already.
    """
    if not math.isfinite(fpeak):
        attained, where = (float(np.linalg.svd(D, compute_uv=False)[0]) if D.size else 0.0), fpeak
    else:
        attained, where = float(_gains(A, B, C, D, np.array([fpeak]))[0]), fpeak
        if fpeak > 0.0:  # the top of AB13DD's peak (it stopped 3e-6 below it on one kernel)
            attained, where = _refine(A, B, C, D, fpeak / 1.2, fpeak * 1.2, attained, fpeak)
    if gpeak > attained * (1.0 + _ATTAINED_RTOL) or attained > gpeak:
        _log.debug("AB13DD reports %.10g at %.6g rad/s; the attained gain there is %.10g at "
                   "%.6g rad/s", gpeak, fpeak, attained, where)
        gpeak, fpeak = attained, where
    # Outside [min|p|/10, 10 max|p|] the gain is flat to within a percent; inside, resonance
    # peaks sit at the poles' frequencies (in the grid) and elsewhere the gain varies on the
    # scale of a decade, so 10 points per decade find every peak's neighbourhood.
    poles = np.linalg.eigvals(A) if poles is None else poles
    mags = np.abs(poles[np.abs(poles) > 0])
    grid = log_grid(mags, margin=1, per_decade=10, min_points=10, count="intervals",
                    default=(0.1, 10.0))
    w = np.unique(np.concatenate([[0.0], grid, np.abs(poles.imag), mags]))
    g = _gains(A, B, C, D, w)
    k = int(np.argmax(g))
    left, right = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
    # a competing peak: the grid's best point lies away from AB13DD's and nearly as high (a
    # flat, all-pass-like gain such as a Hankel-norm reduction error has many near-equal local
    # maxima; AB13DD stopped 3e-6 below the highest on one kernel)
    competing = g[k] >= gpeak * (1.0 - 1e-3) and not left <= fpeak <= right
    if not (g[k] > gpeak * (1.0 + _ATTAINED_RTOL) or competing):
        return gpeak, fpeak
    if left <= 0.0:  # log ω needs a positive left end: 3 decades below min(right, min|p|/10)
        left = min(right, mags.min() / 10.0 if mags.size else 1e-2) * 1e-3
    best, where = _refine(A, B, C, D, left, right, float(g[k]), float(w[k]))
    if best <= gpeak:
        return gpeak, fpeak
    _log.debug("AB13DD peak %.10g at %.6g rad/s is below the attained gain %.10g at %.6g rad/s: "
               "using the latter", gpeak, fpeak, best, where)
    return best, where


def _refine(A, B, C, D, left: float, right: float, g0: float, w0: float) -> tuple[float, float]:
    """The largest gain found by a bounded search in ``log ω`` on ``[left, right]`` (or ``g0``)."""
    from scipy.optimize import minimize_scalar

    res = minimize_scalar(lambda x: -_gains(A, B, C, D, np.array([np.exp(x)]))[0],
                          bounds=(np.log(left), np.log(right)), method="bounded",
                          options={"xatol": 1e-7})  # at a smooth peak: value to ~1e-14
    return (-float(res.fun), float(np.exp(res.x))) if -res.fun > g0 else (g0, w0)


def _peak_discrete(A, B, C, D, tol: float, *, stable: bool, dt: float) -> HinfNorm:
    """The discrete-time branch of :func:`_peak`: AB13DD with ``DICO = 'D'``, checked."""
    slycot = require("slycot", "the H-infinity norm (AB13DD)")
    n, m, p = A.shape[0], D.shape[1], D.shape[0]
    with single_blas_thread():
        # balancing is a similarity: it keeps the poles and the frequency response
        A, B, C = balance_matrices(A, B, C)
        poles = np.linalg.eigvals(A)
        on_circle = np.abs(np.abs(poles) - 1.0) <= _AXIS_RTOL * max(1.0, np.linalg.norm(A, 1))
        if np.any(on_circle):
            pole = complex(poles[on_circle][np.argmin(np.abs(np.angle(poles[on_circle])))])
            return HinfNorm(math.inf, float(abs(np.angle(pole))) / dt, stable=False,
                            reason=f"pole {pole:.6g} is on the unit circle: the gain is "
                                   "unbounded there")
        try:
            gpeak, fpeak = slycot.ab13dd("D", "I", "S", "D", n, m, p, A, np.eye(n), B, C, D, tol)
        except Exception as exc:  # slycot raises its own SlycotError subclasses
            raise SolverError(f"SLICOT AB13DD failed: {exc}") from exc
        gpeak, theta = _checked_peak_circle(A, B, C, D, float(gpeak), float(fpeak), poles)
    return HinfNorm(gpeak, theta / dt, stable=stable)


def _circle_gains(A, B, C, D, theta: np.ndarray) -> np.ndarray:
    """``σ̄(G(e^{jθ}))`` for every ``θ`` in ``theta`` (one batched solve)."""
    stack = response_stack(A, B, C, D, np.asarray(theta, dtype=float), dt=1.0)
    return np.linalg.svd(stack, compute_uv=False)[:, 0]


def _checked_peak_circle(A, B, C, D, gpeak: float, theta: float,
                         poles: np.ndarray) -> tuple[float, float]:
    """AB13DD's discrete peak ``(gain, θ)`` checked as :func:`_checked_peak` does on the axis.

    The gain at AB13DD's ``θ`` is re-evaluated by a direct solve; a grid on ``[0, π]`` (512
    uniform points, the poles' angles and their neighbourhoods) is evaluated, and a grid point
    above the value, or a competing maximum within 0.1 %, is refined by a bounded search in
    ``θ``. A lightly damped pole at radius ``r`` makes a peak of width ``~(1 − r)``: the points
    at the pole's angle ``± (1 − r)`` put every such peak's top inside a grid interval.
    """
    theta = min(max(theta, 0.0), math.pi)
    attained = float(_circle_gains(A, B, C, D, np.array([theta]))[0])
    if gpeak > attained * (1.0 + _ATTAINED_RTOL) or attained > gpeak:
        _log.debug("AB13DD reports %.10g at θ = %.6g; the attained gain there is %.10g",
                   gpeak, theta, attained)
        gpeak = attained
    ang = np.abs(np.angle(poles))
    width = np.clip(1.0 - np.abs(poles), 1e-12, None)
    grid = np.concatenate([np.linspace(0.0, math.pi, 512), ang, ang - width, ang + width])
    w = np.unique(np.clip(grid, 0.0, math.pi))
    g = _circle_gains(A, B, C, D, w)
    k = int(np.argmax(g))
    left, right = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
    competing = g[k] >= gpeak * (1.0 - 1e-3) and not left <= theta <= right
    candidates = [(gpeak, theta)]
    if g[k] > gpeak * (1.0 + _ATTAINED_RTOL) or competing:
        candidates.append((float(g[k]), float(w[k])))
    best = max(candidates)
    for g0, t0 in list(candidates):
        lo, hi = (left, right) if t0 == float(w[k]) else (max(t0 - 0.05, 0.0), min(t0 + 0.05,
                                                                                 math.pi))
        best = max(best, _refine_circle(A, B, C, D, lo, hi, g0, t0))
    return best


def _refine_circle(A, B, C, D, left: float, right: float, g0: float,
                   t0: float) -> tuple[float, float]:
    """The largest gain found by a bounded search in ``θ`` on ``[left, right]`` (or ``g0``)."""
    from scipy.optimize import minimize_scalar

    if right <= left:
        return g0, t0
    res = minimize_scalar(lambda x: -_circle_gains(A, B, C, D, np.array([x]))[0],
                          bounds=(left, right), method="bounded", options={"xatol": 1e-10})
    ends = np.array([left, right])  # a peak at θ = 0 or π sits on a bound
    gains = _circle_gains(A, B, C, D, ends)
    found = [(-float(res.fun), float(res.x)), *zip(gains, ends, strict=True)]
    g, t = max((float(a), float(b)) for a, b in found)
    return (g, t) if g > g0 else (g0, t0)


def hinf_norm(sys, *, tol: float = 1e-10) -> HinfNorm:
    """H-infinity norm of a system (SLICOT AB13DD), ``inf`` unless it is stable.

    The H-infinity norm is the peak gain ``sup_ω σ̄(G(jω))`` of a *stable* system; in discrete
    time ``sup_θ σ̄(G(e^{jθ}))`` over the unit circle, ``θ = ω dt ∈ [0, π]``, with stability
    inside the unit circle. For a system
    that is unstable or marginal (a pole on the imaginary axis or the unit circle to working
    precision, e.g. an integrator), the norm is ``inf`` (as MATLAB's ``hinfnorm``): ``value = inf``,
    ``omega = nan``, ``stable = False`` and ``reason`` gives the deciding pole. Stability is that
    of the realization's poles, decided by :func:`robustctl.stability.stability` (rounding
    bands, not the sign bit). For the peak gain on the imaginary axis whatever the poles, use
    :func:`linf_norm`.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        Continuous- or discrete-time system with finite coefficients.
    tol : float
        Relative accuracy passed to AB13DD.

    Returns
    -------
    HinfNorm
        ``value`` and the peak frequency ``omega`` [rad/s] (``inf`` for a peak at infinity;
        in ``[0, π/dt]`` in discrete time).

    Raises
    ------
    DimensionError
        If ``sys`` is not a system or has NaN or infinite coefficients.
    SolverError
        If AB13DD fails.

    Examples
    --------
    >>> import control as ct
    >>> n = hinf_norm(ct.ss(-1.0, 1.0, 1.0, 0.0))
    >>> round(n.value, 12), round(n.omega, 12)
    (1.0, 0.0)
    >>> u = hinf_norm(ct.tf([1.0], [1.0, -1.0]))  # unstable: the L-infinity norm would be 1
    >>> u.value, u.stable, u.reason
    (inf, False, 'unstable: 1 pole(s) beyond rounding, worst pole 1+0j (rounding band 1e-09)')
    >>> d = hinf_norm(ct.ss(0.5, 1.0, 1.0, 0.0, dt=0.1))  # 1/(z - 0.5): 1/(1 - 0.5) at z = 1
    >>> round(d.value, 12), round(d.omega, 12)
    (2.0, 0.0)
    """
    sys = _checked("hinf_norm", sys)
    A, B, C, D = _matrices(sys)
    dt = _sampling_time(sys.dt)
    verdict = pole_stability(A, discrete=dt > 0)
    if not verdict.stable:
        return HinfNorm(math.inf, math.nan, stable=False, reason=verdict.describe())
    return _peak(A, B, C, D, tol, stable=True, dt=dt)


def linf_norm(sys, *, tol: float = 1e-10) -> HinfNorm:
    """L-infinity norm ``sup_ω σ̄(G(jω))`` of a system (SLICOT AB13DD).

    Unstable poles are allowed: this is the peak gain of the frequency response, with no
    stability judgement (for a stable system it is the H-infinity norm). A pole ON the
    imaginary axis makes the gain unbounded: no error is raised, the result is ``value = inf``
    with ``omega`` that pole's frequency and ``reason`` saying so. In discrete time the gain is
    taken on the unit circle (``z = e^{jω dt}``, ``ω ∈ [0, π/dt]``) and a pole on the circle,
    ``||λ| − 1| <= 1e-12 max(1, ‖A_b‖₁)``, makes it ``inf``. "On the axis" is the test
    AB13DD needs: ``|Re λ| <= 1e-12 max(1, ‖A_b‖₁)`` after SLICOT TB01ID balancing; it is much
    narrower than the rounding band of :func:`robustctl.stability.stability`, so a slow stable
    pole that the classifier calls marginal still gets its (large, finite) peak here.
    ``stable`` reports the classifier's verdict.

    Use it where stability is settled elsewhere (a closed loop checked for internal stability,
    the stable part of an additive split) or is not the question.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        Continuous- or discrete-time system with finite coefficients.
    tol : float
        Relative accuracy passed to AB13DD.

    Returns
    -------
    HinfNorm
        ``value``, ``omega`` [rad/s]; ``stable`` is the realization's stability.

    Raises
    ------
    DimensionError
        If ``sys`` is not a system or has NaN or infinite coefficients.
    SolverError
        If AB13DD fails.

    Examples
    --------
    >>> import control as ct
    >>> n = linf_norm(ct.tf([1.0], [1.0, -1.0]))  # |1/(jω - 1)| peaks at ω = 0
    >>> round(n.value, 12), round(n.omega, 12), n.stable
    (1.0, 0.0, False)
    >>> r = linf_norm(ct.tf([1.0], [1.0, 0.0, 4.0]))  # undamped poles at ±2j
    >>> r.value, round(r.omega, 12)
    (inf, 2.0)
    """
    sys = _checked("linf_norm", sys)
    A, B, C, D = _matrices(sys)
    dt = _sampling_time(sys.dt)
    return _peak(A, B, C, D, tol, stable=pole_stability(A, discrete=dt > 0).stable, dt=dt)
