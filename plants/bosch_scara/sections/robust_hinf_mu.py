"""Study section ``robust_hinf_mu``: μ-analysis of the §4.6.2 H∞ design of joint 1.

The H∞ controller of :func:`robustctl_plants.bosch_scara.problems.robust_hinf_design` (generalized
plant of
thesis Fig. 4.17, real δ_J on 1/J_L and δ_F on F_vL) closes ``N = F_l(P, K)``; the section computes
the mixed real/complex μ bounds of robust stability (μ_Δ(N11)), nominal performance (σ̄(N22)) and
robust performance (μ_Δe(N), Δe = diag(δ_J, δ_F, Δp) with Δp 2 × 2 for w = (r, d) and
z = (e_p, e_u)) — thesis Figs. 4.19–4.20 — the destabilising worst-case parameters, and the
worst-case performance as the uncertainty grows to the RS limit (thesis Fig. 4.38).

Worst-case check: the μ lower bound at the RS peak comes with a real Δ = diag(δ_J, δ_F) of size
1/μ that makes I − N11(jω)Δ singular. Turned into physical J_L, F_vL and substituted in the joint
model, the loop closed with K must have a pole at ±jω (reported as |Re λ|/|λ|).
"""

from __future__ import annotations

import time

import control as ct
import numpy as np
from matplotlib.figure import Figure

from robustctl.mu import robust_analysis, worst_case_gain_curve
from robustctl.plotting import mu_plot
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl_plants.bosch_scara.designs import Designs, robust_hinf_mu_grids
from robustctl_plants.bosch_scara.problems import robust_problem
from robustctl_plants.bosch_scara.sections import reproduce

__all__ = ["THESIS", "closed_loop_poles_at", "run"]

#: Thesis §4.6.2 printed peaks (docs/models/bosch_scara.md §Comparing with the thesis's numbers)
THESIS = {"rs": 0.90675, "np": 0.94998, "rp": 1.7584}
CAPTIONS = {
    "fig4_19_robust_stability": "Robust stability of the H∞ design: μ_Δ(N11) upper (solid) and "
    "lower (dashed) bounds for the real parametric Δ = diag(δ_J, δ_F) (thesis Fig. 4.19). For a "
    "purely real Δ the lower bound is 0 except at the critical frequencies, where a real δ can "
    "make det(I − N11 Δ) vanish; it is drawn only where it is positive, and the upper bound is "
    "the guaranteed one.",
    "fig4_20_performance": "Nominal performance σ̄(N22) and robust performance μ_Δe(N), "
    "Δe = diag(δ_J, δ_F, Δp) (thesis Fig. 4.20).",
    "fig4_38_worst_case_performance": "Worst-case weighted performance gain of the H∞ design as "
    "the uncertainty grows from 0 to the robust-stability limit (thesis Fig. 4.38): guaranteed "
    "(μ upper bound) and reached by a concrete perturbation.",
}
WHY_DIFFERENT = (
    "The thesis's values come from MATLAB on a model it does not fully state (a 5-state open "
    "loop is implied); ours are for the model of docs/models/bosch_scara.md and this "
    "package's H∞ controller."
)


_log = section_logger("robust_hinf_mu")


def closed_loop_poles_at(prob, K, physical: dict) -> np.ndarray:
    """Poles of the joint-1 loop ``u = K (r − θ_L)`` with the named parameters at ``physical``."""
    G = prob.uncertain.substitute(physical)
    Gu = ct.ss(G.A, G.B[:, :1], G.C, G.D[:, :1])  # u -> θ_L (τ_LD does not change the poles)
    return ct.poles(ct.feedback(Gu * K, 1))


def worst_case_pole(prob, K, analysis) -> dict:
    """The pole of the worst-case loop closest to the imaginary axis, against the μ frequency."""
    wc = analysis.rs_worst_case
    poles = closed_loop_poles_at(prob, K, wc.physical)
    i = int(np.argmin(np.abs(poles.real) / np.abs(poles)))
    lam = poles[i]
    return {
        "pole_re": float(lam.real),
        "pole_im": float(abs(lam.imag)),
        "re_over_abs": float(abs(lam.real) / abs(lam)),
        "omega_mu": float(wc.omega),
        "frequency_error": float(abs(abs(lam.imag) - wc.omega) / wc.omega),
    }


def _gain_figure(curve) -> Figure:
    fig = Figure(figsize=(6.4, 4.0))
    ax = fig.add_subplot()
    finite = np.isfinite(curve.upper)
    ax.plot(curve.levels[finite], curve.upper[finite], "C0-o", label="guaranteed (μ upper bound)")
    ax.plot(curve.levels, curve.lower, "C1--s", label="reached by a perturbation")
    ax.axvline(curve.rs_limit, color="0.5", ls=":", label=f"RS limit {curve.rs_limit:.3g}")
    ax.axvline(1.0, color="0.7", ls="-", lw=0.8)
    ax.set_xlabel("uncertainty level (fraction of the modelled uncertainty)")
    ax.set_ylabel("worst-case weighted gain ‖F_u(N, Δ)‖∞")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return fig


def _comparisons(ra) -> list[Comparison]:
    rows = [
        ("RS: peak μ_Δ(N11) (upper bound)", ra.rs.peak_upper, THESIS["rs"]),
        ("NP: peak σ̄(N22)", ra.np.peak_upper, THESIS["np"]),
        ("RP: peak μ_Δe(N) (upper bound)", ra.rp.peak_upper, THESIS["rp"]),
    ]
    out = [Comparison(q, float(v), ref, "", WHY_DIFFERENT, "thesis §4.6.2") for q, v, ref in rows]
    out += [
        Comparison(
            "RS: peak μ lower bound",
            float(ra.rs.peak_lower),
            None,
            "",
            "certified by a destabilising real Δ",
            "this package",
        ),
        Comparison("RP: peak μ lower bound", float(ra.rp.peak_lower), None, "", "", "this package"),
        Comparison(
            "RS margin 1/μ",
            float(ra.margins["rs"]),
            1 / THESIS["rs"],
            "×",
            WHY_DIFFERENT,
            "thesis §4.6.2 (1/0.90675)",
        ),
    ]
    return out


def _numbers(design, ra, check, curve, n_omega: int) -> dict:
    wc = ra.rs_worst_case
    return {
        "omega_points": n_omega,
        "controller_order": int(design.K.nstates),
        "gamma": float(design.hinf.gamma),
        "rs": {
            "peak_upper": ra.rs.peak_upper,
            "peak_lower": ra.rs.peak_lower,
            "omega_peak": ra.rs.omega_peak,
            "omega_peak_lower": ra.rs.omega_peak_lower,
        },
        "np": {"peak": ra.np.peak_upper, "omega_peak": ra.np.omega_peak},
        "rp": {
            "peak_upper": ra.rp.peak_upper,
            "peak_lower": ra.rp.peak_lower,
            "omega_peak": ra.rp.omega_peak,
        },
        "margins": {k: float(v) for k, v in ra.margins.items()},
        "rs_worst_case": {
            "omega": wc.omega,
            "delta": {k: float(np.real(v)) for k, v in wc.values.items()},
            "physical": {k: float(np.real(v)) for k, v in wc.physical.items()},
        },
        "rp_worst_case_delta": {k: float(np.real(v)) for k, v in ra.worst_case.values.items()},
        "worst_case_pole": check,
        "worst_case_gain": {
            "levels": curve.levels.tolist(),
            "upper": [float(x) for x in curve.upper],
            "lower": [float(x) for x in curve.lower],
            "rs_limit": curve.rs_limit,
        },
    }


def _summary(ra, check, curve) -> str:
    wc = ra.rs_worst_case
    phys = {k: float(np.real(v)) for k, v in wc.physical.items()}
    delta = {k: float(np.real(v)) for k, v in wc.values.items()}
    lines = [
        "Mixed real/complex μ-analysis of the §4.6.2 H∞ controller on the joint-1 generalized "
        "plant (real δ_J, δ_F; full 2×2 performance block for w = (r, d), z = (e_p, e_u)).",
        "",
        *[f"- {s}" for s in ra.statements],
        f"- Worst case at the RS margin: δ_J = {delta.get('JL1', np.nan):.4g}, "
        f"δ_F = {delta.get('FvL1', np.nan):.4g} (J_L = {phys.get('JL1', np.nan):.4g} kg m², "
        f"F_vL = {phys.get('FvL1', np.nan):.4g} N m s/rad); closing the loop with them puts a "
        f"pole at {check['pole_re']:.2e} ± {check['pole_im']:.6g}j "
        f"(|Re λ|/|λ| = {check['re_over_abs']:.1e}) against the μ frequency "
        f"{check['omega_mu']:.6g} rad/s.",
        "- The worst-case weighted gain grows from σ̄(N22) at zero uncertainty to infinity at "
        f"the RS limit ({curve.rs_limit:.3g} × the modelled uncertainty).",
        "",
        f"Thesis §4.6.2 prints 0.90675 / 0.94998 / 1.7584 (RS / NP / RP). {WHY_DIFFERENT}",
    ]
    return "\n".join(lines)


def _figures(ra, curve) -> dict:
    return {
        "fig4_19_robust_stability": mu_plot(
            ra, design="H∞", which=("rs",), title="Robust stability, H∞ design"
        ),
        "fig4_20_performance": mu_plot(
            ra, design="H∞", which=("np", "rp"), title="Nominal and robust performance, H∞ design"
        ),
        "fig4_38_worst_case_performance": _gain_figure(curve),
    }


def run(
    *, quick: bool = False, verbose: bool = False, context: Designs | None = None
) -> SectionResult:
    """RS/NP/RP μ-analysis of the robust H∞ design, worst case and performance degradation.

    ``context``: the build's :class:`~robustctl_plants.bosch_scara.designs.Designs` (default: a new
    one).
    """
    study = Designs() if context is None else context
    t0 = time.perf_counter()
    grids = robust_hinf_mu_grids(quick)
    omega, omega_wc = grids["omega"], grids["omega_wc"]
    design = study.robust_hinf()
    prob = robust_problem(1)
    N = prob.generalized.close(design.K)
    _log(verbose, f"H-inf controller: {design.K.nstates} states, gamma {design.hinf.gamma:.4g}")
    ra = robust_analysis(N, omega=omega, uncertain=prob.uncertain)
    for line in ra.statements:
        _log(verbose, line)
    check = worst_case_pole(prob, design.K, ra)
    _log(
        verbose,
        f"worst case: pole {check['pole_re']:.3g} ± {check['pole_im']:.6g}j "
        f"(|Re|/|λ| = {check['re_over_abs']:.2e}), μ frequency {check['omega_mu']:.6g}",
    )
    curve = worst_case_gain_curve(N, omega=omega_wc, n_levels=grids["n_levels"], verbose=verbose)
    numbers = _numbers(design, ra, check, curve, int(omega.size))
    numbers["seconds"] = time.perf_counter() - t0
    _log(verbose, f"done in {numbers['seconds']:.1f} s")
    return SectionResult(
        title="μ-analysis of the robust H∞ design (thesis §4.6.2, Figs. 4.19, 4.20, 4.38)",
        summary=_summary(ra, check, curve) + reproduce("robust_hinf_mu"),
        figures=_figures(ra, curve),
        numbers=numbers,
        comparisons=_comparisons(ra),
        captions=dict(CAPTIONS),
    )
