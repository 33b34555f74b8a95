"""D-scale fitting: magnitude fits by stable minimum-phase transfer functions, order selection."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from scipy.optimize import minimize

from robustctl.dk.fit import fit_magnitude
from robustctl.dk.scaling import (
    augmented_scalings,
    channel_groups,
    fit_dscales,
    fit_excess,
    scaled_bound,
)
from robustctl.errors import DimensionError
from robustctl.uncertain import BlockStructure

W = np.logspace(-3, 3, 90)

# exactly rational magnitudes (stable and unstable / non-minimum-phase factors: only |.| matters)
RATIONAL = [
    (ct.tf([3, 63, 60], [1, 5.2, 1]), 2),
    (ct.tf([1, 0.1], [1, 10]), 1),
    (ct.tf([0.1, 1, 100], [1, 2, 1]), 2),  # lightly damped zeros: SB10YD alone is 11 % off here
    (ct.tf([1, 3, 3, 1], [1, 30, 300, 1000]), 3),
    (ct.tf([1, -2], [1, 0.5]), 1),  # RHP zero: the fit is its minimum-phase mirror
]


def _is_stable_minphase(fit) -> bool:
    return bool(np.all(fit.poles().real < 0) and np.all(fit.zeros().real < 0))


@pytest.mark.parametrize(("g", "order"), RATIONAL)
def test_exact_rational_magnitude_is_reproduced(g, order):
    mag = np.abs(g(1j * W)).ravel()
    fit = fit_magnitude(W, mag, order)
    assert fit.order == order
    # a data set of the fitted order is matched to rounding (1e-8 in log magnitude, i.e. 1e-6 %)
    assert fit.log_error < 1e-8
    assert _is_stable_minphase(fit)
    # the realised systems agree with the factor form, and 1/d is the exact inverse
    d, dinv = fit.system(), fit.inverse()
    np.testing.assert_allclose(np.abs(d(1j * W)).ravel(), mag, rtol=1e-8)
    np.testing.assert_allclose((d(1j * W) * dinv(1j * W)).ravel(), 1.0, rtol=1e-10)
    assert np.all(np.linalg.eigvals(d.A).real < 0) and np.all(np.linalg.eigvals(dinv.A).real < 0)


def test_lower_order_fit_is_the_weighted_best_constant_at_order_zero():
    mag = np.abs(ct.tf([1, 0.1], [1, 10])(1j * W)).ravel()
    fit = fit_magnitude(W, mag, 0)
    # order 0: geometric mean of the data (least squares in log magnitude)
    assert fit.gain == pytest.approx(np.exp(np.mean(np.log(mag))), rel=1e-12)
    assert fit.log_error == pytest.approx(np.max(np.abs(np.log(mag / fit.gain))), rel=1e-12)


def test_noisy_magnitude_fit_is_stable_minphase_and_close():
    rng = np.random.default_rng(7)
    g = ct.tf([2, 1], [1, 40]) * ct.tf([1, 0.4, 4], [1, 3, 9])
    mag = np.abs(g(1j * W)).ravel() * np.exp(0.02 * rng.standard_normal(W.size))
    fit = fit_magnitude(W, mag, 3)
    assert _is_stable_minphase(fit)
    # 2 % log-normal noise: the fit stays within 4 noise standard deviations of the data
    assert fit.log_error < 0.08


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"omega": -W}, "omega"),
        ({"magnitude": np.zeros_like(W)}, "magnitude"),
        ({"order": 60}, "order"),
        ({"weights": -np.ones_like(W)}, "weights"),
    ],
)
def test_bad_input_raises(kwargs, match):
    args = {"omega": W, "magnitude": np.ones_like(W), "order": 1, **kwargs}
    with pytest.raises(DimensionError, match=match):
        fit_magnitude(args["omega"], args["magnitude"], args["order"], weights=args.get("weights"))


def _pointwise_dscales(M: np.ndarray, blocks: BlockStructure) -> tuple[np.ndarray, np.ndarray]:
    """Optimal diagonal D at each frequency by direct minimisation over log d (convex problem)."""
    n = len(channel_groups(blocks))
    mags, bound = np.empty((n, M.shape[0])), np.empty(M.shape[0])
    x = np.zeros(n)
    for k in range(M.shape[0]):

        def f(x, k=k):
            return np.log(scaled_bound(M[k : k + 1], blocks, np.exp(x)[:, None])[0])

        x = minimize(
            f, x, method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-12, "maxiter": 4000}
        ).x
        mags[:, k], bound[k] = np.exp(x), np.exp(f(x))
    return mags, bound


def _closed_loop_like(blocks: BlockStructure) -> np.ndarray:
    """Frequency response of a fixed stable system with the M shape of ``blocks``."""
    rng = np.random.default_rng(3)
    p, m = blocks.m_shape
    A = np.diag([-0.1, -1.0, -5.0, -30.0])
    sys = ct.ss(
        A,
        rng.standard_normal((4, m)),
        rng.standard_normal((p, 4)),
        0.1 * rng.standard_normal((p, m)),
    )
    return np.moveaxis(sys(1j * np.logspace(-2, 2, 40)), -1, 0)


def test_automatic_order_reaches_tolerance_and_fixed_order_is_honoured():
    blocks = BlockStructure([("complex", 1), ("full", 2, 1), ("full", 1, 2)])
    omega = np.logspace(-2, 2, 40)
    M = _closed_loop_like(blocks)
    mags, mu = _pointwise_dscales(M, blocks)
    auto = fit_dscales(omega, M, blocks, mags, mu, tol=0.02, max_order=4)
    assert auto.excess <= 0.02
    # the reported bound is the scaled σ̄ with the fitted (not the point-wise) scalings
    fitted = np.array([f.magnitude(omega) for f in auto.fits])
    np.testing.assert_allclose(auto.bound, scaled_bound(M, blocks, fitted), rtol=1e-12)
    assert np.all(auto.bound >= mu * (1 - 1e-6))  # point-wise optimum is a lower envelope
    assert all(_is_stable_minphase(f) for f in auto.fits)
    fixed = fit_dscales(omega, M, blocks, mags, mu, order=(1, 0))
    assert fixed.orders == (1, 0)
    # scalar block once on each side, full 2×1 block on 1 row + 2 columns
    assert fixed.total_order == 1 * 2 + 0


def test_fit_excess_weights_the_peak_and_penalises_rising_above_it():
    mu = np.array([0.2, 0.5, 1.0, 0.5, 0.2])
    # a uniform 5 % loss counts in full at the peak
    assert fit_excess(mu + 0.05, mu) == pytest.approx(0.05, rel=1e-12)
    # the same loss only where μ is at 20 % of its peak: weight 0.2^4, and it stays below the peak
    far = mu + np.array([0.05, 0, 0, 0, 0])
    assert fit_excess(far, mu) == pytest.approx(0.05 * 0.2**4, rel=1e-12)
    # a loss there that lifts the bound 10 % above the peak counts in full
    lifted = mu + np.array([0.9, 0, 0, 0, 0])
    assert fit_excess(lifted, mu) == pytest.approx(0.1, rel=1e-12)
    # peak-relative: scaling both curves changes nothing
    assert fit_excess(3 * lifted, 3 * mu) == pytest.approx(0.1, rel=1e-12)


def test_automatic_orders_start_from_the_given_ones():
    blocks = BlockStructure([("complex", 1), ("full", 2, 1), ("full", 1, 2)])
    omega = np.logspace(-2, 2, 40)
    M = _closed_loop_like(blocks)
    mags, mu = _pointwise_dscales(M, blocks)
    # a loose tolerance is met by constant scalings, but the search never lowers the start
    loose = fit_dscales(omega, M, blocks, mags, mu, tol=10.0, start=(2, 1))
    assert loose.orders == (2, 1)
    capped = fit_dscales(omega, M, blocks, mags, mu, tol=0.0, start=(2, 1), max_order=3)
    assert all(2 <= o <= 3 for o in capped.orders[:1]) and 1 <= capped.orders[1] <= 3
    assert capped.excess <= loose.excess


def test_augmented_scalings_realise_the_scaled_plant():
    blocks = BlockStructure([("complex", 2), ("full", 1, 2)])
    omega = np.logspace(-2, 2, 40)
    M = _closed_loop_like(blocks)
    mags, mu = _pointwise_dscales(M, blocks)
    sf = fit_dscales(omega, M, blocks, mags, mu, order=2)
    DL, DRinv = augmented_scalings(sf, blocks, n_meas=1, n_con=1)
    assert DL.noutputs == blocks.m_shape[0] + 1 and DRinv.ninputs == blocks.m_shape[1] + 1
    assert DL.nstates + DRinv.nstates == sf.total_order
    s = 1j * omega[7]
    dl, dr = np.diag(DL(s))[:-1], np.diag(DRinv(s))[:-1]
    g = [f.system()(s) for f in sf.fits]
    # repeated complex scalar δI_2: two channel groups, each scaled on its row and its column
    # (M is 4×3: the 1×2 performance block has 2 rows of M and 1 column, both unscaled)
    np.testing.assert_allclose(dl, [g[0], g[1], 1.0, 1.0], rtol=1e-12)
    np.testing.assert_allclose(dr, [1 / g[0], 1 / g[1], 1.0], rtol=1e-12)


def test_roots_stay_in_the_band_and_damped():
    # data with a near-integrator (pole at 1e-4 rad/s) and a light resonance (ζ = 0.01 at 5 rad/s)
    g = ct.tf([1, 1], [1, 1e-4]) * ct.tf([1, 2, 25], [1, 0.1, 25])
    mag = np.abs(g(1j * W)).ravel()
    fit = fit_magnitude(W, mag, 3, band=(1e-2, 1e2))
    roots = np.concatenate([fit.poles(), fit.zeros()])
    assert _is_stable_minphase(fit)
    assert np.all(np.abs(roots) >= 1e-2 * (1 - 1e-9)) and np.all(np.abs(roots) <= 1e2 * (1 + 1e-9))
    cplx = roots[roots.imag != 0]
    assert np.all(-cplx.real / np.abs(cplx) >= 0.05 - 1e-9)
    with pytest.raises(DimensionError, match="band"):
        fit_magnitude(W, mag, 1, band=(1.0, 0.5))
