"""Block structures of uncertainty: the Δ = diag(Δ_1, …, Δ_k) that μ and LFTs are taken over.

Conventions (as MATLAB's ``mussv``): a block ``Δ_i`` is ``rows × cols``; the whole Δ is
``(Σ rows) × (Σ cols)`` and the matrix ``M`` it closes a loop with, ``det(I − M Δ)``, is
``(Σ cols) × (Σ rows)``. In an LFT ``y = F_u(M, Δ) u`` the Δ channels ``u_Δ = Δ y_Δ`` come first:
``y_Δ`` has ``Σ cols`` entries and ``u_Δ`` has ``Σ rows``.

Kinds of block:

- ``("real", n)``: a real scalar repeated ``n`` times, ``δ I_n`` with ``δ ∈ [−1, 1]``;
- ``("complex", n)``: a complex scalar repeated ``n`` times, ``δ I_n`` with ``|δ| ≤ 1``;
- ``("repeated", n)``: the same as ``("complex", n)`` (a repeated complex scalar);
- ``("full", rows, cols)``: a full complex ``rows × cols`` block with ``σ̄(Δ_i) ≤ 1``.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..errors import DimensionError, UncertaintyError

__all__ = ["Block", "BlockStructure"]

Kind = Literal["real", "complex", "full"]
_KIND_ALIASES = {"real": "real", "complex": "complex", "repeated": "complex", "full": "full"}


@dataclass(frozen=True)
class Block:
    """One block of a structure: ``kind`` and the size ``rows × cols`` of Δ_i.

    Scalar blocks (``real``, ``complex``) are square, ``rows = cols = n`` repetitions.
    """

    kind: Kind
    rows: int
    cols: int
    name: str = ""

    def __post_init__(self) -> None:
        if self.kind not in ("real", "complex", "full"):
            raise UncertaintyError(
                f"block kind must be 'real', 'complex' or 'full', got {self.kind!r}"
            )
        for label, v in (("rows", self.rows), ("cols", self.cols)):
            if not isinstance(v, int | np.integer) or isinstance(v, bool) or v < 1:
                raise UncertaintyError(
                    f"block {self._label()}: {label} must be a positive integer, got {v!r}"
                )
        if self.kind != "full" and self.rows != self.cols:
            raise UncertaintyError(
                f"block {self._label()}: a repeated {self.kind} scalar is square (n × n), "
                f"got {self.rows} × {self.cols}; use ('full', rows, cols) for a rectangular block"
            )

    def _label(self) -> str:
        return repr(self.name) if self.name else f"({self.kind})"

    @property
    def is_scalar(self) -> bool:
        """Whether Δ_i = δ I (a real or complex scalar, possibly repeated)."""
        return self.kind != "full"

    @property
    def repeats(self) -> int:
        """Number of repetitions of a scalar block (1 for a full block)."""
        return self.rows if self.is_scalar else 1

    def spec(self) -> tuple:
        """The tuple this block is written as in :class:`BlockStructure`."""
        if self.kind == "full":
            return ("full", self.rows, self.cols)
        return (self.kind, self.rows)


def _parse(item) -> Block:
    if isinstance(item, Block):
        return item
    if not isinstance(item, tuple | list) or not item:
        raise UncertaintyError(
            "a block is written ('real', n), ('complex', n), ('repeated', n) or "
            f"('full', rows, cols); got {item!r}"
        )
    kind = _KIND_ALIASES.get(str(item[0]).lower())
    if kind is None:
        raise UncertaintyError(
            f"unknown block kind {item[0]!r} in {item!r}; "
            "use 'real', 'complex', 'repeated' or 'full'"
        )
    if kind == "full":
        if len(item) == 2:
            return Block("full", item[1], item[1])
        if len(item) != 3:
            raise UncertaintyError(f"a full block is ('full', rows, cols); got {item!r}")
        return Block("full", item[1], item[2])
    if len(item) == 1:
        return Block(kind, 1, 1)
    if len(item) != 2:
        raise UncertaintyError(f"a scalar block is ({item[0]!r}, n); got {item!r}")
    return Block(kind, item[1], item[1])


class BlockStructure(Sequence[Block]):
    """An ordered, immutable list of uncertainty blocks.

    Parameters
    ----------
    blocks : iterable of tuples or :class:`Block`
        E.g. ``[("real", 1), ("complex", 1), ("full", 1, 2), ("repeated", 3)]``.
    names : iterable of str, optional
        One name per block (e.g. the uncertain parameters they come from).

    Examples
    --------
    >>> bs = BlockStructure([("real", 1), ("full", 1, 2)])
    >>> bs.delta_shape, bs.m_shape
    ((2, 3), (3, 2))
    """

    __slots__ = ("_blocks",)

    def __init__(self, blocks: Iterable, names: Iterable[str] | None = None) -> None:
        parsed = [_parse(b) for b in blocks]
        if names is not None:
            names = list(names)
            if len(names) != len(parsed):
                raise UncertaintyError(f"names has {len(names)} entries for {len(parsed)} blocks")
            parsed = [
                Block(b.kind, b.rows, b.cols, str(nm)) for b, nm in zip(parsed, names, strict=True)
            ]
        if not parsed:
            raise UncertaintyError("a block structure needs at least one block; got an empty list")
        self._blocks: tuple[Block, ...] = tuple(parsed)

    # -- sequence protocol -------------------------------------------------------------------
    def __getitem__(self, i):  # type: ignore[override]
        if isinstance(i, slice):
            return BlockStructure(self._blocks[i])
        return self._blocks[i]

    def __len__(self) -> int:
        return len(self._blocks)

    def __iter__(self) -> Iterator[Block]:
        return iter(self._blocks)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, BlockStructure) and self._blocks == other._blocks

    def __hash__(self) -> int:
        return hash(self._blocks)

    def __repr__(self) -> str:
        return f"BlockStructure({[b.spec() for b in self._blocks]!r})"

    def __add__(self, other: BlockStructure) -> BlockStructure:
        return BlockStructure(self._blocks + tuple(BlockStructure(other)._blocks))

    # -- sizes -------------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self._blocks)

    @property
    def delta_shape(self) -> tuple[int, int]:
        """Shape of the whole Δ: (Σ rows, Σ cols)."""
        return (sum(b.rows for b in self._blocks), sum(b.cols for b in self._blocks))

    @property
    def m_shape(self) -> tuple[int, int]:
        """Shape of the matrix M that Δ closes the loop with: (Σ cols, Σ rows)."""
        r, c = self.delta_shape
        return (c, r)

    @property
    def is_complex(self) -> bool:
        """Whether every block is complex (the D-scaling μ bound applies)."""
        return all(b.kind != "real" for b in self._blocks)

    @property
    def has_real(self) -> bool:
        return any(b.kind == "real" for b in self._blocks)

    def delta_rows(self) -> list[slice]:
        """Row ranges of each Δ_i in Δ (= column ranges of M)."""
        return _ranges([b.rows for b in self._blocks])

    def delta_cols(self) -> list[slice]:
        """Column ranges of each Δ_i in Δ (= row ranges of M)."""
        return _ranges([b.cols for b in self._blocks])

    def with_performance(
        self, rows: int, cols: int | None = None, name: str = "perf"
    ) -> BlockStructure:
        """This structure with a full complex performance block appended (RP analysis)."""
        return self + BlockStructure([Block("full", rows, rows if cols is None else cols, name)])

    def complexified(self) -> BlockStructure:
        """The same structure with every real block made complex (complex-μ D-K steps)."""
        return BlockStructure(
            [
                Block("complex" if b.kind == "real" else b.kind, b.rows, b.cols, b.name)
                for b in self._blocks
            ]
        )

    def index(self, name: str) -> int:  # type: ignore[override]
        """Position of the block called ``name``."""
        for i, b in enumerate(self._blocks):
            if b.name == name:
                return i
        raise UncertaintyError(f"no block named {name!r}; blocks are {list(self.names)}")

    # -- checks and assembly -----------------------------------------------------------------
    def check_m(self, M: np.ndarray, argname: str = "M") -> np.ndarray:
        """Validate ``M`` (shape (..., Σ cols, Σ rows), finite) and return it as a complex array."""
        M = np.asarray(M)
        if M.ndim < 2:
            raise DimensionError(
                f"{argname} must be a matrix (or a stack of matrices); got shape {M.shape}"
            )
        if M.shape[-2:] != self.m_shape:
            raise DimensionError(
                f"{argname} has shape {M.shape[-2:]} but the block structure {self!r} needs "
                f"{self.m_shape} (Σ cols of the blocks × Σ rows); check the block sizes"
            )
        if not np.all(np.isfinite(M)):
            raise DimensionError(f"{argname} has NaN or infinite entries")
        return M.astype(complex, copy=False)

    def assemble(self, parts: Sequence) -> np.ndarray:
        """Block-diagonal Δ from one entry per block (scalar blocks: a number; full: a matrix)."""
        if len(parts) != len(self._blocks):
            raise DimensionError(f"assemble needs {len(self._blocks)} parts, got {len(parts)}")
        delta = np.zeros(self.delta_shape, dtype=complex)
        for b, rs, cs, part in zip(
            self._blocks, self.delta_rows(), self.delta_cols(), parts, strict=True
        ):
            if b.is_scalar:
                value = np.asarray(part)
                if value.ndim != 0:
                    raise DimensionError(
                        f"block {b._label()} is a scalar block; got an array of shape {value.shape}"
                    )
                if b.kind == "real" and abs(complex(value).imag) > 0:
                    raise UncertaintyError(
                        f"block {b._label()} is real; got the complex value {complex(value)}"
                    )
                delta[rs, cs] = complex(value) * np.eye(b.rows)
            else:
                value = np.asarray(part, dtype=complex)
                if value.shape != (b.rows, b.cols):
                    raise DimensionError(
                        f"block {b._label()} is {b.rows}×{b.cols}; got shape {value.shape}"
                    )
                delta[rs, cs] = value
        return delta

    def split(self, delta: np.ndarray) -> list:
        """Inverse of :meth:`assemble`: one scalar per scalar block, one matrix per full block."""
        delta = np.asarray(delta)
        out: list = []
        for b, rs, cs in zip(self._blocks, self.delta_rows(), self.delta_cols(), strict=True):
            piece = delta[rs, cs]
            out.append(complex(piece[0, 0]) if b.is_scalar else piece.copy())
        return out


def _ranges(sizes: Sequence[int]) -> list[slice]:
    edges = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    return [slice(int(a), int(b)) for a, b in itertools.pairwise(edges)]
