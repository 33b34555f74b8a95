"""What one section of a design study returns.

A section is a function ``run(*, quick: bool = False, verbose: bool = False) -> SectionResult``,
optionally with a ``context=None`` keyword through which a report build shares one object among
its sections (:class:`~robustctl.report.builder.Report`'s ``context``). It computes, makes its
figures (matplotlib Figures, never shown) and returns every number it computed, plus the
comparisons of our numbers with a reference (e.g. the thesis's printed values).
"""

from __future__ import annotations

import logging
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..errors import InvalidOptionError, RobustCtlError
from ..progress import log_progress

__all__ = [
    "DEFAULT_TOLERANCE", "VERDICTS", "Comparison", "SectionFailed", "SectionResult",
    "section_logger",
]

#: Relative tolerance within which our number "meets" a printed reference number, unless the
#: comparison states its own: 5 %, the scatter expected between two implementations of the same
#: design on a model that the reference does not fully state.
DEFAULT_TOLERANCE = 0.05

#: The verdicts of :attr:`Comparison.verdict`.
VERDICTS = ("meets", "misses", "n.a.")

_REQUIREMENT = re.compile(
    r"^\s*(<=|>=|<|>|≤|≥)\s*([-+−]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(?:[^\d\s].*)?$"
)
_HOLDS = {
    "<": lambda a, b: a < b, "<=": lambda a, b: a <= b, "≤": lambda a, b: a <= b,
    ">": lambda a, b: a > b, ">=": lambda a, b: a >= b, "≥": lambda a, b: a >= b,
}


def _number(value: object) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    value = float(value)
    return value if math.isfinite(value) else None


@dataclass(frozen=True)
class Comparison:
    """Our value of a quantity beside a reference value (``None`` when there is none).

    ``note`` is a one-line explanation, required in spirit wherever the two differ. A reference
    is a number to reproduce, a requirement written as a comparison (``"< 20"``, ``"≤ 1"``,
    ``">= 0.5"``), any other text, or ``None``. ``tolerance`` is the relative tolerance within
    which our number meets a reference number (default :data:`DEFAULT_TOLERANCE`).

    Examples
    --------
    >>> Comparison("overshoot", 46.2, "< 20", "%").verdict
    'misses'
    >>> Comparison("γ", 1.02, 1.0).verdict, Comparison("γ", 1.02, 1.0, tolerance=0.01).verdict
    ('meets', 'misses')
    >>> Comparison("order", 13).verdict
    'n.a.'
    """

    quantity: str
    ours: float | str
    reference: float | str | None = None
    unit: str = ""
    note: str = ""
    source: str = "thesis"
    tolerance: float | None = None

    def __post_init__(self) -> None:
        tol = self.tolerance
        if tol is not None and not (_number(tol) is not None and tol >= 0):
            raise InvalidOptionError(
                f"Comparison {self.quantity!r}: tolerance={tol!r} must be a finite relative "
                "tolerance ≥ 0 (e.g. 0.05 for 5 %) or None for the default"
            )

    @property
    def difference(self) -> float | None:
        """Relative difference ``(ours − reference)/|reference|`` for numbers, else ``None``."""
        ours, ref = self.ours, self.reference
        if isinstance(ours, int | float) and isinstance(ref, int | float) and ref:
            return (float(ours) - float(ref)) / abs(float(ref))
        return None

    @property
    def verdict(self) -> str:
        """``"meets"``, ``"misses"`` or ``"n.a."`` (see :data:`VERDICTS`).

        A requirement (``"< 20"`` …) is met when our number satisfies it; a reference number
        when ``|ours − reference| ≤ tolerance·|reference|``. Anything else, a missing or
        non-finite number of ours included, is ``"n.a."``: nothing to judge.
        """
        ours = _number(self.ours)
        if ours is None or self.reference is None:
            return "n.a."
        ref = _number(self.reference)
        if ref is not None:
            tol = DEFAULT_TOLERANCE if self.tolerance is None else float(self.tolerance)
            return "meets" if abs(ours - ref) <= tol * abs(ref) else "misses"
        match = _REQUIREMENT.match(str(self.reference)) if isinstance(self.reference, str) else None
        if match is None:
            return "n.a."
        bound = float(match[2].replace("−", "-"))
        return "meets" if _HOLDS[match[1]](ours, bound) else "misses"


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


class SectionFailed(RobustCtlError):
    """A section of a report could not be loaded, raised, or returned something unusable."""

    def __init__(self, section_id: str, cause: BaseException):
        self.section_id = section_id
        self.cause = cause
        super().__init__(f"section {section_id!r} failed: {type(cause).__name__}: {cause}")
