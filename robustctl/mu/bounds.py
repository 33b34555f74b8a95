"""μ bounds of one constant matrix: :func:`mu_bounds` and its result :class:`MuBounds`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._summary import Summarized, Summary, num, structure
from .._threads import single_blas_thread
from .._validate import choice
from ..errors import DimensionError, UncertaintyError
from ..uncertain import BlockStructure
from . import lower as _lower
from . import upper as _upper
from ._smooth import _g_linear
from .layout import Layout, layout_of

__all__ = ["MuBounds", "as_structure", "check_matrices", "mu_bounds", "per_block", "scalings"]

Method = Literal["fast", "lmi"]


@dataclass(frozen=True, repr=False)
class MuBounds(Summarized):
    """Upper and lower bounds of μ_Δ(M) with their certificates.

    Attributes
    ----------
    upper, lower : float
        ``lower ≤ μ_Δ(M) ≤ upper``.
    D, D_right, G : ndarray
        The upper-bound certificate in LMI form,
        ``Mᴴ D M + j (G M − Mᴴ Gᴴ) − upper² D_right ≼ 0``: ``D`` (Σcols × Σcols) acts on M's rows,
        ``D_right`` (Σrows × Σrows) on its columns, ``G`` (Σrows × Σcols) is zero off the real
        blocks.
    delta : ndarray or None
        Perturbation in the block structure with ``σ̄(delta) = 1/lower`` and ``det(I − M delta) = 0``
        (``None`` when ``lower == 0``).
    dscales : tuple
        Per block, the similarity scaling ``D̂_i = D_i^{1/2}`` (so that for complex structures
        ``upper = σ̄(D̂_c M D̂_r^{-1})``): a positive float for a full block, an ``n × n`` Hermitian
        positive definite matrix for a scalar block repeated ``n`` times. Normalised so that the
        LAST block's scale is 1 (its (1, 1) entry when it is a repeated scalar).
    gscales : tuple
        Per block, ``G_i`` (``n × n`` Hermitian) for real blocks, ``None`` for complex ones.
    residual : float
        ``σ_min(I − M delta)/(1 + σ̄(M) σ̄(delta))`` (0 when there is no delta).
    blocks : BlockStructure
    method : str
    """

    upper: float
    lower: float
    D: np.ndarray
    D_right: np.ndarray
    G: np.ndarray
    delta: np.ndarray | None
    dscales: tuple
    gscales: tuple
    residual: float
    blocks: BlockStructure
    method: str = "fast"

    @property
    def gap(self) -> float:
        """Relative gap ``(upper − lower)/upper`` (0 when both vanish)."""
        return 0.0 if self.upper == 0 else (self.upper - self.lower) / self.upper

    def _summary(self) -> Summary:
        delta = ("none (lower bound 0)" if self.delta is None else
                 f"σ̄ = {num(1.0 / self.lower) if self.lower else 'inf'}, residual "
                 f"{num(self.residual, 2)}")
        return Summary(
            "μ bounds",
            f"μ ∈ [{num(self.lower)}, {num(self.upper)}] (gap {num(100 * self.gap, 2)} %)",
            (("blocks", structure(self.blocks)), ("method", self.method),
             ("destabilising Δ", delta)),
            ("D", "D_right", "G", "delta", "dscales", "gscales"))


def as_structure(blocks) -> BlockStructure:
    """``blocks`` as a :class:`BlockStructure` (UncertaintyError naming the bad block otherwise)."""
    if isinstance(blocks, BlockStructure):
        return blocks
    if blocks is None:
        raise UncertaintyError(
            "blocks is None; give a BlockStructure such as [('real', 1), ('full', 1, 2)]"
        )
    return BlockStructure(list(blocks))


def _size_message(axis: str, sizes: list[int], total: int, blocks: BlockStructure) -> str:
    edges = np.cumsum(sizes)
    over = np.flatnonzero(edges > total)
    if over.size:
        i = int(over[0])
        return (
            f"block {i} {blocks[i].spec()!r}{_name(blocks[i])} needs {axis} {edges[i] - sizes[i]}.."
            f"{edges[i] - 1} of M, which has only {total}"
        )
    return (
        f"the blocks cover {edges[-1]} {axis} of M but M has {total}; "
        "a block is missing or too small"
    )


def _name(block) -> str:
    return f" ({block.name!r})" if block.name else ""


def check_matrices(M, blocks: BlockStructure, argname: str = "M") -> np.ndarray:
    """Validate a matrix or stack (…, Σcols, Σrows) against ``blocks``; return a complex array."""
    M = np.asarray(M)
    if M.ndim < 2:
        raise DimensionError(
            f"{argname} must be a matrix (or a stack of matrices); got shape {M.shape}"
        )
    if not (np.issubdtype(M.dtype, np.number)):
        raise DimensionError(f"{argname} must be numeric; got dtype {M.dtype}")
    p, m = M.shape[-2:]
    cols = [b.cols for b in blocks]
    rows = [b.rows for b in blocks]
    for axis, sizes, total in (("rows", cols, p), ("columns", rows, m)):
        if sum(sizes) != total:
            raise DimensionError(
                f"{argname} is {p}×{m} but the block sizes do not add up: "
                f"{_size_message(axis, sizes, total, blocks)}. M must be Σcols × Σrows = "
                f"{blocks.m_shape} for {blocks!r} (MATLAB mussv convention: Δ is Σrows × Σcols)"
            )
    bad = ~np.isfinite(M)
    if np.any(bad):
        idx = np.argwhere(bad)[0][-2:]
        i = next(k for k, s in enumerate(blocks.delta_cols()) if s.start <= idx[0] < s.stop)
        raise DimensionError(
            f"{argname} has NaN or infinite entries (first at row {idx[0]}, column {idx[1]}, "
            f"in the rows "
            f"of block {i} {blocks[i].spec()!r}{_name(blocks[i])}); evaluate M where it is finite"
        )
    return M.astype(complex)


def scalings(layout: Layout, sol: _upper.UpperSolution, n: int):
    """Certificate matrices and per-block scales of the ``n``-th matrix of an upper solution."""
    theta = sol.theta[n : n + 1]
    lin, _ = _g_linear(layout, theta)
    lc, lr = layout.unpack_l(lin)
    lc, lr = lc[0], lr[0]
    d_c, d_r = lc @ lc.conj().T, lr @ lr.conj().T
    g = lr @ (layout.unpack_g(lin)[0] * sol.g_scale[n]) @ lc.conj().T
    dsc, gsc = per_block(layout, d_c, g)
    return d_c, d_r, g, dsc, gsc


def per_block(layout: Layout, d_c: np.ndarray, g: np.ndarray) -> tuple[tuple, tuple]:
    """Per-block similarity scalings D_i^{1/2} (last block = 1) and G_i from the LMI matrices."""
    dsc, gsc = [], []
    for i, blk in enumerate(layout.blocks):
        cs, rs = layout.csl[i], layout.rsl[i]
        if blk.is_scalar:
            w, v = np.linalg.eigh(0.5 * (d_c[cs, cs] + d_c[cs, cs].conj().T))
            dsc.append((v * np.sqrt(np.maximum(w, 0.0))) @ v.conj().T)
        else:
            dsc.append(float(np.sqrt(max(d_c[cs.start, cs.start].real, 0.0))))
        gsc.append(0.5 * (g[rs, cs] + g[rs, cs].conj().T) if blk.kind == "real" else None)
    last = dsc[-1] if np.ndim(dsc[-1]) == 0 else dsc[-1][0, 0].real
    return tuple(d / last for d in dsc), tuple(gsc)


def mu_bounds(
    M,
    blocks,
    *,
    method: Method = "fast",
    restarts: int = 6,
    samples: int = 128,
    seed: int = 0,
    polish: bool = True,
    polish_starts: int = 3,
) -> MuBounds:
    """Upper and lower bounds of the structured singular value μ_Δ(M).

    Parameters
    ----------
    M : (Σcols, Σrows) array_like
        The matrix closing the loop with Δ (MATLAB ``mussv`` convention).
    blocks : BlockStructure or list of block tuples
        Real scalars, complex scalars (possibly repeated) and full complex blocks.
    method : {"fast", "lmi"}
        Upper-bound route: the vectorised D,G optimisation, or LMIs through cvxpy + Clarabel.
    restarts : int
        Random starts of the power iteration (seeded by ``seed``), besides the one from the upper
        bound's optimal direction.
    samples : int
        With real blocks: random structured starts of the projection onto det(I − MΔ) = 0.
    polish : bool
        Run the local ascent (SLSQP) on the lower bound, from the ``polish_starts`` best candidates.

    Returns
    -------
    MuBounds

    Raises
    ------
    DimensionError
        M's shape does not match the block sizes (the message names the block), or NaN/inf entries.
    UncertaintyError
        An empty or invalid block structure.
    InvalidOptionError
        ``method`` is not one of the choices above.

    Examples
    --------
    >>> import numpy as np
    >>> r = mu_bounds(np.array([[2, 2], [-1, -1]]), [("complex", 1), ("complex", 1)])
    >>> round(r.upper, 6), round(r.lower, 6)
    (3.0, 3.0)
    >>> np.round(np.diag(r.delta).real, 6)
    array([ 0.333333, -0.333333])
    """
    choice("method", method, ("fast", "lmi"))
    blocks = as_structure(blocks)
    M = check_matrices(M, blocks)
    if M.ndim != 2:
        raise DimensionError(
            f"mu_bounds takes one matrix; got shape {M.shape} (use mussv for a stack)"
        )
    layout = layout_of(blocks)
    with single_blas_thread():
        sol = _upper.upper_bound(layout, M[None])
        starts = _upper.start_vectors(layout, M[None], sol)
        low = _lower.lower_bound(
            layout,
            M[None],
            rng=np.random.default_rng(seed),
            starts=starts,
            restarts=restarts,
            samples=samples,
            keep=max(polish_starts, 512),
        )
        lower, delta = float(low.lower[0]), low.delta[0]
        if polish:
            for val, cand in zip(
                low.pool_lower[0, :polish_starts], low.pool_delta[0, :polish_starts], strict=True
            ):
                if val > 0:
                    got, d = _lower.polish(layout, M, cand)
                    if got > lower:
                        lower, delta = got, d
    d_c, d_r, g, dsc, gsc = scalings(layout, sol, 0)
    upper = float(sol.upper[0])
    if method == "lmi":
        from .upper_lmi import lmi_upper_bound

        ref = lmi_upper_bound(M, blocks)
        upper, d_c, d_r, g = ref.upper, ref.D, ref.D_right, ref.G
        dsc, gsc = per_block(layout, d_c, g)
    residual = float(_lower.singular_residual(M[None], delta[None])[0]) if lower > 0 else 0.0
    return MuBounds(
        upper=upper,
        lower=lower,
        D=d_c,
        D_right=d_r,
        G=g,
        delta=delta if lower > 0 else None,
        dscales=dsc,
        gscales=gsc,
        residual=residual,
        blocks=blocks,
        method=method,
    )
