"""The Bosch SCARA servos carry the table numbers; the reflected model adds J_m/N² only."""

from __future__ import annotations

import numpy as np

from robustctl.robot import presets
from robustctl_plants.bosch_scara import parameters
from robustctl_plants.bosch_scara.servo import joint_servos


def test_servo_numbers_are_the_tables():
    s = joint_servos(overrides={1: {"Jm": 1.075e-4}})
    for k, j in enumerate((1, 2)):
        p = parameters(j, overrides={"Jm": 1.075e-4} if j == 1 else None)
        for name in ("Jm", "Fv", "N", "Ks", "Ds"):
            assert getattr(s, name)[k] == p[name].value


def test_reflected_inertia_adds_on_the_diagonal_only():
    robot, s = presets.bosch_scara(), joint_servos()
    q = np.array([0.1, 0.7, 0.05])
    dM = s.reflected(robot).inertia(q) - robot.inertia(q)
    expect = np.diag([*(s.Jm / s.N**2), 0.0])  # J_m / N² = 1.075e-2 × 129² on joint 1
    np.testing.assert_allclose(dM, expect, rtol=1e-12, atol=1e-9)
