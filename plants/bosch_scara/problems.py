"""H-infinity problems of the Bosch SCARA study (thesis §4.6.1–4.6.2; docs/models/weights.md).

* :func:`mixsyn_problem` — S/KS mixed sensitivity on the nominal joint model ``u -> θ_L`` with
  ``wP1`` (design 1) or ``wP2`` (design 2) and ``wu = 1``.
* :func:`robust_problem` — the generalized plant of thesis Fig. 4.17 with the uncertainty
  channels of :func:`~robustctl_plants.bosch_scara.model.uncertain_joint_model`: inputs
  ``(u_Δ, r, d, u)``, outputs ``(y_Δ, e_p, e_u, y)``, ``e_p = Wp (r - θ_L)``, ``e_u = Wu u``,
  ``y = r - θ_L`` (one-degree-of-freedom controller ``u = K y``), ``d = τ_LD`` [N m].
* :func:`mixsyn_design`, :func:`robust_hinf_design` — the controllers, analysed on the true plant.

The joint model has a pole at ``s = 0`` (θ_L integrates θ̇_L). In the S/KS set-up the only
exogenous input is the reference, which does not excite that pole, so ``P21`` has an invariant
zero at 0 and assumption A4 fails (SLICOT: "A − jωI B1; C2 D21 had not full row rank"). The
expert remedy used here: design on a model whose integrator pole is moved to ``-ε``
(:func:`shift_integrators`, a rank-one modal shift that leaves every other pole and the
eigenvectors unchanged), with ε = 1e-4 rad/s by default, ten times below the weight's
low-frequency corner ``ωB A = 1e-3`` rad/s, so ``wP`` still sees an integrating plant. In the
robust problem the disturbance ``d = τ_LD`` drives the integrator, and A1–A4 hold as formulated:
no shift is needed (``integrator_shift=None``). Every controller is analysed on the true plant.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg as sla

from robustctl.errors import DimensionError
from robustctl.hinf import HinfResult, augw, hinfsyn, performance_weight
from robustctl.hinf.assumptions import check_assumptions
from robustctl.metrics import LoopMetrics, StepMetrics, loop_metrics, step_metrics
from robustctl.plant import GeneralizedPlant
from robustctl.uncertain import BlockStructure, UncertainSystem

from .model import joint_model, uncertain_joint_model

__all__ = [
    "CONSTANT_D_BACKOFF",
    "DEFAULT_SHIFT",
    "HINF_RTOL",
    "ClosedLoops",
    "Design",
    "MixsynProblem",
    "RobustProblem",
    "best_constant_scaling",
    "closed_loops",
    "delta_grid_points",
    "design_gamma",
    "mixsyn_design",
    "mixsyn_problem",
    "mixsyn_weight",
    "robust_hinf_design",
    "robust_problem",
    "robust_weights",
    "shift_integrators",
]

DEFAULT_SHIFT = 1e-4  # rad/s; the weight's low-frequency corner is ωB·A = 1e-3 rad/s
M_S, OMEGA_B, A_S = 1.5, 10.0, 1e-4  # thesis §4.6.1 (S&P Example 2.11 values)
WU_ROBUST = 1e-2  # thesis §4.6.2
#: γ tolerance of the study's H∞ syntheses (``hinfsyn(..., rtol=HINF_RTOL)``)
HINF_RTOL = 1e-4
#: The constant D-scaling design's γ lies this far above the optimum (:func:`design_gamma`)
CONSTANT_D_BACKOFF = 1e-2


def delta_grid_points(quick: bool) -> int:
    """Grid points per uncertain parameter of the perturbed families (3 quick, 5 full).

    The δ grids of thesis Figs. 4.15 and 4.21–4.23 (``UncertainSystem.grid(points)``): the
    report sections and the design scripts of ``reports/`` both take the size from here.
    """
    return 3 if quick else 5


def mixsyn_weight(design: int) -> ct.TransferFunction:
    """``wP1`` (design 1) or ``wP2`` (design 2) of thesis §4.6.1 (docs/models/weights.md)."""
    if design not in (1, 2):
        raise DimensionError(f"design must be 1 (wP1) or 2 (wP2), got {design!r}")
    return performance_weight(M_S, OMEGA_B, A_S, n=design)


def robust_weights() -> tuple[ct.TransferFunction, float]:
    """``Wp = 0.95 (s² + 1.8 s + 10)/(s² + 8 s + 0.01)`` and ``Wu = 1e-2`` (thesis §4.6.2)."""
    return ct.tf([0.95, 0.95 * 1.8, 0.95 * 10.0], [1.0, 8.0, 0.01]), WU_ROBUST


def shift_integrators(sys: ct.StateSpace, eps: float) -> tuple[ct.StateSpace, int]:
    """Move every simple pole at ``s = 0`` of ``sys`` to ``-eps``; return it and the count.

    With right/left eigenvectors ``v``, ``w`` (``wᵀv = 1``) of the eigenvalue 0,
    ``A - eps v wᵀ`` has ``-eps`` in its place and the same other eigenvalues and eigenvectors.
    """
    if not eps > 0:
        raise DimensionError(f"integrator_shift must be > 0, got {eps!r}")
    A = np.asarray(sys.A, dtype=float)
    lam, W, V = sla.eig(A, left=True, right=True)
    scale = max(1.0, float(np.linalg.norm(A, 1)))
    zero = np.flatnonzero(np.abs(lam) <= 1e-10 * scale)
    if zero.size > 1:
        raise DimensionError(f"{zero.size} poles at s = 0: a multiple integrator needs a Jordan-"
                             "aware shift; shift the model's states explicitly instead")
    shifted = A.copy()
    for k in zero:
        v, w = V[:, k].real, W[:, k].real
        shifted -= eps * np.outer(v, w) / float(w @ v)
    out = ct.ss(shifted, sys.B, sys.C, sys.D, inputs=sys.input_labels,
                outputs=sys.output_labels)
    return out, int(zero.size)


@dataclass(frozen=True)
class MixsynProblem:
    """The S/KS problem of one §4.6.1 design.

    ``generalized`` is ``augw(G_design, wP, 1)`` (inputs ``(r, u)``, outputs ``(e_p, e_u, v)``,
    one measurement and one control); ``G_true`` is the unshifted control channel ``u -> θ_L``.
    """

    generalized: GeneralizedPlant
    G_design: ct.StateSpace
    G_true: ct.StateSpace
    plant: ct.StateSpace  # inputs (u, τ_LD), output θ_L: the true joint model
    weight: ct.TransferFunction
    integrator_shift: float | None
    note: str

    @property
    def P(self) -> ct.StateSpace:
        return self.generalized.P


def _shift_note(count: int, eps: float | None, why: str) -> str:
    if not count or eps is None:
        return "no integrator shift: " + why
    return (f"design model: plant integrator (pole at s = 0) moved to s = -{eps:g} rad/s by a "
            f"modal shift ({why}); the controller is analysed on the true plant")


def mixsyn_problem(design: int, *, joint: int = 1, integrator_shift: float = DEFAULT_SHIFT,
                   overrides: Mapping[str, float] | None = None) -> MixsynProblem:
    """Generalized plant of §4.6.1 design 1 (``wP1``) or 2 (``wP2``), with ``wu = 1``.

    ``overrides`` replaces fixed joint-model numbers (e.g. ``{"Jm": 1.075e-4}``; see
    :func:`~robustctl_plants.bosch_scara.parameters.parameters`); default: the tables.

    Examples
    --------
    >>> prob = mixsyn_problem(1)
    >>> prob.P.ninputs, prob.P.noutputs, prob.generalized.nmeas, prob.integrator_shift
    (2, 3, 1, 0.0001)
    """
    weight = mixsyn_weight(design)
    plant = joint_model(joint, overrides=overrides)
    G_true = plant[0, 0]
    G_design, count = shift_integrators(G_true, integrator_shift)
    P = augw(G_design, weight, 1.0)
    note = _shift_note(count, integrator_shift, "the S/KS problem violates A4 at s = 0 otherwise")
    gp = GeneralizedPlant(P, nmeas=1, ncon=1, name=f"S/KS design {design}")
    return MixsynProblem(gp, G_design, G_true, plant, weight, integrator_shift, note)


@dataclass(frozen=True)
class RobustProblem:
    """The §4.6.2 generalized plant with its uncertainty structure (for H-inf, μ and D-K).

    Attributes
    ----------
    generalized : GeneralizedPlant
        Inputs ``(u_Δ (2), r, d, u)``, outputs ``(y_Δ (2), e_p, e_u, y)``; its blocks are the
        uncertainty blocks (``δ_J``, ``δ_F``: real scalars) in the order of ``u_Δ``, one
        measurement ``y`` and one control ``u``; performance shape ``(n_w, n_z) = (2, 2)``:
        ``w = (r, d)``, ``z = (e_p, e_u)``. ``P``, ``blocks``, ``nmeas``, ``ncon`` and
        ``perf_shape`` read through to it.
    uncertain : UncertainSystem
        The uncertain joint model the Δ channels come from.
    Wp, Wu
        The weights.
    integrator_shift : float or None
        ε when the design model's integrator was shifted, else ``None``.
    note : str
        How the plant integrator was handled.
    """

    generalized: GeneralizedPlant
    uncertain: UncertainSystem
    Wp: ct.TransferFunction
    Wu: float
    integrator_shift: float | None
    note: str

    @property
    def P(self) -> ct.StateSpace:
        return self.generalized.P

    @property
    def blocks(self) -> BlockStructure:
        return self.generalized.blocks

    @property
    def nmeas(self) -> int:
        return self.generalized.nmeas

    @property
    def ncon(self) -> int:
        return self.generalized.ncon

    @property
    def perf_shape(self) -> tuple[int, int]:
        return self.generalized.perf_shape

    @property
    def names(self) -> tuple[str, ...]:
        """The blocks' names, e.g. ``("JL1", "FvL1")``."""
        return self.uncertain.names


def _columns(X: np.ndarray, cols: list[int | None]) -> np.ndarray:
    """The columns ``cols`` of ``X`` (``None``: a zero column)."""
    return np.column_stack([X[:, c] if c is not None else np.zeros(X.shape[0]) for c in cols])


def _fig_4_17(M: ct.StateSpace, nd: int, Wp: ct.StateSpace, Wu: float) -> ct.StateSpace:
    """Assemble Fig. 4.17 from M (inputs (u_Δ, u, τ), outputs (y_Δ, θ)) and the weights."""
    Am, Bm, Cm, Dm = (np.asarray(x, float) for x in (M.A, M.B, M.C, M.D))
    Aw, Bw, Cw, Dw = (np.asarray(x, float) for x in (Wp.A, Wp.B, Wp.C, Wp.D))
    n, nw = Am.shape[0], Aw.shape[0]
    # columns of M's input matrix, reordered to P's inputs (u_Δ, r, d, u); r does not enter M
    cols = [*range(nd), None, nd + 1, nd]
    Bp, Dp = _columns(Bm, cols), _columns(Dm, cols)
    r_col = np.zeros(nd + 3)
    r_col[nd] = 1.0
    C_th, D_th = Cm[nd:], Dp[nd:]  # θ_L row
    err_C = -C_th  # error r - θ as a function of (x_M) and inputs
    err_D = r_col[None, :] - D_th
    A = np.block([[Am, np.zeros((n, nw))], [Bw @ err_C, Aw]])
    B = np.vstack([Bp, Bw @ err_D])
    eu_D = np.zeros((1, nd + 3))
    eu_D[0, -1] = Wu
    C = np.vstack([np.hstack([Cm[:nd], np.zeros((nd, nw))]),
                   np.hstack([Dw @ err_C, Cw]),
                   np.zeros((1, n + nw)),
                   np.hstack([err_C, np.zeros((1, nw))])])
    D = np.vstack([Dp[:nd], Dw @ err_D, eu_D, err_D])
    inputs = [f"u_delta[{i}]" for i in range(nd)] + ["r", "d", "u"]
    outputs = [f"y_delta[{i}]" for i in range(nd)] + ["e_p", "e_u", "y"]
    return ct.ss(A, B, C, D, inputs=inputs, outputs=outputs)


def robust_problem(joint: int = 1, *, integrator_shift: float | None = None,
                   overrides: Mapping[str, float] | None = None) -> RobustProblem:
    """The generalized plant of thesis Fig. 4.17 for the §4.6.2 H-inf, μ and D-K designs.

    Parameters
    ----------
    joint : {1, 2}
    integrator_shift : float, optional
        Shift the plant integrator to ``-integrator_shift`` in the design model. Not needed
        (default): ``d = τ_LD`` excites the integrator, so A1–A4 hold as formulated.
    overrides : mapping of str to float, optional
        Fixed joint-model numbers replaced, e.g. ``{"Jm": 1.075e-4}`` (see
        :func:`~robustctl_plants.bosch_scara.parameters.parameters`); default: the tables.

    Returns
    -------
    RobustProblem

    Examples
    --------
    >>> prob = robust_problem(1)
    >>> prob.P.ninputs, prob.P.noutputs, prob.perf_shape, prob.nmeas, prob.ncon
    (5, 5, (2, 2), 1, 1)
    >>> prob.blocks
    BlockStructure([('real', 1), ('real', 1)])
    """
    usys = uncertain_joint_model(joint, overrides=overrides)
    Wp, Wu = robust_weights()
    M = usys.M
    count = 0
    if integrator_shift is not None:
        M, count = shift_integrators(M, integrator_shift)
    nd = usys.blocks.m_shape[1]
    P = _fig_4_17(M, nd, ct.ss(Wp), Wu)
    gp = GeneralizedPlant(P, nmeas=1, ncon=1, blocks=usys.blocks,
                          name=f"robust problem of joint {joint} (Fig. 4.17)")
    a = check_assumptions(gp.partition())
    why = ("A1-A4 hold: the disturbance d = tau_LD excites the integrator" if a.holds
           else f"assumptions {', '.join(a.failures())} fail")
    note = _shift_note(count, integrator_shift, why)
    return RobustProblem(gp, usys, Wp, Wu, integrator_shift, note)


@dataclass(frozen=True)
class ClosedLoops:
    """Closed-loop maps of ``u = K (r - θ_L)`` around the true joint (inputs ``u``, ``τ_LD``).

    One realization with the plant's states shared by all four maps (the plant integrator is
    inside the loop), so DC gains and step responses are exact.
    """

    T: ct.StateSpace  # r -> θ_L
    S: ct.StateSpace  # r -> e = r - θ_L
    KS: ct.StateSpace  # r -> u
    SGd: ct.StateSpace  # τ_LD -> θ_L


def closed_loops(plant: ct.StateSpace, K: ct.StateSpace) -> ClosedLoops:
    """``T``, ``S``, ``KS`` and the disturbance response ``S·G_d`` of the one-DOF loop."""
    G = ct.ss(plant.A, plant.B, plant.C, plant.D, inputs=["u", "d"], outputs=["y"])
    Kn = ct.ss(K.A, K.B, K.C, K.D, inputs=["e"], outputs=["u"])
    err = ct.summing_junction(inputs=["r", "-y"], output="e")
    cl = ct.interconnect([G, Kn, err], inplist=["r", "d"], outlist=["y", "e", "u"])
    return ClosedLoops(T=cl[0, 0], S=cl[1, 0], KS=cl[2, 0], SGd=cl[0, 1])


@dataclass(frozen=True)
class Design:
    """A controller with its synthesis record and its analysis on the true plant.

    Attributes
    ----------
    name : str
    hinf : HinfResult
        Synthesis result on the design model (``hinf.P``).
    K : control.StateSpace
        The controller, ``u = K (r - θ_L)``.
    plant : control.StateSpace
        The true joint model, inputs ``(u, τ_LD)``, output ``θ_L``.
    loops : ClosedLoops
        On the true plant.
    loop : LoopMetrics
        ‖S‖∞, ‖T‖∞, margins, ωc, ωB, stability on the true plant.
    reference, disturbance : StepMetrics
        Unit-step responses ``r -> θ_L`` and ``τ_LD -> θ_L`` (1 N m) on the true plant.
    t : numpy.ndarray
        The time grid of the step responses [s].
    note : str
        How the plant integrator was handled.
    """

    name: str
    hinf: HinfResult
    K: ct.StateSpace
    plant: ct.StateSpace
    loops: ClosedLoops
    loop: LoopMetrics
    reference: StepMetrics
    disturbance: StepMetrics
    t: np.ndarray
    note: str


def _step_grid(loop: LoopMetrics, points: int = 4001) -> np.ndarray:
    # 40 crossover time constants: long enough for the slow disturbance tails to show
    wc = loop.wc if np.isfinite(loop.wc) and loop.wc > 0 else 1.0
    return np.linspace(0.0, 40.0 / wc, points)


def _analyse(name: str, res: HinfResult, plant: ct.StateSpace, note: str) -> Design:
    loops = closed_loops(plant, res.K)
    loop = loop_metrics(plant[0, 0], res.K)
    t = _step_grid(loop)
    return Design(name=name, hinf=res, K=res.K, plant=plant, loops=loops, loop=loop,
                  reference=step_metrics(loops.T, t=t), disturbance=step_metrics(loops.SGd, t=t),
                  t=t, note=note)


def mixsyn_design(design: int, *, joint: int = 1, integrator_shift: float = DEFAULT_SHIFT,
                  rtol: float = HINF_RTOL, overrides: Mapping[str, float] | None = None) -> Design:
    """Thesis §4.6.1 design 1 (``wP1``) or 2 (``wP2``) with ``wu = 1``, analysed on the true plant.

    ``overrides``: fixed joint-model numbers replaced (see :func:`mixsyn_problem`).

    Examples
    --------
    >>> d = mixsyn_design(1)
    >>> d.loop.stable, d.hinf.stable, d.K.nstates
    (True, True, 7)
    """
    prob = mixsyn_problem(design, joint=joint, integrator_shift=integrator_shift,
                          overrides=overrides)
    res = hinfsyn(prob.generalized, rtol=rtol)
    return _analyse(f"mixsyn design {design}", res, prob.plant, prob.note)


def best_constant_scaling(prob: RobustProblem, *, bounds: tuple[float, float] = (1e-3, 1e4),
                          iterations: int = 16, rtol: float = 1e-3) -> tuple[np.ndarray, float]:
    """Constant diagonal D-scaling ``(1, d)`` minimising the H-inf γ (golden section in log d).

    For the two blocks of the joint model (``δ_J``, ``δ_F``); returns ``(D, γ)``. γ(d) need not
    be unimodal, so this is the best value found on the bracket, not a certified optimum.
    """
    if prob.blocks.m_shape[1] != 2:
        raise DimensionError("best_constant_scaling handles the two-block joint model only")

    def gamma(logd: float) -> float:
        return hinfsyn(prob.generalized.scale_uncertainty([1.0, 10.0**logd]), rtol=rtol).gamma

    ratio = (np.sqrt(5.0) - 1.0) / 2.0
    a, b = np.log10(bounds[0]), np.log10(bounds[1])
    c, e = b - ratio * (b - a), a + ratio * (b - a)
    fc, fe = gamma(c), gamma(e)
    for _ in range(iterations):
        if fc <= fe:
            b, e, fe = e, c, fc
            c = b - ratio * (b - a)
            fc = gamma(c)
        else:
            a, c, fc = c, e, fe
            e = a + ratio * (b - a)
            fe = gamma(e)
    best = c if fc <= fe else e
    return np.array([1.0, 10.0**best]), min(fc, fe)


def robust_hinf_design(joint: int = 1, *, integrator_shift: float | None = None,
                       scaling=None, rtol: float = HINF_RTOL,
                       overrides: Mapping[str, float] | None = None,
                       backoff: float | None = None) -> Design:
    """Thesis §4.6.2: H-inf controller for the generalized plant of Fig. 4.17.

    Minimises ``‖F_l(P, K)‖∞`` over the whole plant (uncertainty channels included), as in the
    thesis; the robust-stability/performance μ analysis is the μ section's. With ``backoff``
    the controller is the central one at a fixed γ above the optimum instead: ``(1 + backoff)``
    times the optimum, rounded up to 3 significant digits (:func:`design_gamma`).

    Parameters
    ----------
    joint : {1, 2}
    integrator_shift : float, optional
        See :func:`robust_problem` (not needed).
    scaling : None, "constant" or sequence of float
        ``None``: the thesis's unscaled problem. A sequence: constant D-scalings of the Δ
        channels (:meth:`~robustctl.plant.GeneralizedPlant.scale_uncertainty`). ``"constant"``:
        the best constant scaling found by :func:`best_constant_scaling`.
    rtol : float
        γ tolerance.
    overrides : mapping of str to float, optional
        Fixed joint-model numbers replaced (see :func:`robust_problem`).
    backoff : float, optional
        ``> 0``: design at :func:`design_gamma` of the optimum (e.g. ``1e-2``, the constant
        D-scaling design of the report). Default: the γ-optimal controller (within ``rtol``).

    Examples
    --------
    >>> d = robust_hinf_design()
    >>> d.loop.stable, d.K.nstates
    (True, 8)
    """
    prob = robust_problem(joint, integrator_shift=integrator_shift, overrides=overrides)
    plant, note, name = prob.generalized, prob.note, "robust H-inf (Fig. 4.17)"
    if scaling is not None:
        if isinstance(scaling, str):
            if scaling != "constant":
                raise DimensionError(
                    f"scaling must be None, 'constant' or scalings, got {scaling!r}")
            scaling, _ = best_constant_scaling(prob)
        plant = plant.scale_uncertainty(scaling)
        d = ", ".join(f"{x:.4g}" for x in np.ravel(scaling))
        note += f"; Δ channels scaled by the constant D = diag({d}) (μ unchanged)"
        name = "robust H-inf, constant D-scaling"
    res = hinfsyn(plant, rtol=rtol)
    if backoff is not None:
        gamma = design_gamma(res.gamma, backoff)
        res = hinfsyn(plant, gamma_range=(gamma, gamma))
        note += (f"; central controller at γ = {gamma:.3g}, {100 * backoff:g} % or more above "
                 "the optimum (rounded up to 3 digits)")
    return _analyse(name, res, joint_model(joint, overrides=overrides), note)


def design_gamma(gamma_opt: float, backoff: float) -> float:
    """``(1 + backoff) · gamma_opt`` rounded up to 3 significant digits: a fixed design γ.

    The central H∞ controller near the optimal γ can be ill-conditioned: on the constant
    D-scaled joint-1 problem, the γ-optimal design's σ̄(N22) moved by 7 % and its gain margin
    by 14 % when the scaling moved by 1e-9 (the bisection then ends on another γ within its
    tolerance), and its gain margin by 20 % between BLAS kernels. One percent above the optimum
    they move by 6e-6 and 1.2e-3 (tests/test_bosch_scara_designs.py), and rounding makes the
    design γ itself the same wherever the optimum is found within the bisection's tolerance
    (unless it lies that close to a rounding step).
    """
    if not (np.isfinite(gamma_opt) and gamma_opt > 0 and backoff > 0):
        raise DimensionError(f"design_gamma needs gamma_opt > 0 and backoff > 0, got "
                             f"{gamma_opt!r}, {backoff!r}")
    target = (1.0 + backoff) * gamma_opt
    step = 10.0 ** (np.floor(np.log10(target)) - 2)
    return float(np.ceil(target / step - 1e-9) * step)
