"""Recursive Newton-Euler dynamics of the n-GKM and everything derived from it.

One vectorised RNE core (:func:`rne_core`) computes joint forces for revolute and prismatic joints
and any gravity vector. ``M(q)``, the Christoffel symbols (hence ``C(q, q̇)`` and the thesis's
``B``/``C`` split of Eq. 26) and ``G(q)`` are all obtained from it:

* column k of ``M`` is the RNE torque for ``q̈ = e_k``, ``q̇ = 0``, no gravity;
* the velocity torque ``h(q, q̇) = Σ_ij Γ_ijk q̇_i q̇_j`` is quadratic, so the symmetric
  Christoffel symbols follow exactly (no finite differences) from RNE at ``q̇ = e_i`` and
  ``q̇ = e_i + e_j`` by polarisation;
* ``G`` is the RNE torque at rest.

Shapes: q is ``(N, n)``; the core adds an axis K of "experiments" per pose so the link transforms
are computed once per pose, ``(N, K, n)``. Python loops run over joints only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .kinematics import frames, link_transforms

if TYPE_CHECKING:
    from .robot import _Params

def _rot(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R @ v`` in component-first layout: R (3, 3, N, 1), v (3, N, K) -> (3, N, K).

    Three broadcast multiply-adds over contiguous (N, K) planes: for 3×3 blocks this is several
    times faster than einsum or stacked matmul, and it is the hot spot of the RNE core.
    """
    return R[:, 0] * v[0] + R[:, 1] * v[1] + R[:, 2] * v[2]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the first (component) axis, broadcasting the rest."""
    # np.array of the unpacked components: np.stack's checks cost more than the arithmetic on
    # the small batches of a simulation step (same values)
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _inertia_times(I: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``I @ w`` for a 3×3 ``I`` and w (3, N, K): ``np.tensordot(I, w, axes=1)`` without its
    axis bookkeeping (the same ``np.dot`` call, so the same values)."""
    return np.dot(I, w.reshape(3, -1)).reshape(w.shape)


def _plus_z(v: np.ndarray, s) -> np.ndarray:
    """v + (0, 0, s)."""
    return np.array([v[0], v[1], v[2] + s])


def _cross_z(w: np.ndarray, s) -> np.ndarray:
    """w × (0, 0, s)."""
    a = w[1] * s
    return np.array([a, -w[0] * s, np.zeros_like(a)])


def _forward(p: _Params, Rt: np.ndarray, pstar: np.ndarray, qd, qdd, vd0) -> tuple:
    """Outward recursion: COM force F_i and moment N_i of each link in frame i, (3, N, K) each."""
    _, N, K = qdd.shape
    w = np.zeros((3, N, K))
    wd = np.zeros((3, N, K))
    vd = np.broadcast_to(np.asarray(vd0, dtype=float)[:, None, None], (3, N, K))
    F, Nm = [], []
    for i in range(p.n):
        R_t, ps = Rt[..., i, None], pstar[:, :, i, None]
        if p.R[i]:
            wd = _plus_z(wd, qdd[i]) if qd is None else _plus_z(wd, qdd[i]) + _cross_z(w, qd[i])
            wd = _rot(R_t, wd)
            w = _rot(R_t, w if qd is None else _plus_z(w, qd[i]))
            vd = _cross(wd, ps) + _rot(R_t, vd)
        else:
            w, wd = _rot(R_t, w), _rot(R_t, wd)
            vd = _rot(R_t, _plus_z(vd, qdd[i])) + _cross(wd, ps)
            if qd is not None:
                vd = vd + 2.0 * _cross(w, _rot(R_t, _plus_z(np.zeros_like(w), qd[i])))
        if qd is not None:
            vd = vd + _cross(w, _cross(w, ps))
        r = p.com[i][:, None, None]
        vc = vd + _cross(wd, r)
        Iw = _inertia_times(p.inertia[i], wd)
        if qd is not None:
            vc = vc + _cross(w, _cross(w, r))
            Iw = Iw + _cross(w, _inertia_times(p.inertia[i], w))
        F.append(p.mass[i] * vc)
        Nm.append(Iw)
    return F, Nm


def rne_core(p: _Params, q: np.ndarray, qd: np.ndarray | None, qdd: np.ndarray, vd0) -> np.ndarray:
    """Joint forces (N, K, n) for poses q (N, n) and K motions (qd, qdd) of shape (N, K, n).

    ``qd = None`` means zero velocity (skips the velocity terms). ``vd0`` is the base
    acceleration, ``−gravity`` (3,). Internally vectors are stored component-first, (3, N, K).
    """
    A = link_transforms(p, q)
    # transposes rather than np.moveaxis (the same views, without its argument normalisation)
    Rm = np.ascontiguousarray(A[..., :3, :3].transpose(2, 3, 0, 1))  # (3, 3, N, n)
    Rt = np.ascontiguousarray(np.swapaxes(Rm, 0, 1))
    d = p.R * p.d_dh + p.T * (q + p.offset)
    pstar = np.stack([np.broadcast_to(p.a, d.shape), d * np.sin(p.alpha), d * np.cos(p.alpha)])
    qdd_c = qdd.transpose(2, 0, 1)  # (n, N, K)
    qd_c = None if qd is None else qd.transpose(2, 0, 1)
    F, Nm = _forward(p, Rt, pstar, qd_c, qdd_c, vd0)
    N, K = qdd.shape[:2]
    f = np.zeros((3, N, K))
    nn = np.zeros((3, N, K))
    tau = np.empty((N, K, p.n))
    for i in range(p.n - 1, -1, -1):
        ps = pstar[:, :, i, None]
        if i < p.n - 1:
            R_next = Rm[..., i + 1, None]
            f = _rot(R_next, f)  # force from link i+1, now in frame i
            nn = _rot(R_next, nn) + _cross(ps, f)
        nn = nn + _cross(ps + p.com[i][:, None, None], F[i]) + Nm[i]
        f = f + F[i]
        _, sa, ca = p.axis_in_frame[i]  # z_{i-1} in frame i: (0, sin α, cos α)
        gen = nn if p.R[i] else f
        tau[..., i] = sa * gen[1] + ca * gen[2] + p.motor[i] * qdd_c[i]
    return tau


def rne(p: _Params, q, qd, qdd, gravity: np.ndarray) -> np.ndarray:
    """Inverse dynamics τ (N, n) for states (N, n) with gravity vector ``gravity``."""
    return rne_core(p, q, qd[:, None, :], qdd[:, None, :], -gravity)[:, 0, :]


def inertia(p: _Params, q: np.ndarray) -> np.ndarray:
    """Joint-space inertia M(q), (N, n, n): column k is the RNE torque for q̈ = e_k."""
    N = q.shape[0]
    qdd = np.broadcast_to(np.eye(p.n), (N, p.n, p.n))
    tau = rne_core(p, q, None, qdd, np.zeros(3))
    M = np.swapaxes(tau, 1, 2)
    return 0.5 * (M + np.swapaxes(M, 1, 2))  # exact symmetry; the asymmetry is rounding only


def _velocity_basis(n: int) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Unit velocities e_i (first n rows) and e_i + e_j for i < j (pairs in lexicographic order)."""
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    V = np.zeros((n + len(pairs), n))
    V[np.arange(n), np.arange(n)] = 1.0
    for k, (i, j) in enumerate(pairs):
        V[n + k, [i, j]] = 1.0
    return V, pairs


def christoffel(p: _Params, q: np.ndarray) -> np.ndarray:
    """Christoffel symbols Γ (N, n, n, n), symmetric in (i, j): h_k = Σ_ij Γ[i, j, k] q̇_i q̇_j."""
    N, n = q.shape
    V, pairs = _velocity_basis(n)
    K = V.shape[0]
    qd = np.broadcast_to(V, (N, K, n))
    h = rne_core(p, q, qd, np.zeros((N, K, n)), np.zeros(3))
    G = np.zeros((N, n, n, n))
    G[:, np.arange(n), np.arange(n), :] = h[:, :n, :]
    for k, (i, j) in enumerate(pairs):
        # polarisation of the quadratic form: h(e_i + e_j) = h(e_i) + h(e_j) + 2 Γ_ij
        G[:, i, j, :] = G[:, j, i, :] = 0.5 * (h[:, n + k] - h[:, i] - h[:, j])
    return G


def coriolis(p: _Params, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Christoffel-form Coriolis matrix, C[k, j] = Σ_i Γ[i, j, k] q̇_i, (N, n, n)."""
    return np.einsum("nijk,ni->nkj", christoffel(p, q), qd)


def gravity_torque(p: _Params, q: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """Gravity torque G(q), (N, n): the RNE torque at rest."""
    N, n = q.shape
    zero = np.zeros((N, 1, n))
    return rne_core(p, q, None, zero, -gravity)[:, 0, :]


def equation_terms(p: _Params, q: np.ndarray, gravity: np.ndarray) -> tuple:
    """Thesis Eq. 26 split (M, B, Cc, G): B (N, n, n(n−1)/2) multiplies (q̇_i q̇_j)_{i<j}."""
    n = p.n
    Gam = christoffel(p, q)
    iu, ju = np.triu_indices(n, k=1)
    B = 2.0 * np.moveaxis(Gam[:, iu, ju, :], 1, 2)
    Cc = np.moveaxis(Gam[:, np.arange(n), np.arange(n), :], 1, 2)
    return inertia(p, q), B, Cc, gravity_torque(p, q, gravity)


def potential_energy(p: _Params, q: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """Gravitational potential −Σ m_i gᵀ p_c,i(q) from forward kinematics, (N,)."""
    T = frames(p, q)[:, 1:]
    pc = T[..., :3, 3] + np.einsum("nlij,lj->nli", T[..., :3, :3], p.com)
    return -np.einsum("l,nli,i->n", p.mass, pc, gravity)
