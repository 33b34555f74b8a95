"""Shared pieces of the order-reduction routines: the result type, input checks, small helpers."""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from typing import Literal

import control as ct
import numpy as np

from .._summary import Summarized, Summary, num, system
from ..errors import DimensionError

__all__ = ["Reduction"]

Method = Literal["balanced_truncation", "singular_perturbation", "hankel_norm"]

# Hankel singular values closer than this (relative) are treated as one repeated value: the
# all-pass construction needs Σ1² − σ²I invertible, and the error bounds count each distinct value
# once.  1e-9 is far above the rounding of a well-conditioned square-root balancing (≈1e-13).
GROUP_RTOL = 1e-9


@dataclass(frozen=True, eq=False, repr=False)
class Reduction(Summarized):
    """A reduced-order model with its error bounds and measured errors.

    Attributes
    ----------
    reduced : control.StateSpace
        The reduced model ``G_r`` (the kept unstable part included).
    hsv : numpy.ndarray
        Hankel singular values of the full model: ``inf`` for each kept unstable (or marginally
        stable) mode, then those of the stable part in decreasing order.
    order : int
        State dimension of ``reduced`` (can be below the requested order when the stable part is
        not minimal or the order falls inside a repeated Hankel singular value).
    error_lower_bound : float
        ``σ_{k+1}`` of the stable part: no stable order-``k`` model does better in the ∞-norm.
    error_upper_bound : float
        The a-priori bound on ``‖G − G_r‖∞``: ``2 Σ_{i>k} σ_i`` over the distinct tail values
        (balanced truncation), or ``σ_{k+1} + Σ σ_i(F(−s)) <= Σ_{i>k} σ_i`` (Hankel-norm
        approximation, ``F`` the antistable part of Glover's all-pass dilation).
    error_hinf : float
        Measured ``‖G − G_r‖∞`` (``robustctl.norms.linf_norm`` on the stable parts, whose
        difference equals ``G − G_r``); ``nan`` when not measured.
    method : {"balanced_truncation", "singular_perturbation", "hankel_norm"}
        The reduction method.
    n_unstable : int
        Number of unstable or marginally stable modes that were split off and kept exactly.
    error_hankel : float
        Measured Hankel norm ``‖G − G_r‖_H`` (largest Hankel singular value of the error);
        ``nan`` when not measured.
    """

    reduced: ct.StateSpace
    hsv: np.ndarray
    order: int
    error_lower_bound: float
    error_upper_bound: float
    error_hinf: float
    method: Method
    n_unstable: int
    error_hankel: float

    def __repr__(self) -> str:
        return (
            f"Reduction(method={self.method!r}, order={self.order}, n_unstable={self.n_unstable}, "
            f"error_hinf={self.error_hinf:.6g}, bounds=[{self.error_lower_bound:.6g}, "
            f"{self.error_upper_bound:.6g}])"
        )

    def _summary(self) -> Summary:
        n = self.hsv.size
        return Summary(
            self.method.replace("_", " "),
            f"order {n} -> {self.order}, ‖G − G_r‖∞ = {num(self.error_hinf, 4)} ∈ "
            f"[{num(self.error_lower_bound, 4)}, {num(self.error_upper_bound, 4)}]",
            (("reduced model", system(self.reduced)),
             ("kept unstable modes", str(self.n_unstable)),
             ("error bounds", f"σ_(k+1) = {num(self.error_lower_bound, 4)} ≤ ‖G − G_r‖∞ ≤ "
                              f"{num(self.error_upper_bound, 4)}"),
             ("measured errors", f"∞-norm {num(self.error_hinf, 4)}, Hankel "
                                 f"{num(self.error_hankel, 4)}")),
            ("reduced", "hsv"))


@dataclass(frozen=True)
class Realization:
    """A real state-space quadruple (internal working form)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    @property
    def n(self) -> int:
        return self.A.shape[0]

    def to_ss(self, dt=0) -> ct.StateSpace:
        return ct.ss(self.A, self.B, self.C, self.D, dt)


def as_system(sys, func: str) -> tuple[Realization, object]:
    """Validate ``sys`` (finite data) and return its state-space matrices and its ``dt``
    (``0`` continuous; a sampling time, or ``True``, discrete)."""
    if isinstance(sys, ct.TransferFunction):
        sys = ct.tf2ss(sys)
    if not isinstance(sys, ct.StateSpace):
        raise DimensionError(
            f"{func}: sys must be a control.StateSpace or control.TransferFunction, "
            f"got {type(sys).__name__}; build one with control.ss(A, B, C, D)"
        )
    mats = {k: np.array(getattr(sys, k), dtype=float) for k in "ABCD"}
    for name, x in mats.items():
        if not np.all(np.isfinite(x)):
            raise DimensionError(
                f"{func}: sys.{name} has non-finite entries (nan or inf); "
                "check how the model was built"
            )
    return Realization(**mats), (sys.dt if sys.dt else 0)


def sampling_time(dt) -> float:
    """``T`` of a discrete ``dt`` (``True``: 1), ``0.0`` in continuous time."""
    if not dt:
        return 0.0
    return 1.0 if dt is True else float(dt)


def check_order(order, *, n: int, n_unstable: int, func: str) -> int:
    """``order`` must be an integer with ``n_unstable <= order < n``."""
    if isinstance(order, bool) or not isinstance(order, numbers.Integral):
        raise DimensionError(f"{func}: order must be an integer, got {order!r}")
    order = int(order)
    if order >= n:
        raise DimensionError(
            f"{func}: order = {order} must be below the full order {n}; nothing to reduce"
        )
    if order < n_unstable:
        raise DimensionError(
            f"{func}: order = {order} is below the {n_unstable} unstable or marginally stable "
            f"modes, which are kept exactly; ask for order >= {n_unstable}, or lower `offset` "
            "if some of those modes should count as stable"
        )
    return order


def group_of(hsv: np.ndarray, k: int) -> np.ndarray:
    """Indices ``i`` with ``σ_i = σ_k`` (to :data:`GROUP_RTOL`): the multiplicity block of σ_k."""
    return np.flatnonzero(np.abs(hsv - hsv[k]) <= GROUP_RTOL * hsv[k])


def distinct_sum(values: np.ndarray) -> float:
    """Sum of the distinct values of a decreasing array (repeated values counted once)."""
    total, last = 0.0, None
    for v in values:
        if last is None or abs(v - last) > GROUP_RTOL * last:
            total += float(v)
            last = v
    return total


def parallel(a: Realization, b: Realization, *, sign: float = 1.0) -> Realization:
    """Realization of ``a + sign·b`` (block-diagonal state)."""
    A = np.block([[a.A, np.zeros((a.n, b.n))], [np.zeros((b.n, a.n)), b.A]])
    return Realization(A, np.vstack([a.B, b.B]), np.hstack([a.C, sign * b.C]), a.D + sign * b.D)
