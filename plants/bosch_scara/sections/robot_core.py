"""Study section ``robot_core``: the reconfigurable robot core behind the Bosch SCARA models.

Reproduces the kinematic and dynamic analyses of thesis chapters 2-3 with the n-GKM and RNE core:
variable workspaces over twist angle and link length (Figs. 2.4-2.5), manipulability maps of the
ABB (RRR) and Stanford (RRT) arms (Figs. 2.6-2.7), the configuration dependence of the PUMA 560
inertia matrix (Figs. 3.10-3.13) and the Bosch SCARA masses calibrated against Table A.3.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
from matplotlib.figure import Figure

from robustctl.plotting import inertia_variation, manipulability_map
from robustctl.report.section import Comparison, SectionResult, section_logger
from robustctl.robot import Robot, presets, workspace
from robustctl_plants.bosch_scara.designs import robot_core_grids
from robustctl_plants.bosch_scara.sections import reproduce

__all__ = ["run"]

TWISTS = (math.pi / 16, math.pi / 8, math.pi / 4, math.pi / 2)  # Fig. 2.4
STROKES = (0.15, 0.30, 0.45)  # Fig. 2.5, m
THESIS_M11_RATIO = 1.7683  # §3.5.2, max(M11)/min(M11)
THESIS_C12 = -0.9505  # §3.5.3, joint 4 prismatic, qn, qd = 0.5 (1, 1, 0, 1, 1, 1)
CAPTIONS = {
    "fig2_4_rrr_workspace_twist": "RRR workspace, section (r, z), for twist α2 = π/16 … π/2 "
                                  "(thesis Fig. 2.4).",
    "fig2_5_rrt_workspace_stroke": "RRT workspace for prismatic strokes 0.15, 0.30, 0.45 m "
                                   "(thesis Fig. 2.5).",
    "fig2_6_abb_manipulability": "ABB arm translational manipulability over (θ2, θ3); white: "
                                 "singular set (thesis Fig. 2.6, Eq. 18).",
    "fig2_7_stanford_manipulability": "Stanford arm manipulability over (θ2, d3) "
                                      "(thesis Fig. 2.7).",
    "fig3_10_puma_M11": "PUMA 560 M11(q2, q3) (thesis Fig. 3.10).",
    "fig3_11_puma_M12": "PUMA 560 M12(q2, q3) (thesis Fig. 3.11).",
    "fig3_12_puma_M22": "PUMA 560 M22(q2, q3) (thesis Fig. 3.12).",
    "fig3_13_puma_M22_q3": "PUMA 560 M22 against q3 (thesis Fig. 3.13).",
    "bosch_scara_inertia": "Bosch SCARA M11 = J_L1, M12 and M22 = J_L2 against θ2.",
}
QN = np.array([0.0, math.pi / 4, -math.pi, 0.0, math.pi / 4, 0.0])  # thesis §3.5.2 pose


_log = section_logger("robot_core")


def _panels(clouds: dict[str, np.ndarray], *, title: str) -> Figure:
    """One panel per workspace: radial distance from the base axis against height.

    The workspaces are swept about the vertical joint-1 axis, so the (r, z) section shows their
    shape without the clutter of a 3-D projection.
    """
    fig = Figure(figsize=(2.6 * len(clouds), 5.0), layout="constrained")
    axes = fig.subplots(1, len(clouds), sharex=True, sharey=True, squeeze=False)
    for ax, (label, pts) in zip(axes.ravel(), clouds.items(), strict=False):
        ax.plot(np.hypot(pts[:, 0], pts[:, 1]), pts[:, 2], ".", ms=1.0, alpha=0.5)
        ax.set_title(label)
        ax.set_aspect("equal", adjustable="box")
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("r = √(x² + y²) [m]")
    for ax in axes[:, 0]:
        ax.set_ylabel("z [m]")
    fig.suptitle(title)
    return fig


def _sample(robot: Robot, k: int):
    return workspace(robot, method="random", samples=k, rng=np.random.default_rng(0))


def _twist_workspaces(k: int) -> tuple[dict, dict]:
    """Fig. 2.4: RRR workspace with the twist of joint 2 set to π/16 … π/2."""
    rrr = presets.structure("RRR")
    clouds, numbers = {}, {}
    for alpha in TWISTS:
        arm = rrr.reconfigure(1, "R", alpha=alpha)
        ws = _sample(arm, k)
        label = f"α2 = π/{round(math.pi / alpha)}"
        clouds[label] = ws.points
        numbers[label] = {"max_reach_m": ws.max_reach,
                          "z_range_m": ws.bounds[:, 2].tolist()}
    return clouds, numbers


def _stroke_workspaces(k: int) -> tuple[dict, dict]:
    """Fig. 2.5: RRT (spherical) workspace for prismatic strokes 0.15, 0.30, 0.45 m."""
    rrt = presets.structure("RRT")
    clouds, numbers = {}, {}
    for stroke in STROKES:
        joints = (*rrt.joints[:2], replace(rrt.joints[2], qlim=(0.0, stroke)))
        arm = Robot(joints, rrt.links, gravity=rrt.gravity, name=f"RRT {stroke} m")
        ws = _sample(arm, k)
        clouds[f"d3 ≤ {stroke:.2f} m"] = ws.points
        numbers[f"{stroke:.2f}"] = {"max_reach_m": ws.max_reach}
    return clouds, numbers


def _grid_map(robot: Robot, x, y, joints: tuple[int, int], q0) -> np.ndarray:
    X, Y = np.meshgrid(x, y)
    Q = np.tile(np.asarray(q0, dtype=float), (X.size, 1))
    Q[:, joints[0]], Q[:, joints[1]] = X.ravel(), Y.ravel()
    return robot.manipulability(Q, axes="trans").reshape(X.shape)


# Grid values within this relative distance of the maximum are ties: symmetric optima (θ2 and
# θ2 ± π of the ABB arm) are equal in exact arithmetic and differ by rounding only, so which one
# np.argmax returns changed with the BLAS kernel.
_TIE_RTOL = 1e-9


def _optimum(values: np.ndarray, x, y, *, period_x: float | None = None):
    """Maximum of a grid map and its location, the same on every machine.

    Among the grid points that tie with the maximum, the one with the smallest ``y``, then the
    smallest ``x`` wrapped into ``[-period_x/2, period_x/2)``, is returned (its ``x`` wrapped
    too): a symmetric optimum is reported by one canonical representative.
    """
    best = float(np.max(values))
    rows, cols = np.nonzero(values >= best - _TIE_RTOL * abs(best))
    xs = np.asarray(x, dtype=float)[cols]
    if period_x is not None:
        xs = (xs + period_x / 2) % period_x - period_x / 2
    ys = np.asarray(y, dtype=float)[rows]
    k = int(np.lexsort((np.round(xs, 12), ys))[0])
    return best, float(xs[k]), float(ys[k])


def _manipulability(k: int) -> tuple[dict, dict, list]:
    """Figs. 2.6-2.7: manipulability of ABB (θ2, θ3) and Stanford (θ2, d3) arms."""
    th = np.linspace(-math.pi, math.pi, k)
    abb = presets.abb()
    mu_abb = _grid_map(abb, th, th, (1, 2), [0.0, 0.0, 0.0])
    best, t2, t3 = _optimum(mu_abb, th, th, period_x=math.pi)  # θ2 modulo π (Eq. 18)
    stan = presets.stanford()
    d3 = np.linspace(0.0, 1.0, k)
    mu_st = _grid_map(stan, th, d3, (1, 2), [0.0, 0.0, 0.5])
    best_s, s2, sd3 = _optimum(mu_st, th, d3)
    figs = {
        "fig2_6_abb_manipulability": manipulability_map(
            th, th, mu_abb, xlabel="θ2 [rad]", ylabel="θ3 [rad]", design="ABB RRR (Eq. 18)"),
        "fig2_7_stanford_manipulability": manipulability_map(
            th, d3, mu_st, xlabel="θ2 [rad]", ylabel="d3 [m]", design="Stanford RRT"),
    }
    numbers = {"abb": {"mu_max": best, "theta2_deg": math.degrees(t2),
                       "theta3_deg": math.degrees(t3), "a2_m": abb.joints[1].a,
                       "a3_m": abb.joints[2].a},
               "stanford": {"mu_max": best_s, "theta2_deg": math.degrees(s2), "d3_m": sd3}}
    comps = [
        Comparison("ABB max manipulability μ (trans)", best, 0.079, "m³",
                   "thesis link lengths unstated; ours are ABB IRB 120 lengths", "thesis §2.4.1"),
        Comparison("ABB optimum pose (θ2, θ3)",
                   f"({math.degrees(t2):.1f}° ≡ {math.degrees(t2) - math.copysign(180, t2):.1f}°,"
                   f" {math.degrees(t3):.1f}°)", "(-159.37°, -71.70°)", "",
                   "μ(θ2 ± π, θ3) = μ(θ2, θ3) (Eq. 18), so θ2 is defined modulo 180°; "
                   "the optimum depends on a2/a3", "thesis §2.4.1"),
        Comparison("Stanford max manipulability μ (trans, d3 ≤ 1 m)", best_s, 0.999, "m²",
                   f"our maximum lies at the stroke limit d3 = {sd3:.2f} m (μ grows with d3²); "
                   "thesis d2 and stroke unstated", "thesis §2.4.1"),
    ]
    return figs, numbers, comps


def _puma_inertia(k: int) -> tuple[dict, dict, list]:
    """Figs. 3.10-3.13: PUMA 560 M11, M12, M22 over (q2, q3) and M22(q3)."""
    puma = presets.puma560()
    q = np.linspace(-math.pi, math.pi, k)
    Q2, Q3 = np.meshgrid(q, q)
    Q = np.zeros((Q2.size, 6))
    Q[:, 1], Q[:, 2] = Q2.ravel(), Q3.ravel()
    M = puma.inertia(Q).reshape(k, k, 6, 6)
    figs = {}
    for (i, j), fig_no in (((0, 0), "3_10"), ((0, 1), "3_11"), ((1, 1), "3_12")):
        figs[f"fig{fig_no}_puma_M{i + 1}{j + 1}"] = manipulability_map(
            q, q, M[..., i, j], xlabel="q2 [rad]", ylabel="q3 [rad]",
            value_label=f"M{i + 1}{j + 1} [kg m²]", title=f"PUMA 560: M{i + 1}{j + 1}(q2, q3)")
    M_q3 = puma.inertia(np.column_stack([np.zeros((k, 2)), q, np.zeros((k, 3))]))
    figs["fig3_13_puma_M22_q3"] = inertia_variation(q, M_q3, entries=[(1, 1)],
                                                    qlabel="q3 [rad]", design="PUMA 560")
    ratio = float(M[..., 0, 0].max() / M[..., 0, 0].min())
    recon = puma.reconfigure(3, "T")  # thesis §3.5.2: joint 4 locked as prismatic
    qd = 0.5 * np.array([1.0, 1.0, 0.0, 1.0, 1.0, 1.0])
    c12 = float(recon.coriolis(QN, qd)[0, 1])
    c12_puma = float(puma.coriolis(QN, qd)[0, 1])
    G = puma.gravity_torque(Q)
    span = lambda x: [float(x.min()), float(x.max())]  # noqa: E731
    numbers = {"M11_ratio": ratio, "M11_range": span(M[..., 0, 0]),
               "M22_range": span(M[..., 1, 1]),
               "C12_joint4_prismatic": c12, "C12_puma560": c12_puma,
               "M_qn_joint4_prismatic": recon.inertia(QN).tolist(),
               "gravity_joint2_range_Nm": span(G[:, 1]), "gravity_joint3_range_Nm": span(G[:, 2])}
    comps = [
        Comparison("PUMA 560 max(M11)/min(M11) over (q2, q3)", ratio, THESIS_M11_RATIO, "",
                   "thesis ratio is for its reconfigured arm (geometry of Table 3.13)",
                   "thesis §3.5.2"),
        Comparison("C12 at qn, q̇ = 0.5(1,1,0,1,1,1), joint 4 prismatic", c12, THESIS_C12,
                   "N m s", "thesis arm geometry/parameters not fully stated", "thesis §3.5.3"),
        Comparison("PUMA 560 gravity torque joint 2, max |G2|", float(np.abs(G[:, 1]).max()), 18.0,
                   "N m", "thesis ±18 N m is for its reconfigured arm (Fig. 3.8)", "thesis §3.5.1"),
    ]
    return figs, numbers, comps


def _bosch(k: int) -> tuple[dict, dict, list]:
    """Bosch SCARA: masses calibrated with the RNE core, J_L1(θ2), J_L2, coupling.

    See docs/models/robot_core.md §Bosch SCARA geometry and masses.
    """
    robot = presets.bosch_scara()
    th2 = np.linspace(-math.pi, math.pi, k)
    M = robot.inertia(np.column_stack([np.zeros(k), th2, np.zeros(k)]))
    M0, M90 = robot.inertia([[0, 0, 0], [0, math.pi / 2, 0]])[:, 0, 0]
    m1, m2 = robot.links[0].mass, robot.links[1].mass
    figs = {"bosch_scara_inertia": inertia_variation(th2, M[:, :2, :2], qlabel="θ2 [rad]",
                                                     design="Bosch SCARA (calibrated)")}
    numbers = {"m1_kg": m1, "m2_kg": m2, "m3_kg": robot.links[2].mass,
               "M11_theta2_0": float(M0), "M11_theta2_pi2": float(M90),
               "M11_range": [float(M[:, 0, 0].min()), float(M[:, 0, 0].max())],
               "M22_JL2": float(M[0, 1, 1]),
               "M12_range": [float(M[:, 0, 1].min()), float(M[:, 0, 1].max())],
               "theta2_grid_rad": th2.tolist(), "M11_over_theta2": M[:, 0, 0].tolist()}
    note = "calibration targets (m1, m2 solved so that these hold): equal by construction"
    comps = [
        Comparison("Bosch SCARA J_L1 = M11(θ2 = 0)", float(M0), 10.9, "kg m²", note,
                   "thesis Table A.3"),
        Comparison("Bosch SCARA J_L1 = M11(θ2 = π/2)", float(M90), 7.46, "kg m²", note,
                   "thesis Table A.3"),
        Comparison("Bosch SCARA calibrated m1", m1, None, "kg",
                   "uniform rod, a1 = 0.445 m; thesis gives no masses",
                   "docs/models/robot_core.md"),
        Comparison("Bosch SCARA calibrated m2", m2, None, "kg",
                   "uniform rod, a2 = 0.355 m, m3 = 2.0 kg at its end",
                   "docs/models/robot_core.md"),
    ]
    return figs, numbers, comps


def _puma_manipulability(samples: int) -> dict:
    puma = presets.puma560()
    lo, hi = puma.joint_limits()
    Q = np.random.default_rng(0).uniform(lo, hi, (samples, 6))
    mu = puma.manipulability(Q, axes="trans")
    return {"samples": samples, "mean": float(mu.mean()), "max": float(mu.max()),
            "p05": float(np.quantile(mu, 0.05)), "median": float(np.median(mu))}


def run(*, quick: bool = False, verbose: bool = False) -> SectionResult:
    """Run the robot-core section (quick: coarse grids, a few seconds)."""
    t0 = time.perf_counter()
    grids = robot_core_grids(quick)
    k_ws, k_map, k_line = grids["workspace_samples"], grids["map_points"], grids["line_points"]
    _log(verbose, f"workspaces ({k_ws} random joint samples each)")
    tw_clouds, tw_nums = _twist_workspaces(k_ws)
    st_clouds, st_nums = _stroke_workspaces(k_ws)
    figs = {
        "fig2_4_rrr_workspace_twist": _panels(tw_clouds, title="RRR workspace over twist angle α2"),
        "fig2_5_rrt_workspace_stroke": _panels(st_clouds,
                                               title="RRT workspace over prismatic stroke"),
    }
    _log(verbose, f"manipulability maps ({k_map}x{k_map})")
    m_figs, m_nums, m_comps = _manipulability(k_map)
    _log(verbose, "PUMA 560 inertia variation")
    p_figs, p_nums, p_comps = _puma_inertia(k_map)
    b_figs, b_nums, b_comps = _bosch(k_line)
    figs |= m_figs | p_figs | b_figs
    manip = _puma_manipulability(grids["manipulability_samples"])
    numbers = {"workspace_twist": tw_nums, "workspace_stroke": st_nums, "manipulability": m_nums,
               "puma560": p_nums | {"manipulability_trans": manip}, "bosch_scara": b_nums,
               "quick": quick}
    summary = (
        "The n-GKM/RNE robot core reproduces the analyses of thesis chapters 2-3. "
        f"Bosch SCARA masses calibrated with the RNE core: m1 = {b_nums['m1_kg']:.3f} kg, "
        f"m2 = {b_nums['m2_kg']:.3f} kg (m3 = 2 kg), giving J_L1 = M11(θ2) from "
        f"{b_nums['M11_range'][0]:.2f} (arm folded) to {b_nums['M11_range'][1]:.2f} kg m² over "
        f"the whole θ2 grid, {b_nums['M11_theta2_pi2']:.2f} to {b_nums['M11_theta2_0']:.2f} kg m² "
        "over the θ2 ∈ [0, π/2] that the joint servo models use, and "
        f"J_L2 = M22 = {b_nums['M22_JL2']:.4f} kg m². "
        f"PUMA 560 (Corke/Armstrong parameters): M11 varies by a factor {p_nums['M11_ratio']:.4f} "
        f"over (q2, q3) (thesis: {THESIS_M11_RATIO} for its reconfigured arm); translational "
        f"manipulability over random poses: median {manip['median']:.4f} m³. "
        f"ABB arm optimum μ = {m_nums['abb']['mu_max']:.4f} m³ at (θ2, θ3) = "
        f"({m_nums['abb']['theta2_deg']:.1f}°, {m_nums['abb']['theta3_deg']:.1f}°). "
        "The thesis does not state the link lengths behind its printed manipulability optima and "
        "PUMA numbers, so those comparisons are indicative only."
    )
    _log(verbose, f"done in {time.perf_counter() - t0:.1f} s")
    return SectionResult(title="Reconfigurable robot core (GKM + RNE)",
                         summary=summary + reproduce("robot_core"),
                         figures=figs, numbers=numbers,
                         comparisons=m_comps + p_comps + b_comps, captions=dict(CAPTIONS))
