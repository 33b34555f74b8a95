"""Study section ``robust_hinf``: the §4.6.2 H∞ design on the generalized plant of Fig. 4.17.

``min ‖F_l(P, K)‖∞`` over the plant with the uncertainty channels of the uncertain joint-1
model (real δ_J on 1/J_L, δ_F on F_vL), ``Wp = 0.95 (s² + 1.8 s + 10)/(s² + 8 s + 0.01)`` and
``Wu = 1e-2`` (thesis Figs. 4.15–4.23; the μ plots 4.19–4.20 are the μ section's). The load
torque ``d`` drives the integrator, so A1–A4 hold without any shift. Two controllers: the
thesis's unscaled formulation, and the same problem with the best constant diagonal scaling of
the Δ channels (which leaves μ unchanged). Both are analysed on the true nominal plant and on
the perturbed family over the δ grid.
"""

from __future__ import annotations

import control as ct
import numpy as np

from robustctl.metrics import loop_metrics, step_metrics
from robustctl.norms import hinf_norm
from robustctl.plotting import family_bode, sigma, step_family, weight_vs_sensitivity
from robustctl.report import section_link
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl.stability import stability
from robustctl_plants.bosch_scara.designs import Designs
from robustctl_plants.bosch_scara.problems import (
    CONSTANT_D_BACKOFF,
    Design,
    best_constant_scaling,
    closed_loops,
    robust_hinf_design,
    robust_problem,
)
from robustctl_plants.bosch_scara.sections import reproduce

__all__ = ["THESIS", "run"]

#: Thesis §4.6.2 printed values
THESIS = {"sigma_np": 0.94998, "mu_rs": 0.90675, "mu_rp": 1.7584, "overshoot_pct": 20.0,
          "settling_s": 10.0}
CAPTIONS = {
    "fig4_15_open_loop_family": "Open loop u → θ_L over the δ grid (thesis Fig. 4.15).",
    "fig4_16_closed_loop_sigma": "Singular values of the closed loop N = F_l(P, K), all channels "
    "(blue), and of its performance part N22: (r, d) → (e_p, e_u) (orange); σ̄ solid, σ₂ dashed "
    "(thesis Fig. 4.16). The axis stops 160 dB below the largest σ̄: the singular values below "
    "it are zero up to round-off.",
    "fig4_18_sensitivity_vs_weight": "|S| (solid) and |T| (dashed) of the nominal loop of both "
    "designs against 1/|Wp| (thesis Fig. 4.18); the axis stops 160 dB below the top, where |T| "
    "has long rolled off.",
    "fig4_21_closed_loop_family": "Closed loop r → θ_L over the δ grid (thesis Fig. 4.21).",
    "fig4_22_reference_steps": "Reference steps over the δ grid (thesis Fig. 4.22).",
    "fig4_23_disturbance_steps": "Load-torque steps τ_LD = 1 N m over the δ grid "
    "(thesis Fig. 4.23).",
}


_log = section_logger("robust_hinf")


def _family(design: Design, points: int, t: np.ndarray) -> list[dict]:
    """Closed loops and step metrics of the controller on every member of the δ grid."""
    prob = robust_problem(1)
    members = []
    for values, G in prob.uncertain.grid(points):
        loops = closed_loops(G, design.K)
        stable = stability(loops.T).stable  # the whole loop's states
        loop = loop_metrics(G[0, 0], design.K)
        ref = step_metrics(loops.T, t=t)
        dist = step_metrics(loops.SGd, t=t)
        members.append({"values": values, "G": G, "loops": loops, "stable": stable,
                        "ms": loop.ms, "mt": loop.mt, "ref": ref, "dist": dist})
    return members


def _norms(design: Design) -> dict:
    N = design.hinf.CL  # inputs (u_Δ1, u_Δ2, r, d), outputs (y_Δ1, y_Δ2, e_p, e_u)
    prob = robust_problem(1)
    wps = ct.series(design.loops.S, ct.ss(prob.Wp))
    n11 = {f"N11[{i},{j}]": hinf_norm(N[i, j]) for i in range(2) for j in range(2)}
    worst = max(n11, key=lambda k: n11[k].value)
    return {
        "gamma": design.hinf.gamma,
        "verified_norm": design.hinf.verified_norm,
        "sigma_np_peak": hinf_norm(N[2:, 2:]).value,
        "sigma_n11_peak": hinf_norm(N[:2, :2]).value,
        "n11_entry_peaks": {k: [v.value, v.omega] for k, v in n11.items()},
        "n11_worst_entry": worst,
        "wp_s_norm_true_plant": hinf_norm(wps).value,
        "controller_order": design.K.nstates,
        "assumptions_hold": design.hinf.assumptions.holds,
        "note": design.note,
    }


def _loop_numbers(d: Design) -> dict:
    return {"ms": d.loop.ms, "mt": d.loop.mt, "gm": d.loop.gm, "pm_deg": d.loop.pm,
            "wc": d.loop.wc, "bandwidth": d.loop.bandwidth,
            "reference_overshoot_pct": d.reference.overshoot,
            "reference_settling_time": d.reference.settling_time,
            "disturbance_peak": d.disturbance.peak,
            "disturbance_steady_state": d.disturbance.steady_state}


def _figures(designs: dict[str, Design], families: dict[str, list[dict]], t: np.ndarray,
             w: np.ndarray) -> dict:
    prob = robust_problem(1)
    plain = designs["thesis formulation"]
    N = plain.hinf.CL
    first = next(iter(families.values()))
    return {
        "fig4_15_open_loop_family": family_bode([m["G"][0, 0] for m in first], w,
                                                nominal=plain.plant[0, 0],
                                                title="Open loop u → θ_L"),
        "fig4_16_closed_loop_sigma": sigma({"N = F_l(P, K)": N, "N22 (performance)": N[2:, 2:]},
                                           w, title="Closed loop, thesis formulation"),
        "fig4_18_sensitivity_vs_weight": weight_vs_sensitivity(
            {k: d.loops.S for k, d in designs.items()}, prob.Wp, w,
            complementary={k: d.loops.T for k, d in designs.items()},
            title="Sensitivity and 1/|Wp| (nominal, true plant)"),
        "fig4_21_closed_loop_family": family_bode(
            {k: [m["loops"].T for m in f] for k, f in families.items()}, w,
            title="Closed loop r → θ_L over the δ grid"),
        "fig4_22_reference_steps": step_family(
            {k: [m["loops"].T for m in f] for k, f in families.items()}, t,
            ylabel="θ_L [rad]", reference=1.0, title="Reference step r = 1 rad"),
        "fig4_23_disturbance_steps": step_family(
            {k: [m["loops"].SGd for m in f] for k, f in families.items()}, t,
            kind="disturbance", ylabel="θ_L [rad]", title="Load-torque step τ_LD = 1 N m"),
    }


def _family_numbers(members: list[dict]) -> dict:
    ref = [m["ref"] for m in members]
    return {
        "grid_members": len(members),
        "all_stable": all(m["stable"] for m in members),
        "max_ms": max(m["ms"] for m in members),
        "max_mt": max(m["mt"] for m in members),
        "reference_overshoot_pct_range": [min(r.overshoot for r in ref),
                                          max(r.overshoot for r in ref)],
        "reference_settling_range": [min(r.settling_time for r in ref),
                                     max(r.settling_time for r in ref)],
        "disturbance_peak_range": [min(m["dist"].peak for m in members),
                                   max(m["dist"].peak for m in members)],
        "members": [{"values": m["values"], "stable": m["stable"], "ms": m["ms"],
                     "overshoot_pct": m["ref"].overshoot,
                     "settling_time": m["ref"].settling_time,
                     "disturbance_peak": m["dist"].peak} for m in members],
    }


def _comparisons(numbers: dict) -> list[Comparison]:
    src = "thesis §4.6.2"
    why = "different plant model (docs/models/bosch_scara.md); same weights"
    out = []
    for key, label in (("thesis_formulation", "thesis formulation"),
                       ("constant_dscaling", "constant D-scaling")):
        n = numbers[key]
        out += [
            Comparison(f"{label}: σ̄(N22) peak (nominal performance)", n["sigma_np_peak"],
                       THESIS["sigma_np"], "", why, src),
            Comparison(f"{label}: nominal reference overshoot",
                       n["loop"]["reference_overshoot_pct"], f"< {THESIS['overshoot_pct']:g}",
                       "%", "thesis design target (§4.6.2)", src),
            Comparison(f"{label}: nominal reference settling (2 %)",
                       n["loop"]["reference_settling_time"], f"< {THESIS['settling_s']:g}", "s",
                       "thesis design target (§4.6.2)", src),
            Comparison(f"{label}: max reference overshoot over the δ grid",
                       n["family"]["reference_overshoot_pct_range"][1],
                       f"≤ {THESIS['overshoot_pct']:g}", "%",
                       "thesis Figs. 4.22–4.23: 'does not exceed 20 %'", src),
        ]
    for name in ("RS", "RP"):
        out.append(Comparison(f"μ_{name} peak (thesis formulation)", "see the μ-analysis section",
                              THESIS[f"mu_{name.lower()}"], "",
                              "mixed real μ bounds are computed in "
                              + section_link("robust_hinf_mu", "the μ-analysis section"), src))
    return out


def _design_sentence(label: str, n: dict) -> str:
    lp, fam = n["loop"], n["family"]
    lo, hi = fam["reference_overshoot_pct_range"]
    stable = "stable on every member" if fam["all_stable"] else "**unstable on some members**"
    return (f"*{label}*: γ = {n['gamma']:.4g} (verified {n['verified_norm']:.4g}), σ̄(N22) = "
            f"{n['sigma_np_peak']:.3g}, ‖Wp S‖∞ = {n['wp_s_norm_true_plant']:.3g}; ‖S‖∞ = "
            f"{lp['ms']:.3g}, ‖T‖∞ = {lp['mt']:.3g}, PM = {lp['pm_deg']:.1f}°, ωc = "
            f"{lp['wc']:.3g} rad/s, overshoot {lp['reference_overshoot_pct']:.1f} %, settling "
            f"{lp['reference_settling_time']:.3g} s; over the {fam['grid_members']}-member δ grid "
            f"{stable}, overshoot {lo:.1f} … {hi:.1f} %.")


def _summary(numbers: dict) -> str:
    plain = numbers["thesis_formulation"]
    worst = plain["n11_worst_entry"]
    peak, w_peak = plain["n11_entry_peaks"][worst]
    reverse = "N11[1,0]" if worst == "N11[0,1]" else "N11[0,1]"
    return (
        "H∞ design on the generalized plant of thesis Fig. 4.17 (inputs u_Δ, r, d, u; outputs "
        "y_Δ, e_p = Wp (r − θ_L), e_u = Wu u, y = r − θ_L) with the real uncertainty channels "
        "δ_J (1/J_L) and δ_F (F_vL) of the joint-1 model, Wp = 0.95 (s² + 1.8 s + 10)/(s² + 8 s "
        "+ 0.01), Wu = 1e-2, d = τ_LD [N m]; the controller minimises ‖F_l(P, K)‖∞ over all "
        f"channels.\n\n**Assumptions.** {plain['note']}. Controllers are analysed on the true "
        "plant.\n\n**Why two designs.** In the thesis formulation γ is set by one entry of the "
        f"uncertainty loop, ‖{worst}‖∞ = {peak:.4g} at the torsional resonance ({w_peak:.4g} "
        f"rad/s), while the reverse coupling ‖{reverse}‖∞ is "
        f"{plain['n11_entry_peaks'][reverse][0]:.3g}: the unstructured H∞ norm reads the "
        "lightly damped, real-parametric uncertainty as a large complex block, and the central "
        "controller at that γ leaves the performance channels slack. A constant diagonal "
        "scaling of the Δ channels commutes with Δ = diag(δ_J, δ_F) (μ unchanged) and removes "
        f"this artefact: best D = diag({', '.join(f'{x:.4g}' for x in numbers['dscale'])}) by a "
        "golden-section search on γ.\n\n"
        + _design_sentence("Thesis formulation", plain) + "\n\n"
        + _design_sentence("Constant D-scaling", numbers["constant_dscaling"]) + "\n\n"
        "Neither meets the thesis's Wp (‖Wp S‖∞ > 1): the plant model differs "
        "(docs/models/bosch_scara.md: the "
        "thesis's model is not fully stated and its u is a motor torque, ours the current set "
        "point [A]). " + section_link("robust_hinf_mu", "The μ-analysis section")
        + " analyses the thesis-formulation controller (RS, NP, RP)."
    )


def _analyse(design: Design, points: int, t: np.ndarray) -> tuple[dict, list[dict]]:
    members = _family(design, points, t)
    return {**_norms(design), "loop": _loop_numbers(design),
            "family": _family_numbers(members)}, members


def run(
    *, quick: bool = False, verbose: bool = False, context: Designs | None = None
) -> SectionResult:
    """The §4.6.2 H∞ designs, their closed-loop norms, and the perturbed closed-loop families.

    ``context``: the build's :class:`~robustctl_plants.bosch_scara.designs.Designs` (default: a new
    one).
    """
    study = Designs() if context is None else context
    plain = study.robust_hinf()
    dscale, _ = best_constant_scaling(robust_problem(1))
    scaled = robust_hinf_design(scaling=dscale, backoff=CONSTANT_D_BACKOFF)
    designs = {"thesis formulation": plain, "constant D-scaling": scaled}
    t = max((d.t for d in designs.values()), key=lambda x: x[-1])
    t = t[::4] if quick else t
    points = 3 if quick else 5
    numbers, families = {}, {}
    for (label, d), key in zip(designs.items(), ("thesis_formulation", "constant_dscaling"),
                               strict=True):
        numbers[key], families[label] = _analyse(d, points, t)
        n = numbers[key]
        _log(verbose, f"{label}: gamma = {n['gamma']:.5g}, sigma_NP = {n['sigma_np_peak']:.4g}, "
                      f"overshoot {n['loop']['reference_overshoot_pct']:.1f} %, family stable: "
                      f"{n['family']['all_stable']}")
    numbers["dscale"] = [float(x) for x in dscale]
    w = np.logspace(-3, 4, 300 if quick else 700)
    return SectionResult(
        title="Robust H∞ design on the uncertain joint-1 model (§4.6.2)",
        summary=_summary(numbers) + reproduce("robust_hinf"),
        figures=_figures(designs, families, t, w),
        numbers=numbers, comparisons=_comparisons(numbers), captions=dict(CAPTIONS))
