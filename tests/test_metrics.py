"""loop_metrics and step_metrics against closed forms and python-control."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from robustctl.errors import DimensionError
from robustctl.metrics import loop_metrics, step_metrics


def test_integrator_loop_closed_forms():
    # L = 1/s: S = s/(s+1), T = 1/(s+1); |S| = 1/√2 at ω = 1; PM = 90° at ωc = 1; no phase crossover
    m = loop_metrics(ct.tf([1], [1, 0]), ct.tf([1], [1]))
    assert m.ms == pytest.approx(1.0, rel=1e-9) and m.mt == pytest.approx(1.0, rel=1e-9)
    assert m.pm == pytest.approx(90.0, abs=1e-6) and m.wc == pytest.approx(1.0, rel=1e-9)
    assert m.bandwidth == pytest.approx(1.0, rel=1e-9)
    assert m.gm == math.inf and m.stable


@pytest.mark.parametrize("k", [2.0, 4.0, 7.0])
def test_third_order_gain_margin_closed_form(k):
    # L = k/(s+1)^3: phase -180° at ω = √3 where |L| = k/8, so GM = 8/k
    G, K = ct.tf([k], [1, 3, 3, 1]), ct.tf([1], [1])
    m = loop_metrics(G, K)
    assert m.gm == pytest.approx(8.0 / k, rel=1e-9)
    assert m.w180 == pytest.approx(math.sqrt(3.0), rel=1e-9)
    # second route: python-control's stability_margins
    _, pm, _, _, wpc, _ = ct.stability_margins(G * K)
    assert m.pm == pytest.approx(pm, rel=1e-6) and m.wc == pytest.approx(wpc, rel=1e-6)
    # ‖S‖∞ against a frequency sweep refined by a bounded scalar search around its maximum
    def neg_s(w):
        return -abs(1 / (1 + k / (1j * w + 1) ** 3))

    w = np.logspace(-2, 2, 2001)
    i = int(np.argmin([neg_s(x) for x in w]))
    peak = -minimize_scalar(neg_s, bounds=(w[i - 1], w[i + 1]), method="bounded",
                            options={"xatol": 1e-12}).fun
    assert m.ms == pytest.approx(peak, rel=1e-8)
    assert m.stable


def test_unstable_loop_detected():
    # k = 10 > 8: 1/|L(j√3)| = 0.8 < 1. The closed loop is unstable, so no margin or peak is
    # reported (nan); the phase crossover of L itself is still at ω = √3.
    m = loop_metrics(ct.tf([10.0], [1, 3, 3, 1]), ct.tf([1], [1]))
    assert not m.stable
    assert all(math.isnan(x) for x in (m.ms, m.mt, m.gm, m.pm, m.bandwidth))
    assert m.w180 == pytest.approx(math.sqrt(3.0), rel=1e-9)


def test_hidden_unstable_cancellation_detected():
    # K cancels the plant's RHP zero with an RHP pole: S looks fine, the loop is not stable
    G = ct.tf([1, -1], [1, 2])
    K = ct.tf([1], [1, -1])
    assert not loop_metrics(G, K).stable


def test_mimo_loop():
    G = ct.tf([[[1], [0.5]], [[0.2], [2]]], [[[1, 1], [1, 2]], [[1, 3], [1, 1]]])
    K = ct.ss([], [], [], 3.0 * np.eye(2))
    m = loop_metrics(G, K)
    w = np.logspace(-3, 3, 4001)
    Gw = np.moveaxis(ct.ss(G)(1j * w), 2, 0)
    S = np.linalg.inv(np.eye(2) + 3.0 * Gw)
    assert m.ms == pytest.approx(np.linalg.svd(S, compute_uv=False)[:, 0].max(), rel=1e-4)
    assert math.isnan(m.gm) and math.isnan(m.pm) and m.stable


def test_loop_metrics_size_mismatch():
    with pytest.raises(DimensionError, match="K must be"):
        loop_metrics(ct.tf([1], [1, 1]), ct.ss([], [], [], np.eye(2)))


def test_first_order_step_closed_forms():
    # y = 1 - exp(-t): rise 10-90 % = ln 9, 2 % settling = ln 50, no overshoot
    t = np.linspace(0, 10, 20001)
    m = step_metrics(ct.tf([1], [1, 1]), t=t)
    assert m.rise_time == pytest.approx(math.log(9), abs=1e-6)
    assert m.settling_time == pytest.approx(math.log(50), abs=1e-6)
    assert m.overshoot == 0.0 and m.steady_state == pytest.approx(1.0)


def test_second_order_overshoot_closed_form():
    zeta, wn = 0.5, 2.0
    t = np.linspace(0, 20, 20001)  # h = 1e-3: sampled peak within h²|y''|/2 of the true one
    m = step_metrics(ct.tf([wn**2], [1, 2 * zeta * wn, wn**2]), t=t)
    expected = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))  # 16.30 %
    assert m.overshoot == pytest.approx(expected, rel=1e-4)
    assert m.peak_time == pytest.approx(math.pi / (wn * math.sqrt(1 - zeta**2)), abs=1e-3)


def test_disturbance_response_zero_steady_state():
    # y = t exp(-t) for s/(s+1)^2: peak 1/e at t = 1; no overshoot/rise time (y∞ = 0)
    t = np.linspace(0, 30, 30001)
    m = step_metrics(ct.tf([1, 0], [1, 2, 1]), t=t)
    assert math.isnan(m.overshoot) and math.isnan(m.rise_time)
    assert m.peak == pytest.approx(1 / math.e, rel=1e-6)
    assert m.peak_time == pytest.approx(1, abs=1e-3)
    assert m.steady_state == pytest.approx(0.0, abs=1e-12)
    # settles when t exp(-t) < 0.02/e for good (closed form by bisection)
    def f(x):
        return x * math.exp(-x) - 0.02 / math.e

    lo, hi = 2.0, 30.0
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if f(mid) > 0 else (lo, mid)
    assert m.settling_time == pytest.approx(lo, abs=1e-6)


def test_step_metrics_default_grid_and_errors():
    m = step_metrics(ct.tf([1], [1, 1]))
    assert m.rise_time == pytest.approx(math.log(9), rel=0.05)
    with pytest.raises(DimensionError, match="SISO"):
        step_metrics(ct.ss([], [], [], np.eye(2)))
    with pytest.raises(DimensionError, match="increasing"):
        step_metrics(ct.tf([1], [1, 1]), t=[0.0, 2.0, 1.0])


def test_unstable_loop_reports_nan_not_perfect_margins():
    # G = 1/(s+1), K = -2: closed-loop pole at s = +1. S = (s+1)/(s-1) is all-pass (|S| = 1) and
    # L never crosses -180°, which read as Ms = 1, GM = inf: a perfect loop. Now nan throughout.
    m = loop_metrics(ct.tf([1], [1, 1]), ct.tf([-2], [1]))
    assert not m.stable
    assert all(math.isnan(x) for x in (m.ms, m.mt, m.gm, m.pm, m.bandwidth))


def test_marginal_closed_loop_is_not_stable():
    # G = 1/(s-1), K = 1: the closed-loop pole is at s = 0 exactly (1 + L = s/(s-1))
    m = loop_metrics(ct.tf([1], [1, -1]), ct.tf([1], [1]))
    assert not m.stable and math.isnan(m.ms) and math.isnan(m.gm)


def test_unstable_open_loop_with_stable_closed_loop_keeps_its_numbers():
    # G = 1/(s-1), K = 2: closed loop 2/(s+1) is stable; S = (s-1)/(s+1) is all-pass, T = 2/(s+1)
    m = loop_metrics(ct.tf([1], [1, -1]), ct.tf([2], [1]))
    assert m.stable
    assert m.ms == pytest.approx(1.0, rel=1e-9) and m.mt == pytest.approx(2.0, rel=1e-9)


@pytest.mark.parametrize("den", [[1, -1], [1, 0], [1, 1, 0], [1, 0, 4]],
                         ids=["unstable", "integrator", "lag-integrator", "undamped"])
def test_step_metrics_of_unstable_or_marginal_system_are_nan(den):
    # 1/(s-1) used to give steady_state 999, overshoot 0 and settling 6.9 s
    m = step_metrics(ct.tf([1], den), t=np.linspace(0, 10, 1001))
    assert not m.stable
    assert all(math.isnan(getattr(m, f)) for f in
               ("overshoot", "rise_time", "settling_time", "steady_state", "peak", "peak_time"))


def test_step_metrics_of_stable_system_say_stable():
    assert step_metrics(ct.tf([1], [1, 1])).stable


def test_gain_margin_at_zero_frequency():
    # L = 2/(s - 1): stable closed loop (pole at -1), L(0) = -2 lies on the negative real axis,
    # so the gain may drop by at most 1/2 (MATLAB allmargin: GM 0.5 at 0 rad/s); |L| = 1 at
    # ω = √3 where the phase is -120°: PM 60°.
    s = ct.tf("s")
    m = loop_metrics(1 / (s - 1), ct.tf(2.0, 1.0))
    assert m.stable
    assert m.gm == pytest.approx(0.5, rel=1e-12) and m.w180 == 0.0
    assert m.pm == pytest.approx(60.0, rel=1e-9) and m.wc == pytest.approx(3**0.5, rel=1e-9)
    # an integrator: no finite L(0), no crossing there
    assert math.isinf(loop_metrics(1 / (s * (s + 1)), ct.tf(0.5, 1.0)).gm)
