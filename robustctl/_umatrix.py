"""Static uncertain matrices ``X = F_u(M, Δ)`` (MATLAB's ``umat``) and their arithmetic.

Internal to :mod:`robustctl.uncertainty`, which re-exports :class:`UMatrix` and :func:`umat`.
An uncertain element (UReal, UComplex, ULTIDyn) is anything with ``name``, ``kind``
(``"real"``, ``"complex"``, ``"full"``), ``shape``, ``normalize`` and an own LFT ``_u()``; the
operators of :class:`_Arithmetic` turn every expression into a :class:`UMatrix`.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from numbers import Number

import control
import numpy as np

from ._validate import finite_real
from .blocks import BlockStructure
from .errors import DimensionError, UncertaintyError
from .lft import _ILL_POSED, _lft_upper_array, loop_singularity, reduce_lft
from .lft import blkdiag as _blkdiag

__all__ = ["UMatrix", "element_block_structure", "merge_elements", "normalized_deltas", "umat"]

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


class _Arithmetic:
    """Operators shared by elements and :class:`UMatrix` (all delegate to UMatrix)."""

    __slots__ = ()

    def _u(self) -> UMatrix:
        raise TypeError  # overridden by every subclass

    # numpy must not broadcast over an uncertain operand: defer to our reflected operators
    __array_ufunc__ = None

    def __add__(self, other):
        return _dispatch(self, other, "add", lambda: self._u()._add(other))

    def __radd__(self, other):
        return _dispatch(other, self, "add", lambda: _as_umatrix(other)._add(self))

    def __sub__(self, other):
        return _dispatch(self, other, "sub", lambda: self._u()._add(-_as_umatrix(other)))

    def __rsub__(self, other):
        return _dispatch(other, self, "sub", lambda: _as_umatrix(other)._add(-self._u()))

    def __neg__(self):
        return self._u()._scale(-1.0)

    def __pos__(self):
        return self._u()

    def __mul__(self, other):
        return _dispatch(self, other, "mul", lambda: self._u()._mul(other))

    def __rmul__(self, other):
        return _dispatch(other, self, "mul", lambda: _as_umatrix(other)._mul(self))

    def __matmul__(self, other):
        return self._u()._matmul(_as_umatrix(other))

    def __rmatmul__(self, other):
        return _as_umatrix(other)._matmul(self._u())

    def __truediv__(self, other):
        return self._u()._mul(_as_umatrix(other).inv())

    def __rtruediv__(self, other):
        return _as_umatrix(other)._mul(self._u().inv())

    def __pow__(self, n: int):
        if not isinstance(n, int | np.integer) or isinstance(n, bool):
            raise UncertaintyError(
                f"only integer powers of uncertain quantities are exact LFTs; got {n!r}"
            )
        base = self._u() if n >= 0 else self._u().inv()
        if base.shape[0] != base.shape[1]:
            raise DimensionError(f"a power needs a square quantity; got shape {base.shape}")
        out = UMatrix.constant(np.eye(base.shape[0]))
        for _ in range(abs(int(n))):
            out = out._matmul(base)
        return out


def _dispatch(a, b, op: str, static):
    """``a op b``: an UncertainSystem when either side is a (possibly uncertain) system, else
    the static result ``static()``."""
    if not any(isinstance(x, control.InputOutputSystem) or hasattr(x, "_lft") for x in (a, b)):
        return static()
    from .usys import _binary, _negate, _parallel_k, _series_k  # usys builds on this module

    if op == "mul":
        return _binary(a, b, _series_k)
    if op == "sub":
        b = _negate(b)
    return _binary(a, b, _parallel_k)


def _block_size(elem, repeats: int) -> tuple[int, int]:
    """(rows, cols) of the normalised Δ block of ``elem`` used ``repeats`` times."""
    if elem.kind == "full":
        return elem.shape
    return (repeats, repeats)


def element_block_structure(elements: Sequence[tuple]) -> BlockStructure:
    """The :class:`BlockStructure` (with names) of ``((element, repeats), ...)``."""
    specs = [("full", *e.shape) if e.kind == "full" else (e.kind, n) for e, n in elements]
    return BlockStructure(specs, [e.name for e, _ in elements])


def merge_elements(elements: Sequence[tuple]):
    """Group the occurrences of each element (by name) into one block.

    Returns
    -------
    merged : tuple of (element, repeats)
        One entry per name, in order of first appearance.
    u_perm, y_perm : ndarray of int
        New order of the ``u_Δ`` (Δ rows) and ``y_Δ`` (Δ cols) channels.

    Raises
    ------
    UncertaintyError
        When two different elements share a name, or a ULTIDyn occurs twice (a repeated full
        block is not a block structure that μ or the LFT tools represent).
    """
    order: dict[str, list[int]] = {}
    first: dict = {}
    u_ranges, y_ranges = [], []
    u0 = y0 = 0
    for k, (elem, n) in enumerate(elements):
        r, c = _block_size(elem, n)
        u_ranges.append(np.arange(u0, u0 + r))
        y_ranges.append(np.arange(y0, y0 + c))
        u0, y0 = u0 + r, y0 + c
        if elem.name in first and first[elem.name] != elem:
            raise UncertaintyError(
                f"two different uncertain elements are called {elem.name!r}: "
                f"{first[elem.name]!r} and "
                f"{elem!r}; give them different names or use the same object"
            )
        first.setdefault(elem.name, elem)
        order.setdefault(elem.name, []).append(k)
    merged = []
    u_perm, y_perm = [], []
    for name, ks in order.items():
        elem = first[name]
        if elem.kind == "full" and len(ks) > 1:
            raise UncertaintyError(
                f"the ULTIDyn {name!r} occurs {len(ks)} times; a dynamic uncertainty may enter an "
                "interconnection once (pull it out as one channel, or use separate ULTIDyn objects)"
            )
        merged.append((elem, sum(elements[k][1] for k in ks)))
        u_perm.extend(np.concatenate([u_ranges[k] for k in ks]).tolist())
        y_perm.extend(np.concatenate([y_ranges[k] for k in ks]).tolist())
    return tuple(merged), np.array(u_perm, dtype=int), np.array(y_perm, dtype=int)


def _as_umatrix(x) -> UMatrix:
    if isinstance(x, _Arithmetic):
        return x._u()
    return UMatrix.constant(x)


class UMatrix(_Arithmetic):
    """A static uncertain matrix ``X = F_u(M, Δ)`` (MATLAB's ``umat``).

    Built by arithmetic on elements or by :func:`umat`; rarely constructed directly.

    Parameters
    ----------
    M : ndarray
        ``(n_yΔ + p) × (n_uΔ + m)``, Δ channels first.
    elements : tuple of (element, repeats)
        The Δ blocks, in order; each name appears once.
    shape : (p, m)
        Size of ``X``.

    Examples
    --------
    >>> from robustctl import UReal
    >>> J = UReal("J", 9.0, percent=10)
    >>> inv_j = 1 / J
    >>> inv_j.blocks, round(float(inv_j.evaluate({"J": 9.9})[0, 0]) * 9.9, 12)
    (BlockStructure([('real', 1)]), 1.0)
    """

    __slots__ = ("M", "elements", "shape")

    def __init__(self, M, elements: Sequence[tuple], shape) -> None:
        M = np.array(M, dtype=complex if np.iscomplexobj(M) else float)
        elements = tuple((e, int(n)) for e, n in elements)
        nu = sum(_block_size(e, n)[0] for e, n in elements)
        ny = sum(_block_size(e, n)[1] for e, n in elements)
        p, m = (int(s) for s in shape)
        if M.shape != (ny + p, nu + m):
            raise DimensionError(
                f"UMatrix: M has shape {M.shape}; the blocks ({nu} u_Δ, {ny} y_Δ channels) and the "
                f"shape {p}×{m} need {(ny + p, nu + m)}"
            )
        if len({e.name for e, _ in elements}) != len(elements):
            raise UncertaintyError(
                "UMatrix: each element may appear once in `elements` (merge them first)"
            )
        object.__setattr__(self, "M", M)
        object.__setattr__(self, "elements", elements)
        object.__setattr__(self, "shape", (p, m))
        M.setflags(write=False)

    def __setattr__(self, key, value):
        raise AttributeError("UMatrix is immutable")

    @classmethod
    def constant(cls, value) -> UMatrix:
        """A constant (certain) matrix as a UMatrix without blocks."""
        if isinstance(value, bool) or not isinstance(value, Number | np.ndarray | list | tuple):
            raise UncertaintyError(
                f"cannot combine an uncertain quantity with {type(value).__name__}"
            )
        D = np.atleast_2d(np.asarray(value))
        if D.ndim != 2 or not np.issubdtype(D.dtype, np.number):
            raise DimensionError(
                f"a constant in uncertain arithmetic must be a scalar or 2-D matrix; got {value!r}"
            )
        if not np.all(np.isfinite(D)):
            raise UncertaintyError("a constant in uncertain arithmetic has NaN or infinite entries")
        return cls(D, (), D.shape)

    def __repr__(self) -> str:
        names = ", ".join(f"{e.name}×{n}" if e.kind != "full" else e.name for e, n in self.elements)
        return f"UMatrix(shape={self.shape}, blocks=[{names}])"

    def _u(self) -> UMatrix:
        return self

    # -- partitions ------------------------------------------------------------------------
    @property
    def n_delta(self) -> tuple[int, int]:
        """(number of u_Δ channels, number of y_Δ channels)."""
        return (
            sum(_block_size(e, n)[0] for e, n in self.elements),
            sum(_block_size(e, n)[1] for e, n in self.elements),
        )

    def _parts(self):
        nu, ny = self.n_delta
        M = self.M
        return M[:ny, :nu], M[:ny, nu:], M[ny:, :nu], M[ny:, nu:]

    @property
    def nominal(self) -> np.ndarray:
        """The value at Δ = 0."""
        return np.array(self._parts()[3])

    @property
    def blocks(self) -> BlockStructure:
        """Block structure of Δ, named by element."""
        return element_block_structure(self.elements)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(e.name for e, _ in self.elements)

    # -- evaluation ------------------------------------------------------------------------
    def evaluate(self, values: Mapping | None = None, *, normalized: bool = False) -> np.ndarray:
        """The matrix with the named elements at ``values`` (the others at their nominal).

        ``values`` maps names to physical values (``normalized=True``: to normalised δ / Δ_n).
        """
        if not self.elements:
            return self.nominal
        deltas = normalized_deltas(self.elements, values or {}, normalized=normalized)
        parts = []
        for (elem, _), d in zip(self.elements, deltas, strict=True):
            parts.append(np.asarray(d, dtype=complex) if elem.kind == "full" else d)
        Delta = self.blocks.assemble(parts)
        out = _lft_upper_array(self.M, Delta)
        if not np.iscomplexobj(self.M) and np.all(np.imag(Delta) == 0):
            out = out.real
        return out

    # -- algebra ---------------------------------------------------------------------------
    def _combine(self, other: UMatrix, A, B, C, D) -> UMatrix:
        """Merge blocks of ``self.elements + other.elements`` in the LFT (A, B, C, D), reduce."""
        merged, up, yp = merge_elements(self.elements + other.elements)
        A, B, C = A[np.ix_(yp, up)], B[yp, :], C[:, up]
        return _reduce(merged, A, B, C, D)

    def _add(self, other) -> UMatrix:
        other = _as_umatrix(other)
        if self.shape != other.shape:
            if other.shape == (1, 1) and not other.elements:
                other = UMatrix.constant(other.nominal[0, 0] * np.ones(self.shape))
            elif self.shape == (1, 1) and not self.elements:
                return other._add(self)
            else:
                raise DimensionError(
                    f"cannot add uncertain matrices of shapes {self.shape} and {other.shape}"
                )
        A1, B1, C1, D1 = self._parts()
        A2, B2, C2, D2 = other._parts()
        A = _blkdiag(A1, A2)
        return self._combine(other, A, np.vstack([B1, B2]), np.hstack([C1, C2]), D1 + D2)

    def _scale(self, c: complex) -> UMatrix:
        A, B, C, D = self._parts()
        return UMatrix(np.block([[A, B], [c * C, c * D]]), self.elements, self.shape)

    def _matmul(self, other: UMatrix) -> UMatrix:
        """``self @ other``: the series connection ``y = self(other(u))``."""
        if self.shape[1] != other.shape[0]:
            raise DimensionError(
                f"matrix product of shapes {self.shape} and {other.shape} does not fit"
            )
        Ap, Bp, Cp, Dp = self._parts()
        Aq, Bq, Cq, Dq = other._parts()
        A = np.block([[Ap, Bp @ Cq], [np.zeros((Aq.shape[0], Ap.shape[1])), Aq]])
        return self._combine(other, A, np.vstack([Bp @ Dq, Bq]), np.hstack([Cp, Dp @ Cq]), Dp @ Dq)

    def _mul(self, other) -> UMatrix:
        """``*``: a matrix product, or scaling when one side is 1 × 1."""
        other = _as_umatrix(other)
        if self.shape == (1, 1) and other.shape != (1, 1):
            return _scalar_times(self, other)
        if other.shape == (1, 1) and self.shape != (1, 1):
            return _scalar_times(other, self)
        return self._matmul(other)

    def inv(self) -> UMatrix:
        """The inverse, with the same Δ (exact: ``F_u(M, Δ)⁻¹ = F_u(M', Δ)``).

        Refused when the quantity can be singular (a scalar: 0) in the uncertainty set, since
        the inverse is unbounded there; see :func:`_singular_point` for what is checked.

        Raises
        ------
        DimensionError
            For a non-square quantity.
        UncertaintyError
            When the nominal is singular (to within a relative change of 1e-10 of its entries,
            as for loops, :data:`robustctl.lft._ILL_POSED`), or the quantity is singular at a
            point of the uncertainty set that :func:`_singular_point` finds.
        """
        A, B, C, D = self._parts()
        if D.shape[0] != D.shape[1]:
            raise DimensionError(
                f"only a square uncertain matrix has an inverse; got shape {self.shape}"
            )
        if float(loop_singularity(D, np.abs(D))) > _ILL_POSED:
            raise UncertaintyError(
                f"the nominal value of the quantity to invert is singular: {self!r} is "
                f"{D.tolist()} at the nominal, where the inverse is therefore unbounded (e.g. 1/δ "
                "with nominal 0); invert a quantity whose nominal is invertible"
            )
        Di = np.linalg.inv(D)
        Ai = A - B @ Di @ C
        point = _singular_point(Ai, self.elements)
        if point is not None:
            what = "0" if self.shape == (1, 1) else "singular"
            raise UncertaintyError(
                f"cannot invert {self!r}: it is {what} at {_describe(self.elements, point)}, "
                "inside the uncertainty set, so the inverse is unbounded there; invert a "
                "quantity whose range excludes 0 (narrow or shift the range of "
                f"{', '.join(repr(self.elements[j][0].name) for j in point)})"
            )
        M = np.block([[Ai, B @ Di], [-Di @ C, Di]])
        return UMatrix(M, self.elements, self.shape)

    def __getitem__(self, key) -> UMatrix:
        """Rows and columns of the matrix (two indices, e.g. ``X[0, 1:3]``)."""
        if not isinstance(key, tuple) or len(key) != 2:
            raise DimensionError("index an uncertain matrix with two indices, e.g. X[0, 1:3]")
        rows = np.arange(self.shape[0])[key[0]].reshape(-1)
        cols = np.arange(self.shape[1])[key[1]].reshape(-1)
        A, B, C, D = self._parts()
        return _reduce(self.elements, A, B[:, cols], C[rows, :], D[np.ix_(rows, cols)])

    def hstack(self, other) -> UMatrix:
        """``[self, other]``."""
        other = _as_umatrix(other)
        if self.shape[0] != other.shape[0]:
            raise DimensionError(
                f"hstack needs equal row counts; got {self.shape} and {other.shape}"
            )
        A1, B1, C1, D1 = self._parts()
        A2, B2, C2, D2 = other._parts()
        return self._combine(
            other, _blkdiag(A1, A2), _blkdiag(B1, B2), np.hstack([C1, C2]), np.hstack([D1, D2])
        )

    def vstack(self, other) -> UMatrix:
        """``[self; other]``."""
        other = _as_umatrix(other)
        if self.shape[1] != other.shape[1]:
            raise DimensionError(
                f"vstack needs equal column counts; got {self.shape} and {other.shape}"
            )
        A1, B1, C1, D1 = self._parts()
        A2, B2, C2, D2 = other._parts()
        return self._combine(
            other, _blkdiag(A1, A2), np.vstack([B1, B2]), _blkdiag(C1, C2), np.vstack([D1, D2])
        )


def _singular_point(Ai: np.ndarray, elements) -> dict | None:
    """A point of the uncertainty set where ``I − Ai·Δ`` is singular (block index -> δ/Δ_n).

    ``Ai`` is ``M11`` of the inverse's LFT: with ``X = F_u(M, Δ)`` and invertible nominal ``D``,
    ``det X(Δ) = det D · det(I − Ai Δ) / det(I − M11 Δ)``, so ``X(Δ)⁻¹`` is unbounded exactly
    where ``I − Ai Δ`` is singular. Searched, each exactly (an eigenvalue problem):

    * every element on its own, the others at their nominal (:func:`_on_axis`) — the whole set
      when there is one element (any kind, any repeats);
    * for 2..10 real elements, the segments from the nominal to every vertex of their box
      (complex and dynamic ones at nominal; :func:`_on_rays`). When ``Ai`` is real and there
      are only real elements, each entering once, ``det(I − Ai Δ)`` is real and affine in each
      δ, so its minimum on the box is at a vertex, and it is 1 at the nominal: a zero in the
      box implies one on such a segment, and the test is exact for the whole box.

    Otherwise (a repeated element together with others, complex or dynamic ones with others,
    more than 10 real ones) a singular point off these lines — a μ problem — is not searched;
    evaluating there still raises "not well posed".
    """
    starts_u = np.cumsum([0] + [_block_size(e, n)[0] for e, n in elements])
    starts_y = np.cumsum([0] + [_block_size(e, n)[1] for e, n in elements])
    chans = [
        (np.arange(starts_u[j], starts_u[j + 1]), np.arange(starts_y[j], starts_y[j + 1]))
        for j in range(len(elements))
    ]
    for j, (elem, _) in enumerate(elements):
        u_j, y_j = chans[j]
        d = _on_axis(Ai[np.ix_(y_j, u_j)], elem.kind)
        if d is not None:
            return {j: d}
    real = [j for j, (e, _) in enumerate(elements) if e.kind == "real"]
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


def _describe(elements, point: Mapping) -> str:
    """``name = value (δ = …, range …)`` for each element of ``point``."""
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


def _scalar_times(s: UMatrix, X: UMatrix) -> UMatrix:
    """``s · X`` for a 1 × 1 ``s``: ``(s I_p) X`` or ``X (s I_m)``, whichever repeats s less."""
    p, m = X.shape
    k = min(p, m)
    diag = s
    for _ in range(k - 1):
        diag = _blkdiag_u(diag, s)
    return diag._matmul(X) if p <= m else X._matmul(diag)


def _blkdiag_u(a: UMatrix, b: UMatrix) -> UMatrix:
    za = UMatrix.constant(np.zeros((a.shape[0], b.shape[1])))
    zb = UMatrix.constant(np.zeros((b.shape[0], a.shape[1])))
    return a.hstack(za).vstack(zb.hstack(b))


def umat(entries) -> UMatrix:
    """An uncertain matrix from a nested list of numbers, arrays, elements and UMatrix blocks.

    Examples
    --------
    >>> from robustctl import UReal
    >>> k = UReal("k", 1.0, range=(0.5, 2.0))
    >>> X = umat([[k, 0.0], [1.0, k * k]])
    >>> X.shape, X.blocks
    ((2, 2), BlockStructure([('real', 3)]))
    """
    if not isinstance(entries, list | tuple) or not entries:
        return _as_umatrix(entries)
    if not all(isinstance(row, list | tuple) for row in entries):
        raise DimensionError("umat takes a nested list of rows, e.g. [[a, b], [c, d]]")
    rows = []
    for row in entries:
        acc = _as_umatrix(row[0])
        for item in row[1:]:
            acc = acc.hstack(item)
        rows.append(acc)
    out = rows[0]
    for r in rows[1:]:
        out = out.vstack(r)
    return out


def normalized_deltas(elements, values: Mapping, *, normalized: bool) -> list:
    """One normalised perturbation per element, from ``values`` (name -> value); others 0."""
    known = {e.name for e, _ in elements}
    unknown = sorted(set(values) - known)
    if unknown:
        raise UncertaintyError(
            f"no uncertain element called {unknown}; the elements are {sorted(known)}"
        )
    out = []
    for elem, _ in elements:
        if elem.name not in values:
            out.append(np.zeros(elem.shape) if elem.kind == "full" else 0.0)
            continue
        v = values[elem.name]
        if elem.kind == "real":
            if normalized:
                out.append(finite_real(f"δ of {elem.name!r}", v, UncertaintyError))
            else:
                out.append(elem.normalize(v))
        elif elem.kind == "complex":
            out.append(complex(v) if normalized else elem.normalize(v))
        else:
            out.append(v if normalized else elem.normalize(v))
    return out


def _reduce(elements, A, B, C, D) -> UMatrix:
    """Drop the Δ repetitions that ``F_u`` does not need (exact; see :func:`lft.reduce_lft`)."""
    elements = tuple(elements)
    if not any(e.kind != "full" and n > 1 for e, n in elements):
        return UMatrix(np.block([[A, B], [C, D]]), elements, D.shape)
    sizes = [_block_size(e, n) for e, n in elements]
    full = [e.kind == "full" for e, _ in elements]
    A, B, C, kept = reduce_lft(A, B, C, D, sizes, full)
    new = tuple(
        (e, n if f else k) for (e, n), k, f in zip(elements, kept, full, strict=True) if k > 0
    )
    return UMatrix(np.block([[A, B], [C, D]]), new, D.shape)
