"""Exact γ-feasibility test of the general H-infinity problem (Riccati conditions, scipy).

After the channel normalisation ``D12 = [0; I]``, ``D21 = [0, I]`` (orthogonal changes of ``w`` and
``z``, invertible ones of ``u`` and ``y``: norms unchanged), an internally stabilising ``K`` with
``‖F_l(P, K)‖∞ < γ`` exists if and only if (Glover & Doyle 1988; Zhou, Doyle & Glover, *Robust
and Optimal Control*, Thm. 17.1 with ``D11 != 0``):

1. ``γ > max(σ̄[D1111, D1112], σ̄[D1111ᵀ, D1121ᵀ])`` (Parrott);
2. the Hamiltonian ``H∞`` has no imaginary-axis eigenvalue and a stabilising solution ``X∞ >= 0``;
3. the same for ``J∞`` and ``Y∞ >= 0``;
4. ``ρ(X∞ Y∞) < γ²``.

``D22`` does not affect feasibility (it is absorbed by ``K ↦ K (I - D22 K)^-1``). SLICOT SB10AD's
fixed-γ mode (``job = 4``) does not decide feasibility: it was seen to return a stabilising
controller at γ = 1e-13 whose closed-loop norm was 0.5, and to refuse γ values that are achievable.
So γ is bisected with this test and SLICOT (SB10FD) builds the controllers (the final one, and
those that cross-check this test's "infeasible" verdicts, :mod:`robustctl.hinf.synthesis`).

Numerics: each Hamiltonian is balanced by a symplectic diagonal similarity before its ordered
Schur form (``_symplectic_balance``), and an eigenvalue counts as imaginary only when its real part
is within its own first-order error bound (``eps ‖H‖ κ(λ)``, ``_off_axis``), not within a fraction
of ``‖H‖``: the inertia tests of ``X∞``, ``Y∞`` and ``ρ(X∞Y∞)`` are done on the balanced solutions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .._balance import balance_matrices
from ..plant import Partition

__all__ = ["RiccatiTest", "gamma_feasible", "normalize"]

_AXIS = 100.0  # |Re λ| below _AXIS times λ's first-order error bound: possibly imaginary ...
_AXIS_ABS = 1e-9  # ... unless |Re λ| > _AXIS_ABS ‖H‖ (balanced H)
_PSD = 1e-9  # relative tolerance on X >= 0, Y >= 0 and rho(XY) < gamma^2


@dataclass(frozen=True)
class _Hamiltonian:
    """The γ-independent parts of ``H∞(γ) = H0 - G R(γ)^-1 top`` (Thm. 17.1)."""

    H0: np.ndarray
    G: np.ndarray
    DtD: np.ndarray
    top: np.ndarray
    m_first: int

    @classmethod
    def build(cls, A, B, C, D, m_first: int) -> _Hamiltonian:
        n = A.shape[0]
        H0 = np.zeros((2 * n, 2 * n))
        H0[:n, :n], H0[n:, :n], H0[n:, n:] = A, -C.T @ C, -A.T
        return cls(H0, np.vstack([B, -C.T @ D]), D.T @ D, np.hstack([D.T @ C, B.T]), m_first)

    def at(self, gamma: float) -> np.ndarray | None:
        R = self.DtD.copy()
        R[np.arange(self.m_first), np.arange(self.m_first)] -= gamma**2
        try:
            return self.H0 - self.G @ np.linalg.solve(R, self.top)
        except np.linalg.LinAlgError:
            return None


@dataclass(frozen=True)
class RiccatiTest:
    """The γ-independent data of the test on a normalized plant (``D12 = [0; I]``,
    ``D21 = [0, I]``, :func:`normalize`): the Parrott bound (condition 1) and the γ-independent
    parts of both Hamiltonians."""

    parrott: float
    ham_x: _Hamiltonian
    ham_y: _Hamiltonian

    @classmethod
    def build(cls, plant: Partition) -> RiccatiTest:
        A, B1, B2, C1, C2, D11 = plant.A, plant.B1, plant.B2, plant.C1, plant.C2, plant.D11
        p1, m1 = D11.shape
        m2, p2 = B2.shape[1], C2.shape[0]
        top, left = D11[: p1 - m2], D11[:, : m1 - p2]
        parrott = max([0.0] + [float(np.linalg.norm(M, 2)) for M in (top, left) if M.size])
        D1dot = np.hstack([D11, np.vstack([np.zeros((p1 - m2, m2)), np.eye(m2)])])
        Ddot1 = np.vstack([D11, np.hstack([np.zeros((p2, m1 - p2)), np.eye(p2)])])
        ham_x = _Hamiltonian.build(A, np.hstack([B1, B2]), C1, D1dot, m1)
        ham_y = _Hamiltonian.build(A.T, np.hstack([C1.T, C2.T]), B1.T, Ddot1.T, p1)
        return cls(parrott, ham_x, ham_y)


def normalize(part: Partition) -> Partition:
    """Scale and rotate the channels so that ``D12 = [0; I]`` and ``D21 = [0, I]`` (needs A2).

    The states are balanced too (TB01ID): plants with widely spread time constants need it for
    the sign tests. ``D22`` is dropped (zero): it does not affect feasibility.
    """
    m2, p2 = part.B2.shape[1], part.C2.shape[0]
    U, s, Vt = np.linalg.svd(part.D12)
    theta = np.vstack([U[:, m2:].T, U[:, :m2].T])  # rotates z: theta @ D12 = [0; diag(s) Vt]
    u_map = Vt.T / s  # u = u_map @ u_new
    U2, s2, Vt2 = np.linalg.svd(part.D21)
    psi = np.hstack([Vt2[p2:].T, Vt2[:p2].T])  # rotates w: D21 @ psi = [0, U2 diag(s2)]
    y_map = (U2 / s2).T  # y_new = y_map @ y
    A, B, C = balance_matrices(part.A, np.hstack([part.B1 @ psi, part.B2 @ u_map]),
                               np.vstack([theta @ part.C1, y_map @ part.C2]))
    m1, p1 = part.B1.shape[1], part.C1.shape[0]
    D12 = np.vstack([np.zeros((p1 - m2, m2)), np.eye(m2)])
    D21 = np.hstack([np.zeros((p2, m1 - p2)), np.eye(p2)])
    return Partition(A, B[:, :m1], B[:, m1:], C[:p1], C[p1:], theta @ part.D11 @ psi, D12, D21,
                     np.zeros((p2, m2)))


def _symplectic_balance(H: np.ndarray) -> np.ndarray:
    """``d`` (powers of 2) such that ``T⁻¹ H T``, ``T = diag(d, 1/d)``, is balanced and Hamiltonian.

    LAPACK's balancing (GEBAL, no permutations) of ``|H|``, its two halves averaged in the log
    so that the similarity stays symplectic (as in scipy's ``solve_continuous_are``). A
    cheap-control plant (``D12 = 0.01``) scaled to ``D12 = I`` has ``‖B2 B2ᵀ‖ ~ 1e6 ‖A‖``: the
    balanced Hamiltonian's norm is ``~‖A‖`` again, and its small eigenvalues' error bounds shrink
    accordingly.
    """
    n = H.shape[0] // 2
    M = np.abs(H)
    np.fill_diagonal(M, 0.0)
    # GEBAL can return non-finite scalings (and scipy warn while casting its permutation) on
    # entries spread over ~20 decades, as on the Tustin image of an S-only discrete plant: the
    # Hamiltonian is then used unbalanced (any d gives the same eigenvalues)
    with np.errstate(invalid="ignore", over="ignore"):
        _, (sca, _) = sla.matrix_balance(M, permute=False, separate=True)
    if not np.all(np.isfinite(sca) & (sca > 0)):
        return np.ones(n)
    log = np.log2(sca)
    return 2.0 ** np.round((log[:n] - log[n:]) / 2.0)


def _off_axis(T: np.ndarray) -> bool:
    """True when no eigenvalue of the (balanced) quasi-triangular ``T`` may lie on the axis.

    An eigenvalue computed by a backward-stable method is within ``eps ‖T‖ κ(λ)`` of a true one
    (first order; ``κ = 1 / |yᴴx|`` with unit left/right eigenvectors ``y``, ``x``), so ``λ`` is
    off the axis when ``|Re λ| > _AXIS · eps ‖T‖ κ(λ)``. That bound is pessimistic for (nearly)
    triangular ``T`` (e.g. ``[[-2, 1e8], [0, 2]]`` at γ → 0, whose eigenvalues are exact), where
    the former test ``|Re λ| > _AXIS_ABS ‖T‖`` is sharper: ``λ`` is off the axis if either
    holds. The absolute test alone, on the unbalanced Hamiltonian (‖H‖ = 1.1e6), had called the
    D-scale pole at -1e-3 of a SCARA plant an axis eigenvalue and made every γ look infeasible.
    """
    w, vl, vr = sla.eig(T, left=True, right=True)
    gap = np.abs(np.sum(vl.conj() * vr, axis=0))  # 1/κ; eig normalises vl, vr to unit 2-norm
    norm = float(np.linalg.norm(T, 1))
    re = np.abs(w.real)
    return bool(np.all((re * gap > _AXIS * np.finfo(float).eps * norm)
                       | (re > _AXIS_ABS * max(1.0, norm))))


def _ric(H: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Stabilising solution of a Hamiltonian as ``(X', d)``: ``X = D⁻¹ X' D⁻¹``, ``D = diag(d)``.

    ``None`` when an eigenvalue may be on the imaginary axis or ``X1`` is singular. ``X'`` is the
    solution of the symplectically balanced Hamiltonian (:func:`_symplectic_balance`); its
    inertia is that of ``X``.
    """
    n = H.shape[0] // 2
    d = _symplectic_balance(H)
    t = np.concatenate([1.0 / d, d])
    Hb = H * t[:, None] / t[None, :]  # T⁻¹ H T with T = diag(d, 1/d): X' = D X D
    try:
        T, Z, sdim = sla.schur(Hb, sort="lhp")
    except np.linalg.LinAlgError:  # reordering failed: eigenvalues too close to the axis
        return None
    if sdim != n or not _off_axis(T):
        return None
    X1, X2 = Z[:n, :n], Z[n:, :n]
    if np.linalg.cond(X1) > 1e12:
        return None
    X = np.linalg.solve(X1.T, X2.T).T
    return 0.5 * (X + X.T), d


def _psd(X: np.ndarray) -> bool:
    w = np.linalg.eigvalsh(X) if X.size else np.zeros(1)
    return bool(w.min() >= -_PSD * max(1.0, float(np.abs(w).max())))


def gamma_feasible(plant: RiccatiTest, gamma: float) -> bool:
    """True when some internally stabilising controller achieves ``‖F_l(P, K)‖∞ < gamma``."""
    if gamma <= plant.parrott * (1.0 + 1e-12):
        return False
    H, J = plant.ham_x.at(gamma), plant.ham_y.at(gamma)
    if H is None or J is None:
        return False
    x = _ric(H)
    if x is None or not _psd(x[0]):
        return False
    y = _ric(J)
    if y is None or not _psd(y[0]):
        return False
    if not x[0].size:
        return True
    # XY = Dx⁻¹ X' Dx⁻¹ Dy⁻¹ Y' Dy⁻¹ is similar to X' S Y' S with S = (Dx Dy)⁻¹
    s = 1.0 / (x[1] * y[1])
    rho = float(np.max(np.abs(np.linalg.eigvals(x[0] @ (s[:, None] * y[0] * s[None, :])))))
    return rho < gamma**2 * (1.0 - _PSD)
