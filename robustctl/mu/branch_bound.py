"""Branch and bound on the real parameters: :func:`mu_branch_and_bound` and :class:`MuBranchBound`.

The mixed D,G upper bound can be well above μ when there are many real scalars (the real parameter
box is relaxed by one set of scalings). Following Newlin & Young (1997), "Mixed μ problems and
branch and bound techniques", μ < β is proved by covering the real parameter box
``δ ∈ [−1/β, 1/β]^k`` with sub-boxes and bounding each: a sub-box with centre ``c`` and half-widths
``r`` is re-centred and re-scaled into the LFT

    det(I − M Δ) = det(I − M C) · det(I − M̃ Δ̃),   M̃ = (I − M C)^{-1} M R,   Δ = C + R Δ̃,

with ``C = diag(c)`` on the real blocks (0 on the complex ones) and ``R = diag(r, 1/β …)``. An upper
bound ``μ(M̃) < 1`` proves the sub-box free of singular Δ (pruned); the others are split in two
along the parameter whose block of M̃ couples most (row norm × column norm). Every lower-bound
perturbation Δ̃ of a sub-box maps back to a singular Δ = C + R Δ̃ of M, a certified lower bound
``1/‖Δ‖``; one inside the level (``‖Δ‖ ≤ 1/β``) proves μ ≥ β. β is bisected between the bounds
until their relative gap is below ``tol`` or ``max_boxes`` sub-boxes have been bounded.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from .._summary import Summarized, Summary, num, structure
from .._threads import single_blas_thread
from ..errors import DimensionError, InvalidOptionError, UncertaintyError
from ..progress import log_progress
from ..uncertain import BlockStructure
from . import lower as _lower
from . import upper as _upper
from .bounds import as_structure, check_matrices, mu_bounds
from .layout import Layout, layout_of

__all__ = ["MuBranchBound", "mu_branch_and_bound"]

_log = logging.getLogger("robustctl.mu.branch_bound")
_BATCH = 64  # sub-boxes bounded together (one vectorised upper- and lower-bound call)
_SINGULAR = 1e-8  # σ_min(I − MΔ)/(1 + σ̄(M)σ̄(Δ)) below which Δ is singular (as the lower bound)


@dataclass(frozen=True, repr=False)
class MuBranchBound(Summarized):
    """μ bounds tightened by branch and bound on the real parameters.

    Attributes
    ----------
    upper, lower : float
        ``lower ≤ μ_Δ(M) ≤ upper`` after the refinement.
    initial_upper, initial_lower : float
        The bounds of :func:`robustctl.mu.mu_bounds` it started from.
    boxes : int
        Sub-boxes bounded in all (over every level tested).
    levels : int
        Levels β tested by the bisection.
    delta : ndarray or None
        A singular perturbation with the largest ``1/‖Δ‖`` found (``σ̄`` per block ≤ 1/lower).
    stop_reason : str
        ``"tol"`` (relative gap ≤ tol), ``"max_boxes"`` (budget spent) or ``"zero"`` (μ = 0).
    blocks : BlockStructure
    """

    upper: float
    lower: float
    initial_upper: float
    initial_lower: float
    boxes: int
    levels: int
    delta: np.ndarray | None
    stop_reason: str
    blocks: BlockStructure

    @property
    def gap(self) -> float:
        """Relative gap ``(upper − lower)/upper`` (0 when both vanish)."""
        return 0.0 if self.upper == 0 else (self.upper - self.lower) / self.upper

    @property
    def initial_gap(self) -> float:
        """The relative gap before the refinement."""
        u, lo = self.initial_upper, self.initial_lower
        return 0.0 if u == 0 else (u - lo) / u

    def _summary(self) -> Summary:
        return Summary(
            "μ branch and bound",
            f"μ ∈ [{num(self.lower)}, {num(self.upper)}] (gap {num(100 * self.gap, 2)} %), "
            f"stopped: {self.stop_reason}",
            (("before", f"[{num(self.initial_lower)}, {num(self.initial_upper)}] "
                        f"(gap {num(100 * self.initial_gap, 2)} %)"),
             ("work", f"{self.boxes} boxes, {self.levels} levels"),
             ("blocks", structure(self.blocks))),
            ("delta",))


def _check_options(tol, max_boxes) -> tuple[float, int]:
    try:
        tol_f = float(tol)
    except (TypeError, ValueError):
        tol_f = np.nan
    if not (0.0 < tol_f < 1.0):
        raise InvalidOptionError(f"tol must be a relative gap in (0, 1); got {tol!r}. Try tol=1e-2")
    if isinstance(max_boxes, bool) or not isinstance(max_boxes, (int, np.integer)) or max_boxes < 1:
        raise InvalidOptionError(
            f"max_boxes must be a positive integer; got {max_boxes!r}. Try max_boxes=512"
        )
    return tol_f, int(max_boxes)


def _real_blocks(blocks: BlockStructure) -> list[int]:
    real = [i for i, b in enumerate(blocks) if b.kind == "real"]
    if not real:
        raise UncertaintyError(
            f"blocks {blocks!r} has no real block: branch and bound splits real parameters; "
            "for complex structures the D-scaling bound of mu_bounds is the one to use"
        )
    return real


def _centred(layout: Layout, M, real, beta, lo, hi):
    """(C, row scales of R, M̃) for the sub-boxes ``[lo, hi]`` (n, k) at level β."""
    n = lo.shape[0]
    c, r = 0.5 * (lo + hi), 0.5 * (hi - lo)
    C = np.zeros((n, layout.nr, layout.nc), dtype=complex)
    rs = np.full((n, layout.nr), 1.0 / beta)
    for j, i in enumerate(real):
        rows, cols = layout.rsl[i], layout.csl[i]
        idx = np.arange(rows.stop - rows.start)
        C[:, rows.start + idx, cols.start + idx] = c[:, j : j + 1]
        rs[:, rows] = r[:, j : j + 1]
    A = np.eye(layout.nc) - M[None] @ C
    return C, rs, A


def _split_axis(layout: Layout, Mt, real) -> np.ndarray:
    """Per sub-box, the real parameter whose block couples most in M̃ (row × column norm)."""
    score = np.empty((Mt.shape[0], len(real)))
    for j, i in enumerate(real):
        row = np.linalg.norm(Mt[:, layout.csl[i], :], axis=(1, 2))
        col = np.linalg.norm(Mt[:, :, layout.rsl[i]], axis=(1, 2))
        score[:, j] = row * col
    return np.argmax(score, axis=1)


def _bound_boxes(layout, M, real, beta, lo, hi, rng):
    """Bound a batch of sub-boxes: (upper bounds of M̃, split axes, singular Δ's and their norms)."""
    C, rs, A = _centred(layout, M, real, beta, lo, hi)
    at_centre = _lower.singular_residual(M[None].repeat(lo.shape[0], axis=0), C) <= _SINGULAR
    ok = ~at_centre
    ub = np.full(lo.shape[0], np.inf)
    axis = np.zeros(lo.shape[0], dtype=int)
    found = [C[j] for j in np.flatnonzero(at_centre)]
    if np.any(ok):
        Mt = (
            np.linalg.solve(A[ok], np.broadcast_to(M, (int(ok.sum()), *M.shape)))
            * rs[ok][:, None, :]
        )
        sol = _upper.upper_bound(layout, Mt)
        low = _lower.lower_bound(
            layout, Mt, rng=rng, starts=_upper.start_vectors(layout, Mt, sol), restarts=2
        )
        ub[ok], axis[ok] = sol.upper, _split_axis(layout, Mt, real)
        for j, val, dt in zip(np.flatnonzero(ok), low.lower, low.delta, strict=True):
            if val > 0:
                found.append(C[j] + rs[j][:, None] * dt)
    deltas = [d for d in found if _lower.singular_residual(M[None], d[None])[0] <= _SINGULAR]
    norms = [float(_lower.block_norms(layout, d[None]).max()) for d in deltas]
    return ub, axis, deltas, norms


def _test_level(layout, M, real, beta, budget, rng):
    """Is μ < β? ("clear" | "singular" | "budget", boxes used, best (norm, Δ) found or None)."""
    k = len(real)
    # The whole box never clears (its bound is the initial upper bound over β > 1): start from
    # its halves along the most coupled parameter of M.
    first = int(_split_axis(layout, M[None], real)[0])
    lo, hi = np.full(k, -1.0 / beta), np.full(k, 1.0 / beta)
    mid_lo, mid_hi = lo.copy(), hi.copy()
    mid_lo[first] = mid_hi[first] = 0.0
    queue_lo, queue_hi = [lo, mid_lo], [mid_hi, hi]
    used, best = 0, None
    while queue_lo:
        if used >= budget:
            return "budget", used, best
        take = min(len(queue_lo), _BATCH, budget - used)
        lo, hi = np.array(queue_lo[:take]), np.array(queue_hi[:take])
        del queue_lo[:take], queue_hi[:take]
        used += take
        ub, axis, deltas, norms = _bound_boxes(layout, M, real, beta, lo, hi, rng)
        for nrm, d in zip(norms, deltas, strict=True):
            if nrm > 0 and (best is None or nrm < best[0]):
                best = (nrm, d)
        if best is not None and best[0] <= (1.0 + 1e-12) / beta:
            return "singular", used, best
        for j in np.flatnonzero(ub >= 1.0):
            mid = 0.5 * (lo[j, axis[j]] + hi[j, axis[j]])
            left_hi, right_lo = hi[j].copy(), lo[j].copy()
            left_hi[axis[j]], right_lo[axis[j]] = mid, mid
            queue_lo += [lo[j], right_lo]
            queue_hi += [left_hi, hi[j]]
    return "clear", used, best


def mu_branch_and_bound(
    M,
    blocks,
    *,
    tol: float = 1e-2,
    max_boxes: int = 512,
    seed: int = 0,
    verbose: bool = False,
) -> MuBranchBound:
    """Tighten the mixed-μ bounds of one matrix by branch and bound on its real parameters.

    Starts from :func:`robustctl.mu.mu_bounds` and bisects the level β between the bounds; each
    level is decided by covering the real parameter box with sub-boxes, each re-centred and
    re-scaled into an LFT and bounded by the mixed upper bound (pruned when below 1) and by the
    lower bound (every singular Δ found raises the lower bound). Newlin & Young (1997).

    Parameters
    ----------
    M : (Σcols, Σrows) array_like
        The matrix closing the loop with Δ (MATLAB ``mussv`` convention), e.g. ``M(jω)`` at the
        peak of :func:`robustctl.mu.mussv`.
    blocks : BlockStructure or list of block tuples
        Must contain at least one real block; complex blocks are bounded, not split.
    tol : float
        Stop when ``(upper − lower)/upper ≤ tol``.
    max_boxes : int
        Budget of sub-boxes bounded over all levels; the bounds reached so far are returned.
    seed : int
        Seed of the lower bound's random starts.
    verbose : bool
        Print each level on stderr (logger ``robustctl.mu.branch_bound``).

    Returns
    -------
    MuBranchBound

    Raises
    ------
    DimensionError
        M is not one matrix matching the block sizes, or has NaN/inf entries.
    UncertaintyError
        No real block in ``blocks``.
    InvalidOptionError
        ``tol`` not in (0, 1), or ``max_boxes`` not a positive integer.

    Examples
    --------
    Here ``det(I − MΔ) = 1 − 1.25 δ²`` on ``δ_2 = −δ_1 = δ``, so μ = √1.25 ≈ 1.118034:

    >>> import numpy as np
    >>> M = np.array([[0.5, 1.0], [-1.0, 0.5]])
    >>> r = mu_branch_and_bound(M, [("real", 1), ("real", 1)], tol=1e-3)
    >>> round(r.lower, 6), round(r.upper, 6), r.stop_reason
    (1.118034, 1.118034, 'tol')
    """
    tol, max_boxes = _check_options(tol, max_boxes)
    bs = as_structure(blocks)
    real = _real_blocks(bs)
    M = check_matrices(M, bs)
    if M.ndim != 2:
        raise DimensionError(
            f"mu_branch_and_bound takes one matrix; got shape {M.shape} (refine at one frequency)"
        )
    start = mu_bounds(M, bs, seed=seed)
    layout = layout_of(bs)
    rng = np.random.default_rng(seed)
    low, up, delta = start.lower, start.upper, start.delta
    used = levels = 0
    reason = "zero" if up == 0 else "tol"
    with single_blas_thread():
        while up > 0 and up - low > tol * up:
            if used >= max_boxes:
                reason = "max_boxes"
                break
            # First try just above the lower bound (often exact, and then one level settles it),
            # with a quarter of the budget; then bisect.
            if levels == 0 and low > 0:
                beta, budget = low / (1.0 - 0.5 * tol), max(max_boxes // 4, 1)
            else:
                beta, budget = 0.5 * (low + up), max_boxes - used
            verdict, n, best = _test_level(layout, M, real, beta, budget, rng)
            used, levels = used + n, levels + 1
            if best is not None and 1.0 / best[0] > low:
                low, delta = 1.0 / best[0], best[1]
            if verdict == "clear":
                up = beta
            log_progress(_log, f"level β={beta:.6g}: {verdict} after {n} boxes; "
                         f"μ ∈ [{low:.6g}, {up:.6g}]", verbose=verbose)
            if verdict == "budget" and used >= max_boxes:
                reason = "max_boxes"
                break
    return MuBranchBound(
        upper=float(up),
        lower=float(low),
        initial_upper=float(start.upper),
        initial_lower=float(start.lower),
        boxes=used,
        levels=levels,
        delta=delta,
        stop_reason=reason,
        blocks=bs,
    )
