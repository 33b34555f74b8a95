"""Bosch SCARA H-infinity problems (plants/bosch_scara/problems.py) and their designs."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl.errors import AssumptionError
from robustctl.hinf import augw, hinfsyn
from robustctl.lft import lft_upper
from robustctl_plants.bosch_scara import problems
from robustctl_plants.bosch_scara.model import joint_model


def test_true_plant_s_ks_problem_fails_a4_at_the_integrator():
    # issue 4: SB10AD "A - jωI B1; C2 D21 had not full row rank" on the true joint model
    G = joint_model(1)[0, 0]
    with pytest.raises(AssumptionError) as info:
        hinfsyn(augw(G, problems.mixsyn_weight(1), 1.0), 1, 1)
    assert info.value.assumption == "A4" and "0+0j" in str(info.value)


def test_integrator_shift_moves_only_the_integrator():
    G = joint_model(1)[0, 0]
    Gs, count = problems.shift_integrators(G, 1e-4)
    assert count == 1
    before = np.sort_complex(np.linalg.eigvals(G.A))
    after = np.sort_complex(np.linalg.eigvals(Gs.A))
    expected = np.sort_complex(np.where(np.abs(before) < 1e-9, -1e-4, before))
    np.testing.assert_allclose(after, expected, rtol=1e-9, atol=1e-12)
    # only the modal term r0/s changes, to r0/(s + ε); r0 = lim s G(s), taken at s = 1e-9 j
    r0 = 1e-9j * G(1e-9j)
    for w in (0.1, 1.0, 10.0, 100.0):
        s = 1j * w
        np.testing.assert_allclose(Gs(s), G(s) + r0 * (1 / (s + 1e-4) - 1 / s), rtol=1e-7)


def test_robust_problem_channels_and_weights():
    prob = problems.robust_problem(1)
    P, Wp = prob.P, prob.Wp
    assert prob.note.startswith("no integrator shift") and prob.perf_shape == (2, 2)
    G = joint_model(1)
    i_ep, i_eu, i_y = 2, 3, 4
    i_r, i_d, i_u = 2, 3, 4
    for w in (0.05, 2.0, 40.0):
        Pw, Gw, Wpw = P(1j * w), G(1j * w), complex(Wp(1j * w))
        assert Pw[i_y, i_r] == pytest.approx(1.0)
        np.testing.assert_allclose(Pw[i_y, [i_u, i_d]], -Gw[0], rtol=1e-8)
        assert Pw[i_ep, i_r] == pytest.approx(Wpw, rel=1e-9)
        np.testing.assert_allclose(Pw[i_ep, [i_u, i_d]], -Wpw * Gw[0], rtol=1e-8)
        np.testing.assert_allclose(Pw[i_eu], [0, 0, 0, 0, problems.WU_ROBUST], atol=1e-12)


@pytest.mark.parametrize("delta", [(1.0, -1.0), (-0.5, 0.7)])
def test_robust_problem_uncertainty_channels_reproduce_the_perturbed_plant(delta):
    prob = problems.robust_problem(1)
    perturbed = lft_upper(prob.P, np.diag(delta))  # inputs (r, d, u), outputs (e_p, e_u, y)
    G_delta = lft_upper(prob.uncertain.M, np.diag(delta))  # inputs (u, τ), output θ_L
    for w in (0.3, 9.0):
        np.testing.assert_allclose(perturbed(1j * w)[2, [2, 1]], -G_delta(1j * w)[0], rtol=1e-7)


@pytest.fixture(scope="module")
def design1():
    return problems.mixsyn_design(1)


def _at(sys, w: float) -> complex:
    """``sys(jω)`` of a SISO system by a direct solve on a TB01ID-balanced realization."""
    from robustctl._balance import balance_matrices

    A, B, C = balance_matrices(*(np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C)))
    x = np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B)
    return complex((C @ x + np.asarray(sys.D))[0, 0])


def test_mixsyn_design_analysed_on_true_plant(design1):
    d = design1
    assert d.hinf.stable and d.loop.stable and "s = -0.0001" in d.note
    assert d.hinf.verified_norm <= d.hinf.gamma * (1 + 1e-6)
    for w in (0.01, 1.0, 30.0):  # S + T = 1 on the true plant, and T = GK/(1 + GK)
        # evaluated on balanced realizations: python-control's evaluation of these badly scaled
        # ones moved by 2e-7 between BLAS kernels
        S, T = _at(d.loops.S, w), _at(d.loops.T, w)
        L = _at(d.plant[0, 0], w) * _at(d.K, w)
        assert S + T == pytest.approx(1.0, abs=1e-8)
        assert T == pytest.approx(L / (1 + L), rel=1e-7)
    assert d.reference.steady_state == pytest.approx(1.0, rel=1e-9)  # plant integrator: type 1


def test_robust_hinf_design_stable_on_the_perturbed_family():
    d = problems.robust_hinf_design()
    assert d.hinf.assumptions.holds and d.hinf.stable and d.loop.stable
    prob = problems.robust_problem(1)
    for delta in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        G = lft_upper(prob.uncertain.M, np.diag(delta))
        loop = ct.feedback(ct.series(d.K, G[0, 0]), 1)
        assert np.max(loop.poles().real) < 0


def test_constant_dscaling_leaves_the_perturbed_plant_unchanged():
    # D commutes with diag(δ_J, δ_F): F_u(P_D, Δ) = F_u(P, Δ) for every Δ
    prob = problems.robust_problem(1)
    PD = prob.generalized.scale_uncertainty([1.0, 13.0]).P
    for delta in ((0.4, -0.9), (1.0, 1.0)):
        a, b = lft_upper(prob.P, np.diag(delta)), lft_upper(PD, np.diag(delta))
        for w in (0.2, 97.0):
            np.testing.assert_allclose(b(1j * w), a(1j * w), rtol=1e-9, atol=1e-12)
    # ... and γ drops: the unscaled γ is set by an N11 coupling at the torsional resonance
    D, gamma = problems.best_constant_scaling(prob, iterations=8)
    assert gamma < 0.2 * problems.robust_hinf_design().hinf.gamma and D[0] == 1.0
