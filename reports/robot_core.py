"""The reconfigurable robot core behind the Bosch SCARA models (thesis chapters 2–3): workspaces
over twist angle (Fig. 2.4), manipulability maps of the ABB and Stanford arms (Figs. 2.6–2.7),
the PUMA 560 inertia over (q2, q3) (Figs. 3.10–3.12) and the Bosch SCARA link inertia J_L1 =
M11(θ2) with the masses calibrated against Table A.3.

Run: python reports/robot_core.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` takes coarser grids and fewer samples; figures and numbers go to
# ``--out`` (default ``reports/out/robot_core``).
import argparse
import json
import math
from pathlib import Path

import numpy as np

from robustctl import plotting
from robustctl.robot import presets, workspace
from robustctl_plants.bosch_scara.designs import robot_core_grids

parser = argparse.ArgumentParser(description="Robot-core analyses of thesis chapters 2-3.")
parser.add_argument("--quick", action="store_true", help="coarser grids, fewer samples")
parser.add_argument("--out", type=Path, default=Path("reports/out/robot_core"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)
grids = robot_core_grids(args.quick)
figures, numbers = {}, {}

# %%
# Workspaces: the RRR structure with the twist of joint 2 set to π/16 … π/2 (Fig. 2.4),
# sampled at random joint values.
rrr = presets.structure("RRR")
for alpha in (math.pi / 16, math.pi / 8, math.pi / 4, math.pi / 2):
    arm = rrr.reconfigure(1, "R", alpha=alpha)
    ws = workspace(arm, method="random", samples=grids["workspace_samples"],
                   rng=np.random.default_rng(0))
    label = f"α2 = π/{round(math.pi / alpha)}"
    numbers[f"max_reach_m {label}"] = ws.max_reach
    print(f"RRR, {label}: max reach {ws.max_reach:.3f} m")
figures["fig2_4_rrr_workspace_alpha_pi2"] = plotting.workspace_plot(
    ws.points, plane="xz", design="RRR, α2 = π/2")

# %%
# Translational manipulability of the ABB arm over (θ2, θ3) (Fig. 2.6, Eq. 18) and of the
# Stanford arm over (θ2, d3) (Fig. 2.7).
k = grids["map_points"]
th = np.linspace(-math.pi, math.pi, k)


def grid_map(robot, x, y, q0):
    """Manipulability over joints 2 and 3 on the grid x × y, the others at q0."""
    X, Y = np.meshgrid(x, y)
    Q = np.tile(np.asarray(q0, dtype=float), (X.size, 1))
    Q[:, 1], Q[:, 2] = X.ravel(), Y.ravel()
    return robot.manipulability(Q, axes="trans").reshape(X.shape)


mu_abb = grid_map(presets.abb(), th, th, [0.0, 0.0, 0.0])
d3 = np.linspace(0.0, 1.0, k)
mu_stanford = grid_map(presets.stanford(), th, d3, [0.0, 0.0, 0.5])
numbers["abb_mu_max"] = float(mu_abb.max())
numbers["stanford_mu_max"] = float(mu_stanford.max())
print(f"ABB max manipulability {mu_abb.max():.4f} m³ (thesis 0.079, other link lengths); "
      f"Stanford {mu_stanford.max():.4f}")
figures["fig2_6_abb_manipulability"] = plotting.manipulability_map(
    th, th, mu_abb, xlabel="θ2 [rad]", ylabel="θ3 [rad]", design="ABB RRR (Eq. 18)")
figures["fig2_7_stanford_manipulability"] = plotting.manipulability_map(
    th, d3, mu_stanford, xlabel="θ2 [rad]", ylabel="d3 [m]", design="Stanford RRT")

# %%
# PUMA 560 inertia matrix over (q2, q3) by recursive Newton–Euler (Figs. 3.10–3.12).
puma = presets.puma560()
Q2, Q3 = np.meshgrid(th, th)
Q = np.zeros((Q2.size, 6))
Q[:, 1], Q[:, 2] = Q2.ravel(), Q3.ravel()
M = puma.inertia(Q).reshape(k, k, 6, 6)
numbers["puma_M11_ratio"] = float(M[..., 0, 0].max() / M[..., 0, 0].min())
print(f"PUMA 560: max(M11)/min(M11) = {numbers['puma_M11_ratio']:.4f} (thesis 1.7683 for its "
      "reconfigured arm)")
for (i, j), fig_no in (((0, 0), "3_10"), ((0, 1), "3_11"), ((1, 1), "3_12")):
    figures[f"fig{fig_no}_puma_M{i + 1}{j + 1}"] = plotting.manipulability_map(
        th, th, M[..., i, j], xlabel="q2 [rad]", ylabel="q3 [rad]",
        value_label=f"M{i + 1}{j + 1} [kg m²]", title=f"PUMA 560: M{i + 1}{j + 1}(q2, q3)")

# %%
# Bosch SCARA: link masses calibrated so that J_L1 = M11 is 10.9 kg m² at θ2 = 0 and
# 7.46 kg m² at θ2 = π/2 (thesis Table A.3); J_L1 over θ2 is the uncertain parameter of the
# joint-1 servo model.
scara = presets.bosch_scara()
th2 = np.linspace(-math.pi, math.pi, grids["line_points"])
M_scara = scara.inertia(np.column_stack([np.zeros_like(th2), th2, np.zeros_like(th2)]))
M0, M90 = scara.inertia([[0, 0, 0], [0, math.pi / 2, 0]])[:, 0, 0]
numbers |= {"bosch_m1_kg": scara.links[0].mass, "bosch_m2_kg": scara.links[1].mass,
            "bosch_M11_theta2_0": float(M0), "bosch_M11_theta2_pi2": float(M90)}
print(f"Bosch SCARA: m1 = {scara.links[0].mass:.3f} kg, m2 = {scara.links[1].mass:.3f} kg, "
      f"J_L1 = {M90:.2f} … {M0:.2f} kg m² for θ2 ∈ [0, π/2]")
figures["bosch_scara_inertia"] = plotting.inertia_variation(
    th2, M_scara[:, :2, :2], qlabel="θ2 [rad]", design="Bosch SCARA (calibrated)")

# %%
# Write the figures and the numbers (compare with the report section ``robot_core``).
for stem, fig in figures.items():
    fig.savefig(args.out / f"{stem}.png", dpi=110)
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
