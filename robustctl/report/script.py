"""Run one study section as a design script: ``python reports/<id>.py [--quick] [--out DIR]``.

:func:`run_section_script` gives a report section a command line of its own: it runs the section,
writes ``DIR/figures/*.png`` and ``DIR/numbers.json`` and prints the comparison of our numbers
with the reference's on stdout. (The Bosch SCARA study's scripts in ``reports/`` are written
out as plain design code instead, so that they can be read and copied.)
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .._version import __version__
from ..errors import RobustCtlError
from ._common import (
    check_section_result,
    comparison_record,
    comparison_table,
    save_figures,
    to_jsonable,
)
from ._folder import check_target, has_marker, staged_folder
from .section import SectionResult

__all__ = ["NUMBERS_MARKER", "run_section_script", "write_section_folder"]

#: Key present in every numbers.json written here; a folder without it is not ours to replace.
NUMBERS_MARKER = "robustctl_section"

SectionRun = Callable[..., SectionResult]


def _parser(section_id: str) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=f"reports/{section_id}.py",
        description=f"Run the {section_id!r} study section: write its figures and numbers and "
        "print our numbers beside the thesis's.",
    )
    parser.add_argument(
        "--quick", action="store_true", help="coarse grids and fewer iterations (smoke test)"
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("reports") / "out" / section_id,
        metavar="DIR",
        help=f"output folder (default: reports/out/{section_id}); a previous output is replaced",
    )
    return parser


def run_section_script(run: SectionRun, section_id: str, argv: Sequence[str] | None = None) -> int:
    """Run a section from the command line; return the process exit code.

    Parameters
    ----------
    run : callable
        The section's ``run(*, quick=False, verbose=False) -> SectionResult``.
    section_id : str
        The section's identifier (names the default output folder ``reports/out/<id>``).
    argv : sequence of str, optional
        Command-line arguments (default ``sys.argv[1:]``): ``--quick``, ``--out DIR``.

    Returns
    -------
    int
        0 when done, 2 for bad options, 1 when the section fails or the output folder exists and is
        not a previous output of this script.

    Examples
    --------
    >>> import tempfile
    >>> from robustctl.report import SectionResult, Comparison
    >>> def run(*, quick=False, verbose=False):
    ...     return SectionResult("Demo", "A demo.", numbers={"x": 1.0},
    ...                          comparisons=[Comparison("x", 1.0, 1.0)])
    >>> out = tempfile.mkdtemp() + "/demo"
    >>> run_section_script(run, "demo", ["--quick", "--out", out])  # doctest: +ELLIPSIS
    Demo (demo, quick) ...
    0
    """
    parser = _parser(section_id)
    try:
        args = parser.parse_args(sys.argv[1:] if argv is None else list(argv))
    except SystemExit as exc:  # argparse exits 2 on bad options and 0 on --help
        return int(exc.code or 0)
    start = time.perf_counter()
    try:
        result = check_section_result(run(quick=args.quick, verbose=True), section_id)
    except Exception:  # a design script shows the whole traceback: the user is debugging it
        traceback.print_exc()
        print(f"error: section {section_id!r} failed (see the traceback above)", file=sys.stderr)
        return 1
    elapsed = time.perf_counter() - start
    try:
        write_section_folder(result, section_id, args.out, quick=args.quick, wall_time=elapsed)
    except (RobustCtlError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    mode = "quick" if args.quick else "full"
    print(f"{result.title} ({section_id}, {mode}) in {elapsed:.1f} s -> {args.out}")
    print(comparison_table(result.comparisons))
    return 0


def section_record(
    result: SectionResult, section_id: str, *, quick: bool, wall_time: float, figures: list[str]
) -> dict[str, Any]:
    """Everything a section computed, as one JSON-ready dict."""
    return {
        "id": section_id,
        "title": result.title,
        "quick": quick,
        "wall_time_s": round(wall_time, 3),
        "figures": figures,
        # which robustctl.plotting function made each figure (None: built by the section itself)
        "figure_kinds": {
            stem: _kind(fig) for stem, fig in result.figures.items()
        },
        "captions": dict(result.captions),
        "numbers": to_jsonable(result.numbers),
        "comparisons": [comparison_record(c) for c in result.comparisons],
    }


def _kind(fig: Any) -> str | None:
    gid = fig.get_gid() if hasattr(fig, "get_gid") else None
    return gid.removeprefix("robustctl.plotting.") if isinstance(gid, str) else None


def write_section_folder(
    result: SectionResult, section_id: str, out: Path, *, quick: bool, wall_time: float
) -> Path:
    """Write ``out/figures/*.png`` and ``out/numbers.json`` for one section, all at once.

    A previous output of this function at ``out`` is replaced; any other non-empty folder is left
    alone (:class:`~robustctl.report._folder.OutputExistsError`).
    """
    out = Path(out)
    previous = has_marker(out, "numbers.json", NUMBERS_MARKER)
    check_target(out, previous=previous, force=True, what="section output")
    # Serialise first: a bad number must fail before anything is written.
    numbers = to_jsonable(result.numbers)
    with staged_folder(out) as tmp:
        figures = save_figures(result, tmp / "figures")
        record = section_record(
            result, section_id, quick=quick, wall_time=wall_time, figures=figures
        )
        record["numbers"] = numbers
        document = {NUMBERS_MARKER: {"format": 1, "robustctl": __version__}, **record}
        (tmp / "numbers.json").write_text(
            json.dumps(document, indent=2, allow_nan=False) + "\n", encoding="utf-8"
        )
    return out
