"""The Bosch SCARA joint servos (thesis Table A.1, A.3) as flexible actuators for simulation.

:class:`robustctl.nonlinear.JointServo` holds the generic motor–gear–spring dynamics; this module
fills it with the numbers of :func:`robustctl_plants.bosch_scara.parameters` for joints 1 and 2
(the current
loop is taken as ideal, so ``Km``, ``Rm``, ``Lm`` and the PI gains do not enter).
:func:`current_loop_servos` keeps the armature and the PI current loop
(:class:`robustctl.nonlinear.CurrentLoopServo`): the joint model of thesis §4.6 that the chapter-4
controllers were designed on, with input the current command u [A]. :func:`lpv_schedule` measures
the LPV scheduling parameters ``p = (1/J_L, F_vL/J_L)`` of joint 1 on the robot.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from robustctl.errors import DimensionError
from robustctl.nonlinear import CurrentLoopServo, JointServo

from .parameters import parameters

__all__ = ["current_loop_servos", "joint_servos", "lpv_schedule"]


def joint_servos(*, overrides: Mapping[int, Mapping[str, float]] | None = None) -> JointServo:
    """Servos on joints 1 and 2 (indices 0 and 1) of the Bosch SCARA.

    Parameters
    ----------
    overrides : mapping of joint (1 or 2) to a mapping of parameter overrides, optional
        Passed to :func:`parameters`, e.g. ``{1: {"Jm": 1.075e-4}}`` for the suspected misprint.

    Examples
    --------
    >>> s = joint_servos()
    >>> s.joints, float(s.Ks[0]), round(float(s.N[1]), 6)
    ((0, 1), 79000.0, 0.009901)
    """
    overrides = overrides or {}
    ps = [parameters(j, overrides=overrides.get(j)) for j in (1, 2)]
    pick = lambda name: [p[name].value for p in ps]  # noqa: E731
    return JointServo((0, 1), Jm=pick("Jm"), Fv=pick("Fv"), N=pick("N"), Ks=pick("Ks"),
                      Ds=pick("Ds"))


def current_loop_servos(
    joints: tuple[int, ...] = (1,), *, overrides: Mapping[int, Mapping[str, float]] | None = None
) -> CurrentLoopServo:
    """The servos of ``joints`` (1-based: 1, 2) with armature and PI current loop (Tables A.1-A.2).

    Examples
    --------
    >>> s = current_loop_servos((1,))
    >>> s.joints, round(float(s.Km[0]), 3), float(s.Ki[0])
    ((0,), 0.24, 227.0)
    """
    if not joints or any(j not in (1, 2) for j in joints):
        raise DimensionError(f"joints must list 1 and/or 2 (1-based), got {joints!r}")
    overrides = overrides or {}
    ps = [parameters(j, overrides=overrides.get(j)) for j in joints]
    pick = lambda name: [p[name].value for p in ps]  # noqa: E731
    return CurrentLoopServo(tuple(j - 1 for j in joints), Jm=pick("Jm"), Fv=pick("Fv"),
                            N=pick("N"), Ks=pick("Ks"), Ds=pick("Ds"), Km=pick("Km"),
                            Rm=pick("Rm"), Lm=pick("Lm"), Kp=pick("Kp2"), Ki=pick("Ki2"))


def lpv_schedule(robot, FvL: float, *, box=None):
    """``schedule(q, qd) -> p = (1/M11(q), F_vL/M11(q))`` (N, 2): joint 1's LPV parameters.

    ``M11(q)`` is the robot's joint-1 inertia at the measured pose (J_L1(θ2) of Table A.3);
    ``box = (lower, upper)`` clips p into the design box (a pose just outside the range).

    Examples
    --------
    >>> from robustctl.robot import presets
    >>> p = lpv_schedule(presets.bosch_scara(), 90.0)(np.zeros((1, 3)), np.zeros((1, 3)))
    >>> bool(np.allclose(p, [[1 / 10.9, 90 / 10.9]]))
    True
    """
    def schedule(q, qd):
        M = robot.inertia(np.atleast_2d(q))
        inv = 1.0 / M[:, 0, 0]
        p = np.column_stack([inv, FvL * inv])
        return p if box is None else np.clip(p, box[0], box[1])

    return schedule
