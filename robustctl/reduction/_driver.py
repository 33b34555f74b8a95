"""The common path of every reduction method.

Validate, split off the unstable or marginally stable modes, reduce the stable part with the
method's kernel, put the unstable part back unchanged and measure the error on the stable parts
(``G − G_r = G_s − G_{s,r}`` exactly, because the unstable parts are identical matrices; measuring
on the stable parts avoids cancelling unstable or imaginary-axis modes inside the norm routine).
A discrete-time system goes the same way with the unit circle as the stability boundary; its
kernels get the sampling time ``T > 0`` (``0`` in continuous time).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._threads import single_blas_thread
from ..errors import DimensionError
from ..norms import linf_norm
from ._common import (
    Method,
    Realization,
    Reduction,
    as_system,
    check_order,
    parallel,
    sampling_time,
)
from ._split import additive_split, check_boundary, stability_test
from .gramians import stable_hsv


@dataclass(frozen=True)
class StableReduction:
    """What a method's kernel returns for the stable part."""

    sys: Realization
    hsv: np.ndarray
    lower: float
    upper: float


# (stable part, its reduced order, tol, sampling time T: 0 in continuous time)
Kernel = Callable[[Realization, int, "float | None", float], StableReduction]


def check_options(func: str, offset: float | None, tol: float | None,
                  alpha: float | None = None, *, discrete: bool = False) -> None:
    check_boundary(func, offset, alpha, discrete=discrete)
    if tol is not None and not (math.isfinite(tol) and 0 <= tol < 1):
        raise DimensionError(
            f"{func}: tol must be None or in [0, 1) (relative to the largest Hankel singular "
            f"value), got {tol!r}"
        )


def reduce(
    sys,
    order,
    kernel: Kernel,
    *,
    func: str,
    method: Method,
    offset: float | None,
    tol: float | None,
    measure: bool,
    alpha: float | None = None,
) -> Reduction:
    """Run ``kernel`` on the stable part of ``sys`` and assemble the :class:`Reduction`."""
    real, dt = as_system(sys, func)
    T = sampling_time(dt)
    check_options(func, offset, tol, alpha, discrete=T > 0)
    parts = additive_split(real, stability_test(offset, alpha, discrete=T > 0))
    stable, unstable = parts.first, parts.second
    order = check_order(order, n=real.n, n_unstable=unstable.n, func=func)
    with single_blas_thread():
        out = kernel(stable, order - unstable.n, tol, T)
        reduced = parallel(out.sys, unstable)
        err_hinf, err_hankel = (_measure(stable, out.sys, dt) if measure
                                else (math.nan, math.nan))
    hsv = np.concatenate([np.full(unstable.n, np.inf), out.hsv])
    hsv.flags.writeable = False  # part of a frozen result
    return Reduction(
        reduced=reduced.to_ss(dt),
        hsv=hsv,
        order=reduced.n,
        error_lower_bound=float(out.lower),
        error_upper_bound=float(out.upper),
        error_hinf=err_hinf,
        method=method,
        n_unstable=unstable.n,
        error_hankel=err_hankel,
    )


def _measure(stable: Realization, reduced: Realization, dt) -> tuple[float, float]:
    err = parallel(stable, reduced, sign=-1.0)
    # Both parts are stable by the split's own test, so the peak gain is the H∞ norm; the full
    # G − G_r would carry the kept unstable modes uncancelled (hinf_norm: inf, linf_norm: a
    # difference of equal unstable terms), and hinf_norm's rounding band could call an
    # ill-conditioned kept-stable mode marginal.
    hinf = linf_norm(err.to_ss(dt)).value
    hsv = stable_hsv(err, discrete=bool(dt))
    return float(hinf), float(hsv[0]) if hsv.size else 0.0


def tail(hsv: np.ndarray, r: int) -> float:
    """``σ_{r+1}`` (0 when there is none)."""
    return float(hsv[r]) if r < hsv.size else 0.0
