"""The bilinear (Tustin) map between discrete and continuous time, on state-space matrices.

``s = a (z − 1) / (z + 1)`` with ``a = 2 / T`` maps the unit disk onto the open left half-plane
and the unit circle onto the imaginary axis (``z = e^{jθ}`` to ``s = j a tan(θ / 2)``), so it
keeps stability, the H-infinity / L-infinity norm, the Hankel singular values (the Gramians of
the balanced form below are equal) and lower LFTs (it is a substitution of the frequency
variable). With ``M = (I + A_d)⁻¹`` (Al-Saggaf & Franklin 1988; Zhou, Doyle & Glover 1996,
§21.2 for the balanced scaling ``√(2a)``):

    A_c = a M (A_d − I),  B_c = √(2a) M B_d,  C_c = √(2a) C_d M,  D_c = D_d − C_d M B_d

and back, with ``N = (a I − A_c)⁻¹``:

    A_d = N (a I + A_c),  B_d = √(2a) N B_c,  C_d = √(2a) C_c N,  D_d = D_c + C_c N B_c.

The map needs ``−1`` not to be a pole of the discrete system (``a`` not a pole of the continuous
one); near it the factors lose accuracy, so the reciprocal condition number is checked.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import SolverError

__all__ = ["to_continuous", "to_continuous_frequency", "to_discrete", "to_discrete_frequency"]

# below this reciprocal condition of I + A_d (or aI − A_c) the map's factors have lost more
# than half the digits: refused rather than silently inaccurate
_RCOND_MIN = float(np.sqrt(np.finfo(float).eps))


def _scale(T: float) -> float:
    if not (math.isfinite(T) and T > 0):
        raise SolverError(f"bilinear map: the sampling time must be finite and > 0, got {T!r}")
    return 2.0 / T


def _solve(M: np.ndarray, rhs: np.ndarray, what: str) -> np.ndarray:
    if M.shape[0] and 1.0 / np.linalg.cond(M, 1) < _RCOND_MIN:
        raise SolverError(
            f"bilinear map: {what} is (nearly) singular (reciprocal condition "
            f"{1.0 / np.linalg.cond(M, 1):.2e}): the system has a pole at or next to the point "
            "the Tustin map sends to infinity; change the sampling time or move that pole")
    return np.linalg.solve(M, rhs)


def to_continuous(A, B, C, D, T: float) -> tuple[np.ndarray, ...]:
    """The continuous-time ``(A_c, B_c, C_c, D_c)`` with ``G_c(a (z−1)/(z+1)) = G_d(z)``."""
    a = _scale(T)
    A, B, C, D = (np.asarray(x, dtype=float) for x in (A, B, C, D))
    n = A.shape[0]
    I = np.eye(n)
    X = _solve(I + A, np.hstack([A - I, B]), "I + A (a pole at z = -1)")
    MA, MB = X[:, :n], X[:, n:]
    CM = _solve((I + A).T, C.T, "I + A (a pole at z = -1)").T
    r = math.sqrt(2.0 * a)
    return a * MA, r * MB, r * CM, D - C @ MB


def to_discrete(A, B, C, D, T: float) -> tuple[np.ndarray, ...]:
    """The discrete-time ``(A_d, B_d, C_d, D_d)`` with ``G_d(z) = G_c(a (z−1)/(z+1))``."""
    a = _scale(T)
    A, B, C, D = (np.asarray(x, dtype=float) for x in (A, B, C, D))
    n = A.shape[0]
    I = np.eye(n)
    what = f"a I - A (a pole at s = 2/T = {a:.6g})"
    X = _solve(a * I - A, np.hstack([a * I + A, B]), what)
    NA, NB = X[:, :n], X[:, n:]
    CN = _solve((a * I - A).T, C.T, what).T
    r = math.sqrt(2.0 * a)
    return NA, r * NB, r * CN, D + C @ NB


def to_continuous_frequency(omega, T: float) -> np.ndarray:
    """``ω_c = (2/T) tan(ω T / 2)``: where the discrete frequency ``ω`` [rad/s] lands."""
    return (2.0 / T) * np.tan(np.asarray(omega, dtype=float) * T / 2.0)


def to_discrete_frequency(omega, T: float) -> np.ndarray:
    """``ω_d = (2/T) arctan(ω T / 2)`` in ``[0, π/T]`` (``inf`` maps to ``π/T``)."""
    return (2.0 / T) * np.arctan(np.asarray(omega, dtype=float) * T / 2.0)
