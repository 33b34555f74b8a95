"""The RNE core as a few stacked-matrix products per link: the simulator's per-step kernel.

:func:`robustctl.robot.dynamics.rne_core` spends most of a single-pose call (one right-hand side
of an ODE) in numpy's per-operation overhead: a cross product or a rotation of a (3, 1, K) array
costs microseconds whatever its size. Here each link's outward step is written as linear maps on
the stacked motion ``X = (ω, ω̇, v̇)`` (9 rows) plus one quadratic map on ``vec(ω ωᵀ)``, and each
inward step as one linear map on the stacked wrench ``(f, n)`` (6 rows):

* rotation into frame i and the ``ω̇ × p*`` term: ``X ← B_i X`` with
  ``B_i = [[Rᵀ, 0, 0], [0, Rᵀ, 0], [0, −[p*]× Rᵀ, Rᵀ]]``;
* the joint's own motion before the rotation (``ω × z q̇`` for a revolute joint, ``2 ω × z q̇``
  for a prismatic one, rotated with the rest since rotations preserve cross products);
* every velocity product (``ω × (ω × p)``, ``ω × (I ω)``) is a quadratic form in ω, hence one
  constant or per-pose matrix times ``vec(ω ωᵀ)``, using ``ω × (ω × p) = ω (ω·p) − p |ω|²``;
* the inward step ``f ← R f``, ``n ← R n + p* × R f`` is one 6×6 map and the link's own
  wrench about the frame origin another.

The arithmetic is regrouped, so results agree with ``rne_core`` to round-off, not bit for bit
(tests/test_robot_dynamics.py pins it at 1e-12 relative). Same argument shapes as ``rne_core``.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .robot import _Params

__all__ = ["rne_stacked"]

_EYE3 = np.eye(3)
# ω × z for z = (0, 0, 1): (ω_y, −ω_x, 0)
_CROSS_Z = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
# Levi-Civita symbol ε_abc
_EPS = np.zeros((3, 3, 3))
for _a, _b, _c in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    _EPS[_a, _b, _c], _EPS[_a, _c, _b] = 1.0, -1.0


def _skew(v: np.ndarray) -> np.ndarray:
    """[v]× for v (..., 3): (..., 3, 3)."""
    S = np.zeros((*v.shape[:-1], 3, 3))
    S[..., 0, 1], S[..., 0, 2] = -v[..., 2], v[..., 1]
    S[..., 1, 0], S[..., 1, 2] = v[..., 2], -v[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -v[..., 1], v[..., 0]
    return S


def _double_cross(p: np.ndarray) -> np.ndarray:
    """Q (..., 3, 9) with ``ω × (ω × p) = Q vec(ω ωᵀ)``: Q[a, 3b + c] = δ_ab p_c − p_a δ_bc."""
    Q = _EYE3[:, :, None] * p[..., None, None, :] - p[..., :, None, None] * _EYE3
    return Q.reshape(*p.shape[:-1], 3, 9)


def _skew_basis() -> np.ndarray:
    """G (3, 9) with vec([v]×) = v G: [v]× is linear in v."""
    return _skew(_EYE3).reshape(3, 9)


def _double_cross_basis() -> np.ndarray:
    """G (3, 27) with vec(Q(p)) = p G for the Q of :func:`_double_cross`."""
    return _double_cross(_EYE3).reshape(3, 27)


_SKEW = _skew_basis()
_DOUBLE_CROSS = _double_cross_basis()


@dataclass(frozen=True, eq=False)
class _Constants:
    """What the stacked kernel needs of a chain that does not depend on the pose."""

    joint_rate: tuple  # per link: (9, 9) map of X scaled by q̇_i before the rotation
    revolute: np.ndarray  # indices of the revolute links: q̇_i adds to ω_z (row 2 of X)
    accel_row: np.ndarray  # (n,): the row of X that q̈_i adds to (ω̇_z or v̇_z)
    wrench: np.ndarray  # (n, 6, 9): (F, N) of the link from its (ω, ω̇, v̇), linear part
    velocity: np.ndarray  # (n, 6, 9): (m ω × (ω × r), ω × (I ω)) = velocity vec(ω ωᵀ)
    select: np.ndarray  # (n, 6): the joint force/moment component along z_{i-1}
    rot_cos: np.ndarray  # (n, 3, 3): R_i = cos θ rot_cos + sin θ rot_sin + rot_one
    rot_sin: np.ndarray
    rot_one: np.ndarray
    lever0: np.ndarray  # (n, 3): p*_i = lever0 + d_i lever1
    lever1: np.ndarray
    chain: bytes  # the kinematic parameters (:func:`_chain_key`)


_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _constants(p: _Params) -> _Constants:
    c = _CACHE.get(p)
    if c is None:
        c = _CACHE[p] = _build_constants(p)
    return c


def _rotation_parts(alpha: np.ndarray) -> tuple:
    """R = Rz(θ) Rx(α) split as cos θ C + sin θ S + U with constant C, S, U (n, 3, 3)."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    Rx = np.zeros((alpha.size, 3, 3))
    Rx[:, 0, 0] = 1.0
    Rx[:, 1, 1], Rx[:, 1, 2], Rx[:, 2, 1], Rx[:, 2, 2] = ca, -sa, sa, ca
    E_cos = np.diag([1.0, 1.0, 0.0])
    E_sin = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    E_one = np.diag([0.0, 0.0, 1.0])
    return E_cos @ Rx, E_sin @ Rx, E_one @ Rx


def _build_constants(p: _Params) -> _Constants:
    rate, accel_row = [], []
    wrench = np.zeros((p.n, 6, 9))
    select = np.zeros((p.n, 6))
    for i in range(p.n):
        Z = np.zeros((9, 9))
        revolute = bool(p.R[i])
        if revolute:  # ω̇ += ω × z q̇
            Z[3:6, 0:3] = _CROSS_Z
        else:  # v̇ += 2 ω × z q̇ (Coriolis of the sliding joint)
            Z[6:9, 0:3] = 2.0 * _CROSS_Z
        rate.append(Z)
        accel_row.append(5 if revolute else 8)
        m, r = p.mass[i], p.com[i]
        wrench[i, 0:3, 3:6] = -m * _skew(r)  # m ω̇ × r
        wrench[i, 0:3, 6:9] = m * _EYE3  # m v̇
        wrench[i, 3:6, 3:6] = p.inertia[i]  # I ω̇
        _, sa, ca = p.axis_in_frame[i]
        select[i, 4 if revolute else 1], select[i, 5 if revolute else 2] = sa, ca
    velocity = np.zeros((p.n, 6, 9))
    velocity[:, 0:3] = p.mass[:, None, None] * _double_cross(p.com)
    # ω × (I ω): component a is Σ_bcd ε_abc I_cd ω_b ω_d
    velocity[:, 3:6] = np.einsum("abc,icd->iabd", _EPS, p.inertia).reshape(p.n, 3, 9)
    lever0 = np.zeros((p.n, 3))
    lever0[:, 0] = p.a
    return _Constants(tuple(rate), np.flatnonzero(p.R), np.array(accel_row), wrench, velocity,
                      select,
                      *_rotation_parts(p.alpha), lever0, p.axis_in_frame, _chain_key(p))


def _chain_key(p: _Params) -> bytes:
    """The kinematic parameters of a chain: robots that differ only in inertia share them."""
    return b"".join(np.ascontiguousarray(x, dtype=float).tobytes()
                    for x in (p.R, p.T, p.theta_dh, p.d_dh, p.a, p.alpha, p.offset))


@dataclass(frozen=True, eq=False)
class _Kinematics:
    """Per pose and link (N, n, ...): the outward map B (9, 9), the inward map D (6, 6) that
    carries link i's wrench into frame i − 1 (rotation R_i, lever p*_{i−1}; used for i ≥ 1)
    and the lever p* (3)."""

    B: np.ndarray
    D: np.ndarray
    pstar: np.ndarray


# The last pose's kinematics: a simulator step evaluates the controller's model and the plant
# (the same chain, other inertias) at the same q, one after the other. One entry, replaced as
# a whole, read-only arrays.
_LAST: list = [None]


def _kinematics(p: _Params, c: _Constants, q: np.ndarray) -> _Kinematics:
    key = (c.chain, q.dtype.str, q.shape, q.tobytes())
    last = _LAST[0]
    if last is not None and last[0] == key:
        return last[1]
    qo = q + p.offset
    theta = p.R * qo + p.T * p.theta_dh
    d = p.R * p.d_dh + p.T * qo
    ct, st = np.cos(theta)[..., None, None], np.sin(theta)[..., None, None]
    R = ct * c.rot_cos + st * c.rot_sin + c.rot_one  # (N, n, 3, 3), the D-H rotation
    Rt = np.swapaxes(R, -1, -2)
    pstar = c.lever0 + d[..., None] * c.lever1  # (a, d sin α, d cos α)
    Sp = (pstar @ _SKEW).reshape(*d.shape, 3, 3)
    N, n = q.shape
    B = np.zeros((N, n, 9, 9))
    B[..., 0:3, 0:3] = B[..., 3:6, 3:6] = B[..., 6:9, 6:9] = Rt
    B[..., 6:9, 3:6] = -Sp @ Rt
    D = np.zeros((N, n, 6, 6))
    D[..., 0:3, 0:3] = D[..., 3:6, 3:6] = R
    D[:, 1:, 3:6, 0:3] = Sp[:, :-1] @ R[:, 1:]  # p*_{i−1} × (R_i f_i), in frame i − 1
    for a in (B, D, pstar):
        a.flags.writeable = False
    kin = _Kinematics(B, D, pstar)
    _LAST[0] = (key, kin)
    return kin


def _inertial_maps(p: _Params, c: _Constants, pstar: np.ndarray) -> tuple:
    """Per pose and link: the link's own wrench about the frame origin from its motion
    (N, n, 6, 9) and, stacked, the velocity products (ω × (ω × p*) on top of the wrench's share)
    from vec(ω ωᵀ) (N, n, 9, 9)."""
    shape = pstar.shape[:-1]
    # the lever arm p* + r of the link's force about the frame origin
    lever = ((pstar + p.com) @ _SKEW).reshape(*shape, 3, 3)
    own = c.wrench + np.concatenate([np.zeros((*shape, 3, 9)), lever @ c.wrench[:, 0:3]], axis=2)
    Qp = (pstar @ _DOUBLE_CROSS).reshape(*shape, 3, 9)  # ω × (ω × p*)
    Fq = p.mass[:, None, None] * Qp + c.velocity[:, 0:3]
    vel = np.concatenate([Qp, Fq, c.velocity[:, 3:6] + lever @ Fq], axis=2)
    return own, vel


def rne_stacked(p: _Params, q: np.ndarray, qd: np.ndarray | None, qdd: np.ndarray,
                vd0) -> np.ndarray:
    """Joint forces (N, K, n) for poses q (N, n) and K motions (qd, qdd) of shape (N, K, n).

    The same contract as :func:`robustctl.robot.dynamics.rne_core` (``qd = None``: zero
    velocity; ``vd0``: the base acceleration −gravity), computed with stacked matrices.
    """
    c = _constants(p)
    kin = _kinematics(p, c, q)
    B, D = kin.B, kin.D
    own, vel = _inertial_maps(p, c, kin.pstar)
    N, K, n = qdd.shape
    qdd_c = qdd.transpose(0, 2, 1)  # (N, n, K)
    qd_c = None if qd is None else qd.transpose(0, 2, 1)
    # each joint's own rate and acceleration enter its link's motion along z_{i-1}
    U = np.zeros((N, n, 9, K))
    U[:, np.arange(n), c.accel_row] = qdd_c
    if qd_c is not None:
        U[:, c.revolute, 2] = qd_c[:, c.revolute]
    X = np.zeros((N, 9, K))
    X[:, 6:9, :] = np.asarray(vd0, dtype=float)[:, None]
    wrenches = []
    for i in range(n):
        if qd_c is None:
            X = B[:, i] @ (X + U[:, i])
        else:
            X = B[:, i] @ (X + (c.joint_rate[i] @ X) * qd_c[:, i, None, :] + U[:, i])
        W = own[:, i] @ X
        if qd_c is not None:
            w = X[:, 0:3, :]
            Q = vel[:, i] @ (w[:, :, None, :] * w[:, None, :, :]).reshape(N, 9, K)
            W += Q[:, 3:9]
            X[:, 6:9] += Q[:, 0:3]  # ω × (ω × p*) completes the frame's acceleration
        wrenches.append(W)
    tau = np.empty((N, n, K))
    Y = wrenches[n - 1]
    for i in range(n - 1, -1, -1):
        if i < n - 1:
            Y = D[:, i + 1] @ Y + wrenches[i]
        tau[:, i] = c.select[i] @ Y
    return tau.transpose(0, 2, 1) + p.motor * qdd
