"""Discrete-time hinfsyn (robustctl.hinf.discrete): the second route is SLICOT SB10DD, the
discrete Glover–Doyle formulas (Green & Limebeer 1995 via SLICOT), bisected on γ here; and the
invariance of γ_opt under the Tustin map (python-control's sample_system)."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

from robustctl import augw, hinf_norm, hinfsyn, makeweight
from robustctl.errors import AssumptionError, DimensionError
from robustctl.lft import lft_lower
from robustctl.stability import pole_stability

T = 0.05


def mixed_sensitivity_plant() -> ct.StateSpace:
    G = ct.c2d(ct.ss(ct.tf([4.0], [1.0, 0.4, 4.0])), T)
    W1 = ct.c2d(ct.ss(makeweight(100.0, (1.0, 1.0), 0.5)), T)
    return augw(G, W1, 0.1)


def sb10dd_gamma(P: ct.StateSpace, lo: float, hi: float) -> float:
    """Smallest γ in [lo, hi] (bisection to 1e-6) at which SB10DD's controller is stabilising
    and achieves ‖F_l(P, K)‖∞ <= γ."""
    slycot = pytest.importorskip("slycot")
    A, B, C, D = (np.asarray(x, dtype=float) for x in (P.A, P.B, P.C, P.D))

    def achieves(g: float) -> bool:
        try:
            out = slycot.sb10dd(A.shape[0], B.shape[1], C.shape[0], 1, 1, g, A, B, C, D)
        except Exception:  # SB10DD's INFO codes: no admissible controller at this γ
            return False
        K = ct.ss(*out[1:5], P.dt)
        return hinf_norm(lft_lower(P, K)).value <= g * (1 + 1e-6)

    assert achieves(hi) and not achieves(lo)
    while hi / lo - 1 > 1e-6:
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if achieves(mid) else (mid, hi)
    return hi


def test_mixed_sensitivity_against_sb10dd():
    P = mixed_sensitivity_plant()
    assert P.dt == T
    res = hinfsyn(P, 1, 1)
    assert res.K.dt == T and res.CL.dt == T and res.stable
    # the discrete closed loop, recomputed here: poles inside the circle, norm <= γ
    cl = lft_lower(P, res.K)
    assert pole_stability(np.asarray(cl.A), discrete=True).stable
    assert hinf_norm(cl).value <= res.gamma * (1 + 1e-6)
    assert res.verified_norm <= res.gamma * (1 + 1e-6)
    assert res.gamma / res.gamma_lower - 1 <= 1e-4
    assert res.max_pole_real < 0 and 0.0 <= res.peak_frequency <= math.pi / T
    # SB10DD's smallest verified γ lies above the proven lower bound and within 0.2 % of ours
    # (measured 1.0015·γ: its own admissibility tests refuse a controller just above γ_opt)
    g_dd = sb10dd_gamma(P, 0.9 * res.gamma, 1.1 * res.gamma)
    assert res.gamma_lower <= g_dd
    assert g_dd == pytest.approx(res.gamma, rel=2e-3)


def test_gamma_is_invariant_under_tustin():
    # a continuous 2x2 mixed-sensitivity plant and its Tustin image: the same optimal γ
    Gc = ct.ss([[-1.0, 2.0], [0.0, -3.0]], np.eye(2), [[1.0, 0.0], [1.0, 1.0]], np.zeros((2, 2)))
    Pc = augw(Gc, makeweight(10.0, (1.0, 1.0), 0.5), 0.1 * np.eye(2))
    Pd = ct.sample_system(Pc, 0.1, method="tustin")
    rc_, rd = hinfsyn(Pc, 2, 2), hinfsyn(Pd, 2, 2)
    assert rd.gamma == pytest.approx(rc_.gamma, rel=2e-4)  # both within rtol = 1e-4 of γ_opt
    assert rd.K.dt == 0.1 and rd.stable


def test_fixed_gamma_and_unit_circle_assumptions():
    P = mixed_sensitivity_plant()
    res = hinfsyn(P, 1, 1, gamma_range=(1.0, 1.0))
    assert res.gamma == 1.0 and math.isnan(res.gamma_lower) and res.verified_norm <= 1.0
    # a discrete integrator in the S weight: a mode on the unit circle no control reaches
    G = ct.c2d(ct.ss(ct.tf([4.0], [1.0, 0.4, 4.0])), T)
    P1 = ct.ss(np.diag([1.0]), [[1.0, 0.0]], [[1.0], [0.0]], [[0.0, 1.0], [1.0, 0.0]], T)
    with pytest.raises(AssumptionError, match="unit circle") as info:
        hinfsyn(P1, 1, 1)
    assert info.value.assumption == "A1"
    with pytest.raises(DimensionError, match="c2d"):
        augw(G, makeweight(100.0, (1.0, 1.0), 0.5), 0.1)  # a continuous weight on a discrete G


def test_singular_discrete_problem_and_regularize():
    # S-only weighting: D12 = 0, a zero of P12 at z = ∞ (A2 of SB10DD fails)
    G = ct.c2d(ct.ss(ct.tf([4.0], [1.0, 0.4, 4.0])), T)
    P0 = augw(G, ct.c2d(ct.ss(makeweight(100.0, (1.0, 1.0), 0.5)), T), None)
    with pytest.raises(AssumptionError, match="D12") as info:
        hinfsyn(P0, 1, 1)
    assert info.value.assumption == "A2"
    res = hinfsyn(P0, 1, 1, regularize=1e-2)
    assert "0.01·u" in res.regularization and res.P.noutputs == P0.noutputs + 1
    assert res.stable and res.verified_norm <= res.gamma * (1 + 1e-6)
    # the z = 1 mode no control reaches: designed on the image's P_c(s + eps), so the
    # design plant's pole moves inside the circle
    P1 = ct.ss(np.diag([1.0]), [[1.0, 0.0]], [[1.0], [0.0]], [[0.0, 1.0], [1.0, 0.0]], T)
    r1 = hinfsyn(P1, 1, 1, regularize=1e-3)
    assert r1.regularization.startswith("on the Tustin image")
    assert np.abs(np.linalg.eigvals(r1.P.A)).max() < 1 and r1.stable


def test_ill_conditioned_image_raises_no_raw_warning():
    # the continuous image of the S-only plant above has Hamiltonian entries spread so widely
    # that LAPACK's balancing returned non-finite scalings (and scipy warned while casting);
    # with filterwarnings = error a leaked warning fails this test. The outcome is either a
    # verified controller or a typed SolverError.
    from robustctl.errors import SolverError
    from robustctl.hinf.discrete import tustin_image

    G = ct.c2d(ct.ss(ct.tf([4.0], [1.0, 0.4, 4.0])), T)
    P0 = augw(G, ct.c2d(ct.ss(makeweight(100.0, (1.0, 1.0), 0.5)), T), None)
    try:
        res = hinfsyn(tustin_image(P0, T), 1, 1)
    except SolverError as exc:
        assert "badly conditioned" in str(exc)
    else:
        assert res.stable and res.verified_norm <= res.gamma * (1 + 1e-6)
