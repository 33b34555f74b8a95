"""Study section ``plant_family``: the perturbed open-loop family of the joint-1 servo model.

The uncertain model ``uncertain_joint_model(1)`` (real blocks δ_J on 1/J_L and δ_F on F_vL,
docs/models/uncertainty_lpv.md) is evaluated on a grid of ``−1 ≤ δ_J, δ_F ≤ 1`` (thesis
Fig. 4.15). For each member the
section records the poles, the torsional resonance (frequency and damping of the lightly damped
pair) and checks the physical sanity of the model: one integrator, every other pole stable, the
current loop's DC gain 1.
"""

from __future__ import annotations

import control
import numpy as np
from matplotlib.figure import Figure

from robustctl.plotting import family_bode
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl_plants.bosch_scara import (
    joint_model,
    parameters,
    torsional_mode,
    uncertain_joint_model,
)
from robustctl_plants.bosch_scara.problems import delta_grid_points
from robustctl_plants.bosch_scara.sections import reproduce

__all__ = ["run"]

OMEGA = np.logspace(-1, 3.5, 500)  # rad/s: integrator slope to beyond the current-loop pole
CHECK_JL = 9.18  # kg m², J_L of the pole check of docs/models/bosch_scara.md §Checks
CHECK_KS = 8.2e4  # N m/rad, the Ks with which the check poles are reproduced
CHECK_POLES = {
    "integrator": 0.0,
    "slow": -0.555,
    "torsion_re": -4.70,
    "torsion_im": 96.75,
    "current": -84.7,
    "fast": -1829.0,
}
CAPTIONS = {
    "fig4_15_open_loop_family": "Joint 1, u → θ_L: the open-loop family on the δ grid "
    "−1 ≤ δ_J, δ_F ≤ 1 (grey) and the nominal (thesis Fig. 4.15).",
    "open_loop_family_disturbance": "Joint 1, τ_LD → θ_L on the same grid.",
    "torsional_mode_over_grid": "Torsional resonance frequency and damping against J_L, one "
    "line per F_vL of the grid.",
}


_log = section_logger("plant_family")


def _sanity(sys: control.StateSpace) -> dict:
    poles = control.poles(sys)
    at_zero = np.abs(poles) < 1e-9
    # u -> i at DC; θ_L (state 0) drives nothing, so removing it leaves a stable realisation
    A, B = sys.A[1:, 1:], sys.B[1:, :1]
    current_dc = float((-np.eye(5)[3] @ np.linalg.solve(A, B))[0])
    return {
        "integrators": int(at_zero.sum()),
        "stable_otherwise": bool(np.all(poles[~at_zero].real < 0)),
        "current_loop_dc_gain": current_dc,
    }


def _member_record(values: dict, sys: control.StateSpace) -> dict:
    freq, zeta = torsional_mode(sys)
    poles = np.sort_complex(control.poles(sys))
    return {
        "J_L": values["JL1"],
        "F_vL": values["FvL1"],
        "poles": [[float(p.real), float(p.imag)] for p in poles],
        "resonance_hz": freq / (2 * np.pi),
        "damping": zeta,
        **_sanity(sys),
    }


def _mode_figure(records: list[dict]) -> Figure:
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    ax_f, ax_z = fig.subplots(2, 1, sharex=True)
    for fv in sorted({r["F_vL"] for r in records}):
        rows = sorted((r for r in records if r["F_vL"] == fv), key=lambda r: r["J_L"])
        jl = [r["J_L"] for r in rows]
        ax_f.plot(jl, [r["resonance_hz"] for r in rows], "o-", label=f"F_vL = {fv:.0f} N m s/rad")
        ax_z.plot(jl, [r["damping"] for r in rows], "o-")
    ax_f.set_ylabel("torsional resonance [Hz]")
    ax_z.set_ylabel("damping ratio ζ [-]")
    ax_z.set_xlabel("link inertia J_L [kg m²]")
    for ax in (ax_f, ax_z):
        ax.grid(True, alpha=0.3)
    ax_f.legend(fontsize="small")
    fig.suptitle("Joint 1: torsional mode over the δ grid")
    return fig


def _print_table(records: list[dict], verbose: bool) -> None:
    _log(verbose, "   J_L [kg m²]  F_vL [N m s/rad]  f_res [Hz]  ζ [-]   poles")
    for r in records:
        poles = ", ".join(f"{re:.4g}{im:+.4g}j" if im else f"{re:.4g}" for re, im in r["poles"])
        _log(
            verbose,
            f"   {r['J_L']:8.3f}     {r['F_vL']:8.1f}        {r['resonance_hz']:7.3f}  "
            f"{r['damping']:.4f}  {poles}",
        )


def _spec_check() -> tuple[dict, list[Comparison]]:
    """The pole check (docs/models/bosch_scara.md) at J_L = 9.18 (Ks = 8.2e4) and nominal Ks."""
    poles = control.poles(joint_model(1, JL=CHECK_JL, Ks=CHECK_KS))
    nominal_ks = torsional_mode(joint_model(1, JL=CHECK_JL))
    real = np.sort(poles[np.abs(poles.imag) < 1e-9].real)
    pair = poles[np.argmax(poles.imag)]
    ours = {
        "fast": real[0],
        "current": real[1],
        "slow": real[2],
        "integrator": real[3],
        "torsion_re": pair.real,
        "torsion_im": pair.imag,
    }
    note = "model check; reproduced with Ks = 8.2e4 N m/rad (Table A.3, θ2 = 0)"
    comps = [
        Comparison(
            f"joint-1 pole at J_L = 9.18: {k}",
            float(ours[k]),
            CHECK_POLES[k],
            "rad/s",
            note,
            "docs/models/bosch_scara.md",
        )
        for k in ("slow", "torsion_re", "torsion_im", "current", "fast")
    ]
    comps.append(
        Comparison(
            "torsional resonance at J_L = 9.18, nominal Ks = 7.9e4",
            nominal_ks[0] / (2 * np.pi),
            15.4,
            "Hz",
            "the check's 15.4 Hz corresponds to Ks = 8.2e4; with the tabulated nominal 7.9e4 "
            "the mode is lower by about √(7.9/8.2) = 0.982 (ω² ∝ Ks)",
            "docs/models/bosch_scara.md",
        )
    )
    numbers = {
        "poles_JL_9_18_Ks_8_2e4": [[float(p.real), float(p.imag)] for p in np.sort_complex(poles)],
        "resonance_hz_JL_9_18_nominal_Ks": nominal_ks[0] / (2 * np.pi),
        "damping_JL_9_18_nominal_Ks": nominal_ks[1],
    }
    return numbers, comps


def _figures(family, nominal, records) -> dict:
    return {
        "fig4_15_open_loop_family": family_bode(
            family, OMEGA, nominal=nominal, input=0, title="Joint 1: perturbed open loop u → θ_L"
        ),
        "open_loop_family_disturbance": family_bode(
            family, OMEGA, nominal=nominal, input=1, title="Joint 1: perturbed open loop τ_LD → θ_L"
        ),
        "torsional_mode_over_grid": _mode_figure(records),
    }


def _numbers(points: int, records: list[dict], nominal) -> dict:
    freqs = [r["resonance_hz"] for r in records]
    zetas = [r["damping"] for r in records]
    p = parameters(1)
    nominal_mode = torsional_mode(nominal)
    joint2 = [torsional_mode(s)[0] / (2 * np.pi) for _, s in uncertain_joint_model(2).grid(points)]
    return {
        "grid_points_per_parameter": points,
        "members": records,
        "resonance_hz_range": [min(freqs), max(freqs)],
        "damping_range": [min(zetas), max(zetas)],
        "nominal": {
            "J_L": p["JL"].value,
            "F_vL": p["FvL"].value,
            **_sanity(nominal),
            "resonance_hz": nominal_mode[0] / (2 * np.pi),
            "damping": nominal_mode[1],
        },
        "all_members_one_integrator": all(
            r["integrators"] == 1 and r["stable_otherwise"] for r in records
        ),
        "max_current_loop_dc_gain_error": max(
            abs(r["current_loop_dc_gain"] - 1.0) for r in records
        ),
        "joint2_resonance_hz_range": [min(joint2), max(joint2)],
    }


def _comparisons(numbers: dict) -> list[Comparison]:
    jl_lo, jl_hi = parameters(1)["JL"].range
    f_lo, f_hi = numbers["resonance_hz_range"]
    calibrated = "link masses calibrated to this value"
    return [
        Comparison(
            "J_L1 at θ2 = 0 (robot core M11)", jl_hi, 10.9, "kg m²", calibrated, "thesis Table A.3"
        ),
        Comparison(
            "J_L1 at θ2 = π/2 (robot core M11)",
            jl_lo,
            7.46,
            "kg m²",
            calibrated,
            "thesis Table A.3",
        ),
        Comparison(
            "torsional resonance over the J_L range",
            f"{f_lo:.2f} … {f_hi:.2f}",
            "≈ 14 … 17",
            "Hz",
            "expected range for these data (issue 3)",
            "issue 3",
        ),
    ]


def _summary(points: int, numbers: dict) -> str:
    f_lo, f_hi = numbers["resonance_hz_range"]
    z_lo, z_hi = numbers["damping_range"]
    return (
        "The joint-1 servo model of docs/models/bosch_scara.md (6 states: θ_L, θ̇_L, shaft "
        "twist, θ̇_m, current, "
        "PI state) with J_L from the robot core is made uncertain in "
        "1/J_L = (1/J_L0)(1 + w_J δ_J) and F_vL = F_vL0 (1 + w_F δ_F), built from `UReal` objects "
        f"(J_L ∈ [7.46, 10.9] kg m², nominal the harmonic mean {numbers['nominal']['J_L']:.3f}; "
        f"F_vL ∈ [45, 135] N m s/rad). The family on a {points} × {points} grid of δ ∈ [−1, 1]² "
        "is the analogue of thesis Fig. 4.15, which prints no numbers. Every member has exactly "
        "one integrator, all other poles stable, and a current loop of DC gain 1; the lightly "
        f"damped torsional mode lies between {f_lo:.2f} and {f_hi:.2f} Hz "
        f"(ζ {z_lo:.3f} … {z_hi:.3f}): its frequency moves with J_L, its damping "
        "with F_vL, which also moves the slow real pole. The pole check quoted in "
        "docs/models/bosch_scara.md is "
        "reproduced with Ks = 8.2e4 N m/rad (Table A.3 at θ2 = 0); with the tabulated nominal "
        "7.9e4 the resonance is lower by the factor √(7.9/8.2) ≈ 0.98."
    )


def run(*, quick: bool = False, verbose: bool = False) -> SectionResult:
    """Perturbed open-loop family of joint 1 on a δ grid; poles, resonance and damping."""
    points = delta_grid_points(quick)
    G = uncertain_joint_model(1)
    _log(verbose, f"grid of {points} × {points} (δ_J, δ_F) values of {G!r}")
    family = G.grid(points)
    records = [_member_record(values, sys) for values, sys in family]
    _print_table(records, verbose)
    spec_numbers, spec_comparisons = _spec_check()
    numbers = {**_numbers(points, records, G.nominal), **spec_numbers}
    f_lo, f_hi = numbers["resonance_hz_range"]
    z_lo, z_hi = numbers["damping_range"]
    _log(verbose, f"resonance {f_lo:.2f} … {f_hi:.2f} Hz, ζ {z_lo:.4f} … {z_hi:.4f}")
    return SectionResult(
        title="Perturbed open-loop family of the joint-1 servo model",
        summary=_summary(points, numbers) + reproduce("plant_family"),
        figures=_figures(family, G.nominal, records),
        numbers=numbers,
        comparisons=[*_comparisons(numbers), *spec_comparisons],
        captions=CAPTIONS,
    )
