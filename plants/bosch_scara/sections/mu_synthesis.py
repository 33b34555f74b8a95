"""Study section ``mu_synthesis``: the joint-1 μ controller by D-K iteration (thesis §4.6.3).

The generalized plant of thesis Fig. 4.17
(:func:`robustctl_plants.bosch_scara.problems.robust_problem`:
real δ_J on 1/J_L and δ_F on F_vL, ``Wp = 0.95 (s² + 1.8 s + 10)/(s² + 8 s + 0.01)``,
``Wu = 1e-2``) goes through :func:`robustctl.musyn`: H∞ start, then complex D-K steps (the real
blocks treated as complex for the D-scales, as MATLAB's ``dksyn``) with every iterate analysed by
the mixed (real) μ bounds; the controller with the smallest peak mixed-μ upper bound is kept.
Figures follow thesis Figs. 4.24–4.32. The design is
:func:`robustctl_plants.bosch_scara.designs.mu_controller`, taken from the build's
:class:`~robustctl_plants.bosch_scara.designs.Designs`: the H∞ vs μ and order-reduction sections
analyse
the same controller.

Beside it, the full report runs D,G-K (mixed-μ synthesis, ``musyn(method="dgk")``, Young 1996)
on the same problem and grid (:func:`robustctl_plants.bosch_scara.designs.dgk_controller`): its
iteration
table, μ plot and μ_RP are reported next to complex D-K's; the complex D-K controller stays the
section's μ controller (the one the other sections analyse). Quick builds skip D,G-K (each of its
K steps costs 20–60 s on this grid).
"""

from __future__ import annotations

import control as ct
import numpy as np

from robustctl.dk import DKResult
from robustctl.lft import lft_lower
from robustctl.mu import RobustAnalysis, mussv
from robustctl.plotting import dk_history, family_bode, mu_plot, step_family, weight_vs_sensitivity
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl_plants.bosch_scara.designs import Designs, DGKDesign, MuDesign, perturbed_family
from robustctl_plants.bosch_scara.problems import delta_grid_points
from robustctl_plants.bosch_scara.sections import reproduce

__all__ = ["THESIS", "run"]

_log = section_logger("mu_synthesis")

#: Thesis §4.6.3 printed values (iteration summary: last iterate 13, γ 1.01, peak μ 0.97)
THESIS = {
    "mu_rs": 0.49734,
    "mu_rp": 0.97512,
    "order": 13,
    "gamma": 1.01,
    "overshoot_pct": 10.0,
    "family_overshoot_pct": 20.0,
}
SOURCE = "thesis §4.6.3"

CAPTIONS = {
    "dk_iterations": "D-K iteration: γ of each K step, peak mixed-μ bounds of robust performance, "
    "controller and D-scale orders (the thesis's 'Iteration Summary').",
    "dgk_iterations": "D,G-K iteration (mixed-μ synthesis): γ of each K step (β γ, the fitted "
    "D,G-scaled bound), peak mixed-μ bounds, controller and scaling orders (full report only).",
    "dgk_robust_performance": "Robust performance μ_Δe(N) (mixed μ, upper and lower bounds) of "
    "the D,G-K controller (full report only).",
    "fig4_24_sensitivity": "|S| of the μ controller on the true nominal plant against 1/|Wp| "
    "(thesis Fig. 4.24).",
    "fig4_25_robust_stability": "Robust stability: mixed-μ upper and lower bounds of N11 "
    "(thesis Fig. 4.25).",
    "fig4_26_performance": "Nominal performance σ̄(N22) and robust performance μ_Δe(N) "
    "(thesis Fig. 4.26).",
    "fig4_27_perturbed_sensitivity": "Sensitivity over the δ grid (thesis Fig. 4.27).",
    "fig4_28_perturbed_performance": "|Wp S| over the δ grid, against 1 (thesis Fig. 4.28 shows "
    "the weighted mixed sensitivity of Eq. 133).",
    "fig4_29_perturbed_closed_loops": "Closed loop r → θ_L over the δ grid (thesis Fig. 4.29).",
    "fig4_30_reference_step": "Nominal reference step (thesis Fig. 4.30).",
    "fig4_31_disturbance_step": "Nominal load-torque step τ_LD = 1 N m (thesis Fig. 4.31).",
    "fig4_32_perturbed_steps": "Reference steps over the δ grid (thesis Fig. 4.32).",
}


def _iteration_rows(dk: DKResult) -> list[dict]:
    return [
        {
            "iteration": it.index,
            "controller_order": it.controller_order,
            "dscale_order": it.dscale_order,
            "dscale_orders": list(it.dscale_orders),
            "gamma": it.gamma,
            "peak_mu_upper": it.peak_mu_upper,
            "peak_mu_lower": it.peak_mu_lower,
            "peak_mu_complex": it.peak_mu_complex,
            "fit_excess": it.fit_excess,
            "stable": it.stable,
        }
        for it in dk.iterations
    ]


def _peaks(analysis: RobustAnalysis) -> dict:
    out = {}
    for kind in ("rs", "np", "rp"):
        r = getattr(analysis, kind)
        out[kind] = {
            "peak_upper": r.peak_upper,
            "peak_lower": r.peak_lower,
            "omega_peak": r.omega_peak,
        }
    return out


def _complex_vs_mixed(design: MuDesign) -> dict:
    """Where the complex-μ bound of the final loop peaks, and the mixed μ at that frequency."""
    N = lft_lower(design.problem.P, design.K)
    full = design.problem.generalized.rp_blocks
    cplx = mussv(N, full.complexified(), design.omega)
    mixed = mussv(N, full, [cplx.omega_peak], refine=False)
    poles = np.linalg.eigvals(design.problem.uncertain.nominal.A)
    mode = poles[np.argmax(poles.imag)]
    return {
        "complex_peak": cplx.peak_upper,
        "omega": cplx.omega_peak,
        "mixed_there": float(mixed.upper[0]),
        "mode_rad_s": float(abs(mode)),
        "mode_damping": float(-mode.real / abs(mode)),
    }


def _dgk_numbers(dgk: DGKDesign | None) -> dict | None:
    if dgk is None:
        return None
    res = dgk.dk
    return {
        "iterations": [
            {**row, "gscale_orders": list(it.gscale_orders)}
            for row, it in zip(_iteration_rows(res), res.iterations, strict=True)
        ],
        "best_iteration": res.best_index,
        "stop_reason": res.stop_reason,
        "controller_order": int(res.K.nstates),
        "seconds": dgk.seconds,
        "step_seconds": res.timings(),
        "grid_points": int(dgk.omega.size),
        "mu": _peaks(res.analysis),
        "closed_loop_stable": bool(res.best.stable),
    }


def _numbers(design: MuDesign, members: list[dict]) -> dict:
    dk, ref = design.dk, [m["ref"] for m in members]
    return {
        "complex_mu": _complex_vs_mixed(design),
        "iterations": _iteration_rows(dk),
        "best_iteration": dk.best_index,
        "stop_reason": dk.stop_reason,
        "controller_order": design.K.nstates,
        "dk_seconds": design.seconds,
        "dk_step_seconds": dk.timings(),
        "grid_points": int(design.omega.size),
        "mu": _peaks(design.analysis),
        "margins": dict(design.analysis.margins),
        "loop": {
            "ms": design.loop.ms,
            "mt": design.loop.mt,
            "gm": design.loop.gm,
            "pm_deg": design.loop.pm,
            "wc": design.loop.wc,
            "stable": design.loop.stable,
        },
        "reference_overshoot_pct": design.reference.overshoot,
        "reference_settling_time": design.reference.settling_time,
        "disturbance_peak": design.disturbance.peak,
        "family": {
            "members": len(members),
            "all_stable": all(m["stable"] for m in members),
            "overshoot_pct_range": [min(r.overshoot for r in ref), max(r.overshoot for r in ref)],
        },
    }


def _dgk_comparisons(n: dict) -> list[Comparison]:
    g = n.get("dgk")
    if g is None:
        return []
    return [
        Comparison(
            "μ_RP peak, D,G-K (mixed-μ synthesis, upper bound)",
            g["mu"]["rp"]["peak_upper"],
            THESIS["mu_rp"],
            "",
            f"complex D-K here: {n['mu']['rp']['peak_upper']:.4g}; D,G-K controller order "
            f"{g['controller_order']}",
            SOURCE,
        )
    ]


def _comparisons(n: dict) -> list[Comparison]:
    why = (
        "different plant model (docs/models/bosch_scara.md: the thesis's D-K orders imply a "
        "5-state open loop; "
        "ours has the 96.7 rad/s torsional mode)"
    )
    last = n["iterations"][n["best_iteration"]]
    out = [
        Comparison(
            "μ_RS peak (mixed μ, upper bound)",
            n["mu"]["rs"]["peak_upper"],
            THESIS["mu_rs"],
            "",
            why,
            SOURCE,
        ),
        Comparison(
            "μ_RP peak (mixed μ, upper bound)",
            n["mu"]["rp"]["peak_upper"],
            THESIS["mu_rp"],
            "",
            why,
            SOURCE,
        ),
        Comparison(
            "μ controller order",
            n["controller_order"],
            THESIS["order"],
            "states",
            "plant + weights (8 states here) + D-scale states",
            SOURCE,
        ),
        Comparison(
            "γ of the kept K step",
            last["gamma"],
            THESIS["gamma"],
            "",
            "complex-μ γ: bounded below by the complex μ peak at the torsional mode",
            SOURCE,
        ),
        Comparison(
            "nominal reference overshoot",
            n["reference_overshoot_pct"],
            THESIS["overshoot_pct"],
            "%",
            "thesis Fig. 4.30 text: '10 %'",
            SOURCE,
        ),
        Comparison(
            "max reference overshoot over the δ grid",
            n["family"]["overshoot_pct_range"][1],
            f"≤ {THESIS['family_overshoot_pct']:g}",
            "%",
            "thesis Fig. 4.32 text: 'does not exceed 20 %'",
            SOURCE,
        ),
    ]
    out.extend(_dgk_comparisons(n))
    return out


def _figures(design: MuDesign, members: list[dict], w: np.ndarray,
             dgk: DGKDesign | None) -> dict:
    Wp = ct.ss(design.problem.Wp)
    nominal = design.loops
    extra = {} if dgk is None else {
        "dgk_iterations": dk_history(dgk.dk, design="μ controller, D,G-K"),
        "dgk_robust_performance": mu_plot(
            dgk.dk.analysis, design="μ (D,G-K)", which=("rp",),
            title="Robust performance, D,G-K controller",
        ),
    }
    return extra | {
        "dk_iterations": dk_history(design.dk, design="μ controller"),
        "fig4_24_sensitivity": weight_vs_sensitivity(
            {"μ controller": nominal.S},
            design.problem.Wp,
            w,
            complementary={"μ controller": nominal.T},
            title="Sensitivity of the μ controller and 1/|Wp|",
        ),
        "fig4_25_robust_stability": mu_plot(
            design.analysis, design="μ", which=("rs",), title="Robust stability, μ controller"
        ),
        "fig4_26_performance": mu_plot(
            design.analysis,
            design="μ",
            which=("np", "rp"),
            title="Nominal and robust performance, μ controller",
        ),
        "fig4_27_perturbed_sensitivity": family_bode(
            [m["loops"].S for m in members],
            w,
            nominal=nominal.S,
            phase=False,
            title="Sensitivity r → e over the δ grid",
        ),
        "fig4_28_perturbed_performance": family_bode(
            [ct.series(m["loops"].S, Wp) for m in members],
            w,
            nominal=ct.series(nominal.S, Wp),
            phase=False,
            title="Weighted sensitivity |Wp S| over the δ grid",
        ),
        "fig4_29_perturbed_closed_loops": family_bode(
            [m["loops"].T for m in members],
            w,
            nominal=nominal.T,
            title="Closed loop r → θ_L over the δ grid",
        ),
        "fig4_30_reference_step": step_family(
            [nominal.T],
            design.t,
            nominal=nominal.T,
            ylabel="θ_L [rad]",
            reference=1.0,
            title="Reference step r = 1 rad, μ controller",
        ),
        "fig4_31_disturbance_step": step_family(
            [nominal.SGd],
            design.t,
            nominal=nominal.SGd,
            kind="disturbance",
            ylabel="θ_L [rad]",
            title="Load-torque step τ_LD = 1 N m",
        ),
        "fig4_32_perturbed_steps": step_family(
            [m["loops"].T for m in members],
            design.t,
            nominal=nominal.T,
            ylabel="θ_L [rad]",
            reference=1.0,
            title="Reference steps over the δ grid",
        ),
    }


def _summary(design: MuDesign, n: dict) -> str:
    first, best = n["iterations"][0], n["iterations"][n["best_iteration"]]
    mu, c = n["mu"], n["complex_mu"]
    verdict = "achieved" if mu["rp"]["peak_upper"] < 1 else "**not achieved** (peak > 1)"
    return (
        "D-K iteration (`robustctl.musyn`) on the generalized plant of thesis Fig. 4.17 "
        "(real δ_J, δ_F; the 2 × 2 full performance block w = (r, d) ← z = (e_p, e_u) appended). "
        "Each step fits the point-wise D-scales of the complex-μ upper bound by stable, "
        "minimum-phase transfer functions (orders chosen automatically), designs an H∞ "
        "controller for the D-scaled plant and analyses the new closed loop with the **mixed** "
        "(real) μ bounds; the controller with the lowest peak mixed-μ upper bound is kept.\n\n"
        "```\n" + design.dk.summary() + "\n```\n\n"
        f"The H∞ start has peak μ_RP ∈ [{first['peak_mu_lower']:.4g}, "
        f"{first['peak_mu_upper']:.4g}]; "
        f"the kept iterate {n['best_iteration']} has [{best['peak_mu_lower']:.4g}, "
        f"{best['peak_mu_upper']:.4g}] with a {n['controller_order']}-state controller "
        f"(D-K wall time {n['dk_seconds']:.1f} s on {n['grid_points']} frequencies; stop: "
        f"{n['stop_reason']}). Robust stability: μ_RS peak {mu['rs']['peak_upper']:.4g}; nominal "
        f"performance σ̄(N22) peak {mu['np']['peak_upper']:.4g}; robust performance {verdict}.\n\n"
        "**Why complex D-K stalls above 1 here.** With δ_J, δ_F treated as complex, the "
        f"complex-μ upper bound of the final loop peaks at {c['complex_peak']:.3g} at "
        f"{c['omega']:.4g} rad/s, at the torsional resonance ({c['mode_rad_s']:.4g} rad/s, "
        f"ζ = {c['mode_damping']:.3f}); the mixed μ there is {c['mixed_there']:.3g}. A complex "
        "perturbation of the link parameters can cancel the mode's damping, a real one cannot, "
        "and the controller has little authority at that frequency: the complex peak stays at "
        f"about {best['peak_mu_complex']:.3g} in every iterate, every K step's γ is bounded below "
        "by it, and the H∞ steps cannot trade it against the other frequencies. The thesis's "
        "model (docs/models/bosch_scara.md: a 5-state open loop, no torsional mode) would have "
        "no such peak; "
        "that may be why its D-K reached μ_RP = 0.975.\n\n" + _dgk_text(n) +
        f"Step responses on the nominal plant: overshoot {n['reference_overshoot_pct']:.1f} %, "
        f"settling {n['reference_settling_time']:.3g} s; over the {n['family']['members']}-member "
        f"δ grid the overshoot ranges {n['family']['overshoot_pct_range'][0]:.1f} … "
        f"{n['family']['overshoot_pct_range'][1]:.1f} % "
        f"({'all stable' if n['family']['all_stable'] else '**some unstable**'})."
    )


def _dgk_text(n: dict) -> str:
    g = n.get("dgk")
    if g is None:
        return ("**D,G-K** (mixed-μ synthesis, G-scales for δ_J, δ_F in the K steps) runs in the "
                "full report only.\n\n")
    best, ours = g["iterations"][g["best_iteration"]], n["mu"]["rp"]["peak_upper"]
    verdict = (
        f"below complex D-K's {ours:.4g}" if g["mu"]["rp"]["peak_upper"] < ours
        else f"**not below** complex D-K's {ours:.4g}"
    )
    return (
        "**D,G-K** (`robustctl.musyn` with `method='dgk'`): the K steps see the mixed-μ "
        "bound's D- and G-scalings (fitted per real channel: a right scaling and an offset, "
        "`robustctl.dk.gscaling`), so the complex peak at the torsional mode no longer "
        "bounds γ from below.\n\n```\n" + g["summary"] + "\n```\n\n"
        f"Kept iterate {g['best_iteration']}: μ_RP ∈ [{best['peak_mu_lower']:.4g}, "
        f"{g['mu']['rp']['peak_upper']:.4g}] at {g['mu']['rp']['omega_peak']:.4g} rad/s "
        f"({verdict}; thesis {THESIS['mu_rp']:.4g}; no controller gets below the performance "
        f"channel's high-frequency floor |Wp(j∞)| = {g['wp_floor']:.4g}, where S → 1), "
        f"μ_RS {g['mu']['rs']['peak_upper']:.4g}, a {g['controller_order']}-state controller "
        f"({'stable' if g['closed_loop_stable'] else '**unstable**'} closed loop), "
        f"{g['seconds']:.1f} s on {g['grid_points']} frequencies, stop: {g['stop_reason']}.\n\n"
    )


def run(
    *, quick: bool = False, verbose: bool = False, context: Designs | None = None
) -> SectionResult:
    """μ-synthesis of the joint-1 controller, its RS/NP/RP and its perturbed responses.

    ``context``: the build's :class:`~robustctl_plants.bosch_scara.designs.Designs` (default: a new
    one).
    """
    study = Designs() if context is None else context
    design = study.mu(quick=quick, verbose=verbose)
    members = perturbed_family(design.K, design.problem, delta_grid_points(quick), design.t)
    numbers = _numbers(design, members)
    dgk = None if quick else study.dgk()
    numbers["dgk"] = _dgk_numbers(dgk)
    if dgk is not None:
        numbers["dgk"]["summary"] = dgk.dk.summary()
        # |Wp(jω)| far above the bandwidth: a lower bound of σ_NP, hence of μ_RP, for any K
        numbers["dgk"]["wp_floor"] = float(abs(np.ravel(ct.tf(design.problem.Wp)(1e9j))[0]))
    _log(verbose, f"peak mu_RP {numbers['mu']['rp']['peak_upper']:.4g}, "
         f"mu_RS {numbers['mu']['rs']['peak_upper']:.4g}, order {numbers['controller_order']}")
    w = np.logspace(-2, 4, 200 if quick else 500)
    return SectionResult(
        title="μ-synthesis by D-K iteration (§4.6.3)",
        summary=_summary(design, numbers) + reproduce("mu_synthesis"),
        figures=_figures(design, members, w, dgk),
        numbers=numbers,
        comparisons=_comparisons(numbers),
        captions=dict(CAPTIONS),
    )
