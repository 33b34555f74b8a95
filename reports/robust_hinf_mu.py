"""μ-analysis of the §4.6.2 robust H∞ design of Bosch SCARA joint 1 (thesis Figs. 4.19, 4.20,
4.38): mixed real μ bounds of robust stability, nominal and robust performance, the
destabilising worst-case parameters, and the worst-case performance as the uncertainty grows.

Run: python reports/robust_hinf_mu.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` takes coarser frequency grids and fewer uncertainty levels;
# figures and numbers go to ``--out`` (default ``reports/out/robust_hinf_mu``).
import argparse
import json
from pathlib import Path

import control as ct
import numpy as np
from matplotlib.figure import Figure

import robustctl as rc
from robustctl import plotting
from robustctl_plants.bosch_scara.designs import robust_hinf_mu_grids
from robustctl_plants.bosch_scara.problems import robust_hinf_design, robust_problem

parser = argparse.ArgumentParser(description="mu-analysis of the robust H-inf design.")
parser.add_argument("--quick", action="store_true", help="coarser grids")
parser.add_argument("--out", type=Path, default=Path("reports/out/robust_hinf_mu"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)
grids = robust_hinf_mu_grids(args.quick)

# %%
# The design: the thesis's unscaled H∞ controller for the generalized plant of Fig. 4.17
# (reports/robust_hinf.py), closed around P: N = F_l(P, K) keeps the uncertainty channels
# (u_Δ, y_Δ) and the performance channels w = (r, d), z = (e_p, e_u).
prob = robust_problem(1)
design = robust_hinf_design(1)
N = prob.generalized.close(design.K)
print(f"H∞ controller: {design.K.nstates} states, γ = {design.hinf.gamma:.5g}")

# %%
# Analysis: RS = μ_Δ(N11) for the real Δ = diag(δ_J, δ_F), NP = σ̄(N22), RP = μ over
# diag(δ_J, δ_F, Δp) with a full complex 2 × 2 performance block.
ra = rc.robust_analysis(N, omega=grids["omega"], uncertain=prob.uncertain)
for line in ra.statements:
    print(line)

# %%
# Worst case: the RS lower bound comes with a real Δ of size 1/μ that makes I − N11 Δ
# singular; put the physical J_L, F_vL into the joint model and close the loop: a pole must
# sit on the imaginary axis at the μ frequency.
wc = ra.rs_worst_case
G = prob.uncertain.substitute(wc.physical)
poles = ct.poles(ct.feedback(ct.ss(G.A, G.B[:, :1], G.C, G.D[:, :1]) * design.K, 1))
lam = poles[np.argmin(np.abs(poles.real) / np.abs(poles))]
print(f"worst case {dict(wc.physical)}: closed-loop pole {lam.real:.3g} ± {abs(lam.imag):.6g}j "
      f"against the μ frequency {wc.omega:.6g} rad/s")

# %%
# The worst-case weighted gain as the uncertainty grows from 0 to the RS limit (Fig. 4.38).
curve = rc.worst_case_gain_curve(N, omega=grids["omega_wc"], n_levels=grids["n_levels"])
print(f"RS limit: {curve.rs_limit:.4g} × the modelled uncertainty")

# %%
# Figures: μ_RS (Fig. 4.19), σ̄(N22) and μ_RP (Fig. 4.20), the worst-case gain (Fig. 4.38).
fig = Figure(figsize=(6.4, 4.0), layout="constrained")
ax = fig.add_subplot()
finite = np.isfinite(curve.upper)
ax.plot(curve.levels[finite], curve.upper[finite], "C0-o", label="guaranteed (μ upper bound)")
ax.plot(curve.levels, curve.lower, "C1--s", label="reached by a perturbation")
ax.axvline(curve.rs_limit, color="0.5", ls=":", label=f"RS limit {curve.rs_limit:.3g}")
ax.set_xlabel("uncertainty level (fraction of the modelled uncertainty)")
ax.set_ylabel("worst-case weighted gain ‖F_u(N, Δ)‖∞")
ax.set_yscale("log")
ax.legend()
figures = {
    "fig4_19_robust_stability": plotting.mu_plot(
        ra, design="H∞", which=("rs",), title="Robust stability, H∞ design"),
    "fig4_20_performance": plotting.mu_plot(
        ra, design="H∞", which=("np", "rp"), title="Nominal and robust performance, H∞ design"),
    "fig4_38_worst_case_performance": fig,
}
for stem, f in figures.items():
    f.savefig(args.out / f"{stem}.png", dpi=110)

# %%
# The numbers, for comparison with the report section ``robust_hinf_mu`` (thesis §4.6.2
# prints 0.90675 / 0.94998 / 1.7584 for RS / NP / RP on its own model).
numbers = {"rs_peak_upper": ra.rs.peak_upper, "rs_peak_lower": ra.rs.peak_lower,
           "np_peak": ra.np.peak_upper, "rp_peak_upper": ra.rp.peak_upper,
           "rp_peak_lower": ra.rp.peak_lower, "rs_limit": curve.rs_limit,
           "worst_case_pole": [float(lam.real), float(abs(lam.imag))]}
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
