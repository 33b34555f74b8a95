"""Results of a D-K iteration: one record per iterate and the whole run."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import control as ct
import numpy as np

from .._summary import Summarized, Summary, num, system

if TYPE_CHECKING:  # pragma: no cover - annotation only; robustctl.mu imports nothing from here
    from ..mu import RobustAnalysis

__all__ = ["DKIteration", "DKResult"]


@dataclass(frozen=True, eq=False, repr=False)
class DKIteration(Summarized):
    """One D-K iterate: the controller of an H∞ step and the μ analysis of its closed loop.

    Attributes
    ----------
    index : int
        0 for the initial (unscaled) H∞ design, then 1, 2, …
    controller_order : int
        States of ``K``.
    dscale_order : int
        States the fitted D-scales added to the plant for this step (0 for the initial design).
    dscale_orders : tuple of int
        Order of each fitted scaling (one per scaled channel group).
    gamma : float
        γ achieved by the H∞ synthesis on the (scaled) plant; in D,G-K ``β γ``, the peak of the
        fitted D,G-scaled bound (see :func:`~robustctl.dk.gscaling.dg_scaled_plant`).
    peak_mu_upper, peak_mu_lower : float
        Peaks over the grid of the mixed-μ upper and lower bounds of the robust-performance
        problem of this closed loop (``inf``/``nan`` if the closed loop is unstable).
    peak_mu_complex : float
        Peak of the complex-μ upper bound (real blocks treated as complex) whose D-scales the
        next step fits; equals ``peak_mu_upper`` when every block is complex; ``nan`` in D,G-K,
        whose D step uses the mixed bound's scalings.
    fit_excess : float
        :func:`~robustctl.dk.scaling.fit_excess` of the D-scale fit (in D,G-K: of the D- and
        G-scale fits together) this step used: the fitted scaled bound's loss against the
        point-wise μ upper bound near its peak, or its rise above the peak, relative to the peak
        (0 for the initial design).
    start_index : int
        Index of the iterate whose D-scales this step fitted (the best so far; -1 for the
        initial design).
    stable : bool
        Whether the closed loop ``F_l(P, K)`` is internally stable.
    note : str
        What the iteration did with this iterate when it was not a plain improvement (a refit at
        higher orders, the previous D-scales kept), else empty.
    K : control.StateSpace
        The controller.
    mu_upper, mu_lower : ndarray
        The mixed-μ bounds on the frequency grid.
    seconds_synthesis, seconds_mu, seconds_fit : float
        Wall time of this iterate's H∞ step, μ analysis and D-scale fitting.
    gscale_orders : tuple of int
        D,G-K: order of the G fits (``f`` and ``o`` of :mod:`robustctl.dk.gscaling`) of each real
        channel group; empty in D-K and for the initial design.
    """

    index: int
    controller_order: int
    dscale_order: int
    dscale_orders: tuple[int, ...]
    gamma: float
    peak_mu_upper: float
    peak_mu_lower: float
    peak_mu_complex: float
    fit_excess: float
    start_index: int
    stable: bool
    K: ct.StateSpace = field(repr=False)
    mu_upper: np.ndarray = field(repr=False)
    mu_lower: np.ndarray = field(repr=False)
    seconds_synthesis: float = 0.0
    seconds_mu: float = 0.0
    seconds_fit: float = 0.0
    note: str = ""
    gscale_orders: tuple[int, ...] = ()

    def _summary(self) -> Summary:
        rows = [("γ", num(self.gamma, 4)),
                ("peak μ", f"∈ [{_fmt(self.peak_mu_lower)}, {_fmt(self.peak_mu_upper)}]"),
                ("orders", f"controller {self.controller_order}, D-scales {self.dscale_order}"
                           + (f", G-scales {self.gscale_orders}" if self.gscale_orders else "")),
                ("closed loop", "stable" if self.stable else "NOT stable"),
                ("seconds", f"synthesis {num(self.seconds_synthesis, 3)}, μ "
                            f"{num(self.seconds_mu, 3)}, fit {num(self.seconds_fit, 3)}")]
        if self.note:
            rows.append(("note", self.note))
        return Summary(f"D-K iteration {self.index}",
                       f"peak μ upper {_fmt(self.peak_mu_upper)}, γ {num(self.gamma, 4)}, "
                       f"controller order {self.controller_order}", tuple(rows),
                       ("K", "mu_upper", "mu_lower"))


@dataclass(frozen=True, eq=False, repr=False)
class DKResult(Summarized):
    """Outcome of :func:`robustctl.musyn`.

    Attributes
    ----------
    K : control.StateSpace
        The best controller: smallest peak mixed-μ upper bound among the stable iterates.
    iterations : list of DKIteration
        Every iterate, the initial H∞ design first.
    analysis : RobustAnalysis
        RS/NP/RP analysis of the closed loop with ``K``.
    best_index : int
        ``iterations[best_index].K is K``.
    omega : ndarray
        The frequency grid [rad/s].
    stop_reason : str
        ``"converged"`` (two improving iterates in a row gained less than ``tol`` each),
        ``"target"``, ``"max_iter"``, ``"no improvement"`` (a step from the best iterate's
        D-scales was worse, also after a refit at the maximum order, so those D-scales are kept)
        or ``"fit failed"`` (the K step failed on the fitted scalings, even on constant ones).
    stop_detail : str
        The synthesis error behind ``"fit failed"``, else empty.
    method : str
        ``"dk"`` (complex D-scales) or ``"dgk"`` (mixed D,G-scales in the K steps).
    """

    K: ct.StateSpace
    iterations: list[DKIteration]
    analysis: RobustAnalysis
    best_index: int
    omega: np.ndarray = field(repr=False)
    stop_reason: str = ""
    stop_detail: str = ""
    method: str = "dk"

    @property
    def best(self) -> DKIteration:
        return self.iterations[self.best_index]

    def timings(self) -> dict[str, float]:
        """Total wall time per step kind [s]: synthesis, mu, fit."""
        return {
            "synthesis": sum(it.seconds_synthesis for it in self.iterations),
            "mu": sum(it.seconds_mu for it in self.iterations),
            "fit": sum(it.seconds_fit for it in self.iterations),
        }

    def _summary(self) -> Summary:
        best, a = self.best, self.analysis
        stop = self.stop_reason + (f" ({self.stop_detail})" if self.stop_detail else "")
        t = self.timings()
        return Summary(
            "μ-synthesis" if self.method == "dk" else "μ-synthesis (D,G-K)",
            f"peak μ ∈ [{_fmt(best.peak_mu_lower)}, {_fmt(best.peak_mu_upper)}], controller "
            f"order {self.K.nstates}, {len(self.iterations)} iterations, stopped: "
            f"{self.stop_reason}",
            (("best iterate", f"{self.best_index} of 0 … {len(self.iterations) - 1}, γ "
                              f"{num(best.gamma, 4)}"),
             ("controller K", system(self.K)),
             ("stop reason", stop),
             ("RS / NP / RP", f"peak μ {num(a.rs.peak_upper, 4)} / {num(a.np.peak_upper, 4)} / "
                              f"{num(a.rp.peak_upper, 4)}"),
             ("grid", f"{self.omega.size} frequencies"),
             ("seconds", ", ".join(f"{k} {num(v, 3)}" for k, v in t.items())),
             ("per iterate", ".summary() prints the iteration table")),
            ("K", "iterations", "analysis", "omega"))

    def summary(self) -> str:
        """Iteration table in the layout of MATLAB's "Iteration Summary", plus μ lower bounds."""
        rows = [
            ("Iteration #", lambda it: f"{it.index}"),
            ("Controller Order", lambda it: f"{it.controller_order}"),
            ("Total D-Scale Order", lambda it: f"{it.dscale_order}"),
            ("Gamma Achieved", lambda it: f"{it.gamma:.4g}"),
            ("Peak mu-Value (upper)", lambda it: _fmt(it.peak_mu_upper)),
            ("Peak mu-Value (lower)", lambda it: _fmt(it.peak_mu_lower)),
            ("D-Scale Fit Excess", lambda it: f"{it.fit_excess:.3g}"),
        ]
        if self.method == "dgk":
            rows.insert(3, ("G-Scale Orders", lambda it: ",".join(map(str, it.gscale_orders))))
        width = max(9, *(len(f(it)) + 2 for _, f in rows for it in self.iterations))
        lines = ["Iteration Summary", "-" * (24 + width * len(self.iterations))]
        for label, f in rows:
            lines.append(f"{label:<24}" + "".join(f"{f(it):>{width}}" for it in self.iterations))
        lines.append("-" * (24 + width * len(self.iterations)))
        lines.extend(f"iteration {it.index}: {it.note}" for it in self.iterations if it.note)
        lines.append(
            f"best: iteration {self.best_index} (peak mu upper {self.best.peak_mu_upper:.5g}); "
            f"stopped: {self.stop_reason}"
        )
        return "\n".join(lines)


def _fmt(x: float) -> str:
    return "unstable" if not np.isfinite(x) else f"{x:.4g}"
