"""Additive stable/antistable decomposition ``G = G_s + G_u`` of a state-space model.

The state matrix is brought to ordered real Schur form (the chosen modes first) and the coupling
block is removed with a Sylvester equation, so that ``A = blkdiag(A_s, A_u)`` in the new state.
The modes of ``A_u`` are the original eigenvalues up to the rounding of the Schur reordering.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..errors import DimensionError, InvalidOptionError, SolverError
from ._common import Realization

__all__ = [
    "Split",
    "additive_split",
    "alpha_test",
    "check_boundary",
    "offset_test",
    "radius_offset_test",
    "radius_test",
    "stability_test",
]


@dataclass(frozen=True)
class Split:
    """``first`` holds the selected modes and ``D``; ``second`` the rest (strictly proper)."""

    first: Realization
    second: Realization


def offset_test(offset: float) -> Callable[[float, float], bool]:
    """Stability test with a margin (MATLAB's ``stabsep`` convention).

    A pole ``p`` counts as stable when ``Re p < -offset · max(1, |p|)``; poles on or near the
    imaginary axis (integrators, near-integrators below the margin) count as unstable and are kept.
    """

    def stable(re: float, im: float) -> bool:
        return bool(re < -offset * max(1.0, float(np.hypot(re, im))))

    return stable


def alpha_test(alpha: float) -> Callable[[float, float], bool]:
    """Stability test with an absolute boundary (SLICOT AB09MD/AB09ND ``ALPHA``): a pole ``p``
    counts as stable when ``Re p < alpha``."""

    def stable(re: float, im: float) -> bool:
        return bool(re < alpha)

    return stable


def radius_offset_test(offset: float) -> Callable[[float, float], bool]:
    """Discrete-time stability test with a margin: ``|p| < 1 − offset`` (unit circle poles and
    those within ``offset`` of it count as unstable and are kept)."""

    def stable(re: float, im: float) -> bool:
        return bool(np.hypot(re, im) < 1.0 - offset)

    return stable


def radius_test(alpha: float) -> Callable[[float, float], bool]:
    """Discrete-time absolute boundary (SLICOT AB09MD/AB09ND ``ALPHA`` with ``DICO = 'D'``):
    ``|p| < alpha``."""

    def stable(re: float, im: float) -> bool:
        return bool(np.hypot(re, im) < alpha)

    return stable


def check_boundary(func: str, offset: float | None, alpha: float | None,
                   *, discrete: bool = False) -> None:
    """The stable/unstable boundary: a relative ``offset`` >= 0 or an absolute ``alpha`` <= 0;
    discrete time: ``0 <= offset < 1`` or ``0 <= alpha <= 1`` (a radius)."""
    if discrete:
        _check_radius(func, offset, alpha)
        return
    if offset is not None and alpha is not None:
        raise InvalidOptionError(
            f"{func}: give the stability boundary either as offset (relative) or as alpha "
            f"(absolute, MATLAB/SLICOT), not both; got offset={offset!r}, alpha={alpha!r}"
        )
    if offset is not None and not (math.isfinite(offset) and offset >= 0):
        raise DimensionError(f"{func}: offset must be finite and >= 0, got {offset!r}")
    if alpha is not None and not (math.isfinite(alpha) and alpha <= 0):
        raise DimensionError(
            f"{func}: alpha must be finite and <= 0 (modes with Re p < alpha are reduced, and "
            f"they must be stable); got {alpha!r}"
        )


def _check_radius(func: str, offset: float | None, alpha: float | None) -> None:
    if offset is not None and alpha is not None:
        raise InvalidOptionError(
            f"{func}: give the stability boundary either as offset (relative) or as alpha "
            f"(absolute, MATLAB/SLICOT), not both; got offset={offset!r}, alpha={alpha!r}"
        )
    if offset is not None and not (math.isfinite(offset) and 0 <= offset < 1):
        raise DimensionError(
            f"{func}: for a discrete-time system offset must be in [0, 1) (modes with "
            f"|p| < 1 - offset are reduced); got {offset!r}"
        )
    if alpha is not None and not (math.isfinite(alpha) and 0 <= alpha <= 1):
        raise DimensionError(
            f"{func}: for a discrete-time system alpha is a radius in [0, 1] (modes with "
            f"|p| < alpha are reduced, and they must be stable); got {alpha!r}"
        )


def stability_test(offset: float | None, alpha: float | None,
                   *, discrete: bool = False) -> Callable[[float, float], bool]:
    """The split's test: the absolute ``alpha`` when given, else the relative ``offset``
    (default 1e-8); both must have been checked (:func:`check_boundary`). ``discrete``: the
    same on the pole's radius (``|p| < alpha``, ``|p| < 1 − offset``)."""
    if discrete:
        if alpha is not None:
            return radius_test(alpha)
        return radius_offset_test(1e-8 if offset is None else offset)
    if alpha is not None:
        return alpha_test(alpha)
    return offset_test(1e-8 if offset is None else offset)


def additive_split(sys: Realization, select: Callable[[float, float], bool]) -> Split:
    """Split ``sys`` into the modes where ``select(re, im)`` holds and the others.

    Raises
    ------
    SolverError
        If the two mode sets are too close for the Sylvester equation (non-finite coupling).
    """
    n = sys.n
    if n == 0:
        empty = Realization(np.zeros((0, 0)), sys.B[:0], sys.C[:, :0], np.zeros_like(sys.D))
        return Split(Realization(sys.A, sys.B, sys.C, sys.D), empty)
    T, Z, k = sla.schur(sys.A, output="real", sort=select)
    T11, T12, T22 = T[:k, :k], T[:k, k:], T[k:, k:]
    # T11 X - X T22 = -T12 makes [[I, X], [0, I]] block-diagonalise T.
    X = sla.solve_sylvester(T11, -T22, -T12) if 0 < k < n else np.zeros((k, n - k))
    if not np.all(np.isfinite(X)):
        raise SolverError(
            "additive_split: the stable and unstable modes are too close to separate "
            "(Sylvester equation singular); change `offset` so that they fall apart"
        )
    Bz = Z.T @ sys.B
    Cz = sys.C @ Z
    B1 = Bz[:k] - X @ Bz[k:]
    C2 = Cz[:, k:] + Cz[:, :k] @ X
    first = Realization(T11, B1, Cz[:, :k], sys.D)
    second = Realization(T22, Bz[k:], C2, np.zeros_like(sys.D))
    return Split(first, second)
