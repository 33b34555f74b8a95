"""The report builder on a tiny fake report of test-local sections (fast, plant-independent)."""

from __future__ import annotations

import base64
import json
import sys
import types
from html.parser import HTMLParser

import numpy as np
import pytest
from matplotlib.figure import Figure

from robustctl.errors import InvalidOptionError, RobustCtlError
from robustctl.report import Comparison, SectionResult
from robustctl.report._folder import OutputExistsError
from robustctl.report._markup import markdown_to_html
from robustctl.report.builder import REPORT_MARKER, VERSIONED_PACKAGES, Report, SectionFailed
from robustctl.report.section import section_logger

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _figure(slope: float) -> Figure:
    fig = Figure(figsize=(3, 2))
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, slope])
    ax.set_xlabel("t [s]")
    return fig


def _intro(*, quick=False, verbose=True):
    return SectionResult(
        "Introduction <model>",
        "We compute **γ** for `K`.\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n- one\n- two",
        figures={"line": _figure(1.0)},
        numbers={"gamma": 1.25, "grid": 11 if quick else 101, "poles": np.array([-1.0, -2.5])},
        comparisons=[
            Comparison("γ", 1.25, 0.9856, "", "different plant"),
            Comparison("order", 13, None, "states", "no printed value"),
        ],
    )


def _analysis(*, quick=False, verbose=True):
    section_logger("analysis")(verbose, "working")
    return SectionResult(
        "Analysis",
        "Two figures.",
        figures={"mu": _figure(2.0), "bode": _figure(3.0)},
        numbers={"peak": {"rs": 0.5, "rp": float("nan")}},
        captions={"mu": "μ bounds of *design* 1"},
    )


def _linking(*, quick=False, verbose=True):
    return SectionResult(
        "Links",
        "As [the analysis](#sec-analysis) shows, σ_{k+1} is small; [the LPV design](#sec-lpv) "
        "is not part of this report.",
        comparisons=[Comparison("overshoot", 46.2, "< 20", "%",
                                "see [the analysis](#sec-analysis)")],
    )


def _broken(*, quick=False, verbose=True):
    raise FloatingPointError("Riccati solver diverged")


def _interrupted(*, quick=False, verbose=True):
    raise KeyboardInterrupt


def _not_a_result(*, quick=False, verbose=True):
    return {"gamma": 1.0}


@pytest.fixture
def fake_sections(monkeypatch):
    module = types.ModuleType("fake_report_sections")
    for fn in (_intro, _analysis, _linking, _broken, _interrupted, _not_a_result):
        setattr(module, fn.__name__.lstrip("_"), fn)
    monkeypatch.setitem(sys.modules, module.__name__, module)
    return module.__name__


def _report(mod: str, *extra: tuple[str, str]) -> Report:
    sections = [("intro", f"{mod}:intro"), ("analysis", f"{mod}:analysis"), *extra]
    return Report("demo", "Demo report", sections, description="A *tiny* study.")


class _Collector(HTMLParser):
    def __init__(self):
        super().__init__()
        self.sections, self.images, self.links, self.tables = [], [], [], 0
        self.ids = set()

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        if tag == "section" and "data-section" in attrs:
            self.sections.append(attrs["data-section"])
        elif tag == "img":
            self.images.append(attrs)
        elif tag == "a" and "href" in attrs:
            self.links.append(attrs["href"])
        elif tag == "table":
            self.tables += 1


def test_build_writes_a_complete_self_contained_report(tmp_path, fake_sections, capsys):
    out = tmp_path / "demo"
    built = _report(fake_sections).build(out, quick=True, verbose=True)
    assert built.out == out and set(built.section_times) == {"intro", "analysis"}
    assert sorted(p.name for p in out.iterdir()) == ["figures", "index.html", "report.md",
                                                     "results.json"]
    page = _Collector()
    page.feed((out / "index.html").read_text(encoding="utf-8"))
    page.close()
    assert page.sections == ["intro", "analysis"]
    assert {"#sec-intro", "#sec-analysis", "#run-information"} <= set(page.links)
    assert len(page.images) == 3
    for img in page.images:
        assert img["src"].startswith("data:image/png;base64,")
        assert base64.b64decode(img["src"].split(",", 1)[1]).startswith(PNG_SIGNATURE)
        assert (out / img["data-file"]).read_bytes().startswith(PNG_SIGNATURE)
    # the summary's table, intro's comparisons, both sections' numbers, run information
    assert page.tables == 5
    html_text = (out / "index.html").read_text(encoding="utf-8")
    assert "Introduction &lt;model&gt;" in html_text and "<model>" not in html_text
    assert "<em>design</em>" in html_text  # caption markup
    err = capsys.readouterr().err
    lines = err.splitlines()
    # one line per section, with its time, then the section's own verbose output, one style
    assert lines[0].startswith("robustctl.report: [1/2] intro: Introduction <model> done in ")
    assert lines[1] == "robustctl.report.analysis: working"
    assert lines[2].startswith("robustctl.report: [2/2] analysis: Analysis done in ")
    assert lines[3].startswith("robustctl.report: report 'demo' written to ")


def test_results_json_schema_and_markdown(tmp_path, fake_sections):
    out = tmp_path / "demo"
    _report(fake_sections).build(out, quick=True, verbose=False)
    results = json.loads((out / "results.json").read_text(encoding="utf-8"))
    meta = results[REPORT_MARKER]
    assert meta["name"] == "demo" and meta["quick"] is True and meta["format"] == 1
    assert set(VERSIONED_PACKAGES) <= set(results["versions"])
    assert results["versions"]["numpy"] == np.__version__
    assert set(results["wall_time_s"]["sections"]) == {"intro", "analysis"}
    intro = results["sections"]["intro"]
    assert intro["numbers"] == {"gamma": 1.25, "grid": 11, "poles": [-1.0, -2.5]}
    assert intro["figures"] == ["intro-line.png"]
    assert intro["comparisons"][0]["difference"] == pytest.approx((1.25 - 0.9856) / 0.9856)
    assert results["sections"]["analysis"]["numbers"]["peak"]["rp"] == "NaN"
    md = (out / "report.md").read_text(encoding="utf-8")
    assert "## 1. Introduction <model>" in md
    assert "![μ bounds of *design* 1](figures/analysis-mu.png)" in md
    assert "| γ | 1.25 | 0.9856 |  | +26.8 % | misses | different plant |" in md
    assert intro["comparisons"][0]["verdict"] == "misses"
    assert intro["comparisons"][1]["verdict"] == "n.a."
    for name in intro["figures"] + results["sections"]["analysis"]["figures"]:
        assert (out / "figures" / name).stat().st_size > 500


def test_rerun_refuses_without_force_and_replaces_with_force(tmp_path, fake_sections):
    out = tmp_path / "demo"
    report = _report(fake_sections)
    report.build(out, quick=True, verbose=False)
    first = (out / "results.json").read_bytes()
    with pytest.raises(OutputExistsError, match="pass --force"):
        report.build(out, quick=False, verbose=False)
    assert (out / "results.json").read_bytes() == first
    report.build(out, quick=False, force=True, verbose=False)
    assert json.loads((out / "results.json").read_text())[REPORT_MARKER]["quick"] is False
    assert [p.name for p in tmp_path.iterdir()] == ["demo"]  # no staging or old copies left


def test_foreign_folder_is_never_overwritten_even_with_force(tmp_path, fake_sections):
    out = tmp_path / "photos"
    out.mkdir()
    (out / "holiday.jpg").write_bytes(b"jpeg")
    (out / "results.json").write_text('{"not": "ours"}')
    with pytest.raises(OutputExistsError, match="never overwritten"):
        _report(fake_sections).build(out, force=True, verbose=False)
    assert sorted(p.name for p in out.iterdir()) == ["holiday.jpg", "results.json"]
    a_file = tmp_path / "file.txt"
    a_file.write_text("x")
    with pytest.raises(OutputExistsError, match="not a folder"):
        _report(fake_sections).build(a_file, force=True, verbose=False)


def test_an_empty_folder_is_used(tmp_path, fake_sections):
    out = tmp_path / "empty"
    out.mkdir()
    _report(fake_sections).build(out, verbose=False)
    assert (out / "index.html").is_file()


@pytest.mark.parametrize(
    ("target", "cause"),
    [("broken", "FloatingPointError: Riccati solver diverged"),
     ("not_a_result", "returned dict"),
     ("no_such_function", "AttributeError")],
)
def test_failing_section_is_named_and_leaves_no_folder(tmp_path, fake_sections, target, cause):
    out = tmp_path / "new" / "deeper" / "demo"
    report = _report(fake_sections, ("bad", f"{fake_sections}:{target}"))
    with pytest.raises(SectionFailed, match=cause) as info:
        report.build(out, verbose=False)
    assert info.value.section_id == "bad" and "section 'bad' failed" in str(info.value)
    assert list(tmp_path.iterdir()) == []  # nor the parent folders it had to create


def test_missing_module_fails_as_that_section(tmp_path, fake_sections):
    report = _report(fake_sections, ("later", "fake_report_sections_missing:run"))
    with pytest.raises(SectionFailed, match="'later' failed: ModuleNotFoundError"):
        report.build(tmp_path / "demo", verbose=False)
    assert list(tmp_path.iterdir()) == []


def test_interruption_keeps_the_previous_report_intact(tmp_path, fake_sections):
    out = tmp_path / "demo"
    _report(fake_sections).build(out, verbose=False)
    before = {p.name: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    report = _report(fake_sections, ("stop", f"{fake_sections}:interrupted"))
    with pytest.raises(KeyboardInterrupt):
        report.build(out, force=True, verbose=False)
    assert {p.name: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["demo"]


def test_report_definition_is_validated():
    with pytest.raises(RobustCtlError, match="section id '1x'"):
        Report("r", "R", [("1x", "a:b")])
    with pytest.raises(RobustCtlError, match=r"must be 'package\.module:function'"):
        Report("r", "R", [("a", "a.b")])
    with pytest.raises(RobustCtlError, match="duplicate section ids"):
        Report("r", "R", [("a", "m:f"), ("a", "m:g")])
    with pytest.raises(RobustCtlError, match=r"context 'm\.f' must be 'package\.module:callable'"):
        Report("r", "R", [("a", "m:f")], context="m.f")
    assert Report("r", "R", [["a", "m:f"]]).sections == (("a", "m:f"),)
    assert Report("r", "R", [("a", "m:f")]).new_context() is None


@pytest.fixture
def context_sections(monkeypatch):
    """Sections that record the context they get, one that takes none, and a counting factory."""
    module = types.ModuleType("fake_context_sections")
    module.made, module.seen = [], []

    def factory():
        module.made.append(object())
        return module.made[-1]

    def failing_factory():
        raise MemoryError("no room for the cache")

    def user(*, quick=False, verbose=True, context=None):
        module.seen.append(context)
        return SectionResult("User", "Takes the context.", numbers={"quick": quick})

    def plain(*, quick=False, verbose=True):
        return SectionResult("Plain", "Takes no context.")

    for fn in (factory, failing_factory, user, plain):
        setattr(module, fn.__name__, fn)
    monkeypatch.setitem(sys.modules, module.__name__, module)
    return module


def _context_report(mod, factory: str = "factory") -> Report:
    name = mod.__name__
    sections = [("first", f"{name}:user"), ("plain", f"{name}:plain"), ("second", f"{name}:user")]
    return Report("ctx", "Context", sections, context=f"{name}:{factory}")


def test_one_context_per_build_goes_to_the_sections_that_take_it(tmp_path, context_sections):
    mod = context_sections
    report = _context_report(mod)
    report.build(tmp_path / "a", quick=True, verbose=False)
    assert len(mod.made) == 1 and mod.seen == [mod.made[0], mod.made[0]]
    # a section without the keyword runs as before: the build did not fail on it
    results = json.loads((tmp_path / "a" / "results.json").read_text(encoding="utf-8"))
    assert list(results["sections"]) == ["first", "plain", "second"]
    report.build(tmp_path / "b", verbose=False)  # the next build shares nothing with this one
    assert len(mod.made) == 2 and mod.seen[2:] == [mod.made[1], mod.made[1]]
    assert mod.made[0] is not mod.made[1]


def test_a_section_run_alone_gets_no_context_unless_given(context_sections):
    mod = context_sections
    report = _context_report(mod)
    report.run_section("first", quick=True, verbose=False)
    given = report.new_context()
    report.run_section("second", quick=True, verbose=False, context=given)
    assert mod.seen == [None, given]
    assert report.run_section("plain", quick=True, verbose=False, context=given).title == "Plain"


def test_a_failing_context_factory_is_named_and_leaves_no_folder(tmp_path, context_sections):
    report = _context_report(context_sections, "failing_factory")
    with pytest.raises(RobustCtlError, match="context 'fake_context_sections:failing_factory' "
                                             "failed: MemoryError: no room for the cache"):
        report.build(tmp_path / "demo", verbose=False)
    assert context_sections.seen == [] and list(tmp_path.iterdir()) == []


def test_markdown_subset_escapes_and_renders_blocks():
    text = (
        "## Heading\n\nText with <script>x</script> and **bold**,\ncontinued.\n\n"
        "1. first\n2. second\n   wrapped\n\n```\na < b\n```\n\n| k | v |\n|---|---|\n| `a|b` | 2 |"
    )
    out = markdown_to_html(text, heading_offset=1)
    assert out.splitlines()[0] == "<h3>Heading</h3>"
    assert "&lt;script&gt;" in out and "<script>" not in out
    escaped = "Text with &lt;script&gt;x&lt;/script&gt; and <strong>bold</strong>, continued."
    assert f"<p>{escaped}</p>" in out
    assert "<ol><li>first</li><li>second wrapped</li></ol>" in out
    assert "<pre><code>a &lt; b</code></pre>" in out
    assert "<thead><tr><th>k</th><th>v</th></tr></thead>" in out


def _page(path) -> _Collector:
    page = _Collector()
    page.feed(path.read_text(encoding="utf-8"))
    page.close()
    return page


def test_cross_links_work_and_every_section_links_back_to_the_top(tmp_path, fake_sections):
    out = tmp_path / "links"
    _report(fake_sections, ("links", f"{fake_sections}:linking")).build(out, verbose=False)
    page = _page(out / "index.html")
    html_text = (out / "index.html").read_text(encoding="utf-8")
    internal = [href for href in page.links if href.startswith("#")]
    assert {href[1:] for href in internal} <= page.ids  # no dead anchor
    assert internal.count("#sec-analysis") == 3  # contents, summary, comparison note
    assert internal.count("#top") == 4  # three sections and the run information
    assert "#sec-lpv" not in internal and "the LPV design is not part" in html_text
    assert "σ<sub>k+1</sub>" in html_text and "_{" not in html_text
    assert '<td class="verdict-misses">misses</td>' in html_text
    md = (out / "report.md").read_text(encoding="utf-8")
    assert '<a id="top"></a>' in md and md.count("[↑ back to top](#top)") == 3
    assert "[the analysis](#sec-analysis)" in md and "(#sec-lpv)" not in md
    assert "σₖ₊₁" in md


def test_a_subset_keeps_the_order_drops_links_to_the_rest_and_names_bad_ids(
    tmp_path, fake_sections
):
    report = _report(fake_sections, ("links", f"{fake_sections}:linking"))
    part = report.subset(["links", "intro"])
    assert part.section_ids == ("intro", "links") and part.context == report.context
    assert "2 of the report's 3 sections" in part.description
    out = tmp_path / "part"
    part.build(out, verbose=False)
    results = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert list(results["sections"]) == ["intro", "links"]
    page = _page(out / "index.html")
    assert page.sections == ["intro", "links"]
    assert "#sec-analysis" not in page.links
    assert {href[1:] for href in page.links if href.startswith("#")} <= page.ids
    with pytest.raises(InvalidOptionError, match="'lpv' is not a section of report 'demo'; "
                                                 "choose from intro, analysis, links"):
        report.subset(["intro", "lpv"])
    with pytest.raises(InvalidOptionError, match="no section was named"):
        report.subset([])
