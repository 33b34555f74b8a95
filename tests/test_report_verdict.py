"""The verdict of a comparison (meets / misses / n.a.) and the column that shows it."""

from __future__ import annotations

import pytest

from robustctl.errors import InvalidOptionError
from robustctl.report import Comparison
from robustctl.report._common import VERDICT_COLUMN, comparison_record, comparison_rows
from robustctl.report.section import DEFAULT_TOLERANCE, VERDICTS


@pytest.mark.parametrize(
    ("ours", "reference", "verdict"),
    [
        # the case: 46.2 % overshoot against the thesis's "< 20" requirement
        (46.2, "< 20", "misses"),
        (6.99, "< 20", "meets"),
        (20.0, "< 20", "misses"),  # strict: the bound itself fails "<"
        (20.0, "≤ 20", "meets"),
        (20.0, "<= 20", "meets"),
        (0.5, "> 0.5", "misses"),
        (0.5, "≥ 0.5", "meets"),
        (1.2, ">= 1e0", "meets"),
        (-3.0, "< −2", "meets"),  # a typographic minus
        (8.7, "< 10 s", "meets"),  # a unit after the bound
        (0.975, "≈ 1", "n.a."),  # not a requirement: text
        (13.95, "≈ 14 … 17", "n.a."),
        ("see the μ section", 0.9, "n.a."),  # nothing of ours to judge
        (float("nan"), "< 10", "n.a."),
        (1.0, None, "n.a."),
        (True, 1.0, "n.a."),  # a flag is not a number
    ],
)
def test_requirements_and_missing_values(ours, reference, verdict):
    assert Comparison("q", ours, reference).verdict == verdict


def test_a_reference_number_is_met_within_the_relative_tolerance():
    ref = 0.94998
    inside = ref * (1 + 0.999 * DEFAULT_TOLERANCE)
    outside = ref * (1 + 1.001 * DEFAULT_TOLERANCE)
    assert Comparison("σ̄", inside, ref).verdict == "meets"
    assert Comparison("σ̄", outside, ref).verdict == "misses"
    assert Comparison("σ̄", 2 * ref - outside, ref).verdict == "misses"  # symmetric
    assert Comparison("σ̄", outside, ref, tolerance=0.1).verdict == "meets"
    assert Comparison("σ̄", ref, ref, tolerance=0.0).verdict == "meets"
    assert Comparison("zero", 0.0, 0).verdict == "meets"  # |0 − 0| ≤ tol · 0
    assert Comparison("zero", 1e-12, 0).verdict == "misses"


@pytest.mark.parametrize("tolerance", [-0.1, float("nan"), float("inf"), "5 %"])
def test_a_bad_tolerance_is_a_typed_error(tolerance):
    with pytest.raises(InvalidOptionError, match="tolerance"):
        Comparison("q", 1.0, 1.0, tolerance=tolerance)


def test_every_table_row_and_record_carries_the_verdict():
    comparisons = [
        Comparison("overshoot", 46.2, "< 20", "%"),
        Comparison("γ", 1.02, 1.0, tolerance=0.01),
        Comparison("order", 13, None, "states"),
    ]
    rows = comparison_rows(comparisons)
    assert rows[0][VERDICT_COLUMN] == "verdict"
    assert [row[VERDICT_COLUMN] for row in rows[1:]] == ["misses", "misses (±1 %)", "n.a."]
    assert [comparison_record(c)["verdict"] for c in comparisons] == ["misses", "misses", "n.a."]
    assert {row[VERDICT_COLUMN].split()[0] for row in rows[1:]} <= set(VERDICTS)
