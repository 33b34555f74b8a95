"""An operand that recurs in a sum or a stack enters the result once (MATLAB's product form).

The reference for every value is python-control at fixed δ: the plants substituted first, then
the same sums and stacks of plain systems, compared on frequency responses (the realizations
differ, so equality is to rounding: 1e-10 relative on these well-conditioned 2-state plants).
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from robustctl import UncertainSystem, UReal
from robustctl.uncertain import append, hstack, umat, vstack

OMEGA = np.logspace(-2, 2, 40)
A_ = UReal("a", 1.0, percent=20)
B_ = UReal("b", 2.0, percent=20)
VALUES = [{}, {"a": 0.8, "b": 2.4}, {"a": 1.2, "b": 1.6}, {"a": 0.93, "b": 2.11}]


def _plant(p, a21: float) -> UncertainSystem:
    """A 2-state plant with the uncertain parameter ``p`` once in its A matrix."""
    A = umat([[-p, 1.0], [a21, -3.0]])
    return UncertainSystem.from_matrices(A, np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]), 0.0)


def _g1():
    return _plant(A_, 0.0)


def _g2():
    return _plant(B_, -1.0)


def _fr(sys):
    return control.ss(sys)(1j * OMEGA, squeeze=False)


def _assert_same(sys, ref):
    a, b = _fr(sys), _fr(ref)
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10 * np.max(np.abs(b)))


def _gain(D):
    return control.ss([], [], [], np.atleast_2d(np.asarray(D, dtype=float)))


def _stack(rows):
    """[[r00, r01, ...], ...] of SISO plain systems, with python-control's own + and *."""
    p, m = len(rows), len(rows[0])
    out = None
    for i, row in enumerate(rows):
        for j, g in enumerate(row):
            e_i, e_j = np.eye(p)[:, [i]], np.eye(m)[[j], :]
            term = _gain(e_i) * control.ss(g) * _gain(e_j)
            out = term if out is None else out + term
    return out


def _only_a(vals: dict) -> dict:
    return {k: v for k, v in vals.items() if k == "a"}


def _repeats(sys) -> dict:
    return {b.name: b.rows for b in sys.blocks}


def test_the_issue_example_keeps_each_plant_once():
    """vstack(hstack(0, G2), hstack(G1, −G1 − G2)) = [[0, 1], [1, −1]] · diag(G1, G2) ·
    [[1, −1], [0, 1]]: 4 states and each δ once. Before, each entry read its own copy: 8 states
    and a, b twice each (measured on these 2-state plants; the issue's "10" is not what the old
    code gave for them: 2 × (2 + 2) states)."""
    G1, G2 = _g1(), _g2()
    X = vstack(hstack(0, G2), hstack(G1, -G1 - G2))
    assert X.nstates == 4
    assert _repeats(X) == {"a": 1, "b": 1}
    product = _gain([[0, 1], [1, -1]]) * append(G1, G2) * _gain([[1, -1], [0, 1]])
    assert product.nstates == 4 and _repeats(product) == {"a": 1, "b": 1}
    for vals in VALUES:
        g1 = G1.substitute(_only_a(vals))
        g2 = G2.substitute({k: v for k, v in vals.items() if k == "b"})
        naive = _stack([[_gain(0.0), g2], [g1, -g1 - g2]])
        _assert_same(X.substitute(vals), naive)
        _assert_same(product.substitute(vals), naive)


@pytest.mark.parametrize(
    "build, ref, states, copies",
    [
        (lambda G: vstack(G, G), lambda g: _stack([[g], [g]]), 2, 1),
        (lambda G: hstack(G, -G), lambda g: _stack([[g, -g]]), 2, 1),
        (lambda G: G + G, lambda g: g + g, 2, 1),
        (lambda G: 2.0 * G - 0.5 * G, lambda g: 2.0 * g - 0.5 * g, 2, 1),
        (  # rank one: [[2, 3], [4, 6]] = [1; 2]·[2, 3]
            lambda G: vstack(hstack(2 * G, 3 * G), hstack(4 * G, 6 * G)),
            lambda g: _stack([[2 * g, 3 * g], [4 * g, 6 * g]]),
            2,
            1,
        ),
        (  # G·I₂: rank two, both copies needed
            lambda G: vstack(hstack(G, 0.0), hstack(0.0, G)),
            lambda g: _stack([[g, _gain(0.0)], [_gain(0.0), g]]),
            4,
            2,
        ),
        (lambda G: append(G, G), lambda g: control.append(g, g), 4, 2),
        (
            lambda G: vstack(hstack(G, G), hstack(-G, -G))[1, :],
            lambda g: _stack([[-g, -g]]),
            2,
            1,
        ),
    ],
)
def test_copies_follow_the_rank_of_the_coefficients(build, ref, states, copies):
    """The number of copies is the rank of the coefficient pattern of the operand."""
    G = _g1()
    X = build(G)
    assert X.nstates == states and _repeats(X) == {"a": copies}
    for vals in VALUES:
        _assert_same(X.substitute(_only_a(vals)), ref(G.substitute(_only_a(vals))))


def test_equal_operands_built_twice_are_one_operand():
    """Two UncertainSystem objects with the same matrix and blocks are the same operand."""
    G, H = _g1(), _g1()
    assert G is not H
    X = vstack(G, H)
    assert X.nstates == 2 and _repeats(X) == {"a": 1}
    Y = vstack(G, _plant(A_, 0.5))  # another plant with the same parameter: both needed
    assert Y.nstates == 4 and _repeats(Y) == {"a": 2}


def test_a_mimo_operand_is_factored_only_when_its_pattern_allows():
    """[G; 3G] = [1; 3]·G (one copy); [G; G T] needs two for a T that is not c·I (no L, R with
    L G R = [G; G T] for every G), as the rank of the coefficients says."""
    G = append(_g1(), _g2())  # 2 × 2, 4 states
    T = np.array([[0.0, 1.0], [2.0, 0.0]])
    assert vstack(G, G * (3.0 * np.eye(2))).nstates == 4
    two = vstack(G, G * T)
    assert two.nstates == 8
    for vals in VALUES[1:]:
        g = G.substitute(vals)
        ref = _gain(np.vstack([np.eye(2), np.zeros((2, 2))])) * g + _gain(
            np.vstack([np.zeros((2, 2)), np.eye(2)])
        ) * g * _gain(T)
        _assert_same(two.substitute(vals), ref)


def test_cancelled_systems_stay_until_simplify_and_static_ones_go():
    """G − G keeps G once with zero gains (an uncertain system, as before); simplify() removes
    it. k − k has no block (a static LFT is always reduced)."""
    G = _g1()
    zero = vstack(G, G) - vstack(G, G)
    assert isinstance(zero, UncertainSystem) and zero.nstates == 2
    for vals in VALUES:
        np.testing.assert_array_equal(_fr(zero.substitute(_only_a(vals))), 0.0)
    assert isinstance(zero.simplify(), control.StateSpace)
    assert (A_ - A_).elements == ()


def test_a_plant_read_through_a_product_is_not_factored():
    """Not covered: vstack(G, W·G) keeps two copies (W·G is an operand of its own); simplify()
    finds the shared one (closed form: [1; W]·G, 2 + 1 states, one δ)."""
    G = _g1()
    W = control.tf([1.0], [1.0, 5.0])
    X = vstack(G, W * G)
    assert X.nstates == 5 and _repeats(X) == {"a": 2}
    small = X.simplify()
    assert small.nstates == 3 and _repeats(small) == {"a": 1}
    for vals in VALUES:
        _assert_same(small.substitute(_only_a(vals)), X.substitute(_only_a(vals)))


def test_generalized_plant_reads_the_plant_once():
    """P = [[G, G], [−G, −G]] (the lower-LFT test plant) holds G once; closing u = K y gives
    the loop python-control builds at each δ."""
    G = _g1()
    P = vstack(hstack(G, G), hstack(-G, -G))
    assert P.nstates == 2 and _repeats(P) == {"a": 1}
    K = control.tf([2.0, 1.0], [0.1, 1.0])
    for vals in VALUES:
        ref = control.feedback(G.substitute(_only_a(vals)), K)  # z = G (w + u), u = K y = −K z
        _assert_same(P.lower_lft(K).substitute(_only_a(vals)), ref)
