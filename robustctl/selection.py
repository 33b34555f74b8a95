"""Configuration and control selection for a task (thesis ch. 6, the algorithm of Fig. 6.3).

- :class:`Task`: the path the end effector must follow, as Cartesian samples (inverse kinematics
  at every sample) or as Cartesian way-points joined by quintic blends in joint space (§6.3,
  "joint-space motion": the Cartesian locus between way-points is then not straight).
- :func:`dh_candidates`: the hybrid-joint structures (TTT … RRR) of
  :data:`robustctl.robot.presets.STRUCTURES` over D-H ranges (a length scale of every ``a`` and
  ``d`` and of the prismatic strokes, and the base offset ``d_1``), the internal loops of §6.1.1.
- :func:`select_configuration`: each candidate is evaluated on the task (one
  :func:`robustctl.sweep.sweep` task per candidate, so any executor can run them): reachability
  (fraction of path samples solved by inverse kinematics), joint-limit margin, manipulability and
  Jacobian condition number along the path, inertia variation and coupling along the path
  (§6.2.1). Reachable candidates come first, ranked by the mean condition number (the criterion
  §6.3 applies) or by the smallest manipulability.
- :func:`select_control`: the §6.2 criteria, linear position control (ch. 4: PID, μ, LPV) where
  the dynamics along the path are nearly constant and decoupled, nonlinear trajectory control
  (ch. 5: computed torque, sliding mode, adaptive) where inertia and coupling vary, refined by what
  is known of the parameters (§6.2.2, §6.3.3); the reasons are returned as :class:`Criterion`
  records.
- :func:`verify_control`: checks the choice through a :class:`Verifier`. The default,
  :func:`linearised_verifier`, uses the models linearised at every pose of the path;
  :func:`robustctl.path_simulation.simulation_verifier` simulates the controller on the
  nonlinear robot (chapter 5) with the same call signature.

Orientation is not part of the task: the structures are three-joint positioning arms (a
spherical wrist orients the tool, §6), so the translational Jacobian rows are used throughout.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from typing import Literal, Protocol

import numpy as np

from ._summary import Summarized, Summary, num
from .errors import DimensionError, InvalidOptionError, RobotModelError
from .robot import Robot, presets
from .sweep import SweepResult, sweep

__all__ = [
    "Candidate",
    "ConfigurationRanking",
    "ConfigurationScore",
    "ControlChoice",
    "Criterion",
    "PathDynamics",
    "Task",
    "Verification",
    "Verifier",
    "circle_points",
    "dh_candidates",
    "linearised_verifier",
    "path_dynamics",
    "select_configuration",
    "select_control",
    "solve_path",
    "verify_control",
]

#: the order §6.3 tries the structures in
STRUCTURE_ORDER = ("TTT", "TTR", "TRT", "RTT", "RRT", "TRR", "RTR", "RRR")


# -- tasks ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Task:
    """An end-effector path.

    Parameters
    ----------
    name : str
    points : array_like (K, 3)
        Cartesian positions [m]: every sample of the path (``space="cartesian"``) or the
        way-points (``space="joint"``).
    space : {"cartesian", "joint"}
        ``"cartesian"``: inverse kinematics at every point. ``"joint"``: at the way-points only,
        joined by quintic blends in joint space with ``samples`` points per segment.
    duration : float
        Time to run the whole path [s].
    samples : int
        Points per joint-space segment.
    """

    name: str
    points: np.ndarray
    space: Literal["cartesian", "joint"] = "cartesian"
    duration: float = 1.0
    samples: int = 50

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 2 or not np.all(np.isfinite(pts)):
            raise DimensionError(
                f"Task {self.name!r}: points must be a finite (K, 3) array with K >= 2, got "
                f"shape {pts.shape}")
        if self.space not in ("cartesian", "joint"):
            raise InvalidOptionError(
                f"Task {self.name!r}: space must be 'cartesian' or 'joint', got {self.space!r}")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise InvalidOptionError(f"Task {self.name!r}: duration must be > 0 s, got "
                                     f"{self.duration!r}")
        if int(self.samples) != self.samples or self.samples < 2:
            raise InvalidOptionError(f"Task {self.name!r}: samples must be an integer >= 2, got "
                                     f"{self.samples!r}")
        pts.flags.writeable = False
        object.__setattr__(self, "points", pts)


def circle_points(centre, radius: float, n: int = 60) -> np.ndarray:
    """``n`` points of the horizontal circle about ``centre`` (closed: last = first).

    Examples
    --------
    >>> p = circle_points([0.0, 0.0, 1.0], 0.5, 5)
    >>> bool(np.allclose(p[0], p[-1])), bool(np.allclose(np.hypot(p[:, 0], p[:, 1]), 0.5))
    (True, True)
    """
    c = np.asarray(centre, dtype=float).reshape(3)
    t = np.linspace(0.0, 2 * math.pi, int(n))
    return c + radius * np.column_stack([np.cos(t), np.sin(t), np.zeros_like(t)])


# -- candidates ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Candidate:
    """A configuration: a robot and the D-H choices that made it."""

    name: str
    structure: str
    scale: float
    base_offset: float
    robot: Robot


def _scaled(robot: Robot, scale: float, base_offset: float) -> Robot:
    joints = []
    for k, j in enumerate(robot.joints):
        qlim = None if j.qlim is None or j.R else (scale * j.qlim[0], scale * j.qlim[1])
        d = scale * j.d_dh + (base_offset if k == 0 and j.R else 0.0)
        offset = j.offset + (base_offset if k == 0 and j.T else 0.0)
        joints.append(replace(j, a=scale * j.a, d_dh=d, offset=offset, qlim=qlim or j.qlim))
    return Robot(joints, robot.links, gravity=robot.gravity, name=robot.name)


def dh_candidates(
    structures: Iterable[str] = STRUCTURE_ORDER,
    *,
    scales: Sequence[float] = (1.0,),
    base_offsets: Sequence[float] = (0.0,),
    mass: float = 1.0,
) -> list[Candidate]:
    """Every structure over the D-H ranges (§6.1.1's internal loops).

    ``scales`` multiplies every ``a``, ``d`` and prismatic stroke of the preset; ``base_offsets``
    is added to joint 1's offset (``d_1`` of a revolute joint, the stroke origin of a prismatic
    one). Links: ``mass`` each (:func:`robustctl.robot.presets.structure`).

    Examples
    --------
    >>> [c.name for c in dh_candidates(["RRR"], scales=[1.0, 2.0])]
    ['RRR s=1 d1+0', 'RRR s=2 d1+0']
    """
    out = []
    for name in structures:
        base = presets.structure(name, mass=mass)
        for s in scales:
            if not (math.isfinite(s) and s > 0):
                raise InvalidOptionError(f"scales must be positive, got {s!r}")
            for off in base_offsets:
                label = f"{name} s={s:g} d1{off:+g}"
                out.append(Candidate(label, name, float(s), float(off), _scaled(base, s, off)))
    if not out:
        raise DimensionError("dh_candidates: no structures given")
    return out


# -- path solving and scores -----------------------------------------------------------------------
def _quintic(n: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, n)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


#: position tolerance of the inverse kinematics [m]
IK_TOL = 1e-6


def _lm(robot: Robot, goals: np.ndarray, q0: np.ndarray, iters: int = 40):
    """Damped least squares for a batch of targets at once (one λ per target).

    The step ``Jᵀ (J Jᵀ + λ² I)⁻¹ e`` is kept where it reduces the error (λ halves, down to
    1e-6 so ``J Jᵀ + λ² I`` stays invertible for a rank-deficient J) and rejected elsewhere (λ
    grows fourfold; past 1e8 that target has stalled). Joint limits are enforced by clipping.
    ``iters`` bounds the work on unreachable targets (whose error creeps down without end); a
    reachable target converges in far fewer from a start on its branch.
    """
    lo, hi = robot.joint_limits()
    q = np.clip(np.array(q0, dtype=float), lo, hi)
    err = goals - robot.fkine(q)[:, :3, 3]
    e = np.linalg.norm(err, axis=1)
    lam = np.full(len(q), 1e-2)
    eye = np.eye(3)
    for _ in range(iters):
        active = (e > IK_TOL) & (lam < 1e8)
        if not active.any():
            break
        J = robot.jacobian(q[active])[:, :3]
        A = J @ np.swapaxes(J, 1, 2) + lam[active, None, None] ** 2 * eye
        step = np.einsum("kji,kj->ki", J, np.linalg.solve(A, err[active][..., None])[..., 0])
        q_try = np.clip(q[active] + step, lo, hi)
        err_try = goals[active] - robot.fkine(q_try)[:, :3, 3]
        e_try = np.linalg.norm(err_try, axis=1)
        better = e_try < e[active]
        idx = np.flatnonzero(active)
        keep = idx[better]
        q[keep], err[keep], e[keep] = q_try[better], err_try[better], e_try[better]
        lam[keep] = np.maximum(lam[keep] / 2, 1e-6)
        lam[idx[~better]] *= 4.0
    return q, e <= IK_TOL


def _first_pose(robot: Robot, goal: np.ndarray, tries: int = 6) -> np.ndarray:
    lo, hi = robot.joint_limits()
    rng = np.random.default_rng(0)
    starts = np.vstack([0.5 * (lo + hi), rng.uniform(lo, hi, size=(tries - 1, robot.n))])
    q, ok = _lm(robot, np.tile(goal, (tries, 1)), starts)
    return q[int(np.argmax(ok))]


def solve_path(robot: Robot, task: Task) -> tuple[np.ndarray, np.ndarray]:
    """Joint path ``q`` (N, n) and a per-sample reached flag (N,) of ``task`` on ``robot``.

    The first sample is solved from several starts; every sample then starts from that pose
    (batched damped least squares), and a sample missed that way starts again from its nearest
    reached neighbour (a few passes), so the path stays on one branch where it can. A missed
    sample keeps its best attempt and counts as not reached.
    """
    goals = task.points
    q, ok = _lm(robot, goals, np.tile(_first_pose(robot, goals[0]), (len(goals), 1)))
    for _ in range(3):
        if ok.all() or not ok.any():
            break
        reached = np.flatnonzero(ok)
        missed = np.flatnonzero(~ok)
        nearest = reached[np.argmin(np.abs(missed[:, None] - reached[None, :]), axis=1)]
        q_new, ok_new = _lm(robot, goals[missed], q[nearest])
        q[missed[ok_new]], ok[missed[ok_new]] = q_new[ok_new], True
    if task.space == "cartesian":
        return q, ok
    blend = _quintic(task.samples)[:, None]
    segments = [q[k] + blend * (q[k + 1] - q[k]) for k in range(len(q) - 1)]
    flags = [np.full(task.samples, ok[k] and ok[k + 1]) for k in range(len(q) - 1)]
    keep = [seg if k == 0 else seg[1:] for k, seg in enumerate(segments)]
    keep_flags = [f if k == 0 else f[1:] for k, f in enumerate(flags)]
    return np.concatenate(keep), np.concatenate(keep_flags)


@dataclass(frozen=True)
class PathDynamics:
    """The §6.2.1 dynamic properties along a joint path.

    Attributes
    ----------
    inertia_variation : float
        ``max_i max_t M_ii / min_t M_ii − 1`` (0: constant inertia).
    coupling : float
        ``max_t max_{i≠j} |M_ij| / sqrt(M_ii M_jj)`` (0: decoupled).
    gravity_variation : float
        Range of each gravity torque along the path, largest over joints [N m or N].
    prismatic : int
        Number of prismatic joints.
    """

    inertia_variation: float
    coupling: float
    gravity_variation: float
    prismatic: int


def path_dynamics(robot: Robot, q: np.ndarray) -> PathDynamics:
    """:class:`PathDynamics` of ``robot`` along ``q`` (N, n), from the RNE inertia and gravity.

    Examples
    --------
    >>> from robustctl.robot import presets
    >>> d = path_dynamics(presets.structure("TTT"), np.linspace([0, 0, 0], [0.3, 0.2, 0.1], 5))
    >>> d.inertia_variation < 1e-12, d.coupling < 1e-12, d.prismatic
    (True, True, 3)
    """
    q = np.asarray(q, dtype=float)
    M = robot.inertia(q)
    diag = np.einsum("tii->ti", M)
    variation = float(np.max(diag.max(axis=0) / diag.min(axis=0)) - 1.0)
    norm = np.sqrt(diag[:, :, None] * diag[:, None, :])
    off = np.abs(M) / norm
    off[:, np.arange(robot.n), np.arange(robot.n)] = 0.0
    g = robot.gravity_torque(q)
    return PathDynamics(variation, float(off.max()), float(np.max(np.ptp(g, axis=0))),
                        robot.structure.count("T"))


@dataclass(frozen=True)
class ConfigurationScore:
    """One candidate on one task (scores along the solved joint path)."""

    name: str
    structure: str
    reachable: float
    limit_margin: float
    manipulability_min: float
    manipulability_mean: float
    condition_mean: float
    dynamics: PathDynamics

    @property
    def feasible(self) -> bool:
        """Every sample reached, no singular pose on the path."""
        return self.reachable == 1.0 and self.manipulability_min > 0.0


def _limit_margin(robot: Robot, q: np.ndarray) -> float:
    lo, hi = robot.joint_limits()
    return float(np.min(np.minimum(q - lo, hi - q) / (hi - lo)))


def _evaluate(candidate: int, *, candidates: Sequence[Candidate], task: Task) -> dict:
    robot = candidates[candidate].robot
    q, reached = solve_path(robot, task)
    mu = robot.manipulability(q, axes="trans")
    cond = robot.condition(q, axes="trans")
    dyn = path_dynamics(robot, q)
    return {
        "reachable": float(np.mean(reached)),
        "limit_margin": _limit_margin(robot, q),
        "manipulability_min": float(np.min(mu)),
        "manipulability_mean": float(np.mean(mu)),
        "condition_mean": float(np.mean(cond)),
        "inertia_variation": dyn.inertia_variation,
        "coupling": dyn.coupling,
        "gravity_variation": dyn.gravity_variation,
        "prismatic": dyn.prismatic,
    }


@dataclass(frozen=True, repr=False)
class ConfigurationRanking(Summarized):
    """Candidates ranked for a task: ``scores[0]`` is the selected configuration.

    Attributes
    ----------
    task : Task
    scores : tuple of ConfigurationScore
        Feasible candidates first, then by ``criterion``.
    criterion : str
    candidates : dict
        Candidate name -> :class:`Candidate`.
    table : SweepResult
        The raw evaluation sweep (one row per candidate, in the input order).
    """

    task: Task
    scores: tuple[ConfigurationScore, ...]
    criterion: str
    candidates: dict
    table: SweepResult

    @property
    def best(self) -> Candidate:
        """The selected candidate (raises when no candidate can do the task)."""
        if not self.scores[0].feasible:
            raise RobotModelError(
                f"task {self.task.name!r} is outside every candidate's workspace (best reach "
                f"{self.scores[0].reachable:.0%} by {self.scores[0].name}); widen the D-H ranges "
                "(scales, base_offsets) or change the task, as §6.1.1 prescribes")
        return self.candidates[self.scores[0].name]

    def _summary(self) -> Summary:
        top = self.scores[0]
        feasible = sum(s.feasible for s in self.scores)
        head = (f"{top.name} selected for {self.task.name!r}" if top.feasible
                else f"no candidate reaches {self.task.name!r} (best reach {top.reachable:.0%})")
        rows = tuple(
            (f"{i + 1}. {s.name}", f"reach {s.reachable:.0%}, mean cond "
                                   f"{num(s.condition_mean, 4)}, min manipulability "
                                   f"{num(s.manipulability_min, 3)}"
                                   + ("" if s.feasible else " (infeasible)"))
            for i, s in enumerate(self.scores[:5]))
        more = len(self.scores) - 5
        return Summary("configuration ranking",
                       f"{head}; {feasible} of {len(self.scores)} feasible, by {self.criterion}",
                       rows + ((("…", f"{more} more in .scores"),) if more > 0 else ()),
                       ("scores", "candidates", "table"))


def select_configuration(
    task: Task,
    candidates: Sequence[Candidate],
    *,
    criterion: Literal["condition", "manipulability"] = "condition",
    executor=None,
    verbose: bool = False,
) -> ConfigurationRanking:
    """Rank ``candidates`` for ``task`` (thesis §6.1 and §6.3).

    Parameters
    ----------
    task : Task
    candidates : sequence of Candidate
        E.g. :func:`dh_candidates`.
    criterion : {"condition", "manipulability"}
        Among the feasible candidates: smallest mean Jacobian condition number along the path
        (§6.3), or largest smallest manipulability. Ties: smaller inertia variation.
    executor : optional
        Passed to :func:`robustctl.sweep.sweep` (``None``: serial).
    verbose : bool
        Progress of the evaluation sweep on stderr (:func:`robustctl.sweep.sweep`).

    Returns
    -------
    ConfigurationRanking

    Examples
    --------
    >>> task = Task("reach", [[0.3, 0.1, 0.2], [0.3, 0.2, 0.2]], space="joint", samples=5)
    >>> ranking = select_configuration(task, dh_candidates(["TTT", "RRR"]))
    >>> ranking.scores[0].feasible
    True
    """
    if criterion not in ("condition", "manipulability"):
        raise InvalidOptionError(
            f"criterion must be 'condition' or 'manipulability', got {criterion!r}")
    if not isinstance(task, Task):
        raise InvalidOptionError(f"task must be a robustctl.selection.Task, got "
                                 f"{type(task).__name__}")
    cands = list(candidates)
    if not cands or not all(isinstance(c, Candidate) for c in cands):
        raise InvalidOptionError("candidates must be a non-empty sequence of Candidate "
                                 "(see dh_candidates)")
    names = [c.name for c in cands]
    if len(set(names)) != len(names):
        raise InvalidOptionError("candidates must have distinct names")
    fn = functools.partial(_evaluate, candidates=tuple(cands), task=task)
    res = sweep(fn, [{"candidate": k} for k in range(len(cands))], executor=executor,
                verbose=verbose, label=f"configurations for {task.name}")
    return _rank(task, cands, res, criterion)


def _rank(task, cands, res: SweepResult, criterion: str) -> ConfigurationRanking:
    failed = res.failed
    if len(failed):
        raise RobotModelError(f"evaluating candidate {cands[int(failed['candidate'][0])].name}"
                              f" failed: {failed['error'][0]}")
    t = res.table
    scores = []
    for k, c in enumerate(cands):
        dyn = PathDynamics(float(t["inertia_variation"][k]), float(t["coupling"][k]),
                           float(t["gravity_variation"][k]), int(t["prismatic"][k]))
        scores.append(ConfigurationScore(
            c.name, c.structure, float(t["reachable"][k]), float(t["limit_margin"][k]),
            float(t["manipulability_min"][k]), float(t["manipulability_mean"][k]),
            float(t["condition_mean"][k]), dyn))

    def key(s: ConfigurationScore):
        primary = s.condition_mean if criterion == "condition" else -s.manipulability_min
        return (not s.feasible, -s.reachable, primary, s.dynamics.inertia_variation)

    scores.sort(key=key)
    return ConfigurationRanking(task, tuple(scores), criterion, {c.name: c for c in cands}, res)


# -- control selection -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Criterion:
    """One test of the §6.2 selection: what was measured, against what, and the outcome."""

    name: str
    value: float | str
    threshold: float | str
    holds: bool
    text: str


@dataclass(frozen=True, repr=False)
class ControlChoice(Summarized):
    """The control method for a configuration and path.

    Attributes
    ----------
    family : {"linear", "nonlinear"}
        Position control (thesis ch. 4) or trajectory control (ch. 5).
    method : str
        ``"pid"``, ``"mu"``, ``"lpv"`` (linear); ``"computed_torque"``, ``"sliding_mode"``,
        ``"adaptive"`` (nonlinear).
    reasons : tuple of Criterion
    dynamics : PathDynamics
    """

    family: Literal["linear", "nonlinear"]
    method: str
    reasons: tuple[Criterion, ...]
    dynamics: PathDynamics

    def _summary(self) -> Summary:
        d = self.dynamics
        rows = tuple((c.name, f"{c.text} ({'holds' if c.holds else 'fails'})")
                     for c in self.reasons[:8])
        return Summary(
            "control choice", f"{self.family} control, {self.method}",
            (*rows, ("path dynamics", f"inertia variation {num(d.inertia_variation, 3)}, "
                                      f"coupling {num(d.coupling, 3)}, gravity range "
                                      f"{num(d.gravity_variation, 3)}")))


Knowledge = Literal["immeasurable", "measurable", "known", "unknown"]


def select_control(
    robot: Robot,
    q: np.ndarray,
    *,
    parameters: Knowledge = "immeasurable",
    time_varying: bool = False,
    max_variation: float = 0.25,
    max_coupling: float = 0.2,
) -> ControlChoice:
    """Choose linear or nonlinear control for ``robot`` on the joint path ``q`` (thesis §6.2).

    Parameters
    ----------
    robot : Robot
    q : array_like (N, n)
        The joint path (e.g. from :func:`solve_path`).
    parameters : {"immeasurable", "measurable", "known", "unknown"}
        What is known of the varying dynamic parameters (§6.2.2): immeasurable → robust μ
        (ch. 4, variation as structured uncertainty); measurable on line → LPV (ch. 4); known
        exactly → computed torque (ch. 5); unknown → sliding mode, or adaptive when constant or
        slowly varying.
    time_varying : bool
        Whether unknown parameters vary in time (a mass change during the motion).
    max_variation, max_coupling : float
        Below both, the dynamics along the path count as nearly constant and decoupled
        (:class:`PathDynamics`): linear position control suffices.

    Returns
    -------
    ControlChoice

    Examples
    --------
    >>> from robustctl.robot import presets
    >>> ttt = presets.structure("TTT")
    >>> select_control(ttt, np.linspace([0, 0, 0], [0.3, 0.2, 0.1], 5)).method
    'pid'
    """
    if parameters not in ("immeasurable", "measurable", "known", "unknown"):
        raise InvalidOptionError(
            f"parameters must be 'immeasurable', 'measurable', 'known' or 'unknown', got "
            f"{parameters!r}")
    for label, v in (("max_variation", max_variation), ("max_coupling", max_coupling)):
        if not (math.isfinite(v) and v >= 0):
            raise InvalidOptionError(f"{label} must be a non-negative number, got {v!r}")
    dyn = path_dynamics(robot, np.asarray(q, dtype=float))
    constant = dyn.inertia_variation <= 1e-9 and dyn.coupling <= 1e-9
    reasons = [
        Criterion("inertia variation", dyn.inertia_variation, max_variation,
                  dyn.inertia_variation <= max_variation,
                  f"diagonal inertia varies by {dyn.inertia_variation:.1%} along the path"),
        Criterion("inertial coupling", dyn.coupling, max_coupling, dyn.coupling <= max_coupling,
                  f"largest normalised off-diagonal inertia {dyn.coupling:.3f}"),
        Criterion("parameters", parameters, "immeasurable/measurable → position control",
                  parameters in ("immeasurable", "measurable"),
                  f"the varying parameters are {parameters}"),
    ]
    if constant:
        reasons.append(Criterion("linear dynamics", dyn.prismatic, robot.n, True,
                                 "constant, decoupled inertia: linear equations of motion"))
        return ControlChoice("linear", "pid", tuple(reasons), dyn)
    nearly = reasons[0].holds and reasons[1].holds
    if nearly or parameters in ("immeasurable", "measurable"):
        method = "lpv" if parameters == "measurable" else "mu"
        why = ("nearly constant and decoupled along the path" if nearly else
               "varying, but not known in a form a nonlinear law could cancel: modelled as "
               "structured parametric uncertainty (conservative)")
        reasons.append(Criterion("position control", method, "ch. 4", True, why))
        return ControlChoice("linear", method, tuple(reasons), dyn)
    if parameters == "known":
        method = "computed_torque"
    else:
        method = "sliding_mode" if time_varying else "adaptive"
    reasons.append(Criterion("trajectory control", method, "ch. 5", True,
                             "inertia and coupling vary along the path and the model is "
                             f"{parameters}: cancel or adapt to it in a nonlinear law"))
    return ControlChoice("nonlinear", method, tuple(reasons), dyn)


# -- verification ----------------------------------------------------------------------------------
@dataclass(frozen=True, repr=False)
class Verification(Summarized):
    """The result of checking a control choice along its path.

    Attributes
    ----------
    passed : bool
    how : str
        What was simulated or analysed.
    metrics : dict
        Name -> number (e.g. the smallest closed-loop damping along the path).
    reasons : tuple of Criterion
        The pass tests, each with its measured value and threshold (empty when ``metrics``
        alone states them).
    simulation : robustctl.nonlinear.SimulationResult or None
        The closed-loop run, for a verification by simulation.
    """

    passed: bool
    how: str
    metrics: dict
    reasons: tuple[Criterion, ...] = ()
    simulation: object | None = None

    def _summary(self) -> Summary:
        metrics = ", ".join(f"{k} = {v if isinstance(v, bool | str) else num(v, 4)}"
                            for k, v in list(self.metrics.items())[:6])
        rows = [("how", self.how), ("metrics", metrics or "none")]
        rows += [(c.name, f"{c.text} ({'holds' if c.holds else 'fails'})")
                 for c in self.reasons[:6]]
        return Summary("verification", "passed" if self.passed else "FAILED", tuple(rows),
                       ("metrics", "reasons") + (("simulation",) if self.simulation else ()))


class Verifier(Protocol):
    """``verifier(robot, q, choice) -> Verification``: a linearised check or a simulator."""

    def __call__(self, robot: Robot, q: np.ndarray, choice: ControlChoice) -> Verification: ...


def _gravity_stiffness(robot: Robot, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """``∂g/∂q`` (N, n, n) by central differences."""
    n = robot.n
    out = np.empty((len(q), n, n))
    for j in range(n):
        dq = np.zeros(n)
        dq[j] = h
        out[:, :, j] = (robot.gravity_torque(q + dq) - robot.gravity_torque(q - dq)) / (2 * h)
    return out


def _closed_loop_poles(M: np.ndarray, Kp: np.ndarray, Kd: np.ndarray) -> np.ndarray:
    """Eigenvalues (N, 2n) of ``M q̈ + Kd q̇ + Kp q = 0`` for a batch of M and Kp."""
    N, n, _ = M.shape
    Minv = np.linalg.inv(M)
    A = np.zeros((N, 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = -Minv @ Kp
    A[:, n:, n:] = -Minv @ Kd
    return np.linalg.eigvals(A)


def linearised_verifier(
    robot: Robot, q: np.ndarray, choice: ControlChoice, *, bandwidth: float = 10.0,
    damping: float = 0.7, min_damping: float = 0.5, max_spread: float = 1.5,
) -> Verification:
    """Check a choice on the models linearised at every pose of the path.

    A decentralised PD law, tuned at the path's mean diagonal inertia for ``bandwidth`` rad/s and
    ``damping``, stands for the fixed-gain (linear) controller; at each pose the closed loop
    ``M(q) δq̈ + Kd δq̇ + (Kp + ∂g/∂q) δq = 0`` keeps the full inertia (coupling included). A
    linear choice passes when the smallest damping stays ≥ ``min_damping`` and the natural
    frequencies spread by at most ``max_spread``. Computed torque cancels ``M(q)`` and the
    gravity, so its linearised loop has the design poles at every pose; sliding-mode and
    adaptive laws are judged on that loop too (their robust terms act on the mismatch), and the
    fixed-gain figures are reported for comparison.
    """
    q = np.asarray(q, dtype=float)
    M = robot.inertia(q)
    Jbar = np.mean(np.einsum("tii->ti", M), axis=0)
    Kp, Kd = np.diag(Jbar * bandwidth**2), np.diag(2 * damping * bandwidth * Jbar)
    Kg = _gravity_stiffness(robot, q)
    lam = _closed_loop_poles(M, Kp[None] + Kg, np.broadcast_to(Kd, M.shape))
    wn = np.abs(lam)
    zeta = np.where(wn > 0, -lam.real / np.where(wn > 0, wn, 1.0), 1.0)
    metrics = {"fixed_gain_min_damping": float(zeta.min()),
               "fixed_gain_wn_spread": float(wn.max() / max(wn.min(), 1e-300)),
               "fixed_gain_stable": bool(np.all(lam.real < 0))}
    if choice.family == "linear":
        ok = (metrics["fixed_gain_stable"] and metrics["fixed_gain_min_damping"] >= min_damping
              and metrics["fixed_gain_wn_spread"] <= max_spread)
        how = "fixed-gain PD on the linearised models along the path"
    else:
        eye = np.broadcast_to(np.eye(robot.n), M.shape)
        ct_lam = _closed_loop_poles(eye, np.broadcast_to(np.diag(np.full(robot.n, bandwidth**2)),
                                                         M.shape),
                                    np.broadcast_to(2 * damping * bandwidth * np.eye(robot.n),
                                                    M.shape))
        ct_zeta = -ct_lam.real / np.abs(ct_lam)
        metrics["inverse_dynamics_min_damping"] = float(ct_zeta.min())
        ok = bool(np.all(ct_lam.real < 0)) and float(ct_zeta.min()) >= min_damping
        how = "inverse-dynamics loop (linearised, exact cancellation) along the path"
    return Verification(bool(ok), how, metrics)


def verify_control(
    robot: Robot, q: np.ndarray, choice: ControlChoice, *,
    verifier: Verifier | Callable[..., Verification] | None = None,
) -> Verification:
    """Verify ``choice`` on the path with ``verifier`` (default :func:`linearised_verifier`).

    :func:`robustctl.path_simulation.simulation_verifier` (the chapter-5 nonlinear simulation,
    seconds per path instead of milliseconds) plugs in with the same
    ``(robot, q, choice) -> Verification`` signature; bind its options with
    :func:`functools.partial`.
    """
    check = linearised_verifier if verifier is None else verifier
    result = check(robot, np.asarray(q, dtype=float), choice)
    if not isinstance(result, Verification):
        raise InvalidOptionError(f"verifier must return a Verification, got "
                                 f"{type(result).__name__}")
    return result
