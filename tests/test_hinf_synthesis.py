"""hinfsyn: reference case, γ-optimality on random plants, verification, errors."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl.errors import AssumptionError, DimensionError, InfeasibleError
from robustctl.hinf import hinfsyn
from robustctl.norms import hinf_norm


def test_python_control_reference_case():
    # python-control's test_hinfsyn (values "from Octave, which also uses SB10AD")
    P = ct.ss(-1, [[1, 1]], [[1], [1]], [[0, 1], [1, 0]])
    res = hinfsyn(P, 1, 1)
    Kc, _, _, _ = ct.hinfsyn(P, 1, 1)
    for ours, theirs, expected in ((res.K.A, Kc.A, -3), (res.K.B, Kc.B, 1),
                                   (res.K.C, Kc.C, -1), (res.K.D, Kc.D, 0)):
        np.testing.assert_allclose(ours, theirs, atol=1e-8)
        np.testing.assert_allclose(ours, [[expected]], atol=1e-8)
    # closed loop [[-1, -1], [1, -3]] with zero transfer function (norm 0)
    np.testing.assert_allclose(res.CL.A, [[-1, -1], [1, -3]], atol=1e-8)
    # the optimum is 0; the Riccati test loses resolution once 1/γ² swamps the data (~1e-5 here)
    assert res.stable and res.verified_norm < 1e-10 and res.gamma < 1e-4


def _random_plant(rng, n, m1, m2, p1, p2):
    """A random generalized plant with D12 = [0; I] / D21 = [0 I] rotated, D11 random, D22 = 0."""
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + rng.uniform(-1.0, 1.0)) * np.eye(n)  # some unstable
    B1, B2 = rng.standard_normal((n, m1)), rng.standard_normal((n, m2))
    C1, C2 = rng.standard_normal((p1, n)), rng.standard_normal((p2, n))
    Q1, _ = np.linalg.qr(rng.standard_normal((p1, p1)))
    Q2, _ = np.linalg.qr(rng.standard_normal((m1, m1)))
    D12 = Q1 @ np.vstack([np.zeros((p1 - m2, m2)), np.eye(m2)])
    D21 = np.hstack([np.zeros((p2, m1 - p2)), np.eye(p2)]) @ Q2
    D11 = 0.3 * rng.standard_normal((p1, m1))
    B = np.hstack([B1, B2])
    C = np.vstack([C1, C2])
    D = np.block([[D11, D12], [D21, np.zeros((p2, m2))]])
    return ct.ss(A, B, C, D)


# (n, m1, m2, p1, p2) with p1 > m2 and m1 > p2: four-block problems (γ_opt > 0)
CASES = [(3, 2, 1, 2, 1), (4, 2, 1, 2, 1), (5, 3, 2, 3, 2), (6, 3, 1, 2, 2), (8, 3, 2, 3, 2),
         (9, 3, 2, 3, 1), (10, 3, 1, 3, 2), (12, 3, 2, 3, 2)]


@pytest.mark.parametrize("seed", range(len(CASES)))
def test_random_plants_gamma_optimal_and_verified(seed):
    rng = np.random.default_rng(1000 + seed)
    n, m1, m2, p1, p2 = CASES[seed]
    P = _random_plant(rng, n, m1, m2, p1, p2)
    rtol = 1e-4
    res = hinfsyn(P, p2, m2, rtol=rtol)
    assert res.assumptions.holds
    # closed loop stable from its poles, recomputed here from the returned CL
    assert np.max(np.linalg.eigvals(res.CL.A).real) < 0 and res.stable
    # verified norm (AB13DD, recomputed) within [gamma/(1+rtol), gamma]
    norm = hinf_norm(res.CL).value
    assert norm == pytest.approx(res.verified_norm, rel=1e-9)
    assert res.gamma / (1 + rtol) * (1 - 1e-6) <= norm <= res.gamma * (1 + 1e-6)
    assert res.gamma / res.gamma_lower - 1 <= rtol
    # γ-optimality: infeasible at γ(1 − 10 rtol), feasible at the returned γ
    with pytest.raises(InfeasibleError):
        hinfsyn(P, p2, m2, gamma_range=(res.gamma * (1 - 10 * rtol),) * 2)
    again = hinfsyn(P, p2, m2, gamma_range=(res.gamma, res.gamma))
    assert again.stable and again.verified_norm <= res.gamma * (1 + 1e-6)


def test_gamma_agrees_with_slicot_own_search():
    # second algorithm: SB10AD's own γ search (control.hinfsyn) on a stable random plant
    rng = np.random.default_rng(7)
    P = _random_plant(rng, 4, 2, 1, 2, 1)
    P = ct.ss(P.A - (np.max(np.linalg.eigvals(P.A).real) + 1) * np.eye(4), P.B, P.C, P.D)
    res = hinfsyn(P, 1, 1)
    _, _, gam, _ = ct.hinfsyn(P, 1, 1)
    assert res.gamma == pytest.approx(gam, rel=1e-3)


def test_lft_closed_loop_matches_interconnection():
    rng = np.random.default_rng(3)
    P = _random_plant(rng, 5, 2, 1, 2, 1)
    D = np.array(P.D)
    D[2, 2] = 0.2  # D22 != 0
    P = ct.ss(P.A, P.B, P.C, D)
    res = hinfsyn(P, 1, 1, rtol=1e-3)
    # F_l(P, K)(jω) = P11 + P12 K (I - P22 K)^-1 P21 from frequency responses
    for w in (0.1, 1.0, 10.0):
        Pw, Kw = P(1j * w), res.K(1j * w).reshape(1, 1)
        P11, P12, P21, P22 = Pw[:2, :2], Pw[:2, 2:], Pw[2:, :2], Pw[2:, 2:]
        expected = P11 + P12 @ Kw @ np.linalg.solve(np.eye(1) - P22 @ Kw, P21)
        np.testing.assert_allclose(res.CL(1j * w), expected, rtol=1e-8, atol=1e-10)


def _two_error_plant():
    # z = (x + 0.5 w, u), y = x + w with x' = x + 2 w + u: D12 = [0; 1] leaves 0.5 w unremovable,
    # so γ >= 0.5 (Parrott bound); P21 = (s + 1)/(s - 1), P12 = [1/(s - 1); 1]: A1-A4 hold
    return ct.ss([[1.0]], [[2.0, 1.0]], [[1.0], [0.0], [1.0]],
                 [[0.5, 0.0], [0.0, 1.0], [1.0, 0.0]])


def test_fixed_gamma_above_optimum_and_range():
    P = _two_error_plant()
    opt = hinfsyn(P, 1, 1)
    assert opt.gamma > 0.5 and opt.gamma_lower >= 0.5
    res = hinfsyn(P, 1, 1, gamma_range=(opt.gamma * 2, opt.gamma * 2))
    assert res.gamma == opt.gamma * 2 and res.verified_norm <= res.gamma
    assert np.isnan(res.gamma_lower)
    ranged = hinfsyn(P, 1, 1, gamma_range=(0.1, 5.0 * opt.gamma))
    assert ranged.gamma == pytest.approx(opt.gamma, rel=2e-4)
    top = 5.0 * opt.gamma
    assert hinfsyn(P, 1, 1, gamma_range=(3.0 * opt.gamma, top)).gamma == 3.0 * opt.gamma


def test_unreachable_gamma_range_states_best():
    P = _two_error_plant()
    best = hinfsyn(P, 1, 1).gamma
    with pytest.raises(InfeasibleError) as info:
        hinfsyn(P, 1, 1, gamma_range=(0.1, best * 0.9))
    assert info.value.best == pytest.approx(best, rel=2e-4)
    assert f"{info.value.best:.6g}" in str(info.value) and "best gamma" in str(info.value)


def test_unstable_plant_controller_is_stabilising():
    # python-control's doctest plant 1/(s - 1) with trivial weights: stabilising K required
    G = ct.tf([1], [1, -1])
    P = ct.ss(ct.tf([[[0], [1]], [[1], [1]]], [[[1], [1]], [[1], [1, -1]]]))
    res = hinfsyn(P, 1, 1)
    assert res.stable
    T = ct.feedback(G, res.K, sign=1)
    assert np.all(T.poles().real < 0)


@pytest.mark.parametrize("kwargs, word", [
    ({"rtol": 0.0}, "rtol"), ({"rtol": 2.0}, "rtol"), ({"gamma_range": (2.0, 1.0)}, "gamma_range"),
    ({"gamma_range": 3.0}, "gamma_range"), ({"regularize": -1.0}, "regularize")])
def test_bad_options(kwargs, word):
    P = ct.ss(-1, [[1, 1]], [[1], [1]], [[0, 1], [1, 0]])
    with pytest.raises(DimensionError, match=word):
        hinfsyn(P, 1, 1, **kwargs)


@pytest.mark.parametrize("nmeas, ncon", [(0, 1), (2, 1), (1, 2), (1.0, 1)])
def test_bad_channel_counts(nmeas, ncon):
    P = ct.ss(-1, [[1, 1]], [[1], [1]], [[0, 1], [1, 0]])
    with pytest.raises(DimensionError):
        hinfsyn(P, nmeas, ncon)


def test_assumption_error_is_not_silent_for_unstabilisable_integrator():
    P = ct.ss(np.diag([0.0, -1.0]), [[1.0, 0.0], [0.0, 1.0]], [[1.0, 1.0], [0.0, 1.0]],
              [[0.0, 1.0], [1.0, 0.0]])
    with pytest.raises(AssumptionError) as info:
        hinfsyn(P, 1, 1)
    assert info.value.assumption == "A1"


def test_twelve_unstable_poles_gives_verified_stabilising_controller():
    # issue 4: control.hinfsyn ran for over 10 minutes on a plant with 12 unstable poles. Here
    # the central controller near γ_opt is too ill-conditioned to verify, so γ is raised
    # (documented back-off) and the proven lower bound is kept beside it.
    P = _random_plant(np.random.default_rng(5), 12, 3, 2, 3, 2)
    shift = 0.2 - np.min(np.linalg.eigvals(P.A).real)
    P = ct.ss(P.A + shift * np.eye(12), P.B, P.C, P.D)
    assert np.all(np.linalg.eigvals(P.A).real > 0)
    res = hinfsyn(P, 2, 2)
    assert res.stable and np.max(np.linalg.eigvals(res.CL.A).real) < 0
    assert res.verified_norm <= res.gamma * (1 + 1e-6)
    assert 1.0 < res.gamma / res.gamma_lower <= 1.3 * (1 + 1e-4)
    with pytest.raises(InfeasibleError):
        hinfsyn(P, 2, 2, gamma_range=(res.gamma_lower,) * 2)
