"""Pieces shared by the design-script runner and the report builder.

Turning a :class:`~robustctl.report.section.SectionResult` into files: figures as PNG, numbers as
strict JSON, and the comparison table as plain text.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Mapping
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import RobustCtlError
from ._math import figure_math, plain_again
from .section import DEFAULT_TOLERANCE, Comparison, SectionResult

__all__ = [
    "FIGURE_DPI",
    "check_section_result",
    "comparison_record",
    "comparison_table",
    "figure_names",
    "format_value",
    "save_figure_map",
    "save_figures",
    "to_jsonable",
]

FIGURE_DPI = 110
_STEM = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


def to_jsonable(value: Any) -> Any:
    """Convert ``value`` to plain JSON types (strict JSON: no NaN literals).

    numpy scalars and arrays become Python numbers and (nested) lists, complex numbers become
    ``{"re": .., "im": ..}``, non-finite floats the strings ``"NaN"``, ``"Infinity"``,
    ``"-Infinity"`` (so that a NaN survives a round trip and compares equal to itself), dataclasses
    dicts and tuples lists.

    Examples
    --------
    >>> import numpy as np
    >>> to_jsonable({"a": np.float64(1.5), "b": np.arange(3), "c": float("inf"), "d": 1 + 2j})
    {'a': 1.5, 'b': [0, 1, 2], 'c': 'Infinity', 'd': {'re': 1.0, 'im': 2.0}}
    """
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return _float(float(value))
    if isinstance(value, complex | np.complexfloating):
        return {"re": _float(float(value.real)), "im": _float(float(value.imag))}
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, np.ndarray):
        return [to_jsonable(v) for v in value.tolist()] if value.ndim else to_jsonable(value.item())
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if is_dataclass(value) and not isinstance(value, type):
        return to_jsonable(asdict(value))
    raise RobustCtlError(
        f"numbers: value {value!r} of type {type(value).__name__} is not JSON-serialisable; "
        "store floats, ints, strings, arrays or nested lists/dicts of them"
    )


def _float(x: float) -> float | str:
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "Infinity" if x > 0 else "-Infinity"
    return x


def check_section_result(result: Any, section_id: str) -> SectionResult:
    """Check that a section returned a usable :class:`SectionResult` (names the section if not)."""
    if not isinstance(result, SectionResult):
        raise RobustCtlError(
            f"section {section_id!r}: run() returned {type(result).__name__}, expected a "
            "robustctl.report.SectionResult"
        )
    for stem, fig in result.figures.items():
        if not _STEM.match(str(stem)):
            raise RobustCtlError(
                f"section {section_id!r}: figure name {stem!r} is not a valid file stem; "
                "use letters, digits, '_', '-', '.'"
            )
        if not hasattr(fig, "savefig"):
            raise RobustCtlError(
                f"section {section_id!r}: figure {stem!r} is a {type(fig).__name__}, "
                "expected a matplotlib Figure"
            )
    for comparison in result.comparisons:
        if not isinstance(comparison, Comparison):
            raise RobustCtlError(
                f"section {section_id!r}: comparison {comparison!r} is not a "
                "robustctl.report.Comparison"
            )
    return result


def save_figures(result: SectionResult, folder: Path, *, prefix: str = "") -> list[str]:
    """Write every figure of ``result`` as ``folder/<prefix><stem>.png``; return the file names.

    Plain-text sub/superscripts in the figures' texts (``θ_L``) are drawn as such
    (:func:`~robustctl.report._math.figure_math`). Figures are closed in pyplot (if pyplot
    manages them) once written, so a long report does not accumulate open figures.
    """
    return save_figure_map(result.figures, folder, prefix=prefix)


def figure_names(figures: Mapping[str, Any], *, prefix: str = "") -> list[str]:
    """The file names :func:`save_figure_map` gives ``figures``."""
    return [f"{prefix}{stem}.png" for stem in figures]


def save_figure_map(figures: Mapping[str, Any], folder: Path, *, prefix: str = "") -> list[str]:
    """:func:`save_figures` for a ``{stem: Figure}`` mapping."""
    folder.mkdir(parents=True, exist_ok=True)
    names = []
    for stem, fig in figures.items():
        name = f"{prefix}{stem}.png"
        changed = figure_math(fig)
        try:
            fig.savefig(folder / name, format="png", dpi=FIGURE_DPI)
        except ValueError:  # mathtext could not parse a rewritten text: draw them all plain
            plain_again(changed)
            fig.savefig(folder / name, format="png", dpi=FIGURE_DPI)
        _release(fig)
        names.append(name)
    return names


def _release(fig: Any) -> None:
    pyplot = sys.modules.get("matplotlib.pyplot")
    if pyplot is not None and getattr(fig, "number", None) is not None:
        pyplot.close(fig)


def comparison_record(comparison: Comparison) -> dict[str, Any]:
    """A comparison as a JSON-ready dict, with its relative difference and verdict."""
    record = to_jsonable(asdict(comparison))
    record["difference"] = to_jsonable(comparison.difference)
    record["verdict"] = comparison.verdict
    return record


def format_value(value: Any) -> str:
    """Compact text for a number or string in a table (5 significant digits)."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return f"{float(value):.5g}"
    return str(value)


def format_difference(comparison: Comparison) -> str:
    """Relative difference in percent, or an em dash when it is not defined."""
    diff = comparison.difference
    if diff is None:
        return "—"
    return "0.0 %" if abs(diff) < 5e-4 else f"{100.0 * diff:+.1f} %"  # no "-0.0 %"


#: Column of the verdict in :func:`comparison_rows`.
VERDICT_COLUMN = 5

#: The sentence that explains the verdict column, printed under every comparison table.
VERDICT_LEGEND = (
    "Verdict: *meets* when our number satisfies a requirement (\"< 20\") or lies within "
    f"±{100 * DEFAULT_TOLERANCE:g} % of a printed number (unless the row states another "
    "tolerance), *misses* otherwise, *n.a.* when there is nothing to judge (no reference, or "
    "text)."
)


def format_verdict(comparison: Comparison) -> str:
    """The verdict, with the tolerance when the row states its own (``"meets (±1 %)"``)."""
    verdict = comparison.verdict
    if comparison.tolerance is None or comparison.verdict == "n.a.":
        return verdict
    return f"{verdict} (±{100.0 * comparison.tolerance:g} %)"


def comparison_rows(comparisons: list[Comparison]) -> list[list[str]]:
    """Rows (quantity, ours, reference, unit, difference, verdict, note), header first.

    Examples
    --------
    >>> comparison_rows([Comparison("overshoot", 46.2, "< 20", "%")])[1]
    ['overshoot', '46.2', '< 20', '%', '—', 'misses', '']
    """
    rows = [["quantity", "ours", "reference", "unit", "difference", "verdict", "note"]]
    for c in comparisons:
        reference = format_value(c.reference)
        if c.reference is not None and c.source and c.source != "thesis":
            reference = f"{reference} ({c.source})"
        rows.append([c.quantity, format_value(c.ours), reference, c.unit, format_difference(c),
                     format_verdict(c), c.note])
    return rows


def comparison_table(comparisons: list[Comparison]) -> str:
    """A fixed-width plain-text table of the comparisons (for the terminal).

    Examples
    --------
    >>> print(comparison_table([Comparison("gamma", 1.0, 1.25, "", "different weights")]))
    quantity  ours  reference  unit  difference  verdict  note
    --------  ----  ---------  ----  ----------  -------  -----------------
    gamma     1     1.25             -20.0 %     misses   different weights
    """
    if not comparisons:
        return "(no comparisons)"
    rows = comparison_rows(comparisons)
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    rows.insert(1, ["-" * w for w in widths])
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)) for row in rows]
    return "\n".join(line.rstrip() for line in lines)
