"""robustctl_plants.bosch_scara.designs: the study's designs and the per-build cache the sections
share.

The LPV building blocks (generalized plant, spiral, shrunk boxes) are checked in
tests/test_lpv_scara.py, the D-K iteration on the robust problem in tests/test_dk_scara.py.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest

from robustctl_plants.bosch_scara import designs
from robustctl_plants.bosch_scara.designs import Designs, thesis_reduced_controller
from robustctl_plants.bosch_scara.problems import mixsyn_design, robust_hinf_design
from robustctl_plants.bosch_scara.report import REPORT, SECTION_IDS

CORRECTED = {"Jm": 1.075e-4}  # the jm_sensitivity section's second case


@pytest.fixture
def calls(monkeypatch):
    """Replace the three design functions by fakes that record each call and return a new object."""
    log: list[tuple[str, dict]] = []

    def fake(kind):
        def compute(*args, **kwargs):
            log.append((kind, {"args": args, **kwargs}))
            return object()

        return compute

    monkeypatch.setattr(designs, "mu_controller", fake("mu"))
    monkeypatch.setattr(designs, "mixsyn_design", fake("mixsyn"))
    monkeypatch.setattr(designs, "robust_hinf_design", fake("robust_hinf"))
    return log


def test_the_mu_design_is_computed_once_per_quick_setting(calls):
    study = Designs()
    assert study.designed_mu(quick=True) is None and calls == []  # asking designs nothing
    quick = study.mu(quick=True, verbose=True)
    assert study.designed_mu(quick=True) is quick and study.designed_mu(quick=False) is None
    assert study.mu(quick=True) is quick  # verbose is not part of the key
    full = study.mu(quick=False)
    assert full is not quick and study.mu(quick=False) is full
    assert calls == [("mu", {"args": (), "quick": True, "verbose": True}),
                     ("mu", {"args": (), "quick": False, "verbose": False})]


def test_h_inf_designs_are_kept_by_number_and_overrides(calls):
    study = Designs()
    one = study.mixsyn(1)
    assert study.mixsyn(1, overrides=None) is one
    assert study.mixsyn(2) is not one
    light = study.mixsyn(1, overrides=CORRECTED)
    assert light is not one and study.mixsyn(1, overrides=dict(CORRECTED)) is light  # equal dict
    plain = study.robust_hinf()
    assert study.robust_hinf() is plain and study.robust_hinf(overrides=CORRECTED) is not plain
    assert [kind for kind, _ in calls] == ["mixsyn", "mixsyn", "mixsyn", "robust_hinf",
                                           "robust_hinf"]
    assert calls[2][1] == {"args": (1,), "overrides": CORRECTED}


def test_another_cache_shares_nothing(calls):
    first, second = Designs(), Designs()
    assert first.mu(quick=True) is not second.mu(quick=True)
    assert first.robust_hinf() is not second.robust_hinf()
    assert len(calls) == 4


def test_a_kept_design_is_the_one_a_section_computes_alone():
    # Sharing a design between sections must change no number of the report: the cached design
    # is bit for bit the one computed afresh (the synthesis is deterministic).
    study = Designs()
    for kept, alone in ((study.robust_hinf(), robust_hinf_design(1)),
                        (study.mixsyn(1), mixsyn_design(1))):
        assert kept.hinf.gamma == alone.hinf.gamma
        for name in "ABCD":
            np.testing.assert_array_equal(getattr(kept.K, name), getattr(alone.K, name))


def test_the_report_hands_one_designs_to_the_sections_that_use_designs():
    assert isinstance(REPORT.new_context(), Designs)
    takes = {sid for sid in SECTION_IDS
             if "context" in inspect.signature(REPORT.load(sid)).parameters}
    assert takes == {"nominal_mixsyn", "robust_hinf", "robust_hinf_mu", "mu_synthesis",
                     "hinf_vs_mu", "order_reduction", "jm_sensitivity", "nonlinear_control"}


def test_thesis_reduced_controller_is_the_printed_order_4_controller():
    # thesis §4.6.5 prints Ak upper triangular: its poles are the diagonal, all stable
    K = thesis_reduced_controller()
    assert (K.nstates, K.ninputs, K.noutputs) == (4, 1, 1)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(K.A).real),
                               1e7 * np.array([-1.10885243042, -0.01072683827, -0.00008493253,
                                               -0.00000000012]), rtol=1e-12)
    assert float(K.D[0, 0]) == 0.00567015468


@pytest.mark.parametrize(("opt", "backoff", "expected"), [
    (4.2361031, 1e-2, 4.28), (4.2369504, 1e-2, 4.28), (0.98, 1e-2, 0.99), (123.4, 1e-3, 124.0),
    (1.0, 1e-2, 1.01)])
def test_design_gamma_is_the_backed_off_optimum_rounded_up_to_three_digits(opt, backoff,
                                                                            expected):
    from robustctl_plants.bosch_scara.problems import design_gamma

    g = design_gamma(opt, backoff)
    assert g == pytest.approx(expected, rel=1e-12)
    assert g >= (1 + backoff) * opt * (1 - 1e-9)


@pytest.mark.parametrize(("opt", "backoff"), [(0.0, 1e-2), (np.nan, 1e-2), (4.2, 0.0),
                                              (np.inf, 1e-2)])
def test_design_gamma_refuses_what_has_no_design(opt, backoff):
    from robustctl.errors import DimensionError
    from robustctl_plants.bosch_scara.problems import design_gamma

    with pytest.raises(DimensionError, match="design_gamma"):
        design_gamma(opt, backoff)


def test_the_constant_d_design_is_well_conditioned_above_the_optimum():
    # The γ-optimal central controller of the constant-D problem moved σ̄(N22) by 7 % when the
    # scaling moved by 1e-9 (the bisection ends on another γ within its tolerance); at the
    # report's design γ, 1 % above the optimum, the same perturbation moves it by 6e-6.
    from robustctl import hinf_norm, hinfsyn
    from robustctl_plants.bosch_scara.problems import (
        CONSTANT_D_BACKOFF,
        HINF_RTOL,
        best_constant_scaling,
        design_gamma,
        robust_problem,
    )

    prob = robust_problem(1)
    D, _ = best_constant_scaling(prob)
    peaks, gammas = [], []
    for eps in (0.0, 1e-9, -1e-9):
        P = prob.generalized.scale_uncertainty([1.0, D[1] * (1 + eps)])
        g = design_gamma(hinfsyn(P, rtol=HINF_RTOL).gamma, CONSTANT_D_BACKOFF)
        res = hinfsyn(P, gamma_range=(g, g))
        gammas.append(g)
        peaks.append(hinf_norm(res.CL[2:, 2:]).value)
        assert res.stable and res.verified_norm <= g
    assert len(set(gammas)) == 1
    assert max(peaks) - min(peaks) <= 5e-5 * max(peaks)
    design = robust_hinf_design(scaling=D, backoff=CONSTANT_D_BACKOFF)
    assert design.hinf.gamma == gammas[0]
    assert hinf_norm(design.hinf.CL[2:, 2:]).value == pytest.approx(peaks[0], rel=1e-9)
