"""Structured interconnections keep each shared operand once (MATLAB's product form).

Sums, constant scalings, stacks, block-diagonal appends and sub-matrices are linear in their
operands: the result is ``X = X0 + Σ_t L_t · Y_t · R_t`` with constant ``X0``, ``L_t``, ``R_t``
and operands ``Y_t``, LFTs that are not such a combination themselves (an element, a product of
two uncertain quantities, an inverse, a loop, a plain LTI system, ...). This :class:`Form` is
kept with the LFT (``Lft.form``).

When an interconnection brings one operand in through terms of both of its sides (the same
LFT, or an equal one: same matrix, blocks, states and time base), the terms of that operand are
merged: ``Y ↦ Σ_t L_t Y R_t`` is, for every ``Y``, ``Σ_i L'_i Y R'_i`` with as few terms as the
rank ``r`` of ``T = Σ_t vec(L_t) vec(R_t)ᵀ`` (a rank factorization of ``T``). If that lowers the
count, the result is built from the form, ``X0 + [L'_1 …] · diag(operand copies) · [R'_1; …]``,
each operand entering ``r`` times: ``vstack(hstack(0, G2), hstack(G1, −G1 − G2))`` becomes
``[[0, 1], [1, −1]] · diag(G1, G2) · [[1, −1], [0, 1]]``, G1 and G2 once. An operand whose
terms cancel (``r = 0``) is dropped when static; a system keeps one copy, unconnected, so that
``G − G`` stays an uncertain system until ``simplify()`` removes it. Otherwise (no operand on
both sides, or its terms independent, as in ``append(G, G)``) the result is the direct
interconnection, bit for bit what it was before forms existed.

Not covered: an operand shared through a product or a loop (``vstack(G, W·G)``, ``G·K1 +
G·K2``, ``feedback(G, G)``): the product is an operand of its own, so the copies of G inside
it stay; :func:`simplify` (the structured reduction with the states) removes such duplicates.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..lft import blkdiag
from ._kernel import Lft, constant
from ._kernel import add as direct_add
from ._kernel import append as direct_append
from ._kernel import index as direct_index
from ._kernel import matmul as direct_matmul
from ._kernel import scale as direct_scale
from ._kernel import stack as direct_stack

__all__ = [
    "Form",
    "Term",
    "add",
    "append",
    "form_of",
    "index",
    "postmul",
    "premul",
    "scale",
    "stack",
]


@dataclass(frozen=True, eq=False)
class Term:
    """``left · leaf · right``: an operand between constant matrices."""

    left: np.ndarray
    leaf: Lft
    right: np.ndarray


@dataclass(frozen=True, eq=False)
class Form:
    """``offset + Σ left · leaf · right`` over the terms."""

    offset: np.ndarray
    terms: tuple[Term, ...]


def form_of(lft: Lft) -> Form:
    """The form of ``lft``: its own, a constant's ``(D, ())``, or ``I · lft · I``."""
    if lft.form is not None:
        return lft.form
    if lft.is_constant:
        return Form(lft.M, ())
    p, m = lft.shape
    return Form(np.zeros((p, m)), (Term(np.eye(p), lft, np.eye(m)),))


# -- binary: sums, stacks, appends ----------------------------------------------------------------
def add(la: Lft, lb: Lft) -> Lft:
    """``a + b`` (equal shapes)."""

    def embed(fa: Form, fb: Form) -> Form:
        return Form(fa.offset + fb.offset, fa.terms + fb.terms)

    return _binary(la, lb, direct_add, embed)


def stack(la: Lft, lb: Lft, axis: int) -> Lft:
    """``[a, b]`` (``axis = 1``) or ``[a; b]`` (``axis = 0``)."""
    na, nb = la.shape[axis], lb.shape[axis]
    side = "cols" if axis else "rows"

    def embed(fa: Form, fb: Form) -> Form:
        return Form(
            (np.hstack if axis else np.vstack)([fa.offset, fb.offset]),
            tuple(_pad(t, **{side: (0, nb)}) for t in fa.terms)
            + tuple(_pad(t, **{side: (na, 0)}) for t in fb.terms),
        )

    return _binary(la, lb, lambda a, b: direct_stack(a, b, axis), embed)


def append(la: Lft, lb: Lft) -> Lft:
    """``diag(a, b)``."""
    (pa, ma), (pb, mb) = la.shape, lb.shape

    def embed(fa: Form, fb: Form) -> Form:
        return Form(
            blkdiag(fa.offset, fb.offset),
            tuple(_pad(t, rows=(0, pb), cols=(0, mb)) for t in fa.terms)
            + tuple(_pad(t, rows=(pa, 0), cols=(ma, 0)) for t in fb.terms),
        )

    return _binary(la, lb, direct_append, embed)


def _pad(t: Term, rows=(0, 0), cols=(0, 0)) -> Term:
    """The term inside a larger matrix: zero rows of ``left``, zero columns of ``right``."""
    return Term(np.pad(t.left, (rows, (0, 0))), t.leaf, np.pad(t.right, ((0, 0), cols)))


def _binary(la: Lft, lb: Lft, direct, embed) -> Lft:
    out = direct(la, lb)  # checks the shapes, and is the result unless an operand is shared
    fa, fb = form_of(la), form_of(lb)
    form = embed(fa, fb)
    shared = {t.leaf.key for t in fa.terms} & {t.leaf.key for t in fb.terms}
    if shared:
        form, fewer = _merge(form, shared)
        if fewer:
            return _build(form, out.dt)
    return dataclasses.replace(out, form=form)


def _merge(form: Form, shared: set) -> tuple[Form, bool]:
    """Each shared operand's terms merged to the rank of their coefficients; whether any fell."""
    terms: list[Term] = []
    fewer = False
    done: set = set()
    for t in form.terms:
        key = t.leaf.key
        if key not in shared:
            terms.append(t)
        elif key not in done:
            done.add(key)
            group = [u for u in form.terms if u.leaf.key == key]
            merged = _factor(group)
            fewer |= len(merged) < len(group)
            terms.extend(merged)
    return Form(form.offset, tuple(terms)), fewer


def _factor(group: list[Term]) -> list[Term]:
    """As few terms as the rank of ``T = Σ vec(L_t) vec(R_t)ᵀ``, with the same ``Σ L_t Y R_t``.

    ``T = coef · T[rows]`` with ``rows`` independent rows of ``T`` (its own entries, so a pattern
    of ±1 and 0 stays exact) and ``coef = T[:, cols] · T[rows, cols]⁻¹``. Rank: numpy's
    default tolerance (σ > max(shape)·eps·σ_max), i.e. only what rounding cannot tell from 0.
    """
    leaf = group[0].leaf
    (p, py), (my, m) = group[0].left.shape, group[0].right.shape
    T = sum(np.outer(t.left.ravel(), t.right.ravel()) for t in group)
    sv = np.linalg.svd(T, compute_uv=False)
    r = int(np.sum(sv > max(T.shape) * np.finfo(float).eps * sv[0])) if sv[0] > 0 else 0
    if r >= len(group):
        return group
    if r == 0:
        return [Term(np.zeros((p, py)), leaf, np.zeros((my, m)))] if leaf.nstates else []
    rows = np.sort(scipy.linalg.qr(T.T, mode="r", pivoting=True)[1][:r])
    cols = np.sort(scipy.linalg.qr(T[rows], mode="r", pivoting=True)[1][:r])
    coef = np.linalg.solve(T[np.ix_(rows, cols)].T, T[:, cols].T).T
    return [Term(coef[:, i].reshape(p, py), leaf, T[rows[i]].reshape(my, m)) for i in range(r)]


def _build(form: Form, dt) -> Lft:
    """``offset + [L_1 …] · diag(leaves) · [R_1; …]`` from the kernel's own interconnections."""
    if not form.terms:
        return dataclasses.replace(constant(form.offset, dt), form=form)
    body = form.terms[0].leaf
    for t in form.terms[1:]:
        body = direct_append(body, t.leaf)
    left = constant(np.hstack([t.left for t in form.terms]))
    right = constant(np.vstack([t.right for t in form.terms]))
    out = direct_matmul(left, direct_matmul(body, right))
    if np.any(form.offset != 0):
        out = direct_add(out, constant(form.offset))
    return dataclasses.replace(out, form=form)


# -- unary: constant factors and sub-matrices -----------------------------------------------------
def premul(lc: Lft, lft: Lft) -> Lft:
    """``c · lft`` for a constant matrix ``c`` (the LFT ``lc``)."""
    out = direct_matmul(lc, lft)  # checks the shapes
    c, f = lc.M, form_of(lft)
    form = Form(c @ f.offset, tuple(Term(c @ t.left, t.leaf, t.right) for t in f.terms))
    return dataclasses.replace(out, form=form)


def postmul(lft: Lft, lc: Lft) -> Lft:
    """``lft · c`` for a constant matrix ``c`` (the LFT ``lc``)."""
    out = direct_matmul(lft, lc)  # checks the shapes
    c, f = lc.M, form_of(lft)
    form = Form(f.offset @ c, tuple(Term(t.left, t.leaf, t.right @ c) for t in f.terms))
    return dataclasses.replace(out, form=form)


def scale(lft: Lft, c: complex) -> Lft:
    """``c · lft`` for a number ``c``."""
    f = form_of(lft)
    form = Form(c * f.offset, tuple(Term(c * t.left, t.leaf, t.right) for t in f.terms))
    return dataclasses.replace(direct_scale(lft, c), form=form)


def index(lft: Lft, rows: np.ndarray, cols: np.ndarray) -> Lft:
    """The external ``rows`` and ``cols`` of ``lft``."""
    f = form_of(lft)
    form = Form(
        f.offset[np.ix_(rows, cols)],
        tuple(Term(t.left[rows], t.leaf, t.right[:, cols]) for t in f.terms),
    )
    return dataclasses.replace(direct_index(lft, rows, cols), form=form)
