"""``mussv`` on a many-block mixed structure (21 scaling parameters).

A small variant of bench/mu.py's 16-block problem: 10 real scalars and 2 complex 1×1 full blocks
(21 scaling parameters) on an 8-state system with four lightly damped modes. References: the
certified lower bound (power iteration + projection, an independent algorithm: no valid upper
bound is below it), a cold solve of every point with 3.3× the iteration budget (the sweep's
shorter schedule must not stall above that solve), and scipy's generalized eigenvalues at the
returned scalings (the bound is the one those scalings certify).
(The LMI route of robustctl.mu.upper_lmi takes ~15 s per matrix here, too slow for a test.)
"""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg

from robustctl import system_response
from robustctl.mu import mussv
from robustctl.mu.bounds import scalings
from robustctl.mu.layout import layout_of
from robustctl.mu.upper import upper_bound
from robustctl.uncertain import BlockStructure

BLOCKS = BlockStructure([("real", 1)] * 10 + [("full", 1, 1)] * 2)


def _system(seed=2):
    rng = np.random.default_rng(seed)
    A0 = np.zeros((8, 8))
    for i, (wn, zeta) in enumerate([(0.5, 0.1), (3.0, 0.5), (2.2, 0.12), (1.5, 0.7)]):
        A0[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[0.0, 1.0], [-(wn**2), -2 * zeta * wn]]
    T = np.eye(8) + 0.3 * rng.normal(size=(8, 8))
    A = T @ A0 @ np.linalg.inv(T)
    B, C = 0.3 * rng.normal(size=(8, 12)), rng.normal(size=(12, 8))
    return control.ss(A, B, C, np.zeros((12, 12)))


OMEGA = np.linspace(0.3, 3.5, 12)


@pytest.fixture(scope="module")
def sweep():
    return OMEGA, mussv(_system(), BLOCKS, OMEGA, refine=False)


@pytest.fixture(scope="module")
def reference():
    """A cold BFGS solve of every point with 3.3× the default iteration budget."""
    return upper_bound(layout_of(BLOCKS), system_response(_system(), OMEGA), max_iter=200).upper


def test_structure_has_many_scaling_parameters():
    assert layout_of(BLOCKS).n_params == 21  # 11 D ratios + 10 G entries


def test_upper_bound_is_valid_and_near_a_full_budget_cold_solve(sweep, reference):
    _, r = sweep
    ref = reference
    assert np.all(r.lower > 0) and np.all(r.lower <= r.upper * (1 + 1e-12))
    # 1 %: on bench/mu.py's 16-block problem 60 and 150 iterations of the cold solve differ by
    # 0.86 % at worst.
    assert np.all(r.upper <= ref * (1 + 1e-2))


def test_peak_gap_and_summary(sweep):
    _, r = sweep
    assert r.peak_gap == pytest.approx((r.peak_upper - r.peak_lower) / r.peak_upper, rel=1e-12)
    assert 0.0 <= r.peak_gap < 1.0
    text = r.summary()
    assert f"{r.peak_upper:.5g}" in text and f"{r.omega_peak:.4g} rad/s" in text


def test_newton_path_schedule_is_certified_and_as_tight_as_a_long_bfgs_solve(reference):
    # the sweep's schedule with diagonal scalings: BFGS at the first temperature, then Newton
    layout = layout_of(BLOCKS)
    M = system_response(_system(), OMEGA)
    sol = upper_bound(layout, M, newton=True)
    # 1e-5: here it and the default schedule both end within 4e-6 of the 200-iteration solve;
    # a stalled solve (a warm start from a neighbour) is 1e-3 to 1e-2 above it
    assert np.all(sol.upper <= reference * (1 + 1e-5))
    for n in range(OMEGA.size):
        # the returned bound is β with β² the largest generalized eigenvalue of
        # (Mᴴ D_c M + j(G M − Mᴴ Gᴴ), D_r) at the returned scalings (scipy, not the optimiser's H)
        d_c, d_r, g, _, _ = scalings(layout, sol, n)
        Mn = M[n]
        lhs = Mn.conj().T @ d_c @ Mn + 1j * (g @ Mn - Mn.conj().T @ g.conj().T)
        beta2 = scipy.linalg.eigh(0.5 * (lhs + lhs.conj().T), d_r, eigvals_only=True)[-1]
        assert np.sqrt(beta2) == pytest.approx(sol.upper[n], rel=1e-10)
