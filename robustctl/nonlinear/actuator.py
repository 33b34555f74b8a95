"""Flexible joint servo dynamics between the controller and the links (thesis §4.6 joint model).

Per joint, a motor of inertia J_m and viscous friction F_v drives the link through a gear of
ratio N (link angle = N × motor angle, N < 1 for a reduction) and a torsion spring K_s with
damper D_s::

    τ_shaft = K_s (N θ_m − q) + D_s (N θ̇_m − q̇)          (torque on the link)
    J_m θ̈_m = τ_m − N τ_shaft − F_v θ̇_m

The commanded joint torque τ_c becomes the motor torque τ_m = N τ_c (the current loop is taken
as ideal), so with a rigid shaft the servo passes τ_c on. A stiff shaft makes the system stiff:
simulate it with an implicit method (Radau/LSODA).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import DimensionError
from ..robot import Link, Robot

__all__ = ["CurrentLoopServo", "JointServo"]


def _arr(value, n: int, name: str, *, positive: bool) -> np.ndarray:
    a = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    bad = ~np.isfinite(a) | ((a <= 0) if positive else (a < 0))
    if np.any(bad):
        raise DimensionError(f"{name} must be finite and {'> 0' if positive else '>= 0'}, "
                             f"got {a.tolist()}")
    return a


#: The motor/gear/spring parameters and whether each must be > 0 (else >= 0).
_MECHANICS = (("Jm", True), ("Fv", False), ("N", True), ("Ks", True), ("Ds", False))


def _check_fields(servo, fields) -> None:
    """Validate a servo's joint indices and per-joint parameters in place (frozen dataclass)."""
    j = tuple(int(x) for x in servo.joints)
    if not j or len(set(j)) != len(j) or min(j) < 0:
        raise DimensionError(f"joints must be distinct indices >= 0, got {servo.joints!r}")
    object.__setattr__(servo, "joints", j)
    for name, positive in fields:
        object.__setattr__(servo, name, _arr(getattr(servo, name), len(j), name,
                                             positive=positive))


@dataclass(frozen=True, eq=False)
class JointServo:
    """Motor + gear + torsion spring on each joint listed in ``joints`` (0-based).

    Parameters
    ----------
    joints : tuple of int
        The joints that have the flexible servo; the others take the commanded torque directly.
    Jm, Fv, N, Ks, Ds : array_like
        Motor inertia, motor viscous friction, gear ratio, shaft stiffness and damping, one
        entry per servo joint (or a scalar).

    Examples
    --------
    >>> servo = JointServo((0,), Jm=1e-4, Fv=1e-3, N=1 / 100, Ks=1e4, Ds=1.0)
    >>> servo.n_states
    2
    """

    joints: tuple[int, ...]
    Jm: np.ndarray
    Fv: np.ndarray
    N: np.ndarray
    Ks: np.ndarray
    Ds: np.ndarray

    def __post_init__(self) -> None:
        _check_fields(self, _MECHANICS)

    @property
    def n_states(self) -> int:
        """Motor angle and speed per servo joint."""
        return 2 * len(self.joints)

    def initial_state(self, q0: np.ndarray, qd0: np.ndarray) -> np.ndarray:
        """Motor states with the spring relaxed: θ_m = q/N, θ̇_m = q̇/N."""
        idx = list(self.joints)
        return np.concatenate([q0[idx] / self.N, qd0[idx] / self.N])

    def joint_torque(self, tau_c, q, qd, x) -> tuple[np.ndarray, np.ndarray]:
        """Torque on the links (n,) and the motor state derivative, for command ``tau_c``."""
        idx = list(self.joints)
        k = len(idx)
        th, om = x[:k], x[k:]
        shaft = self.Ks * (self.N * th - q[idx]) + self.Ds * (self.N * om - qd[idx])
        tau = np.array(tau_c, dtype=float)
        tau[idx] = shaft
        omd = (self.N * tau_c[idx] - self.N * shaft - self.Fv * om) / self.Jm
        return tau, np.concatenate([om, omd])

    def reflected(self, robot: Robot) -> Robot:
        """``robot`` with the reflected motor inertias J_m / N² added on the servo joints.

        The rigid-joint equivalent of robot + servo (K_s → ∞): the model a joint-space law
        should use when the servo is in the loop.
        """
        if max(self.joints) >= robot.n:
            raise DimensionError(f"servo joints {self.joints} must be < n = {robot.n}")
        extra = dict(zip(self.joints, self.Jm / self.N**2, strict=True))
        links = [Link(lk.mass, com=lk.com_in_frame(jt), inertia=lk.inertia,
                      motor_inertia=lk.motor_inertia + extra.get(i, 0.0))
                 for i, (lk, jt) in enumerate(zip(robot.links, robot.joints, strict=True))]
        return Robot(robot.joints, links, gravity=robot.gravity, name=f"{robot.name} + motors")


@dataclass(frozen=True, eq=False)
class CurrentLoopServo:
    """Motor + gear + torsion spring with the armature and a PI current loop (thesis §4.6).

    The joint model of thesis §4.6 / Appendix B per servo joint, the command ``u`` being the
    current reference [A]; states ``(θ_m, θ̇_m, i, x_PI)`` per joint::

        τ_shaft = K_s (N θ_m − q) + D_s (N θ̇_m − q̇)              (torque on the link)
        J_m θ̈_m = K_m i − N τ_shaft − F_v θ̇_m
        L_m di/dt = −R_m i − K_m θ̇_m + x_PI + K_p (u − i),   ẋ_PI = K_i (u − i)

    With the link ``J_L q̈ = τ_shaft − F_vL q̇ + τ_LD`` (J_L, F_vL from the robot and the
    simulator's friction) these are the equations of ``robustctl_plants.bosch_scara.joint_model``.

    Parameters
    ----------
    joints : tuple of int
        The servo joints (0-based); the others take the commanded torque directly.
    Jm, Fv, N, Ks, Ds, Km, Rm, Lm, Kp, Ki : array_like
        Per servo joint (or a scalar): motor inertia and friction, gear ratio, shaft stiffness
        and damping, torque constant, armature resistance and inductance, PI gains.

    Examples
    --------
    >>> s = CurrentLoopServo((0,), Jm=1e-2, Fv=1e-3, N=1 / 129, Ks=1e5, Ds=0.0, Km=0.24,
    ...                      Rm=1.0, Lm=1e-3, Kp=1.0, Ki=100.0)
    >>> s.n_states
    4
    """

    joints: tuple[int, ...]
    Jm: np.ndarray
    Fv: np.ndarray
    N: np.ndarray
    Ks: np.ndarray
    Ds: np.ndarray
    Km: np.ndarray
    Rm: np.ndarray
    Lm: np.ndarray
    Kp: np.ndarray
    Ki: np.ndarray

    def __post_init__(self) -> None:
        _check_fields(self, (*_MECHANICS, ("Km", True), ("Rm", False), ("Lm", True),
                             ("Kp", False), ("Ki", False)))

    @property
    def n_states(self) -> int:
        """Motor angle, motor speed, current and PI state per servo joint."""
        return 4 * len(self.joints)

    def initial_state(self, q0: np.ndarray, qd0: np.ndarray) -> np.ndarray:
        """Spring relaxed (θ_m = q/N, θ̇_m = q̇/N), no current, PI state at its rest value."""
        idx = list(self.joints)
        om = qd0[idx] / self.N
        return np.concatenate([q0[idx] / self.N, om, np.zeros(len(idx)), self.Km * om])

    def joint_torque(self, u, q, qd, x) -> tuple[np.ndarray, np.ndarray]:
        """Torque on the links (n,) and the servo state derivative, for command ``u``."""
        idx = list(self.joints)
        k = len(idx)
        th, om, cur, xpi = x[:k], x[k:2 * k], x[2 * k:3 * k], x[3 * k:]
        shaft = self.Ks * (self.N * th - q[idx]) + self.Ds * (self.N * om - qd[idx])
        tau = np.array(u, dtype=float)
        tau[idx] = shaft
        err = np.asarray(u, dtype=float)[idx] - cur
        omd = (self.Km * cur - self.N * shaft - self.Fv * om) / self.Jm
        curd = (-self.Rm * cur - self.Km * om + xpi + self.Kp * err) / self.Lm
        return tau, np.concatenate([om, omd, curd, self.Ki * err])
