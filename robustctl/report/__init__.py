"""Report building: sections of a design study rendered into a self-contained folder.

``SectionResult``/``Comparison`` are what a study section returns; ``Report`` runs an ordered list
of sections into ``index.html``, ``report.md``, ``results.json`` and ``figures/``;
``run_section_script`` runs one section from the command line (figures, numbers.json, table).
"""

from .builder import Report, SectionFailed
from .script import run_section_script
from .section import Comparison, SectionResult

__all__ = ["Comparison", "Report", "SectionFailed", "SectionResult", "run_section_script"]
