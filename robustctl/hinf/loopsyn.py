"""Loop shaping to a target loop ``Gd`` (MATLAB ``loopsyn``), through :func:`ncfsyn`.

The pre-compensator ``W`` makes the shaped plant ``G W`` the target; then the Glover–McFarlane
controller of the shaped plant makes the loop robustly stable while keeping its gain close to
``Gd`` away from crossover when γ is small (Skogestad & Postlethwaite 2005, §9.4.2). ``K`` is for
negative feedback (``feedback(G*K, I)``, the loop-shaping convention): ncfsyn's positive-feedback
design is run on ``−W`` and its controller's sign flipped back, as in MathWorks' Glover–McFarlane
loop-shaping example.

- SISO: ``W = Gd/G`` exactly, so ``G W = Gd``.
- Square MIMO (``p = m``): ``W ≈ G⁻¹ Gd`` (a SISO ``Gd`` means ``Gd·I``), fitted on a frequency
  grid by :func:`~robustctl.hinf.vectfit.vector_fit` with the lowest order (up to ``max_order``
  poles per column) whose relative error ``‖G W − Gd‖/‖Gd‖`` is at most ``fit_tol`` at every
  grid frequency; the poles of a SISO ``Gd`` at the origin are kept exactly (``W = V/s^k``).

Either way ``W`` must exist as a stable proper system: ``G`` without zeros in the open right
half-plane and ``Gd`` rolling off at least as fast as ``G``. MATLAB's newer ``loopsyn`` also
trades the target against robustness (its ``alpha``); that is not offered here.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import control as ct
import numpy as np

from .._names import feedback_controller_named
from .._summary import Summarized, Summary, num, system
from .._validate import finite_lti
from ..errors import AssumptionError, DimensionError, SolverError
from ..frequency import log_grid, system_response
from ..progress import log_progress
from .ncfsyn import NCFResult, ncfsyn
from .vectfit import vector_fit

__all__ = ["LoopShapeResult", "loopsyn"]

_LOG = logging.getLogger("robustctl.hinf")


@dataclass(frozen=True, repr=False)
class LoopShapeResult(Summarized):
    """Outcome of :func:`loopsyn`.

    Attributes
    ----------
    K : control.StateSpace
        Controller for negative feedback: the closed loop is ``feedback(G*K, I)``.
    W : control.StateSpace
        Pre-compensator: ``Gd/G`` for a SISO plant, the fitted ``W ≈ G⁻¹ Gd`` for a MIMO one.
    gamma : float
        Achieved ncfsyn performance ``1/b`` (near 1: the loop stays close to ``Gd``).
    ncf : NCFResult
        The underlying ncfsyn design (positive feedback, on ``G · (−W)``).
    fit_error : float
        Largest relative error ``‖G W − Gd‖/‖Gd‖`` of the shaped plant over the fitting grid
        (0 for the exact SISO shape).
    """

    K: ct.StateSpace
    W: ct.StateSpace
    gamma: float
    ncf: NCFResult
    fit_error: float = 0.0

    def _summary(self) -> Summary:
        fit = f", shape fitted to {self.fit_error:.2%}" if self.fit_error else ""
        return Summary(
            "loopsyn",
            f"γ = {num(self.gamma)} (b = {num(self.ncf.b, 4)}), controller of order "
            f"{self.K.nstates}{fit}",
            (("γ", f"{num(self.gamma)} (γ_min = {num(self.ncf.gamma_min)})"),
             ("controller K", system(self.K)),
             ("pre-compensator W", system(self.W)),
             ("shape error ‖GW − Gd‖/‖Gd‖", num(self.fit_error, 3))),
            ("K", "W", "ncf"))


def _lti(name: str, sys) -> ct.StateSpace:
    if not isinstance(sys, ct.LTI):
        raise DimensionError(f"loopsyn: {name} must be a control.TransferFunction/StateSpace; "
                             f"got {type(sys).__name__}")
    finite_lti(name, sys)
    if sys.dt not in (0, None):
        raise DimensionError(f"loopsyn: {name} is discrete-time; convert it with control.d2c")
    return sys


def _check_options(fit_tol, max_order) -> None:
    if not (isinstance(fit_tol, int | float) and 0 < fit_tol < 1):
        raise DimensionError(f"loopsyn: fit_tol must be in (0, 1); got {fit_tol!r}")
    if not isinstance(max_order, int | np.integer) or max_order < 1:
        raise DimensionError(f"loopsyn: max_order must be a positive integer; got {max_order!r}")


def _right_half_plane_zeros(G: ct.StateSpace, name: str) -> None:
    zeros = ct.zeros(G)
    if zeros.size and np.max(zeros.real) > 0:
        raise AssumptionError(
            f"loopsyn: {name} has zeros in the right half-plane ({zeros[zeros.real > 0]}), so "
            "W = G⁻¹Gd would be unstable; choose W1 yourself and call ncfsyn",
            assumption="minimum-phase plant",
        )


def _siso_weight(G, Gd) -> ct.StateSpace:
    g, gd = ct.tf(G), ct.tf(Gd)
    W = ct.minreal(gd / g, verbose=False)
    num, den = np.trim_zeros(W.num[0][0], "f"), np.trim_zeros(W.den[0][0], "f")
    if num.size > den.size:
        raise AssumptionError(
            "loopsyn: W = Gd/G is improper: the target Gd must roll off at least as fast as "
            "G (add poles to Gd beyond the crossover)",
            assumption="proper pre-compensator",
        )
    _right_half_plane_zeros(ct.ss(g), "G")
    return ct.ss(W)


def _origin_poles(Gd) -> int:
    """Number of poles of a SISO target at ``s = 0``."""
    den = np.trim_zeros(ct.tf(Gd).den[0][0], "b")
    return ct.tf(Gd).den[0][0].size - den.size


def _mimo_weight(G, Gd, fit_tol: float, max_order: int, verbose: bool):
    """``W ≈ G⁻¹ Gd`` fitted at the lowest order meeting ``fit_tol``; returns ``(W, error)``."""
    G = ct.ss(G)
    p, m = G.noutputs, G.ninputs
    if p != m:
        raise DimensionError(
            f"loopsyn: a MIMO plant must be square to be shaped as G W ≈ Gd; G is {p}×{m} "
            "(design W1, W2 yourself and call ncfsyn)")
    siso_target = Gd.ninputs == 1 and Gd.noutputs == 1
    if not siso_target and (Gd.ninputs != p or Gd.noutputs != p):
        raise DimensionError(f"loopsyn: Gd must be SISO or {p}×{p}; got "
                             f"{Gd.noutputs}×{Gd.ninputs}")
    _right_half_plane_zeros(G, "G")
    k = _origin_poles(Gd) if siso_target else 0
    gd0 = ct.ss(ct.tf(Gd) * ct.tf([1.0, 0.0], [1.0]) ** k if k else Gd)
    if not siso_target and np.any(np.abs(ct.poles(ct.ss(Gd))) <= 1e-9):
        raise AssumptionError(
            "loopsyn: a MIMO target with poles at s = 0 is not fitted; give Gd as a SISO "
            "shape (it is applied to every loop) or move its integrators off the origin",
            assumption="fitable target")
    mags = [abs(x) for x in (*ct.poles(G), *ct.zeros(G), *ct.poles(gd0),
                             *ct.zeros(gd0))]
    omega = log_grid(mags, margin=2.0, per_decade=25, min_points=60, tiny=1e-9)

    def target(w):  # Gd(jω) without its integrators, p × p (a SISO target on every loop)
        T = system_response(gd0, w)
        return T[:, :1, :1] * np.eye(p) if siso_target else T

    Gf = system_response(G, omega)
    Tf = target(omega)
    V = np.linalg.solve(Gf, Tf)
    # properness: ‖G⁻¹Gd‖ must not grow like a positive power of ω above the fitting band
    top = np.array([omega[-1], 1e3 * omega[-1]])
    Vhi = np.linalg.solve(system_response(G, top), target(top))
    growth = np.linalg.norm(Vhi[1], 2) / max(np.linalg.norm(Vhi[0], 2), 1e-300)
    if growth > 10.0:
        raise AssumptionError(
            "loopsyn: W = G⁻¹Gd is improper: the target Gd must roll off at least as fast as "
            "every loop of G (add poles to Gd beyond the crossover)",
            assumption="proper pre-compensator")
    target = np.linalg.norm(Tf, 2, axis=(1, 2))
    best = None
    for order in range(1, max_order + 1):
        fit = vector_fit(omega, V, order=order)
        shaped = Gf @ system_response(fit.sys, omega)
        error = float(np.max(np.linalg.norm(shaped - Tf, 2, axis=(1, 2)) / target))
        log_progress(_LOG, f"loopsyn: W fitted with {order} poles per column: shape error "
                     f"{error:.3g}", verbose=verbose)
        if best is None or error < best[1]:
            best = (fit.sys, error)
        if error <= fit_tol:
            break
    if best[1] > fit_tol:
        raise SolverError(
            f"loopsyn: no fit of W = G⁻¹Gd with up to {max_order} poles per column reaches "
            f"fit_tol = {fit_tol:g} (best {best[1]:.3g}); raise max_order or fit_tol, or "
            "design W1 yourself and call ncfsyn")
    W = best[0]
    if k:
        W = ct.ss(W * ct.tf([1.0], [1.0] + [0.0] * k))
    return W, best[1]


def loopsyn(G, Gd, *, factor: float = 1.1, fit_tol: float = 0.05, max_order: int = 8,
            verbose: bool = False) -> LoopShapeResult:
    """A robustly stabilising controller whose loop ``G K`` follows the target ``Gd``.

    Parameters
    ----------
    G : control.TransferFunction or StateSpace
        Continuous-time, minimum-phase plant: SISO, or square MIMO.
    Gd : control.TransferFunction or StateSpace
        Target loop shape (e.g. ``ωc/s`` with roll-off), rolling off at least as fast as G;
        for a MIMO plant SISO (applied to every loop) or square of G's output size.
    factor : float
        Passed to :func:`ncfsyn` (the design ``γ = factor · γ_min``).
    fit_tol : float
        MIMO only: the largest relative error ``‖G W − Gd‖/‖Gd‖`` accepted on the fitting grid.
    max_order : int
        MIMO only: the most poles per column of ``W`` tried.
    verbose : bool
        Report the fitting steps.

    Returns
    -------
    LoopShapeResult

    Raises
    ------
    DimensionError
        Non-square MIMO plant, a target of the wrong size, discrete-time or non-finite data,
        bad options.
    AssumptionError
        ``W`` would be improper (Gd rolls off slower than G) or unstable (G has zeros in the
        open right half-plane); a MIMO target with integrators.
    SolverError
        No MIMO fit within ``fit_tol`` up to ``max_order``.

    Examples
    --------
    >>> import control
    >>> G = control.tf([1.0], [1.0, 1.0])
    >>> r = loopsyn(G, control.tf([2.0], [1.0, 0.0]))      # target 2/s
    >>> bool(all(control.poles(control.feedback(G * r.K, 1)).real < 0)), r.gamma < 2
    (True, True)
    """
    G, Gd = _lti("G", G), _lti("Gd", Gd)
    _check_options(fit_tol, max_order)
    if G.ninputs == 1 and G.noutputs == 1:
        if Gd.ninputs != 1 or Gd.noutputs != 1:
            raise DimensionError(f"loopsyn: a SISO plant needs a SISO target; Gd is "
                                 f"{Gd.noutputs}×{Gd.ninputs}")
        Wss, error = _siso_weight(G, Gd), 0.0
    else:
        Wss, error = _mimo_weight(G, Gd, fit_tol, max_order, verbose)
    ncf = ncfsyn(G, -Wss, factor=factor)
    K = feedback_controller_named(-ncf.K, G, reads_outputs=False)
    return LoopShapeResult(K=K, W=Wss, gamma=ncf.gamma, ncf=ncf, fit_error=error)
