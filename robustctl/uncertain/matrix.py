"""Static uncertain matrices ``X = F_u(M, Δ)`` (MATLAB's ``umat``): a thin wrapper of the kernel.

A :class:`UMatrix` is a kernel LFT without states; its arithmetic is that of every uncertain
operand (:mod:`._algebra`), its stacking that of the kernel's structured interconnections.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import DimensionError, UncertaintyError
from ._algebra import Operand, as_lft
from ._kernel import Lft, blocks_text, element_block_structure, evaluate, make
from ._kernel import inv as kernel_inv
from ._structured import index as index_lft
from ._structured import stack as stack_lfts
from .blocks import BlockStructure

__all__ = ["UMatrix", "umat"]


class UMatrix(Operand, wraps="static"):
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

    __slots__ = ("_lft",)

    def __init__(self, M, elements: Sequence[tuple], shape) -> None:
        lft = make(M, elements)
        nu, ny = lft.n_delta
        p, m = (int(s) for s in shape)
        if lft.M.shape != (ny + p, nu + m):
            raise DimensionError(
                f"UMatrix: M has shape {lft.M.shape}; the blocks ({nu} u_Δ, {ny} y_Δ channels) "
                f"and the shape {p}×{m} need {(ny + p, nu + m)}"
            )
        if len({e.name for e, _ in lft.elements}) != len(lft.elements):
            raise UncertaintyError(
                "UMatrix: each element may appear once in `elements` (merge them first)"
            )
        object.__setattr__(self, "_lft", lft)

    @classmethod
    def _from_lft(cls, lft: Lft) -> UMatrix:
        obj = object.__new__(cls)
        object.__setattr__(obj, "_lft", lft)
        return obj

    def _as_lft(self) -> Lft:
        return self._lft

    def __setattr__(self, key, value):
        raise AttributeError("UMatrix is immutable")

    @classmethod
    def constant(cls, value) -> UMatrix:
        """A constant (certain) matrix as a UMatrix without blocks."""
        return cls._from_lft(as_lft(value, "value", dynamic=False))

    def __repr__(self) -> str:
        return f"UMatrix(shape={self.shape}, blocks=[{blocks_text(self.elements)}])"

    # -- parts -----------------------------------------------------------------------------------
    @property
    def M(self) -> np.ndarray:
        """``(n_yΔ + p) × (n_uΔ + m)``, Δ channels first (read-only)."""
        return self._lft.M

    @property
    def elements(self) -> tuple:
        """The Δ blocks as ``((element, repeats), ...)``, in channel order."""
        return self._lft.elements

    @property
    def shape(self) -> tuple[int, int]:
        """Size ``(p, m)`` of ``X``."""
        return self._lft.shape

    @property
    def n_delta(self) -> tuple[int, int]:
        """(number of u_Δ channels, number of y_Δ channels)."""
        return self._lft.n_delta

    @property
    def nominal(self) -> np.ndarray:
        """The value at Δ = 0."""
        return np.array(self._lft.parts()[3])

    @property
    def blocks(self) -> BlockStructure:
        """Block structure of Δ, named by element."""
        return element_block_structure(self.elements)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(e.name for e, _ in self.elements)

    def evaluate(self, values: Mapping | None = None, *, normalized: bool = False) -> np.ndarray:
        """The matrix with the named elements at ``values`` (the others at their nominal).

        ``values`` maps names to physical values (``normalized=True``: to normalised δ / Δ_n).
        """
        return evaluate(self._lft, values, normalized=normalized)

    # -- algebra beyond the operators ------------------------------------------------------------
    def inv(self) -> UMatrix:
        """The inverse, with the same Δ (exact: ``F_u(M, Δ)⁻¹ = F_u(M', Δ)``).

        Refused when the quantity can be singular (a scalar: 0) in the uncertainty set, since
        the inverse is unbounded there.

        Raises
        ------
        DimensionError
            For a non-square quantity.
        UncertaintyError
            When the nominal is singular, or the quantity is singular at a point of the
            uncertainty set that the search finds (each element on its own; for up to 10 real
            ones, the segments to the vertices of their box).
        """
        return UMatrix._from_lft(kernel_inv(self._lft))

    def __getitem__(self, key) -> UMatrix:
        """Rows and columns of the matrix (two indices, e.g. ``X[0, 1:3]``)."""
        if not isinstance(key, tuple) or len(key) != 2:
            raise DimensionError("index an uncertain matrix with two indices, e.g. X[0, 1:3]")
        rows = np.arange(self.shape[0])[key[0]].reshape(-1)
        cols = np.arange(self.shape[1])[key[1]].reshape(-1)
        return UMatrix._from_lft(index_lft(self._lft, rows, cols))

    def hstack(self, other) -> UMatrix:
        """``[self, other]``."""
        return UMatrix._from_lft(stack_lfts(self._lft, as_lft(other, "other", dynamic=False), 1))

    def vstack(self, other) -> UMatrix:
        """``[self; other]``."""
        return UMatrix._from_lft(stack_lfts(self._lft, as_lft(other, "other", dynamic=False), 0))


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
        return UMatrix._from_lft(as_lft(entries, "entries", dynamic=False))
    if not all(isinstance(row, list | tuple) for row in entries):
        raise DimensionError("umat takes a nested list of rows, e.g. [[a, b], [c, d]]")
    rows = []
    for i, row in enumerate(entries):
        acc = as_lft(row[0], f"entries[{i}][0]", dynamic=False)
        for j, item in enumerate(row[1:], start=1):
            acc = stack_lfts(acc, as_lft(item, f"entries[{i}][{j}]", dynamic=False), 1)
        rows.append(acc)
    out = rows[0]
    for r in rows[1:]:
        out = stack_lfts(out, r, 0)
    return UMatrix._from_lft(out)
