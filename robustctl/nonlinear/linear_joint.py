"""Linear (LTI or gain-scheduled) joint controllers closed around the nonlinear robot.

A controller designed on a linearised joint model, ``u = K (r − y)`` with ``y`` the joint's link
angle and ``u`` the joint's actuator command (thesis §4.6: ``u`` the current command of the
servo's PI current loop), becomes a :class:`~robustctl.nonlinear.controllers.Controller` here: its
states are ODE states of the same :func:`~robustctl.nonlinear.simulate` integration as the robot
and the servos, so no discretisation enters. The other joints take the torque of a ``rest``
controller (any law of :mod:`robustctl.nonlinear.controllers`).

* :class:`LinearJointController` wraps a ``control.StateSpace`` ``K`` (one input, one output);
* :class:`ScheduledJointController` wraps the matrices ``(A_K, B_K, C_K, D_K)(p)`` of an LPV
  controller with a schedule ``p(q, q̇)`` measured on the robot (e.g. ``p = 1/J_L(θ2)``);
* :func:`linear_prediction` is the same loop on the linear joint model (``ct.forced_response``),
  the prediction the nonlinear run is compared with.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import control as ct
import numpy as np

from ..errors import DimensionError
from .controllers import Controller
from .trajectories import RefPoint

__all__ = ["LinearJointController", "LinearPrediction", "ScheduledJointController",
           "linear_prediction"]

Matrices = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def _siso_matrices(K) -> Matrices:
    if not isinstance(K, ct.StateSpace):
        raise DimensionError(f"K must be a control.StateSpace, got {type(K).__name__}; "
                             "convert a transfer function with control.tf2ss")
    if K.ninputs != 1 or K.noutputs != 1:
        raise DimensionError(f"K must have one input (r − y) and one output (u), got "
                             f"{K.ninputs} inputs and {K.noutputs} outputs")
    if not ct.isctime(K, strict=False):
        raise DimensionError(f"K must be a continuous-time system, got dt = {K.dt!r}; "
                             "its states are integrated with the robot's")
    mats = tuple(np.asarray(x, dtype=float) for x in (K.A, K.B, K.C, K.D))
    if not all(np.all(np.isfinite(m)) for m in mats):
        raise DimensionError("K has non-finite entries")
    return mats  # type: ignore[return-value]


def _check_joint(joint: int, n: int, rest: Controller | None) -> None:
    if not (0 <= int(joint) < int(n)):
        raise DimensionError(f"joint must be in [0, n) = [0, {n}), got {joint!r}")
    if rest is not None and not isinstance(rest, Controller):
        raise DimensionError(f"rest must be a robustctl.nonlinear Controller or None, got "
                             f"{type(rest).__name__}")
    if rest is None and n > 1:
        raise DimensionError(f"rest must be given for the other {n - 1} joint(s): a Controller "
                             "(e.g. PDGravity) whose torque drives them")


@dataclass(frozen=True, eq=False, kw_only=True)
class _JointLoop(Controller):
    """Shared part: error feedback on one joint, ``rest`` on the others; state ``(x_K, x_rest)``."""

    joint: int
    n: int
    rest: Controller | None = None

    @property
    @abstractmethod
    def _nk(self) -> int:
        """Number of controller states."""

    @property
    def n_states(self) -> int:  # type: ignore[override]
        return self._nk + (0 if self.rest is None else self.rest.n_states)

    def initial_state(self) -> np.ndarray:
        """Controller at rest (x_K = 0), then the rest controller's initial state."""
        tail = np.zeros(0) if self.rest is None else self.rest.initial_state()
        return np.concatenate([np.zeros(self._nk), tail])

    def _rest(self, q, qd, ref, state):
        if self.rest is None:
            return np.zeros_like(q), np.zeros((q.shape[0], 0))
        xr = None if (state is None or self.rest.n_states == 0) else state[:, self._nk:]
        return self.rest.torque_and_rate(q, qd, ref, xr)

    @abstractmethod
    def _matrices(self, q, qd) -> Matrices:
        """``(A, B, C, D)``, shared (2-D) or one set per state row (3-D, leading axis N)."""

    def torque_and_rate(self, q, qd, ref: RefPoint, state) -> tuple[np.ndarray, np.ndarray]:
        j = self.joint
        N = q.shape[0]
        xk = np.zeros((N, self._nk)) if state is None else state[:, :self._nk]
        e = (ref.q[:, j] - q[:, j])[:, None]
        A, B, C, D = self._matrices(q, qd)
        if A.ndim == 2:
            u = xk @ C.T + e @ D.T
            rate = xk @ A.T + e @ B.T
        else:
            u = np.einsum("nij,nj->ni", C, xk) + np.einsum("nij,nj->ni", D, e)
            rate = np.einsum("nij,nj->ni", A, xk) + np.einsum("nij,nj->ni", B, e)
        tau, rrate = self._rest(q, qd, ref, state)
        tau = np.array(tau, dtype=float)
        tau[:, j] = u[:, 0]
        return tau, np.hstack([rate, rrate])

    def state_derivative(self, q, qd, ref, state) -> np.ndarray:
        return self.torque_and_rate(q, qd, ref, state)[1]

    def _torque(self, q, qd, ref, state):
        return self.torque_and_rate(q, qd, ref, state)[0]

    def command(self, q, qd, ref: RefPoint, state) -> np.ndarray:
        """The controlled joint's command ``u`` (N,) on batches (e.g. a run's output grid)."""
        q2, qd2 = np.atleast_2d(q), np.atleast_2d(qd)
        r = RefPoint(*(np.atleast_2d(x) for x in (ref.q, ref.qd, ref.qdd)))
        return self.torque_and_rate(q2, qd2, r, np.atleast_2d(state))[0][:, self.joint]


@dataclass(frozen=True, eq=False, kw_only=True)
class LinearJointController(_JointLoop):
    """``ẋ_K = A_K x_K + B_K e``, ``u = C_K x_K + D_K e``, ``e = r_j − q_j``, on joint ``joint``.

    Parameters
    ----------
    K : control.StateSpace
        Continuous-time, one input (the tracking error ``r − y`` of the joint's link angle) and
        one output (the joint's actuator command: with a
        :class:`~robustctl.nonlinear.CurrentLoopServo`, the current command in A; without an
        actuator, the joint torque).
    joint : int
        The controlled joint (0-based).
    n : int
        Number of robot joints.
    rest : Controller, optional
        Law for the other joints (its torque on ``joint`` is replaced by ``u``); required when
        ``n > 1``.

    Examples
    --------
    >>> import control as ct
    >>> law = LinearJointController(K=ct.ss(-1.0, 1.0, 2.0, 0.5), joint=0, n=1)
    >>> law.n_states
    1
    """

    K: ct.StateSpace

    def __post_init__(self) -> None:
        _check_joint(self.joint, self.n, self.rest)
        object.__setattr__(self, "_mats", _siso_matrices(self.K))

    @property
    def _nk(self) -> int:
        return self._mats[0].shape[0]

    def _matrices(self, q, qd):
        return self._mats


@dataclass(frozen=True, eq=False, kw_only=True)
class ScheduledJointController(_JointLoop):
    """A gain-scheduled joint controller: ``(A_K, B_K, C_K, D_K)`` at ``p = schedule(q, q̇)``.

    Parameters
    ----------
    matrices : callable
        ``matrices(p) -> (A_K, B_K, C_K, D_K)`` at one parameter vector ``p`` (e.g.
        :meth:`robustctl.lpv.LPVResult.controller_matrices`); one input, one output.
    schedule : callable
        ``schedule(q, qd) -> p`` on batches: q, q̇ (N, n) to p (N, n_p), measured on the robot.
    order : int
        Number of controller states.
    joint, n, rest
        As for :class:`LinearJointController`.

    Examples
    --------
    >>> import numpy as np
    >>> mats = lambda p: (np.array([[-p[0]]]), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)))
    >>> law = ScheduledJointController(joint=0, n=1, matrices=mats,
    ...                                schedule=lambda q, qd: 1.0 + q ** 2, order=1)
    >>> law.n_states
    1
    """

    matrices: Callable[[np.ndarray], Matrices]
    schedule: Callable[[np.ndarray, np.ndarray], np.ndarray]
    order: int

    def __post_init__(self) -> None:
        _check_joint(self.joint, self.n, self.rest)
        if not callable(self.matrices) or not callable(self.schedule):
            raise DimensionError("matrices and schedule must be callables: matrices(p) -> "
                                 "(A, B, C, D), schedule(q, qd) -> p (N, n_p)")
        if int(self.order) < 0:
            raise DimensionError(f"order must be >= 0, got {self.order!r}")

    @property
    def _nk(self) -> int:
        return int(self.order)

    def _matrices(self, q, qd):
        P = np.atleast_2d(np.asarray(self.schedule(q, qd), dtype=float))
        if P.shape[0] != q.shape[0]:
            raise DimensionError(f"schedule must return one row per state, got shape {P.shape} "
                                 f"for {q.shape[0]} states")
        mats = [tuple(np.asarray(x, dtype=float) for x in self.matrices(p)) for p in P]
        A, B, C, D = (np.stack([m[i] for m in mats]) for i in range(4))
        if A.shape[1:] != (self._nk, self._nk) or B.shape[1:] != (self._nk, 1) or \
                C.shape[1:] != (1, self._nk) or D.shape[1:] != (1, 1):
            raise DimensionError(f"matrices(p) must be ({self._nk}×{self._nk}, {self._nk}×1, "
                                 f"1×{self._nk}, 1×1), got {A.shape[1:]}, {B.shape[1:]}, "
                                 f"{C.shape[1:]}, {D.shape[1:]}")
        return A, B, C, D


@dataclass(frozen=True)
class LinearPrediction:
    """The loop ``u = K (r − y)`` on a linear joint model, from rest.

    Attributes
    ----------
    t : ndarray (N,)
    y : ndarray (N,)
        Joint output (link angle).
    u : ndarray (N,)
        Controller output (the actuator command).
    error : ndarray (N,)
        ``r − y``.
    stable : bool
        All closed-loop poles in the open left half-plane.
    """

    t: np.ndarray
    y: np.ndarray
    u: np.ndarray
    error: np.ndarray
    stable: bool


def linear_prediction(G: ct.StateSpace, K: ct.StateSpace, t, r) -> LinearPrediction:
    """Simulate ``u = K (r − y)`` around the linear model ``G`` (input 0 → output 0) from rest.

    Parameters
    ----------
    G : control.StateSpace
        The joint model; its first input is the command ``u``, its first output ``y``.
    K : control.StateSpace
        The controller (one input, one output).
    t : array_like (N,)
        Time grid.
    r : array_like (N,)
        Reference on ``t``.

    Returns
    -------
    LinearPrediction

    Examples
    --------
    >>> import control as ct, numpy as np
    >>> t = np.linspace(0.0, 5.0, 101)
    >>> p = linear_prediction(ct.ss(0.0, 1.0, 1.0, 0.0), ct.ss([], [], [], 2.0), t, np.ones(101))
    >>> bool(abs(p.y[-1] - (1 - np.exp(-10.0))) < 1e-6)
    True
    """
    _siso_matrices(K)
    if not isinstance(G, ct.StateSpace):
        raise DimensionError(f"G must be a control.StateSpace, got {type(G).__name__}")
    t = np.asarray(t, dtype=float)
    r = np.asarray(r, dtype=float)
    if t.ndim != 1 or r.shape != t.shape:
        raise DimensionError(f"t and r must be 1-D of one length, got {t.shape} and {r.shape}")
    g = G[0, 0]
    loop = ct.feedback(g * K, 1)  # r → y
    effort = ct.feedback(K, g)  # r → u
    y = np.ravel(ct.forced_response(loop, T=t, U=r).outputs)
    u = np.ravel(ct.forced_response(effort, T=t, U=r).outputs)
    stable = bool(np.all(np.real(loop.poles()) < 0))
    return LinearPrediction(t=t, y=y, u=u, error=r - y, stable=stable)
