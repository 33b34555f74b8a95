"""Structured reduction of LFTs (robustctl.uncertain.reduce), checked against the unreduced LFT."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from robustctl.uncertain import reduce_lft

SEEDS = st.integers(0, 2**32 - 1)


@settings(max_examples=25, deadline=None)
@given(SEEDS)
def test_reduce_lft_is_exact(seed):
    """Structured reduction keeps F_u(M, Δ) at sampled Δ and never grows the blocks."""
    rng = np.random.default_rng(seed)
    k1, k2 = (int(x) for x in rng.integers(3, 5, size=2))
    # rank-one couplings: each block's reachable span has dimension ≤ 2 < k, so some go
    n = k1 + k2
    A = rng.standard_normal((n, 1)) @ rng.standard_normal((1, n)) * 0.3
    B = rng.standard_normal((n, 1)) @ rng.standard_normal((1, 2))
    C = rng.standard_normal((2, n))
    D = rng.standard_normal((2, 2))
    Ar, Br, Cr, reps = reduce_lft(A, B, C, D, [(k1, k1), (k2, k2)], [False, False])
    assert reps[0] <= k1 and reps[1] <= k2 and sum(reps) < n
    for _ in range(3):
        d1, d2 = rng.uniform(-1, 1, size=2)
        full = np.diag([d1] * k1 + [d2] * k2)
        red = np.diag([d1] * reps[0] + [d2] * reps[1])
        before = D + C @ full @ np.linalg.solve(np.eye(n) - A @ full, B)
        after = D + Cr @ red @ np.linalg.solve(np.eye(sum(reps)) - Ar @ red, Br)
        np.testing.assert_allclose(after, before, rtol=1e-9, atol=1e-9)


def test_a_full_block_is_kept_whole():
    """A full block (any Δ, so no invariant subspace to restrict to) keeps its size; a scalar
    block read only through the rank-one ``B`` shrinks to one copy (closed form: δ·b·c)."""
    A = np.zeros((3, 3))
    B = np.array([[1.0], [1.0], [0.5]])
    C = np.array([[1.0, 2.0, 0.0]])
    D = np.zeros((1, 1))
    _, Br, Cr, reps = reduce_lft(A, B, C, D, [(2, 2), (1, 1)], [False, True])
    assert reps == [1, 1]
    delta, full = 0.3, 0.7
    before = D + C @ np.diag([delta, delta, full]) @ B
    after = D + Cr @ np.diag([delta, full]) @ Br
    np.testing.assert_allclose(after, before, rtol=1e-14)
