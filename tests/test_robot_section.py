"""The robot_core study section runs in quick mode and reports Table A.3 beside our values."""

from __future__ import annotations

import json
import math

import pytest

from robustctl.report.section import SectionResult
from robustctl.robot import presets
from robustctl_plants.bosch_scara.sections import robot_core


@pytest.fixture(scope="module")
def result() -> SectionResult:
    return robot_core.run(quick=True, verbose=False)


def test_section_contents(result):
    assert isinstance(result, SectionResult)
    expected = {"fig2_4_rrr_workspace_twist", "fig2_5_rrt_workspace_stroke",
                "fig2_6_abb_manipulability", "fig2_7_stanford_manipulability",
                "fig3_10_puma_M11", "fig3_11_puma_M12", "fig3_12_puma_M22",
                "fig3_13_puma_M22_q3", "bosch_scara_inertia"}
    assert set(result.figures) == expected
    assert set(result.captions) <= set(result.figures)
    json.dumps(result.numbers)  # serialisable


def test_section_numbers_are_the_cores(result):
    b = result.numbers["bosch_scara"]
    assert abs(b["M11_theta2_0"] - 10.9) < 1e-9 and abs(b["M11_theta2_pi2"] - 7.46) < 1e-9
    assert (b["m1_kg"], b["m2_kg"]) == pytest.approx(presets.calibrate_bosch_scara(), rel=1e-14)
    table = {c.quantity: c for c in result.comparisons}
    assert table["Bosch SCARA J_L1 = M11(θ2 = 0)"].reference == 10.9
    assert table["Bosch SCARA J_L1 = M11(θ2 = π/2)"].reference == 7.46
    # ABB optimum against the closed form of Eq. 18 maximised analytically over θ2:
    # max_θ2 |a2 C2 + a3 C23| = |a2 + a3 e^{iθ3}|, so μ* = a2 a3 max_θ3 |S3| |a2 + a3 e^{iθ3}|
    abb = result.numbers["manipulability"]["abb"]
    a2, a3 = abb["a2_m"], abb["a3_m"]
    th3 = [k * math.pi / 20000 for k in range(20001)]
    best = max(a2 * a3 * abs(math.sin(t)) * math.hypot(a2 + a3 * math.cos(t), a3 * math.sin(t))
               for t in th3)
    assert abb["mu_max"] == pytest.approx(best, rel=2e-2)  # the section's grid is coarse
    assert abb["mu_max"] <= best * (1 + 1e-12)
