"""The linear-in-parameters form Y(q, q̇, q̇_r, q̈_r) φ = M q̈_r + C(q, q̇) q̇_r + G (thesis Eq. 192).

Per link the inertial parameters are, in frame i, ``(m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz,
I_yy, I_yz, I_zz, J_m)`` with I about the frame origin (parallel-axis theorem) and J_m the
reflected actuator inertia; the joint forces of the RNE are linear in them.

Two routes build Y:

* :func:`regressor` — a vectorised Newton–Euler pass written for the regressor: the outward
  recursion gives each link's ω, ω̇ and origin acceleration; its wrench about the frame origin is
  linear in the 11 parameters, and the inward recursion transports the columns;
* :func:`regressor_by_probing` — the RNE core itself, evaluated for unit parameter sets (slow, a
  reference for the tests): τ is linear in each link's parameter vector, so core torques for 10
  physically realisable parameter sets per link, solved against those sets, give the columns.

Both use the polarisation of :mod:`._kernel`, so Y is the Slotine–Li regressor with the
Christoffel-form C. :class:`Regressor` reduces the columns to a base (identifiable) set.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import DimensionError
from ..robot import Robot
from ..robot.dynamics import rne_core
from ..robot.kinematics import link_transforms

__all__ = ["PARAMETER_NAMES", "Regressor", "inertial_parameters", "regressor",
           "regressor_by_probing"]

#: Names of the 11 parameters of one link, in the order of :func:`inertial_parameters`.
PARAMETER_NAMES = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz", "Jm")
_NP = len(PARAMETER_NAMES)
_SYM = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def inertial_parameters(robot: Robot) -> np.ndarray:
    """The robot's parameter vector φ (11 n,): per link those of :data:`PARAMETER_NAMES`.

    Examples
    --------
    >>> from robustctl.robot import presets
    >>> phi = inertial_parameters(presets.planar("RR"))
    >>> phi.shape, float(phi[0]), float(phi[1])  # m1 and m1 c_x (COM at −a1/2 in frame 1)
    ((22,), 1.0, -0.5)
    """
    p = robot._p
    out = []
    for i in range(p.n):
        m, c = p.mass[i], p.com[i]
        Io = p.inertia[i] + m * (c @ c * np.eye(3) - np.outer(c, c))
        out.append([m, *(m * c), *(Io[a, b] for a, b in _SYM), p.motor[i]])
    return np.array(out, dtype=float).ravel()


def _cross(a, b):
    # np.array of equal-shape components instead of np.stack (the same values): on the one-pose
    # batches of a simulation step np.stack's argument checks cost more than the arithmetic
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _rot(R, v):
    return R[:, 0] * v[0] + R[:, 1] * v[1] + R[:, 2] * v[2]


def _link_motion(p, Rt, pstar, qd, qdd, vd0):
    """ω, ω̇ and the origin acceleration of each link in its own frame, (3, N, K) each."""
    _, N, K = qdd.shape
    w, wd = np.zeros((3, N, K)), np.zeros((3, N, K))
    vd = np.broadcast_to(np.asarray(vd0, dtype=float)[:, None, None], (3, N, K))
    z = np.zeros((N, K))
    out = []
    for i in range(p.n):
        R_t, ps = Rt[..., i, None], pstar[:, :, i, None]
        if p.R[i]:
            zq, zqd = np.array([z, z, qdd[i]]), np.array([z, z, qd[i]])
            wd = _rot(R_t, wd + zq + _cross(w, zqd))
            w = _rot(R_t, w + zqd)
            vd = _cross(wd, ps) + _rot(R_t, vd) + _cross(w, _cross(w, ps))
        else:
            w, wd = _rot(R_t, w), _rot(R_t, wd)
            vd = (_rot(R_t, vd + np.array([z, z, qdd[i]])) + _cross(wd, ps)
                  + 2.0 * _cross(w, _rot(R_t, np.array([z, z, qd[i]])))
                  + _cross(w, _cross(w, ps)))
        out.append((w, wd, vd))
    return out


def _skew(v):
    """[v]× for component-first v (3, ...): (3, 3, ...)."""
    z = np.zeros_like(v[0])
    return np.array([[z, -v[2], v[1]], [v[2], z, -v[0]], [-v[1], v[0], z]])


# E_c x for the six symmetric unit matrices E_c of _SYM: _SYM_B[a, c, b] = (E_c)[a, b]
_SYM_B = np.zeros((3, 6, 3))
for _c, (_a, _b) in enumerate(_SYM):
    _SYM_B[_a, _c, _b] = _SYM_B[_b, _c, _a] = 1.0


def _wrench_columns(w, wd, vd):
    """Force and moment about the frame origin per unit parameter, (3, N, K, 10) each.

    f = m v̇ + ω̇ × (m c) + ω × (ω × (m c)) and n = I ω̇ + ω × (I ω) + (m c) × v̇, linear in
    (m, m c, I); the columns for m c are those of [ω̇]× + [ω]×[ω]× and −[v̇]×.
    """
    Sw = _skew(w)
    S = _skew(wd) + np.einsum("ij...,jk...->ik...", Sw, Sw)
    Iwd = np.einsum("acb,b...->ac...", _SYM_B, wd)  # (3, 6, N, K)
    Iw = np.einsum("acb,b...->ac...", _SYM_B, w)
    nI = Iwd + np.einsum("ij...,jc...->ic...", Sw, Iw)
    f = np.concatenate([vd[:, None], S, np.zeros((3, 6, *vd.shape[1:]))], axis=1)
    nm = np.concatenate([np.zeros((3, 1, *vd.shape[1:])), -_skew(vd), nI], axis=1)
    return f.transpose(0, 2, 3, 1), nm.transpose(0, 2, 3, 1)  # parameter axis last


def _rne_regressor(p, q, qd, qdd, vd0) -> np.ndarray:
    """Regressor of the joint forces for K motions per pose, (N, K, n, 11 n)."""
    A = link_transforms(p, q)
    Rm = np.ascontiguousarray(np.moveaxis(A[..., :3, :3], (2, 3), (0, 1)))
    Rt = np.ascontiguousarray(np.swapaxes(Rm, 0, 1))
    d = p.R * p.d_dh + p.T * (q + p.offset)
    pstar = np.stack([np.broadcast_to(p.a, d.shape), d * np.sin(p.alpha), d * np.cos(p.alpha)])
    qdd_c, qd_c = np.moveaxis(qdd, -1, 0), np.moveaxis(qd, -1, 0)
    motion = _link_motion(p, Rt, pstar, qd_c, qdd_c, vd0)
    N, K, n = qdd.shape
    Y = np.zeros((N, K, n, _NP * n))
    f = np.zeros((3, N, K, _NP * n))
    nn = np.zeros_like(f)
    for i in range(n - 1, -1, -1):
        if i < n - 1:
            R_next = Rm[..., i + 1, None, None]
            f, nn = _rot(R_next, f), _rot(R_next, nn)
        fi, ni = _wrench_columns(*motion[i])
        cols = slice(_NP * i, _NP * i + _NP - 1)
        f[..., cols] += fi
        nn[..., cols] += ni
        nn_i = nn + _cross(pstar[:, :, i, None, None], f)
        _, sa, ca = p.axis_in_frame[i]
        gen = nn_i if p.R[i] else f
        Y[:, :, i, :] = sa * gen[1] + ca * gen[2]
        Y[:, :, i, _NP * i + _NP - 1] = qdd_c[i]
        nn = nn_i
    return Y


def _motions(qd, qdr, qddr):
    vel = np.stack([np.zeros_like(qd), qd + qdr, qd - qdr], axis=1)
    acc = np.zeros_like(vel)
    acc[:, 0, :] = qddr
    return vel, acc


def _as_batch(value, n: int, name: str) -> tuple[np.ndarray, bool]:
    arr = np.asarray(value, dtype=float)
    if arr.ndim not in (1, 2) or arr.shape[-1] != n or not np.all(np.isfinite(arr)):
        raise DimensionError(f"{name} must be finite with shape ({n},) or (N, {n}) for this "
                             f"{n}-joint robot, got shape {arr.shape}")
    return np.atleast_2d(arr), arr.ndim == 2


def _states(robot: Robot, q, qd, qdr, qddr):
    names = ["q", "qd", "qdr", "qddr"]
    arrs = [_as_batch(x, robot.n, nm) for x, nm in zip((q, qd, qdr, qddr), names, strict=True)]
    sizes = {a.shape[0] for a, _ in arrs} - {1}
    if len(sizes) > 1:
        raise DimensionError(f"q, qd, qdr, qddr must have the same number of rows, got {sizes}")
    N = sizes.pop() if sizes else 1
    return [np.ascontiguousarray(np.broadcast_to(a, (N, robot.n))) for a, _ in arrs], any(
        b for _, b in arrs)


def regressor(robot: Robot, q, qd, qdr, qddr) -> np.ndarray:
    """Y(q, q̇, q̇_r, q̈_r), (n, 11 n) or batched (N, n, 11 n), with Y φ = M q̈_r + C q̇_r + G.

    With q̇_r = q̇ and q̈_r = q̈, Y φ is the inverse dynamics ``robot.rne(q, q̇, q̈)``.

    Examples
    --------
    >>> from robustctl.robot import presets
    >>> rr = presets.planar("RR")
    >>> q, qd, qdd = [0.3, -0.2], [0.5, 1.0], [1.0, -2.0]
    >>> Y = regressor(rr, q, qd, qd, qdd)
    >>> bool(np.allclose(Y @ inertial_parameters(rr), rr.rne(q, qd, qdd)))
    True
    """
    (qb, qdb, qdrb, qddrb), batched = _states(robot, q, qd, qdr, qddr)
    return _regressor_batch(robot, qb, qdb, qdrb, qddrb) if batched else _regressor_batch(
        robot, qb, qdb, qdrb, qddrb)[0]


def _regressor_batch(robot: Robot, q, qd, qdr, qddr) -> np.ndarray:
    vel, acc = _motions(qd, qdr, qddr)
    Yk = _rne_regressor(robot._p, q, vel, acc, -robot.gravity)
    return Yk[:, 0] + 0.25 * (Yk[:, 1] - Yk[:, 2])


def _probe_sets() -> np.ndarray:
    """Ten realisable (mass, com, inertia about COM) sets whose parameter vectors span R^10."""
    sets = [(1.0, np.zeros(3), np.zeros((3, 3)))]
    for k in range(3):
        c = np.zeros(3)
        c[k] = 1.0
        sets.append((1.0, c, np.zeros((3, 3))))
    for a, b in _SYM:
        v = np.zeros(3)
        v[a] = 1.0
        v[b] = 1.0
        sets.append((0.0, np.zeros(3), np.outer(v, v)))
    return sets


def regressor_by_probing(robot: Robot, q, qd, qdr, qddr) -> np.ndarray:
    """Y from the RNE core at unit parameter sets (the reference route; 10 n + 1 core calls).

    Examples
    --------
    >>> from robustctl.robot import presets
    >>> rt = presets.planar("RT")
    >>> s = ([0.3, 0.4], [0.5, 1.0], [0.2, 0.1], [1.0, -2.0])
    >>> bool(np.allclose(regressor_by_probing(rt, *s), regressor(rt, *s)))
    True
    """
    (qb, qdb, qdrb, qddrb), batched = _states(robot, q, qd, qdr, qddr)
    p0 = robot._p
    N, n = qb.shape
    vel, acc = _motions(qdb, qdrb, qddrb)
    sets = _probe_sets()
    Y = np.zeros((N, n, _NP * n))
    for i in range(n):
        taus, P = [], []
        for m, c, Ic in sets:
            mass, com, inertia = p0.mass * 0.0, p0.com.copy(), p0.inertia * 0.0
            mass[i], com[i], inertia[i] = m, c, Ic
            p = replace(p0, mass=mass, com=com, inertia=inertia, motor=p0.motor * 0.0)
            tk = rne_core(p, qb, vel, acc, -robot.gravity)
            taus.append(tk[:, 0] + 0.25 * (tk[:, 1] - tk[:, 2]))
            Io = Ic + m * (c @ c * np.eye(3) - np.outer(c, c))
            P.append([m, *(m * c), *(Io[a, b] for a, b in _SYM)])
        T = np.stack(taus, axis=-1)  # (N, n, 10): T = Y_i P^T
        Y[:, :, _NP * i:_NP * i + _NP - 1] = T @ np.linalg.inv(np.array(P)).T
        Y[:, i, _NP * i + _NP - 1] = qddrb[:, i]
    return Y if batched else Y[0]


@dataclass(frozen=True, eq=False)
class Regressor:
    """The regressor reduced to base (identifiable) parameters: Y_b = Y V, β = Vᵀ φ.

    ``V`` (11 n, r) spans the row space of Y over random states, found once by an SVD of
    ``samples`` stacked regressors; then Y φ = Y_b β for every state and every φ, and the
    adaptive laws estimate the r combinations β instead of 11 n parameters.

    Parameters
    ----------
    robot : Robot
        The model whose kinematics (and gravity) the regressor uses; its masses are not used.
    samples : int
        Random states stacked for the rank decision.
    rng : numpy.random.Generator, optional
        Source of the random states (default: seed 0).

    Examples
    --------
    >>> from robustctl.robot import presets
    >>> Regressor(presets.planar("RR")).size  # ZZ1R, MX1R, MY1, ZZ2, MX2, MY2, Jm2
    7
    """

    robot: Robot
    samples: int = 40
    rng: np.random.Generator | None = None

    def __post_init__(self) -> None:
        rng = np.random.default_rng(0) if self.rng is None else self.rng
        n = self.robot.n
        S = rng.uniform(-2.0, 2.0, (4, self.samples, n))
        W = _regressor_batch(self.robot, *S).reshape(-1, _NP * n)
        _, sv, Vt = np.linalg.svd(W, full_matrices=False)
        rank = int(np.sum(sv > sv[0] * 1e-10))
        object.__setattr__(self, "basis", Vt[:rank].T)

    @property
    def size(self) -> int:
        """Number r of base parameters."""
        return self.basis.shape[1]

    def base_parameters(self, robot: Robot | None = None) -> np.ndarray:
        """β = Vᵀ φ of ``robot`` (default: the regressor's own robot), (r,)."""
        return self.basis.T @ inertial_parameters(self.robot if robot is None else robot)

    def __call__(self, q, qd, qdr, qddr) -> np.ndarray:
        """Y_b for batches (N, n) each (no boundary checks: the simulator's inner loop)."""
        return _regressor_batch(self.robot, q, qd, qdr, qddr) @ self.basis
