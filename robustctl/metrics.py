"""Loop and time-response metrics of a feedback design.

:func:`loop_metrics` takes the plant ``G`` and controller ``K`` of the negative-feedback loop
``u = K (r - y)`` (``S = (I + GK)^-1``, ``T = GK S``): peak sensitivities by SLICOT AB13DD, gain
and phase margins and crossover frequencies from ``L(jω) = G K (jω)`` on a dense logarithmic grid
refined by Brent's method, and internal stability from the poles of the closed loop of ``G`` and
``K`` (not from ``S`` alone, which could hide an unstable cancellation).
:func:`step_metrics` measures a simulated step response.

Stability is decided by :func:`robustctl.stability.pole_stability` (poles within their rounding
band of the imaginary axis are marginal, not stable). A figure that presumes stability (a peak
sensitivity, a margin, a settling time) is ``nan`` when the loop or system is not stable, and the
result says ``stable=False``: no number of an unstable design can be read as a good one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.optimize import brentq

from ._summary import Summarized, Summary, num
from ._threads import single_blas_thread
from ._validate import finite_lti
from .errors import DimensionError
from .frequency import log_grid, response_stack
from .norms import linf_norm
from .stability import pole_stability

__all__ = ["LoopMetrics", "StepMetrics", "loop_metrics", "step_metrics"]


@dataclass(frozen=True)
class LoopMetrics(Summarized):
    """Robustness and bandwidth figures of the loop ``L = G K``.

    When the closed loop is not internally stable (``stable=False``, unstable or marginal),
    ``ms``, ``mt``, ``gm``, ``pm`` and ``bandwidth`` are ``nan``: they are robustness figures of a
    stable loop and have no meaning otherwise. ``wc`` and ``w180`` are crossings of ``L(jω)``
    alone and are kept. The open loop ``L`` itself may be unstable or marginal (an integrator).

    Attributes
    ----------
    ms, mt : float
        ``‖S‖∞`` and ``‖T‖∞`` (``nan`` unless ``stable``).
    gm : float
        Gain margin (absolute, not dB): ``1/|L(jω180)|`` at the worst phase crossover; ``inf``
        when the phase never crosses -180°. ``nan`` for MIMO loops and unless ``stable``.
    pm : float
        Phase margin [deg] at the worst gain crossover (``inf`` without one; ``nan`` for MIMO and
        unless ``stable``).
    wc : float
        Gain crossover frequency [rad/s]: where ``|L|`` first crosses 1 from above.
    w180 : float
        Phase crossover frequency [rad/s] with the smallest ``1/|L|`` (the one of ``gm``).
    bandwidth : float
        ``ωB`` [rad/s]: where ``σ̄(S(jω))`` first crosses ``1/√2`` from below (``nan`` unless
        ``stable``).
    stable : bool
        Closed loop of ``G`` and ``K`` internally stable.
    """

    ms: float
    mt: float
    gm: float
    pm: float
    wc: float
    w180: float
    bandwidth: float
    stable: bool

    def _summary(self) -> Summary:
        return Summary(
            "loop metrics",
            f"Ms = {num(self.ms, 4)}, Mt = {num(self.mt, 4)}, PM = {num(self.pm, 4)}°, "
            f"closed loop {'stable' if self.stable else 'NOT stable'}",
            (("gain margin", f"{num(self.gm, 4)} at ω180 = {num(self.w180, 4)} rad/s"),
             ("phase margin", f"{num(self.pm, 4)}° at ωc = {num(self.wc, 4)} rad/s"),
             ("bandwidth ωB", f"{num(self.bandwidth, 4)} rad/s")))


def _ss(name: str, sys) -> ct.StateSpace:
    if not isinstance(sys, ct.TransferFunction | ct.StateSpace):
        raise DimensionError(f"{name} must be a control LTI system, got {type(sys).__name__}")
    finite_lti(name, sys)  # before ct.ss: tf -> ss of NaN data does not return (SLICOT TD04AD)
    if not ct.isctime(sys, strict=False):
        raise DimensionError(f"{name} must be continuous time, got dt = {sys.dt!r}; convert it "
                             "with control.d2c")
    return ct.ss(sys)


def _closed_loop_A(G: ct.StateSpace, K: ct.StateSpace) -> np.ndarray:
    """State matrix of the loop y = G u, u = -K y (states of G, then K)."""
    Dg, Dk = np.asarray(G.D, float), np.asarray(K.D, float)
    R = np.eye(Dk.shape[0]) + Dk @ Dg
    # u = Ck xk - Dk y  =>  u = R^-1 (Ck xk - Dk Cg xg)
    Lu = np.linalg.solve(R, np.hstack([-Dk @ G.C, np.asarray(K.C, float)]))
    ng = G.nstates
    Ly = np.hstack([np.asarray(G.C, float), np.zeros((G.noutputs, K.nstates))]) + Dg @ Lu
    A = np.block([[G.A, np.zeros((ng, K.nstates))], [np.zeros((K.nstates, ng)), K.A]])
    B2 = np.vstack([G.B, np.zeros((K.nstates, G.ninputs))])
    Bk = np.vstack([np.zeros((ng, G.noutputs)), K.B])
    return A + B2 @ Lu - Bk @ Ly


def _grid(*systems: ct.StateSpace) -> np.ndarray:
    """200 points per decade from 1/1000 of the smallest pole or zero to 1000 times the largest."""
    mags = [abs(p) for s in systems for p in np.linalg.eigvals(s.A)]
    mags += [abs(z) for s in systems if s.nstates for z in np.atleast_1d(s.zeros())]
    return log_grid(mags, margin=3, per_decade=200, min_points=50)


def _response(sys: ct.StateSpace, w: np.ndarray) -> np.ndarray:
    """Frequency response (n_out, n_in, len(w)) by one linear solve per frequency."""
    return np.moveaxis(response_stack(sys.A, sys.B, sys.C, sys.D, w), 0, 2)


def _crossings(f, w: np.ndarray, values: np.ndarray) -> list[tuple[float, int]]:
    """Roots of f(log ω) between grid points where ``values`` changes sign, with the direction."""
    out = []
    logw = np.log(w)
    for i in np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0):
        root = brentq(f, logw[i], logw[i + 1], xtol=1e-12)
        out.append((math.exp(root), int(np.sign(values[i + 1] - values[i]))))
    return out


def _dc(L: ct.StateSpace) -> complex | None:
    """``L(0)``, or None when ``L`` has a pole at (or numerically at) the origin."""
    A = np.asarray(L.A, float)
    if A.size and not np.linalg.cond(A) < 1e12:
        return None
    return complex(_response(L, np.zeros(1))[0, 0, 0])


def _margins(L: ct.StateSpace, w: np.ndarray):
    """(gm, pm, wc, w180) of a SISO loop gain."""
    def ev(logw: float) -> complex:
        return complex(_response(L, np.array([math.exp(logw)]))[0, 0, 0])

    resp = _response(L, w)[0, 0]
    gain = _crossings(lambda x: abs(ev(x)) - 1.0, w, np.abs(resp) - 1.0)
    phase = _crossings(lambda x: ev(x).imag, w, resp.imag)
    phase = [(wp, 1.0 / abs(ev(math.log(wp)))) for wp, _ in phase
             if ev(math.log(wp)).real < 0]
    # L is real at ω = 0 and ω = ∞ too: a negative L(0) (an open-loop unstable plant stabilised
    # by a gain, 2/(s - 1)) or L(∞) is a crossing of the negative real axis, as in MATLAB's
    # allmargin; the grid starts above 0 and stops below ∞, so these ends are added here
    for w_end, value in ((0.0, _dc(L)), (math.inf, complex(np.asarray(L.D)[0, 0]))):
        if value is not None and value.real < 0 and abs(value.imag) <= 1e-12 * abs(value):
            phase.append((w_end, 1.0 / abs(value)))
    gm = min((g for _, g in phase), default=math.inf)
    w180 = min(phase, key=lambda p: p[1], default=(math.nan, 0.0))[0]
    pms = [(180.0 + math.degrees(np.angle(ev(math.log(wg)))) + 180.0) % 360.0 - 180.0
           for wg, _ in gain]
    pm = min(pms, default=math.inf)
    down = [wg for wg, d in gain if d < 0]
    wc = down[0] if down else (gain[0][0] if gain else math.nan)
    return gm, pm, wc, w180


def loop_metrics(G, K) -> LoopMetrics:
    """Sensitivity peaks, margins, crossover, bandwidth and stability of ``u = K (r - y)``.

    Parameters
    ----------
    G, K : control.StateSpace or control.TransferFunction
        Plant (``ny x nu``) and controller (``nu x ny``), continuous time.

    Returns
    -------
    LoopMetrics
        With ``stable=False`` and ``nan`` robustness figures when the closed loop is not
        internally stable (see :class:`LoopMetrics`).

    Raises
    ------
    DimensionError
        ``G`` or ``K`` is not a continuous-time LTI system, has NaN/inf coefficients, or the
        sizes do not match.

    Examples
    --------
    >>> import control as ct
    >>> m = loop_metrics(ct.tf([1], [1, 0]), ct.tf([1], [1]))   # L = 1/s
    >>> round(m.ms, 6), round(m.pm, 3), round(m.wc, 6), m.gm, m.stable
    (1.0, 90.0, 1.0, inf, True)
    >>> u = loop_metrics(ct.tf([1], [1, 1]), ct.tf([-2], [1]))   # closed-loop pole at s = +1
    >>> u.stable, u.ms, u.gm
    (False, nan, nan)
    """
    G, K = _ss("G", G), _ss("K", K)
    if (K.ninputs, K.noutputs) != (G.noutputs, G.ninputs):
        raise DimensionError(f"K must be {G.ninputs}x{G.noutputs} (nu x ny) for G "
                             f"{G.noutputs}x{G.ninputs}, got {K.noutputs}x{K.ninputs}")
    with single_blas_thread():
        stable = pole_stability(_closed_loop_A(G, K)).stable
        L = ct.series(K, G)
        w = _grid(G, K)
        if G.noutputs == 1 and G.ninputs == 1:
            gm, pm, wc, w180 = _margins(L, w)
        else:
            gm = pm = wc = w180 = math.nan
        if not stable:  # a margin or a peak of S of an unstable loop means nothing
            return LoopMetrics(ms=math.nan, mt=math.nan, gm=math.nan, pm=math.nan, wc=wc,
                               w180=w180, bandwidth=math.nan, stable=False)
        S = ct.feedback(ct.ss([], [], [], np.eye(G.noutputs)), L)
        T = ct.feedback(L, ct.ss([], [], [], np.eye(G.noutputs)))
        # the loop is internally stable (above), so the peak gains are the H∞ norms; S's own
        # realization is not re-judged (its rounding bands differ from the loop's)
        ms, mt = linf_norm(S).value, linf_norm(T).value
        sv = np.linalg.svd(np.moveaxis(_response(S, w), 2, 0), compute_uv=False)[:, 0]
        low = [wb for wb, d in _crossings(lambda x: _sigma_s(S, x), w, sv - 2**-0.5) if d > 0]
        bandwidth = low[0] if low else math.nan
    return LoopMetrics(ms=ms, mt=mt, gm=gm, pm=pm, wc=wc, w180=w180, bandwidth=bandwidth,
                       stable=True)


def _sigma_s(S: ct.StateSpace, logw: float) -> float:
    R = _response(S, np.array([math.exp(logw)]))[:, :, 0]
    return float(np.linalg.svd(R, compute_uv=False)[0]) - 2**-0.5


@dataclass(frozen=True)
class StepMetrics(Summarized):
    """Characteristics of a unit-step response ``y(t)``.

    For a system that is not stable (an unstable pole, or a marginal one such as an integrator,
    whose step response is a ramp) every number is ``nan`` and ``stable`` is ``False``: over a
    finite horizon they would only measure the horizon.

    Attributes
    ----------
    overshoot : float
        ``100 (max y - y∞)/|y∞|`` [%] (sign-adjusted for negative ``y∞``); ``nan`` when ``y∞ = 0``
        (a disturbance response: use ``peak``).
    rise_time : float
        10 % to 90 % of ``y∞`` [s], crossings interpolated linearly (``nan`` when ``y∞ = 0`` or
        not reached).
    settling_time : float
        Last time ``|y - y∞|`` exceeds 2 % of ``|y∞|`` (of ``peak`` when ``y∞ = 0``) [s];
        ``nan`` when the response has not settled by the end of the time grid.
    steady_state : float
        ``y∞``: the DC gain.
    peak : float
        ``max |y|``.
    peak_time : float
        Time of ``peak`` [s].
    stable : bool
        Every pole of the system is stable (:func:`robustctl.stability.pole_stability`).
    """

    overshoot: float
    rise_time: float
    settling_time: float
    steady_state: float
    peak: float
    peak_time: float
    stable: bool = True

    def _summary(self) -> Summary:
        return Summary(
            "step response",
            f"overshoot {num(self.overshoot, 3)} %, rise {num(self.rise_time, 3)} s, settling "
            f"{num(self.settling_time, 3)} s",
            (("steady state", num(self.steady_state)),
             ("peak", f"{num(self.peak)} at {num(self.peak_time, 4)} s"),
             ("stable", str(self.stable))))


def _cross(t: np.ndarray, f: np.ndarray, i: int) -> float:
    """Time where f crosses 0 between samples i-1 and i (linear interpolation)."""
    if i <= 0:
        return float(t[0])
    return float(t[i - 1] + (t[i] - t[i - 1]) * f[i - 1] / (f[i - 1] - f[i]))


def _metrics_of(t: np.ndarray, y: np.ndarray, yss: float) -> StepMetrics:
    k = int(np.argmax(np.abs(y)))
    peak, peak_time = float(abs(y[k])), float(t[k])
    ref = abs(yss) if abs(yss) > 1e-9 * max(peak, 1e-300) else 0.0
    excess = np.abs(y - yss) - 0.02 * (ref if ref else peak)
    outside = np.flatnonzero(excess > 0)
    if not outside.size:
        settling = float(t[0])
    elif outside[-1] == t.size - 1:
        settling = math.nan  # not settled within the simulated horizon
    else:
        settling = _cross(t, excess, outside[-1] + 1)
    if not ref:
        return StepMetrics(math.nan, math.nan, settling, float(yss), peak, peak_time)
    z = y * np.sign(yss)
    overshoot = max(0.0, 100.0 * (float(z.max()) - ref) / ref)
    i10, i90 = np.flatnonzero(z >= 0.1 * ref), np.flatnonzero(z >= 0.9 * ref)
    if i10.size and i90.size:
        rise = _cross(t, z - 0.9 * ref, i90[0]) - _cross(t, z - 0.1 * ref, i10[0])
    else:
        rise = math.nan
    return StepMetrics(overshoot, rise, settling, float(yss), peak, peak_time)


def step_metrics(sys, t=None) -> StepMetrics:
    """Overshoot, 10–90 % rise time, 2 % settling time and steady state of a SISO step response.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        SISO, continuous time: a reference (``T``) or disturbance (``S·Gd``) transfer function.
    t : array_like, optional
        Time grid [s], increasing from 0; default: python-control's automatic choice.

    Returns
    -------
    StepMetrics
        All ``nan`` with ``stable=False`` when ``sys`` is unstable or marginal.

    Raises
    ------
    DimensionError
        ``sys`` is not a SISO continuous-time LTI system, has NaN/inf coefficients, or ``t`` is
        not an increasing grid.

    Examples
    --------
    >>> import control as ct
    >>> m = step_metrics(ct.tf([1], [1, 1]), t=[i / 1000 for i in range(10001)])
    >>> round(m.rise_time, 3), round(m.settling_time, 3), m.overshoot, round(m.steady_state, 6)
    (2.197, 3.912, 0.0, 1.0)
    >>> step_metrics(ct.tf([1], [1, -1]))   # unstable: no step characteristics
    StepMetrics(overshoot=nan, rise_time=nan, settling_time=nan, steady_state=nan, peak=nan, \
peak_time=nan, stable=False)
    """
    sys = _ss("sys", sys)
    if (sys.ninputs, sys.noutputs) != (1, 1):
        raise DimensionError(f"step_metrics needs a SISO system, got {sys.noutputs}x{sys.ninputs}")
    if t is not None:
        t = np.asarray(t, dtype=float)
        if t.ndim != 1 or t.size < 3 or np.any(np.diff(t) <= 0):
            raise DimensionError("step_metrics: t must be an increasing 1-D grid of >= 3 times")
    with single_blas_thread():
        if not pole_stability(np.asarray(sys.A, dtype=float)).stable:
            nan = math.nan
            return StepMetrics(nan, nan, nan, nan, nan, nan, stable=False)
        resp = ct.step_response(sys, T=t)
        tt, y = np.asarray(resp.time), np.asarray(resp.outputs).reshape(-1)
        yss = float(np.real(ct.dcgain(sys)))
    return _metrics_of(tt, y, yss)
