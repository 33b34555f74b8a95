"""Study section ``nonlinear_control``: the model-based laws of thesis chapter 5.

PD plus gravity compensation (§5.1, Figs. 5.1-5.7), computed torque (§5.2.1-5.2.2), sliding mode
on the estimated model with sgn and sat(s/Φ) switching (§5.2.4-5.2.5, Figs. 5.8-5.12), on a
bounded model (§5.2.6, Figs. 5.13-5.17) and on computed torque (§5.2.7, Figs. 5.18-5.20), and
Slotine–Li adaptive and adaptive sliding mode control (§5.2.8-5.2.10, Figs. 5.22-5.25), on the
planar RR/RT arms and the SCARA (RRT) of :mod:`robustctl.robot.presets`, simulated with
:func:`robustctl.nonlinear.simulate`. The plants carry a 10 % mass error against the controllers'
models wherever the law claims robustness or adaptation.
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
    fig = Figure(figsize=(4.2 * joints, 7.0), layout="constrained")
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
    fig = Figure(figsize=(9.0, 3.4), layout="constrained")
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


def run(*, quick: bool = False, verbose: bool = True) -> SectionResult:
    """Run the chapter-5 experiments (quick: 0.3 s runs, loose tolerances, no sgn run)."""
    t0 = time.perf_counter()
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
    f_fx, n_fx = _flexible(max(T, 0.5), opts)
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
        "this reason.\n\n" + _table(n_fx)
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
                         figures=f_pd | f_smc | f_ad | f_fx,
                         numbers={"pd_gravity": n_pd, "sliding_mode": n_smc, "adaptive": n_ad,
                                  "flexible_servos": n_fx,
                                  "quick": quick, "t_final": T},
                         comparisons=comps)
