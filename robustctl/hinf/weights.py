"""Weights for mixed-sensitivity design: :func:`performance_weight` (Skogestad & Postlethwaite
Eq. 2.105) and :func:`makeweight` (MATLAB's monotone gain profile)."""

from __future__ import annotations

import numbers

import control as ct
import numpy as np

from ..errors import DimensionError

__all__ = ["makeweight", "performance_weight"]


def _positive(name: str, value, *, allow_zero: bool = False) -> float:
    if not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise DimensionError(f"performance_weight: {name} must be a finite real number, "
                             f"got {value!r}")
    if value < 0 or (value == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise DimensionError(f"performance_weight: {name} must be {bound}, got {value!r}")
    return float(value)


def performance_weight(M: float, wB: float, A: float, n: int = 1) -> ct.TransferFunction:
    r"""The sensitivity weight :math:`w_P(s) = (s/M^{1/n} + \omega_B)^n / (s + \omega_B A^{1/n})^n`.

    ``1/|w_P|`` is the bound on ``|S|``: ``A`` at low frequency (steady-state error), crossing 1
    near ``wB`` and tending to ``M`` (peak sensitivity) at high frequency. ``n = 1`` is the thesis's
    ``wP1`` (S&P Eq. 2.105), ``n = 2`` its ``wP2`` (S&P Eq. 2.106), with a steeper slope.

    Parameters
    ----------
    M : float
        High-frequency bound on ``|S|`` (> 0), typically 1.5–2.
    wB : float
        Approximate bandwidth requirement [rad/s] (> 0).
    A : float
        Low-frequency bound on ``|S|`` (>= 0). ``A = 0`` gives an integrator in the weight, which
        violates the H-infinity assumption A1 (choose a small ``A > 0``, e.g. 1e-4, instead).
    n : int
        Order of the roll-off (>= 1).

    Returns
    -------
    control.TransferFunction
        The weight, SISO, continuous time.

    Raises
    ------
    DimensionError
        If an argument is not a positive finite number (``A`` may be 0) or ``n`` is not an
        integer >= 1.

    Examples
    --------
    >>> w = performance_weight(1.5, 10.0, 1e-4)
    >>> [round(float(c), 6) for c in w.num[0][0]], [round(float(c), 6) for c in w.den[0][0]]
    ([0.666667, 10.0], [1.0, 0.001])
    >>> round(float(abs(w(0.0))), 1), round(float(abs(w(1e9j))), 4)
    (10000.0, 0.6667)
    """
    M = _positive("M", M)
    wB = _positive("wB", wB)
    A = _positive("A", A, allow_zero=True)
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
        raise DimensionError(f"performance_weight: n must be an integer >= 1, got {n!r}")
    num1 = np.array([1.0 / M ** (1.0 / n), wB])
    den1 = np.array([1.0, wB * A ** (1.0 / n)])
    num, den = np.array([1.0]), np.array([1.0])
    for _ in range(int(n)):
        num, den = np.polymul(num, num1), np.polymul(den, den1)
    return ct.tf(num, den)


def _gain(name: str, value) -> float:
    """A finite, positive gain or frequency for :func:`makeweight`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise DimensionError(f"makeweight: {name} must be a finite real number, got {value!r}")
    if value <= 0:
        raise DimensionError(f"makeweight: {name} must be > 0, got {value!r}; give the gain as "
                             "a positive magnitude (absolute, not dB)")
    return float(value)


def _crossing(point) -> tuple[float, float]:
    try:
        freq, mag = point
    except (TypeError, ValueError):
        raise DimensionError(f"makeweight: the second argument must be a pair (freq, mag), got "
                             f"{point!r}") from None
    return _gain("freq", freq), _gain("mag", mag)


def _butterworth(radius: float, order: int) -> np.ndarray:
    """Monic polynomial with the ``order`` left-half-plane Butterworth roots of ``radius``."""
    k = np.arange(1, order + 1)
    roots = radius * np.exp(1j * np.pi * (2 * k + order - 1) / (2 * order))
    return np.real(np.poly(roots))


def makeweight(dcgain: float, point: tuple[float, float], hfgain: float,
               order: int = 1) -> ct.TransferFunction:
    r"""Stable, minimum-phase weight with a monotone gain from ``dcgain`` to ``hfgain``.

    The constraints of MATLAB's ``makeweight(dcgain, [freq, mag], hfgain, 0, order)``:
    ``|W(0)| = dcgain``, ``|W(j freq)| = mag``, ``|W(j∞)| = hfgain``, with the poles and the
    zeros each in a Butterworth pattern, as MATLAB documents for ``order > 1``:

    .. math:: |W(j\omega)|^2 = \frac{g_0^2 + g_\infty^2 (\omega/\omega_0)^{2N}}
              {1 + (\omega/\omega_0)^{2N}},

    so ``W(s) = g_0 B_N(s/(\omega_0 (g_0/g_\infty)^{1/N})) / B_N(s/\omega_0)`` with ``B_N`` the
    normalised Butterworth polynomial and ``\omega_0`` fixed by ``|W(j freq)| = mag``. For
    ``N = 1`` this is ``(g_∞ s + ω_0 g_0) / (s + ω_0)``, MATLAB's first-order weight (see the
    example).

    Parameters
    ----------
    dcgain : float
        Gain at zero frequency (> 0, absolute, not dB).
    point : (float, float)
        ``(freq, mag)``: the gain ``mag`` at ``freq`` [rad/s]; ``mag`` strictly between
        ``dcgain`` and ``hfgain``. MATLAB's ``makeweight(dcgain, wc, hfgain)`` is
        ``point = (wc, 1)``.
    hfgain : float
        Gain at infinite frequency (> 0).
    order : int
        Number of poles and zeros (>= 1); higher orders give a steeper transition.

    Returns
    -------
    control.TransferFunction
        SISO, continuous time, ``order`` poles and zeros, all in the open left half-plane.

    Raises
    ------
    DimensionError
        A gain or ``freq`` not positive and finite, ``mag`` not strictly between ``dcgain`` and
        ``hfgain`` (the profile must be monotone), or ``order`` not an integer >= 1.

    Examples
    --------
    MATLAB Answers 1947288: ``makeweight(100, 10, 0.1)`` is ``(0.1 s + 9.95)/(s + 0.0995)``:

    >>> W = makeweight(100, (10, 1), 0.1)
    >>> [round(float(c), 4) for c in W.num[0][0]], [round(float(c), 4) for c in W.den[0][0]]
    ([0.1, 9.9504], [1.0, 0.0995])
    >>> round(float(abs(W(10j))), 12)
    1.0
    """
    g0, ginf = _gain("dcgain", dcgain), _gain("hfgain", hfgain)
    freq, mag = _crossing(point)
    if not (g0 < mag < ginf or g0 > mag > ginf):
        raise DimensionError(
            f"makeweight: the gains must be monotone, dcgain < mag < hfgain or dcgain > mag > "
            f"hfgain; got dcgain = {dcgain!r}, mag = {mag!r}, hfgain = {hfgain!r}. Remedy: "
            "choose mag strictly between dcgain and hfgain")
    if isinstance(order, bool) or not isinstance(order, numbers.Integral) or order < 1:
        raise DimensionError(f"makeweight: order must be an integer >= 1, got {order!r}")
    n = int(order)
    # |W(j freq)|^2 = mag^2 fixes x = freq/w0: x^(2n) = (g0^2 - mag^2) / (mag^2 - ginf^2) > 0
    x = ((g0 ** 2 - mag ** 2) / (mag ** 2 - ginf ** 2)) ** (1.0 / (2 * n))
    w0 = freq / x
    den = _butterworth(w0, n)
    num = ginf * _butterworth(w0 * (g0 / ginf) ** (1.0 / n), n)
    return ct.tf(num, den)
