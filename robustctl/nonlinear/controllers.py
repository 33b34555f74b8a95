"""The joint-space laws of thesis chapter 5 on the RNE core, with one interface.

Every controller has ``torque(t, q, qd, ref, state=None)``: ``q``, ``qd`` of shape (n,) or a
batch (N, n), ``ref`` a :class:`~robustctl.nonlinear.trajectories.RefPoint`; the adaptive laws
carry an estimate φ̂ as controller state (``n_states``, ``initial_state``, ``state_derivative``).

Conventions (thesis §5.2.4): e = q_d − q, s = ė + Λ e = q̇_r − q̇ with q̇_r = q̇_d + Λ e; a
positive s asks for more torque. The model terms M̂ q̈_r + Ĉ q̇_r + Ĝ are those of the
controller's ``model`` robot (which may differ from the simulated plant).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..errors import DimensionError, InvalidOptionError
from ..robot import Robot
from . import _kernel
from .regressor import Regressor
from .trajectories import RefPoint

__all__ = ["AdaptiveSlidingMode", "BoundedSlidingMode", "ComputedTorque", "Controller",
           "JointPD", "PDGravity", "SlidingMode", "SlidingModeCT", "SlotineLi", "ZeroTorque",
           "switch"]

Switching = Literal["sgn", "sat"]


def switch(s: np.ndarray, kind: Switching, phi: np.ndarray) -> np.ndarray:
    """sgn(s) or the boundary-layer sat(s/Φ) of thesis Eq. 191."""
    if kind == "sgn":
        return np.sign(s)
    return np.clip(s / phi, -1.0, 1.0)


def _gains(value, n: int, name: str) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)) if np.ndim(value) == 0 else (
        np.asarray(value, dtype=float))
    if arr.shape != (n,):
        raise DimensionError(f"{name} must be a scalar or have {n} entries, got shape "
                             f"{arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise DimensionError(f"{name} must be finite and >= 0, got {arr.tolist()}; "
                             "gains are diagonal entries of positive (semi)definite matrices")
    return np.array(arr)


def _kind(value: str) -> Switching:
    if value not in ("sgn", "sat"):
        raise InvalidOptionError(f"switching must be 'sgn' or 'sat', got {value!r}")
    return value


def _batch(x) -> tuple[np.ndarray, bool]:
    a = np.asarray(x, dtype=float)
    return np.atleast_2d(a), a.ndim == 2


@dataclass(frozen=True, eq=False)
class Controller(ABC):
    """Base class: a stateless law τ(q, q̇, ref); subclasses implement ``_torque`` on batches."""

    n_states = 0

    def initial_state(self) -> np.ndarray:
        """Initial controller state (empty for stateless laws)."""
        return np.zeros(0)

    def torque(self, t, q, qd, ref: RefPoint, state=None) -> np.ndarray:
        """Joint torque (n,) or (N, n) at time t for state (q, q̇) and reference ``ref``."""
        qb, batched = _batch(q)
        out = self._torque(qb, np.atleast_2d(np.asarray(qd, dtype=float)),
                           RefPoint(*(np.atleast_2d(x) for x in (ref.q, ref.qd, ref.qdd))),
                           None if state is None else np.atleast_2d(state))
        return out if batched else out[0]

    def state_derivative(self, q, qd, ref: RefPoint, state) -> np.ndarray:
        """d(state)/dt on batches (empty for stateless laws)."""
        return np.zeros((q.shape[0], 0))

    def torque_and_rate(self, q, qd, ref: RefPoint, state) -> tuple[np.ndarray, np.ndarray]:
        """Torque and state derivative on batches, sharing work (the simulator's call)."""
        return self._torque(q, qd, ref, state), self.state_derivative(q, qd, ref, state)

    @abstractmethod
    def _torque(self, q, qd, ref: RefPoint, state) -> np.ndarray:
        """The law on batches: q, q̇ (N, n), the reference rows, the state rows or None."""


@dataclass(frozen=True, eq=False)
class ZeroTorque(Controller):
    """τ = 0 (free motion; the simulator's energy check)."""

    n: int = 1

    def _torque(self, q, qd, ref, state):
        return np.zeros_like(q)


@dataclass(frozen=True, eq=False)
class PDGravity(Controller):
    """τ = K e + L ė + Ĝ(q) (thesis Eq. 142); K, L diagonal (Eqs. 156-157).

    Thesis gains: RR k = (80, 310), l = (50, 30); RT k2 = 245, l2 = 55 (§5.1.3).
    """

    model: Robot
    kp: np.ndarray
    kd: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp", _gains(self.kp, self.model.n, "kp"))
        object.__setattr__(self, "kd", _gains(self.kd, self.model.n, "kd"))

    def _torque(self, q, qd, ref, state):
        G = _kernel.rne_batch(self.model, q, np.zeros_like(q), np.zeros_like(q))
        return self.kp * (ref.q - q) + self.kd * (ref.qd - qd) + G

    def lyapunov(self, q, qd, target) -> np.ndarray:
        """V = ½ zᵀ K z + ½ q̇ᵀ M(q) q̇, z = q − a (thesis Eq. 147) for the model robot."""
        qb, qdb = np.atleast_2d(q), np.atleast_2d(qd)
        M, _ = _kernel.mass_bias(self.model, qb, qdb)
        z = qb - np.asarray(target, dtype=float)
        return 0.5 * np.sum(self.kp * z * z, axis=1) + 0.5 * np.einsum(
            "ni,nij,nj->n", qdb, M, qdb)


@dataclass(frozen=True, eq=False)
class JointPD(Controller):
    """τ = K e + L ė + τ_0: independent joint PD with a constant feedforward torque τ_0.

    No model call: for a robot whose gravity torque is constant (the SCARA's vertical axes, where
    G(q) is the weight on the prismatic joint) ``bias = robot.gravity_torque(q)`` makes it
    PD-gravity at a fraction of the cost.

    Examples
    --------
    >>> from robustctl.nonlinear import constant
    >>> pd = JointPD(kp=[10.0, 5.0], kd=[1.0, 1.0], bias=[0.0, 2.0])
    >>> pd.torque(0.0, [0.0, 0.0], [0.0, 0.0], constant([1.0, 1.0])(0.0)).tolist()
    [10.0, 7.0]
    """

    kp: np.ndarray
    kd: np.ndarray
    bias: np.ndarray

    def __post_init__(self) -> None:
        n = np.size(self.kp)
        object.__setattr__(self, "kp", _gains(self.kp, n, "kp"))
        object.__setattr__(self, "kd", _gains(self.kd, n, "kd"))
        b = np.asarray(self.bias, dtype=float)
        if b.shape != (n,) or not np.all(np.isfinite(b)):
            raise DimensionError(f"bias must be finite with {n} entries, got {b.tolist()}")
        object.__setattr__(self, "bias", b)

    def _torque(self, q, qd, ref, state):
        return self.kp * (ref.q - q) + self.kd * (ref.qd - qd) + self.bias


@dataclass(frozen=True, eq=False)
class ComputedTorque(Controller):
    """Feedback linearisation τ = M̂ (q̈_d + K_d ė + K_p e) + Ĉ q̇ + Ĝ (thesis §5.2.1-5.2.2,
    Eq. 178 with ρ = 2 per joint); one RNE call of the model."""

    model: Robot
    kp: np.ndarray
    kd: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp", _gains(self.kp, self.model.n, "kp"))
        object.__setattr__(self, "kd", _gains(self.kd, self.model.n, "kd"))

    def _torque(self, q, qd, ref, state):
        v = ref.qdd + self.kd * (ref.qd - qd) + self.kp * (ref.q - q)
        return _kernel.rne_batch(self.model, q, qd, v)


def _sliding(lam, ref: RefPoint, q, qd):
    e, ed = ref.q - q, ref.qd - qd
    return ed + lam * e, ref.qd + lam * e, ref.qdd + lam * ed


@dataclass(frozen=True, eq=False)
class SlidingMode(Controller):
    """Sliding mode on the estimated model (thesis Eqs. 209, 211-212):
    τ = M̂ q̈_r + Ĉ q̇_r + Ĝ + k sw(s) + K_D s.

    Thesis values: Λ = 5, k = 2, Φ = 0.05, K_D = 1 (§5.2.5).
    """

    model: Robot
    lam: np.ndarray = 5.0
    k: np.ndarray = 2.0
    kd: np.ndarray = 1.0
    switching: Switching = "sat"
    phi: np.ndarray = 0.05

    def __post_init__(self) -> None:
        n = self.model.n
        for name in ("lam", "k", "kd", "phi"):
            object.__setattr__(self, name, _gains(getattr(self, name), n, name))
        if np.any(self.phi <= 0):
            raise DimensionError(f"phi (boundary layer) must be > 0, got {self.phi.tolist()}")
        object.__setattr__(self, "switching", _kind(self.switching))

    def _torque(self, q, qd, ref, state):
        s, qdr, qddr = _sliding(self.lam, ref, q, qd)
        tau = _kernel.reference_torque(self.model, q, qd, qdr, qddr)
        return tau + self.k * switch(s, self.switching, self.phi) + self.kd * s


@dataclass(frozen=True, eq=False)
class BoundedSlidingMode(Controller):
    """Sliding mode on a bounded model (thesis Eq. 217): τ = k̄ sw(s) + K_D s, no model terms;
    k̄_i must bound ``|(Y φ)_i|`` along the motion (Eq. 218)."""

    n: int
    kbar: np.ndarray
    lam: np.ndarray = 5.0
    kd: np.ndarray = 1.0
    switching: Switching = "sat"
    phi: np.ndarray = 0.05

    def __post_init__(self) -> None:
        for name in ("kbar", "lam", "kd", "phi"):
            object.__setattr__(self, name, _gains(getattr(self, name), self.n, name))
        if np.any(self.phi <= 0):
            raise DimensionError(f"phi (boundary layer) must be > 0, got {self.phi.tolist()}")
        object.__setattr__(self, "switching", _kind(self.switching))

    def _torque(self, q, qd, ref, state):
        s, _, _ = _sliding(self.lam, ref, q, qd)
        return self.kbar * switch(s, self.switching, self.phi) + self.kd * s


@dataclass(frozen=True, eq=False)
class SlidingModeCT(Controller):
    """Sliding mode on computed torque (thesis Eqs. 219, 224): τ = M̂ ν + Ĉ q̇ + Ĝ with
    ν = q̈_d + Λ ė + ρ sw(s), ρ = r̄ + η bounding the model-error acceleration."""

    model: Robot
    lam: np.ndarray = 5.0
    rho: np.ndarray = 2.0
    switching: Switching = "sat"
    phi: np.ndarray = 0.05

    def __post_init__(self) -> None:
        n = self.model.n
        for name in ("lam", "rho", "phi"):
            object.__setattr__(self, name, _gains(getattr(self, name), n, name))
        if np.any(self.phi <= 0):
            raise DimensionError(f"phi (boundary layer) must be > 0, got {self.phi.tolist()}")
        object.__setattr__(self, "switching", _kind(self.switching))

    def _torque(self, q, qd, ref, state):
        s, _, _ = _sliding(self.lam, ref, q, qd)
        nu = ref.qdd + self.lam * (ref.qd - qd) + self.rho * switch(s, self.switching, self.phi)
        return _kernel.rne_batch(self.model, q, qd, nu)


@dataclass(frozen=True, eq=False)
class SlotineLi(Controller):
    """Slotine–Li adaptive law (thesis Eqs. 228, 230): τ = Y φ̂ + K_D s, dφ̂/dt = Γ⁻¹ Yᵀ s.

    φ̂ estimates the base parameters β of ``regressor`` (:class:`Regressor`); ``phi0`` is the
    initial estimate (default: zero knowledge). ``k`` > 0 adds k sat(s/Φ), the adaptive sliding
    mode of §5.2.9 (:class:`AdaptiveSlidingMode`).
    """

    regressor: Regressor
    lam: np.ndarray = 5.0
    kd: np.ndarray = 10.0
    gamma: np.ndarray = 1.0
    phi0: np.ndarray | None = None
    k: np.ndarray = 0.0
    phi: np.ndarray = 0.05
    switching: Switching = field(default="sat")

    def __post_init__(self) -> None:
        n, r = self.regressor.robot.n, self.regressor.size
        for name in ("lam", "kd", "k", "phi"):
            object.__setattr__(self, name, _gains(getattr(self, name), n, name))
        g = _gains(self.gamma, r, "gamma")
        if np.any(g <= 0):
            raise DimensionError(f"gamma must be > 0 (Γ positive definite), got {g.tolist()}")
        object.__setattr__(self, "gamma", g)
        p0 = np.zeros(r) if self.phi0 is None else np.asarray(self.phi0, dtype=float)
        if p0.shape != (r,):
            raise DimensionError(f"phi0 must have {r} entries (the regressor's base "
                                 f"parameters), got shape {p0.shape}")
        object.__setattr__(self, "phi0", p0)
        object.__setattr__(self, "switching", _kind(self.switching))

    @property
    def n_states(self) -> int:
        return self.regressor.size

    def initial_state(self) -> np.ndarray:
        return self.phi0.copy()

    def _terms(self, q, qd, ref):
        s, qdr, qddr = _sliding(self.lam, ref, q, qd)
        return s, self.regressor(q, qd, qdr, qddr)

    def _torque(self, q, qd, ref, state):
        return self.torque_and_rate(q, qd, ref, state)[0]

    def state_derivative(self, q, qd, ref, state) -> np.ndarray:
        return self.torque_and_rate(q, qd, ref, state)[1]

    def torque_and_rate(self, q, qd, ref, state):
        s, Y = self._terms(q, qd, ref)
        est = self.phi0[None, :] if state is None else state
        tau = np.einsum("nij,nj->ni", Y, est) + self.kd * s
        if np.any(self.k):
            tau = tau + self.k * switch(s, self.switching, self.phi)
        return tau, np.einsum("nij,ni->nj", Y, s) / self.gamma


@dataclass(frozen=True, eq=False)
class AdaptiveSlidingMode(SlotineLi):
    """Adaptive sliding mode (thesis §5.2.9): Slotine–Li plus k sat(s/Φ) (default k = 2)."""

    k: np.ndarray = 2.0
