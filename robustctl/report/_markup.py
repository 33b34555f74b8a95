"""A small Markdown-to-HTML converter for section summaries (no third-party dependency).

Covers what the summaries use: paragraphs, headings, bullet and numbered lists, pipe tables,
fenced code blocks and the inline forms ``code``, **bold**, *emphasis* and [links](url), and plain
text math's sub- and superscripts (``σ_{k+1}``, ``μ_RP``; see :mod:`robustctl.report._math`). All
text is HTML-escaped first, so a summary can never inject markup.
"""

from __future__ import annotations

import html
import re

from ._math import math_to_html

__all__ = ["inline", "markdown_to_html"]

_HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
_BULLET = re.compile(r"^\s*[-*+]\s+(.*)$")
_NUMBERED = re.compile(r"^\s*\d+[.)]\s+(.*)$")
_TABLE_RULE = re.compile(r"^\s*\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?\s*$")
_LINK = re.compile(r"\[([^\]]+)\]\(([^)\s]+)\)")
_BOLD = re.compile(r"\*\*(?=\S)(.+?)(?<=\S)\*\*")
_EM = re.compile(r"\*(?=\S)(.+?)(?<=\S)\*")


def inline(text: str) -> str:
    """Escape ``text`` and render its inline Markdown.

    Examples
    --------
    >>> inline("**μ_RP** < 1 for `K_mu`, see [the model](model.html)")
    '<strong>μ<sub>RP</sub></strong> &lt; 1 for <code>K_mu</code>, see <a href="model.html">the \
model</a>'
    """
    parts = text.split("`")
    out = []
    for i, part in enumerate(parts):
        if i % 2 == 1 and i < len(parts) - 1:
            out.append(f"<code>{html.escape(part, quote=False)}</code>")
            continue
        if i % 2 == 1:  # an unmatched backtick is literal
            part = "`" + part
        piece = _links_and_math(html.escape(part, quote=False))
        piece = _BOLD.sub(r"<strong>\1</strong>", piece)
        out.append(_EM.sub(r"<em>\1</em>", piece))
    return "".join(out)


def _links_and_math(escaped: str) -> str:
    """Links rendered and math rendered in the text around them and in their labels (not URLs)."""
    out, last = [], 0
    for match in _LINK.finditer(escaped):
        out.append(math_to_html(escaped[last : match.start()]))
        out.append(f'<a href="{html.escape(match[2])}">{math_to_html(match[1])}</a>')
        last = match.end()
    out.append(math_to_html(escaped[last:]))
    return "".join(out)


def _cells(line: str) -> list[str]:
    line = line.strip()
    line = line[1:] if line.startswith("|") else line
    line = line[:-1] if line.endswith("|") and not line.endswith("\\|") else line
    return [cell.strip().replace("\\|", "|") for cell in re.split(r"(?<!\\)\|", line)]


def _table(lines: list[str]) -> str:
    head = "".join(f"<th>{inline(c)}</th>" for c in _cells(lines[0]))
    body = "".join(
        "<tr>" + "".join(f"<td>{inline(c)}</td>" for c in _cells(row)) + "</tr>"
        for row in lines[2:]
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _list(lines: list[str], ordered: bool) -> str:
    pattern = _NUMBERED if ordered else _BULLET
    items: list[str] = []
    for line in lines:
        match = pattern.match(line)
        if match:
            items.append(match[1])
        else:  # an indented continuation line belongs to the previous item
            items[-1] += " " + line.strip()
    tag = "ol" if ordered else "ul"
    return f"<{tag}>" + "".join(f"<li>{inline(item)}</li>" for item in items) + f"</{tag}>"


def _take(lines: list[str], i: int, keep) -> int:
    while i < len(lines) and keep(lines[i]):
        i += 1
    return i


def markdown_to_html(text: str, *, heading_offset: int = 0) -> str:
    """Render Markdown ``text`` to an HTML fragment; headings are demoted by ``heading_offset``.

    Examples
    --------
    >>> markdown_to_html("# Result\\n\\nγ = 1.2\\n\\n- stable\\n- *robust*", heading_offset=2)
    '<h3>Result</h3>\\n<p>γ = 1.2</p>\\n<ul><li>stable</li><li><em>robust</em></li></ul>'
    """
    lines = text.strip("\n").splitlines()
    blocks: list[str] = []
    i = 0
    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        block, i = _block(lines, i, heading_offset)
        blocks.append(block)
    return "\n".join(blocks)


def _is_table(lines: list[str], i: int) -> bool:
    return lines[i].lstrip().startswith("|") and i + 1 < len(lines) and bool(
        _TABLE_RULE.match(lines[i + 1])
    )


def _block(lines: list[str], i: int, heading_offset: int) -> tuple[str, int]:
    """The HTML of the block starting at line ``i`` and the index of the line after it."""
    line = lines[i]
    if line.lstrip().startswith("```"):
        end = _take(lines, i + 1, lambda s: not s.lstrip().startswith("```"))
        code = html.escape("\n".join(lines[i + 1 : end]), quote=False)
        return f"<pre><code>{code}</code></pre>", end + 1
    if heading := _HEADING.match(line):
        level = min(6, len(heading[1]) + heading_offset)
        return f"<h{level}>{inline(heading[2])}</h{level}>", i + 1
    if _is_table(lines, i):
        end = _take(lines, i + 2, lambda s: s.lstrip().startswith("|"))
        return _table(lines[i:end]), end
    if _BULLET.match(line) or _NUMBERED.match(line):
        ordered = not _BULLET.match(line)
        item = _NUMBERED if ordered else _BULLET
        end = _take(lines, i + 1, lambda s: bool(item.match(s)) or s.startswith((" ", "\t")))
        return _list([s for s in lines[i:end] if s.strip()], ordered), end
    end = _take(lines, i + 1, lambda s: bool(s.strip()) and not _starts_block(s))
    return "<p>" + inline(" ".join(s.strip() for s in lines[i:end])) + "</p>", end


def _starts_block(line: str) -> bool:
    stripped = line.lstrip()
    return (
        stripped.startswith(("```", "|"))
        or bool(_HEADING.match(line))
        or bool(_BULLET.match(line))
        or bool(_NUMBERED.match(line))
    )
