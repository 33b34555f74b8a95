"""Mixed-sensitivity H∞ designs for Bosch SCARA joint 1 (thesis §4.6.1, Figs. 4.11–4.12):
min ‖[wP S; wu KS]‖∞ with wP1 (design 1) or wP2 (design 2) and wu = 1, on a design model
whose integrator is shifted to −1e-4 rad/s; every controller analysed on the true plant.

Run: python reports/nominal_mixsyn.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` takes coarser frequency grids; figures and numbers go to ``--out``.
import argparse
import json
from pathlib import Path

import numpy as np

import robustctl as rc
from robustctl import plotting
from robustctl.errors import AssumptionError
from robustctl_plants.bosch_scara.problems import HINF_RTOL, closed_loops, mixsyn_problem

parser = argparse.ArgumentParser(description="S/KS mixed-sensitivity designs of joint 1.")
parser.add_argument("--quick", action="store_true", help="coarser frequency grid")
parser.add_argument("--out", type=Path, default=Path("reports/out/nominal_mixsyn"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)

# %%
# Plant and weights. ``mixsyn_problem(n)`` builds ``augw(G, wP_n, 1)`` for the joint model
# ``u -> θ_L``, wP1 = (s/M + ωB)/(s + ωB A), wP2 its second-order version, M = 1.5,
# ωB = 10 rad/s, A = 1e-4 (docs/models/weights.md). On the true plant the integrator makes
# the problem violate the H∞ assumptions:
prob1 = mixsyn_problem(1)
try:
    rc.hinfsyn(rc.augw(prob1.G_true, prob1.weight, 1.0), 1, 1)
except AssumptionError as exc:
    print("true plant:", exc)
print(prob1.note)

# %%
# Synthesis on the shifted design model, analysis on the true plant: loop metrics (‖S‖∞,
# ‖T‖∞, margins, crossover) and unit steps of the reference and of the load torque.
designs = {}
for n in (1, 2):
    prob = mixsyn_problem(n)
    res = rc.hinfsyn(prob.generalized, rtol=HINF_RTOL)
    loop = rc.loop_metrics(prob.plant[0, 0], res.K)
    loops = closed_loops(prob.plant, res.K)
    t = np.linspace(0.0, 40.0 / loop.wc, 4001)  # 40 crossover time constants
    ref, dist = rc.step_metrics(loops.T, t=t), rc.step_metrics(loops.SGd, t=t)
    designs[n] = {"prob": prob, "res": res, "loops": loops, "t": t}
    print(f"design {n}: γ = {res.gamma:.5g} (verified {res.verified_norm:.5g}), order "
          f"{res.K.nstates}; ‖S‖∞ = {loop.ms:.3f}, ‖T‖∞ = {loop.mt:.3f}, ωc = {loop.wc:.3f} "
          f"rad/s, PM = {loop.pm:.1f}°; overshoot {ref.overshoot:.1f} %, load-step steady "
          f"state {dist.steady_state:.3g} rad/(N m)")
    designs[n]["numbers"] = {"gamma": res.gamma, "ms": loop.ms, "mt": loop.mt, "wc": loop.wc,
                             "pm_deg": loop.pm, "reference_overshoot_pct": ref.overshoot,
                             "disturbance_steady_state": dist.steady_state}

# %%
# Figures: ``|S|`` against ``1/|wP|`` (thesis Fig. 4.11) and the step responses (Fig. 4.12).
omega = np.logspace(-4, 4, 300 if args.quick else 800)
figures = {}
for n, d in designs.items():
    figures[f"fig4_11_sensitivity_vs_weight_design{n}"] = plotting.weight_vs_sensitivity(
        {f"design {n}": d["loops"].S}, d["prob"].weight, omega,
        complementary={f"design {n}": d["loops"].T}, title=f"Design {n}: |S| and 1/|wP{n}|")
t = max((d["t"] for d in designs.values()), key=lambda x: x[-1])
figures["fig4_12_reference_steps"] = plotting.step_family(
    {f"design {n}": [d["loops"].T] for n, d in designs.items()}, t, ylabel="θ_L [rad]",
    reference=1.0, title="Reference step r = 1 rad (true plant)")
figures["fig4_12_disturbance_steps"] = plotting.step_family(
    {f"design {n}": [d["loops"].SGd] for n, d in designs.items()}, t, kind="disturbance",
    ylabel="θ_L [rad]", title="Load-torque step τ_LD = 1 N m (true plant)")
for stem, fig in figures.items():
    fig.savefig(args.out / f"{stem}.png", dpi=110)

# %%
# The numbers, for comparison with the report section ``nominal_mixsyn``.
numbers = {f"design{n}": d["numbers"] for n, d in designs.items()}
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
