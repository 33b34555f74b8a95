"""The frequency policy of robustctl: default grids and batched frequency responses.

:func:`log_grid` is the one rule behind every default grid (μ sweeps, D-K iteration, loop metrics,
the peak search of the norms, figures): log-spaced around the magnitudes of a system's poles
(and zeros), widened by a margin of decades; each caller states its parameters where it calls it.
:func:`response_stack` and :func:`system_response` give ``C (sI − A)⁻¹ B + D`` at ``s = jω``
(``z = e^{jω dt}`` in discrete time) as a stack of shape ``(len(omega), p, m)``, frequency first.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ._validate import choice, finite_lti, frequencies
from .errors import DimensionError, InvalidOptionError

__all__ = ["log_grid", "response_stack", "system_response"]


def log_grid(
    magnitudes,
    *,
    margin: float,
    points: int | None = None,
    per_decade: float | None = None,
    min_points: int = 0,
    count: Literal["points", "intervals"] = "points",
    whole_decades: bool = False,
    clamp: tuple[float, float] | None = None,
    tiny: float = 0.0,
    default: tuple[float, float] = (1.0, 1.0),
) -> np.ndarray:
    """Log-spaced frequencies [rad/s] from ``margin`` decades below to above ``magnitudes``.

    Parameters
    ----------
    magnitudes : array_like
        Characteristic frequencies [rad/s], the magnitudes of poles (and zeros); those that are
        not finite or not above ``tiny`` (poles at the origin) are ignored. The caller takes the
        magnitudes: numpy's vectorised ``abs`` of a complex array and the scalar one can differ
        in the last bit, which moves the grid.
    margin : float
        Decades added below the smallest and above the largest magnitude.
    points : int, optional
        Number of grid points; otherwise ``per_decade`` sets it.
    per_decade, min_points : float, int
        ``max(int(per_decade · span), min_points)`` points over the grid's span in decades.
    count : {"points", "intervals"}
        What ``per_decade`` and ``min_points`` count: ``"intervals"`` adds one point.
    whole_decades : bool
        Round the ends out to whole decades (``10^k``) before adding ``margin``.
    clamp : (float, float), optional
        Bounds of ``log10 ω`` the ends are clamped to.
    tiny : float
        Magnitudes at or below it are ignored.
    default : (float, float)
        Smallest and largest magnitude assumed when none is left.

    Returns
    -------
    ndarray

    Examples
    --------
    >>> log_grid([0.0, 2.0, 30.0], margin=1, points=5, whole_decades=True)
    array([1.e-01, 1.e+00, 1.e+01, 1.e+02, 1.e+03])
    >>> log_grid([1.0, 10.0], margin=1, per_decade=2, min_points=3).round(3).tolist()
    [0.1, 0.398, 1.585, 6.31, 25.119, 100.0]
    """
    if (points is None) == (per_decade is None):
        raise InvalidOptionError(
            f"log_grid: give exactly one of points and per_decade, got points={points!r}, "
            f"per_decade={per_decade!r}"
        )
    choice("count", count, ("points", "intervals"))
    mags = np.asarray(magnitudes, dtype=float).ravel()
    mags = mags[np.isfinite(mags) & (mags > tiny)]
    small, large = (mags.min(), mags.max()) if mags.size else default
    if whole_decades:
        lo = np.floor(np.log10(small)) - margin
        hi = np.ceil(np.log10(large)) + margin
        span = hi - lo
    else:
        low, high = small / 10.0**margin, large * 10.0**margin
        # the span as the log of the ratio, not hi − lo: that is how the norms' and the loop
        # metrics' grids were counted, and the two can differ in the last bit
        lo, hi, span = np.log10(low), np.log10(high), np.log10(high / low)
    if clamp is not None:
        lo, hi = max(lo, clamp[0]), min(hi, clamp[1])
        span = hi - lo
    if points is None:
        points = max(int(per_decade * span), min_points) + (count == "intervals")
    return np.logspace(lo, hi, points)


def _points(omega: np.ndarray, dt) -> np.ndarray:
    """``s = jω``, or ``z = e^{jω dt}`` in discrete time (``dt = True``: unit sampling time)."""
    if not dt:
        return 1j * omega
    return np.exp(1j * omega * (1.0 if dt is True else dt))


def response_stack(A, B, C, D, omega, *, dt=0) -> np.ndarray:
    """``C (sI − A)⁻¹ B + D`` at ``s = jω`` (``e^{jω dt}`` if ``dt``) for every ``ω``: (K, p, m).

    One LU solve per frequency (batched); on badly conditioned realizations this is far more
    accurate than a Hessenberg/Schur-based evaluation (see :mod:`robustctl.norms`).

    Raises
    ------
    DimensionError
        ``omega`` is empty, not 1-D, or has a negative, NaN or infinite frequency.

    Examples
    --------
    >>> response_stack([[-1.0]], [[1.0]], [[1.0]], [[0.0]], [1.0])   # 1/(s + 1) at s = j
    array([[[0.5-0.5j]]])
    """
    w = frequencies("omega", omega)
    A, B, C, D = (np.asarray(x, dtype=complex) for x in (A, B, C, D))
    n = A.shape[0]
    if n == 0:
        return np.broadcast_to(D, (w.size, *D.shape)).copy()
    M = _points(w, dt)[:, None, None] * np.eye(n) - A
    return C @ np.linalg.solve(M, np.broadcast_to(B, (w.size, *B.shape))) + D


def system_response(sys, omega, *, method: Literal["solve", "control"] = "solve") -> np.ndarray:
    """Frequency response ``(len(omega), p, m)`` of a python-control system at ``ω`` [rad/s].

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        Continuous or discrete time (evaluated on the unit circle, ``z = e^{jω dt}``).
    omega : array_like
        Frequencies [rad/s], finite and ``>= 0``.
    method : {"solve", "control"}
        ``"solve"``: :func:`response_stack` of ``control.ss(sys)``, direct solves (accurate on
        badly conditioned realizations). ``"control"``: python-control's own evaluation
        ``sys(s)`` (SLICOT TB05AD on a Hessenberg form for a state-space system, the polynomials
        of a transfer function, which may be improper); the D-K iteration's D-scale fit and the
        figures use it, so their numbers stay those they were written and checked with.

    Returns
    -------
    ndarray
        Complex, frequency first.

    Raises
    ------
    DimensionError
        ``sys`` is not a StateSpace/TransferFunction or has NaN/inf coefficients, or ``omega``
        is empty, not 1-D, or has a negative, NaN or infinite frequency.
    InvalidOptionError
        ``method`` is not one of the choices.

    Examples
    --------
    >>> import control as ct
    >>> system_response(ct.tf([1.0], [1.0, 1.0]), [0.0, 1.0]).ravel()
    array([1. +0.j , 0.5-0.5j])
    """
    import control as ct  # here, not at the top: importing robustctl.plotting must not load it

    choice("method", method, ("solve", "control"))
    if not isinstance(sys, ct.StateSpace | ct.TransferFunction):
        raise DimensionError(
            f"sys must be a control.StateSpace or TransferFunction, got {type(sys).__name__}"
        )
    finite_lti("sys", sys)  # before control.ss: tf -> ss of NaN data does not return (TD04AD)
    w = frequencies("omega", omega)
    if method == "control":
        resp = np.asarray(sys(_points(w, sys.dt), squeeze=False), dtype=complex)
        return np.moveaxis(resp.reshape(sys.noutputs, sys.ninputs, w.size), -1, 0)
    ss = ct.ss(sys)
    return response_stack(ss.A, ss.B, ss.C, ss.D, w, dt=ss.dt)
