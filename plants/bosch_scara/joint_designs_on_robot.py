"""The chapter-4 joint-1 controllers closed around the nonlinear Bosch SCARA (issue 17 point 5).

Each controller ``u = K (r − θ_L1)`` of thesis §4.6 (H∞, μ, reduced μ, LPV) drives joint 1
through its servo with armature and PI current loop (:func:`~robustctl_plants.bosch_scara.servo.
current_loop_servos`, link friction F_vL1 of Table A.1 on the link), on the RNE model of the
robot (:func:`robustctl.robot.presets.bosch_scara`), while joint 2 moves under a PD law (with the
constant weight of joint 3 fed forward, i.e. PD-gravity: the SCARA's G(q) is constant):
θ2 follows a quintic 0 → π/2 in :data:`SWEEP_TIME` s, peak speed 1.875·(π/2)/SWEEP_TIME rad/s.
J_L1 = M11(θ2) then runs over its whole range 10.9 → 7.46 kg m² (Table A.3), the range of the
uncertain and LPV models. The LPV design (polytopic, quadratic) has no rate bound: it holds for
arbitrarily fast p(t) (thesis §4.5); the thesis's test trajectory (Eq. 137, the spiral) moves
p1 = 1/J_L at up to 100·h1 ≈ 2.1 s⁻¹, which is θ̇2 ≈ 34 rad/s at θ2 = π/2 (:func:`spiral_speed`),
far beyond an arm, so the sweep here uses an arm-like speed and the spiral's only as a bound.

The linear prediction is the same loop on :func:`~robustctl_plants.bosch_scara.joint_model` frozen
at
J_L1(θ2) for the θ2 at the start and the end of the sweep (:func:`robustctl.nonlinear.
linear_prediction`), same reference (the unit step r = 1 rad the designs were judged on).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np

from robustctl.nonlinear import (
    JointPD,
    LinearJointController,
    ModelError,
    Reference,
    ScheduledJointController,
    linear_prediction,
    simulate,
)
from robustctl.robot import presets

from .model import joint_model
from .parameters import parameters
from .servo import current_loop_servos, lpv_schedule

__all__ = ["SWEEP_TIME", "JointRun", "joint_reference", "run_controller", "spiral_speed"]

#: duration of the θ2 sweep 0 → π/2 [s] (peak θ̇2 = 1.875·(π/2)/SWEEP_TIME ≈ 2.9 rad/s)
SWEEP_TIME = 1.0
#: PD gains of joints 2 and 3 (ω ≈ 30 rad/s on M22 ≈ 1.3 kg m² and the 2 kg of joint 3)
PD_REST = ((0.0, 1200.0, 2000.0), (0.0, 80.0, 120.0))
THETA3 = 0.1
#: θ2 nodes of the LPV controller table over [−0.2, π/2 + 0.2] (spacing 9.8 mrad)
THETA2_TABLE = 201


def spiral_speed() -> float:
    """θ̇2 [rad/s] at θ2 = π/2 that moves p1 = 1/M11 as fast as the Eq. 137 spiral (100·h1)."""
    robot = presets.bosch_scara()
    m0, m90 = robot.inertia([[0.0, 0.0, THETA3], [0.0, math.pi / 2, THETA3]])[:, 0, 0]
    h1 = 0.5 * (1 / m90 - 1 / m0)
    # M11 = a + b cos θ2: dp1/dθ2 = b sin θ2 / M11², b = m0 − m90
    return 100 * h1 / ((m0 - m90) / m90**2)


def joint_reference(*, sweep: bool, theta2: float = 0.0, step: float = 1.0) -> Reference:
    """Joint 1: step to ``step`` rad at t = 0; joint 2: the quintic sweep or held at ``theta2``."""
    T = SWEEP_TIME

    def fn(t):
        n = t.size
        q, qd, qdd = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
        q[:, 0], q[:, 2] = step, THETA3
        if sweep:
            s = np.clip(t / T, 0.0, 1.0)
            inside = (t >= 0) & (t <= T)
            q[:, 1] = 0.5 * math.pi * (10 * s**3 - 15 * s**4 + 6 * s**5)
            qd[:, 1] = inside * 0.5 * math.pi * (30 * s**2 - 60 * s**3 + 30 * s**4) / T
            qdd[:, 1] = inside * 0.5 * math.pi * (60 * s - 180 * s**2 + 120 * s**3) / T**2
        else:
            q[:, 1] = theta2
        return q, qd, qdd

    return Reference(fn, 3, "joint-1 step, joint-2 sweep" if sweep else "joint-1 step")


@dataclass(frozen=True)
class JointRun:
    """Joint 1 under one chapter-4 controller on the nonlinear robot, beside the linear loop.

    Attributes
    ----------
    t, e, u : ndarray (N,)
        Time, joint-1 error r − θ_L1 [rad] and command u [A] of the nonlinear run.
    theta2 : ndarray (N,)
    linear : dict of str to LinearPrediction
        The linear loop frozen at θ2 = 0 and θ2 = π/2 (keys "θ2 = 0", "θ2 = π/2").
    """

    t: np.ndarray
    e: np.ndarray
    u: np.ndarray
    theta2: np.ndarray
    linear: dict

    def metrics(self) -> dict:
        """RMS/peak error, peak |u|, and stable = bounded and not growing (nonlinear, linear)."""
        def one(t, e, u):
            tail = t >= 0.75 * t[-1]
            finite = bool(np.all(np.isfinite(e)) and np.all(np.isfinite(u)))
            grow = finite and np.abs(e[tail]).max() > np.abs(e[~tail]).max()
            return {"rms_error": float(np.sqrt(np.mean(e * e))), "peak_error":
                    float(np.abs(e).max()), "final_error": float(abs(e[-1])),
                    "peak_u": float(np.abs(u).max()), "bounded_not_growing": finite and not grow}
        out = {"nonlinear": one(self.t, self.e, self.u)}
        for lab, p in self.linear.items():
            out[f"linear {lab}"] = one(p.t, p.error, p.u) | {"poles_stable": p.stable}
        return out


def _law(K, robot, FvL1: float):
    rest = JointPD(kp=PD_REST[0], kd=PD_REST[1],
                   bias=robot.gravity_torque([0.0, 0.0, THETA3]))
    if isinstance(K, ct.StateSpace):
        return LinearJointController(joint=0, n=3, rest=rest, K=K)
    # an LPV result: scheduled on the measured p = (1/M11(θ2), F_vL1/M11(θ2))
    # p = p(θ2) along the robot's only scheduling motion, so K(p(θ2)) is tabulated once on a
    # θ2 grid and interpolated linearly (K(p) is smooth in θ2; evaluating K.controller_matrices
    # per right-hand side call cost as much as the robot). Out of the design box (θ2 near 0 and
    # π/2 for the shrunk box, or overshooting π/2) p is clipped into it.
    box = (K.plant.lower, K.plant.upper)
    grid = np.linspace(-0.2, math.pi / 2 + 0.2, THETA2_TABLE)
    q = np.column_stack([np.zeros_like(grid), grid, np.full_like(grid, THETA3)])
    P = lpv_schedule(robot, FvL1, box=box)(q, np.zeros_like(q))
    table = [np.stack(m) for m in zip(*(K.controller_matrices(p) for p in P), strict=True)]

    def matrices(th):
        x = float(np.clip(th[0], grid[0], grid[-1]))
        i = min(int(np.searchsorted(grid, x, side="right")) - 1, len(grid) - 2)
        w = (x - grid[i]) / (grid[i + 1] - grid[i])
        return tuple((1 - w) * m[i] + w * m[i + 1] for m in table)

    return ScheduledJointController(joint=0, n=3, rest=rest, matrices=matrices,
                                    schedule=lambda q, qd: q[:, 1:2], order=K.order)


def _frozen_model(K, theta2: float, robot, FvL1: float):
    JL = float(robot.inertia([[0.0, theta2, THETA3]])[0, 0, 0])
    G = joint_model(1, JL=JL, FvL=FvL1)
    if isinstance(K, ct.StateSpace):
        return G, K
    # scheduled as in the nonlinear run: at p clipped into the design box
    p = np.clip(np.array([1 / JL, FvL1 / JL]), K.plant.lower, K.plant.upper)
    return G, ct.ss(*K.controller_matrices(p))


def run_controller(K, *, t_final: float, sweep: bool = True, theta2: float = 0.0,
                   n_points: int = 301, rtol: float = 1e-4, atol: float = 1e-7) -> JointRun:
    """Close ``K`` (a ``ct.StateSpace`` or an LPV result) around joint 1 of the nonlinear robot.

    ``sweep=False`` holds θ2 at ``theta2`` (joint 2 under its PD law, set point ``theta2``).
    """
    robot = presets.bosch_scara()
    FvL1 = parameters(1)["FvL"].value
    law = _law(K, robot, FvL1)
    ref = joint_reference(sweep=sweep, theta2=theta2)
    q0 = np.array([0.0, 0.0 if sweep else theta2, THETA3])
    res = simulate(robot, law, ref, (0.0, t_final), q0=q0, qd0=np.zeros(3),
                   actuator=current_loop_servos((1,)), model_error=ModelError(viscous=[FvL1, 0, 0]),
                   method="LSODA", rtol=rtol, atol=atol, n_points=n_points)
    u = res.tau[:, 0]
    ends = {"θ2 = 0": 0.0, "θ2 = π/2": math.pi / 2} if sweep else {f"θ2 = {theta2:.3g}": theta2}
    linear = {}
    for lab, th in ends.items():
        G, Kf = _frozen_model(K, th, robot, FvL1)
        linear[lab] = linear_prediction(G, Kf, res.t, np.ones_like(res.t))
    return JointRun(t=res.t, e=res.error[:, 0], u=u, theta2=res.q[:, 1], linear=linear)
