"""D-K iteration on textbook problems: every reported μ re-computed independently."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from scipy.optimize import minimize

from robustctl.dk import DKIteration, DKResult, musyn
from robustctl.dk.examples import distillation_problem
from robustctl.errors import DimensionError, SolverError
from robustctl.lft import lft_lower
from robustctl.uncertain import BlockStructure


def distillation_plant() -> ct.StateSpace:
    return distillation_problem().P


def exact_mu(N: ct.StateSpace, omega: np.ndarray, groups: int) -> np.ndarray:
    """μ of N for Δ = diag(δ_1, …, δ_g, Δ_p) (complex, ≤ 3 blocks: the D-scaled bound is exact,
    Packard & Doyle 1993), by direct minimisation of σ̄(D N D⁻¹) over log d."""
    out = np.empty(omega.size)
    x = np.zeros(groups)
    for k, w in enumerate(omega):
        M = np.asarray(N(1j * w))

        def f(x, M=M):
            d = np.ones(M.shape[0])
            d[:groups] = np.exp(x)
            e = np.ones(M.shape[1])
            e[:groups] = np.exp(-x)
            return np.linalg.norm(d[:, None] * M * e[None, :], 2)

        opt = minimize(f, x, method="Nelder-Mead", options={"xatol": 1e-8, "fatol": 1e-12})
        x, out[k] = opt.x, opt.fun
    return out


OMEGA = np.logspace(-3, 2, 36)


@pytest.fixture(scope="module")
def dv_result() -> DKResult:
    return musyn(
        distillation_plant(),
        [("complex", 1), ("complex", 1)],
        2,
        2,
        omega=OMEGA,
        max_iter=4,
        verbose=False,
    )


def test_distillation_dk_improves_on_hinf_and_reports_true_mu(dv_result):
    # complex blocks only: the default method is complex D-K, whose numbers the tests below pin
    assert dv_result.method == "dk" and all(not it.gscale_orders for it in dv_result.iterations)
    its = dv_result.iterations
    assert its[0].index == 0 and its[0].dscale_order == 0 and its[0].controller_order == 6
    # S&P Table 8.2, iteration 1 (the unscaled H∞ design): γ = 1.1823, peak μ 1.1818 (their grid)
    assert its[0].gamma == pytest.approx(1.1823, rel=0.01)
    assert its[0].peak_mu_upper == pytest.approx(1.1818, rel=0.01)
    best = dv_result.best
    assert best.K is dv_result.K
    assert best.peak_mu_upper == min(it.peak_mu_upper for it in its if it.stable)
    # D-K lowers the RP peak clearly (S&P reach 0.974 after more iterations and a finer grid)
    assert best.peak_mu_upper < 0.9 * its[0].peak_mu_upper
    P = distillation_plant()
    for it in its:
        N = lft_lower(P, it.K)
        assert np.max(np.linalg.eigvals(N.A).real) < 0
        exact = exact_mu(N, OMEGA, 2)
        # three complex blocks: the D-scaled upper bound is μ itself; both bounds bracket it
        np.testing.assert_allclose(it.mu_upper, exact, rtol=2e-3)
        assert np.all(it.mu_lower <= exact * (1 + 2e-3))
        # the reported peak is refined between grid points: never below the grid's maximum
        assert it.peak_mu_upper >= np.max(exact) * (1 - 2e-3)
        assert it.peak_mu_lower <= it.peak_mu_upper * (1 + 1e-12)  # equal when the gap closes
        assert it.controller_order == it.K.nstates == P.nstates + it.dscale_order


# 61 log-spaced points on [1e-3, 1e3] rad/s: the grid of S&P's D-K script (2nd ed., Table 8.3)
BOOK_OMEGA = np.logspace(-3, 3, 61)


@pytest.fixture(scope="module")
def dv_book() -> DKResult:
    return musyn(distillation_problem(), omega=BOOK_OMEGA, max_iter=3, verbose=False)


def test_distillation_reaches_the_book_within_three_iterations(dv_book):
    # S&P 2nd ed. §8.12.4, Table 8.2 (4th-order D-scale fits): peak μ 1.1818 (H∞ start),
    # 1.0238 after the first D-K step, 1.0190 after the second (their grid, their fits)
    its = dv_book.iterations
    assert its[0].peak_mu_upper == pytest.approx(1.1818, rel=0.01)
    assert len(its) <= 4 and dv_book.best.peak_mu_upper <= 1.03
    assert dv_book.best.peak_mu_upper == min(it.peak_mu_upper for it in its if it.stable)
    assert dv_book.stop_reason == "max_iter" and len(its) == 4
    orders = [it.controller_order for it in its]
    assert orders == sorted(orders), f"controller orders swing: {orders}"
    assert all(max(it.dscale_orders) <= 5 for it in its[1:])  # the default cap, as MATLAB
    P = distillation_plant()
    for it in its:
        assert np.max(np.linalg.eigvals(lft_lower(P, it.K).A).real) < 0
        assert np.all(it.mu_lower <= it.mu_upper * (1 + 1e-9))
    # the grid peak of the best loop, re-computed by direct D minimisation (exact for 3 blocks)
    exact = exact_mu(lft_lower(P, dv_book.K), BOOK_OMEGA, 2)
    assert np.max(exact) <= 1.03 and np.max(exact) <= dv_book.best.peak_mu_upper * (1 + 2e-3)


def test_worse_iterate_keeps_the_best_d_scales_and_says_so():
    # first-order fits on this grid lose 20 % at the peak (fit excess 0.22, then 0.18): the
    # second step is worse than the first, and fixed orders leave nothing to refit
    res = musyn(
        distillation_problem(), omega=OMEGA, max_iter=4, fit_order=1, verbose=False
    )
    last = res.iterations[-1]
    assert res.stop_reason == "no improvement"
    assert last.peak_mu_upper > res.best.peak_mu_upper and "kept" in last.note
    assert last.start_index == res.best_index
    assert all(it.fit_excess > 0.1 for it in res.iterations[1:])
    assert res.best.peak_mu_upper <= res.iterations[0].peak_mu_upper
    assert res.best.peak_mu_upper == min(it.peak_mu_upper for it in res.iterations if it.stable)
    assert "kept" in res.summary()


def test_failed_k_steps_stop_with_fit_failed(monkeypatch):
    import robustctl.dk.iteration as iteration

    real, calls = iteration.hinfsyn, []

    def only_the_first(P, *args, **kw):
        # the initial (unscaled) H∞ design succeeds, every K step on a scaled plant fails
        calls.append(P.nstates)
        if len(calls) > 1:
            raise SolverError("SB10AD: stand-in failure")
        return real(P, *args, **kw)

    monkeypatch.setattr(iteration, "hinfsyn", only_the_first)
    res = musyn(distillation_problem(), omega=OMEGA[::3], max_iter=3, verbose=False)
    assert res.stop_reason == "fit failed" and "stand-in failure" in res.stop_detail
    assert len(res.iterations) == 1 and res.best_index == 0
    # automatic orders, then capped at 1, then constant scalings: at most three attempts
    assert 2 <= len(calls) - 1 <= 3


def test_every_step_starts_from_the_best_iterate(dv_result):
    its = dv_result.iterations
    for it in its[1:]:
        assert it.start_index < it.index
        assert it.start_index == min(
            range(it.index), key=lambda j: (its[j].peak_mu_upper, j)
        )


def test_summary_table_lists_every_iterate(dv_result):
    text = dv_result.summary()
    lines = text.splitlines()
    assert lines[0] == "Iteration Summary"
    row = next(line for line in lines if line.startswith("Peak mu-Value (upper)"))
    assert len(row.split()) - 3 == len(dv_result.iterations)
    assert f"{dv_result.best.peak_mu_upper:.5g}" in text
    assert isinstance(dv_result.iterations[1], DKIteration)


def test_analysis_is_of_the_returned_controller(dv_result):
    rp = dv_result.analysis.rp
    np.testing.assert_allclose(rp.upper, dv_result.best.mu_upper, rtol=1e-6)


def test_fixed_order_and_target_stop():
    res = musyn(
        distillation_plant(),
        distillation_problem().blocks,
        2,
        2,
        omega=OMEGA,
        max_iter=3,
        fit_order=2,
        target=1.1,
        verbose=False,
    )
    # two order-2 scalings, each on one output and one input channel of P: 8 states
    assert all(it.dscale_order == 8 for it in res.iterations[1:])
    assert res.stop_reason == "target" and res.best.peak_mu_upper <= 1.1


def test_progress_lines_on_stderr(capsys):
    musyn(
        distillation_plant(),
        [("complex", 1), ("complex", 1)],
        2,
        2,
        omega=OMEGA[::3],
        max_iter=1,
        fit_order=1,
        verbose=True,
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and err[0].startswith("robustctl.dk: iteration 0/1: ")
    assert "peak μ upper" in err[1]


def test_bad_channel_counts_raise():
    P = distillation_plant()
    with pytest.raises(DimensionError, match="blocks"):
        musyn(P, BlockStructure([("full", 5, 5)]), 2, 2, verbose=False)
    with pytest.raises(DimensionError, match="max_iter"):
        musyn(P, [("complex", 1), ("complex", 1)], 2, 2, max_iter=-1, verbose=False)
    with pytest.raises(DimensionError, match="fit_order"):
        musyn(P, [("complex", 1), ("complex", 1)], 2, 2, fit_order=1.5, verbose=False)
    with pytest.raises(DimensionError, match="omega"):
        musyn(
            P,
            [("complex", 1), ("complex", 1)],
            2,
            2,
            omega=[1.0, 0.5, 2.0, 3.0, 4.0],
            verbose=False,
        )


def siso_plant() -> ct.StateSpace:
    """G = 1/(s + 1), input uncertainty weight 0.5, z = 0.5 (G (u + u_Δ) + w), y = −z/0.5."""
    return ct.ss(
        [[-1.0]],
        [[1.0, 0.0, 1.0]],
        [[0.0], [0.5], [-1.0]],
        [[0.0, 0.0, 0.5], [0.0, 0.5, 0.0], [0.0, -1.0, 0.0]],
    )


def siso_rp_mu(K: ct.StateSpace, omega: np.ndarray) -> np.ndarray:
    """Closed form of SISO robust performance with input uncertainty: μ = |w_I T| + |w_P S|
    (Skogestad & Postlethwaite Eq. 8.126), here w_I = w_P = 0.5 and loop gain L = K G."""
    L = np.asarray((K * ct.tf(1, [1, 1]))(1j * omega)).ravel()
    S = 1 / (1 + L)
    return 0.5 * np.abs(L * S) + 0.5 * np.abs(S)


@pytest.mark.parametrize("kind", ["complex", "real"])
def test_siso_mu_matches_closed_form(kind):
    omega = np.logspace(-2, 2, 25)
    res = musyn(siso_plant(), [(kind, 1)], 1, 1, omega=omega, max_iter=2, method="dk",
                verbose=False)
    for it in res.iterations:
        exact = siso_rp_mu(it.K, omega)
        if kind == "complex":
            np.testing.assert_allclose(it.mu_upper, exact, rtol=1e-3)
        else:
            # a real δ: mixed μ can only be smaller than the complex closed form, whose D-scales
            # the synthesis step used (complex D-K)
            assert np.all(it.mu_upper <= exact * (1 + 1e-3))
            assert it.peak_mu_complex == pytest.approx(np.max(exact), rel=1e-2)
        assert np.all(it.mu_lower <= it.mu_upper * (1 + 1e-9))
    assert res.best.peak_mu_upper <= res.iterations[0].peak_mu_upper


def test_repeated_scalar_block_is_scaled_channel_by_channel():
    # δ I_2 (the same complex δ on both inputs): its 2 × 2 D-scale is fitted by its diagonal
    res = musyn(
        distillation_plant(),
        [("repeated", 2)],
        2,
        2,
        omega=OMEGA[::2],
        max_iter=1,
        fit_order=1,
        verbose=False,
    )
    step = res.iterations[1]
    assert step.dscale_orders == (1, 1) and step.dscale_order == 4
    assert np.all(step.mu_lower <= step.mu_upper * (1 + 1e-9))
    assert res.best.peak_mu_upper <= res.iterations[0].peak_mu_upper
