"""loopsyn: the shaped plant is the target, the loop is stable, and the loop follows the target.

Independent checks: ``G · W`` equals ``Gd`` on a frequency grid (exact shaping), the negative-
feedback closed loop's poles, and the Glover–McFarlane property (Skogestad & Postlethwaite
2005, §9.4.2, an approximation, hence the 2γ allowance) that at low frequency (|Gd| ≥ 10) the
loop gain stays within about a factor γ of the target's, and at high frequency (|Gd| ≤ 0.1) it
is not raised by more than that (the controller's roll-off may lower it further).
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

import robustctl as rc
from robustctl.errors import AssumptionError, DimensionError, SolverError

OMEGA = np.logspace(-3, 3, 121)


def _mag(sys):
    return np.abs(ct.ss(sys)(1j * OMEGA, squeeze=True))


def test_shaped_plant_is_the_target_and_the_loop_follows_it():
    G = ct.tf([4.0], [1.0, 0.8, 4.0])  # a lightly damped resonance, minimum phase
    Gd = ct.tf([2.0], [1.0, 0.0]) * ct.tf([1.0], [0.02, 1.0]) ** 2  # 2/s, roll-off at 50 rad/s
    r = rc.loopsyn(G, Gd)
    np.testing.assert_allclose(_mag(G * r.W), _mag(Gd), rtol=1e-8)
    assert np.all(ct.poles(ct.feedback(G * r.K, 1)).real < 0)
    assert r.gamma >= r.ncf.gamma_min * (1 - 1e-9) and r.gamma < 3
    ratio, target = _mag(G * r.K) / _mag(Gd), _mag(Gd)
    low, high = target >= 10, target <= 0.1
    assert np.all(ratio[low] <= 2 * r.gamma) and np.all(ratio[low] >= 1 / (2 * r.gamma))
    assert np.all(ratio[high] <= 2 * r.gamma)  # the controller's own roll-off may add to it
    assert str(r).startswith("loopsyn: γ = ")


def test_what_cannot_be_shaped_exactly_is_refused():
    with pytest.raises(AssumptionError, match="improper"):
        rc.loopsyn(ct.tf([1.0], [1.0, 1.0, 1.0]), ct.tf([1.0], [1.0, 0.0]))
    with pytest.raises(AssumptionError, match="right half-plane"):
        rc.loopsyn(ct.tf([-1.0, 1.0], [1.0, 2.0, 1.0]), ct.tf([1.0], [1.0, 0.0, 0.0]))
    with pytest.raises(DimensionError, match="square"):
        rc.loopsyn(ct.tf([[[1.0]], [[1.0]]], [[[1.0, 1.0]], [[1.0, 2.0]]]),
                   ct.tf([1.0], [1.0, 0.0]))
    with pytest.raises(DimensionError, match="SISO target"):
        rc.loopsyn(ct.tf([1.0], [1.0, 1.0]), ct.tf([[[1.0], [0.0]], [[0.0], [1.0]]],
                                                   [[[1.0], [1.0]], [[1.0], [1.0]]]))
    with pytest.raises(DimensionError, match="fit_tol"):
        rc.loopsyn(ct.tf([1.0], [1.0, 1.0]), ct.tf([1.0], [1.0, 0.0]), fit_tol=0.0)


def _sigma(sys, omega):
    return np.linalg.svd(np.moveaxis(ct.ss(sys)(1j * omega), 2, 0), compute_uv=False)


# a coupled 2×2 plant with different time constants (minimum phase: its transmission zeros
# are in the left half-plane) and the target 2/s rolling off at 100 rad/s
G2 = ct.tf([[[1.0], [0.5]], [[0.3], [2.0]]], [[[1.0, 1.0], [1.0, 2.0]], [[1.0, 4.0], [1.0, 3.0]]])
GD2 = ct.tf([2.0], [1.0, 0.0]) * ct.tf([1.0], [0.01, 1.0])


def test_mimo_shape_is_fitted_and_the_loop_is_stable():
    r = rc.loopsyn(G2, GD2, fit_tol=0.05)
    assert 0 < r.fit_error <= 0.05
    # the shaped plant's singular values follow |Gd| within the fit error, on a grid that is
    # not the fitting grid
    sv = _sigma(ct.ss(G2) * r.W, OMEGA) / _mag(GD2)[:, None]
    assert np.all(sv >= 1 - 0.05) and np.all(sv <= 1 + 0.05)
    # W is stable apart from Gd's integrator, kept exactly
    pw = ct.poles(r.W)
    assert np.sum(np.abs(pw) < 1e-9) == 2 and np.all(pw[np.abs(pw) >= 1e-9].real < 0)
    cl = ct.feedback(ct.ss(G2) * r.K, np.eye(2))
    assert np.max(ct.poles(cl).real) < 0
    assert r.gamma >= r.ncf.gamma_min * (1 - 1e-9) and r.gamma < 3
    # the Glover–McFarlane loop keeps its gain near the target at low frequency
    low = _mag(GD2) >= 10
    loop = _sigma(ct.ss(G2) * r.K, OMEGA)[low] / _mag(GD2)[low][:, None]
    assert np.all(loop <= 2 * r.gamma) and np.all(loop >= 1 / (2 * r.gamma))
    assert "fitted to" in str(r)


def test_a_tighter_fit_needs_no_fewer_poles_and_meets_its_tolerance():
    loose, tight = rc.loopsyn(G2, GD2, fit_tol=0.05), rc.loopsyn(G2, GD2, fit_tol=1e-3)
    assert tight.fit_error <= 1e-3 and tight.W.nstates >= loose.W.nstates


def test_mimo_plants_that_cannot_be_shaped_are_refused():
    # Skogestad & Postlethwaite 2005, Example 4.11: G = 1/(s+2)·[[s−1, 4], [4.5, 2(s−1)]] has a
    # transmission zero at s = 4
    s = ct.tf("s")
    G = ct.ss(ct.tf([[[1.0, -1.0], [4.0]], [[4.5], [2.0, -2.0]]],
                    [[[1.0, 2.0], [1.0, 2.0]], [[1.0, 2.0], [1.0, 2.0]]]))
    assert np.isclose(np.max(ct.zeros(G).real), 4.0)
    with pytest.raises(AssumptionError, match="right half-plane"):
        rc.loopsyn(G, 1 / s)
    # relative degree 2 in every loop against a first-order target: W would be improper
    G3 = ct.tf([[[1.0], [0.0]], [[0.0], [1.0]]],
               [[[1.0, 2.0, 1.0], [1.0]], [[1.0], [1.0, 3.0, 2.0]]])
    with pytest.raises(AssumptionError, match="improper"):
        rc.loopsyn(G3, 1 / s)
    with pytest.raises(SolverError, match="fit_tol"):
        rc.loopsyn(G2, GD2, fit_tol=1e-9, max_order=1)
