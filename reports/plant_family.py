"""Perturbed open-loop family of the Bosch SCARA joint-1 servo model (thesis Fig. 4.15): the
uncertain model with real δ_J (on 1/J_L) and δ_F (on F_vL), evaluated on a δ grid; poles,
torsional resonance and damping of every member.

Run: python reports/plant_family.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` takes a 3 × 3 δ grid instead of 5 × 5; figures and numbers go to
# ``--out`` (default ``reports/out/plant_family``).
import argparse
import json
from pathlib import Path

import control as ct
import numpy as np
from matplotlib.figure import Figure

from robustctl import plotting
from robustctl_plants.bosch_scara import parameters, torsional_mode, uncertain_joint_model
from robustctl_plants.bosch_scara.problems import delta_grid_points

parser = argparse.ArgumentParser(description="Open-loop family of the joint-1 servo model.")
parser.add_argument("--quick", action="store_true", help="3 x 3 grid instead of 5 x 5")
parser.add_argument("--out", type=Path, default=Path("reports/out/plant_family"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)

# %%
# The plant: the 6-state joint servo model (inputs current set point ``u`` [A] and load
# torque ``tau_LD`` [N m], output ``theta_L`` [rad]) with J_L from the robot core, made
# uncertain in 1/J_L and F_vL (docs/models/uncertainty_lpv.md).
G = uncertain_joint_model(1)
p = parameters(1)
print(G)
print(f"J_L in {p['JL'].range} kg m², nominal {p['JL'].value:.3f}; "
      f"F_vL in {p['FvL'].range} N m s/rad, nominal {p['FvL'].value:g}")

# %%
# The family on the δ grid −1 ≤ δ_J, δ_F ≤ 1: every member's poles and torsional mode.
points = delta_grid_points(args.quick)
family = G.grid(points)
rows = []
for values, member in family:
    freq, zeta = torsional_mode(member)
    poles = ct.poles(member)
    rows.append({"J_L": values["JL1"], "F_vL": values["FvL1"], "resonance_hz": freq / (2 * np.pi),
                 "damping": zeta, "integrators": int(np.sum(np.abs(poles) < 1e-9)),
                 "stable_otherwise": bool(np.all(poles[np.abs(poles) >= 1e-9].real < 0))})
    print(f"J_L = {rows[-1]['J_L']:6.3f}  F_vL = {rows[-1]['F_vL']:6.1f}  "
          f"f_res = {rows[-1]['resonance_hz']:6.3f} Hz  ζ = {zeta:.4f}")
freqs = [r["resonance_hz"] for r in rows]
zetas = [r["damping"] for r in rows]
print(f"resonance {min(freqs):.2f} … {max(freqs):.2f} Hz, ζ {min(zetas):.4f} … {max(zetas):.4f}")

# %%
# Figures: Bode magnitude of the family for both inputs (thesis Fig. 4.15 is u → θ_L), and
# the torsional mode against J_L, one line per F_vL.
omega = np.logspace(-1, 3.5, 500)
figures = {
    "fig4_15_open_loop_family": plotting.family_bode(
        family, omega, nominal=G.nominal, input=0, title="Joint 1: perturbed open loop u → θ_L"),
    "open_loop_family_disturbance": plotting.family_bode(
        family, omega, nominal=G.nominal, input=1,
        title="Joint 1: perturbed open loop τ_LD → θ_L"),
}
fig = Figure(figsize=(7.0, 5.0), layout="constrained")
ax_f, ax_z = fig.subplots(2, 1, sharex=True)
for fv in sorted({r["F_vL"] for r in rows}):
    line = sorted((r for r in rows if r["F_vL"] == fv), key=lambda r: r["J_L"])
    ax_f.plot([r["J_L"] for r in line], [r["resonance_hz"] for r in line], "o-",
              label=f"F_vL = {fv:.0f} N m s/rad")
    ax_z.plot([r["J_L"] for r in line], [r["damping"] for r in line], "o-")
ax_f.set_ylabel("torsional resonance [Hz]")
ax_z.set_ylabel("damping ratio ζ [-]")
ax_z.set_xlabel("link inertia J_L [kg m²]")
ax_f.legend(fontsize="small")
figures["torsional_mode_over_grid"] = fig
for stem, f in figures.items():
    f.savefig(args.out / f"{stem}.png", dpi=110)

# %%
# The numbers, for comparison with the report section ``plant_family``.
numbers = {"grid_points_per_parameter": points,
           "resonance_hz_range": [min(freqs), max(freqs)],
           "damping_range": [min(zetas), max(zetas)],
           "all_members_one_integrator": all(r["integrators"] == 1 and r["stable_otherwise"]
                                             for r in rows)}
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
