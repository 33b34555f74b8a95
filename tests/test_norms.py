"""hinf_norm and linf_norm against closed forms and a dense frequency sweep."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

from robustctl import balanced_truncation, hinf_norm, linf_norm
from robustctl.errors import DimensionError
from robustctl.testing import random_stable


def test_first_order_lag_closed_form():
    # |k/(s + a)| peaks at ω = 0 with value k/a.
    n = hinf_norm(ct.tf([3.0], [1.0, 2.0]))
    assert n.value == pytest.approx(1.5, rel=1e-12)
    assert n.omega == pytest.approx(0.0, abs=1e-9)


def test_second_order_resonance_closed_form():
    # ωn²/(s² + 2ζωn s + ωn²): peak 1/(2ζ sqrt(1-ζ²)) at ωn sqrt(1-2ζ²) (ζ < 1/√2).
    zeta, wn = 0.05, 3.0
    n = hinf_norm(ct.tf([wn**2], [1.0, 2 * zeta * wn, wn**2]))
    assert n.value == pytest.approx(1 / (2 * zeta * np.sqrt(1 - zeta**2)), rel=1e-9)
    assert n.omega == pytest.approx(wn * np.sqrt(1 - 2 * zeta**2), rel=1e-6)


def test_mimo_random_upper_bounds_a_sweep():
    # Independent route: the largest singular value over a dense grid never exceeds the norm, and
    # the singular value at the reported peak frequency equals it.
    rng = np.random.default_rng(3)
    w = np.logspace(-3, 3, 2000)
    for _ in range(5):
        A = rng.standard_normal((6, 6))
        A -= (np.linalg.eigvals(A).real.max() + 0.1) * np.eye(6)
        B, C, D = (rng.standard_normal(shape) for shape in ((6, 3), (2, 6), (2, 3)))
        sys = ct.ss(A, B, C, D)
        n = hinf_norm(sys)
        resp = sys.frequency_response(w).frdata.transpose(2, 0, 1)
        assert np.linalg.svd(resp, compute_uv=False)[:, 0].max() <= n.value * (1 + 1e-9)
        at_peak = sys(1j * n.omega) if np.isfinite(n.omega) else sys.D
        assert np.linalg.svd(at_peak, compute_uv=False)[0] == pytest.approx(n.value, rel=1e-6)


def test_imaginary_axis_pole_gives_inf():
    assert hinf_norm(ct.tf([1.0], [1.0, 0.0])).value == np.inf


def test_bad_input():
    with pytest.raises(DimensionError, match="non-finite"):
        hinf_norm(ct.ss(-1.0, np.nan, 1.0, 0.0))
    with pytest.raises(DimensionError, match="StateSpace"):
        hinf_norm(np.eye(2))


def test_badly_scaled_slow_pole_is_not_taken_for_the_axis():
    # G = 1/((s + 1e-4)(s + 2e3)) realised with states in very different units (‖A‖₁ ≈ 1e8, as in
    # the SCARA joint): the norm is the DC gain 1/(1e-4 · 2e3) = 5 at ω = 0, not ∞.
    A = np.array([[-1e-4, 1e8], [0.0, -2e3]])
    sys = ct.ss(A, [[0.0], [1.0]], [[1e-8, 0.0]], [[0.0]])
    n = hinf_norm(sys)
    assert n.value == pytest.approx(5.0, rel=1e-9)
    assert n.omega == pytest.approx(0.0, abs=1e-6)


def test_unstable_system_has_infinite_hinf_norm():
    # MATLAB hinfnorm(tf(1, [1 -1])) = Inf; the peak gain |1/(jω - 1)| = 1 at ω = 0 is the L∞ norm.
    n = hinf_norm(ct.tf([1.0], [1.0, -1.0]))
    assert n.value == np.inf and math.isnan(n.omega) and not n.stable
    assert n.reason.startswith("unstable: 1 pole(s)")
    ell = linf_norm(ct.tf([1.0], [1.0, -1.0]))
    assert ell.value == pytest.approx(1.0, rel=1e-12) and ell.omega == pytest.approx(0.0, abs=1e-9)
    assert not ell.stable


def test_marginal_system_has_infinite_hinf_norm():
    # an integrator behind a stable lag: on the boundary, so not stable
    n = hinf_norm(ct.tf([1.0], [1.0, 1.0, 0.0]))
    assert n.value == np.inf and math.isnan(n.omega) and not n.stable
    assert n.reason.startswith("marginal")


def test_linf_norm_of_unstable_mimo_system_against_a_sweep():
    # Independent route: σ̄ over a dense grid never exceeds the norm and equals it at its omega.
    rng = np.random.default_rng(11)
    A = np.diag([2.0, -1.0, 0.5, -3.0]) + 0.2 * rng.standard_normal((4, 4))
    sys = ct.ss(A, rng.standard_normal((4, 2)), rng.standard_normal((2, 4)), np.zeros((2, 2)))
    n = linf_norm(sys)
    w = np.logspace(-3, 3, 4000)
    resp = sys.frequency_response(w).frdata.transpose(2, 0, 1)
    assert np.linalg.svd(resp, compute_uv=False)[:, 0].max() <= n.value * (1 + 1e-9)
    assert np.linalg.svd(sys(1j * n.omega), compute_uv=False)[0] == pytest.approx(n.value,
                                                                                rel=1e-6)
    assert hinf_norm(sys).value == np.inf


def test_linf_norm_pole_on_axis_gives_inf_at_its_frequency():
    n = linf_norm(ct.tf([1.0], [1.0, 0.0, 4.0]))  # poles ±2j
    assert n.value == np.inf and n.omega == pytest.approx(2.0, rel=1e-12) and not n.stable
    assert "imaginary axis" in n.reason


def test_linf_equals_hinf_for_stable_systems():
    sys = random_stable(np.random.default_rng(5), 6, 2, 2)
    assert linf_norm(sys).value == pytest.approx(hinf_norm(sys).value, rel=1e-12)


def test_reduction_error_of_kept_unstable_part_is_measured_on_the_stable_parts():
    # G = G_s + G_u with G_u = an unstable pole and an integrator, kept exactly by the reduction.
    # ‖G − G_r‖∞ = ‖G_s − G_{s,r}‖∞ (finite) although G − G_r's own realization is not stable.
    # Independent route: the peak of |G − G_r| over a dense grid.
    Gs = random_stable(np.random.default_rng(1), 6, 1, 1)
    Gu = ct.ss([[0.5, 1.0], [0.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.3]], [[0.0]])
    G = ct.parallel(Gs, Gu)
    red = balanced_truncation(G, 4)
    assert red.n_unstable == 2 and np.isfinite(red.error_hinf)
    w = np.logspace(-3, 3, 20000)
    grid = np.abs(np.squeeze(G(1j * w)) - np.squeeze(red.reduced(1j * w))).max()
    assert grid <= red.error_hinf * (1 + 1e-9)
    assert grid == pytest.approx(red.error_hinf, rel=1e-4)  # grid spacing 0.07 %
    assert hinf_norm(ct.parallel(G, -red.reduced)).value == np.inf


def test_a_low_ab13dd_peak_is_corrected_by_the_attained_gain():
    # AB13DD can stop at a lower local peak on badly scaled realizations (measured on a
    # reduction error of a 22-state D-K controller: 0.0247306 against an attained 0.0247413).
    # The check replaces any peak that an evaluated gain exceeds by the refined attained gain.
    from robustctl.norms import _checked_peak

    zeta, wn = 0.05, 3.0
    sys = ct.ss(ct.tf([wn**2], [1.0, 2 * zeta * wn, wn**2]))
    A, B, C, D = (np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C, sys.D))
    true = 1 / (2 * zeta * np.sqrt(1 - zeta**2))
    value, omega = _checked_peak(A, B, C, D, 1.0, math.inf)  # as if AB13DD found only |D| ... 1
    assert value == pytest.approx(true, rel=1e-9)
    assert omega == pytest.approx(wn * np.sqrt(1 - 2 * zeta**2), rel=1e-4)
    wpk = wn * np.sqrt(1 - 2 * zeta**2)
    assert _checked_peak(A, B, C, D, true, wpk) == (true, wpk)  # a right answer is kept


def test_an_ab13dd_peak_its_own_frequency_does_not_attain_is_replaced():
    # On the SCARA S/KS closed loop near γ_opt AB13DD reported 50.3639 at ω = 0 where the gain
    # is 50.29303 (40-digit check); a value above the gain at its own frequency is not kept.
    from robustctl.norms import _checked_peak

    zeta, wn = 0.05, 3.0
    sys = ct.ss(ct.tf([wn**2], [1.0, 2 * zeta * wn, wn**2]))
    A, B, C, D = (np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C, sys.D))
    true = 1 / (2 * zeta * np.sqrt(1 - zeta**2))
    value, _ = _checked_peak(A, B, C, D, 1.01 * true, wn * np.sqrt(1 - 2 * zeta**2))
    assert value == pytest.approx(true, rel=1e-9)
    value, _ = _checked_peak(A, B, C, D, 20.0, 0.0)  # a wrong DC value
    assert value == pytest.approx(true, rel=1e-9)
