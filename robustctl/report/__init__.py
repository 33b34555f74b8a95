"""Report building: sections of a design study rendered into a self-contained folder.

``SectionResult``/``Comparison`` are what a study section returns; ``Report`` runs an ordered list
of sections into ``index.html``, ``report.md``, ``results.json`` and ``figures/``;
``run_section_script`` runs one section from the command line (figures, numbers.json, table);
``section_link`` writes a cross-link from one section's text to another section.
"""

from ._links import section_link
from .builder import Report, SectionFailed
from .script import run_section_script
from .section import Comparison, SectionResult

__all__ = [
    "Comparison", "Report", "SectionFailed", "SectionResult", "run_section_script", "section_link",
]
