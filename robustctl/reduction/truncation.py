"""Balanced truncation by the square-root method (Tombs & Postlethwaite; Laub et al.), and its
singular-perturbation variant that matches the DC gain (Liu & Anderson 1989).

Discrete time: balanced with the discrete Gramians and truncated directly; the truncated model
is stable and ``‖G − G_r‖∞ <= 2 Σ_{i>k} σ_i`` on the unit circle (Al-Saggaf & Franklin 1987).
The singular perturbation sets the fast states to their discrete steady state ``x2 = A21 x1 +
A22 x2 + B2 u`` (``z = 1``), with the same bound (Al-Saggaf & Franklin 1988).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._backends import require
from ..errors import InvalidOptionError
from ._common import Realization, Reduction, distinct_sum
from ._driver import StableReduction, reduce, tail
from .gramians import balance

__all__ = ["balanced_truncation"]

Match = Literal["infinity", "dc"]


def _truncate(stable: Realization, k: int, tol: float | None, T: float) -> StableReduction:
    bal = balance(stable, max_order=k, tol=tol, discrete=T > 0)
    r = bal.sys.n
    # Enns/Glover: ‖G − G_r‖∞ <= 2 Σ_{i>r} σ_i over distinct values; σ_{r+1} bounds any order-r fit.
    return StableReduction(bal.sys, bal.hsv, tail(bal.hsv, r), 2.0 * distinct_sum(bal.hsv[r:]))


def _residualize(stable: Realization, k: int, tol: float | None, T: float) -> StableReduction:
    """Singular perturbation of the balanced realization: the fast states x2 set to their
    steady state ``x2 = −A22⁻¹ (A21 x1 + B2 u)``, so ``G_r(0) = G(0)``; the same bound
    ``2 Σ_{i>r} σ_i`` holds (Liu & Anderson 1989). Discrete time (``T > 0``): ``x2 = (I −
    A22)⁻¹ (A21 x1 + B2 u)``, so ``G_r(1) = G(1)``."""
    bal = balance(stable, max_order=stable.n, tol=tol, discrete=T > 0)  # minimal, all states
    full, r = bal.sys, min(k, bal.sys.n)
    A, B, C, D = full.A, full.B, full.C, full.D
    A11, A12, A21, A22 = A[:r, :r], A[:r, r:], A[r:, :r], A[r:, r:]
    B1, B2, C1, C2 = B[:r], B[r:], C[:, :r], C[:, r:]
    if r < full.n and T > 0:
        # A22 of a discrete balanced stable realization is stable (Al-Saggaf & Franklin 1988):
        # I − A22 is invertible
        X = np.linalg.solve(np.eye(full.n - r) - A22, np.hstack([A21, B2]))
        Xa, Xb = X[:, :r], X[:, r:]
        red = Realization(A11 + A12 @ Xa, B1 + A12 @ Xb, C1 + C2 @ Xa, D + C2 @ Xb)
    elif r < full.n:
        # A22 of a balanced stable realization is stable (Pernebo & Silverman 1982), hence
        # invertible
        X = np.linalg.solve(A22, np.hstack([A21, B2]))
        Xa, Xb = X[:, :r], X[:, r:]
        red = Realization(A11 - A12 @ Xa, B1 - A12 @ Xb, C1 - C2 @ Xa, D - C2 @ Xb)
    else:
        red = Realization(A11, B1, C1, D.copy())
    return StableReduction(red, bal.hsv, tail(bal.hsv, r), 2.0 * distinct_sum(bal.hsv[r:]))


def balanced_truncation(
    sys,
    order: int,
    *,
    match: Match = "infinity",
    offset: float | None = None,
    alpha: float | None = None,
    tol: float | None = None,
    measure: bool = True,
) -> Reduction:
    """Reduce a system by square-root balanced truncation or residualization.

    The unstable and marginally stable modes (``Re p >= -offset·max(1, |p|)``, or
    ``Re p >= alpha`` with the absolute boundary; discrete time: ``|p| >= 1 − offset`` or
    ``|p| >= alpha``) are split off by an additive decomposition and
    kept exactly; the stable part is balanced from the Cholesky factors of its Gramians and
    reduced. ``match="infinity"`` truncates the balanced states (``D`` kept: exact at high
    frequency); ``match="dc"`` residualizes them (singular perturbation approximation, MATLAB
    ``balred`` with ``StateProjection = 'MatchDC'``: exact at DC). Both are stable and share the
    a-priori bound ``σ_{k+1} <= ‖G − G_r‖∞ <= 2 Σ_{i>k} σ_i`` (distinct Hankel singular values
    ``σ`` of the stable part, ``k`` its reduced order). A discrete-time system is balanced with
    its discrete Gramians; ``match="dc"`` is then exact at ``z = 1`` and the bound holds on the
    unit circle.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        Continuous- or discrete-time system with finite data.
    order : int
        Order of the reduced model, unstable part included: ``n_unstable <= order < n``.
    match : {"infinity", "dc"}
        Where the reduced model is exact: truncation (``G_r(∞) = G(∞)``) or singular
        perturbation (``G_r(0) = G(0)`` for the stable part; the kept unstable part is exact).
    offset : float, optional
        Relative stability margin of the stable/unstable split (default 1e-8; discrete time: in
        ``[0, 1)``).
    alpha : float, optional
        Absolute stability boundary ``<= 0`` instead (MATLAB/SLICOT ``ALPHA``): modes with
        ``Re p < alpha`` are reduced, the others kept; discrete time: a radius in ``[0, 1]``.
        Give ``offset`` or ``alpha``, not both.
    tol : float, optional
        Hankel singular values below ``tol·σ1`` (default ``n·eps``) mark uncontrollable or
        unobservable modes, always removed; the result can then have fewer states than ``order``.
    measure : bool
        Measure ``‖G − G_r‖∞`` and ``‖G − G_r‖_H`` (set False to skip the AB13DD call).

    Returns
    -------
    Reduction

    Raises
    ------
    DimensionError
        If ``order`` is out of range, ``sys`` has non-finite data, or ``offset`` / ``alpha``
        is out of range.
    InvalidOptionError
        If ``match`` is not one of the choices, or both ``offset`` and ``alpha`` are given.
    SolverError
        If a SLICOT routine fails.

    Examples
    --------
    >>> import control as ct
    >>> G = ct.tf([6.0], [1.0, 6.0, 11.0, 6.0])  # 6/((s+1)(s+2)(s+3))
    >>> red = balanced_truncation(G, 1)
    >>> red.hsv.round(4)
    array([0.6412, 0.1539, 0.0127])
    >>> red.order, round(red.error_lower_bound, 4), round(red.error_upper_bound, 4)
    (1, 0.1539, 0.3331)
    >>> round(red.error_hinf, 4)
    0.2857
    >>> spa = balanced_truncation(G, 1, match="dc")
    >>> round(float(ct.dcgain(spa.reduced)), 12), round(spa.error_upper_bound, 4)
    (1.0, 0.3331)
    """
    if match not in ("infinity", "dc"):
        raise InvalidOptionError(
            f"balanced_truncation: match must be 'infinity' (truncation) or 'dc' (singular "
            f"perturbation); got {match!r}"
        )
    require("slycot", "balanced truncation (SB03OD Gramian factors)")
    return reduce(
        sys,
        order,
        _truncate if match == "infinity" else _residualize,
        func="balanced_truncation",
        method="balanced_truncation" if match == "infinity" else "singular_perturbation",
        offset=offset,
        alpha=alpha,
        tol=tol,
        measure=measure,
    )
