"""The ``robustctl`` command line: ``robustctl report NAME``, ``robustctl sweep NAME``,
``robustctl list``, ``--version``.

Reports are found through the entry-point group ``robustctl.reports`` (each entry point names a
:class:`~robustctl.report.builder.Report`), so the library never imports the plant packages that
define them. Exit codes: 0 done, 2 usage error (unknown report, bad option), 1 failure.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path

from ._version import __version__

__all__ = ["ENTRY_POINT_GROUP", "available_reports", "build_parser", "main"]

ENTRY_POINT_GROUP = "robustctl.reports"

EXIT_OK, EXIT_FAILURE, EXIT_USAGE = 0, 1, 2


def available_reports() -> dict[str, Callable[[], object]]:
    """Report name -> loader (calling it imports the plant package and returns its Report).

    Examples
    --------
    >>> "bosch-scara" in available_reports()  # registered by this distribution's pyproject
    True
    """
    return {ep.name: ep.load for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (sub-commands ``report``, ``sweep`` and ``list``)."""
    parser = argparse.ArgumentParser(
        prog="robustctl",
        description="Robust and LPV control design: build the design-study reports.",
    )
    parser.add_argument("--version", action="version", version=f"robustctl {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    report = commands.add_parser(
        "report",
        help="run a design study and write its report folder",
        description="Run every section of a report and write index.html, report.md, "
        "results.json and figures/ into DIR (built aside, moved into place at the end).",
    )
    report.set_defaults(subparser=report)
    report.add_argument("name", metavar="NAME", help="report name (see `robustctl list`)")
    report.add_argument(
        "--out", type=Path, metavar="DIR", help="output folder (default: reports/out/NAME)"
    )
    report.add_argument(
        "--quick", action="store_true", help="coarse grids and fewer iterations (smoke test)"
    )
    report.add_argument(
        "--force", action="store_true", help="replace DIR if it holds a previous report"
    )
    report.add_argument(
        "--section", action="append", metavar="ID", dest="sections",
        help="build only this section (repeatable or comma-separated; see `robustctl list`)",
    )
    report.add_argument(
        "--jobs", type=_jobs, metavar="N", default=None,
        help="worker processes for the report's independent groups of sections (default: the "
        "number of CPUs this process may use; 1: everything in this process)",
    )
    commands.add_parser("list", help="list the available reports")
    from ._cli_sweep import add_parser

    add_parser(commands)
    return parser


def _load(name: str, loader: Callable[[], object]):
    from .report.builder import Report

    report = loader()
    if not isinstance(report, Report):
        raise TypeError(
            f"entry point {name!r} in group {ENTRY_POINT_GROUP!r} gave a {type(report).__name__}, "
            "expected a robustctl.report.builder.Report"
        )
    return report


def _list(reports: dict[str, Callable[[], object]]) -> int:
    if not reports:
        print(f"no reports installed (entry-point group {ENTRY_POINT_GROUP!r} is empty)")
    for name in sorted(reports):
        try:
            report = _load(name, reports[name])
        except Exception as exc:  # list the others even if one plant package is broken
            print(f"{name}\t(cannot be loaded: {type(exc).__name__}: {exc})")
            continue
        count = len(report.sections)
        listing = ", ".join(report.section_ids) or "none yet"
        print(f"{name}\t{report.title} ({count} section{'s' * (count != 1)}: {listing})")
    return EXIT_OK


@contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """Turn SIGTERM into KeyboardInterrupt, so that a killed build still removes its staging."""

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, interrupt)
    except ValueError:  # not the main thread: signals cannot be handled here
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _jobs(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def default_jobs() -> int:
    """Worker processes of ``robustctl report`` by default: the CPUs this process may use."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


def _section_names(values: Sequence[str]) -> list[str]:
    """``--section a,b --section c`` -> ``["a", "b", "c"]`` (blanks ignored)."""
    return [name.strip() for value in values for name in value.split(",") if name.strip()]


def _report(args: argparse.Namespace, reports: dict[str, Callable[[], object]]) -> int:
    from .errors import InvalidOptionError, RobustCtlError

    if args.name not in reports:
        known = ", ".join(sorted(reports)) or "none installed"
        args.subparser.error(f"unknown report {args.name!r} (available: {known})")
    out = args.out if args.out is not None else Path("reports") / "out" / args.name
    try:
        report = _load(args.name, reports[args.name])
        if args.sections:
            try:
                report = report.subset(_section_names(args.sections))
            except InvalidOptionError as exc:
                print(f"robustctl: error: --{exc}", file=sys.stderr)
                return EXIT_USAGE
        with _terminate_as_interrupt():
            jobs = default_jobs() if args.jobs is None else args.jobs
            report.build(out, quick=args.quick, force=args.force, verbose=True, jobs=jobs)
    except RobustCtlError as exc:
        print(f"robustctl: error: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        print(f"robustctl: interrupted; nothing was written to {out}", file=sys.stderr)
        return EXIT_FAILURE
    except Exception as exc:  # a broken entry point: say which and why, not a traceback
        print(f"robustctl: error: report {args.name!r}: {type(exc).__name__}: {exc}",
              file=sys.stderr)
        return EXIT_FAILURE
    return EXIT_OK


def _sweep(args: argparse.Namespace) -> int:
    from ._cli_sweep import run
    from .errors import RobustCtlError

    try:
        with _terminate_as_interrupt():
            return run(args)
    except RobustCtlError as exc:
        print(f"robustctl: error: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        print("robustctl: interrupted; finished tasks are kept, rerun to resume",
              file=sys.stderr)
        return EXIT_FAILURE
    except Exception as exc:  # a broken sweep definition: say which and why, not a traceback
        print(f"robustctl: error: sweep {args.name!r}: {type(exc).__name__}: {exc}",
              file=sys.stderr)
        return EXIT_FAILURE


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code (0 done, 2 usage, 1 failure).

    Examples
    --------
    >>> main(["--version"])  # doctest: +ELLIPSIS
    robustctl ...
    0
    """
    parser = build_parser()
    try:
        args = parser.parse_args(sys.argv[1:] if argv is None else list(argv))
        if args.command is None:
            parser.print_usage(sys.stderr)
            print("robustctl: error: a command is required (report, sweep, list)",
                  file=sys.stderr)
            return EXIT_USAGE
        if args.command == "sweep":
            return _sweep(args)
        reports = available_reports()
        if args.command == "list":
            return _list(reports)
        return _report(args, reports)
    except SystemExit as exc:  # argparse: 2 on usage errors, 0 after --help / --version
        return int(exc.code or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
