"""Study section ``nominal_mixsyn``: S/KS mixed-sensitivity designs on the nominal joint-1 model.

Thesis §4.6.1 (Figs. 4.11–4.12): ``min ‖[wP S; wu KS]‖∞`` with ``wP1`` (design 1, tracking) and
``wP2`` (design 2, steeper, for disturbance rejection), ``wu = 1``. The joint's integrator makes
the S/KS problem violate A4 (shown, with the error message); the design model moves it to
``-1e-4`` rad/s and every number below is computed with the controller on the *true* plant.
"""

from __future__ import annotations

import control as ct
import numpy as np
from matplotlib.figure import Figure

from robustctl.errors import AssumptionError
from robustctl.hinf import augw, hinfsyn
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl_plants.bosch_scara.designs import Designs
from robustctl_plants.bosch_scara.problems import (
    DEFAULT_SHIFT,
    Design,
    mixsyn_problem,
    mixsyn_weight,
)
from robustctl_plants.bosch_scara.sections import reproduce

__all__ = ["THESIS", "run"]

#: Thesis §4.6.1 printed values: γ, ‖S‖∞, ‖T‖∞, ωc [rad/s]
THESIS = {1: (0.9856, 1.15, 1.0, 9.96), 2: (1.32, 1.35, 1.3, 15.30)}
CAPTIONS = {
    "fig4_11_sensitivity_vs_weight": "|S(jω)| of designs 1 and 2 on the true plant (solid) and "
    "the bounds 1/|wP1|, 1/|wP2| (dashed); thesis Fig. 4.11.",
    "fig4_12_step_responses": "Reference step r → θ_L (top) and load-torque step τ_LD = 1 N m "
    "→ θ_L (bottom) on the true plant; thesis Fig. 4.12.",
    "loop_gain_bode": "Loop gain L = G K of both designs on the true plant.",
}


_log = section_logger("nominal_mixsyn")


def _a4_failure() -> str:
    """The error hinfsyn raises on the true (unshifted) S/KS problem."""
    prob = mixsyn_problem(1)
    try:
        hinfsyn(augw(prob.G_true, prob.weight, 1.0), 1, 1)
    except AssumptionError as exc:
        return str(exc)
    return "no assumption failed (unexpected: the model's integrator should violate A4)"


def _omega(quick: bool) -> np.ndarray:
    return np.logspace(-4, 4, 300 if quick else 800)


def _sensitivity_figure(designs: dict[int, Design], w: np.ndarray) -> Figure:
    fig = Figure(figsize=(7.0, 4.5), layout="constrained")
    ax = fig.subplots()
    for n, d in designs.items():
        S = np.abs(d.loops.S(1j * w)).ravel()
        inv_w = 1.0 / np.abs(mixsyn_weight(n)(1j * w)).ravel()
        (line,) = ax.loglog(w, S, label=f"|S| design {n}")
        ax.loglog(w, inv_w, "--", color=line.get_color(), label=f"1/|wP{n}|")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("Frequency ω [rad/s]")
    ax.set_ylabel("Magnitude [-]")
    ax.set_title("Joint 1: sensitivity and inverse performance weights")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def _step_figure(designs: dict[int, Design]) -> Figure:
    fig = Figure(figsize=(7.0, 6.0), layout="constrained")
    ax_r, ax_d = fig.subplots(2, 1)
    for n, d in designs.items():
        t = d.t
        ax_r.plot(t, ct.step_response(d.loops.T, T=t).outputs.ravel(), label=f"design {n}")
        ax_d.plot(t, ct.step_response(d.loops.SGd, T=t).outputs.ravel(), label=f"design {n}")
    ax_r.axhline(1.0, color="0.6", lw=0.8)
    ax_r.set_ylabel("θ_L [rad] (r = 1 rad)")
    ax_d.set_ylabel("θ_L [rad] (τ_LD = 1 N m)")
    for ax in (ax_r, ax_d):
        ax.set_xlabel("Time t [s]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    ax_r.set_title("Reference step")
    ax_d.set_title("Load-torque disturbance step")
    return fig


def _loop_figure(designs: dict[int, Design], w: np.ndarray) -> Figure:
    fig = Figure(figsize=(7.0, 5.5), layout="constrained")
    ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    for n, d in designs.items():
        L = (d.plant[0, 0](1j * w) * d.K(1j * w)).ravel()
        ax_m.loglog(w, np.abs(L), label=f"design {n} (ωc = {d.loop.wc:.3g} rad/s)")
        ax_p.semilogx(w, np.degrees(np.unwrap(np.angle(L))), label=f"design {n}")
    ax_m.axhline(1.0, color="0.6", lw=0.8)
    ax_p.axhline(-180.0, color="0.6", lw=0.8)
    ax_m.set_ylabel("|L(jω)| [-]")
    ax_p.set_ylabel("∠L(jω) [deg]")
    ax_p.set_xlabel("Frequency ω [rad/s]")
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.3)
    ax_m.legend(fontsize="small")
    ax_m.set_title("Loop gain on the true plant")
    return fig


def _design_numbers(d: Design) -> dict:
    r, s = d.reference, d.disturbance
    return {
        "gamma": d.hinf.gamma,
        "gamma_lower": d.hinf.gamma_lower,
        "verified_norm": d.hinf.verified_norm,
        "synthesis_iterations": d.hinf.iterations,
        "controller_order": d.K.nstates,
        "ms": d.loop.ms, "mt": d.loop.mt, "gm": d.loop.gm, "pm_deg": d.loop.pm,
        "wc": d.loop.wc, "bandwidth": d.loop.bandwidth, "stable_true_plant": d.loop.stable,
        "reference_overshoot_pct": r.overshoot, "reference_rise_time": r.rise_time,
        "reference_settling_time": r.settling_time,
        "disturbance_peak": s.peak, "disturbance_peak_time": s.peak_time,
        "disturbance_steady_state": s.steady_state,
        "disturbance_settling_time": s.settling_time,
        "step_horizon": float(d.t[-1]),
        "controller_poles": [[float(p.real), float(p.imag)]
                             for p in np.sort_complex(np.linalg.eigvals(d.K.A))],
        "note": d.note,
    }


_WHY = ("the thesis's model is not fully stated (docs/models/bosch_scara.md) and its input u "
        "is a motor torque; "
        "here u is the current set point [A], so the plant gain is far smaller and wu = 1 "
        "penalises the control much more")
_SHORT = "model differs: u is the current set point [A] here (see summary)"


def _comparisons(designs: dict[int, Design]) -> list[Comparison]:
    out = []
    for n, d in designs.items():
        g, ms, mt, wc = THESIS[n]
        src = "thesis §4.6.1"
        out += [
            Comparison(f"design {n}: γ", d.hinf.gamma, g, "", _SHORT, src),
            Comparison(f"design {n}: ‖S‖∞", d.loop.ms, ms, "", "true plant; " + _SHORT, src),
            Comparison(f"design {n}: ‖T‖∞", d.loop.mt, mt, "", "true plant; " + _SHORT, src),
            Comparison(f"design {n}: ωc", d.loop.wc, wc, "rad/s", "true plant; " + _SHORT, src),
            Comparison(f"design {n}: reference overshoot", d.reference.overshoot, None, "%",
                       "thesis plots it (Fig. 4.12) but prints no value", src),
            Comparison(f"design {n}: reference settling (2 %)", d.reference.settling_time, None,
                       "s", "thesis prints no value", src),
        ]
    return out


def _summary(designs: dict[int, Design], a4: str) -> str:
    d1, d2 = designs[1], designs[2]
    return (
        "S/KS mixed-sensitivity H∞ designs for joint 1 (thesis §4.6.1), "
        "min ‖[wP·S; wu·K·S]‖∞ with wP1 = (s/M + ωB)/(s + ωB·A) (design 1) and "
        "wP2 = (s/√M + ωB)²/(s + ωB·√A)² (design 2), M = 1.5, ωB = 10 rad/s, A = 1e-4, wu = 1.\n\n"
        "**The integrator.** On the true joint model the problem violates the standard H∞ "
        f"assumptions; robustctl reports:\n\n> {a4}\n\n"
        f"The designs therefore use a model whose integrator pole is moved to −{DEFAULT_SHIFT:g} "
        "rad/s by a rank-one modal shift (all other poles unchanged), ten times below the "
        "weight's corner ωB·A = 1e-3 rad/s. Every number and figure here is for the controller "
        "on the **true** plant (with the integrator).\n\n"
        f"**Results.** Design 1: γ = {d1.hinf.gamma:.4g}, ‖S‖∞ = {d1.loop.ms:.3g}, "
        f"‖T‖∞ = {d1.loop.mt:.3g}, ωc = {d1.loop.wc:.3g} rad/s, PM = {d1.loop.pm:.1f}°; "
        f"design 2: γ = {d2.hinf.gamma:.4g}, ‖S‖∞ = {d2.loop.ms:.3g}, ‖T‖∞ = {d2.loop.mt:.3g}, "
        f"ωc = {d2.loop.wc:.3g} rad/s, PM = {d2.loop.pm:.1f}°. Design 2 is faster and more "
        "aggressive, as in the thesis, but both γ are far above the thesis's 0.9856 and 1.32 and "
        "the crossovers far below 9.96 and 15.3 rad/s: " + _WHY + ". Neither controller has "
        "integral action (wP has a finite DC gain), so a constant load torque leaves a steady "
        f"error ({d1.disturbance.steady_state:.3g} and {d2.disturbance.steady_state:.3g} rad per "
        "N m), reached only after the slow controller poles settle: the sluggish disturbance "
        "response the thesis notes for design 1."
    )


def run(
    *, quick: bool = False, verbose: bool = False, context: Designs | None = None
) -> SectionResult:
    """Designs 1 and 2 of thesis §4.6.1, analysed on the true joint-1 plant.

    ``context``: the build's :class:`~robustctl_plants.bosch_scara.designs.Designs` (default: a new
    one).
    """
    study = Designs() if context is None else context
    a4 = _a4_failure()
    _log(verbose, "true plant: " + a4.split(":")[0])
    designs = {n: study.mixsyn(n) for n in (1, 2)}
    for n, d in designs.items():
        _log(verbose, f"design {n}: gamma = {d.hinf.gamma:.5g} (verified "
                      f"{d.hinf.verified_norm:.5g}), ‖S‖∞ = {d.loop.ms:.3f}, ‖T‖∞ = "
                      f"{d.loop.mt:.3f}, wc = {d.loop.wc:.3f} rad/s, overshoot "
                      f"{d.reference.overshoot:.1f} %")
    w = _omega(quick)
    numbers = {f"design{n}": _design_numbers(d) for n, d in designs.items()}
    numbers["true_plant_assumption_error"] = a4
    numbers["integrator_shift"] = DEFAULT_SHIFT
    figures = {
        "fig4_11_sensitivity_vs_weight": _sensitivity_figure(designs, w),
        "fig4_12_step_responses": _step_figure(designs),
        "loop_gain_bode": _loop_figure(designs, w),
    }
    return SectionResult(
        title="Mixed-sensitivity H∞ designs on the nominal joint-1 model (§4.6.1)",
        summary=_summary(designs, a4) + reproduce("nominal_mixsyn"),
        figures=figures, numbers=numbers,
        comparisons=_comparisons(designs), captions=dict(CAPTIONS))
