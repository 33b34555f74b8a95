"""Study section ``nonlinear_control``: the model-based laws of thesis chapter 5.

PD plus gravity compensation (§5.1, Figs. 5.1-5.7), computed torque (§5.2.1-5.2.2), sliding mode
on the estimated model with sgn and sat(s/Φ) switching (§5.2.4-5.2.5, Figs. 5.8-5.12), on a
bounded model (§5.2.6, Figs. 5.13-5.17) and on computed torque (§5.2.7, Figs. 5.18-5.20), and
Slotine–Li adaptive and adaptive sliding mode control (§5.2.8-5.2.10, Figs. 5.22-5.25), on the
planar RR/RT arms and the SCARA (RRT) of :mod:`robustctl.robot.presets`, simulated with
:func:`robustctl.nonlinear.simulate`. The plants carry a 10 % mass error against the controllers'
models wherever the law claims robustness or adaptation. Last, the chapter-4 joint-1 controllers
(H∞, μ, reduced μ, LPV) closed around the nonlinear Bosch SCARA with the joint-1 servo while
joint 2 sweeps [0, π/2] (:mod:`robustctl_plants.bosch_scara.joint_designs_on_robot`), beside their
linear
predictions.
"""

from __future__ import annotations

import math
import time

import numpy as np
from matplotlib.figure import Figure

from robustctl.nonlinear import (
    AdaptiveSlidingMode,
    BoundedSlidingMode,
    ComputedTorque,
    ModelError,
    PDGravity,
    Regressor,
    SlidingMode,
    SlidingModeCT,
    SlotineLi,
    circle,
    filtered_step,
    inertial_parameters,
    quintic,
    regressor,
    simulate,
    sinusoid,
)
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl.robot import presets

from .. import joint_designs_on_robot as ch4
from ..designs import Designs, lpv_box_plants, thesis_reduced_controller
from ..servo import joint_servos

__all__ = ["run"]

_log = section_logger("nonlinear_control")
LAMBDA, K_SWITCH, PHI, KD_SMC = 5.0, 2.0, 0.05, 1.0  # thesis §5.2.5
PD_RR = ((80.0, 310.0), (50.0, 30.0))  # thesis §5.1.3 (k, l)
PD_RT = ((80.0, 245.0), (50.0, 55.0))  # thesis §5.1.3, k2 = 245, l2 = 55
PD_SCARA = ((80.0, 310.0, 500.0), (50.0, 30.0, 60.0))  # thesis gives none for the SCARA
MASS_ERROR = ModelError(mass=1.1)


def _robots():
    return {"RR": presets.planar("RR"), "RT": presets.planar("RT"), "SCARA": presets.scara()}


def _metrics(res, t_from: float) -> dict:
    out = {"rms_error": res.rms_error(t_from).tolist(), "peak_error": res.peak_error(t_from)
           .tolist(), "peak_torque": res.peak_torque.tolist(),
           "chattering_per_s": res.chattering.tolist(), "nfev": res.nfev,
           "wall_s": res.wall_time}
    return out


def _figure(runs: dict, title: str, joints: int = 2) -> Figure:
    # fixed margins instead of layout="constrained": the layout engine redraws the ticks
    # several times and doubled the figure time (measured 7 s against 3.7 s per figure)
    fig = Figure(figsize=(4.2 * joints, 7.0))
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.07, top=0.92, wspace=0.25, hspace=0.12)
    ax = fig.subplots(3, joints, sharex=True, squeeze=False)
    for label, res in runs.items():
        for j in range(joints):
            ax[0, j].plot(res.t, res.q[:, j], label=label)
            ax[1, j].plot(res.t, res.error[:, j], label=label)
            ax[2, j].plot(res.t, res.tau[:, j], label=label, lw=0.8)
    first = next(iter(runs.values()))
    for j in range(joints):
        ax[0, j].plot(first.t, first.q_ref[:, j], "k--", lw=0.8, label="reference")
        ax[0, j].set_title(f"joint {j + 1}")
        ax[2, j].set_xlabel("t [s]")
    for r, lab in enumerate(("q", "e = q_d − q", "τ")):
        ax[r, 0].set_ylabel(lab)
    ax[0, 0].legend(fontsize=7)
    fig.suptitle(title)
    return fig


def _estimate_figure(runs: dict, truth: dict) -> Figure:
    fig = Figure(figsize=(9.0, 3.4))
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.15, top=0.82, wspace=0.35)
    ax = fig.subplots(1, len(runs), squeeze=False)[0]
    for a, (label, res) in zip(ax, runs.items(), strict=True):
        beta = truth[label]
        a.plot(res.t, np.linalg.norm(res.estimate - beta, axis=1) / np.linalg.norm(beta))
        a.set_title(label)
        a.set_xlabel("t [s]")
        a.set_ylabel("‖φ̂ − φ‖ / ‖φ‖")
        a.grid(True, alpha=0.3)
    fig.suptitle("Adaptive laws: base-parameter estimate error (cf. thesis Figs. 5.24-5.25)")
    return fig


def _pd(robots, T, opts) -> tuple:
    step = {"RR": filtered_step([1.0, 0.5], omega=8.0), "RT": filtered_step([1.0, 0.3],
                                                                         omega=8.0)}
    runs, nums = {}, {}
    for name, (k, l) in (("RR", PD_RR), ("RT", PD_RT)):
        rob = robots[name]
        runs[name] = simulate(rob, PDGravity(rob, kp=k, kd=l), step[name], (0.0, T), **opts)
    sc = robots["SCARA"]
    path = circle(sc, center=[0.45, 0.25, -0.1], radius=0.1, period=2.0, q0=[0.3, 1.2, 0.1],
                  samples=60)
    runs["SCARA"] = simulate(sc, PDGravity(sc, kp=PD_SCARA[0], kd=PD_SCARA[1]), path,
                             (0.0, T), **opts)
    for name, res in runs.items():
        nums[name] = _metrics(res, 0.0)
    figs = {
        "fig5_1_3_pd_gravity_rr": _figure({"RR": runs["RR"]}, "PD-gravity, RR, step "
                                          "(cf. thesis Figs. 5.1-5.3)"),
        "fig5_4_pd_gravity_rt": _figure({"RT": runs["RT"]}, "PD-gravity, RT, step "
                                        "(cf. thesis Fig. 5.4)"),
        "fig5_5_7_pd_gravity_scara": _figure({"SCARA": runs["SCARA"]}, "PD-gravity, SCARA, "
                                             "circular path (cf. thesis Figs. 5.5-5.7)"),
    }
    return figs, nums


def _kbar(robot, ref, T) -> np.ndarray:
    """Eq. 218: a bound of |Y φ| along the reference (×1.2 margin for the 10 % mass error)."""
    t = np.linspace(0.0, T, 200)
    r = ref(t)
    tau = regressor(robot, r.q, r.qd, r.qd, r.qdd) @ inertial_parameters(robot)
    return 1.2 * np.abs(tau).max(axis=0) + K_SWITCH


def _smc(robots, T, opts, sgn_T) -> tuple:
    figs, nums = {}, {}
    for name in ("RR", "SCARA"):
        rob = robots[name]
        amp = np.array([1.0, 1.0, 0.05])[:rob.n]
        off = np.array([0.0, 0.0, 0.1])[:rob.n]
        ref = sinusoid(amplitude=amp, frequency=1.0, offset=off)  # thesis §5.2.5, sin(2πt)
        q0 = ref(0.0).q + np.array([0.05, -0.05, 0.0])[:rob.n]
        kw = dict(q0=q0, model_error=MASS_ERROR, **opts)
        laws = {
            "SMC est. sat": SlidingMode(rob, lam=LAMBDA, k=K_SWITCH, kd=KD_SMC, phi=PHI),
            "SMC bounded sat": BoundedSlidingMode(rob.n, kbar=_kbar(rob, ref, 1.0),
                                                  lam=LAMBDA, kd=KD_SMC, phi=PHI),
            "SMC computed torque sat": SlidingModeCT(rob, lam=LAMBDA, rho=K_SWITCH, phi=PHI),
            "computed torque": ComputedTorque(rob, kp=LAMBDA**2, kd=2 * LAMBDA),
        }
        runs = {lab: simulate(rob, law, ref, (0.0, T), **kw) for lab, law in laws.items()}
        if name == "RR" and sgn_T:  # sgn: the step size follows the chattering; a short run
            runs["SMC est. sgn"] = simulate(
                rob, SlidingMode(rob, lam=LAMBDA, k=K_SWITCH, kd=KD_SMC, switching="sgn"),
                ref, (0.0, sgn_T), **(kw | {"method": "RK45", "max_step": 2e-3, "rtol": 1e-3,
                                            "atol": 1e-5}))
        nums[name] = {lab: _metrics(res, 0.5 * res.t[-1]) for lab, res in runs.items()}
        nums[name]["phi_over_lambda"] = PHI / LAMBDA
        # the plant's φ is 1.1 × the model's, so Y φ̃ = 0.1 Y φ: what k must exceed (Eq. 214)
        nums[name]["k_needed"] = ((_kbar(rob, ref, 1.0) - K_SWITCH) / 1.2 * 0.1).tolist()
        figs[f"fig5_8_20_smc_{name.lower()}"] = _figure(
            runs, f"Sliding-mode family, {name}, q_d = sin(2πt), plant +10 % mass "
            "(cf. thesis Figs. 5.8-5.20)")
    return figs, nums


def _adaptive(robots, T, opts) -> tuple:
    runs, truth, nums = {}, {}, {}
    for name in ("RR", "SCARA"):
        rob = robots[name]
        reg = Regressor(rob)
        beta = reg.base_parameters()
        amp = np.array([1.0, 1.0, 0.05])[:rob.n]
        ref = sinusoid(amplitude=amp, frequency=[0.5, 0.8, 0.6][:rob.n],
                       offset=np.array([0.0, 0.0, 0.1])[:rob.n])
        for lab, cls in (("Slotine–Li", SlotineLi), ("adaptive SMC", AdaptiveSlidingMode)):
            law = cls(reg, lam=LAMBDA, kd=10.0, gamma=2.0, phi0=0.5 * beta)
            res = simulate(rob, law, ref, (0.0, T), **opts)
            key = f"{name} {lab}"
            runs[key], truth[key] = res, beta
            rel = np.linalg.norm(res.estimate - beta, axis=1) / np.linalg.norm(beta)
            nums[key] = _metrics(res, 0.5 * T) | {"estimate_error_start": float(rel[0]),
                                                  "estimate_error_end": float(rel[-1]),
                                                  "base_parameters": int(reg.size)}
    figs = {
        "fig5_22_23_adaptive_rr": _figure({k: v for k, v in runs.items() if "RR" in k},
                                          "Adaptive laws, RR (cf. thesis Figs. 5.22-5.23)"),
        "fig5_22_23_adaptive_scara": _figure({k: v for k, v in runs.items() if "SCARA" in k},
                                             "Adaptive laws, SCARA"),
        "fig5_24_25_estimates": _estimate_figure(runs, truth),
    }
    return figs, nums


def _flexible(T, opts) -> tuple:
    """Computed torque on the Bosch SCARA with the joint-1/2 servos (motor, gear, spring).

    The law's model is the rigid equivalent (reflected motor inertias J_m/N² added); θ2 sweeps
    [0, π/2] as in the LPV design's parameter range. Printed Table A.1 numbers (J_m1 = 1.075e-2).
    """
    robot, servo = presets.bosch_scara(), joint_servos()
    model = servo.reflected(robot)
    ref = quintic([0.0, 0.0, 0.1], [0.5, math.pi / 2, 0.1], 0.8 * T)
    ct = ComputedTorque(model, kp=100.0, kd=20.0)
    runs = {"rigid joints (K_s → ∞)": simulate(model, ct, ref, (0.0, T), **opts),
            "flexible servos": simulate(robot, ct, ref, (0.0, T), actuator=servo, **opts)}
    nums = {lab: _metrics(res, 0.0) for lab, res in runs.items()}
    flex = runs["flexible servos"]
    twist = servo.N * flex.actuator_state[:, :2] - flex.q[:, :2]
    nums["flexible servos"]["peak_shaft_torque"] = (servo.Ks * np.abs(twist).max(axis=0)).tolist()
    fig = _figure(runs, "Computed torque, Bosch SCARA, θ2: 0 → π/2, rigid vs flexible servos")
    return {"bosch_scara_flexible_servos": fig}, nums


#: shrink factor of the LPV design box: the one the lpv section's scan selects (γ* = 12.4, within
#: 1.25× the centre plant's 11.8; the boxes × 0.5 and × 1 give γ* = 2070 and 2.3e4)
LPV_SCALE = 0.4


def _cached_mu(study: Designs, quick: bool):
    """The μ controller if this build has designed it already (no D-K run in quick mode)."""
    if not quick:
        return study.mu(quick=False)
    return study.designed_mu(quick=True)


def _chapter4_controllers(study: Designs, quick: bool, verbose: bool) -> tuple[dict, list]:
    from robustctl.lpv import lpv_hinfsyn
    from robustctl.reduction import balanced_truncation

    ctrls = {"H∞ (§4.6.2)": study.robust_hinf().K}
    skipped = []
    mu = _cached_mu(study, quick)
    if mu is None:
        skipped.append("μ and reduced μ (quick mode without a cached D-K design)")
    else:
        ctrls[f"μ, order {mu.K.nstates} (§4.6.3)"] = mu.K
        ctrls["μ reduced to order 4 (balanced truncation)"] = balanced_truncation(mu.K, 4).reduced
    if quick:
        skipped.append("printed reduced controller and LPV (full mode only)")
    else:
        ctrls["reduced, printed in §4.6.5"] = thesis_reduced_controller()
        _log(verbose, f"LPV design on the box shrunk to {LPV_SCALE:g}")
        ctrls[f"LPV (§4.6.6, box × {LPV_SCALE:g})"] = lpv_hinfsyn(
            lpv_box_plants(LPV_SCALE)[1], 1, 1, verbose=False)
    return ctrls, skipped


def _chapter4_figure(runs: dict) -> Figure:
    fig = Figure(figsize=(9.0, 6.0))
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.08, top=0.92, hspace=0.08)
    ax = fig.subplots(2, 1, sharex=True)
    for i, (lab, run) in enumerate(runs.items()):
        c = f"C{i}"
        ax[0].plot(run.t, run.e, color=c, label=f"{lab}: nonlinear")
        lin = run.linear["θ2 = π/2"]
        ax[0].plot(lin.t, lin.error, color=c, ls="--", lw=0.8)
        ax[1].plot(run.t, run.u, color=c)
        ax[1].plot(lin.t, lin.u, color=c, ls="--", lw=0.8)
    ax[0].set_ylabel("e1 = r − θ_L1 [rad]")
    ax[1].set_ylabel("u [A]")
    ax[1].set_xlabel("t [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
    ax[0].legend(fontsize=7)
    fig.suptitle("Chapter-4 joint-1 controllers on the nonlinear SCARA, unit step while θ2: "
                 "0 → π/2 (solid);\nlinear loop frozen at θ2 = π/2 (dashed)", fontsize=10)
    return fig


def _chapter4(study: Designs, quick: bool, verbose: bool) -> tuple:
    ctrls, skipped = _chapter4_controllers(study, quick, verbose)
    T = 1.0 if quick else 3.0  # quick: the sweep's duration
    runs, nums = {}, {}
    for lab, K in ctrls.items():
        _log(verbose, f"chapter-4 controller on the robot: {lab}")
        runs[lab] = ch4.run_controller(K, t_final=T, n_points=151 if quick else 301,
                                       rtol=1e-3, atol=1e-6)
        nums[lab] = runs[lab].metrics()
    nums["t_final"], nums["skipped"] = T, skipped
    nums["sweep_time"], nums["spiral_speed"] = ch4.SWEEP_TIME, ch4.spiral_speed()
    return {"chapter4_on_nonlinear_robot": _chapter4_figure(runs)}, nums


def _chapter4_table(nums: dict) -> str:
    lines = ["| controller | run | RMS e1 | peak e1 | final e1 | peak u [A] | bounded, not growing "
             "|", "|---|---|---|---|---|---|---|"]
    for lab, m in nums.items():
        if not isinstance(m, dict):
            continue
        for kind, v in m.items():
            stable = "yes" if v["bounded_not_growing"] else "no"
            if "poles_stable" in v:
                stable += f" (poles {'stable' if v['poles_stable'] else 'unstable'})"
            lines.append(f"| {lab} | {kind} | {v['rms_error']:.3g} | {v['peak_error']:.3g} | "
                         f"{v['final_error']:.3g} | {v['peak_u']:.3g} | {stable} |")
    return "\n".join(lines)


def _table(nums: dict, keys=("rms_error", "peak_error", "peak_torque",
                             "chattering_per_s")) -> str:
    head = "| run | " + " | ".join(k.replace("_", " ") for k in keys) + " |"
    lines = [head, "|" + "---|" * (len(keys) + 1)]
    for lab, m in nums.items():
        if not isinstance(m, dict):
            continue
        cells = [", ".join(f"{v:.3g}" for v in m[k]) for k in keys]
        lines.append(f"| {lab} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _within(nums: dict, bound: float) -> str:
    ok = [lab for lab, m in nums.items() if isinstance(m, dict) and max(m["peak_error"]) <= bound]
    return ", ".join(ok) if ok else "none"


def run(*, quick: bool = False, verbose: bool = False,
        context: Designs | None = None) -> SectionResult:
    """Run the chapter-5 experiments (quick: 0.3 s runs, loose tolerances, no sgn run).

    ``context``: the build's :class:`~robustctl_plants.bosch_scara.designs.Designs` (default: a new
    one),
    whose H∞ and μ controllers the chapter-4 experiment closes around the robot.
    """
    t0 = time.perf_counter()
    study = Designs() if context is None else context
    # quick: 0.3 s runs and no sgn run (its step size follows the chattering)
    T, sgn_T = (0.3, None) if quick else (1.5, 0.2)
    opts = {"rtol": 1e-3 if quick else 1e-4, "atol": 1e-5 if quick else 1e-6,
            "n_points": 61 if quick else 401}
    robots = _robots()
    _log(verbose, "PD-gravity (RR, RT step; SCARA circle)")
    f_pd, n_pd = _pd(robots, T, opts)
    _log(verbose, f"sliding-mode family and computed torque (RR, SCARA) "
                  f"[{time.perf_counter() - t0:.1f} s]")
    f_smc, n_smc = _smc(robots, T, opts, sgn_T)
    _log(verbose, f"adaptive laws (RR, SCARA) [{time.perf_counter() - t0:.1f} s]")
    f_ad, n_ad = _adaptive(robots, T, opts)
    _log(verbose, f"Bosch SCARA with flexible joint servos [{time.perf_counter() - t0:.1f} s]")
    # quick: 0.3 s (was 0.5 s): the undamped-spring instability already shows, at 60 % of the
    # cost of the section's most expensive run
    f_fx, n_fx = _flexible(T if quick else max(T, 0.5), opts)
    _log(verbose, f"chapter-4 joint controllers on the nonlinear robot "
                  f"[{time.perf_counter() - t0:.1f} s]")
    f_c4, n_c4 = _chapter4(study, quick, verbose)
    ad_keys = ("rms_error", "peak_error", "peak_torque")
    est = "\n".join(f"| {k} | {v['base_parameters']} | {v['estimate_error_start']:.3f} | "
                    f"{v['estimate_error_end']:.3f} |" for k, v in n_ad.items())
    summary = (
        "Chapter-5 laws on the RNE core (RR, RT planar arms and the SCARA preset), simulated "
        f"for {T:g} s with LSODA; a 10 % mass error separates the plant from the models of the "
        "sliding-mode laws and computed torque. Errors are joint errors e = q_d − q [rad or m] "
        "over the second half of each run (PD-gravity: whole run), torques [N m or N], "
        "chattering = total variation of τ per second. The thesis prints gains and figures but "
        "no error or torque values, so the tables stand alone.\n\n"
        "**PD-gravity** (thesis gains)\n\n" + _table(n_pd) + "\n\n"
        "**Sliding-mode family, RR** (Λ = 5, k = 2, Φ = 0.05; Φ/λ = "
        f"{PHI / LAMBDA:.3g}). With the 10 % mass error |Y φ̃| reaches "
        f"{', '.join(f'{v:.3g}' for v in n_smc['RR']['k_needed'])} N m along the reference "
        "(Eq. 214), more than the thesis's k = 2, so Φ/λ bounds the error only for a law "
        "whose gain covers it. Peak error (second half) within Φ/λ: "
        + _within(n_smc["RR"], PHI / LAMBDA) + ".\n\n" + _table(n_smc["RR"]) + "\n\n"
        "**Sliding-mode family, SCARA**\n\n" + _table(n_smc["SCARA"]) + "\n\n"
        "**Adaptive laws** (φ̂(0) = ½ φ, Γ = 2 I, K_D = 10)\n\n" + _table(n_ad, ad_keys)
        + "\n\n| run | base parameters | ‖φ̃‖/‖φ‖ start | end |\n|---|---|---|---|\n" + est
        + "\n\n**Bosch SCARA, computed torque with the joint servos of Table A.1** (motor, gear, "
        "torsion spring K_s; current loop ideal; model = rigid equivalent with J_m/N²). "
        "With D_s = 0 (not given) a link-side law through the spring gives, per joint, the "
        "characteristic polynomial J_m' J_L s⁴ + K_s M s² + K_s M K_d s + K_s M K_p (J_m' = "
        "J_m/N², M = J_m' + J_L): no s³ term, so by Routh the loop is unstable for any gains. "
        "The flexible run shows it (errors and shaft torques growing while the rigid "
        "equivalent tracks); the chapter-4 designs close the loop on the full joint model for "
        "this reason.\n\n" + _table(n_fx) + "\n\n"
        "**The chapter-4 joint-1 controllers on the nonlinear robot.** Each u = K (r − θ_L1) "
        "drives joint 1 through its servo with armature and PI current loop (Tables A.1-A.2, "
        "link friction F_vL1 = 90 N m s/rad) on the RNE model of the Bosch SCARA; controller "
        "states are ODE states of the same LSODA integration (no discretisation). Reference: "
        "the unit step r = 1 rad the designs were judged on; meanwhile joint 2 (PD with the "
        "constant joint-3 weight fed forward) follows a quintic θ2: 0 → π/2 in "
        f"{n_c4['sweep_time']:g} s (peak θ̇2 = {1.875 * math.pi / 2 / n_c4['sweep_time']:.2f} "
        "rad/s), so J_L1 = M11(θ2) runs over its whole range 10.9 → 7.46 kg m². The polytopic "
        "LPV design has no rate bound (quadratic: any rate); the thesis's spiral test trajectory "
        f"(Eq. 137) moves 1/J_L as fast as θ̇2 ≈ {n_c4['spiral_speed']:.0f} rad/s would. The "
        "LPV controller is scheduled on the measured p = (1/M11(θ2), F_vL1/M11(θ2)), clipped "
        f"into its design box (the full box × {LPV_SCALE:g}, the lpv section's choice). "
        "Beside each nonlinear run: the same controller on the linear joint model frozen at "
        "θ2 = 0 and θ2 = π/2, same reference ('poles': the frozen loop's eigenvalues). "
        f"Runs of {n_c4['t_final']:g} s; 'bounded, not growing': finite and the peak |e1| of the "
        "last quarter below that of the first three quarters."
        + (f" Not run: {'; '.join(n_c4['skipped'])}." if n_c4["skipped"] else "")
        + "\n\n" + _chapter4_table(n_c4)
    )
    comps = [
        Comparison("SMC sat steady error within Φ/λ (RR, joint 1)",
                   n_smc["RR"]["SMC est. sat"]["peak_error"][0], PHI / LAMBDA, "rad",
                   "boundary-layer bound Φ/λ of §5.2.3; it holds only if k exceeds |Y φ̃| "
                   f"(here up to {max(n_smc['RR']['k_needed']):.3g} N m > k = 2)",
                   "thesis §5.2.5 Φ, Λ"),
    ]
    _log(verbose, f"done in {time.perf_counter() - t0:.1f} s")
    return SectionResult(title="Nonlinear control (thesis chapter 5)", summary=summary
                         + "\n\nReproduce: `python reports/nonlinear_control.py`",
                         figures=f_pd | f_smc | f_ad | f_fx | f_c4,
                         numbers={"pd_gravity": n_pd, "sliding_mode": n_smc, "adaptive": n_ad,
                                  "flexible_servos": n_fx, "chapter4_on_robot": n_c4,
                                  "quick": quick, "t_final": T},
                         comparisons=comps)
