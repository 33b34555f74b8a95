"""Robust performance margin for a gain level (MATLAB's ``robgain``).

The margin is the largest factor α by which the uncertainty may grow (every block norm ≤ α)
with the peak gain of ``F_u(N, Δ)`` staying below ``level``. Per frequency, the gain stays below
``level`` for all such Δ iff the skewed μ of ``N(jω) diag(α I, I/level)`` (uncertainty scaled,
performance block fixed) is below 1 (Packard & Doyle 1993; the test of
:func:`robustctl.worst_case_gain_curve` with the roles of gain and level swapped). α is bisected
with the μ upper bound at every grid point at once (monotone in α), giving the guaranteed
``lower`` margin; the grid is zoomed three times around the critical frequency. ``upper`` comes
from a concrete perturbation: the μ lower bound's direction at the critical frequency, scaled
until ``σ̄(F_u(N(jω), Δ))`` reaches ``level`` (evaluated exactly).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from .._summary import Summarized, Summary, num, values
from .._threads import single_blas_thread
from .._validate import finite_real, frequencies
from ..errors import DimensionError
from ..frequency import system_response
from ..mu.skewed import level_margins, perturbation_reaching
from ..progress import log_progress
from ._grid import default_grid, zoom
from ._model import analysis_parts
from ._values import element_values

__all__ = ["PerformanceMargin", "robgain"]

_log = logging.getLogger("robustctl.robustness")


@dataclass(frozen=True, repr=False)
class PerformanceMargin(Summarized):
    """Bounds on the robust performance margin for a gain level.

    Attributes
    ----------
    level : float
        The gain level γ.
    lower : float
        Guaranteed margin: the gain stays below γ for uncertainty up to ``lower`` times its
        modelled size (on the grid). 0 when the nominal gain reaches γ; ``inf`` when no size
        up to 1e4 breaks it.
    upper : float
        Size of a concrete perturbation that drives the gain to γ (``inf``: none found).
    critical_frequency : float
        Frequency [rad/s] where the guaranteed margin is smallest.
    worst : dict
        Element name -> physical value of that perturbation.
    normalized : dict
        Element name -> its normalised value.
    """

    level: float
    lower: float
    upper: float
    critical_frequency: float
    worst: dict
    normalized: dict

    def _summary(self) -> Summary:
        return Summary(
            "robust performance margin",
            f"robust performance margin for gain {num(self.level)} ∈ [{num(self.lower)}, "
            f"{num(self.upper)}] at "
            f"{num(self.critical_frequency)} rad/s",
            (("perturbation", values(self.worst)),
             ("normalised", values(self.normalized))),
            ("worst", "normalized"))


def robgain(
    T,
    level: float,
    omega=None,
    *,
    rtol: float = 1e-4,
    seed: int = 0,
    verbose: bool = False,
) -> PerformanceMargin:
    """Robust performance margin: how much uncertainty keeps the peak gain below ``level``.

    Parameters
    ----------
    T : UncertainSystem or GeneralizedPlant
        Nominally stable closed loop; the gain is that of its external channels (``w → z``).
    level : float
        Gain level γ > 0.
    omega : array_like, optional
        Frequency grid [rad/s] (non-empty, 1-D, finite, ``>= 0``); default: the μ sweep's grid,
        zoomed around the critical frequency.
    rtol : float
        Relative accuracy of the bisection on the margin.
    seed : int
        Seed of the lower-bound searches.
    verbose : bool
        Print the result on stderr (logger ``robustctl.robustness``).

    Returns
    -------
    PerformanceMargin

    Raises
    ------
    DimensionError
        T is not an UncertainSystem / closed-loop GeneralizedPlant, ``level`` is not a positive
        finite number, or ``omega`` is invalid.
    AssumptionError
        T is not nominally stable.

    Examples
    --------
    >>> import control
    >>> from robustctl import ULTIDyn
    >>> d = ULTIDyn("d", bound=0.5)
    >>> T = control.tf([1.0], [1.0, 1.0]) * (1 + d)     # peak gain 1 + 0.5 α at size α
    >>> m = robgain(T, 1.25, omega=[0.0, 1.0, 10.0])      # reached at α = 0.5
    >>> round(m.lower, 3), round(m.upper, 3), round(m.critical_frequency, 3)
    (0.5, 0.5, 0.0)
    """
    model = analysis_parts(T, "robgain")
    level = finite_real("level", level, DimensionError)
    if level <= 0:
        raise DimensionError(f"robgain: level must be a positive gain; got {level!r}")
    w = default_grid(model.N) if omega is None else frequencies("omega", omega)
    bs = model.blocks
    best = None
    with single_blas_thread():
        for _ in range(4 if omega is None else 1):  # the grid, then three zooms
            R = system_response(model.N, w)
            lo, hi = level_margins(R, bs, level, rtol)
            k = int(np.argmin(lo))
            if best is None or lo[k] < best[0]:
                best = (float(lo[k]), float(hi[k]), float(w[k]), R[k])
            if not np.isfinite(lo[k]) or lo[k] == 0:
                break
            w = zoom(w, k)
        lower, alpha_fail, crit, Rk = best
        size, delta = (np.inf, None)
        if np.isfinite(alpha_fail):
            size, delta = perturbation_reaching(Rk, bs, level, alpha_fail, seed)
    normalized, physical = element_values(bs, delta, crit, model.elements)
    out = PerformanceMargin(float(level), float(lower), float(max(size, lower)), float(crit),
                            physical, normalized)
    log_progress(_log, f"robgain: {out}", verbose=verbose)
    return out
