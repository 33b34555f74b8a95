"""Study section ``lpv``: gain-scheduled (polytopic LPV) H∞ control of Bosch SCARA joint 1.

Thesis §4.5 and §4.6.6 (Figs. 4.42–4.43). The joint model is affine in ``p1 = 1/J_L`` and
``p2 = F_vL/J_L`` (docs/models/uncertainty_lpv.md), so the parameter box is a polytope of four
vertex plants (Eq. 134).
The generalized plant has the §4.6.6 weights ``Wp = (s/M + ωc)/(s + ωc A)`` (ωc = 10, A = 1e-4,
M = 1.5) on the tracking error and ``Wu = 1`` on the control, ``min ‖[Wp S; Wu K S]‖`` (Eq. 135).
Controllers come from :func:`robustctl.lpv.lpv_hinfsyn` (Apkarian–Gahinet); the LTI comparison is
an H∞ design at the box centre (:func:`robustctl.hinf.hinfsyn`), checked at the box vertices.

In full mode the whole box is designed too, with a parameter-dependent (affine) Lyapunov function
and the rate bounds of J_L that the robot's joint-2 speed implies (``lpv_hinfsyn(...,
lyapunov="affine", rate_bounds=lpv_rate_bounds())``, docs/models/uncertainty_lpv.md), and
compared with the quadratic γ*, the worst frozen H∞ optimum over the box and the LTI centre
design; it is simulated along the spiral and along a joint-2 swing θ2(t).

Two departures from the thesis's set-up, both stated in the summary: the load torque τ_LD is a
second exogenous input (without it the joint's integrator is not excited by ``w`` and the problem
is singular: SB10AD and the LMIs both fail), and no input prefilter ``W_f`` is used, because the
control column B2 of our model is already parameter independent (checked below).
"""

from __future__ import annotations

import control as ct
import numpy as np
from matplotlib.figure import Figure

from robustctl.errors import InfeasibleError, RobustCtlError, SolverError
from robustctl.hinf import hinfsyn
from robustctl.lft import lft_lower
from robustctl.lpv import (
    PolytopicSystem,
    add_prefilter,
    frozen_step_responses,
    lpv_hinfsyn,
    quadratic_hinf,
    simulate_lpv,
    tracking_metrics,
)
from robustctl.lpv.synthesis import lpv_gamma_opt, lpv_optimum
from robustctl.norms import hinf_norm
from robustctl.plotting import lpv_trajectory, step_family
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl_plants.bosch_scara import (
    lpv_joint_model,
    lpv_prefilter,
    lpv_rate_bounds,
    lpv_theta2_trajectory,
)
from robustctl_plants.bosch_scara.designs import (
    lpv_box_plants,
    lpv_frozen_optima,
    lpv_generalized_plant,
    lpv_joint,
    lpv_spiral,
)

__all__ = ["run"]

#: shrink factors of the box half-widths tried for the reduced-box design, largest first
SCALES = (0.5, 0.45, 0.4, 0.35, 0.3, 0.25)
#: a reduced box qualifies while its γ* stays within this factor of the centre plant's γ*
GAMMA_GROWTH = 1.25
#: simulated time [s]
T_END = 15.0

CAPTIONS = {
    "fig4_42_parameter_trajectory": "Spiral parameter trajectory p(t) = c + h ⊙ e^(−4t)(cos 100t, "
    "sin 100t) in the reduced design box (top) and the scheduled closed loop's reference step "
    "response and control signal along it; thesis Figs. 4.42–4.43.",
    "fig4_43_frozen_steps": "Reference steps r → θ_L at 20 frozen parameters of the reduced box: "
    "the LPV controller K(p) and the LTI centre design; thesis Fig. 4.43 (frozen 10–90 %).",
}


_log = section_logger("lpv")


def _gamma_scan(verbose: bool) -> dict:
    """γ* at the centre, over the full box, and the largest shrink factor that keeps γ* low.

    Each box is kept with its :class:`~robustctl.lpv.LPVOptimum`: the designs on the chosen box
    and on the full box start from it instead of solving the same SDPs again.
    """
    full = lpv_joint_model(1)
    centre = PolytopicSystem([lpv_generalized_plant(lpv_joint(full.centre))], [full.centre],
                             full.names)
    g_centre = lpv_gamma_opt(centre, 1, 1)
    whole = lpv_box_plants(1.0)
    opt_full = lpv_optimum(whole[1], 1, 1)
    _log(verbose, f"gamma*: centre {g_centre:.4g}, full box {opt_full.gamma:.4g}")
    out = {"centre": g_centre, "full": opt_full.gamma, "full_box": (*whole, opt_full),
           "by_scale": {}}
    for s in SCALES:
        box = lpv_box_plants(s)
        try:
            opt = lpv_optimum(box[1], 1, 1)
        except SolverError as exc:  # recorded, and the next (smaller) box is tried
            out["by_scale"][f"{s:g}"] = f"solver failure: {exc}"
            _log(verbose, f"gamma* on the box shrunk to {s:g}: solver failure")
            continue
        out["by_scale"][f"{s:g}"] = opt.gamma
        out["scale"], out["box"] = s, (*box, opt)
        _log(verbose, f"gamma* on the box shrunk to {s:g}: {opt.gamma:.4g}")
        if opt.gamma <= GAMMA_GROWTH * g_centre:
            return out
    if out.get("scale") != SCALES[-1]:  # the smallest box failed: designed from scratch
        out["scale"], out["box"] = SCALES[-1], (*lpv_box_plants(SCALES[-1]), None)
    return out


def _full_box_attempt(quick: bool, verbose: bool, full_box) -> str:
    if quick:
        return "not attempted in quick mode"
    _, gen, opt = full_box
    try:
        res = lpv_hinfsyn(gen, 1, 1, optimum=opt, verbose=verbose)
    except RobustCtlError as exc:
        return f"failed: {type(exc).__name__}: {exc}"
    return f"gamma = {res.gamma:.4g} ({res.conditioning})"


def _lti_design(plant_red: PolytopicSystem, verbose: bool) -> dict:
    """H∞ at the box centre; its frozen norms at the vertices of both boxes; quadratic check.

    A frozen norm is ``inf`` at a vertex the centre controller does not stabilise (hinf_norm's
    answer for an unstable loop); at the thesis's boxes every vertex loop is stable.
    """
    full = lpv_joint_model(1)
    hres = hinfsyn(lpv_generalized_plant(lpv_joint(full.centre)), 1, 1)
    K = hres.K

    def frozen(psys):
        return [hinf_norm(lft_lower(lpv_generalized_plant(v), K)).value for v in psys.vertices]

    cls = PolytopicSystem([lft_lower(lpv_generalized_plant(v), K) for v in plant_red.vertices],
                          plant_red.params, plant_red.names)
    try:
        quad = f"{quadratic_hinf(cls)[0]:.4g}"
    except InfeasibleError:
        quad = "none (not quadratically stable: a checked dual certificate)"
    except SolverError:
        quad = ("undecided (the SDP and the quadratic-stability test are beyond Clarabel's "
                "accuracy on this loop, poles 1e-3 .. 2e4 rad/s)")
    out = {"K": K, "gamma_centre": float(hres.gamma), "frozen_full": frozen(full),
           "frozen_reduced": frozen(plant_red), "quadratic_reduced": quad}
    _log(verbose, f"LTI centre design: gamma {hres.gamma:.4g}, worst frozen vertex of the full box "
                  f"{max(out['frozen_full']):.4g}")
    return out


def _lpv_checks(res, gen_red: PolytopicSystem, n_interior: int) -> dict:
    rng = np.random.default_rng(7)
    pts = np.vstack([gen_red.params, gen_red.sample(n_interior, rng=rng)])
    norms, stable = [], True
    for p in pts:
        cl = res.closed_loop_at(p)
        norm = hinf_norm(cl)  # inf, with stable=False, at a point the controller does not hold
        stable &= norm.stable
        norms.append(norm.value)
    gq = quadratic_hinf(res.closed_loop_polytope())[0]
    return {"frozen_vertex": norms[: gen_red.nvertices], "frozen_max": max(norms),
            "frozen_points": len(pts), "frozen_stable": stable, "quadratic_a_posteriori": gq}


def _grid(plant: PolytopicSystem) -> np.ndarray:
    """20 frozen parameters: a 5 × 4 grid over the box (10 % … 90 % of each range)."""
    f1, f2 = np.linspace(0.1, 0.9, 5), np.linspace(0.1, 0.9, 4)
    lo, hi = plant.lower, plant.upper
    return np.array([[lo[0] + a * (hi[0] - lo[0]), lo[1] + b * (hi[1] - lo[1])]
                     for a in f1 for b in f2])


def _lti_steps(plant: PolytopicSystem, K, pts, t) -> np.ndarray:
    return np.array([ct.step_response(ct.feedback(plant.at(p)[0, 0] * K, 1), T=t).outputs.ravel()
                     for p in pts])


def _simulations(plant, res, K_lti, quick: bool) -> dict:
    """Spiral step response of the scheduled loop; 20 frozen steps of both designs."""
    t = np.linspace(0.0, T_END, 1501 if quick else 4501)
    sim = simulate_lpv(plant, res, lpv_spiral(plant.centre, plant.halfwidth), t, lambda _t: 1.0,
                       rtol=1e-5 if quick else 1e-7, atol=1e-8 if quick else 1e-10)
    m = tracking_metrics(t, sim["y"][:, 0], 1.0, u=sim["u"][:, 0])
    m5 = tracking_metrics(t, sim["y"][:, 0], 1.0, band=0.05)
    pts = _grid(plant)
    tf = np.linspace(0.0, T_END, 751 if quick else 1501)
    fr = frozen_step_responses(plant, res, pts, tf)
    lti = _lti_steps(plant, K_lti, pts, tf)
    fm = [tracking_metrics(tf, y, 1.0) for y in fr["y"]]
    lm = [tracking_metrics(tf, y, 1.0) for y in lti]
    return {"sim": sim, "metrics": m, "settling_5pct": m5.settling_time, "t_frozen": tf,
            "frozen": fr, "lti": lti, "frozen_metrics": fm, "lti_metrics": lm}


def _worst(ms, attr: str) -> float:
    vals = np.array([getattr(m, attr) for m in ms], dtype=float)
    return float("nan") if np.any(np.isnan(vals)) else float(np.max(vals))


def _figures(plant, sims) -> dict[str, Figure]:
    sim, lo, hi = sims["sim"], plant.lower, plant.upper
    traj = lpv_trajectory(
        sim["t"], sim["p"], y=sim["y"][:, 0], r=sim["r"][:, 0], u=sim["u"][:, 0],
        box=[[lo[0], hi[0]], [lo[1], hi[1]]], vertices=plant.params,
        param_names=("p1 = 1/J_L [1/(kg m²)]", "p2 = F_vL/J_L [1/s]"),
        output_label="θ_L [rad]", design="LPV K(p)",
        title="Scheduled loop along the spiral p(t) (reduced box)",
    )
    tf = sims["t_frozen"]
    steps = step_family(
        {"LPV K(p)": [(tf, y) for y in sims["frozen"]["y"]],
         "LTI (centre H∞)": [(tf, y) for y in sims["lti"]]},
        ylabel="θ_L [rad]", reference=1.0, title="Frozen-parameter reference steps (20 points)",
    )
    return {"fig4_42_parameter_trajectory": traj, "fig4_43_frozen_steps": steps}


def _prefilter_gamma(p_centre) -> float:
    """Closed-loop H∞ norm of the centre plant with W_f in front of u under ``W_f⁻¹ K``.

    W_f is biproper, stable and minimum phase, so ``K ↦ W_f⁻¹ K`` maps the stabilising
    controllers of the plant without W_f one-to-one onto those of the plant with it, with the same
    closed loops: γ* is unchanged. This norm, the centre design ``K`` (:func:`hinfsyn`) run
    through ``W_f⁻¹``, checks it by a second route. (The LMI γ-optimal SDP does not resolve the
    prefiltered plant, whose poles span 1e-3 .. 1.3e6 rad/s: it stalls unless R, S are bounded,
    and then returns bound- and BLAS-kernel-dependent values of 107 .. 1177.)
    """
    P = lpv_generalized_plant(lpv_joint(p_centre))
    K = hinfsyn(P, 1, 1).K
    wf = lpv_prefilter()
    Pf = add_prefilter(PolytopicSystem([P], [p_centre]), wf, 1).vertices[0]
    Kf = ct.series(K, ct.tf2ss(ct.tf(wf.den[0][0], wf.num[0][0])))
    return float(hinf_norm(lft_lower(Pf, Kf)).value)


def _model_checks() -> dict:
    """Affinity of the joint model in (p1, p2) and parameter independence of B2 and C."""
    full = lpv_joint_model(1)
    dev = full.affine_deviation(lpv_joint, n_points=20, rng=np.random.default_rng(3))
    B2 = np.array([np.asarray(v.B)[:, 0] for v in full.vertices])
    C = np.array([np.asarray(v.C).ravel() for v in full.vertices])
    return {"affine_max_relative_deviation": dev.max_relative,
            "prefilter_centre_gamma": _prefilter_gamma(full.centre),
            "B2_parameter_dependence": float(np.max(np.abs(B2 - B2[0]))),
            "C_parameter_dependence": float(np.max(np.abs(C - C[0]))),
            "box_lower": full.lower.tolist(), "box_upper": full.upper.tolist()}


def _numbers(checks, scan, lti, res, lchk, sims, full_attempt) -> dict:
    g_centre, g_full, s, gammas = scan["centre"], scan["full"], scan["scale"], scan["by_scale"]
    m, fm, lm = sims["metrics"], sims["frozen_metrics"], sims["lti_metrics"]
    return {
        **checks,
        "gamma_opt_centre_plant": g_centre, "gamma_opt_full_box": g_full,
        "gamma_opt_by_box_scale": gammas, "reduced_box_scale": s,
        "full_box_synthesis": full_attempt,
        "lpv_gamma_opt": res.gamma_opt, "lpv_gamma": res.gamma, "lpv_backoff": res.backoff,
        "lpv_conditioning": res.conditioning, "lpv_order": res.order,
        "lpv_solver_seconds": res.seconds,
        "lpv_frozen_max_norm": lchk["frozen_max"], "lpv_frozen_points": lchk["frozen_points"],
        "lpv_frozen_stable": lchk["frozen_stable"],
        "lpv_frozen_vertex_norms": lchk["frozen_vertex"],
        "lpv_quadratic_a_posteriori": lchk["quadratic_a_posteriori"],
        "lti_gamma_centre": lti["gamma_centre"], "lti_frozen_full_box_vertices": lti["frozen_full"],
        "lti_frozen_reduced_box_vertices": lti["frozen_reduced"],
        "lti_quadratic_reduced_box": lti["quadratic_reduced"],
        "spiral_overshoot_percent": m.overshoot, "spiral_settling_time_s": m.settling_time,
        "spiral_settling_time_5pct_s": sims["settling_5pct"], "spiral_rise_time_s": m.rise_time,
        "spiral_final_error": m.final_error,
        "spiral_peak_control_A": m.peak_control,
        "spiral_max_abs_theta": float(np.max(np.abs(sims["sim"]["y"]))),
        "frozen_lpv_worst_overshoot_percent": _worst(fm, "overshoot"),
        "frozen_lpv_worst_settling_s": _worst(fm, "settling_time"),
        "frozen_lti_worst_overshoot_percent": _worst(lm, "overshoot"),
        "frozen_lti_worst_settling_s": _worst(lm, "settling_time"),
    }


def _comparisons(nums) -> list[Comparison]:
    note = "the thesis prints no LPV numbers (Figs. 4.42-4.43 only)"
    return [
        Comparison("LPV gamma* over the full parameter box", nums["gamma_opt_full_box"], None, "",
                   "quadratic (one Lyapunov matrix) design; frozen LTI optimum ~"
                   f"{nums['gamma_opt_centre_plant']:.3g}", "ours"),
        Comparison("reduced box: half-width scale", nums["reduced_box_scale"], None, "",
                   f"largest of {SCALES} with gamma* <= {GAMMA_GROWTH} x centre", "ours"),
        Comparison("LPV gamma (reduced box, achieved)", nums["lpv_gamma"], None, "", note),
        Comparison("LTI centre design, worst frozen vertex norm (full box)",
                   max(nums["lti_frozen_full_box_vertices"]), None, "", "frozen only", "ours"),
        Comparison("spiral step: overshoot", nums["spiral_overshoot_percent"],
                   "requirements satisfied (Fig. 4.43)", "%", note),
        Comparison("spiral step: 5 % settling time", nums["spiral_settling_time_5pct_s"],
                   "requirements satisfied (Fig. 4.43)", "s", note),
        Comparison("spiral step: 2 % settling time", nums["spiral_settling_time_s"],
                   "requirements satisfied (Fig. 4.43)", "s",
                   f"nan = not within {T_END:g} s (slow tail); " + note),
    ]


def _attempt_prose(attempt: str) -> str:
    """The full-box attempt without the solver's message (kept in the numbers)."""
    if attempt.startswith("failed"):
        return "failed (the reason is recorded as `full_box_synthesis`)"
    return attempt.split(" (")[0]


def _seconds(t: float, span: float = T_END) -> str:
    """A settling time for the prose: "in 2.45 s", or "not reached within 15 s" (NaN)."""
    return f"not reached within {span:g} s" if np.isnan(t) else f"in {t:.3g} s"


def _summary(nums) -> str:
    b2 = nums["B2_parameter_dependence"]
    return (
        "Polytopic LPV design of joint 1 (thesis §4.6.6) with `lpv_hinfsyn` (Apkarian–Gahinet "
        "projected LMIs, Clarabel) on the box of (p1, p2) = (1/J_L, F_vL/J_L), "
        f"{nums['box_lower']} … {nums['box_upper']}. The joint model is affine in (p1, p2) "
        "(largest relative deviation of the interpolation "
        f"{nums['affine_max_relative_deviation']:.1e}); "
        f"its control column B2 varies by {b2:.1e} over the box, so the thesis's prefilter W_f "
        "is not needed and is not used. It would not change γ* either: W_f is biproper, stable "
        "and minimum phase, so K and W_f⁻¹K give the same closed loops; the centre H∞ design "
        "run through W_f⁻¹ on the prefiltered centre plant has closed-loop norm "
        f"{nums['prefilter_centre_gamma']:.4g}, its γ without W_f {nums['lti_gamma_centre']:.4g}. "
        "The load torque τ_LD is a second exogenous input: without it the joint's integrator is "
        "unexcited by w and both SB10AD and the LMIs fail.\n\n"
        f"**Finding.** Over the full box the quadratic γ* is {nums['gamma_opt_full_box']:.3g}, "
        f"against {nums['gamma_opt_centre_plant']:.3g} for the centre plant alone: one Lyapunov "
        "matrix for arbitrarily fast (J_L, F_vL) variation needs control gains ~2000× larger. "
        "The link resonance (~90–105 rad/s, ζ ≈ 0.02–0.05) is reached only through the motor, "
        "whose printed inertia reflects to 179 kg m² (docs/models/bosch_scara.md), so the "
        "controller cannot add "
        "damping cheaply, and an undamped oscillator whose frequency varies by ±20 % has no "
        "common quadratic Lyapunov function. γ* jumps as the box grows (see "
        "`gamma_opt_by_box_scale`). The scheduled controller is therefore designed on the box "
        f"shrunk about its centre by {nums['reduced_box_scale']:g} (largest factor tried with "
        f"γ* ≤ {GAMMA_GROWTH}× the centre's); full-box synthesis: "
        f"{_attempt_prose(nums['full_box_synthesis'])}.\n\n"
        f"| design | γ | worst frozen ‖·‖∞ | quadratic (a posteriori) |\n|---|---|---|---|\n"
        f"| LPV K(p), reduced box | {nums['lpv_gamma']:.4g} (γ* {nums['lpv_gamma_opt']:.4g}) | "
        f"{nums['lpv_frozen_max_norm']:.4g} ({nums['lpv_frozen_points']} points) | "
        f"{nums['lpv_quadratic_a_posteriori']:.4g} |\n"
        f"| LTI H∞ at the centre | {nums['lti_gamma_centre']:.4g} | "
        f"{max(nums['lti_frozen_reduced_box_vertices']):.4g} (reduced-box vertices), "
        f"{max(nums['lti_frozen_full_box_vertices']):.4g} (full-box vertices) | "
        f"{nums['lti_quadratic_reduced_box']} |\n\n"
        f"Along the spiral (Eq. 137 on the reduced box) the unit step gives "
        f"{nums['spiral_overshoot_percent']:.1f} % overshoot, rise time "
        f"{nums['spiral_rise_time_s']:.3g} s, 5 % settling "
        f"{_seconds(nums['spiral_settling_time_5pct_s'])}, 2 % settling "
        f"{_seconds(nums['spiral_settling_time_s'])} (error "
        f"{nums['spiral_final_error']:.2g} at the end: a slow tail), peak current set point "
        f"{nums['spiral_peak_control_A']:.3g} A. Frozen steps at 20 points: worst overshoot "
        f"{nums['frozen_lpv_worst_overshoot_percent']:.1f} % (LPV) vs "
        f"{nums['frozen_lti_worst_overshoot_percent']:.1f} % (LTI), worst settling "
        f"{_seconds(nums['frozen_lpv_worst_settling_s'])} vs "
        f"{_seconds(nums['frozen_lti_worst_settling_s'])}."
    )


def run(*, quick: bool = False, verbose: bool = False) -> SectionResult:
    """Run the LPV study section (see the module docstring)."""
    checks = _model_checks()
    scan = _gamma_scan(verbose)
    plant, gen, opt = scan["box"]
    res = lpv_hinfsyn(gen, 1, 1, optimum=opt, verbose=verbose)
    _log(verbose, f"LPV design on the reduced box: gamma {res.gamma:.4g}")
    lchk = _lpv_checks(res, gen, 10 if quick else 50)
    lti = _lti_design(plant, verbose)
    sims = _simulations(plant, res, lti["K"], quick)
    full_attempt = _full_box_attempt(quick, verbose, scan["full_box"])
    nums = _numbers(checks, scan, lti, res, lchk, sims, full_attempt)
    nums.update(_rate_numbers(_rate_bounded(quick, verbose)))
    comps = _comparisons(nums)
    if "rate_gamma" in nums:
        comps.append(Comparison(
            "LPV gamma, full box, affine Lyapunov with rate bounds", nums["rate_gamma"], None, "",
            f"worst frozen optimum {nums['frozen_optimum_worst']:.4g} (lower bound); quadratic "
            f"gamma* {nums['gamma_opt_full_box']:.3g}", "ours"))
    return SectionResult(
        title="Gain-scheduled (LPV) H∞ control of joint 1",
        summary=_summary(nums) + _rate_prose(nums) + "\n\nReproduce: `python reports/lpv.py`",
        figures=_figures(plant, sims), numbers=nums,
        comparisons=comps, captions=CAPTIONS,
    )


#: points per axis of the grid of frozen H∞ optima over the full box (the lower bound)
FROZEN_GRID = 5
#: time span of the θ2(t) motion [s]
T_THETA2 = 6.0


def _rate_checks(res, gen: PolytopicSystem) -> dict:
    """Frozen closed loops K(p, 0) over a 7 × 7 grid and 20 random points of the full box."""
    lo, hi = gen.lower, gen.upper
    pts = np.vstack([[(a, b) for a in np.linspace(lo[0], hi[0], 7)
                      for b in np.linspace(lo[1], hi[1], 7)],
                     gen.sample(20, rng=np.random.default_rng(11))])
    norms = [hinf_norm(res.closed_loop_at(p)) for p in pts]
    return {"max": max(n.value for n in norms), "stable": all(n.stable for n in norms),
            "points": len(pts)}


def _rate_simulations(plant, res, quick: bool) -> dict:
    """Unit steps of the rate-bounded loop along the thesis spiral and a θ2(t) motion.

    K(p, ṗ) is rebuilt at the output times (simulate_lpv's first-order hold): 3.3 ms apart on
    the spiral, 1/3 rad of its 100 rad/s turn.
    """
    out = {}
    runs = (("spiral", lpv_spiral(plant.centre, plant.halfwidth), T_END, 4501),
            ("theta2", lambda tt: lpv_theta2_trajectory([tt])[0], T_THETA2, 1201))
    for key, traj, span, points in runs:
        t = np.linspace(0.0, span, points)
        sim = simulate_lpv(plant, res, traj, t, lambda _t: 1.0, rtol=1e-5, atol=1e-8)
        m = tracking_metrics(t, sim["y"][:, 0], 1.0, u=sim["u"][:, 0])
        out[key] = {"overshoot": m.overshoot, "settling": m.settling_time,
                    "rise": m.rise_time, "final_error": m.final_error,
                    "peak_u": m.peak_control, "max_rate": np.max(np.abs(sim["pdot"]), axis=0)}
    return out


def _rate_bounded(quick: bool, verbose: bool) -> dict:
    """The full-box design with the parameter-dependent (affine) Lyapunov form (issue 14)."""
    if quick:
        return {}
    nu = lpv_rate_bounds()
    plant, gen = lpv_box_plants(1.0)
    # 4 points per axis: on 3 the check adds a cutting plane and the design takes longer
    res = lpv_hinfsyn(gen, 1, 1, lyapunov="affine", rate_bounds=nu, grid=4, verbose=verbose)
    _log(verbose, f"rate-bounded design on the full box: gamma {res.gamma:.4g}")
    frozen = lpv_frozen_optima(FROZEN_GRID)
    return {"nu": nu, "res": res, "frozen": frozen, "checks": _rate_checks(res, gen),
            "sims": _rate_simulations(plant, res, quick)}


def _rate_numbers(rate: dict) -> dict:
    """The rate-bounded design's numbers (strings saying why when not run)."""
    if not rate:
        return {"rate_bounded_full_box": "not run in quick mode (the design, its checks and "
                                         "simulations take about 2 min)"}
    res, fr, ck, sims = rate["res"], rate["frozen"], rate["checks"], rate["sims"]
    out = {
        "rate_bounds": rate["nu"].tolist(), "rate_gamma": res.gamma,
        "rate_gamma_opt": res.gamma_opt, "rate_backoff": res.backoff,
        "rate_conditioning": res.conditioning, "rate_seconds": res.seconds,
        "rate_grid_points": len(res.grid),
        "frozen_optimum_worst": fr["worst"], "frozen_optimum_worst_at": fr["at"],
        "frozen_optimum_points": fr["points"], "rate_gamma_over_frozen": res.gamma / fr["worst"],
        "rate_frozen_max_norm": ck["max"], "rate_frozen_stable": ck["stable"],
        "rate_frozen_points": ck["points"],
    }
    for key, m in sims.items():
        out.update({f"rate_{key}_overshoot_percent": m["overshoot"],
                    f"rate_{key}_settling_time_s": m["settling"],
                    f"rate_{key}_rise_time_s": m["rise"],
                    f"rate_{key}_final_error": m["final_error"],
                    f"rate_{key}_peak_control_A": m["peak_u"],
                    f"rate_{key}_max_rate": m["max_rate"].tolist()})
    return out


def _rate_prose(nums) -> str:
    if "rate_gamma" not in nums:
        return ("\n\n**Rate-bounded design on the full box** (parameter-dependent Lyapunov "
                "function): not run in quick mode; the full report has it.")
    nu = nums["rate_bounds"]
    sp, th = ("spiral", "theta2")
    return (
        "\n\n**Rate-bounded design on the full box.** J_L changes only as fast as joint 2 "
        "moves: with |θ̇2| ≤ 2π rad/s (assumed) the robot core gives |ṗ1| ≤ "
        f"{nu[0]:.3g}, |ṗ2| ≤ {nu[1]:.3g} (docs/models/uncertainty_lpv.md). With affine "
        "R(p), S(p) (`lpv_hinfsyn(..., lyapunov=\"affine\", rate_bounds=...)`, LMIs on "
        f"{nums['rate_grid_points']} grid points and the rate corners, checked on a 7 × 7 "
        f"grid) the full box with the printed Jm1 has γ = {nums['rate_gamma']:.4g} "
        f"(γ* {nums['rate_gamma_opt']:.4g}, {nums['rate_seconds']:.0f} s), against the "
        f"quadratic γ* = {nums['gamma_opt_full_box']:.3g}, the worst frozen H∞ optimum "
        f"{nums['frozen_optimum_worst']:.4g} over a {FROZEN_GRID} × {FROZEN_GRID} grid of the "
        "box (a lower bound for any scheduled controller: ratio "
        f"{nums['rate_gamma_over_frozen']:.3f}) and the LTI centre design's "
        f"{nums['lti_gamma_centre']:.4g} at the centre, "
        f"{max(nums['lti_frozen_full_box_vertices']):.4g} at the worst full-box vertex. Frozen "
        f"loops K(p, 0) at {nums['rate_frozen_points']} points: "
        f"{'all stable' if nums['rate_frozen_stable'] else 'NOT all stable'}, largest norm "
        f"{nums['rate_frozen_max_norm']:.4g} (≤ γ). Unit steps: along the joint-2 swing "
        f"(peak |ṗ1| {nums[f'rate_{th}_max_rate'][0]:.3g}) overshoot "
        f"{nums[f'rate_{th}_overshoot_percent']:.1f} %, 2 % settling "
        f"{_seconds(nums[f'rate_{th}_settling_time_s'], T_THETA2)}; along the thesis spiral "
        f"on the full box (peak |ṗ1| {nums[f'rate_{sp}_max_rate'][0]:.3g}, beyond the bound: "
        "the Ẋ-terms use the saturated rate and no bound is claimed) overshoot "
        f"{nums[f'rate_{sp}_overshoot_percent']:.1f} %, 2 % settling "
        f"{_seconds(nums[f'rate_{sp}_settling_time_s'])}, peak current set point "
        f"{nums[f'rate_{sp}_peak_control_A']:.3g} A."
    )
