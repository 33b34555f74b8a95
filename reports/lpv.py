"""Gain-scheduled (polytopic LPV) H∞ control of Bosch SCARA joint 1 (thesis §4.5, §4.6.6,
Figs. 4.42–4.43): the joint model is affine in p1 = 1/J_L and p2 = F_vL/J_L, so the parameter
box is a polytope of four vertex plants; an Apkarian–Gahinet LPV controller on a reduced box,
simulated along the thesis's spiral parameter trajectory and at frozen parameters.

Run: python reports/lpv.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` takes coarser time grids and looser ODE tolerances; figures and
# numbers go to ``--out`` (default ``reports/out/lpv``).
import argparse
import json
from pathlib import Path

import control as ct
import numpy as np

import robustctl as rc
from robustctl import plotting
from robustctl.errors import SolverError
from robustctl.lpv import (
    PolytopicSystem,
    frozen_step_responses,
    lpv_gamma_opt,
    lpv_hinfsyn,
    simulate_lpv,
    tracking_metrics,
)
from robustctl_plants.bosch_scara import lpv_joint_model
from robustctl_plants.bosch_scara.designs import (
    lpv_box_plants,
    lpv_generalized_plant,
    lpv_joint,
    lpv_spiral,
)
from robustctl_plants.bosch_scara.sections.lpv import (  # the box scan's rule
    GAMMA_GROWTH,
    SCALES,
    T_END,
)

parser = argparse.ArgumentParser(description="Polytopic LPV H-inf design of joint 1.")
parser.add_argument("--quick", action="store_true", help="coarser time grids")
parser.add_argument("--out", type=Path, default=Path("reports/out/lpv"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)

# %%
# Plant and weights: the four vertex plants of the (1/J_L, F_vL/J_L) box, each in the
# generalized plant of Eq. 135, inputs (r, τ_LD, u), outputs (Wp (r − θ_L), Wu u, r − θ_L),
# Wp = (s/M + ωc)/(s + ωc A), M = 1.5, ωc = 10 rad/s, A = 1e-4, Wu = 1.
full = lpv_joint_model(1)
centre = PolytopicSystem([lpv_generalized_plant(lpv_joint(full.centre))], [full.centre],
                         full.names)
g_centre = lpv_gamma_opt(centre, 1, 1)
g_full = lpv_gamma_opt(lpv_box_plants(1.0)[1], 1, 1)
print(f"quadratic γ*: frozen centre plant {g_centre:.4g}, full box {g_full:.4g}")

# %%
# The design box: shrink the box about its centre until γ* is within 25 % of the centre's.
scale = SCALES[-1]
for s in SCALES:
    try:
        g = lpv_gamma_opt(lpv_box_plants(s)[1], 1, 1)
    except SolverError as exc:
        print(f"box × {s:g}: solver failure ({exc})")
        continue
    print(f"box × {s:g}: γ* = {g:.4g}")
    if g <= GAMMA_GROWTH * g_centre:
        scale = s
        break
plant, gen = lpv_box_plants(scale)

# %%
# Synthesis: the LPV controller K(p) on the reduced box (vertex controllers, interpolated
# with the plant's polytopic coordinates), and an LTI H∞ design at the box centre.
res = lpv_hinfsyn(gen, 1, 1)
K_lti = rc.hinfsyn(lpv_generalized_plant(lpv_joint(full.centre)), 1, 1).K
print(f"LPV design on the box × {scale:g}: γ = {res.gamma:.4g}")

# %%
# Analysis: the scheduled loop along the spiral p(t) = c + h ⊙ e^(−4t) (cos 100t, sin 100t)
# (Eq. 137) for a unit reference step, and the frozen-parameter steps of both designs at 20
# points of the box (10 % … 90 % of each range).
t = np.linspace(0.0, T_END, 1501 if args.quick else 4501)
sim = simulate_lpv(plant, res, lpv_spiral(plant.centre, plant.halfwidth), t, lambda _t: 1.0,
                   rtol=1e-5 if args.quick else 1e-7, atol=1e-8 if args.quick else 1e-10)
m = tracking_metrics(t, sim["y"][:, 0], 1.0, u=sim["u"][:, 0])
lo, hi = plant.lower, plant.upper
pts = np.array([[lo[0] + a * (hi[0] - lo[0]), lo[1] + b * (hi[1] - lo[1])]
                for a in np.linspace(0.1, 0.9, 5) for b in np.linspace(0.1, 0.9, 4)])
tf = np.linspace(0.0, T_END, 751 if args.quick else 1501)
frozen = frozen_step_responses(plant, res, pts, tf)
lti = [ct.step_response(ct.feedback(plant.at(p)[0, 0] * K_lti, 1), T=tf).outputs.ravel()
       for p in pts]
print(f"spiral: overshoot {m.overshoot:.1f} %, settling (2 %) {m.settling_time:.3g} s")

# %%
# Figures: the trajectory with the scheduled loop's response (Figs. 4.42–4.43) and the frozen
# steps of the LPV and the LTI design.
figures = {
    "fig4_42_parameter_trajectory": plotting.lpv_trajectory(
        sim["t"], sim["p"], y=sim["y"][:, 0], r=sim["r"][:, 0], u=sim["u"][:, 0],
        box=[[lo[0], hi[0]], [lo[1], hi[1]]], vertices=plant.params,
        param_names=("p1 = 1/J_L [1/(kg m²)]", "p2 = F_vL/J_L [1/s]"),
        output_label="θ_L [rad]", design="LPV K(p)",
        title="Scheduled loop along the spiral p(t) (reduced box)"),
    "fig4_43_frozen_steps": plotting.step_family(
        {"LPV K(p)": [(tf, y) for y in frozen["y"]], "LTI (centre H∞)": [(tf, y) for y in lti]},
        ylabel="θ_L [rad]", reference=1.0, title="Frozen-parameter reference steps (20 points)"),
}
for stem, fig in figures.items():
    fig.savefig(args.out / f"{stem}.png", dpi=110)

# %%
# The numbers, for comparison with the report section ``lpv``.
numbers = {"gamma_opt_centre": g_centre, "gamma_opt_full_box": g_full, "box_scale": scale,
           "lpv_gamma": res.gamma, "spiral_overshoot_pct": m.overshoot,
           "spiral_settling_time": m.settling_time}
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
