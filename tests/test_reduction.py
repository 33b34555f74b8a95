"""Tests of robustctl.reduction: Hankel singular values, balanced truncation, Hankel-norm approx.

Independent routes used: python-control's published reference values (from MATLAB), Gramians
from scipy's Bartels-Stewart Lyapunov solver (not SLICOT's Hammarling factors), SLICOT AB09AD's
balanced truncation, frequency-response grids, and the theory's closed forms (repeated values).
"""

from __future__ import annotations

from pathlib import Path

import control as ct
import numpy as np
import pytest
import scipy.linalg as sla

from robustctl.errors import DimensionError
from robustctl.reduction import (
    Reduction,
    balanced_truncation,
    hankel_norm_approx,
    hankel_singular_values,
)
from robustctl.testing import random_stable
from robustctl_plants.bosch_scara.designs import thesis_reduced_controller

# Accuracy of the bound checks. The bounds are tight (equality when k = n − 1), so a measured error
# may sit on a bound up to rounding: AB13DD's relative tol 1e-10, plus the absolute rounding of
# the realizations, a modest multiple of eps·σ1 (≈1e-12·σ1 allows ~5000 eps). The orders tested
# keep σ_{k+1} >= 1e-6·σ1 (MIN_REL_SIGMA), so the absolute part is <= 1e-6 of the value checked.
RTOL_BOUND = 1e-8
ATOL_BOUND = 1e-12  # times σ1
MIN_REL_SIGMA = 1e-6
OMEGA = np.logspace(-3, 3, 301)


def scipy_hsv(sys: ct.StateSpace) -> np.ndarray:
    """Hankel singular values from scipy's Lyapunov solver: sqrt(eig(P Q)), decreasing."""
    A, B, C = (np.asarray(x) for x in (sys.A, sys.B, sys.C))
    P = sla.solve_continuous_lyapunov(A, -B @ B.T)
    Q = sla.solve_continuous_lyapunov(A.T, -C.T @ C)
    ev = np.sort(np.abs(np.linalg.eigvals(P @ Q)))[::-1]
    return np.sqrt(ev)


def ab09ad_hsv(sys: ct.StateSpace) -> np.ndarray:
    """Hankel singular values as SLICOT AB09AD computes them (its own Schur + SB03OU path)."""
    slycot = pytest.importorskip("slycot")
    n, m, p = sys.nstates, sys.ninputs, sys.noutputs
    return slycot.ab09ad("C", "B", "N", n, m, p, sys.A, sys.B, sys.C, tol=0.0)[4]


def freqresp(sys: ct.StateSpace, omega: np.ndarray = OMEGA) -> np.ndarray:
    """C (jωI − A)⁻¹ B + D, shape (len(omega), p, m)."""
    A, B, C, D = (np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C, sys.D))
    if A.shape[0] == 0:
        return np.broadcast_to(D.astype(complex), (len(omega), *D.shape))
    M = 1j * omega[:, None, None] * np.eye(A.shape[0]) - A
    return C @ np.linalg.solve(M, np.broadcast_to(B, (len(omega), *B.shape))) + D


def within(value: float, bound: float, sigma1: float, stiffness: float = 1.0) -> bool:
    """``value <= bound`` up to the rounding described at RTOL_BOUND.

    ``stiffness`` (``max |p| / min |p|`` of the poles) scales the absolute part: the Schur
    split and the balancing of a matrix with that eigenvalue spread make the computed reduced
    model the exact one of a model perturbed by about ``eps·stiffness`` relative, times a
    modest factor (10).
    """
    atol = max(ATOL_BOUND, 10.0 * np.finfo(float).eps * stiffness)
    return value <= bound * (1 + RTOL_BOUND) + atol * sigma1


def grid_error(G: ct.StateSpace, Gr: ct.StateSpace) -> float:
    """Largest singular value of G − G_r on the grid: a lower bound of ‖G − G_r‖∞."""
    E = freqresp(G) - freqresp(Gr)
    return float(np.max(np.linalg.norm(E, ord=2, axis=(1, 2))))


def test_hsvd_matches_python_control_reference():
    # python-control tests/modelsimp_test.py::testHSVD:
    #     hsvtrue = np.array([24.42686, 0.5731395])  # from MATLAB
    G = ct.ss([[1.0, -2.0], [3.0, -4.0]], [[5.0], [7.0]], [[6.0, 8.0]], [[9.0]])
    hsv = hankel_singular_values(G)
    assert isinstance(hsv, np.ndarray)
    np.testing.assert_allclose(hsv, [24.42686, 0.5731395], rtol=2e-7)


def mp_hsv(sys: ct.StateSpace, digits: int = 40) -> np.ndarray:
    """Hankel singular values in multiprecision: Kronecker-form Lyapunov solves, eig(P Q)."""
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = digits
    n = sys.nstates
    A, B, C = (mp.matrix(np.asarray(x).tolist()) for x in (sys.A, sys.B, sys.C))

    def lyap(M, Q):  # M X + X M' = -Q, vec(X) row-major
        K = mp.zeros(n * n, n * n)
        for i in range(n):
            for j in range(n):
                for k in range(n):
                    K[i * n + j, k * n + j] += M[i, k]
                    K[i * n + j, i * n + k] += M[j, k]
        x = mp.lu_solve(K, mp.matrix([-Q[i, j] for i in range(n) for j in range(n)]))
        return mp.matrix([[x[i * n + j] for j in range(n)] for i in range(n)])

    ev = mp.eig(lyap(A, B * B.T) * lyap(A.T, C.T * C), left=False, right=False)
    return np.sort([float(mp.sqrt(mp.re(e))) for e in ev])[::-1]


@pytest.mark.parametrize(("n", "m", "p", "seed"), [(6, 1, 1, 0), (7, 2, 3, 1)])
def test_hsv_matches_multiprecision(n, m, p, seed):
    G = random_stable(np.random.default_rng(seed), n, m, p)
    # all values, the smallest included: python-control's hsvd, sqrt(eig(Wc Wo)), is off by 2e-5
    # (relative) on the smallest of the first case, where Hammarling factors keep 1e-13
    np.testing.assert_allclose(hankel_singular_values(G), mp_hsv(G), rtol=1e-9)


@pytest.mark.parametrize(("n", "m", "p", "seed"), [(12, 2, 3, 1), (25, 3, 2, 2)])
def test_hsv_agrees_with_lyapunov_route(n, m, p, seed):
    G = random_stable(np.random.default_rng(seed), n, m, p)
    hsv = hankel_singular_values(G)
    ref = scipy_hsv(G)
    # sqrt(eig(PQ)) has relative error ~ eps·(σ1/σ_i)²: compare it where that is below 1e-9
    big = ref > 1e-3 * ref[0]
    np.testing.assert_allclose(hsv[big], ref[big], rtol=1e-8)
    assert np.all(np.diff(hsv) <= 0)


def _orders(hsv: np.ndarray) -> list[int]:
    """k = 0, a few in the middle, and the largest with σ_{k+1} >= MIN_REL_SIGMA·σ1."""
    kmax = int(np.count_nonzero(hsv >= MIN_REL_SIGMA * hsv[0])) - 1
    return sorted({0, 1, kmax // 3, kmax // 2, kmax})


RANDOM_CASES = [(5, 1, 1, 10), (8, 2, 2, 11), (15, 1, 2, 12), (24, 3, 3, 13), (40, 2, 1, 14)]


@pytest.mark.parametrize(("n", "m", "p", "seed"), RANDOM_CASES)
def test_hankel_norm_approx_random_stable(n, m, p, seed):
    G = random_stable(np.random.default_rng(seed), n, m, p)
    hsv = hankel_singular_values(G)  # checked against independent routes above
    for k in _orders(hsv):
        red = hankel_norm_approx(G, k)
        assert isinstance(red, Reduction) and red.method == "hankel_norm"
        assert red.order == k and red.reduced.nstates == k and red.n_unstable == 0
        # ‖G − G_r‖_H = σ_{k+1}, re-measured by SLICOT AB09AD's own square-root Gramian code and,
        # where its eps·(σ1/σ_{k+1})² rounding allows, by scipy's Lyapunov solver
        err = G - red.reduced
        assert ab09ad_hsv(err)[0] == pytest.approx(hsv[k], rel=1e-6)
        if hsv[k] >= 1e-3 * hsv[0]:
            assert scipy_hsv(err)[0] == pytest.approx(hsv[k], rel=1e-6)
        assert red.error_hankel == pytest.approx(hsv[k], rel=1e-6)
        assert red.error_lower_bound == pytest.approx(hsv[k], rel=1e-8)
        # σ_{k+1} + Σ σ_i(F(−s)) <= Σ_{i>k} σ_i (Glover); the values below the minimality
        # threshold n·eps·σ1, truncated first, count twice: at most n·(n·eps·σ1) more
        slack = n * n * np.finfo(float).eps * hsv[0]
        assert red.error_upper_bound <= red.hsv[k:].sum() * (1 + 1e-12) + slack
        np.testing.assert_allclose(red.hsv, hsv, rtol=1e-10, atol=1e-13 * hsv[0])
        assert within(red.error_lower_bound, red.error_hinf, hsv[0])
        assert within(red.error_hinf, red.error_upper_bound, hsv[0])
        # dense-grid sanity check of AB13DD (the grid responses round at ~1e-10·σ1 near peaks)
        assert grid_error(G, red.reduced) <= red.error_hinf * (1 + 1e-6) + 1e-10 * hsv[0]
        if k:
            assert np.all(np.linalg.eigvals(red.reduced.A).real < 0)


@pytest.mark.parametrize(("n", "m", "p", "seed"), RANDOM_CASES)
def test_balanced_truncation_random_stable(n, m, p, seed):
    slycot = pytest.importorskip("slycot")
    G = random_stable(np.random.default_rng(seed), n, m, p)
    hsv = hankel_singular_values(G)
    for k in _orders(hsv)[1:]:
        red = balanced_truncation(G, k)
        Gr = red.reduced
        assert red.order == k and red.method == "balanced_truncation"
        assert np.all(np.linalg.eigvals(Gr.A).real < 0)
        np.testing.assert_array_equal(Gr.D, G.D)
        assert within(red.error_lower_bound, red.error_hinf, hsv[0])
        assert within(red.error_hinf, red.error_upper_bound, hsv[0])
        assert red.error_upper_bound == pytest.approx(2 * red.hsv[k:].sum(), rel=1e-12)
        # a balanced truncation is balanced: both Gramians equal diag(σ_1..σ_k)
        P = sla.solve_continuous_lyapunov(Gr.A, -Gr.B @ Gr.B.T)
        np.testing.assert_allclose(P, np.diag(hsv[:k]), rtol=0, atol=1e-7 * hsv[0])
        # second algorithm: SLICOT AB09AD (square-root B&T, balanced) gives the same model
        _, Ar, Br, Cr, _ = slycot.ab09ad("C", "B", "N", n, m, p, G.A, G.B, G.C, nr=k, tol=0.0)
        ref = freqresp(ct.ss(Ar, Br, Cr, G.D))
        scale = np.max(np.abs(ref))
        assert np.max(np.abs(freqresp(Gr) - ref)) <= 1e-8 * scale


@pytest.mark.parametrize("method", [balanced_truncation, hankel_norm_approx])
def test_stiff_thesis_controller(method):
    # poles from -1.1e7 to -1.2e-3 (a near integrator, stable under the default offset)
    K = thesis_reduced_controller()
    hsv = hankel_singular_values(K)
    np.testing.assert_allclose(hsv, scipy_hsv(K), rtol=1e-6)
    mags = np.abs(np.linalg.eigvals(K.A))
    stiff = mags.max() / mags.min()  # 1e10
    for k in (1, 2, 3):
        red = method(K, k)
        assert red.n_unstable == 0 and red.order == k
        assert np.all(np.linalg.eigvals(red.reduced.A).real < 0)
        assert within(red.error_lower_bound, red.error_hinf, hsv[0], stiff)
        # measured: Hankel-norm order 3 exceeds σ4 (= the bound: Glover's error is all-pass)
        # by 1.3e-6 absolute with the Haswell kernel and 5.6e-5 with OpenBLAS's generic one,
        # confirmed in 50-digit arithmetic at 0.002 rad/s next to the -1.2e-3 pole (AB13DD had
        # reported the smaller value at ω = inf and hid it); 10·eps·stiffness·σ1 = 9.5e-5
        assert within(red.error_hinf, red.error_upper_bound, hsv[0], stiff)
        if method is hankel_norm_approx:  # same accuracy limit as the bound check above
            tol = 10.0 * np.finfo(float).eps * stiff * hsv[0]
            assert red.error_hankel == pytest.approx(hsv[k], rel=1e-6, abs=tol)
    # the near-integrator is kept as an unstable mode once the margin covers it
    red = method(K, 2, offset=2e-3)
    assert red.n_unstable == 1
    assert np.min(np.abs(np.linalg.eigvals(red.reduced.A) + 1200.0 * 1e-6)) <= 1e-12


def test_repeated_hankel_singular_values():
    # diag(g, g): every σ of g appears twice. Glover's construction removes the whole pair, so an
    # order inside a pair drops to the pair's start, the error is all-pass with ‖·‖∞ = σ exactly,
    # and the bound counts each distinct value once.
    g = ct.ss(ct.tf([6.0], [1.0, 6.0, 11.0, 6.0]))
    s = hankel_singular_values(g)
    G = ct.append(g, g)
    np.testing.assert_allclose(hankel_singular_values(G), np.repeat(s, 2), rtol=1e-10)
    red = hankel_norm_approx(G, 3)
    assert red.order == 2
    assert red.error_hankel == pytest.approx(s[1], rel=1e-8)
    assert within(red.error_hinf, red.error_upper_bound, s[0])
    assert red.error_upper_bound <= (s[1] + s[2]) * (1 + 1e-10)  # distinct values once
    red = hankel_norm_approx(G, 4)
    assert red.order == 4  # no antistable part left: the error is all-pass, exactly σ_3
    assert red.error_hinf == pytest.approx(s[2], rel=1e-7)
    assert red.error_upper_bound == pytest.approx(s[2], rel=1e-10)
    bt = balanced_truncation(G, 2)
    assert bt.error_upper_bound == pytest.approx(2 * (s[1] + s[2]), rel=1e-10)
    assert within(bt.error_hinf, bt.error_upper_bound, s[0])


@pytest.mark.parametrize("gap", [1e-12, 1e-9, 1e-7, 1e-4])
@pytest.mark.parametrize("method", [balanced_truncation, hankel_norm_approx])
def test_nearly_repeated_hankel_singular_values(method, gap):
    # diag(g, (1 + gap) g): pairs of Hankel singular values a relative `gap` apart, around the
    # grouping tolerance; whether a pair is merged or not, the errors must respect the bounds
    g = ct.ss(ct.tf([6.0], [1.0, 6.0, 11.0, 6.0]))
    G = ct.append(g, g * (1 + gap))
    s = hankel_singular_values(G)
    for k in range(1, 6):
        red = method(G, k)
        assert within(red.error_lower_bound, red.error_hinf, s[0])
        assert within(red.error_hinf, red.error_upper_bound, s[0])
        factor = 2 if method is balanced_truncation else 1
        assert red.error_upper_bound <= factor * s[k:].sum() * (1 + 1e-10)


def _with_unstable(rng: np.random.Generator, m: int, p: int) -> tuple[ct.StateSpace, np.ndarray]:
    """Random stable order-12 part plus an integrator, a near integrator (-1e-10, below the
    stability margin), an unstable real pole and an unstable complex pair."""
    Gs = random_stable(rng, 12, m, p)
    Au = np.diag([0.0, -1e-10, 0.5, 0.2, 0.2])
    Au[3, 4], Au[4, 3] = 3.0, -3.0
    Gu = ct.ss(Au, rng.standard_normal((5, m)), rng.standard_normal((p, 5)), np.zeros((p, m)))
    G = Gs + Gu
    T = np.linalg.qr(rng.standard_normal((17, 17)))[0]  # hide the block structure
    G = ct.ss(T.T @ G.A @ T, T.T @ G.B, G.C @ T, G.D)
    return G, np.linalg.eigvals(Au)


@pytest.mark.parametrize("method", [balanced_truncation, hankel_norm_approx])
@pytest.mark.parametrize(("m", "p", "seed"), [(1, 1, 20), (2, 3, 21)])
def test_unstable_part_kept_exactly(method, m, p, seed):
    G, unstable = _with_unstable(np.random.default_rng(seed), m, p)
    hsv = hankel_singular_values(G)
    assert np.count_nonzero(np.isinf(hsv)) == 5
    red = method(G, 9)
    assert red.n_unstable == 5 and red.order == 9
    poles = np.linalg.eigvals(red.reduced.A)
    kept = poles[poles.real >= -1e-8]
    assert len(kept) == 5
    for lam in unstable:
        assert np.min(np.abs(kept - lam)) <= 1e-9 * max(1.0, abs(lam))
    assert np.all(poles[poles.real < -1e-8].real < 0)
    # G − G_r is the stable-part error: its response on the grid respects the measured norm
    s1 = hsv[5]
    assert grid_error(G, red.reduced) <= red.error_hinf * (1 + 1e-6) + 1e-10 * s1
    assert within(red.error_lower_bound, red.error_hinf, s1)
    assert within(red.error_hinf, red.error_upper_bound, s1)


def test_non_minimal_input_is_reduced_to_minimal():
    rng = np.random.default_rng(30)
    Gm = random_stable(rng, 6, 2, 2)
    # add an uncontrollable mode and an unobservable one
    A = sla.block_diag(Gm.A, [[-3.0]], [[-0.7]])
    B = np.vstack([Gm.B, np.zeros((1, 2)), rng.standard_normal((1, 2))])
    C = np.hstack([Gm.C, rng.standard_normal((2, 1)), np.zeros((2, 1))])
    G = ct.ss(A, B, C, Gm.D)
    hsv = hankel_singular_values(G)
    assert np.all(hsv[-2:] < 1e-12 * hsv[0])
    for method in (balanced_truncation, hankel_norm_approx):
        full = method(G, 7)
        assert full.order == 6
        assert full.error_hinf <= 1e-9 * hsv[0]
        red, ref = method(G, 3), method(Gm, 3)
        np.testing.assert_allclose(freqresp(red.reduced), freqresp(ref.reduced), atol=1e-8)


def test_transfer_function_input_and_d_term():
    G = ct.tf([2.0, 1.0, 3.0], [1.0, 4.0, 6.0, 4.0])  # biproper numerator: D = 0; add D below
    G = G + 0.5
    red = balanced_truncation(G, 1)
    np.testing.assert_allclose(red.reduced.D, [[0.5]])
    assert red.reduced.nstates == 1
    ha = hankel_norm_approx(G, 2)
    assert ha.error_hankel == pytest.approx(hankel_singular_values(G)[2], rel=1e-8)


def test_tol_sets_the_minimality_threshold():
    G = random_stable(np.random.default_rng(41), 10, 2, 2)
    hsv = hankel_singular_values(G)
    tol = 0.5 * (hsv[2] + hsv[3]) / hsv[0]  # between σ_3 and σ_4: three values count
    for method in (balanced_truncation, hankel_norm_approx):
        red = method(G, 6, tol=tol)
        assert red.order == 3
        assert within(red.error_hinf, 2 * hsv[3:].sum(), hsv[0])


def test_measure_false_skips_errors():
    G = random_stable(np.random.default_rng(40), 8, 1, 1)
    red = balanced_truncation(G, 3, measure=False)
    assert np.isnan(red.error_hinf) and np.isnan(red.error_hankel)
    assert red.error_upper_bound > 0


@pytest.mark.parametrize("method", [balanced_truncation, hankel_norm_approx])
def test_bad_input(method):
    G = random_stable(np.random.default_rng(50), 5, 1, 1)
    with pytest.raises(DimensionError, match=r"order = 5 must be below the full order 5"):
        method(G, 5)
    with pytest.raises(DimensionError, match="order must be an integer"):
        method(G, 2.5)
    with pytest.raises(DimensionError, match="order must be an integer"):
        method(G, True)
    Gu = G + ct.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]]) + ct.ss([[1.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(DimensionError, match=r"order = 1 is below the 2 unstable"):
        method(Gu, 1)
    with pytest.raises(DimensionError, match=r"discrete-time system offset must be in \[0, 1\)"):
        method(ct.c2d(G, 0.1), 2, offset=1.0)
    with pytest.raises(DimensionError, match=r"alpha is a radius in \[0, 1\]"):
        method(ct.tf([1.0], [1.0, 0.5], 0.1), 0, alpha=-0.5)
    A = np.array(G.A)
    A[0, 0] = np.nan
    with pytest.raises(DimensionError, match=r"sys.A has non-finite"):
        method(ct.ss(A, G.B, G.C, G.D), 2)
    with pytest.raises(DimensionError, match=r"must be a control\.StateSpace"):
        method(np.eye(2), 1)
    with pytest.raises(DimensionError, match="offset must be finite"):
        method(G, 2, offset=-1.0)
    with pytest.raises(DimensionError, match=r"tol must be None or in \[0, 1\)"):
        method(G, 2, tol=1.5)
    with pytest.raises(DimensionError, match=r"alpha is a radius in \[0, 1\]"):
        hankel_singular_values(ct.c2d(G, 0.1), alpha=1.5)


def test_result_is_frozen():
    red = hankel_norm_approx(ct.tf([1.0], [1.0, 3.0, 2.0]), 1)
    with pytest.raises(AttributeError):
        red.order = 3
    with pytest.raises(ValueError, match="read-only"):
        red.hsv[0] = 1.0
    assert "hankel_norm" in repr(red)


def test_section_order_scan_picks_smallest_passing_order():
    # the SCARA order-reduction section's criterion on the robust H∞ controller of §4.6.2:
    # every order tried before the chosen one fails (unstable loop or RP peak > 1.02 × full)
    from robustctl_plants.bosch_scara.problems import robust_hinf_design, robust_problem
    from robustctl_plants.bosch_scara.sections import order_reduction as sec

    problem, K = robust_problem(1), robust_hinf_design(1).K
    omega = np.logspace(-3, 3, 30)
    rp_full = sec.rp_peak(problem, K, omega)
    tried = sec.scan_orders(problem, K, omega, rp_full, verbose=False)
    assert [c.order for c in tried] == list(range(1, len(tried) + 1))
    limit = (1 + sec.RP_TOLERANCE) * rp_full
    *failed, chosen = tried
    assert chosen.stable and chosen.rp_peak <= limit and chosen.order < K.nstates
    assert all(not c.stable or c.rp_peak > limit for c in failed)
    # the chosen loop, closed independently of the section's helper, is stable
    N = ct.feedback(K, ct.ss(problem.uncertain.nominal)[0, 0], sign=-1)
    Nr = ct.feedback(chosen.reduction.reduced, ct.ss(problem.uncertain.nominal)[0, 0], sign=-1)
    assert np.all(ct.poles(N).real < 0) and np.all(ct.poles(Nr).real < 0)


def test_dk_controller_with_hsv_at_rounding_level_reduces_on_every_order():
    # A 22-state D-K controller of the SCARA study whose stable part has Hankel singular values
    # down to 1.3e-13 and 1.1e-13 (relative 7e-15). Before the √eps reliability threshold of the
    # constant-term step, the order-3 approximation's second all-pass dilation had a pole at
    # +2e5 (theory: stable), SB03OD warned and the factor was garbage; which orders failed
    # changed with the OpenBLAS kernel. Every order must now reduce with no warning (pytest
    # turns warnings into errors here), within Glover's bounds, verified by an independent norm.
    z = np.load(Path(__file__).with_name("data") / "dk_controller_tiny_hsv.npz")
    K = ct.ss(z["A"], z["B"], z["C"], z["D"])
    w = np.logspace(-4, 5, 2000)
    full = np.asarray(K(1j * w)).ravel()
    for order in range(1, 9):
        red = hankel_norm_approx(K, order)
        assert red.order == order
        assert red.error_lower_bound <= red.error_hinf * (1 + 1e-6)
        assert red.error_hinf <= red.error_upper_bound * (1 + 1e-6)
        grid_err = np.max(np.abs(full - np.asarray(red.reduced(1j * w)).ravel()))
        assert grid_err <= red.error_hinf * (1 + 1e-6)  # a grid never exceeds the H∞ norm


def test_gramian_of_an_unstable_realization_is_an_error_not_a_warning():
    from robustctl.errors import SolverError
    from robustctl.reduction.gramians import _lyap_factor

    with pytest.raises(SolverError, match=r"not stable.*unstable: 1 pole"):
        _lyap_factor(np.array([[1e-3, 0.0], [0.0, -1.0]]), np.ones((2, 1)), "T")
    with pytest.raises(SolverError, match="marginal"):
        _lyap_factor(np.array([[0.0, 1.0], [0.0, -1.0]]), np.ones((2, 1)), "T")


# -- singular perturbation (match="dc") and the absolute stability boundary alpha ----------------
def _reciprocal(sys: ct.StateSpace) -> ct.StateSpace:
    """G(1/s): (A⁻¹, A⁻¹B, −CA⁻¹, D − CA⁻¹B); it has the same Hankel singular values."""
    A, B, C, D = (np.asarray(x) for x in (sys.A, sys.B, sys.C, sys.D))
    Ai = np.linalg.inv(A)
    return ct.ss(Ai, Ai @ B, -C @ Ai, D - C @ Ai @ B)


@pytest.mark.parametrize("seed, n, k", [(1, 6, 2), (2, 8, 3), (3, 5, 4)])
def test_singular_perturbation_matches_dc_and_keeps_the_bound(seed, n, k):
    G = random_stable(np.random.default_rng(seed), n, 2, 3)
    spa = balanced_truncation(G, k, match="dc")
    bt = balanced_truncation(G, k)
    assert spa.method == "singular_perturbation" and spa.order == k
    np.testing.assert_allclose(ct.dcgain(spa.reduced), ct.dcgain(G), rtol=1e-9, atol=1e-12)
    assert np.all(ct.poles(spa.reduced).real < 0)
    np.testing.assert_array_equal(spa.hsv, bt.hsv)
    assert spa.error_upper_bound == bt.error_upper_bound
    sigma1 = spa.hsv[0]
    assert spa.error_hinf <= spa.error_upper_bound * (1 + RTOL_BOUND) + ATOL_BOUND * sigma1
    assert spa.error_hinf >= spa.error_lower_bound * (1 - RTOL_BOUND) - ATOL_BOUND * sigma1


@pytest.mark.parametrize("seed", [4, 5])
def test_singular_perturbation_is_truncation_of_the_reciprocal_system(seed):
    # Liu & Anderson (1989): residualising the balanced G is truncating the balanced G(1/s) and
    # mapping back, a second route to the same reduced model
    G = random_stable(np.random.default_rng(seed), 6, 2, 2)
    spa = balanced_truncation(G, 3, match="dc", measure=False)
    via = _reciprocal(balanced_truncation(_reciprocal(G), 3, measure=False).reduced)
    np.testing.assert_allclose(
        spa.reduced(1j * OMEGA, squeeze=False), via(1j * OMEGA, squeeze=False), rtol=1e-8
    )


def test_absolute_alpha_boundary_keeps_the_slow_modes():
    # poles −0.5 and −0.55 are on the kept side of alpha = −0.6, the rest is reduced
    G = ct.ss(ct.zpk([], [-0.5, -0.55, -2.0, -3.0, -10.0], 30.0))
    assert np.isinf(hankel_singular_values(G, alpha=-0.6)).sum() == 2
    red = balanced_truncation(G, 3, alpha=-0.6)
    assert red.n_unstable == 2 and red.order == 3
    poles = np.sort(ct.poles(red.reduced).real)
    np.testing.assert_allclose(poles[-2:], [-0.55, -0.5], rtol=1e-9)
    # the relative form reaches the same split only through max(1, |p|): offset = 0.3 keeps
    # −0.5 stable (−0.5 < −0.3), so it differs; both together are refused
    assert hankel_norm_approx(G, 2, offset=0.3, measure=False).n_unstable == 0
    assert hankel_norm_approx(G, 3, alpha=-0.6, measure=False).n_unstable == 2


def test_bad_boundary_and_match_are_refused():
    from robustctl.errors import InvalidOptionError

    G = ct.ss(ct.zpk([], [-1.0, -2.0, -3.0], 6.0))
    with pytest.raises(InvalidOptionError, match="not both"):
        balanced_truncation(G, 1, offset=1e-3, alpha=-0.5)
    with pytest.raises(DimensionError, match="alpha must be finite and <= 0"):
        hankel_singular_values(G, alpha=0.5)
    with pytest.raises(InvalidOptionError, match="match must be 'infinity'"):
        balanced_truncation(G, 1, match="DC")
