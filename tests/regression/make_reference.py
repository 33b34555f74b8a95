"""Regenerate ``reference_quick.json`` from a quick build of the Bosch SCARA report.

Run after a deliberate change of a model, weight or algorithm (and say why in the commit):

    python tests/regression/make_reference.py            # builds the quick report first
    python tests/regression/make_reference.py --from reports/out/quick/results.json

``--spread DIR`` takes the conditioning (per-quantity spread) from a ``make portability`` run
(``DIR/spread.json``, ``DIR/table.json``; default ``reports/out/portability``); without it the
reference keeps the conditioning it has. The run it is made from should be one of that matrix's.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REFERENCE = HERE / "reference_quick.json"


def reference_document(results: dict, spread: dict, runs: list[str]) -> dict:
    """The committed reference: what the regression compares, plus the versions it came from."""
    sys.path.insert(0, str(HERE))
    from regression_compare import reference_view

    meta = results["robustctl_report"]
    if not meta["quick"]:
        raise SystemExit("error: the reference is made from a --quick report")
    return {
        "report": meta["name"],
        "quick": True,
        "generated_utc": meta["created_utc"],
        "versions": results["versions"],
        "sections": reference_view(results),
        "conditioning_runs": runs,
        "conditioning": spread,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--from", dest="source", type=Path, help="an existing quick results.json")
    parser.add_argument("--spread", type=Path, nargs="?", const=HERE.parent.parent / "reports"
                        / "out" / "portability", help="a `make portability` output folder")
    args = parser.parse_args(argv)
    if args.spread is not None:
        spread = json.loads((args.spread / "spread.json").read_text(encoding="utf-8"))
        table = json.loads((args.spread / "table.json").read_text(encoding="utf-8"))
        runs = [f"{r['config']} [{r['kernel']}]" for r in table]
    else:
        old = json.loads(REFERENCE.read_text(encoding="utf-8")) if REFERENCE.exists() else {}
        spread, runs = old.get("conditioning", {}), old.get("conditioning_runs", [])
    if args.source is None:
        from robustctl import cli

        out = Path(tempfile.mkdtemp()) / "bosch-scara"
        if cli.main(["report", "bosch-scara", "--quick", "--out", str(out)]) != 0:
            return 1
        args.source = out / "results.json"
    results = json.loads(args.source.read_text(encoding="utf-8"))
    document = reference_document(results, spread, runs)
    tmp = REFERENCE.with_suffix(".json.tmp")  # never a half-written reference
    tmp.write_text(json.dumps(document, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    tmp.replace(REFERENCE)
    print(f"wrote {REFERENCE} ({len(document['sections'])} sections)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
