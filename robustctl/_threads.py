"""BLAS thread control around small dense kernels.

The matrices in this package are small (tens of states). With OpenBLAS's default of one thread per
core, SLICOT and LAPACK calls on them spent most of their time in thread hand-offs: measured 4-170x
slower with two threads than with one on this 2-core machine (issue 4). :func:`single_blas_thread`
limits BLAS to one thread for the duration of a block and restores the previous setting after.

Vectorised stacks (one matrix per frequency) are split instead into chunks (:func:`stack_chunks`)
that run on threads of this process (:func:`map_chunks`): numpy's stacked LAPACK and matmul
kernels release the GIL, and each thread's BLAS calls stay single-threaded. The chunks depend on
the stack's shape only, never on the number of threads, so every machine computes the same
numbers.
"""

from __future__ import annotations

import contextlib
import functools
import itertools
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import ParamSpec, TypeVar

__all__ = ["chunk_slices", "map_chunks", "single_blas_thread", "stack_chunks",
           "with_single_blas_thread", "worker_threads"]

P = ParamSpec("P")
R = TypeVar("R")

_depth = 0


@functools.cache
def _controller():  # building it scans the loaded libraries once (a few ms)
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


@contextlib.contextmanager
def single_blas_thread() -> Iterator[None]:
    """Run the block with BLAS limited to one thread (re-entrant; nested uses cost nothing)."""
    global _depth
    if _depth:
        _depth += 1
        try:
            yield
        finally:
            _depth -= 1
        return
    ctrl = _controller()
    if all(info.get("num_threads", 1) <= 1 for info in ctrl.select(user_api="blas").info()):
        yield
        return
    with ctrl.limit(limits=1, user_api="blas"):
        _depth += 1
        try:
            yield
        finally:
            _depth -= 1


def with_single_blas_thread(func: Callable[P, R]) -> Callable[P, R]:
    """Decorator form of :func:`single_blas_thread`."""

    @functools.wraps(func)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        with single_blas_thread():
            return func(*args, **kwargs)

    return wrapper


_THREADS_ENV = "ROBUSTCTL_THREADS"


def worker_threads() -> int:
    """Threads :func:`map_chunks` may use: ``$ROBUSTCTL_THREADS`` if set, else the CPUs this
    process may run on (a report's worker processes set it to 1: they already fill the cores)."""
    env = os.environ.get(_THREADS_ENV, "").strip()
    if env:
        try:
            return max(int(env), 1)
        except ValueError:
            return 1
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # pragma: no cover - not on Linux
        return max(os.cpu_count() or 1, 1)


def chunk_slices(n: int, size: int) -> list[slice]:
    """``n`` rows cut into ``max(n // size, 1)`` nearly equal consecutive slices."""
    k = max(n // max(int(size), 1), 1)
    edges = [round(i * n / k) for i in range(k + 1)]
    return [slice(a, b) for a, b in itertools.pairwise(edges)]


# A chunk of a stack of n×n matrices holds at least _STACK_ROWS of them, and enough that its
# stacked kernels (about rows·n³ flops per step) outweigh the Python overhead of one optimisation
# step: in a report worker, on one thread, every extra chunk pays that overhead again. A stack is
# cut only when it holds two chunks: 8×8 matrices stay in one piece up to 1563 frequencies, 18×18
# ones are cut every ~69 (300 frequencies: 4 chunks of 75).
_STACK_ROWS = 64
_STACK_WORK = 400_000


def stack_chunks(n: int, size: int) -> list[slice]:
    """The chunks of a stack of ``n`` matrices of size ``size`` (see :func:`chunk_slices`)."""
    rows = max(_STACK_ROWS, -(-_STACK_WORK // max(int(size), 1) ** 3))
    return chunk_slices(n, rows)


def map_chunks(func: Callable[[slice], R], chunks: Sequence[slice]) -> list[R]:
    """``[func(c) for c in chunks]``, on up to :func:`worker_threads` threads, in chunk order.

    ``func`` must only read shared data. BLAS is held to one thread (the limit is process-wide,
    so it covers the pool's threads) for as long as they run.
    """
    threads = min(worker_threads(), len(chunks))
    if threads <= 1:
        return [func(c) for c in chunks]
    with single_blas_thread(), ThreadPoolExecutor(threads, thread_name_prefix="robustctl") as ex:
        return list(ex.map(func, chunks))
