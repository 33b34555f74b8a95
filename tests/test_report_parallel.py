"""Report groups and the parallel build: the same report with ``jobs=2`` as with ``jobs=1``.

The sections live in a module file (worker processes are spawned: they import it by name).
"""

from __future__ import annotations

import json
import textwrap

import pytest

from robustctl.errors import InvalidOptionError, RobustCtlError
from robustctl.report.builder import Report, SectionFailed
from robustctl.report.parallel import _QueueStream

SECTIONS = '''
import os
from matplotlib.figure import Figure
from robustctl.report import SectionResult
from robustctl.report.section import section_logger


def factory():
    return {"pid": os.getpid(), "calls": []}


def user(*, quick=False, verbose=True, context=None):
    # what this section sees of its group's context: how many sections used it before
    context = factory() if context is None else context
    context["calls"].append(len(context["calls"]))
    section_logger("user")(verbose, f"context used {len(context['calls'])} times")
    fig = Figure(figsize=(2, 2))
    fig.add_subplot().plot([0, 1], [0, len(context["calls"])])
    return SectionResult("User", "Counts.", figures={"count": fig},
                         numbers={"before": context["calls"][-1], "quick": quick})


def plain(*, quick=False, verbose=True):
    return SectionResult("Plain", "Nothing shared.", numbers={"x": 0.1 + 0.2})


def broken(*, quick=False, verbose=True):
    raise FloatingPointError("Riccati solver diverged")


def broken_factory():
    raise MemoryError("no room for the cache")
'''


@pytest.fixture
def module(tmp_path, monkeypatch):
    folder = tmp_path / "src"
    folder.mkdir()
    (folder / "fake_parallel_sections.py").write_text(textwrap.dedent(SECTIONS))
    monkeypatch.syspath_prepend(str(folder))
    return "fake_parallel_sections"


def _report(mod, groups, extra=(), context="factory") -> Report:
    sections = [("a", f"{mod}:user"), ("b", f"{mod}:user"), ("c", f"{mod}:plain"),
                ("d", f"{mod}:user"), *extra]
    return Report("par", "Parallel", sections, context=f"{mod}:{context}", groups=groups)


def _numbers(out):
    results = json.loads((out / "results.json").read_text(encoding="utf-8"))
    return {sid: s["numbers"] for sid, s in results["sections"].items()}, results


def test_groups_default_validate_and_follow_a_subset():
    sections = [("a", "m:f"), ("b", "m:f"), ("c", "m:f")]
    assert Report("r", "R", sections).groups == (("a", "b", "c"),)
    assert Report("r", "R", sections, groups=[["c", "a"]]).groups == (("a", "c"), ("b",))
    assert Report("r", "R", sections, groups=[["c", "a"]]).subset(["c", "b"]).groups == (
        ("c",), ("b",))
    with pytest.raises(RobustCtlError, match=r"groups name \['x'\], which are not sections"):
        Report("r", "R", sections, groups=[["a", "x"]])
    with pytest.raises(RobustCtlError, match=r"sections \['a'\] are in more than one group"):
        Report("r", "R", sections, groups=[["a"], ["b", "a"]])
    with pytest.raises(RobustCtlError, match="group 'ab' must be a list of section ids"):
        Report("r", "R", sections, groups=["ab"])


def test_two_processes_give_the_one_process_report(tmp_path, module, capfd):
    report = _report(module, [["d", "a"], ["b"]])
    one = report.build(tmp_path / "one", quick=True, verbose=False, jobs=1)
    two = report.build(tmp_path / "two", quick=True, verbose=True, jobs=2)
    numbers_one, results_one = _numbers(one.out)
    numbers_two, results_two = _numbers(two.out)
    # a and d share a context (d sees a's use), b and c have their own, in both builds
    assert numbers_one == numbers_two == {
        "a": {"before": 0, "quick": True}, "b": {"before": 0, "quick": True},
        "c": {"x": 0.30000000000000004}, "d": {"before": 1, "quick": True},
    }
    assert list(results_two["sections"]) == ["a", "b", "c", "d"]  # report order, not run order
    assert results_one["sections"]["d"]["figures"] == results_two["sections"]["d"]["figures"]
    for name in results_two["sections"]["d"]["figures"]:
        png = (one.out / "figures" / name).read_bytes()
        assert png == (two.out / "figures" / name).read_bytes()
    err = capfd.readouterr().err
    assert "robustctl.report.user: context used 2 times" in err  # a worker's line, relayed
    assert err.count("done in") >= 4 and "[4/4]" in err
    assert set(two.section_times) == {"a", "b", "c", "d"}


def test_a_failure_in_a_worker_is_named_and_leaves_nothing(tmp_path, module):
    report = _report(module, [["a", "d"], ["e"]], extra=[("e", f"{module}:broken")])
    with pytest.raises(SectionFailed, match="section 'e' failed: FloatingPointError: "
                                            "Riccati solver diverged") as info:
        report.build(tmp_path / "out", verbose=False, jobs=2)
    assert isinstance(info.value.cause, FloatingPointError)
    assert not (tmp_path / "out").exists()
    broken = _report(module, [["a"], ["b"]], context="broken_factory")
    with pytest.raises(RobustCtlError, match=r"context .*broken_factory' failed: MemoryError"):
        broken.build(tmp_path / "out", verbose=False, jobs=2)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("jobs", [0, -1, 1.5, True, "2"])
def test_jobs_must_be_a_positive_integer(tmp_path, module, jobs):
    with pytest.raises(InvalidOptionError, match="jobs: expected a positive integer"):
        _report(module, None).build(tmp_path / "out", jobs=jobs)


def test_queue_stream_sends_complete_plain_lines():
    class Channel(list):
        put = list.append

    channel = Channel()
    stream = _QueueStream(channel)
    stream.write("first part ")
    stream.write("and the rest\n\r\x1b[Kbar |###| 1/2\rsecond\nthird")
    assert channel == [("line", "first part and the rest"), ("line", "second")]
    assert not stream.isatty()
