"""Glover–McFarlane normalised-coprime-factor loop shaping: :func:`ncfsyn`.

The plant is shaped, ``Gs = W2 G W1``; for a minimal realization ``(A, B, C, D)`` of ``Gs``
with ``R = I + D Dᵀ``, ``S = I + Dᵀ D`` the two Riccati equations (Skogestad & Postlethwaite
2005, §9.4.1; McFarlane & Glover 1990)

    (A − B S⁻¹ Dᵀ C)ᵀ X + X (A − B S⁻¹ Dᵀ C) − X B S⁻¹ Bᵀ X + Cᵀ R⁻¹ C = 0,
    (A − B S⁻¹ Dᵀ C) Z + Z (A − B S⁻¹ Dᵀ C)ᵀ − Z Cᵀ R⁻¹ C Z + B S⁻¹ Bᵀ = 0

give the largest achievable normalised-coprime-factor stability margin
``b_max = 1/γ_min = (1 + ρ(XZ))^{-1/2}``. The central controller for ``γ > γ_min`` (same section)

    F = −S⁻¹ (Dᵀ C + Bᵀ X),   L = (1 − γ²) I + X Z,
    Ks = [A + B F + γ² L⁻ᵀ Z Cᵀ (C + D F) | γ² L⁻ᵀ Z Cᵀ ; Bᵀ X | −Dᵀ]

is for positive feedback (``u = Ks y``), as MATLAB's ``ncfsyn``; the controller for ``G`` is
``K = W1 Ks W2``. The achieved ``γ = ‖[I; Ks] (I − Gs Ks)⁻¹ [I, Gs]‖∞`` is measured afterwards
on the closed loop (AB13DD), independently of the formulas, and ``b = 1/γ``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg as sla

from .._names import feedback_controller_named
from .._summary import Summarized, Summary, num, system
from .._validate import finite_lti
from ..errors import AssumptionError, DimensionError, SolverError
from ..norms import hinf_norm
from ..stability import pole_stability

__all__ = ["NCFResult", "ncfsyn"]


@dataclass(frozen=True, repr=False)
class NCFResult(Summarized):
    """Outcome of a Glover–McFarlane loop-shaping design.

    Attributes
    ----------
    K : control.StateSpace
        Controller for the plant, ``K = W1 Ks W2``, positive feedback ``u = K y``.
    Ks : control.StateSpace
        Controller for the shaped plant (positive feedback).
    Gs : control.StateSpace
        The shaped plant ``W2 G W1``.
    gamma : float
        Achieved ``‖[I; Ks](I − Gs Ks)⁻¹[I, Gs]‖∞`` (measured on the closed loop).
    gamma_min : float
        Optimal value ``sqrt(1 + ρ(XZ))``.
    b : float
        Achieved stability margin ``1/gamma``.
    b_max : float
        Optimal stability margin ``1/gamma_min``.
    """

    K: ct.StateSpace
    Ks: ct.StateSpace
    Gs: ct.StateSpace
    gamma: float
    gamma_min: float
    b: float
    b_max: float

    def _summary(self) -> Summary:
        return Summary(
            "ncfsyn",
            f"b = {num(self.b, 4)} (γ = {num(self.gamma)}), optimal b_max = "
            f"{num(self.b_max, 4)} (γ_min = {num(self.gamma_min)}), controller of order "
            f"{self.K.nstates}",
            (("stability margin b", f"{num(self.b, 4)} of at most {num(self.b_max, 4)}"),
             ("γ", f"{num(self.gamma)} (γ_min = {num(self.gamma_min)})"),
             ("controller K", system(self.K)),
             ("shaped plant Gs", system(self.Gs))),
            ("K", "Ks", "Gs"))


def _system(name: str, sys, default_size: int | None):
    if sys is None:
        return ct.ss([], [], [], np.eye(default_size))
    if isinstance(sys, ct.LTI):
        finite_lti(name, sys)
        out = ct.ss(sys)
    else:
        arr = np.atleast_2d(np.asarray(sys, dtype=float))
        if arr.ndim != 2 or not np.all(np.isfinite(arr)):
            raise DimensionError(f"ncfsyn: {name} must be an LTI system or a finite matrix")
        out = ct.ss([], [], [], arr)
    if out.dt not in (0, None):
        raise DimensionError(
            f"ncfsyn: {name} is discrete-time (dt = {out.dt}); the design is continuous-time: "
            "convert with control.d2c"
        )
    return out


def _riccati(A, B, C, D):
    R, S = np.eye(D.shape[0]) + D @ D.T, np.eye(D.shape[1]) + D.T @ D
    Ac = A - B @ np.linalg.solve(S, D.T @ C)
    try:
        X = sla.solve_continuous_are(Ac, B, C.T @ np.linalg.solve(R, C), S)
        Z = sla.solve_continuous_are(Ac.T, C.T, B @ np.linalg.solve(S, B.T), R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise AssumptionError(
            "ncfsyn: the shaped plant W2 G W1 has a mode that is uncontrollable or "
            f"unobservable on the imaginary axis, so the Riccati equations have no stabilising "
            f"solution ({exc}); remove the cancellation (e.g. an integrator in W1 against a "
            "zero of G at s = 0)",
            assumption="stabilisable and detectable shaped plant",
        ) from None
    return X, Z, S


def ncfsyn(G, W1=None, W2=None, *, factor: float = 1.1) -> NCFResult:
    """Glover–McFarlane H∞ loop shaping (MATLAB ``ncfsyn``), positive feedback.

    Parameters
    ----------
    G : control.StateSpace or TransferFunction
        Continuous-time plant (p outputs, m inputs).
    W1, W2 : LTI or matrix, optional
        Pre- (m × m, at the plant input) and post-compensator (p × p, at the output); default
        identity. The shaped plant is ``W2 G W1``.
    factor : float
        The controller is the central one for ``γ = factor · γ_min``, ``factor > 1`` (at
        ``γ_min`` itself the central formula is singular; 1.1 is the usual choice, Skogestad &
        Postlethwaite 2005, §9.4.1).

    Returns
    -------
    NCFResult

    Raises
    ------
    DimensionError
        Bad types, sizes, non-finite data or a discrete-time system; ``factor <= 1``.
    AssumptionError
        The shaped plant is not stabilisable/detectable (imaginary-axis cancellation).
    SolverError
        The designed loop is not stable (numerical failure).

    Examples
    --------
    >>> import control
    >>> r = ncfsyn(control.tf([1.0], [1.0, 1.0]))     # Gs = 1/(s + 1): X = Z = √2 − 1
    >>> round(r.b_max, 6), round(1 / (1 + (2**0.5 - 1) ** 2) ** 0.5, 6)
    (0.92388, 0.92388)
    >>> r.b <= r.b_max
    True
    """
    G = _system("G", G, None)
    W1 = _system("W1", W1, G.ninputs)
    W2 = _system("W2", W2, G.noutputs)
    if W1.shape != (G.ninputs, G.ninputs) or W2.shape != (G.noutputs, G.noutputs):
        raise DimensionError(
            f"ncfsyn: W1 must be {G.ninputs}×{G.ninputs} and W2 {G.noutputs}×{G.noutputs} "
            f"for a {G.noutputs}×{G.ninputs} plant; got W1 {W1.shape}, W2 {W2.shape}"
        )
    if not (isinstance(factor, int | float) and math.isfinite(factor) and factor > 1):
        raise DimensionError(f"ncfsyn: factor must be a finite number > 1; got {factor!r}")
    Gs = ct.minreal(W2 * G * W1, verbose=False)
    A, B, C, D = (np.asarray(x, dtype=float) for x in (Gs.A, Gs.B, Gs.C, Gs.D))
    X, Z, S = _riccati(A, B, C, D)
    gamma_min = math.sqrt(1.0 + float(np.max(np.abs(np.linalg.eigvals(X @ Z)))))
    g2 = (factor * gamma_min) ** 2
    F = -np.linalg.solve(S, D.T @ C + B.T @ X)
    L = (1.0 - g2) * np.eye(A.shape[0]) + X @ Z
    H = g2 * np.linalg.solve(L.T, Z @ C.T)
    Ks = ct.ss(A + B @ F + H @ (C + D @ F), H, B.T @ X, -D.T)
    gamma = _loop_gain(Gs, Ks)
    K = feedback_controller_named(W1 * Ks * W2, G)
    return NCFResult(K=K, Ks=Ks, Gs=Gs, gamma=gamma, gamma_min=gamma_min, b=1.0 / gamma,
                     b_max=1.0 / gamma_min)


def _loop(Gs, Ks) -> ct.StateSpace:
    """``[I; Ks] (I − Gs Ks)⁻¹ [I, Gs]`` on the loop's own states (x_G, x_K): inputs (v1, v2),
    ``y = v1 + Gs (v2 + u)``, ``u = Ks y``, outputs (y, u)."""
    Ag, Bg, Cg, Dg = (np.asarray(x, dtype=float) for x in (Gs.A, Gs.B, Gs.C, Gs.D))
    Ak, Bk, Ck, Dk = (np.asarray(x, dtype=float) for x in (Ks.A, Ks.B, Ks.C, Ks.D))
    p, m = Dg.shape
    ng, nk = Ag.shape[0], Ak.shape[0]
    zero = np.zeros
    # rows of y and u over the columns (x_G, x_K, v1, v2)
    Y = np.linalg.solve(np.eye(p) - Dg @ Dk, np.hstack([Cg, Dg @ Ck, np.eye(p), Dg]))
    U = np.hstack([zero((m, ng)), Ck, zero((m, p)), zero((m, m))]) + Dk @ Y
    V2 = np.hstack([zero((m, ng + nk + p)), np.eye(m)])
    XG = np.hstack([Ag, zero((ng, nk + p + m))]) + Bg @ (V2 + U)
    XK = np.hstack([zero((nk, ng)), Ak, zero((nk, p + m))]) + Bk @ Y
    n = ng + nk
    M = np.vstack([XG, XK, Y, U])
    return ct.ss(M[:n, :n], M[:n, n:], M[n:, :n], M[n:, n:])


def _loop_gain(Gs, Ks) -> float:
    """The H∞ norm of :func:`_loop`, after checking that the loop is internally stable."""
    loop = _loop(Gs, Ks)
    if not pole_stability(np.asarray(loop.A, dtype=float)).stable:
        raise SolverError(
            "ncfsyn: the designed loop is not stable; the Riccati solutions are inaccurate "
            "(badly scaled shaped plant: balance W1/W2 or the plant's units)"
        )
    return float(hinf_norm(loop).value)
