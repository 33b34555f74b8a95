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
from .polytope import PolytopicSystem, weighted_matrix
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

    Rebuilding K(p, ṗ) takes milliseconds point by point (a factorisation of the basic LMI),
    and an implicit integrator asks for it thousands of times per second of a fast trajectory;
    sampling it on the output grid is the first-order-hold implementation of the scheduler. The
    samples come from :meth:`RateBoundedResult.controllers_along` (the basic LMIs of all output
    times factorised as stacks).
    """

    def __init__(self, result, P: np.ndarray, pdot: np.ndarray, t: np.ndarray):
        self.t = t
        self.mats = list(result.controllers_along(P, pdot))
        # the four matrices side by side, so that one interpolation serves them all
        self._flat = np.hstack([M.reshape(t.size, -1) for M in self.mats])
        ends = np.cumsum([0] + [M[0].size for M in self.mats])
        self._parts = [(slice(a, b), M.shape[1:])
                       for a, b, M in zip(ends[:-1], ends[1:], self.mats, strict=True)]

    def __call__(self, tt: float):
        j = min(max(int(np.searchsorted(self.t, tt)) - 1, 0), self.t.size - 2)
        w = float(min(max((tt - self.t[j]) / (self.t[j + 1] - self.t[j]), 0.0), 1.0))
        K = (1 - w) * self._flat[j] + w * self._flat[j + 1]
        return tuple(K[sl].reshape(shape) for sl, shape in self._parts)


def _blocks(psys: PolytopicSystem | GriddedSystem, loop: _Loop, S: np.ndarray):
    """``(A, Bu, Bd, C, Du, Dd)`` of the loop from system matrices ``S`` (leading axes allowed)."""
    n = psys.nstates
    A, B, C, D = S[..., :n, :n], S[..., :n, n:], S[..., n:, :n], S[..., n:, n:]
    Dy = D[..., loop.y, :]
    return A, B[..., loop.u], B[..., loop.d], C[..., loop.y, :], Dy[..., loop.u], Dy[..., loop.d]


def _as_slice(ix: np.ndarray, offset: int) -> slice | None:
    """``offset + ix`` as a slice when ``ix`` is a run of consecutive indices (else None)."""
    if ix.size and np.any(np.diff(ix) != 1):
        return None
    start = offset + (int(ix[0]) if ix.size else 0)
    return slice(start, start + ix.size)


def _gains(Du, Dd, C, K, p):
    """``u = U z + Ur r + Ud d``, ``e = E z + Er r + Ed d`` of the loop (leading axes allowed)."""
    Ak, _, Ck, Dk = K
    nk, ny = Ak.shape[-1], C.shape[-2]
    lead = np.broadcast_shapes(*(X.shape[:-2] for X in (Du, Dd, C, Ck, Dk)))
    try:
        M = np.linalg.inv(np.eye(Dk.shape[-2]) + Dk @ Du)
    except np.linalg.LinAlgError as exc:
        raise SolverError(
            f"the loop is ill-posed at p = {np.ravel(p).tolist()}: I + Dk Du is singular"
        ) from exc
    # u = Ux x + Uk xk + Ur r + Ud d;  e = r - C x - Du u - Dd d
    U = _hstack([-M @ Dk @ C, M @ Ck], lead)
    Ur, Ud = M @ Dk, -M @ Dk @ Dd
    E = _hstack([-C, np.zeros((ny, nk))], lead) - Du @ U
    Er, Ed = np.eye(ny) - Du @ Ur, -Dd - Du @ Ud
    return U, Ur, Ud, E, Er, Ed


def _hstack(blocks, lead: tuple[int, ...]) -> np.ndarray:
    """``np.hstack`` of matrices or of stacks of them (each broadcast to the leading axes)."""
    return np.concatenate([np.broadcast_to(X, lead + X.shape[-2:]) for X in blocks], axis=-1)


def _closed_loop(
    psys: PolytopicSystem | GriddedSystem, result, loop: _Loop, p, pdot=None, K=None, S=None
):
    """``(A_cl, B_cl, C_cl, D_cl)`` of the frozen loop: inputs (r, d), outputs (y, u, e).

    ``S``: the plant's system matrix at ``p`` when the caller has it already.
    """
    S = psys.system_matrix_at(p) if S is None else S
    A, Bu, Bd, C, Du, Dd = _blocks(psys, loop, S)
    K = _controller(result, p, pdot) if K is None else K
    Ak, Bk = K[0], K[1]
    n = A.shape[0]
    U, Ur, Ud, E, Er, Ed = _gains(Du, Dd, C, K, p)
    Acl = np.vstack([Bu @ U, Bk @ E])  # + diag(A, Ak): added in place (np.block is slow)
    Acl[:n, :n] += A
    Acl[n:, n:] += Ak
    Bcl = np.vstack([np.hstack([Bu @ Ur, Bd + Bu @ Ud]), np.hstack([Bk @ Er, Bk @ Ed])])
    Ccl, Dcl = _output_matrices(C, Du, Dd, U, Ur, Ud, E, Er, Ed)
    return Acl, Bcl, Ccl, Dcl


def _output_matrices(C, Du, Dd, U, Ur, Ud, E, Er, Ed):
    """``C_cl, D_cl`` of the loop's outputs (y, u, e) from its gains (leading axes allowed)."""
    lead = U.shape[:-2]
    ny, nk = C.shape[-2], U.shape[-1] - C.shape[-1]
    Y = _hstack([C, np.zeros((ny, nk))], lead) + Du @ U
    Ccl = np.concatenate([Y, U, E], axis=-2)
    Dcl = np.concatenate([_hstack([Du @ Ur, Dd + Du @ Ud], lead), _hstack([Ur, Ud], lead),
                          _hstack([Er, Ed], lead)], axis=-2)
    return Ccl, Dcl


class _FrozenLoops:
    """``(A_cl, B_cl)`` of the loop at one ``p`` (the integrator's right-hand side) and
    ``(C_cl, D_cl)`` at all output times at once.

    Built once per simulation: the plant's and the design's convex weights are shared when they
    sit on the same parameter points (one ``coordinates`` call instead of two), and a plant
    whose ``Du`` (controls to measurements) is zero at every vertex takes the loop with
    ``(I + Dk Du)⁻¹ = I`` written out, which is the same arithmetic without the products by
    zero blocks (:func:`_closed_loop` is the general form; the tests pin one on the other).
    """

    def __init__(self, psys, result, loop: _Loop):
        self.psys, self.result, self.loop = psys, result, loop
        S = psys.system_matrices
        self.proper = not np.any(S[:, psys.nstates:, psys.nstates:][:, loop.y][:, :, loop.u])
        self.shared = (isinstance(result, LPVResult) and type(result.plant) is type(psys)
                       and np.array_equal(result.plant.params, psys.params))
        n = psys.nstates
        # the channels as slices of the system matrix where they are contiguous (views, not
        # the copies of fancy indexing)
        u, d, y = (_as_slice(ix, n) for ix in (loop.u, loop.d, loop.y))
        self._cuts = None if None in (u, d, y) else (n, u, d, y)

    def _plant(self, S: np.ndarray):
        if self._cuts is None:
            return _blocks(self.psys, self.loop, S)
        n, u, d, y = self._cuts
        return S[:n, :n], S[:n, u], S[:n, d], S[y, :n], S[y, u], S[y, d]

    def state_matrices(self, p, K=None):
        """``(A_cl, B_cl)`` at ``p`` with the design's ``K(p)`` or the given ``K``."""
        alpha = self.psys.coordinates(p)
        S = weighted_matrix(alpha, self.psys.system_matrices)
        if K is None:
            K = (self.result.controller_from_coordinates(alpha) if self.shared
                 else self.result.controller_matrices(p))
        if not self.proper:
            Acl, Bcl, _, _ = _closed_loop(self.psys, self.result, self.loop, p, K=K, S=S)
            return Acl, Bcl
        A, Bu, Bd, C, _, Dd = self._plant(S)
        Ak, Bk, Ck, Dk = K
        n, nk, ny = A.shape[0], Ak.shape[0], C.shape[0]
        Acl = np.empty((n + nk, n + nk))
        Acl[:n, :n] = A - Bu @ (Dk @ C)
        Acl[:n, n:] = Bu @ Ck
        Acl[n:, :n] = -(Bk @ C)
        Acl[n:, n:] = Ak
        Bcl = np.empty((n + nk, ny + Dd.shape[1]))
        Bcl[:n, :ny] = Bu @ Dk
        Bcl[:n, ny:] = Bd - Bu @ (Dk @ Dd)
        Bcl[n:, :ny] = Bk
        Bcl[n:, ny:] = -(Bk @ Dd)
        return Acl, Bcl

    def output_matrices(self, P: np.ndarray, K=None):
        """``(C_cl, D_cl)`` stacked over the rows of ``P`` (K: stacked controllers, or the
        design's at each row)."""
        alpha = np.array([self.psys.coordinates(p) for p in P])
        S = np.tensordot(alpha, self.psys.system_matrices, axes=1)
        if K is None:
            K = (self.result.controller_from_coordinates(alpha) if self.shared
                 else self.result.controllers_along(P))
        _, _, _, C, Du, Dd = _blocks(self.psys, self.loop, S)
        try:
            gains = _gains(Du, Dd, C, K, P)
        except SolverError:  # name the point: the loop of the first singular one
            for j, p in enumerate(P):
                _gains(Du[j], Dd[j], C[j], tuple(M[j] for M in K), p)
            raise
        return _output_matrices(C, Du, Dd, *gains)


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
    P = _signal(p_of_t, t, psys.nparams, "p_of_t")
    Pd = np.array([_rate(p_of_t, tt, h) for tt in t])
    sched = _Schedule(result, P, Pd, t) if isinstance(result, RateBoundedResult) else None
    loops = _FrozenLoops(psys, result, loop)
    last: dict = {}

    def frozen(tt):
        # Radau asks for the Jacobian at the time of its last right-hand side: one loop serves both
        if last.get("t") != tt:
            K = None if sched is None else sched(tt)
            last["t"], last["loop"] = tt, loops.state_matrices(p_of_t(tt), K)
        return last["loop"]

    def rhs(tt, z):
        Acl, Bcl = frozen(tt)
        v = np.concatenate([np.atleast_1d(r_of_t(tt)), np.atleast_1d(dfun(tt))]).astype(float)
        return Acl @ z + Bcl @ v

    def jac(tt, z):
        return frozen(tt)[0]

    nz = psys.nstates + _controller(result, P[0], None)[0].shape[0]
    sol = solve_ivp(
        rhs, (t[0], t[-1]), np.zeros(nz), method=method, t_eval=t, jac=jac, rtol=rtol, atol=atol
    )
    if not sol.success:
        raise SolverError(f"solve_ivp ({method}) failed: {sol.message}")
    return _outputs(loops, t, sol.y.T, P, Pd, r_of_t, dfun, sched)


def _outputs(loops: _FrozenLoops, t, Z, P, Pd, r_of_t, dfun, sched) -> dict[str, np.ndarray]:
    loop, n = loops.loop, loops.psys.nstates
    ny, nu = loop.y.size, loop.u.size
    R = _signal(r_of_t, t, ny, "r_of_t")
    Dd = _signal(dfun, t, loop.d.size, "d_of_t") if loop.d.size else np.zeros((t.size, 0))
    Ccl, Dcl = loops.output_matrices(P, None if sched is None else tuple(sched.mats))
    out = (Ccl @ Z[:, :, None] + Dcl @ np.concatenate([R, Dd], axis=1)[:, :, None])[:, :, 0]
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
