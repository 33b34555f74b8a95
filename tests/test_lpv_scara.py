"""The SCARA LPV study's building blocks: generalized plant, spiral, reduced-box design."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl.errors import SolverError
from robustctl.hinf import performance_weight
from robustctl.lpv import lpv_gamma_opt, lpv_hinfsyn, quadratic_hinf
from robustctl.lpv.analysis import _verify
from robustctl.norms import hinf_norm
from robustctl_plants.bosch_scara import joint_model, lpv_joint_model
from robustctl_plants.bosch_scara.designs import (
    LPV_WEIGHTS,
    lpv_box_plants,
    lpv_generalized_plant,
    lpv_spiral,
)


def test_generalized_plant_matches_block_algebra():
    G = joint_model(1, JL=9.0, FvL=90.0)
    P = lpv_generalized_plant(G)
    Wp = performance_weight(LPV_WEIGHTS["M"], LPV_WEIGHTS["wc"], LPV_WEIGHTS["A"])
    for w in (0.1, 3.0, 90.0):
        s = 1j * w
        g = G(s)  # 1 x 2: (u, tau_LD) -> theta_L
        wp = complex(Wp(s))
        # rows (e_p, e_u, y), columns (r, tau_LD, u): e = r - theta_L
        expect = np.array([
            [wp, -wp * g[0, 1], -wp * g[0, 0]],
            [0.0, 0.0, LPV_WEIGHTS["Wu"]],
            [1.0, -g[0, 1], -g[0, 0]],
        ])
        np.testing.assert_allclose(P(s), expect, rtol=1e-9, atol=1e-12)


def test_spiral_is_eq_137_in_the_box():
    psys = lpv_joint_model(1)
    p = lpv_spiral(psys.centre, psys.halfwidth)
    np.testing.assert_allclose(p(0.0), psys.centre + psys.halfwidth * np.array([1.0, 0.0]))
    for t in np.linspace(0.0, 1.0, 101):
        q = (p(t) - psys.centre) / psys.halfwidth
        assert np.linalg.norm(q) == pytest.approx(np.exp(-4 * t), rel=1e-12)
        psys.coordinates(p(t))  # inside the box: no error


def test_reduced_box_design_and_full_box_gamma():
    _, gen = lpv_box_plants(0.35)
    res = lpv_hinfsyn(gen, 1, 1)
    # the requested back-off suffices: (R, S) interpolated towards the central point, no SDP
    # near γ* (it failed there by BLAS kernel: ε went to 0.032 on one kernel, 0.128 on three)
    assert res.backoff == 5e-4 and "interpolated" in res.conditioning
    centre = gen.centre
    # an LPV design cannot beat the frozen optimum at any point of its box (SB10AD, centre plant)
    g_centre = ct.hinfsyn(lpv_generalized_plant(joint_model(1, JL=1 / centre[0],
                                                            FvL=centre[1] / centre[0])), 1, 1)[2]
    assert res.gamma_opt >= g_centre * (1 - 1e-3)
    for p in gen.params:
        cl = res.closed_loop_at(p)
        assert np.all(np.linalg.eigvals(cl.A).real < 0)
        assert hinf_norm(cl).value <= res.gamma * (1 + 1e-3)
    assert quadratic_hinf(res.closed_loop_polytope())[0] <= res.gamma * (1 + 1e-3)
    # the study's finding: over the full box the quadratic optimum is orders of magnitude worse
    assert lpv_gamma_opt(lpv_box_plants(1.0)[1], 1, 1) > 100 * res.gamma_opt


def test_a_posteriori_certified_gamma():
    from robustctl.lpv.synthesis import _brl_residual, _certify
    from robustctl.plant import partition

    # x' = -x + w + u, z = (x, u), y = x + w; the static controller u = -y gives the closed
    # loop x' = -2x, z = (x, -x - w): its BRL with X = Xcl certifies exactly its own gamma.
    P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0, 0], [0, 1], [1, 0]])
    v = partition(P, 1, 1)
    Om = np.array([[-1.0, 0.0], [0.0, -1.0]])  # Ak = -1 (unused state), Dk = -1
    Xcl = np.diag([1.0, 1.0])
    g = _certify([v], Xcl, [Om], [0.5], "test")[0]  # the solver's 0.5 is too small: raised
    A, B, C, D = v.A + v.B2 @ [[-1.0]] @ v.C2, v.B1 - v.B2 @ v.D21, v.C1 - v.D12 @ v.C2, \
        v.D11 - v.D12 @ v.D21
    true = hinf_norm(ct.ss(A, B, C, D)).value
    assert g >= true * (1 - 1e-9)  # a certificate never claims less than the true L2 gain
    assert _brl_residual(v, Xcl, Om, g) <= 1e-6 < _brl_residual(v, Xcl, Om, g * (1 - 1e-4))
    with pytest.raises(SolverError, match="a-posteriori check at vertex 0"):
        _certify([v], Xcl, [np.array([[1.0, 0.0], [0.0, 5.0]])], [1.0], "test")  # unstable


def test_a_posteriori_check_rejects_a_wrong_certificate():
    A, B, C, D = np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[0.0]])
    _verify([(A, B, C, D)], np.array([[1.0]]), 1.0, "test")  # X = 1 certifies gamma = 1
    with pytest.raises(SolverError, match="a-posteriori check at vertex 0"):
        _verify([(A, B, C, D)], np.array([[1.0]]), 0.5, "test")  # gamma below the H-inf norm


def test_prefilter_leaves_the_centre_gamma_unchanged():
    # W_f = (s + 2π·40)/(s/2000 + 2π·100) is biproper, stable and minimum phase: K -> W_f⁻¹K maps
    # the controllers without W_f onto those with it, same closed loop, so the centre design's
    # closed-loop norm must be reached through W_f⁻¹ (to the H∞-norm evaluation's accuracy)
    from robustctl.hinf import hinfsyn
    from robustctl.lft import lft_lower
    from robustctl_plants.bosch_scara.designs import lpv_joint
    from robustctl_plants.bosch_scara.sections.lpv import _prefilter_gamma

    centre = lpv_joint_model(1).centre
    P = lpv_generalized_plant(lpv_joint(centre))
    direct = hinf_norm(lft_lower(P, hinfsyn(P, 1, 1).K)).value
    assert _prefilter_gamma(centre) == pytest.approx(direct, rel=1e-6)


def test_rate_bound_closed_form():
    # planar two-link inertia: M11(θ2) = a + b cos θ2, so d(1/M11)/dθ2 = b sin θ2 / M11² grows
    # on [0, π/2] (its derivative ∝ cos θ2 (a + b cos θ2) + 2 b sin² θ2 > 0): the maximum is
    # b / a² at θ2 = π/2, with a = M11(π/2) and b = M11(0) − M11(π/2)
    from robustctl_plants.bosch_scara import link_inertia, lpv_rate_bounds, parameters

    a, b = link_inertia(1, np.pi / 2), link_inertia(1, 0.0) - link_inertia(1, np.pi / 2)
    assert link_inertia(1, 1.0) == pytest.approx(a + b * np.cos(1.0), rel=1e-12)
    nu = lpv_rate_bounds(speed=3.0)
    assert nu[0] == pytest.approx(3.0 * b / a**2, rel=1e-6)
    assert nu[1] == pytest.approx(parameters(1)["FvL"].range[1] * nu[0], rel=1e-12)


def test_theta2_motion_stays_in_the_box_within_the_rate():
    from robustctl_plants.bosch_scara import lpv_box, lpv_rate_bounds, lpv_theta2_trajectory

    t = np.linspace(0.0, 1.6, 161)
    p = lpv_theta2_trajectory(t, speed=2.0)
    lo, hi = lpv_box(1)
    assert np.all(p >= lo - 1e-12) and np.all(p <= hi + 1e-12)
    rate = np.max(np.abs(np.gradient(p, t, axis=0)), axis=0)
    assert np.all(rate <= lpv_rate_bounds(speed=2.0) * (1 + 1e-3))
    assert rate[0] >= 0.5 * lpv_rate_bounds(speed=2.0)[0]


def test_rate_prose_has_no_nan():
    # the section's full-mode paragraph: settling times that are NaN read "not reached"
    from robustctl_plants.bosch_scara.sections.lpv import T_THETA2, _rate_numbers, _rate_prose

    assert "quick mode" in _rate_prose(_rate_numbers({}))
    nums = {"rate_bounds": [0.388, 52.4], "rate_grid_points": 16, "rate_gamma": 13.2,
            "rate_gamma_opt": 13.1, "rate_seconds": 40.0, "gamma_opt_full_box": 2.27e4,
            "frozen_optimum_worst": 12.4, "rate_gamma_over_frozen": 1.07,
            "lti_gamma_centre": 11.8, "lti_frozen_full_box_vertices": [21.7],
            "rate_frozen_points": 69, "rate_frozen_stable": True, "rate_frozen_max_norm": 13.0}
    for key in ("spiral", "theta2"):
        nums.update({f"rate_{key}_max_rate": [2.0, 700.0], f"rate_{key}_overshoot_percent": 4.0,
                     f"rate_{key}_settling_time_s": float("nan"),
                     f"rate_{key}_peak_control_A": 11.0})
    text = _rate_prose(nums)
    assert "nan" not in text.lower()
    assert f"not reached within {T_THETA2:g} s" in text and "not reached within 15 s" in text
