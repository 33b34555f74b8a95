"""Where in the uncertainty set a static uncertain quantity is singular (so its inverse is not).

Used by the kernel's inverse: with ``X = F_u(M, Δ)`` and an invertible nominal ``D``,
``det X(Δ) = det D · det(I − Ai Δ) / det(I − M11 Δ)`` for ``Ai = M11 − M12 D⁻¹ M21``, so
``X(Δ)⁻¹`` is unbounded exactly where ``I − Ai Δ`` is singular.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

import numpy as np

from .blocks import BlockStructure

__all__ = ["describe_point", "singular_point"]

# An eigenvalue λ of the inverse's M11 counts as real when |Im λ| ≤ 1e-6 |λ|: rounding splits a
# real double zero of the quantity (e.g. k² at k = 0) into a pair with |Im λ| ≈ √eps |λ| ≈ 1e-8 |λ|,
# and a pair this near the real axis makes the quantity ≲ 1e-12 of its size there, i.e. the
# inverse ≳ 1e12 times its nominal: unbounded for any practical purpose.
_REAL_EIG_RTOL = 1e-6
# δ = 1/λ counts as inside the set when |δ| ≤ 1 + 1e-10: a zero exactly at the end of a range
# (range=(0, 2)) lands on δ = ±1 only up to the rounding of the normalisation (~1e-15).
_RANGE_RTOL = 1e-10
# The segments from the nominal to the vertices of the real elements' box are searched for up to
# 10 of them: 2⁹ = 512 eigenvalue problems in one batched call (~10 ms); beyond, only the axes.
_MAX_VERTEX_ELEMENTS = 10


def singular_point(Ai: np.ndarray, blocks: BlockStructure) -> dict | None:
    """A point of the uncertainty set where ``I − Ai·Δ`` is singular (block index -> δ/Δ_n).

    Searched, each exactly (an eigenvalue problem):

    * every block on its own, the others at their nominal (:func:`_on_axis`) — the whole set
      when there is one block (any kind, any repeats);
    * for 2..10 real blocks, the segments from the nominal to every vertex of their box
      (complex and dynamic ones at nominal; :func:`_on_rays`). When ``Ai`` is real and there
      are only real blocks, each entering once, ``det(I − Ai Δ)`` is real and affine in each
      δ, so its minimum on the box is at a vertex, and it is 1 at the nominal: a zero in the
      box implies one on such a segment, and the test is exact for the whole box.

    Otherwise (a repeated element together with others, complex or dynamic ones with others,
    more than 10 real ones) a singular point off these lines — a μ problem — is not searched;
    evaluating there still raises "not well posed".
    """
    chans = [
        (np.arange(r.start, r.stop), np.arange(c.start, c.stop))
        for r, c in zip(blocks.delta_rows(), blocks.delta_cols(), strict=True)
    ]
    for j, block in enumerate(blocks):
        u_j, y_j = chans[j]
        d = _on_axis(Ai[np.ix_(y_j, u_j)], block.kind)
        if d is not None:
            return {j: d}
    real = [j for j, block in enumerate(blocks) if block.kind == "real"]
    if 2 <= len(real) <= _MAX_VERTEX_ELEMENTS:
        return _on_rays(Ai, [chans[j] for j in real], real)
    return None


def _on_axis(A_j: np.ndarray, kind: str):
    """δ (or Δ) of one block, others at 0, with ``I − A_j Δ`` singular in the set; else None.

    ``δ I``: a real eigenvalue λ of ``A_j`` with ``|λ| ≥ 1`` (real δ) or any ``|λ| ≥ 1``
    (complex δ), at δ = 1/λ; a full block: ``σ̄(A_j) ≥ 1``, at the rank-one ``Δ = v uᴴ / σ̄``.
    """
    reach = 1.0 / (1.0 + _RANGE_RTOL)
    if kind == "full":
        U, sv, Vh = np.linalg.svd(A_j)
        return np.outer(Vh[0].conj(), U[:, 0].conj()) / sv[0] if sv[0] >= reach else None
    lam = np.linalg.eigvals(A_j)
    if kind == "real":
        lam = lam[np.abs(lam.imag) <= _REAL_EIG_RTOL * np.abs(lam)].real
    lam = lam[np.abs(lam) >= reach]
    if not lam.size:
        return None
    d = 1.0 / lam[np.argmax(np.abs(lam))]
    return float(np.clip(d, -1.0, 1.0)) if kind == "real" else complex(d)


def _on_rays(Ai: np.ndarray, chans, real) -> dict | None:
    """A point ``t·v`` (vertex v of the real elements' box, 0 < t ≤ 1) with ``I − Ai Δ`` singular.

    On the segment, ``det(I − t·Ai Δ_v) = 0`` iff ``1/t`` is a (real) eigenvalue of ``Ai Δ_v``;
    ``v`` and ``−v`` span one line (``λ ≤ −1`` is the point on the ``−v`` side), so half the
    vertices suffice, all in one batched eigenvalue call.
    """
    u = np.concatenate([c[0] for c in chans])
    y = np.concatenate([c[1] for c in chans])
    owner = np.concatenate([np.full(len(c[0]), k) for k, c in enumerate(chans)])
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=len(chans) - 1)))
    signs = np.hstack([np.ones((len(signs), 1)), signs])  # vertices v with v_0 = +1
    lam = np.linalg.eigvals(Ai[np.ix_(y, u)][None, :, :] * signs[:, owner][:, None, :])
    real_lam = np.abs(lam.imag) <= _REAL_EIG_RTOL * np.abs(lam)
    hit = real_lam & (np.abs(lam) >= 1.0 / (1.0 + _RANGE_RTOL))
    if not hit.any():
        return None
    v, i = np.argwhere(hit)[0]
    t = 1.0 / lam[v, i].real
    return {j: float(np.clip(t * signs[v, k], -1.0, 1.0)) for k, j in enumerate(real)}


def describe_point(elements: Sequence[tuple], point: Mapping) -> str:
    """``name = value (δ = …, range …)`` for each element of ``point`` (block index -> δ/Δ_n)."""
    parts = []
    for j, d in point.items():
        e = elements[j][0]
        if e.kind == "real":
            parts.append(f"{e.name} = {e.denormalize(d):.6g} (δ = {d:.6g}, range {e.range})")
        elif e.kind == "complex":
            parts.append(
                f"{e.name} = {e.denormalize(d):.6g} (|δ| = {abs(d):.6g}; disc of radius "
                f"{e.radius} about {e.nominal})"
            )
        else:
            norm = float(np.linalg.norm(np.atleast_2d(d), 2))
            parts.append(f"{e.name} = Δ with ‖Δ‖ = {norm * e.bound:.6g} (bound {e.bound})")
    return ", ".join(parts)
