"""mussv and robust_analysis on discrete-time systems (unit circle, ω in (0, π/dt]).

Second routes: for one complex scalar block μ = |G(e^{jωdt})|, whose peak is the discrete H∞
norm (hinf_norm, SLICOT AB13DD with DICO = 'D'); the Tustin map sends the continuous response at
ω_c to the discrete one at ω_d = (2/dt) arctan(ω_c dt/2), so μ there is the same number.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from robustctl import hinf_norm
from robustctl.errors import AssumptionError, DimensionError
from robustctl.mu import mussv, robust_analysis

DT = 0.1


def test_scalar_block_peak_is_the_discrete_hinf_norm():
    p = 0.97 * np.exp(0.9j)  # a resonance at ω ≈ 9 rad/s, inside (0, π/dt ≈ 31.4)
    G = control.ss(control.tf([0.2, 0.1], np.real(np.poly([p, np.conj(p)])), DT))
    r = mussv(G, [("complex", 1)])
    n = hinf_norm(G)
    assert r.omega.max() == pytest.approx(math.pi / DT, rel=1e-12)
    assert r.peak_upper == pytest.approx(n.value, rel=1e-5)
    assert r.omega_peak == pytest.approx(n.omega, rel=1e-3)
    assert r.peak_lower == pytest.approx(r.peak_upper, rel=1e-6)


def test_tustin_image_has_the_same_mu():
    rng = np.random.default_rng(4)
    A = -np.diag([1.0, 3.0, 8.0]) + 0.3 * rng.normal(size=(3, 3))
    M = control.ss(A, rng.normal(size=(3, 3)), rng.normal(size=(3, 3)), rng.normal(size=(3, 3)))
    Md = control.sample_system(M, DT, method="tustin")
    blocks = [("real", 1), ("complex", 1), ("full", 1, 1)]
    wc = np.logspace(-1, 2, 12)
    wd = (2 / DT) * np.arctan(wc * DT / 2)
    a = mussv(M, blocks, wc, refine=False)
    b = mussv(Md, blocks, wd, refine=False)
    np.testing.assert_allclose(b.upper, a.upper, rtol=1e-6)


def test_robust_analysis_of_a_discrete_loop():
    # N = [[0.5, 0.5], [0.2, 0.2]]·(1 − a)/(z − a): at z = 1 the continuous closed forms of
    # the first-order example, 0.5 (RS, real block), 0.2 (NP), 0.7 (RP, rank one)
    a = 0.8
    N = control.ss([[a]], [[1.0, 1.0]], [[0.5 * (1 - a)], [0.2 * (1 - a)]], np.zeros((2, 2)), DT)
    w = np.r_[0.0, np.logspace(-2, math.log10(math.pi / DT), 30)]
    ra = robust_analysis(N, [("real", 1)], (1, 1), w)
    assert ra.rs.peak_upper == pytest.approx(0.5, rel=1e-5)
    assert ra.np.peak_upper == pytest.approx(0.2, rel=1e-5)
    assert ra.rp.peak_upper == pytest.approx(0.7, rel=1e-4)
    assert ra.margins["rs"] == pytest.approx(2.0, rel=1e-5)
    d = robust_analysis(N, [("complex", 1)], (1, 1))  # the default grid: on (0, π/dt]
    assert d.rs.omega.max() == pytest.approx(math.pi / DT) and d.rs.omega.min() > 0
    assert d.rs.peak_upper == pytest.approx(0.5, rel=1e-3)  # the peak |N11| = 0.5 is at ω → 0


def test_discrete_bad_input():
    N = control.ss([[0.8]], [[1.0, 1.0]], [[0.1], [0.04]], np.zeros((2, 2)), DT)
    with pytest.raises(DimensionError, match="Nyquist"):
        mussv(N, [("complex", 1), ("complex", 1)], [1.0, 40.0])
    unstable = control.ss([[1.2]], [[1.0, 1.0]], [[0.1], [0.04]], np.zeros((2, 2)), DT)
    with pytest.raises(AssumptionError, match="not internally stable"):
        robust_analysis(unstable, [("real", 1)], (1, 1))
