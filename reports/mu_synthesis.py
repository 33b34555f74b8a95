"""μ-synthesis of the Bosch SCARA joint-1 controller by D-K iteration (thesis §4.6.3, Figs.
4.24–4.32): the generalized plant of Fig. 4.17 through robustctl.musyn, the mixed-μ robust
stability and performance of the result, and its responses over the δ grid.

Run: python reports/mu_synthesis.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` takes 40 frequencies and at most 4 D-K steps (90 and 10 otherwise)
# and a 3 × 3 δ grid; figures and numbers go to ``--out``.
import argparse
import json
from pathlib import Path

import numpy as np

import robustctl as rc
from robustctl import plotting
from robustctl_plants.bosch_scara.designs import mu_options, perturbed_family
from robustctl_plants.bosch_scara.problems import closed_loops, delta_grid_points, robust_problem

parser = argparse.ArgumentParser(description="D-K mu-synthesis of the joint-1 controller.")
parser.add_argument("--quick", action="store_true", help="coarse grid, at most 4 D-K steps")
parser.add_argument("--out", type=Path, default=Path("reports/out/mu_synthesis"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)

# %%
# Plant, weights and uncertainty: thesis Fig. 4.17 with the real blocks δ_J (1/J_L) and δ_F
# (F_vL), Wp = 0.95 (s² + 1.8 s + 10)/(s² + 8 s + 0.01), Wu = 1e-2 (docs/models/weights.md).
prob = robust_problem(1)
print(prob.generalized)

# %%
# Synthesis: H∞ start, then complex D-K steps (the real blocks treated as complex for the
# D-scales, as MATLAB's dksyn); every iterate is analysed by the mixed (real) μ bounds and
# the controller with the smallest peak upper bound is kept.
options = mu_options(args.quick)
omega = options["omega"]
dk = rc.musyn(prob.generalized, **options)
print(dk.summary())
K = dk.K

# %%
# Analysis: robust stability, nominal and robust performance (mixed μ) of F_l(P, K), the
# nominal loop on the true plant and the reference steps over the δ grid.
analysis = rc.robust_analysis(prob.generalized.close(K), omega=omega, uncertain=prob.uncertain)
plant = prob.uncertain.nominal
loop = rc.loop_metrics(plant[0, 0], K)
loops = closed_loops(plant, K)
t = np.linspace(0.0, 40.0 / loop.wc, 1001 if args.quick else 4001)
members = perturbed_family(K, prob, delta_grid_points(args.quick), t)
numbers = {kind: {"peak_upper": getattr(analysis, kind).peak_upper,
                  "peak_lower": getattr(analysis, kind).peak_lower}
           for kind in ("rs", "np", "rp")}
numbers |= {"controller_order": K.nstates, "best_iteration": dk.best_index,
            "stop_reason": dk.stop_reason, "ms": loop.ms, "pm_deg": loop.pm, "wc": loop.wc,
            "family_all_stable": all(m["stable"] for m in members),
            "family_max_overshoot_pct": max(m["ref"].overshoot for m in members)}
print(f"μ_RS {numbers['rs']['peak_upper']:.4g}, μ_NP {numbers['np']['peak_upper']:.4g}, "
      f"μ_RP {numbers['rp']['peak_upper']:.4g} (thesis 0.497, 0.975 for RS, RP); order "
      f"{K.nstates}; ‖S‖∞ = {loop.ms:.3g}, ωc = {loop.wc:.3g} rad/s; δ grid stable: "
      f"{numbers['family_all_stable']}, max overshoot {numbers['family_max_overshoot_pct']:.1f} %")

# %%
# Figures: the D-K history, ``|S|`` against ``1/|Wp|`` (Fig. 4.24), μ_RS (Fig. 4.25), μ_NP
# and μ_RP (Fig. 4.26), the closed-loop family and its reference steps (Figs. 4.29–4.30).
w = np.logspace(-2, 4, 200 if args.quick else 500)
figures = {
    "dk_iterations": plotting.dk_history(dk, design="μ controller"),
    "fig4_24_sensitivity": plotting.weight_vs_sensitivity(
        {"μ controller": loops.S}, prob.Wp, w, complementary={"μ controller": loops.T},
        title="Sensitivity of the μ controller and 1/|Wp|"),
    "fig4_25_robust_stability": plotting.mu_plot(
        analysis, design="μ", which=("rs",), title="Robust stability, μ controller"),
    "fig4_26_performance": plotting.mu_plot(
        analysis, design="μ", which=("np", "rp"),
        title="Nominal and robust performance, μ controller"),
    "fig4_29_perturbed_closed_loops": plotting.family_bode(
        [m["loops"].T for m in members], w, nominal=loops.T,
        title="Closed loop r → θ_L over the δ grid"),
    "fig4_30_reference_steps": plotting.step_family(
        [m["loops"].T for m in members], t, nominal=loops.T, ylabel="θ_L [rad]",
        reference=1.0, title="Reference step over the δ grid"),
}
for stem, fig in figures.items():
    fig.savefig(args.out / f"{stem}.png", dpi=110)

# %%
# The numbers, for comparison with the report section ``mu_synthesis``.
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
