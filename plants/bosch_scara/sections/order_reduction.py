"""Study section ``order_reduction``: order reduction of the joint-1 μ controller (thesis §4.6.5).

The μ controller of the robust problem of docs/models/weights.md (D-K iteration, section
``mu_synthesis``) is
reduced by Glover's optimal Hankel-norm approximation, as in the thesis. Its Hankel singular
values are printed beside the thesis's; the reduced order is the smallest whose closed loop is
stable and keeps the robust-performance peak (mixed μ upper bound) within 2 % of the full-order
controller's. The chosen controller is re-analysed (RS, NP, RP) and compared with the full one in
Bode and step-response plots (thesis Figs. 4.39–4.40); balanced truncation to the same order is
shown beside it.
"""

from __future__ import annotations

import control as ct
import numpy as np

from robustctl.metrics import loop_metrics
from robustctl.mu import robust_analysis
from robustctl.plotting import bode, hsv_plot, mu_plot, step_family
from robustctl.reduction import (
    Reduction,
    balanced_truncation,
    hankel_singular_values,
)
from robustctl.report import section_link
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl_plants.bosch_scara.designs import (
    RP_TOLERANCE,
    Candidate,
    Designs,
    closed_loop_stable,
    rp_peak,
    thesis_reduced_controller,
)
from robustctl_plants.bosch_scara.designs import scan_orders as scan
from robustctl_plants.bosch_scara.problems import closed_loops
from robustctl_plants.bosch_scara.sections import reproduce

__all__ = ["RP_TOLERANCE", "Candidate", "rp_peak", "run", "scan_orders"]

THESIS_HSV = (2.8699, 0.2860, 0.1735, 0.1193, 0.0061)  # thesis §4.6.5, "SVD(H)"
THESIS_FULL_ORDER = 13  # thesis §4.6.3 iteration summary
THESIS_KEPT_ORDER = 4
SOURCE = "thesis §4.6.5"


CAPTIONS = {
    "hsv_mu_controller": "Hankel singular values of the controller; the kept order in colour.",
    "fig4_39_controller_bode": "Full and reduced controllers (Hankel-norm approximation and "
    "balanced truncation to the chosen order), thesis Fig. 4.39, with the thesis's printed "
    "4th-order controller as printed, for reference (the thesis's own plant, weights and sign "
    "convention: docs/models/bosch_scara.md).",
    "fig4_40_step_reference": "Nominal reference step r → θ_L with the full and reduced "
    "controllers, thesis Fig. 4.40.",
    "step_disturbance": "Nominal load-torque step τ_LD → θ_L (1 N m) with the same controllers.",
    "mu_full_vs_reduced": "RS (μ), NP (σ̄) and RP (μ) of the closed loop with the full and the "
    "reduced controller: upper bounds solid, lower bounds dashed.",
}


_log = section_logger("order_reduction")


def scan_orders(
    problem, K: ct.StateSpace, omega: np.ndarray, rp_full: float, *, verbose: bool = False
) -> list[Candidate]:
    """:func:`robustctl_plants.bosch_scara.designs.scan_orders`, logging each order tried."""
    return scan(problem, K, omega, rp_full, log=lambda msg: _log(verbose, msg))


def _step_grid(plant: ct.StateSpace, K: ct.StateSpace, points: int) -> np.ndarray:
    """40 crossover time constants of the full-order loop: the slow tails show."""
    wc = loop_metrics(plant[0, 0], K).wc
    wc = wc if np.isfinite(wc) and wc > 0 else 1.0
    return np.linspace(0.0, 40.0 / wc, points)


def _figures(K, chosen: Candidate, bt: Reduction, plant: ct.StateSpace, t: np.ndarray) -> dict:
    n, r = K.nstates, chosen.order
    full_name, red_name = f"full order {n}", f"Hankel-norm, order {r}"
    systems = {
        full_name: K,
        red_name: chosen.reduction.reduced,
        f"balanced truncation, order {r}": bt.reduced,
    }
    omega = np.logspace(-4, 5, 600)
    loops = {name: closed_loops(plant, k) for name, k in systems.items()}
    printed = {**systems, "thesis's printed order-4 controller": thesis_reduced_controller()}
    return {
        "hsv_mu_controller": hsv_plot(
            chosen.reduction,
            design="μ controller",
            title="Hankel singular values of the controller",
        ),
        "fig4_39_controller_bode": bode(printed, omega, title="Full and reduced controllers"),
        "fig4_40_step_reference": step_family(
            {k: [v.T] for k, v in loops.items()}, t, ylabel="θ_L [rad]", reference=1.0
        ),
        "step_disturbance": step_family(
            {k: [v.SGd] for k, v in loops.items()},
            t,
            kind="disturbance",
            ylabel="θ_L [rad] per N m",
        ),
    }


def _thesis_comparisons(hsv: np.ndarray, K, chosen: Candidate) -> list[Comparison]:
    note = ("ours: the controller of this study; the thesis's closed loop differs "
            "(docs/models/bosch_scara.md)")
    out = [
        Comparison(
            f"Hankel singular value σ_{i + 1}",
            float(hsv[i]) if i < hsv.size else "—",
            ref,
            note=note,
            source=SOURCE,
        )
        for i, ref in enumerate(THESIS_HSV)
    ]
    out.append(
        Comparison(
            "full controller order",
            K.nstates,
            THESIS_FULL_ORDER,
            "states",
            note="thesis: 5-state open loop + D-scales; our plant has 6 states",
            source="thesis §4.6.3",
        )
    )
    out.append(
        Comparison(
            "kept order (RP within 2 %)",
            chosen.order,
            THESIS_KEPT_ORDER,
            "states",
            note="thesis chose 4 from the controller frequency responses",
            source=SOURCE,
        )
    )
    return out


def _comparisons(hsv: np.ndarray, K, tried: list[Candidate], full, reduced) -> list[Comparison]:
    chosen = tried[-1]
    out = _thesis_comparisons(hsv, K, chosen)
    ours = {"note": "reference: our full-order controller", "source": "full-order controller"}
    for kind, label in (("rs", "RS peak μ"), ("np", "NP peak σ̄"), ("rp", "RP peak μ")):
        f, r = getattr(full, kind), getattr(reduced, kind)
        out.append(
            Comparison(
                f"{label}, order {chosen.order} vs full",
                float(r.peak_upper),
                float(f.peak_upper),
                **ours,
            )
        )
    at_thesis = [c for c in tried if c.order == THESIS_KEPT_ORDER and c is not chosen]
    if at_thesis:
        why = "rejected: above 1.02 × full" if at_thesis[0].stable else "rejected: unstable loop"
        out.append(
            Comparison(
                f"RP peak μ at the thesis's order {THESIS_KEPT_ORDER}",
                at_thesis[0].rp_peak,
                float(full.rp.peak_upper),
                note=why,
                source="full-order controller",
            )
        )
    red = chosen.reduction
    out.append(
        Comparison(
            "‖K − K_r‖∞ (Hankel-norm)",
            red.error_hinf,
            None,
            note=f"bounds [{red.error_lower_bound:.4g}, {red.error_upper_bound:.4g}]",
        )
    )
    return out


def analyse(problem, K: ct.StateSpace, omega: np.ndarray):
    """RS/NP/RP of ``F_l(P, K)`` (:func:`robustctl.robust_analysis`)."""
    return robust_analysis(problem.generalized.close(K), omega=omega, uncertain=problem.uncertain)


def run(
    *, quick: bool = False, verbose: bool = False, context: Designs | None = None
) -> SectionResult:
    """Reduce the joint-1 μ controller and re-analyse the closed loop (thesis §4.6.5).

    ``context``: the build's :class:`~robustctl_plants.bosch_scara.designs.Designs` (default: a new
    one).
    """
    # the D-K design of section mu_synthesis, analysed there on its own frequency grid
    study = Designs() if context is None else context
    design = study.mu(quick=quick, verbose=verbose)
    K, problem, omega, full = design.K, design.problem, design.omega, design.analysis
    what = "μ controller (D-K iteration, section mu_synthesis)"
    hsv = hankel_singular_values(K)
    _log(verbose, f"{what}: order {K.nstates}, σ = " + ", ".join(f"{v:.4g}" for v in hsv[:6]))
    rp_full = float(full.rp.peak_upper)
    tried = scan_orders(problem, K, omega, rp_full, verbose=verbose)
    chosen = tried[-1]
    reduced = analyse(problem, chosen.reduction.reduced, omega)
    bt = balanced_truncation(K, chosen.order)
    bt_stable = closed_loop_stable(problem.P, bt.reduced)
    bt_rp = rp_peak(problem, bt.reduced, omega) if bt_stable else float("inf")
    plant = problem.uncertain.nominal
    figures = _figures(K, chosen, bt, plant, _step_grid(plant, K, 801 if quick else 3001))
    figures["mu_full_vs_reduced"] = mu_plot(
        {f"full order {K.nstates}": full, f"order {chosen.order}": reduced}
    )
    numbers = {
        "controller": what,
        "full_order": K.nstates,
        "hsv": [float(v) for v in hsv],
        "chosen_order": chosen.order,
        "candidates": [c.record() for c in tried],
        "full": _peaks(full),
        "reduced": _peaks(reduced),
        "balanced_truncation": {
            "error_hinf": bt.error_hinf,
            "error_upper_bound": bt.error_upper_bound,
            "closed_loop_stable": bt_stable,
            "rp_peak_upper": bt_rp,
        },
    }
    return SectionResult(
        title="Order reduction of the μ controller (thesis §4.6.5)",
        summary=_summary(what, K, chosen, rp_full, bt_rp) + reproduce("order_reduction"),
        figures=figures,
        numbers=numbers,
        comparisons=_comparisons(hsv, K, tried, full, reduced),
        captions=CAPTIONS,
    )


def _peaks(analysis) -> dict:
    return {
        kind: {
            "peak_upper": float(r.peak_upper),
            "peak_lower": float(r.peak_lower),
            "omega_peak": float(r.omega_peak),
        }
        for kind, r in (("rs", analysis.rs), ("np", analysis.np), ("rp", analysis.rp))
    }


MU_SECTION = section_link("mu_synthesis", "the μ-synthesis section")


def _summary(what: str, K, chosen: Candidate, rp_full: float, bt_rp: float) -> str:
    red = chosen.reduction
    return (
        f"The {what.replace('section mu_synthesis', MU_SECTION)} has order {K.nstates}. "
        "Glover's optimal Hankel-norm approximation "
        "(unstable or marginally stable modes kept exactly) was tried at increasing orders; "
        f"order {chosen.order} is the smallest whose closed loop is stable with an RP peak "
        f"(mixed-μ upper bound) of {chosen.rp_peak:.4g}, within {RP_TOLERANCE:.0%} of the "
        f"full controller's {rp_full:.4g}. Its error is ‖K − K_r‖∞ = {red.error_hinf:.4g} "
        f"(bounds σ_{{k+1}} = {red.error_lower_bound:.4g} ≤ · ≤ Σ σ_i = "
        f"{red.error_upper_bound:.4g}). Balanced truncation to the same order gives an RP peak "
        f"of {bt_rp:.4g}. The thesis kept order 4 of a 13th-order μ controller; its Hankel "
        "singular values belong to a closed loop the thesis does not fully state "
        "(docs/models/bosch_scara.md), "
        "so ours differ."
    )
