"""Rational fitting of a matrix frequency response by vector fitting: :func:`vector_fit`.

Vector fitting (Gustavsen & Semlyen 1999) fits ``H(s) ≈ Σₙ Rₙ/(s − aₙ) + D`` with poles ``aₙ``
common to every element. Each iteration solves one linear least-squares problem for a scaling
function ``σ(s) = 1 + Σₙ c̃ₙ φₙ(s)`` such that ``σ H`` is rational with the current poles; the
zeros of ``σ`` (the eigenvalues of ``A − b c̃ᵀ``) are the next poles, and unstable ones are
reflected into the left half-plane. The last step fits the residues and ``D`` with the poles
fixed. Complex pairs use the real basis ``φ = (sI − A)⁻¹ b`` of the block
``A = [[α, β], [−β, α]], b = (2, 0)``, so every unknown is real and the model is a real
state-space system. The per-element elimination of residues before the σ solve is the
"fast" variant (Deschrijver et al. 2008).

:func:`~robustctl.hinf.loopsyn` uses it to fit a MIMO shaping weight ``W ≈ G⁻¹ Gd``.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from ..errors import DimensionError, SolverError

__all__ = ["VectorFit", "vector_fit"]


@dataclass(frozen=True)
class VectorFit:
    """Outcome of :func:`vector_fit`.

    Attributes
    ----------
    sys : control.StateSpace
        The stable fitted model, ``order`` states per input column.
    poles : ndarray
        The common poles (complex pairs listed once each, with the positive imaginary part).
    error : float
        Largest relative error ``‖H_fit(jω) − H(jω)‖₂ / ‖H(jω)‖₂`` over the data.
    """

    sys: ct.StateSpace
    poles: np.ndarray
    error: float

    def __str__(self) -> str:
        return (f"vector_fit: {self.sys.nstates} states, max relative error "
                f"{self.error:.3g}")


def _blocks(poles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Real-form ``(A, b)`` of the poles (real ones, then each pair once by ``Im > 0``)."""
    n = sum(1 if p.imag == 0 else 2 for p in poles)
    A, b = np.zeros((n, n)), np.zeros(n)
    i = 0
    for p in poles:
        if p.imag == 0:
            A[i, i], b[i] = p.real, 1.0
            i += 1
        else:
            A[i:i + 2, i:i + 2] = [[p.real, p.imag], [-p.imag, p.real]]
            b[i] = 2.0
            i += 2
    return A, b


def _basis(A: np.ndarray, b: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``φ(s_k) = (s_k I − A)⁻¹ b`` for every point, shape ``(K, n)``."""
    n = A.shape[0]
    M = s[:, None, None] * np.eye(n) - A
    return np.linalg.solve(M, np.broadcast_to(b, (s.size, n))[..., None])[..., 0]


def _canonical(eigs: np.ndarray) -> np.ndarray:
    """Stable poles from eigenvalues: unstable reflected, pairs once (``Im > 0``), sorted."""
    scale = max(np.max(np.abs(eigs)), 1.0)
    out = []
    for lam in eigs:
        re, im = -abs(lam.real), lam.imag
        if re == 0.0:
            re = -1e-6 * scale
        if abs(im) <= 1e-9 * scale:
            out.append(complex(re, 0.0))
        elif im > 0:
            out.append(complex(re, im))
    return np.array(sorted(out, key=lambda p: (abs(p), p.imag)))


def _initial_poles(omega: np.ndarray, order: int) -> np.ndarray:
    lo, hi = np.log10(omega[0] if omega[0] > 0 else omega[1]), np.log10(omega[-1])
    pairs = order // 2
    beta = np.logspace(lo, hi, max(pairs, 1))[:pairs]
    poles = [complex(-w / 100.0, w) for w in beta]
    if order % 2:
        poles.insert(0, complex(-10 ** ((lo + hi) / 2), 0.0))
    return np.array(poles)


def _real_rows(X: np.ndarray) -> np.ndarray:
    return np.concatenate([X.real, X.imag], axis=0)


def vector_fit(omega, H, *, order: int, iterations: int = 10) -> VectorFit:
    """A stable real rational model of a matrix frequency response.

    Parameters
    ----------
    omega : array_like
        Frequencies [rad/s], increasing, ``>= 0``, at least ``2·order + 2`` of them.
    H : array_like
        Complex response, shape ``(len(omega), p, m)``.
    order : int
        Number of common poles (``>= 1``); the model has ``order · m`` states.
    iterations : int
        Pole-relocation iterations.

    Returns
    -------
    VectorFit

    Raises
    ------
    DimensionError
        Bad shapes, non-finite data or ``order``/``iterations`` out of range.
    SolverError
        A least-squares step is singular (data that no model of this order explains).

    Examples
    --------
    >>> import control, numpy as np
    >>> G = control.tf([1.0, 3.0], [1.0, 0.4, 4.0])
    >>> w = np.logspace(-1, 2, 60)
    >>> fit = vector_fit(w, G(1j * w).reshape(-1, 1, 1), order=2)
    >>> bool(fit.error < 1e-8)
    True
    """
    omega = np.asarray(omega, dtype=float)
    H = np.asarray(H, dtype=complex)
    if omega.ndim != 1 or H.ndim != 3 or H.shape[0] != omega.size:
        raise DimensionError(f"vector_fit: H must have shape (len(omega), p, m); got {H.shape} "
                             f"for {omega.size} frequencies")
    if not (np.all(np.isfinite(omega)) and np.all(np.isfinite(H))):
        raise DimensionError("vector_fit: omega and H must be finite")
    if np.any(omega < 0) or np.any(np.diff(omega) <= 0):
        raise DimensionError("vector_fit: omega must be increasing and >= 0")
    if not isinstance(order, int | np.integer) or order < 1:
        raise DimensionError(f"vector_fit: order must be a positive integer; got {order!r}")
    if omega.size < 2 * order + 2:
        raise DimensionError(f"vector_fit: {omega.size} frequencies cannot fit {order} poles; "
                             f"give at least {2 * order + 2}")
    if not isinstance(iterations, int | np.integer) or iterations < 0:
        raise DimensionError(f"vector_fit: iterations must be an integer >= 0; got {iterations!r}")
    s = 1j * omega
    K, p, m = H.shape
    # relative weighting: every frequency counts, whatever the response's level there
    weight = 1.0 / np.maximum(np.linalg.norm(H, ord=2, axis=(1, 2)), 1e-300)
    poles = _initial_poles(omega, order)
    for _ in range(iterations):
        A, b = _blocks(poles)
        n = A.shape[0]
        Phi = _basis(A, b, s) * weight[:, None]
        rows, rhs = [], []
        for i in range(p):
            for j in range(m):
                h = H[:, i, j]
                M = _real_rows(np.column_stack([Phi, weight, -h[:, None] * Phi]))
                y = _real_rows(h * weight)
                Q, R = np.linalg.qr(M)
                rows.append(R[n + 1:, n + 1:])
                rhs.append((Q.T @ y)[n + 1:])
        ctil, *_ = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)
        if not np.all(np.isfinite(ctil)):
            raise SolverError("vector_fit: the pole-relocation least squares is singular")
        poles = _canonical(np.linalg.eigvals(A - np.outer(b, ctil)))
    A, b = _blocks(poles)
    n = A.shape[0]
    Phi = _basis(A, b, s)
    M = _real_rows(np.column_stack([Phi, np.ones(K)]) * weight[:, None])
    Y = _real_rows(H.reshape(K, p * m) * weight[:, None])
    X, *_ = np.linalg.lstsq(M, Y, rcond=None)
    if not np.all(np.isfinite(X)):
        raise SolverError("vector_fit: the residue least squares is singular")
    C_el, D = X[:n].reshape(n, p, m), X[n].reshape(p, m)
    Atot = np.kron(np.eye(m), A)
    Btot = np.kron(np.eye(m), b[:, None])
    Ctot = np.hstack([C_el[:, :, j].T for j in range(m)])
    sys = ct.ss(Atot, Btot, Ctot, D)
    fitted = np.einsum("kn,npm->kpm", Phi, C_el) + D
    err = np.linalg.norm(fitted - H, ord=2, axis=(1, 2)) * weight
    return VectorFit(sys=sys, poles=poles, error=float(np.max(err)))
