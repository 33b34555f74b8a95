"""How much of the gap to the thesis is the motor inertia Jm1? The key numbers of the Bosch
SCARA study recomputed with Jm1 = 1.075e-2 kg m² as printed in thesis Table A.1 and with the
suspected misprint 1.075e-4: open loop, §4.6.1 mixed sensitivity, §4.6.2 robust H∞ with its μ
peaks, a short D-K iteration and the quadratic LPV γ* of §4.6.6.

Run: python reports/jm_sensitivity.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` takes coarser μ grids and a single D-K step; figures and numbers
# go to ``--out`` (default ``reports/out/jm_sensitivity``).
import argparse
import json
from pathlib import Path

import numpy as np

import robustctl as rc
from robustctl import plotting
from robustctl_plants.bosch_scara import joint_model, parameters, torsional_mode
from robustctl_plants.bosch_scara.designs import JM_CASES, jm_settings, lpv_quadratic_gammas
from robustctl_plants.bosch_scara.problems import (
    mixsyn_design,
    mixsyn_weight,
    robust_hinf_design,
    robust_problem,
)

parser = argparse.ArgumentParser(description="Sensitivity of the study to the motor inertia.")
parser.add_argument("--quick", action="store_true", help="coarser grids, one D-K step")
parser.add_argument("--out", type=Path, default=Path("reports/out/jm_sensitivity"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)
cfg = jm_settings(args.quick)

# %%
# Every design function takes ``overrides``: the fixed joint-model numbers replaced. The
# printed case is the default model (``None``), the suspected one ``{"Jm": 1.075e-4}``.
numbers, designs1, analyses = {}, {}, {}
for case, overrides in JM_CASES.items():
    p = parameters(1, overrides=overrides)
    reflected = p["Jm"].value / p["N"].value ** 2
    freq, zeta = torsional_mode(joint_model(1, overrides=overrides))
    n = {"reflected_inertia": reflected, "reflected_over_JL": reflected / p["JL"].value,
         "resonance_rad_s": freq, "resonance_damping": zeta}

    # §4.6.1: S/KS designs 1 and 2 on the shifted design model, analysed on the true plant
    for k in (1, 2):
        d = mixsyn_design(k, overrides=overrides)
        n[f"mixsyn{k}"] = {"gamma": d.hinf.gamma, "ms": d.loop.ms, "wc": d.loop.wc}
        if k == 1:
            designs1[case] = d

    # §4.6.2: robust H∞ on Fig. 4.17 and the mixed-μ RS/NP/RP peaks of its loop
    prob = robust_problem(1, overrides=overrides)
    hinf = robust_hinf_design(1, overrides=overrides)
    ra = rc.robust_analysis(prob.generalized.close(hinf.K), omega=cfg["mu_omega"],
                            uncertain=prob.uncertain)
    analyses[case] = ra
    n["robust"] = {"gamma": hinf.hinf.gamma, "mu_rs": ra.rs.peak_upper,
                   "sigma_np": ra.np.peak_upper, "mu_rp": ra.rp.peak_upper}

    # §4.6.3: a short D-K iteration from the H∞ start (best iterate's peak μ_RP)
    dk = rc.musyn(prob.generalized, omega=cfg["dk_omega"], max_iter=cfg["dk_max_iter"],
                  method="dk", verbose=False)
    mu_rp = dk.analysis.rp.peak_upper
    if cfg["dk_recheck"]:  # re-analyse on the union of both grids: no peak between points
        grid = np.union1d(cfg["dk_omega"], cfg["mu_omega"])
        mu_rp = rc.robust_analysis(prob.generalized.close(dk.K), omega=grid).rp.peak_upper
    n["dk_mu_rp"] = mu_rp

    # §4.6.6: quadratic LPV γ* over the full (1/J_L, F_vL/J_L) box and at its centre
    n["lpv"] = lpv_quadratic_gammas(overrides)
    numbers[case] = n
    print(f"Jm1 {case} ({p['Jm'].value:g} kg m²): Jm1/N1² = {reflected:.4g} kg m² "
          f"({n['reflected_over_JL']:.3g} × J_L), resonance {freq:.4g} rad/s; design 1 γ "
          f"{n['mixsyn1']['gamma']:.4g} (thesis 0.9856), robust γ {n['robust']['gamma']:.4g}, "
          f"μ_RP {n['robust']['mu_rp']:.4g} (thesis 1.7584), D-K μ_RP {mu_rp:.4g} (thesis "
          f"0.97512), LPV γ* {n['lpv']['gamma_opt_full_box']:.4g}")

# %%
# Figures: the open loops, design 1's ``|S|`` and ``|T|`` against ``1/|wP1|``, and the μ
# bounds of the robust H∞ design for both values of Jm1.
labels = {"printed": "Jm1 = 1.075e-2 (printed)", "suspected": "Jm1 = 1.075e-4 (suspected)"}
w = np.logspace(-2, 4, 400 if args.quick else 1000)
ws = np.logspace(-4, 4, 300 if args.quick else 800)
figures = {
    "open_loop_bode": plotting.bode(
        {labels[c]: joint_model(1, overrides=o)[0, 0] for c, o in JM_CASES.items()}, w,
        title="Joint 1 open loop u → θ_L"),
    "design1_sensitivity": plotting.weight_vs_sensitivity(
        {labels[c]: d.loops.S for c, d in designs1.items()}, mixsyn_weight(1), ws,
        complementary={labels[c]: d.loops.T for c, d in designs1.items()},
        title="§4.6.1 design 1 on the true plant"),
    "robust_hinf_mu": plotting.mu_plot({labels[c]: a for c, a in analyses.items()},
                                       title="§4.6.2 robust H∞ design: RS, NP, RP"),
}
for stem, fig in figures.items():
    fig.savefig(args.out / f"{stem}.png", dpi=110)

# %%
# The numbers, for comparison with the report section ``jm_sensitivity``.
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
