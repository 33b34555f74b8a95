"""Parameter overrides of the Bosch SCARA plant functions, and the Jm1 sensitivity section."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robustctl.errors import RobotModelError
from robustctl_plants.bosch_scara import (
    joint_model,
    lpv_joint_model,
    parameters,
    uncertain_joint_model,
)
from robustctl_plants.bosch_scara.parameters import OVERRIDABLE
from robustctl_plants.bosch_scara.problems import (
    mixsyn_design,
    mixsyn_problem,
    robust_problem,
)
from robustctl_plants.bosch_scara.sections import jm_sensitivity

JM_PRINTED, JM_CORRECTED = 1.075e-2, 1.075e-4

MAKERS = {
    "parameters": lambda ov: parameters(1, overrides=ov),
    "joint_model": lambda ov: joint_model(1, overrides=ov),
    "uncertain_joint_model": lambda ov: uncertain_joint_model(1, overrides=ov),
    "lpv_joint_model": lambda ov: lpv_joint_model(1, overrides=ov),
    "mixsyn_problem": lambda ov: mixsyn_problem(1, overrides=ov),
    "robust_problem": lambda ov: robust_problem(1, overrides=ov),
}


def _matrices(sys):
    return [np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C, sys.D)]


def _same(a, b) -> bool:
    return all(np.array_equal(x, y) for x, y in zip(_matrices(a), _matrices(b), strict=True))


# --- validation -----------------------------------------------------------------------------


@pytest.mark.parametrize("maker", sorted(MAKERS))
def test_unknown_name_is_rejected_with_the_valid_names(maker):
    with pytest.raises(RobotModelError) as exc:
        MAKERS[maker]({"Jmm": 1e-4})
    msg = str(exc.value)
    assert "'Jmm'" in msg and "valid names: " + ", ".join(OVERRIDABLE) in msg


@pytest.mark.parametrize("name", ["JL", "FvL", "Ks"])
def test_uncertain_parameters_are_not_overridable(name):
    with pytest.raises(RobotModelError, match=f"{name}.*joint_model"):
        parameters(1, overrides={name: 1.0})


@pytest.mark.parametrize(
    "overrides",
    [{"Jm": 0.0}, {"Jm": -1e-4}, {"N": math.nan}, {"Km": math.inf}, {"Rm": "big"},
     {"Fv": -1e-3}],
)
def test_bad_values_are_rejected_with_the_name(overrides):
    (name,) = overrides
    with pytest.raises(RobotModelError, match=rf"overrides\['{name}'\]"):
        parameters(2, overrides=overrides)


def test_overrides_must_be_a_mapping():
    with pytest.raises(RobotModelError, match="mapping"):
        parameters(1, overrides=[("Jm", 1e-4)])


def test_friction_and_damping_may_be_zero():
    p = parameters(1, overrides={"Fv": 0, "Ds": 0.0})
    assert p["Fv"].value == 0.0 and p["Ds"].value == 0.0


# --- defaults unchanged, overrides threaded -------------------------------------------------


def test_no_override_is_the_default_model_bit_for_bit():
    base = parameters(1)
    assert parameters(1, overrides=None) == base and parameters(1, overrides={}) == base
    assert _same(joint_model(1, overrides={}), joint_model(1))
    # the printed value given explicitly is the same float: identical matrices
    assert _same(joint_model(1, overrides={"Jm": JM_PRINTED}), joint_model(1))
    assert _same(robust_problem(1, overrides={"Jm": JM_PRINTED}).P, robust_problem(1).P)


def test_override_replaces_only_the_named_value_and_records_it():
    base, new = parameters(1), parameters(1, overrides={"Jm": JM_CORRECTED})
    assert new["Jm"].value == JM_CORRECTED and new["Jm"].unit == "kg m²"
    assert "override" in new["Jm"].source and "0.01075" in new["Jm"].source
    assert {k: v for k, v in new.items() if k != "Jm"} == {
        k: v for k, v in base.items() if k != "Jm"
    }


def test_overrides_reach_every_model_form():
    ov = {"Jm": JM_CORRECTED}
    G = joint_model(1, overrides=ov)
    assert not _same(G, joint_model(1))
    # the LFT's nominal and the LPV vertices are the overridden joint model
    nominal = uncertain_joint_model(1, overrides=ov).nominal
    for x, y in zip(_matrices(nominal), _matrices(G), strict=True):
        np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-9)
    psys = lpv_joint_model(1, overrides=ov)
    p1, p2 = psys.params[0]
    assert _same(psys.vertices[0], joint_model(1, JL=1 / p1, FvL=p2 / p1, overrides=ov))
    assert _same(mixsyn_problem(2, overrides=ov).plant, G)
    assert _same(robust_problem(1, overrides=ov).uncertain.M, uncertain_joint_model(1,
                                                                                  overrides=ov).M)


# --- closed forms ----------------------------------------------------------------------------


@pytest.mark.parametrize("jm", [JM_PRINTED, JM_CORRECTED])
def test_two_mass_resonance_and_rigid_body_gain_closed_form(jm):
    """Without friction, with an ideal current input: J_L θ̈_L = Ks x3, Jm θ̈_m = Km i − N Ks x3.

    Then ẍ3 = (N Km/Jm) i − Ks (N²/Jm + 1/J_L) x3, so the poles are 0, 0, ±jω_r with
    ω_r² = Ks (N²/Jm + 1/J_L), and s² θ_L/i = (Km/N)/(J_L + Jm/N²) · ω_r²/(s² + ω_r²).
    """
    JL = 9.18
    G = joint_model(1, JL=JL, FvL=0.0, overrides={"Jm": jm, "Fv": 0.0})
    p = parameters(1)
    N, Ks, Km = p["N"].value, p["Ks"].value, p["Km"].value
    A = np.asarray(G.A)
    A_mech, b_i = A[:4, :4], A[:4, 4]  # states (θ_L, θ̇_L, x3, θ̇_m); the current drives θ̇_m
    wr = math.sqrt(Ks * (N**2 / jm + 1 / JL))
    lam = np.linalg.eigvals(A_mech)
    lam = lam[np.argsort(lam.imag)]
    np.testing.assert_allclose(lam, [-1j * wr, 0, 0, 1j * wr], atol=1e-9 * wr)
    rigid = (Km / N) / (JL + jm / N**2)
    for s in (0.1j, 1j, 3j * wr):
        theta = np.linalg.solve(s * np.eye(4) - A_mech, b_i)[0]
        assert s**2 * theta == pytest.approx(rigid * wr**2 / (s**2 + wr**2), rel=1e-9)


def test_velocity_dc_gain_does_not_depend_on_jm():
    """At DC the PI loop gives i = u and the twist is constant: θ̇_L/u = (Km/N)/(F_vL + Fv/N²)."""
    p = parameters(1)
    N, Km, Fv, FvL = (p[k].value for k in ("N", "Km", "Fv", "FvL"))
    expected = (Km / N) / (FvL + Fv / N**2)
    for jm in (JM_PRINTED, JM_CORRECTED):
        G = joint_model(1, overrides={"Jm": jm})
        A, B = np.asarray(G.A), np.asarray(G.B)
        # θ_L (state 0) feeds nothing back, so the velocity subsystem is states 1..5
        x = np.linalg.solve(A[1:, 1:], -B[1:, 0])
        assert x[0] == pytest.approx(expected, rel=1e-10)


def test_reflected_inertia_as_spec_states():
    """'Jm1 as printed reflects to 179 kg m² at the link, 19.5× J_L1' (J_L1 = 9.18).

    Quoted from docs/models/bosch_scara.md §Corrections.
    """
    ol = jm_sensitivity.open_loop(None)
    assert round(ol["reflected_inertia"]) == 179
    assert round(ol["reflected_inertia"] / 9.18, 1) == 19.5
    small = jm_sensitivity.open_loop({"Jm": JM_CORRECTED})
    assert small["reflected_inertia"] == pytest.approx(ol["reflected_inertia"] / 100, rel=1e-12)
    JL = ol["JL"]
    assert small["rigid_body_gain"] / ol["rigid_body_gain"] == pytest.approx(
        (JL + ol["reflected_inertia"]) / (JL + small["reflected_inertia"]), rel=1e-12)


# --- the section ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def section():
    return jm_sensitivity.run(quick=True, verbose=False)


def _leaves(obj):
    if isinstance(obj, dict):
        for v in obj.values():
            yield from _leaves(v)
    elif isinstance(obj, list | tuple):
        for v in obj:
            yield from _leaves(v)
    else:
        yield obj


def test_section_numbers_are_finite(section):
    nums = section.numbers
    for case in ("Jm_printed", "Jm_suspected"):
        values = [v for v in _leaves(nums[case]) if isinstance(v, float)]
        assert values and all(math.isfinite(v) for v in values)
        assert nums[case]["mixsyn1"]["stable"] and nums[case]["robust"]["stable"]
    assert nums["Jm_printed"]["open_loop"]["Jm"] == JM_PRINTED
    assert nums["Jm_suspected"]["open_loop"]["Jm"] == JM_CORRECTED


def test_section_printed_case_is_the_default_model(section):
    printed = section.numbers["Jm_printed"]
    assert printed["mixsyn1"]["gamma"] == mixsyn_design(1).hinf.gamma


def test_section_comparisons_and_verdicts(section):
    nums = section.numbers
    by_label = {c.quantity: c for c in section.comparisons}
    d1 = by_label["§4.6.1 design 1: γ"]
    assert d1.ours == nums["Jm_suspected"]["mixsyn1"]["gamma"] and d1.reference == 0.9856
    assert f"{nums['Jm_printed']['mixsyn1']['gamma']:.4g}" in d1.note
    for v in nums["verdicts"]:
        assert v["gap_printed"] >= 1 and v["gap_suspected"] >= 1
        if v["verdict"] == "narrowed":
            assert jm_sensitivity.CLOSED < v["gap_suspected"] < v["gap_printed"]
    assert set(section.figures) == set(section.captions)
