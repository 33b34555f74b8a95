"""The result of a polytopic gain-scheduled H∞ synthesis and the scheduled controller K(p)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import control as ct
import numpy as np

from .._summary import Summarized, Summary, num, system
from ..plant import Partition
from ._plant import closed_loop, partition
from .gridded import GriddedSystem, on_same_points
from .polytope import PolytopicSystem

__all__ = ["LPVOptimum", "LPVResult"]


@dataclass(frozen=True)
class LPVOptimum:
    """γ* of the polytopic synthesis LMIs of one plant (:func:`~robustctl.lpv.lpv_optimum`).

    Holds the balanced state coordinates and the (R, S) the optimum was found in, so that
    :func:`~robustctl.lpv.lpv_hinfsyn` given it (``optimum=``) starts from them instead of
    solving the same SDPs again. It serves only the plant object it was computed for.

    Attributes
    ----------
    gamma : float
        γ* (what :func:`~robustctl.lpv.lpv_gamma_opt` returns).
    plant : PolytopicSystem or GriddedSystem
        The generalized plant.
    nmeas, ncon : int
        Measurements and controls.
    solver : str
        cvxpy solver used.
    """

    gamma: float
    plant: PolytopicSystem | GriddedSystem
    nmeas: int
    ncon: int
    solver: str
    solution: tuple = field(repr=False)


def _undo_d22(Om: np.ndarray, D22: np.ndarray, nk: int) -> tuple[np.ndarray, ...]:
    """Controller for the true plant from the one designed with ``y~ = y - D22 u`` (D22 = 0).

    ``u = Ck xk + Dk (y - D22 u)`` gives ``u = Q (Ck xk + Dk y)`` with ``Q = (I + Dk D22)^-1``.
    ``Om`` may be a stack ``(N, ., .)`` of controllers (the leading axes carry through).
    """
    Ak, Bk, Ck, Dk = Om[..., :nk, :nk], Om[..., :nk, nk:], Om[..., nk:, :nk], Om[..., nk:, nk:]
    if not np.any(D22):
        return Ak, Bk, Ck, Dk
    Q = np.linalg.inv(np.eye(Dk.shape[-2]) + Dk @ D22)
    return (Ak - Bk @ D22 @ Q @ Ck, Bk - Bk @ D22 @ Q @ Dk, Q @ Ck, Q @ Dk)


@dataclass(frozen=True, repr=False)
class LPVResult(Summarized):
    """A polytopic gain-scheduled H∞ controller (Apkarian & Gahinet 1995).

    Attributes
    ----------
    gamma : float
        Guaranteed quadratic H∞ performance of the scheduled closed loop: one Lyapunov matrix
        ``Xcl`` certifies ``‖z‖₂ ≤ gamma ‖w‖₂`` at every vertex, hence along every trajectory p(t).
    gamma_opt : float
        The LMI optimum γ* of the (R, S) problem (``gamma ≤ (1 + backoff) gamma_opt`` up to solver
        accuracy). For a single vertex this is the H∞-optimal γ of that plant.
    vertex_controllers : tuple of control.StateSpace
        Ω_i, the controller at vertex i, from the plant's measurements ``y`` to its controls ``u``
        as designed (before the prefilter and the D22 loop shift that :meth:`controller_at` adds).
    X, Y : ndarray
        The LMI variables ``R`` (control side: the null space of ``(B2ᵀ, D12ᵀ)``) and ``S``
        (measurement side: the null space of ``(C2, D21)``) with ``[X I; I Y] ≥ 0``, in the
        design plant's state coordinates.
    Xcl : ndarray
        Closed-loop Lyapunov matrix (plant states, then controller states): ``[[S, N], [Nᵀ,
        Nᵀ(S − R⁻¹)⁻¹N]]`` with ``M Nᵀ = I − RS`` for the explicit controller formulas,
        ``[[S, E], [E, E]]``, ``E = S − R⁻¹``, for the SDP fallback (``conditioning`` says which).
    vertex_gammas : ndarray
        Per-vertex γ that ``Xcl`` certifies for Ω_i in floating point; ``gamma`` is the max.
    backoff : float
        ε of the back-off step (0: the (R, S) of the γ-optimal solve were used directly).
    conditioning : str
        What the back-off step did (or that it was skipped).
    plant : PolytopicSystem or GriddedSystem
        The design plant (the given one with the prefilter appended, if any). For a
        GriddedSystem the "vertices" are its grid points and ``α(p)`` its multilinear
        interpolation weights (convex), so the guarantee holds for the interpolated model.
    nmeas, ncon : int
        Measurements (last outputs) and controls (last inputs) of ``plant``.
    D22 : ndarray
        The plant's (parameter-independent) D22; nonzero values are handled by a loop shift.
    prefilter : control.StateSpace or None
        Input prefilter W_f; the implemented controller is ``W_f · K(p)``.
    solver : str
        cvxpy solver used.
    seconds : float
        Total solver wall time.
    """

    gamma: float
    gamma_opt: float
    vertex_controllers: tuple[ct.StateSpace, ...]
    X: np.ndarray
    Y: np.ndarray
    Xcl: np.ndarray
    vertex_gammas: np.ndarray
    backoff: float
    conditioning: str
    plant: PolytopicSystem | GriddedSystem
    nmeas: int
    ncon: int
    D22: np.ndarray
    prefilter: ct.StateSpace | None
    solver: str
    seconds: float

    def _summary(self) -> Summary:
        k = len(self.vertex_controllers)
        gridded = isinstance(self.plant, GriddedSystem)
        point = ("grid point", "grid points") if gridded else ("vertex", "vertices")
        return Summary(
            "gridded LPV synthesis" if gridded else "polytopic LPV synthesis",
            f"γ = {num(self.gamma)} (LMI optimum {num(self.gamma_opt)}), {k} "
            f"{point[k != 1]}, controller order {self.order}",
            ((f"γ per {point[0]}", f"{num(np.min(self.vertex_gammas))} … "
                              f"{num(np.max(self.vertex_gammas))}"),
             ("back-off", f"ε = {num(self.backoff, 3)}: {self.conditioning}"),
             ("channels", f"{self.nmeas} measurements, {self.ncon} controls"),
             ("prefilter", system(self.prefilter)),
             ("solver", f"{self.solver}, {num(self.seconds, 3)} s")),
            ("vertex_controllers", "X", "Y", "Xcl", "vertex_gammas", "plant", "D22"))

    @property
    def order(self) -> int:
        """States of the scheduled controller (prefilter states included)."""
        nw = 0 if self.prefilter is None else self.prefilter.nstates
        return self.vertex_controllers[0].nstates + nw

    @functools.cached_property
    def _omegas(self) -> np.ndarray:
        return np.stack([_omega(K) for K in self.vertex_controllers])

    @functools.cached_property
    def _omega_rows(self) -> np.ndarray:
        return self._omegas.reshape(self._omegas.shape[0], -1)

    def _core(self, p) -> np.ndarray:
        return np.tensordot(self.plant.coordinates(p), self._omegas, axes=1)

    def controller_matrices(self, p) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(Ak, Bk, Ck, Dk)`` of :meth:`controller_at` as arrays (fast: for simulation loops)."""
        return self.controller_from_coordinates(self.plant.coordinates(p))

    def controller_from_coordinates(self, alpha) -> tuple[np.ndarray, ...]:
        """:meth:`controller_matrices` at the point whose convex weights (``plant.coordinates``)
        are ``alpha``; a ``(N, r)`` stack of weights gives ``(N, ., .)`` stacks.

        A simulation whose plant sits on the design's parameter points computes the weights once
        for both.
        """
        nk = self.vertex_controllers[0].nstates
        a = np.asarray(alpha, dtype=float)
        # Σ α_i Ω_i as np.tensordot forms it (one dot of the weights with the stacked rows)
        Om = np.dot(a.reshape(-1, a.shape[-1]), self._omega_rows).reshape(
            a.shape[:-1] + self._omegas.shape[1:])
        Ak, Bk, Ck, Dk = _undo_d22(Om, self.D22, nk)
        W = self.prefilter
        if W is None:
            return Ak, Bk, Ck, Dk
        Aw, Bw, Cw, Dw = (np.asarray(x, dtype=float) for x in (W.A, W.B, W.C, W.D))
        lead = Ak.shape[:-2]
        # u_plant = W_f u: states (xk, xw), the filter driven by the core controller's output
        A = np.concatenate([
            np.concatenate([Ak, np.zeros((*lead, nk, Aw.shape[0]))], axis=-1),
            np.concatenate([Bw @ Ck, np.broadcast_to(Aw, lead + Aw.shape)], axis=-1)], axis=-2)
        return (A, np.concatenate([Bk, Bw @ Dk], axis=-2),
                np.concatenate([Dw @ Ck, np.broadcast_to(Cw, lead + Cw.shape)], axis=-1), Dw @ Dk)

    def controllers_along(self, params) -> tuple[np.ndarray, ...]:
        """:meth:`controller_matrices` at the rows of ``params``, stacked ``(N, ., .)``."""
        return self.controller_from_coordinates(
            np.array([self.plant.coordinates(p) for p in np.atleast_2d(params)]))

    def controller_at(self, p) -> ct.StateSpace:
        """The implemented controller ``u = K(p) y`` at parameter ``p``.

        ``K(p) = W_f · Σ α_i(p) Ω_i`` (with the D22 loop shift when D22 ≠ 0), from the plant's
        measured outputs to its control inputs (the original plant's, before any prefilter).
        """
        return ct.ss(*self.controller_matrices(p))

    def closed_loop_at(self, p) -> ct.StateSpace:
        """``F_l(P(p), K(p))`` of the design plant: the map w -> z at a frozen parameter."""
        verts = partition(self.plant, self.nmeas, self.ncon)
        alpha = self.plant.coordinates(p)
        v = Partition.combine(verts, alpha)
        nk = self.vertex_controllers[0].nstates
        return ct.ss(*closed_loop(v, self._core(p), nk))

    def closed_loop_polytope(self) -> PolytopicSystem | GriddedSystem:
        """The closed loop as a polytope: vertex i is ``F_l(P_i, Ω_i)`` (a GriddedSystem on the
        plant's grid when the plant is one).

        The closed loop is affine in α because B2, C2, D12, D21 are parameter independent, so
        ``closed_loop_polytope().at(p)`` equals :meth:`closed_loop_at` for every ``p``.
        """
        verts = partition(self.plant, self.nmeas, self.ncon)
        nk = self.vertex_controllers[0].nstates
        cls = [ct.ss(*closed_loop(v, _omega(K), nk)) for v, K in
               zip(verts, self.vertex_controllers, strict=True)]
        return on_same_points(self.plant, cls)


def _omega(K: ct.StateSpace) -> np.ndarray:
    return np.block([[K.A, K.B], [K.C, K.D]])
