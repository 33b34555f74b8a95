"""robustctl._threads: chunked stacks on threads give the numbers of one thread."""

from __future__ import annotations

import numpy as np
import pytest

from robustctl import _threads
from robustctl._threads import chunk_slices, map_chunks, stack_chunks, worker_threads
from robustctl.mu import upper as _upper
from robustctl.mu.layout import layout_of
from robustctl.uncertain import BlockStructure


@pytest.mark.parametrize(("n", "size"), [(1, 64), (63, 64), (128, 64), (300, 64), (501, 64),
                                         (7, 1)])
def test_chunk_slices_cover_the_rows_in_order(n, size):
    chunks = chunk_slices(n, size)
    rows = np.concatenate([np.arange(n)[c] for c in chunks])
    assert np.array_equal(rows, np.arange(n))
    assert len(chunks) == max(n // size, 1)
    lengths = [c.stop - c.start for c in chunks]
    assert max(lengths) - min(lengths) <= 1


def test_small_matrices_stay_in_one_chunk_large_ones_are_cut():
    # one chunk costs the per-step overhead once: SCARA-size stacks are not cut
    assert len(stack_chunks(500, 6)) == 1
    assert len(stack_chunks(1563, 8)) == 1
    assert len(stack_chunks(1564, 8)) == 2
    assert len(stack_chunks(300, 18)) == 4
    assert len(stack_chunks(127, 40)) == 1


def test_worker_threads_reads_the_environment(monkeypatch):
    monkeypatch.setenv("ROBUSTCTL_THREADS", "3")
    assert worker_threads() == 3
    monkeypatch.setenv("ROBUSTCTL_THREADS", "0")
    assert worker_threads() == 1
    monkeypatch.setenv("ROBUSTCTL_THREADS", "many")
    assert worker_threads() == 1
    monkeypatch.delenv("ROBUSTCTL_THREADS")
    assert worker_threads() >= 1


def test_map_chunks_keeps_the_chunk_order(monkeypatch):
    monkeypatch.setenv("ROBUSTCTL_THREADS", "2")
    chunks = chunk_slices(1000, 64)
    out = map_chunks(lambda c: np.arange(1000)[c].sum(), chunks)
    assert out == [np.arange(1000)[c].sum() for c in chunks]


def _mixed_stack(n, seed=0):
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(n, 4, 4)) + 1j * rng.normal(size=(n, 4, 4))
    blocks = BlockStructure([("real", 1), ("real", 1), ("full", 2, 2)])
    return layout_of(blocks), M


@pytest.mark.parametrize("newton", [False, True])
def test_upper_bound_is_the_same_on_one_thread_and_two(monkeypatch, newton):
    # 130 matrices: two chunks of 65 (4×4 matrices are cut here only because the work floor is
    # lifted); the chunks depend on the stack only, so the bound and scalings are bit for bit
    # those of the chunks solved one after the other
    monkeypatch.setattr(_threads, "_STACK_WORK", 0)
    layout, M = _mixed_stack(130)
    monkeypatch.setenv("ROBUSTCTL_THREADS", "1")
    one = _upper.upper_bound(layout, M, newton=newton)
    monkeypatch.setenv("ROBUSTCTL_THREADS", "2")
    two = _upper.upper_bound(layout, M, newton=newton)
    for field in ("upper", "theta", "g_scale", "top"):
        assert np.array_equal(getattr(one, field), getattr(two, field))
    halves = [_upper.upper_bound(layout, M[c], newton=newton) for c in chunk_slices(130, 64)]
    assert np.array_equal(one.upper, np.concatenate([h.upper for h in halves]))


@pytest.mark.parametrize("structure", ["mixed", "complex"])
def test_lower_bound_is_that_of_one_pass_over_the_stack(monkeypatch, structure):
    # every random number is drawn for the whole stack first: chunks on two threads give the
    # bounds and perturbations of the stack in one piece, bit for bit
    from robustctl.mu import lower as _lower

    monkeypatch.setattr(_threads, "_STACK_WORK", 0)
    layout, M = _mixed_stack(140, seed=3)
    if structure == "complex":
        layout = layout_of(BlockStructure([("complex", 1), ("complex", 1), ("full", 2, 2)]))
    monkeypatch.setenv("ROBUSTCTL_THREADS", "2")
    chunked = _lower.lower_bound(layout, M, rng=np.random.default_rng(1), restarts=3)
    monkeypatch.setattr(_threads, "_STACK_ROWS", 10**6)
    whole = _lower.lower_bound(layout, M, rng=np.random.default_rng(1), restarts=3)
    assert np.array_equal(chunked.lower, whole.lower)
    assert np.array_equal(chunked.pool_delta, whole.pool_delta)
    assert np.all(chunked.lower > 0)
