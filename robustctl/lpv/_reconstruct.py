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


def _basic(v: Partition, R: np.ndarray, S: np.ndarray, g: float):
    n, (p1, m1) = v.A.shape[0], v.D11.shape
    m2, p2 = v.B2.shape[1], v.C2.shape[0]
    A, B1, C1 = v.A, v.B1, v.C1
    Psi = np.block([
        [A @ R + R @ A.T, A, B1, R @ C1.T],
        [A.T, A.T @ S + S @ A, S @ B1, C1.T],
        [B1.T, B1.T @ S, -g * np.eye(m1), v.D11.T],
        [C1 @ R, C1, v.D11, -g * np.eye(p1)],
    ])
    Gam = np.block([
        [np.zeros((n, n)), v.B2],
        [np.eye(n), np.zeros((n, m2))],
        [np.zeros((m1, n + m2))],
        [np.zeros((p1, n)), v.D12],
    ])
    Lam = np.block([
        [np.eye(n), np.zeros((n, n + m1 + p1))],
        [np.zeros((p2, n)), v.C2, v.D21, np.zeros((p2, p1))],
    ])
    return (Psi + Psi.T) / 2, Gam, Lam


def _inv_sqrt(P: np.ndarray) -> np.ndarray:
    lam, U = np.linalg.eigh(P)
    return (U / np.sqrt(lam)[None, :]) @ U.T


def _balanced(Psi, Gam, Lam, R, S):
    """The basic LMI after the congruence ``W = diag(R^-1/2, S^-1/2, I, I)`` (same Ω̂ solves it).

    R and S span decades (the SCARA loop: 7e-3 .. 7e3); in their own metric every direction of
    the R and S blocks has a margin of its own size, whereas the raw Ψ hides the margin of the
    small-eigenvalue directions below the rounding of its largest entries.
    """
    n = R.shape[0]
    W = np.eye(Psi.shape[0])
    W[:n, :n], W[n:2 * n, n:2 * n] = _inv_sqrt(R), _inv_sqrt(S)
    P = W.T @ Psi @ W
    return (P + P.T) / 2, W.T @ Gam, Lam @ W


def _residual(Psi, Gam, Lam, G) -> float:
    T = Gam @ G @ Lam
    M = Psi + T + T.T
    return float(np.linalg.eigvalsh(M)[-1]) / max(1.0, float(np.abs(M).max()))


def _transformed(v: Partition, R, S, g: float, rate=None, rho_hint=None):
    """Least-norm Ω̂ over the ρ grid whose basic LMI holds in floating point, or None.

    ``rate = (Ṙ, Ṡ)`` adds the Lyapunov derivative terms ``diag(−Ṙ, Ṡ)`` of a rate-bounded
    design (:mod:`.rate_bounded`); ``rho_hint`` (relative ρ) is tried first and, if it works,
    used alone (one factorisation instead of the scan: for simulation loops).
    Returns ``(Ω̂, relative ρ)`` or ``(None, None)``.
    """
    Psi, Gam, Lam = _basic(v, R, S, g)
    if rate is not None:
        n = R.shape[0]
        Psi = Psi.copy()
        Psi[:n, :n] -= rate[0]
        Psi[n:2 * n, n:2 * n] += rate[1]
    Psi, Gam, Lam = _balanced(Psi, Gam, Lam, R, S)
    scale = float(np.abs(Psi).max()) / float(np.linalg.norm(Gam, 2)) ** 2
    best, best_norm, best_rho = None, np.inf, None
    grid = _RHO if rho_hint is None else np.concatenate([[rho_hint], _RHO])
    for k, rel in enumerate(grid):
        rho = scale * rel
        H = rho * (Gam @ Gam.T) - Psi
        try:
            L = np.linalg.cholesky((H + H.T) / 2)
        except np.linalg.LinAlgError:
            continue  # ρ too small: Φ is not positive definite
        # Φ = H⁻¹ through its Cholesky factor: Λ Φ Λᵀ = Fᵀ F, Γᵀ Φ Λᵀ = Eᵀ F
        F = np.linalg.solve(L, Lam.T)
        E = np.linalg.solve(L, Gam)
        G = -rho * np.linalg.lstsq(F.T @ F, F.T @ E, rcond=None)[0].T
        if not np.all(np.isfinite(G)) or _residual(Psi, Gam, Lam, G) > -_MARGIN:
            continue
        norm = float(np.linalg.norm(G, 2))
        if norm < best_norm:
            best, best_norm, best_rho = G, norm, float(rel)
        if k == 0 and rho_hint is not None:
            break
    if best is not None:
        best[np.abs(best) < _ROUNDING * np.abs(best).max()] = 0.0
    return best, best_rho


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
