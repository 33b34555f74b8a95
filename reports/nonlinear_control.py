"""The model-based laws of thesis chapter 5 on the robot core: PD plus gravity compensation
(§5.1), the sliding-mode family and computed torque (§5.2.1–5.2.7) with a 10 % mass error in
the plant, Slotine–Li adaptive control (§5.2.8), and computed torque on the Bosch SCARA with
its flexible joint servos (Table A.1).

Run: python reports/nonlinear_control.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` simulates 0.3 s with loose tolerances (1.5 s otherwise); figures
# and numbers go to ``--out`` (default ``reports/out/nonlinear_control``).
import argparse
import json
import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

import robustctl as rc
from robustctl.nonlinear import filtered_step, quintic, sinusoid
from robustctl.robot import presets

# the thesis's gains (§5.1, §5.2.5)
from robustctl_plants.bosch_scara.sections.nonlinear_control import (
    K_SWITCH,
    KD_SMC,
    LAMBDA,
    MASS_ERROR,
    PD_RR,
    PHI,
)
from robustctl_plants.bosch_scara.servo import joint_servos

parser = argparse.ArgumentParser(description="Nonlinear control laws of thesis chapter 5.")
parser.add_argument("--quick", action="store_true", help="0.3 s runs, loose tolerances")
parser.add_argument("--out", type=Path, default=Path("reports/out/nonlinear_control"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)
T = 0.3 if args.quick else 1.5
opts = {"rtol": 1e-3 if args.quick else 1e-4, "atol": 1e-5 if args.quick else 1e-6,
        "n_points": 61 if args.quick else 401}


def panels(runs, title):
    """Joint coordinates, errors and torques of some runs, one column per joint (2 joints)."""
    fig = Figure(figsize=(8.4, 7.0), layout="constrained")
    ax = fig.subplots(3, 2, sharex=True)
    for label, res in runs.items():
        for j in range(2):
            ax[0, j].plot(res.t, res.q[:, j], label=label)
            ax[1, j].plot(res.t, res.error[:, j])
            ax[2, j].plot(res.t, res.tau[:, j], lw=0.8)
    for r, lab in enumerate(("q", "e = q_d − q", "τ")):
        ax[r, 0].set_ylabel(lab)
    ax[0, 0].legend(fontsize=7)
    fig.suptitle(title)
    return fig


figures, numbers = {}, {}

# %%
# PD plus gravity compensation on the planar RR arm, filtered step (thesis §5.1.3 gains).
rr = presets.planar("RR")
pd = rc.simulate(rr, rc.PDGravity(rr, kp=PD_RR[0], kd=PD_RR[1]),
                 filtered_step([1.0, 0.5], omega=8.0), (0.0, T), **opts)
numbers["pd_gravity_rr_rms_error"] = pd.rms_error(0.0).tolist()
figures["fig5_1_3_pd_gravity_rr"] = panels({"RR": pd}, "PD-gravity, RR, step")

# %%
# The sliding-mode family and computed torque on the RR arm tracking q_d = sin(2πt); the
# plant's masses are 10 % above the laws' model. Errors over the second half of the run.
ref = sinusoid(amplitude=[1.0, 1.0], frequency=1.0, offset=[0.0, 0.0])
kw = {"q0": ref(0.0).q + np.array([0.05, -0.05]), "model_error": MASS_ERROR, **opts}
laws = {"SMC est. sat": rc.SlidingMode(rr, lam=LAMBDA, k=K_SWITCH, kd=KD_SMC, phi=PHI),
        "SMC computed torque sat": rc.SlidingModeCT(rr, lam=LAMBDA, rho=K_SWITCH, phi=PHI),
        "computed torque": rc.ComputedTorque(rr, kp=LAMBDA**2, kd=2 * LAMBDA)}
runs = {label: rc.simulate(rr, law, ref, (0.0, T), **kw) for label, law in laws.items()}
for label, res in runs.items():
    numbers[f"rr {label} peak_error"] = res.peak_error(0.5 * res.t[-1]).tolist()
    print(f"RR, {label}: peak error (second half) {numbers[f'rr {label} peak_error']} rad, "
          f"boundary layer Φ/λ = {PHI / LAMBDA:.3g}")
figures["fig5_8_20_smc_rr"] = panels(runs, "Sliding-mode family, RR, +10 % mass")

# %%
# Slotine–Li adaptive control on the RR arm, starting from half the true base parameters.
reg = rc.Regressor(rr)
beta = reg.base_parameters()
ref_ad = sinusoid(amplitude=[1.0, 1.0], frequency=[0.5, 0.8], offset=[0.0, 0.0])
ad = rc.simulate(rr, rc.SlotineLi(reg, lam=LAMBDA, kd=10.0, gamma=2.0, phi0=0.5 * beta),
                 ref_ad, (0.0, T), **opts)
rel = np.linalg.norm(ad.estimate - beta, axis=1) / np.linalg.norm(beta)
numbers["slotine_li_rr_estimate_error"] = [float(rel[0]), float(rel[-1])]
print(f"Slotine–Li, RR: ‖φ̂ − φ‖/‖φ‖ from {rel[0]:.3f} to {rel[-1]:.3f}")
figures["fig5_22_23_adaptive_rr"] = panels({"Slotine–Li": ad}, "Slotine–Li adaptive, RR")

# %%
# Computed torque on the Bosch SCARA, θ2 from 0 to π/2: rigid joints against the flexible
# servos of Table A.1 (motor, gear, torsion spring). With no spring damping the link-side law
# through the spring is unstable for any gains (Routh: no s³ term).
scara, servo = presets.bosch_scara(), joint_servos()
model = servo.reflected(scara)
Tf = max(T, 0.5)
move = quintic([0.0, 0.0, 0.1], [0.5, math.pi / 2, 0.1], 0.8 * Tf)
law = rc.ComputedTorque(model, kp=100.0, kd=20.0)
flex = {"rigid joints (K_s → ∞)": rc.simulate(model, law, move, (0.0, Tf), **opts),
        "flexible servos": rc.simulate(scara, law, move, (0.0, Tf), actuator=servo, **opts)}
for label, res in flex.items():
    numbers[f"bosch {label} peak_error"] = res.peak_error(0.0).tolist()
    print(f"Bosch SCARA, {label}: peak error {numbers[f'bosch {label} peak_error']}")
figures["bosch_scara_flexible_servos"] = panels(flex, "Computed torque, Bosch SCARA")

# %%
# Write the figures and the numbers (compare with the report section ``nonlinear_control``).
for stem, fig in figures.items():
    fig.savefig(args.out / f"{stem}.png", dpi=110)
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
