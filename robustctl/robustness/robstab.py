"""Robust stability margin of an uncertain closed loop (MATLAB's ``robstab``).

The margin is the largest factor by which every uncertain element may exceed its modelled range
(in normalised units: ``|δ| ≤ margin``) with the loop still stable: ``1/peak_ω μ_Δ(N11(jω))``
for the Δ loop ``N11`` of the closed loop (nominally stable; Zhou, Doyle & Glover 1996,
Ch. 11; Skogestad & Postlethwaite 2005, Ch. 8). The μ upper bound gives the guaranteed
``lower`` margin; the μ lower bound's perturbation, which makes ``det(I − N11(jω) Δ) = 0``, is
a destabilising one of size ``upper`` and is returned in physical values. The frequency grid
is that of :func:`robustctl.mussv` with ω = 0 added, and its peak refinement; where the lower
bound's peak lies off that grid, the upper bound is evaluated there too (a grid maximum bounds μ
only at the grid's frequencies). For a single
real parameter, whose μ is nonzero only at isolated frequencies, the closed-loop poles are
scanned as well
(:mod:`robustctl.robustness._real_scan`) and the margin is the destabilising value found there.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from .._summary import Summarized, Summary, num, values
from .._validate import frequencies
from ..frequency import system_response
from ..mu.bounds import mu_bounds
from ..mu.sweep import MuResult, mussv
from ..progress import log_progress
from ._grid import default_grid
from ._model import analysis_parts
from ._real_scan import real_scan
from ._values import element_values

__all__ = ["StabilityMargin", "robstab"]

_log = logging.getLogger("robustctl.robustness")


@dataclass(frozen=True, repr=False)
class StabilityMargin(Summarized):
    """Bounds on the robust stability margin and the destabilising perturbation.

    Attributes
    ----------
    lower : float
        Guaranteed margin (1/peak of the μ upper bound): stable for every uncertainty up to
        ``lower`` times its modelled size. ``inf``: no uncertainty size destabilises.
    upper : float
        Size of the destabilising perturbation found (1/peak of the μ lower bound); ``inf``
        when none was found.
    critical_frequency : float
        Frequency [rad/s] of that perturbation (where it puts a pole on the imaginary axis),
        or of the μ upper-bound peak when none was found.
    destabilising : dict
        Element name -> physical value of the destabilising perturbation (UReal: a float,
        UComplex: a complex number, ULTIDyn: a stable StateSpace of H∞ norm ``upper · bound``);
        normalised values for a GeneralizedPlant.
    normalized : dict
        Element name -> the normalised δ (Δ_n at ``critical_frequency`` for a ULTIDyn).
    mu : MuResult
        The μ sweep of the Δ loop behind the bounds.
    """

    lower: float
    upper: float
    critical_frequency: float
    destabilising: dict
    normalized: dict
    mu: MuResult

    @property
    def robustly_stable(self) -> bool:
        """Whether the modelled uncertainty is guaranteed not to destabilise (``lower > 1``)."""
        return self.lower > 1.0

    def _summary(self) -> Summary:
        verdict = (
            "robustly stable" if self.lower > 1.0
            else "not robustly stable" if self.upper <= 1.0
            else "robust stability undecided"
        )
        return Summary(
            "robust stability margin",
            f"robust stability margin ∈ [{num(self.lower)}, {num(self.upper)}] at "
            f"{num(self.critical_frequency)} rad/s: "
            f"{verdict} ({num(100.0 * self.lower, 4)} % of the modelled uncertainty guaranteed)",
            (("destabilising", values(self.destabilising)),
             ("normalised", values(self.normalized)),
             ("μ sweep", self.mu._summary().headline)),
            ("destabilising", "normalized", "mu"))


def _inv(x: float) -> float:
    return np.inf if x == 0 else 1.0 / x


def robstab(
    T,
    omega=None,
    *,
    refine: bool = True,
    seed: int = 0,
    verbose: bool = False,
) -> StabilityMargin:
    """Robust stability margin of an uncertain closed loop, with a destabilising perturbation.

    Parameters
    ----------
    T : UncertainSystem or GeneralizedPlant
        The closed loop (e.g. ``(P * C).feedback(1)``); nominally stable. A GeneralizedPlant
        must be a closed loop (``P.close(K)``) with blocks.
    omega : array_like, optional
        Frequency grid [rad/s] (non-empty, 1-D, finite, ``>= 0``). Default: ω = 0 and 200
        log-spaced points from a decade below T's slowest pole to a decade above its fastest,
        in whole decades; the peak is refined between grid points.
    refine : bool
        Refine the μ peak between grid points (and polish the lower bound there).
    seed : int
        Seed of the lower-bound random starts.
    verbose : bool
        Print the result on stderr (logger ``robustctl.robustness``).

    Returns
    -------
    StabilityMargin

    Raises
    ------
    DimensionError
        T is not an UncertainSystem / closed-loop GeneralizedPlant, is discrete-time, or
        ``omega`` is not a valid grid.
    AssumptionError
        T is not nominally stable.

    Examples
    --------
    >>> import control
    >>> from robustctl import UReal
    >>> k = UReal("k", 0.8, percent=20)               # k ∈ [0.64, 0.96]
    >>> L = k * control.tf([1.0], [1.0, 1.0, 0.0])    # loop k/(s(s+1)) with sensor 2/(s+1)
    >>> T = L.feedback(control.tf([2.0], [1.0, 1.0]))  # poles: s(s+1)² + 2k = 0
    >>> m = robstab(T)              # Routh: unstable from k = 1 (δ = 1.25), poles ±j there
    >>> round(m.lower, 6), round(m.upper, 6), round(m.critical_frequency, 6)
    (1.25, 1.25, 1.0)
    >>> round(m.destabilising["k"], 6)
    1.0
    """
    model = analysis_parts(T, "robstab")
    w = default_grid(model.N) if omega is None else frequencies("omega", omega)
    N11 = model.sub("rs")
    res = mussv(N11, model.blocks, w, refine=refine, seed=seed)
    found = res.delta_peak is not None and res.peak_lower > 0
    peak_upper = res.peak_upper
    if found and res.peak_lower > peak_upper:
        # the lower bound's peak (polished off the grid) is a frequency where the upper bound was
        # not evaluated; the grid maximum of the upper bound is then no bound at that frequency
        at = system_response(N11, np.array([res.omega_peak_lower]))
        peak_upper = max(peak_upper, mu_bounds(at[0], model.blocks, seed=seed).upper)
    lower, upper = _inv(peak_upper), (_inv(res.peak_lower) if found else np.inf)
    crit = res.omega_peak_lower if found else res.omega_peak
    delta = res.delta_peak if found else None
    bs = model.blocks
    if len(bs) == 1 and bs[0].kind == "real":  # real μ is discontinuous: read the poles too
        scan = real_scan(N11)
        if scan is not None and abs(scan[0]) < upper:
            upper, crit = abs(scan[0]), scan[1]
            delta = scan[0] * np.eye(bs[0].rows)
    # a destabilising Δ of size ``upper`` was found (det(I − N11 Δ) = 0 checked by the lower
    # bound), so no margin above it can hold; this only removes rounding where the bounds meet
    lower = min(lower, upper)
    normalized, physical = element_values(bs, delta, crit, model.elements)
    out = StabilityMargin(
        lower=float(lower),
        upper=float(upper),
        critical_frequency=float(crit),
        destabilising=physical,
        normalized=normalized,
        mu=res,
    )
    log_progress(_log, f"robstab: {out}", verbose=verbose)
    return out
