"""Report section ``selection`` (thesis §6.3), quick mode."""

from __future__ import annotations

import json

import pytest

from robustctl_plants.bosch_scara.report import REPORT
from robustctl_plants.bosch_scara.sections import selection


@pytest.fixture(scope="module")
def result():
    return selection.run(quick=True, verbose=False)


def test_registered_and_figures(result):
    assert "selection" in REPORT.section_ids
    assert set(result.figures) == set(result.captions)
    # quick mode simulates the line task only (the 10 s circles path is the full report's)
    assert set(selection.CAPTIONS) - set(result.figures) == {"two_circles_simulated_tracking"}
    json.dumps(result.numbers)  # everything the section records is JSON


def test_two_circles_select_the_thesis_structure(result):
    circles = result.numbers["two_circles"]
    assert circles["structure"] == "RRR"  # thesis §6.3.1
    assert circles["path_error_max_m"] < 1e-6  # every sample reached to the IK tolerance
    ranks = [r for r in circles["ranking"] if r["feasible"]]
    assert ranks == sorted(ranks, key=lambda r: r["condition_mean"])
    assert circles["control"]["default"] == {"family": "linear", "method": "mu"}
    assert circles["control"]["choices"]["known"]["method"] == "computed_torque"


def test_line_in_joint_space_is_an_arc(result):
    line = result.numbers["line"]
    # only the end poses are Cartesian: a revolute waist bends the path off the chord (Fig. 6.13)
    assert line["figures_show"].startswith("RRT") and line["chord_deviation_max_m"] > 1e-3
    assert line["thesis_structure_rank"] >= 1
    cmp = {c.quantity: c for c in result.comparisons}
    assert cmp["selected structure, line"].ours == line["structure"]


def test_line_verified_by_simulation_beside_the_linearised_verdict(result):
    ctrl = result.numbers["line"]["control"]
    assert "simulation" not in result.numbers["two_circles"]["control"]
    sim = ctrl["simulation"]["default"]
    assert sim["method"] == ctrl["default"]["method"] == "pid"
    # the selected Cartesian TTT has constant, decoupled inertia: the linearisation is exact,
    # both verdicts pass and the simulated error is integration error only
    assert sim["passed"] and ctrl["verification"]["passed"]
    assert sim["peak_error"] < 1e-5 and sim["reasons"][0]["threshold"] == 1e-3
    assert "line_simulated_tracking" in result.figures
