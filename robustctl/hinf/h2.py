"""H2-optimal synthesis on a generalized plant, verified: :func:`h2syn`.

The controller is SLICOT SB10HD's (the two H2 Riccati equations of Zhou, Doyle & Glover, Ch. 14,
after SB10UD's normalisation of ``D12`` and ``D21``; ``D22`` is handled inside). The plant is
checked first with the same A1–A4 as :func:`~robustctl.hinf.hinfsyn` (shared through
:mod:`robustctl.hinf.design_plant`) plus ``D11 = 0``, without which no controller gives a finite
H2 norm. Afterwards the closed loop ``F_l(P, K)`` is rebuilt from the controller and its poles
(internal stability, :func:`robustctl.stability.pole_stability`) and its H2 norm (observability
Gramian, ``‖T‖₂² = trace(Bᵀ W_o B)``) are computed independently of SLICOT.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg as sla

from .._backends import require
from .._names import closed_loop_named, controller_named
from .._summary import Summarized, Summary, num
from .._threads import single_blas_thread
from ..errors import AssumptionError, SolverError
from ..lft import lft_lower
from ..plant import GeneralizedPlant, Partition, as_generalized_plant
from ..stability import pole_stability
from .assumptions import HinfAssumptions
from .design_plant import as_state_space, check_counts, check_regularize, design_plant
from .synthesis import hinf_summary

__all__ = ["H2Result", "h2syn"]

# D11 entries below this, relative to max(1, ‖D‖), are rounding from an interconnection
_D11_TOL = 100.0 * np.finfo(float).eps
_RANK_INFO = {1: "D12 is not of full column rank", 2: "D21 is not of full row rank"}


@dataclass(frozen=True, repr=False)
class H2Result(Summarized):
    """Outcome of an H2 synthesis.

    Attributes
    ----------
    K : control.StateSpace
        The controller, ``u = K y`` (positive feedback in the lower LFT, as in SLICOT); strictly
        proper.
    CL : control.StateSpace
        ``F_l(P, K)`` from the exogenous inputs ``w`` to the errors ``z``.
    norm : float
        ``‖F_l(P, K)‖₂`` from the closed loop's observability Gramian (``inf`` when the loop is
        not stable).
    stable : bool
        Closed loop internally stable beyond the rounding band of its poles.
    max_pole_real : float
        Largest real part of the closed-loop poles.
    P : control.StateSpace
        The generalized plant designed on (``regularization`` says if it differs from the one
        passed in).
    assumptions : HinfAssumptions
        A1–A4 as computed for ``P``.
    rcond : tuple of float
        SLICOT SB10HD's reciprocal condition estimates (control and measurement
        transformations, X and Y Riccati equations).
    regularization : str
        Empty, or what ``regularize=`` changed in the plant.
    """

    K: ct.StateSpace
    CL: ct.StateSpace
    norm: float
    stable: bool
    max_pole_real: float
    P: ct.StateSpace
    assumptions: HinfAssumptions
    rcond: tuple[float, ...]
    regularization: str = ""

    def _summary(self) -> Summary:
        return hinf_summary("H2 synthesis", self, f"‖F_l(P,K)‖₂ = {num(self.norm)}",
                            [("‖F_l(P,K)‖₂", num(self.norm))])


def _require_d11_zero(part: Partition) -> None:
    D = np.block([[part.D11, part.D12], [part.D21, part.D22]])
    scale = max(1.0, float(np.linalg.norm(D, 2)))
    if part.D11.size and np.max(np.abs(part.D11)) > _D11_TOL * scale:
        i, j = np.unravel_index(np.argmax(np.abs(part.D11)), part.D11.shape)
        raise AssumptionError(
            f"h2syn: D11 (from the disturbances w to the errors z) must be 0 for a finite H2 norm, "
            f"got D11[{i}, {j}] = {part.D11[i, j]:.6g}: a direct feedthrough w -> z that no "
            "strictly proper controller removes. Remedy: roll the weight off (add a pole well "
            "beyond the bandwidth to the weight that makes z proper but not strictly proper), or "
            "design on the strictly proper part (set D11 to zero) and state the norm as that of "
            "the strictly proper part.", assumption="D11")


def _sb10hd(part: Partition, slycot) -> tuple[ct.StateSpace, tuple[float, ...]]:
    A, B = part.A, np.hstack([part.B1, part.B2])
    C = np.vstack([part.C1, part.C2])
    D = np.block([[np.zeros_like(part.D11), part.D12], [part.D21, part.D22]])
    ncon, nmeas = part.B2.shape[1], part.C2.shape[0]
    try:
        Ak, Bk, Ck, Dk, rcond = slycot.sb10hd(part.n, B.shape[1], C.shape[0], ncon, nmeas,
                                              A, B, C, D)
    except Exception as exc:  # slycot's SlycotArithmeticError carries SLICOT's INFO
        info = getattr(exc, "info", None)
        if info in _RANK_INFO:
            raise AssumptionError(f"A2 fails at SLICOT SB10HD's tolerance (INFO = {info}): "
                                  f"{_RANK_INFO[info]}. Remedy: see regularize=.",
                                  assumption="A2") from exc
        raise SolverError(f"SLICOT SB10HD failed (INFO = {info}): {exc}") from exc
    return ct.ss(Ak, Bk, Ck, Dk), tuple(float(r) for r in rcond)


def _h2_norm(cl: ct.StateSpace) -> float:
    """``sqrt(trace(Bᵀ W_o B))`` with ``Aᵀ W_o + W_o A + Cᵀ C = 0`` (a stable, strictly proper
    loop)."""
    A, B, C = (np.asarray(x, dtype=float) for x in (cl.A, cl.B, cl.C))
    if A.shape[0] == 0:
        return 0.0
    Wo = sla.solve_continuous_lyapunov(A.T, -C.T @ C)
    return math.sqrt(max(0.0, float(np.trace(B.T @ Wo @ B))))


def h2syn(P, nmeas: int | None = None, ncon: int | None = None, *,
          regularize: float | None = None, verbose: bool = False) -> H2Result:
    """H2-optimal controller: minimise ``‖F_l(P, K)‖₂`` over internally stabilising ``K``.

    ``P`` has inputs ``(w, u)`` and outputs ``(z, y)``, as for :func:`~robustctl.hinf.hinfsyn`;
    the controller ``u = K y`` closes the lower LFT. A1–A4 (see
    :mod:`robustctl.hinf.assumptions`) and ``D11 = 0`` are checked first; the closed loop's
    poles and H2 norm are then computed independently of SLICOT.

    Parameters
    ----------
    P : GeneralizedPlant or control.StateSpace
        Continuous-time generalized plant (a :class:`~robustctl.plant.GeneralizedPlant` brings
        its channel counts; its uncertainty channels count as performance channels).
    nmeas, ncon : int, optional
        Number of measurements (the last outputs) and controls (the last inputs); needed for a
        bare StateSpace, implied by a GeneralizedPlant.
    regularize : float, optional
        ``eps > 0``: repair failing A1–A4 as in :func:`~robustctl.hinf.hinfsyn` (design on
        ``P(s + eps)``, or add ``eps``-weighted control / noise channels); recorded in
        ``H2Result.regularization``. Default: failing assumptions raise.
    verbose : bool
        Print what ``regularize`` changed on stderr (logger ``robustctl.hinf``).

    Returns
    -------
    H2Result

    Raises
    ------
    AssumptionError
        A1–A4 fail, or ``D11 != 0`` (``.assumption`` is ``"D11"``); the message names the
        channels and a remedy.
    DimensionError
        Bad arguments, or NaN/inf coefficients in ``P``.
    SolverError
        SLICOT SB10HD fails (a Riccati equation without a stabilising solution).
    BackendMissing
        slycot is not installed.

    Examples
    --------
    Scalar LQG, ``ẋ = w₁ + u``, ``z = (x, u)``, ``y = x + w₂``: both Riccati solutions are 1,
    so the optimal norm is ``sqrt(X + X³) = sqrt(2)``:

    >>> import control as ct
    >>> P = ct.ss(0, [[1, 0, 1]], [[1], [0], [1]], [[0, 0, 0], [0, 0, 1], [0, 1, 0]])
    >>> res = h2syn(P, 1, 1)
    >>> res.stable, round(res.norm, 12), round(float(res.K.A[0, 0]), 12)
    (True, 1.414213562373, -2.0)
    """
    if isinstance(P, GeneralizedPlant):
        gp = as_generalized_plant(P, nmeas, ncon, caller="h2syn")
        P, nmeas, ncon = gp.P, gp.nmeas, gp.ncon
    P = original = as_state_space(P, "h2syn")
    check_counts(P, nmeas, ncon, "h2syn")
    check_regularize(regularize, "h2syn")
    slycot = require("slycot", "H2 synthesis (SLICOT SB10HD)")
    with single_blas_thread():
        design = design_plant(P, nmeas, ncon, regularize=regularize, verbose=verbose,
                              caller="h2syn")
        _require_d11_zero(design.part)
        K, rcond = _sb10hd(design.part, slycot)
        K = controller_named(K, original, nmeas, ncon)
        cl = closed_loop_named(lft_lower(design.P, K), original, nmeas, ncon)
        verdict = pole_stability(np.asarray(cl.A, dtype=float))
        norm = _h2_norm(cl) if verdict.stable else math.inf
    return H2Result(K=K, CL=cl, norm=norm, stable=verdict.stable,
                    max_pole_real=float(verdict.abscissa), P=design.P,
                    assumptions=design.assumptions, rcond=rcond,
                    regularization=design.regularization)
