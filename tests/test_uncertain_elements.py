"""Uncertain elements (UReal, UComplex, ULTIDyn): ranges, normalisation, validation, own LFT."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robustctl import UComplex, ULTIDyn, UReal
from robustctl.errors import UncertaintyError
from robustctl.uncertain import umat


def _specs(x):
    return [b.spec() for b in x.blocks]


def test_ureal_range_forms_and_normalisation():
    a = UReal("a", 2.0, range=(1.0, 4.0))
    b = UReal("b", 2.0, percent=25)
    c = UReal("c", 2.0, plusminus=(-0.5, 1.0))
    d = UReal("d", -2.0, percent=(-10, 20))
    assert b.range == (1.5, 2.5) and c.range == (1.5, 3.0)
    assert d.range == pytest.approx((-2.2, -1.6))
    for p in (a, b, c, d):
        lo, hi = p.range
        assert p.denormalize(-1) == pytest.approx(lo, rel=1e-14)
        assert p.denormalize(0) == p.nominal
        assert p.denormalize(1) == pytest.approx(hi, rel=1e-14)
        for x in np.linspace(lo, hi, 7):
            assert p.denormalize(p.normalize(x)) == pytest.approx(x, rel=1e-13)
        # the element's LFT is the same map
        for delta in (-1.0, -0.3, 0.4, 1.0):
            assert p.evaluate({p.name: delta}, normalized=True)[0, 0] == pytest.approx(
                p.denormalize(delta)
            )
    # monotone: the normalised δ stays inside [-1, 1] on the range
    assert abs(a.normalize(3.3)) < 1


def test_symmetric_ureal_is_affine():
    k = UReal("k", 5.0, plusminus=2.0)
    np.testing.assert_array_equal(k.lft_matrix(), [[0.0, 1.0], [2.0, 5.0]])


def test_inverse_of_j0_one_plus_w_delta_needs_one_delta():
    """1/(J0 (1 + w δ)) = F_u([[-w, 1], [-w/J0, 1/J0]], δ): exact, with a single δ."""
    J0, w = 9.18, 0.1874
    delta = UReal("dJ", 0.0, range=(-1.0, 1.0))
    inv_j = 1 / (J0 * (1 + w * delta))
    assert _specs(inv_j) == [("real", 1)]
    # an LFT realisation is unique up to scaling M12 against M21: check the invariants
    (m11, m12), (m21, m22) = inv_j.M
    np.testing.assert_allclose([m11, m12 * m21, m22], [-w, -w / J0, 1 / J0], rtol=1e-14)
    for d in np.linspace(-1, 1, 9):
        assert inv_j.evaluate({"dJ": d})[0, 0] == pytest.approx(1 / (J0 * (1 + w * d)), rel=1e-14)


def test_harmonic_mean_nominal_makes_the_inverse_affine():
    """With nominal = harmonic mean of the ends, 1/J = (1/J0)(1 + w δ) exactly (M11 = 0)."""
    lo, hi = 7.46, 10.9
    J = UReal("J", 2 / (1 / lo + 1 / hi), range=(lo, hi))
    inv_j = 1 / J
    assert _specs(inv_j) == [("real", 1)]
    assert abs(inv_j.M[0, 0]) < 1e-15
    values = [inv_j.evaluate({"J": 1 / x})[0, 0] for x in np.linspace(1 / hi, 1 / lo, 5)]
    np.testing.assert_allclose(values, np.linspace(1 / hi, 1 / lo, 5), rtol=1e-14)


# expressions evaluated both on uncertain elements and on plain floats
def test_complex_and_dynamic_elements():
    c = UComplex("c", 1.0 + 1.0j, 0.5)
    assert (2 * c).evaluate({"c": 2.0})[0, 0] == pytest.approx(4.0)
    assert c.evaluate({"c": 0.5j}, normalized=True)[0, 0] == pytest.approx(1.0 + 1.25j)
    d = ULTIDyn("d", shape=(2, 1), bound=0.2)
    assert _specs(d) == [("full", 2, 1)]
    value = np.array([[0.1], [-0.05]])
    np.testing.assert_allclose((3 * d).evaluate({"d": value}), 3 * value)
    with pytest.raises(UncertaintyError, match="occurs 2 times"):
        umat([[d, d]])


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: UReal("k", 1.0, range=(2.0, 1.0)), "lo < hi"),
        (lambda: UReal("k", 1.0, range=(1.0, 1.0)), "lo < hi"),
        (lambda: UReal("k", 5.0, range=(1.0, 2.0)), "strictly inside"),
        (lambda: UReal("k", math.nan, range=(1.0, 2.0)), "finite"),
        (lambda: UReal("k", 1.5, range=(1.0, math.nan)), "finite"),
        (lambda: UReal("k", 1.0, percent=-5), "positive"),
        (lambda: UReal("k", 1.0), "exactly one"),
        (lambda: UReal("k", 1.0, range=(0, 2), percent=3), "exactly one"),
        (lambda: UReal("", 1.0, percent=3), "name"),
        (lambda: UComplex("c", 1.0, -0.1), "radius must be positive"),
        (lambda: UComplex("c", math.nan, 0.1), "finite"),
        (lambda: ULTIDyn("d", shape=(0, 1)), "shape"),
        (lambda: ULTIDyn("d", bound=-1.0), "bound must be positive"),
    ],
)
def test_bad_elements_are_refused(make, match):
    with pytest.raises(UncertaintyError, match=match):
        make()


def test_percent_of_a_zero_nominal_is_refused():
    """percent= of nominal 0 would be the empty range (0, 0); say so and point to plusminus=."""
    with pytest.raises(UncertaintyError, match=r"'k': percent=20 of a zero nominal .*plusminus="):
        UReal("k", nominal=0, percent=20)
    assert UReal("k", nominal=0, plusminus=0.2).range == (-0.2, 0.2)
