"""Structured reduction of an LFT: the repetitions of scalar Δ blocks that ``F_u`` does not need.

Used by the kernel after every interconnection of static LFTs (MATLAB's umat keeps its
uncertain matrices reduced the same way) and, with the states as one more repeated scalar block
(``1/s``), by :meth:`UncertainSystem.simplify <robustctl.uncertain.UncertainSystem.simplify>`.
"""

from __future__ import annotations

import numpy as np

from ..lft import blkdiag

__all__ = ["reduce_lft"]

# Relative size (on unit-norm directions) below which a direction of an LFT is treated as absent
# when removing redundant channels: ~1e6 × machine epsilon leaves room for the rounding of the
# products and projections, and a direction this small changes F_u by no more than that.
_REDUCE_RTOL = 1e-10


def _blkdiag_list(mats) -> np.ndarray:
    out = np.zeros((0, 0))
    for m in mats:
        out = blkdiag(out, m)
    return out


def reduce_lft(A, B, C, D, sizes, full):
    """Remove the repetitions of scalar Δ blocks that ``F_u`` does not need (exact).

    The LFT is ``D + C Δ (I − A Δ)⁻¹ B`` with ``Δ = diag(Δ_j)``; block ``j`` is
    ``sizes[j] = (rows, cols)``, a full block when ``full[j]``, else ``δ_j I``.

    With V a block-structured subspace of the y_Δ channels that contains range(B) and satisfies
    ``A Δ V ⊆ V`` for every structured Δ, all terms ``C Δ (A Δ)^k B`` live in V, so restricting
    the scalar blocks to an orthonormal basis T of V (``A → Tᴴ A T``, ``B → Tᴴ B``, ``C → C T``)
    changes nothing; then the same on the conjugate-transposed LFT (observability). This is the
    Kalman decomposition done block by block. Full blocks are kept whole. It is exact, and
    minimal for a single repeated scalar.

    Returns
    -------
    A, B, C : ndarray
        The reduced LFT (``D`` is unchanged).
    repeats : list of int
        The new size of each scalar block (0: the block no longer enters); full blocks keep theirs.

    Examples
    --------
    ``δ + δ`` written with δ twice reduces to one δ:

    >>> import numpy as np
    >>> A0, B0, C0, D0 = np.zeros((2, 2)), np.ones((2, 1)), np.ones((1, 2)), np.zeros((1, 1))
    >>> A, B, C, n = reduce_lft(A0, B0, C0, D0, [(2, 2)], [False])
    >>> n, round(float((C @ B)[0, 0]), 12)
    ([1], 2.0)
    """
    tol = _REDUCE_RTOL
    scale = max(float(np.linalg.norm(np.block([[A, B], [C, D]]))), 1e-300)
    sizes = [tuple(s) for s in sizes]
    bases = _structured_span(A, B, [c for _, c in sizes], [r for r, _ in sizes], full, tol, scale)
    A, B, C = _restrict(bases, sizes, full, A, B, C)
    sizes = [
        s if f else (b.shape[1], b.shape[1]) for s, b, f in zip(sizes, bases, full, strict=True)
    ]
    bases = _structured_span(
        A.conj().T, C.conj().T, [r for r, _ in sizes], [c for _, c in sizes], full, tol, scale
    )
    A, B, C = _restrict(bases, sizes, full, A, B, C)
    repeats = [s[0] if f else b.shape[1] for s, b, f in zip(sizes, bases, full, strict=True)]
    return A, B, C, repeats


def _restrict(bases, sizes, full, A, B, C):
    """The structured change of basis ``Tᴴ A T``, ``Tᴴ B``, ``C T``."""
    Tu = _blkdiag_list(
        [np.eye(r) if f else b for b, (r, _), f in zip(bases, sizes, full, strict=True)]
    )
    Ty = _blkdiag_list(
        [np.eye(c) if f else b for b, (_, c), f in zip(bases, sizes, full, strict=True)]
    )
    return Ty.conj().T @ A @ Tu, Ty.conj().T @ B, C @ Tu


def _structured_span(A, B, target, source, full, rtol, scale) -> list[np.ndarray]:
    """Per scalar block, an orthonormal basis of the smallest structured (A·Δ)-invariant span of B.

    ``B`` lives in the "target" channels (sizes ``target``), ``A`` maps the "source" channels
    (sizes ``source``) to the target ones. Δ maps a scalar block's span onto the same span (δ I)
    and a full block's span onto all its channels, which is why full blocks feed ``A`` through
    an identity. Each new direction is judged on unit-norm columns (so that ``A``'s scale does
    not decide): a column below ``rtol·scale`` (``scale`` = the size of the whole LFT) is zero,
    a residual below ``rtol`` adds nothing.
    A basis that fills its block is returned as the identity (coordinates kept).
    """
    starts = np.concatenate([[0], np.cumsum(target)]).astype(int)
    bases = [np.zeros((t, 0)) for t in target]
    floor = rtol * scale
    new = _unit_columns(B, floor)
    # a full block is kept whole, so all of its Δ-side channels count as reached from the start
    src = np.concatenate([[0], np.cumsum(source)]).astype(int)
    full_cols = [k for j in range(len(source)) if full[j] for k in range(src[j], src[j + 1])]
    if full_cols:
        new = np.hstack([new, _unit_columns(A[:, full_cols], floor)])
    while new.shape[1]:
        added = []
        for j in range(len(target)):
            if full[j]:
                added.append(np.zeros((source[j], 0)))
                continue
            block = new[starts[j] : starts[j + 1], :]
            resid = block - bases[j] @ (bases[j].conj().T @ block)
            extra = _orth(resid, rtol)
            extra = extra - bases[j] @ (bases[j].conj().T @ extra)  # re-orthogonalise once
            extra, _ = np.linalg.qr(extra) if extra.shape[1] else (extra, None)
            bases[j] = np.hstack([bases[j], extra])
            added.append(extra)
        if not any(a.shape[1] for a in added):
            break
        # only the new directions need propagating: the old ones were propagated before
        new = _unit_columns(A @ _blkdiag_list(added), floor)
    return [np.eye(b.shape[0]) if b.shape[1] == b.shape[0] else b for b in bases]


def _unit_columns(X: np.ndarray, floor: float) -> np.ndarray:
    """The columns of X with norm above ``floor``, scaled to unit norm."""
    norms = np.linalg.norm(X, axis=0) if X.size else np.zeros(X.shape[1])
    keep = norms > floor
    return X[:, keep] / norms[keep]


def _orth(X: np.ndarray, tol: float) -> np.ndarray:
    if X.size == 0:
        return np.zeros((X.shape[0], 0), dtype=X.dtype)
    U, s, _ = np.linalg.svd(X, full_matrices=False)
    return U[:, s > tol]
