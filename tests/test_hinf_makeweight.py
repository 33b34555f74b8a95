"""makeweight: the three gain constraints, stability / minimum phase, closed form, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robustctl as rc
from robustctl.errors import DimensionError
from robustctl.hinf import makeweight

# (dcgain, (freq, mag), hfgain): rising and falling profiles, gains over ten decades
PROFILES = [(100.0, (10.0, 1.0), 0.1), (0.01, (3.0, 0.7), 50.0), (1e-4, (0.5, 1.0), 2.0),
            (1e5, (1e3, 2.0), 1e-5), (2.0, (1e-3, 1.5), 1.1)]


def _gains(W):
    num, den = np.asarray(W.num[0][0], float), np.asarray(W.den[0][0], float)
    return num[-1] / den[-1], num[0] / den[0]  # W(0), W(j inf) from the coefficients


@pytest.mark.parametrize("order", [1, 2, 3, 4, 7])
@pytest.mark.parametrize(("dc", "point", "hf"), PROFILES)
def test_three_gains_to_1e9(dc, point, hf, order):
    W = makeweight(dc, point, hf, order=order)
    w0, winf = _gains(W)
    freq, mag = point
    # 1e-9 relative: a handful of roundings in the Butterworth coefficients and the evaluation
    assert w0 == pytest.approx(dc, rel=1e-9)
    assert winf == pytest.approx(hf, rel=1e-9)
    assert abs(W(1j * freq)) == pytest.approx(mag, rel=1e-9)


@pytest.mark.parametrize("order", [1, 2, 3, 6])
@pytest.mark.parametrize(("dc", "point", "hf"), PROFILES)
def test_stable_minimum_phase_of_the_given_order(dc, point, hf, order):
    W = makeweight(dc, point, hf, order=order)
    poles, zeros = W.poles(), W.zeros()
    assert poles.size == order and zeros.size == order
    assert np.all(poles.real < 0) and np.all(zeros.real < 0)


@pytest.mark.parametrize(("dc", "point", "hf"), PROFILES)
def test_monotone_profile(dc, point, hf):
    mags = np.abs(makeweight(dc, point, hf, order=3)(1j * np.logspace(-6, 6, 400)))
    steps = np.diff(mags)
    assert np.all(steps <= 1e-12 * mags[1:]) or np.all(steps >= -1e-12 * mags[1:])


@pytest.mark.parametrize(("dc", "point", "hf"), PROFILES)
def test_first_order_closed_form(dc, point, hf):
    # (hf s + wc dc)/(s + wc); |W(j freq)| = mag gives wc = freq sqrt((mag²-hf²)/(dc²-mag²))
    freq, mag = point
    wc = freq * math.sqrt((mag ** 2 - hf ** 2) / (dc ** 2 - mag ** 2))
    W = makeweight(dc, point, hf)
    np.testing.assert_allclose(W.num[0][0], [hf, wc * dc], rtol=1e-12)
    np.testing.assert_allclose(W.den[0][0], [1.0, wc], rtol=1e-12)


def test_published_matlab_example():
    # MATLAB Answers 1947288 ("relationship between the values in makeweight and the transfer
    # function"): W1 = makeweight(100,10,0.1) prints W1 = (0.1 s + 9.95)/(s + 0.0995);
    # the scalar 10 is the crossover, i.e. (freq, mag) = (10, 1). Printed to 3 significant digits.
    W = makeweight(100, (10, 1), 0.1)
    np.testing.assert_allclose(W.num[0][0], [0.1, 9.95], rtol=5e-4)
    np.testing.assert_allclose(W.den[0][0], [1.0, 0.0995], rtol=5e-4)


def test_butterworth_pattern():
    # MATLAB documents the N-th order weight's poles and zeros "in a Butterworth pattern": equal
    # moduli, angles pi/2 + (2k - 1) pi/(2N)
    W = makeweight(0.1, (5.0, 1.0), 10.0, order=4)
    for roots in (W.poles(), W.zeros()):
        np.testing.assert_allclose(np.abs(roots), np.abs(roots[0]), rtol=1e-9)
        angles = np.sort(np.mod(np.angle(roots), 2 * np.pi))
        np.testing.assert_allclose(angles, np.pi / 2 + (2 * np.arange(1, 5) - 1) * np.pi / 8,
                                   atol=1e-9)


def test_top_level_export():
    assert rc.makeweight is makeweight


@pytest.mark.parametrize(("args", "kwargs", "match"), [
    ((1.0, (1.0, 4.0), 3.0), {}, "monotone"),          # mag above both
    ((3.0, (1.0, 3.0), 1.0), {}, "monotone"),          # mag equal to dcgain
    ((1.0, (1.0, 1.0), 1.0), {}, "monotone"),          # flat
    ((0.0, (1.0, 0.5), 2.0), {}, "dcgain must be > 0"),
    ((-1.0, (1.0, 0.5), 2.0), {}, "dcgain must be > 0"),
    ((1.0, (1.0, 2.0), math.inf), {}, "hfgain must be a finite"),
    ((1.0, (math.nan, 2.0), 3.0), {}, "freq must be a finite"),
    ((1.0, (0.0, 2.0), 3.0), {}, "freq must be > 0"),
    ((1.0, (1.0, "2"), 3.0), {}, "mag must be a finite"),
    ((1.0, 10.0, 3.0), {}, r"pair \(freq, mag\)"),
    ((1.0, (1.0, 2.0), 3.0), {"order": 0}, "order must be an integer >= 1"),
    ((1.0, (1.0, 2.0), 3.0), {"order": 1.5}, "order must be an integer >= 1"),
    ((1.0, (1.0, 2.0), 3.0), {"order": True}, "order must be an integer >= 1"),
])
def test_bad_input(args, kwargs, match):
    with pytest.raises(DimensionError, match=match):
        makeweight(*args, **kwargs)
