"""D-K iteration on the SCARA joint-1 robust problem (thesis §4.6.3), checked by brute force."""

from __future__ import annotations

import numpy as np
import pytest

from robustctl.dk import musyn
from robustctl.lft import lft_lower
from robustctl.mu import mussv
from robustctl_plants.bosch_scara.problems import robust_hinf_design, robust_problem

OMEGA = np.logspace(-2, 4, 24)


@pytest.fixture(scope="module")
def scara():
    prob = robust_problem(1)
    res = musyn(prob.P, prob.blocks, prob.nmeas, prob.ncon, omega=OMEGA, max_iter=2, method="dk",
                verbose=False)
    return prob, res


def rp_lower_by_vertices(M: np.ndarray, points: int = 9) -> float:
    """A lower bound of μ_RP for Δ = diag(δ_J, δ_F real, Δ_p full) at one frequency.

    Main-loop theorem (Packard & Doyle 1993, Thm. 3.8): μ_Δe(M) ≥ β as soon as some real δ with
    |δ_i| ≤ 1/β gives σ̄(F_u(M, diag(δ))) ≥ β. The δ box is gridded (vertices included) and the
    largest such β found by bisection: a bound that owes nothing to the μ solver.
    """
    M11, M12, M21, M22 = M[:2, :2], M[:2, 2:], M[2:, :2], M[2:, 2:]
    g = np.linspace(-1.0, 1.0, points)
    d1, d2 = (a.ravel() for a in np.meshgrid(g, g))

    def worst_gain(beta: float) -> float:
        D = np.zeros((d1.size, 2, 2))
        D[:, 0, 0], D[:, 1, 1] = d1 / beta, d2 / beta
        X = np.eye(2) - M11[None] @ D
        if np.min(np.abs(np.linalg.det(X))) < 1e-12:
            return np.inf  # a real δ in the box destabilises: RS fails at this β
        F = M22[None] + M21[None] @ D @ np.linalg.solve(
            X, np.broadcast_to(M12, (d1.size, *M12.shape))
        )
        return float(np.max(np.linalg.svd(F, compute_uv=False)[:, 0]))

    lo, hi = 1e-6, 1e3
    for _ in range(45):
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if worst_gain(mid) >= mid else (lo, mid)
    return lo


def test_mu_controller_beats_the_hinf_controller(scara):
    prob, res = scara
    hinf = robust_hinf_design()
    rp_blocks = prob.blocks.with_performance(*prob.perf_shape)
    hinf_rp = mussv(lft_lower(prob.P, hinf.K), rp_blocks, OMEGA).peak_upper
    assert res.iterations[0].peak_mu_upper == pytest.approx(hinf_rp, rel=1e-2)
    # acceptance: the D-K controller's peak mixed-μ upper bound is strictly below the H∞ one's
    assert res.best.peak_mu_upper < 0.8 * hinf_rp
    assert res.best.index > 0


def test_every_iterate_is_stable_and_its_mu_is_confirmed_by_brute_force(scara):
    prob, res = scara
    for it in res.iterations:
        N = lft_lower(prob.P, it.K)
        assert it.stable and np.max(np.linalg.eigvals(N.A).real) < 0
        assert np.all(it.mu_lower <= it.mu_upper * (1 + 1e-9))
        R = np.moveaxis(N(1j * OMEGA), -1, 0)
        brute = np.array([rp_lower_by_vertices(R[k]) for k in range(0, OMEGA.size, 2)])
        upper = it.mu_upper[::2]
        # brute force is a valid lower bound: never above the reported upper bound (bisection
        # resolution 1e-6); and the reported upper bound is tight: within 1 % of it
        assert np.all(brute <= upper * (1 + 1e-6))
        assert np.all(brute >= 0.99 * upper)


def test_returned_analysis_is_of_the_final_closed_loop(scara):
    _, res = scara
    a = res.analysis
    assert np.all(a.rp.lower <= a.rp.upper * (1 + 1e-9))
    assert np.all(a.rs.lower <= a.rs.upper * (1 + 1e-9))
    assert a.rp.peak_upper == pytest.approx(res.best.peak_mu_upper, rel=1e-6)
    text = res.summary()
    assert "Iteration Summary" in text and f"{res.best.peak_mu_upper:.5g}" in text
