"""Progress of long computations: one logger hierarchy, one line format, one bar.

Every long loop in robustctl reports through a logger of the ``robustctl`` hierarchy, named for
its module (``robustctl.dk``, ``robustctl.mu``, ``robustctl.lpv``, ``robustctl.report``, ...),
and takes ``verbose=False``. The rule, the same for every function (docs/conventions.md,
"Progress and logging"):

- ``verbose=False`` (the default): the messages are ``DEBUG`` records and nothing is printed,
  unless the application's :mod:`logging` configuration shows ``DEBUG`` records of
  ``robustctl``;
- ``verbose=True``: the messages are ``INFO`` records, and they are also printed on stderr as
  ``robustctl.dk: iteration 2/5: ...``. A loop of known length (:class:`Progress`) draws a bar
  when stderr is a terminal; its messages are printed above the bar. When stderr is not a
  terminal there is no bar; a loop without messages (a sweep) then prints a status line every
  tenth of its length.

The command line (``robustctl report``, ``robustctl sweep``) turns ``verbose`` on.
"""

from __future__ import annotations

import logging
import math
import numbers
import shutil
import sys
import time
from typing import Any, TextIO

from .errors import InvalidOptionError

__all__ = ["Progress", "log_progress", "write_line"]

_CLEAR = "\r\x1b[K"  # back to the start of the line and erase it
_BAR_WIDTH = 24
# the bars being drawn, innermost last: only the innermost one is on screen
_BARS: list[Progress] = []


def _on_terminal(stream: TextIO) -> bool:
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False


def write_line(line: str) -> None:
    """Write ``line`` on stderr, above the bar being drawn there (if any).

    For lines that are already formatted (a worker process's progress messages).
    """
    stream = sys.stderr
    if stream is None:  # no console at all (pythonw)
        return
    bar = _BARS[-1] if _BARS and _BARS[-1].stream is stream else None
    stream.write((_CLEAR if bar else "") + line + "\n")
    if bar:
        bar.draw()
    stream.flush()


def log_progress(logger: logging.Logger, message: str, *, verbose: bool) -> None:
    """Report one progress message of a computation that takes ``verbose``.

    ``verbose=True``: an ``INFO`` record, printed on stderr as ``<logger name>: <message>``
    whatever the logging configuration; ``verbose=False``: a ``DEBUG`` record, printed only if
    the logging configuration shows it.

    Parameters
    ----------
    logger : logging.Logger
        The module's logger, ``logging.getLogger("robustctl.<module>")``.
    message : str
        The message, already formatted.
    verbose : bool
        The caller's ``verbose`` option.

    Examples
    --------
    >>> import logging
    >>> log_progress(logging.getLogger("robustctl.demo"), "not shown", verbose=False)
    """
    if not verbose:
        logger.debug("%s", message, stacklevel=2)  # the record names our caller's line
        return
    # handled directly, past the logger's level: verbose=True is an explicit request, and the
    # record still reaches the application's handlers at INFO
    path, line, func, _ = logger.findCaller(stacklevel=2)
    record = logger.makeRecord(logger.name, logging.INFO, path, line, "%s", (message,), None, func)
    logger.handle(record)
    if not _shown_on_stderr(logger, record):  # else the application's handler printed it
        write_line(f"{logger.name}: {message}")


def _shown_on_stderr(logger: logging.Logger, record: logging.LogRecord) -> bool:
    """Whether a handler of the application's logging configuration writes ``record`` on stderr.

    (``logging.basicConfig(level=logging.INFO)`` with ``verbose=True`` would otherwise show each
    message twice.)
    """
    streams = {id(sys.stderr), id(sys.__stderr__)}
    current: logging.Logger | None = logger
    while current is not None:
        for handler in current.handlers:
            if (isinstance(handler, logging.StreamHandler)
                    and id(getattr(handler, "stream", None)) in streams
                    and record.levelno >= handler.level and handler.filter(record)):
                return True
        current = current.parent if current.propagate else None
    return False


class Progress:
    """Progress of a loop of ``total`` steps: a bar on a terminal, log lines otherwise.

    Use it as a context manager; :meth:`step` after each step, :meth:`note` for a message that
    does not advance the loop. Messages follow :func:`log_progress`. With ``verbose=True`` and
    stderr a terminal a bar ``label |#####-----| 3/10 2.4 s`` is redrawn after every step and
    left on screen at the end; otherwise steps without a message log a status line every tenth
    of ``total``.

    Parameters
    ----------
    logger : logging.Logger
        The module's logger, ``logging.getLogger("robustctl.<module>")``.
    total : int
        Number of steps (>= 0).
    verbose : bool
        The caller's ``verbose`` option.
    label : str
        What the loop does, shown in the bar and the status lines.
    unit : str
        What a step is, shown after the count (e.g. ``"tasks"``).

    Raises
    ------
    InvalidOptionError
        ``total`` is not a non-negative integer.

    Examples
    --------
    >>> import logging
    >>> with Progress(logging.getLogger("robustctl.demo"), 3, verbose=False, label="demo") as p:
    ...     for k in range(3):
    ...         p.step(f"step {k + 1}/3 done")
    >>> p.done, p.status()[:11]
    (3, 'demo: 3/3, ')
    """

    def __init__(
        self, logger: logging.Logger, total: int, *, verbose: bool, label: str, unit: str = ""
    ) -> None:
        if isinstance(total, bool) or not isinstance(total, numbers.Integral) or total < 0:
            raise InvalidOptionError(
                f"Progress: total must be a non-negative integer (the number of steps), got "
                f"{total!r}; pass len() of what the loop runs over"
            )
        self.logger, self.total, self.verbose = logger, int(total), bool(verbose)
        self.label, self.unit = label, unit
        self.done, self.postfix = 0, ""
        self.stream: TextIO | None = None  # where the bar is drawn, while it is
        self._start = time.perf_counter()
        self._next_line = 0.1

    def __enter__(self) -> Progress:
        self._start = time.perf_counter()
        if self.verbose and _on_terminal(sys.stderr):
            self.stream = sys.stderr
            _BARS.append(self)
            self.draw()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def status(self) -> str:
        """``label: done/total unit, postfix, elapsed``: the text of the status lines."""
        return f"{self.label}: {self._counts()}"

    def _counts(self) -> str:
        count = f"{self.done}/{self.total}" + (f" {self.unit}" if self.unit else "")
        extra = f", {self.postfix}" if self.postfix else ""
        return f"{count}{extra}, {time.perf_counter() - self._start:.1f} s"

    def step(self, message: str | None = None, *, n: int = 1, postfix: str | None = None) -> None:
        """Advance by ``n`` steps; log ``message`` if given; ``postfix``: the status's new tail."""
        self.done += n
        if postfix is not None:
            self.postfix = postfix
        if message is not None:
            log_progress(self.logger, message, verbose=self.verbose)
        if self.stream is not None:
            if message is None:  # else printing the message redrew it
                self.draw()
        elif message is None and self.total and (
            self.done / self.total >= self._next_line or self.done >= self.total
        ):
            log_progress(self.logger, self.status(), verbose=self.verbose)
            self._next_line = math.floor(self.done / self.total * 10 + 1) / 10

    def set_postfix(self, postfix: str) -> None:
        """Replace the status's tail (e.g. what runs now) and redraw the bar."""
        self.postfix = postfix
        self.draw()

    def note(self, message: str) -> None:
        """Log ``message`` without advancing."""
        log_progress(self.logger, message, verbose=self.verbose)

    def draw(self) -> None:
        """Redraw the bar (only while it is the innermost one on its terminal)."""
        if self.stream is None or not _BARS or _BARS[-1] is not self:
            return
        frac = min(self.done / self.total, 1.0) if self.total else 1.0
        filled = round(_BAR_WIDTH * frac)
        line = f"{self.label} |{'#' * filled}{'-' * (_BAR_WIDTH - filled)}| {self._counts()}"
        width = shutil.get_terminal_size((80, 24)).columns - 1
        self.stream.write(_CLEAR + line[:width])
        self.stream.flush()

    def close(self) -> None:
        """Leave the bar's last state on its own line; the enclosing bar takes over."""
        if self.stream is None:
            return
        self.draw()
        self.stream.write("\n")
        self.stream.flush()
        _BARS.remove(self)
        self.stream = None
        if _BARS:
            _BARS[-1].draw()
