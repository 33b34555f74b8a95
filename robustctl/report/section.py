"""What one section of a design study returns.

A section is a function ``run(*, quick: bool = False, verbose: bool = False) -> SectionResult``,
optionally with a ``context=None`` keyword through which a report build shares one object among
its sections (:class:`~robustctl.report.builder.Report`'s ``context``). It computes, makes its
figures (matplotlib Figures, never shown) and returns every number it computed, plus the
comparisons of our numbers with a reference (e.g. the thesis's printed values).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..progress import log_progress

__all__ = ["Comparison", "SectionResult", "section_logger"]


@dataclass(frozen=True)
class Comparison:
    """Our value of a quantity beside a reference value (``None`` when there is none).

    ``note`` is a one-line explanation, required in spirit wherever the two differ.
    """

    quantity: str
    ours: float | str
    reference: float | str | None = None
    unit: str = ""
    note: str = ""
    source: str = "thesis"

    @property
    def difference(self) -> float | None:
        """Relative difference ``(ours − reference)/|reference|`` for numbers, else ``None``."""
        ours, ref = self.ours, self.reference
        if isinstance(ours, int | float) and isinstance(ref, int | float) and ref:
            return (float(ours) - float(ref)) / abs(float(ref))
        return None


@dataclass(frozen=True)
class SectionResult:
    """The outcome of one study section.

    Attributes
    ----------
    title : str
        Section heading.
    summary : str
        Markdown: what was computed, how, and what it shows.
    figures : dict
        File stem -> matplotlib Figure, in display order.
    numbers : dict
        Every number the section computed, JSON-serialisable (floats, ints, str, nested
        lists/dicts).
    comparisons : list of Comparison
        Our numbers beside the reference's.
    captions : dict
        File stem -> caption, for figures that need one.
    """

    title: str
    summary: str
    figures: dict[str, Any] = field(default_factory=dict)
    numbers: dict[str, Any] = field(default_factory=dict)
    comparisons: list[Comparison] = field(default_factory=list)
    captions: dict[str, str] = field(default_factory=dict)


def section_logger(section_id: str) -> Callable[[bool, str], None]:
    """The progress reporter of one section: ``log(verbose, msg)``.

    The messages go to the logger ``robustctl.report.<section_id>``
    (:func:`robustctl.progress.log_progress`): printed on stderr as
    ``robustctl.report.<section_id>: msg`` when ``verbose``, a DEBUG record otherwise.

    Examples
    --------
    >>> log = section_logger("demo")
    >>> log(False, "silenced")
    """
    logger = logging.getLogger(f"robustctl.report.{section_id}")

    def log(verbose: bool, msg: str) -> None:
        log_progress(logger, msg, verbose=verbose)

    return log
