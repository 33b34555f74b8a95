"""Study section ``jm_sensitivity``: how much of the gap to the thesis is the motor inertia Jm1?

The model keeps Jm1 = 1.075e-2 kg m² as printed in thesis Table A.1 (docs/models/bosch_scara.md
§Corrections), and notes that it reflects to
``Jm1/N1² = 179 kg m²`` at the link, 19.5 × J_L1, and may be a misprint of 1.075e-4. This section
recomputes the key numbers of the study with both values, through the ``overrides`` keyword of the
plant functions (the default model keeps the printed value; every other section uses it):

* open-loop poles of joint 1, its torsional resonance, the reflected inertia and the rigid-body
  gain ``(Km/N)/(J_L + Jm/N²)`` (current set point → link acceleration);
* §4.6.1 mixed-sensitivity designs 1 and 2 (γ, ‖S‖∞, ‖T‖∞, ωc, reference overshoot);
* the §4.6.2 robust H∞ design (γ and the μ_RS, σ_NP, μ_RP peaks);
* a short D-K iteration (peak μ_RP of the best iterate);
* the quadratic LPV γ* over the full (1/J_L, F_vL/J_L) box of §4.6.6.

Comparisons list the value with Jm1 = 1.075e-4 as ``ours`` beside the thesis's printed value; the
note gives the value with the printed Jm1. This is a sensitivity check, not a model change.
"""

from __future__ import annotations

import math
import time

import control as ct
import numpy as np
from matplotlib.figure import Figure

from robustctl.dk import musyn
from robustctl.mu import robust_analysis
from robustctl.plotting import bode, mu_plot, weight_vs_sensitivity
from robustctl.report import section_link
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl_plants.bosch_scara import joint_model, parameters
from robustctl_plants.bosch_scara.designs import JM_CASES as CASES
from robustctl_plants.bosch_scara.designs import (
    JM_CORRECTED,
    JM_PRINTED,
    Designs,
    jm_settings,
    lpv_quadratic_gammas,
)
from robustctl_plants.bosch_scara.problems import (
    mixsyn_weight,
    robust_problem,
    robust_weights,
)
from robustctl_plants.bosch_scara.sections import reproduce

__all__ = ["CASES", "JM_CORRECTED", "JM_PRINTED", "THESIS", "case_numbers", "run"]

LABELS = {"printed": "Jm1 = 1.075e-2 (printed)", "suspected": "Jm1 = 1.075e-4 (suspected)"}

#: Thesis printed values (docs/models/bosch_scara.md): §4.6.1 designs (γ, ‖S‖∞, ‖T‖∞, ωc),
#: §4.6.2 μ peaks, §4.6.3 D-K μ_RP peak. The thesis prints no γ for §4.6.2 and no LPV γ.
THESIS = {
    "mixsyn1": {"gamma": 0.9856, "ms": 1.15, "mt": 1.0, "wc": 9.96},
    "mixsyn2": {"gamma": 1.32, "ms": 1.35, "mt": 1.3, "wc": 15.30},
    "robust": {"mu_rs": 0.90675, "sigma_np": 0.94998, "mu_rp": 1.7584},
    "dk": {"mu_rp": 0.97512},
}
#: within this factor of the thesis's value a gap counts as closed (summary verdicts only)
CLOSED = 1.25

CAPTIONS = {
    "open_loop_bode": "Open loop u (current set point) → θ_L of joint 1 at the nominal J_L, "
    "with the printed Jm1 and the suspected misprint.",
    "design1_sensitivity": "§4.6.1 design 1 on the true plant: |S| (solid) and |T| (dashed) for "
    "both Jm1 values, against 1/|wP1|.",
    "robust_hinf_mu": "μ_RS, σ_NP and μ_RP of the §4.6.2 robust H∞ design (each Jm1 value with "
    "its own controller); upper bounds solid, lower dashed.",
}


_log = section_logger("jm_sensitivity")


def open_loop(overrides) -> dict:
    """Poles, torsional resonance, reflected inertia and rigid-body gain of joint 1 (nominal J_L).

    ``undamped_resonance`` is the closed form ``√(Ks (N²/Jm + 1/J_L))`` of the two-mass system
    driven by an ideal current (no friction, back-EMF or current loop); ``rigid_body_gain`` is
    ``(Km/N)/(J_L + Jm/N²)`` [rad/s² per A], the low-frequency ``s² θ_L/i`` of that system.
    """
    p = parameters(1, overrides=overrides)
    N, Jm, JL, Ks, Km = (p[k].value for k in ("N", "Jm", "JL", "Ks", "Km"))
    poles = np.sort_complex(ct.poles(joint_model(1, overrides=overrides)))
    pair = poles[np.argmax(np.abs(poles.imag))]
    reflected = Jm / N**2
    return {
        "Jm": Jm,
        "JL": JL,
        "poles": [[float(z.real), float(z.imag)] for z in poles],
        "resonance_rad_s": float(abs(pair)),
        "resonance_hz": float(abs(pair) / (2 * math.pi)),
        "resonance_damping": float(-pair.real / abs(pair)),
        "undamped_resonance_rad_s": math.sqrt(Ks * (1 / reflected + 1 / JL)),
        "reflected_inertia": reflected,
        "reflected_over_JL": reflected / JL,
        "rigid_body_gain": (Km / N) / (JL + reflected),
    }


def _mixsyn(overrides, study: Designs) -> tuple[dict, dict]:
    """Numbers and designs of §4.6.1 designs 1 and 2."""
    designs = {n: study.mixsyn(n, overrides=overrides) for n in (1, 2)}
    nums = {
        f"mixsyn{n}": {
            "gamma": d.hinf.gamma,
            "ms": d.loop.ms,
            "mt": d.loop.mt,
            "wc": d.loop.wc,
            "pm_deg": d.loop.pm,
            "overshoot_pct": d.reference.overshoot,
            "stable": bool(d.loop.stable),
        }
        for n, d in designs.items()
    }
    return nums, designs


def _robust(overrides, omega, study: Designs) -> tuple[dict, object]:
    """γ of the §4.6.2 H∞ design and the RS/NP/RP peaks of its closed loop."""
    design = study.robust_hinf(overrides=overrides)
    prob = robust_problem(1, overrides=overrides)
    ra = robust_analysis(prob.generalized.close(design.K), omega=omega, uncertain=prob.uncertain)
    nums = {
        "gamma": design.hinf.gamma,
        "mu_rs": ra.rs.peak_upper,
        "mu_rs_lower": ra.rs.peak_lower,
        "sigma_np": ra.np.peak_upper,
        "mu_rp": ra.rp.peak_upper,
        "mu_rp_lower": ra.rp.peak_lower,
        "omega_rp_peak": ra.rp.omega_peak,
        "wc": design.loop.wc,
        "stable": bool(design.loop.stable),
    }
    return nums, ra


def _dk(overrides, omega, max_iter: int, omega_check=None) -> dict:
    """Peak μ_RP (upper bound) of the best D-K iterate, from the H∞ start.

    The iteration's own peak is on its (coarse) grid; with ``omega_check`` the best controller
    is re-analysed on the union of both grids, so a peak between grid points is not lost.
    """
    prob = robust_problem(1, overrides=overrides)
    dk = musyn(prob.generalized, omega=omega, max_iter=max_iter, method="dk", verbose=False)
    ra = dk.analysis
    if omega_check is not None:
        grid = np.union1d(omega, omega_check)
        ra = robust_analysis(prob.generalized.close(dk.K), omega=grid)
    return {
        "rechecked_points": int(ra.rp.omega.size),
        "mu_rp": ra.rp.peak_upper,
        "omega_rp_peak": ra.rp.omega_peak,
        "mu_rp_dk_grid": dk.best.peak_mu_upper,
        "mu_rp_start": dk.iterations[0].peak_mu_upper,
        "best_iterate": dk.best_index,
        "iterates": len(dk.iterations),
        "controller_order": int(dk.K.nstates),
        "stop_reason": dk.stop_reason,
    }


def _dgk(overrides, study: Designs) -> dict:
    """Peak μ_RP of the D,G-K design (mixed-μ synthesis, the mu_synthesis section's settings)."""
    res = study.dgk(overrides=overrides).dk
    return {
        "mu_rp": res.analysis.rp.peak_upper,
        "mu_rp_lower": res.analysis.rp.peak_lower,
        "best_iterate": res.best_index,
        "iterates": len(res.iterations),
        "controller_order": int(res.K.nstates),
        "stop_reason": res.stop_reason,
        "grid_points": int(res.omega.size),
    }


def case_numbers(
    case: str, *, quick: bool = False, verbose: bool = False, study: Designs | None = None
) -> tuple[dict, dict]:
    """Every number of one case (``"printed"`` or ``"suspected"``) and the objects to plot.

    The H∞ designs come from ``study`` (default: a new
    :class:`~robustctl_plants.bosch_scara.designs.Designs`), so the printed case reuses the other
    sections' designs within a build.
    """
    overrides, cfg = CASES[case], jm_settings(quick)
    study = Designs() if study is None else study
    t0 = time.perf_counter()
    nums = {"open_loop": open_loop(overrides)}
    mix, mixsyn = _mixsyn(overrides, study)
    nums.update(mix)
    nums["robust"], ra = _robust(overrides, cfg["mu_omega"], study)
    nums["dk"] = _dk(overrides, cfg["dk_omega"], cfg["dk_max_iter"],
                     cfg["mu_omega"] if cfg["dk_recheck"] else None)
    nums["lpv"] = lpv_quadratic_gammas(overrides)
    if case == "suspected" and not quick:
        nums["dgk"] = _dgk(overrides, study)
    nums["seconds"] = time.perf_counter() - t0
    _log(verbose, f"{LABELS[case]}: design 1 gamma {nums['mixsyn1']['gamma']:.4g}, robust "
                  f"gamma {nums['robust']['gamma']:.4g}, mu_RP {nums['robust']['mu_rp']:.4g}, "
                  f"D-K mu_RP {nums['dk']['mu_rp']:.4g}, LPV gamma* "
                  f"{nums['lpv']['gamma_opt_full_box']:.4g} ({nums['seconds']:.1f} s)")
    return nums, {"designs": mixsyn, "analysis": ra}


# (group, key, label, unit, source) of every compared quantity, in table order
ROWS = (
    ("open_loop", "reflected_inertia", "Jm1/N1² (reflected motor inertia)", "kg m²",
     "thesis Table A.1"),
    ("open_loop", "resonance_rad_s", "torsional resonance ωn (pole-pair modulus)", "rad/s",
     "thesis Table A.1"),
    ("open_loop", "resonance_damping", "torsional resonance damping ζ", "",
     "thesis Table A.1"),
    ("open_loop", "rigid_body_gain", "rigid-body gain (Km/N)/(J_L + Jm/N²)", "rad/s²/A",
     "thesis Table A.1"),
    *[(f"mixsyn{n}", key, f"§4.6.1 design {n}: {name}", unit, "thesis §4.6.1")
      for n in (1, 2)
      for key, name, unit in (("gamma", "γ", ""), ("ms", "‖S‖∞", ""), ("mt", "‖T‖∞", ""),
                              ("wc", "ωc", "rad/s"), ("overshoot_pct", "overshoot", "%"))],
    ("robust", "gamma", "§4.6.2 robust H∞: γ", "", "thesis §4.6.2"),
    ("robust", "mu_rs", "§4.6.2 robust H∞: peak μ_RS", "", "thesis §4.6.2"),
    ("robust", "sigma_np", "§4.6.2 robust H∞: peak σ_NP", "", "thesis §4.6.2"),
    ("robust", "mu_rp", "§4.6.2 robust H∞: peak μ_RP", "", "thesis §4.6.2"),
    ("dk", "mu_rp", "D-K: peak μ_RP (best iterate)", "", "thesis §4.6.3"),
    ("lpv", "gamma_opt_full_box", "LPV γ* over the full box", "", "thesis §4.6.6"),
    ("lpv", "gamma_opt_centre", "LPV γ* at the box centre (frozen)", "", "thesis §4.6.6"),
)


def _reference(group: str, key: str) -> float | None:
    return THESIS.get(group, {}).get(key)


def _comparisons(cases: dict) -> list[Comparison]:
    out = []
    for group, key, label, unit, source in ROWS:
        printed, suspected = cases["printed"][group][key], cases["suspected"][group][key]
        ref = _reference(group, key)
        note = f"printed Jm1 gives {printed:.4g}"
        if group == "dk":
            note += (f"; at most {cases['suspected']['dk']['iterates'] - 1} D-K step(s), peak "
                     f"over {cases['suspected']['dk']['rechecked_points']} frequencies")
        out.append(Comparison(label, float(suspected), ref, unit, note,
                              source if ref is not None else f"ours ({source} prints none)"))
    g = cases["suspected"].get("dgk")
    if g is not None:
        out.append(Comparison(
            "D,G-K (mixed-μ synthesis): peak μ_RP (best iterate)", float(g["mu_rp"]),
            _reference("dk", "mu_rp"), "",
            f"suspected Jm1 only; complex D-K there: {cases['suspected']['dk']['mu_rp']:.4g}; "
            f"{g['iterates'] - 1} D,G-K step(s) on {g['grid_points']} frequencies",
            "thesis §4.6.3"))
    return out


def _gap(value: float, ref: float) -> float:
    """Multiplicative distance ``max(v/r, r/v)`` between two positive numbers (inf otherwise)."""
    if not (value > 0 and ref > 0):
        return math.inf
    return max(value / ref, ref / value)


def verdicts(cases: dict) -> list[dict]:
    """Per thesis-printed quantity: the gap factor to the thesis for both Jm1 values, and a word."""
    out = []
    for group, key, label, _unit, _source in ROWS:
        ref = _reference(group, key)
        if ref is None:
            continue
        g_p = _gap(cases["printed"][group][key], ref)
        g_s = _gap(cases["suspected"][group][key], ref)
        word = ("close with both" if max(g_p, g_s) <= CLOSED else "closed" if g_s <= CLOSED
                else "narrowed" if g_s < g_p else "unchanged" if g_s == g_p else "widened")
        out.append({"quantity": label, "thesis": ref, "gap_printed": g_p, "gap_suspected": g_s,
                    "verdict": word})
    return out


def _fmt(x: float) -> str:
    return f"{x:.4g}" if math.isfinite(x) else "—"


def _table(cases: dict) -> str:
    lines = ["| quantity | Jm1 = 1.075e-2 (printed) | Jm1 = 1.075e-4 | thesis |",
             "|---|---|---|---|"]
    for group, key, label, unit, _source in ROWS:
        ref = _reference(group, key)
        u = f" [{unit}]" if unit else ""
        lines.append(f"| {label}{u} | {_fmt(cases['printed'][group][key])} | "
                     f"{_fmt(cases['suspected'][group][key])} | "
                     f"{_fmt(ref) if ref is not None else '—'} |")
    return "\n".join(lines)


def _reading(cases: dict, verdict: list[dict]) -> str:
    """Plain conclusions, each drawn from the numbers (not written for one outcome)."""
    p, s = cases["printed"], cases["suspected"]
    ratio = {c: cases[c]["lpv"]["gamma_opt_full_box"] / cases[c]["lpv"]["gamma_opt_centre"]
             for c in CASES}
    out = [f"Over the full LPV box the quadratic γ* is {ratio['printed']:.3g} × the centre "
           f"plant's with the printed Jm1 ({p['lpv']['gamma_opt_full_box']:.3g}) and "
           f"{ratio['suspected']:.3g} × with the suspected one "
           f"({s['lpv']['gamma_opt_full_box']:.3g})"]
    if ratio["printed"] > 10 and ratio["suspected"] < 2:
        out[-1] += ": the large reflected inertia is what makes the full-box LPV design " \
                   "impractical; with the lighter motor one Lyapunov matrix covers the box"
    out[-1] += "."
    out.append(f"The unscaled §4.6.2 H∞ γ (the thesis prints none) goes from "
               f"{p['robust']['gamma']:.3g} to {s['robust']['gamma']:.3g}.")
    out.append(_floor_remark(cases))
    open_ = [v["quantity"] for v in verdict if v["gap_suspected"] > CLOSED]
    if open_:
        out.append(f"Still more than ×{CLOSED:g} from the thesis with Jm1 = {JM_CORRECTED:g}, "
                   "so not explained by the inertia: " + ", ".join(open_) + ".")
    if any(v["quantity"].startswith("§4.6.1") for v in verdict if v["gap_suspected"] > CLOSED):
        out.append("For the mixed-sensitivity designs the explanation of "
                   + section_link("nominal_mixsyn", "the nominal mixed-sensitivity section")
                   + " stands: our input u is the current set point [A] with wu = 1 on it, and the "
                   "thesis's model is not fully stated (docs/models/bosch_scara.md).")
    out.append("This is a sensitivity check: no model number is changed to match the thesis.")
    return " ".join(out)


def _floor_remark(cases: dict) -> str:
    """Where the D-K peaks sit, against the floor |Wp(j∞)| that every loop has (S → 1)."""
    Wp = robust_weights()[0]
    num, den = np.trim_zeros(Wp.num[0][0], "f"), np.trim_zeros(Wp.den[0][0], "f")
    floor = abs(num[0] / den[0]) if num.size == den.size else 0.0  # biproper: ratio of leads
    parts = [f"{LABELS[c]}: {cases[c]['dk']['mu_rp']:.4g} at {cases[c]['dk']['omega_rp_peak']:.3g} "
             "rad/s" for c in CASES]
    return (f"The best D-K controller's peak μ_RP is {'; '.join(parts)}; the high-frequency "
            f"floor of the performance channel is |Wp(j∞)| = {floor:.4g} (S → 1), the thesis's "
            f"σ_NP {THESIS['robust']['sigma_np']:g} sits on it.")


def _summary(cases: dict, verdict: list[dict]) -> str:
    op, os_ = cases["printed"]["open_loop"], cases["suspected"]["open_loop"]
    by_word: dict[str, list[str]] = {}
    for v in verdict:
        by_word.setdefault(v["verdict"], []).append(
            f"{v['quantity']} (×{v['gap_printed']:.3g} → ×{v['gap_suspected']:.3g})")
    said = "; ".join(f"**{w}**: " + ", ".join(q) for w, q in by_word.items())
    return (
        "Sensitivity of the study to the motor inertia of joint 1. Thesis Table A.1 prints "
        f"Jm1 = {JM_PRINTED:g} kg m², which reflects to Jm1/N1² = {op['reflected_inertia']:.4g} "
        f"kg m² at the link, {op['reflected_over_JL']:.3g} × the nominal J_L = {op['JL']:.4g} "
        f"kg m² (docs/models/bosch_scara.md). With the suspected misprint {JM_CORRECTED:g} it is "
        f"{os_['reflected_inertia']:.4g} kg m² ({os_['reflected_over_JL']:.3g} × J_L). The "
        "default model, and every other section, keeps the printed value; here the model "
        f"functions get `overrides={{'Jm': {JM_CORRECTED:g}}}` and nothing else changes "
        "(weights, ranges, grids).\n\n"
        f"**Open loop.** The torsional pair moves from {op['resonance_rad_s']:.4g} rad/s "
        f"(ζ = {op['resonance_damping']:.3g}) to {os_['resonance_rad_s']:.4g} rad/s "
        f"(ζ = {os_['resonance_damping']:.3g}); the undamped two-mass closed form "
        "√(Ks (N²/Jm + 1/J_L)) gives "
        f"{op['undamped_resonance_rad_s']:.4g} and {os_['undamped_resonance_rad_s']:.4g} rad/s "
        "(friction, back-EMF and the current loop damp and lower the measured pair). The "
        f"rigid-body gain (Km/N)/(J_L + Jm/N²) goes from {op['rigid_body_gain']:.3g} to "
        f"{os_['rigid_body_gain']:.3g} rad/s² per A.\n\n"
        + _table(cases)
        + _dgk_remark(cases)
        + "\n\n**What changes** (gap factor max(ours/thesis, thesis/ours) with the printed → "
        f"the suspected Jm1; 'closed': within ×{CLOSED:g} with the suspected value only): "
        f"{said}.\n\n"
        + _reading(cases, verdict)
    )


def _dgk_remark(cases: dict) -> str:
    g = cases["suspected"].get("dgk")
    if g is None:
        return "\n\nD,G-K (mixed-μ synthesis) with the suspected Jm1 runs in the full report only."
    return (
        f"\n\n**D,G-K** (mixed-μ synthesis) with the suspected Jm1: peak μ_RP ∈ "
        f"[{g['mu_rp_lower']:.4g}, {g['mu_rp']:.4g}] (best of {g['iterates'] - 1} step(s), a "
        f"{g['controller_order']}-state controller, stop: {g['stop_reason']}) against complex "
        f"D-K's {cases['suspected']['dk']['mu_rp']:.4g} and the thesis's "
        f"{_reference('dk', 'mu_rp'):.4g}."
    )


def _figures(cases: dict, objects: dict, quick: bool) -> dict[str, Figure]:
    w = np.logspace(-2, 4, 400 if quick else 1000)
    plants = {LABELS[c]: joint_model(1, overrides=CASES[c])[0, 0] for c in CASES}
    S = {LABELS[c]: objects[c]["designs"][1].loops.S for c in CASES}
    T = {LABELS[c]: objects[c]["designs"][1].loops.T for c in CASES}
    ws = np.logspace(-4, 4, 300 if quick else 800)
    return {
        "open_loop_bode": bode(plants, w, title="Joint 1 open loop u → θ_L (nominal J_L)"),
        "design1_sensitivity": weight_vs_sensitivity(
            S, mixsyn_weight(1), ws, complementary=T,
            title="§4.6.1 design 1: sensitivity for both Jm1 values"),
        "robust_hinf_mu": mu_plot({LABELS[c]: objects[c]["analysis"] for c in CASES},
                                  which=("rs", "np", "rp"),
                                  title="§4.6.2 robust H∞ design: μ for both Jm1 values"),
    }


def run(
    *, quick: bool = False, verbose: bool = False, context: Designs | None = None
) -> SectionResult:
    """Recompute the study's key numbers with Jm1 = 1.075e-4 beside the printed 1.075e-2.

    ``context``: the build's :class:`~robustctl_plants.bosch_scara.designs.Designs` (default: a new
    one).
    """
    t0 = time.perf_counter()
    study = Designs() if context is None else context
    cases, objects = {}, {}
    for case in CASES:
        cases[case], objects[case] = case_numbers(case, quick=quick, verbose=verbose,
                                                  study=study)
    verdict = verdicts(cases)
    cfg = jm_settings(quick)
    numbers = {
        f"Jm_{case}": nums for case, nums in cases.items()
    } | {
        "verdicts": verdict,
        "settings": {"mu_omega_points": int(cfg["mu_omega"].size),
                     "dk_omega_points": int(cfg["dk_omega"].size),
                     "dk_max_iter": cfg["dk_max_iter"], "closed_within_factor": CLOSED},
    }
    figures = _figures(cases, objects, quick)
    numbers["seconds"] = time.perf_counter() - t0
    _log(verbose, f"done in {numbers['seconds']:.1f} s")
    return SectionResult(
        title="Sensitivity to the motor inertia Jm1 (printed 1.075e-2 vs suspected 1.075e-4)",
        summary=_summary(cases, verdict) + reproduce("jm_sensitivity"),
        figures=figures, numbers=numbers,
        comparisons=_comparisons(cases), captions=dict(CAPTIONS))
