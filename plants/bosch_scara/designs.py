"""The designs of the Bosch SCARA study, as plain functions, and :class:`Designs`, their cache.

The report sections compute their figures and tables from these; none holds a design another
section needs.

- H∞ (thesis §4.6.1–4.6.2): :func:`~robustctl_plants.bosch_scara.problems.mixsyn_design` and
  :func:`~robustctl_plants.bosch_scara.problems.robust_hinf_design`, used as they are.
- μ (§4.6.3): :func:`mu_controller` (D-K iteration) → :class:`MuDesign`; :func:`perturbed_family`
  closes a controller's loop over the δ grid.
- LPV (§4.6.6): :data:`LPV_WEIGHTS`, :func:`lpv_generalized_plant` of a joint model,
  :func:`lpv_joint` at a parameter point, :func:`lpv_box_plants` on a shrunk box and the
  parameter trajectory :func:`lpv_spiral`.
- Reduced (§4.6.5): :func:`scan_orders` (Hankel-norm orders until the RP peak is within
  :data:`RP_TOLERANCE` of the full controller's) and :func:`thesis_reduced_controller`, the
  order-4 controller the thesis prints.

:class:`Designs` computes each of the costly designs once per instance; the report creates one
per build (``Report(..., context=...)``) and hands it to the sections, which make their own when
run alone.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeVar

import control as ct
import numpy as np

from robustctl.dk import DKResult, musyn
from robustctl.hinf import performance_weight
from robustctl.lft import lft_lower
from robustctl.metrics import LoopMetrics, StepMetrics, loop_metrics, step_metrics
from robustctl.mu import RobustAnalysis, mussv, robust_analysis
from robustctl.reduction import Reduction, hankel_norm_approx, hankel_singular_values
from robustctl.selection import Task, circle_points
from robustctl.stability import pole_stability, stability
from robustctl_plants.bosch_scara import joint_model, lpv_joint_model
from robustctl_plants.bosch_scara.problems import (
    ClosedLoops,
    Design,
    RobustProblem,
    closed_loops,
    mixsyn_design,
    robust_hinf_design,
    robust_problem,
)

if TYPE_CHECKING:
    from robustctl.lpv import PolytopicSystem

__all__ = [
    "DGK_MAX_ITER",
    "JM_CASES",
    "JM_CORRECTED",
    "JM_PRINTED",
    "LPV_WEIGHTS",
    "RP_TOLERANCE",
    "SELECTION_CYLINDERS",
    "SELECTION_LINE",
    "Candidate",
    "DGKDesign",
    "Designs",
    "MuDesign",
    "closed_loop_stable",
    "closed_loop_verdict",
    "degradation_options",
    "dgk_controller",
    "jm_settings",
    "line_task",
    "lpv_box_plants",
    "lpv_frozen_optima",
    "lpv_generalized_plant",
    "lpv_joint",
    "lpv_quadratic_gammas",
    "lpv_spiral",
    "mu_controller",
    "mu_options",
    "perturbed_family",
    "robot_core_grids",
    "robust_hinf_mu_grids",
    "rp_peak",
    "scan_orders",
    "selection_options",
    "thesis_reduced_controller",
    "two_circles_task",
]

T = TypeVar("T")


@dataclass(frozen=True)
class MuDesign:
    """The μ controller with its D-K record and its analysis on the true plant.

    Attributes
    ----------
    problem : RobustProblem
        The generalized plant (the true plant: its integrator is not shifted).
    dk : DKResult
        The D-K iteration.
    K : control.StateSpace
        The μ controller, ``u = K (r − θ_L)``.
    analysis : RobustAnalysis
        RS/NP/RP (mixed μ) of ``F_l(P, K)`` on ``omega``.
    loops : ClosedLoops
        T, S, KS, S·G_d on the nominal true plant.
    loop : LoopMetrics
    reference, disturbance : StepMetrics
    t : ndarray
        Time grid of the step responses [s].
    omega : ndarray
        Frequency grid of the D-K iteration and the analysis [rad/s].
    seconds : float
        Wall time of the D-K iteration [s].
    """

    problem: RobustProblem
    dk: DKResult
    K: ct.StateSpace
    analysis: RobustAnalysis
    loops: ClosedLoops
    loop: LoopMetrics
    reference: StepMetrics
    disturbance: StepMetrics
    t: np.ndarray
    omega: np.ndarray
    seconds: float


def _mu_grid(quick: bool) -> np.ndarray:
    # 10 mrad/s to 10 krad/s: μ is flat below (the integrating weight dominates) and above the
    # 1.8 krad/s current-loop pole. A 1 mrad/s lower edge works too, but there the automatic
    # D-scale orders swing between iterations: peak μ_RP 1.27 against 1.08 on this grid (measured)
    return np.logspace(-2, 4, 40 if quick else 90)


def mu_options(quick: bool) -> dict:
    """The ``musyn`` options of the §4.6.3 μ controller: ``omega``, ``max_iter``, ``method``.

    Complex D-K (``method="dk"``) on 40 frequencies with at most 4 D-K steps (``quick``) or on
    90 with at most 10. :func:`mu_controller` and ``reports/mu_synthesis.py`` both call
    ``musyn(robust_problem(1).generalized, **mu_options(quick))``.

    Examples
    --------
    >>> opts = mu_options(True)
    >>> opts["omega"].size, opts["max_iter"], opts["method"]
    (40, 4, 'dk')
    """
    return {"omega": _mu_grid(quick), "max_iter": 4 if quick else 10, "method": "dk"}


def mu_controller(*, quick: bool = False, verbose: bool = False) -> MuDesign:
    """The joint-1 μ controller of thesis §4.6.3, by D-K iteration on :func:`robust_problem`.

    ``quick=True``: 40 frequencies and at most 4 D-K steps; otherwise 90 and 10. Each call
    iterates afresh; :meth:`Designs.mu` keeps the result.

    Examples
    --------
    >>> d = mu_controller(quick=True)
    >>> d.dk.best.peak_mu_upper < d.dk.iterations[0].peak_mu_upper
    True
    """
    prob = robust_problem(1)
    options = mu_options(quick)
    omega = options["omega"]
    t0 = time.perf_counter()
    dk = musyn(prob.generalized, **options, verbose=verbose)
    seconds = time.perf_counter() - t0
    analysis = robust_analysis(prob.generalized.close(dk.K), omega=omega,
                               uncertain=prob.uncertain)
    plant = prob.uncertain.nominal
    loops = closed_loops(plant, dk.K)
    loop = loop_metrics(plant[0, 0], dk.K)
    t = _step_time_grid(loop, quick)
    return MuDesign(
        prob,
        dk,
        dk.K,
        analysis,
        loops,
        loop,
        step_metrics(loops.T, t=t),
        step_metrics(loops.SGd, t=t),
        t,
        omega,
        seconds,
    )


@dataclass(frozen=True)
class DGKDesign:
    """The joint-1 μ controller by D,G-K iteration (mixed-μ synthesis, ``musyn(method="dgk")``).

    Attributes
    ----------
    dk : DKResult
        The D,G-K iteration; ``dk.K`` is its best controller, ``dk.analysis`` its RS/NP/RP.
    omega : ndarray
        Frequency grid of the iteration and the analysis [rad/s].
    seconds : float
        Wall time of the iteration [s].
    """

    dk: DKResult
    omega: np.ndarray
    seconds: float


#: K steps of the D,G-K design (each costs 20–60 s on the 90-point grid: it is not run quick)
DGK_MAX_ITER = 3


def dgk_controller(
    *,
    overrides: Mapping[str, float] | None = None,
    omega: np.ndarray | None = None,
    max_iter: int = DGK_MAX_ITER,
    verbose: bool = False,
) -> DGKDesign:
    """The joint-1 μ controller by D,G-K iteration on :func:`robust_problem` (full grid default).

    Same problem, start and grid as :func:`mu_controller` (full mode), but the K steps see the
    mixed-μ D,G-scaled bound instead of the complex one (:mod:`robustctl.dk.gscaling`).
    """
    prob = robust_problem(1, overrides=overrides)
    omega = _mu_grid(False) if omega is None else omega
    t0 = time.perf_counter()
    dk = musyn(prob.generalized, omega=omega, max_iter=max_iter, method="dgk", verbose=verbose)
    return DGKDesign(dk, omega, time.perf_counter() - t0)


def _step_time_grid(loop: LoopMetrics, quick: bool) -> np.ndarray:
    wc = loop.wc if np.isfinite(loop.wc) and loop.wc > 0 else 1.0
    return np.linspace(0.0, 40.0 / wc, 1001 if quick else 4001)


def perturbed_family(K: ct.StateSpace, problem: RobustProblem, points: int, t: np.ndarray):
    """Closed loops and reference-step metrics of ``K`` on the δ grid (``points`` per parameter)."""
    members = []
    for values, G in problem.uncertain.grid(points):
        loops = closed_loops(G, K)
        members.append(
            {
                "values": values,
                "loops": loops,
                "stable": stability(loops.T).stable,  # the whole loop's states
                "ref": step_metrics(loops.T, t=t),
            }
        )
    return members


#: thesis §4.6.6 weights (M is "not given" in the thesis; 1.5 as in §4.6.1, S&P Example 2.11)
LPV_WEIGHTS = {"M": 1.5, "wc": 10.0, "A": 1e-4, "Wu": 1.0}


def lpv_generalized_plant(G: ct.StateSpace) -> ct.StateSpace:
    """Inputs ``(r, τ_LD, u)``, outputs ``(Wp (r − θ_L), Wu u, r − θ_L)`` for a joint model ``G``.

    The LPV problem of thesis §4.6.6, ``min ‖[Wp S; Wu K S]‖`` (Eq. 135) with
    :data:`LPV_WEIGHTS`. States ``(x_G, x_Wp)`` in that order, so vertex plants share one basis.
    """
    A, B, C = (np.asarray(x, dtype=float) for x in (G.A, G.B, G.C))
    Wp = ct.tf2ss(performance_weight(LPV_WEIGHTS["M"], LPV_WEIGHTS["wc"], LPV_WEIGHTS["A"]))
    ap, bp, cp, dp = (np.asarray(x, dtype=float) for x in (Wp.A, Wp.B, Wp.C, Wp.D))
    n, nw = A.shape[0], ap.shape[0]
    Bu, Bd = B[:, :1], B[:, 1:2]
    AA = np.block([[A, np.zeros((n, nw))], [-bp @ C, ap]])
    BB = np.block([[np.zeros((n, 1)), Bd, Bu], [bp, np.zeros((nw, 2))]])
    CC = np.block([[-dp @ C, cp], [np.zeros((1, n + nw))], [-C, np.zeros((1, nw))]])
    DD = np.array([[dp[0, 0], 0.0, 0.0], [0.0, 0.0, LPV_WEIGHTS["Wu"]], [1.0, 0.0, 0.0]])
    return ct.ss(AA, BB, CC, DD)


def lpv_joint(q) -> ct.StateSpace:
    """The joint-1 model at ``q = (p1, p2) = (1/J_L, F_vL/J_L)``."""
    return joint_model(1, JL=1 / q[0], FvL=q[1] / q[0])


def lpv_box_plants(scale: float) -> tuple[PolytopicSystem, PolytopicSystem]:
    """(plant, generalized plant) polytopes on the box shrunk by ``scale`` about its centre.

    ``scale = 1`` is the full box of :func:`~robustctl_plants.bosch_scara.lpv_joint_model`; the
    vertex
    plants are :func:`lpv_joint` at the shrunk box's corners.
    """
    from robustctl.lpv import PolytopicSystem  # imports cvxpy: only when an LPV plant is asked for

    full = lpv_joint_model(1)
    c, h = full.centre, full.halfwidth
    plant = PolytopicSystem.from_box(lpv_joint, c - scale * h, c + scale * h, full.names)
    gen = PolytopicSystem([lpv_generalized_plant(v) for v in plant.vertices], plant.params,
                          plant.names)
    return plant, gen


def lpv_quadratic_gammas(overrides: Mapping[str, float] | None = None) -> dict[str, float]:
    """Quadratic LPV γ* of the §4.6.6 problem over the full parameter box and at its centre.

    The generalized plants are :func:`lpv_generalized_plant` of the vertices of
    :func:`~robustctl_plants.bosch_scara.lpv_joint_model` (``overrides``: fixed joint-model numbers
    replaced) and of the frozen plant at the box centre; γ* by
    :func:`robustctl.lpv.lpv_gamma_opt` (one measurement, one control).
    """
    from robustctl.lpv import PolytopicSystem, lpv_gamma_opt  # cvxpy: only when asked for

    full = lpv_joint_model(1, overrides=overrides)
    gen = PolytopicSystem([lpv_generalized_plant(v) for v in full.vertices], full.params,
                          full.names)
    c = full.centre
    centre_plant = joint_model(1, JL=1 / c[0], FvL=c[1] / c[0], overrides=overrides)
    centre = PolytopicSystem([lpv_generalized_plant(centre_plant)], [c], full.names)
    return {"gamma_opt_full_box": lpv_gamma_opt(gen, 1, 1),
            "gamma_opt_centre": lpv_gamma_opt(centre, 1, 1)}


def lpv_frozen_optima(points: int = 5) -> dict:
    """hinfsyn's γ on a ``points × points`` grid of the full box, and the worst of them.

    No scheduled controller, whatever its Lyapunov function, does better than the worst frozen
    H∞ optimum over its box: the lower bound the LPV designs are measured against. Returns
    ``worst``, its parameter ``at`` and the number of ``points``.
    """
    from robustctl.hinf import hinfsyn

    full = lpv_joint_model(1)
    lo, hi = full.lower, full.upper
    pts = [(float(a), float(b)) for a in np.linspace(lo[0], hi[0], points)
           for b in np.linspace(lo[1], hi[1], points)]
    gams = [float(hinfsyn(lpv_generalized_plant(lpv_joint(p)), 1, 1).gamma) for p in pts]
    k = int(np.argmax(gams))
    return {"worst": gams[k], "at": list(pts[k]), "points": len(pts)}


def lpv_spiral(centre, halfwidth) -> Callable[[float], np.ndarray]:
    """Thesis Eq. 137: ``p(t) = c + h ⊙ e^(−4t) (cos 100t, sin 100t)``."""
    c, h = np.asarray(centre, dtype=float), np.asarray(halfwidth, dtype=float)
    return lambda t: c + h * np.exp(-4 * t) * np.array([np.cos(100 * t), np.sin(100 * t)])


def thesis_reduced_controller() -> ct.StateSpace:
    """The 4th-order reduced μ controller printed in thesis §4.6.5 (Ak, Bk, Ck, Dk)."""
    Ak = 1e7 * np.array(
        [
            [-1.10885243042, -0.20413296615, -0.00661216668, 0.00001181105],
            [0.0, -0.01072683827, -0.00000616026, 0.00000087279],
            [0.0, 0.0, -0.00008493253, 0.00000009118],
            [0.0, 0.0, 0.0, -0.00000000012],
        ]
    )
    Bk = 1e3 * np.array(
        [[2.523918720864480], [0.173155981648059], [0.016190561288115], [-0.000084889826165]]
    )
    Ck = 1e3 * np.array([[2.51310707644, -0.29103575422, -0.00129673347, -0.00008032023]])
    return ct.ss(Ak, Bk, Ck, [[0.00567015468]])


def robot_core_grids(quick: bool) -> dict[str, int]:
    """Sample and grid sizes of the robot-core analyses (thesis chapters 2–3).

    ``workspace_samples`` random joint samples per workspace (Figs. 2.4–2.5), ``map_points`` per
    axis of the manipulability and inertia maps (Figs. 2.6–2.7, 3.10–3.13), ``line_points`` on
    the θ2 line of the Bosch SCARA inertia and ``manipulability_samples`` random PUMA 560 poses.
    The robot_core section and ``reports/robot_core.py`` both take their sizes from here.
    """
    if quick:
        return {"workspace_samples": 3000, "map_points": 41, "line_points": 61,
                "manipulability_samples": 2000}
    return {"workspace_samples": 30000, "map_points": 121, "line_points": 181,
            "manipulability_samples": 20000}


def degradation_options(omega: np.ndarray, quick: bool) -> dict:
    """``worst_case_gain_curve`` options of the H∞ vs μ comparison (thesis Fig. 4.38).

    Every third frequency of the μ design's grid ``omega`` and 5 uncertainty levels (``quick``),
    or the whole grid and 12 levels. The hinf_vs_mu section and ``reports/hinf_vs_mu.py`` both
    use them.
    """
    return {"omega": omega[::3] if quick else omega, "n_levels": 5 if quick else 12}


#: Motor inertia Jm1 of thesis Table A.1 as printed, and the suspected misprint
#: (docs/models/bosch_scara.md §Corrections) [kg m²]
JM_PRINTED, JM_CORRECTED = 1.075e-2, 1.075e-4
#: case id -> overrides of the joint-1 model (``None``: the default model, printed Jm1)
JM_CASES = {"printed": None, "suspected": {"Jm": JM_CORRECTED}}


def jm_settings(quick: bool) -> dict:
    """Grids of the Jm1 sensitivity check (jm_sensitivity section, reports/jm_sensitivity.py).

    ``mu_omega``: frequencies of the μ-analysis of the §4.6.2 H∞ design; ``dk_omega`` and
    ``dk_max_iter``: the short D-K iteration (on the μ-synthesis section's span, which reaches
    the 1.8 krad/s current-loop pole); ``dk_recheck``: re-analyse its best controller on the
    union of both grids (full mode).
    """
    return {
        "mu_omega": np.logspace(-2, 3, 80 if quick else 400),
        "dk_omega": np.logspace(-2, 4, 30 if quick else 60),
        "dk_max_iter": 1 if quick else 4,
        "dk_recheck": not quick,
    }


def robust_hinf_mu_grids(quick: bool) -> dict:
    """Grids of the μ-analysis of the §4.6.2 H∞ design (thesis Figs. 4.19, 4.20, 4.38).

    ``omega``: frequencies of the RS/NP/RP bounds (150 quick, 500 full, 10 mrad/s to 1 krad/s);
    ``omega_wc`` and ``n_levels``: frequencies and uncertainty levels of the worst-case gain
    curve. The robust_hinf_mu section and ``reports/robust_hinf_mu.py`` both use them.
    """
    return {"omega": np.logspace(-2, 3, 150 if quick else 500),
            "omega_wc": np.logspace(-2, 3, 60 if quick else 150),
            "n_levels": 7 if quick else 13}


#: Order-reduction criterion of §4.6.5 in this study: the reduced loop's robust-performance peak
#: may exceed the full-order one's by at most 2 %
RP_TOLERANCE = 0.02


@dataclass(frozen=True)
class Candidate:
    """One reduced order tried: its reduction, closed-loop stability and RP peak."""

    order: int
    reduction: Reduction
    stable: bool
    rp_peak: float

    def record(self) -> dict:
        r = self.reduction
        return {
            "order": self.order,
            "stable": self.stable,
            "rp_peak_upper": self.rp_peak,
            "error_hinf": r.error_hinf,
            "error_lower_bound": r.error_lower_bound,
            "error_upper_bound": r.error_upper_bound,
        }


def closed_loop_verdict(P: ct.StateSpace, K: ct.StateSpace):
    """Internal stability of ``F_l(P, K)``: every closed-loop pole left of the axis by more than
    its rounding band (:mod:`robustctl.stability`); a marginal loop is not accepted."""
    return pole_stability(lft_lower(P, K).A)


def closed_loop_stable(P: ct.StateSpace, K: ct.StateSpace) -> bool:
    """:func:`closed_loop_verdict`'s ``stable``."""
    return closed_loop_verdict(P, K).stable


def rp_peak(problem: RobustProblem, K: ct.StateSpace, omega: np.ndarray) -> float:
    """Peak over ``omega`` of the mixed-μ upper bound of ``F_l(P, K)`` for ``diag(Δ, Δp)``."""
    return float(mussv(lft_lower(problem.P, K), problem.generalized.rp_blocks, omega).peak_upper)


def scan_orders(
    problem: RobustProblem,
    K: ct.StateSpace,
    omega: np.ndarray,
    rp_full: float,
    *,
    log: Callable[[str], None] | None = None,
) -> list[Candidate]:
    """Hankel-norm approximations of increasing order until one passes the RP criterion.

    Returns every candidate tried; the last one passes (stable and ``rp_peak <= (1 + 2 %)
    rp_full``, :data:`RP_TOLERANCE`) unless none of the orders below the full one does.
    ``log`` receives one line per order tried (default: silent).
    """
    n_unstable = int(np.count_nonzero(np.isinf(hankel_singular_values(K))))
    out = []
    for order in range(max(n_unstable, 1), K.nstates):
        red = hankel_norm_approx(K, order)
        verdict = closed_loop_verdict(problem.P, red.reduced)
        stable = verdict.stable
        peak = rp_peak(problem, red.reduced, omega) if stable else float("inf")
        out.append(Candidate(order, red, stable, peak))
        if log is not None:
            log(f"order {order}: closed loop {verdict.describe()}; "
                f"RP peak {peak:.5g} (full {rp_full:.5g})")
        if stable and peak <= (1 + RP_TOLERANCE) * rp_full:
            break
    return out


#: §6.3.1: cylinders of radius 0.10 m centred here; the tool circles them at radius 0.20 m
SELECTION_CYLINDERS = ((-0.25, 0.25, -0.5), (-0.25, 0.25, 0.0))
#: §6.3.2: start and end positions of the line [m]
SELECTION_LINE = ((0.4064, 0.5, 0.3303), (0.8032, 0.5, 0.3302))


def two_circles_task(points: int) -> Task:
    """§6.3.1: the lower circle, a vertical line up, the upper circle (``points`` per circle)."""
    lower = circle_points(SELECTION_CYLINDERS[0], 0.2, points)
    upper = circle_points(SELECTION_CYLINDERS[1], 0.2, points)
    rise = np.linspace(lower[-1], upper[0], max(3, points // 3))[1:-1]
    return Task("two_circles", np.vstack([lower, rise, upper]), space="cartesian",
                duration=10.0)


def line_task(samples: int) -> Task:
    """§6.3.2: the two poses, joined in joint space."""
    return Task("line", np.array(SELECTION_LINE), space="joint", duration=5.0, samples=samples)


def selection_options(quick: bool) -> dict:
    """Sizes of the chapter-6 selection (the selection section and ``reports/selection.py``).

    ``scales``, ``base_offsets``: the D-H ranges of :func:`robustctl.dh_candidates` (§6.1.1);
    ``circle_points`` per circle of :func:`two_circles_task`; ``line_samples`` of
    :func:`line_task`; ``simulation_points`` of the simulated control check (quick reports
    simulate the line task only); ``workspace_samples`` of the line task's workspace figure.
    """
    if quick:
        return {"scales": (2.0,), "base_offsets": (0.0, -0.5), "circle_points": 12,
                "line_samples": 30, "simulation_points": 101, "workspace_samples": 2000}
    return {"scales": (1.0, 1.5, 2.0), "base_offsets": (0.0, -0.5), "circle_points": 40,
            "line_samples": 100, "simulation_points": 401, "workspace_samples": 10000}


def _overrides_key(overrides: Mapping[str, float] | None) -> Hashable:
    return None if overrides is None else tuple(sorted(overrides.items()))


class Designs:
    """The study's designs, each computed once per instance (one instance per report build).

    A method's result is kept under its name and the arguments that change the design
    (``quick``, the design number, ``overrides``), never under ``verbose``. The objects returned
    are shared: callers must not mutate them.

    Examples
    --------
    >>> designs = Designs()
    >>> designs.mixsyn(1) is designs.mixsyn(1)
    True
    >>> designs.mixsyn(1) is Designs().mixsyn(1)  # another build computes its own
    False
    """

    def __init__(self) -> None:
        self._kept: dict[Hashable, object] = {}

    def _once(self, key: Hashable, compute: Callable[[], T]) -> T:
        if key not in self._kept:
            self._kept[key] = compute()
        return self._kept[key]  # type: ignore[return-value]

    def mixsyn(self, design: int, *, overrides: Mapping[str, float] | None = None) -> Design:
        """Thesis §4.6.1 design 1 or 2
        (:func:`~robustctl_plants.bosch_scara.problems.mixsyn_design`)."""
        key = ("mixsyn", design, _overrides_key(overrides))
        return self._once(key, lambda: mixsyn_design(design, overrides=overrides))

    def robust_hinf(self, *, overrides: Mapping[str, float] | None = None) -> Design:
        """The thesis's unscaled §4.6.2 H∞ design of joint 1
        (:func:`~robustctl_plants.bosch_scara.problems.robust_hinf_design`)."""
        key = ("robust_hinf", _overrides_key(overrides))
        return self._once(key, lambda: robust_hinf_design(1, overrides=overrides))

    def dgk(self, *, overrides: Mapping[str, float] | None = None) -> DGKDesign:
        """The D,G-K μ controller (:func:`dgk_controller`, full grid)."""
        key = ("dgk", _overrides_key(overrides))
        return self._once(key, lambda: dgk_controller(overrides=overrides))

    def mu(self, *, quick: bool, verbose: bool = False) -> MuDesign:
        """The §4.6.3 μ controller (:func:`mu_controller`); ``verbose`` only for the first call."""
        return self._once(("mu", bool(quick)), lambda: mu_controller(quick=quick, verbose=verbose))

    def designed_mu(self, *, quick: bool) -> MuDesign | None:
        """The μ controller if this instance has designed it already, else None (no D-K run)."""
        return self._kept.get(("mu", bool(quick)))  # type: ignore[return-value]
