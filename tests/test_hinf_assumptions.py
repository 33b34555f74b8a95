"""Every assumption failure mode: AssumptionError type, .assumption, message contents."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl.errors import AssumptionError
from robustctl.hinf import hinfsyn
from robustctl.hinf.assumptions import check_assumptions
from robustctl.plant import partition


def _plant(A, B1, B2, C1, C2, D11, D12, D21, D22=None):
    A, B1, B2, C1, C2, D11, D12, D21 = (np.atleast_2d(np.asarray(x, float))
                                        for x in (A, B1, B2, C1, C2, D11, D12, D21))
    D22 = np.zeros((C2.shape[0], B2.shape[1])) if D22 is None else D22
    return ct.ss(A, np.hstack([B1, B2]), np.vstack([C1, C2]), np.block([[D11, D12], [D21, D22]]))


def _good():
    # x' = -x + w1 + u ; z = (x, u) ; y = x + w2: the standard regular problem
    return dict(A=[[-1.0]], B1=[[1.0, 0.0]], B2=[[1.0]], C1=[[1.0], [0.0]], C2=[[1.0]],
                D11=np.zeros((2, 2)), D12=[[0.0], [1.0]], D21=[[0.0, 1.0]])


def _raises(P, name, *words):
    with pytest.raises(AssumptionError) as info:
        hinfsyn(P, 1, 1)
    assert info.value.assumption == name
    text = str(info.value)
    assert text.startswith(f"{name} fails") and "Remedy" in text
    for word in words:
        assert word in text, (word, text)
    return text


def test_good_plant_holds():
    a = check_assumptions(partition(_plant(**_good()), 1, 1))
    assert a.holds and a.failures() == ()


def test_a1_unstabilisable():
    d = _good()
    d.update(A=np.diag([1.0, -1.0]), B1=[[1.0, 0.0], [0.0, 0.0]], B2=[[0.0], [1.0]],
             C1=[[1.0, 0.0], [0.0, 0.0]], C2=[[1.0, 1.0]])
    _raises(_plant(**d), "A1", "not stabilisable", "1+0j", "u = (u[2])")


def test_a1_undetectable():
    d = _good()
    d.update(A=np.diag([2.0, -1.0]), B1=[[1.0, 0.0], [1.0, 0.0]], B2=[[1.0], [1.0]],
             C1=[[1.0, 1.0], [0.0, 0.0]], C2=[[0.0, 1.0]])
    _raises(_plant(**d), "A1", "not detectable", "2+0j", "y = (y[2])")


def test_a2_d12_rank():
    d = _good()
    d.update(D12=[[0.0], [0.0]])
    _raises(_plant(**d), "A2", "D12", "rank 0", "control weight")


def test_a2_d21_rank():
    d = _good()
    d.update(D21=[[0.0, 0.0]])
    _raises(_plant(**d), "A2", "D21", "rank 0", "noise")


def test_a3_zero_at_origin():
    # z = x - u with x' = -x + u: P12 = 1/(s+1) - 1 = -s/(s+1), a zero at 0
    d = _good()
    d.update(C1=[[1.0]], D11=np.zeros((1, 2)), D12=[[-1.0]])
    _raises(_plant(**d), "A3", "P12", "0+0j", "z = (y[0])")


def test_a3_imaginary_pair():
    # P12 = (s² + 4)/(s + 1)² realised with D12 = 1: zeros at ±2j
    P12 = ct.ss(ct.tf([1, 0, 4], [1, 2, 1]))
    A, B2, C1, D12 = (np.asarray(x, float) for x in (P12.A, P12.B, P12.C, P12.D))
    d = dict(A=A, B1=np.hstack([B2, np.zeros_like(B2)]), B2=B2, C1=C1, C2=C1,
             D11=np.zeros((1, 2)), D12=D12, D21=[[0.0, 1.0]])
    text = _raises(_plant(**d), "A3", "P12")
    assert "+2j" in text and "-2j" in text


def test_a4_zero_from_unexcited_integrator():
    # x' = u (integrator), z = (x, u), y = x + w: the pole at 0 is not driven by w
    d = _good()
    d.update(A=[[0.0]], B1=[[0.0, 0.0]], B2=[[1.0]])
    _raises(_plant(**d), "A4", "P21", "0+0j", "w = (u[0], u[1])")


def test_a4_zero_from_disturbance_path():
    # y = w2 - x with x' = -x + w2: P21 = [0, 1 - 1/(s+1)] = [0, s/(s+1)], a zero at 0
    d = _good()
    d.update(B1=[[0.0, 1.0]], C2=[[-1.0]])
    _raises(_plant(**d), "A4", "P21", "0+0j")


def test_regularize_records_the_shift():
    d = _good()
    d.update(A=[[0.0]], B1=[[0.0, 0.0]], B2=[[1.0]])
    res = hinfsyn(_plant(**d), 1, 1, regularize=1e-2)
    assert res.regularization.startswith("designed on P(s + 0.01)") and res.stable
    np.testing.assert_allclose(res.P.A, [[-0.01]])


def test_regularize_fixes_a2_then_the_a4_it_reveals():
    # D21 = 0 (A2) on a plant whose integrator is not excited by w (A4 once A2 holds)
    d = _good()
    d.update(A=[[0.0]], B1=[[0.0, 0.0]], B2=[[1.0]], D21=[[0.0, 0.0]])
    res = hinfsyn(_plant(**d), 1, 1, regularize=1e-2)
    assert "noise" in res.regularization and "P(s + 0.01)" in res.regularization
    assert res.assumptions.holds and res.stable
