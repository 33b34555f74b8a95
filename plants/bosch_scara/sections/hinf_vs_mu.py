"""Study section ``hinf_vs_mu``: H∞ and μ controller of joint 1 side by side (thesis §4.6.4).

The H∞ controller of thesis §4.6.2
(:func:`robustctl_plants.bosch_scara.problems.robust_hinf_design`, the
thesis's unscaled formulation) and the D-K μ controller of §4.6.3
(:func:`robustctl_plants.bosch_scara.designs.mu_controller`) on the same generalized plant:
controller and closed-loop frequency responses, robust stability, nominal and robust performance
(mixed μ), the worst-case performance as the uncertainty grows, and time responses (thesis
Figs. 4.33–4.38).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from robustctl.metrics import step_metrics
from robustctl.mu import RobustAnalysis, robust_analysis, worst_case_gain_curve
from robustctl.plotting import bode, mu_plot, step_family
from robustctl.report import section_link
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl_plants.bosch_scara.designs import (
    Designs,
    MuDesign,
    degradation_options,
    perturbed_family,
)
from robustctl_plants.bosch_scara.problems import Design, delta_grid_points
from robustctl_plants.bosch_scara.sections import reproduce

__all__ = ["THESIS", "run"]

#: Thesis §4.6.2–4.6.3 printed peaks (the thesis prints no σ_NP for the μ controller)
THESIS = {
    "hinf": {"rs": 0.90675, "np": 0.94998, "rp": 1.7584},
    "mu": {"rs": 0.49734, "rp": 0.97512},
}
SOURCE = "thesis §4.6.2–4.6.4"
LABELS = ("H∞", "μ")

CAPTIONS = {
    "fig4_33_controllers": "Bode diagrams of the H∞ and the μ controller (thesis Fig. 4.33).",
    "fig4_34_closed_loops": "Closed loops r → θ_L on the nominal plant (thesis Fig. 4.34).",
    "fig4_35_robust_stability": "Robust stability μ_Δ(N11), mixed μ bounds (thesis Fig. 4.35).",
    "fig4_36_nominal_performance": "Nominal performance σ̄(N22) (thesis Fig. 4.36).",
    "fig4_37_robust_performance": "Robust performance μ_Δe(N), mixed μ bounds (thesis Fig. 4.37).",
    "fig4_38_performance_degradation": "Worst-case weighted performance gain against the size "
    "of the uncertainty (fraction of the modelled set), guaranteed (upper) and reached by a "
    "concrete perturbation (lower), up to each loop's robust-stability limit (thesis Fig. 4.38).",
    "reference_steps": "Reference steps r = 1 rad over the δ grid, both controllers.",
    "disturbance_steps": "Load-torque steps τ_LD = 1 N m on the nominal plant, both controllers.",
}


_log = section_logger("hinf_vs_mu")


def _analyses(mu: MuDesign, hinf: Design) -> dict[str, RobustAnalysis]:
    prob = mu.problem
    an_h = robust_analysis(prob.generalized.close(hinf.K), omega=mu.omega,
                           uncertain=prob.uncertain)
    return {"H∞": an_h, "μ": mu.analysis}


def _degradation(mu: MuDesign, controllers: dict, quick: bool) -> dict:
    prob = mu.problem
    options = degradation_options(mu.omega, quick)
    return {
        label: worst_case_gain_curve(prob.generalized.close(K), **options)
        for label, K in controllers.items()
    }


def _degradation_figure(curves: dict) -> Figure:
    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for k, (label, c) in enumerate(curves.items()):
        ax.plot(c.levels, c.upper, "o-", color=f"C{k}",
                label=f"{label} controller: guaranteed (μ upper bound)")
        ax.plot(c.levels, c.lower, "v--", color=f"C{k}",
                label=f"{label} controller: reached by a perturbation")
    ax.axhline(1.0, color="0.4", lw=1.0, linestyle=":", label="1 (performance limit)")
    ax.axvline(1.0, color="0.6", lw=1.0, linestyle="--", label="modelled uncertainty")
    ax.set_xlabel("Uncertainty level α (fraction of the modelled set) [-]")
    ax.set_ylabel("Worst-case weighted gain [-]")
    ax.set_title("Performance degradation")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def _figures(mu: MuDesign, hinf: Design, analyses, curves, families, w, t) -> dict:
    loops = {"H∞": hinf.loops, "μ": mu.loops}
    by_controller = {f"{k} controller": v for k, v in analyses.items()}  # legends name K
    return {
        "fig4_33_controllers": bode(
            {"H∞": hinf.K, "μ": mu.K}, w, title="Controllers u = K (r − θ_L)"
        ),
        "fig4_34_closed_loops": bode(
            {k: v.T for k, v in loops.items()}, w, title="Closed loops r → θ_L (nominal)"
        ),
        "fig4_35_robust_stability": mu_plot(by_controller, which=("rs",),
                                            title="Robust stability"),
        "fig4_36_nominal_performance": mu_plot(
            by_controller, which=("np",), title="Nominal performance"
        ),
        "fig4_37_robust_performance": mu_plot(by_controller, which=("rp",),
                                              title="Robust performance"),
        "fig4_38_performance_degradation": _degradation_figure(curves),
        "reference_steps": step_family(
            {k: [m["loops"].T for m in f] for k, f in families.items()},
            t,
            ylabel="θ_L [rad]",
            reference=1.0,
            title="Reference steps over the δ grid",
        ),
        "disturbance_steps": step_family(
            {k: [v.SGd] for k, v in loops.items()},
            t,
            kind="disturbance",
            ylabel="θ_L [rad]",
            title="Load-torque step τ_LD = 1 N m (nominal)",
        ),
    }


def _controller_numbers(K, analysis: RobustAnalysis, loops, curve, members, t) -> dict:
    ref, dist = step_metrics(loops.T, t=t), step_metrics(loops.SGd, t=t)
    over = [m["ref"].overshoot for m in members]
    return {
        "order": int(K.nstates),
        "mu": {
            k: {
                "peak_upper": getattr(analysis, k).peak_upper,
                "peak_lower": getattr(analysis, k).peak_lower,
                "omega_peak": getattr(analysis, k).omega_peak,
            }
            for k in ("rs", "np", "rp")
        },
        "margins": dict(analysis.margins),
        "reference_overshoot_pct": ref.overshoot,
        "reference_settling_time": ref.settling_time,
        "disturbance_peak": dist.peak,
        "family_overshoot_pct_range": [min(over), max(over)],
        "family_all_stable": all(m["stable"] for m in members),
        "degradation": {
            "levels": curve.levels.tolist(),
            "upper": curve.upper.tolist(),
            "lower": curve.lower.tolist(),
            "rs_limit": curve.rs_limit,
        },
    }


def _comparisons(n: dict) -> list[Comparison]:
    why = "different plant model (docs/models/bosch_scara.md); same weights and uncertainty"
    out = []
    for key, label in (("hinf", "H∞"), ("mu", "μ")):
        for kind, name in (("rs", "μ_RS"), ("np", "σ̄_NP"), ("rp", "μ_RP")):
            ref = THESIS[key].get(kind)
            out.append(
                Comparison(
                    f"{label} controller: {name} peak",
                    n[key]["mu"][kind]["peak_upper"],
                    ref,
                    "",
                    why if ref is not None else "not printed in the thesis",
                    SOURCE,
                )
            )
    out.append(
        Comparison(
            "RS margin ratio μ/H∞ (larger: μ tolerates more)",
            n["mu"]["margins"]["rs"] / n["hinf"]["margins"]["rs"],
            THESIS["hinf"]["rs"] / THESIS["mu"]["rs"],
            "",
            "thesis: 1/0.49734 vs 1/0.90675",
            SOURCE,
        )
    )
    return out


def _summary(n: dict) -> str:
    h, m = n["hinf"], n["mu"]

    def line(label, d):
        mu = d["mu"]
        return (
            f"*{label} controller* ({d['order']} states): μ_RS {mu['rs']['peak_upper']:.4g}, "
            f"σ̄_NP {mu['np']['peak_upper']:.4g}, μ_RP {mu['rp']['peak_upper']:.4g} "
            f"(lower bound {mu['rp']['peak_lower']:.4g}); nominal overshoot "
            f"{d['reference_overshoot_pct']:.1f} %, settling {d['reference_settling_time']:.3g} "
            f"s; over the δ grid overshoot {d['family_overshoot_pct_range'][0]:.1f} … "
            f"{d['family_overshoot_pct_range'][1]:.1f} %."
        )

    return (
        "The thesis's H∞ controller (§4.6.2, unscaled formulation) and the D-K μ controller "
        "(§4.6.3) on the same generalized plant, analysed with the mixed (real) μ bounds.\n\n"
        + line("H∞", h)
        + "\n\n"
        + line("μ", m)
        + "\n\n"
        + _verdict(h, m)
    )


def _gain_at(d: dict, level: float) -> float:
    deg = d["degradation"]
    if level > deg["levels"][-1]:
        return float("inf")
    return float(np.interp(level, deg["levels"], deg["upper"]))


def _verdict(h: dict, m: dict) -> str:
    """Plain-language comparison, every clause decided by the numbers."""
    rp_h, rp_m = h["mu"]["rp"]["peak_upper"], m["mu"]["rp"]["peak_upper"]
    rs_h, rs_m = h["mu"]["rs"]["peak_upper"], m["mu"]["rs"]["peak_upper"]
    level = min(1.0, h["degradation"]["levels"][-1], m["degradation"]["levels"][-1])
    g_h, g_m = _gain_at(h, level), _gain_at(m, level)
    rp = ("lowers" if rp_m < rp_h else "does not lower") + (
        f" the robust-performance peak ({rp_h:.3g} → {rp_m:.3g})"
    )
    if abs(rs_m - rs_h) <= 1e-3 * rs_h:
        rs = (
            f"robust stability is the same for both ({rs_m:.4g}, at "
            f"{m['mu']['rs']['omega_peak']:.4g} rad/s with either controller)"
        )
    else:
        rs = (
            f"the robust-stability peak {'falls' if rs_m < rs_h else 'rises'} "
            f"({rs_h:.3g} → {rs_m:.3g})"
        )
    deg = (
        f"at {level:.2g} × the modelled uncertainty the guaranteed worst-case gain is "
        f"{g_h:.3g} (H∞) against {g_m:.3g} (μ)"
    )
    rp1 = (
        "μ_RP < 1: robust performance holds"
        if rp_m < 1
        else "μ_RP stays above 1 on our model, unlike the thesis (see "
        + section_link("mu_synthesis", "the μ-synthesis section")
        + ": complex D-K and the torsional mode)"
    )
    return f"The μ controller {rp}; {rs}; {deg}. For the μ controller, {rp1}."


def run(
    *, quick: bool = False, verbose: bool = False, context: Designs | None = None
) -> SectionResult:
    """Compare the H∞ and μ controllers of joint 1 (thesis Figs. 4.33–4.38).

    ``context``: the build's :class:`~robustctl_plants.bosch_scara.designs.Designs` (default: a new
    one).
    """
    study = Designs() if context is None else context
    mu = study.mu(quick=quick, verbose=verbose)
    hinf = study.robust_hinf()
    analyses = _analyses(mu, hinf)
    controllers = {"H∞": hinf.K, "μ": mu.K}
    _log(verbose, "worst-case gain curves")
    curves = _degradation(mu, controllers, quick)
    t = mu.t
    points = delta_grid_points(quick)
    families = {
        label: perturbed_family(K, mu.problem, points, t) for label, K in controllers.items()
    }
    loops = {"H∞": hinf.loops, "μ": mu.loops}
    numbers = {
        key: _controller_numbers(
            controllers[lab], analyses[lab], loops[lab], curves[lab], families[lab], t
        )
        for key, lab in (("hinf", "H∞"), ("mu", "μ"))
    }
    w = np.logspace(-2, 4, 200 if quick else 500)
    return SectionResult(
        title="H∞ versus μ controller (§4.6.4)",
        summary=_summary(numbers) + reproduce("hinf_vs_mu"),
        figures=_figures(mu, hinf, analyses, curves, families, w, t),
        numbers=numbers,
        comparisons=_comparisons(numbers),
        captions=dict(CAPTIONS),
    )
