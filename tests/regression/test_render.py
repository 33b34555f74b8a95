"""The rendered quick report of the real study: structure, figures, schema, overwrite safety."""

from __future__ import annotations

import dataclasses
import hashlib
import re
from html.parser import HTMLParser
from pathlib import Path

from PIL import Image

from robustctl import cli
from robustctl.report.builder import REPORT_MARKER, Report
from robustctl_plants.bosch_scara.report import REPORT

REQUIRED_VERSIONS = ("robustctl", "control", "slycot", "cvxpy", "clarabel", "numpy", "scipy")


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.sections: list[str] = []
        self.figure_files: list[str] = []
        self.embedded: list[str] = []
        self.anchors: set[str] = set()
        self.links: list[str] = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.anchors.add(attrs["id"])
        if tag == "section" and "data-section" in attrs:
            self.sections.append(attrs["data-section"])
        if tag == "img":
            self.figure_files.append(attrs["data-file"])
            self.embedded.append(attrs["src"])
        if tag == "a" and attrs.get("href", "").startswith("#"):
            self.links.append(attrs["href"][1:])


def _digest(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _valid_png(path: Path) -> None:
    assert path.is_file() and path.stat().st_size > 0, path
    with Image.open(path) as image:
        assert image.format == "PNG" and min(image.size) > 50, path
        image.verify()  # checks the chunks' CRCs


def test_html_parses_and_every_section_is_present(quick_report):
    page = _Page()
    page.feed((quick_report.out / "index.html").read_text(encoding="utf-8"))
    page.close()
    assert page.sections == list(REPORT.section_ids)
    assert set(page.links) <= page.anchors  # the table of contents points at real anchors
    assert {f"sec-{sid}" for sid in REPORT.section_ids} <= set(page.links)
    assert all(src.startswith("data:image/png;base64,") for src in page.embedded)
    results = quick_report.results
    listed = [name for s in results["sections"].values() for name in s["figures"]]
    assert sorted(Path(f).name for f in page.figure_files) == sorted(listed)


def test_every_referenced_figure_exists_and_is_a_png(quick_report):
    out = quick_report.out
    md = (out / "report.md").read_text(encoding="utf-8")
    referenced = re.findall(r"\]\((figures/[^)]+\.png)\)", md)
    on_disk = sorted(str(p.relative_to(out)) for p in (out / "figures").glob("*"))
    assert sorted(referenced) == on_disk  # no missing and no orphan figures
    for name in referenced:
        _valid_png(out / name)
    for sid in REPORT.section_ids:
        assert f'<a id="sec-{sid}"></a>' in md


def test_results_json_schema(quick_report):
    results = quick_report.results
    assert set(results) == {REPORT_MARKER, "versions", "python", "platform", "wall_time_s",
                            "sections"}
    meta = results[REPORT_MARKER]
    assert meta["name"] == "bosch-scara" and meta["quick"] is True and meta["format"] == 1
    for name in REQUIRED_VERSIONS:
        assert isinstance(results["versions"][name], str), name
    assert list(results["sections"]) == list(REPORT.section_ids)
    assert list(results["wall_time_s"]["sections"]) == list(REPORT.section_ids)
    for sid, section in results["sections"].items():
        assert section["id"] == sid and section["quick"] is True
        assert isinstance(section["title"], str) and section["title"]
        assert isinstance(section["summary"], str) and section["summary"].strip()
        assert isinstance(section["numbers"], dict) and section["numbers"], sid
        assert section["wall_time_s"] >= 0.0
        for c in section["comparisons"]:
            assert set(c) == {"quantity", "ours", "reference", "unit", "note", "source",
                              "difference", "tolerance", "verdict"}
            assert c["verdict"] in ("meets", "misses", "n.a.")
            if c["difference"] is not None and abs(c["difference"]) > 0.05:
                assert c["note"].strip(), f"{sid}: {c['quantity']} differs without a note"


def test_rerun_without_force_refuses_and_keeps_the_report(quick_report, capsys):
    before = _digest(quick_report.out)
    assert cli.main(["report", "bosch-scara", "--quick", "--out", str(quick_report.out)]) == 1
    assert "pass --force" in capsys.readouterr().err
    assert _digest(quick_report.out) == before


def test_interrupted_run_leaves_no_partial_folder(quick_report, tmp_path, monkeypatch, capsys):
    # Re-render the real sections from the session's results, with the last one raising.
    failing = REPORT.section_ids[-1]

    def replay(self, section_id):
        def run(*, quick=False, verbose=True):
            if section_id == failing:
                raise RuntimeError("simulated failure")
            # one figure per section is enough to have partial content staged; saves time
            result = quick_report.section_results[section_id]
            return dataclasses.replace(result, figures=dict(list(result.figures.items())[:1]))

        return run

    monkeypatch.setattr(Report, "load", replay)
    out = tmp_path / "reports" / "bosch-scara"
    # one process: the patched loader lives here
    assert cli.main(["report", "bosch-scara", "--quick", "--jobs", "1", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert f"section {failing!r} failed: RuntimeError: simulated failure" in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


# The figures the study must contain (issue 8's list), by the robustctl.plotting function that
# made them (results.json "figure_kinds"); figures a section draws itself have kind None.
REQUIRED_KINDS = {
    "bode", "sigma", "mu_plot", "family_bode", "step_family.step", "step_family.disturbance",
    "weight_vs_sensitivity", "dk_history", "hsv_plot", "lpv_trajectory", "manipulability_map",
    "inertia_variation",
}


def test_every_required_kind_of_figure_is_in_the_report(quick_report):
    kinds = {
        (stem, kind)
        for section in quick_report.results["sections"].values()
        for stem, kind in section["figure_kinds"].items()
    }
    assert REQUIRED_KINDS <= {kind for _, kind in kinds}
    assert any(kind == "workspace_plot" or "workspace" in stem for stem, kind in kinds)
    families = [stem for stem, kind in kinds if kind == "family_bode"]
    assert any("open_loop" in s for s in families) and any("closed_loop" in s for s in families)
