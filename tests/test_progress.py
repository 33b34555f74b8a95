"""robustctl.progress: one line format, a bar only on a terminal, verbose=False silent."""

from __future__ import annotations

import io
import logging
import re
import sys

import control as ct
import numpy as np
import pytest

from robustctl.dk import musyn
from robustctl.errors import InvalidOptionError
from robustctl.lpv import PolytopicSystem, lpv_hinfsyn
from robustctl.mu import mussv
from robustctl.progress import Progress, log_progress

LOG = logging.getLogger("robustctl.test")
CLEAR = "\r\x1b[K"
# "robustctl.<module>: <message>": the one style of every printed line
LINE = re.compile(r"^robustctl(\.\w+)+: \S")


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


class _Pipe(io.StringIO):
    def isatty(self) -> bool:
        return False


def _stderr(monkeypatch, kind):
    # swapped inside the test: pytest's capture resets sys.stderr when the call phase starts
    stream = kind()
    monkeypatch.setattr(sys, "stderr", stream)
    return stream


def test_message_lines_in_one_format_and_no_bar_off_a_terminal(monkeypatch):
    pipe = _stderr(monkeypatch, _Pipe)
    log_progress(LOG, "alone", verbose=True)
    with Progress(LOG, 3, verbose=True, label="demo", unit="steps") as progress:
        for k in range(1, 4):
            progress.step(f"step {k}/3 μ = {k / 2:.2f}")
        progress.note("a note")
    assert pipe.getvalue().splitlines() == [
        "robustctl.test: alone",
        "robustctl.test: step 1/3 μ = 0.50",
        "robustctl.test: step 2/3 μ = 1.00",
        "robustctl.test: step 3/3 μ = 1.50",
        "robustctl.test: a note",
    ]
    assert "\r" not in pipe.getvalue()


def test_steps_without_message_print_a_status_line_every_tenth(monkeypatch):
    pipe = _stderr(monkeypatch, _Pipe)
    with Progress(LOG, 25, verbose=True, label="sweep", unit="tasks") as progress:
        for k in range(25):
            progress.step(postfix=f"{k // 10} failed")
    lines = pipe.getvalue().splitlines()
    # 25 tasks: the first step at or past each tenth (3, 5, 8, ..., 25), and the last one
    counts = [int(re.search(r"(\d+)/25 tasks", line).group(1)) for line in lines]
    assert counts == [3, 5, 8, 10, 13, 15, 18, 20, 23, 25]
    assert lines[-1].startswith("robustctl.test: sweep: 25/25 tasks, 2 failed, ")
    assert all(LINE.match(line) for line in lines)


def test_bar_on_a_terminal_with_messages_above_it(monkeypatch):
    terminal = _stderr(monkeypatch, _Terminal)
    with Progress(LOG, 2, verbose=True, label="musyn", unit="iterates") as progress:
        progress.step("iteration 0/1")
        progress.step("iteration 1/1")
    out = terminal.getvalue()
    # each message erases the bar, takes its own line, and the bar is redrawn under it
    assert f"{CLEAR}robustctl.test: iteration 0/1\n{CLEAR}musyn |" in out
    assert f"{CLEAR}robustctl.test: iteration 1/1\n{CLEAR}musyn |" in out
    # the bar's last state stays on screen, full, on its own line
    assert out.endswith("| 2/2 iterates, " + out.rsplit(", ", 1)[1])
    assert out.endswith(" s\n") and ("#" * 24) in out.rsplit(CLEAR, 1)[1]
    # what remains on screen: the two messages, then the finished bar
    screen = [part.rsplit(CLEAR, 1)[-1] for part in out.split("\n")[:-1]]
    assert screen[:2] == ["robustctl.test: iteration 0/1", "robustctl.test: iteration 1/1"]
    assert screen[2].startswith("musyn |" + "#" * 24 + "| 2/2 iterates")


def test_nested_bar_hands_the_line_back_to_the_outer_one(monkeypatch):
    terminal = _stderr(monkeypatch, _Terminal)
    with Progress(LOG, 2, verbose=True, label="outer") as outer:
        with Progress(LOG, 1, verbose=True, label="inner") as inner:
            inner.step()
        after_inner = len(terminal.getvalue())
        outer.step()
    tail = terminal.getvalue()[after_inner:]
    assert "inner" not in tail and "outer |" in tail
    # the inner bar's final state was left on its own line before the outer one came back
    assert re.search(r"inner \|#{24}\| 1/1, [\d.]+ s\n" + re.escape(CLEAR) + "outer",
                     terminal.getvalue())


def test_verbose_false_is_silent_on_terminal_and_pipe(monkeypatch):
    for stream in (_Terminal(), _Pipe()):
        monkeypatch.setattr(sys, "stderr", stream)
        log_progress(LOG, "hidden", verbose=False)
        with Progress(LOG, 4, verbose=False, label="quiet") as progress:
            for _ in range(4):
                progress.step()
            progress.step("hidden too")
        assert stream.getvalue() == ""


def test_records_at_debug_when_quiet_and_info_when_verbose(caplog, monkeypatch):
    pipe = _stderr(monkeypatch, _Pipe)
    with caplog.at_level(logging.DEBUG, logger="robustctl.test"):
        log_progress(LOG, "quiet one", verbose=False)
    assert [(r.levelno, r.getMessage()) for r in caplog.records] == [(logging.DEBUG, "quiet one")]
    assert pipe.getvalue() == ""
    caplog.clear()
    # verbose=True is an explicit request: printed and recorded even with the logger at WARNING
    caplog.set_level(logging.DEBUG)  # the capturing handler sees everything that reaches it
    LOG.setLevel(logging.WARNING)
    try:
        log_progress(LOG, "loud one", verbose=True)
    finally:
        LOG.setLevel(logging.NOTSET)
    assert [(r.levelno, r.name, r.getMessage()) for r in caplog.records] == [
        (logging.INFO, "robustctl.test", "loud one")
    ]
    assert pipe.getvalue() == "robustctl.test: loud one\n"


def test_an_application_handler_on_stderr_prints_the_message_once(monkeypatch):
    pipe = _stderr(monkeypatch, _Pipe)
    handler = logging.StreamHandler(sys.stderr)  # as logging.basicConfig(level=INFO) makes
    handler.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
    root = logging.getLogger()
    root.addHandler(handler)
    try:
        log_progress(LOG, "once", verbose=True)
        handler.setLevel(logging.WARNING)  # this handler does not show INFO: we print it
        log_progress(LOG, "ours", verbose=True)
    finally:
        root.removeHandler(handler)
    assert pipe.getvalue().splitlines() == ["INFO robustctl.test: once", "robustctl.test: ours"]


@pytest.mark.parametrize("total", [-1, 2.5, True, "3"])
def test_bad_total_is_named(total):
    with pytest.raises(InvalidOptionError, match=r"total must be a non-negative integer.*got"):
        Progress(LOG, total, verbose=False, label="x")


def test_records_name_the_calling_line(caplog, monkeypatch):
    _stderr(monkeypatch, _Pipe)
    caplog.set_level(logging.DEBUG, logger="robustctl.test")
    log_progress(LOG, "quiet", verbose=False)
    log_progress(LOG, "loud", verbose=True)
    assert [(r.filename, r.funcName) for r in caplog.records] == [
        ("test_progress.py", "test_records_name_the_calling_line")
    ] * 2


# --- the library's long computations follow the rule, on tiny problems ---

def _musyn_tiny(verbose):
    # the musyn docstring's problem: G = 1/(s + 1), complex input uncertainty of weight 0.5
    P = ct.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[0.0], [0.5], [-1.0]],
              [[0.0, 0.0, 0.5], [0.0, 0.5, 0.0], [0.0, -1.0, 0.0]])
    return musyn(P, [("complex", 1)], 1, 1, omega=np.logspace(-2, 2, 20), max_iter=1,
                 verbose=verbose)


def _mussv_tiny(verbose):
    return mussv(ct.ss([[-1.0]], [[1.0]], [[2.0]], [[0.0]]), [("complex", 1)], [0.0, 1.0],
                 verbose=verbose)


def _lpv_tiny(verbose):
    # x' = a x + w + u, z = (x, u), y = x + w, with a in [-2, -1]: two vertices
    D = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    vertices = [ct.ss([[a]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], D) for a in (-1.0, -2.0)]
    return lpv_hinfsyn(PolytopicSystem(vertices, [[0.0], [1.0]]), 1, 1, verbose=verbose)


@pytest.mark.parametrize("run", [_mussv_tiny, _lpv_tiny], ids=["mussv", "lpv_hinfsyn"])
def test_quiet_by_default_and_one_line_style_when_verbose(run, capsys):
    run(False)
    assert capsys.readouterr() == ("", "")
    run(True)
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert out == "" and lines and all(LINE.match(line) for line in lines), err


def test_musyn_quiet_by_default_and_one_line_per_iterate_when_verbose(capsys):
    _musyn_tiny(False)
    assert capsys.readouterr() == ("", "")
    res = _musyn_tiny(True)
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == len(res.iterations)  # no hinfsyn bisection or mussv lines in between
    for line, it in zip(lines, res.iterations, strict=True):
        assert line.startswith(f"robustctl.dk: iteration {it.index}/1: ")
        assert f"peak μ upper {it.peak_mu_upper:.4f}" in line
