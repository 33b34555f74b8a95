"""The parameter tables of docs/models/bosch_scara.md say what ``parameters()`` returns.

The model document is the reader's reference for every number of the joint servo model; this
test reads its two tables back and compares each value and range with the code, so that a change
of a number in one place and not the other fails. The document rounds to four significant
digits, hence the relative tolerance of 1e-3.
"""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

import pytest

from robustctl_plants.bosch_scara.parameters import parameters

DOC = Path(__file__).resolve().parents[1] / "docs" / "models" / "bosch_scara.md"
RTOL = 1e-3  # the document's four significant digits


def _number(text: str) -> float:
    return float(Fraction(text.strip())) if "/" in text else float(text)


def _table(joint: int) -> dict[str, tuple[float, tuple[float, float] | None]]:
    text = DOC.read_text(encoding="utf-8")
    section = text.split(f"### Joint {joint}\n", 1)[1].split("\n### ", 1)[0]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        name = re.match(r"`(\w+)`", cells[0]) if len(cells) == 4 else None
        if name is None:
            continue
        value, _, rng = cells[1].partition(", range ")
        bounds = None
        if rng:
            lo, hi = rng.strip("[]").split(",")
            bounds = (_number(lo), _number(hi))
        rows[name[1]] = (_number(value), bounds)
    return rows


@pytest.mark.parametrize("joint", [1, 2])
def test_every_parameter_is_in_the_document_with_its_value_and_range(joint):
    table, code = _table(joint), parameters(joint)
    assert set(table) == set(code), "the document's and the code's parameter names differ"
    for name, (value, bounds) in table.items():
        p = code[name]
        assert value == pytest.approx(p.value, rel=RTOL, abs=1e-12), name
        assert (bounds is None) == (p.range is None), name
        if bounds is not None:
            assert bounds == pytest.approx(p.range, rel=RTOL), name
