"""Benchmark: wall time of the Bosch SCARA report, quick and full, against its targets.

Run: python bench/report.py [--quick-only] [--serial] [--section ID ...]

Each build runs ``robustctl report bosch-scara`` in a fresh process (its start-up and imports
included, as a user sees it) into a temporary folder, and reads the per-section times the
report records in ``results.json`` (``wall_time_s``: computation and figure drawing separately).
Printed: the whole-process wall time beside the target (quick ≤ 60 s, full ≤ 90 s on the
2-core machine) and their ratio, then the sections from the slowest down, which says where a
speed-up has to come from. With ``--serial`` each build also runs in one process
(``--jobs 1``, the baseline of the parallel section groups), and the ratio of the two is
printed. The per-section times of a parallel build are those of its worker processes. Load on
the machine moves these numbers: run it on a quiet machine
(run it three times, e.g. ``for i in 1 2 3; do python bench/report.py --quick-only; done``,
and quote the medians).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGETS = {"quick": 60.0, "full": 90.0}  # s, on the 2-core machine


def build(mode: str, sections: list[str], jobs: int | None = None) -> tuple[float, dict]:
    """Wall time of one report build in a new process, and its results.json."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "report"
        cmd = [sys.executable, "-m", "robustctl.cli", "report", "bosch-scara", "--force",
               "--out", str(out)]
        if mode == "quick":
            cmd.append("--quick")
        for sid in sections:
            cmd += ["--section", sid]
        if jobs is not None:
            cmd += ["--jobs", str(jobs)]
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        return wall, json.loads((out / "results.json").read_text())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick-only", action="store_true", help="skip the full build")
    parser.add_argument("--serial", action="store_true",
                        help="also build in one process (--jobs 1) and print the ratio")
    parser.add_argument("--section", action="append", default=[],
                        help="only these sections (repeatable), as robustctl report --section")
    args = parser.parse_args()
    modes = ["quick"] if args.quick_only else ["quick", "full"]
    for mode in modes:
        wall, results = build(mode, args.section)
        target = TARGETS[mode]
        times = results["wall_time_s"]
        print(f"{mode}: {wall:.1f} s whole process (report total {times['total']:.1f} s), "
              f"target {target:.0f} s, ratio {wall / target:.2f}")
        if args.serial:
            serial, _ = build(mode, args.section, jobs=1)
            print(f"  one process (--jobs 1): {serial:.1f} s; parallel groups "
                  f"{serial / wall:.2f}x faster")
        rows = sorted(times["sections"], key=lambda s: -(times["sections"][s]
                                                          + times["figures"].get(s, 0.0)))
        for sid in rows:
            run, fig = times["sections"][sid], times["figures"].get(sid, 0.0)
            print(f"  {sid:<20s} {run + fig:7.1f} s  (compute {run:6.1f} s, figures {fig:5.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
