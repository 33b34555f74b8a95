"""A report: an ordered list of study sections rendered into one self-contained folder.

``Report(name, title, sections=[(section_id, "package.module:function"), ...])`` is what a plant
package registers under the entry-point group ``robustctl.reports``. :meth:`Report.build` runs
every section (progress and wall time per section on stderr), writes ``figures/*.png``,
``results.json``, ``report.md`` and ``index.html`` in a temporary folder and renames it into place
only when everything succeeded. A report may name a ``context`` factory: one context per build is
handed to every section that takes a ``context`` keyword, so that sections share what they compute
(e.g. a cache of designs).
"""

from __future__ import annotations

import datetime as _dt
import importlib
import inspect
import json
import logging
import pickle
import platform
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from importlib import metadata
from pathlib import Path
from typing import Any

from .._version import __version__
from ..errors import InvalidOptionError, RobustCtlError
from ..progress import Progress, log_progress
from ._common import check_section_result, figure_names, save_figures
from ._folder import check_target, has_marker, staged_folder
from .html import render_html
from .markdown import render_markdown
from .script import section_record
from .section import SectionFailed, SectionResult

__all__ = ["REPORT_MARKER", "BuildResult", "Report", "SectionFailed", "package_versions"]

_log = logging.getLogger("robustctl.report")

#: Key present in every results.json written here; a folder without it is not ours to replace.
REPORT_MARKER = "robustctl_report"

#: Distributions whose versions every results.json records.
VERSIONED_PACKAGES = (
    "robustctl", "control", "slycot", "cvxpy", "clarabel", "numpy", "scipy", "matplotlib",
)

_ID = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")


@dataclass(frozen=True)
class BuildResult:
    """What :meth:`Report.build` wrote: the folder, the total and the per-section wall times [s]."""

    out: Path
    wall_time: float
    section_times: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Report:
    """A named, ordered collection of study sections.

    Parameters
    ----------
    name : str
        The name the CLI knows the report by (``robustctl report NAME``).
    title : str
        Heading of the rendered report.
    sections : sequence of (str, str)
        ``(section_id, "module:function")`` in display order; the function is
        ``run(*, quick=False, verbose=False) -> SectionResult``, optionally with a third keyword
        ``context=None`` (see below). Modules are imported only when the report is built.
    description : str
        Markdown introduction shown before the first section.
    context : str, optional
        ``"module:callable"``: a factory called with no arguments once per group of sections and
        :meth:`build`, before the group's first section. Its product is passed as ``context=``
        to every section of the group whose ``run`` has a ``context`` parameter, so that
        sections share what they compute within a build (e.g. a cache of designs that several
        sections analyse). Such a section must still run alone: :meth:`run_section` without a
        context, a design script or a test calls it without ``context``, and it then makes its
        own. Default: no context.
    groups : sequence of sequence of str, optional
        Sections that share one context and run in report order in one process; sections of
        different groups share nothing, so ``build(jobs=N)`` runs groups in parallel processes
        and gets the same report as ``jobs=1`` (where each group also has its own context).
        A section named in no group forms a group of its own. Groups start in the order given:
        list the longest first. Default: one group of all sections.

    Examples
    --------
    >>> report = Report("demo", "Demo", [("core", "mypkg.sections.core:run")])
    >>> report.section_ids
    ('core',)
    >>> shared = Report("demo", "Demo", [("core", "mypkg.sections.core:run")],
    ...                 context="mypkg.designs:Designs")
    >>> shared.context
    'mypkg.designs:Designs'
    >>> split = Report("demo", "Demo", [("a", "m:run"), ("b", "m:run"), ("c", "m:run")],
    ...                groups=[["c", "a"]])
    >>> split.groups
    (('a', 'c'), ('b',))
    """

    name: str
    title: str
    sections: Sequence[tuple[str, str]]
    description: str = ""
    context: str | None = None
    groups: Sequence[Sequence[str]] | None = None

    def __post_init__(self) -> None:
        pairs = tuple((str(sid), str(target)) for sid, target in self.sections)
        for sid, target in pairs:
            if not _ID.match(sid):
                raise RobustCtlError(
                    f"Report {self.name!r}: section id {sid!r} must start with a letter and use "
                    "only letters, digits, '_' and '-'"
                )
            if not _is_target(target):
                raise RobustCtlError(
                    f"Report {self.name!r}: section {sid!r} target {target!r} must be "
                    "'package.module:function'"
                )
        ids = [sid for sid, _ in pairs]
        if len(set(ids)) != len(ids):
            raise RobustCtlError(f"Report {self.name!r}: duplicate section ids in {ids}")
        if self.context is not None and not _is_target(str(self.context)):
            raise RobustCtlError(
                f"Report {self.name!r}: context {self.context!r} must be 'package.module:callable'"
            )
        object.__setattr__(self, "sections", pairs)
        object.__setattr__(self, "groups", self._checked_groups(ids))

    def _checked_groups(self, ids: list[str]) -> tuple[tuple[str, ...], ...]:
        if self.groups is None:
            return (tuple(ids),) if ids else ()
        if isinstance(self.groups, str):
            raise RobustCtlError(f"Report {self.name!r}: groups must be a list of lists of "
                                 f"section ids, got the string {self.groups!r}")
        named: list[str] = []
        groups = []
        for group in self.groups:
            if isinstance(group, str):
                raise RobustCtlError(f"Report {self.name!r}: group {group!r} must be a list of "
                                     f"section ids, e.g. [{group!r}]")
            members = [str(sid) for sid in group]
            unknown = [sid for sid in members if sid not in ids]
            if unknown:
                raise RobustCtlError(f"Report {self.name!r}: groups name {unknown}, which are "
                                     f"not sections; sections: {ids}")
            named += members
            if members:
                groups.append(tuple(sid for sid in ids if sid in members))
        repeated = sorted({sid for sid in named if named.count(sid) > 1})
        if repeated:
            raise RobustCtlError(f"Report {self.name!r}: sections {repeated} are in more than "
                                 "one group; each section runs in exactly one")
        groups += [(sid,) for sid in ids if sid not in named]
        return tuple(groups)

    @property
    def section_ids(self) -> tuple[str, ...]:
        """The section identifiers, in display order."""
        return tuple(sid for sid, _ in self.sections)

    def subset(self, section_ids: Sequence[str]) -> Report:
        """The same report with only ``section_ids`` (kept in the report's order).

        Raises
        ------
        InvalidOptionError
            A name is not a section of this report (the message lists the valid ones), or
            ``section_ids`` is empty.

        Examples
        --------
        >>> report = Report("demo", "Demo", [("a", "m:run"), ("b", "m:run"), ("c", "m:run")])
        >>> report.subset(["c", "a"]).section_ids
        ('a', 'c')
        """
        wanted = list(dict.fromkeys(section_ids))
        unknown = [sid for sid in wanted if sid not in self.section_ids]
        if unknown or not wanted:
            found = (f"{', '.join(map(repr, unknown))} "
                     f"{'is not a section' if len(unknown) == 1 else 'are not sections'}"
                     if unknown else "no section was named")
            raise InvalidOptionError(
                f"section: {found} of report {self.name!r}; choose from "
                f"{', '.join(self.section_ids)}"
            )
        kept = [(sid, target) for sid, target in self.sections if sid in wanted]
        note = f"This build has {len(kept)} of the report's {len(self.sections)} sections."
        description = f"{self.description.rstrip()}\n\n{note}\n" if self.description else note
        groups = [[sid for sid in group if sid in wanted] for group in self.groups]
        return replace(self, sections=kept, description=description,
                       groups=[g for g in groups if g])

    def load(self, section_id: str) -> Callable[..., SectionResult]:
        """Import and return the ``run`` function of one section (:class:`SectionFailed` if not)."""
        target = dict(self.sections)[section_id]
        module_name, _, attr = target.partition(":")
        try:
            return getattr(importlib.import_module(module_name), attr)
        except Exception as exc:  # an import error is a failure of this section, named as such
            raise SectionFailed(section_id, exc) from exc

    def new_context(self) -> Any:
        """A fresh product of the ``context`` factory (``None`` when the report names none).

        Raises
        ------
        RobustCtlError
            The factory cannot be imported or raised.
        """
        if self.context is None:
            return None
        module_name, _, attr = self.context.partition(":")
        try:
            return getattr(importlib.import_module(module_name), attr)()
        except Exception as exc:  # no section is to blame: the report's own definition failed
            raise RobustCtlError(
                f"Report {self.name!r}: context {self.context!r} failed: "
                f"{type(exc).__name__}: {exc}"
            ) from exc

    def run_section(
        self, section_id: str, *, quick: bool, verbose: bool, context: Any = None
    ) -> SectionResult:
        """Run one section and check what it returned.

        ``context`` (a product of :meth:`new_context`) is passed on only to a section whose
        ``run`` takes a ``context`` keyword; with ``None`` the section runs alone.
        """
        run = self.load(section_id)
        try:
            options: dict[str, Any] = {"quick": quick, "verbose": verbose}
            if context is not None and "context" in inspect.signature(run).parameters:
                options["context"] = context
            return check_section_result(run(**options), section_id)
        except Exception as exc:
            raise SectionFailed(section_id, exc) from exc

    def build(
        self,
        out: str | Path,
        *,
        quick: bool = False,
        force: bool = False,
        verbose: bool = False,
        jobs: int = 1,
    ) -> BuildResult:
        """Run every section and write the report folder ``out`` all at once.

        With ``verbose`` the build prints one line per section with its time (a bar on a
        terminal) and the sections print their progress (logger ``robustctl.report``).
        ``jobs > 1`` runs up to that many of the report's ``groups`` at a time in worker
        processes (:mod:`robustctl.report.parallel`); the report is the same as with ``jobs=1``,
        only its times differ.

        Raises
        ------
        OutputExistsError
            ``out`` holds something that is not a previous report, or a previous report and
            ``force`` is false (checked before any section runs, and again before the move).
        SectionFailed
            A section failed; nothing is left at ``out`` (a previous report there is kept).
        RobustCtlError
            The ``context`` factory failed (before the sections of its group run).
        InvalidOptionError
            ``jobs`` is not a positive integer.
        """
        if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
            raise InvalidOptionError(
                f"jobs: expected a positive integer (worker processes), got {jobs!r}; "
                "use 1 to run every section in this process"
            )
        out = Path(out)
        self._check_out(out, force)
        start = time.perf_counter()
        done: dict[str, tuple[dict[str, Any], str]] = {}
        with staged_folder(out) as tmp, Progress(
            _log, len(self.sections), verbose=verbose, label=f"report {self.name}",
            unit="sections"
        ) as progress:

            def finished(sid: str, record: dict[str, Any], summary: str) -> None:
                done[sid] = (record, summary)
                progress.step(
                    f"[{len(done)}/{len(self.sections)}] {sid}: {record['title']} done in "
                    f"{record['wall_time_s']:.1f} s (+ {record['figures_time_s']:.1f} s writing "
                    f"{len(record['figures'])} figures)", postfix=""
                )

            if jobs > 1 and len(self.groups) > 1:
                from .parallel import run_groups

                progress.set_postfix(f"{min(jobs, len(self.groups))} processes")
                run_groups(self, self.groups, tmp, quick=quick, verbose=verbose, jobs=jobs,
                           on_section=finished)
            else:
                contexts: dict[int, Any] = {}  # one per group, made before its first section
                group_of = {sid: k for k, group in enumerate(self.groups) for sid in group}
                for sid in self.section_ids:
                    k = group_of[sid]
                    if k not in contexts:
                        contexts[k] = self.new_context()
                    progress.set_postfix(f"running {sid}")
                    record, summary, _ = self._build_section(
                        sid, tmp, quick=quick, verbose=verbose, context=contexts[k]
                    )
                    finished(sid, record, summary)
            records = [done[sid][0] for sid in self.section_ids]
            summaries = {sid: done[sid][1] for sid in self.section_ids}
            total = time.perf_counter() - start
            results = self._results(records, summaries, quick=quick, total=total)
            self._write_documents(tmp, results)
            self._check_out(out, force)
        log_progress(_log, f"report {self.name!r} written to {out} in {total:.1f} s",
                     verbose=verbose)
        times = {sid: done[sid][0]["wall_time_s"] for sid in self.section_ids}
        return BuildResult(out=out, wall_time=total, section_times=times)

    def _check_out(self, out: Path, force: bool) -> None:
        previous = has_marker(out, "results.json", REPORT_MARKER)
        check_target(out, previous=previous, force=force, what="robustctl report")

    def _build_section(
        self, sid: str, tmp: Path, *, quick: bool, verbose: bool, context: Any,
        defer_figures: bool = False,
    ) -> tuple[dict[str, Any], str, bytes | None]:
        """Run a section and write its figures: ``(record, summary, None)``.

        With ``defer_figures`` (a worker process) the figures are pickled instead, for the
        parent to draw (``robustctl.report.parallel.draw_figures``), and returned third; a
        figure that cannot be pickled is drawn here as usual.
        """
        t0 = time.perf_counter()
        result = self.run_section(sid, quick=quick, verbose=verbose, context=context)
        elapsed = time.perf_counter() - t0
        pickled = None
        try:
            if defer_figures:
                try:
                    pickled = pickle.dumps(result.figures, protocol=pickle.HIGHEST_PROTOCOL)
                except Exception:  # e.g. a figure holding a lambda: drawn here below
                    pickled = None
            if pickled is None:
                figures = save_figures(result, tmp / "figures", prefix=f"{sid}-")
            else:
                figures = figure_names(result.figures, prefix=f"{sid}-")
            record = section_record(result, sid, quick=quick, wall_time=elapsed, figures=figures)
        except Exception as exc:  # unsaveable figure or non-JSON number: still this section's fault
            raise SectionFailed(sid, exc) from exc
        record["figures_time_s"] = round(time.perf_counter() - t0 - elapsed, 3)
        return record, result.summary, pickled

    def _results(
        self, records: list[dict[str, Any]], summaries: dict[str, str], *, quick: bool, total: float
    ) -> dict[str, Any]:
        sections = {}
        for record in records:
            sections[record["id"]] = {**record, "summary": summaries[record["id"]]}
        return {
            REPORT_MARKER: {
                "format": 1,
                "name": self.name,
                "title": self.title,
                "description": self.description,
                "quick": quick,
                "created_utc": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
            },
            "versions": package_versions(),
            "python": platform.python_version(),
            "platform": platform.platform(),
            "wall_time_s": {
                "total": round(total, 3),
                "sections": {r["id"]: r["wall_time_s"] for r in records},
                "figures": {r["id"]: r["figures_time_s"] for r in records},
            },
            "sections": sections,
        }

    def _write_documents(self, tmp: Path, results: dict[str, Any]) -> None:
        (tmp / "results.json").write_text(
            json.dumps(results, indent=2, ensure_ascii=False, allow_nan=False) + "\n",
            encoding="utf-8",
        )
        (tmp / "report.md").write_text(render_markdown(results), encoding="utf-8")
        (tmp / "index.html").write_text(render_html(results, tmp / "figures"), encoding="utf-8")


def _is_target(target: str) -> bool:
    return target.count(":") == 1 and all(target.split(":"))


def package_versions(names: Sequence[str] = VERSIONED_PACKAGES) -> dict[str, str | None]:
    """Installed versions of ``names`` (``None`` for a missing one); robustctl's own from source.

    Examples
    --------
    >>> sorted(package_versions(["numpy", "robustctl"]))
    ['numpy', 'robustctl']
    """
    versions: dict[str, str | None] = {}
    for name in names:
        if name == "robustctl":
            versions[name] = __version__
            continue
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions
