"""Order reduction of the Bosch SCARA joint-1 μ controller (thesis §4.6.5, Figs. 4.39–4.40):
Glover's optimal Hankel-norm approximation of increasing order until the closed loop is stable
and its robust-performance peak within 2 % of the full controller's; balanced truncation to
the same order beside it.

Run: python reports/order_reduction.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` designs the μ controller on the quick grid (40 frequencies, at
# most 4 D-K steps); figures and numbers go to ``--out``.
import argparse
import json
from pathlib import Path

import numpy as np

import robustctl as rc
from robustctl import plotting
from robustctl_plants.bosch_scara.designs import (
    RP_TOLERANCE,
    closed_loop_stable,
    mu_controller,
    rp_peak,
    scan_orders,
    thesis_reduced_controller,
)
from robustctl_plants.bosch_scara.problems import closed_loops

parser = argparse.ArgumentParser(description="Order reduction of the joint-1 mu controller.")
parser.add_argument("--quick", action="store_true", help="the quick mu controller")
parser.add_argument("--out", type=Path, default=Path("reports/out/order_reduction"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)

# %%
# The controller: the D-K design of reports/mu_synthesis.py (same problem, grid and options),
# with its RS/NP/RP analysis on the D-K frequency grid.
design = mu_controller(quick=args.quick)
K, prob, omega = design.K, design.problem, design.omega
rp_full = float(design.analysis.rp.peak_upper)
hsv = rc.hankel_singular_values(K)
print(f"μ controller: order {K.nstates}, peak μ_RP {rp_full:.5g}; Hankel singular values "
      + ", ".join(f"{v:.4g}" for v in hsv[:6]) + " … (thesis: 2.8699, 0.2860, 0.1735, …)")

# %%
# Reduction: Hankel-norm approximations of order 1, 2, … until the loop is stable and
# peak μ_RP ≤ (1 + 2 %) × the full controller's.
tried = scan_orders(prob, K, omega, rp_full, log=print)
chosen = tried[-1]
Kr = chosen.reduction.reduced
print(f"kept order {chosen.order} (thesis: 4): ‖K − K_r‖∞ = {chosen.reduction.error_hinf:.4g}, "
      f"RP peak {chosen.rp_peak:.5g} ≤ {(1 + RP_TOLERANCE) * rp_full:.5g}")

# %%
# Analysis: RS/NP/RP of the reduced loop, and balanced truncation to the same order.
reduced = rc.robust_analysis(prob.generalized.close(Kr), omega=omega, uncertain=prob.uncertain)
bt = rc.balanced_truncation(K, chosen.order)
bt_stable = closed_loop_stable(prob.P, bt.reduced)
bt_rp = rp_peak(prob, bt.reduced, omega) if bt_stable else float("inf")
print(f"reduced loop: μ_RS {reduced.rs.peak_upper:.4g}, μ_RP {reduced.rp.peak_upper:.4g}; "
      f"balanced truncation: loop stable {bt_stable}, μ_RP {bt_rp:.4g}")

# %%
# Figures: the Hankel singular values, the controllers' Bode plots with the thesis's printed
# order-4 controller (Fig. 4.39), the reference steps (Fig. 4.40) and the μ bounds.
plant = prob.uncertain.nominal
controllers = {f"full order {K.nstates}": K, f"Hankel-norm, order {chosen.order}": Kr,
               f"balanced truncation, order {chosen.order}": bt.reduced}
loops = {name: closed_loops(plant, k) for name, k in controllers.items()}
t = np.linspace(0.0, 40.0 / rc.loop_metrics(plant[0, 0], K).wc, 801 if args.quick else 3001)
figures = {
    "hsv_mu_controller": plotting.hsv_plot(
        chosen.reduction, design="μ controller", title="Hankel singular values of the controller"),
    "fig4_39_controller_bode": plotting.bode(
        {**controllers, "thesis's printed order-4 controller": thesis_reduced_controller()},
        np.logspace(-4, 5, 600), title="Full and reduced controllers"),
    "fig4_40_step_reference": plotting.step_family(
        {k: [v.T] for k, v in loops.items()}, t, ylabel="θ_L [rad]", reference=1.0),
    "mu_full_vs_reduced": plotting.mu_plot(
        {f"full order {K.nstates}": design.analysis, f"order {chosen.order}": reduced}),
}
for stem, fig in figures.items():
    fig.savefig(args.out / f"{stem}.png", dpi=110)

# %%
# The numbers, for comparison with the report section ``order_reduction``.
numbers = {"full_order": K.nstates, "hsv": [float(v) for v in hsv],
           "chosen_order": chosen.order, "candidates": [c.record() for c in tried],
           "reduced_rp_peak_upper": reduced.rp.peak_upper,
           "balanced_truncation_rp_peak_upper": bt_rp}
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
