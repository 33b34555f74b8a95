"""hinf_norm and linf_norm of discrete-time systems: closed forms, a dense unit-circle sweep,
and the invariance of the norm under the Tustin map (python-control's ``sample_system``)."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

from robustctl import hinf_norm, linf_norm
from robustctl.frequency import response_stack
from robustctl.testing import random_stable


def unit_circle_peak(sys: ct.StateSpace, points: int = 20001) -> tuple[float, float]:
    """The brute-force route: max σ̄(G(e^{jθ})) over a uniform θ grid on [0, π], and its ω."""
    T = 1.0 if sys.dt is True else float(sys.dt)
    w = np.linspace(0.0, math.pi / T, points)
    g = np.linalg.svd(response_stack(sys.A, sys.B, sys.C, sys.D, w, dt=sys.dt),
                      compute_uv=False)[:, 0]
    k = int(np.argmax(g))
    return float(g[k]), float(w[k])


@pytest.mark.parametrize(("a", "b", "dt"), [(0.5, 1.0, 0.1), (-0.5, 3.0, True), (0.9, -2.0, 0.01)])
def test_first_order_closed_form(a, b, dt):
    # |b/(e^{jθ} − a)| is largest where |e^{jθ} − a| = 1 − |a| is smallest: θ = 0 for a > 0,
    # θ = π for a < 0; so ‖G‖∞ = |b|/(1 − |a|) at ω = 0 or π/dt.
    n = hinf_norm(ct.ss(a, b, 1.0, 0.0, dt))
    T = 1.0 if dt is True else dt
    assert n.value == pytest.approx(abs(b) / (1 - abs(a)), rel=1e-12)
    assert n.omega == pytest.approx(0.0 if a > 0 else math.pi / T, abs=1e-9)
    assert n.stable


def test_lightly_damped_resonance_against_a_dense_sweep():
    # poles 0.995 e^{±0.7j}: a peak ~100 wide ~0.005 rad; the grid (step π/20000 ≈ 1.6e-4) lands
    # within 1e-3 of the top, so the brute force is below the norm and close to it
    p = 0.995 * np.exp(0.7j)
    G = ct.tf([1.0, 0.3], np.real(np.poly([p, np.conj(p)])), 0.2)
    n = hinf_norm(G)
    g_grid, _ = unit_circle_peak(ct.ss(G))
    assert g_grid <= n.value * (1 + 1e-12)
    assert n.value == pytest.approx(g_grid, rel=2e-3)
    assert n.omega == pytest.approx(0.7 / 0.2, rel=1e-2)
    at = response_stack(*(np.asarray(getattr(ct.ss(G), k)) for k in "ABCD"), [n.omega], dt=0.2)
    assert abs(at[0, 0, 0]) == pytest.approx(n.value, rel=1e-9)


def test_mimo_random_against_a_dense_sweep():
    rng = np.random.default_rng(7)
    for _ in range(4):
        G = ct.c2d(random_stable(rng, 5, 2, 3), 0.05)
        n = hinf_norm(G)
        g_grid, _ = unit_circle_peak(G)
        assert g_grid <= n.value * (1 + 1e-10)
        assert n.value == pytest.approx(g_grid, rel=1e-3)
        at = response_stack(G.A, G.B, G.C, G.D, [n.omega], dt=G.dt)
        assert np.linalg.svd(at[0], compute_uv=False)[0] == pytest.approx(n.value, rel=1e-9)
        assert 0.0 <= n.omega <= math.pi / 0.05


def test_tustin_map_keeps_the_norm():
    # s = (2/T)(z − 1)/(z + 1) maps the imaginary axis onto the unit circle: the peak gain is the
    # same and its frequency moves to ω_d = (2/T) arctan(ω_c T/2)
    rng = np.random.default_rng(11)
    T = 0.1
    for _ in range(3):
        Gc = random_stable(rng, 4, 2, 2)
        Gd = ct.sample_system(Gc, T, method="tustin")
        nc, nd = hinf_norm(Gc), hinf_norm(Gd)
        assert nd.value == pytest.approx(nc.value, rel=1e-8)
        expected = (2 / T) * np.arctan(nc.omega * T / 2) if np.isfinite(nc.omega) else math.pi / T
        assert nd.omega == pytest.approx(expected, rel=1e-4, abs=1e-6)


def test_unstable_and_unit_circle_poles():
    u = hinf_norm(ct.ss(2.0, 1.0, 1.0, 0.0, 0.5))
    assert u.value == math.inf and not u.stable and math.isnan(u.omega)
    # linf of 1/(z − 2): |e^{jθ} − 2| is smallest (1) at θ = 0
    l2 = linf_norm(ct.ss(2.0, 1.0, 1.0, 0.0, 0.5))
    assert l2.value == pytest.approx(1.0, rel=1e-12) and l2.omega == pytest.approx(0.0, abs=1e-9)
    # a pole at z = e^{±0.4j} on the circle: unbounded at ω = 0.4/dt
    p = np.exp(0.4j)
    ring = linf_norm(ct.tf([1.0], np.real(np.poly([p, np.conj(p)])), 0.5))
    assert ring.value == math.inf and ring.omega == pytest.approx(0.8, rel=1e-9)
    assert "unit circle" in ring.reason


def test_static_discrete_gain():
    n = hinf_norm(ct.ss([], [], [], [[3.0, 4.0]], 0.1))
    assert n.value == pytest.approx(5.0, rel=1e-14) and n.omega == 0.0
