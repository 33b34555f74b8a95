"""vector_fit: a rational model is recovered exactly, poles come out stable, bad input refused.

Independent checks: a known stable 2×2 rational system of McMillan degree 4 (common poles −1,
−4 and the pair −1 ± 3j) is recovered to rounding from its samples (Gustavsen & Semlyen 1999:
with enough poles the fit is exact); the poles found are those of the system.
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl.errors import DimensionError
from robustctl.hinf.vectfit import vector_fit

OMEGA = np.logspace(-2, 3, 150)
G = ct.tf([[[1.0, 2.0], [0.5]], [[0.3, 1.0], [2.0, 1.0, 5.0]]],
          [[[1.0, 3.0, 2.0], [1.0, 1.0]], [[1.0, 4.0], [1.0, 2.0, 10.0]]])


def _response(sys, omega):
    return np.moveaxis(ct.ss(sys)(1j * omega, squeeze=False), 2, 0)


def test_a_rational_matrix_is_recovered_with_its_poles():
    fit = vector_fit(OMEGA, _response(G, OMEGA), order=4)
    assert fit.error < 1e-9
    # real poles first (their imaginary part is exactly 0), then the pair: an order that
    # rounding in the real parts cannot change
    np.testing.assert_allclose(sorted(fit.poles, key=lambda p: (abs(p.imag) > 0, p.real)),
                               [-4.0, -1.0, -1.0 + 3.0j], rtol=1e-7)
    w = np.logspace(-3, 4, 37)  # off the fitting grid
    np.testing.assert_allclose(_response(fit.sys, w), _response(G, w), rtol=1e-7, atol=1e-9)


def test_unstable_data_gives_a_stable_model_and_says_it_does_not_fit():
    H = _response(ct.tf([1.0], [1.0, -2.0]), OMEGA)  # pole at +2: reflected to −2
    fit = vector_fit(OMEGA, H, order=1)
    np.testing.assert_allclose(fit.poles, [-2.0], rtol=1e-6)
    assert np.all(ct.poles(fit.sys).real < 0)
    # a stable model cannot have the unstable one's phase: the error says so
    fitted = _response(fit.sys, OMEGA)
    actual = np.max(np.abs(fitted - H) / np.abs(H))
    assert fit.error > 0.5 and np.isclose(fit.error, actual, rtol=1e-9)


def test_bad_input_is_refused():
    H = _response(G, OMEGA)
    with pytest.raises(DimensionError, match="shape"):
        vector_fit(OMEGA[:-1], H, order=2)
    with pytest.raises(DimensionError, match="order"):
        vector_fit(OMEGA, H, order=0)
    with pytest.raises(DimensionError, match="increasing"):
        vector_fit(OMEGA[::-1], H, order=2)
    with pytest.raises(DimensionError, match="frequencies cannot fit"):
        vector_fit(OMEGA[:5], H[:5], order=4)
    H[3, 0, 0] = np.nan
    with pytest.raises(DimensionError, match="finite"):
        vector_fit(OMEGA, H, order=2)
