"""Short text and HTML summaries of result objects, one look for every result type.

A result type derives from :class:`Summarized` and says what matters in :meth:`_summary`: a title,
a one-line headline of the key numbers, a few labelled rows and the names of the fields that hold
arrays or systems. ``str(result)`` prints that in at most a dozen lines, ``repr(result)`` is the
headline on one line, ``result._repr_html_()`` (Jupyter) is a small table; the arrays themselves
stay in the fields (``result.to_dict()`` gives them all by name). Nothing here prints an array.
"""

from __future__ import annotations

import html
import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, fields

import numpy as np

__all__ = ["Summarized", "Summary", "num", "structure", "system", "values"]

_WIDTH = 96  # longest row text in str(); the HTML table and the fields keep it all
_NUMBERS = (int, float, complex, np.integer, np.floating, np.complexfloating)


@dataclass(frozen=True)
class Summary:
    """What a result's summary shows.

    Attributes
    ----------
    title : str
        What the result is ("H∞ synthesis").
    headline : str
        The key numbers on one line (also the ``repr``); the first line reads
        ``"title: headline"``, or just the headline when it begins with the title.
    rows : tuple of (str, str)
        Label and text of each further line (clipped to 96 characters in :meth:`text`).
    data : tuple of str
        Fields holding arrays or systems: named, not printed.
    """

    title: str
    headline: str
    rows: tuple[tuple[str, str], ...] = ()
    data: tuple[str, ...] = ()

    def text(self) -> str:
        """The plain-text summary: the headline, then one indented line per row."""
        rows = list(self.rows)
        if self.data:
            rows.append(("data fields", ", ".join(self.data)))
        width = max((len(label) for label, _ in rows), default=0)
        lines = [self._first()]
        lines.extend(f"  {label:<{width}}  {_clip(value)}" for label, value in rows)
        return "\n".join(lines)

    def _first(self) -> str:
        head = self.headline
        return head if head.startswith(self.title) else f"{self.title}: {head}"

    def html(self) -> str:
        """A small HTML table: the title and headline as caption, one row per line."""
        esc = html.escape
        body = "".join(f"<tr><th style='text-align:left'>{esc(label)}</th><td>{esc(value)}</td>"
                       "</tr>" for label, value in self.rows)
        if self.data:
            body += (f"<tr><th style='text-align:left'>data fields</th>"
                     f"<td><code>{esc(', '.join(self.data))}</code></td></tr>")
        rest = self._first()[len(self.title):]
        return (f"<table><caption style='text-align:left'><b>{esc(self.title)}</b>"
                f"{esc(rest)}</caption>{body}</table>")


def _clip(text: str, width: int = _WIDTH) -> str:
    return text if len(text) <= width else text[: width - 2].rstrip() + " …"


class Summarized(ABC):
    """Mixin for result dataclasses: ``__str__``, ``__repr__``, ``_repr_html_`` from a Summary.

    The dataclass must be declared with ``repr=False`` so that this ``__repr__`` is kept.
    """

    __slots__ = ()

    @abstractmethod
    def _summary(self) -> Summary:
        """The title, headline, rows and data-field names of this result."""

    def __str__(self) -> str:
        return self._summary().text()

    def __repr__(self) -> str:
        return f"<{type(self).__name__}: {self._summary().headline}>"

    def _repr_html_(self) -> str:
        return self._summary().html()

    def to_dict(self) -> dict:
        """Every field by name, arrays and systems included (a shallow copy, not a deep one)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}  # type: ignore[arg-type]


def num(x, digits: int = 5) -> str:
    """A number in ``digits`` significant digits (``inf``, ``nan`` spelled out; complex too)."""
    if isinstance(x, complex | np.complexfloating):
        z = complex(x)
        return f"{z.real:.{digits}g}{z.imag:+.{digits}g}j" if z.imag else num(z.real, digits)
    x = float(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:.{digits}g}"


def system(sys) -> str:
    """``"order 4, 2 outputs × 3 inputs"`` for an LTI system (``"none"`` for ``None``)."""
    if sys is None:
        return "none"
    n = getattr(sys, "nstates", None)
    shape = f"{sys.noutputs} output{'s' * (sys.noutputs != 1)} × {sys.ninputs} input" \
            f"{'s' * (sys.ninputs != 1)}"
    return shape if n is None else f"order {n}, {shape}"


def _value(v) -> str:
    if isinstance(v, _NUMBERS) and not isinstance(v, bool):
        return num(v)
    if hasattr(v, "ninputs") and hasattr(v, "noutputs"):
        return f"<system {system(v)}>"
    arr = np.asarray(v) if isinstance(v, np.ndarray | list | tuple) else None
    if arr is not None and arr.dtype != object:
        if arr.size == 1:
            return num(arr.reshape(-1)[0])
        return f"<{'×'.join(map(str, arr.shape))} array>"
    return str(v)


def values(mapping: Mapping, limit: int = 6) -> str:
    """``"k = 2.5, m = 1.1"`` for a name -> value mapping; arrays and systems by their size only."""
    shown = [f"{name} = {_value(v)}" for name, v in list(mapping.items())[:limit]]
    more = len(mapping) - limit
    return ", ".join(shown) + (f", … ({more} more)" if more > 0 else "") if shown else "none"


def structure(blocks) -> str:
    """``"3 blocks (2 real, 1 full), Δ 4×3"`` for a BlockStructure; ``str`` of anything else."""
    kinds = [getattr(b, "kind", None) for b in blocks] if blocks is not None else [None]
    if None in kinds or not hasattr(blocks, "delta_shape"):
        return str(blocks)
    counts = {k: kinds.count(k) for k in dict.fromkeys(kinds)}
    rows, cols = blocks.delta_shape
    return (f"{len(kinds)} block{'s' * (len(kinds) != 1)} ("
            + ", ".join(f"{n} {k}" for k, n in counts.items()) + f"), Δ {rows}×{cols}")
