"""Glover's optimal Hankel-norm approximation (Glover 1984, §6 and §9).

For a balanced minimal stable ``G`` with ``Σ = diag(Σ1, σ I_r)``, ``σ = σ_{k+1}`` of multiplicity
``r`` and ``Σ1`` holding every other Hankel singular value, the all-pass dilation

    Γ  = Σ1² − σ² I
    Â  = Γ⁻¹ (σ² A11' + Σ1 A11 Σ1 − σ C1' U B1'),   B̂ = Γ⁻¹ (Σ1 B1 + σ C1' U)
    Ĉ  = C1 Σ1 + σ U B1',                           D̂ = D − σ U,   with B2 = −C2' U

gives ``‖G − Ĝ‖∞ = σ`` exactly (Glover 1984, Thm 6.3). ``Â`` has ``k`` stable modes (the
``σ_i > σ``) and ``n − k − r`` antistable ones; the stable part ``G_h`` of ``Ĝ`` is the optimal
Hankel-norm approximation, ``‖G − G_h‖_H = σ_{k+1}``. Its constant term is then chosen from the
antistable part ``F``: ``F(−s)`` is stable with Hankel singular values
``σ_i(F(−s)) <= σ_{i+k+r}(G)`` (Glover 1984, §9), and removing them one distinct value at a time
(each step again an exact all-pass error) down to order zero leaves a constant ``D0`` with
``‖F − D0‖∞ <= Σ σ_i(F(−s))``, hence ``‖G − G_h − D0‖∞ <= σ_{k+1} + Σ σ_i(F(−s)) <= Σ_{i>k} σ_i``.
The reported upper bound is the middle term, accumulated from the values actually removed: it
stays valid when two Hankel singular values are close without being merged into one group.
"""

from __future__ import annotations

import numpy as np

from .._backends import require
from .._bilinear import to_continuous, to_discrete
from ..errors import SolverError
from ..stability import pole_stability
from ._common import Realization, Reduction, distinct_sum, group_of
from ._driver import StableReduction, reduce, tail
from ._split import additive_split
from .gramians import balance

__all__ = ["hankel_norm_approx"]


def allpass_dilation(bal: Realization, hsv: np.ndarray, group: np.ndarray) -> Realization:
    """Glover's ``Ĝ`` (order ``n − r``) removing the Hankel singular value ``hsv[group]``."""
    keep = np.setdiff1d(np.arange(bal.n), group)
    sigma = float(np.mean(hsv[group]))
    A11 = bal.A[np.ix_(keep, keep)]
    B1, C1 = bal.B[keep], bal.C[:, keep]
    B2, C2 = bal.B[group], bal.C[:, group]
    S1 = hsv[keep]
    # B2 B2' = C2' C2 in a balanced realization, so U = -C2 (B2')^+ solves B2 = -C2' U (UU' <= I).
    U = -C2 @ np.linalg.pinv(B2.T)
    gamma = (S1 - sigma) * (S1 + sigma)  # Σ1² − σ², without cancellation
    # Glover's Â has diagonal Gramians Σ1Γ⁻¹ and Σ1Γ, scaled by up to σ1/σ_n; the similarity
    # diag(|Γ|^½) makes them ±Σ1, so the entries stay of the size of A11 and the later Schur
    # split does not lose the small Hankel singular values.
    root = np.sqrt(np.abs(gamma))
    sgn = np.sign(gamma)[:, None]
    M = sigma**2 * A11.T + S1[:, None] * A11 * S1[None, :] - sigma * C1.T @ U @ B1.T
    A = sgn * M / np.outer(root, root)
    B = sgn * (S1[:, None] * B1 + sigma * C1.T @ U) / root[:, None]
    C = (C1 * S1[None, :] + sigma * U @ B1.T) / root[None, :]
    return Realization(A, B, C, bal.D - sigma * U)


# In a square-root balanced realization, rounding of size eps·σ1 in the Gramian factors becomes a
# relative error of about eps·σ1/σ_i in the state of σ_i; Glover's dilation then divides by
# σ_i² − σ². Below √eps·σ1 (1.5e-8 relative) the dilation of such states is rounding, not theory:
# on a D-K controller with values 1.3e-13 and 1.1e-13 (relative 7e-15) it produced a pole at
# +2e5 where theory guarantees stability, on some BLAS kernels and not others. Those values are
# truncated instead (balanced-truncation bound 2σ_i each), which costs at most 2n√eps·σ1 of bound.
RELIABLE_RTOL = float(np.sqrt(np.finfo(float).eps))


def _constant_term(F: Realization, tol: float | None) -> tuple[np.ndarray, float]:
    """``D0`` and the bound ``β`` with ``‖F − D0‖∞ <= β`` for an antistable ``F``.

    ``β`` is the sum of the Hankel singular values removed step by step (each step is an exact
    all-pass error) plus twice those truncated as non-minimal or below :data:`RELIABLE_RTOL`;
    in exact arithmetic it is at most the sum of the distinct Hankel singular values of
    ``F(−s)``. Accumulating the values actually removed keeps the bound valid when two values are
    close but not merged into one group.
    """
    H = Realization(-F.A, F.B, -F.C, F.D)  # F(−s), stable
    beta = 0.0
    step_tol = max(RELIABLE_RTOL, 0.0 if tol is None else tol)
    while H.n:
        bal = balance(H, max_order=H.n, tol=step_tol)
        n = bal.n_minimal
        beta += 2.0 * float(np.sum(bal.hsv[n:]))
        if n == 0:
            break
        s = bal.hsv[:n]
        group = group_of(s, n - 1)
        beta += float(np.mean(s[group]))
        # Removing the smallest value leaves Γ > 0: the dilation is stable, no antistable part.
        H = allpass_dilation(bal.sys, s, group)
        verdict = pole_stability(H.A)
        if not verdict.stable:
            raise SolverError(
                "hankel_norm_approx: the all-pass dilation that fixes the constant term is not "
                f"stable ({verdict.describe()}), against theory: Hankel singular values near "
                f"{float(np.mean(s[group])):.3e} cannot be separated numerically; try another "
                "order or a larger `tol`"
            )
    return H.D, beta


def _hankel(stable: Realization, k: int, tol: float | None, T: float) -> StableReduction:
    if T > 0:
        return _hankel_discrete(stable, k, tol, T)
    bal = balance(stable, max_order=stable.n, tol=tol)
    hsv, n_min = bal.hsv, bal.n_minimal
    dropped = 2.0 * distinct_sum(hsv[n_min:])  # truncated non-minimal part (numerically zero)
    if k >= n_min:
        return StableReduction(bal.sys, hsv, tail(hsv, n_min), dropped)
    s = hsv[:n_min]
    group = group_of(s, k)
    n_keep = int(group[0])  # the σ_i strictly above σ_{k+1}
    parts = additive_split(allpass_dilation(bal.sys, s, group), lambda re, im: re < 0)
    if parts.first.n != n_keep:
        raise SolverError(
            f"hankel_norm_approx: the all-pass dilation has {parts.first.n} stable modes where "
            f"theory gives {n_keep}; the Hankel singular values near σ_{k + 1} = {s[k]:.3e} are "
            "too close to separate numerically; try another order"
        )
    F = Realization(parts.second.A, parts.second.B, parts.second.C, parts.first.D)
    D0, beta = _constant_term(F, tol)
    red = Realization(parts.first.A, parts.first.B, parts.first.C, D0)
    # ‖G − G_r‖∞ <= ‖G − Ĝ‖∞ + ‖F − D0‖∞ = σ_{k+1} + β (+ the truncated non-minimal part)
    return StableReduction(red, hsv, float(s[k]), float(s[k]) + beta + dropped)


def _hankel_discrete(stable: Realization, k: int, tol: float | None,
                     T: float) -> StableReduction:
    """The discrete case through the bilinear map (:mod:`robustctl._bilinear`): it keeps the
    Hankel singular values, the Hankel norm and the L-infinity norm of the error, so the
    continuous construction's ``‖G − G_r‖_H = σ_{k+1}`` and its bounds carry over unchanged
    (Glover 1984, §10)."""
    cont = Realization(*to_continuous(stable.A, stable.B, stable.C, stable.D, T))
    out = _hankel(cont, k, tol, 0.0)
    red = Realization(*to_discrete(out.sys.A, out.sys.B, out.sys.C, out.sys.D, T))
    return StableReduction(red, out.hsv, out.lower, out.upper)


def hankel_norm_approx(
    sys,
    order: int,
    *,
    offset: float | None = None,
    alpha: float | None = None,
    tol: float | None = None,
    measure: bool = True,
) -> Reduction:
    """Optimal Hankel-norm approximation of a system (Glover 1984).

    The unstable and marginally stable modes (``Re p >= -offset·max(1, |p|)``, or
    ``Re p >= alpha`` with the absolute boundary; discrete time: ``|p| >= 1 − offset`` or
    ``|p| >= alpha``) are split off by an additive decomposition and
    kept exactly. The stable part ``G`` is replaced by the stable part
    ``G_h`` of Glover's all-pass dilation, so that ``‖G − G_h‖_H = σ_{k+1}`` (the least possible
    for order ``k``), with the constant term chosen for
    ``σ_{k+1} <= ‖G − G_r‖∞ <= σ_{k+1} + Σ σ_i(F(−s)) <= Σ_{i>k} σ_i`` (distinct values;
    ``F`` is the antistable part of the all-pass dilation, see the module notes). The middle term
    is reported as ``error_upper_bound``. A discrete-time stable part is approximated through
    the bilinear map ``s = (2/dt)(z − 1)/(z + 1)``, which keeps the Hankel singular values, the
    Hankel norm and the peak gain on the unit circle, so the same statements hold.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        Continuous- or discrete-time system with finite data.
    order : int
        Order of the reduced model, unstable part included: ``n_unstable <= order < n``. When
        ``σ_k = σ_{k+1}`` the order drops to the number of values above the repeated one.
    offset : float, optional
        Relative stability margin of the stable/unstable split (default 1e-8; discrete time: in
        ``[0, 1)``).
    alpha : float, optional
        Absolute stability boundary ``<= 0`` instead (MATLAB/SLICOT ``ALPHA``): modes with
        ``Re p < alpha`` are reduced, the others kept; discrete time: a radius in ``[0, 1]``.
        Give ``offset`` or ``alpha``, not both.
    tol : float, optional
        Hankel singular values below ``tol·σ1`` (default ``n·eps``) mark uncontrollable or
        unobservable modes, removed first (minimal balanced realization).
    measure : bool
        Measure ``‖G − G_r‖∞`` and ``‖G − G_r‖_H`` (set False to skip).

    Returns
    -------
    Reduction

    Raises
    ------
    DimensionError
        If ``order`` is out of range, ``sys`` has non-finite data, or ``offset`` / ``alpha``
        is out of range.
    SolverError
        If SLICOT fails or Hankel singular values near ``σ_{k+1}`` cannot be told apart.

    Examples
    --------
    >>> import control as ct
    >>> G = ct.tf([6.0], [1.0, 6.0, 11.0, 6.0])  # σ = 0.6412, 0.1539, 0.0127
    >>> red = hankel_norm_approx(G, 1)
    >>> round(red.error_hankel, 4), round(red.error_lower_bound, 4)  # both σ_2
    (0.1539, 0.1539)
    >>> round(red.error_hinf, 4), round(red.error_upper_bound, 4)  # both <= σ_2 + σ_3 = 0.1666
    (0.1628, 0.1628)
    """
    require("slycot", "Hankel-norm approximation (SB03OD Gramian factors)")
    return reduce(
        sys,
        order,
        _hankel,
        func="hankel_norm_approx",
        method="hankel_norm",
        offset=offset,
        alpha=alpha,
        tol=tol,
        measure=measure,
    )
