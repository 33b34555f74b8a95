"""The chapter-4 joint-1 controllers on the nonlinear SCARA: the servo with current loop is the
thesis joint model, and with joint 2 held the nonlinear loop is the linear prediction."""

from __future__ import annotations

import math

import numpy as np

from robustctl.robot import presets
from robustctl_plants.bosch_scara import joint_model
from robustctl_plants.bosch_scara.designs import robust_hinf_design
from robustctl_plants.bosch_scara.joint_designs_on_robot import run_controller, spiral_speed
from robustctl_plants.bosch_scara.servo import current_loop_servos, lpv_schedule


def test_current_loop_servo_is_the_joint_model():
    """The servo's equations + J_L q̈ = τ_shaft − F_vL q̇ give joint_model's A and B exactly."""
    JL, FvL = 9.0, 90.0
    s = current_loop_servos((1,))
    N = float(s.N[0])
    # joint_model states (θ_L, θ̇_L, N θ_m − θ_L, θ̇_m, i, x6) from ours (q, q̇, θ_m, θ̇_m, i, x6)
    T = np.eye(6)
    T[2] = [-1.0, 0.0, N, 0.0, 0.0, 0.0]

    def f(x, u):
        q, qd = x[:1], x[1:2]
        tau, xs = s.joint_torque(np.array([u]), q, qd, x[2:])
        return np.concatenate([qd, (tau - FvL * qd) / JL, xs])

    A = np.column_stack([f(np.eye(6)[k], 0.0) for k in range(6)])
    B = f(np.zeros(6), 1.0)
    G = joint_model(1, JL=JL, FvL=FvL)
    Ti = np.linalg.inv(T)
    np.testing.assert_allclose(T @ A @ Ti, G.A, rtol=1e-12, atol=1e-9 * np.abs(G.A).max())
    np.testing.assert_allclose(T @ B, np.asarray(G.B)[:, 0], rtol=1e-12)


def test_schedule_is_the_lpv_parameters_and_the_spiral_speed():
    robot = presets.bosch_scara()
    q = np.array([[0.0, 0.0, 0.1], [0.0, math.pi / 2, 0.1]])
    p = lpv_schedule(robot, 90.0)(q, np.zeros_like(q))
    np.testing.assert_allclose(p[:, 0], [1 / 10.9, 1 / 7.46], rtol=1e-9)  # Table A.3
    np.testing.assert_allclose(p[:, 1], 90.0 * p[:, 0], rtol=1e-14)
    # 100 h1 / max dp1/dθ2 with M11 = a + b cos θ2: b = 3.44, h1 = (1/7.46 − 1/10.9)/2
    h1 = 0.5 * (1 / 7.46 - 1 / 10.9)
    assert math.isclose(spiral_speed(), 100 * h1 * 7.46**2 / 3.44, rel_tol=1e-9)


def test_frozen_theta2_matches_the_linear_prediction():
    K = robust_hinf_design(1).K
    run = run_controller(K, t_final=1.0, sweep=False, theta2=math.pi / 2, n_points=101)
    (lin,) = run.linear.values()
    # joint 2 held by its PD law moves by the coupling M12 q̈1 only (measured 6e-4 rad), which
    # changes M11 by ~1e-4 relative: the loops agree to 1e-4 rad of the unit step (measured
    # 2e-6 rad; integration at rtol 1e-4) and the command to 1e-3 of its peak (measured 1.4e-5)
    np.testing.assert_allclose(run.e, lin.error, atol=1e-4)
    np.testing.assert_allclose(run.u, lin.u, atol=1e-3 * np.abs(lin.u).max())
    assert np.abs(run.theta2 - math.pi / 2).max() < 2e-3
    m = run.metrics()
    assert m["nonlinear"]["bounded_not_growing"] and m["linear θ2 = 1.57"]["poles_stable"]


def test_lpv_table_interpolates_the_scheduled_controller():
    """The θ2 table of an LPV result reproduces controller_matrices(p(θ2)) between its nodes."""
    from robustctl_plants.bosch_scara.joint_designs_on_robot import _law
    from robustctl_plants.bosch_scara.parameters import parameters

    class Affine:  # an LPV-like result whose matrices are affine in p: interpolation error O(h²)
        order = 1
        plant = type("Box", (), {"lower": np.array([0.0, 0.0]), "upper": np.array([1.0, 20.0])})

        @staticmethod
        def controller_matrices(p):
            return (np.array([[-1.0 - 10 * p[0]]]), np.array([[p[1]]]), np.ones((1, 1)),
                    np.array([[p[0] * p[1]]]))

    robot = presets.bosch_scara()
    FvL = parameters(1)["FvL"].value
    law = _law(Affine, robot, FvL)
    for th in (0.0, 0.3337, 1.2, math.pi / 2):
        q = np.array([[0.0, th, 0.1]])
        p = lpv_schedule(robot, FvL)(q, np.zeros_like(q))[0]
        got = law._matrices(q, np.zeros_like(q))
        want = Affine.controller_matrices(p)
        for g, w in zip(got, want, strict=True):
            # linear interpolation at h = 9.8 mrad: relative error <= h²/8 max|f''/f|; the worst
            # entry is D = 90/M11² (M11 = a + b cos θ2, a = 7.46, b = 3.44), f''/f <= 1.3 at
            # θ2 = π/2, so <= 1.6e-5 (measured 1.3e-5)
            np.testing.assert_allclose(g[0], w, rtol=1.6e-5)
