"""Closed-loop simulation of a robot (RNE core), a controller, optional servo and disturbances.

The state is ``(q, q̇, actuator state, controller state)``; each right-hand side evaluation makes
one fused core call for M(q) and the bias C q̇ + G of the plant (:mod:`._kernel`) plus the
controller's own model calls. Torque limits are applied by clipping, and their crossings are
located by ``solve_ivp`` events.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy.integrate import solve_ivp

from .._summary import Summarized, Summary, num
from ..errors import DimensionError, InvalidOptionError, SolverError
from ..progress import log_progress
from ..robot import Robot
from . import _kernel
from .actuator import CurrentLoopServo, JointServo
from .controllers import Controller
from .trajectories import Reference, RefPoint

__all__ = ["ModelError", "SimulationResult", "simulate"]

_log = logging.getLogger("robustctl.nonlinear.simulate")
Method = Literal["RK45", "DOP853", "Radau", "LSODA", "BDF"]


@dataclass(frozen=True)
class ModelError:
    """How the simulated plant differs from the nominal robot the controller was built on.

    Parameters
    ----------
    mass : float or array_like (n,)
        Scale of each link's mass (and, with it, of its inertia tensor), e.g. 1.2 = 20 % heavier.
    inertia : float or array_like (n,)
        Extra scale of each link's inertia tensor about its centre of mass.
    viscous : float or array_like (n,)
        Plant joint viscous friction b(q̇) = F q̇ (N m s/rad or N s/m), unknown to the model.
    """

    mass: float | np.ndarray = 1.0
    inertia: float | np.ndarray = 1.0
    viscous: float | np.ndarray = 0.0

    def plant(self, robot: Robot) -> Robot:
        """The perturbed robot."""
        from ..robot import Link

        n = robot.n
        ms = np.broadcast_to(np.asarray(self.mass, dtype=float), (n,))
        js = np.broadcast_to(np.asarray(self.inertia, dtype=float), (n,))
        if np.any(ms < 0) or np.any(js < 0) or not np.all(np.isfinite(ms * js)):
            raise DimensionError(f"model_error mass and inertia scales must be finite and >= 0, "
                                 f"got mass={ms.tolist()}, inertia={js.tolist()}")
        links = [Link(lk.mass * m, com=lk.com_in_frame(jt), inertia=lk.inertia * m * s,
                      motor_inertia=lk.motor_inertia)
                 for lk, jt, m, s in zip(robot.links, robot.joints, ms, js, strict=True)]
        return Robot(robot.joints, links, gravity=robot.gravity, name=f"{robot.name} (plant)")

    def friction(self, n: int) -> np.ndarray:
        f = np.broadcast_to(np.asarray(self.viscous, dtype=float), (n,)).copy()
        if np.any(f < 0) or not np.all(np.isfinite(f)):
            raise DimensionError(f"model_error viscous must be finite and >= 0, got {f.tolist()}")
        return f


@dataclass(frozen=True, repr=False)
class SimulationResult(Summarized):
    """A closed-loop run on the output grid ``t`` (N,).

    Attributes
    ----------
    t : ndarray (N,)
    q, qd : ndarray (N, n)
        Joint positions and velocities.
    tau : ndarray (N, n)
        Commanded joint torque after the torque limits.
    q_ref, qd_ref : ndarray (N, n)
        The reference.
    estimate : ndarray (N, r) or None
        The adaptive laws' parameter estimate φ̂(t).
    actuator_state : ndarray (N, 2k) or None
        Motor angles and speeds of the servo joints.
    saturation_times : tuple of ndarray
        Per joint, the times at which ``|τ|`` crossed its limit.
    nfev : int
        Right-hand side evaluations.
    wall_time : float
        Seconds spent integrating.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    estimate: np.ndarray | None
    actuator_state: np.ndarray | None
    saturation_times: tuple = field(default_factory=tuple)
    nfev: int = 0
    wall_time: float = 0.0

    @property
    def error(self) -> np.ndarray:
        """Tracking error e = q_d − q, (N, n)."""
        return self.q_ref - self.q

    def _summary(self) -> Summary:
        t, n = self.t, self.q.shape[1] if self.q.ndim == 2 else 1
        span = f"{num(t[0], 4)} … {num(t[-1], 4)} s" if t.size else "empty"
        joints = lambda x: ", ".join(num(v, 3) for v in x)  # noqa: E731
        rows = [("time", f"{span}, {t.size} samples"), ("joints", str(n))]
        if t.size:
            rows += [("max |q_d − q|", joints(np.max(np.abs(self.error), axis=0))),
                     ("max |τ|", joints(np.max(np.abs(self.tau), axis=0)))]
        saturated = sum(len(s) for s in self.saturation_times)
        rows += [("saturation", f"{saturated} limit crossings"),
                 ("integration", f"{self.nfev} evaluations, {num(self.wall_time, 3)} s")]
        head = (f"{n} joints over {span}, max |q_d − q| = "
                f"{num(np.max(np.abs(self.error)), 3)}" if t.size else f"{n} joints, no samples")
        data = ("t", "q", "qd", "tau", "q_ref", "qd_ref", "estimate", "actuator_state")
        return Summary("simulation", head, tuple(rows), data)

    def rms_error(self, t_from: float = 0.0) -> np.ndarray:
        """Per-joint RMS of e over t >= t_from."""
        e = self.error[self.t >= t_from]
        return np.sqrt(np.mean(e * e, axis=0))

    def peak_error(self, t_from: float = 0.0) -> np.ndarray:
        """Per-joint max ``|e|`` over t >= t_from."""
        return np.abs(self.error[self.t >= t_from]).max(axis=0)

    @property
    def peak_torque(self) -> np.ndarray:
        """Per-joint max ``|τ|``."""
        return np.abs(self.tau).max(axis=0)

    @property
    def chattering(self) -> np.ndarray:
        """Per-joint total variation of τ per second, ``Σ|Δτ| / T``, on the output grid."""
        T = float(self.t[-1] - self.t[0])
        return np.abs(np.diff(self.tau, axis=0)).sum(axis=0) / T


def _check(robot, controller, reference, t_span, q0, qd0):
    if not isinstance(robot, Robot):
        raise DimensionError(f"robot must be a Robot, got {type(robot).__name__}")
    if not isinstance(controller, Controller):
        raise DimensionError(f"controller must be a robustctl.nonlinear Controller, got "
                             f"{type(controller).__name__}")
    if not isinstance(reference, Reference) or reference.n != robot.n:
        raise DimensionError(f"reference must be a Reference with n = {robot.n}, got "
                             f"{reference!r}")
    t0, t1 = (float(x) for x in t_span)
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
        raise DimensionError(f"t_span must be (t0, t1) with t1 > t0, got {t_span!r}")
    r0 = reference(t0)
    q0 = r0.q if q0 is None else np.asarray(q0, dtype=float)
    qd0 = r0.qd if qd0 is None else np.asarray(qd0, dtype=float)
    for name, v in (("q0", q0), ("qd0", qd0)):
        if v.shape != (robot.n,) or not np.all(np.isfinite(v)):
            raise DimensionError(f"{name} must be finite with shape ({robot.n},), got {v!r}")
    return (t0, t1), q0, qd0


def _limits(tau_max, n):
    if tau_max is None:
        return None
    lim = np.broadcast_to(np.asarray(tau_max, dtype=float), (n,)).copy()
    if np.any(lim <= 0) or np.any(np.isnan(lim)):
        raise DimensionError(f"tau_max must be > 0 per joint (inf for none), got {lim.tolist()}")
    return lim


def simulate(
    robot: Robot,
    controller: Controller,
    reference: Reference,
    t_span,
    *,
    q0=None,
    qd0=None,
    actuator: JointServo | CurrentLoopServo | None = None,
    disturbance: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None = None,
    model_error: ModelError | None = None,
    tau_max=None,
    method: Method | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-8,
    max_step: float = math.inf,
    n_points: int = 501,
    verbose: bool = False,
) -> SimulationResult:
    """Simulate ``robot`` under ``controller`` tracking ``reference`` over ``t_span``.

    Parameters
    ----------
    robot : Robot
        The nominal plant (the controller carries its own model).
    controller : Controller
        Any law of :mod:`robustctl.nonlinear.controllers`.
    reference : Reference
        q_d(t) and its derivatives.
    t_span : (float, float)
    q0, qd0 : array_like (n,), optional
        Initial state (default: the reference at t0).
    actuator : JointServo or CurrentLoopServo, optional
        Flexible servo dynamics between command and link (makes the system stiff); with a
        CurrentLoopServo the controller's command on its joints is the current reference [A].
    disturbance : callable, optional
        ``disturbance(t, q, qd) -> (n,)`` torque added on the links (τ_d of thesis Eq. 138).
    model_error : ModelError, optional
        Plant parameters differing from ``robot`` (mass, inertia, friction).
    tau_max : float or array_like (n,), optional
        Torque limits; the command is clipped and the crossings recorded.
    method : {"RK45", "DOP853", "Radau", "LSODA", "BDF"}, optional
        Default "LSODA" (switches to a stiff method by itself: high PD gains, boundary layers
        and servo springs make the loop stiff).
    rtol, atol, max_step : float
        Integration tolerances and step bound (bound the step for sgn switching laws).
    n_points : int
        Size of the output grid.
    verbose : bool
        Print progress on stderr every 10 % of t_span (logger ``robustctl.nonlinear.simulate``).

    Returns
    -------
    SimulationResult

    Raises
    ------
    DimensionError, InvalidOptionError
        Bad arguments.
    SolverError
        When the integrator fails.

    Examples
    --------
    >>> from robustctl.robot import presets
    >>> from robustctl.nonlinear import ComputedTorque, sinusoid
    >>> rr = presets.planar("RR")
    >>> ref = sinusoid(amplitude=[0.5, 0.5], frequency=0.5)
    >>> res = simulate(rr, ComputedTorque(rr, kp=100.0, kd=20.0), ref, (0.0, 0.3), n_points=11)
    >>> bool(res.peak_error().max() < 1e-5)
    True
    """
    (t0, t1), q0, qd0 = _check(robot, controller, reference, t_span, q0, qd0)
    if method is None:
        method = "LSODA"
    if method not in ("RK45", "DOP853", "Radau", "LSODA", "BDF"):
        raise InvalidOptionError(f"method must be one of RK45, DOP853, Radau, LSODA, BDF, got "
                                 f"{method!r}")
    if int(n_points) < 2:
        raise DimensionError(f"n_points must be >= 2, got {n_points!r}")
    n = robot.n
    if actuator is not None and max(actuator.joints) >= n:
        raise DimensionError(f"actuator joints {actuator.joints} must be < n = {n}")
    err = model_error or ModelError()
    plant = err.plant(robot) if model_error is not None else robot
    friction = err.friction(n)
    lim = _limits(tau_max, n)
    na = 0 if actuator is None else actuator.n_states
    nc = controller.n_states
    x0 = np.concatenate([q0, qd0, [] if actuator is None else actuator.initial_state(q0, qd0),
                         controller.initial_state()])
    progress = {"next": t0}

    def command(t, x):
        q, qd = x[None, :n], x[None, n:2 * n]
        ref = reference(np.array([t]))
        xc = x[None, 2 * n + na:] if nc else None
        tau, rate = controller.torque_and_rate(q, qd, ref, xc)
        return tau[0], rate[0]

    def rhs(t, x):
        if t >= progress["next"]:
            log_progress(_log, f"t = {t:.3f} s of {t1:.3f} s", verbose=verbose)
            progress["next"] = t + 0.1 * (t1 - t0)
        q, qd = x[:n], x[n:2 * n]
        tau_c, rate = command(t, x)
        if lim is not None:
            tau_c = np.clip(tau_c, -lim, lim)
        if actuator is not None:
            tau, xa_dot = actuator.joint_torque(tau_c, q, qd, x[2 * n:2 * n + na])
        else:
            tau, xa_dot = tau_c, np.zeros(0)
        if disturbance is not None:
            tau = tau + np.asarray(disturbance(t, q, qd), dtype=float)
        M, bias = _kernel.mass_bias(plant, q[None], qd[None])
        qdd = np.linalg.solve(M[0], tau - friction * qd - bias[0])
        return np.concatenate([qd, qdd, xa_dot, rate])

    events = None
    if lim is not None:
        def make(j):
            def ev(t, x):
                return lim[j] - abs(command(t, x)[0][j])
            return ev
        events = [make(j) for j in range(n) if math.isfinite(lim[j])]
    t_eval = np.linspace(t0, t1, int(n_points))
    start = time.perf_counter()
    sol = solve_ivp(rhs, (t0, t1), x0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    max_step=max_step, events=events)
    wall = time.perf_counter() - start
    if sol.status < 0:
        raise SolverError(f"{method} failed at t = {sol.t[-1] if sol.t.size else t0:.4g} s: "
                          f"{sol.message}; try method='Radau' or a smaller max_step")
    X = sol.y.T
    q, qd = X[:, :n], X[:, n:2 * n]
    ref: RefPoint = reference(sol.t)
    xc = X[:, 2 * n + na:] if nc else None
    tau, _ = controller.torque_and_rate(q, qd, ref, xc)
    if lim is not None:
        tau = np.clip(tau, -lim, lim)
    sat = tuple(sol.t_events) if events is not None else ()
    log_progress(_log, f"done: {sol.nfev} evaluations in {wall:.2f} s", verbose=verbose)
    return SimulationResult(t=sol.t, q=q, qd=qd, tau=tau, q_ref=ref.q, qd_ref=ref.qd,
                            estimate=xc, actuator_state=X[:, 2 * n:2 * n + na] if na else None,
                            saturation_times=sat, nfev=int(sol.nfev), wall_time=wall)
