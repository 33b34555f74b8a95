"""The frequency policy (robustctl.frequency): default grids and batched frequency responses."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl import mussv
from robustctl.dk.iteration import _problem
from robustctl.errors import DimensionError, InvalidOptionError
from robustctl.frequency import log_grid, response_stack, system_response
from robustctl.metrics import _grid as metrics_grid
from robustctl.plotting._style import default_omega
from robustctl.testing import random_stable

# Grid rules, written out by hand: ends in log10 ω and the number of points.


def test_whole_decades_one_decade_margin_fixed_count():
    # poles 2 and 30 rad/s: whole decades 10^0 .. 10^2, one more either side
    np.testing.assert_array_equal(
        log_grid([2.0, 30.0], margin=1, points=200, whole_decades=True), np.logspace(-1, 3, 200)
    )


def test_magnitudes_at_or_below_tiny_and_non_finite_are_ignored():
    grid = log_grid([0.0, 1e-9, np.inf, np.nan, 5.0], margin=1, points=3, whole_decades=True,
                    tiny=1e-8)
    np.testing.assert_array_equal(grid, np.logspace(-1, 2, 3))


@pytest.mark.parametrize(
    ("default", "ends"), [((1.0, 1.0), (-1, 1)), ((1.0, 10.0), (-1, 2))]
)
def test_default_magnitudes_when_none_is_left(default, ends):
    grid = log_grid([0.0], margin=1, points=7, whole_decades=True, default=default)
    np.testing.assert_array_equal(grid, np.logspace(*ends, 7))


def test_per_decade_count_without_rounding():
    # 1 .. 10 rad/s with three decades either side: 1e-3 .. 1e4, 7 decades of 200 points
    grid = log_grid([1.0, 10.0], margin=3, per_decade=200, min_points=50)
    assert grid.size == 1400
    assert grid[0] == pytest.approx(1e-3, rel=1e-14)
    assert grid[-1] == pytest.approx(1e4, rel=1e-14)
    assert log_grid([1.0], margin=0.1, per_decade=200, min_points=50).size == 50  # 0.2 decades


def test_intervals_count_one_point_more():
    # one decade margin around 1 rad/s: 2 decades, 10 intervals per decade -> 21 points
    grid = log_grid([1.0], margin=1, per_decade=10, min_points=10, count="intervals")
    np.testing.assert_allclose(grid, np.logspace(-1, 1, 21), rtol=1e-15)
    assert log_grid([1.0], margin=0.2, per_decade=10, min_points=10,
                    count="intervals").size == 11


def test_clamp_bounds_the_ends():
    grid = log_grid([1e-6, 1e9], margin=2, points=12, whole_decades=True, clamp=(-4.0, 7.0))
    np.testing.assert_array_equal(grid, np.logspace(-4, 7, 12))


@pytest.mark.parametrize(
    "kwargs",
    [{}, {"points": 10, "per_decade": 10}, {"points": 10, "count": "decades"}],
)
def test_grid_options_are_checked(kwargs):
    with pytest.raises(InvalidOptionError):
        log_grid([1.0], margin=1, **kwargs)


# The callers' default grids follow the rules their documentation states.

_G = ct.tf([60.0], [1.0, 32.0, 60.0])  # poles -2 and -30


def test_mu_default_grid_is_200_points_a_decade_beyond_the_poles():
    res = mussv(_G, [("complex", 1)], refine=False)
    np.testing.assert_array_equal(res.omega, np.logspace(-1, 3, 200))


def test_dk_default_grid_is_60_points_a_decade_beyond_the_poles():
    # poles -2, -30 and an integrator (ignored): inputs (u_Δ, w, u), outputs (y_Δ, z, y)
    A = np.diag([-2.0, -30.0, 0.0])
    P = ct.ss(A, np.ones((3, 3)), np.ones((3, 3)), np.zeros((3, 3)))
    prob = _problem(P, [("complex", 1)], 1, 1, None)
    np.testing.assert_array_equal(prob.omega, np.logspace(-1, 3, 60))


def test_metrics_grid_is_200_per_decade_three_decades_beyond_poles_and_zeros():
    G, K = ct.ss(ct.tf([1.0, 5.0], [1.0, 32.0, 60.0])), ct.ss(ct.tf([1.0], [1.0]))
    grid = metrics_grid(G, K)  # zero -5, poles -2, -30: 2e-3 .. 3e4 rad/s
    assert grid.size == int(200 * np.log10(3e4 / 2e-3))
    np.testing.assert_allclose(grid[[0, -1]], [2e-3, 3e4], rtol=1e-14)


def test_plotting_default_grid_is_400_points_two_decades_beyond_the_poles_clamped():
    np.testing.assert_array_equal(default_omega([_G]), np.logspace(-2, 4, 400))
    wide = [ct.tf([1.0], [1.0, 1e-7]), ct.tf([1.0], [1.0, 1e9])]
    np.testing.assert_array_equal(default_omega(wide), np.logspace(-4, 7, 400))
    np.testing.assert_array_equal(default_omega([ct.tf([1.0], [1.0, 0.0])]),
                                  np.logspace(-2, 3, 400))


# Response stacks

_METHODS = ["solve", "control"]


@pytest.mark.parametrize("method", _METHODS)
def test_first_order_lag_closed_form(method):
    # 1/(s + 1) at s = j: 1/(1 + j) = (1 - j)/2; rounding of a 1×1 solve is below 1e-15
    resp = system_response(ct.tf([1.0], [1.0, 1.0]), [1.0], method=method)
    assert resp.shape == (1, 1, 1)
    np.testing.assert_allclose(resp[0, 0, 0], 1 / (1 + 1j), rtol=1e-15)
    np.testing.assert_allclose(response_stack([[-1.0]], [[1.0]], [[1.0]], [[0.0]], [1.0]),
                               [[[0.5 - 0.5j]]], rtol=1e-15)


@pytest.mark.parametrize("method", _METHODS)
def test_mimo_against_python_control_frequency_response(method):
    # a well-conditioned random realization (|poles| in [0.05, 50]): both evaluations are
    # accurate to ~1e-14 relative, so 1e-10 only fails on a wrong formula or layout
    G = random_stable(np.random.default_rng(4), 7, 3, 2)
    w = np.logspace(-2, 2, 50)
    resp = system_response(G, w, method=method)
    assert resp.shape == (50, 2, 3)
    ref = np.moveaxis(G.frequency_response(w).frdata, -1, 0)
    np.testing.assert_allclose(resp, ref, rtol=1e-10, atol=1e-12)


def test_control_method_is_python_controls_evaluation_bit_for_bit():
    G = random_stable(np.random.default_rng(5), 6, 2, 2)
    w = np.logspace(-1, 1, 9)
    ref = np.moveaxis(G(1j * w, squeeze=False), -1, 0)
    assert system_response(G, w, method="control").tobytes() == ref.tobytes()


def test_control_method_takes_an_improper_transfer_function():
    w = np.array([0.0, 2.0])
    np.testing.assert_allclose(system_response(ct.tf([1.0, 1.0], [1.0]), w,
                                               method="control").ravel(), 1 + 1j * w)


@pytest.mark.parametrize("method", _METHODS)
@pytest.mark.parametrize(("dt", "T"), [(0.1, 0.1), (True, 1.0)])
def test_discrete_time_on_the_unit_circle(method, dt, T):
    # 1/(z - 0.5) at z = e^{jωT}; dt = True is an unspecified sampling time (1 s)
    G = ct.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], dt=dt)
    w = np.array([0.0, 1.0, 3.0])
    expected = 1 / (np.exp(1j * w * T) - 0.5)
    np.testing.assert_allclose(system_response(G, w, method=method).ravel(), expected,
                               rtol=1e-14)
    np.testing.assert_allclose(response_stack(G.A, G.B, G.C, G.D, w, dt=dt).ravel(), expected,
                               rtol=1e-14)


@pytest.mark.parametrize("method", _METHODS)
def test_zero_state_system_is_its_d_at_every_frequency(method):
    D = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    resp = system_response(ct.ss([], [], [], D), [0.0, 1.0, 1e3], method=method)
    assert resp.shape == (3, 2, 3)
    np.testing.assert_array_equal(resp, np.broadcast_to(D, (3, 2, 3)))
    raw = response_stack(np.zeros((0, 0)), np.zeros((0, 3)), np.zeros((2, 0)), D, [1.0, 2.0])
    raw[0, 0, 0] = 9.0  # a writable copy, not a view of D
    assert D[0, 0] == 1.0 and raw[1, 0, 0] == 1.0


def test_transfer_function_matches_its_realization():
    H = ct.tf([[[1.0], [1.0, 2.0]]], [[[1.0, 1.0], [1.0, 3.0, 2.0]]])  # 1 × 2
    w = np.logspace(-1, 1, 5)
    resp = system_response(H, w)
    assert resp.shape == (5, 1, 2)
    np.testing.assert_allclose(resp[:, 0, 0], 1 / (1j * w + 1), rtol=1e-13)
    np.testing.assert_allclose(resp[:, 0, 1], 1 / (1j * w + 1), rtol=1e-13)


@pytest.mark.parametrize(
    "omega", [[1.0, -2.0], [1.0, np.nan], [np.inf], [], [[1.0, 2.0]], "fast"]
)
def test_bad_frequencies_raise_dimension_error(omega):
    G = ct.tf([1.0], [1.0, 1.0])
    with pytest.raises(DimensionError, match="omega"):
        system_response(G, omega)
    with pytest.raises(DimensionError, match="omega"):
        response_stack([[-1.0]], [[1.0]], [[1.0]], [[0.0]], omega)


def test_bad_systems_and_methods():
    with pytest.raises(DimensionError, match="StateSpace or TransferFunction"):
        system_response(np.eye(2), [1.0])
    with pytest.raises(DimensionError, match="non-finite"):
        system_response(ct.tf([np.nan], [1.0, 1.0]), [1.0])
    with pytest.raises(InvalidOptionError, match="method"):
        system_response(ct.tf([1.0], [1.0, 1.0]), [1.0], method="horner")
