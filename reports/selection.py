"""The configuration and control selection of thesis chapter 6: every hybrid-joint structure
over the D-H ranges tried on the two tasks of §6.3 (two circles about the cylinders, a line
between two poses), ranked by the mean Jacobian condition number along the path; the control
method of the winner from the §6.2 criteria, verified on the linearised models and by
simulation on the nonlinear robot.

Run: python reports/selection.py [--quick] [--out DIR]
"""

# %%
# Command line: ``--quick`` tries one D-H length scale and fewer path samples; figures and
# numbers go to ``--out`` (default ``reports/out/selection``).
import argparse
import functools
import json
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

import robustctl as rc
from robustctl_plants.bosch_scara.designs import line_task, selection_options, two_circles_task

parser = argparse.ArgumentParser(description="Configuration and control selection (ch. 6).")
parser.add_argument("--quick", action="store_true", help="one length scale, fewer samples")
parser.add_argument("--out", type=Path, default=Path("reports/out/selection"))
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)
opts = selection_options(args.quick)

# %%
# Candidates: the eight hybrid-joint structures (R or T at each of three joints) × the D-H
# length scales × the base offsets of §6.1.1. Tasks: the §6.3.1 circles (Cartesian path,
# inverse kinematics at every sample) and the §6.3.2 line (joint-space motion).
candidates = rc.dh_candidates(scales=opts["scales"], base_offsets=opts["base_offsets"])
tasks = {"two_circles": two_circles_task(opts["circle_points"]),
         "line": line_task(opts["line_samples"])}
print(f"{len(candidates)} candidate configurations")

# %%
# For each task: rank the candidates, take the best, solve its path, choose its control
# method (immeasurable parameters) and verify the choice on the models linearised along the
# path; the line task (and in full mode the circles too) is also simulated on the robot.
figures, numbers = {}, {}
for key, task in tasks.items():
    ranking = rc.select_configuration(task, candidates)
    best = ranking.scores[0]
    for k, sc in enumerate(ranking.scores[:5]):
        print(f"{task.name} #{k + 1}: {sc.name}, feasible {sc.feasible}, mean cond(J) "
              f"{sc.condition_mean:.3g}, min manipulability {sc.manipulability_min:.3g}")
    robot = ranking.best.robot
    q, _ = rc.solve_path(robot, task)
    control = rc.select_control(robot, q)
    check = rc.verify_control(robot, q, control)
    print(f"{task.name}: {best.name} ({best.structure}; thesis: "
          f"{'RRR' if key == 'two_circles' else 'RRT'}), {control.family} control "
          f"({control.method}), linearised check {'passed' if check.passed else 'not passed'}")
    numbers[key] = {"selected": best.name, "structure": best.structure,
                    "feasible_count": sum(sc.feasible for sc in ranking.scores),
                    "condition_mean": best.condition_mean, "method": control.method,
                    "verification_passed": check.passed}
    if args.quick and key != "line":
        continue
    sim = functools.partial(rc.simulation_verifier, duration=task.duration,
                            n_points=opts["simulation_points"])
    run = rc.verify_control(robot, q, control, verifier=sim)
    numbers[key]["simulation_passed"] = run.passed
    numbers[key]["simulation_peak_error"] = run.metrics["peak_error"]
    print(f"{task.name}: simulated {control.method}: {'passed' if run.passed else 'not passed'}"
          f", peak tracking error {run.metrics['peak_error']:.2g}")

    # the path of the selected arm and the simulated tracking
    T = robot.fkine(q)
    fig = Figure(figsize=(10.0, 3.8), layout="constrained")
    ax_path = fig.add_subplot(1, 2, 1, projection="3d")
    ax_path.plot(*task.points.T, "k*--", lw=1, label="task")
    ax_path.plot(*T[:, :3, 3].T, lw=2, label="end effector")
    ax_path.legend(fontsize=8)
    ax_err = fig.add_subplot(1, 2, 2)
    ax_err.semilogy(run.simulation.t,
                    np.maximum(np.abs(run.simulation.error).max(axis=1), 1e-12))
    ax_err.set_xlabel("t [s]")
    ax_err.set_ylabel("max_i |e_i| [rad or m]")
    fig.suptitle(f"{best.name}: {task.name.replace('_', ' ')}, {control.method}")
    figures[f"{key}_path_and_tracking"] = fig

# %%
# Write the figures and the numbers (compare with the report section ``selection``).
for stem, f in figures.items():
    f.savefig(args.out / f"{stem}.png", dpi=110)
(args.out / "numbers.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
print(f"figures and numbers.json written to {args.out}")
