"""Order reduction of discrete-time systems.

Independent routes: Gramians from scipy's discrete Lyapunov (Stein) solver, SLICOT AB09AD with
``DICO = 'D'`` (balanced truncation, its own Schur and Cholesky path; slycot 0.7.1's AB09BD
wrapper aborts the process with ``DICO = 'D'``, so the singular perturbation is checked by its
defining properties instead), the Tustin map's invariance of the Hankel singular values,
dense unit-circle sweeps of the error, and the bounds of the theory (Al-Saggaf & Franklin 1987,
1988; Glover 1984).
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
import scipy.linalg as sla

from robustctl.frequency import response_stack
from robustctl.reduction import balanced_truncation, hankel_norm_approx, hankel_singular_values
from robustctl.testing import random_stable

T = 0.05
THETA = np.linspace(0.0, math.pi / T, 4001)
RTOL_BOUND = 1e-8  # as in test_reduction: AB13DD's tol plus the realizations' rounding


def plant(seed: int, n: int = 7, m: int = 2, p: int = 2) -> ct.StateSpace:
    return ct.c2d(random_stable(np.random.default_rng(seed), n, m, p), T)


def scipy_hsv(sys: ct.StateSpace) -> np.ndarray:
    A, B, C = (np.asarray(x) for x in (sys.A, sys.B, sys.C))
    P = sla.solve_discrete_lyapunov(A, B @ B.T)
    Q = sla.solve_discrete_lyapunov(A.T, C.T @ C)
    return np.sqrt(np.sort(np.abs(np.linalg.eigvals(P @ Q)))[::-1])


def sweep_error(G: ct.StateSpace, Gr: ct.StateSpace) -> float:
    H = response_stack(G.A, G.B, G.C, G.D, THETA, dt=T)
    Hr = response_stack(Gr.A, Gr.B, Gr.C, Gr.D, THETA, dt=T)
    return float(np.linalg.svd(H - Hr, compute_uv=False)[:, 0].max())


def test_hsv_against_scipy_and_the_tustin_map():
    G = plant(1)
    hsv = hankel_singular_values(G)
    np.testing.assert_allclose(hsv, scipy_hsv(G), rtol=1e-8)
    Gc = random_stable(np.random.default_rng(2), 6, 1, 2)
    np.testing.assert_allclose(hankel_singular_values(ct.sample_system(Gc, 0.3, method="tustin")),
                               hankel_singular_values(Gc), rtol=1e-8)


def test_unstable_modes_are_kept_as_inf():
    # a pole at 1.5 (unstable) and one at 1 (marginal: a discrete integrator)
    G = plant(3, n=4) + ct.ss(np.diag([1.5, 1.0]), np.eye(2), np.eye(2), np.zeros((2, 2)), T)
    hsv = hankel_singular_values(G)
    assert np.all(np.isinf(hsv[:2])) and np.all(np.isfinite(hsv[2:]))
    red = balanced_truncation(G, 4)
    assert red.n_unstable == 2 and red.reduced.dt == T
    # radius boundary: with alpha = 0.95 the modes with |p| >= 0.95 are kept too
    slow = int(np.count_nonzero(np.abs(plant(3, n=4).poles()) >= 0.95))
    assert np.count_nonzero(np.isinf(hankel_singular_values(G, alpha=0.95))) == 2 + slow


@pytest.mark.parametrize("k", [2, 4])
def test_balanced_truncation_bound_and_ab09ad(k):
    slycot = pytest.importorskip("slycot")
    G = plant(4)
    red = balanced_truncation(G, k)
    hsv = red.hsv
    assert red.reduced.dt == T and red.order == k
    assert np.all(np.abs(red.reduced.poles()) < 1)
    err = sweep_error(G, red.reduced)
    assert err <= red.error_hinf * (1 + 1e-10)
    assert hsv[k] * (1 - RTOL_BOUND) <= red.error_hinf <= 2 * hsv[k:].sum() * (1 + RTOL_BOUND)
    n, m, p = G.nstates, G.ninputs, G.noutputs
    nr, Ar, Br, Cr, _ = slycot.ab09ad("D", "B", "N", n, m, p, G.A, G.B, G.C, nr=k, tol=0.0)
    ref = ct.ss(Ar[:nr, :nr], Br[:nr], Cr[:, :nr], G.D, T)
    # the truncated balanced model is unique up to a signature similarity: same response
    np.testing.assert_allclose(
        response_stack(ref.A, ref.B, ref.C, ref.D, THETA[::40], dt=T),
        response_stack(red.reduced.A, red.reduced.B, red.reduced.C, red.reduced.D,
                       THETA[::40], dt=T), rtol=1e-7, atol=1e-9 * hsv[0])


def test_singular_perturbation_matches_z_equals_one():
    G, k = plant(5), 3
    red = balanced_truncation(G, k, match="dc")
    assert red.method == "singular_perturbation" and red.order == k
    assert np.all(np.abs(red.reduced.poles()) < 1)
    # exact at z = 1, the discrete DC (the truncation is not)
    np.testing.assert_allclose(ct.dcgain(red.reduced), ct.dcgain(G), rtol=1e-9, atol=1e-11)
    assert not np.allclose(ct.dcgain(balanced_truncation(G, k).reduced), ct.dcgain(G),
                           rtol=1e-6)
    # σ_{k+1} <= ‖G − G_r‖∞ <= 2 Σ_{i>k} σ_i (Al-Saggaf & Franklin 1988)
    hsv = red.hsv
    assert hsv[k] * (1 - RTOL_BOUND) <= red.error_hinf <= 2 * hsv[k:].sum() * (1 + RTOL_BOUND)
    assert sweep_error(G, red.reduced) <= red.error_hinf * (1 + 1e-10)


@pytest.mark.parametrize("k", [1, 3])
def test_hankel_norm_approx_error_is_sigma_k_plus_1(k):
    G = plant(6)
    red = hankel_norm_approx(G, k)
    hsv = red.hsv
    assert red.reduced.dt == T and red.order == k
    assert np.all(np.abs(red.reduced.poles()) < 1)
    # the Hankel norm of the error, from scipy's Stein Gramians of G − G_r
    assert scipy_hsv(G - red.reduced)[0] == pytest.approx(hsv[k], rel=1e-6)
    assert red.error_hankel == pytest.approx(hsv[k], rel=1e-6)
    assert hsv[k] * (1 - RTOL_BOUND) <= red.error_hinf <= red.error_upper_bound * (1 + RTOL_BOUND)
    assert red.error_upper_bound <= hsv[k:].sum() * (1 + RTOL_BOUND)
    assert sweep_error(G, red.reduced) <= red.error_hinf * (1 + 1e-10)
