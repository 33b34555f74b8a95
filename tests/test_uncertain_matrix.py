"""UMatrix: the arithmetic of uncertain elements and matrices, checked against plain numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustctl import UReal
from robustctl.errors import DimensionError, UncertaintyError
from robustctl.uncertain import UMatrix, umat


def _specs(x):
    return [b.spec() for b in x.blocks]


EXPRESSIONS = [
    lambda a, b, c: a + b * c,
    lambda a, b, c: (a - 2.0) * (b + c) / a,
    lambda a, b, c: 1 / (a * (1 + 0.2 * b)) - c,
    lambda a, b, c: (3 * a + b) / (c + 10.0),
    lambda a, b, c: a * a - b**2 + c**3,
    lambda a, b, c: a**-2 + 4.0 / b,
    lambda a, b, c: -a + (b - a) * (c - a),
]


@settings(max_examples=40, deadline=None)
@given(
    st.integers(0, len(EXPRESSIONS) - 1),
    st.lists(st.floats(1.0, 5.0), min_size=3, max_size=3),
    st.lists(st.floats(0.05, 0.9), min_size=3, max_size=3),
    st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
)
def test_ureal_arithmetic_matches_scalar_arithmetic(k, nominals, spreads, deltas):
    elems = [
        UReal(n, x, range=(x * (1 - s), x * (1 + 0.5 * s)))
        for n, x, s in zip("abc", nominals, spreads, strict=True)
    ]
    values = {e.name: e.denormalize(d) for e, d in zip(elems, deltas, strict=True)}
    expr = EXPRESSIONS[k]
    lft = expr(*elems)
    ours = lft.evaluate({n: v for n, v in values.items() if n in lft.names})[0, 0]
    reference = expr(*(values[n] for n in "abc"))
    assert ours == pytest.approx(reference, rel=1e-9, abs=1e-12)
    # and at the nominal
    assert expr(*elems).nominal[0, 0] == pytest.approx(expr(*nominals), rel=1e-9, abs=1e-12)


def test_same_parameter_stays_one_block():
    k = UReal("k", 2.0, range=(1.0, 3.0))
    assert _specs(k + k) == [("real", 1)]  # 2k: reduced to one δ
    assert _specs(k * k) == [("real", 2)]  # k² needs δ twice
    assert (k - k).elements == ()  # k − k = 0: no δ left
    X = umat([[k, 2.0 * k], [3.0 * k, 6.0 * k + 1.0]])  # δ-coefficient of rank one: one δ
    assert _specs(X) == [("real", 1)]
    np.testing.assert_allclose(X.evaluate({"k": 3.0}), [[3.0, 6.0], [9.0, 19.0]])
    assert _specs(umat([[k, 0.0], [0.0, k]])) == [("real", 2)]  # k·I₂ needs two


def test_matrix_algebra_matches_numpy():
    a = UReal("a", 1.0, range=(0.5, 2.0))
    b = UReal("b", -1.0, percent=30)
    X = umat([[a, b], [1.0, a * b + 3.0]])
    Y = umat([[b, 0.0, 1.0], [2.0, a, -a]])
    vals = {"a": 1.7, "b": -0.8}
    Xv = np.array([[1.7, -0.8], [1.0, 1.7 * -0.8 + 3.0]])
    Yv = np.array([[-0.8, 0.0, 1.0], [2.0, 1.7, -1.7]])
    np.testing.assert_allclose((X @ Y).evaluate(vals), Xv @ Yv, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose((a * Y).evaluate(vals), 1.7 * Yv, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(X.inv().evaluate(vals), np.linalg.inv(Xv), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose((X**2).evaluate(vals), Xv @ Xv, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(Y[1, 1:].evaluate(vals), Yv[1:, 1:], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(
        X.hstack(Y).evaluate(vals), np.hstack([Xv, Yv]), rtol=1e-12, atol=1e-14
    )
    np.testing.assert_allclose((X + 1.0).evaluate(vals), Xv + 1.0, rtol=1e-12, atol=1e-14)
    with pytest.raises(DimensionError):
        X + Y


def test_misuse_is_refused():
    k = UReal("k", 1.0, percent=10)
    other_k = UReal("k", 2.0, percent=10)
    with pytest.raises(UncertaintyError, match="two different uncertain elements"):
        k + other_k
    with pytest.raises(
        UncertaintyError, match="nominal value of the quantity to invert is singular"
    ):
        1 / UReal("z", 0.0, range=(-1.0, 1.0))
    with pytest.raises(UncertaintyError, match="no uncertain element"):
        k.evaluate({"q": 1.0})
    with pytest.raises(UncertaintyError, match="finite"):
        k.evaluate({"k": math.nan})
    with pytest.raises(UncertaintyError, match="integer powers"):
        k**0.5
    with pytest.raises(AttributeError, match="immutable"):
        k.nominal = 3.0
    assert k == UReal("k", 1.0, range=(0.9, 1.1)) and hash(k) == hash(UReal("k", 1.0, percent=10))


def test_umatrix_validates_its_parts():
    with pytest.raises(DimensionError, match="M has shape"):
        UMatrix(np.zeros((2, 2)), ((UReal("k", 1.0, percent=5), 1),), (2, 2))


def test_numpy_operands_defer_to_the_uncertain_side():
    k = UReal("k", 2.0, percent=10)
    X = np.array([[1.0, 2.0]]) * k
    assert isinstance(X, UMatrix) and X.shape == (1, 2)
    np.testing.assert_allclose(X.evaluate({"k": 2.2}), [[2.2, 4.4]])
    assert isinstance(np.float64(3.0) - k, UMatrix)


# -- "bad input gets a clear error": a percentage of 0, inverses of quantities that can be 0 ------
