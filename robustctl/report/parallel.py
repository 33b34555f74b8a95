"""Running a report's section groups in worker processes (``Report.build(jobs=N)``).

A report's sections fall into groups (``Report(groups=...)``): the sections of a group share one
context and run in order, and no group needs another's results. Groups therefore run in
separate processes, at most ``jobs`` at a time, and the report is the same as a build in one
process: every group gets a fresh context in both, and a section sees the same context state.

Each worker runs in a process started with ``spawn`` (a fresh interpreter: no BLAS thread pool or
lock is inherited in an unknown state). Its stderr lines (progress messages, all plain: a child
draws no bar) and one message per finished section come back through one queue, so that the
parent prints them above its own bar and advances it section by section. A section's figures
come back pickled and the parent draws them, so that their drawing overlaps the workers'
computations. A failure stops the
other processes and is raised in the parent as :class:`SectionFailed` with the section's own
exception where it can be pickled (its type name and message otherwise).
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import queue as _queue
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ..progress import write_line
from ._common import save_figure_map
from .section import SectionFailed

__all__ = ["RemoteSectionError", "run_groups"]

# seconds between checks that the worker processes are alive while no message arrives
_POLL = 0.2


class RemoteSectionError(RuntimeError):
    """A section's exception in a worker process that could not be sent back as it was."""


class _QueueStream:
    """A text stream that sends each complete line to the parent (``("line", text)``)."""

    def __init__(self, channel) -> None:
        self._channel = channel
        self._buffer = ""

    def write(self, text: str) -> int:
        self._buffer += text
        *lines, self._buffer = self._buffer.split("\n")
        for line in lines:
            line = line.rsplit("\r", 1)[-1].replace("\x1b[K", "")
            if line:
                self._channel.put(("line", line))
        return len(text)

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return False


def _sendable(exc: BaseException) -> BaseException:
    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:  # a custom exception whose constructor pickling cannot replay
        return RemoteSectionError(f"{type(exc).__name__}: {exc}")


def draw_figures(sid: str, record: dict[str, Any], figures: bytes | None, tmp: Path) -> None:
    """Write a worker's pickled figures of section ``sid`` (in the parent); time them."""
    if figures is None:
        return
    t0 = time.perf_counter()
    try:
        save_figure_map(pickle.loads(figures), tmp / "figures", prefix=f"{sid}-")
    except Exception as exc:
        raise SectionFailed(sid, exc) from exc
    record["figures_time_s"] = round(record["figures_time_s"] + time.perf_counter() - t0, 3)


def _run_group(report: Any, index: int, sids: Sequence[str], tmp: Path, quick: bool,
               verbose: bool, channel) -> bool:
    """Run the sections ``sids`` with one context, reporting each; False after a failure."""
    try:
        context = report.new_context()
        for sid in sids:
            record, summary, figures = report._build_section(
                sid, tmp, quick=quick, verbose=verbose, context=context, defer_figures=True
            )
            channel.put(("section", sid, record, summary, figures))
    except SectionFailed as exc:
        channel.put(("failed", exc.section_id, _sendable(exc.cause), traceback.format_exc()))
        return False
    except KeyboardInterrupt:
        channel.put(("interrupted", index))
        return False
    except BaseException as exc:  # the context factory, or the worker itself
        channel.put(("error", index, _sendable(exc), traceback.format_exc()))
        return False
    finally:
        sys.stderr.flush()
        channel.put(("end", index))
    return True


def _worker_main(report: Any, tmp: Path, quick: bool, verbose: bool, tasks, channel) -> None:
    """Worker process: run the groups taken from ``tasks`` until it sends ``None``."""
    # the workers already fill the cores: vectorised stacks run in this thread
    # (robustctl._threads.map_chunks), unless the user asked otherwise
    os.environ.setdefault("ROBUSTCTL_THREADS", "1")
    sys.stderr = _QueueStream(channel)
    while (task := tasks.get()) is not None:
        index, sids = task
        if not _run_group(report, index, sids, tmp, quick, verbose, channel):
            return


def run_groups(
    report: Any,
    groups: Sequence[Sequence[str]],
    tmp: Path,
    *,
    quick: bool,
    verbose: bool,
    jobs: int,
    on_section: Callable[[str, dict[str, Any], str], None],
) -> None:
    """Run ``groups`` in ``min(jobs, len(groups))`` worker processes.

    ``on_section(sid, record, summary)`` is called in this process as each section finishes.
    A worker takes the next group when it is free, so groups start in the order given (put the
    longest first); each worker imports the libraries once. Raises what the first failing
    group raised: :class:`SectionFailed`, :class:`KeyboardInterrupt`, or the context factory's
    :class:`RobustCtlError`.
    """
    from ..errors import RobustCtlError
    ctx = multiprocessing.get_context("spawn")
    channel, tasks = ctx.Queue(), ctx.Queue()
    for task in enumerate(groups):
        tasks.put((task[0], tuple(task[1])))
    workers = [
        ctx.Process(target=_worker_main, args=(report, tmp, quick, verbose, tasks, channel),
                    name=f"robustctl-report-{k}", daemon=True)
        for k in range(min(jobs, len(groups)))
    ]
    for _ in workers:
        tasks.put(None)
    for proc in workers:
        proc.start()
    left = set(range(len(groups)))
    failure: BaseException | None = None
    try:
        while left and failure is None:
            try:
                message = channel.get(timeout=_POLL)
            except _queue.Empty:
                dead = [p for p in workers if not p.is_alive() and p.exitcode not in (0, None)]
                if dead:
                    failure = RobustCtlError(
                        f"report {report.name!r}: a worker process died (exit code "
                        f"{dead[0].exitcode}) while running sections; build with jobs=1 "
                        "(robustctl report --jobs 1) to see the cause"
                    )
                continue
            kind = message[0]
            if kind == "line":
                write_line(message[1])
            elif kind == "section":
                sid, record, summary, figures = message[1:]
                draw_figures(sid, record, figures, tmp)
                on_section(sid, record, summary)
            elif kind == "end":
                left.discard(message[1])
            elif kind == "failed":
                failure = SectionFailed(message[1], message[2])
            elif kind == "interrupted":
                failure = KeyboardInterrupt()
            else:  # "error": the context factory or the worker itself
                failure = message[2]
    except KeyboardInterrupt as exc:
        failure = exc
    finally:
        for proc in workers:
            if failure is not None and proc.is_alive():
                proc.terminate()
            proc.join()
        for q in (channel, tasks):
            q.close()
            q.join_thread()
    if failure is not None:
        raise failure from getattr(failure, "cause", None)
