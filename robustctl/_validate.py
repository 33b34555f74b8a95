"""Boundary checks shared across robustctl: numbers, LTI data, frequency grids and option values.

Each check raises a class of :mod:`robustctl.errors` whose message names the argument, the value
found and what to do; inside the library the data can then be trusted.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from .errors import DimensionError, InvalidOptionError

__all__ = ["choice", "finite_lti", "finite_real", "frequencies"]


def finite_real(label: str, value, error: type[Exception]) -> float:
    """``value`` as a finite float, or ``error`` naming ``label`` and the value."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise error(f"{label} must be a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise error(f"{label} must be finite, got {value!r}; give a finite number")
    return v


def _first_bad(x: np.ndarray) -> tuple[tuple[int, ...], float] | None:
    bad = np.argwhere(~np.isfinite(x))
    if not bad.size:
        return None
    idx = tuple(int(i) for i in bad[0])
    return idx, x[idx]


def _scalar(x) -> float | complex:
    return float(x.real) if x.imag == 0 else complex(x)


def finite_lti(label: str, sys) -> None:
    """Raise :class:`DimensionError` when the LTI system ``sys`` holds a NaN or an infinity.

    Checks a ``control.StateSpace``'s ``A, B, C, D`` and a ``control.TransferFunction``'s
    numerator and denominator coefficients *as stored*: converting such a transfer function to
    state space (SLICOT TD04AD) does not return on NaN data, so call this before ``ct.ss``.
    Other objects pass unchecked (type checks belong to the caller).

    Examples
    --------
    >>> import control as ct
    >>> finite_lti("G", ct.tf([1.0], [1.0, 1.0]))
    >>> finite_lti("G", ct.tf([float("nan")], [1.0, 1.0]))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    robustctl.errors.DimensionError: G has a non-finite numerator coefficient nan (entry [0, 0], ...
    """
    import control as ct

    found = None
    if isinstance(sys, ct.TransferFunction):
        for part, polys in (("numerator", sys.num), ("denominator", sys.den)):
            for i, row in enumerate(polys):
                for j, poly in enumerate(row):
                    hit = _first_bad(np.atleast_1d(np.asarray(poly, dtype=complex)))
                    if hit and found is None:
                        value = _scalar(hit[1])
                        found = (f"{part} coefficient {value!r} (entry [{i}, {j}], "
                                 f"coefficient {hit[0][0]} from the highest power)")
    elif isinstance(sys, ct.StateSpace):
        for name in "ABCD":
            hit = _first_bad(np.asarray(getattr(sys, name), dtype=complex))
            if hit and found is None:
                value = _scalar(hit[1])
                found = f"entry {value!r} in {name} at {list(hit[0])}"
    if found is not None:
        raise DimensionError(
            f"{label} has a non-finite {found}; every coefficient of {label} must be finite: "
            "find where the NaN or inf was produced (often 0/0 or an overflow in a parameter "
            f"computation) and fix it before building {label}"
        )


def frequencies(label: str, omega) -> np.ndarray:
    """``omega`` as a non-empty 1-D float array of finite frequencies ``>= 0`` [rad/s].

    Raises :class:`DimensionError` naming ``label``, the offending value and its index.

    Examples
    --------
    >>> frequencies("omega", [0.0, 1.0, 10.0])
    array([ 0.,  1., 10.])
    >>> frequencies("omega", [1.0, -2.0])
    Traceback (most recent call last):
    ...
    robustctl.errors.DimensionError: omega[1] = -2.0 is negative; frequencies are in rad/s, >= 0 \
(the response at -ω is the conjugate of that at ω): give np.abs(omega) or a grid such as \
np.logspace(-2, 3, 200)
    """
    try:
        w = np.asarray(omega, dtype=float)
    except (TypeError, ValueError):
        raise DimensionError(
            f"{label} must be a 1-D array of real frequencies [rad/s], got {omega!r}"
        ) from None
    if w.ndim != 1 or w.size == 0:
        raise DimensionError(
            f"{label} must be a non-empty 1-D array of frequencies [rad/s], got shape {w.shape}; "
            "give e.g. np.logspace(-2, 3, 200) (or None for the default grid)"
        )
    bad = np.flatnonzero(~np.isfinite(w))
    if bad.size:
        k = int(bad[0])
        raise DimensionError(
            f"{label}[{k}] = {float(w[k])!r} is not finite; every frequency must be a finite "
            "number of rad/s: drop it or give a grid such as np.logspace(-2, 3, 200)"
        )
    neg = np.flatnonzero(w < 0)
    if neg.size:
        k = int(neg[0])
        raise DimensionError(
            f"{label}[{k}] = {float(w[k])!r} is negative; frequencies are in rad/s, >= 0 (the "
            "response at -ω is the conjugate of that at ω): give np.abs(omega) or a grid such as "
            "np.logspace(-2, 3, 200)"
        )
    return w


def choice(label: str, value, choices: Iterable[str]) -> str:
    """``value`` if it is one of ``choices``, else :class:`InvalidOptionError` listing them.

    Examples
    --------
    >>> choice("method", "lmi", ("fast", "lmi"))
    'lmi'
    >>> choice("method", "nosuch", ("fast", "lmi"))
    Traceback (most recent call last):
    ...
    robustctl.errors.InvalidOptionError: method='nosuch' is not one of the valid choices \
'fast', 'lmi'; pass one of those
    """
    options = tuple(choices)
    if isinstance(value, str) and value in options:
        return value
    listed = ", ".join(repr(c) for c in options)
    raise InvalidOptionError(
        f"{label}={value!r} is not one of the valid choices {listed}; pass one of those"
    )
