"""Numeric regression: the quick report's numbers against the committed reference."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import pytest
from regression_compare import (
    CRITERIA,
    DEPENDS,
    MARGIN,
    TOLERANCES,
    check_criteria,
    comparable_floats,
    compare,
    reference_view,
    spread_of,
    tolerance_for,
    tolerance_of,
)

from robustctl.report._common import comparison_record, to_jsonable
from robustctl_plants.bosch_scara.report import REPORT

REFERENCE = Path(__file__).with_name("reference_quick.json")


def _reference() -> dict:
    return json.loads(REFERENCE.read_text(encoding="utf-8"))


def test_reference_covers_exactly_the_report_sections():
    ref = _reference()
    assert ref["report"] == "bosch-scara" and ref["quick"] is True
    assert list(ref["sections"]) == list(REPORT.section_ids), (
        "sections were added or removed: regenerate with tests/regression/make_reference.py"
    )


def test_quick_report_numbers_match_the_reference(quick_report):
    ref = _reference()
    problems = compare(reference_view(quick_report.results), ref["sections"],
                       spread=ref["conditioning"])
    assert not problems, "numbers moved (if deliberate, regenerate the reference):\n" + "\n".join(
        problems
    )


def test_quick_report_discrete_outcomes_meet_their_rules(quick_report):
    problems = check_criteria(reference_view(quick_report.results))
    assert not problems, "\n".join(problems)


def test_reference_meets_the_rules_and_carries_its_conditioning():
    ref = _reference()
    assert check_criteria(ref["sections"]) == []
    assert len(ref["conditioning_runs"]) >= 5, "measure the spread over the portability matrix"
    # the spread was measured on these very quantities
    paths = {p for p, _ in comparable_floats(ref["sections"], ref["sections"])}
    assert ref["conditioning"] and set(ref["conditioning"]) <= paths


def test_spread_of_a_dependent_is_measured_only_where_the_choice_matches():
    ref = _reference()["sections"]
    same, other = copy.deepcopy(ref), copy.deepcopy(ref)
    lpv = "lpv.numbers.lpv_gamma"
    same["lpv"]["numbers"]["lpv_gamma"] *= 1.001
    other["lpv"]["numbers"]["reduced_box_scale"] = 0.25  # another box: its γ is not comparable
    other["lpv"]["numbers"]["lpv_gamma"] *= 2.0
    spread = spread_of([ref, same, other], ref=ref)
    assert spread[lpv] == pytest.approx(0.001 * ref["lpv"]["numbers"]["lpv_gamma"])
    assert spread_of([ref, other])[lpv] == pytest.approx(ref["lpv"]["numbers"]["lpv_gamma"])


def test_criteria_constants_are_the_sections_own():
    import regression_compare as rcmp

    from robustctl_plants.bosch_scara.sections import lpv, order_reduction

    assert rcmp.RP_TOLERANCE == order_reduction.RP_TOLERANCE
    assert rcmp.BOX_SCALES == lpv.SCALES and rcmp.GAMMA_GROWTH == lpv.GAMMA_GROWTH
    import inspect

    from robustctl.lpv import lpv_hinfsyn
    from robustctl.lpv.synthesis import _QUADRATIC_BACKOFF

    # backoff=None means the quadratic design's default
    assert inspect.signature(lpv_hinfsyn).parameters["backoff"].default is None
    default = _QUADRATIC_BACKOFF
    assert rcmp.LPV_BACKOFF_LADDER[:3] == (default, 4 * default, 16 * default)


def test_criteria_catch_a_wrong_choice_on_a_copy():
    ref = copy.deepcopy(_reference()["sections"])
    red = ref["order_reduction"]["numbers"]
    red["chosen_order"] += 1  # no longer the passing candidate's order
    bad = check_criteria(ref)
    assert len(bad) == 1 and bad[0].startswith("order_reduction:"), bad
    red["chosen_order"] -= 1
    red["candidates"][-1]["rp_peak_upper"] = 10.0  # the last candidate no longer passes
    assert any("not the first candidate" in p for p in check_criteria(ref))
    red["candidates"][-1]["rp_peak_upper"] = red["full"]["rp"]["peak_upper"]
    it = ref["mu_synthesis"]["numbers"]["iterations"][-1]
    it["controller_order"] += 2
    assert any("controller order" in p for p in check_criteria(ref))
    it["controller_order"] -= 2
    ref["lpv"]["numbers"]["reduced_box_scale"] = 0.25
    assert any("rule picks" in p for p in check_criteria(ref))


def test_a_different_choice_skips_only_its_dependents():
    ref = _reference()["sections"]
    ours = copy.deepcopy(ref)
    ours["order_reduction"]["numbers"]["chosen_order"] = 4
    ours["order_reduction"]["numbers"]["reduced"]["rp"]["peak_upper"] *= 2  # follows the choice
    assert compare(ours, ref) == []
    ours["order_reduction"]["numbers"]["full"]["rp"]["peak_upper"] *= 2  # does not
    (line,) = compare(ours, ref)
    assert line.startswith("order_reduction.numbers.full.rp.peak_upper: "), line
    assert all(choice and deps for choice, deps in DEPENDS)
    assert all(c.why and c.governs for c in CRITERIA)


def test_comparator_catches_a_changed_number_on_a_copy(quick_report):
    # A copy of this session's results with one float moved just past its tolerance must fail,
    # and with it moved to within half the tolerance must pass (the rule is applied, not ignored).
    view = reference_view(quick_report.results)
    path, value, _, key = _first_float(view)
    spread = _reference()["conditioning"]
    assert math.isfinite(tolerance_for(path).rtol)
    step = tolerance_of(path, value, spread)
    moved = copy.deepcopy(view)
    _, _, holder_copy, _ = _first_float(moved)
    holder_copy[key] = value + 2.0 * step
    (line,) = compare(moved, view, spread=spread)
    assert line.startswith(f"{path}: {value + 2.0 * step!r} differs from reference {value!r}")
    holder_copy[key] = value + 0.5 * step
    assert compare(moved, view, spread=spread) == []
    # a measured spread widens the tolerance to MARGIN times the spread, never narrows it
    assert tolerance_of(path, value, {path: step}) == MARGIN * step
    rule = tolerance_for(path)
    assert tolerance_of(path, value, {}) == rule.atol + rule.rtol * abs(value)


def test_a_changed_weight_fails_the_regression_on_a_copy(quick_report, monkeypatch):
    # Recompute one section with the mixed-sensitivity weight's peak bound M = 1.5 -> 1.6
    # (wP1 = (s/M + ωB)/(s + ωB A), thesis §4.6.1) and put it into a copy of this session's
    # results: the comparison with the reference must fail, in that section only.
    from robustctl_plants.bosch_scara import problems
    from robustctl_plants.bosch_scara.sections import nominal_mixsyn

    monkeypatch.setattr(problems, "M_S", 1.6)
    changed = nominal_mixsyn.run(quick=True, verbose=False)
    results = copy.deepcopy(quick_report.results)
    results["sections"]["nominal_mixsyn"].update(
        numbers=to_jsonable(changed.numbers),
        comparisons=[comparison_record(c) for c in changed.comparisons],
    )
    # against this session's own numbers: the weight change shows, and only in that section
    moved = compare(reference_view(results), reference_view(quick_report.results))
    assert moved, "a changed weight went unnoticed"
    assert all(p.startswith("nominal_mixsyn.") for p in moved), moved
    # and against the committed reference of that section
    section = reference_view(results)["nominal_mixsyn"]
    ref = _reference()
    assert compare(section, ref["sections"]["nominal_mixsyn"], "nominal_mixsyn",
                   spread=ref["conditioning"], skip=())


def _first_float(tree, path=""):
    items = tree.items() if isinstance(tree, dict) else enumerate(tree)
    for key, value in items:
        sub = f"{path}.{key}".lstrip(".") if isinstance(tree, dict) else f"{path}[{key}]"
        if isinstance(value, float) and math.isfinite(tolerance_for(sub).rtol):
            return sub, value, tree, key
        if isinstance(value, dict | list):
            found = _first_float(value, sub)
            if found:
                return found
    return None


def test_comparator_rules():
    ref = {"s": {"numbers": {"gamma": 1.0, "order": 13, "mu": [0.5, 0.9], "ok": True,
                             "wall_time_s": 3.0, "name": "K"}}}
    assert compare(copy.deepcopy(ref), ref) == []
    ours = copy.deepcopy(ref)
    ours["s"]["numbers"].update(order=12, ok=False, wall_time_s=99.0, name="K2", extra=1.0)
    ours["s"]["numbers"]["mu"] = [0.5]
    assert compare(ours, ref) == [
        "s.numbers.extra: new quantity (not in the reference)",
        "s.numbers.order: 12 != reference 13",
        "s.numbers.mu: length 1 != reference length 2",
        "s.numbers.ok: False != reference True",
        "s.numbers.name: 'K2' != reference 'K'",
    ]
    del ours["s"]["numbers"]["gamma"]
    assert "s.numbers.gamma: missing (in the reference)" in compare(ours, ref)
    assert tolerance_for("anything.at.all") is TOLERANCES[-1]
    assert all(rule.why for rule in TOLERANCES)
