"""Cross-links between the sections of a report.

A section's text links to another section with an ordinary Markdown link to its anchor,
``[the μ-synthesis section](#sec-mu_synthesis)``; the anchor ``sec-<id>`` is what both renderers
give every section. A report built with only some sections (``robustctl report NAME --section``)
keeps the link text of a section it does not contain and drops the dead link.
"""

from __future__ import annotations

import re
from collections.abc import Collection

__all__ = ["resolve_section_links", "section_anchor", "section_link"]

_SECTION_LINK = re.compile(r"\[([^\]]+)\]\(#sec-([A-Za-z][A-Za-z0-9_-]*)\)")


def section_anchor(section_id: str) -> str:
    """The anchor (HTML ``id``) of a section: ``sec-<id>``."""
    return f"sec-{section_id}"


def section_link(section_id: str, text: str) -> str:
    """Markdown for a link to another section of the report.

    Examples
    --------
    >>> section_link("mu_synthesis", "the μ-synthesis section")
    '[the μ-synthesis section](#sec-mu_synthesis)'
    """
    return f"[{text}](#{section_anchor(section_id)})"


def resolve_section_links(text: str, present: Collection[str]) -> str:
    """Keep the links to sections in ``present``; replace the others by their text.

    Examples
    --------
    >>> resolve_section_links("see [μ](#sec-mu) and [LPV](#sec-lpv)", present={"mu"})
    'see [μ](#sec-mu) and LPV'
    """
    return _SECTION_LINK.sub(lambda m: m[0] if m[2] in present else m[1], text)
