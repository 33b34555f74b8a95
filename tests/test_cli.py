"""The robustctl command line: exit codes, usage errors, discovery through entry points."""

from __future__ import annotations

import json
import subprocess
import sys
import types

import pytest

from robustctl import cli
from robustctl._version import __version__
from robustctl.report import SectionResult
from robustctl.report.builder import REPORT_MARKER, Report


def _ok(*, quick=False, verbose=True):
    return SectionResult("Fine", "Works.", numbers={"quick": quick})


def _fails(*, quick=False, verbose=True):
    raise ValueError("weight Wp is not proper")


@pytest.fixture
def fake_reports(monkeypatch):
    module = types.ModuleType("fake_cli_sections")
    module.ok, module.fails = _ok, _fails
    monkeypatch.setitem(sys.modules, module.__name__, module)
    reports = {
        "demo": lambda: Report("demo", "Demo study", [("ok", "fake_cli_sections:ok")]),
        "broken": lambda: Report(
            "broken", "Broken study",
            [("ok", "fake_cli_sections:ok"), ("bad", "fake_cli_sections:fails")],
        ),
        "not-a-report": lambda: 42,
    }
    monkeypatch.setattr(cli, "available_reports", lambda: reports)
    return reports


def test_version(capsys):
    assert cli.main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"robustctl {__version__}"


def test_list_names_titles_and_broken_entries(fake_reports, capsys):
    assert cli.main(["list"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("broken\tBroken study (2 sections: ok, bad)")
    assert out[1] == "demo\tDemo study (1 section: ok)"
    assert out[2].startswith("not-a-report\t(cannot be loaded: TypeError")


def test_report_quick_then_refuse_then_force(fake_reports, tmp_path, capsys):
    out = tmp_path / "demo"
    assert cli.main(["report", "demo", "--out", str(out), "--quick"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert results[REPORT_MARKER]["quick"] is True
    assert "[1/1] ok: Fine done in" in capsys.readouterr().err
    assert cli.main(["report", "demo", "--out", str(out)]) == 1
    assert "pass --force" in capsys.readouterr().err
    assert json.loads((out / "results.json").read_text())[REPORT_MARKER]["quick"] is True
    assert cli.main(["report", "demo", "--out", str(out), "--force"]) == 0
    assert json.loads((out / "results.json").read_text())[REPORT_MARKER]["quick"] is False


def test_default_output_folder(fake_reports, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli.main(["report", "demo", "--quick"]) == 0
    assert (tmp_path / "reports" / "out" / "demo" / "index.html").is_file()


def test_failure_names_the_section_and_why(fake_reports, tmp_path, capsys):
    out = tmp_path / "broken"
    assert cli.main(["report", "broken", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "section 'bad' failed: ValueError: weight Wp is not proper" in err
    assert not out.exists()
    assert cli.main(["report", "not-a-report", "--out", str(out)]) == 1
    assert "expected a robustctl.report.builder.Report" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["report", "nosuch"], "unknown report 'nosuch' (available: broken, demo, not-a-report)"),
        (["report", "demo", "--fast"], "unrecognized arguments: --fast"),
        (["report"], "the following arguments are required: NAME"),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
        (["report", "demo", "--jobs", "0"], "--jobs: expected a positive integer, got '0'"),
        (["report", "demo", "--jobs", "two"], "--jobs: expected a positive integer, got 'two'"),
        ([], "a command is required"),
    ],
)
def test_usage_errors_exit_2_with_usage(fake_reports, argv, message, capsys, tmp_path):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert "usage: robustctl" in err and message in err
    assert list(tmp_path.iterdir()) == []


def test_section_option_builds_only_the_named_sections(fake_reports, tmp_path, capsys):
    out = tmp_path / "part"
    # the report's failing section is not run when only the good one is asked for
    assert cli.main(["report", "broken", "--out", str(out), "--section", "ok"]) == 0
    assert list(json.loads((out / "results.json").read_text())["sections"]) == ["ok"]
    assert cli.main(["report", "broken", "--out", str(out), "--force",
                     "--section", "ok,bad"]) == 1
    assert "section 'bad' failed" in capsys.readouterr().err
    assert cli.main(["report", "broken", "--out", str(out), "--force",
                     "--section", "ok", "--section", "bad"]) == 1
    assert "section 'bad' failed" in capsys.readouterr().err


def test_unknown_section_is_a_usage_error_listing_the_valid_ones(fake_reports, tmp_path, capsys):
    out = tmp_path / "none"
    assert cli.main(["report", "broken", "--out", str(out), "--section", "ok,nosuch"]) == 2
    err = capsys.readouterr().err
    assert "'nosuch' is not a section of report 'broken'; choose from ok, bad" in err
    assert not out.exists()


def test_section_option_on_the_bosch_scara_report(tmp_path, capsys):
    # plant_family is the cheapest section of the real report (about 2 s in a quick build)
    out = tmp_path / "plant"
    assert cli.main(["report", "bosch-scara", "--quick", "--out", str(out),
                     "--section", "plant_family"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert list(results["sections"]) == ["plant_family"]
    html_text = (out / "index.html").read_text(encoding="utf-8")
    assert html_text.count('data-section="') == 1 and 'href="#top"' in html_text
    assert cli.main(["report", "bosch-scara", "--out", str(out), "--section", "plant"]) == 2
    assert "choose from robot_core, plant_family, nominal_mixsyn" in capsys.readouterr().err


def test_installed_entry_point_and_module_entry():
    # The real registry: pyproject declares bosch-scara in the robustctl.reports group.
    reports = cli.available_reports()
    assert "bosch-scara" in reports
    report = reports["bosch-scara"]()
    assert isinstance(report, Report) and report.name == "bosch-scara"
    out = subprocess.run([sys.executable, "-m", "robustctl.cli", "list"], capture_output=True,
                         text=True, check=True)
    assert out.stdout.startswith("bosch-scara\t")


_SLOW_BUILD = """
import sys, time, types
from robustctl import cli
from robustctl.report import SectionResult
from robustctl.report.builder import Report

def ok(*, quick=False, verbose=True):
    return SectionResult("ok", "fine", numbers={"a": 1})

def slow(*, quick=False, verbose=True):
    print("started", flush=True)
    time.sleep(60)

module = types.ModuleType("slow_sections")
module.ok, module.slow = ok, slow
sys.modules["slow_sections"] = module
report = Report("demo", "Demo", [("ok", "slow_sections:ok"), ("slow", "slow_sections:slow")])
cli.available_reports = lambda: {"demo": lambda: report}
sys.exit(cli.main(["report", "demo", "--out", sys.argv[1]]))
"""


def test_sigterm_during_a_build_leaves_no_folder(tmp_path):
    out = tmp_path / "out" / "demo"
    proc = subprocess.Popen([sys.executable, "-c", _SLOW_BUILD, str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "started"
        assert any(p.name.startswith(".demo.building-") for p in (tmp_path / "out").iterdir())
        proc.terminate()
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 1
    assert "interrupted; nothing was written" in err
    assert list(tmp_path.iterdir()) == []
