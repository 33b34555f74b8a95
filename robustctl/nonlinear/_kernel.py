"""Fused evaluations of the RNE core for simulation: several motions per pose in one call.

The core takes K "experiments" per pose; here it is the stacked-matrix form
(:func:`robustctl.robot.stacked.rne_stacked`, the same contract and values to round-off as
:func:`robustctl.robot.dynamics.rne_core`), several times cheaper on the one-pose batches of a
right-hand side call. A simulator
step needs M(q), the bias C q̇ + G and, for the Slotine–Li laws, M q̈_r + C(q, q̇) q̇_r + G. Each is
one core call here instead of n + 1 (M column by column) or a Christoffel-symbol tensor:

* ``mass_bias``: K = n + 2 experiments — q̈ = e_k at rest (M e_k + G), rest (G), and q̇ with
  q̈ = 0 (C q̇ + G);
* ``reference_torque``: the velocity torque h(v) = C(q, v) v is a quadratic form whose polar
  (bilinear) form is C(q, a) b with the Christoffel-form C, so
  C(q, q̇) q̇_r = ¼ [h(q̇ + q̇_r) − h(q̇ − q̇_r)]; gravity cancels in the difference. K = 3.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..robot.stacked import rne_stacked

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["mass_bias", "reference_torque", "rne_batch"]


def _p(robot: Robot):
    return robot._p


def rne_batch(robot: Robot, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """Inverse dynamics for batches (N, n) without the public boundary checks."""
    return rne_stacked(_p(robot), q, qd[:, None, :], qdd[:, None, :], -robot.gravity)[:, 0, :]


def mass_bias(robot: Robot, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """M(q) (N, n, n) and the bias C(q, q̇) q̇ + G(q) (N, n) from one core call."""
    N, n = q.shape
    qdd = np.zeros((N, n + 2, n))
    qdd[:, :n, :] = np.eye(n)
    vel = np.zeros((N, n + 2, n))
    vel[:, n + 1, :] = qd
    tau = rne_stacked(_p(robot), q, vel, qdd, -robot.gravity)
    G = tau[:, n, :]
    M = np.swapaxes(tau[:, :n, :] - G[:, None, :], 1, 2)
    return 0.5 * (M + np.swapaxes(M, 1, 2)), tau[:, n + 1, :]


def reference_torque(robot: Robot, q, qd, qdr, qddr) -> np.ndarray:
    """M(q) q̈_r + C(q, q̇) q̇_r + G(q) (N, n), C in Christoffel form, from one core call."""
    N, n = q.shape
    vel = np.stack([np.zeros_like(qd), qd + qdr, qd - qdr], axis=1)
    acc = np.zeros((N, 3, n))
    acc[:, 0, :] = qddr
    tau = rne_stacked(_p(robot), q, vel, acc, -robot.gravity)
    return tau[:, 0, :] + 0.25 * (tau[:, 1, :] - tau[:, 2, :])
