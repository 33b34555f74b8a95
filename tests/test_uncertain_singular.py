"""Inverses of uncertain quantities that can be singular in their set: refused, naming the point."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from robustctl import UComplex, ULTIDyn, UReal
from robustctl.errors import UncertaintyError
from robustctl.uncertain import umat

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
