"""augw / mixsyn / performance_weight: textbook example, python-control cross-checks, errors."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl.errors import AssumptionError, DimensionError
from robustctl.hinf import augw, hinfsyn, mixsyn, performance_weight
from robustctl.metrics import loop_metrics

s = ct.tf("s")
G211 = 200 / ((10 * s + 1) * (0.05 * s + 1) ** 2)
WP1 = performance_weight(1.5, 10.0, 1e-4)


@pytest.fixture(scope="module")
def example_2_11():
    res = mixsyn(G211, WP1, 1.0)
    return res, loop_metrics(G211, res.K)


def test_example_2_11_published_values(example_2_11):
    # Skogestad & Postlethwaite, Multivariable Feedback Control (2nd ed.), Example 2.11:
    # γ = 1.37, ‖S‖∞ = 1.30, ‖T‖∞ = 1.0, GM = 8.04, PM = 71.2°, ωc = 7.22 rad/s
    res, m = example_2_11
    assert round(res.gamma, 2) == 1.37
    assert round(m.ms, 2) == 1.30
    assert round(m.mt, 1) == 1.0
    assert round(m.pm, 1) == 71.2
    assert round(m.wc, 2) == 7.22
    assert m.stable and res.stable


def test_example_2_11_gain_margin_within_book_tolerance(example_2_11):
    # GM falls steeply with γ near the optimum (about -70 per unit γ): at γ_opt it is 8.053. The
    # book's MATLAB run bisected γ to an absolute tolerance of 1e-3 (S&P Table 2.3, tol = 0.001),
    # so its controller lies in [γ_opt, γ_opt + 1e-3]; the printed 8.04 must lie in that range.
    res, m = example_2_11
    assert round(m.gm, 2) == 8.05
    worst = mixsyn(G211, WP1, 1.0, gamma_range=(res.gamma + 1e-3,) * 2)
    gm_worst = loop_metrics(G211, worst.K).gm
    assert gm_worst < 8.04 < m.gm


@pytest.mark.filterwarnings("ignore:connect\\(\\) is deprecated:FutureWarning")  # control.augw
def test_example_2_11_same_controller_as_python_control(example_2_11):
    res, _ = example_2_11
    K, _, (gam, _) = ct.mixsyn(G211, WP1, ct.tf(1, 1))
    assert res.gamma == pytest.approx(gam, rel=1e-3)
    # both are central controllers at γ within 1e-4 of each other. Near γ_opt one controller
    # pole runs off to infinity as γ -> γ_opt, so the controllers agree in the loop's band
    # (measured 1e-4 up to 10 rad/s, ωc = 7.2) and less above it (1e-3 at 100 rad/s)
    for w in (0.01, 1.0, 10.0):
        assert abs(res.K(1j * w) - K(1j * w)) / abs(K(1j * w)) < 1e-3


@pytest.mark.filterwarnings("ignore:connect\\(\\) is deprecated:FutureWarning")  # control.augw
@pytest.mark.parametrize("weights", [
    {"W1": WP1, "W2": 1.0},
    {"W1": WP1, "W2": ct.tf([0.1, 1], [0.01, 1]), "W3": ct.tf([1], [0.01, 1])},
    {"W2": 1.0, "W3": ct.tf([1, 2], [1, 20])},
])
def test_augw_matches_python_control_siso(weights):
    ours = augw(G211, **weights)
    W = {k: (ct.tf(v, 1) if isinstance(v, float) else v) for k, v in weights.items()}
    theirs = ct.augw(G211, W.get("W1"), W.get("W2"), W.get("W3"))
    for w in (0.01, 0.3, 5.0, 80.0):
        np.testing.assert_allclose(ours(1j * w), theirs(1j * w), rtol=1e-10, atol=1e-12)


def _mimo_plant():
    return ct.tf([[[1], [0.5]], [[0.2], [2]]], [[[1, 1], [1, 2]], [[1, 3], [1, 1]]])


@pytest.mark.filterwarnings("ignore:connect\\(\\) is deprecated:FutureWarning")  # control.augw
def test_mixsyn_mimo_matches_python_control():
    G = _mimo_plant()
    W1 = ct.ss(ct.tf([[[1 / 1.5, 2], [0]], [[0], [1 / 1.5, 2]]],
                     [[[1, 2e-3], [1]], [[1], [1, 2e-3]]]))
    W2 = ct.ss([], [], [], 0.1 * np.eye(2))
    res = mixsyn(G, W1, W2)
    _, _, (gam, _) = ct.mixsyn(ct.ss(G), W1, W2)
    assert res.gamma == pytest.approx(gam, rel=1e-3)
    assert res.stable and loop_metrics(G, res.K).stable
    assert np.isnan(loop_metrics(G, res.K).gm)  # margins are SISO-only
    # the closed loop is [W1 S; W2 K S]: check S at one frequency
    w = 2.0
    L = ct.ss(G)(1j * w) @ res.K(1j * w)
    S = np.linalg.inv(np.eye(2) + L)
    np.testing.assert_allclose(res.CL(1j * w)[:2], W1(1j * w) @ S, rtol=1e-8)


def test_integrator_plant_violates_a4_and_regularize_fixes_it():
    G = ct.tf([10], [1, 1, 0])  # integrator: unreachable from w in the S/KS set-up
    with pytest.raises(AssumptionError) as info:
        mixsyn(G, WP1, 1.0)
    assert info.value.assumption == "A4"
    text = str(info.value)
    assert "A4" in text and "P21" in text and "w = (w[0])" in text and "Remedy" in text
    res = mixsyn(G, WP1, 1.0, regularize=1e-3)
    assert "P(s + 0.001)" in res.regularization and res.stable
    assert loop_metrics(G, res.K).stable  # analysed on the true plant


def test_singular_problem_a2_named_and_regularized():
    with pytest.raises(AssumptionError) as info:
        mixsyn(G211, WP1)  # no control weight: D12 = 0
    assert info.value.assumption == "A2" and "D12" in str(info.value)
    assert "W2" in str(info.value)
    res = mixsyn(G211, WP1, regularize=1e-3)
    assert "0.001·u" in res.regularization and res.stable


def test_improper_weight_rejected_with_remedy():
    with pytest.raises(DimensionError, match=r"improper.*Remedy"):
        mixsyn(G211, WP1, 1.0, ct.tf([1, 1], [1]))


@pytest.mark.parametrize("W1", [ct.tf([1], [1, 0]), ct.tf([1], [1, -2])])
def test_unstable_weight_rejected_with_remedy(W1):
    with pytest.raises(AssumptionError, match="Remedy") as info:
        mixsyn(G211, W1, 1.0)
    assert info.value.assumption == "A1"


def test_weight_size_and_type_errors():
    with pytest.raises(DimensionError, match="at least one"):
        augw(G211)
    with pytest.raises(DimensionError, match="W2 must have 1 input"):
        augw(G211, WP1, ct.ss([], [], [], np.eye(2)))
    with pytest.raises(DimensionError, match="W1 must be"):
        augw(G211, "big")


def test_mixsyn_equals_hinfsyn_on_augw():
    P = augw(G211, WP1, 1.0)
    a, b = mixsyn(G211, WP1, 1.0), hinfsyn(P, 1, 1)
    assert a.gamma == b.gamma and a.iterations == b.iterations


def test_performance_weight_closed_forms():
    # wP1(0) = 1/A, wP1(∞) = 1/M, |wP1(jωB)| = |j/M + 1| / |j + A|
    M, wB, A = 1.5, 10.0, 1e-4
    w1 = performance_weight(M, wB, A)
    assert abs(w1(0)) == pytest.approx(1 / A)
    assert abs(w1(1e12j)) == pytest.approx(1 / M, rel=1e-9)
    assert abs(w1(1j * wB)) == pytest.approx(abs(1j / M + 1) / abs(1j + A))
    # wP2 = (s/√M + ωB)² / (s + ωB √A)²: same limits, slope -2 in between
    w2 = performance_weight(M, wB, A, n=2)
    assert abs(w2(0)) == pytest.approx(1 / A)
    assert abs(w2(1e12j)) == pytest.approx(1 / M, rel=1e-9)
    for w in (0.05, 1.0, 30.0):
        expected = abs(1j * w / np.sqrt(M) + wB) ** 2 / abs(1j * w + wB * np.sqrt(A)) ** 2
        assert abs(w2(1j * w)) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("args", [(0, 10, 1e-4), (1.5, -1, 1e-4), (1.5, 10, -1e-4),
                                  (1.5, 10, float("nan")), (1.5, 10, 1e-4, 0),
                                  (1.5, 10, 1e-4, 1.5)])
def test_performance_weight_bad_input(args):
    with pytest.raises(DimensionError):
        performance_weight(*args)


def _same(P, Q):
    for name in ("A", "B", "C", "D"):
        np.testing.assert_array_equal(getattr(P, name), getattr(Q, name), err_msg=name)


@pytest.mark.parametrize("W1", [WP1, ct.ss(WP1), ct.tf([1, 2], [1, 0.2])])
def test_siso_weight_broadcast_is_the_diagonal_weight(W1):
    # MATLAB's augw (and python-control's) use a SISO weight W on a MIMO signal as W·I
    G = _mimo_plant()
    W2 = ct.tf([0.1, 1], [0.01, 1])
    _same(augw(G, W1, W2, W1), augw(G, ct.append(W1, W1), ct.append(W2, W2), ct.append(W1, W1)))


@pytest.mark.parametrize("W2", [0.01 * np.eye(2), [[0.01, 0.0], [0.0, 0.01]], np.array([[0.01]]),
                                0.01])
def test_constant_weights_are_static_systems(W2):
    G = _mimo_plant()
    _same(augw(G, WP1, W2), augw(G, ct.append(WP1, WP1), ct.ss([], [], [], 0.01 * np.eye(2))))


def test_constant_non_square_weight():
    G = _mimo_plant()
    M = np.array([[1.0, -1.0]])  # penalise the difference of the two controls only
    P = augw(G, WP1, M)
    assert P.noutputs == 2 + 1 + 2
    np.testing.assert_array_equal(P.D[2, 2:], M[0])


@pytest.mark.filterwarnings("ignore:connect\\(\\) is deprecated:FutureWarning")  # control.augw
def test_broadcast_matches_python_control_augw():
    G = _mimo_plant()
    W3 = ct.tf([1, 2], [1, 20])
    ours = augw(G, WP1, 0.1 * np.eye(2), W3)
    theirs = ct.augw(ct.ss(G), WP1, ct.ss([], [], [], 0.1 * np.eye(2)), W3)
    for w in (0.01, 0.3, 5.0, 80.0):
        np.testing.assert_allclose(ours(1j * w), theirs(1j * w), rtol=1e-10, atol=1e-12)


def test_mixsyn_with_broadcast_weights_equals_explicit():
    G = _mimo_plant()
    a = mixsyn(G, WP1, 0.1)
    b = mixsyn(G, ct.append(WP1, WP1), ct.ss([], [], [], 0.1 * np.eye(2)))
    assert a.gamma == b.gamma and a.stable


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"W1": ct.ss([], [], [], np.ones((2, 3)))}, r"W1 must have 2 input\(s\).*2x3"),
    ({"W1": WP1, "W2": np.ones((1, 3))}, r"W2 must have 2 input\(s\).*plant's 2 inputs.*1x3"),
    ({"W1": WP1, "W3": ct.append(WP1, WP1, WP1)}, r"W3 must have 2 input\(s\).*3x3"),
    ({"W1": np.ones((2, 2, 2))}, r"W1 must be .*shape \(2, 2, 2\)"),
    ({"W1": np.array([[1.0, np.nan], [0.0, 1.0]])}, "W1 has NaN/inf"),
    ({"W1": 1j * np.eye(2)}, "W1 must be real"),
    ({"W1": [["a", "b"]]}, "W1 must be"),
    ({"W1": True}, "W1 must be"),
])
def test_broadcast_shape_errors(kwargs, match):
    with pytest.raises(DimensionError, match=match):
        augw(_mimo_plant(), **kwargs)
