"""Invariants of the μ bounds on many seeded random matrices and structures, brute force on real
structures, and the fast upper bound against the LMI reference."""

from __future__ import annotations

import numpy as np
import pytest
from _mu_reference import real_mu_brute
from hypothesis import example, given, settings
from hypothesis import strategies as st

from robustctl.mu import mu_bounds, mussv
from robustctl.mu.layout import layout_of
from robustctl.mu.lower import block_norms, singular_residual
from robustctl.mu.upper_lmi import lmi_upper_bound
from robustctl.uncertain import BlockStructure

BATCH = 64  # matrices per hypothesis example, bounded together as one vectorised stack

block = st.one_of(
    st.tuples(st.just("real"), st.integers(1, 2)),
    st.tuples(st.just("complex"), st.integers(1, 2)),
    st.tuples(st.just("full"), st.integers(1, 2), st.integers(1, 2)),
)
structures = st.lists(block, min_size=1, max_size=4).filter(
    lambda bs: sum(b[-1] for b in bs) <= 5 and sum(b[1] for b in bs) <= 5
)
# Where the optimal D of a repeated scalar block is singular (the infimum is not attained) the fast
# upper bound can stop ~1e-3 above it (see the report): the tests of its optimality use
# unrepeated scalar blocks (full blocks of any size).
optimal_structures = structures.filter(lambda bs: all(b[0] == "full" or b[1] == 1 for b in bs))


def _stack(bs: BlockStructure, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    shape = (n, *bs.m_shape)
    scale = np.exp(rng.normal(size=(n, 1, 1)))  # spread over magnitudes
    return scale * (rng.normal(size=shape) + 1j * rng.normal(size=shape))


def _sweep(bs, M, seed=0):
    return mussv(M, bs, np.arange(M.shape[0], dtype=float), seed=seed)


def _check_certified(bs, M, res):
    layout = layout_of(bs)
    assert np.all(res.lower <= res.upper * (1 + 1e-9) + 1e-12)
    pos = res.lower > 0
    if np.any(pos):
        norms = block_norms(layout, res.delta[pos]).max(axis=1)
        np.testing.assert_allclose(norms, 1 / res.lower[pos], rtol=1e-9)
        assert np.all(singular_residual(M[pos], res.delta[pos]) <= 1e-8)


@settings(max_examples=30, deadline=None)
@given(spec=structures, seed=st.integers(0, 2**31 - 1))
def test_lower_below_upper_and_certified(spec, seed):
    # 30 structures × 64 matrices ≈ 1900 random cases per run.
    bs = BlockStructure(spec)
    M = _stack(bs, BATCH, seed)
    res = _sweep(bs, M)
    _check_certified(bs, M, res)


def _structured_scaling(bs: BlockStructure, rng):
    """Random D_c, D_r commuting with Δ: d_i I on full blocks, an invertible D_i on scalar ones."""
    dc = np.zeros((bs.m_shape[0],) * 2, complex)
    dr = np.zeros((bs.m_shape[1],) * 2, complex)
    for b, cs, rs in zip(bs, bs.delta_cols(), bs.delta_rows(), strict=True):
        if b.is_scalar:
            d = np.eye(b.rows) + 0.5 * (
                rng.normal(size=(b.rows,) * 2) + 1j * rng.normal(size=(b.rows,) * 2)
            )
            dc[cs, cs] = dr[rs, rs] = d
        else:
            d = np.exp(rng.normal())
            dc[cs, cs] = d * np.eye(b.cols)
            dr[rs, rs] = d * np.eye(b.rows)
    return dc, dr


@settings(max_examples=15, deadline=None)
@given(spec=optimal_structures, seed=st.integers(0, 2**31 - 1))
# found by hypothesis: the lower bounds of M and of the scaled M differ (a local search)
@example(spec=[("complex", 1), ("full", 2, 1), ("complex", 1), ("complex", 1)], seed=142451)
def test_invariant_under_structured_scalings(spec, seed):
    # μ(D_c M D_r^{-1}) = μ(M) when D commutes with Δ (Δ D_c = D_r Δ).
    bs = BlockStructure(spec)
    rng = np.random.default_rng(seed)
    M = _stack(bs, 16, seed)
    dc, dr = _structured_scaling(bs, rng)
    Ms = dc @ M @ np.linalg.inv(dr)
    a, b = _sweep(bs, M), _sweep(bs, Ms)
    np.testing.assert_allclose(b.upper, a.upper, rtol=1e-4, atol=1e-9 * a.upper.max())
    # The Δ certifying the lower bound of M maps to one of the same norm for the scaled matrix.
    pos = a.lower > 0
    mapped = dr @ a.delta[pos] @ np.linalg.inv(dc)
    layout = layout_of(bs)
    np.testing.assert_allclose(block_norms(layout, mapped).max(axis=1), 1 / a.lower[pos], rtol=1e-8)
    assert np.all(singular_residual(Ms[pos], mapped) <= 1e-7)
    # The lower bounds of M and of the scaled matrix are bounds of the same μ, so each lies
    # below both upper bounds. (Their values need not agree: the lower bound is a local search
    # from scaling-dependent starts; seed 142451 of a 4-block complex structure found 1.5555
    # for the scaled matrix against 1.5366 for M at one frequency.)
    top = np.minimum(a.upper, b.upper) * (1 + 1e-6) + 1e-12
    assert np.all(a.lower <= top) and np.all(b.lower <= top)


@pytest.mark.xfail(strict=True, reason="the fast mixed upper bound is converged to ~1e-3, not "
                   "1e-4, on this three-real-scalar stack (mussv's schedule, BFGS at the first "
                   "temperature then Newton path-following, leaves 1.2e-3 between M and the "
                   "scaled M at one frequency, 8.5e-4 above the full BFGS schedule and polish "
                   "for M, which leave 3.1e-4; both lie below the LMI route's bound, whose "
                   "scalings are boxed: the optimal G is far out; issue 13 part 4): remove this "
                   "mark when the optimiser converges")
def test_upper_bound_invariance_on_three_real_scalars_is_converged():
    # found by hypothesis (seed 1): at two of 16 frequencies the upper bound of the scaled M
    # differs from M's by 4.5e-4 and 1e-4 relative; the LMI route differs from the fast bound
    # by 2.4e-4 and 4.4e-4 on the same two matrices
    bs = BlockStructure([("real", 1), ("real", 1), ("real", 1)])
    rng = np.random.default_rng(1)
    M = _stack(bs, 16, 1)
    dc, dr = _structured_scaling(bs, rng)
    a, b = _sweep(bs, M), _sweep(bs, dc @ M @ np.linalg.inv(dr))
    np.testing.assert_allclose(b.upper, a.upper, rtol=1e-4)


@settings(max_examples=15, deadline=None)
@given(spec=optimal_structures, seed=st.integers(0, 2**31 - 1), alpha=st.floats(0.01, 100.0))
def test_homogeneity(spec, seed, alpha):
    # μ(αM) = |α| μ(M): any complex α for complex structures, real α with real blocks.
    bs = BlockStructure(spec)
    M = _stack(bs, 16, seed)
    base = _sweep(bs, M)
    factors = [alpha, -alpha] + ([alpha * np.exp(1j * (seed % 7))] if bs.is_complex else [])
    for f in factors:
        r = _sweep(bs, f * M)
        np.testing.assert_allclose(
            r.upper, abs(f) * base.upper, rtol=1e-4, atol=1e-9 * abs(f) * base.upper.max()
        )
        assert np.all(r.lower <= r.upper * (1 + 1e-9) + 1e-12)
    scaled = _sweep(bs, alpha * M)
    if bs.is_complex:  # the complex lower bound is deterministic up to rounding: it scales too
        np.testing.assert_allclose(
            scaled.lower, alpha * base.lower, rtol=1e-6, atol=1e-9 * alpha * base.upper.max()
        )
    # Whatever the search finds, the Δ certifying lower(M), divided by α, certifies α·lower(M).
    pos = base.lower > 0
    layout = layout_of(bs)
    mapped = base.delta[pos] / alpha
    np.testing.assert_allclose(
        block_norms(layout, mapped).max(axis=1), 1 / (alpha * base.lower[pos]), rtol=1e-9
    )
    assert np.all(singular_residual(alpha * M[pos], mapped) <= 1e-8)
    assert np.all(alpha * base.lower <= scaled.upper * (1 + 1e-6) + 1e-12)


@pytest.mark.parametrize(
    "spec",
    [
        [("full", 1, 1), ("full", 1, 1)],
        [("full", 2, 2), ("full", 1, 2)],
        [("full", 2, 1), ("full", 1, 1), ("full", 2, 2)],
        [("complex", 1), ("complex", 1), ("complex", 1)],
    ],
)
def test_upper_equals_lower_for_up_to_three_complex_full_blocks(spec):
    # The D-scaling bound is exact for ≤ 3 full complex blocks (Doyle 1982): both bounds meet.
    bs = BlockStructure(spec)
    M = _stack(bs, 200, 7)
    res = _sweep(bs, M)
    np.testing.assert_allclose(res.lower, res.upper, rtol=1e-3)


@pytest.mark.parametrize("k", [1, 2, 3])
def test_real_mu_brute_force(k):
    # Exact real μ by a search over the δ box (tests/_mu_reference.py) lies between the bounds,
    # and the lower bound reaches it within 1 %.
    rng = np.random.default_rng(100 + k)
    count = {1: 6, 2: 8, 3: 4}[k]
    for _ in range(count):
        M = rng.normal(size=(k, k)) + 1j * rng.normal(size=(k, k))
        r = mu_bounds(M, [("real", 1)] * k)
        exact = real_mu_brute(M, radius=4.0 / max(r.upper, 1e-12)) if r.upper > 0 else 0.0
        assert r.lower <= exact * (1 + 1e-6) + 1e-12
        assert exact <= r.upper * (1 + 1e-6) + 1e-12
        assert r.lower >= 0.99 * exact


MIXED = [
    [("real", 1), ("real", 1), ("full", 1, 2)],
    [("real", 2), ("complex", 1), ("full", 2, 1)],
    [("real", 1), ("repeated", 2), ("full", 1, 1)],
    [("real", 1), ("real", 1), ("real", 1)],
    [("complex", 1), ("full", 2, 2), ("real", 1)],
]


@pytest.mark.parametrize("spec", MIXED)
def test_fast_upper_matches_lmi(spec):
    bs = BlockStructure(spec)
    M = _stack(bs, 2, 11)
    for m in M:
        fast = mu_bounds(m, bs, polish=False)
        lmi = lmi_upper_bound(m, bs)
        assert fast.upper == pytest.approx(lmi.upper, rel=1e-4)
        assert fast.lower <= lmi.upper * (1 + 1e-6)


def test_lmi_method_returns_its_certificate():
    bs = BlockStructure([("real", 1), ("full", 1, 2)])
    M = _stack(bs, 1, 3)[0]
    r = mu_bounds(M, bs, method="lmi")
    lmi = M.conj().T @ r.D @ M + 1j * (r.G @ M - M.conj().T @ r.G.conj().T) - r.upper**2 * r.D_right
    assert np.max(np.linalg.eigvalsh(0.5 * (lmi + lmi.conj().T))) <= 1e-6 * r.upper**2
    assert r.method == "lmi" and r.lower <= r.upper * (1 + 1e-6)
