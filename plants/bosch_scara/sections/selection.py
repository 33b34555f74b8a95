"""Study section ``selection``: the configuration and control selection of thesis chapter 6.

The two tasks of §6.3 run through :mod:`robustctl.selection`: the two circles about the
manufactured cylinders (§6.3.1, Figs. 6.4–6.8; inverse kinematics at every sample of the
Cartesian path) and the line between two poses in joint-space motion (§6.3.2, Figs. 6.9–6.14;
inverse kinematics at the end poses, a quintic blend between them). Every hybrid-joint structure
is tried over the D-H ranges (length scale, base offset: §6.1.1); the feasible ones are ranked by
the mean Jacobian condition number along the path (§6.3), and the control method of the winner
follows from the §6.2 criteria for each kind of parameter knowledge, verified on the models
linearised along the path and by simulating the controller on the nonlinear robot (chapter 5).
"""

from __future__ import annotations

import functools
import time

import numpy as np
from matplotlib.figure import Figure

from robustctl.path_simulation import simulation_verifier
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl.robot import workspace
from robustctl.selection import (
    Candidate,
    ConfigurationRanking,
    Task,
    dh_candidates,
    select_configuration,
    select_control,
    solve_path,
    verify_control,
)
from robustctl_plants.bosch_scara.designs import line_task, selection_options, two_circles_task
from robustctl_plants.bosch_scara.sections import reproduce

__all__ = ["line_task", "run", "two_circles_task"]

_log = section_logger("selection")

THESIS_CHOICE = {"two_circles": "RRR", "line": "RRT"}
KNOWLEDGE = (("immeasurable", False), ("measurable", False), ("known", False),
             ("unknown", False), ("unknown", True))
CAPTIONS = {
    "fig6_4_two_circles": "Two circles about the cylinders (§6.3.1) and the selected arm at "
                          "four poses along the path (thesis Fig. 6.4).",
    "fig6_5_8_two_circles_motion": "Two circles: joint coordinates, Cartesian position, "
                                   "roll-pitch-yaw of the tool frame and translational "
                                   "manipulability against time (thesis Figs. 6.5–6.8).",
    "fig6_9_10_line_workspace": "Line task: front (x z) view of the selected arm's workspace "
                                "with the start and end poses (thesis Figs. 6.9–6.10).",
    "fig6_11_14_line_motion": "Line task in joint-space motion: joint coordinates, Cartesian "
                              "position, the x y locus beside the straight chord, and "
                              "roll-pitch-yaw against time (thesis Figs. 6.11–6.14).",
    "two_circles_simulated_tracking": "Two circles, selected arm: simulated tracking error and "
                                      "torque of the selected control method and of computed "
                                      "torque on the nonlinear robot.",
    "line_simulated_tracking": "Line task, selected arm: simulated tracking error and torque "
                               "of the selected control method (and of computed torque when "
                               "it differs) on the nonlinear robot.",
}


def _rpy(T: np.ndarray) -> np.ndarray:
    """Roll-pitch-yaw (Z-Y-X) angles of a batch of frames (N, 4, 4)."""
    R = T[:, :3, :3]
    roll = np.arctan2(R[:, 2, 1], R[:, 2, 2])
    pitch = np.arctan2(-R[:, 2, 0], np.hypot(R[:, 2, 1], R[:, 2, 2]))
    yaw = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    return np.column_stack([roll, pitch, yaw])


def _stick(ax, robot, q, **kw) -> None:
    origins = robot.fkine_all(q)[:, :3, 3]
    ax.plot(origins[:, 0], origins[:, 1], origins[:, 2], "-o", ms=3, **kw)


def _joint_and_position_panels(row, t: np.ndarray, q: np.ndarray, T: np.ndarray) -> None:
    """The joint coordinates and the end-effector position against time, on two axes."""
    row[0].plot(t, q)
    row[0].set_ylabel("q [rad or m]")
    row[0].legend([f"q{i + 1}" for i in range(q.shape[1])], fontsize=8)
    row[1].plot(t, T[:, :3, 3])
    row[1].set_ylabel("position [m]")
    row[1].legend(["x", "y", "z"], fontsize=8)


def _circles_figures(task: Task, shown: Candidate, q: np.ndarray) -> dict[str, Figure]:
    robot = shown.robot
    T = robot.fkine(q)
    t = np.linspace(0.0, task.duration, len(q))
    fig = Figure(figsize=(6.0, 5.5), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ax.plot(*task.points.T, "k--", lw=1, label="task path")
    ax.plot(*T[:, :3, 3].T, lw=2, label="end effector")
    for k in np.linspace(0, len(q) - 1, 4).astype(int):
        _stick(ax, robot, q[k], color="tab:gray", alpha=0.8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(f"{shown.name}: two circles")
    ax.legend(loc="upper left")
    motion = Figure(figsize=(9.0, 6.5), layout="constrained")
    axes = motion.subplots(2, 2, sharex=True)
    _joint_and_position_panels(axes[0], t, q, T)
    axes[1, 0].plot(t, _rpy(T))
    axes[1, 0].set_ylabel("angle [rad]")
    axes[1, 0].legend(["roll", "pitch", "yaw"], fontsize=8)
    axes[1, 1].plot(t, robot.manipulability(q, axes="trans"))
    axes[1, 1].set_ylabel("manipulability [m³]")
    for a in axes[1]:
        a.set_xlabel("t [s]")
    for a in axes.ravel():
        a.grid(True, alpha=0.3)
    return {"fig6_4_two_circles": fig, "fig6_5_8_two_circles_motion": motion}


def _line_figures(task: Task, shown: Candidate, q: np.ndarray, k_ws: int) -> dict[str, Figure]:
    robot = shown.robot
    T = robot.fkine(q)
    t = np.linspace(0.0, task.duration, len(q))
    ws = workspace(robot, method="random", samples=k_ws, rng=np.random.default_rng(0))
    fig = Figure(figsize=(6.0, 5.0), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(ws.points[:, 0], ws.points[:, 2], ".", ms=1, alpha=0.3, label="workspace")
    for k, colour in ((0, "tab:green"), (len(q) - 1, "tab:red")):
        origins = robot.fkine_all(q[k])[:, :3, 3]
        ax.plot(origins[:, 0], origins[:, 2], "-o", color=colour,
                label="start pose" if k == 0 else "end pose")
    ax.plot(task.points[:, 0], task.points[:, 2], "k*", ms=10, label="task poses")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    ax.set_title(f"{shown.name}: workspace, front view")
    motion = Figure(figsize=(9.0, 6.5), layout="constrained")
    axes = motion.subplots(2, 2)
    _joint_and_position_panels(axes[0], t, q, T)
    axes[1, 0].plot(T[:, 0, 3], T[:, 1, 3], label="end effector")
    axes[1, 0].plot(task.points[:, 0], task.points[:, 1], "k--", label="straight chord")
    axes[1, 0].set_xlabel("x [m]")
    axes[1, 0].set_ylabel("y [m]")
    axes[1, 0].legend(fontsize=8)
    axes[1, 1].plot(t, _rpy(T))
    axes[1, 1].set_ylabel("angle [rad]")
    axes[1, 1].legend(["roll", "pitch", "yaw"], fontsize=8)
    for a in (axes[0, 0], axes[0, 1], axes[1, 1]):
        a.set_xlabel("t [s]")
    for a in axes.ravel():
        a.grid(True, alpha=0.3)
    return {"fig6_9_10_line_workspace": fig, "fig6_11_14_line_motion": motion}


def _ranking_rows(ranking: ConfigurationRanking, top: int) -> list[dict]:
    return [
        {"rank": k + 1, "name": s.name, "feasible": s.feasible, "reachable": s.reachable,
         "condition_mean": s.condition_mean, "manipulability_min": s.manipulability_min,
         "limit_margin": s.limit_margin, "inertia_variation": s.dynamics.inertia_variation,
         "coupling": s.dynamics.coupling}
        for k, s in enumerate(ranking.scores[:top])
    ]


def _table(rows: list[dict]) -> str:
    head = ("| rank | configuration | reach | mean cond(J) | min manip. [m³] | limit margin | "
            "inertia var. | coupling |\n|---|---|---|---|---|---|---|---|\n")
    return head + "".join(
        f"| {r['rank']} | {r['name']} | {r['reachable']:.0%} | {r['condition_mean']:.3g} | "
        f"{r['manipulability_min']:.3g} | {r['limit_margin']:.2f} | "
        f"{r['inertia_variation']:.2f} | {r['coupling']:.2f} |\n" for r in rows)


def _simulated(check) -> dict:
    return {"passed": check.passed, "how": check.how, **check.metrics,
            "reasons": [{"criterion": r.name, "value": r.value, "threshold": r.threshold,
                         "holds": r.holds, "text": r.text} for r in check.reasons]}


def _control(ranking: ConfigurationRanking, q: np.ndarray, task: Task,
             n_points: int | None) -> tuple[dict, dict]:
    """The choices, the linearised verdict and (``n_points`` not None) the simulated ones."""
    robot = ranking.best.robot
    choices = {}
    for knowledge, varying in KNOWLEDGE:
        c = select_control(robot, q, parameters=knowledge, time_varying=varying)
        key = knowledge + (" (time-varying)" if varying else "")
        choices[key] = {"family": c.family, "method": c.method,
                        "reasons": [{"criterion": r.name, "value": r.value,
                                     "threshold": r.threshold, "holds": r.holds, "text": r.text}
                                    for r in c.reasons]}
    default = select_control(robot, q)
    check = verify_control(robot, q, default)
    # the simulation runs the default (linear) choice and computed torque, the choice with known
    # parameters when the dynamics vary, so the figure shows what the nonlinear law buys
    linearised = {"passed": check.passed, "how": check.how, **check.metrics}
    out = {"choices": choices, "default": {"family": default.family, "method": default.method},
           "verification": linearised}
    if n_points is None:
        return out, {}
    known = select_control(robot, q, parameters="known")
    sim = functools.partial(simulation_verifier, duration=task.duration, n_points=n_points)
    runs = {"default": verify_control(robot, q, default, verifier=sim)}
    if known.method != default.method:
        runs["known"] = verify_control(robot, q, known, verifier=sim)
    methods = {"default": default.method, "known": known.method}
    out["simulation"] = {k: {"method": methods[k], **_simulated(v)} for k, v in runs.items()}
    return out, {methods[k]: v.simulation for k, v in runs.items()}


def _control_text(name: str, ctrl: dict) -> str:
    d, v = ctrl["default"], ctrl["verification"]
    reasons = ctrl["choices"]["immeasurable"]["reasons"]
    why = "; ".join(f"{r['text']} ({'within' if r['holds'] else 'beyond'} {r['threshold']})"
                    for r in reasons[:2])
    per = ", ".join(f"{k}: {c['method']}" for k, c in ctrl["choices"].items())
    return (f"**{name}** — with immeasurable parameters the §6.2 criteria give {d['family']} "
            f"control ({d['method']}): {why}. By parameter knowledge: {per}. Verification "
            f"({v['how']}): {'passed' if v['passed'] else 'not passed'}; fixed-gain PD damping "
            f"≥ {v['fixed_gain_min_damping']:.2f}, natural-frequency spread "
            f"{v['fixed_gain_wn_spread']:.2f}." + _simulation_text(ctrl))


def _simulation_text(ctrl: dict) -> str:
    if "simulation" not in ctrl:
        return (" Not simulated in the quick report (a 10 s path costs several seconds of "
                "simulation per controller); the full report simulates it.")
    return (" By simulation on the nonlinear robot: "
            + "; ".join(f"{s['method']} {'passed' if s['passed'] else 'not passed'} (peak "
                        f"tracking error {s['peak_error']:.2g} against "
                        f"{s['reasons'][0]['threshold']:g}, peak torque {s['peak_torque']:.3g})"
                        for s in ctrl["simulation"].values()) + ".")


def _tracking_figure(name: str, runs: dict) -> Figure:
    fig = Figure(figsize=(9.0, 3.5), layout="constrained")
    axes = fig.subplots(1, 2)
    for method, run in runs.items():
        axes[0].semilogy(run.t, np.maximum(np.abs(run.error).max(axis=1), 1e-12), label=method)
        axes[1].plot(run.t, np.abs(run.tau).max(axis=1), label=method)
    axes[0].set_ylabel("max_i |e_i| [rad or m]")
    axes[1].set_ylabel("max_i |τ_i| [N m or N]")
    for a in axes:
        a.set_xlabel("t [s]")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle(f"{name}: simulated tracking along the path")
    return fig


def run(*, quick: bool = False, verbose: bool = False) -> SectionResult:
    """Run the selection section (quick: fewer D-H values and path samples)."""
    t0 = time.perf_counter()
    opts = selection_options(quick)
    candidates = dh_candidates(scales=opts["scales"], base_offsets=opts["base_offsets"])
    tasks = {"two_circles": two_circles_task(opts["circle_points"]),
             "line": line_task(opts["line_samples"])}
    figures, numbers, comparisons, texts = {}, {"quick": quick}, [], []
    for key, task in tasks.items():
        _log(verbose, f"{task.name}: {len(candidates)} candidate configurations")
        ranking = select_configuration(task, candidates)
        chosen = ranking.scores[0]
        q, _ = solve_path(ranking.best.robot, task)
        rows = _ranking_rows(ranking, 8)
        # quick: only the (shorter) line task is simulated, to keep the section within budget
        simulated = not quick or key == "line"
        ctrl, runs = _control(ranking, q, task,
                              opts["simulation_points"] if simulated else None)
        if runs:
            figures[f"{key}_simulated_tracking"] = _tracking_figure(chosen.name, runs)
        # the figures show the thesis's structure (its best feasible candidate here), so that
        # they compare with Figs. 6.4-6.14 whichever structure wins our ranking
        rank = next((k for k, sc in enumerate(ranking.scores)
                     if sc.structure == THESIS_CHOICE[key] and sc.feasible), None)
        shown = ranking.best if rank is None else ranking.candidates[ranking.scores[rank].name]
        q_shown, _ = solve_path(shown.robot, task)
        T = shown.robot.fkine(q_shown)
        numbers[key] = {"selected": chosen.name, "structure": chosen.structure,
                        "feasible_count": sum(sc.feasible for sc in ranking.scores),
                        "ranking": rows, "control": ctrl, "figures_show": shown.name,
                        "thesis_structure_rank": None if rank is None else rank + 1}
        if key == "two_circles":
            figures |= _circles_figures(task, shown, q_shown)
            numbers[key]["path_error_max_m"] = float(
                np.max(np.linalg.norm(T[:, :3, 3] - task.points, axis=1)))
        else:
            figures |= _line_figures(task, shown, q_shown, opts["workspace_samples"])
            a, b = task.points
            chord = (b - a) / np.linalg.norm(b - a)
            rel = T[:, :3, 3] - a
            off = rel - np.outer(rel @ chord, chord)
            numbers[key]["chord_deviation_max_m"] = float(np.max(np.linalg.norm(off, axis=1)))
        same = chosen.structure == THESIS_CHOICE[key]
        comparisons.append(Comparison(
            f"selected structure, {task.name.replace('_', ' ')}", chosen.structure,
            THESIS_CHOICE[key],
            note="same structure" if same else
            f"the thesis's {THESIS_CHOICE[key]} ranks {numbers[key]['thesis_structure_rank']} "
            "here: our presets' D-H values differ from the thesis's robot, and with a length "
            f"scale of 2 our {chosen.structure} reaches the task better conditioned"))
        shown_note = "" if same else (
            f" The figures show the thesis's structure, our best {THESIS_CHOICE[key]} "
            f"({shown.name}, rank {numbers[key]['thesis_structure_rank']}).")
        texts.append(f"### {task.name.replace('_', ' ')}\n\n{_table(rows)}\n"
                     f"{_control_text(chosen.name, ctrl)}{shown_note}")
    dev = numbers["line"]["chord_deviation_max_m"]
    summary = (
        "The chapter-6 algorithm (Fig. 6.3) on the two tasks of §6.3. Candidates: the eight "
        f"hybrid-joint structures × D-H length scales {list(opts['scales'])} × base offsets "
        "[0, −0.5] m (the internal loops of §6.1.1), each evaluated as one task of a "
        "`robustctl.sweep` (any executor). Feasible = every sample reached by inverse "
        "kinematics (1 µm) with no singular pose; ranked by the mean Jacobian condition number "
        "along the path (§6.3), the thesis's criterion. Orientation is not part of the task: "
        "the structures are positioning arms, the wrist orients the tool.\n\n"
        + "\n\n".join(texts)
        + f"\n\nIn joint-space motion the {numbers['line']['figures_show']} leaves the "
        f"straight chord by up to {dev * 1e3:.1f} mm (Fig. 6.13's arc: only the end poses are "
        "Cartesian). A failed verification of a linear choice says that a fixed-gain loop "
        "loses damping over the path's inertia variation: the μ design has to cover that "
        "variation as uncertainty (the conservatism §6.2.2 warns of), and with known "
        "parameters the criteria move to computed torque. The verification uses the "
        "models linearised at each pose (full inertia matrix and gravity stiffness) and, "
        "beside it, the chapter-5 nonlinear simulation along the path "
        "(`simulation_verifier` through `verify_control(..., verifier=)`): the selected "
        "method's controller, and computed torque where the criteria would pick it with "
        "known parameters, tracking the path in the task's duration, judged by the peak "
        "tracking error (the simulated-tracking figures)."
    )
    _log(verbose, f"done in {time.perf_counter() - t0:.1f} s")
    return SectionResult(title="Configuration and control selection (thesis ch. 6)",
                         summary=summary + reproduce("selection"), figures=figures, numbers=numbers,
                         comparisons=comparisons,
                         captions={k: v for k, v in CAPTIONS.items() if k in figures})
