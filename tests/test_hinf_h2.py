"""h2syn: scalar closed form, independent Gramian norm, python-control, optimality, bad input."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
import scipy.linalg as sla

import robustctl as rc
from robustctl.errors import AssumptionError, DimensionError
from robustctl.hinf import h2syn
from robustctl.lft import lft_lower
from robustctl.plant import GeneralizedPlant

pytestmark = pytest.mark.backend("slycot")


def _scalar_lqg(a: float) -> ct.StateSpace:
    # x' = a x + w1 + u, z = (x, u), y = x + w2
    return ct.ss(a, [[1, 0, 1]], [[1], [0], [1]], [[0, 0, 0], [0, 0, 1], [0, 1, 0]])


def _gramian_norm(sys) -> float:
    """‖G‖₂ from the controllability Gramian, trace(C W_c Cᵀ) (the library uses W_o)."""
    A, B, C = (np.asarray(x, float) for x in (sys.A, sys.B, sys.C))
    Wc = sla.solve_continuous_lyapunov(A, -B @ B.T)
    return math.sqrt(np.trace(C @ Wc @ C.T))


def _random_plant(seed: int, n: int = 4, m1: int = 2, p1: int = 2, d22: float = 0.0):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m1 + 1))
    C = rng.standard_normal((p1 + 1, n))
    D = np.zeros((p1 + 1, m1 + 1))
    D[p1 - 1, m1] = 1.0  # D12: the last error is the control
    D[p1, m1 - 1] = 1.0  # D21: the last disturbance is measurement noise
    D[p1, m1] = d22
    return ct.ss(A, B, C, D)


@pytest.mark.parametrize("a", [-2.0, -0.5, 0.0, 1.0, 3.0])
def test_scalar_closed_form(a):
    # Zhou, Doyle & Glover Thm 14.7: min ‖T‖₂² = trace(B1ᵀ X B1) + trace(F Y Fᵀ), F = -B2ᵀ X; here
    # both Riccati equations read 2 a X - X² + 1 = 0, so X = Y = a + sqrt(a² + 1), ‖T‖₂² = X + X³
    X = a + math.sqrt(a * a + 1)
    res = h2syn(_scalar_lqg(a), 1, 1)
    assert res.stable
    assert res.norm == pytest.approx(math.sqrt(X + X ** 3), rel=1e-12)
    # the observer-based controller: A_K = a - X - Y, B_K = Y, C_K = -X (u = K y, positive LFT)
    assert float(res.K.A[0, 0]) == pytest.approx(a - 2 * X, rel=1e-12)
    k_dc = float(res.K.C[0, 0] * res.K.B[0, 0])
    assert k_dc == pytest.approx(-X * X, rel=1e-12)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("d22", [0.0, 0.7])
def test_norm_against_gramian_and_python_control(seed, d22):
    P = _random_plant(seed, d22=d22)
    res = h2syn(P, 1, 1)
    assert res.stable and res.max_pole_real < 0
    # 1e-10: two Lyapunov solves of a well-conditioned 8-state loop
    assert res.norm == pytest.approx(_gramian_norm(res.CL), rel=1e-10)
    assert res.norm == pytest.approx(_gramian_norm(lft_lower(P, ct.h2syn(P, 1, 1))), rel=1e-10)
    np.testing.assert_allclose(res.CL.D, 0.0, atol=1e-15)


def test_python_control_quoted_value():
    # seed-0 plant: control 0.10.2 h2syn (SB10HD) closed with lft_lower, controllability-Gramian
    # norm 101.7570917137182 (printed with repr)
    res = h2syn(_random_plant(0), 1, 1)
    assert res.norm == pytest.approx(101.7570917137182, rel=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_no_nearby_controller_does_better(seed):
    P = _random_plant(seed)
    res = h2syn(P, 1, 1)
    rng = np.random.default_rng(100 + seed)
    K = res.K
    for _ in range(40):
        parts = [np.asarray(x, float) * (1 + 1e-2 * rng.standard_normal(np.shape(x)))
                 for x in (K.A, K.B, K.C)]
        cl = lft_lower(P, ct.ss(*parts, K.D))
        if np.max(np.linalg.eigvals(cl.A).real) < 0:
            assert _gramian_norm(cl) >= res.norm * (1 - 1e-12)


def test_generalized_plant_gives_the_same_design():
    P = _random_plant(1)
    a, b = h2syn(GeneralizedPlant(P, nmeas=1, ncon=1)), h2syn(P, 1, 1)
    assert a.norm == b.norm
    np.testing.assert_array_equal(a.K.A, b.K.A)
    with pytest.raises(DimensionError, match="contradicts"):
        h2syn(GeneralizedPlant(P, nmeas=1, ncon=1), 2, 1)


def test_result_is_frozen_and_exported():
    res = h2syn(_scalar_lqg(0.0), 1, 1)
    with pytest.raises(AttributeError):
        res.norm = 0.0
    assert rc.h2syn is h2syn and rc.H2Result is type(res)


def test_d11_nonzero_is_named():
    P = _scalar_lqg(-1.0)
    D = np.array(P.D)
    D[0, 0] = 0.5
    with pytest.raises(AssumptionError, match=r"D11\[0, 0\] = 0.5.*Remedy") as info:
        h2syn(ct.ss(P.A, P.B, P.C, D), 1, 1)
    assert info.value.assumption == "D11"


def test_a2_fails_and_regularize_repairs():
    P = _scalar_lqg(-1.0)
    D = np.array(P.D)
    D[1, 2] = 0.0  # the control is not penalised: D12 = 0
    singular = ct.ss(P.A, P.B, P.C, D)
    with pytest.raises(AssumptionError, match="D12") as info:
        h2syn(singular, 1, 1)
    assert info.value.assumption == "A2"
    res = h2syn(singular, 1, 1, regularize=1e-2)
    assert res.stable and "0.01·u" in res.regularization


def test_a1_fails_for_an_unstabilisable_mode():
    # an unstable state that u does not drive
    P = ct.ss(np.diag([-1.0, 1.0]), [[1, 0, 1], [1, 0, 0]], [[1, 1], [0, 0], [1, 1]],
              [[0, 0, 0], [0, 0, 1], [0, 1, 0]])
    with pytest.raises(AssumptionError) as info:
        h2syn(P, 1, 1)
    assert info.value.assumption == "A1"


@pytest.mark.parametrize(("args", "kwargs", "match"), [
    (("plant", 1, 1), {}, "P must be a control.StateSpace"),
    ((ct.ss(_scalar_lqg(-1.0), dt=0.1), 1, 1), {}, "continuous time"),
    ((_scalar_lqg(-1.0), 0, 1), {}, r"nmeas = 0 must be in 1\.\.2"),
    ((_scalar_lqg(-1.0), 1, 1.0), {}, "ncon must be an int"),
    ((_scalar_lqg(-1.0),), {}, "nmeas must be an int, got None"),
    ((_scalar_lqg(-1.0), 1, 1), {"regularize": -1.0}, "regularize must be None"),
    ((ct.ss([[np.nan]], [[1, 0, 1]], [[1], [0], [1]], np.zeros((3, 3))), 1, 1), {}, "nan"),
])
def test_bad_input(args, kwargs, match):
    with pytest.raises(DimensionError, match=match):
        h2syn(*args, **kwargs)
