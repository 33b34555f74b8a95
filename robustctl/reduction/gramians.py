"""Hankel singular values and square-root balancing of the stable part of a model.

Cholesky factors of the Gramians come straight from Hammarling's method (SLICOT SB03OD), so the
small Hankel singular values are not lost to the squaring of an explicit Gramian product.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .._backends import require
from .._threads import single_blas_thread
from ..errors import SolverError
from ..stability import pole_stability
from ._common import Realization, as_system
from ._split import additive_split, check_boundary, stability_test

__all__ = ["hankel_singular_values"]


@dataclass(frozen=True)
class Balanced:
    """Balanced realization of order ``sys.n`` and the Hankel singular values of the input model."""

    sys: Realization
    hsv: np.ndarray  # all of them, including those below the minimality threshold
    n_minimal: int


def _check_stable(A: np.ndarray, discrete: bool = False) -> None:
    verdict = pole_stability(A, discrete=discrete)
    if not verdict.stable:
        raise SolverError(
            "Gramian factor requested for a realization that is not stable "
            f"({verdict.describe()}); Gramians exist only for stable systems: split off the "
            "unstable part first (the reduction routines do this with `offset`)"
        )


def _lyap_factor(A: np.ndarray, F: np.ndarray, trans: str, *, checked: bool = False,
                 discrete: bool = False) -> np.ndarray:
    """Triangular ``U`` with ``X = U U'`` (trans 'T', F is n×m) or ``X = U'U`` ('N', F m×n).

    ``discrete``: the Gramian of the Stein equation ``A X A' − X + F F' = 0`` (SB03OD
    ``DICO = 'D'``) instead of the Lyapunov equation ``A X + X A' + F F' = 0``.

    ``A`` must be stable: the Gramian of a realization with a pole on or right of the imaginary
    axis (on or outside the unit circle) does not exist. That is checked here, from the poles
    with their rounding bands (:mod:`robustctl.stability`), before SLICOT is called, so that
    an unstable input is an error with a reason and never a factor computed past SB03OD's warning.
    """
    slycot = require("slycot", "Gramian Cholesky factors (SB03OD)")
    n = A.shape[0]
    m = F.shape[1] if trans == "T" else F.shape[0]
    if n == 0 or m == 0:
        return np.zeros((n, n))
    if not checked:
        _check_stable(A, discrete)
    # SB03OD wants op(F) with at most n rows; an R factor has the same product F'F (or F F').
    if m > n:
        R = np.linalg.qr(F.T if trans == "T" else F, mode="r")
        F, m = (R.T if trans == "T" else R), n
    work = np.zeros((n, n), order="F")  # the routine works in place in an n×n array
    if trans == "T":
        work[:, :m] = F
    else:
        work[:m] = F
    try:
        with warnings.catch_warnings():
            # SB03OD reports "A not stable" or "nearly singular" as a warning and returns a
            # factor anyway: with the warning raised here, such a factor is never used.
            warnings.simplefilter("error", slycot.exceptions.SlycotResultWarning)
            U, scale, _ = slycot.sb03od(
                n, m, A.copy(), np.zeros((n, n)), work, dico="D" if discrete else "C", trans=trans
            )
    except Exception as exc:  # slycot raises its own SlycotError subclasses
        raise SolverError(f"SLICOT SB03OD (Lyapunov Cholesky factor) failed: {exc}") from exc
    return np.triu(U[:n, :n]) / scale


def gramian_factors(sys: Realization, *, discrete: bool = False
                    ) -> tuple[np.ndarray, np.ndarray]:
    """``(Lc, Lo)`` with controllability Gramian ``P = Lc Lc'`` and observability ``Q = Lo' Lo``
    (``discrete``: the discrete-time Gramians, solutions of Stein equations)."""
    if sys.n:
        _check_stable(sys.A, discrete)  # once for both factors
    return (_lyap_factor(sys.A, sys.B, "T", checked=True, discrete=discrete),
            _lyap_factor(sys.A, sys.C, "N", checked=True, discrete=discrete))


def stable_hsv(sys: Realization, *, discrete: bool = False) -> np.ndarray:
    """Hankel singular values of a stable realization, decreasing."""
    if sys.n == 0:
        return np.zeros(0)
    with single_blas_thread():
        Lc, Lo = gramian_factors(sys, discrete=discrete)
        return np.linalg.svd(Lo @ Lc, compute_uv=False)


def balance(sys: Realization, *, max_order: int, tol: float | None = None,
            discrete: bool = False) -> Balanced:
    """Square-root balanced truncation of a stable realization to ``min(max_order, n_minimal)``.

    ``discrete``: balanced with the discrete-time Gramians. ``n_minimal`` counts the Hankel
    singular values above ``tol·σ1`` (default ``n·eps``): the others belong to (numerically)
    uncontrollable or unobservable modes and are always removed.
    """
    n = sys.n
    if n == 0:
        return Balanced(sys, np.zeros(0), 0)
    with single_blas_thread():
        Lc, Lo = gramian_factors(sys, discrete=discrete)
        W, s, Vt = np.linalg.svd(Lo @ Lc)
    rel = n * np.finfo(float).eps if tol is None else tol
    n_min = int(np.count_nonzero(s > rel * s[0])) if s[0] > 0 else 0
    r = min(max_order, n_min)
    scale = 1.0 / np.sqrt(s[:r])
    Tl = scale[:, None] * (W[:, :r].T @ Lo)
    Tr = (Lc @ Vt[:r].T) * scale[None, :]
    red = Realization(Tl @ sys.A @ Tr, Tl @ sys.B, sys.C @ Tr, sys.D.copy())
    return Balanced(red, s, n_min)


def hankel_singular_values(
    sys, *, offset: float | None = None, alpha: float | None = None
) -> np.ndarray:
    """Hankel singular values of a continuous- or discrete-time system.

    Modes that are unstable or marginally stable (``Re p >= -offset·max(1, |p|)``, or
    ``Re p >= alpha`` with the absolute boundary; in discrete time ``|p| >= 1 − offset`` or
    ``|p| >= alpha``) are split off first and reported as ``inf``, as
    MATLAB's ``hsvd`` does; the finite values are those of the
    stable part, in decreasing order. A non-minimal stable part gives (numerically) zero values.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        Continuous- or discrete-time system with finite data.
    offset : float, optional
        Relative stability margin of the stable/unstable split (keyword-only; default 1e-8;
        discrete time: in ``[0, 1)``).
    alpha : float, optional
        Absolute stability boundary ``<= 0`` instead (MATLAB/SLICOT ``ALPHA``): modes with
        ``Re p < alpha`` count as stable; discrete time: a radius in ``[0, 1]``, modes with
        ``|p| < alpha`` count as stable. Give ``offset`` or ``alpha``, not both.

    Returns
    -------
    numpy.ndarray
        ``n`` values: ``inf`` for each unstable mode, then the stable part's ``σ_1 >= σ_2 >= …``.

    Raises
    ------
    DimensionError
        If ``sys`` is not a system, or has non-finite data; ``offset`` or ``alpha`` out of
        range.
    InvalidOptionError
        If both ``offset`` and ``alpha`` are given.

    Examples
    --------
    >>> import control as ct
    >>> G = ct.ss([[1.0, -2.0], [3.0, -4.0]], [[5.0], [7.0]], [[6.0, 8.0]], [[9.0]])
    >>> hankel_singular_values(G).round(5)
    array([24.42686,  0.57314])
    >>> hankel_singular_values(ct.tf([1.0], [1.0, 0.0]))  # an integrator is kept, not balanced
    array([inf])
    >>> # 1/(z - a): Gramians P = Q = 1/(1 - a²), so σ = 1/(1 - a²) = 4/3 for a = 0.5
    >>> hankel_singular_values(ct.ss(0.5, 1.0, 1.0, 0.0, 0.1)).round(6)
    array([1.333333])
    """
    real, dt = as_system(sys, "hankel_singular_values")
    discrete = bool(dt)
    check_boundary("hankel_singular_values", offset, alpha, discrete=discrete)
    parts = additive_split(real, stability_test(offset, alpha, discrete=discrete))
    return np.concatenate([np.full(parts.second.n, np.inf),
                           stable_hsv(parts.first, discrete=discrete)])
