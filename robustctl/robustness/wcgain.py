"""Worst-case peak gain of an uncertain closed loop (MATLAB's ``wcgain``).

``max ‖F_u(N, Δ)‖∞`` over the modelled uncertainty (every block norm ≤ 1), bounded per
frequency by the skewed μ test of :func:`robustctl.worst_case_gain_curve` at level 1 (Packard &
Doyle 1993): its μ upper bound gives the guaranteed ``upper``, the μ lower bound's
perturbation — evaluated exactly, ``σ̄(F_u(N(jω), Δ))`` — the attained ``lower``. The grid is
the μ sweep's default, zoomed three times around the worst frequency.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from .._summary import Summarized, Summary, num, values
from .._validate import frequencies
from ..frequency import system_response
from ..mu.wcgain import worst_case_gain_curve
from ..progress import log_progress
from ._grid import default_grid, zoom
from ._model import analysis_parts
from ._values import element_values

__all__ = ["WorstCaseGain", "wcgain"]

_log = logging.getLogger("robustctl.robustness")


@dataclass(frozen=True, repr=False)
class WorstCaseGain(Summarized):
    """Bounds on the worst-case peak gain over the modelled uncertainty.

    Attributes
    ----------
    lower : float
        Gain ``σ̄(F_u(N(jω), Δ))`` reached by the perturbation ``worst`` (or the nominal peak
        gain, when that is larger).
    upper : float
        Guaranteed bound on the worst-case gain on the grid (``inf`` when the modelled
        uncertainty can destabilise the loop, i.e. the RS margin is below 1).
    critical_frequency : float
        Frequency [rad/s] of ``lower``.
    nominal : float
        Nominal peak gain on the grid.
    worst : dict
        Element name -> physical value of the perturbation reaching ``lower`` (empty when the
        nominal is the worst found).
    normalized : dict
        Element name -> its normalised value.
    """

    lower: float
    upper: float
    critical_frequency: float
    nominal: float
    worst: dict
    normalized: dict

    def _summary(self) -> Summary:
        return Summary(
            "worst-case peak gain",
            f"worst-case peak gain ∈ [{num(self.lower)}, {num(self.upper)}] at "
            f"{num(self.critical_frequency)} rad/s "
            f"(nominal {num(self.nominal)})",
            (("worst perturbation", values(self.worst)),
             ("normalised", values(self.normalized))),
            ("worst", "normalized"))


def wcgain(
    T,
    omega=None,
    *,
    rtol: float = 1e-4,
    seed: int = 0,
    verbose: bool = False,
) -> WorstCaseGain:
    """Worst-case peak gain of an uncertain closed loop, with the perturbation reaching it.

    Parameters
    ----------
    T : UncertainSystem or GeneralizedPlant
        Nominally stable closed loop; the gain is that of its external channels (``w → z``).
    omega : array_like, optional
        Frequency grid [rad/s] (non-empty, 1-D, finite, ``>= 0``); default: the μ sweep's grid,
        zoomed around the worst frequency.
    rtol : float
        Relative accuracy of the bisection on the gain.
    seed : int
        Seed of the lower-bound searches.
    verbose : bool
        Print the result on stderr (logger ``robustctl.robustness``).

    Returns
    -------
    WorstCaseGain

    Raises
    ------
    DimensionError
        T is not an UncertainSystem / closed-loop GeneralizedPlant, or ``omega`` is invalid.
    AssumptionError
        T is not nominally stable.

    Examples
    --------
    >>> import control
    >>> from robustctl import ULTIDyn
    >>> d = ULTIDyn("d", bound=0.5)
    >>> T = control.tf([1.0], [1.0, 1.0]) * (1 + d)      # |1/(jω+1)| (1 + 0.5): peak at ω = 0
    >>> g = wcgain(T, omega=[0.0, 1.0, 10.0])
    >>> round(g.lower, 3), round(g.upper, 3), round(g.nominal, 3)
    (1.5, 1.5, 1.0)
    """
    model = analysis_parts(T, "wcgain")
    w = default_grid(model.N) if omega is None else frequencies("omega", omega)
    upper, found = 0.0, []
    for _ in range(4 if omega is None else 1):  # the grid, then three zooms on its worst point
        c = worst_case_gain_curve(model.N, model.blocks, model.perf_shape, w, levels=[1.0],
                                  rtol=rtol, seed=seed, verbose=False)
        upper = max(upper, float(c.upper[0]))
        found.append((float(c.lower[0]), float(c.omega_worst[0]), c.perturbations[0]))
        if not np.isfinite(upper):
            break
        w = zoom(w, int(np.argmin(np.abs(w - c.omega_worst[0]))))
    lower, crit, delta = max(found, key=lambda f: f[0])
    grid = default_grid(model.N) if omega is None else frequencies("omega", omega)
    resp = system_response(model.sub("nominal"), grid)
    sv = np.linalg.norm(resp, ord=2, axis=(1, 2))
    nominal = float(sv.max())
    if nominal >= lower:
        lower, crit, delta = nominal, float(grid[int(np.argmax(sv))]), None
    normalized, physical = element_values(model.blocks, delta, crit, model.elements)
    out = WorstCaseGain(float(lower), float(max(upper, lower)), float(crit), nominal, physical,
                        normalized)
    log_progress(_log, f"wcgain: {out}", verbose=verbose)
    return out
