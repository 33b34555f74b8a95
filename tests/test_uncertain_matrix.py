"""Uncertain elements and the LFTs their arithmetic builds."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from robustctl import UComplex, ULTIDyn, UReal
from robustctl.errors import DimensionError, UncertaintyError
from robustctl.uncertain import UMatrix, umat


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
def test_percent_of_a_zero_nominal_is_refused():
    """percent= of nominal 0 would be the empty range (0, 0); say so and point to plusminus=."""
    with pytest.raises(UncertaintyError, match=r"'k': percent=20 of a zero nominal .*plusminus="):
        UReal("k", nominal=0, percent=20)
    assert UReal("k", nominal=0, plusminus=0.2).range == (-0.2, 0.2)


_Z = UReal("z", 0.5, range=(-1.0, 2.0))
_M = UReal("m", 2.0, range=(1.0, 3.0))
_K = UReal("k", 1.0, plusminus=2.0)  # [-1, 3]
_E = UReal("e", 1.0, range=(0.0, 2.0))  # 0 is the lower end
_A = UReal("a", 2.0, range=(1.0, 3.0))
_B = UReal("b", 2.0, range=(1.0, 3.0))


def _grid_values(x):
    """det x on a grid of its real parameters' ranges (ends included): the brute-force route
    (step 1/400 of the range for one parameter, 1/30 for two)."""
    elems = [e for e, _ in umat(x).elements]
    n = 401 if len(elems) == 1 else 31
    axes = np.meshgrid(*[np.linspace(*e.range, n) for e in elems], indexing="ij")
    points = np.stack([a.ravel() for a in axes], axis=-1)
    names = [e.name for e in elems]
    return np.array([np.linalg.det(x.evaluate(dict(zip(names, p, strict=True)))) for p in points])


def _can_be_zero(values) -> bool:
    return bool(np.min(values) * np.max(values) < 0 or np.min(np.abs(values)) < 1e-12)


_INVERSES = {"1/x": lambda x: 1 / x, "3/x": lambda x: 3.0 / x, "x**-1": lambda x: x**-1}


@pytest.mark.parametrize(
    "make, how, names",
    [
        (lambda: _Z, "1/x", "'z'"),
        (lambda: _Z, "3/x", "'z'"),
        (lambda: _Z, "x**-1", "'z'"),
        (lambda: _Z + 0.0, "1/x", "'z'"),
        (lambda: _M - 1.5, "1/x", "'m'"),
        (lambda: _E, "1/x", "'e'"),  # zero at the end of the range
        (lambda: _K * _K, "1/x", "'k'"),  # a double zero: k² ≥ 0 touches 0
        (lambda: 1.0 / (_M - 0.5) - 0.4, "1/x", "'m'"),  # bilinear in δ, 0 at m = 3
        (lambda: _M + _Z, "1/x", "'m', 'z'"),  # zero at a vertex of the box
        (lambda: _A * _B - 1.5, "1/x", "'a', 'b'"),  # zero on an edge (ab = 1.5)
        (lambda: umat([[_M, 1.0], [1.0, _M]]), "x**-1", "'m'"),  # det = m² − 1 = 0 at m = 1
    ],
)
def test_inverse_of_a_quantity_that_can_be_zero_is_refused(make, how, names):
    """Refused when built (before: built, then "not well posed" only when evaluated at the
    zero), naming the element, its range and the point. The brute force on a grid of the
    range confirms that the quantity does reach 0 (a sign change of det, or |det| ≈ 0)."""
    x = make()
    assert _can_be_zero(_grid_values(x))
    with pytest.raises(UncertaintyError, match=r"unbounded there") as info:
        _INVERSES[how](x)
    message = str(info.value)
    assert f"range of {names})" in message and "range (" in message and "δ = " in message


def test_refusal_names_the_point_where_the_value_is_zero():
    with pytest.raises(
        UncertaintyError,
        match=r"is 0 at z = 0 \(δ = -0.333333, range \(-1.0, 2.0\)\), inside the uncertainty",
    ):
        1 / _Z


@pytest.mark.parametrize(
    "make",
    [
        lambda: _M - 0.5,
        lambda: _K * _K + 0.01,
        lambda: _A * _B - 0.5,
        lambda: 1.0 / (_M - 0.5) - 0.2,
        lambda: umat([[_M, 0.5], [0.5, _M]]),
    ],
)
def test_inverse_of_a_quantity_that_cannot_be_zero_is_built(make):
    """The brute force finds no zero, the inverse is built, and X⁻¹·X = I on the grid."""
    x = make()
    assert not _can_be_zero(_grid_values(x))
    inv = x**-1
    names = [e.name for e, _ in x.elements]
    for p in itertools.product(*[np.linspace(*e.range, 5) for e, _ in x.elements]):
        vals = dict(zip(names, p, strict=True))
        np.testing.assert_allclose(
            inv.evaluate(vals) @ x.evaluate(vals), np.eye(x.shape[0]), atol=1e-12
        )


def test_inverse_of_complex_and_dynamic_quantities():
    """One complex δ: 1/c is unbounded iff |nominal| ≤ radius; a ULTIDyn: 1 + d iff bound ≥ 1."""
    assert (1 / UComplex("c", 1.0 + 1.0j, 1.4)).shape == (1, 1)  # |1 + j| = 1.414 > 1.4
    with pytest.raises(
        UncertaintyError, match=r"is 0 at c = 0\+0j \(\|δ\| = 0.995925; disc of radius 1.42"
    ):
        1 / UComplex("c", 1.0 + 1.0j, 1.42)
    assert (1 / (1 + ULTIDyn("d", bound=0.9))).shape == (1, 1)
    with pytest.raises(UncertaintyError, match=r"is 0 at d = Δ with ‖Δ‖ = 1 \(bound 1.1\)"):
        1 / (1 + ULTIDyn("d", bound=1.1))


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-3.0, 3.0),
    st.floats(-3.0, 3.0).filter(lambda c: abs(c) > 1e-3),
    st.floats(0.5, 4.0),
    st.floats(0.05, 0.9),
    st.floats(0.05, 0.9),
    st.booleans(),
)
def test_inverse_of_one_parameter_is_refused_exactly_when_zero_is_reached(
    c0, c1, nominal, down, up, bilinear
):
    """x = c0 + c1·p or c0 + c1/p (p > 0, the nominal off-centre: bilinear in δ) is monotone
    on the range, so it reaches 0 iff its values at the two ends differ in sign (closed form)."""
    p = UReal("p", nominal, range=(nominal * (1 - down), nominal * (1 + up)))
    f = (lambda v: c0 + c1 / v) if bilinear else (lambda v: c0 + c1 * v)
    ends = [f(v) for v in p.range]
    scale = abs(c0) + abs(c1) * max(p.range) / (min(p.range) if bilinear else 1.0)
    assume(min(abs(e) for e in ends) > 1e-6 * scale and abs(f(nominal)) > 1e-6 * scale)
    x = f(p)
    if ends[0] * ends[1] < 0:
        with pytest.raises(UncertaintyError, match="unbounded there"):
            1 / x
    else:
        assert (1 / x).evaluate({"p": p.range[1]})[0, 0] == pytest.approx(1 / ends[1], rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-2.0, 2.0), min_size=4, max_size=4))
def test_inverse_of_a_multi_affine_quantity_is_refused_exactly_when_zero_is_reached(c):
    """x = c0 + c1 a + c2 b + c3 a b is affine in a and in b, so its extremes on the box are at
    the vertices: it reaches 0 iff the four vertex values (plain floats) are not of one sign."""
    a, b = UReal("a", 0.0, plusminus=1.0), UReal("b", 1.0, range=(0.5, 2.0))

    def f(va, vb):
        return c[0] + c[1] * va + c[2] * vb + c[3] * va * vb

    corners = [f(va, vb) for va in a.range for vb in b.range]
    assume(min(abs(v) for v in corners) > 1e-6 and abs(f(0.0, 1.0)) > 1e-6)
    x = f(a, b)
    if min(corners) < 0 < max(corners):
        with pytest.raises(UncertaintyError, match="unbounded there"):
            1 / x
    else:
        inv = 1 / x
        vals = {n: v for n, v in (("a", 1.0), ("b", 2.0)) if n in inv.names}
        assert inv.evaluate(vals)[0, 0] == pytest.approx(1 / f(1.0, 2.0))
