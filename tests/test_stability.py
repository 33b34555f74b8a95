"""Stability verdicts with rounding bands (robustctl.stability)."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl.errors import DimensionError
from robustctl.stability import DEFAULT_RTOL, pole_stability, stability


def _similar(A: np.ndarray, rng: np.random.Generator, cond: float) -> np.ndarray:
    """``T A T⁻¹`` with a random T of condition number about ``cond``."""
    n = A.shape[0]
    U, _ = np.linalg.qr(rng.standard_normal((n, n)))
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    T = U @ np.diag(np.logspace(0, np.log10(cond), n)) @ V
    return T @ A @ np.linalg.inv(T)


def test_clear_cases():
    assert pole_stability(np.diag([-1.0, -2.0])).stable
    v = pole_stability(np.diag([-1.0, 0.5]))
    assert not v.stable and v.n_unstable == 1 and not v.borderline
    assert v.worst_pole == 0.5
    assert pole_stability(np.zeros((0, 0))).stable


def test_integrator_is_marginal_not_stable_on_every_realization():
    # A pole at 0 computes as ±1e-17 depending on the realization and the BLAS kernel: the
    # verdict must be the same (borderline, not stable) whatever the sign rounding gives.
    rng = np.random.default_rng(0)
    A = np.diag([0.0, -1e-4, -84.7, -1828.6])
    for _ in range(20):
        v = pole_stability(_similar(A, rng, 1e3))
        assert (v.stable, v.borderline, v.n_unstable) == (False, True, 0)


def test_slow_stable_poles_beside_fast_ones_stay_stable():
    # D-scale poles at 1e-6 rad/s next to a 1e4 rad/s actuator pole: far outside the rounding
    # band eps·‖A‖·κ ≈ 1e-11, so stable on every realization (the old absolute tests flipped).
    rng = np.random.default_rng(1)
    A = np.diag([-1e-6, -3e-6, -1.0, -1e4])
    for _ in range(20):
        v = pole_stability(_similar(A, rng, 1e2))
        assert v.stable and not v.borderline
        assert abs(v.worst_pole.real + 1e-6) < 1e-9


def test_damping_floor_and_margin():
    w = 100.0
    lightly = np.array([[-1e-8 * w, w], [-w, -1e-8 * w]])  # damping 1e-8 > rtol 1e-9
    assert pole_stability(lightly).stable
    undamped = np.array([[-1e-10 * w, w], [-w, -1e-10 * w]])  # damping 1e-10 < rtol
    v = pole_stability(undamped)
    assert v.borderline and not v.stable
    assert pole_stability(lightly, rtol=1e-7).borderline
    # an explicit margin rejects poles closer to the axis than it
    assert not pole_stability(np.diag([-1e-3, -1.0]), margin=1e-2).stable
    assert pole_stability(np.diag([-1e-3, -1.0]), margin=1e-4).stable


def test_band_covers_elementwise_rounding_of_the_data():
    # Rounding in forming A (a closed loop A + B K C, a change of state) is elementwise relative,
    # |E_ij| <= eps |A_ij|, and diagonal balancing keeps it so; the band (first-order bound in
    # the balanced coordinates, times 10) must cover what such perturbations do to the poles.
    rng = np.random.default_rng(2)
    eps = np.finfo(float).eps
    cases = [
        np.array([[-1.0, 1e6], [0.0, -1.0 - 1e-3]]),  # non-normal, near-defective
        _similar(np.diag([-1e-6, -1e-3, -1.0, -1e4]), rng, 1e4),
        _similar(np.array([[-1e-3, 96.7, 0], [-96.7, -1e-3, 0], [0, 0, -1828.6]]), rng, 1e3),
    ]
    for A in cases:
        v = pole_stability(A)
        ref = np.sort_complex(np.linalg.eigvals(A))
        for _ in range(20):
            E = eps * A * rng.choice([-1.0, 1.0], size=A.shape)
            moved = np.sort_complex(np.linalg.eigvals(A + E))
            assert np.max(np.abs(moved - ref)) < v.band


def test_discrete_time_criterion():
    assert stability(ct.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 0.1)).stable
    v = stability(ct.ss([[1.0]], [[1.0]], [[1.0]], [[0.0]], True))
    assert v.discrete and v.borderline and not v.stable
    assert stability(ct.ss([[1.5]], [[1.0]], [[1.0]], [[0.0]], 0.1)).n_unstable == 1


def test_describe_and_bool():
    v = pole_stability(np.diag([-1.0, 1e-3]))
    assert not v and "unstable: 1 pole" in v.describe()
    assert "marginal" in pole_stability(np.zeros((1, 1))).describe()
    assert bool(pole_stability(-np.eye(2)))
    assert DEFAULT_RTOL == 1e-9


@pytest.mark.parametrize("bad", [np.ones((2, 3)), np.array([[np.nan]]), np.array([[np.inf]])])
def test_bad_input(bad):
    with pytest.raises(DimensionError):
        pole_stability(bad)


def test_graded_closed_loop_keeps_its_slow_pole():
    # As in an H∞ closed loop near γ_opt: a fixed design pole at -1e-4 beside a -3e8 controller
    # pole, coupled through large entries. The poles are the diagonal (triangular matrix); the
    # slow one must be stable with a band far below its distance to the axis, on every
    # diagonal rescaling of the states (the band is scale invariant).
    A = np.array([[-1e-4, 0.0, 0.0], [1e2, -1.0, 0.0], [1e6, 1e4, -3e8]])
    for d in ([1.0, 1.0, 1.0], [1.0, 1e-4, 1e-8], [1e6, 1.0, 1e-3]):
        D = np.diag(d)
        v = pole_stability(np.linalg.solve(D, A @ D))
        assert v.stable and not v.borderline
        assert abs(v.worst_pole + 1e-4) < 1e-12 and v.band < 1e-6  # eps·‖A‖ = 7e-8


def test_defective_eigenvalue_is_not_corrected_and_gets_a_wide_band():
    # A Jordan block at -1e-9 (next to the axis) seen through a change of state: rounding moves
    # a defective eigenvalue by about √(eps·‖A‖), far more than first-order theory says, so the
    # verdict must be marginal. (Left triangular, elementwise-relative rounding cannot move its
    # eigenvalues off the diagonal, and the componentwise band rightly says so.)
    J = np.array([[-1e-9, 1.0], [0.0, -1e-9]])
    for seed in range(5):
        v = pole_stability(_similar(J, np.random.default_rng(seed), 10.0))
        assert v.borderline and not v.stable
        assert abs(v.worst_pole.real + 1e-9) < 1e-6  # not thrown off by a huge "correction"


def test_first_order_correction_recovers_the_pole_of_a_graded_closed_loop():
    # Graded and non-normal: eigenvalues -1e-4 and -1.2e5 coupled through 1e6-size entries. The
    # corrected pole must be within its band of the exact one, and the band must stay far below
    # the distance to the axis (a normwise band eps·‖A‖·κ is ~1e-3 here).
    rng = np.random.default_rng(5)
    T = np.eye(3) + 1e3 * np.triu(rng.standard_normal((3, 3)), 1)
    A = T @ np.diag([-1e-4, -1.0, -1.2e5]) @ np.linalg.inv(T)
    v = pole_stability(A)
    assert v.stable
    assert abs(v.worst_pole - (-1e-4)) <= v.band < 1e-5
