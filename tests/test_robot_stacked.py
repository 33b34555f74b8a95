"""The stacked-matrix RNE kernel (robustctl.robot.stacked) against the reference core rne_core.

rne_stacked regroups the arithmetic of rne_core (products of precomputed matrices, velocity
products as quadratic forms), so the two agree to round-off: 1e-12 relative to the largest joint
force of the batch is a few hundred ulps, far below any physical tolerance and far above the
~1e-16 differences seen.
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from robustctl.errors import DimensionError
from robustctl.nonlinear import ComputedTorque, _kernel, constant, simulate
from robustctl.robot import Link, Robot, presets
from robustctl.robot.dynamics import rne_core
from robustctl.robot.stacked import rne_stacked

TOL = 1e-12

ROBOTS = {
    **{f"planar_{k}": presets.planar(k, a=(0.7, 0.5), m=(1.3, 0.8))
       for k in ("RR", "RT", "TR", "TT")},
    "scara": presets.scara(m=(2.0, 1.5, 0.7)),
    "bosch_scara": presets.bosch_scara(),
    "abb": presets.abb(),
    "stanford": presets.stanford(),
    "puma560": presets.puma560(),
    **{f"structure_{s}": presets.structure(s) for s in presets.STRUCTURES},
}


def _motions(robot, rng, N, K):
    lo, hi = robot.joint_limits(default_prismatic=(0.05, 0.5))
    q = rng.uniform(lo, hi, size=(N, robot.n))
    return q, rng.standard_normal((N, K, robot.n)), rng.standard_normal((N, K, robot.n))


def _close(a, b):
    return np.abs(a - b).max() <= TOL * max(np.abs(b).max(), 1.0)


@pytest.mark.parametrize("name", sorted(ROBOTS))
@pytest.mark.parametrize("N, K", [(1, 1), (1, 5), (6, 3)])
def test_stacked_equals_rne_core(name, N, K):
    robot = ROBOTS[name]
    rng = np.random.default_rng([zlib.crc32(name.encode()), N, K])
    q, qd, qdd = _motions(robot, rng, N, K)
    vd0 = -rng.standard_normal(3) * 9.81  # any base acceleration, not only gravity
    for vel in (qd, None):
        fast = rne_stacked(robot._p, q, vel, qdd, vd0)
        assert fast.shape == (N, K, robot.n)
        assert _close(fast, rne_core(robot._p, q, vel, qdd, vd0))


def test_stacked_shares_kinematics_only():
    """The reused kinematic maps of the last pose never carry one robot's inertia into another's
    result: same chain, other masses, same q, alternating calls."""
    base = presets.bosch_scara()
    heavy = Robot(base.joints, [Link(lk.mass * 1.7, com=lk.com_in_frame(j),
                                     inertia=lk.inertia * 1.7, motor_inertia=0.3)
                                for lk, j in zip(base.links, base.joints, strict=True)],
                  gravity=base.gravity)
    rng = np.random.default_rng(7)
    q, qd, qdd = _motions(base, rng, 1, 4)
    q2 = q + 0.1
    for robot, pose in ((base, q), (heavy, q), (base, q), (heavy, q2), (base, q2), (base, q)):
        got = rne_stacked(robot._p, pose, qd, qdd, -robot.gravity)
        assert _close(got, rne_core(robot._p, pose, qd, qdd, -robot.gravity))
    # the caller's q may be changed in place after a call: the cache is keyed on its values
    q_mut = q.copy()
    rne_stacked(base._p, q_mut, qd, qdd, -base.gravity)
    q_mut += 0.3
    assert _close(rne_stacked(base._p, q_mut, qd, qdd, -base.gravity),
                  rne_core(base._p, q_mut, qd, qdd, -base.gravity))


@pytest.mark.parametrize("name", ["planar_RT", "scara", "puma560"])
def test_kernel_terms_match_reference_core(name):
    """mass_bias, rne_batch and reference_torque (the simulator's calls) against rne_core."""
    robot = ROBOTS[name]
    p, n = robot._p, robot.n
    rng = np.random.default_rng(11)
    q, qd, qdd = _motions(robot, rng, 3, 1)
    qd, qdd = qd[:, 0], qdd[:, 0]
    M, bias = _kernel.mass_bias(robot, q, qd)
    eye = np.broadcast_to(np.eye(n), (3, n, n))
    M_ref = np.swapaxes(rne_core(p, q, None, eye, np.zeros(3)), 1, 2)
    assert _close(M, 0.5 * (M_ref + np.swapaxes(M_ref, 1, 2)))
    b_ref = rne_core(p, q, qd[:, None], np.zeros((3, 1, n)), -robot.gravity)[:, 0]
    assert _close(bias, b_ref)
    tau_ref = rne_core(p, q, qd[:, None], qdd[:, None], -robot.gravity)[:, 0]
    assert _close(_kernel.rne_batch(robot, q, qd, qdd), tau_ref)
    assert _close(_kernel.reference_torque(robot, q, qd, qd, qdd), tau_ref)


def test_simulate_still_rejects_bad_input():
    rr = presets.planar("RR")
    law = ComputedTorque(rr, kp=100.0, kd=20.0)
    with pytest.raises(DimensionError, match="q0"):
        simulate(rr, law, constant([0.1, 0.2]), (0.0, 0.1), q0=[0.0, 0.0, 0.0])
    with pytest.raises(DimensionError, match="qd0"):
        simulate(rr, law, constant([0.1, 0.2]), (0.0, 0.1), qd0=[np.nan, 0.0])
