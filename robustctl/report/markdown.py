"""``report.md``: the report's text, figures (as relative links) and tables in Markdown."""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from ._common import VERDICT_LEGEND, comparison_rows, format_value
from ._links import resolve_section_links, section_anchor
from ._math import math_to_unicode
from .section import Comparison

__all__ = ["comparisons_of", "figure_captions", "number_rows", "render_markdown", "run_rows"]

#: Lists up to this length are shown inline in the numbers table; longer ones are summarised.
_INLINE_LIST = 8

_COMPARISON_FIELDS = tuple(f.name for f in fields(Comparison))


def comparisons_of(section: dict[str, Any]) -> list[Comparison]:
    """The section record's comparisons as :class:`Comparison` objects again."""
    return [
        Comparison(**{k: record[k] for k in _COMPARISON_FIELDS if k in record})
        for record in section["comparisons"]
    ]


def figure_captions(section: dict[str, Any]) -> list[tuple[str, str]]:
    """``(file name, caption)`` of each figure of a section record, in display order."""
    prefix = f"{section['id']}-"
    out = []
    for name in section["figures"]:
        stem = name.removeprefix(prefix).removesuffix(".png")
        out.append((name, section["captions"].get(stem, stem.replace("_", " "))))
    return out


def _flat(value: Any, path: str, rows: list[list[str]]) -> None:
    if isinstance(value, dict) and set(value) != {"re", "im"}:
        for key, sub in value.items():
            _flat(sub, f"{path}.{key}" if path else str(key), rows)
    elif isinstance(value, list) and (
        len(value) > _INLINE_LIST or any(isinstance(v, dict | list) for v in value)
    ):
        rows.append([path, f"({len(value)} values: see results.json)"])
    elif isinstance(value, list):
        rows.append([path, "[" + ", ".join(format_value(v) for v in value) + "]"])
    elif isinstance(value, dict):
        rows.append([path, f"{format_value(value['re'])} {format_value(value['im'])}j"])
    else:
        rows.append([path, format_value(value)])


def number_rows(numbers: dict[str, Any]) -> list[list[str]]:
    """Rows (quantity, value) of a section's numbers, nested keys joined by dots; header first.

    Examples
    --------
    >>> number_rows({"gamma": 1.23456789, "peaks": {"rs": 0.5}, "hsv": [1.0, 0.5]})
    [['quantity', 'value'], ['gamma', '1.2346'], ['peaks.rs', '0.5'], ['hsv', '[1, 0.5]']]
    """
    rows = [["quantity", "value"]]
    _flat(numbers, "", rows)
    return rows


def run_rows(results: dict[str, Any]) -> list[list[str]]:
    """Rows (item, value) describing the run: mode, versions, wall times; header first."""
    meta = results["robustctl_report"]
    rows = [["item", "value"], ["mode", "quick" if meta["quick"] else "full"]]
    rows.append(["generated (UTC)", meta["created_utc"]])
    rows.append(["python", results["python"]])
    rows += [[name, version or "not installed"] for name, version in results["versions"].items()]
    times = results["wall_time_s"]
    figures = times.get("figures", {})
    for sid, t in times["sections"].items():
        extra = f" (+ {figures[sid]:.1f} s writing figures)" if sid in figures else ""
        rows.append([f"wall time: {sid}", f"{t:.1f} s{extra}"])
    rows.append(["wall time: total", f"{times['total']:.1f} s"])
    return rows


def _table(rows: list[list[str]]) -> list[str]:
    def line(cells: list[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|").replace("\n", " ") for c in cells) + " |"

    return [line(rows[0]), "|" + "---|" * len(rows[0]), *(line(r) for r in rows[1:])]


def _text(text: str, present: set[str]) -> str:
    """Section text for Markdown: dead section links dropped, braced math as Unicode."""
    return _outside_code(resolve_section_links(text, present), math_to_unicode)


def _outside_code(text: str, rewrite) -> str:
    """Apply ``rewrite`` to ``text`` except fenced code blocks and inline code spans."""
    blocks = text.split("```")
    for i in range(0, len(blocks), 2):  # even pieces are outside fences
        spans = blocks[i].split("`")
        spans[::2] = [rewrite(piece) for piece in spans[::2]]
        blocks[i] = "`".join(spans)
    return "```".join(blocks)


def _section(index: int, section: dict[str, Any], present: set[str]) -> list[str]:
    title = math_to_unicode(section["title"])
    lines = [f'<a id="{section_anchor(section["id"])}"></a>', "", f"## {index}. {title}", ""]
    if section["summary"].strip():
        lines += [_text(section["summary"].strip(), present), ""]
    for name, caption in figure_captions(section):
        caption = _text(caption, present)
        lines += [f"![{caption}](figures/{name})", "", f"*{caption}*", ""]
    comparisons = comparisons_of(section)
    if comparisons:
        lines += ["Our numbers beside the reference (thesis unless stated):", ""]
        rows = [[_text(cell, present) for cell in row] for row in comparison_rows(comparisons)]
        lines += [*_table(rows), "", VERDICT_LEGEND, ""]
    if section["numbers"]:
        lines += ["<details><summary>All numbers of this section</summary>", ""]
        lines += [*_table(number_rows(section["numbers"])), "", "</details>", ""]
    lines += [f"Section `{section['id']}` ran in {section['wall_time_s']:.1f} s.", ""]
    lines += ["[↑ back to top](#top)", ""]
    return lines


def render_markdown(results: dict[str, Any]) -> str:
    """The whole report as Markdown, from the content of ``results.json``.

    Examples
    --------
    >>> results = {"robustctl_report": {"title": "Demo", "description": "", "quick": True,
    ...            "created_utc": "2026-01-01T00:00:00Z"}, "python": "3.11", "versions": {},
    ...            "wall_time_s": {"total": 0.5, "sections": {}}, "sections": {}}
    >>> render_markdown(results).splitlines()[:3]
    ['<a id="top"></a>', '', '# Demo']
    """
    meta = results["robustctl_report"]
    sections = list(results["sections"].values())
    lines = ['<a id="top"></a>', "", f"# {meta['title']}", ""]
    if meta["description"].strip():
        lines += [meta["description"].strip(), ""]
    mode = "quick (coarse grids, fewer iterations)" if meta["quick"] else "full"
    lines += [f"Mode: {mode}. Total wall time {results['wall_time_s']['total']:.1f} s.", ""]
    lines += ["## Contents", ""]
    lines += [f"{i}. [{math_to_unicode(s['title'])}](#{section_anchor(s['id'])})"
              for i, s in enumerate(sections, 1)]
    lines += ["", ""]
    present = {s["id"] for s in sections}
    for i, section in enumerate(sections, 1):
        lines += _section(i, section, present)
    lines += ["## Run information", "", *_table(run_rows(results)), ""]
    return "\n".join(lines)
