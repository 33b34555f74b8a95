"""The two H-infinity study sections run in quick mode and report consistent numbers."""

from __future__ import annotations

import pytest

from robustctl_plants.bosch_scara.sections import nominal_mixsyn, robust_hinf


@pytest.fixture(scope="module")
def mixsyn_section():
    return nominal_mixsyn.run(quick=True, verbose=False)


def test_nominal_mixsyn_section(mixsyn_section):
    res = mixsyn_section
    assert res.numbers["true_plant_assumption_error"].startswith("A4 fails")
    for n in (1, 2):
        d = res.numbers[f"design{n}"]
        assert d["stable_true_plant"] and d["verified_norm"] <= d["gamma"] * (1 + 1e-6)
        assert d["gamma"] / d["gamma_lower"] - 1 <= 6e-4
    quantities = {c.quantity for c in res.comparisons}
    assert {"design 1: γ", "design 2: ωc", "design 1: ‖S‖∞", "design 2: ‖T‖∞"} <= quantities
    assert set(res.figures) == set(res.captions)


def test_robust_hinf_section():
    res = robust_hinf.run(quick=True, verbose=False)
    for key in ("thesis_formulation", "constant_dscaling"):
        num = res.numbers[key]
        assert num["assumptions_hold"] and num["family"]["all_stable"]
        # the H-inf norm of the whole closed loop bounds each of its blocks
        for part in ("sigma_np_peak", "sigma_n11_peak"):
            assert num[part] <= num["verified_norm"] * (1 + 1e-9)
        # Wp·S is the (e_p, r) entry of N22 (nominal plant: identical loop)
        assert num["wp_s_norm_true_plant"] <= num["sigma_np_peak"] * (1 + 1e-7)
    plain = res.numbers["thesis_formulation"]
    worst = plain["n11_entry_peaks"][plain["n11_worst_entry"]][0]
    assert worst == pytest.approx(plain["sigma_n11_peak"], rel=0.01)
    assert set(res.figures) == set(res.captions)
