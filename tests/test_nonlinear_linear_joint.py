"""Linear joint controllers as laws: the nonlinear simulator reproduces the linear loop exactly
when the plant is linear (one link on a vertical axis, a servo with current loop, viscous link
friction), and the scheduled wrapper at a constant schedule is the LTI one."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl.errors import DimensionError
from robustctl.nonlinear import (
    CurrentLoopServo,
    JointPD,
    LinearJointController,
    ModelError,
    ScheduledJointController,
    constant,
    linear_prediction,
    simulate,
)
from robustctl.robot import Joint, Link, Robot

JL, FVL = 2.0, 5.0
SERVO = dict(Jm=1e-3, Fv=1e-3, N=0.1, Ks=400.0, Ds=2.0, Km=0.5, Rm=1.0, Lm=1e-2, Kp=5.0,
             Ki=50.0)


def _one_link() -> Robot:
    # axis z along gravity: no gravity torque, M = J_L: the plant is linear
    return Robot([Joint.revolute()], [Link(1.0, com=[0.0, 0.0, 0.0],
                                           inertia=np.diag([0.0, 0.0, JL]))],
                 gravity=(0.0, 0.0, -9.81))


def _linear_joint() -> ct.StateSpace:
    """The joint written independently: x = (θ_L, θ̇_L, θ_m, θ̇_m, i, x_PI), input u."""
    s = SERVO
    N, Ks, Ds = s["N"], s["Ks"], s["Ds"]
    # shaft = Ks (N θ_m − θ_L) + Ds (N θ̇_m − θ̇_L)
    shaft = np.array([-Ks, -Ds, Ks * N, Ds * N, 0.0, 0.0])
    A = np.zeros((6, 6))
    A[0, 1] = A[2, 3] = 1.0
    A[1] = shaft / JL
    A[1, 1] -= FVL / JL
    A[3] = -N * shaft / s["Jm"]
    A[3, 3] -= s["Fv"] / s["Jm"]
    A[3, 4] += s["Km"] / s["Jm"]
    A[4, 3], A[4, 4], A[4, 5] = -s["Km"] / s["Lm"], -(s["Rm"] + s["Kp"]) / s["Lm"], 1 / s["Lm"]
    A[5, 4] = -s["Ki"]
    B = np.array([[0.0], [0.0], [0.0], [0.0], [s["Kp"] / s["Lm"]], [s["Ki"]]])
    C = np.array([[1.0, 0, 0, 0, 0, 0]])
    return ct.ss(A, B, C, 0.0)


#: a PI-lead on the link angle: u = 2 (s + 2)(s + 5) / (s (s + 40)) e; the loop is stable
K_PI = ct.tf2ss(ct.tf(2.0 * np.polymul([1, 2], [1, 5]), [1, 40, 0]))


def test_linear_plant_through_the_simulator_is_forced_response():
    G = _linear_joint()
    t = np.linspace(0.0, 2.0, 201)
    lin = linear_prediction(G, K_PI, t, np.ones_like(t))
    assert lin.stable
    law = LinearJointController(joint=0, n=1, rest=None, K=K_PI)
    res = simulate(_one_link(), law, constant([1.0]), (0.0, 2.0), q0=[0.0], qd0=[0.0],
                   actuator=CurrentLoopServo((0,), **SERVO), model_error=ModelError(viscous=FVL),
                   rtol=1e-9, atol=1e-11, n_points=201)
    # same ODE, two integrators: agreement to ~1e-7 of the 1 rad step (measured 1e-9)
    np.testing.assert_allclose(res.q[:, 0], lin.y, atol=1e-7)
    np.testing.assert_allclose(res.tau[:, 0], lin.u, atol=1e-6 * np.abs(lin.u).max())
    assert lin.y[-1] > 0.8  # the loop tracks: the comparison is not of two near-zero signals


def test_scheduled_at_a_constant_schedule_is_the_lti_law():
    A, B, C, D = (np.asarray(x, dtype=float) for x in (K_PI.A, K_PI.B, K_PI.C, K_PI.D))
    rest = JointPD(kp=[0.0, 50.0], kd=[0.0, 10.0], bias=[0.0, 0.0])
    lti = LinearJointController(joint=0, n=2, rest=rest, K=K_PI)
    sched = ScheduledJointController(joint=0, n=2, rest=rest, order=2,
                                     matrices=lambda p: (A * p[0], B, C, D),
                                     schedule=lambda q, qd: np.ones((q.shape[0], 1)))
    rng = np.random.default_rng(3)
    q, qd, x = rng.normal(size=(5, 2)), rng.normal(size=(5, 2)), rng.normal(size=(5, 2))
    ref = constant([0.5, -0.2])(np.zeros(5))
    for a, b in zip(lti.torque_and_rate(q, qd, ref, x), sched.torque_and_rate(q, qd, ref, x),
                    strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-14)
    tau, rate = lti.torque_and_rate(q, qd, ref, x)
    e = ref.q[:, 0] - q[:, 0]
    np.testing.assert_allclose(tau[:, 0], x @ C[0] + D[0, 0] * e, rtol=1e-14)
    np.testing.assert_allclose(tau[:, 1], 50 * (ref.q[:, 1] - q[:, 1]) - 10 * qd[:, 1])
    np.testing.assert_allclose(rate, x @ A.T + e[:, None] @ B.T, rtol=1e-14)


def test_bad_arguments():
    with pytest.raises(DimensionError, match="one input"):
        LinearJointController(joint=0, n=1, rest=None, K=ct.ss(np.eye(2), np.eye(2),
                                                               np.eye(2), np.zeros((2, 2))))
    with pytest.raises(DimensionError, match="continuous"):
        LinearJointController(joint=0, n=1, rest=None, K=ct.ss(0.5, 1.0, 1.0, 0.0, 0.01))
    with pytest.raises(DimensionError, match="rest must be given"):
        LinearJointController(joint=0, n=2, rest=None, K=K_PI)
    with pytest.raises(DimensionError, match="joint must be"):
        LinearJointController(joint=2, n=2, rest=JointPD(kp=[1, 1], kd=[1, 1], bias=[0, 0]),
                              K=K_PI)
    with pytest.raises(DimensionError, match="StateSpace"):
        LinearJointController(joint=0, n=1, rest=None, K=ct.tf(1, [1, 1]))
    with pytest.raises(DimensionError, match="Ks"):
        CurrentLoopServo((0,), **(SERVO | {"Ks": -1.0}))
    with pytest.raises(DimensionError, match="bias"):
        JointPD(kp=[1.0], kd=[1.0], bias=[0.0, 1.0])
