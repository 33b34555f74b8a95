"""Robust H∞ design for Bosch SCARA joint 1 on the generalized plant of thesis Fig. 4.17
(§4.6.2, Figs. 4.15–4.23 except the μ plots): closed-loop norms, |S| against 1/|Wp|, and the
perturbed closed-loop family with its step and disturbance responses.

Run: python reports/robust_hinf.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` takes a 3 × 3 δ grid (5 × 5 otherwise) and coarser time and
# frequency grids; figures and numbers go to ``--out``.
import argparse
import json
from pathlib import Path

import numpy as np

import robustctl as rc
from robustctl import plotting
from robustctl.stability import stability
from robustctl_plants.bosch_scara.problems import (
    CONSTANT_D_BACKOFF,
    HINF_RTOL,
    best_constant_scaling,
    closed_loops,
    delta_grid_points,
    design_gamma,
    robust_problem,
)

parser = argparse.ArgumentParser(description="Robust H-inf design of joint 1 (Fig. 4.17).")
parser.add_argument("--quick", action="store_true", help="3 x 3 delta grid, coarser grids")
parser.add_argument("--out", type=Path, default=Path("reports/out/robust_hinf"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)

# %%
# Plant and weights: inputs (u_Δ, r, d, u), outputs (y_Δ, e_p = Wp (r − θ_L), e_u = Wu u,
# y = r − θ_L), real uncertainty channels δ_J (1/J_L) and δ_F (F_vL),
# Wp = 0.95 (s² + 1.8 s + 10)/(s² + 8 s + 0.01), Wu = 1e-2 (docs/models/weights.md).
prob = robust_problem(1)
print(prob.generalized)
print(prob.note)

# %%
# Synthesis: the thesis's formulation minimises ‖F_l(P, K)‖∞ over all channels; the second
# design scales the Δ channels by the best constant D = diag(1, d) (μ is unchanged by it) and
# takes the central controller 1 % above that problem's optimal γ (rounded up to 3 digits): at
# the optimum itself this controller is ill-conditioned (see design_gamma).
plain = rc.hinfsyn(prob.generalized, rtol=HINF_RTOL)
D, _ = best_constant_scaling(prob)
scaled = prob.generalized.scale_uncertainty(D)
gamma_d = design_gamma(rc.hinfsyn(scaled, rtol=HINF_RTOL).gamma, CONSTANT_D_BACKOFF)
results = {"thesis formulation": plain,
           "constant D-scaling": rc.hinfsyn(scaled, gamma_range=(gamma_d, gamma_d))}
print(f"best constant scaling D = diag({D[0]:.4g}, {D[1]:.4g}), design γ = {gamma_d:.3g}")

# %%
# Analysis on the true nominal plant and on every member of the δ grid: loop metrics,
# σ̄ of the performance part N22 (nominal performance), reference and load-torque steps.
plant = prob.uncertain.nominal
points = delta_grid_points(args.quick)
numbers, families = {"dscale": [float(x) for x in D]}, {}
for label, res in results.items():
    loop = rc.loop_metrics(plant[0, 0], res.K)
    t = np.linspace(0.0, 40.0 / loop.wc, 1001 if args.quick else 4001)
    family = [closed_loops(G, res.K) for _, G in prob.uncertain.grid(points)]
    overshoots = [rc.step_metrics(cl.T, t=t).overshoot for cl in family]
    families[label] = (family, t)
    n = {"gamma": res.gamma, "sigma_np_peak": rc.hinf_norm(res.CL[2:, 2:]).value,
         "ms": loop.ms, "mt": loop.mt, "pm_deg": loop.pm, "wc": loop.wc,
         "family_all_stable": all(stability(cl.T).stable for cl in family),
         "family_max_overshoot_pct": max(overshoots)}
    numbers[label] = n
    print(f"{label}: γ = {n['gamma']:.5g}, σ̄(N22) = {n['sigma_np_peak']:.4g}, ‖S‖∞ = "
          f"{n['ms']:.3g}, PM = {n['pm_deg']:.1f}°, ωc = {n['wc']:.3g} rad/s; over the "
          f"{len(family)}-member δ grid stable: {n['family_all_stable']}, max overshoot "
          f"{n['family_max_overshoot_pct']:.1f} % (thesis: ≤ 20 %)")

# %%
# Figures: σ of the closed loop (Fig. 4.16), ``|S|`` against ``1/|Wp|`` (Fig. 4.18), the
# closed-loop family and its reference and load-torque steps (Figs. 4.21–4.23).
w = np.logspace(-3, 4, 300 if args.quick else 700)
N = results["thesis formulation"].CL
nominal = {label: closed_loops(plant, res.K) for label, res in results.items()}
t = max((t for _, t in families.values()), key=lambda x: x[-1])
figures = {
    "fig4_16_closed_loop_sigma": plotting.sigma(
        {"N = F_l(P, K)": N, "N22 (performance)": N[2:, 2:]}, w,
        title="Closed loop, thesis formulation"),
    "fig4_18_sensitivity_vs_weight": plotting.weight_vs_sensitivity(
        {k: cl.S for k, cl in nominal.items()}, prob.Wp, w,
        complementary={k: cl.T for k, cl in nominal.items()},
        title="Sensitivity and 1/|Wp| (nominal, true plant)"),
    "fig4_21_closed_loop_family": plotting.family_bode(
        {k: [cl.T for cl in f] for k, (f, _) in families.items()}, w,
        title="Closed loop r → θ_L over the δ grid"),
    "fig4_22_reference_steps": plotting.step_family(
        {k: [cl.T for cl in f] for k, (f, _) in families.items()}, t, ylabel="θ_L [rad]",
        reference=1.0, title="Reference step r = 1 rad"),
    "fig4_23_disturbance_steps": plotting.step_family(
        {k: [cl.SGd for cl in f] for k, (f, _) in families.items()}, t, kind="disturbance",
        ylabel="θ_L [rad]", title="Load-torque step τ_LD = 1 N m"),
}
for stem, fig in figures.items():
    fig.savefig(args.out / f"{stem}.png", dpi=110)

# %%
# The numbers, for comparison with the report section ``robust_hinf``.
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
