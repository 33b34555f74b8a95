"""``index.html``: one self-contained page (figures embedded as base64 PNG, no network needed)."""

from __future__ import annotations

import base64
import functools
import html
from collections.abc import Collection
from pathlib import Path
from typing import Any

from ._common import VERDICT_COLUMN, VERDICT_LEGEND, comparison_rows
from ._links import resolve_section_links, section_anchor
from ._markup import inline, markdown_to_html
from .markdown import comparisons_of, figure_captions, number_rows, run_rows

__all__ = ["render_html"]

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; max-width: 64rem;
       margin: 2rem auto; padding: 0 1rem; line-height: 1.5; color: #1b1b1b; }
h1 { border-bottom: 2px solid #334; padding-bottom: .3rem; }
h2 { border-bottom: 1px solid #99a; margin-top: 2.5rem; }
nav ol { columns: 2; }
figure { margin: 1.5rem 0; text-align: center; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: .92rem; color: #444; margin-top: .3rem; }
table { border-collapse: collapse; margin: 1rem 0; font-size: .92rem; }
th, td { border: 1px solid #bbc; padding: .25rem .5rem; text-align: left; vertical-align: top; }
th { background: #eef; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
code, pre { background: #f4f4f6; }
pre { padding: .5rem; overflow-x: auto; }
.meta { color: #555; font-size: .92rem; }
.top { font-size: .85rem; text-align: right; }
td.verdict-meets { color: #0a6b2d; font-weight: 600; }
td.verdict-misses { color: #a3111a; font-weight: 600; }
td.verdict-na { color: #777; }
"""

_NUMERIC_COLUMNS = {1, 2, 4}  # ours, reference, difference


def _cell(j: int, text: str, numeric: Collection[int], literal: Collection[int],
          verdict: int | None) -> str:
    if j == verdict:
        return f'<td class="verdict-{text.split()[0].replace(".", "")}">{html.escape(text)}</td>'
    if j in numeric:
        return f'<td class="num">{html.escape(text)}</td>'
    return f"<td>{html.escape(text) if j in literal else inline(text)}</td>"


def _table(rows: list[list[str]], *, numeric: Collection[int] = (), literal: Collection[int] = (),
           verdict: int | None = None, cls: str = "") -> str:
    """An HTML table; ``literal`` columns (identifiers) are escaped only, not rendered."""
    head = "".join(f"<th>{html.escape(c)}</th>" for c in rows[0])
    body = []
    for row in rows[1:]:
        cells = "".join(_cell(j, c, numeric, literal, verdict) for j, c in enumerate(row))
        body.append(f"<tr>{cells}</tr>")
    attr = f' class="{cls}"' if cls else ""
    return f"<table{attr}><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _figure(path: Path, name: str, caption: str) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    alt = html.escape(caption)
    return (
        f'<figure id="fig-{html.escape(name.removesuffix(".png"))}">'
        f'<img src="data:image/png;base64,{data}" alt="{alt}" '
        f'data-file="figures/{html.escape(name)}">'
        f"<figcaption>{inline(caption)}</figcaption></figure>"
    )


def _section(index: int, section: dict[str, Any], figures_dir: Path,
             present: Collection[str]) -> str:
    sid = html.escape(section["id"])
    resolve = functools.partial(resolve_section_links, present=present)
    parts = [
        f'<section id="{section_anchor(sid)}" data-section="{sid}">',
        f"<h2>{index}. {inline(section['title'])}</h2>",
        markdown_to_html(resolve(section["summary"]), heading_offset=2),
    ]
    parts += [
        _figure(figures_dir / name, name, resolve(caption))
        for name, caption in figure_captions(section)
    ]
    comparisons = comparisons_of(section)
    if comparisons:
        parts.append("<p>Our numbers beside the reference (thesis unless stated):</p>")
        rows = [[resolve(cell) for cell in row] for row in comparison_rows(comparisons)]
        parts.append(_table(rows, numeric=_NUMERIC_COLUMNS, verdict=VERDICT_COLUMN,
                            cls="comparison"))
        parts.append(f'<p class="meta">{inline(VERDICT_LEGEND)}</p>')
    if section["numbers"]:
        parts.append("<details><summary>All numbers of this section</summary>")
        parts.append(_table(number_rows(section["numbers"]), numeric={1}, literal={0},
                            cls="numbers"))
        parts.append("</details>")
    parts.append(
        f'<p class="meta">Section <code>{sid}</code> ran in {section["wall_time_s"]:.1f} s.</p>'
    )
    parts.append('<p class="top"><a href="#top">↑ back to top</a></p>')
    parts.append("</section>")
    return "\n".join(parts)


def render_html(results: dict[str, Any], figures_dir: Path) -> str:
    """The whole report as one HTML page, from ``results.json`` content and the PNG files.

    Parameters
    ----------
    results : dict
        The content of ``results.json`` (see :mod:`robustctl.report.builder`).
    figures_dir : Path
        Folder holding the section figures named in ``results``; they are embedded.
    """
    meta = results["robustctl_report"]
    sections = list(results["sections"].values())
    title = html.escape(meta["title"])
    mode = "quick (coarse grids, fewer iterations)" if meta["quick"] else "full"
    present = {s["id"] for s in sections}
    toc = "".join(
        f'<li><a href="#{section_anchor(html.escape(s["id"]))}">{inline(s["title"])}</a></li>'
        for s in sections
    )
    body = [
        f'<h1 id="top">{title}</h1>',
        markdown_to_html(meta["description"], heading_offset=1),
        f'<p class="meta">Mode: {mode}. Generated {html.escape(meta["created_utc"])} with '
        f'robustctl {html.escape(str(results["versions"].get("robustctl")))}; total wall time '
        f'{results["wall_time_s"]["total"]:.1f} s.</p>',
        f'<nav id="contents"><h2>Contents</h2><ol>{toc}'
        '<li><a href="#run-information">Run information</a></li></ol></nav>',
        *(_section(i, s, figures_dir, present) for i, s in enumerate(sections, 1)),
        '<section id="run-information"><h2>Run information</h2>',
        _table(run_rows(results), literal={0, 1}),
        '<p class="top"><a href="#top">↑ back to top</a></p>',
        "</section>",
    ]
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{title}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
        + "\n".join(body)
        + "\n</body>\n</html>\n"
    )
