"""Time responses of a gain-scheduled loop: along a parameter trajectory p(t) and at frozen p.

The loop is the one-degree-of-freedom error feedback of docs/models/weights.md §Robust design:
the scheduled controller sees the
tracking error ``e = r − y`` of the plant's measured outputs and drives the plant's control inputs;
the remaining plant inputs take an optional disturbance ``d(t)``. Along ``p(t)`` the closed loop is
linear time-varying, ``ż = A_cl(p(t)) z + B_cl(p(t)) (r, d)``, integrated by scipy's implicit
solvers (the SCARA loop is stiff: poles from ~1e-3 to ~1e3 rad/s) with the exact Jacobian A_cl.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import DimensionError, SolverError
from ..stability import pole_stability
from .gridded import GriddedSystem
from .polytope import PolytopicSystem
from .rate_result import RateBoundedResult
from .result import LPVResult

__all__ = ["TrackingMetrics", "frozen_step_responses", "simulate_lpv", "tracking_metrics"]


@dataclass(frozen=True)
class _Loop:
    """Index sets of the plant's channels used by the loop."""

    u: np.ndarray
    d: np.ndarray
    y: np.ndarray


def _loop(psys: PolytopicSystem | GriddedSystem, result: LPVResult, control_inputs,
          measured_outputs) -> _Loop:
    if not isinstance(psys, PolytopicSystem | GriddedSystem):
        raise DimensionError(
            f"psys must be a PolytopicSystem or GriddedSystem (the plant), got "
            f"{type(psys).__name__}"
        )
    if not isinstance(result, LPVResult | RateBoundedResult):
        raise DimensionError(f"result must be an LPVResult or a RateBoundedResult, got "
                             f"{type(result).__name__}")
    nu, ny = result.ncon, result.nmeas
    u = np.arange(nu) if control_inputs is None else np.asarray(control_inputs, dtype=int)
    y = np.arange(ny) if measured_outputs is None else np.asarray(measured_outputs, dtype=int)
    if u.shape != (nu,) or np.any((u < 0) | (u >= psys.ninputs)):
        raise DimensionError(
            f"control_inputs={u.tolist()} must list {nu} of the plant's {psys.ninputs} inputs"
        )
    if y.shape != (ny,) or np.any((y < 0) | (y >= psys.noutputs)):
        raise DimensionError(
            f"measured_outputs={y.tolist()} must list {ny} of the plant's {psys.noutputs} outputs"
        )
    d = np.setdiff1d(np.arange(psys.ninputs), u)
    return _Loop(u, d, y)


def _controller(result, p, pdot):
    if isinstance(result, RateBoundedResult):
        return result.controller_matrices(p, pdot)
    return result.controller_matrices(p)


def _rate(p_of_t: Callable[[float], np.ndarray], tt: float, h: float) -> np.ndarray:
    """``ṗ(t)`` by a central difference (the rate the scheduled controller's Ẋ-terms need)."""
    return (np.asarray(p_of_t(tt + h), dtype=float) - np.asarray(p_of_t(tt - h), dtype=float)) \
        / (2 * h)


class _Schedule:
    """``K(p(t), ṗ(t))`` of a rate-bounded design sampled at the output times, linear in between.

    Rebuilding K(p, ṗ) takes milliseconds (a factorisation of the basic LMI), and an implicit
    integrator asks for it thousands of times per second of a fast trajectory; sampling it on
    the output grid is the first-order-hold implementation of the scheduler.
    """

    def __init__(self, result, p_of_t, t: np.ndarray, h: float):
        self.pdot = np.array([_rate(p_of_t, tt, h) for tt in t])
        mats = [result.controller_matrices(p_of_t(tt), pd) for tt, pd in zip(t, self.pdot,
                                                                          strict=True)]
        self.t = t
        self.mats = [np.stack([m[k] for m in mats]) for k in range(4)]

    def __call__(self, tt: float):
        j = int(np.clip(np.searchsorted(self.t, tt) - 1, 0, self.t.size - 2))
        w = float(np.clip((tt - self.t[j]) / (self.t[j + 1] - self.t[j]), 0.0, 1.0))
        return tuple((1 - w) * M[j] + w * M[j + 1] for M in self.mats)


def _closed_loop(
    psys: PolytopicSystem | GriddedSystem, result, loop: _Loop, p, pdot=None, K=None
):
    """``(A_cl, B_cl, C_cl, D_cl)`` of the frozen loop: inputs (r, d), outputs (y, u, e)."""
    S, n = psys.system_matrix_at(p), psys.nstates
    A, B, C, D = S[:n, :n], S[:n, n:], S[n:, :n], S[n:, n:]
    Bu, Bd, C, Du, Dd = (
        B[:, loop.u],
        B[:, loop.d],
        C[loop.y],
        D[np.ix_(loop.y, loop.u)],
        D[np.ix_(loop.y, loop.d)],
    )
    Ak, Bk, Ck, Dk = _controller(result, p, pdot) if K is None else K
    nk, ny = Ak.shape[0], C.shape[0]
    try:
        M = np.linalg.inv(np.eye(Dk.shape[0]) + Dk @ Du)
    except np.linalg.LinAlgError as exc:
        raise SolverError(
            f"the loop is ill-posed at p = {np.ravel(p).tolist()}: I + Dk Du is singular"
        ) from exc
    # u = Ux x + Uk xk + Ur r + Ud d;  e = r - C x - Du u - Dd d
    U = np.hstack([-M @ Dk @ C, M @ Ck])
    Ur, Ud = M @ Dk, -M @ Dk @ Dd
    E = np.hstack([-C, np.zeros((ny, nk))]) - Du @ U
    Er, Ed = np.eye(ny) - Du @ Ur, -Dd - Du @ Ud
    Acl = np.vstack([Bu @ U, Bk @ E])  # + diag(A, Ak): added in place (np.block is slow)
    Acl[:n, :n] += A
    Acl[n:, n:] += Ak
    Bcl = np.vstack([np.hstack([Bu @ Ur, Bd + Bu @ Ud]), np.hstack([Bk @ Er, Bk @ Ed])])
    Y = np.hstack([C, np.zeros((ny, nk))]) + Du @ U
    Ccl = np.vstack([Y, U, E])
    Dcl = np.vstack([np.hstack([Du @ Ur, Dd + Du @ Ud]), np.hstack([Ur, Ud]), np.hstack([Er, Ed])])
    return Acl, Bcl, Ccl, Dcl


def _signal(f, t: np.ndarray, width: int, name: str) -> np.ndarray:
    vals = np.asarray([np.atleast_1d(np.asarray(f(tt), dtype=float)) for tt in t])
    if vals.shape != (t.size, width):
        raise DimensionError(f"{name}(t) must return {width} value(s); got shape {vals.shape[1:]}")
    return vals


def simulate_lpv(
    psys: PolytopicSystem | GriddedSystem,
    result: LPVResult,
    p_of_t: Callable[[float], np.ndarray],
    t,
    r_of_t: Callable[[float], np.ndarray],
    *,
    d_of_t: Callable[[float], np.ndarray] | None = None,
    control_inputs: Sequence[int] | None = None,
    measured_outputs: Sequence[int] | None = None,
    method: str = "Radau",
    rtol: float = 1e-6,
    atol: float = 1e-9,
) -> dict[str, np.ndarray]:
    """Simulate the scheduled loop along ``p(t)`` from rest.

    Parameters
    ----------
    psys : PolytopicSystem or GriddedSystem
        The plant (not the generalized plant), scheduled on the same parameters as ``result``;
        a GriddedSystem is interpolated between its grid points (:meth:`GriddedSystem.at`).
    result : LPVResult or RateBoundedResult
        The synthesis result; ``K(p(t))`` is ``result.controller_matrices(p(t))``, and for a
        rate-bounded design ``K(p(t), ṗ(t))`` with ṗ by central differences of ``p_of_t``
        (step 1e-6 of the time span), rebuilt at the times ``t`` and linear in between (a
        first-order hold: choose ``t`` fine enough for the trajectory).
    p_of_t, r_of_t : callable
        Parameter trajectory ``t -> (k,)`` (inside the polytope) and reference ``t -> (nmeas,)``.
    t : array_like
        Increasing output times [s], starting at the initial time.
    d_of_t : callable, optional
        Disturbance on the plant's other inputs (default zero).
    control_inputs, measured_outputs : sequence of int, optional
        Plant inputs driven by the controller / outputs fed back; default the first ``ncon`` /
        ``nmeas`` (the SCARA joint models have inputs ``(u, τ_LD)`` and output ``θ_L``).
    method, rtol, atol
        Passed to :func:`scipy.integrate.solve_ivp` (an implicit method: the loop is stiff).

    Returns
    -------
    dict
        ``t`` (N,), ``p``, ``pdot`` (N, k), ``r``, ``y``, ``e`` (N, nmeas), ``u`` (N, ncon), ``d``,
        ``x`` (N, plant states), ``xk`` (N, controller states).

    Examples
    --------
    >>> import control as ct
    >>> from robustctl.lpv import PolytopicSystem, lpv_hinfsyn
    >>> plant = PolytopicSystem.from_box(lambda q: ct.ss(-q[0], 1, 1, 0), [1.0], [2.0])
    >>> gen = PolytopicSystem([ct.ss(v.A, [[0, 1]], [[-1], [0], [-1]], [[1, 0], [0, 0.1], [1, 0]])
    ...                        for v in plant.vertices], plant.params)
    >>> res = lpv_hinfsyn(gen, 1, 1)
    >>> t = np.linspace(0, 5, 51)
    >>> out = simulate_lpv(plant, res, lambda tt: [1.5 + 0.5 * np.sin(tt)], t, lambda tt: 1.0)
    >>> out["y"].shape, out["u"].shape
    ((51, 1), (51, 1))
    >>> frozen_step_responses(plant, res, [[1.0], [2.0]], t)["stable"].tolist()
    [True, True]
    """
    loop = _loop(psys, result, control_inputs, measured_outputs)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
        raise DimensionError("t must be an increasing 1-D array of at least 2 times")
    nd = loop.d.size
    dfun = (lambda _t: np.zeros(nd)) if d_of_t is None else d_of_t

    h = 1e-6 * max(1.0, float(t[-1] - t[0]))
    sched = _Schedule(result, p_of_t, t, h) if isinstance(result, RateBoundedResult) else None

    def gain(tt):
        return None if sched is None else sched(tt)

    last: dict = {}

    def frozen(tt):
        # Radau asks for the Jacobian at the time of its last right-hand side: one loop serves both
        if last.get("t") != tt:
            last["t"], last["loop"] = tt, _closed_loop(psys, result, loop, p_of_t(tt), K=gain(tt))
        return last["loop"]

    def rhs(tt, z):
        Acl, Bcl, _, _ = frozen(tt)
        v = np.concatenate([np.atleast_1d(r_of_t(tt)), np.atleast_1d(dfun(tt))]).astype(float)
        return Acl @ z + Bcl @ v

    def jac(tt, z):
        return frozen(tt)[0]

    nz = psys.nstates + _controller(result, p_of_t(t[0]), None)[0].shape[0]
    sol = solve_ivp(
        rhs, (t[0], t[-1]), np.zeros(nz), method=method, t_eval=t, jac=jac, rtol=rtol, atol=atol
    )
    if not sol.success:
        raise SolverError(f"solve_ivp ({method}) failed: {sol.message}")
    return _outputs(psys, result, loop, t, sol.y.T, p_of_t, r_of_t, dfun, h, sched)


def _outputs(psys, result, loop, t, Z, p_of_t, r_of_t, dfun, h, sched) -> dict[str, np.ndarray]:
    ny, nu, n = loop.y.size, loop.u.size, psys.nstates
    P = _signal(p_of_t, t, psys.nparams, "p_of_t")
    R = _signal(r_of_t, t, ny, "r_of_t")
    Dd = _signal(dfun, t, loop.d.size, "d_of_t") if loop.d.size else np.zeros((t.size, 0))
    out = np.empty((t.size, 2 * ny + nu))
    Pd = np.array([_rate(p_of_t, tt, h) for tt in t]) if sched is None else sched.pdot
    for j in range(t.size):
        K = None if sched is None else tuple(M[j] for M in sched.mats)
        _, _, Ccl, Dcl = _closed_loop(psys, result, loop, P[j], K=K)
        out[j] = Ccl @ Z[j] + Dcl @ np.concatenate([R[j], Dd[j]])
    return {
        "t": t,
        "p": P,
        "pdot": Pd,
        "r": R,
        "d": Dd,
        "y": out[:, :ny],
        "u": out[:, ny : ny + nu],
        "e": out[:, ny + nu :],
        "x": Z[:, :n],
        "xk": Z[:, n:],
    }


def frozen_step_responses(
    psys: PolytopicSystem | GriddedSystem,
    result: LPVResult,
    params,
    t,
    *,
    control_inputs: Sequence[int] | None = None,
    measured_outputs: Sequence[int] | None = None,
) -> dict[str, np.ndarray]:
    """Unit-step responses ``r -> (y, u)`` of the loop frozen at each row of ``params``.

    Returns ``t`` (N,), ``params`` (q, k), ``y``, ``u`` (q, N) for the first reference channel,
    ``stable`` (q,) and ``poles`` (the closed-loop spectral abscissa at each point).
    """
    import control as ct

    loop = _loop(psys, result, control_inputs, measured_outputs)
    t = np.asarray(t, dtype=float)
    pts = np.atleast_2d(np.asarray(params, dtype=float))
    ys, us, absc, stable = [], [], [], []
    for p in pts:
        Acl, Bcl, Ccl, Dcl = _closed_loop(psys, result, loop, p)
        verdict = pole_stability(Acl)
        absc.append(verdict.abscissa)
        stable.append(verdict.stable)
        ny = loop.y.size
        sys = ct.ss(Acl, Bcl[:, :1], Ccl[: ny + loop.u.size], Dcl[: ny + loop.u.size, :1])
        resp = ct.step_response(sys, T=t)
        outs = np.asarray(resp.outputs).reshape(ny + loop.u.size, -1)
        ys.append(outs[0])
        us.append(outs[ny])
    absc = np.array(absc)
    return {
        "t": t,
        "params": pts,
        "y": np.array(ys),
        "u": np.array(us),
        "stable": np.array(stable, dtype=bool),
        "abscissa": absc,
    }


@dataclass(frozen=True)
class TrackingMetrics:
    """Step-tracking figures of a simulated response against a constant reference ``r``.

    ``overshoot`` [%] of ``r``; ``settling_time`` [s]: last time ``|y − r| > band·|r|`` (``nan``
    if not settled by the end); ``rise_time`` [s]: 10 → 90 % of ``r``; ``final_error``: ``|y − r|``
    at the last time; ``peak_control``: ``max |u|``.
    """

    overshoot: float
    settling_time: float
    rise_time: float
    final_error: float
    peak_control: float


def tracking_metrics(t, y, r: float, u=None, *, band: float = 0.02) -> TrackingMetrics:
    """:class:`TrackingMetrics` of a scalar response ``y(t)`` tracking the constant ``r``.

    ``band`` is the settling band as a fraction of ``|r|`` (default 2 %).

    Examples
    --------
    >>> t = np.linspace(0, 10, 10001)
    >>> m = tracking_metrics(t, 1 - np.exp(-t), 1.0)
    >>> round(m.rise_time, 2), round(m.settling_time, 2), m.overshoot  # ln 9, ln 50
    (2.2, 3.91, 0.0)
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float).ravel()
    if t.shape != y.shape or r == 0:
        raise DimensionError("tracking_metrics needs t and y of equal length and r != 0")
    err = np.abs(y - r)
    out = np.flatnonzero(err > band * abs(r))
    if out.size == 0:
        settle = float(t[0])
    elif out[-1] == t.size - 1:
        settle = float("nan")
    else:
        settle = float(t[out[-1] + 1])
    s = y / r
    i10, i90 = np.flatnonzero(s >= 0.1), np.flatnonzero(s >= 0.9)
    rise = float(t[i90[0]] - t[i10[0]]) if i90.size and i10.size else float("nan")
    peak_u = float(np.max(np.abs(u))) if u is not None else float("nan")
    return TrackingMetrics(
        float(max(0.0, 100 * (np.max(s) - 1))), settle, rise, float(err[-1]), peak_u
    )
