"""Explicit vertex controllers from (R, S): Gahinet & Apkarian (1994), Gahinet (1996).

With ``R, S`` fixed, the synthesis LMI is affine in the *transformed* controller data
``Ω̂ = [[Â, B̂], [Ĉ, D̂]]`` (Scherer, Gahinet & Chilali 1997, with ``X = R``, ``Y = S``)::

    Ψ_i + Γ Ω̂_i Λ + (Γ Ω̂_i Λ)ᵀ < 0,

    Ψ_i = [[A R + R Aᵀ, A,        B1,    R C1ᵀ],      Γ = [[0, B2 ],   Λ = [[I, 0,  0,   0],
           [Aᵀ,         Aᵀ S + S A, S B1, C1ᵀ ],           [I, 0  ],        [0, C2, D21, 0]]
           [B1ᵀ,        B1ᵀ S,    -γI,   D11ᵀ],           [0, 0  ],
           [C1 R,       C1,       D11,   -γI ]]           [0, D12]]

whose projections on the null spaces of Γᵀ and Λ are the R and S LMIs the SDP has just solved.
So this "basic LMI" is as well conditioned as the synthesis LMIs themselves; the closed-loop form
(Lyapunov matrix ``Xcl`` fixed, inverse of R inside) is not, and that is where the reconstruction
used to fail on plants with slow weight poles. The basic LMI has the closed-form solution
(Skelton, Iwasaki & Grigoriadis 1998, Thm 2.3.12, with ``R⁻¹ = ρI``)::

    Ω̂ = −ρ Γᵀ Φ Λᵀ (Λ Φ Λᵀ)⁻¹,   Φ = (ρ Γ Γᵀ − Ψ)⁻¹ > 0,

for any ρ making ``Φ`` positive definite; ρ is scanned on a grid scaled to ``‖Ψ‖ / ‖Γ‖²`` and the
least-norm Ω̂ whose LMI holds in floating point is kept. The controller follows by the change of
variables with ``M Nᵀ = I − R S`` (balanced factors of its SVD)::

    D_K = D̂,  C_K = (Ĉ − D_K C2 R) M⁻ᵀ,  B_K = N⁻¹ (B̂ − S B2 D_K),
    A_K = N⁻¹ (Â − N B_K C2 R − S B2 C_K Mᵀ − S (A + B2 D_K C2) R) M⁻ᵀ,

affine in ``(Â, A)`` for fixed R, S, M, N, so interpolating the Ω̂_i interpolates the Ω_i: the
polytopic (Apkarian-Gahinet) scheme is kept. The closed-loop Lyapunov matrix in these controller
coordinates is ``[[S, N], [Nᵀ, Nᵀ (S − R⁻¹)⁻¹ N]]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..plant import Partition

__all__ = ["ExplicitControllers", "explicit_controllers"]

# ρ grid (relative to ‖Ψ‖/‖Γ‖²): wide, since the smallest admissible ρ scales with the inverse
# of the LMI margin, and cheap (one (n+m)-sized inverse per point).
_RHO = np.logspace(-3, 15, 37)
# The basic LMI's largest eigenvalue must be below -_MARGIN × its largest entry to accept Ω̂.
_MARGIN = 1e-12
# Entries of Ω̂ below this fraction of its largest are rounding noise of the closed form (a D_K
# that is zero in exact arithmetic comes out ~1e-16 relative); they are set to zero, since such
# specks become 1e-10 couplings in the closed loop that wreck the diagonal balancing of any later
# analysis of it (the SCARA loop's quadratic_hinf SDP stalls on them).
_ROUNDING = 1e-12


@dataclass(frozen=True)
class ExplicitControllers:
    """Vertex controllers Ω_i and the closed-loop Lyapunov matrix that certifies them."""

    omegas: list[np.ndarray]
    Xcl: np.ndarray


def _mT(X: np.ndarray) -> np.ndarray:
    """Transpose of the last two axes (a stack of matrices transposes matrix by matrix)."""
    return np.swapaxes(X, -1, -2)


def _stacked(rows) -> np.ndarray:
    """``np.block`` of 2-D blocks, or of stacks of them with equal leading axes."""
    return np.concatenate([np.concatenate(r, axis=-1) for r in rows], axis=-2)


def _basic(v: Partition, R: np.ndarray, S: np.ndarray, g: float):
    """Ψ, Γ, Λ of the basic LMI; the arrays of ``v``, R and S may carry leading (stack) axes."""
    n, (p1, m1) = v.A.shape[-1], v.D11.shape[-2:]
    m2, p2 = v.B2.shape[-1], v.C2.shape[-2]
    A, B1, C1, D11 = v.A, v.B1, v.C1, v.D11
    lead = np.broadcast_shapes(A.shape[:-2], R.shape[:-2], v.B2.shape[:-2], v.C2.shape[:-2])

    def full(x):
        return np.broadcast_to(x, lead + x.shape[-2:])

    def zeros(r, c):
        return np.zeros((*lead, r, c))

    eye_n = full(np.eye(n))
    Psi = _stacked([
        [A @ R + R @ _mT(A), full(A), full(B1), R @ _mT(C1)],
        [full(_mT(A)), _mT(A) @ S + S @ A, S @ B1, full(_mT(C1))],
        [full(_mT(B1)), _mT(B1) @ S, full(-g * np.eye(m1)), full(_mT(D11))],
        [C1 @ R, full(C1), full(D11), full(-g * np.eye(p1))],
    ])
    Gam = _stacked([
        [zeros(n, n), full(v.B2)],
        [eye_n, zeros(n, m2)],
        [zeros(m1, n + m2)],
        [zeros(p1, n), full(v.D12)],
    ])
    Lam = _stacked([
        [eye_n, zeros(n, n + m1 + p1)],
        [zeros(p2, n), full(v.C2), full(v.D21), zeros(p2, p1)],
    ])
    return (Psi + _mT(Psi)) / 2, Gam, Lam


def _inv_sqrt(P: np.ndarray) -> np.ndarray:
    lam, U = np.linalg.eigh(P)
    return (U / np.sqrt(lam)[..., None, :]) @ _mT(U)


def _balanced(Psi, Gam, Lam, R, S):
    """The basic LMI after the congruence ``W = diag(R^-1/2, S^-1/2, I, I)`` (same Ω̂ solves it).

    R and S span decades (the SCARA loop: 7e-3 .. 7e3); in their own metric every direction of
    the R and S blocks has a margin of its own size, whereas the raw Ψ hides the margin of the
    small-eigenvalue directions below the rounding of its largest entries.
    """
    n = R.shape[-1]
    W = np.broadcast_to(np.eye(Psi.shape[-1]), Psi.shape).copy()
    W[..., :n, :n], W[..., n:2 * n, n:2 * n] = _inv_sqrt(R), _inv_sqrt(S)
    P = _mT(W) @ Psi @ W
    return (P + _mT(P)) / 2, _mT(W) @ Gam, Lam @ W


def _residual(Psi, Gam, Lam, G):
    T = Gam @ G @ Lam
    M = Psi + T + _mT(T)
    return np.linalg.eigvalsh(M)[..., -1] / np.maximum(1.0, np.abs(M).max(axis=(-2, -1)))


def _prepared(v: Partition, R, S, g: float, rate=None):
    """The balanced basic LMI ``(Ψ, Γ, Λ)`` at γ = g, with the rate terms ``diag(−Ṙ, Ṡ)``."""
    Psi, Gam, Lam = _basic(v, R, S, g)
    if rate is not None:
        n = R.shape[-1]
        Psi = Psi.copy()
        Psi[..., :n, :n] -= rate[0]
        Psi[..., n:2 * n, n:2 * n] += rate[1]
    Psi, Gam, Lam = _balanced(Psi, Gam, Lam, R, S)
    return Psi, Gam, Lam, np.abs(Psi).max(axis=(-2, -1)) / _norm_squared(Gam)


def _norm_squared(G: np.ndarray) -> np.ndarray:
    """``‖Γ‖₂²`` matrix by matrix, squared as a Python float (libm's ``pow``) as the scalar form
    always did: numpy squares an array as ``x·x``, which differs from ``pow`` in the last bit at
    some points, and the ρ scale must not depend on how many points are solved together."""
    out = np.empty(G.shape[:-2])
    for i in np.ndindex(G.shape[:-2]):
        out[i] = float(np.linalg.norm(G[i], 2)) ** 2
    return out


def _cholesky(H: np.ndarray):
    """Cholesky factors of a stack and which of them exist (identity where one does not)."""
    try:
        return np.linalg.cholesky(H), np.ones(H.shape[:-2], dtype=bool)
    except np.linalg.LinAlgError:
        if H.ndim == 2:
            return np.eye(H.shape[-1]), np.zeros((), dtype=bool)
    L, ok = np.empty_like(H), np.ones(H.shape[:-2], dtype=bool)
    for i in np.ndindex(H.shape[:-2]):
        try:
            L[i] = np.linalg.cholesky(H[i])
        except np.linalg.LinAlgError:
            L[i], ok[i] = np.eye(H.shape[-1]), False
    return L, ok


def _lstsq(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``lstsq(A, B)`` matrix by matrix (numpy's lstsq takes no stacks)."""
    if A.ndim == 2:
        return np.linalg.lstsq(A, B, rcond=None)[0]
    out = np.empty((*A.shape[:-2], A.shape[-1], B.shape[-1]))
    for i in np.ndindex(A.shape[:-2]):
        out[i] = np.linalg.lstsq(A[i], B[i], rcond=None)[0]
    return out


def _attempt(Psi, Gam, Lam, rho):
    """The closed-form Ω̂ at ``rho`` and whether its basic LMI holds in floating point.

    Works on one LMI or a stack (leading axes, ``rho`` one per LMI); ``ok`` is False where
    ``Φ`` is not positive definite (ρ too small), Ω̂ is not finite or its LMI fails.
    """
    rho = np.asarray(rho, dtype=float)
    H = rho[..., None, None] * (Gam @ _mT(Gam)) - Psi
    L, ok = _cholesky((H + _mT(H)) / 2)
    if not np.any(ok):
        return None, ok
    # Φ = H⁻¹ through its Cholesky factor: Λ Φ Λᵀ = Fᵀ F, Γᵀ Φ Λᵀ = Eᵀ F
    F = np.linalg.solve(L, _mT(Lam))
    E = np.linalg.solve(L, Gam)
    G = -rho[..., None, None] * _mT(_lstsq(_mT(F) @ F, _mT(F) @ E))
    finite = np.all(np.isfinite(G), axis=(-2, -1))
    ok = ok & finite
    res = _residual(Psi, Gam, Lam, np.where(finite[..., None, None], G, 0.0))
    return G, ok & ~(res > -_MARGIN)


def _rounded(G: np.ndarray) -> np.ndarray:
    """Ω̂ with its rounding specks (below ``_ROUNDING`` of its largest entry) set to zero."""
    G = G.copy()
    G[np.abs(G) < _ROUNDING * np.abs(G).max(axis=(-2, -1), keepdims=True)] = 0.0
    return G


def _transformed(v: Partition, R, S, g: float, rate=None, rho_hint=None):
    """Least-norm Ω̂ over the ρ grid whose basic LMI holds in floating point, or None.

    ``rate = (Ṙ, Ṡ)`` adds the Lyapunov derivative terms ``diag(−Ṙ, Ṡ)`` of a rate-bounded
    design (:mod:`.rate_bounded`); ``rho_hint`` (relative ρ) is tried first and, if it works,
    used alone (one factorisation instead of the scan: for simulation loops).
    Returns ``(Ω̂, relative ρ)`` or ``(None, None)``.
    """
    Psi, Gam, Lam, scale = _prepared(v, R, S, g, rate)
    best, best_norm, best_rho = None, np.inf, None
    grid = _RHO if rho_hint is None else np.concatenate([[rho_hint], _RHO])
    for k, rel in enumerate(grid):
        G, ok = _attempt(Psi, Gam, Lam, scale * rel)
        if not ok:
            continue
        norm = float(np.linalg.norm(G, 2))
        if norm < best_norm:
            best, best_norm, best_rho = G, norm, float(rel)
        if k == 0 and rho_hint is not None:
            break
    if best is not None:
        best = _rounded(best)
    return best, best_rho


def _transformed_hinted(v: Partition, R, S, g: float, rate, rho: float):
    """:func:`_transformed` with a hint that works, for a stack of points at once.

    Returns ``(Ω̂, ok)``: where ``ok`` holds, Ω̂ is what :func:`_transformed` returns there
    with ``rho_hint=rho`` (the hint tried first and used alone); elsewhere the hint fails and
    the caller scans ρ point by point.
    """
    Psi, Gam, Lam, scale = _prepared(v, R, S, g, rate)
    G, ok = _attempt(Psi, Gam, Lam, scale * rho)
    if G is None:
        return None, ok
    return _rounded(np.where(ok[..., None, None], G, 0.0)), ok


def _factors(R: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``M, N`` with ``M Nᵀ = I − R S``, both with the singular values' square roots (balanced)."""
    U, sig, Vt = np.linalg.svd(np.eye(R.shape[0]) - R @ S)
    root = np.sqrt(sig)
    return U * root[None, :], Vt.T * root[None, :]


def _controller(v: Partition, R, S, M, N, Oh: np.ndarray) -> np.ndarray:
    n = v.A.shape[0]
    Ah, Bh, Ch, Dk = Oh[:n, :n], Oh[:n, n:], Oh[n:, :n], Oh[n:, n:]
    MiT = np.linalg.inv(M).T
    Ck = (Ch - Dk @ v.C2 @ R) @ MiT
    Bk = np.linalg.solve(N, Bh - S @ v.B2 @ Dk)
    Ak = np.linalg.solve(
        N, Ah - N @ Bk @ v.C2 @ R - S @ v.B2 @ Ck @ M.T - S @ (v.A + v.B2 @ Dk @ v.C2) @ R
    ) @ MiT
    return np.block([[Ak, Bk], [Ck, Dk]])


def explicit_controllers(verts: list[Partition], R: np.ndarray, S: np.ndarray,
                         gamma: float) -> ExplicitControllers | None:
    """Vertex controllers at γ by the closed form, or None where the closed form fails.

    None means some vertex has no Ω̂ over the ρ grid meeting its basic LMI in floating point
    (the caller then falls back to an SDP); the Ω_i returned are still to be certified.
    """
    R, S = (R + R.T) / 2, (S + S.T) / 2
    hats = [_transformed(v, R, S, gamma)[0] for v in verts]
    if any(h is None for h in hats):
        return None
    M, N = _factors(R, S)
    E = S - np.linalg.inv(R)
    W = N.T @ np.linalg.solve((E + E.T) / 2, N)
    Xcl = np.block([[S, N], [N.T, (W + W.T) / 2]])
    return ExplicitControllers([_controller(v, R, S, M, N, h) for v, h in
                                zip(verts, hats, strict=True)], Xcl)
