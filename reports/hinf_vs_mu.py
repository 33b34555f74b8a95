"""H∞ and μ controllers of Bosch SCARA joint 1 side by side (thesis §4.6.4, Figs. 4.33–4.38):
controller and closed-loop frequency responses, robust stability, nominal and robust
performance (mixed μ), the worst-case performance as the uncertainty grows, time responses.

Run: python reports/hinf_vs_mu.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` takes the quick μ controller (40 frequencies, at most 4 D-K
# steps), a 3 × 3 δ grid and fewer uncertainty levels; figures and numbers go to ``--out``.
import argparse
import json
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

import robustctl as rc
from robustctl import plotting
from robustctl_plants.bosch_scara.designs import (
    degradation_options,
    mu_controller,
    perturbed_family,
)
from robustctl_plants.bosch_scara.problems import delta_grid_points, robust_hinf_design

parser = argparse.ArgumentParser(description="H-inf versus mu controller of joint 1.")
parser.add_argument("--quick", action="store_true", help="the quick mu controller, coarse grids")
parser.add_argument("--out", type=Path, default=Path("reports/out/hinf_vs_mu"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)

# %%
# The two designs on the generalized plant of Fig. 4.17: the thesis's unscaled H∞ design
# (reports/robust_hinf.py) and the D-K μ controller (reports/mu_synthesis.py).
mu = mu_controller(quick=args.quick)
hinf = robust_hinf_design(1)
prob, omega = mu.problem, mu.omega
controllers = {"H∞": hinf.K, "μ": mu.K}
nominal = {"H∞": hinf.loops, "μ": mu.loops}

# %%
# Analysis on the D-K frequency grid: RS, NP, RP (mixed μ); the worst-case weighted gain as
# the uncertainty grows to each loop's RS limit; reference steps over the δ grid.
analyses = {"H∞": rc.robust_analysis(prob.generalized.close(hinf.K), omega=omega,
                                     uncertain=prob.uncertain), "μ": mu.analysis}
curves = {label: rc.worst_case_gain_curve(prob.generalized.close(K),
                                          **degradation_options(omega, args.quick))
          for label, K in controllers.items()}
families = {label: perturbed_family(K, prob, delta_grid_points(args.quick), mu.t)
            for label, K in controllers.items()}
numbers = {}
for label, a in analyses.items():
    over = [m["ref"].overshoot for m in families[label]]
    numbers[label] = {"order": controllers[label].nstates, "rs": a.rs.peak_upper,
                      "np": a.np.peak_upper, "rp": a.rp.peak_upper,
                      "rs_limit": curves[label].rs_limit, "family_overshoot_pct_max": max(over)}
    print(f"{label} controller (order {controllers[label].nstates}): μ_RS {a.rs.peak_upper:.4g}, "
          f"σ̄_NP {a.np.peak_upper:.4g}, μ_RP {a.rp.peak_upper:.4g}; RS limit "
          f"{curves[label].rs_limit:.3g}; max overshoot over the δ grid {max(over):.1f} %")
print("thesis: H∞ 0.90675 / 0.94998 / 1.7584, μ 0.49734 / — / 0.97512 (RS / NP / RP)")

# %%
# Figures: controllers (Fig. 4.33), closed loops (4.34), RS (4.35), NP (4.36), RP (4.37),
# performance degradation (4.38) and the reference steps over the δ grid.
w = np.logspace(-2, 4, 200 if args.quick else 500)
fig = Figure(figsize=(7.0, 4.2), layout="constrained")
ax = fig.add_subplot()
for k, (label, c) in enumerate(curves.items()):
    ax.plot(c.levels, c.upper, "o-", color=f"C{k}", label=f"{label} controller (upper)")
    ax.plot(c.levels, c.lower, "v--", color=f"C{k}", label=f"{label} controller (lower)")
ax.axhline(1.0, color="0.4", lw=1.0, linestyle=":", label="1 (performance limit)")
ax.set_xlabel("Uncertainty level α (fraction of the modelled set) [-]")
ax.set_ylabel("Worst-case weighted gain [-]")
ax.legend(fontsize="small")
figures = {
    "fig4_33_controllers": plotting.bode(controllers, w, title="Controllers u = K (r − θ_L)"),
    "fig4_34_closed_loops": plotting.bode({k: v.T for k, v in nominal.items()}, w,
                                          title="Closed loops r → θ_L (nominal)"),
    "fig4_35_robust_stability": plotting.mu_plot(analyses, which=("rs",),
                                                 title="Robust stability"),
    "fig4_36_nominal_performance": plotting.mu_plot(analyses, which=("np",),
                                                    title="Nominal performance"),
    "fig4_37_robust_performance": plotting.mu_plot(analyses, which=("rp",),
                                                   title="Robust performance"),
    "fig4_38_performance_degradation": fig,
    "reference_steps": plotting.step_family(
        {k: [m["loops"].T for m in f] for k, f in families.items()}, mu.t, ylabel="θ_L [rad]",
        reference=1.0, title="Reference steps over the δ grid"),
}
for stem, f in figures.items():
    f.savefig(args.out / f"{stem}.png", dpi=110)

# %%
# The numbers, for comparison with the report section ``hinf_vs_mu``.
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
