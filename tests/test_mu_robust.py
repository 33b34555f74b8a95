"""mussv on systems/FRD, robust_analysis (RS/NP/RP, margins, worst cases) and the worst-case gain
curve, including the SCARA H∞ worst-case check."""

from __future__ import annotations

import control
import numpy as np
import pytest

from robustctl import UncertainSystem, UReal
from robustctl.errors import AssumptionError, DimensionError
from robustctl.mu import mussv, robust_analysis, worst_case_gain_curve
from robustctl.uncertain import umat


def _first_order():
    """N = [[0.5, 0.5], [0.2, 0.2]]/(s + 1): inputs (u_Δ, w), outputs (y_Δ, z)."""
    return control.ss([[-1.0]], [[1.0, 1.0]], [[0.5], [0.2]], np.zeros((2, 2)))


def test_peak_refinement_between_grid_points():
    # |G(jω)| of a lightly damped second-order system: peak 1/(2ζ√(1−ζ²)) at ωn√(1−2ζ²).
    zeta, wn = 0.02, 10.0
    G = control.ss(control.tf([wn**2], [1, 2 * zeta * wn, wn**2]))
    w = np.logspace(0, 2, 40)  # coarse: the grid misses the resonance
    r = mussv(G, [("complex", 1)], w)
    exact = 1 / (2 * zeta * np.sqrt(1 - zeta**2))
    assert r.upper.max() < 0.9 * exact
    assert r.peak_upper == pytest.approx(exact, rel=1e-4)
    assert r.omega_peak == pytest.approx(wn * np.sqrt(1 - 2 * zeta**2), rel=1e-4)
    assert r.peak_lower == pytest.approx(r.peak_upper, rel=1e-6)


def test_frd_and_statespace_agree():
    rng = np.random.default_rng(0)
    A = -np.diag([1.0, 2.0, 5.0, 9.0]) + 0.3 * rng.normal(size=(4, 4))
    sys = control.ss(A, rng.normal(size=(4, 3)), rng.normal(size=(3, 4)), rng.normal(size=(3, 3)))
    w = np.logspace(-1, 2, 30)
    blocks = [("real", 1), ("complex", 1), ("full", 1, 1)]
    a = mussv(sys, blocks, w, refine=False)
    frd = control.frd(sys, w)
    b = mussv(frd, blocks)
    np.testing.assert_allclose(b.upper, a.upper, rtol=1e-9)
    np.testing.assert_allclose(b.lower, a.lower, rtol=1e-9)
    assert len(a.dscales) == w.size and a.dscales[0][-1] == 1.0
    assert a.gscales[0][0].shape == (1, 1) and a.gscales[0][1] is None


def test_robust_analysis_channel_convention_and_closed_forms():
    # real μ of the non-real N11(jω) is 0 for ω > 0: the peak 0.5 is at ω = 0, on the grid
    ra = robust_analysis(_first_order(), [("real", 1)], (1, 1), np.r_[0.0, np.logspace(-3, 2, 40)])
    assert ra.rs.peak_upper == pytest.approx(0.5, rel=1e-5)  # |N11| at ω → 0
    assert ra.np.peak_upper == pytest.approx(0.2, rel=1e-5)
    # RP at ω → 0: rank-one [0.5, 0.2]ᵀ[1, 1] with (real, complex full) blocks: 0.5 + 0.2
    assert ra.rp.peak_upper == pytest.approx(0.7, rel=1e-4)
    assert ra.rp.peak_lower == pytest.approx(0.7, rel=1e-4)
    assert ra.margins["rs"] == pytest.approx(2.0, rel=1e-5)
    assert "tolerates up to 200.0 % of the modelled uncertainty" in ra.summary()
    wc = ra.worst_case
    # the worst Δe makes I − N(jω) Δe singular
    full = np.zeros((2, 2), complex)
    full[0, 0], full[1, 1] = wc.delta[0, 0], wc.delta_perf[0, 0]
    Nj = control.ss(_first_order())(1j * wc.omega)
    assert np.linalg.svd(np.eye(2) - Nj @ full, compute_uv=False)[-1] < 1e-9


def test_robust_analysis_bad_input():
    N = _first_order()
    with pytest.raises(DimensionError, match=r"perf_shape=\(2, 1\)"):
        robust_analysis(N, [("real", 1)], (2, 1), [1.0])
    unstable = control.ss([[1.0]], [[1.0, 1.0]], [[0.5], [0.2]], np.zeros((2, 2)))
    with pytest.raises(AssumptionError, match="not internally stable"):
        robust_analysis(unstable, [("real", 1)], (1, 1), [1.0])


def _uncertain_loop():
    """m ẍ + c ẋ + k x = u with uncertain c, k; u = −Kp x − Kd ẋ + r: closed loop r → x."""
    m, c, k = 1.0, UReal("c", 0.4, percent=50), UReal("k", 2.0, percent=60)
    kp, kd = 3.0, 0.2
    A = umat([[0.0, 1.0], [-(k + kp) / m, -(c + kd) / m]])
    return UncertainSystem.from_matrices(A, umat([[0.0], [1 / m]]), np.array([[1.0, 0.0]]), 0.0)


def test_worst_case_parameters_put_a_pole_on_the_imaginary_axis():
    cl = _uncertain_loop()
    N = cl.M  # inputs (u_Δ, r), outputs (y_Δ, x)
    ra = robust_analysis(N, cl.blocks, (1, 1), np.logspace(-1, 1.5, 80), uncertain=cl)
    wc = ra.rs_worst_case
    assert set(wc.physical) == {"c", "k"}
    assert ra.rs.peak_lower <= ra.rs.peak_upper * (1 + 1e-9)
    poles = control.poles(cl.substitute(wc.physical))
    i = np.argmin(np.abs(poles.real) / np.abs(poles))
    assert abs(poles[i].real) < 1e-6 * abs(poles[i])
    assert abs(poles[i].imag) == pytest.approx(wc.omega, rel=1e-6)


def test_worst_case_gain_curve_closed_form():
    # At ω → 0 with real δ ∈ [−α, α]: F_u = 0.2/(1 − 0.5 δ), worst 0.2/(1 − 0.5 α); RS limit 2.
    levels = np.array([0.0, 0.5, 1.0, 1.5])
    c = worst_case_gain_curve(_first_order(), [("real", 1)], (1, 1), [0.0, 0.3, 1.0], levels=levels)
    np.testing.assert_allclose(c.upper, 0.2 / (1 - 0.5 * levels), rtol=2e-3)
    np.testing.assert_allclose(c.lower, 0.2 / (1 - 0.5 * levels), rtol=1e-9)
    assert np.all(c.lower <= c.upper * (1 + 1e-9))
    assert c.rs_limit == pytest.approx(2.0, rel=1e-6)


def test_scara_hinf_worst_case_pole():
    # Acceptance (issue 5): the worst-case real parameters scaled to the RS margin close the loop
    # with a pole on the imaginary axis (|Re| < 1e-6 |λ|) at the reported frequency.
    from robustctl.lft import lft_lower
    from robustctl_plants.bosch_scara.problems import robust_hinf_design, robust_problem
    from robustctl_plants.bosch_scara.sections.robust_hinf_mu import worst_case_pole

    design, prob = robust_hinf_design(1), robust_problem(1)
    N = lft_lower(prob.P, design.K)
    omega = np.logspace(0, 3, 80)
    ra = robust_analysis(N, prob.blocks, prob.perf_shape, omega, uncertain=prob.uncertain)
    check = worst_case_pole(prob, design.K, ra)
    assert check["re_over_abs"] < 1e-6
    assert check["frequency_error"] < 1e-6
    assert ra.rs.peak_lower <= ra.rs.peak_upper * (1 + 1e-9)


def test_marginal_closed_loop_is_named_marginal():
    # an undamped pole pair at ±1j: not unstable, but on the stability boundary
    N = control.ss([[0.0, 1.0], [-1.0, 0.0]], [[0.0, 0.0], [1.0, 1.0]], [[0.5, 0.0], [0.2, 0.0]],
                   np.zeros((2, 2)))
    for run in (lambda: robust_analysis(N, [("real", 1)], (1, 1), [0.5, 2.0]),
                lambda: worst_case_gain_curve(N, [("real", 1)], (1, 1), [0.5, 2.0],
                                              verbose=False)):
        with pytest.raises(AssumptionError, match="marginal: pole") as info:
            run()
        assert info.value.assumption == "nominal stability" and "-eps" in str(info.value)
