"""Loop shaping to a target loop ``Gd`` (MATLAB ``loopsyn``), through :func:`ncfsyn`.

The pre-compensator is the exact shape ``W = G⁻¹ Gd`` (so that ``G W = Gd``), then the
Glover–McFarlane controller of the shaped plant makes the loop robustly stable while keeping
its gain close to ``Gd`` away from crossover when γ is small (Skogestad & Postlethwaite 2005,
§9.4.2). ``K`` is for negative feedback (``feedback(G*K, 1)``, the loop-shaping convention):
ncfsyn's positive-feedback design is run on ``−W`` and its controller's sign flipped back, as in
MathWorks' Glover–McFarlane loop-shaping example.

Only SISO plants are handled: ``W = Gd/G`` must be proper and have no pole in the open right
half-plane, i.e. ``G`` minimum phase and ``Gd`` rolling off at least as fast as ``G``. MATLAB
fits ``W`` for other plants; that is not done here.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from .._names import feedback_controller_named
from .._summary import Summarized, Summary, num, system
from .._validate import finite_lti
from ..errors import AssumptionError, DimensionError
from .ncfsyn import NCFResult, ncfsyn

__all__ = ["LoopShapeResult", "loopsyn"]


@dataclass(frozen=True, repr=False)
class LoopShapeResult(Summarized):
    """Outcome of :func:`loopsyn`.

    Attributes
    ----------
    K : control.StateSpace
        Controller for negative feedback: the closed loop is ``feedback(G*K, 1)``.
    W : control.StateSpace
        Pre-compensator ``Gd/G`` (the shaped plant ``G W`` is the target ``Gd``).
    gamma : float
        Achieved ncfsyn performance ``1/b`` (near 1: the loop stays close to ``Gd``).
    ncf : NCFResult
        The underlying ncfsyn design (positive feedback, on ``G · (−W)``).
    """

    K: ct.StateSpace
    W: ct.StateSpace
    gamma: float
    ncf: NCFResult

    def _summary(self) -> Summary:
        return Summary(
            "loopsyn",
            f"γ = {num(self.gamma)} (b = {num(self.ncf.b, 4)}), controller of order "
            f"{self.K.nstates}",
            (("γ", f"{num(self.gamma)} (γ_min = {num(self.ncf.gamma_min)})"),
             ("controller K", system(self.K)),
             ("pre-compensator W", system(self.W))),
            ("K", "W", "ncf"))


def _siso(name: str, sys) -> ct.TransferFunction:
    if not isinstance(sys, ct.LTI):
        raise DimensionError(f"loopsyn: {name} must be a control.TransferFunction/StateSpace; "
                             f"got {type(sys).__name__}")
    finite_lti(name, sys)
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise DimensionError(
            f"loopsyn: only SISO plants and targets are handled; {name} is "
            f"{sys.noutputs}×{sys.ninputs} (design W1 yourself and call ncfsyn)"
        )
    if sys.dt not in (0, None):
        raise DimensionError(f"loopsyn: {name} is discrete-time; convert it with control.d2c")
    return ct.tf(sys)


def loopsyn(G, Gd, *, factor: float = 1.1) -> LoopShapeResult:
    """A robustly stabilising controller whose loop ``G K`` follows the target ``Gd``.

    Parameters
    ----------
    G : control.TransferFunction or StateSpace
        SISO, continuous-time, minimum-phase plant.
    Gd : control.TransferFunction or StateSpace
        Target loop shape (e.g. ``ωc/s`` with roll-off), relative degree at least that of G.
    factor : float
        Passed to :func:`ncfsyn` (the design ``γ = factor · γ_min``).

    Returns
    -------
    LoopShapeResult

    Raises
    ------
    DimensionError
        Non-SISO, discrete-time, non-finite data, or ``factor <= 1``.
    AssumptionError
        ``Gd/G`` is improper (Gd rolls off slower than G) or unstable (G has zeros in the open
        right half-plane).

    Examples
    --------
    >>> import control
    >>> G = control.tf([1.0], [1.0, 1.0])
    >>> r = loopsyn(G, control.tf([2.0], [1.0, 0.0]))      # target 2/s
    >>> bool(all(control.poles(control.feedback(G * r.K, 1)).real < 0)), r.gamma < 2
    (True, True)
    """
    g, gd = _siso("G", G), _siso("Gd", Gd)
    W = ct.minreal(gd / g, verbose=False)
    num, den = np.trim_zeros(W.num[0][0], "f"), np.trim_zeros(W.den[0][0], "f")
    if num.size > den.size:
        raise AssumptionError(
            "loopsyn: W = Gd/G is improper: the target Gd must roll off at least as fast as "
            "G (add poles to Gd beyond the crossover)",
            assumption="proper pre-compensator",
        )
    zeros = ct.zeros(g)
    if zeros.size and np.max(zeros.real) > 0:
        raise AssumptionError(
            f"loopsyn: G has zeros in the right half-plane ({zeros[zeros.real > 0]}), so "
            "W = Gd/G would be unstable; choose W1 yourself and call ncfsyn",
            assumption="minimum-phase plant",
        )
    Wss = ct.ss(W)
    ncf = ncfsyn(G, -Wss, factor=factor)
    K = feedback_controller_named(-ncf.K, G, reads_outputs=False)
    return LoopShapeResult(K=K, W=Wss, gamma=ncf.gamma, ncf=ncf)
