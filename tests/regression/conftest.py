"""One quick build of the real Bosch SCARA report per test session, shared by the regression tests.

The build goes through the CLI (entry point included). Each section's SectionResult is kept, so
that tests which need the real report's content again (e.g. the interrupted-build test) can
re-render it without recomputing the sections.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from robustctl import cli
from robustctl.report import SectionResult
from robustctl.report.builder import Report


@dataclass(frozen=True)
class QuickReport:
    out: Path
    results: dict[str, Any]
    section_results: dict[str, SectionResult]
    wall_time: float


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory) -> QuickReport:
    # `make portability` keeps each configuration's report (ROBUSTCTL_QUICK_REPORT_DIR)
    keep = os.environ.get("ROBUSTCTL_QUICK_REPORT_DIR")
    out = (Path(keep) if keep else tmp_path_factory.mktemp("quick-report")) / "bosch-scara"
    cache: dict[str, SectionResult] = {}
    original = Report.run_section

    def recording(self, section_id, **options):  # quick, verbose and the build's context
        cache[section_id] = original(self, section_id, **options)
        return cache[section_id]

    start = time.perf_counter()
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(Report, "run_section", recording)
        # one process: the recording patch (and the SectionResults it keeps) live here
        code = cli.main(["report", "bosch-scara", "--quick", "--force", "--jobs", "1",
                         "--out", str(out)])
    assert code == 0, "robustctl report bosch-scara --quick failed (see the captured stderr)"
    results = json.loads((out / "results.json").read_text(encoding="utf-8"))
    return QuickReport(out, results, cache, time.perf_counter() - start)
